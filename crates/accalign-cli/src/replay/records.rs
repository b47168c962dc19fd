//! The JSON records written on `/accalign/d_terms`, `/accalign/vertical` and
//! `/accalign/alignment` (conventions §5); their JSON Schemas are in `schemas/`.

use super::transfer::TransferEstimate;
use accalign_core::alignment::{AlignmentEstimate, StateGroup};
use accalign_core::compensate::Compensated;
use accalign_core::frames::{Body, Ned, Vector};
use accalign_core::gravity::MGAL_MPS2;
use accalign_core::motion::NavState;
use serde::Serialize;

use crate::msg::json::{Axes, JsonTime, Ned3};

/// Where the velocity of a navigation state came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocitySource {
    /// A velocity channel of the log.
    Channel,
    /// The smoothing differentiator on positions.
    DerivedFromPosition,
    /// A static base (`--position` without a fix channel).
    Zero,
}

/// The navigation inputs used for one sample (degrees only here, per the schema).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct NavRecord {
    /// Geodetic latitude (deg).
    pub latitude: f64,
    /// Longitude (deg).
    pub longitude: f64,
    /// Height above the ellipsoid (m).
    pub height: f64,
    /// Velocity in NED (m/s).
    pub velocity_ned: Ned3,
    /// dv^n/dt in NED (m/s²).
    pub acceleration_ned: Ned3,
    /// Where the velocity came from.
    pub velocity_source: VelocitySource,
}

/// `accalign.DTerms`.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct DTermsRecord {
    /// Time of the IMU sample.
    pub timestamp: JsonTime,
    /// D1 = D_N (m/s²).
    pub d1_mps2: f64,
    /// D2 = D_E (m/s²).
    pub d2_mps2: f64,
    /// D = −D_D (m/s²).
    pub d_mps2: f64,
    /// D1 (mGal).
    pub d1_mgal: f64,
    /// D2 (mGal).
    pub d2_mgal: f64,
    /// D (mGal).
    pub d_mgal: f64,
    /// Eötvös term E, `D = ḧ − E` (m/s²).
    pub eotvos_mps2: f64,
    /// Eötvös term (mGal).
    pub eotvos_mgal: f64,
    /// Normal gravity at the point (m/s²).
    pub normal_gravity_mps2: f64,
    /// Navigation inputs.
    pub nav: NavRecord,
}

/// `accalign.Vertical`.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct VerticalRecord {
    /// Time of the IMU sample.
    pub timestamp: JsonTime,
    /// Apparent-vertical angle of the raw reading from the ellipsoid normal (rad).
    pub theta_rad: f64,
    /// Its north component (rad).
    pub theta_north_rad: f64,
    /// Its east component (rad).
    pub theta_east_rad: f64,
    /// Apparent-vertical angle after compensation (rad).
    pub theta_compensated_rad: f64,
    /// |f_h|, the horizontal specific force (m/s²).
    pub horizontal_specific_force_mps2: f64,
    /// Tilt ε of the body's down axis from the local vertical (rad).
    pub epsilon_rad: f64,
    /// Γ = ε |f_h| (m/s²).
    pub gamma_mps2: f64,
    /// Γ (mGal).
    pub gamma_mgal: f64,
}

/// `accalign.Alignment`.
#[derive(Clone, Debug, Serialize)]
pub struct AlignmentRecord {
    /// Time of the last IMU sample in the estimate.
    pub timestamp: JsonTime,
    /// Axes of the input IMU messages.
    pub sensor_axes: Axes,
    /// Samples in the estimate.
    pub samples_used: u64,
    /// Bias b (m/s²).
    pub bias_mps2: [f64; 3],
    /// 1-sigma of b (m/s²); null when not observable.
    pub bias_sigma_mps2: [Option<f64>; 3],
    /// Misalignment μ (rad).
    pub misalignment_rad: [f64; 3],
    /// 1-sigma of μ (rad); null when not observable.
    pub misalignment_sigma_rad: [Option<f64>; 3],
    /// Scale-factor errors s, null when not estimated.
    pub scale_factor_error: Option<[f64; 3]>,
    /// 1-sigma of s.
    pub scale_factor_error_sigma: Option<[Option<f64>; 3]>,
    /// Observability per state group.
    pub observable: Observable,
    /// Residual RMS per axis (m/s²).
    pub residual_rms_mps2: [f64; 3],
    /// The states of the gyros (theory §12), absent when they are not used.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub gyro: Option<GyroRecord>,
}

/// The gyro states of a running estimate, in the input's axes.
#[derive(Clone, Debug, Serialize)]
pub struct GyroRecord {
    /// Gyro bias (rad/s).
    pub gyro_bias_radps: [f64; 3],
    /// Its 1-sigma; null when not observable.
    pub gyro_bias_sigma_radps: [Option<f64>; 3],
    /// Time offset of the IMU stamps (s).
    pub time_offset_s: f64,
    /// Its 1-sigma; null when not observable.
    pub time_offset_sigma_s: Option<f64>,
    /// Lever arm (m).
    pub lever_arm_m: [f64; 3],
    /// Its 1-sigma; null when not estimated or not observable.
    pub lever_arm_sigma_m: [Option<f64>; 3],
}

impl GyroRecord {
    /// The record of the gyro states of `e` (FRD) in the input's `axes`.
    pub fn new(e: &TransferEstimate, axes: Axes) -> Self {
        let (tau, tau_sigma, tau_observable) = e.time_offset;
        Self {
            gyro_bias_radps: in_sensor_axes(e.gyro_bias.value, axes),
            gyro_bias_sigma_radps: sigma3(&e.gyro_bias.sigma),
            time_offset_s: tau,
            time_offset_sigma_s: (tau_observable && tau_sigma.is_finite()).then_some(tau_sigma),
            lever_arm_m: in_sensor_axes(e.lever_arm.value, axes),
            lever_arm_sigma_m: sigma3(&e.lever_arm.sigma),
        }
    }
}

/// Observability flags per axis.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Observable {
    /// Bias x, y, z.
    pub bias: [bool; 3],
    /// Misalignment x, y, z.
    pub misalignment: [bool; 3],
    /// Scale factor x, y, z (null when not estimated).
    pub scale_factor: Option<[bool; 3]>,
}

fn ned3(v: &Vector<Ned>) -> Ned3 {
    Ned3 {
        north: v.north(),
        east: v.east(),
        down: v.down(),
    }
}

impl DTermsRecord {
    /// The record of one compensated sample.
    pub fn new(t_ns: u64, c: &Compensated, state: &NavState, source: VelocitySource) -> Self {
        let d = &c.d_terms;
        Self {
            timestamp: JsonTime::from_ns(t_ns),
            d1_mps2: d.d1_mps2,
            d2_mps2: d.d2_mps2,
            d_mps2: d.d_mps2,
            d1_mgal: d.d1_mps2 / MGAL_MPS2,
            d2_mgal: d.d2_mps2 / MGAL_MPS2,
            d_mgal: d.d_mps2 / MGAL_MPS2,
            eotvos_mps2: c.eotvos_mps2,
            eotvos_mgal: c.eotvos_mps2 / MGAL_MPS2,
            normal_gravity_mps2: c.normal_gravity_mps2,
            nav: NavRecord {
                latitude: state.lat_rad.to_degrees(),
                longitude: state.lon_rad.to_degrees(),
                height: state.h_m,
                velocity_ned: ned3(&state.v_ned_mps),
                acceleration_ned: ned3(&state.a_ned_mps2),
                velocity_source: source,
            },
        }
    }
}

impl VerticalRecord {
    /// The record of one compensated sample.
    pub fn new(t_ns: u64, c: &Compensated, epsilon_rad: f64, f_h_mps2: f64) -> Self {
        Self {
            timestamp: JsonTime::from_ns(t_ns),
            theta_rad: c.tilt_raw.angle_rad(),
            theta_north_rad: c.tilt_raw.north_rad,
            theta_east_rad: c.tilt_raw.east_rad,
            theta_compensated_rad: c.tilt_compensated.angle_rad(),
            horizontal_specific_force_mps2: f_h_mps2,
            epsilon_rad,
            gamma_mps2: c.gamma_mps2,
            gamma_mgal: c.gamma_mps2 / MGAL_MPS2,
        }
    }
}

/// An estimate expressed in the input's axes: FRD states turned into FLU when the input is
/// ROS (a rotation by π about x: vectors and small-angle rotations flip y and z; scale
/// factors are per axis and unchanged).
pub fn in_sensor_axes(v: [f64; 3], axes: Axes) -> [f64; 3] {
    match axes {
        Axes::Frd => v,
        Axes::Flu => Vector::<Body>::new(v[0], v[1], v[2]).to_flu().to_array(),
    }
}

fn sigma3(s: &[f64]) -> [Option<f64>; 3] {
    core::array::from_fn(|i| s[i].is_finite().then_some(s[i]))
}

impl AlignmentRecord {
    /// The record of an estimate (states in FRD) in the input's `axes`, with the gyro states
    /// when the gyros are used.
    pub fn new(
        t_ns: u64,
        e: &AlignmentEstimate,
        gyro: Option<&TransferEstimate>,
        axes: Axes,
        with_scale: bool,
    ) -> Self {
        let axes_sigma = |g: &StateGroup| sigma3(&in_sensor_axes(g.sigma, axes).map(f64::abs));
        Self {
            timestamp: JsonTime::from_ns(t_ns),
            sensor_axes: axes,
            samples_used: e.count,
            bias_mps2: in_sensor_axes(e.bias.value, axes),
            bias_sigma_mps2: axes_sigma(&e.bias),
            misalignment_rad: in_sensor_axes(e.misalignment.value, axes),
            misalignment_sigma_rad: axes_sigma(&e.misalignment),
            scale_factor_error: with_scale.then_some(e.scale_factor.value),
            scale_factor_error_sigma: with_scale.then(|| sigma3(&e.scale_factor.sigma)),
            observable: Observable {
                bias: e.bias.observable,
                misalignment: e.misalignment.observable,
                scale_factor: with_scale.then_some(e.scale_factor.observable),
            },
            residual_rms_mps2: e.residual_rms_mps2,
            gyro: gyro.map(|g| GyroRecord::new(g, axes)),
        }
    }
}
