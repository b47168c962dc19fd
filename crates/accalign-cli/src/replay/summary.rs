//! The replay summary (conventions §5): a stable JSON document for scripts and a readable table.
//!
//! Fields: `accalign_version`; `input` (path, topics of each role, `sensor_axes`, the frame each
//! input was taken in, `duration_s`); `counts` (IMU messages, compensated, rejected by
//! reason, messages per channel); `estimate` (bias, misalignment and optional scale-factor
//! errors with 1-sigma, in the input's axes with the model `f_meas = f_true + μ × f_true + b`;
//! observability; the active bounds); `residual.rms_mps2`; `d_terms_mGal` (min, max, rms of
//! D1, D2, D); `warnings`.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use accalign_core::alignment::{AlignmentEstimate, STATES, StateGroup};
use accalign_core::fusion::FUSED_STATES;
use accalign_core::gravity::{MGAL_MPS2, STANDARD_GRAVITY_MPS2};
use serde::Serialize;

use super::ReplayOptions;
use super::engine::{EngineResult, Rejected, TermStats, scale_mismatch};
use super::estimator::{Correlation, FinalEstimate, GyroStates};
use super::mounting::{self, MountingReport, MountingSource, Verdict};
use super::records::in_sensor_axes;
use crate::error::Result;
use crate::input::{LogInfo, RoleChoice, Roles, StreamStats};
use crate::msg::json::Axes;

/// The whole summary.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Version of the tool that wrote it.
    pub accalign_version: String,
    /// What was read.
    pub input: InputSummary,
    /// Message counts.
    pub counts: Counts,
    /// The final (bounded) estimate.
    pub estimate: Estimate,
    /// Residuals after the fit.
    pub residual: Residual,
    /// Statistics of the D terms (mGal), keys `D1`, `D2`, `D`.
    #[serde(rename = "d_terms_mGal")]
    pub d_terms_mgal: BTreeMap<String, TermSummary>,
    /// Warnings for the user.
    pub warnings: Vec<String>,
    /// The mounting used and where it came from.
    pub mounting: MountingReport,
}

/// The input side.
#[derive(Clone, Debug, Serialize)]
pub struct InputSummary {
    /// Path of the log.
    pub path: String,
    /// IMU topic.
    pub imu_topic: String,
    /// Position topic, if any.
    pub fix_topic: Option<String>,
    /// Velocity topic, if any.
    pub velocity_topic: Option<String>,
    /// Attitude topic, if any.
    pub attitude_topic: Option<String>,
    /// The `frame_id` of the input IMU messages (of the first one), null without IMU samples.
    pub imu_frame_id: Option<String>,
    /// Axes of the input IMU messages (`FLU` for ROS).
    pub sensor_axes: Axes,
    /// The frame each input was taken to be in.
    pub frames: BTreeMap<String, String>,
    /// Span of the compensated IMU samples (s).
    pub duration_s: f64,
}

/// Counts.
#[derive(Clone, Debug, Serialize)]
pub struct Counts {
    /// IMU messages read.
    pub imu_messages: u64,
    /// IMU samples compensated.
    pub imu_compensated: u64,
    /// Rejected or flagged samples by `role:reason`.
    pub rejected: BTreeMap<String, u64>,
    /// Messages per topic.
    pub channels: BTreeMap<String, u64>,
    /// Timing events of the input (out of order, duplicates, gaps) by `topic:event`.
    pub timing: BTreeMap<String, u64>,
}

/// The estimate in the input's axes.
#[derive(Clone, Debug, Serialize)]
pub struct Estimate {
    /// Bias b (m/s²).
    pub bias_mps2: [f64; 3],
    /// 1-sigma of b (m/s²), null when not observable.
    pub bias_sigma_mps2: [Option<f64>; 3],
    /// Misalignment μ (rad).
    pub misalignment_rad: [f64; 3],
    /// 1-sigma of μ (rad), null when not observable.
    pub misalignment_sigma_rad: [Option<f64>; 3],
    /// Scale-factor errors, null when not estimated.
    pub scale_factor_error: Option<[f64; 3]>,
    /// Their 1-sigma.
    pub scale_factor_error_sigma: Option<[Option<f64>; 3]>,
    /// Observability.
    pub observable: BTreeMap<String, [bool; 3]>,
    /// States at a bound, e.g. `misalignment_z:upper`.
    pub active_bounds: Vec<String>,
    /// Gyro bias b_g (rad/s); null when the gyros are not used.
    pub gyro_bias_radps: Option<[f64; 3]>,
    /// Its 1-sigma.
    pub gyro_bias_sigma_radps: Option<[Option<f64>; 3]>,
    /// Time offset τ of the IMU stamps (s, `t_IMU = t_true + τ`); null without gyros.
    pub time_offset_s: Option<f64>,
    /// Its 1-sigma.
    pub time_offset_sigma_s: Option<f64>,
    /// Lever arm of the IMU from the reference point (m); null without gyros.
    pub lever_arm_m: Option<[f64; 3]>,
    /// Its 1-sigma (null per axis when held at the given value).
    pub lever_arm_sigma_m: Option<[Option<f64>; 3]>,
    /// `specific_force` or `specific_force+attitude`.
    pub method: &'static str,
    /// Why that method.
    pub method_reason: String,
    /// Per state (`misalignment_x`, `gyro_bias_z`, `time_offset`, …; axes of the input), why it
    /// is or is not observable; with gyros only.
    pub observability_reason: BTreeMap<String, String>,
    /// Correlation of bias x, y, z and misalignment x, y, z (rows and columns in that order,
    /// axes of the input), null in the rows of states not observable: with the 1-sigma it is
    /// the covariance that `replay --fuse` combines (theory §14).
    pub correlation: [[Option<f64>; FUSED_STATES]; FUSED_STATES],
}

/// Residuals.
#[derive(Clone, Debug, Serialize)]
pub struct Residual {
    /// RMS per axis (m/s²).
    pub rms_mps2: [f64; 3],
    /// Number of batches of the sandwich 1-sigma (each σ is the larger of the white-noise one
    /// and the batch sandwich; below 5 batches only the white-noise one).
    pub sigma_batches: u64,
    /// RMS of the attitude-matching residual (rad); null without gyros.
    pub attitude_rms_rad: Option<f64>,
}

/// One D term.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct TermSummary {
    /// Smallest (mGal).
    pub min: f64,
    /// Largest (mGal).
    pub max: f64,
    /// RMS (mGal).
    pub rms: f64,
}

const STATE_NAMES: [&str; STATES] = [
    "bias_x",
    "bias_y",
    "bias_z",
    "misalignment_x",
    "misalignment_y",
    "misalignment_z",
    "scale_factor_x",
    "scale_factor_y",
    "scale_factor_z",
];

/// `state:upper|lower` of the states at a bound, in the input's axes (FRD → FLU flips the
/// sign of the y and z components of the bias and the misalignment).
fn active_bounds(active: &[Option<bool>; STATES], axes: Axes) -> Vec<String> {
    let flips = |i: usize| axes == Axes::Flu && i < 6 && !i.is_multiple_of(3);
    active
        .iter()
        .enumerate()
        .filter_map(|(i, a)| a.map(|upper| (i, upper != flips(i))))
        .map(|(i, upper)| {
            format!(
                "{}:{}",
                STATE_NAMES[i],
                if upper { "upper" } else { "lower" }
            )
        })
        .collect()
}

/// The counts by key (`role:reason`), for the summary.
pub fn rejection_counts(rejected: &BTreeMap<Rejected, u64>) -> BTreeMap<String, u64> {
    let mut out = BTreeMap::new();
    for (why, n) in rejected {
        *out.entry(why.key()).or_default() += n;
    }
    out
}

/// `reason n, reason n` for an error message.
pub fn rejection_text(rejected: &BTreeMap<String, u64>) -> String {
    if rejected.is_empty() {
        return "nothing was rejected".into();
    }
    rejected
        .iter()
        .map(|(k, n)| format!("{k} {n}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn topic(r: &Option<RoleChoice>) -> Option<String> {
    r.as_ref().map(|c| c.topic.clone())
}

/// The bias-and-misalignment correlation (body FRD) in the input's `axes`: the FLU y and z
/// components change sign, so their correlations with x do.
fn correlation_in_axes(c: &Correlation, axes: Axes) -> [[Option<f64>; FUSED_STATES]; FUSED_STATES] {
    let signs = in_sensor_axes([1.0; 3], axes);
    let sign = |i: usize| signs[i % 3];
    core::array::from_fn(|i| {
        core::array::from_fn(|j| {
            let v = c[i][j] * sign(i) * sign(j);
            v.is_finite().then_some(v)
        })
    })
}

/// A group's values in the input's `axes` and its 1-sigma (none where not observable).
fn triple(g: &StateGroup, axes: Axes) -> ([f64; 3], [Option<f64>; 3]) {
    let x = in_sensor_axes(g.value, axes);
    (x, g.sigma.map(|v| v.is_finite().then_some(v)))
}

impl Summary {
    /// Gathers the replay's counters `r` and its final estimate `fin`.
    pub fn build(
        opts: &ReplayOptions,
        info: &LogInfo,
        roles: &Roles,
        stats: &StreamStats,
        r: &EngineResult,
        fin: &FinalEstimate,
    ) -> Result<Self> {
        let mut warnings = roles.warnings.clone();
        if stats.truncated {
            warnings.push(
                "the log ends inside a record (truncated, or still being written): \
                 the messages before the cut were replayed"
                    .into(),
            );
        }
        if let Some(e) = &fin.solve_failure {
            warnings.push(format!(
                "bounded solve failed ({e}); the unconstrained estimate is reported"
            ));
        }
        let (est, active) = (&fin.estimate, &fin.active);
        warnings.extend(physics_warnings(opts, r, est));
        let axes = r.sensor_axes;
        let (bias, bias_sigma) = triple(&est.bias, axes);
        let (mis, mis_sigma) = triple(&est.misalignment, axes);
        let with_scale = opts.states.scale_factor;
        let (scale, scale_sigma) = triple(&est.scale_factor, Axes::Frd);
        let mut observable = BTreeMap::from([
            ("bias".to_owned(), est.bias.observable),
            ("misalignment".to_owned(), est.misalignment.observable),
        ]);
        if with_scale {
            observable.insert("scale_factor".into(), est.scale_factor.observable);
        }
        let active_bounds = active_bounds(active, axes);
        warnings.extend(fin.method.warnings.iter().cloned());
        let gyro = fin
            .gyros
            .as_ref()
            .map(|g| gyro_summary(g, axes, &mut warnings));
        let terms =
            ["D1", "D2", "D"]
                .iter()
                .zip(&r.d_terms_mgal)
                .map(|(k, s): (&&str, &TermStats)| {
                    (
                        k.to_string(),
                        TermSummary {
                            min: s.min,
                            max: s.max,
                            rms: s.rms(),
                        },
                    )
                });
        Ok(Self {
            accalign_version: env!("CARGO_PKG_VERSION").into(),
            input: InputSummary {
                path: opts.input.display().to_string(),
                imu_topic: roles.imu.topic.clone(),
                fix_topic: if opts.position.is_some() {
                    None
                } else {
                    topic(&roles.position)
                },
                velocity_topic: topic(&roles.velocity),
                attitude_topic: topic(&roles.attitude),
                imu_frame_id: r.imu_frame_id.clone(),
                sensor_axes: axes,
                frames: frames(opts, roles, r),
                duration_s: r.span_ns.map_or(0.0, |(a, b)| (b - a) as f64 * 1e-9),
            },
            counts: Counts {
                imu_messages: r.imu_messages,
                imu_compensated: r.imu_compensated,
                rejected: rejection_counts(&r.rejected),
                channels: channel_counts(stats, info),
                timing: timing_events(stats, info),
            },
            estimate: Estimate {
                bias_mps2: bias,
                bias_sigma_mps2: bias_sigma,
                misalignment_rad: mis,
                misalignment_sigma_rad: mis_sigma,
                scale_factor_error: with_scale.then_some(scale),
                scale_factor_error_sigma: with_scale.then_some(scale_sigma),
                observable,
                active_bounds,
                gyro_bias_radps: gyro.as_ref().map(|g| g.bias.0),
                gyro_bias_sigma_radps: gyro.as_ref().map(|g| g.bias.1),
                time_offset_s: gyro.as_ref().map(|g| g.time_offset.0),
                time_offset_sigma_s: gyro.as_ref().and_then(|g| g.time_offset.1),
                lever_arm_m: gyro.as_ref().map(|g| g.lever_arm.0),
                lever_arm_sigma_m: gyro.as_ref().map(|g| g.lever_arm.1),
                method: fin.method.name(),
                method_reason: fin.method.reason.clone(),
                observability_reason: gyro.as_ref().map(|g| g.reasons.clone()).unwrap_or_default(),
                correlation: correlation_in_axes(&fin.correlation, axes),
            },
            residual: Residual {
                rms_mps2: est.residual_rms_mps2,
                sigma_batches: fin.sigma_batches,
                attitude_rms_rad: gyro.as_ref().map(|g| g.attitude_rms_rad),
            },
            d_terms_mgal: terms.collect(),
            warnings,
            mounting: MountingReport::new(MountingSource::Identity, &opts.mounting, None),
        })
    }

    /// The summary with the mounting report of the replay (its note, if any, a warning).
    pub fn with_mounting(mut self, report: MountingReport) -> Self {
        if let Some(note) = &report.note {
            self.warnings
                .push(format!("{note}: the mounting is taken as identity"));
        }
        self.mounting = report;
        self
    }

    /// The readable table printed on stdout.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let i = &self.input;
        let _ = writeln!(
            s,
            "accalign replay {}  ({:.1} s, {} of {} IMU samples compensated)",
            i.path, i.duration_s, self.counts.imu_compensated, self.counts.imu_messages
        );
        let _ = writeln!(
            s,
            "  IMU       {} ({})",
            i.imu_topic,
            Axes::name(i.sensor_axes)
        );
        for (role, t) in [
            ("position", &i.fix_topic),
            ("velocity", &i.velocity_topic),
            ("attitude", &i.attitude_topic),
        ] {
            let _ = writeln!(s, "  {role:<9} {}", t.as_deref().unwrap_or("-"));
        }
        let _ = writeln!(s, "  mounting  {}", mounting_text(&self.mounting));
        let e = &self.estimate;
        let _ = writeln!(
            s,
            "\nestimate ({} axes)          x              y              z",
            Axes::name(i.sensor_axes)
        );
        row(
            &mut s,
            "bias [mg]",
            &e.bias_mps2,
            &e.bias_sigma_mps2,
            1e3 / STANDARD_GRAVITY_MPS2,
        );
        row(
            &mut s,
            "misalignment [deg]",
            &e.misalignment_rad,
            &e.misalignment_sigma_rad,
            180.0 / std::f64::consts::PI,
        );
        if let (Some(x), Some(sg)) = (&e.scale_factor_error, &e.scale_factor_error_sigma) {
            row(&mut s, "scale factor [ppm]", x, sg, 1e6);
        }
        if let (Some(x), Some(sg)) = (&e.gyro_bias_radps, &e.gyro_bias_sigma_radps) {
            row(
                &mut s,
                "gyro bias [deg/h]",
                x,
                sg,
                180.0 / std::f64::consts::PI * 3600.0,
            );
        }
        match (&e.lever_arm_m, &e.lever_arm_sigma_m) {
            (Some(x), Some(sg)) if sg.iter().any(Option::is_some) => {
                row(&mut s, "lever arm [m]", x, sg, 1.0);
            }
            (Some(x), _) => {
                let _ = writeln!(
                    s,
                    "  {:<22}{:>7.4}         {:>7.4}         {:>7.4}  (held)",
                    "lever arm [m]",
                    x[0] + 0.0,
                    x[1] + 0.0,
                    x[2] + 0.0
                );
            }
            _ => {}
        }
        if let Some(tau) = e.time_offset_s {
            let sigma = e
                .time_offset_sigma_s
                .map_or(" (n/o)".to_owned(), |sg| format!("±{:.3}", sg * 1e3));
            let _ = writeln!(s, "  {:<22}{:>7.3}{sigma}", "time offset [ms]", tau * 1e3);
        }
        let r = &self.residual.rms_mps2;
        let _ = writeln!(
            s,
            "  {:<22}{:>14.1} {:>14.1} {:>14.1}",
            "residual rms [mGal]",
            r[0] / MGAL_MPS2,
            r[1] / MGAL_MPS2,
            r[2] / MGAL_MPS2
        );
        if let Some(rms) = self.residual.attitude_rms_rad {
            let _ = writeln!(
                s,
                "  {:<22}{:>14.4}",
                "attitude rms [deg]",
                rms.to_degrees()
            );
        }
        if !e.active_bounds.is_empty() {
            let _ = writeln!(s, "  at bounds: {}", e.active_bounds.join(", "));
        }
        let _ = writeln!(s, "  method: {} ({})", e.method, e.method_reason);
        let _ = writeln!(
            s,
            "\nD terms [mGal]        min            max            rms"
        );
        for (k, t) in &self.d_terms_mgal {
            let _ = writeln!(
                s,
                "  {k:<12}{:>14.1} {:>14.1} {:>14.1}",
                t.min, t.max, t.rms
            );
        }
        if !self.counts.rejected.is_empty() {
            let _ = writeln!(
                s,
                "\nrejected / flagged: {}",
                rejection_text(&self.counts.rejected)
            );
        }
        for w in &self.warnings {
            let _ = writeln!(s, "warning: {w}");
        }
        s
    }
}

/// The gyro states of the summary, in the input's axes.
struct GyroSummary {
    bias: ([f64; 3], [Option<f64>; 3]),
    lever_arm: ([f64; 3], [Option<f64>; 3]),
    time_offset: (f64, Option<f64>),
    attitude_rms_rad: f64,
    reasons: BTreeMap<String, String>,
}

fn gyro_summary(g: &GyroStates, axes: Axes, warnings: &mut Vec<String>) -> GyroSummary {
    let e = &g.estimate;
    let (n, worst) = g.mismatches;
    if n > 0 {
        warnings.push(format!(
            "{n} attitude windows were dropped: the gyro and the reference attitude differed by up to {:.2}° (a jump of the reference, or a wrong mounting)",
            worst.to_degrees()
        ));
    }
    let (tau, tau_sigma, tau_observable) = e.time_offset;
    GyroSummary {
        bias: triple(&e.gyro_bias, axes),
        lever_arm: triple(&e.lever_arm, axes),
        time_offset: (
            tau,
            (tau_observable && tau_sigma.is_finite()).then_some(tau_sigma),
        ),
        attitude_rms_rad: e.attitude_rms_rad,
        reasons: e
            .reasons
            .iter()
            .map(|(k, v)| (k.clone(), axis_words(v, axes)))
            .collect(),
    }
}

/// A reason's axis words (written for FRD) in the input's axes.
fn axis_words(reason: &str, axes: Axes) -> String {
    match axes {
        Axes::Frd => reason.to_owned(),
        Axes::Flu => reason
            .replace("right (y)", "left (y)")
            .replace("down (z)", "up (z)"),
    }
}

fn row(s: &mut String, name: &str, x: &[f64; 3], sigma: &[Option<f64>; 3], unit: f64) {
    let cell = |k: usize| match sigma[k] {
        Some(sg) => format!("{:>7.4}±{:<6.4}", x[k] * unit, sg * unit),
        None => format!("{:>7.4} (n/o) ", x[k] * unit),
    };
    let _ = writeln!(s, "  {name:<22}{} {} {}", cell(0), cell(1), cell(2));
}

fn channel_counts(stats: &StreamStats, info: &LogInfo) -> BTreeMap<String, u64> {
    let topic = |id: &u16| info.channels.get(id).map(|c| c.topic.clone());
    stats
        .channels
        .iter()
        .filter_map(|(id, c)| Some((topic(id)?, c.messages)))
        .collect()
}

fn timing_events(stats: &StreamStats, info: &LogInfo) -> BTreeMap<String, u64> {
    let mut out = BTreeMap::new();
    for (id, c) in &stats.channels {
        let (Some(t), Some(ch)) = (&c.timing, info.channels.get(id)) else {
            continue;
        };
        for (event, n) in [
            ("out_of_order", t.out_of_order),
            ("duplicate_stamps", t.duplicate_stamps),
            ("gaps", t.gaps),
        ] {
            if n > 0 {
                out.insert(format!("{}:{event}", ch.topic), n);
            }
        }
    }
    out
}

/// What the summary says of an attitude taken from the IMU messages' own orientation.
const IMU_ORIENTATION_NOTE: &str = "the IMU messages' own orientation (no attitude channel), body in world: an AHRS levels itself with its own accelerometers, so tilt from it is not independent of the triad's errors, and the mounting is not applied to it";

fn frames(opts: &ReplayOptions, roles: &Roles, r: &EngineResult) -> BTreeMap<String, String> {
    let mut f = BTreeMap::new();
    let chosen = [
        Some(&roles.imu),
        roles.position.as_ref(),
        roles.velocity.as_ref(),
        roles.attitude.as_ref(),
    ];
    for c in chosen.into_iter().flatten() {
        f.insert(
            c.role.name().to_owned(),
            c.kind.frame_note(c.role).to_owned(),
        );
    }
    if roles.attitude.is_none() && r.imu_orientation_samples > 0 {
        f.insert("attitude".into(), IMU_ORIENTATION_NOTE.into());
    } else if roles.attitude.is_none() {
        let platform = match opts.platform {
            super::Platform::Ned => {
                "none: the IMU's own orientation, else a level platform aligned with NED"
            }
            super::Platform::Track => {
                "none: the IMU's own orientation, else a level platform along the ground track"
            }
        };
        f.insert("attitude".into(), platform.into());
    }
    f
}

fn physics_warnings(
    opts: &ReplayOptions,
    r: &EngineResult,
    est: &AlignmentEstimate,
) -> Vec<String> {
    let mut w = Vec::new();
    if r.imu_orientation_samples > 0 {
        w.push(format!(
            "{} of {} samples take their attitude from the IMU's own orientation: tilt misalignment and horizontal bias estimated against an AHRS that levels itself with the same accelerometers are not independent of them",
            r.imu_orientation_samples, r.imu_compensated
        ));
    }
    if let Verdict::Poor(why) = mounting::check(&opts.mounting, &r.mounting_fit, r.sensor_axes) {
        w.push(why);
    }
    if let Some(m) = scale_mismatch(r)
        && m.abs() > 0.02
    {
        w.push(format!(
            "measured |f| differs from the expected specific force by {:+.1} %: wrong units or scale?",
            100.0 * m
        ));
    }
    let [tilt_x, tilt_y, yaw] = est.misalignment.observable;
    if opts.states.misalignment && !yaw {
        w.push("yaw misalignment (about the sensor z axis) is not observable: the log has no horizontal specific force (turns, accelerations); it is held at 0".into());
    }
    let tilt_blind = opts.states.misalignment && (!tilt_x || !tilt_y);
    if tilt_blind {
        w.push("tilt misalignment and horizontal bias cannot be separated: the attitude barely changes in this log".into());
    }
    w
}

/// `identity`, or the source and angles of a mounting (with their 1-sigma when fitted).
pub(crate) fn mounting_text(m: &MountingReport) -> String {
    if m.source == MountingSource::Identity.name() {
        return m.source.to_owned();
    }
    let three = |v: [f64; 3]| v.map(|x| mounting::degrees_text(x, 2)).join(",");
    let sigma = m
        .sigma_deg
        .map_or_else(String::new, |s| format!(" ±{}", three(s)));
    let source = match &m.chain {
        Some(chain) => format!("{} {}", m.source, chain.join(" → ")),
        None => m.source.to_owned(),
    };
    format!(
        "{source}: {}°{sigma} (--mounting; ROS {})",
        three(m.roll_pitch_yaw_deg),
        three(m.ros_roll_pitch_yaw_deg)
    )
}
