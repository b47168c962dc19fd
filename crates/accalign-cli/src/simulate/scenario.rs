//! Scenario files of `accalign simulate`: TOML in, a checked [`Scenario`] in SI units out.
//!
//! The format is documented key by key in `data/scenarios/README.md`; in short:
//!
//! ```toml
//! name = "survey_line"            # optional, default: the file stem
//! seed = 7                        # ChaCha8 seed of every random draw (required)
//! start_time_unix_s = 1700000000  # stamp of the first sample (s since the Unix epoch)
//!
//! [start]                         # geodetic start on WGS-84, speed and attitude
//! latitude_deg = 47.0
//! longitude_deg = 8.0
//! height_m = 1500.0               # above the ellipsoid
//! speed_mps = 70.0                # horizontal ground speed
//! course_deg = 90.0               # course = heading, clockwise from north
//!
//! [rates]
//! imu_hz = 100.0
//! gnss_hz = 10.0                  # must divide imu_hz
//!
//! [accelerometer]                 # conventions §3, body FRD axes of the IMU
//! bias_mg = [2.0, -3.0, 1.0]
//! misalignment_deg = [0.2, -0.15, 0.05]
//! noise_density_ug_per_rthz = 50.0
//!
//! [[segment]]
//! type = "straight"
//! duration_s = 60.0
//! ```
//!
//! Every failure is a [`ScenarioError`]: one line naming the key (and, for TOML syntax or type
//! errors, the line and column). The command maps it to exit code 65 (malformed input data,
//! conventions §6): the scenario is an input file, not a command-line argument.

use accalign_core::frames::{Body, RollPitchYaw, Rotation, Vector};
use accalign_core::gravity::STANDARD_GRAVITY_MPS2;
use accalign_core::sensor::{NonOrthogonality, TriadErrors};
use nalgebra::Matrix3;
use serde::Deserialize;

use super::field::{FieldFile, Gravimeter, GravimeterFile, GravityField};

/// Default stamp of the first sample: 2023-11-14T22:13:20Z (s since the Unix epoch).
pub const DEFAULT_START_TIME_UNIX_S: u64 = 1_700_000_000;

/// Longest scenario accepted (s): one week.
pub const MAX_DURATION_S: f64 = 7.0 * 86_400.0;

/// Largest |latitude| reached by a trajectory (deg): the NED mechanisation is singular at the
/// poles.
pub const MAX_ABS_LATITUDE_DEG: f64 = 89.0;

/// Largest magnitude of an element of the error matrix E (dimensionless): the model of
/// conventions §3 is a small-error model.
pub const MAX_ERROR_MATRIX_ELEMENT: f64 = 0.1;

/// A scenario that cannot be used: one line, naming the key and why.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct ScenarioError(pub String);

impl ScenarioError {
    fn invalid(key: impl std::fmt::Display, value: impl std::fmt::Display, why: &str) -> Self {
        Self(format!("{key} = {value} is invalid: {why}"))
    }
}

pub(super) type Check<T> = Result<T, ScenarioError>;

// ---------------------------------------------------------------------------------------------
// The file as written (units in the key names)
// ---------------------------------------------------------------------------------------------

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: Option<String>,
    #[serde(default)]
    description: String,
    seed: u64,
    #[serde(default = "default_start_time")]
    start_time_unix_s: u64,
    start: StartFile,
    rates: RatesFile,
    #[serde(default)]
    mounting: AnglesFile,
    #[serde(default)]
    accelerometer: AccelFile,
    #[serde(default)]
    gyroscope: GyroFile,
    #[serde(default)]
    installation: InstallationFile,
    #[serde(default)]
    gnss: GnssFile,
    #[serde(default, rename = "segment")]
    segments: Vec<SegmentFile>,
    gravity_field: Option<FieldFile>,
    gravimeter: Option<GravimeterFile>,
}

fn default_start_time() -> u64 {
    DEFAULT_START_TIME_UNIX_S
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StartFile {
    latitude_deg: f64,
    longitude_deg: f64,
    height_m: f64,
    #[serde(default)]
    speed_mps: f64,
    #[serde(default)]
    course_deg: f64,
    #[serde(default)]
    roll_deg: f64,
    #[serde(default)]
    pitch_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RatesFile {
    imu_hz: f64,
    #[serde(default = "default_gnss_hz")]
    gnss_hz: f64,
    attitude_hz: Option<f64>,
    #[serde(default = "default_substeps")]
    substeps: u32,
}

fn default_gnss_hz() -> f64 {
    10.0
}

fn default_substeps() -> u32 {
    4
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct AnglesFile {
    #[serde(default)]
    roll_deg: f64,
    #[serde(default)]
    pitch_deg: f64,
    #[serde(default)]
    yaw_deg: f64,
    #[serde(default)]
    tf_static: bool,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct NonOrthogonalityFile {
    #[serde(default)]
    xy: f64,
    #[serde(default)]
    xz: f64,
    #[serde(default)]
    yz: f64,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct AccelFile {
    bias_mg: Option<[f64; 3]>,
    bias_mps2: Option<[f64; 3]>,
    scale_error_ppm: Option<[f64; 3]>,
    misalignment_deg: Option<[f64; 3]>,
    non_orthogonality_deg: Option<NonOrthogonalityFile>,
    error_matrix: Option<[[f64; 3]; 3]>,
    #[serde(default)]
    noise_density_ug_per_rthz: f64,
    #[serde(default)]
    bias_random_walk_ug_per_rts: f64,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct GyroFile {
    #[serde(default)]
    bias_deg_per_h: [f64; 3],
    #[serde(default)]
    noise_deg_per_rth: f64,
    #[serde(default)]
    scale_error_ppm: [f64; 3],
    #[serde(default)]
    bias_instability_deg_per_h: f64,
    bias_correlation_s: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct InstallationFile {
    #[serde(default)]
    lever_arm_m: [f64; 3],
    #[serde(default)]
    time_offset_ms: f64,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct GnssFile {
    #[serde(default)]
    horizontal_sigma_m: f64,
    #[serde(default)]
    vertical_sigma_m: f64,
    #[serde(default)]
    velocity_sigma_mps: f64,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
enum SegmentFile {
    Static {
        duration_s: f64,
        roll_deg: Option<f64>,
        pitch_deg: Option<f64>,
        yaw_deg: Option<f64>,
        slew_s: Option<f64>,
    },
    Straight {
        duration_s: f64,
    },
    Turn {
        heading_change_deg: f64,
        bank_deg: Option<f64>,
        duration_s: Option<f64>,
        #[serde(default = "default_true")]
        coordinated: bool,
        ramp_s: Option<f64>,
    },
    #[serde(alias = "descent")]
    Climb {
        height_change_m: f64,
        duration_s: f64,
        ramp_s: Option<f64>,
    },
    SpeedChange {
        speed_mps: f64,
        duration_s: f64,
        ramp_s: Option<f64>,
    },
    Swing {
        duration_s: f64,
        #[serde(default)]
        roll_amplitude_deg: f64,
        roll_period_s: Option<f64>,
        #[serde(default)]
        pitch_amplitude_deg: f64,
        pitch_period_s: Option<f64>,
        #[serde(default)]
        heave_amplitude_m: f64,
        heave_period_s: Option<f64>,
        #[serde(default)]
        yaw_amplitude_deg: f64,
        yaw_period_s: Option<f64>,
        ramp_s: Option<f64>,
    },
}

fn default_true() -> bool {
    true
}

// ---------------------------------------------------------------------------------------------
// The checked scenario (SI units, radians)
// ---------------------------------------------------------------------------------------------

/// A checked scenario, SI units and radians throughout.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Name (the `name` key, else the file stem).
    pub name: String,
    /// Free text.
    pub description: String,
    /// Seed of the ChaCha8 generators (IMU stream 0, GNSS stream 1).
    pub seed: u64,
    /// Stamp of the first sample (ns since the Unix epoch).
    pub start_time_ns: u64,
    /// Where and how the vehicle starts.
    pub start: Start,
    /// Output rates and integration sub-steps.
    pub rates: Rates,
    /// IMU axes relative to the vehicle body, 3-2-1 Euler angles (rad).
    pub mounting: Angles,
    /// `[mounting] tf_static`: the `ros2` log gives the mounting as a `/tf_static` transform
    /// `base_link → imu_link`, and its reference attitude is the vehicle's, not the IMU's.
    pub mounting_tf_static: bool,
    /// Accelerometer triad truth (conventions §3) and noise.
    pub accelerometer: AccelerometerTruth,
    /// Gyroscope triad truth and noise.
    pub gyroscope: GyroscopeTruth,
    /// Where the IMU sits against the reference point and how late its stamps are.
    pub installation: Installation,
    /// GNSS noise.
    pub gnss: GnssNoise,
    /// The motion, in order.
    pub segments: Vec<Segment>,
    /// The gravity disturbance along the track (`[gravity_field]`), none when absent.
    pub gravity_field: Option<GravityField>,
    /// The scalar gravimeter (`[gravimeter]`), none when absent.
    pub gravimeter: Option<Gravimeter>,
}

/// Initial state of the vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Start {
    /// Geodetic latitude φ (rad).
    pub lat_rad: f64,
    /// Longitude λ (rad), east positive.
    pub lon_rad: f64,
    /// Height above the WGS-84 ellipsoid (m).
    pub h_m: f64,
    /// Horizontal ground speed (m/s).
    pub speed_mps: f64,
    /// Course = heading (rad), clockwise from north.
    pub course_rad: f64,
    /// Roll of the vehicle body FRD relative to NED (rad), a pose offset kept while moving.
    pub roll_rad: f64,
    /// Pitch of the vehicle body (rad), a pose offset kept while moving.
    pub pitch_rad: f64,
}

/// Roll, pitch, yaw of the aerospace 3-2-1 sequence (rad).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Angles {
    /// Roll φ (rad).
    pub roll_rad: f64,
    /// Pitch θ (rad).
    pub pitch_rad: f64,
    /// Yaw ψ (rad).
    pub yaw_rad: f64,
}

impl Angles {
    /// The rotation `C = Rz(ψ) Ry(θ) Rx(φ)`; for the mounting, `C_imu^vehicle` (both FRD).
    pub fn rotation(&self) -> Rotation<Body, Body> {
        Rotation::from_roll_pitch_yaw(RollPitchYaw {
            roll_rad: self.roll_rad,
            pitch_rad: self.pitch_rad,
            yaw_rad: self.yaw_rad,
        })
    }
}

/// Output rates. GNSS and attitude epochs fall on IMU samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    /// IMU sample rate (Hz).
    pub imu_hz: f64,
    /// IMU samples per GNSS epoch (NavSatFix, TwistStamped; JSON NavState).
    pub gnss_every: u32,
    /// IMU samples per reference-attitude message (QuaternionStamped).
    pub attitude_every: u32,
    /// Integration sub-steps (RK4) per IMU sample.
    pub substeps: u32,
}

impl Rates {
    /// GNSS rate (Hz).
    pub fn gnss_hz(&self) -> f64 {
        self.imu_hz / f64::from(self.gnss_every)
    }

    /// Reference-attitude rate (Hz).
    pub fn attitude_hz(&self) -> f64 {
        self.imu_hz / f64::from(self.attitude_every)
    }
}

/// The accelerometer triad's truth: `f_meas = (I + E) f_true + b(t) + w` with
/// `b(t) = b0 + random walk` (conventions §3), in the IMU's body FRD axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AccelerometerTruth {
    /// `b0`, `E = diag(s) + [μ]× + N` (conventions §3).
    pub errors: TriadErrors,
    /// White-noise density (m/s²/√Hz): per-sample σ = density · √(imu_hz).
    pub noise_density_mps2_per_rthz: f64,
    /// Bias random walk (m/s²/√s): the bias moves by σ = value · √Δt per sample.
    pub bias_random_walk_mps2_per_rts: f64,
}

/// The gyroscope triad's truth: `ω_meas = ω_ib^b + b_g + w`, body FRD axes of the IMU.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GyroscopeTruth {
    /// Constant bias (rad/s).
    pub bias_radps: Vector<Body>,
    /// Angle random walk (rad/√s): per-sample σ = value · √(imu_hz).
    pub noise_density_rad_per_rts: f64,
    /// Scale-factor errors (dimensionless).
    pub scale_error: [f64; 3],
    /// Bias instability: steady-state σ of a first-order Gauss–Markov bias (rad/s).
    pub bias_instability_radps: f64,
    /// Correlation time of that bias (s).
    pub bias_correlation_s: f64,
}

/// The IMU's installation against the reference point of the navigation data (theory §12.1).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Installation {
    /// Position of the IMU relative to the reference point (GNSS and attitude), IMU body FRD (m).
    pub lever_arm_m: Vector<Body>,
    /// The IMU's stamps are late by this against the true time (s): `t_IMU = t_true + τ`.
    pub time_offset_s: f64,
}

/// GNSS white noise, independent per epoch and axis.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GnssNoise {
    /// Position σ along north and east (m).
    pub horizontal_sigma_m: f64,
    /// Height σ (m).
    pub vertical_sigma_m: f64,
    /// Velocity σ per ENU axis (m/s).
    pub velocity_sigma_mps: f64,
}

/// How long a turn lasts: from a coordinated bank angle, or given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TurnTiming {
    /// Plateau bank (rad, > 0); the plateau turn rate is `g tan(bank)/V`.
    Bank(f64),
    /// Total duration (s).
    Duration(f64),
}

/// A sinusoidal swing of one channel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wave {
    /// Amplitude (rad for angles, m for heave).
    pub amplitude: f64,
    /// Period (s); meaningless when the amplitude is 0.
    pub period_s: f64,
}

/// One piece of the motion (see `data/scenarios/README.md`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Segment {
    /// At rest relative to the Earth; slews to a new pose first if one is given.
    Static {
        /// Duration (s).
        duration_s: f64,
        /// Target roll, pitch, yaw (rad); `None` keeps the current one.
        roll_rad: Option<f64>,
        /// Target pitch (rad).
        pitch_rad: Option<f64>,
        /// Target yaw = heading (rad).
        yaw_rad: Option<f64>,
        /// Duration of the slew (s); `None`: min(10 s, duration/2).
        slew_s: Option<f64>,
    },
    /// Constant speed, course and height.
    Straight {
        /// Duration (s).
        duration_s: f64,
    },
    /// A change of course at constant speed and height.
    Turn {
        /// Heading change (rad), positive clockwise (to the right).
        heading_change_rad: f64,
        /// Bank-derived or given duration.
        timing: TurnTiming,
        /// Bank into the turn (roll = atan(V k̇ / g)); false: the body stays level (car, ship).
        coordinated: bool,
        /// Roll-in / roll-out time (s); `None`: 5 s (at most a third of the turn).
        ramp_s: Option<f64>,
    },
    /// A change of height at constant speed; pitch follows the flight-path angle.
    Climb {
        /// Height change (m), negative for a descent.
        height_change_m: f64,
        /// Duration (s).
        duration_s: f64,
        /// Pitch-over time (s); `None`: 5 s (at most a third of the segment).
        ramp_s: Option<f64>,
    },
    /// A change of horizontal speed at constant course and height.
    SpeedChange {
        /// Target speed (m/s), ≥ 0.
        speed_mps: f64,
        /// Duration (s).
        duration_s: f64,
        /// Jerk-limiting time (s); `None`: 5 s (at most a third of the segment).
        ramp_s: Option<f64>,
    },
    /// Roll/pitch swings and heave at constant speed and course (a ship in a swell, a
    /// calibration manoeuvre).
    Swing {
        /// Duration (s).
        duration_s: f64,
        /// Roll swing (rad).
        roll: Wave,
        /// Pitch swing (rad).
        pitch: Wave,
        /// Heave (m).
        heave: Wave,
        /// Heading swing about the course (rad).
        yaw: Wave,
        /// Fade-in/out time (s); `None`: min(longest period, duration/4).
        ramp_s: Option<f64>,
    },
}

impl Segment {
    /// The `type` key of this segment.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Static { .. } => "static",
            Self::Straight { .. } => "straight",
            Self::Turn { .. } => "turn",
            Self::Climb {
                height_change_m, ..
            } if *height_change_m < 0.0 => "descent",
            Self::Climb { .. } => "climb",
            Self::SpeedChange { .. } => "speed_change",
            Self::Swing { .. } => "swing",
        }
    }
}

impl Scenario {
    /// Parses and checks a scenario file's text. `default_name` names it when the file has no
    /// `name` key (the command passes the file stem).
    pub fn from_toml(text: &str, default_name: &str) -> Check<Self> {
        let file: ScenarioFile = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
        file.check(default_name)
    }

    /// Total duration of the segments (s). Turns timed by bank get their duration only when
    /// the trajectory is planned; this counts their plateau-free minimum, so use
    /// [`crate::simulate::trajectory::Trajectory::duration_s`] for the exact value.
    pub fn nominal_duration_s(&self) -> f64 {
        self.segments
            .iter()
            .map(|s| match *s {
                Segment::Static { duration_s, .. }
                | Segment::Straight { duration_s }
                | Segment::Climb { duration_s, .. }
                | Segment::SpeedChange { duration_s, .. }
                | Segment::Swing { duration_s, .. } => duration_s,
                Segment::Turn {
                    timing: TurnTiming::Duration(d),
                    ..
                } => d,
                Segment::Turn { .. } => 0.0,
            })
            .sum()
    }
}

/// One line from a TOML error: its message and, when known, `line L, column C`.
fn toml_error(text: &str, e: &toml::de::Error) -> ScenarioError {
    let message = e.message().trim().replace('\n', " ");
    match e.span() {
        Some(span) => {
            let before = text.get(..span.start).unwrap_or(text);
            let line = before.matches('\n').count() + 1;
            let column = before.chars().rev().take_while(|&c| c != '\n').count() + 1;
            let source = text.lines().nth(line - 1).unwrap_or_default().trim();
            if source.is_empty() || source.starts_with('#') {
                // A document-level error (e.g. a missing top-level key): no useful location.
                return ScenarioError(message);
            }
            let source: String = source.chars().take(60).collect();
            ScenarioError(format!(
                "line {line}, column {column} (`{source}`): {message}"
            ))
        }
        None => ScenarioError(message),
    }
}

// ---------------------------------------------------------------------------------------------
// Checks
// ---------------------------------------------------------------------------------------------

pub(super) fn finite(key: &str, v: f64) -> Check<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ScenarioError::invalid(key, v, "it must be finite"))
    }
}

pub(super) fn positive(key: &str, v: f64) -> Check<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(ScenarioError::invalid(key, v, "it must be finite and > 0"))
    }
}

pub(super) fn non_negative(key: &str, v: f64) -> Check<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(ScenarioError::invalid(key, v, "it must be finite and >= 0"))
    }
}

fn in_range(key: &str, v: f64, lo: f64, hi: f64) -> Check<f64> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(ScenarioError::invalid(
            key,
            v,
            &format!("it must be in [{lo}, {hi}]"),
        ))
    }
}

fn finite3(key: &str, v: [f64; 3]) -> Check<[f64; 3]> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(v)
    } else {
        Err(ScenarioError::invalid(
            key,
            format!("{v:?}"),
            "every component must be finite",
        ))
    }
}

/// `imu_hz / rate_hz` as a whole number of IMU samples.
fn divisor(key: &str, rate_hz: f64, imu_hz: f64) -> Check<u32> {
    let rate = positive(key, rate_hz)?;
    let n = (imu_hz / rate).round();
    if n >= 1.0 && n <= f64::from(u32::MAX) && ((imu_hz / n) - rate).abs() <= 1e-9 * rate {
        Ok(n as u32)
    } else {
        Err(ScenarioError::invalid(
            key,
            rate_hz,
            &format!("it must divide rates.imu_hz = {imu_hz} (e.g. imu_hz / 10)"),
        ))
    }
}

fn deg(v: f64) -> f64 {
    v.to_radians()
}

fn deg3(v: [f64; 3]) -> Vector<Body> {
    Vector::new(deg(v[0]), deg(v[1]), deg(v[2]))
}

impl ScenarioFile {
    fn check(self, default_name: &str) -> Check<Scenario> {
        let imu_hz = in_range("rates.imu_hz", self.rates.imu_hz, 1e-3, 100_000.0)?;
        let segments = self
            .segments
            .iter()
            .enumerate()
            .map(|(i, s)| {
                s.check()
                    .map_err(|e| ScenarioError(format!("segment {}: {}", i + 1, e.0)))
            })
            .collect::<Check<Vec<_>>>()?;
        if segments.is_empty() {
            return Err(ScenarioError(
                "the scenario has no [[segment]]: at least one is needed".into(),
            ));
        }
        let start = self.start.check()?;
        let gravity_field = self
            .gravity_field
            .map(|f| f.check(start.lat_rad, start.lon_rad, start.h_m))
            .transpose()?;
        let gravimeter = self
            .gravimeter
            .map(|g| {
                let every = divisor("gravimeter.rate_hz", g.rate_hz(), imu_hz)?;
                g.check(every)
            })
            .transpose()?;
        let scenario = Scenario {
            name: self.name.unwrap_or_else(|| default_name.to_owned()),
            description: self.description,
            seed: self.seed,
            start_time_ns: start_time_ns(self.start_time_unix_s)?,
            start,
            rates: Rates {
                imu_hz,
                gnss_every: divisor("rates.gnss_hz", self.rates.gnss_hz, imu_hz)?,
                attitude_every: divisor(
                    "rates.attitude_hz",
                    self.rates.attitude_hz.unwrap_or(imu_hz),
                    imu_hz,
                )?,
                substeps: substeps(self.rates.substeps)?,
            },
            mounting: self.mounting.check("mounting")?,
            mounting_tf_static: self.mounting.tf_static,
            accelerometer: self.accelerometer.check()?,
            gyroscope: self.gyroscope.check()?,
            installation: self.installation.check()?,
            gnss: self.gnss.check()?,
            segments,
            gravity_field,
            gravimeter,
        };
        if scenario.nominal_duration_s() > MAX_DURATION_S {
            return Err(ScenarioError::invalid(
                "total duration_s",
                scenario.nominal_duration_s(),
                &format!("it must be at most {MAX_DURATION_S} s (one week)"),
            ));
        }
        Ok(scenario)
    }
}

fn start_time_ns(s: u64) -> Check<u64> {
    // ROS 2 stamps carry `int32 sec`: keep a week of margin before 2038.
    let limit = i32::MAX as u64 - MAX_DURATION_S as u64;
    if s <= limit {
        Ok(s * 1_000_000_000)
    } else {
        Err(ScenarioError::invalid(
            "start_time_unix_s",
            s,
            &format!("it must be at most {limit} (ROS 2 stamps end in 2038)"),
        ))
    }
}

fn substeps(n: u32) -> Check<u32> {
    if (1..=64).contains(&n) {
        Ok(n)
    } else {
        Err(ScenarioError::invalid(
            "rates.substeps",
            n,
            "it must be in [1, 64]",
        ))
    }
}

impl StartFile {
    fn check(&self) -> Check<Start> {
        let lat = in_range(
            "start.latitude_deg",
            self.latitude_deg,
            -MAX_ABS_LATITUDE_DEG,
            MAX_ABS_LATITUDE_DEG,
        )?;
        Ok(Start {
            lat_rad: deg(lat),
            lon_rad: deg(finite("start.longitude_deg", self.longitude_deg)?),
            h_m: in_range("start.height_m", self.height_m, -500.0, 100_000.0)?,
            speed_mps: in_range("start.speed_mps", self.speed_mps, 0.0, 1000.0)?,
            course_rad: deg(finite("start.course_deg", self.course_deg)?),
            roll_rad: deg(in_range("start.roll_deg", self.roll_deg, -180.0, 180.0)?),
            pitch_rad: deg(in_range("start.pitch_deg", self.pitch_deg, -90.0, 90.0)?),
        })
    }
}

impl AnglesFile {
    fn check(&self, table: &str) -> Check<Angles> {
        Ok(Angles {
            roll_rad: deg(in_range(
                &format!("{table}.roll_deg"),
                self.roll_deg,
                -180.0,
                180.0,
            )?),
            pitch_rad: deg(in_range(
                &format!("{table}.pitch_deg"),
                self.pitch_deg,
                -90.0,
                90.0,
            )?),
            yaw_rad: deg(in_range(
                &format!("{table}.yaw_deg"),
                self.yaw_deg,
                -360.0,
                360.0,
            )?),
        })
    }
}

impl AccelFile {
    fn bias_mps2(&self) -> Check<Vector<Body>> {
        let b = match (self.bias_mg, self.bias_mps2) {
            (Some(_), Some(_)) => {
                return Err(ScenarioError(
                    "accelerometer: give bias_mg or bias_mps2, not both".into(),
                ));
            }
            (Some(mg), None) => {
                finite3("accelerometer.bias_mg", mg)?.map(|v| v * 1e-3 * STANDARD_GRAVITY_MPS2)
            }
            (None, Some(b)) => finite3("accelerometer.bias_mps2", b)?,
            (None, None) => [0.0; 3],
        };
        Ok(Vector::new(b[0], b[1], b[2]))
    }

    fn errors(&self) -> Check<TriadErrors> {
        let bias = self.bias_mps2()?;
        let parts = self.scale_error_ppm.is_some()
            || self.misalignment_deg.is_some()
            || self.non_orthogonality_deg.is_some();
        let errors = match self.error_matrix {
            Some(_) if parts => {
                return Err(ScenarioError(
                    "accelerometer: give error_matrix or its parts (scale_error_ppm, misalignment_deg, non_orthogonality_deg), not both".into(),
                ));
            }
            Some(rows) => {
                let flat: Vec<f64> = rows.iter().flatten().copied().collect();
                let e = Matrix3::from_row_slice(&flat);
                TriadErrors::from_error_matrix(&e, bias)
            }
            None => {
                let ppm = finite3(
                    "accelerometer.scale_error_ppm",
                    self.scale_error_ppm.unwrap_or_default(),
                )?;
                let mu = finite3(
                    "accelerometer.misalignment_deg",
                    self.misalignment_deg.unwrap_or_default(),
                )?;
                let no = self
                    .non_orthogonality_deg
                    .as_ref()
                    .map_or([0.0; 3], |n| [n.xy, n.xz, n.yz]);
                let no = finite3("accelerometer.non_orthogonality_deg", no)?;
                TriadErrors {
                    bias_mps2: bias,
                    scale_error: ppm.map(|p| p * 1e-6),
                    misalignment_rad: deg3(mu),
                    non_orthogonality: NonOrthogonality {
                        xy_rad: deg(no[0]),
                        xz_rad: deg(no[1]),
                        yz_rad: deg(no[2]),
                    },
                }
            }
        };
        let largest = errors
            .error_matrix()
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        if largest.is_nan() || largest > MAX_ERROR_MATRIX_ELEMENT {
            return Err(ScenarioError::invalid(
                "accelerometer: largest |E_ij|",
                largest,
                &format!(
                    "the error model is for small errors, each |E_ij| <= {MAX_ERROR_MATRIX_ELEMENT}"
                ),
            ));
        }
        Ok(errors)
    }

    fn check(&self) -> Check<AccelerometerTruth> {
        let ug = 1e-6 * STANDARD_GRAVITY_MPS2;
        Ok(AccelerometerTruth {
            errors: self.errors()?,
            noise_density_mps2_per_rthz: ug
                * non_negative(
                    "accelerometer.noise_density_ug_per_rthz",
                    self.noise_density_ug_per_rthz,
                )?,
            bias_random_walk_mps2_per_rts: ug
                * non_negative(
                    "accelerometer.bias_random_walk_ug_per_rts",
                    self.bias_random_walk_ug_per_rts,
                )?,
        })
    }
}

impl GyroFile {
    fn check(&self) -> Check<GyroscopeTruth> {
        let b = finite3("gyroscope.bias_deg_per_h", self.bias_deg_per_h)?;
        let per_h = |v: f64| deg(v) / 3600.0;
        Ok(GyroscopeTruth {
            bias_radps: Vector::new(per_h(b[0]), per_h(b[1]), per_h(b[2])),
            // deg/√h → rad/√s: divide by √3600 = 60.
            noise_density_rad_per_rts: deg(non_negative(
                "gyroscope.noise_deg_per_rth",
                self.noise_deg_per_rth,
            )?) / 60.0,
            scale_error: finite3("gyroscope.scale_error_ppm", self.scale_error_ppm)?
                .map(|p| p * 1e-6),
            bias_instability_radps: per_h(non_negative(
                "gyroscope.bias_instability_deg_per_h",
                self.bias_instability_deg_per_h,
            )?),
            bias_correlation_s: in_range(
                "gyroscope.bias_correlation_s",
                self.bias_correlation_s.unwrap_or(300.0),
                0.01,
                1e7,
            )?,
        })
    }
}

impl InstallationFile {
    fn check(&self) -> Check<Installation> {
        let r = finite3("installation.lever_arm_m", self.lever_arm_m)?;
        for v in r {
            in_range("installation.lever_arm_m", v, -100.0, 100.0)?;
        }
        Ok(Installation {
            lever_arm_m: Vector::new(r[0], r[1], r[2]),
            time_offset_s: in_range(
                "installation.time_offset_ms",
                self.time_offset_ms,
                -1000.0,
                1000.0,
            )? * 1e-3,
        })
    }
}

impl GnssFile {
    fn check(&self) -> Check<GnssNoise> {
        Ok(GnssNoise {
            horizontal_sigma_m: non_negative("gnss.horizontal_sigma_m", self.horizontal_sigma_m)?,
            vertical_sigma_m: non_negative("gnss.vertical_sigma_m", self.vertical_sigma_m)?,
            velocity_sigma_mps: non_negative("gnss.velocity_sigma_mps", self.velocity_sigma_mps)?,
        })
    }
}

/// A ramp time, if given: > 0 and at most half of `duration_s`.
fn ramp(ramp_s: Option<f64>, duration_s: Option<f64>) -> Check<Option<f64>> {
    let Some(r) = ramp_s else { return Ok(None) };
    let r = positive("ramp_s", r)?;
    match duration_s {
        Some(d) if 2.0 * r > d => Err(ScenarioError::invalid(
            "ramp_s",
            r,
            &format!("it must be at most half of duration_s = {d}"),
        )),
        _ => Ok(Some(r)),
    }
}

fn wave(name: &str, amplitude: f64, period_s: Option<f64>, max_amplitude: f64) -> Check<Wave> {
    let amplitude = in_range(
        &format!("{name}_amplitude"),
        amplitude,
        -max_amplitude,
        max_amplitude,
    )?;
    if amplitude == 0.0 {
        return Ok(Wave::default());
    }
    let Some(p) = period_s else {
        return Err(ScenarioError(format!(
            "{name}_period_s is needed with a non-zero {name} amplitude"
        )));
    };
    Ok(Wave {
        amplitude,
        period_s: in_range(&format!("{name}_period_s"), p, 0.1, 3600.0)?,
    })
}

fn optional_angle(key: &str, v: Option<f64>, limit_deg: f64) -> Check<Option<f64>> {
    v.map(|d| in_range(key, d, -limit_deg, limit_deg).map(deg))
        .transpose()
}

impl SegmentFile {
    fn check(&self) -> Check<Segment> {
        match *self {
            Self::Static {
                duration_s,
                roll_deg,
                pitch_deg,
                yaw_deg,
                slew_s,
            } => {
                let duration_s = positive("duration_s", duration_s)?;
                let slew_s = slew_s.map(|s| positive("slew_s", s)).transpose()?;
                if let Some(s) = slew_s.filter(|&s| s > duration_s) {
                    return Err(ScenarioError::invalid(
                        "slew_s",
                        s,
                        "it must be at most duration_s",
                    ));
                }
                Ok(Segment::Static {
                    duration_s,
                    roll_rad: optional_angle("roll_deg", roll_deg, 180.0)?,
                    pitch_rad: optional_angle("pitch_deg", pitch_deg, 90.0)?,
                    yaw_rad: optional_angle("yaw_deg", yaw_deg, 360.0)?,
                    slew_s,
                })
            }
            Self::Straight { duration_s } => Ok(Segment::Straight {
                duration_s: positive("duration_s", duration_s)?,
            }),
            Self::Turn {
                heading_change_deg,
                bank_deg,
                duration_s,
                coordinated,
                ramp_s,
            } => {
                let change = in_range("heading_change_deg", heading_change_deg, -3600.0, 3600.0)?;
                if change == 0.0 {
                    return Err(ScenarioError::invalid(
                        "heading_change_deg",
                        0,
                        "a turn must change the heading",
                    ));
                }
                let timing = match (bank_deg, duration_s) {
                    (Some(b), None) if coordinated => {
                        TurnTiming::Bank(deg(in_range("bank_deg", b, 0.1, 75.0)?))
                    }
                    (Some(_), None) => {
                        return Err(ScenarioError(
                            "bank_deg needs a coordinated turn (coordinated = false gives a level turn: give duration_s)".into(),
                        ));
                    }
                    (None, Some(d)) => TurnTiming::Duration(positive("duration_s", d)?),
                    _ => {
                        return Err(ScenarioError(
                            "a turn needs exactly one of bank_deg and duration_s".into(),
                        ));
                    }
                };
                let dur = if let TurnTiming::Duration(d) = timing {
                    Some(d)
                } else {
                    None
                };
                Ok(Segment::Turn {
                    heading_change_rad: deg(change),
                    timing,
                    coordinated,
                    ramp_s: ramp(ramp_s, dur)?,
                })
            }
            Self::Climb {
                height_change_m,
                duration_s,
                ramp_s,
            } => {
                let duration_s = positive("duration_s", duration_s)?;
                let height_change_m =
                    in_range("height_change_m", height_change_m, -100_000.0, 100_000.0)?;
                if height_change_m == 0.0 {
                    return Err(ScenarioError::invalid(
                        "height_change_m",
                        0,
                        "a climb must change the height",
                    ));
                }
                Ok(Segment::Climb {
                    height_change_m,
                    duration_s,
                    ramp_s: ramp(ramp_s, Some(duration_s))?,
                })
            }
            Self::SpeedChange {
                speed_mps,
                duration_s,
                ramp_s,
            } => {
                let duration_s = positive("duration_s", duration_s)?;
                Ok(Segment::SpeedChange {
                    speed_mps: in_range("speed_mps", speed_mps, 0.0, 1000.0)?,
                    duration_s,
                    ramp_s: ramp(ramp_s, Some(duration_s))?,
                })
            }
            Self::Swing { .. } => self.check_swing(),
        }
    }

    fn check_swing(&self) -> Check<Segment> {
        let Self::Swing {
            duration_s,
            roll_amplitude_deg,
            roll_period_s,
            pitch_amplitude_deg,
            pitch_period_s,
            heave_amplitude_m,
            heave_period_s,
            yaw_amplitude_deg,
            yaw_period_s,
            ramp_s,
        } = *self
        else {
            return Err(ScenarioError("internal: not a swing segment".into()));
        };
        let duration_s = positive("duration_s", duration_s)?;
        let roll = wave("roll", roll_amplitude_deg, roll_period_s, 60.0)?;
        let pitch = wave("pitch", pitch_amplitude_deg, pitch_period_s, 45.0)?;
        let heave = wave("heave", heave_amplitude_m, heave_period_s, 100.0)?;
        let yaw = wave("yaw", yaw_amplitude_deg, yaw_period_s, 60.0)?;
        if [roll, pitch, heave, yaw].iter().all(|w| w.amplitude == 0.0) {
            return Err(ScenarioError(
                "a swing needs a non-zero roll, pitch, yaw or heave amplitude".into(),
            ));
        }
        Ok(Segment::Swing {
            duration_s,
            roll: Wave {
                amplitude: deg(roll.amplitude),
                ..roll
            },
            pitch: Wave {
                amplitude: deg(pitch.amplitude),
                ..pitch
            },
            heave,
            yaw: Wave {
                amplitude: deg(yaw.amplitude),
                ..yaw
            },
            ramp_s: ramp(ramp_s, Some(duration_s))?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
seed = 1
[start]
latitude_deg = 45.0
longitude_deg = 7.0
height_m = 100
[rates]
imu_hz = 100
[[segment]]
type = "static"
duration_s = 10
"#;

    #[test]
    fn minimal_scenario_parses_with_defaults() {
        let s = Scenario::from_toml(MINIMAL, "minimal").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.name, "minimal");
        assert_eq!(s.rates.gnss_every, 10);
        assert_eq!(s.rates.attitude_every, 1);
        assert_eq!(s.start_time_ns, DEFAULT_START_TIME_UNIX_S * 1_000_000_000);
        assert_eq!(s.segments.len(), 1);
    }

    #[test]
    fn unknown_key_is_reported_with_its_line() {
        let text = MINIMAL.replace("duration_s = 10", "duration_s = 10\nspeeed = 3");
        let e = Scenario::from_toml(&text, "x")
            .err()
            .map(|e| e.0)
            .unwrap_or_default();
        assert!(e.contains("line 9") && e.contains("speeed"), "{e}");
        assert!(!e.contains('\n'));
    }

    #[test]
    fn invalid_values_name_their_key() {
        let text = MINIMAL.replace("imu_hz = 100", "imu_hz = 100\ngnss_hz = 30");
        let e = Scenario::from_toml(&text, "x")
            .err()
            .map(|e| e.0)
            .unwrap_or_default();
        assert!(e.contains("rates.gnss_hz"), "{e}");
        let text = MINIMAL.replace("duration_s = 10", "duration_s = -1");
        let e = Scenario::from_toml(&text, "x")
            .err()
            .map(|e| e.0)
            .unwrap_or_default();
        assert!(e.starts_with("segment 1: duration_s"), "{e}");
    }
}
