//! Two-position calibration of each body axis wherever the session has that axis pointing up
//! and pointing down (theory §2, [`accalign_core::calibration::two_position`]):
//! `a0 = (x1 + x2)/2`, `a1 = (x1 − x2)/(2γ)`, `σ_a0 = σ_x/√2`, `σ_a1 = σ_x/(√2 γ)`, with `x1`,
//! `x2` the axis's mean readings up and down and `σ_x` their standard error. A pose counts as
//! "axis up" when its specific force is within the tolerance of the axis; the residual angle α
//! biases `a1` by up to `1 − cos α` ([`accalign_core::calibration::projection_error`]).

use accalign_core::calibration::{projection_error, two_position, two_position_sigma};
use accalign_core::frames::{Body, Vector};
use serde::Serialize;

use super::poses::Pose;
use crate::error::{Error, Result};

/// Names of the body FRD axes.
pub const AXES: [&str; 3] = ["x", "y", "z"];

/// The two-position result of one body axis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AxisTwoPosition {
    /// Body FRD axis (`x` forward, `y` right, `z` down).
    pub axis: &'static str,
    /// Pose with the axis up (0-based) and the angle between it and the axis (deg).
    pub up_pose: usize,
    /// Angle of the specific force from the axis in the up pose (deg).
    pub up_off_axis_deg: f64,
    /// Pose with the axis down (0-based).
    pub down_pose: usize,
    /// Angle of the specific force from the reversed axis in the down pose (deg).
    pub down_off_axis_deg: f64,
    /// Mean reading with the axis up, `x1` (m/s²).
    pub x_up_mps2: f64,
    /// Mean reading with the axis down, `x2` (m/s²).
    pub x_down_mps2: f64,
    /// Bias `a0` (m/s²).
    pub a0_mps2: f64,
    /// 1σ of `a0` (m/s²).
    pub a0_sigma_mps2: f64,
    /// Scale factor `a1` (dimensionless).
    pub a1: f64,
    /// 1σ of `a1`.
    pub a1_sigma: f64,
    /// `a1 − 1`.
    pub scale_error: f64,
    /// Largest relative bias of `a1` from the poses' angles off the axis, `1 − cos α`.
    pub a1_orientation_bias: f64,
}

/// The best-aligned pose with body axis `i` pointing `sign` (±1): its index and angle (rad).
fn best_pose(poses: &[Pose], i: usize, sign: f64) -> Option<(usize, f64)> {
    let mut axis = [0.0; 3];
    axis[i] = sign;
    let axis: Vector<Body> = Vector::new(axis[0], axis[1], axis[2]);
    poses
        .iter()
        .enumerate()
        .map(|(k, p)| (k, p.angle_to_rad(&axis)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// Two-position calibration of every axis that has an up and a down pose within
/// `tolerance_rad` (rad); the other axes are listed by name in the second element.
pub fn calibrate_axes(
    poses: &[Pose],
    gamma_mps2: f64,
    tolerance_rad: f64,
) -> Result<(Vec<AxisTwoPosition>, Vec<&'static str>)> {
    let mut done = Vec::new();
    let mut missing = Vec::new();
    for (i, name) in AXES.iter().enumerate() {
        let up = best_pose(poses, i, 1.0).filter(|p| p.1 <= tolerance_rad);
        let down = best_pose(poses, i, -1.0).filter(|p| p.1 <= tolerance_rad);
        match (up, down) {
            (Some(u), Some(d)) => done.push(axis(poses, i, name, u, d, gamma_mps2)?),
            _ => missing.push(*name),
        }
    }
    Ok((done, missing))
}

fn axis(
    poses: &[Pose],
    i: usize,
    name: &'static str,
    (up, up_angle): (usize, f64),
    (down, down_angle): (usize, f64),
    gamma_mps2: f64,
) -> Result<AxisTwoPosition> {
    let reading = |k: usize| poses[k].mean_f_mps2().to_array()[i];
    let (x1, x2) = (reading(up), reading(down));
    let fail = |e: &dyn std::fmt::Display| {
        Error::data(format!("two-position calibration of axis {name}: {e}"))
    };
    let model = two_position(x1, x2, gamma_mps2).map_err(|e| fail(&e))?;
    let (s1, s2) = (poses[up].axis_sigma_mps2(i), poses[down].axis_sigma_mps2(i));
    let sigma_x = (0.5 * (s1 * s1 + s2 * s2)).sqrt();
    let sigma = two_position_sigma(sigma_x, gamma_mps2).map_err(|e| fail(&e))?;
    Ok(AxisTwoPosition {
        axis: name,
        up_pose: up,
        up_off_axis_deg: up_angle.to_degrees(),
        down_pose: down,
        down_off_axis_deg: down_angle.to_degrees(),
        x_up_mps2: x1,
        x_down_mps2: x2,
        a0_mps2: model.a0_mps2,
        a0_sigma_mps2: sigma.a0_mps2,
        a1: model.a1,
        a1_sigma: sigma.a1,
        scale_error: model.scale_factor_error(),
        a1_orientation_bias: projection_error(up_angle.max(down_angle)),
    })
}
