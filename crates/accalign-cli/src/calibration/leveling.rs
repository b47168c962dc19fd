//! Static leveling of each pose (theory §3; conventions §1): the apparent vertical (the direction
//! of the mean specific force) in body axes, its tilt from the body's up axis, roll and pitch,
//! and `|f|` against normal gravity γ(φ, h). A mean angular rate is compared with the Earth
//! rate as a check of the gyros.

use accalign_core::WGS84;
use accalign_core::vertical::level_body;
use serde::Serialize;

use super::poses::Pose;
use crate::gravity_check::GravityComparison;
use crate::readers::SensorAxes;
use crate::units::MGAL_MPS2;

/// The leveling result of one pose.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Leveling {
    /// Index of the pose (0-based).
    pub pose: usize,
    /// `|mean f|` (m/s²).
    pub f_norm_mps2: f64,
    /// Standard error of `|mean f|` from the sample scatter, white noise assumed (m/s²).
    pub f_norm_sigma_mps2: f64,
    /// Normal gravity γ(φ, h) used (m/s²).
    pub normal_gravity_mps2: f64,
    /// `|f| − γ` (mGal).
    pub f_minus_gamma_mgal: f64,
    /// Its standard error (mGal).
    pub f_minus_gamma_sigma_mgal: f64,
    /// Angle between the apparent vertical and the body's up axis (FRD −z) (deg).
    pub tilt_from_body_up_deg: f64,
    /// Roll of body FRD about x from the apparent vertical, `atan2(−f_y, −f_z)` (deg).
    pub roll_deg: f64,
    /// Pitch of body FRD, `atan2(f_x, sqrt(f_y² + f_z²))` (deg).
    pub pitch_deg: f64,
    /// Unit vector of the apparent up (the mean specific force) in the input's axes.
    pub apparent_up_sensor_axes: [f64; 3],
    /// `|mean ω|` (deg/h): at rest, the Earth rate seen by the gyros (plus their bias).
    pub omega_norm_deg_per_h: f64,
    /// The Earth rate (deg/h), for comparison.
    pub earth_rate_deg_per_h: f64,
}

/// rad/s → deg/h.
fn deg_per_h(radps: f64) -> f64 {
    radps.to_degrees() * 3600.0
}

/// Levels pose number `index` against `gamma_mps2` (m/s²); `axes` are the input's axes.
pub fn level(index: usize, pose: &Pose, gamma_mps2: f64, axes: SensorAxes) -> Leveling {
    let f = pose.mean_f_mps2();
    let cmp = GravityComparison::new(f.norm(), gamma_mps2);
    let sigma = pose.stats.f_norm_std_error_mps2();
    let up = axes.from_frd(&f).map(|c| c / f.norm());
    let level = level_body(&f);
    Leveling {
        pose: index,
        f_norm_mps2: cmp.f_norm_mps2,
        f_norm_sigma_mps2: sigma,
        normal_gravity_mps2: gamma_mps2,
        f_minus_gamma_mgal: cmp.diff_mgal(),
        f_minus_gamma_sigma_mgal: sigma / MGAL_MPS2,
        tilt_from_body_up_deg: level.tilt_rad.to_degrees(),
        roll_deg: level.roll_rad.to_degrees(),
        pitch_deg: level.pitch_rad.to_degrees(),
        apparent_up_sensor_axes: up,
        omega_norm_deg_per_h: deg_per_h(pose.stats.mean_omega_radps.norm()),
        earth_rate_deg_per_h: deg_per_h(WGS84.omega_radps),
    }
}
