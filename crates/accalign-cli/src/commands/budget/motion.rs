//! `accalign budget motion`: sensitivities of D, D1, D2 to the navigation parameters and the
//! allowed measurement errors for an allowed |δD| (theory §8; [`accalign_core::sensitivity`],
//! [`accalign_core::budget::allocation`], [`accalign_core::budget::optimal`]).

use std::collections::BTreeMap;

use accalign_core::WGS84;
use accalign_core::budget::allocation::{
    Allocation, Envelope, GridRange, Rule, allocate, worst_case,
};
use accalign_core::budget::optimal::{
    Combination, DEFAULT_WEIGHTS, OptimalError, allocate_optimal, log_utility, worst_error_mps2,
};
use accalign_core::motion::PaperMotion;
use accalign_core::sensitivity::{
    HeightTerm, PARAMETER_COUNT, PerParameter, Sensitivities, d_motion_exact, d_total, d1_exact,
    d2_exact,
};
use clap::{Args, ValueEnum};
use serde::Serialize;

use super::{Table, emit, sci};
use crate::cli::Format;
use crate::error::{Error, Result};
use crate::units::{self, MGAL_MPS2, Quantity};

/// Long help of `accalign budget motion`.
pub const MOTION_ABOUT: &str = "\
Sensitivities of the motion terms D (vertical), D1 (north), D2 (east) to the navigation \
parameters V, k, φ, h, ḣ, ḧ, V̇, k̇ (theory §8, exact ellipsoidal forms; D includes the height \
term D_h unless --height-term none), and the allowed measurement errors δp_i that keep \
|δD| ≤ --allowed:

  single            δp_i = Δ/|∂D/∂p_i| (all other errors zero)
  equal worst-case  δp_i = Δ/(n |∂D/∂p_i|), so Σ|∂D/∂p_i| δp_i ≤ Δ (n = parameters that matter)
  equal RSS         δp_i = Δ/(√n |∂D/∂p_i|), so sqrt(Σ(∂D/∂p_i δp_i)²) = Δ
  optimal           maximise Σ w_i log δp_i subject to the worst-case sum (or RSS with --rss) \
≤ Δ at every envelope point (clarabel exponential and second-order cones)

With --envelope the single and equal rules use the largest |∂D/∂p_i| over the envelope grid, and \
the optimal allocation holds at every grid point. The weights w_i say what a looser tolerance on \
each parameter is worth, i.e. what it costs to measure it well. Defaults (core \
DEFAULT_WEIGHTS): v=1, k=1, phi=0.5 (latitude is nearly free: the allowed δφ is kilometres), \
h=1, hdot=1, hddot=2 (the vertical acceleration is the dominant, hardest term of airborne \
gravimetry), vdot=1, kdot=1; override some with --weights hddot=3,phi=0.2. A parameter of zero \
sensitivity (e.g. ∂D/∂k on an east course) is not constrained by D and gets no value (—).

Paper example (east, 78 m/s, 45°, 0 m, 1 mGal): δV 0.0784 m/s, δh 3.238 m single; 0.0196 m/s, \
0.810 m equal worst-case (n = 4).";

/// Which motion term the errors are allocated for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Channel {
    /// D, the vertical term (what a gravimeter sees).
    #[default]
    D,
    /// D1, the north term.
    D1,
    /// D2, the east term.
    D2,
}

/// Which height term is inside D.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum HeightChoice {
    /// D_h exact in eq. (8) (theory §6.2).
    #[default]
    Eq8,
    /// D_h linear, eq. (9) (the form printed in theory §8).
    Linear,
    /// No height term (g is gravity at the point).
    None,
}

/// Arguments of `accalign budget motion`.
#[derive(Args, Debug)]
pub struct MotionArgs {
    /// Horizontal ground speed V (speed: m/s (default unit), km/h, kn).
    #[arg(long, allow_hyphen_values = true, value_name = "SPEED", value_parser = |s: &str| units::parse_non_negative(s, Quantity::Speed, "m/s"))]
    pub speed: f64,
    /// Course k, clockwise from north (angle: deg (default unit), rad, mrad, arcmin, arcsec).
    #[arg(long, allow_hyphen_values = true, value_name = "ANGLE", default_value = "0", value_parser = |s: &str| units::parse(s, Quantity::Angle, "deg"))]
    pub heading: f64,
    /// Geodetic latitude φ (angle: deg (default unit), rad, mrad, arcmin, arcsec).
    #[arg(long, value_name = "ANGLE", allow_hyphen_values = true, value_parser = |s: &str| units::parse(s, Quantity::Angle, "deg"))]
    pub lat: f64,
    /// Height above the WGS-84 ellipsoid (length: m (default unit), km).
    #[arg(long, value_name = "LENGTH", default_value = "0", allow_hyphen_values = true, value_parser = |s: &str| units::parse(s, Quantity::Length, "m"))]
    pub alt: f64,
    /// Vertical speed ḣ, up positive (speed: m/s (default unit), km/h, kn).
    #[arg(long, value_name = "SPEED", default_value = "0", allow_hyphen_values = true, value_parser = |s: &str| units::parse(s, Quantity::Speed, "m/s"))]
    pub hdot: f64,
    /// Vertical acceleration ḧ, up positive (acceleration: m/s2 (default unit), g, mg, mGal).
    #[arg(long, value_name = "ACCEL", default_value = "0", allow_hyphen_values = true, value_parser = |s: &str| units::parse(s, Quantity::Acceleration, "m/s2"))]
    pub hddot: f64,
    /// Rate of speed V̇ (acceleration: m/s2 (default unit), g, mg, mGal).
    #[arg(long, value_name = "ACCEL", default_value = "0", allow_hyphen_values = true, value_parser = |s: &str| units::parse(s, Quantity::Acceleration, "m/s2"))]
    pub vdot: f64,
    /// Rate of course k̇ (angular rate: deg/s (default unit), rad/s, deg/h).
    #[arg(long, value_name = "RATE", default_value = "0", allow_hyphen_values = true, value_parser = |s: &str| units::parse(s, Quantity::AngularRate, "deg/s"))]
    pub kdot: f64,
    /// Allowed error of the motion term, Δ (acceleration: mGal (default unit), uGal, m/s2, mg,
    /// ug, g).
    #[arg(long, allow_hyphen_values = true, value_name = "ACCEL", default_value = "1mGal", value_parser = |s: &str| units::parse_positive(s, Quantity::Acceleration, "mGal"))]
    pub allowed: f64,
    /// Flight envelope to take the worst case over: heading=MIN:MAX[:STEP],lat=MIN:MAX[:STEP]
    /// (angles, deg by default; step default 1 deg), e.g. heading=0:360,lat=30:60. A key left
    /// out stays at its operating-point value.
    #[arg(long, value_name = "SPEC", value_parser = parse_envelope, allow_hyphen_values = true)]
    pub envelope: Option<EnvelopeSpec>,
    /// The motion term to allocate the allowed error for.
    #[arg(long, value_enum, default_value_t = Channel::D)]
    pub channel: Channel,
    /// Height term inside D.
    #[arg(long, value_enum, default_value_t = HeightChoice::Eq8)]
    pub height_term: HeightChoice,
    /// Optimal allocation under the RSS bound (independent random errors) instead of the
    /// worst-case sum.
    #[arg(long)]
    pub rss: bool,
    /// Override weights of the optimal allocation (dimensionless, ≥ 0): NAME=W,… with NAME in
    /// v, k, phi, h, hdot, hddot, vdot, kdot.
    #[arg(long, value_name = "NAME=W,…", value_parser = parse_weights)]
    pub weights: Option<Weights>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// Names of the parameters, in the core's order.
const NAMES: [&str; PARAMETER_COUNT] = ["v", "k", "phi", "h", "hdot", "hddot", "vdot", "kdot"];
/// Units of the parameters (and of their allowed errors).
const UNITS: [&str; PARAMETER_COUNT] = ["m/s", "rad", "rad", "m", "m/s", "m/s2", "m/s2", "rad/s"];
/// Units of the sensitivities.
const SENS_UNITS: [&str; PARAMETER_COUNT] = [
    "1/s",
    "m/s2 per rad",
    "m/s2 per rad",
    "1/s2",
    "1/s",
    "1",
    "1",
    "m/s",
];

/// Weight overrides (`--weights`).
#[derive(Clone, Debug, PartialEq)]
pub struct Weights(pub Vec<(usize, f64)>);

/// Parses `NAME=W,…`.
pub fn parse_weights(s: &str) -> std::result::Result<Weights, String> {
    let mut out = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (name, w) = part
            .split_once('=')
            .ok_or_else(|| format!("'{part}' is not NAME=WEIGHT"))?;
        let i = NAMES
            .iter()
            .position(|n| *n == name.trim())
            .ok_or_else(|| format!("unknown parameter '{name}' (names: {})", NAMES.join(", ")))?;
        let w: f64 = w
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| format!("weight '{w}' of {name} must be a finite number ≥ 0"))?;
        out.push((i, w));
    }
    Ok(Weights(out))
}

/// An envelope as given: ranges of heading and latitude (rad) with steps (rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvelopeSpec {
    /// Heading range and step.
    pub heading: Option<[f64; 3]>,
    /// Latitude range and step.
    pub lat: Option<[f64; 3]>,
}

/// Parses `heading=MIN:MAX[:STEP],lat=MIN:MAX[:STEP]`.
pub fn parse_envelope(s: &str) -> std::result::Result<EnvelopeSpec, String> {
    let mut spec = EnvelopeSpec {
        heading: None,
        lat: None,
    };
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (key, range) = part
            .split_once('=')
            .ok_or_else(|| format!("'{part}' is not KEY=MIN:MAX[:STEP]"))?;
        let r = parse_range(range)?;
        match key.trim() {
            "heading" | "course" => spec.heading = Some(r),
            "lat" | "latitude" => spec.lat = Some(r),
            other => {
                return Err(format!(
                    "unknown envelope key '{other}' (keys: heading, lat)"
                ));
            }
        }
    }
    if spec.heading.is_none() && spec.lat.is_none() {
        return Err(format!(
            "'{s}' names no range (e.g. heading=0:360,lat=30:60)"
        ));
    }
    Ok(spec)
}

fn parse_range(s: &str) -> std::result::Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(':').collect();
    let angle = |t: &str| units::parse(t, Quantity::Angle, "deg");
    let (min, max, step) = match parts.as_slice() {
        [a, b] => (angle(a)?, angle(b)?, 1f64.to_radians()),
        [a, b, c] => (
            angle(a)?,
            angle(b)?,
            units::parse_positive(c, Quantity::Angle, "deg")?,
        ),
        _ => return Err(format!("'{s}' is not MIN:MAX[:STEP]")),
    };
    if max < min {
        return Err(format!("range '{s}': MAX is below MIN"));
    }
    if (max - min) / step > 100_000.0 {
        return Err(format!("range '{s}': more than 100000 steps"));
    }
    Ok([min, max, step])
}

fn grid(range: Option<[f64; 3]>, point: f64) -> GridRange {
    match range {
        Some([min, max, step]) => GridRange {
            min,
            max,
            steps: ((max - min) / step).round() as usize + 1,
        },
        None => GridRange::point(point),
    }
}

/// Sensitivities (per parameter, by name) in a JSON-friendly form.
type Named<T> = BTreeMap<&'static str, T>;

fn named<T: Copy>(p: &PerParameter<T>) -> Named<T> {
    NAMES.iter().copied().zip(p.to_array()).collect()
}

/// One allocation in the report.
#[derive(Clone, Debug, Serialize)]
pub struct AllocationReport {
    /// Rule name.
    pub rule: String,
    /// Parameters constrained.
    pub n_constrained: usize,
    /// Allowed errors (units per `units`), null where unconstrained.
    pub allowed: Named<Option<f64>>,
}

fn allocation_report(rule: &str, a: &Allocation) -> AllocationReport {
    AllocationReport {
        rule: rule.to_owned(),
        n_constrained: a.n_constrained,
        allowed: named(&a.allowed),
    }
}

/// The optimal allocation and its checks.
#[derive(Clone, Debug, Serialize)]
pub struct OptimalReport {
    /// The allocation.
    #[serde(flatten)]
    pub allocation: AllocationReport,
    /// `linear` (worst-case sum) or `rss`.
    pub combination: &'static str,
    /// Weights used.
    pub weights: Named<f64>,
    /// Σ w_i log δp_i of the optimum.
    pub objective: f64,
    /// The same objective for the equal allocation of the same combination.
    pub equal_objective: f64,
    /// Largest combined error over the envelope (m/s²): ≤ Δ.
    pub worst_error_mps2: f64,
}

/// The report.
#[derive(Clone, Debug, Serialize)]
pub struct MotionReport {
    /// V (m/s), k (rad), φ (rad), h (m), ḣ (m/s), ḧ, V̇ (m/s²), k̇ (rad/s).
    pub operating_point: Named<f64>,
    /// Heading and latitude grids (rad; min, max, points), if any.
    pub envelope: Option<BTreeMap<&'static str, [f64; 3]>>,
    /// Envelope points evaluated.
    pub envelope_points: usize,
    /// Δ (m/s²).
    pub allowed_mps2: f64,
    /// The term allocated for.
    pub channel: Channel,
    /// Height term inside D.
    pub height_term: HeightChoice,
    /// Units of the parameters and of the allowed errors.
    pub units: Named<&'static str>,
    /// Units of the sensitivities.
    pub sensitivity_units: Named<&'static str>,
    /// ∂D/∂p, ∂D1/∂p, ∂D2/∂p at the operating point.
    pub sensitivities: BTreeMap<&'static str, Named<f64>>,
    /// Largest |∂(channel)/∂p| over the envelope (the operating point without one).
    pub worst_sensitivities: Named<f64>,
    /// Single, equal worst-case, equal RSS.
    pub allocations: Vec<AllocationReport>,
    /// The optimal allocation.
    pub optimal: OptimalReport,
}

impl MotionArgs {
    fn motion(&self, course_rad: f64) -> PaperMotion {
        PaperMotion {
            speed_mps: self.speed,
            course_rad,
            hdot_mps: self.hdot,
            speed_rate_mps2: self.vdot,
            course_rate_radps: self.kdot,
            hddot_mps2: self.hddot,
        }
    }

    /// Sensitivities of `channel` at latitude `lat` and course `course` (rad).
    fn sensitivities(&self, channel: Channel, lat: f64, course: f64) -> Sensitivities {
        let m = self.motion(course);
        match channel {
            Channel::D => match self.height_term {
                HeightChoice::Eq8 => d_total(&WGS84, lat, self.alt, &m, HeightTerm::Eq8),
                HeightChoice::Linear => d_total(&WGS84, lat, self.alt, &m, HeightTerm::Linear),
                HeightChoice::None => d_motion_exact(&WGS84, lat, self.alt, &m),
            },
            Channel::D1 => d1_exact(&WGS84, lat, self.alt, &m),
            Channel::D2 => d2_exact(&WGS84, lat, self.alt, &m),
        }
    }

    fn weights(&self) -> PerParameter<f64> {
        let mut w = DEFAULT_WEIGHTS.to_array();
        for &(i, v) in self.weights.iter().flat_map(|w| &w.0) {
            w[i] = v;
        }
        PerParameter::from_array(w)
    }

    fn envelope(&self) -> Envelope {
        let spec = self.envelope.unwrap_or(EnvelopeSpec {
            heading: None,
            lat: None,
        });
        Envelope {
            course_rad: grid(spec.heading, self.heading),
            lat_rad: grid(spec.lat, self.lat),
        }
    }
}

/// Every grid point's sensitivities.
fn envelope_points(args: &MotionArgs, env: &Envelope) -> Vec<Sensitivities> {
    let mut points = Vec::with_capacity(env.lat_rad.points() * env.course_rad.points());
    for i in 0..env.lat_rad.points() {
        for j in 0..env.course_rad.points() {
            let (lat, course) = (env.lat_rad.value(i), env.course_rad.value(j));
            points.push(args.sensitivities(args.channel, lat, course));
        }
    }
    points
}

fn check_latitudes(env: &Envelope) -> Result<()> {
    let limit = 89.9f64.to_radians();
    let (a, b) = (env.lat_rad.min, env.lat_rad.max);
    if a.abs() > limit || b.abs() > limit {
        return Err(Error::usage(
            "latitudes must be within ±89.9° (D1 and D2 are singular at the poles in the geographic frame)",
        ));
    }
    Ok(())
}

fn optimal(
    args: &MotionArgs,
    points: &[Sensitivities],
    worst: &Sensitivities,
) -> Result<OptimalReport> {
    let (combination, name, equal_rule) = if args.rss {
        (Combination::Rss, "rss", Rule::EqualRss)
    } else {
        (Combination::Linear, "linear", Rule::EqualWorstCase)
    };
    let weights = args.weights();
    let best =
        allocate_optimal(args.allowed, points, &weights, combination).map_err(|e| match e {
            OptimalError::Allocation(_) => Error::usage(format!("optimal allocation: {e}")),
            other => Error::internal(format!("optimal allocation: {other}")),
        })?;
    let equal = allocate(args.allowed, worst, &equal_rule)
        .map_err(|e| Error::usage(format!("equal allocation: {e}")))?;
    Ok(OptimalReport {
        allocation: allocation_report(&format!("optimal ({name})"), &best),
        combination: name,
        weights: named(&weights),
        objective: log_utility(&best, &weights),
        equal_objective: log_utility(&equal, &weights),
        worst_error_mps2: worst_error_mps2(&best, points, combination),
    })
}

/// Runs `accalign budget motion`.
pub fn run(args: &MotionArgs) -> Result<()> {
    let env = args.envelope();
    check_latitudes(&env)?;
    let points = envelope_points(args, &env);
    let worst = worst_case(&env, |lat, course| {
        args.sensitivities(args.channel, lat, course)
    });
    let usage = |e: &dyn std::fmt::Display| Error::usage(e.to_string());
    let rules = [
        ("single", Rule::Single),
        ("equal worst-case", Rule::EqualWorstCase),
        ("equal RSS", Rule::EqualRss),
    ];
    let mut allocations = Vec::new();
    for (name, rule) in rules {
        let a = allocate(args.allowed, &worst, &rule).map_err(|e| usage(&e))?;
        allocations.push(allocation_report(name, &a));
    }
    let at = |c| named(&args.sensitivities(c, args.lat, args.heading));
    let report = MotionReport {
        operating_point: named(&PerParameter::from_array([
            args.speed,
            args.heading,
            args.lat,
            args.alt,
            args.hdot,
            args.hddot,
            args.vdot,
            args.kdot,
        ])),
        envelope: args.envelope.map(|_| {
            let g = |r: &GridRange| [r.min, r.max, r.points() as f64];
            BTreeMap::from([
                ("heading_rad", g(&env.course_rad)),
                ("lat_rad", g(&env.lat_rad)),
            ])
        }),
        envelope_points: points.len(),
        allowed_mps2: args.allowed,
        channel: args.channel,
        height_term: args.height_term,
        units: NAMES.iter().copied().zip(UNITS).collect(),
        sensitivity_units: NAMES.iter().copied().zip(SENS_UNITS).collect(),
        sensitivities: BTreeMap::from([
            ("d", at(Channel::D)),
            ("d1", at(Channel::D1)),
            ("d2", at(Channel::D2)),
        ]),
        worst_sensitivities: named(&worst),
        allocations,
        optimal: optimal(args, &points, &worst)?,
    };
    emit(args.format, &report, || render(&report, args))
}

/// A friendlier rendering of an allowed error of parameter `name`.
fn friendly(name: &str, v: f64, args: &MotionArgs) -> Option<String> {
    let (m, _) = accalign_core::motion::radii_at_height_m(&WGS84, args.lat, args.alt);
    match name {
        "k" => Some(format!("{:.4}°", v.to_degrees())),
        "phi" => Some(format!("{:.3} km", v * m / 1e3)),
        "hddot" | "vdot" => Some(format!("{:.4} mGal", v / MGAL_MPS2)),
        "kdot" => Some(format!("{:.4e} °/s", v.to_degrees())),
        _ => None,
    }
}

fn render(r: &MotionReport, args: &MotionArgs) -> String {
    let mut out = format!(
        "Motion-term budget (theory §8): V = {} m/s, k = {}°, φ = {}°, h = {} m, ḣ = {} m/s, ḧ = {} m/s², V̇ = {} m/s², k̇ = {} rad/s; allowed |δ{}| ≤ {} mGal\n",
        args.speed,
        args.heading.to_degrees(),
        args.lat.to_degrees(),
        args.alt,
        args.hdot,
        args.hddot,
        args.vdot,
        args.kdot,
        channel_name(r.channel),
        r.allowed_mps2 / MGAL_MPS2
    );
    if let Some(spec) = &args.envelope {
        out.push_str(&format!(
            "envelope: {} points ({}) — worst case over it\n",
            r.envelope_points,
            describe_envelope(spec)
        ));
    }
    out.push_str("\nSensitivities at the operating point:\n");
    let mut t = Table::with_text_columns(&[1]);
    t.row(["parameter", "unit", "∂D/∂p", "∂D1/∂p", "∂D2/∂p"]);
    for (i, name) in NAMES.iter().enumerate() {
        let cell = |c: &str| sci(r.sensitivities.get(c).and_then(|m| m.get(name)).copied());
        t.row([
            name.to_string(),
            SENS_UNITS[i].to_owned(),
            cell("d"),
            cell("d1"),
            cell("d2"),
        ]);
    }
    out.push_str(&t.render("  "));
    out.push_str(&format!(
        "\nAllowed errors for |δ{}| ≤ {} mGal:\n",
        channel_name(r.channel),
        r.allowed_mps2 / MGAL_MPS2
    ));
    out.push_str(&allowed_table(r, args).render("  "));
    let o = &r.optimal;
    out.push_str(&format!(
        "\noptimal ({}): Σ w log δp = {:.4} (equal allocation: {:.4}); worst error over the envelope {:.6} mGal ≤ {} mGal\n",
        o.combination, o.objective, o.equal_objective, o.worst_error_mps2 / MGAL_MPS2, r.allowed_mps2 / MGAL_MPS2
    ));
    out.push_str("— : zero sensitivity, the parameter is not constrained by this term\n");
    out
}

fn allowed_table(r: &MotionReport, args: &MotionArgs) -> Table {
    let mut t = Table::with_text_columns(&[1]);
    let mut head = vec![
        "parameter".to_owned(),
        "unit".to_owned(),
        "|∂/∂p| worst".to_owned(),
    ];
    head.extend(r.allocations.iter().map(|a| match a.rule.as_str() {
        "single" => a.rule.clone(),
        _ => format!("{} (n={})", a.rule, a.n_constrained),
    }));
    head.push(r.optimal.allocation.rule.clone());
    head.push("weight".to_owned());
    t.row(head);
    for (i, name) in NAMES.iter().enumerate() {
        let cell = |a: &AllocationReport| {
            let v = a.allowed.get(name).copied().flatten();
            match (v, v.and_then(|v| friendly(name, v, args))) {
                (Some(v), Some(f)) => format!("{v:.4e} ({f})"),
                (v, _) => sci(v),
            }
        };
        let mut row = vec![
            name.to_string(),
            UNITS[i].to_owned(),
            sci(r.worst_sensitivities.get(name).copied()),
        ];
        row.extend(r.allocations.iter().map(cell));
        row.push(cell(&r.optimal.allocation));
        row.push(format!(
            "{}",
            r.optimal.weights.get(name).copied().unwrap_or(0.0)
        ));
        t.row(row);
    }
    t
}

fn channel_name(c: Channel) -> &'static str {
    match c {
        Channel::D => "D",
        Channel::D1 => "D1",
        Channel::D2 => "D2",
    }
}

fn describe_envelope(spec: &EnvelopeSpec) -> String {
    let d = |r: &[f64; 3]| {
        format!(
            "{}°…{}° step {}°",
            r[0].to_degrees(),
            r[1].to_degrees(),
            r[2].to_degrees()
        )
    };
    let mut parts = Vec::new();
    if let Some(h) = &spec.heading {
        parts.push(format!("heading {}", d(h)));
    }
    if let Some(l) = &spec.lat {
        parts.push(format!("latitude {}", d(l)));
    }
    parts.join(", ")
}
