//! Readers of IMU text formats other than MCAP, for `accalign calibrate`: the PSINS quantized
//! increment format ([`psins`]) and plain CSV ([`csv`]). Both yield [`ImuRecord`]s in the core's
//! body FRD axes (m/s², rad/s), converted from the file's own [`SensorAxes`].

pub mod csv;
pub mod psins;

use accalign_core::frames::{Body, Vector};
use nalgebra::Matrix3;

use crate::error::{Error, Result};

/// The axes a file's vectors are given in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "UPPERCASE")]
pub enum SensorAxes {
    /// x forward, y right, z down (the core's body frame, contract §1).
    #[default]
    Frd,
    /// x forward, y left, z up (ROS REP-103).
    Flu,
    /// x right, y forward, z up (the PSINS convention).
    Rfu,
}

impl SensorAxes {
    /// `"FRD"`, `"FLU"` or `"RFU"`.
    pub fn name(self) -> &'static str {
        match self {
            SensorAxes::Frd => "FRD",
            SensorAxes::Flu => "FLU",
            SensorAxes::Rfu => "RFU",
        }
    }

    /// The signed permutation `C` with `v_frd = C v_sensor`.
    pub fn to_frd_matrix(self) -> Matrix3<f64> {
        match self {
            SensorAxes::Frd => Matrix3::identity(),
            SensorAxes::Flu => Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, -1.0, -1.0)),
            #[rustfmt::skip]
            SensorAxes::Rfu => Matrix3::new(
                0.0, 1.0, 0.0,
                1.0, 0.0, 0.0,
                0.0, 0.0, -1.0,
            ),
        }
    }

    /// A vector given in these axes, in body FRD.
    pub fn to_frd(self, v: [f64; 3]) -> Vector<Body> {
        Vector::from_nalgebra(self.to_frd_matrix() * nalgebra::Vector3::from(v))
    }

    /// A body FRD vector in these axes.
    pub fn from_frd(self, v: &Vector<Body>) -> [f64; 3] {
        (self.to_frd_matrix().transpose() * v.as_nalgebra()).into()
    }
}

/// One IMU sample read from a file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuRecord {
    /// Sample time (ns from the file's time origin).
    pub t_ns: u64,
    /// Specific force, body FRD (m/s²).
    pub f_mps2: Vector<Body>,
    /// Angular rate, body FRD (rad/s).
    pub omega_radps: Vector<Body>,
}

/// A time in seconds (≥ 0, finite) as nanoseconds; exit 65 otherwise, naming `place`.
pub(crate) fn seconds_to_ns(t_s: f64, place: &dyn Fn() -> String) -> Result<u64> {
    if !(t_s.is_finite() && (0.0..1.8e10).contains(&t_s)) {
        return Err(Error::data(format!(
            "{}: time {t_s} s is not a finite, non-negative number of seconds",
            place()
        )));
    }
    Ok((t_s * 1e9).round() as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_round_trip_and_map_up() {
        for axes in [SensorAxes::Frd, SensorAxes::Flu, SensorAxes::Rfu] {
            let v = [0.1, -0.2, 0.3];
            assert_eq!(axes.from_frd(&axes.to_frd(v)), v);
        }
        // Up in FLU and RFU (z = +1) is FRD −z.
        assert_eq!(SensorAxes::Flu.to_frd([0.0, 0.0, 1.0]).z(), -1.0);
        assert_eq!(SensorAxes::Rfu.to_frd([0.0, 0.0, 1.0]).z(), -1.0);
        // RFU forward (y) is FRD x, right (x) is FRD y.
        assert_eq!(SensorAxes::Rfu.to_frd([0.0, 1.0, 0.0]).x(), 1.0);
        assert_eq!(SensorAxes::Rfu.to_frd([1.0, 0.0, 0.0]).y(), 1.0);
    }
}
