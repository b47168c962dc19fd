//! `accalign gravity`: the free-air gravity disturbance along the track (theory §15), for
//! airborne and marine gravimetry.
//!
//! A replay of the log gives, per IMU sample, the navigation state, the motion term
//! `D = ḧ − E` and the IMU's upward specific force. The measurement is a scalar gravimeter
//! channel when the log has one, else the IMU's vertical channel. Then:
//!
//! | step | module |
//! | --- | --- |
//! | the lag of the measurement against the navigation data | [`lag`] |
//! | ties at rest: offset and linear drift | [`ties`] |
//! | epochs, the filter on every term, `δg = f_up − D − γ`, its 1-sigma | [`profile`], [`filter`], [`noise`] |
//! | lines and crossovers of a campaign | [`crossover`] |
//! | the CSV, the summary and the `/accalign/gravity` channel | [`output`] |

pub mod crossover;
pub mod filter;
pub mod lag;
pub mod noise;
pub mod output;
pub mod profile;
pub mod series;
pub mod ties;

use accalign_core::WGS84;
use accalign_core::gravity::normal_gravity_any_height_mps2;
use accalign_core::motion::radii_at_height_m;

use crate::error::{Error, Result};
use crate::input::{Input, InputOptions, Roles};
use crate::replay::{ReplayOptions, replay};
use crate::simulate::field::GravimeterUnits;

use filter::Filter;
use lag::{Lag, Series};
use profile::{Columns, NoiseModel, Samples};
use series::{GravitySink, ImuSeries, Source};
use ties::{Drift, TieData, TieSpec};

/// Default epoch rate of the profile (Hz).
pub const DEFAULT_RATE_HZ: f64 = 1.0;
/// Default search range of the lag (s).
pub const DEFAULT_MAX_LAG_S: f64 = 2.0;

/// Everything `accalign gravity` needs for one log.
#[derive(Clone, Debug)]
pub struct GravityOptions {
    /// The replay (input, position, mounting, …); the input channels are always read whole
    /// and the gyros are not used (the profile needs the compensation, not the estimate).
    pub replay: ReplayOptions,
    /// The gravimeter's topic; none: the one channel of a gravimeter schema, else the IMU.
    pub gravimeter_topic: Option<String>,
    /// Units of the gravimeter's values.
    pub gravimeter_units: GravimeterUnits,
    /// The low-pass applied to every term.
    pub filter: Filter,
    /// Epoch rate of the profile (Hz).
    pub rate_hz: f64,
    /// The lag, when known (s); none: estimated within ±`max_lag_s`.
    pub lag_s: Option<f64>,
    /// Search range of the lag (s); 0: no lag.
    pub max_lag_s: f64,
    /// Sensor position from the navigation point (GNSS antenna), IMU message axes (m).
    pub lever_arm_m: [f64; 3],
    /// Ties given (those naming another log are skipped); none: the intervals at rest found in
    /// the log.
    pub ties: Vec<TieSpec>,
    /// Largest drift accepted (mGal/h).
    pub max_drift_mgal_per_h: f64,
    /// Navigation velocity noise per epoch (m/s); none: estimated from the log.
    pub nav_sigma_mps: Option<f64>,
}

impl GravityOptions {
    /// Defaults for `replay`: auto-detected gravimeter in mGal, the default filter, 1 Hz
    /// epochs, the lag searched within ±2 s, ties found at rest.
    pub fn new(replay: ReplayOptions) -> Self {
        Self {
            replay,
            gravimeter_topic: None,
            gravimeter_units: GravimeterUnits::Mgal,
            filter: Filter::default(),
            rate_hz: DEFAULT_RATE_HZ,
            lag_s: None,
            max_lag_s: DEFAULT_MAX_LAG_S,
            lever_arm_m: [0.0; 3],
            ties: Vec::new(),
            max_drift_mgal_per_h: ties::DEFAULT_MAX_DRIFT_MGAL_PER_H,
            nav_sigma_mps: None,
        }
    }
}

/// How the lag was found.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "source")]
pub enum LagSource {
    /// Estimated by cross-correlation.
    Estimated(LagReport),
    /// Given with `--lag`.
    Given {
        /// The lag (s).
        lag_s: f64,
    },
    /// None (`--max-lag 0`).
    None,
}

/// The estimated lag as reported.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct LagReport {
    /// The lag (s).
    pub lag_s: f64,
    /// Its 1-sigma (s).
    pub sigma_s: f64,
    /// Fitted gain.
    pub gain: f64,
    /// Correlation at the lag.
    pub correlation: f64,
    /// Search range (s).
    pub max_lag_s: f64,
}

impl LagSource {
    /// The lag applied (s).
    pub fn lag_s(&self) -> f64 {
        match *self {
            Self::Estimated(r) => r.lag_s,
            Self::Given { lag_s } => lag_s,
            Self::None => 0.0,
        }
    }
}

/// The profile of one log and how it was made.
#[derive(Clone, Debug)]
pub struct Gravity {
    /// The log.
    pub input: String,
    /// `frame_id` of the IMU messages (the profile's frame).
    pub frame_id: String,
    /// Stamp of the log's first message (ns since the Unix epoch): the profile's time origin.
    pub t0_ns: u64,
    /// What was measured.
    pub measurement: Source,
    /// The filter.
    pub filter: Filter,
    /// Its reach to either side (s).
    pub filter_half_span_s: f64,
    /// Epoch rate (Hz).
    pub rate_hz: f64,
    /// The lag.
    pub lag: LagSource,
    /// Ties and drift.
    pub drift: Drift,
    /// The noise the prediction propagates.
    pub noise: NoiseModel,
    /// Lever arm used (m, IMU message axes).
    pub lever_arm_m: [f64; 3],
    /// The epochs.
    pub profile: Columns,
    /// Warnings for the user.
    pub warnings: Vec<String>,
}

/// Profiles one log. Errors (conventions §6): the replay's own; no vertical channel (3); a
/// gravimeter channel without readings (3); a filter longer than the log (2); ties that
/// disagree or a lag that cannot be found (65).
pub fn run(opts: &GravityOptions) -> Result<Gravity> {
    let mut ro = opts.replay.clone();
    ro.copy_input = true;
    // The profile uses the compensation, not the alignment estimate: no transfer alignment.
    ro.gyros = false;
    let path = ro.input.display().to_string();
    let source = vertical_channel(opts)?;
    let mut sink = GravitySink::new(source, opts.lever_arm_m);
    let summary = replay(&ro, &mut sink)?;
    sink.gravimeter.sort_by_time();
    let in_log = |e: String| Error::data(format!("{path}: {e}"));
    let mut warnings = Vec::new();
    let imu = &sink.imu;
    if imu.t_s.len() < 2 {
        return Err(Error::data(format!(
            "{path}: {} IMU sample(s) compensated: too few for a profile",
            imu.t_s.len()
        )));
    }
    let d_sensor = sensor_d(imu);
    let (mt, mv) = match &sink.source {
        Source::Imu => (imu.t_s.as_slice(), imu.f_up_imu_mps2.as_slice()),
        Source::Gravimeter { topic, .. } => {
            if sink.gravimeter.t_s.len() < 20 {
                return Err(Error::channel(format!(
                    "{path}: the gravimeter channel {topic} has {} usable readings ({} rejected): at least 20 are needed",
                    sink.gravimeter.t_s.len(),
                    sink.rejected_readings
                )));
            }
            (
                sink.gravimeter.t_s.as_slice(),
                sink.gravimeter.value_mps2.as_slice(),
            )
        }
    };
    let lag = find_lag(
        opts,
        Series { t_s: mt, x: mv },
        Series {
            t_s: &imu.t_s,
            x: &d_sensor,
        },
    )
    .map_err(in_log)?;
    check_gain(&lag, &sink.source).map_err(in_log)?;
    let shift = lag.lag_s();
    let measured: Vec<f64> = imu
        .t_s
        .iter()
        .map(|&t| value_at(mt, mv, t + shift))
        .collect();
    let noise = noise_model(opts, &sink, mt, mv);
    if opts.nav_sigma_mps.is_some() && noise.derivative_of == "position" {
        warnings.push("--nav-sigma sets the velocity noise, but the log has no velocity channel: the 1-sigma uses the fixes' noise, estimated from the log".to_owned());
    }
    let speed: Vec<f64> = imu.v_ne_mps.iter().map(|v| v[0].hypot(v[1])).collect();
    let given: Vec<TieSpec> = opts
        .ties
        .iter()
        .filter(|t| t.applies_to(&ro.input))
        .cloned()
        .collect();
    let specs = if given.is_empty() {
        let found = ties::find_rest(&imu.t_s, &speed);
        if found.is_empty() {
            warnings.push("no tie: no --tie given and no interval at rest found; the profile's level carries the measurement's unknown offset".to_owned());
        }
        found
    } else {
        given
    };
    let gamma_sensor = sensor_gamma(imu);
    let drift = ties::fit(
        &specs,
        &TieData {
            t_s: &imu.t_s,
            measurement_mps2: &measured,
            gamma_mps2: &gamma_sensor,
        },
        noise.measurement_sigma_mps2,
        noise.measurement_interval_s,
        opts.max_drift_mgal_per_h,
    )
    .map_err(in_log)?;
    if drift.ties.iter().any(|t| t.source == "normal gravity") {
        warnings.push("ties found at rest, taken at normal gravity: the profile's level is relative to the station's own disturbance (give --tie START,END,GRAVITY_mGal for absolute values)".to_owned());
    }
    let duration = imu.t_s.last().copied().unwrap_or(0.0) - imu.t_s.first().copied().unwrap_or(0.0);
    opts.filter
        .check(opts.rate_hz, duration)
        .map_err(|e| Error::usage(format!("{path}: --filter: {e}")))?;
    let h_sensor: Vec<f64> = imu
        .h_m
        .iter()
        .zip(&imu.lever_up_m)
        .map(|(h, l)| h + l)
        .collect();
    let samples = Samples {
        t_s: &imu.t_s,
        lat_rad: &imu.lat_rad,
        lon_rad: &imu.lon_rad,
        h_m: &h_sensor,
        v_ne_mps: &imu.v_ne_mps,
        measurement_mps2: &measured,
        d_mps2: &d_sensor,
        eotvos_mps2: &imu.eotvos_mps2,
        gamma_mps2: &gamma_sensor,
    };
    let profile = profile::build(&samples, &drift, &opts.filter, opts.rate_hz, &noise);
    Ok(Gravity {
        input: path,
        frame_id: summary.input.imu_frame_id.unwrap_or_default(),
        t0_ns: sink.t0_ns(),
        measurement: sink.source.clone(),
        filter: opts.filter,
        filter_half_span_s: opts.filter.half_span_s(opts.rate_hz),
        rate_hz: opts.rate_hz,
        lag,
        drift,
        noise,
        lever_arm_m: opts.lever_arm_m,
        profile,
        warnings,
    })
}

/// The profiles of a campaign's logs and the crossovers of their lines (theory §15.8). Lines
/// are named after their log's file stem (its path where two logs share a stem). Errors: a
/// tie naming no log of the campaign (2), a profile's own errors, lines that do not cross (65).
pub fn crossovers(jobs: &[GravityOptions]) -> Result<(Vec<Gravity>, crossover::Network)> {
    let paths: Vec<&std::path::Path> = jobs.iter().map(|j| j.replay.input.as_path()).collect();
    for job in jobs {
        check_tie_logs(&job.ties, &paths)?;
    }
    let names = crossover::log_names(&paths);
    let mut profiles = Vec::with_capacity(jobs.len());
    let mut lines = Vec::new();
    for (i, job) in jobs.iter().enumerate() {
        let g = run(job)?;
        lines.extend(crossover::lines(&g.profile, i, &names[i]));
        profiles.push(g);
    }
    let columns: Vec<&Columns> = profiles.iter().map(|g| &g.profile).collect();
    let net = crossover::network(&columns, lines);
    if net.crossings.is_empty() {
        return Err(Error::data(format!(
            "the {} lines of {} log(s) do not cross (at heights within {} m): no crossover to compare",
            net.lines.len(),
            jobs.len(),
            crossover::MAX_CROSSING_HEIGHT_DIFFERENCE_M
        )));
    }
    Ok((profiles, net))
}

/// Refuses (2) a tie whose `LOG=` names none of `logs`.
pub fn check_tie_logs(ties: &[TieSpec], logs: &[&std::path::Path]) -> Result<()> {
    match ties
        .iter()
        .find(|t| t.log.is_some() && !logs.iter().any(|l| t.applies_to(l)))
    {
        Some(t) => Err(Error::usage(format!(
            "--tie {}=…: no log of this run is named {0} (give its file name or stem)",
            t.log.as_deref().unwrap_or_default()
        ))),
        None => Ok(()),
    }
}

/// Gain of the lag fit outside which the measurement is taken to be in other units.
pub const GAIN_LIMITS: (f64, f64) = (0.5, 2.0);

/// Refuses a measurement whose fast part is not the navigation's vertical acceleration at
/// about one to one: a gravimeter in other units than `--gravimeter-units` says.
fn check_gain(lag: &LagSource, source: &Source) -> std::result::Result<(), String> {
    let LagSource::Estimated(r) = lag else {
        return Ok(());
    };
    if (GAIN_LIMITS.0..=GAIN_LIMITS.1).contains(&r.gain) {
        return Ok(());
    }
    let hint = match source {
        Source::Gravimeter { units, .. } => format!(
            "its units are not {} (check --gravimeter-units)",
            accalign_core::names::Named::name(*units)
        ),
        Source::Imu => "the IMU's vertical channel is not in m/s²".to_owned(),
    };
    Err(format!(
        "the measurement follows the navigation's vertical acceleration {:.3e} times over: {hint}",
        r.gain
    ))
}

/// The measurement of the log: its gravimeter channel, else the IMU's vertical channel, which
/// needs an attitude (3 without either).
fn vertical_channel(opts: &GravityOptions) -> Result<Source> {
    let input = Input::open(&opts.replay.input, InputOptions::default())?;
    let info = input.info();
    let source = series::choose(
        info,
        opts.gravimeter_topic.as_deref(),
        opts.gravimeter_units,
    )?;
    if source == Source::Imu
        && Roles::detect(info, &opts.replay.overrides)?
            .attitude
            .is_none()
    {
        return Err(Error::channel(format!(
            "{}: no vertical channel: the log has no gravimeter channel ({} or {}) and no attitude to turn the IMU's specific force to the vertical; name the gravimeter with --gravimeter-topic",
            opts.replay.input.display(),
            series::FLOAT64_SCHEMA,
            series::GRAVIMETER_SCHEMA
        )));
    }
    Ok(source)
}

/// D of the sensor: the navigation point's D plus the lever arm's vertical acceleration
/// `d²(−(C_b^n r)_D)/dt²` (central differences on the IMU grid).
fn sensor_d(imu: &ImuSeries) -> Vec<f64> {
    let (t, l) = (&imu.t_s, &imu.lever_up_m);
    let n = t.len();
    (0..n)
        .map(|i| {
            let lever = if i == 0 || i + 1 >= n {
                0.0
            } else {
                let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
                2.0 * ((l[i + 1] - l[i]) / h1 - (l[i] - l[i - 1]) / h0) / (h0 + h1)
            };
            imu.d_mps2[i] + lever
        })
        .collect()
}

/// γ at the sensor: the replay's γ at the navigation point moved by the lever arm's height,
/// `γ(φ, h + l) − γ(φ, h)` of the closed form.
fn sensor_gamma(imu: &ImuSeries) -> Vec<f64> {
    (0..imu.t_s.len())
        .map(|i| {
            let (lat, h, l) = (imu.lat_rad[i], imu.h_m[i], imu.lever_up_m[i]);
            if l == 0.0 {
                return imu.gamma_mps2[i];
            }
            imu.gamma_mps2[i] + normal_gravity_any_height_mps2(&WGS84, lat, h + l)
                - normal_gravity_any_height_mps2(&WGS84, lat, h)
        })
        .collect()
}

/// `x` at `at` by linear interpolation of `(t, x)`; NaN outside the span.
fn value_at(t: &[f64], x: &[f64], at: f64) -> f64 {
    let (Some(&first), Some(&last)) = (t.first(), t.last()) else {
        return f64::NAN;
    };
    if t.len() < 2 || !(first..=last).contains(&at) {
        return f64::NAN;
    }
    let j = t.partition_point(|&v| v < at).clamp(1, t.len() - 1);
    let w = (at - t[j - 1]) / (t[j] - t[j - 1]);
    x[j - 1] + w * (x[j] - x[j - 1])
}

fn find_lag(
    opts: &GravityOptions,
    m: Series<'_>,
    nav: Series<'_>,
) -> std::result::Result<LagSource, String> {
    if let Some(lag_s) = opts.lag_s {
        return Ok(LagSource::Given { lag_s });
    }
    if opts.max_lag_s <= 0.0 {
        return Ok(LagSource::None);
    }
    let Lag {
        lag_s,
        sigma_s,
        gain,
        correlation,
        ..
    } = lag::estimate(m, nav, opts.max_lag_s)?;
    Ok(LagSource::Estimated(LagReport {
        lag_s,
        sigma_s,
        gain,
        correlation,
        max_lag_s: opts.max_lag_s,
    }))
}

/// The white noises of the measurement and of the navigation data the replay differentiates
/// (its velocity channel, else its fixes), from their own series (or `--nav-sigma`).
fn noise_model(opts: &GravityOptions, sink: &GravitySink, mt: &[f64], mv: &[f64]) -> NoiseModel {
    let sigma3 = |series: &[(f64, [f64; 3])], scale: [f64; 3]| {
        [0, 1, 2].map(|k| {
            let x: Vec<f64> = series.iter().map(|(_, v)| v[k] * scale[k]).collect();
            noise::white_sigma(&x).unwrap_or(0.0)
        })
    };
    let times = |series: &[(f64, [f64; 3])]| {
        let t: Vec<f64> = series.iter().map(|(t, _)| *t).collect();
        noise::median_interval_s(&t).unwrap_or(0.0)
    };
    let (v, p) = (&sink.nav_velocity, &sink.nav_position);
    let from_velocity = !v.is_empty();
    // Positions in metres north, east and down through the radii at the first fix.
    let metres = p.first().map_or([0.0; 3], |(_, [lat, _, h])| {
        let (m, n) = radii_at_height_m(&WGS84, *lat, *h);
        [m, n * lat.cos(), -1.0]
    });
    let (velocity_sigma_mps, navigation_source) = match opts.nav_sigma_mps {
        Some(s) if from_velocity => ([s; 3], "given"),
        _ => (sigma3(v, [1.0; 3]), "estimated"),
    };
    NoiseModel {
        measurement_sigma_mps2: noise::white_sigma(mv).unwrap_or(0.0),
        measurement_interval_s: noise::median_interval_s(mt).unwrap_or(0.0),
        derivative_of: if from_velocity {
            "velocity"
        } else {
            "position"
        },
        velocity_sigma_mps,
        position_sigma_m: sigma3(p, metres),
        navigation_interval_s: if from_velocity { times(v) } else { times(p) },
        navigation_source,
    }
}

/// The disturbance's statistics over the epochs away from the edges (mGal): mean, RMS of the
/// predicted 1-sigma.
pub fn interior_stats(c: &Columns) -> (f64, f64, usize) {
    let idx: Vec<usize> = (0..c.t_s.len()).filter(|&i| !c.edge[i]).collect();
    let n = idx.len().max(1) as f64;
    let mean = idx.iter().map(|&i| c.disturbance_mgal[i]).sum::<f64>() / n;
    let sigma = (idx.iter().map(|&i| c.sigma_mgal[i].powi(2)).sum::<f64>() / n).sqrt();
    (mean, sigma, idx.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_swinging_lever_arm_adds_its_vertical_acceleration_to_d() {
        // The sensor 2 m from the antenna, its height swinging as 0.3 sin(ω t): D gains
        // −0.3 ω² sin(ω t).
        let w = 2.0 * std::f64::consts::PI / 8.0;
        let t: Vec<f64> = (0..4000).map(|k| f64::from(k) * 0.01).collect();
        let imu = ImuSeries {
            lever_up_m: t.iter().map(|t| 0.3 * (w * t).sin()).collect(),
            d_mps2: vec![0.01; t.len()],
            t_s: t.clone(),
            ..ImuSeries::default()
        };
        let d = sensor_d(&imu);
        for i in 1..t.len() - 1 {
            let expected = 0.01 - 0.3 * w * w * (w * t[i]).sin();
            assert!((d[i] - expected).abs() < 1e-5, "{i}: {} {expected}", d[i]);
        }
    }

    #[test]
    fn gamma_moves_with_the_sensor_height_by_the_free_air_gradient() {
        let imu = ImuSeries {
            t_s: vec![0.0],
            lat_rad: vec![0.8],
            h_m: vec![1500.0],
            gamma_mps2: vec![9.80],
            lever_up_m: vec![2.0],
            ..ImuSeries::default()
        };
        let g = sensor_gamma(&imu)[0];
        // About −0.3086 mGal per metre.
        assert!(((g - 9.80) * 1e5 / 2.0 + 0.3086).abs() < 0.002, "{g}");
    }
}
