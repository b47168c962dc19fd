//! Which message types the tool reads, which input role each can serve (conventions §4 table), the
//! frame each is taken to be in, and the one dispatching decoder [`MessageKind::decode`].

use std::fmt;

use super::DecodeError;
use super::json::{JsonImu, JsonMessage, LocationFix, NavState};
use super::ros::{
    Imu, NavSatFix, Odometry, PoseStamped, QuaternionStamped, RosMessage, TwistStamped,
};
use super::sample::{self, AttitudeSample, ImuSample, PositionSample, Rejection, VelocitySample};

/// What an input channel is used for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Role {
    /// The accelerometer/gyro triad to compensate.
    Imu,
    /// Geodetic position.
    Position,
    /// Velocity relative to the Earth.
    Velocity,
    /// Reference attitude `C_b^n`.
    Attitude,
}

impl Role {
    /// All roles, in display order.
    pub const ALL: [Role; 4] = [Role::Imu, Role::Position, Role::Velocity, Role::Attitude];

    /// Lower-case name (`"imu"`, `"position"`, …).
    pub fn name(self) -> &'static str {
        match self {
            Role::Imu => "imu",
            Role::Position => "position",
            Role::Velocity => "velocity",
            Role::Attitude => "attitude",
        }
    }

    /// The command-line flag that picks this role's channel.
    pub fn flag(self) -> &'static str {
        match self {
            Role::Imu => "--imu-topic",
            Role::Position => "--fix-topic",
            Role::Velocity => "--velocity-topic",
            Role::Attitude => "--attitude-topic",
        }
    }

    const fn bit(self) -> u8 {
        match self {
            Role::Imu => 1,
            Role::Position => 2,
            Role::Velocity => 4,
            Role::Attitude => 8,
        }
    }
}

impl serde::Serialize for Role {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A set of roles (one channel may serve several: an Odometry gives velocity and attitude).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct RoleSet(u8);

impl RoleSet {
    /// The empty set.
    pub const EMPTY: RoleSet = RoleSet(0);

    /// Adds `role`.
    pub fn insert(&mut self, role: Role) {
        self.0 |= role.bit();
    }

    /// True when `role` is in the set.
    pub fn contains(self, role: Role) -> bool {
        self.0 & role.bit() != 0
    }

    /// True when no role is in the set.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The roles in the set, in [`Role::ALL`] order.
    pub fn iter(self) -> impl Iterator<Item = Role> {
        Role::ALL.into_iter().filter(move |r| self.contains(*r))
    }
}

impl FromIterator<Role> for RoleSet {
    fn from_iter<I: IntoIterator<Item = Role>>(iter: I) -> Self {
        let mut set = RoleSet::EMPTY;
        iter.into_iter().for_each(|r| set.insert(r));
        set
    }
}

/// A decodable input message type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MessageKind {
    /// `sensor_msgs/msg/Imu` (cdr).
    RosImu,
    /// `sensor_msgs/msg/NavSatFix` (cdr).
    RosNavSatFix,
    /// `geometry_msgs/msg/TwistStamped` (cdr).
    RosTwistStamped,
    /// `geometry_msgs/msg/QuaternionStamped` (cdr).
    RosQuaternionStamped,
    /// `geometry_msgs/msg/PoseStamped` (cdr).
    RosPoseStamped,
    /// `nav_msgs/msg/Odometry` (cdr).
    RosOdometry,
    /// `accalign.Imu` (json).
    JsonImu,
    /// `accalign.NavState` (json).
    JsonNavState,
    /// `foxglove.LocationFix` (json).
    JsonLocationFix,
}

/// Splits `pkg/Type` or `pkg/msg/Type` into `(pkg, Type)`.
fn ros_name_parts(name: &str) -> Option<(&str, &str)> {
    let mut it = name.split('/');
    match (it.next(), it.next(), it.next(), it.next()) {
        (Some(pkg), Some(ty), None, None) => Some((pkg, ty)),
        (Some(pkg), Some("msg"), Some(ty), None) => Some((pkg, ty)),
        _ => None,
    }
}

impl MessageKind {
    /// Every kind.
    pub const ALL: [MessageKind; 9] = [
        MessageKind::RosImu,
        MessageKind::RosNavSatFix,
        MessageKind::RosTwistStamped,
        MessageKind::RosQuaternionStamped,
        MessageKind::RosPoseStamped,
        MessageKind::RosOdometry,
        MessageKind::JsonImu,
        MessageKind::JsonNavState,
        MessageKind::JsonLocationFix,
    ];

    /// Canonical schema name.
    pub fn schema_name(self) -> &'static str {
        match self {
            MessageKind::RosImu => Imu::TYPE_NAME,
            MessageKind::RosNavSatFix => NavSatFix::TYPE_NAME,
            MessageKind::RosTwistStamped => TwistStamped::TYPE_NAME,
            MessageKind::RosQuaternionStamped => QuaternionStamped::TYPE_NAME,
            MessageKind::RosPoseStamped => PoseStamped::TYPE_NAME,
            MessageKind::RosOdometry => Odometry::TYPE_NAME,
            MessageKind::JsonImu => JsonImu::SCHEMA.name,
            MessageKind::JsonNavState => NavState::SCHEMA.name,
            MessageKind::JsonLocationFix => LocationFix::SCHEMA.name,
        }
    }

    /// True for the ROS 2 CDR kinds, false for JSON.
    pub fn is_ros(self) -> bool {
        !matches!(
            self,
            MessageKind::JsonImu | MessageKind::JsonNavState | MessageKind::JsonLocationFix
        )
    }

    /// The kind of a channel from its schema name (`pkg/Type` or `pkg/msg/Type` for ROS), schema
    /// encoding and message encoding; the error says why the channel cannot be decoded.
    pub fn from_channel(
        schema_name: &str,
        schema_encoding: &str,
        message_encoding: &str,
    ) -> Result<Self, String> {
        let ros = ros_name_parts(schema_name);
        let kind = Self::ALL.into_iter().find(|k| {
            if k.is_ros() {
                ros.is_some() && ros == ros_name_parts(k.schema_name())
            } else {
                schema_name == k.schema_name()
            }
        });
        let Some(kind) = kind else {
            return Err(format!("schema '{schema_name}' is not one accalign reads"));
        };
        let (want_message, schema_ok) = if kind.is_ros() {
            ("cdr", matches!(schema_encoding, "ros2msg" | "ros2idl" | ""))
        } else {
            ("json", matches!(schema_encoding, "jsonschema" | ""))
        };
        if message_encoding != want_message {
            return Err(format!(
                "schema '{schema_name}' with message encoding '{message_encoding}' (only '{want_message}' is read)"
            ));
        }
        if !schema_ok {
            return Err(format!(
                "schema '{schema_name}' has unexpected schema encoding '{schema_encoding}'"
            ));
        }
        Ok(kind)
    }

    /// Roles this kind can serve.
    pub fn roles(self) -> RoleSet {
        use Role::*;
        let roles: &[Role] = match self {
            MessageKind::RosImu | MessageKind::JsonImu => &[Imu, Attitude],
            MessageKind::RosNavSatFix | MessageKind::JsonLocationFix => &[Position],
            MessageKind::RosTwistStamped => &[Velocity],
            MessageKind::RosQuaternionStamped | MessageKind::RosPoseStamped => &[Attitude],
            MessageKind::RosOdometry => &[Velocity, Attitude],
            MessageKind::JsonNavState => &[Position, Velocity, Attitude],
        };
        roles.iter().copied().collect()
    }

    /// Preference when several channels could serve `role` (lower wins; equal → ambiguous).
    /// The navigation solution beats raw sources; an IMU's own orientation comes last.
    pub fn priority(self, role: Role) -> u8 {
        match (role, self) {
            (Role::Velocity, MessageKind::JsonNavState) => 0,
            (Role::Velocity, MessageKind::RosTwistStamped) => 1,
            (Role::Velocity, MessageKind::RosOdometry) => 2,
            (Role::Attitude, MessageKind::JsonNavState) => 0,
            (Role::Attitude, MessageKind::RosQuaternionStamped) => 1,
            (Role::Attitude, MessageKind::RosPoseStamped) => 2,
            (Role::Attitude, MessageKind::RosOdometry) => 3,
            (Role::Attitude, MessageKind::RosImu | MessageKind::JsonImu) => 4,
            _ => 0,
        }
    }

    /// The frame (and units) the channel's data is taken to be in for `role` (conventions §4).
    pub fn frame_note(self, role: Role) -> &'static str {
        match (role, self) {
            (Role::Imu, MessageKind::RosImu) => {
                "specific force (m/s²) and angular rate (rad/s) in body FLU axes of header.frame_id (REP-103/145), converted to FRD"
            }
            (Role::Imu, _) => {
                "specific force (m/s²) and angular rate (rad/s) in the body axes named by the message field 'axes' (default FLU), converted to FRD"
            }
            (Role::Position, MessageKind::RosNavSatFix) => {
                "WGS-84 latitude/longitude (deg), altitude above the ellipsoid (m); NO_FIX samples rejected"
            }
            (Role::Position, MessageKind::JsonLocationFix) => {
                "WGS-84 latitude/longitude (deg), altitude taken as height above the ellipsoid (m)"
            }
            (Role::Position, _) => {
                "WGS-84 latitude/longitude (deg), height above the ellipsoid (m)"
            }
            (Role::Velocity, MessageKind::RosTwistStamped) => {
                "twist.linear (m/s) in the ENU world frame of header.frame_id, converted to NED"
            }
            (Role::Velocity, MessageKind::RosOdometry) => {
                "twist.linear (m/s) in the body axes of child_frame_id (FLU), converted to FRD; rotated into NED with the attitude"
            }
            (Role::Velocity, _) => "velocity_ned (m/s) and acceleration_ned (m/s²) in NED",
            (Role::Attitude, MessageKind::RosOdometry) => {
                "pose orientation of body FLU in header.frame_id, taken as ENU (a local odometry frame is often not geo-referenced: heading may be offset)"
            }
            (Role::Attitude, MessageKind::JsonNavState) => "attitude q_nb: body FRD to NED",
            (Role::Attitude, MessageKind::RosImu) => {
                "orientation of another IMU: body FLU in world ENU"
            }
            (Role::Attitude, MessageKind::JsonImu) => {
                "orientation of another IMU: body FLU in ENU or FRD in NED per its 'axes'"
            }
            (Role::Attitude, _) => "orientation of body FLU in header.frame_id, taken as ENU",
        }
    }

    /// Decodes one message and converts it for each role in `roles` (roles this kind cannot
    /// serve are ignored). Malformed bytes are a [`DecodeError`]; unusable values are
    /// [`Rejection`]s inside the [`Decoded`].
    pub fn decode(
        self,
        data: &[u8],
        log_time_ns: u64,
        roles: RoleSet,
    ) -> Result<Decoded, DecodeError> {
        let t = log_time_ns;
        let want = |role| roles.contains(role);
        Ok(match self {
            MessageKind::RosImu => {
                let m = Imu::decode(data)?;
                Decoded {
                    imu: want(Role::Imu).then(|| sample::imu_from_ros(&m, t)),
                    attitude: want(Role::Attitude).then(|| sample::attitude_from_ros_imu(&m, t)),
                    ..Decoded::default()
                }
            }
            MessageKind::JsonImu => {
                let m = JsonImu::decode(data)?;
                Decoded {
                    imu: want(Role::Imu).then(|| sample::imu_from_json(&m, t)),
                    attitude: want(Role::Attitude).then(|| sample::attitude_from_json_imu(&m, t)),
                    ..Decoded::default()
                }
            }
            MessageKind::RosNavSatFix => {
                let m = NavSatFix::decode(data)?;
                Decoded {
                    position: want(Role::Position)
                        .then(|| sample::position_from_nav_sat_fix(&m, t)),
                    ..Decoded::default()
                }
            }
            MessageKind::JsonLocationFix => {
                let m = LocationFix::decode(data)?;
                Decoded {
                    position: want(Role::Position)
                        .then(|| sample::position_from_location_fix(&m, t)),
                    ..Decoded::default()
                }
            }
            MessageKind::RosTwistStamped => {
                let m = TwistStamped::decode(data)?;
                Decoded {
                    velocity: want(Role::Velocity)
                        .then(|| sample::velocity_from_twist_stamped(&m, t)),
                    ..Decoded::default()
                }
            }
            MessageKind::RosQuaternionStamped => {
                let m = QuaternionStamped::decode(data)?;
                Decoded {
                    attitude: want(Role::Attitude)
                        .then(|| sample::attitude_from_quaternion_stamped(&m, t)),
                    ..Decoded::default()
                }
            }
            MessageKind::RosPoseStamped => {
                let m = PoseStamped::decode(data)?;
                Decoded {
                    attitude: want(Role::Attitude)
                        .then(|| sample::attitude_from_pose_stamped(&m, t)),
                    ..Decoded::default()
                }
            }
            MessageKind::RosOdometry => {
                let m = Odometry::decode(data)?;
                Decoded {
                    velocity: want(Role::Velocity).then(|| sample::velocity_from_odometry(&m, t)),
                    attitude: want(Role::Attitude).then(|| sample::attitude_from_odometry(&m, t)),
                    ..Decoded::default()
                }
            }
            MessageKind::JsonNavState => {
                let m = NavState::decode(data)?;
                Decoded {
                    position: want(Role::Position).then(|| sample::position_from_nav_state(&m, t)),
                    velocity: want(Role::Velocity).then(|| sample::velocity_from_nav_state(&m, t)),
                    attitude: want(Role::Attitude).then(|| sample::attitude_from_nav_state(&m, t)),
                    ..Decoded::default()
                }
            }
        })
    }
}

impl fmt::Display for MessageKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.schema_name())
    }
}

/// The samples one message gave, one slot per role: `None` when the role was not asked of this
/// channel, `Some(Err(_))` when the message could not serve it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Decoded {
    /// IMU sample (body FRD).
    pub imu: Option<Result<ImuSample, Rejection>>,
    /// Position sample.
    pub position: Option<Result<PositionSample, Rejection>>,
    /// Velocity sample.
    pub velocity: Option<Result<VelocitySample, Rejection>>,
    /// Attitude sample.
    pub attitude: Option<Result<AttitudeSample, Rejection>>,
}

impl Decoded {
    /// True when no role was asked of the message.
    pub fn is_empty(&self) -> bool {
        self.imu.is_none()
            && self.position.is_none()
            && self.velocity.is_none()
            && self.attitude.is_none()
    }

    /// The rejections, with the role each concerns.
    pub fn rejections(&self) -> impl Iterator<Item = (Role, Rejection)> + '_ {
        fn rej<T>(role: Role, slot: &Option<Result<T, Rejection>>) -> Option<(Role, Rejection)> {
            match slot {
                Some(Err(r)) => Some((role, *r)),
                _ => None,
            }
        }
        [
            rej(Role::Imu, &self.imu),
            rej(Role::Position, &self.position),
            rej(Role::Velocity, &self.velocity),
            rej(Role::Attitude, &self.attitude),
        ]
        .into_iter()
        .flatten()
    }

    /// Time (ns) of the first usable sample, if any (all samples of one message share it).
    pub fn sample_time_ns(&self) -> Option<u64> {
        let imu = self
            .imu
            .as_ref()
            .and_then(|r| r.as_ref().ok())
            .map(|s| s.time.time_ns);
        let pos = self
            .position
            .as_ref()
            .and_then(|r| r.as_ref().ok())
            .map(|s| s.time.time_ns);
        let vel = self
            .velocity
            .as_ref()
            .and_then(|r| r.as_ref().ok())
            .map(|s| s.time.time_ns);
        let att = self
            .attitude
            .as_ref()
            .and_then(|r| r.as_ref().ok())
            .map(|s| s.time.time_ns);
        imu.or(pos).or(vel).or(att)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_ros_spellings_and_encodings() {
        assert_eq!(
            MessageKind::from_channel("sensor_msgs/Imu", "ros2msg", "cdr"),
            Ok(MessageKind::RosImu)
        );
        assert_eq!(
            MessageKind::from_channel("sensor_msgs/msg/Imu", "ros2idl", "cdr"),
            Ok(MessageKind::RosImu)
        );
        assert!(MessageKind::from_channel("sensor_msgs/msg/Imu", "protobuf", "protobuf").is_err());
        assert!(MessageKind::from_channel("sensor_msgs/srv/Imu", "ros2msg", "cdr").is_err());
        assert_eq!(
            MessageKind::from_channel("accalign.Imu", "jsonschema", "json"),
            Ok(MessageKind::JsonImu)
        );
        assert!(MessageKind::from_channel("accalign.Imu", "jsonschema", "cdr").is_err());
    }
}
