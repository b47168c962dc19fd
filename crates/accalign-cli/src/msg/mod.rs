//! Sans-io message codecs: bytes in, typed values out (and back), no file access.
//!
//! | module | content |
//! | --- | --- |
//! | [`cdr`] | the ROS 2 CDR encapsulation (`00 01` LE / `00 00` BE) and the generic serde codec |
//! | [`ros`] | ROS 2 message structs (`sensor_msgs/msg/Imu`, `NavSatFix`, `TwistStamped`, `QuaternionStamped`, `PoseStamped`, `Vector3Stamped`, `nav_msgs/msg/Odometry`) with [`ros::RosMessage`] |
//! | [`accalign`] | the project's messages `accalign_msgs/msg/{DTerms, Vertical, Alignment}` (the replay's output) |
//! | [`ros2msg`] | `ros2msg` schema texts of those types, for MCAP schema records |
//! | [`json`] | `accalign.Imu`, `accalign.NavState`, `foxglove.LocationFix` with [`json::JsonMessage`] |
//! | [`sample`] | frame-typed samples in the core's NED/FRD: the ROS ENU/FLU boundary |
//! | [`kind`] | which schema serves which role, the frame each is taken in, one dispatching decoder |
//! | [`patch`] | in-place patching of canonical `Imu` CDR bytes (the replay's compensated IMU) |
//!
//! Decoding a message: `Imu::decode(&bytes)?` (trait [`ros::RosMessage`]); encoding one:
//! `imu.encode()?` (little-endian plain CDR with its 4-byte header).

pub mod accalign;
pub mod cdr;
pub mod json;
pub mod kind;
pub mod patch;
pub mod ros;
pub mod ros2msg;
pub mod sample;

pub use json::JsonMessage;
pub use kind::{Decoded, MessageKind, Role, RoleSet};
pub use ros::RosMessage;

/// A message's bytes could not be decoded.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum DecodeError {
    /// Fewer than the 4 bytes of the CDR encapsulation header.
    #[error("message is {len} bytes, shorter than the 4-byte CDR encapsulation header")]
    TooShort {
        /// Length of the message (bytes).
        len: usize,
    },
    /// An encapsulation other than plain CDR little/big endian (e.g. XCDR2).
    #[error(
        "CDR encapsulation {id:#06x} ({name}) is not supported: only plain CDR (XCDR1), 0x0001 little endian or 0x0000 big endian"
    )]
    UnsupportedEncapsulation {
        /// The representation identifier (bytes 0–1, big endian).
        id: u16,
        /// Its name in the DDS-XTypes specification.
        name: &'static str,
    },
    /// The CDR body does not match the type (too short, bad UTF-8, bad length field, …).
    #[error("CDR body: {0}")]
    Cdr(String),
    /// The JSON text does not match the schema.
    #[error("JSON: {0}")]
    Json(String),
}

/// A value could not be encoded.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("encoding failed: {0}")]
pub struct EncodeError(pub String);
