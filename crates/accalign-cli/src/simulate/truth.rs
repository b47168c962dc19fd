//! The truth JSON written beside a simulated log: the error parameters of the triad (in the axes
//! of the IMU messages and in the core's FRD) and statistics of the trajectory.
//!
//! Units are in the key names (`_mps2`, `_rad`, `_deg`, `_mGal`, …). The error model is that of
//! conventions §3, `f_meas = (I + E) f_true + b(t) + w`, `E = diag(s) + [μ]× + N`; the replay
//! summary's `misalignment_rad` corresponds to `μ` (`misalignment_rad` here).

use accalign_core::frames::{Body, Vector, flu_to_frd};
use accalign_core::gravity::MPS2_TO_MGAL;
use accalign_core::motion::DTerms;
use accalign_core::names::Named;
use accalign_core::sensor::TriadErrors;
use serde::Serialize;

use super::field::{Gravimeter, GravityField};
use super::scenario::Scenario;
use super::sensor::ImuReading;
use super::trajectory::{SegmentSpan, Trajectory, TruthSample};
use super::writer::{self, Format};

/// Running minimum, maximum, mean and RMS of one quantity.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Stat {
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Mean.
    pub mean: f64,
    /// Root mean square.
    pub rms: f64,
    #[serde(skip)]
    n: u64,
    #[serde(skip)]
    sum: f64,
    #[serde(skip)]
    sum_sq: f64,
}

impl Default for Stat {
    fn default() -> Self {
        Self {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            mean: 0.0,
            rms: 0.0,
            n: 0,
            sum: 0.0,
            sum_sq: 0.0,
        }
    }
}

impl Stat {
    /// Adds one value.
    pub fn push(&mut self, x: f64) {
        self.min = self.min.min(x);
        self.max = self.max.max(x);
        self.n += 1;
        self.sum += x;
        self.sum_sq += x * x;
        let n = self.n as f64;
        self.mean = self.sum / n;
        self.rms = (self.sum_sq / n).sqrt();
    }
}

/// Per-axis [`Stat`]s of a vector.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Stat3 {
    /// First axis.
    pub x: Stat,
    /// Second axis.
    pub y: Stat,
    /// Third axis.
    pub z: Stat,
}

impl Stat3 {
    fn push(&mut self, v: [f64; 3]) {
        self.x.push(v[0]);
        self.y.push(v[1]);
        self.z.push(v[2]);
    }
}

/// Statistics of the trajectory and of the true readings, gathered per IMU sample.
#[derive(Clone, Debug, Default, Serialize)]
pub struct TrajectoryStats {
    /// Number of IMU samples.
    pub imu_samples: u64,
    /// Number of GNSS epochs.
    pub gnss_epochs: u64,
    /// Number of reference-attitude messages (`ros2` format).
    pub attitude_messages: u64,
    /// Horizontal distance travelled (m).
    pub distance_m: f64,
    /// Horizontal ground speed (m/s).
    pub speed_mps: Stat,
    /// Height above the ellipsoid (m).
    pub height_m: Stat,
    /// Vehicle roll (deg).
    pub roll_deg: Stat,
    /// Vehicle pitch (deg).
    pub pitch_deg: Stat,
    /// |ω_ib| (deg/s).
    pub angular_rate_norm_deg_s: Stat,
    /// True specific force in the IMU axes of the messages (FLU) (m/s²): the spread shows how
    /// much the direction of gravity moves in the body, which is what separates bias and tilt.
    pub specific_force_flu_mps2: Stat3,
    /// |f| (m/s²).
    pub specific_force_norm_mps2: Stat,
    /// The paper's D terms (mGal): D1 = D_N, D2 = D_E, D = −D_D (conventions §1).
    #[serde(rename = "d_terms_mGal")]
    pub d_terms_mgal: Stat3,
    /// The accelerometer bias in effect, b0 + random walk, FLU (m/s²).
    pub bias_flu_mps2: Stat3,
    /// Number of gravimeter readings (0 without `[gravimeter]`).
    #[serde(skip_serializing_if = "is_zero")]
    pub gravimeter_readings: u64,
    /// The intervals at rest and the true gravity there (the base-station ties).
    #[serde(skip)]
    pub rest: Vec<RestInterval>,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

/// An interval at rest: what a gravimetrist ties the survey to.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct RestInterval {
    /// First sample at rest (s from the first sample).
    pub start_s: f64,
    /// Last sample at rest (s from the first sample).
    pub end_s: f64,
    /// The true gravity at the sensor there, γ + δg (mGal): the upward specific force at rest.
    pub gravity_mgal: f64,
    /// Latitude, longitude (deg) and height (m) of the point.
    pub position: [f64; 3],
    #[serde(skip)]
    n: u64,
}

/// Speed below which a sample counts as at rest (m/s).
const REST_SPEED_MPS: f64 = 1e-9;

impl TrajectoryStats {
    /// Adds one IMU sample with `dt_s` = the IMU period (s).
    pub fn push(&mut self, truth: &TruthSample, reading: &ImuReading, dt_s: f64) {
        let v = truth.nav.v_ned_mps;
        let speed = v.north().hypot(v.east());
        if self.imu_samples > 0 {
            self.distance_m += speed * dt_s;
        }
        self.imu_samples += 1;
        self.speed_mps.push(speed);
        self.height_m.push(truth.nav.h_m);
        self.roll_deg.push(truth.vehicle_euler_rad[0].to_degrees());
        self.pitch_deg.push(truth.vehicle_euler_rad[1].to_degrees());
        self.angular_rate_norm_deg_s
            .push(truth.angular_rate_radps.norm().to_degrees());
        self.specific_force_flu_mps2
            .push(truth.specific_force_mps2.to_flu().to_array());
        self.specific_force_norm_mps2
            .push(truth.specific_force_mps2.norm());
        let d = DTerms::from_ned(&truth.d_ned_mps2);
        self.d_terms_mgal
            .push([d.d1_mps2, d.d2_mps2, d.d_mps2].map(|x| x * MPS2_TO_MGAL));
        self.bias_flu_mps2
            .push(reading.bias_mps2.to_flu().to_array());
        self.push_rest(truth, dt_s);
    }

    fn push_rest(&mut self, truth: &TruthSample, dt_s: f64) {
        let at_rest = truth.nav.v_ned_mps.norm() < REST_SPEED_MPS
            && truth.nav.a_ned_mps2.norm() < REST_SPEED_MPS;
        if !at_rest {
            return;
        }
        let f_up = -(truth.c_bn * truth.specific_force_mps2).z() * MPS2_TO_MGAL;
        match self.rest.last_mut() {
            Some(r) if r.n > 0 && truth.t_s - r.end_s < 1.5 * dt_s => {
                r.n += 1;
                r.end_s = truth.t_s;
                r.gravity_mgal += (f_up - r.gravity_mgal) / r.n as f64;
            }
            _ => self.rest.push(RestInterval {
                start_s: truth.t_s,
                end_s: truth.t_s,
                gravity_mgal: f_up,
                position: [
                    truth.nav.lat_rad.to_degrees(),
                    truth.nav.lon_rad.to_degrees(),
                    truth.nav.h_m,
                ],
                n: 1,
            }),
        }
    }
}

/// Non-orthogonality in the report (rad).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct NonOrthogonalityReport {
    /// N_xy (rad).
    pub xy_rad: f64,
    /// N_xz (rad).
    pub xz_rad: f64,
    /// N_yz (rad).
    pub yz_rad: f64,
}

/// The triad's errors in one set of axes.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct AccelErrorsReport {
    /// `"FLU"` (the IMU messages) or `"FRD"` (the core).
    pub axes: &'static str,
    /// Initial bias b0 (m/s²).
    pub bias_mps2: [f64; 3],
    /// Scale-factor errors s (dimensionless).
    pub scale_error: [f64; 3],
    /// Mounting rotation μ of conventions §3 (rad, small angles): the tilt (x, y) and yaw (z)
    /// misalignment.
    pub misalignment_rad: [f64; 3],
    /// Non-orthogonality N (rad).
    pub non_orthogonality: NonOrthogonalityReport,
    /// `E = diag(s) + [μ]× + N`, row-major (dimensionless).
    pub error_matrix: [[f64; 3]; 3],
}

impl AccelErrorsReport {
    fn new(axes: &'static str, e: &TriadErrors) -> Self {
        let m = e.error_matrix();
        Self {
            axes,
            bias_mps2: e.bias_mps2.to_array(),
            scale_error: e.scale_error,
            misalignment_rad: e.misalignment_rad.to_array(),
            non_orthogonality: NonOrthogonalityReport {
                xy_rad: e.non_orthogonality.xy_rad,
                xz_rad: e.non_orthogonality.xz_rad,
                yz_rad: e.non_orthogonality.yz_rad,
            },
            error_matrix: [0, 1, 2].map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]),
        }
    }
}

/// The same triad errors in FLU axes: `E_flu = R E R^T`, `b_flu = R b` with
/// `R = C_frd^flu = diag(1, −1, −1)`.
pub fn errors_in_flu(e: &TriadErrors) -> TriadErrors {
    let r = flu_to_frd().inverse();
    let m = r.matrix() * e.error_matrix() * r.matrix().transpose();
    let bias: Vector<Body> = Vector::from_nalgebra(*e.bias_mps2.to_flu().as_nalgebra());
    TriadErrors::from_error_matrix(&m, bias)
}

/// Noise of the accelerometer.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct AccelNoiseReport {
    /// White-noise density (m/s²/√Hz).
    pub noise_density_mps2_per_rthz: f64,
    /// Per-sample white-noise σ = density · √(imu_hz) (m/s²).
    pub noise_sigma_mps2: f64,
    /// Bias random walk (m/s²/√s).
    pub bias_random_walk_mps2_per_rts: f64,
    /// Bias at the last sample, FLU (m/s²).
    pub bias_final_flu_mps2: [f64; 3],
}

/// The gyroscope truth.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct GyroReport {
    /// Bias, FLU (rad/s).
    pub bias_flu_radps: [f64; 3],
    /// Angle random walk (rad/√s).
    pub noise_density_rad_per_rts: f64,
    /// Per-sample σ (rad/s).
    pub noise_sigma_radps: f64,
    /// Scale-factor errors per axis (dimensionless, the same in FLU and FRD).
    pub scale_error: [f64; 3],
    /// Bias instability: steady-state σ of the Gauss–Markov bias (rad/s).
    pub bias_instability_radps: f64,
    /// Correlation time of the bias instability (s).
    pub bias_correlation_s: f64,
}

/// Where the IMU sits against the reference point and how late its stamps are.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct InstallationReport {
    /// IMU position relative to the reference point (m), in the IMU message axes (FLU).
    pub lever_arm_flu_m: [f64; 3],
    /// The same in body FRD.
    pub lever_arm_frd_m: [f64; 3],
    /// The IMU stamps are late by this (s): `t_IMU = t_true + τ`.
    pub time_offset_s: f64,
}

/// Where the IMU sits in the vehicle.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MountingReport {
    /// Roll (deg) of the IMU axes in the vehicle body (3-2-1).
    pub roll_deg: f64,
    /// Pitch (deg).
    pub pitch_deg: f64,
    /// Yaw (deg).
    pub yaw_deg: f64,
    /// `C_imu^vehicle` (both FRD), row-major. The reference attitude is that of the IMU.
    pub imu_to_vehicle_frd: [[f64; 3]; 3],
}

/// Topic names and frames of the log.
#[derive(Clone, Debug, Serialize)]
pub struct LogReport {
    /// `"ros2"` or `"json"`.
    pub format: &'static str,
    /// File name of the log.
    pub mcap: String,
    /// IMU topic.
    pub imu_topic: &'static str,
    /// Position topic.
    pub fix_topic: &'static str,
    /// Velocity topic.
    pub velocity_topic: &'static str,
    /// Reference-attitude topic.
    pub attitude_topic: &'static str,
    /// Axes of the IMU vectors.
    pub sensor_axes: &'static str,
    /// `header.frame_id` of the IMU.
    pub imu_frame_id: &'static str,
    /// Stamp of the first sample (ns since the Unix epoch).
    pub start_time_unix_ns: u64,
    /// IMU rate (Hz).
    pub imu_hz: f64,
    /// GNSS rate (Hz).
    pub gnss_hz: f64,
    /// Reference-attitude rate (Hz).
    pub attitude_hz: f64,
    /// RK4 rate of the position integration (Hz).
    pub integration_hz: f64,
}

/// Position (deg, deg, m).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct PositionReport {
    /// Latitude (deg).
    pub latitude_deg: f64,
    /// Longitude (deg).
    pub longitude_deg: f64,
    /// Height above the WGS-84 ellipsoid (m).
    pub height_m: f64,
}

impl PositionReport {
    fn of(t: &TruthSample) -> Self {
        Self {
            latitude_deg: t.nav.lat_rad.to_degrees(),
            longitude_deg: super::sensor::wrap_longitude(t.nav.lon_rad).to_degrees(),
            height_m: t.nav.h_m,
        }
    }
}

/// A segment's span in the report.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct SegmentReport {
    /// The segment's `type`.
    #[serde(rename = "type")]
    pub kind: &'static str,
    /// Start (s from the first sample).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
}

impl From<SegmentSpan> for SegmentReport {
    fn from(s: SegmentSpan) -> Self {
        Self {
            kind: s.kind,
            start_s: s.start_s,
            end_s: s.end_s,
        }
    }
}

/// The trajectory part of the report.
#[derive(Clone, Debug, Serialize)]
pub struct TrajectoryReport {
    /// Duration (s).
    pub duration_s: f64,
    /// First position.
    pub start: PositionReport,
    /// Last position.
    pub end: PositionReport,
    /// Gravity used by the coordinated-bank law (m/s²).
    pub bank_gravity_mps2: f64,
    /// The planned segments.
    pub segments: Vec<SegmentReport>,
    /// Statistics.
    pub stats: TrajectoryStats,
}

/// The whole truth JSON.
#[derive(Clone, Debug, Serialize)]
pub struct TruthReport {
    /// Version of the tool that wrote it.
    pub accalign_version: &'static str,
    /// Scenario name.
    pub scenario: String,
    /// Scenario description.
    pub description: String,
    /// Seed used.
    pub seed: u64,
    /// The log.
    pub log: LogReport,
    /// The error model in words.
    pub error_model: &'static str,
    /// Accelerometer errors in the axes of the IMU messages (FLU).
    pub accelerometer: AccelErrorsReport,
    /// The same in the core's body FRD axes.
    pub accelerometer_frd: AccelErrorsReport,
    /// Accelerometer noise.
    pub accelerometer_noise: AccelNoiseReport,
    /// Gyroscope truth.
    pub gyroscope: GyroReport,
    /// Mounting rotation.
    pub mounting: MountingReport,
    /// Lever arm and time offset.
    pub installation: InstallationReport,
    /// GNSS noise σ: horizontal, vertical (m), velocity (m/s).
    pub gnss_sigma: [f64; 3],
    /// Trajectory.
    pub trajectory: TrajectoryReport,
    /// The gravity disturbance field, the gravimeter and the ties (with `[gravity_field]` or
    /// `[gravimeter]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gravity: Option<GravityReport>,
}

/// The model of conventions §3 as stored in every truth file.
pub const ERROR_MODEL: &str = "f_meas = (I + E) f_true + b(t) + w, E = diag(s) + [mu]x + N (conventions §3): s scale-factor errors, mu mounting rotation (small angles, rad; [mu]x f = mu x f), N symmetric zero-diagonal non-orthogonality, b(t) = b0 + random walk (m/s^2), w white noise. f_true = C_n^b (D^n - g^n) at the sample instant (no averaging over the sample interval). Angular rate: w_meas = (I + diag(s_g) + [mu]x) w_ib^b + b_g + b_GM(t) + white noise (the same mu: the whole IMU is turned). The IMU reads the specific force of its own point, f + (dw/dt x r + w x (w x r)), r the lever arm; its stamps are late by the time offset. Vectors in the IMU message axes (FLU, REP-103) unless the key says FRD.";

/// Everything the report needs besides the statistics.
pub struct ReportInputs<'a> {
    /// The scenario.
    pub scenario: &'a Scenario,
    /// Its trajectory.
    pub trajectory: &'a Trajectory,
    /// Output format.
    pub format: Format,
    /// Log file name.
    pub mcap_file: String,
    /// First and last truth samples.
    pub first_last: (TruthSample, TruthSample),
    /// Per-sample σ of the accelerometer and gyro noise.
    pub sigmas: (f64, f64),
    /// Last bias in effect (FRD).
    pub final_bias_mps2: Vector<Body>,
}

/// Assembles the report.
pub fn report(inputs: ReportInputs<'_>, mut stats: TrajectoryStats) -> TruthReport {
    let rest = std::mem::take(&mut stats.rest);
    let ReportInputs {
        scenario: s,
        trajectory,
        format,
        mcap_file,
        first_last,
        sigmas,
        final_bias_mps2,
    } = inputs;
    let acc = &s.accelerometer;
    let m = s.mounting.rotation();
    let mm = m.matrix();
    let (fix, vel, att) = match format {
        Format::Ros2 => (
            writer::FIX_TOPIC,
            writer::VELOCITY_TOPIC,
            writer::ATTITUDE_TOPIC,
        ),
        Format::Json | Format::JsonIncrements => {
            (writer::NAV_TOPIC, writer::NAV_TOPIC, writer::NAV_TOPIC)
        }
    };
    let rates = &s.rates;
    TruthReport {
        accalign_version: env!("CARGO_PKG_VERSION"),
        scenario: s.name.clone(),
        description: s.description.clone(),
        seed: s.seed,
        log: LogReport {
            format: format.name(),
            mcap: mcap_file,
            imu_topic: writer::IMU_TOPIC,
            fix_topic: fix,
            velocity_topic: vel,
            attitude_topic: att,
            sensor_axes: "FLU",
            imu_frame_id: writer::IMU_FRAME_ID,
            start_time_unix_ns: s.start_time_ns,
            imu_hz: rates.imu_hz,
            gnss_hz: rates.gnss_hz(),
            attitude_hz: if format == Format::Ros2 {
                rates.attitude_hz()
            } else {
                rates.gnss_hz()
            },
            integration_hz: rates.imu_hz * f64::from(rates.substeps),
        },
        error_model: ERROR_MODEL,
        accelerometer: AccelErrorsReport::new("FLU", &errors_in_flu(&acc.errors)),
        accelerometer_frd: AccelErrorsReport::new("FRD", &acc.errors),
        accelerometer_noise: AccelNoiseReport {
            noise_density_mps2_per_rthz: acc.noise_density_mps2_per_rthz,
            noise_sigma_mps2: sigmas.0,
            bias_random_walk_mps2_per_rts: acc.bias_random_walk_mps2_per_rts,
            bias_final_flu_mps2: final_bias_mps2.to_flu().to_array(),
        },
        gyroscope: GyroReport {
            bias_flu_radps: s.gyroscope.bias_radps.to_flu().to_array(),
            noise_density_rad_per_rts: s.gyroscope.noise_density_rad_per_rts,
            noise_sigma_radps: sigmas.1,
            scale_error: s.gyroscope.scale_error,
            bias_instability_radps: s.gyroscope.bias_instability_radps,
            bias_correlation_s: s.gyroscope.bias_correlation_s,
        },
        installation: InstallationReport {
            lever_arm_flu_m: s.installation.lever_arm_m.to_flu().to_array(),
            lever_arm_frd_m: s.installation.lever_arm_m.to_array(),
            time_offset_s: s.installation.time_offset_s,
        },
        mounting: MountingReport {
            roll_deg: s.mounting.roll_rad.to_degrees(),
            pitch_deg: s.mounting.pitch_rad.to_degrees(),
            yaw_deg: s.mounting.yaw_rad.to_degrees(),
            imu_to_vehicle_frd: [0, 1, 2].map(|i| [mm[(i, 0)], mm[(i, 1)], mm[(i, 2)]]),
        },
        gnss_sigma: [
            s.gnss.horizontal_sigma_m,
            s.gnss.vertical_sigma_m,
            s.gnss.velocity_sigma_mps,
        ],
        trajectory: TrajectoryReport {
            duration_s: trajectory.duration_s(),
            start: PositionReport::of(&first_last.0),
            end: PositionReport::of(&first_last.1),
            bank_gravity_mps2: trajectory.bank_gravity_mps2(),
            segments: trajectory
                .segments()
                .into_iter()
                .map(SegmentReport::from)
                .collect(),
            stats,
        },
        gravity: GravityReport::of(s, rest),
    }
}

/// The gravity truth of a survey: the field (with its anomalies, on the plane of its origin),
/// the gravimeter's errors and the intervals at rest with their true gravity.
#[derive(Clone, Debug, Serialize)]
pub struct GravityReport {
    /// The disturbance field.
    pub field: Option<GravityField>,
    /// The gravimeter model (SI units).
    pub gravimeter: Option<Gravimeter>,
    /// The intervals at rest.
    pub rest: Vec<RestInterval>,
}

impl GravityReport {
    fn of(s: &Scenario, rest: Vec<RestInterval>) -> Option<Self> {
        (s.gravity_field.is_some() || s.gravimeter.is_some()).then(|| Self {
            field: s.gravity_field.clone(),
            gravimeter: s.gravimeter.clone(),
            rest,
        })
    }
}
