//! JSON input messages: the project's `accalign.Imu` and `accalign.NavState`, and Foxglove's
//! `foxglove.LocationFix` (JSON Schemas in [`crate::schemas`]). Stamps are `{sec, nsec}`
//! objects; a missing or zero stamp means "use the MCAP log time". Unknown fields are ignored.

use accalign_core::frames::{Ned, Vector};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::ros::{Quaternion, Vector3};
use super::{DecodeError, EncodeError};
use crate::schemas::{self, JsonSchemaDoc};

/// A JSON message type with its schema.
pub trait JsonMessage: Serialize + DeserializeOwned {
    /// The schema document (its `name` is the MCAP schema name).
    const SCHEMA: JsonSchemaDoc;

    /// Decodes one JSON message (UTF-8 bytes).
    fn decode(data: &[u8]) -> Result<Self, DecodeError> {
        serde_json::from_slice(data).map_err(|e| DecodeError::Json(e.to_string()))
    }

    /// Encodes as compact JSON.
    fn encode(&self) -> Result<Vec<u8>, EncodeError> {
        serde_json::to_vec(self).map_err(|e| EncodeError(e.to_string()))
    }
}

/// A Foxglove-style time: `{sec, nsec}` since the Unix epoch (or the clock's origin).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct JsonTime {
    /// Whole seconds (s).
    pub sec: u64,
    /// Nanoseconds within the second (ns), `< 1e9`.
    pub nsec: u32,
}

impl JsonTime {
    /// Nanoseconds, or `None` for a zero, out-of-range or overflowing stamp.
    pub fn to_ns(&self) -> Option<u64> {
        let valid = self.nsec < 1_000_000_000 && (self.sec > 0 || self.nsec > 0);
        let ns = self
            .sec
            .checked_mul(1_000_000_000)?
            .checked_add(u64::from(self.nsec))?;
        valid.then_some(ns)
    }

    /// The time of `ns` nanoseconds.
    pub fn from_ns(ns: u64) -> Self {
        // The remainder of a division by 1e9 always fits in u32.
        Self {
            sec: ns / 1_000_000_000,
            nsec: u32::try_from(ns % 1_000_000_000).unwrap_or(0),
        }
    }
}

/// Body axes of an `accalign.Imu` message.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Axes {
    /// Forward-left-up (ROS REP-103); orientation is body FLU in world ENU.
    #[default]
    #[serde(rename = "FLU")]
    Flu,
    /// Forward-right-down; orientation is body FRD in local NED.
    #[serde(rename = "FRD")]
    Frd,
}

impl Axes {
    /// `"FLU"` or `"FRD"`, as serialised.
    pub fn name(self) -> &'static str {
        match self {
            Axes::Flu => "FLU",
            Axes::Frd => "FRD",
        }
    }
}

/// `accalign.Imu`: field names of `sensor_msgs/msg/Imu`, stamp as `{sec, nsec}`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JsonImu {
    /// Sample time; `None` or zero → MCAP log time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timestamp: Option<JsonTime>,
    /// Body frame name.
    #[serde(default)]
    pub frame_id: String,
    /// Axes of the vectors and of the orientation's body (default FLU).
    #[serde(default)]
    pub axes: Axes,
    /// Body in world (ENU for FLU, NED for FRD); optional.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<Quaternion>,
    /// Row-major 3×3 (rad²); `[0] == -1` → no orientation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation_covariance: Option<[f64; 9]>,
    /// Angular rate in body axes (rad/s); absent when the message carries increments.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angular_velocity: Option<Vector3>,
    /// Row-major 3×3 ((rad/s)²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angular_velocity_covariance: Option<[f64; 9]>,
    /// Specific force in body axes (m/s²); absent when the message carries increments.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_acceleration: Option<Vector3>,
    /// Row-major 3×3 ((m/s²)²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_acceleration_covariance: Option<[f64; 9]>,
    /// Velocity increment `∫ f dt` over the interval ending at the stamp, body axes (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta_v: Option<Vector3>,
    /// Angle increment `∫ ω dt` over the same interval, body axes (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta_theta: Option<Vector3>,
    /// Length of the interval (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interval_s: Option<f64>,
}

impl JsonImu {
    /// The orientation, unless absent or flagged unavailable (`orientation_covariance[0] == -1`).
    pub fn orientation_estimate(&self) -> Option<Quaternion> {
        let flagged_absent = self.orientation_covariance.is_some_and(|c| c[0] == -1.0);
        self.orientation.filter(|_| !flagged_absent)
    }
}

/// Three components along north, east, down.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Ned3 {
    /// North component.
    pub north: f64,
    /// East component.
    pub east: f64,
    /// Down component.
    pub down: f64,
}

impl Ned3 {
    /// The components of a NED vector.
    pub fn from_core(v: &Vector<Ned>) -> Self {
        Self {
            north: v.north(),
            east: v.east(),
            down: v.down(),
        }
    }
}

/// `accalign.NavState`: a navigation solution (frames NED and body FRD).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NavState {
    /// Validity time; `None` or zero → MCAP log time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timestamp: Option<JsonTime>,
    /// Body frame name.
    #[serde(default)]
    pub frame_id: String,
    /// Geodetic latitude (deg).
    pub latitude: f64,
    /// Longitude (deg).
    pub longitude: f64,
    /// Height above the WGS-84 ellipsoid (m).
    pub height: f64,
    /// Velocity relative to the Earth in NED (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_ned: Option<Ned3>,
    /// dv^n/dt in NED (m/s²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration_ned: Option<Ned3>,
    /// q_nb: body FRD → NED, Hamilton `(x, y, z, w)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attitude: Option<Quaternion>,
}

/// `foxglove.LocationFix` (JSON): a GNSS fix.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LocationFix {
    /// Fix time; `None` or zero → MCAP log time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timestamp: Option<JsonTime>,
    /// Antenna frame.
    #[serde(default)]
    pub frame_id: String,
    /// Latitude (deg).
    pub latitude: f64,
    /// Longitude (deg).
    pub longitude: f64,
    /// Altitude (m), taken as height above the WGS-84 ellipsoid.
    pub altitude: f64,
    /// Row-major 3×3 covariance in ENU (m²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_covariance: Option<[f64; 9]>,
    /// 0 UNKNOWN, 1 APPROXIMATED, 2 DIAGONAL_KNOWN, 3 KNOWN.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_covariance_type: Option<u8>,
}

/// `accalign.Gravimeter`: one reading of a scalar gravimeter (the upward specific force, in
/// the unit `--gravimeter-units` names).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JsonGravimeter {
    /// Time of the reading; absent: the log time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timestamp: Option<JsonTime>,
    /// The reading.
    pub value: f64,
}

impl JsonMessage for JsonGravimeter {
    const SCHEMA: JsonSchemaDoc = schemas::ACCALIGN_GRAVIMETER;
}
impl JsonMessage for JsonImu {
    const SCHEMA: JsonSchemaDoc = schemas::ACCALIGN_IMU;
}
impl JsonMessage for NavState {
    const SCHEMA: JsonSchemaDoc = schemas::ACCALIGN_NAV_STATE;
}
impl JsonMessage for LocationFix {
    const SCHEMA: JsonSchemaDoc = schemas::FOXGLOVE_LOCATION_FIX;
}
