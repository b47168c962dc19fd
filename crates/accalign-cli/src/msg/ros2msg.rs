//! `ros2msg` schema texts of the ROS 2 message types the tool writes (and reads), in the form
//! rosbag2 stores them in an MCAP schema record (conventions §8): the top-level `.msg` text, then
//! for each dependency, depth-first and once, an empty line, a line of 80 `=`, a line
//! `MSG: pkg/Type` and that type's `.msg` text. Comments are stripped from the standard types
//! (constants are kept); the project's own `accalign_msgs` files are embedded verbatim.

macro_rules! dep {
    ($name:literal, $body:expr) => {
        concat!(
            "\n================================================================================\n",
            "MSG: ",
            $name,
            "\n",
            $body
        )
    };
}

macro_rules! time_msg {
    () => {
        "int32 sec\nuint32 nanosec\n"
    };
}
macro_rules! header_msg {
    () => {
        "builtin_interfaces/Time stamp\nstring frame_id\n"
    };
}
macro_rules! quaternion_msg {
    () => {
        "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"
    };
}
macro_rules! vector3_msg {
    () => {
        "float64 x\nfloat64 y\nfloat64 z\n"
    };
}
macro_rules! point_msg {
    () => {
        "float64 x\nfloat64 y\nfloat64 z\n"
    };
}
macro_rules! pose_msg {
    () => {
        "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n"
    };
}
macro_rules! twist_msg {
    () => {
        "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n"
    };
}
macro_rules! header_deps {
    () => {
        concat!(
            dep!("std_msgs/Header", header_msg!()),
            dep!("builtin_interfaces/Time", time_msg!())
        )
    };
}

/// `std_msgs/msg/Float64`.
pub const FLOAT64: &str = "float64 data\n";

/// `sensor_msgs/msg/Imu`.
pub const IMU: &str = concat!(
    "std_msgs/Header header\n",
    "geometry_msgs/Quaternion orientation\n",
    "float64[9] orientation_covariance\n",
    "geometry_msgs/Vector3 angular_velocity\n",
    "float64[9] angular_velocity_covariance\n",
    "geometry_msgs/Vector3 linear_acceleration\n",
    "float64[9] linear_acceleration_covariance\n",
    dep!("geometry_msgs/Quaternion", quaternion_msg!()),
    dep!("geometry_msgs/Vector3", vector3_msg!()),
    header_deps!()
);

/// `sensor_msgs/msg/NavSatFix`.
pub const NAV_SAT_FIX: &str = concat!(
    "uint8 COVARIANCE_TYPE_UNKNOWN=0\n",
    "uint8 COVARIANCE_TYPE_APPROXIMATED=1\n",
    "uint8 COVARIANCE_TYPE_DIAGONAL_KNOWN=2\n",
    "uint8 COVARIANCE_TYPE_KNOWN=3\n",
    "std_msgs/Header header\n",
    "sensor_msgs/NavSatStatus status\n",
    "float64 latitude\n",
    "float64 longitude\n",
    "float64 altitude\n",
    "float64[9] position_covariance\n",
    "uint8 position_covariance_type\n",
    header_deps!(),
    dep!(
        "sensor_msgs/NavSatStatus",
        concat!(
            "int8 STATUS_NO_FIX=-1\n",
            "int8 STATUS_FIX=0\n",
            "int8 STATUS_SBAS_FIX=1\n",
            "int8 STATUS_GBAS_FIX=2\n",
            "int8 status\n",
            "uint16 SERVICE_GPS=1\n",
            "uint16 SERVICE_GLONASS=2\n",
            "uint16 SERVICE_COMPASS=4\n",
            "uint16 SERVICE_GALILEO=8\n",
            "uint16 service\n"
        )
    )
);

/// `geometry_msgs/msg/TwistStamped`.
pub const TWIST_STAMPED: &str = concat!(
    "std_msgs/Header header\n",
    "geometry_msgs/Twist twist\n",
    header_deps!(),
    dep!("geometry_msgs/Twist", twist_msg!()),
    dep!("geometry_msgs/Vector3", vector3_msg!())
);

/// `geometry_msgs/msg/QuaternionStamped`.
pub const QUATERNION_STAMPED: &str = concat!(
    "std_msgs/Header header\n",
    "geometry_msgs/Quaternion quaternion\n",
    header_deps!(),
    dep!("geometry_msgs/Quaternion", quaternion_msg!())
);

/// `geometry_msgs/msg/Vector3Stamped`.
pub const VECTOR3_STAMPED: &str = concat!(
    "std_msgs/Header header\n",
    "geometry_msgs/Vector3 vector\n",
    header_deps!(),
    dep!("geometry_msgs/Vector3", vector3_msg!())
);

/// `geometry_msgs/msg/PoseStamped`.
pub const POSE_STAMPED: &str = concat!(
    "std_msgs/Header header\n",
    "geometry_msgs/Pose pose\n",
    header_deps!(),
    dep!("geometry_msgs/Pose", pose_msg!()),
    dep!("geometry_msgs/Point", point_msg!()),
    dep!("geometry_msgs/Quaternion", quaternion_msg!())
);

/// `nav_msgs/msg/Odometry`.
pub const ODOMETRY: &str = concat!(
    "std_msgs/Header header\n",
    "string child_frame_id\n",
    "geometry_msgs/PoseWithCovariance pose\n",
    "geometry_msgs/TwistWithCovariance twist\n",
    header_deps!(),
    dep!(
        "geometry_msgs/PoseWithCovariance",
        "geometry_msgs/Pose pose\nfloat64[36] covariance\n"
    ),
    dep!("geometry_msgs/Pose", pose_msg!()),
    dep!("geometry_msgs/Point", point_msg!()),
    dep!("geometry_msgs/Quaternion", quaternion_msg!()),
    dep!(
        "geometry_msgs/TwistWithCovariance",
        "geometry_msgs/Twist twist\nfloat64[36] covariance\n"
    ),
    dep!("geometry_msgs/Twist", twist_msg!()),
    dep!("geometry_msgs/Vector3", vector3_msg!())
);

/// `tf2_msgs/msg/TFMessage`.
pub const TF_MESSAGE: &str = concat!(
    "geometry_msgs/TransformStamped[] transforms\n",
    dep!(
        "geometry_msgs/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n"
    ),
    header_deps!(),
    dep!(
        "geometry_msgs/Transform",
        "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n"
    ),
    dep!("geometry_msgs/Vector3", vector3_msg!()),
    dep!("geometry_msgs/Quaternion", quaternion_msg!())
);

/// `accalign_msgs/msg/DTerms`: the package's `.msg` file as it is, then its dependencies.
pub const D_TERMS: &str = concat!(
    include_str!("../../../../accalign_msgs/msg/DTerms.msg"),
    header_deps!(),
    dep!("geometry_msgs/Vector3", vector3_msg!())
);

/// `accalign_msgs/msg/Gravity`.
pub const GRAVITY: &str = concat!(
    include_str!("../../../../accalign_msgs/msg/Gravity.msg"),
    header_deps!()
);

/// `accalign_msgs/msg/Vertical`.
pub const VERTICAL: &str = concat!(
    include_str!("../../../../accalign_msgs/msg/Vertical.msg"),
    header_deps!()
);

/// `accalign_msgs/msg/Alignment`.
pub const ALIGNMENT: &str = concat!(
    include_str!("../../../../accalign_msgs/msg/Alignment.msg"),
    header_deps!()
);
