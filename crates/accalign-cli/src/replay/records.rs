//! The records written on `/accalign/d_terms`, `/accalign/vertical` and `/accalign/alignment`
//! (conventions §5): as JSON (schemas in `schemas/`) or filled into the CDR messages of
//! `accalign_msgs` ([`crate::msg::accalign`]), where a missing value is NaN with its flag false.

use super::transfer::TransferEstimate;
use accalign_core::alignment::{AlignmentEstimate, StateGroup};
use accalign_core::compensate::Compensated;
use accalign_core::frames::{Body, Vector};
use accalign_core::gravity::MGAL_MPS2;
use accalign_core::motion::NavState;
use serde::Serialize;

use crate::msg::accalign::{
    Alignment, DTerms, VELOCITY_CHANNEL, VELOCITY_DERIVED_FROM_POSITION, VELOCITY_ZERO, Vertical,
};
use crate::msg::json::{Axes, JsonTime, Ned3};
use crate::msg::ros::{Time, Vector3};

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

/// The ROS stamp of a record's time.
fn ros_time(t: JsonTime) -> Time {
    Time {
        sec: i32::try_from(t.sec).unwrap_or(i32::MAX),
        nanosec: t.nsec,
    }
}

/// A NED triple as a `geometry_msgs/Vector3` (x north, y east, z down).
fn ned_vector(v: &Ned3) -> Vector3 {
    Vector3 {
        x: v.north,
        y: v.east,
        z: v.down,
    }
}

/// A 1-sigma, or NaN where there is none.
fn or_nan(v: [Option<f64>; 3]) -> [f64; 3] {
    v.map(|x| x.unwrap_or(f64::NAN))
}

impl VelocitySource {
    /// The `velocity_source` constant of `accalign_msgs/msg/DTerms`.
    pub fn code(self) -> u8 {
        match self {
            VelocitySource::Channel => VELOCITY_CHANNEL,
            VelocitySource::DerivedFromPosition => VELOCITY_DERIVED_FROM_POSITION,
            VelocitySource::Zero => VELOCITY_ZERO,
        }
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
                velocity_ned: Ned3::from_core(&state.v_ned_mps),
                acceleration_ned: Ned3::from_core(&state.a_ned_mps2),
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

impl DTermsRecord {
    /// This record as the CDR message, stamped and framed for `frame_id`.
    pub fn fill(&self, frame_id: &str, m: &mut DTerms) {
        m.header.stamp = ros_time(self.timestamp);
        if m.header.frame_id != frame_id {
            frame_id.clone_into(&mut m.header.frame_id);
        }
        (m.d1_mps2, m.d2_mps2, m.d_mps2) = (self.d1_mps2, self.d2_mps2, self.d_mps2);
        (m.d1_mgal, m.d2_mgal, m.d_mgal) = (self.d1_mgal, self.d2_mgal, self.d_mgal);
        (m.eotvos_mps2, m.eotvos_mgal) = (self.eotvos_mps2, self.eotvos_mgal);
        m.normal_gravity_mps2 = self.normal_gravity_mps2;
        let nav = &self.nav;
        (m.latitude_deg, m.longitude_deg, m.height_m) = (nav.latitude, nav.longitude, nav.height);
        m.velocity_ned = ned_vector(&nav.velocity_ned);
        m.acceleration_ned = ned_vector(&nav.acceleration_ned);
        m.velocity_source = nav.velocity_source.code();
    }
}

impl VerticalRecord {
    /// This record as the CDR message, stamped and framed for `frame_id`.
    pub fn fill(&self, frame_id: &str, m: &mut Vertical) {
        m.header.stamp = ros_time(self.timestamp);
        if m.header.frame_id != frame_id {
            frame_id.clone_into(&mut m.header.frame_id);
        }
        m.theta_rad = self.theta_rad;
        (m.theta_north_rad, m.theta_east_rad) = (self.theta_north_rad, self.theta_east_rad);
        m.theta_compensated_rad = self.theta_compensated_rad;
        m.horizontal_specific_force_mps2 = self.horizontal_specific_force_mps2;
        m.epsilon_rad = self.epsilon_rad;
        (m.gamma_mps2, m.gamma_mgal) = (self.gamma_mps2, self.gamma_mgal);
    }
}

impl AlignmentRecord {
    /// This record as the CDR message (its header's frame is the caller's): NaN and a false
    /// flag for what is not estimated or not observable.
    pub fn fill(&self, m: &mut Alignment) {
        m.header.stamp = ros_time(self.timestamp);
        if m.sensor_axes != self.sensor_axes.name() {
            self.sensor_axes.name().clone_into(&mut m.sensor_axes);
        }
        m.samples_used = self.samples_used;
        m.bias_mps2 = self.bias_mps2;
        m.bias_sigma_mps2 = or_nan(self.bias_sigma_mps2);
        m.bias_observable = self.observable.bias;
        m.misalignment_rad = self.misalignment_rad;
        m.misalignment_sigma_rad = or_nan(self.misalignment_sigma_rad);
        m.misalignment_observable = self.observable.misalignment;
        m.scale_factor_error = self.scale_factor_error.unwrap_or([f64::NAN; 3]);
        m.scale_factor_error_sigma = or_nan(self.scale_factor_error_sigma.unwrap_or([None; 3]));
        m.scale_factor_observable = self.observable.scale_factor.unwrap_or([false; 3]);
        m.residual_rms_mps2 = self.residual_rms_mps2;
        m.gyros_used = self.gyro.is_some();
        let nan3 = [f64::NAN; 3];
        let g = self.gyro.as_ref();
        m.gyro_bias_radps = g.map_or(nan3, |g| g.gyro_bias_radps);
        m.gyro_bias_sigma_radps = or_nan(g.map_or([None; 3], |g| g.gyro_bias_sigma_radps));
        m.gyro_bias_observable = m.gyro_bias_sigma_radps.map(f64::is_finite);
        m.time_offset_s = g.map_or(f64::NAN, |g| g.time_offset_s);
        m.time_offset_sigma_s = g.and_then(|g| g.time_offset_sigma_s).unwrap_or(f64::NAN);
        m.time_offset_observable = m.time_offset_sigma_s.is_finite();
        m.lever_arm_m = g.map_or(nan3, |g| g.lever_arm_m);
        m.lever_arm_sigma_m = or_nan(g.map_or([None; 3], |g| g.lever_arm_sigma_m));
        m.lever_arm_estimated = m.lever_arm_sigma_m.map(f64::is_finite);
    }
}
