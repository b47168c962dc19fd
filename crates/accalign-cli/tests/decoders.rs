//! Sans-io decoders and encoders: hand-checked byte layouts (conventions §8), round trips, both
//! endiannesses, rejection of XCDR2 and of hostile length fields, and the ENU/FLU → NED/FRD
//! boundary.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

use accalign_cli::msg::cdr::{self, Endianness};
use accalign_cli::msg::json::{Axes, JsonImu, JsonMessage, JsonTime, LocationFix, NavState, Ned3};
use accalign_cli::msg::ros::*;
use accalign_cli::msg::sample::{self, Rejection, Velocity};
use accalign_cli::msg::{DecodeError, MessageKind, Role, RoleSet, ros2msg};
use accalign_core::frames::{Body, Vector};

fn imu_link() -> Imu {
    Imu {
        header: Header {
            stamp: Time {
                sec: 1_700_000_000,
                nanosec: 123_456_789,
            },
            frame_id: "imu_link".into(),
        },
        orientation: Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        },
        orientation_covariance: [0.0; 9],
        angular_velocity: Vector3 {
            x: 0.01,
            y: -0.02,
            z: 0.03,
        },
        angular_velocity_covariance: [0.0; 9],
        linear_acceleration: Vector3 {
            x: 0.1,
            y: 0.2,
            z: 9.81,
        },
        linear_acceleration_covariance: [0.0; 9],
    }
}

/// The first 32 bytes given in conventions §8 (sec = 1 700 000 000, nanosec = 123 456 789,
/// frame_id "imu_link").
const IMU_FIRST_32: [u8; 32] = [
    0x00, 0x01, 0x00, 0x00, 0x00, 0xf1, 0x53, 0x65, 0x15, 0xcd, 0x5b, 0x07, 0x09, 0x00, 0x00,
    0x00, //
    0x69, 0x6d, 0x75, 0x5f, 0x6c, 0x69, 0x6e, 0x6b, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
];

/// The Imu message of [`imu_link`] written byte by byte after the layout table of conventions §8.
fn hand_encoded_imu() -> Vec<u8> {
    let mut b = IMU_FIRST_32[..28].to_vec(); // header, stamp, frame_id, pad to body offset 24
    let f64s = |b: &mut Vec<u8>, vals: &[f64]| {
        vals.iter()
            .for_each(|v| b.extend_from_slice(&v.to_le_bytes()))
    };
    f64s(&mut b, &[0.0, 0.0, 0.0, 1.0]); // orientation @24
    f64s(&mut b, &[0.0; 9]); // @56
    f64s(&mut b, &[0.01, -0.02, 0.03]); // angular_velocity @128
    f64s(&mut b, &[0.0; 9]); // @152
    f64s(&mut b, &[0.1, 0.2, 9.81]); // linear_acceleration @224
    f64s(&mut b, &[0.0; 9]); // @248
    b
}

#[test]
fn imu_encoder_reproduces_the_hand_checked_layout() {
    let bytes = imu_link().encode().expect("encode");
    assert_eq!(bytes[..32], IMU_FIRST_32);
    assert_eq!(bytes.len(), 324);
    assert_eq!(bytes, hand_encoded_imu());
}

#[test]
fn imu_decoder_reads_the_hand_checked_layout() {
    let m = Imu::decode(&hand_encoded_imu()).expect("decode");
    assert_eq!(m, imu_link());
    assert_eq!(m.header.stamp.to_ns(), Some(1_700_000_000_123_456_789));
}

#[test]
fn imu_size_follows_the_frame_id_rule() {
    for (frame, total) in [
        ("", 316),
        ("imu", 316),
        ("imu_link", 324),
        ("base_link_imu_0", 332),
    ] {
        let mut m = imu_link();
        m.header.frame_id = frame.into();
        assert_eq!(
            m.encode().expect("encode").len(),
            total,
            "frame_id {frame:?}"
        );
    }
}

#[test]
fn big_endian_round_trip_and_header() {
    let bytes = cdr::encode(&imu_link(), Endianness::Big).expect("encode");
    assert_eq!(bytes[..4], [0, 0, 0, 0]);
    assert_eq!(bytes[4..8], 1_700_000_000i32.to_be_bytes());
    assert_eq!(Imu::decode(&bytes).expect("decode"), imu_link());
}

#[test]
fn xcdr2_and_unknown_encapsulations_are_rejected_by_name() {
    let mut bytes = imu_link().encode().expect("encode");
    for (id, name) in [
        (0x07u8, "XCDR2"),
        (0x06, "XCDR2"),
        (0x0b, "XCDR2"),
        (0x03, "PL_CDR_LE"),
        (0x42, "unknown"),
    ] {
        bytes[1] = id;
        let err = Imu::decode(&bytes).expect_err("must reject");
        assert!(
            matches!(err, DecodeError::UnsupportedEncapsulation { .. }),
            "{err:?}"
        );
        assert!(err.to_string().contains(name), "{err}");
    }
}

#[test]
fn hostile_and_short_inputs_are_errors_not_panics() {
    let good = imu_link().encode().expect("encode");
    // A string length claiming 4 GiB: must fail without allocating it.
    let mut huge = good.clone();
    huge[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(matches!(Imu::decode(&huge), Err(DecodeError::Cdr(_))));
    // Every truncation of a valid message.
    for n in 0..good.len() {
        assert!(
            Imu::decode(&good[..n]).is_err(),
            "prefix of {n} bytes decoded"
        );
    }
    // Bad UTF-8 in the frame_id.
    let mut bad = good.clone();
    bad[16] = 0xff;
    assert!(Imu::decode(&bad).is_err());
    assert_eq!(Imu::decode(&[0, 1]), Err(DecodeError::TooShort { len: 2 }));
}

#[test]
fn trailing_padding_is_tolerated() {
    let mut fix = nav_sat_fix();
    fix.header.frame_id = "gps".into();
    let mut bytes = fix.encode().expect("encode");
    assert_eq!(
        bytes.len(),
        4 + 121,
        "NavSatFix body of 121 bytes (conventions §8)"
    );
    bytes.extend_from_slice(&[0, 0, 0]);
    assert_eq!(NavSatFix::decode(&bytes).expect("decode"), fix);
}

fn nav_sat_fix() -> NavSatFix {
    NavSatFix {
        header: Header {
            stamp: Time { sec: 5, nanosec: 6 },
            frame_id: "gps".into(),
        },
        status: NavSatStatus {
            status: 0,
            service: 1,
        },
        latitude: 50.45,
        longitude: 30.52,
        altitude: 180.0,
        position_covariance: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 4.0],
        position_covariance_type: 2,
    }
}

fn odometry() -> Odometry {
    let mut pose = PoseWithCovariance::default();
    pose.pose.position = Point {
        x: 1.0,
        y: 2.0,
        z: 3.0,
    };
    pose.covariance[35] = 0.5;
    let mut twist = TwistWithCovariance::default();
    twist.twist.linear = Vector3 {
        x: 1.5,
        y: 0.5,
        z: 0.0,
    };
    twist.covariance[0] = 0.25;
    Odometry {
        header: Header {
            stamp: Time { sec: 1, nanosec: 2 },
            frame_id: "odom".into(),
        },
        child_frame_id: "base_link".into(),
        pose,
        twist,
    }
}

fn round_trip<M: RosMessage + PartialEq + std::fmt::Debug>(m: &M) -> usize {
    let bytes = m.encode().expect("encode");
    assert_eq!(&M::decode(&bytes).expect("decode"), m);
    let be = cdr::encode(m, Endianness::Big).expect("encode BE");
    assert_eq!(&M::decode(&be).expect("decode BE"), m);
    bytes.len() - 4
}

#[test]
fn every_ros_type_round_trips_with_the_documented_sizes() {
    let header = |f: &str| Header {
        stamp: Time { sec: 3, nanosec: 4 },
        frame_id: f.into(),
    };
    assert_eq!(round_trip(&imu_link()), 320);
    assert_eq!(round_trip(&nav_sat_fix()), 121);
    assert_eq!(round_trip(&odometry()), 720);
    let pose = PoseStamped {
        header: header("map"),
        pose: Pose::default(),
    };
    assert_eq!(round_trip(&pose), 72);
    let twist = TwistStamped {
        header: header("map"),
        twist: Twist {
            linear: Vector3 {
                x: 1.0,
                y: 2.0,
                z: 3.0,
            },
            ..Twist::default()
        },
    };
    round_trip(&twist);
    round_trip(&QuaternionStamped {
        header: header("map"),
        quaternion: Quaternion {
            x: 0.5,
            y: 0.5,
            z: 0.5,
            w: 0.5,
        },
    });
    round_trip(&Vector3Stamped {
        header: header("base_link"),
        vector: Vector3 {
            x: -1.0,
            y: 0.0,
            z: 9.8,
        },
    });
}

#[test]
fn json_messages_round_trip_and_tolerate_extra_fields() {
    let imu = JsonImu {
        timestamp: Some(JsonTime { sec: 10, nsec: 5 }),
        frame_id: "imu".into(),
        axes: Axes::Frd,
        angular_velocity: Some(Vector3 {
            x: 0.0,
            y: 0.0,
            z: 0.1,
        }),
        linear_acceleration: Some(Vector3 {
            x: 0.0,
            y: 0.0,
            z: -9.8,
        }),
        ..JsonImu::default()
    };
    assert_eq!(
        JsonImu::decode(&imu.encode().expect("encode")).expect("decode"),
        imu
    );
    let nav = NavState {
        timestamp: Some(JsonTime { sec: 1, nsec: 0 }),
        latitude: 45.0,
        longitude: 7.0,
        height: 300.0,
        velocity_ned: Some(Ned3 {
            north: 10.0,
            east: 0.0,
            down: 0.0,
        }),
        ..NavState::default()
    };
    assert_eq!(
        NavState::decode(&nav.encode().expect("encode")).expect("decode"),
        nav
    );
    let fox = br#"{"timestamp":{"sec":1,"nsec":2},"frame_id":"gps","latitude":1.5,"longitude":2.5,
        "altitude":3.5,"position_covariance":[0,0,0,0,0,0,0,0,0],"position_covariance_type":0,
        "color":{"r":1,"g":0,"b":0,"a":1},"metadata":[]}"#;
    let fix = LocationFix::decode(fox).expect("decode");
    assert_eq!((fix.latitude, fix.longitude, fix.altitude), (1.5, 2.5, 3.5));
    assert!(matches!(
        NavState::decode(b"{\"latitude\": 1}"),
        Err(DecodeError::Json(_))
    ));
    assert!(JsonImu::decode(b"\xff\xfe").is_err());
}

#[test]
fn ros2msg_texts_use_the_rosbag2_layout() {
    let delimiter = format!("\n{}\n", "=".repeat(80));
    for text in [
        ros2msg::IMU,
        ros2msg::NAV_SAT_FIX,
        ros2msg::TWIST_STAMPED,
        ros2msg::QUATERNION_STAMPED,
        ros2msg::VECTOR3_STAMPED,
        ros2msg::POSE_STAMPED,
        ros2msg::ODOMETRY,
    ] {
        assert!(
            text.starts_with("std_msgs/Header header\n")
                || text.contains("\nstd_msgs/Header header\n")
        );
        assert!(
            text.contains(&format!("{delimiter}MSG: std_msgs/Header\n")),
            "{text}"
        );
        assert!(text.contains(&format!(
            "{delimiter}MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
        )));
        assert!(!text.contains("/msg/"), "dependencies are named pkg/Type");
    }
    assert!(ros2msg::IMU.contains("MSG: geometry_msgs/Quaternion\nfloat64 x 0\n"));
}

#[test]
fn schema_names_in_both_spellings() {
    for name in ["sensor_msgs/msg/NavSatFix", "sensor_msgs/NavSatFix"] {
        assert_eq!(
            MessageKind::from_channel(name, "ros2msg", "cdr"),
            Ok(MessageKind::RosNavSatFix)
        );
    }
    assert_eq!(
        MessageKind::from_channel("nav_msgs/Odometry", "", "cdr"),
        Ok(MessageKind::RosOdometry)
    );
    let err = MessageKind::from_channel("sensor_msgs/msg/Imu", "ros2msg", "json")
        .expect_err("wrong encoding");
    assert!(err.contains("cdr"), "{err}");
}

fn close(a: &Vector<Body>, b: [f64; 3]) -> bool {
    (0..3).all(|i| (a.to_array()[i] - b[i]).abs() < 1e-12)
}

#[test]
fn ros_imu_becomes_frd_at_the_boundary() {
    let mut m = imu_link();
    m.linear_acceleration = Vector3 {
        x: 1.0,
        y: 2.0,
        z: 9.81,
    };
    m.angular_velocity = Vector3 {
        x: 0.1,
        y: 0.2,
        z: 0.3,
    };
    let s = sample::imu_from_ros(&m, 7).expect("usable");
    assert!(
        close(&s.specific_force_mps2, [1.0, -2.0, -9.81]),
        "{:?}",
        s.specific_force_mps2
    );
    assert!(close(&s.angular_rate_radps, [0.1, -0.2, -0.3]));
    assert_eq!(s.time.time_ns, 1_700_000_000_123_456_789);
    // Identity ROS orientation: body FLU along world ENU, i.e. facing east, level.
    let c = s
        .attitude
        .expect("orientation_covariance[0] = 0 → orientation present");
    let forward = c * Vector::<Body>::new(1.0, 0.0, 0.0);
    assert!((forward.east() - 1.0).abs() < 1e-12, "{forward:?}");
    // Orientation flagged absent; zero stamp → log time.
    m.orientation_covariance[0] = -1.0;
    m.header.stamp = Time::default();
    let s = sample::imu_from_ros(&m, 7).expect("usable");
    assert!(s.attitude.is_none());
    assert_eq!(s.time.time_ns, 7);
    m.linear_acceleration.x = f64::NAN;
    assert_eq!(
        sample::imu_from_ros(&m, 7),
        Err(Rejection::NonFinite("linear_acceleration"))
    );
}

#[test]
fn velocities_and_positions_convert_by_their_convention() {
    let twist = TwistStamped {
        twist: Twist {
            linear: Vector3 {
                x: 1.0,
                y: 2.0,
                z: 3.0,
            },
            ..Twist::default()
        },
        ..TwistStamped::default()
    };
    let v = sample::velocity_from_twist_stamped(&twist, 0).expect("usable");
    let Velocity::Ned(ned) = v.velocity else {
        panic!("TwistStamped is a world (NED) velocity")
    };
    assert_eq!(
        ned.to_array(),
        [2.0, 1.0, -3.0],
        "ENU (e, n, u) → NED (n, e, −u)"
    );
    let v = sample::velocity_from_odometry(&odometry(), 0).expect("usable");
    let Velocity::Body(b) = v.velocity else {
        panic!("Odometry twist is in body axes")
    };
    assert_eq!(b.to_array(), [1.5, -0.5, 0.0], "FLU → FRD");
    assert_eq!(v.frame_id, "base_link");
    let p = sample::position_from_nav_sat_fix(&nav_sat_fix(), 0).expect("usable");
    assert!((p.position.lat_rad - 50.45f64.to_radians()).abs() < 1e-15 && p.position.h_m == 180.0);
    let mut no_fix = nav_sat_fix();
    no_fix.status.status = NavSatStatus::STATUS_NO_FIX;
    no_fix.latitude = f64::NAN;
    assert_eq!(
        sample::position_from_nav_sat_fix(&no_fix, 0),
        Err(Rejection::NoFix)
    );
}

#[test]
fn dispatch_fills_only_the_requested_roles() {
    let bytes = odometry().encode().expect("encode");
    let only_velocity: RoleSet = [Role::Velocity].into_iter().collect();
    let d = MessageKind::RosOdometry
        .decode(&bytes, 0, only_velocity)
        .expect("decode");
    assert!(d.velocity.is_some() && d.attitude.is_none() && d.imu.is_none());
    let both: RoleSet = [Role::Velocity, Role::Attitude].into_iter().collect();
    let d = MessageKind::RosOdometry
        .decode(&bytes, 0, both)
        .expect("decode");
    assert!(matches!(d.attitude, Some(Ok(_))));
    assert!(MessageKind::RosImu.decode(&bytes[..10], 0, both).is_err());
}

/// Every key the JSON encoders write is a property of the embedded schema, and the schema's
/// required properties are written.
#[test]
fn json_encoders_match_their_schemas() {
    fn check<M: JsonMessage>(m: &M) {
        let schema: serde_json::Value = serde_json::from_str(M::SCHEMA.text).expect("schema");
        let value: serde_json::Value =
            serde_json::from_slice(&m.encode().expect("encode")).expect("json");
        let props = schema["properties"].as_object().expect("properties");
        for key in value.as_object().expect("object").keys() {
            assert!(
                props.contains_key(key),
                "{}: '{key}' not in schema",
                M::SCHEMA.name
            );
        }
        for req in schema["required"].as_array().into_iter().flatten() {
            assert!(
                value.get(req.as_str().expect("name")).is_some(),
                "{}: {req} missing",
                M::SCHEMA.name
            );
        }
    }
    let q = Some(Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    });
    let ned = Some(Ned3 {
        north: 1.0,
        east: 2.0,
        down: 3.0,
    });
    let t = Some(JsonTime { sec: 1, nsec: 2 });
    let zero = Some(Vector3::default());
    check(&JsonImu {
        timestamp: t,
        orientation: q,
        orientation_covariance: Some([0.0; 9]),
        angular_velocity: zero,
        angular_velocity_covariance: Some([0.0; 9]),
        linear_acceleration: zero,
        linear_acceleration_covariance: Some([0.0; 9]),
        ..JsonImu::default()
    });
    check(&JsonImu {
        timestamp: t,
        delta_v: zero,
        delta_theta: zero,
        interval_s: Some(0.01),
        ..JsonImu::default()
    });
    check(&NavState {
        timestamp: t,
        velocity_ned: ned,
        acceleration_ned: ned,
        attitude: q,
        ..NavState::default()
    });
    check(&LocationFix {
        timestamp: t,
        position_covariance: Some([0.0; 9]),
        position_covariance_type: Some(0),
        ..LocationFix::default()
    });
}

#[test]
fn json_increments_are_rates_at_mid_interval_and_bad_ones_are_rejected() {
    let v = |x: f64, y: f64, z: f64| Vector3 { x, y, z };
    let m = JsonImu {
        timestamp: Some(JsonTime { sec: 10, nsec: 0 }),
        axes: Axes::Flu,
        delta_v: Some(v(0.01, 0.02, 0.098)),
        delta_theta: Some(v(1e-4, -2e-4, 3e-4)),
        interval_s: Some(0.01),
        ..JsonImu::default()
    };
    let s = sample::imu_from_json(&JsonImu::decode(&m.encode().unwrap()).unwrap(), 0).unwrap();
    assert_eq!(s.time.time_ns, 10_000_000_000 - 5_000_000, "mid-interval");
    // FLU → FRD flips y and z; the mean rate is the increment over the interval.
    let f = s.specific_force_mps2.to_array();
    let w = s.angular_rate_radps.to_array();
    for (got, want) in f.iter().zip([1.0, -2.0, -9.8]) {
        assert!((got - want).abs() < 1e-12, "{f:?}");
    }
    for (got, want) in w.iter().zip([0.01, 0.02, -0.03]) {
        assert!((got - want).abs() < 1e-12, "{w:?}");
    }
    let inc = s.increment.unwrap();
    assert_eq!(inc.interval_s, 0.01);
    let nan = JsonImu {
        delta_theta: Some(v(f64::NAN, 0.0, 0.0)),
        ..m.clone()
    };
    assert_eq!(
        sample::imu_from_json(&nan, 0).unwrap_err(),
        Rejection::NonFinite("delta_theta")
    );
    let zero_interval = JsonImu {
        interval_s: Some(0.0),
        ..m.clone()
    };
    assert_eq!(
        sample::imu_from_json(&zero_interval, 0).unwrap_err(),
        Rejection::NoMeasurement
    );
    let nothing = JsonImu {
        timestamp: m.timestamp,
        ..JsonImu::default()
    };
    assert_eq!(
        sample::imu_from_json(&nothing, 0).unwrap_err(),
        Rejection::NoMeasurement
    );
}
