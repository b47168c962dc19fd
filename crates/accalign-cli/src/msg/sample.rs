//! Frame-typed samples: what the decoded messages mean in the core's frames (conventions §1, §4).
//!
//! This is the I/O boundary where ROS frames become the core's: world ENU → NED with
//! [`enu_to_ned`], body FLU → FRD with [`flu_to_frd`], ROS orientations (body FLU in world ENU)
//! → `C_b^n` with [`body_to_ned_from_ros`]. A message that decodes but cannot be used (no GNSS
//! fix, non-finite values, a zero quaternion) gives a [`Rejection`], which the input stream
//! counts by reason instead of failing.

use accalign_core::frames::{
    Body, Enu, Flu, Ned, Rotation, Vector, body_to_ned_from_ros, enu_to_ned, flu_to_frd,
};

use super::json::{Axes, JsonImu, LocationFix, NavState};
use super::ros::{self, Imu, NavSatFix, Odometry, PoseStamped, QuaternionStamped, TwistStamped};

/// Where the time of a sample came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimeSource {
    /// The message's own stamp (`header.stamp` or `timestamp`).
    Stamp,
    /// The MCAP log time, because the message had no (valid, non-zero) stamp.
    LogTime,
}

/// Time of a sample (ns, on the clock of the message stamps, usually the Unix epoch).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleTime {
    /// Nanoseconds.
    pub time_ns: u64,
    /// Stamp or log time.
    pub source: TimeSource,
}

impl SampleTime {
    /// The stamp when there is one, else the MCAP log time.
    pub fn from_stamp_or_log(stamp_ns: Option<u64>, log_time_ns: u64) -> Self {
        match stamp_ns {
            Some(time_ns) => Self {
                time_ns,
                source: TimeSource::Stamp,
            },
            None => Self {
                time_ns: log_time_ns,
                source: TimeSource::LogTime,
            },
        }
    }
}

/// Why a well-formed message gave no usable sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum Rejection {
    /// A GNSS sample with status NO_FIX.
    NoFix,
    /// A value needed is NaN or infinite (the field is named).
    NonFinite(&'static str),
    /// A latitude outside [−90°, 90°].
    LatitudeOutOfRange,
    /// A quaternion of zero or non-finite norm.
    InvalidQuaternion,
    /// An IMU message used for attitude carries no orientation (`orientation_covariance[0] == -1`).
    NoOrientation,
    /// An `accalign.NavState` used for velocity carries no `velocity_ned`.
    NoVelocity,
    /// An `accalign.Imu` with neither rates nor increments (or a non-positive interval).
    NoMeasurement,
}

impl Rejection {
    /// Stable snake-case key for summaries (`"no_fix"`, `"non_finite"`, …).
    pub fn key(&self) -> &'static str {
        match self {
            Rejection::NoFix => "no_fix",
            Rejection::NonFinite(_) => "non_finite",
            Rejection::LatitudeOutOfRange => "latitude_out_of_range",
            Rejection::InvalidQuaternion => "invalid_quaternion",
            Rejection::NoOrientation => "no_orientation",
            Rejection::NoVelocity => "no_velocity",
            Rejection::NoMeasurement => "no_measurement",
        }
    }
}

/// One IMU sample in the core's body frame (FRD).
#[derive(Clone, Debug, PartialEq)]
pub struct ImuSample {
    /// Sample time.
    pub time: SampleTime,
    /// Body frame name of the message.
    pub frame_id: String,
    /// Axes of the input message (FLU for ROS): results written back use these axes.
    pub sensor_axes: Axes,
    /// Specific force `f^b` in FRD (m/s²); a level triad at rest reads `(0, 0, −g)`.
    pub specific_force_mps2: Vector<Body>,
    /// Angular rate `ω_ib^b` in FRD (rad/s).
    pub angular_rate_radps: Vector<Body>,
    /// `C_b^n` when the message carries an orientation estimate.
    pub attitude: Option<Rotation<Body, Ned>>,
    /// The increments when the message carries them (the rates are then their means and the
    /// time the middle of the interval).
    pub increment: Option<Increment>,
}

/// Velocity and angle increments of an integrating IMU over one interval (conventions §4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Increment {
    /// `∫ f dt` (m/s, FRD).
    pub delta_v: Vector<Body>,
    /// `∫ ω dt` (rad, FRD).
    pub delta_theta: Vector<Body>,
    /// Length of the interval (s).
    pub interval_s: f64,
}

/// GNSS fix status of a position sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FixStatus {
    /// A fix (NavSatFix status 0, 1 or 2, or a value of a newer distribution other than NO_FIX).
    Fix(i8),
    /// The message type has no status (NavState, LocationFix).
    NotReported,
}

/// A geodetic position (WGS-84).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeoPosition {
    /// Geodetic latitude (rad), in [−π/2, π/2].
    pub lat_rad: f64,
    /// Longitude (rad).
    pub lon_rad: f64,
    /// Height above the WGS-84 ellipsoid (m).
    pub h_m: f64,
}

impl GeoPosition {
    /// From degrees and metres, checking finiteness and the latitude range.
    pub fn from_degrees(lat_deg: f64, lon_deg: f64, h_m: f64) -> Result<Self, Rejection> {
        finite(lat_deg, "latitude")?;
        finite(lon_deg, "longitude")?;
        finite(h_m, "altitude")?;
        if !(-90.0..=90.0).contains(&lat_deg) {
            return Err(Rejection::LatitudeOutOfRange);
        }
        Ok(Self {
            lat_rad: lat_deg.to_radians(),
            lon_rad: lon_deg.to_radians(),
            h_m,
        })
    }
}

/// One position sample.
#[derive(Clone, Debug, PartialEq)]
pub struct PositionSample {
    /// Sample time.
    pub time: SampleTime,
    /// Antenna / body frame name.
    pub frame_id: String,
    /// The position.
    pub position: GeoPosition,
    /// Fix status.
    pub status: FixStatus,
}

/// A velocity in the frame the message gives it in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Velocity {
    /// Relative to the Earth, NED axes (m/s): TwistStamped (converted from ENU), NavState.
    Ned(Vector<Ned>),
    /// Relative to the Earth, body FRD axes (m/s): Odometry twist (converted from FLU); must be
    /// rotated with the attitude (`C_b^n v^b`) before use.
    Body(Vector<Body>),
}

/// One velocity sample.
#[derive(Clone, Debug, PartialEq)]
pub struct VelocitySample {
    /// Sample time.
    pub time: SampleTime,
    /// Frame of the velocity as named by the message (`header.frame_id`, Odometry's
    /// `child_frame_id`).
    pub frame_id: String,
    /// The velocity.
    pub velocity: Velocity,
    /// `dv^n/dt` in NED (m/s²) when the message carries it (NavState).
    pub accel_ned_mps2: Option<Vector<Ned>>,
}

/// One attitude sample.
#[derive(Clone, Debug, PartialEq)]
pub struct AttitudeSample {
    /// Sample time.
    pub time: SampleTime,
    /// World frame the orientation was given in (`header.frame_id`).
    pub frame_id: String,
    /// `C_b^n` (body FRD → NED).
    pub body_to_ned: Rotation<Body, Ned>,
}

fn finite(v: f64, field: &'static str) -> Result<f64, Rejection> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Rejection::NonFinite(field))
    }
}

fn finite_vec(v: &ros::Vector3, field: &'static str) -> Result<(), Rejection> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Rejection::NonFinite(field))
    }
}

/// `C_b^n` from a ROS quaternion of body FLU in world ENU.
pub fn attitude_from_ros_quaternion(q: &ros::Quaternion) -> Result<Rotation<Body, Ned>, Rejection> {
    let c_flu_enu = Rotation::<Flu, Enu>::from_quaternion_wxyz(q.w, q.x, q.y, q.z)
        .ok_or(Rejection::InvalidQuaternion)?;
    Ok(body_to_ned_from_ros(&c_flu_enu))
}

/// `C_b^n` from a quaternion `q_nb` of body FRD in NED.
pub fn attitude_from_ned_quaternion(q: &ros::Quaternion) -> Result<Rotation<Body, Ned>, Rejection> {
    Rotation::<Body, Ned>::from_quaternion_wxyz(q.w, q.x, q.y, q.z)
        .ok_or(Rejection::InvalidQuaternion)
}

/// A body-axes vector of a message with `axes`, in FRD.
fn body_vector(v: &ros::Vector3, axes: Axes) -> Vector<Body> {
    match axes {
        Axes::Flu => flu_to_frd() * v.to_core::<Flu>(),
        Axes::Frd => v.to_core::<Body>(),
    }
}

fn attitude_for_axes(q: &ros::Quaternion, axes: Axes) -> Result<Rotation<Body, Ned>, Rejection> {
    match axes {
        Axes::Flu => attitude_from_ros_quaternion(q),
        Axes::Frd => attitude_from_ned_quaternion(q),
    }
}

/// Shared conversion of the IMU fields (ROS or JSON).
fn imu_sample(
    time: SampleTime,
    frame_id: &str,
    axes: Axes,
    accel: &ros::Vector3,
    gyro: &ros::Vector3,
    orientation: Option<&ros::Quaternion>,
) -> Result<ImuSample, Rejection> {
    finite_vec(accel, "linear_acceleration")?;
    finite_vec(gyro, "angular_velocity")?;
    Ok(ImuSample {
        time,
        frame_id: frame_id.to_owned(),
        sensor_axes: axes,
        specific_force_mps2: body_vector(accel, axes),
        angular_rate_radps: body_vector(gyro, axes),
        attitude: orientation.and_then(|q| attitude_for_axes(q, axes).ok()),
        increment: None,
    })
}

/// `sensor_msgs/msg/Imu` (body FLU) → IMU sample (FRD). The orientation is used when
/// `orientation_covariance[0] != -1` and it is a valid quaternion.
pub fn imu_from_ros(m: &Imu, log_time_ns: u64) -> Result<ImuSample, Rejection> {
    let time = SampleTime::from_stamp_or_log(m.header.stamp.to_ns(), log_time_ns);
    let q = m.has_orientation().then_some(&m.orientation);
    imu_sample(
        time,
        &m.header.frame_id,
        Axes::Flu,
        &m.linear_acceleration,
        &m.angular_velocity,
        q,
    )
}

/// `accalign.Imu` (axes per its `axes` field) → IMU sample (FRD). A message with `delta_v`,
/// `delta_theta` and `interval_s` is used as increments: the rates are their means and the
/// sample's time the middle of the interval (conventions §4, theory §12.1).
pub fn imu_from_json(m: &JsonImu, log_time_ns: u64) -> Result<ImuSample, Rejection> {
    let time = SampleTime::from_stamp_or_log(m.timestamp.and_then(|t| t.to_ns()), log_time_ns);
    let q = m.orientation_estimate();
    if let (Some(dv), Some(dth), Some(dt)) = (&m.delta_v, &m.delta_theta, m.interval_s) {
        return increment_sample(time, m, dv, dth, dt, q.as_ref());
    }
    let (Some(f), Some(w)) = (&m.linear_acceleration, &m.angular_velocity) else {
        return Err(Rejection::NoMeasurement);
    };
    imu_sample(time, &m.frame_id, m.axes, f, w, q.as_ref())
}

fn increment_sample(
    end: SampleTime,
    m: &JsonImu,
    dv: &ros::Vector3,
    dth: &ros::Vector3,
    interval_s: f64,
    q: Option<&ros::Quaternion>,
) -> Result<ImuSample, Rejection> {
    finite_vec(dv, "delta_v")?;
    finite_vec(dth, "delta_theta")?;
    if !(interval_s.is_finite() && interval_s > 0.0 && interval_s < 10.0) {
        return Err(Rejection::NoMeasurement);
    }
    let half_ns = (interval_s * 0.5e9).round() as u64;
    let time = SampleTime {
        time_ns: end.time_ns.saturating_sub(half_ns),
        ..end
    };
    let (delta_v, delta_theta) = (body_vector(dv, m.axes), body_vector(dth, m.axes));
    Ok(ImuSample {
        time,
        frame_id: m.frame_id.clone(),
        sensor_axes: m.axes,
        specific_force_mps2: delta_v * (1.0 / interval_s),
        angular_rate_radps: delta_theta * (1.0 / interval_s),
        attitude: q.and_then(|q| attitude_for_axes(q, m.axes).ok()),
        increment: Some(Increment {
            delta_v,
            delta_theta,
            interval_s,
        }),
    })
}

/// `sensor_msgs/msg/NavSatFix` → position; NO_FIX samples are rejected.
pub fn position_from_nav_sat_fix(
    m: &NavSatFix,
    log_time_ns: u64,
) -> Result<PositionSample, Rejection> {
    if m.status.status == ros::NavSatStatus::STATUS_NO_FIX {
        return Err(Rejection::NoFix);
    }
    Ok(PositionSample {
        time: SampleTime::from_stamp_or_log(m.header.stamp.to_ns(), log_time_ns),
        frame_id: m.header.frame_id.clone(),
        position: GeoPosition::from_degrees(m.latitude, m.longitude, m.altitude)?,
        status: FixStatus::Fix(m.status.status),
    })
}

/// `accalign.NavState` → position.
pub fn position_from_nav_state(
    m: &NavState,
    log_time_ns: u64,
) -> Result<PositionSample, Rejection> {
    Ok(PositionSample {
        time: SampleTime::from_stamp_or_log(m.timestamp.and_then(|t| t.to_ns()), log_time_ns),
        frame_id: m.frame_id.clone(),
        position: GeoPosition::from_degrees(m.latitude, m.longitude, m.height)?,
        status: FixStatus::NotReported,
    })
}

/// `foxglove.LocationFix` → position (altitude taken as height above the ellipsoid).
pub fn position_from_location_fix(
    m: &LocationFix,
    log_time_ns: u64,
) -> Result<PositionSample, Rejection> {
    Ok(PositionSample {
        time: SampleTime::from_stamp_or_log(m.timestamp.and_then(|t| t.to_ns()), log_time_ns),
        frame_id: m.frame_id.clone(),
        position: GeoPosition::from_degrees(m.latitude, m.longitude, m.altitude)?,
        status: FixStatus::NotReported,
    })
}

/// `geometry_msgs/msg/TwistStamped` (linear in world ENU) → NED velocity.
pub fn velocity_from_twist_stamped(
    m: &TwistStamped,
    log_time_ns: u64,
) -> Result<VelocitySample, Rejection> {
    finite_vec(&m.twist.linear, "twist.linear")?;
    Ok(VelocitySample {
        time: SampleTime::from_stamp_or_log(m.header.stamp.to_ns(), log_time_ns),
        frame_id: m.header.frame_id.clone(),
        velocity: Velocity::Ned(enu_to_ned() * m.twist.linear.to_core::<Enu>()),
        accel_ned_mps2: None,
    })
}

/// `nav_msgs/msg/Odometry` twist (linear in `child_frame_id` body FLU) → body FRD velocity.
pub fn velocity_from_odometry(m: &Odometry, log_time_ns: u64) -> Result<VelocitySample, Rejection> {
    let linear = &m.twist.twist.linear;
    finite_vec(linear, "twist.twist.linear")?;
    Ok(VelocitySample {
        time: SampleTime::from_stamp_or_log(m.header.stamp.to_ns(), log_time_ns),
        frame_id: m.child_frame_id.clone(),
        velocity: Velocity::Body(flu_to_frd() * linear.to_core::<Flu>()),
        accel_ned_mps2: None,
    })
}

fn ned(v: &super::json::Ned3, field: &'static str) -> Result<Vector<Ned>, Rejection> {
    let out = Vector::<Ned>::new(v.north, v.east, v.down);
    if out.is_finite() {
        Ok(out)
    } else {
        Err(Rejection::NonFinite(field))
    }
}

/// `accalign.NavState` → NED velocity and, when present, `dv^n/dt`.
pub fn velocity_from_nav_state(
    m: &NavState,
    log_time_ns: u64,
) -> Result<VelocitySample, Rejection> {
    let v = m.velocity_ned.as_ref().ok_or(Rejection::NoVelocity)?;
    let accel = m
        .acceleration_ned
        .as_ref()
        .map(|a| ned(a, "acceleration_ned"))
        .transpose()?;
    Ok(VelocitySample {
        time: SampleTime::from_stamp_or_log(m.timestamp.and_then(|t| t.to_ns()), log_time_ns),
        frame_id: m.frame_id.clone(),
        velocity: Velocity::Ned(ned(v, "velocity_ned")?),
        accel_ned_mps2: accel,
    })
}

fn attitude_sample(
    stamp: Option<u64>,
    log_time_ns: u64,
    frame_id: &str,
    body_to_ned: Result<Rotation<Body, Ned>, Rejection>,
) -> Result<AttitudeSample, Rejection> {
    Ok(AttitudeSample {
        time: SampleTime::from_stamp_or_log(stamp, log_time_ns),
        frame_id: frame_id.to_owned(),
        body_to_ned: body_to_ned?,
    })
}

/// `geometry_msgs/msg/QuaternionStamped` (body FLU in a world frame taken as ENU) → `C_b^n`.
pub fn attitude_from_quaternion_stamped(
    m: &QuaternionStamped,
    log_time_ns: u64,
) -> Result<AttitudeSample, Rejection> {
    let c = attitude_from_ros_quaternion(&m.quaternion);
    attitude_sample(m.header.stamp.to_ns(), log_time_ns, &m.header.frame_id, c)
}

/// `geometry_msgs/msg/PoseStamped` orientation (body FLU in a world frame taken as ENU) → `C_b^n`.
pub fn attitude_from_pose_stamped(
    m: &PoseStamped,
    log_time_ns: u64,
) -> Result<AttitudeSample, Rejection> {
    let c = attitude_from_ros_quaternion(&m.pose.orientation);
    attitude_sample(m.header.stamp.to_ns(), log_time_ns, &m.header.frame_id, c)
}

/// `nav_msgs/msg/Odometry` pose orientation (body FLU in `header.frame_id`, taken as ENU; a local
/// odometry frame is often not geo-referenced, so its heading may be offset) → `C_b^n`.
pub fn attitude_from_odometry(m: &Odometry, log_time_ns: u64) -> Result<AttitudeSample, Rejection> {
    let c = attitude_from_ros_quaternion(&m.pose.pose.orientation);
    attitude_sample(m.header.stamp.to_ns(), log_time_ns, &m.header.frame_id, c)
}

/// Orientation of a `sensor_msgs/msg/Imu` used as attitude reference → `C_b^n`.
pub fn attitude_from_ros_imu(m: &Imu, log_time_ns: u64) -> Result<AttitudeSample, Rejection> {
    let c = if m.has_orientation() {
        attitude_from_ros_quaternion(&m.orientation)
    } else {
        Err(Rejection::NoOrientation)
    };
    attitude_sample(m.header.stamp.to_ns(), log_time_ns, &m.header.frame_id, c)
}

/// Orientation of an `accalign.Imu` used as attitude reference → `C_b^n`.
pub fn attitude_from_json_imu(m: &JsonImu, log_time_ns: u64) -> Result<AttitudeSample, Rejection> {
    let c = m
        .orientation_estimate()
        .ok_or(Rejection::NoOrientation)
        .and_then(|q| attitude_for_axes(&q, m.axes));
    attitude_sample(
        m.timestamp.and_then(|t| t.to_ns()),
        log_time_ns,
        &m.frame_id,
        c,
    )
}

/// `accalign.NavState` attitude (q_nb, body FRD → NED) → `C_b^n`.
pub fn attitude_from_nav_state(
    m: &NavState,
    log_time_ns: u64,
) -> Result<AttitudeSample, Rejection> {
    let c = m
        .attitude
        .as_ref()
        .ok_or(Rejection::NoOrientation)
        .and_then(attitude_from_ned_quaternion);
    attitude_sample(
        m.timestamp.and_then(|t| t.to_ns()),
        log_time_ns,
        &m.frame_id,
        c,
    )
}
