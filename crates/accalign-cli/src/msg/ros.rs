//! ROS 2 message types as serde structs whose field order is the CDR layout (conventions §8).
//!
//! Values are exactly what the message carries, in ROS frames and units (REP-103: world ENU,
//! body FLU; m, s, rad, m/s, m/s²; NavSatFix latitude/longitude in degrees). Conversion to the
//! core's NED/FRD happens in [`super::sample`], not here. Each type implements [`RosMessage`]
//! for its schema name, `ros2msg` text, decoder and encoder.

use accalign_core::frames::{Frame, Vector};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_big_array::BigArray;

use super::cdr::{self, Endianness};
use super::ros2msg;
use super::{DecodeError, EncodeError};

/// A ROS 2 message type with its CDR codec.
pub trait RosMessage: Serialize + DeserializeOwned {
    /// Canonical schema name, e.g. `sensor_msgs/msg/Imu`.
    const TYPE_NAME: &'static str;
    /// The `ros2msg` schema text to store in an MCAP schema record.
    const SCHEMA_TEXT: &'static str;

    /// Decodes a CDR message (encapsulation `00 01` or `00 00`, trailing padding allowed).
    fn decode(data: &[u8]) -> Result<Self, DecodeError> {
        cdr::decode(data)
    }

    /// Encodes as little-endian plain CDR (encapsulation `00 01 00 00`), as ROS 2 does.
    fn encode(&self) -> Result<Vec<u8>, EncodeError> {
        cdr::encode(self, Endianness::Little)
    }

    /// [`Self::encode`] into `out` (cleared first), reusing its allocation.
    fn encode_into(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        cdr::encode_into(self, Endianness::Little, out)
    }
}

/// `builtin_interfaces/msg/Time`: seconds and nanoseconds since the Unix epoch (or the
/// simulation clock's origin).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds (s).
    pub sec: i32,
    /// Nanoseconds within the second (ns), `< 1e9`.
    pub nanosec: u32,
}

impl Time {
    /// The stamp in nanoseconds, or `None` for a zero stamp (unset), a negative one or an
    /// out-of-range `nanosec`: then the MCAP log time stands in.
    pub fn to_ns(&self) -> Option<u64> {
        let sec = u64::try_from(self.sec).ok()?;
        let valid = self.nanosec < 1_000_000_000 && (sec > 0 || self.nanosec > 0);
        valid.then(|| sec * 1_000_000_000 + u64::from(self.nanosec))
    }

    /// The stamp for `ns` nanoseconds; saturates at `i32::MAX` s (year 2038, the limit of ROS 2's
    /// `int32 sec`).
    pub fn from_ns(ns: u64) -> Self {
        let sec = i32::try_from(ns / 1_000_000_000).unwrap_or(i32::MAX);
        // The remainder of a division by 1e9 always fits in u32.
        let nanosec = u32::try_from(ns % 1_000_000_000).unwrap_or(0);
        Self { sec, nanosec }
    }
}

/// `std_msgs/msg/Header` (ROS 2: no `seq`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Time of the data.
    pub stamp: Time,
    /// Frame the data is expressed in.
    pub frame_id: String,
}

/// `geometry_msgs/msg/Vector3`, in the frame and unit its message states.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// First component.
    pub x: f64,
    /// Second component.
    pub y: f64,
    /// Third component.
    pub z: f64,
}

impl Vector3 {
    /// The components as a core vector in frame `F` (the caller states the frame).
    pub fn to_core<F: Frame>(&self) -> Vector<F> {
        Vector::new(self.x, self.y, self.z)
    }

    /// The components of a core vector (the frame is dropped).
    pub fn from_core<F: Frame>(v: &Vector<F>) -> Self {
        Self {
            x: v.x(),
            y: v.y(),
            z: v.z(),
        }
    }

    /// True when all components are finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
}

/// `geometry_msgs/msg/Point` (m).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// z (m).
    pub z: f64,
}

/// `geometry_msgs/msg/Quaternion`: Hamilton quaternion `(x, y, z, w)`; identity by default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// i component.
    pub x: f64,
    /// j component.
    pub y: f64,
    /// k component.
    pub z: f64,
    /// Real part.
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

/// `geometry_msgs/msg/Pose`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position (m) in the parent frame.
    pub position: Point,
    /// Orientation of the child (body) frame in the parent frame.
    pub orientation: Quaternion,
}

/// `geometry_msgs/msg/PoseWithCovariance`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// The pose.
    pub pose: Pose,
    /// Row-major 6×6 covariance of (x, y, z, rot x, rot y, rot z) (m², rad²).
    #[serde(with = "BigArray")]
    pub covariance: [f64; 36],
}

impl Default for PoseWithCovariance {
    fn default() -> Self {
        Self {
            pose: Pose::default(),
            covariance: [0.0; 36],
        }
    }
}

/// `geometry_msgs/msg/Twist`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity (m/s).
    pub linear: Vector3,
    /// Angular velocity (rad/s).
    pub angular: Vector3,
}

/// `geometry_msgs/msg/TwistWithCovariance`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// The twist.
    pub twist: Twist,
    /// Row-major 6×6 covariance ((m/s)², (rad/s)²).
    #[serde(with = "BigArray")]
    pub covariance: [f64; 36],
}

impl Default for TwistWithCovariance {
    fn default() -> Self {
        Self {
            twist: Twist::default(),
            covariance: [0.0; 36],
        }
    }
}

/// `sensor_msgs/msg/Imu`: specific force and angular rate in the body frame `header.frame_id`
/// (FLU by REP-103/145), optional orientation of the body in the world frame (ENU).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Imu {
    /// Stamp and body frame.
    pub header: Header,
    /// Body FLU in world ENU; meaningless when `orientation_covariance[0] == -1`.
    pub orientation: Quaternion,
    /// Row-major 3×3 (rad²); `[0] == -1`: no orientation estimate.
    pub orientation_covariance: [f64; 9],
    /// Angular rate in body axes (rad/s).
    pub angular_velocity: Vector3,
    /// Row-major 3×3 ((rad/s)²); all zero = unknown.
    pub angular_velocity_covariance: [f64; 9],
    /// Specific force in body axes (m/s²); +g on an up-pointing axis at rest.
    pub linear_acceleration: Vector3,
    /// Row-major 3×3 ((m/s²)²); all zero = unknown.
    pub linear_acceleration_covariance: [f64; 9],
}

impl Imu {
    /// True when the message carries an orientation estimate (`orientation_covariance[0] != -1`).
    pub fn has_orientation(&self) -> bool {
        self.orientation_covariance[0] != -1.0
    }
}

/// `sensor_msgs/msg/NavSatStatus`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct NavSatStatus {
    /// −1 NO_FIX, 0 FIX, 1 SBAS_FIX, 2 GBAS_FIX (−2 STATUS_UNKNOWN in newer distributions).
    pub status: i8,
    /// Bit mask: 1 GPS, 2 GLONASS, 4 COMPASS, 8 GALILEO.
    pub service: u16,
}

impl NavSatStatus {
    /// `status` value of a sample without a fix.
    pub const STATUS_NO_FIX: i8 = -1;
}

/// `sensor_msgs/msg/NavSatFix`: geodetic position of the antenna (`header.frame_id`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NavSatFix {
    /// Stamp and antenna frame.
    pub header: Header,
    /// Fix status and satellite services.
    pub status: NavSatStatus,
    /// Geodetic latitude (deg), positive north.
    pub latitude: f64,
    /// Longitude (deg), positive east.
    pub longitude: f64,
    /// Height above the WGS-84 ellipsoid (m).
    pub altitude: f64,
    /// Row-major 3×3 covariance in ENU (m²).
    pub position_covariance: [f64; 9],
    /// 0 UNKNOWN, 1 APPROXIMATED, 2 DIAGONAL_KNOWN, 3 KNOWN.
    pub position_covariance_type: u8,
}

/// `geometry_msgs/msg/TwistStamped`; from a GNSS/INS driver the linear part is in the ENU world
/// frame of the header (conventions §4).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistStamped {
    /// Stamp and frame of the twist.
    pub header: Header,
    /// Linear (m/s) and angular (rad/s) velocity.
    pub twist: Twist,
}

/// `geometry_msgs/msg/QuaternionStamped`: orientation of the body (FLU) in `header.frame_id`
/// (ENU for ROS world frames).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct QuaternionStamped {
    /// Stamp and parent frame.
    pub header: Header,
    /// Body in parent.
    pub quaternion: Quaternion,
}

/// `geometry_msgs/msg/PoseStamped`: pose of the body in `header.frame_id`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Stamp and parent frame.
    pub header: Header,
    /// Position (m) and orientation of the body in the parent frame.
    pub pose: Pose,
}

/// `geometry_msgs/msg/Vector3Stamped`: a vector in `header.frame_id` (unit stated by the topic).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3Stamped {
    /// Stamp and frame of the vector.
    pub header: Header,
    /// The vector.
    pub vector: Vector3,
}

/// `nav_msgs/msg/Odometry`: pose in `header.frame_id` (a local world frame, often not
/// geo-referenced), **twist in `child_frame_id` (body) axes** (conventions §4).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and world frame of the pose.
    pub header: Header,
    /// Body frame of the twist.
    pub child_frame_id: String,
    /// Body pose in the world frame.
    pub pose: PoseWithCovariance,
    /// Body velocity in body axes.
    pub twist: TwistWithCovariance,
}

/// `geometry_msgs/msg/Transform`: the pose of a child frame in its parent,
/// `v_parent = R(rotation) v_child + translation`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// Origin of the child in the parent (m).
    pub translation: Vector3,
    /// Orientation of the child's axes in the parent's.
    pub rotation: Quaternion,
}

/// `geometry_msgs/msg/TransformStamped`: `header.frame_id` is the parent, `child_frame_id` the
/// child.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Stamp and parent frame.
    pub header: Header,
    /// Child frame.
    pub child_frame_id: String,
    /// The child's pose in the parent.
    pub transform: Transform,
}

/// `tf2_msgs/msg/TFMessage`: transforms of a ROS transform tree (`/tf_static`, `/tf`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TfMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}

/// `std_msgs/msg/Float64`: one number (a scalar gravimeter's reading, in the unit its topic
/// states). It has no header: its time is the message's log time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Float64 {
    /// The value.
    pub data: f64,
}

/// Implements [`RosMessage`] for a message struct: its schema name and `ros2msg` text.
macro_rules! ros_message {
    ($ty:ty, $name:literal, $text:expr) => {
        impl $crate::msg::ros::RosMessage for $ty {
            const TYPE_NAME: &'static str = $name;
            const SCHEMA_TEXT: &'static str = $text;
        }
    };
}
pub(crate) use ros_message;

ros_message!(Imu, "sensor_msgs/msg/Imu", ros2msg::IMU);
ros_message!(NavSatFix, "sensor_msgs/msg/NavSatFix", ros2msg::NAV_SAT_FIX);
ros_message!(
    TwistStamped,
    "geometry_msgs/msg/TwistStamped",
    ros2msg::TWIST_STAMPED
);
ros_message!(
    QuaternionStamped,
    "geometry_msgs/msg/QuaternionStamped",
    ros2msg::QUATERNION_STAMPED
);
ros_message!(
    PoseStamped,
    "geometry_msgs/msg/PoseStamped",
    ros2msg::POSE_STAMPED
);
ros_message!(
    Vector3Stamped,
    "geometry_msgs/msg/Vector3Stamped",
    ros2msg::VECTOR3_STAMPED
);
ros_message!(Odometry, "nav_msgs/msg/Odometry", ros2msg::ODOMETRY);
ros_message!(TfMessage, "tf2_msgs/msg/TFMessage", ros2msg::TF_MESSAGE);
ros_message!(Float64, "std_msgs/msg/Float64", ros2msg::FLOAT64);
