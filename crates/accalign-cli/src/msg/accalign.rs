//! The project's own ROS 2 messages, `accalign_msgs/msg/{DTerms, Vertical, Alignment}`, written
//! by `accalign replay`, and `accalign_msgs/msg/Gravity`, written by `accalign gravity`, as CDR (conventions §5). Their `.msg` files are the ROS 2 interface
//! package `accalign_msgs/` of the repository, embedded verbatim as the `ros2msg` schemas
//! ([`super::ros2msg`]). A state that is not estimated is NaN with its flag false.

use serde::{Deserialize, Serialize};

use super::ros::{Header, Vector3, ros_message};
use super::ros2msg;

/// `velocity_source` of [`DTerms`]: a velocity channel of the log.
pub const VELOCITY_CHANNEL: u8 = 0;
/// `velocity_source` of [`DTerms`]: the smoothing differentiator on positions.
pub const VELOCITY_DERIVED_FROM_POSITION: u8 = 1;
/// `velocity_source` of [`DTerms`]: a static base.
pub const VELOCITY_ZERO: u8 = 2;

/// `accalign_msgs/msg/DTerms`: the motion terms of one IMU sample (theory §3).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DTerms {
    /// Stamp of the IMU sample, frame of the IMU.
    pub header: Header,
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
    /// WGS-84 normal gravity at the point (m/s²).
    pub normal_gravity_mps2: f64,
    /// Geodetic latitude (deg).
    pub latitude_deg: f64,
    /// Longitude (deg).
    pub longitude_deg: f64,
    /// Height above the ellipsoid (m).
    pub height_m: f64,
    /// Velocity relative to the Earth, NED (m/s).
    pub velocity_ned: Vector3,
    /// `dv^n/dt`, NED (m/s²).
    pub acceleration_ned: Vector3,
    /// One of the `VELOCITY_*` constants.
    pub velocity_source: u8,
}

/// `accalign_msgs/msg/Vertical`: the apparent vertical of one IMU sample (theory §3, §7).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vertical {
    /// Stamp of the IMU sample, frame of the IMU.
    pub header: Header,
    /// Angle of the raw specific force from the ellipsoid normal (rad).
    pub theta_rad: f64,
    /// Its north component (rad).
    pub theta_north_rad: f64,
    /// Its east component (rad).
    pub theta_east_rad: f64,
    /// The angle after compensation (rad).
    pub theta_compensated_rad: f64,
    /// |f_h| (m/s²).
    pub horizontal_specific_force_mps2: f64,
    /// Tilt ε of the body's down axis from the local vertical (rad).
    pub epsilon_rad: f64,
    /// Γ = ε |f_h| (m/s²).
    pub gamma_mps2: f64,
    /// Γ (mGal).
    pub gamma_mgal: f64,
}

/// `accalign_msgs/msg/Alignment`: the running estimate of every state, in the axes of the
/// input IMU messages.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Alignment {
    /// Stamp of the last IMU sample in the estimate, frame of the IMU.
    pub header: Header,
    /// `"FLU"` or `"FRD"`.
    pub sensor_axes: String,
    /// IMU samples in the estimate.
    pub samples_used: u64,
    /// Accelerometer bias (m/s²).
    pub bias_mps2: [f64; 3],
    /// Its 1-sigma (m/s²), NaN where not observable.
    pub bias_sigma_mps2: [f64; 3],
    /// Observability of the bias.
    pub bias_observable: [bool; 3],
    /// Misalignment μ (rad).
    pub misalignment_rad: [f64; 3],
    /// Its 1-sigma (rad).
    pub misalignment_sigma_rad: [f64; 3],
    /// Observability of μ.
    pub misalignment_observable: [bool; 3],
    /// Scale-factor errors, NaN when not estimated.
    pub scale_factor_error: [f64; 3],
    /// Their 1-sigma.
    pub scale_factor_error_sigma: [f64; 3],
    /// Their observability.
    pub scale_factor_observable: [bool; 3],
    /// Residual RMS per axis (m/s²).
    pub residual_rms_mps2: [f64; 3],
    /// Whether the gyros are in the estimate.
    pub gyros_used: bool,
    /// Gyro bias (rad/s), NaN without gyros.
    pub gyro_bias_radps: [f64; 3],
    /// Its 1-sigma (rad/s).
    pub gyro_bias_sigma_radps: [f64; 3],
    /// Its observability.
    pub gyro_bias_observable: [bool; 3],
    /// Time offset of the IMU stamps (s).
    pub time_offset_s: f64,
    /// Its 1-sigma (s).
    pub time_offset_sigma_s: f64,
    /// Its observability.
    pub time_offset_observable: bool,
    /// Lever arm (m).
    pub lever_arm_m: [f64; 3],
    /// Its 1-sigma (m).
    pub lever_arm_sigma_m: [f64; 3],
    /// Whether each component is estimated (false: held at the given value).
    pub lever_arm_estimated: [bool; 3],
}

/// `accalign_msgs/msg/Gravity`: one epoch of the gravity profile (theory §15).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Gravity {
    /// Time of the epoch, frame of the IMU.
    pub header: Header,
    /// Latitude (deg).
    pub latitude_deg: f64,
    /// Longitude (deg).
    pub longitude_deg: f64,
    /// Height of the sensor (m).
    pub height_m: f64,
    /// Distance along the track (km).
    pub distance_km: f64,
    /// Measured upward specific force, lag applied, ties removed (mGal).
    pub f_up_mgal: f64,
    /// D = ḧ − E (mGal).
    pub d_mgal: f64,
    /// ḧ (mGal).
    pub hddot_mgal: f64,
    /// Eötvös correction E (mGal).
    pub eotvos_mgal: f64,
    /// Normal gravity (mGal).
    pub normal_gravity_mgal: f64,
    /// Filtered free-air disturbance (mGal).
    pub disturbance_mgal: f64,
    /// Unfiltered disturbance (mGal).
    pub disturbance_raw_mgal: f64,
    /// Predicted 1-sigma (mGal).
    pub sigma_mgal: f64,
    /// Within the filter's reach of an end or a gap.
    pub edge: bool,
}

ros_message!(Gravity, "accalign_msgs/msg/Gravity", ros2msg::GRAVITY);
ros_message!(DTerms, "accalign_msgs/msg/DTerms", ros2msg::D_TERMS);
ros_message!(Vertical, "accalign_msgs/msg/Vertical", ros2msg::VERTICAL);
ros_message!(Alignment, "accalign_msgs/msg/Alignment", ros2msg::ALIGNMENT);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::ros::{RosMessage, Time};

    #[test]
    fn alignment_round_trips_with_nan_and_flags() {
        let mut m = Alignment {
            header: Header {
                stamp: Time {
                    sec: 1_700_000_000,
                    nanosec: 5,
                },
                frame_id: "imu_link".to_owned(),
            },
            sensor_axes: "FLU".to_owned(),
            samples_used: 12_345,
            bias_mps2: [0.01, -0.02, 0.03],
            bias_sigma_mps2: [1e-4, f64::NAN, 2e-4],
            bias_observable: [true, false, true],
            scale_factor_error: [f64::NAN; 3],
            ..Alignment::default()
        };
        m.time_offset_s = 0.015;
        let bytes = m.encode().unwrap();
        let back = Alignment::decode(&bytes).unwrap();
        assert_eq!(back.header, m.header);
        assert_eq!(
            (back.samples_used, back.bias_observable),
            (12_345, [true, false, true])
        );
        assert!(
            back.bias_sigma_mps2[1].is_nan() && back.scale_factor_error.iter().all(|x| x.is_nan())
        );
        assert_eq!(back.time_offset_s, 0.015);
        // Little-endian plain CDR: the encapsulation, the stamp (8 bytes), then the frame_id
        // as a length and its NUL-terminated bytes.
        assert_eq!(&bytes[..4], &[0, 1, 0, 0]);
        assert_eq!(&bytes[16..25], b"imu_link\0");
    }

    #[test]
    fn d_terms_schema_starts_with_its_msg_file() {
        assert!(DTerms::SCHEMA_TEXT.starts_with("# The motion terms of one IMU sample"));
        assert!(DTerms::SCHEMA_TEXT.contains("\nMSG: geometry_msgs/Vector3\n"));
        assert_eq!(Vertical::TYPE_NAME, "accalign_msgs/msg/Vertical");
    }
}
