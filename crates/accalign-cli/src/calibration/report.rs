//! The report of `accalign calibrate` (stdout): a readable text, or JSON with `--format json`.

use std::fmt::Write as _;

use serde::Serialize;

use super::file::CalibrationFile;
use super::leveling::Leveling;
use super::poses::Pose;
use super::session::Session;
use super::two_position::AxisTwoPosition;
use crate::readers::SensorAxes;
use crate::statics::StaticConfig;
use crate::units::{MGAL_MPS2, STANDARD_GRAVITY_MPS2};

/// The input.
#[derive(Clone, Debug, Serialize)]
pub struct InputReport {
    /// Path as given.
    pub path: String,
    /// File format.
    pub format: String,
    /// Axes of the input's vectors (results are in FRD, and also given in these).
    pub sensor_axes: SensorAxes,
    /// IMU topic (MCAP).
    pub imu_topic: Option<String>,
    /// IMU samples read.
    pub imu_samples: u64,
    /// IMU samples skipped (non-finite values).
    pub skipped_samples: u64,
}

/// The place and gravity used.
#[derive(Clone, Debug, Serialize)]
pub struct PlaceReport {
    /// Latitude (deg), longitude (deg), height (m); null when only `--gravity` was given.
    pub position_deg_deg_m: Option<[f64; 3]>,
    /// Where the position came from.
    pub position_source: Option<String>,
    /// Gravity the poses are compared with (m/s²).
    pub gravity_mps2: f64,
    /// Where it came from (WGS-84 normal gravity at the position, or `--gravity`).
    pub gravity_source: String,
}

/// The static detector.
#[derive(Clone, Debug, Serialize)]
pub struct StaticsReport {
    /// Window length (s).
    pub window_s: f64,
    /// Shortest static interval kept (s).
    pub min_static_s: f64,
    /// Noise floor: low quantile of the window std of |f| (m/s²).
    pub accel_noise_floor_mps2: f64,
    /// Threshold on the window std of |f| (m/s²): factor × floor, capped.
    pub accel_threshold_mps2: f64,
    /// Noise floor of the window RMS of |ω| (rad/s).
    pub gyro_floor_radps: f64,
    /// Threshold on the window RMS of |ω| (rad/s).
    pub gyro_threshold_radps: f64,
    /// Threshold = this × floor.
    pub noise_factor: f64,
    /// Speed limit (m/s) when a velocity channel was used.
    pub speed_limit_mps: Option<f64>,
    /// Windows examined and found quiet.
    pub windows: usize,
    /// Quiet windows.
    pub quiet_windows: usize,
    /// Static intervals found.
    pub intervals: usize,
}

/// One pose.
#[derive(Clone, Debug, Serialize)]
pub struct PoseReport {
    /// 0-based index.
    pub index: usize,
    /// Start of its first interval (s from the start of the log's clock).
    pub start_s: f64,
    /// Total static time (s).
    pub duration_s: f64,
    /// Static intervals merged.
    pub intervals: usize,
    /// Samples.
    pub samples: u64,
    /// Mean specific force, body FRD (m/s²).
    pub mean_f_frd_mps2: [f64; 3],
    /// Mean specific force in the input's axes (m/s²).
    pub mean_f_sensor_axes_mps2: [f64; 3],
    /// Per-axis sample std (m/s²).
    pub f_std_mps2: [f64; 3],
}

impl PoseReport {
    /// From a pose, with the input's axes.
    pub fn new(index: usize, p: &Pose, axes: SensorAxes) -> Self {
        Self {
            index,
            start_s: p.stats.start_ns as f64 * 1e-9,
            duration_s: p.duration_s,
            intervals: p.intervals,
            samples: p.stats.samples,
            mean_f_frd_mps2: p.mean_f_mps2().to_array(),
            mean_f_sensor_axes_mps2: axes.from_frd(&p.mean_f_mps2()),
            f_std_mps2: p.stats.f_std_mps2,
        }
    }
}

/// Two-position calibrations.
#[derive(Clone, Debug, Serialize)]
pub struct TwoPositionReport {
    /// Largest angle (deg) of a pose from an axis to count as "axis up/down".
    pub tolerance_deg: f64,
    /// The axes calibrated.
    pub axes: Vec<AxisTwoPosition>,
    /// The FRD axes not seen both up and down.
    pub missing: Vec<&'static str>,
}

/// Outcome of the multi-position calibration.
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum MultiPositionReport {
    /// Fitted.
    Done {
        /// The calibration (as written with `-o`).
        calibration: Box<CalibrationFile>,
    },
    /// Refused or failed: why, and what is missing.
    Refused {
        /// The reason.
        reason: String,
    },
    /// Not attempted (`--level-only`).
    Skipped,
}

/// The whole report.
#[derive(Clone, Debug, Serialize)]
pub struct CalibrateReport {
    /// Tool version.
    pub accalign_version: &'static str,
    /// The input.
    pub input: InputReport,
    /// Place and gravity.
    pub place: PlaceReport,
    /// The static detector.
    pub statics: StaticsReport,
    /// Merge angle of the poses (deg).
    pub pose_merge_deg: f64,
    /// The poses.
    pub poses: Vec<PoseReport>,
    /// Leveling of each pose.
    pub leveling: Vec<Leveling>,
    /// Two-position calibrations.
    pub two_position: TwoPositionReport,
    /// Multi-position calibration.
    pub multi_position: MultiPositionReport,
    /// The calibration file written, if any.
    pub output: Option<String>,
    /// Everything worth a second look.
    pub warnings: Vec<String>,
}

impl InputReport {
    /// From a session.
    pub fn new(s: &Session) -> Self {
        Self {
            path: s.path.display().to_string(),
            format: format!("{:?}", s.format).to_lowercase(),
            sensor_axes: s.sensor_axes,
            imu_topic: s.imu_topic.clone(),
            imu_samples: s.imu_samples,
            skipped_samples: s.skipped_samples,
        }
    }
}

impl StaticsReport {
    /// From a session and the detector settings.
    pub fn new(s: &Session, cfg: &StaticConfig) -> Self {
        let r = &s.statics;
        Self {
            window_s: cfg.window_s,
            min_static_s: cfg.min_duration_s,
            accel_noise_floor_mps2: r.accel_noise_mps2,
            accel_threshold_mps2: r.accel_threshold_mps2,
            gyro_floor_radps: r.gyro_floor_radps,
            gyro_threshold_radps: r.gyro_threshold_radps,
            noise_factor: cfg.noise_factor,
            speed_limit_mps: r.speed_limit_mps,
            windows: r.windows,
            quiet_windows: r.quiet_windows,
            intervals: r.intervals.len(),
        }
    }
}

/// `v ± s` with `digits` decimals after scaling both by `k`.
fn pm(v: f64, s: f64, k: f64, digits: usize) -> String {
    format!("{:+.*} ± {:.*}", digits, v * k, digits, s * k)
}

fn vec3(v: &[f64; 3], digits: usize) -> String {
    format!(
        "({:+.*}, {:+.*}, {:+.*})",
        digits, v[0], digits, v[1], digits, v[2]
    )
}

/// The readable report.
pub fn render_text(r: &CalibrateReport) -> String {
    let mut t = String::new();
    header(&mut t, r);
    statics(&mut t, &r.statics);
    poses(&mut t, r);
    two_position(&mut t, &r.two_position);
    multi_position(&mut t, &r.multi_position);
    if let Some(o) = &r.output {
        let _ = writeln!(t, "\nwrote {o}");
    }
    for w in &r.warnings {
        let _ = writeln!(t, "warning: {w}");
    }
    t
}

fn header(t: &mut String, r: &CalibrateReport) {
    let i = &r.input;
    let _ = writeln!(
        t,
        "accalign calibrate: {} ({}, axes {} → body FRD)",
        i.path,
        i.format,
        i.sensor_axes.name()
    );
    if let Some(topic) = &i.imu_topic {
        let _ = writeln!(t, "  IMU channel {topic}");
    }
    let _ = writeln!(
        t,
        "  {} IMU samples ({} skipped)",
        i.imu_samples, i.skipped_samples
    );
    let p = &r.place;
    if let (Some([lat, lon, h]), Some(src)) = (p.position_deg_deg_m, &p.position_source) {
        let _ = writeln!(t, "  place {lat:.6}°, {lon:.6}°, {h:.1} m, from {src}");
    }
    let _ = writeln!(
        t,
        "  gravity γ = {:.7} m/s² ({})",
        p.gravity_mps2, p.gravity_source
    );
}

fn statics(t: &mut String, s: &StaticsReport) {
    let _ = writeln!(
        t,
        "\nStatic detector: {} s windows; |f| std noise floor {:.3e} m/s² → threshold {:.3e} m/s²; |ω| rms floor {:.3e} rad/s → threshold {:.3e} rad/s ({} × floor, capped); {} of {} windows quiet; {} static intervals ≥ {} s",
        s.window_s,
        s.accel_noise_floor_mps2,
        s.accel_threshold_mps2,
        s.gyro_floor_radps,
        s.gyro_threshold_radps,
        s.noise_factor,
        s.quiet_windows,
        s.windows,
        s.intervals,
        s.min_static_s
    );
}

fn poses(t: &mut String, r: &CalibrateReport) {
    let _ = writeln!(
        t,
        "\nPoses ({} distinct, intervals within {:.2}° merged) and leveling:",
        r.poses.len(),
        r.pose_merge_deg
    );
    let _ = writeln!(
        t,
        "  {:>3} {:>9} {:>4}  {:<36} {:>20} {:>10} {:>9} {:>9} {:>10}",
        "#",
        "static s",
        "ivs",
        "mean f, body FRD (m/s²)",
        "|f| − γ (mGal)",
        "tilt (°)",
        "roll (°)",
        "pitch (°)",
        "|ω| (°/h)"
    );
    for (p, l) in r.poses.iter().zip(&r.leveling) {
        let _ = writeln!(
            t,
            "  {:>3} {:>9.1} {:>4}  {:<36} {:>20} {:>10.4} {:>9.3} {:>9.3} {:>10.2}",
            p.index,
            p.duration_s,
            p.intervals,
            vec3(&p.mean_f_frd_mps2, 5),
            pm(l.f_minus_gamma_mgal, l.f_minus_gamma_sigma_mgal, 1.0, 1),
            l.tilt_from_body_up_deg,
            l.roll_deg,
            l.pitch_deg,
            l.omega_norm_deg_per_h
        );
    }
    if let Some(l) = r.leveling.first() {
        let _ = writeln!(
            t,
            "  tilt = angle of the apparent vertical from the body up axis; |ω| against the Earth rate {:.2} °/h; σ of |f| assumes white noise",
            l.earth_rate_deg_per_h
        );
    }
}

fn two_position(t: &mut String, r: &TwoPositionReport) {
    let _ = writeln!(
        t,
        "\nTwo-position calibration (theory §2; poses within {:.2}° of an axis up and down):",
        r.tolerance_deg
    );
    for a in &r.axes {
        let _ = writeln!(
            t,
            "  axis {}: a0 = {} mg, a1 − 1 = {} ppm (poses {} up, {} down; {:.2}°/{:.2}° off axis, a1 bias ≤ {:.1} ppm)",
            a.axis,
            pm(a.a0_mps2, a.a0_sigma_mps2, 1e3 / STANDARD_GRAVITY_MPS2, 4),
            pm(a.scale_error, a.a1_sigma, 1e6, 1),
            a.up_pose,
            a.down_pose,
            a.up_off_axis_deg,
            a.down_off_axis_deg,
            a.a1_orientation_bias * 1e6
        );
    }
    if !r.missing.is_empty() {
        let _ = writeln!(
            t,
            "  not possible for axis {}: not seen both up and down",
            r.missing.join(", ")
        );
    }
}

fn multi_position(t: &mut String, m: &MultiPositionReport) {
    let _ = writeln!(t, "\nMulti-position calibration (conventions §3):");
    match m {
        MultiPositionReport::Skipped => {
            let _ = writeln!(t, "  not attempted (--level-only)");
        }
        MultiPositionReport::Refused { reason } => {
            let _ = writeln!(t, "  REFUSED: {reason}");
        }
        MultiPositionReport::Done { calibration } => calibration_text(t, calibration),
    }
}

fn calibration_text(t: &mut String, c: &CalibrationFile) {
    let _ = writeln!(
        t,
        "  model: f_true = (I + E)^-1 (f_raw − b), body FRD; off-diagonal {}",
        c.off_diagonal
    );
    for (i, axis) in ["x", "y", "z"].iter().enumerate() {
        let _ = writeln!(
            t,
            "  b_{axis} = {} mGal ({} m/s²)   s_{axis} = {} ppm",
            pm(c.bias_mps2[i], c.bias_sigma_mps2[i], 1.0 / MGAL_MPS2, 1),
            pm(c.bias_mps2[i], c.bias_sigma_mps2[i], 1.0, 6),
            pm(c.scale_error[i], c.scale_error_sigma[i], 1e6, 2)
        );
    }
    for (name, v) in &c.off_diagonal_rad {
        let s = c
            .off_diagonal_sigma_rad
            .get(name)
            .copied()
            .unwrap_or(f64::NAN);
        let _ = writeln!(
            t,
            "  {name} = {} µrad ({} arcsec)",
            pm(*v, s, 1e6, 2),
            pm(*v, s, 648_000.0 / std::f64::consts::PI, 3)
        );
    }
    let f = &c.fit;
    let _ = writeln!(
        t,
        "  fit: {} poses, residual rms {:.3} mGal, χ²/dof {}, σ scale {:.2}, {} iterations{}, condition number {:.2}, direction scatter eigenvalues {}, |mean direction| {:.3}",
        f.poses,
        f.residual_rms_mgal,
        f.chi2_per_dof
            .map_or("n/a (9 poses)".to_owned(), |v| format!("{v:.2}")),
        f.sigma_scale,
        f.iterations,
        if f.converged { "" } else { " (NOT converged)" },
        f.condition_number,
        vec3(&f.scatter_eigenvalues, 3),
        f.mean_direction_norm
    );
    for b in &f.active_bounds {
        let _ = writeln!(t, "  bound active: {b}");
    }
}
