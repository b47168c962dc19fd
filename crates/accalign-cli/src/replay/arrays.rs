//! A [`Sink`] that keeps the replay's results as columns of numbers (for the Python package):
//! one row per compensated IMU sample, one row per running alignment estimate.

use super::engine::{SampleOut, Sink};
use super::nav::TimeNs;
use super::records::AlignmentRecord;
use crate::error::Result;
use crate::input::LogMessage;
use crate::msg::json::Axes;

/// Per-sample columns. Vectors are `[x, y, z]` rows: body vectors in the input's axes
/// (`sensor_axes`), NED vectors in north, east, down.
#[derive(Clone, Debug, Default)]
pub struct SampleColumns {
    /// IMU time (s since the Unix epoch).
    pub t_s: Vec<f64>,
    /// Measured specific force (m/s², input axes).
    pub f_meas_mps2: Vec<[f64; 3]>,
    /// Compensated specific force `f_comp` (m/s², input axes).
    pub f_comp_mps2: Vec<[f64; 3]>,
    /// Motion acceleration `a_rel^b` (m/s², input axes).
    pub motion_accel_mps2: Vec<[f64; 3]>,
    /// The paper's `(D1, D2, D)` (m/s²).
    pub d_terms_mps2: Vec<[f64; 3]>,
    /// Up component of the compensated specific force in NED, `−(C_b^n f_comp)_D` (m/s²): the
    /// compensated vertical channel, ≈ γ for a good triad.
    pub vertical_compensated_mps2: Vec<f64>,
    /// Eötvös term (m/s²).
    pub eotvos_mps2: Vec<f64>,
    /// Normal gravity at the point (m/s²).
    pub normal_gravity_mps2: Vec<f64>,
    /// Apparent-vertical angle of the raw reading (rad).
    pub theta_rad: Vec<f64>,
    /// Apparent-vertical angle after compensation (rad).
    pub theta_compensated_rad: Vec<f64>,
    /// Γ (m/s²).
    pub gamma_mps2: Vec<f64>,
    /// Latitude, longitude (rad) and height (m) used.
    pub position: Vec<[f64; 3]>,
    /// NED velocity used (m/s).
    pub velocity_ned_mps: Vec<[f64; 3]>,
    /// dv^n/dt used (m/s²).
    pub accel_ned_mps2: Vec<[f64; 3]>,
}

/// Running-estimate columns (states in the input's axes).
#[derive(Clone, Debug, Default)]
pub struct AlignmentColumns {
    /// Time of the estimate (s since the Unix epoch).
    pub t_s: Vec<f64>,
    /// Bias (m/s²).
    pub bias_mps2: Vec<[f64; 3]>,
    /// 1-sigma of the bias (m/s²), NaN when not observable.
    pub bias_sigma_mps2: Vec<[f64; 3]>,
    /// Misalignment (rad).
    pub misalignment_rad: Vec<[f64; 3]>,
    /// 1-sigma of the misalignment (rad), NaN when not observable.
    pub misalignment_sigma_rad: Vec<[f64; 3]>,
    /// Gyro bias (rad/s); NaN without gyros.
    pub gyro_bias_radps: Vec<[f64; 3]>,
    /// Its 1-sigma (rad/s), NaN when not observable.
    pub gyro_bias_sigma_radps: Vec<[f64; 3]>,
    /// Time offset of the IMU stamps (s) and its 1-sigma; NaN without gyros.
    pub time_offset_s: Vec<[f64; 2]>,
    /// Lever arm (m); NaN without gyros.
    pub lever_arm_m: Vec<[f64; 3]>,
    /// Its 1-sigma (m), NaN when held fixed or not observable.
    pub lever_arm_sigma_m: Vec<[f64; 3]>,
}

/// Collects the replay into columns; copies of input messages are ignored.
#[derive(Clone, Debug, Default)]
pub struct ArraySink {
    /// Per-sample results.
    pub samples: SampleColumns,
    /// Running estimates.
    pub alignment: AlignmentColumns,
    /// Axes of the input IMU messages.
    pub sensor_axes: Axes,
}

fn in_axes(v: &accalign_core::frames::Vector<accalign_core::frames::Body>, axes: Axes) -> [f64; 3] {
    super::records::in_sensor_axes(v.to_array(), axes)
}

fn sigma(s: &[Option<f64>; 3]) -> [f64; 3] {
    s.map(|v| v.unwrap_or(f64::NAN))
}

impl Sink for ArraySink {
    fn copy(&mut self, _msg: &LogMessage) -> Result<()> {
        Ok(())
    }

    fn sample(&mut self, s: &SampleOut<'_>) -> Result<()> {
        let axes = s.imu.sensor_axes;
        self.sensor_axes = axes;
        let c = &mut self.samples;
        let o = &s.out;
        c.t_s.push(s.t_ns as f64 * 1e-9);
        c.f_meas_mps2
            .push(in_axes(&s.imu.specific_force_mps2, axes));
        c.f_comp_mps2.push(in_axes(&o.f_comp_mps2, axes));
        c.motion_accel_mps2
            .push(in_axes(&o.motion_accel_mps2, axes));
        c.d_terms_mps2
            .push([o.d_terms.d1_mps2, o.d_terms.d2_mps2, o.d_terms.d_mps2]);
        c.vertical_compensated_mps2
            .push(-(s.c_bn * o.f_comp_mps2).to_array()[2]);
        c.eotvos_mps2.push(o.eotvos_mps2);
        c.normal_gravity_mps2.push(o.normal_gravity_mps2);
        c.theta_rad.push(o.tilt_raw.angle_rad());
        c.theta_compensated_rad.push(o.tilt_compensated.angle_rad());
        c.gamma_mps2.push(o.gamma_mps2);
        c.position
            .push([s.state.lat_rad, s.state.lon_rad, s.state.h_m]);
        c.velocity_ned_mps.push(s.state.v_ned_mps.to_array());
        c.accel_ned_mps2.push(s.state.a_ned_mps2.to_array());
        Ok(())
    }

    fn alignment(&mut self, t_ns: TimeNs, rec: &AlignmentRecord) -> Result<()> {
        let a = &mut self.alignment;
        a.t_s.push(t_ns as f64 * 1e-9);
        a.bias_mps2.push(rec.bias_mps2);
        a.bias_sigma_mps2.push(sigma(&rec.bias_sigma_mps2));
        a.misalignment_rad.push(rec.misalignment_rad);
        a.misalignment_sigma_rad
            .push(sigma(&rec.misalignment_sigma_rad));
        let nan = [f64::NAN; 3];
        let g = rec.gyro.as_ref();
        a.gyro_bias_radps.push(g.map_or(nan, |g| g.gyro_bias_radps));
        a.gyro_bias_sigma_radps
            .push(g.map_or(nan, |g| sigma(&g.gyro_bias_sigma_radps)));
        a.time_offset_s.push(g.map_or([f64::NAN; 2], |g| {
            [g.time_offset_s, g.time_offset_sigma_s.unwrap_or(f64::NAN)]
        }));
        a.lever_arm_m.push(g.map_or(nan, |g| g.lever_arm_m));
        a.lever_arm_sigma_m
            .push(g.map_or(nan, |g| sigma(&g.lever_arm_sigma_m)));
        Ok(())
    }
}
