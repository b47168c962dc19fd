//! The plausibility check that catches unit, scale and sign mistakes: at rest the magnitude of
//! the specific force equals normal gravity γ(φ, h) (conventions §1) to the sensor's accuracy —
//! far better than 1 % for any accelerometer worth compensating. A reading in g instead of m/s²,
//! a wrong scale or a wrong driver shows up as a large relative difference; a mean specific
//! force that points down in body axes (FRD z > 0) means the triad is upside down or the driver
//! reports gravity instead of specific force.

use accalign_core::WGS84;
use accalign_core::frames::{Body, Vector};
use accalign_core::gravity::{MPS2_TO_MGAL, normal_gravity_any_height_mps2};
use accalign_core::vertical::level_body;

use crate::msg::sample::GeoPosition;

/// Relative difference `| |f| / γ − 1 |` above which a warning is raised.
pub const RELATIVE_TOLERANCE: f64 = 0.01;

/// Position assumed when neither a fix channel nor `--position` gives one: 45° N, 0° E, 0 m.
pub const ASSUMED_POSITION: GeoPosition = GeoPosition {
    lat_rad: std::f64::consts::FRAC_PI_4,
    lon_rad: 0.0,
    h_m: 0.0,
};

/// WGS-84 normal gravity (m/s²) at `p`, also below the ellipsoid
/// ([`normal_gravity_any_height_mps2`]).
pub fn normal_gravity_at(p: &GeoPosition) -> f64 {
    normal_gravity_any_height_mps2(&WGS84, p.lat_rad, p.h_m)
}

/// `|f|` at rest against normal gravity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GravityComparison {
    /// Measured `|mean f|` (m/s²).
    pub f_norm_mps2: f64,
    /// Normal gravity γ (m/s²).
    pub gamma_mps2: f64,
    /// `|f| / γ − 1` (dimensionless).
    pub relative_diff: f64,
}

impl GravityComparison {
    /// Compares `f_norm_mps2` with `gamma_mps2`.
    pub fn new(f_norm_mps2: f64, gamma_mps2: f64) -> Self {
        Self {
            f_norm_mps2,
            gamma_mps2,
            relative_diff: f_norm_mps2 / gamma_mps2 - 1.0,
        }
    }

    /// Difference in mGal (1 mGal = 1e-5 m/s²).
    pub fn diff_mgal(&self) -> f64 {
        (self.f_norm_mps2 - self.gamma_mps2) * MPS2_TO_MGAL
    }

    /// True when the difference exceeds [`RELATIVE_TOLERANCE`].
    pub fn out_of_tolerance(&self) -> bool {
        // NaN (no data) counts as out of tolerance.
        self.relative_diff.is_nan() || self.relative_diff.abs() > RELATIVE_TOLERANCE
    }

    /// The warning for an out-of-tolerance comparison, if any.
    pub fn warning(&self) -> Option<String> {
        self.out_of_tolerance().then(|| {
            format!(
                "static |f| = {:.4} m/s² differs from normal gravity {:.4} m/s² by {:+.2} %: wrong units or scale?",
                self.f_norm_mps2,
                self.gamma_mps2,
                self.relative_diff * 100.0
            )
        })
    }
}

/// Angle (rad) between the mean specific force and body up (FRD −z); at rest on a level mount
/// it is the tilt of the triad ([`level_body`]).
pub fn tilt_from_up_rad(mean_f_frd: &Vector<Body>) -> f64 {
    level_body(mean_f_frd).tilt_rad
}

/// A warning when the static specific force points down the body (more than 135° from up).
pub fn orientation_warning(mean_f_frd: &Vector<Body>) -> Option<String> {
    let tilt = tilt_from_up_rad(mean_f_frd);
    (tilt > 0.75 * std::f64::consts::PI).then(|| {
        format!(
            "static specific force points {:.1}° from body up (FRD z = {:+.3} m/s²): triad mounted upside down, or the driver reports gravity instead of specific force?",
            tilt.to_degrees(),
            mean_f_frd.z()
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catches_g_units_and_accepts_m_per_s2() {
        let g = normal_gravity_at(&ASSUMED_POSITION);
        assert!((g - 9.806_197_77).abs() < 1e-8, "{g}"); // Somigliana at 45°
        assert!(GravityComparison::new(1.0, g).warning().is_some());
        assert!(GravityComparison::new(g * 1.001, g).warning().is_none());
        assert!(orientation_warning(&Vector::new(0.0, 0.0, 9.8)).is_some());
        assert!(orientation_warning(&Vector::new(0.0, 0.0, -9.8)).is_none());
    }
}
