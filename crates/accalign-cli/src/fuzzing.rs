//! Entry points on arbitrary bytes, shared by the cargo-fuzz targets (`fuzz/`) and the stable
//! property harness (`tests/fuzz_harness.rs`).
//!
//! Each function takes any bytes and returns: an `Err` is the expected answer to malformed
//! input, while a panic, a hang or an allocation out of proportion to the input is a finding.
//! The functions return what they read so that a harness can check it, e.g. that an error
//! always carries a documented exit class.

use std::collections::BTreeMap;
use std::io::{Cursor, Write};
use std::path::Path;

use mcap::records::MessageHeader;

use crate::calibration::file::AppliedModel;
use crate::error::{Error, Result};
use crate::input::tf::TransformTree;
use crate::msg::DecodeError;
use crate::msg::json::{JsonImu, JsonMessage, JsonTime, LocationFix, NavState, Ned3};
use crate::msg::kind::{Decoded, MessageKind, Role, RoleSet};
use crate::msg::ros::{
    Header, Imu, NavSatFix, NavSatStatus, Odometry, PoseStamped, QuaternionStamped, RosMessage,
    Time, TwistStamped, Vector3,
};
use crate::msg::ros::{Quaternion, TfMessage, Transform, TransformStamped};
use crate::readers::csv::{CsvOptions, CsvReader};
use crate::readers::psins::{AngleUnit, AvpReader, PsinsReader};
use crate::replay::summary::Summary;
use crate::replay::{Discard, ReplayOptions, replay};
use crate::simulate::Source;
use crate::simulate::trajectory::Trajectory;

/// A fuzz target: which entry point the bytes go to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// Every ROS 2 CDR decoder and the transform tree ([`ros_messages`], [`tf_message`]).
    Cdr,
    /// Every JSON decoder ([`json_messages`]).
    Json,
    /// The PSINS readers, increments and avp ([`psins`], [`psins_avp`]).
    Psins,
    /// The CSV reader ([`csv`](fn@csv)).
    Csv,
    /// The replay of an MCAP log ([`replay_bytes`]).
    Replay,
    /// The calibration file of `accalign apply` ([`calibration_file`]).
    Calibration,
    /// The scenario file of `accalign simulate` ([`scenario`]).
    Scenario,
}

impl Target {
    /// Every target with its name (the file name in `fuzz/fuzz_targets/`).
    pub const ALL: [(&'static str, Target); 7] = [
        ("cdr", Target::Cdr),
        ("json", Target::Json),
        ("psins", Target::Psins),
        ("csv", Target::Csv),
        ("replay", Target::Replay),
        ("calibration", Target::Calibration),
        ("scenario", Target::Scenario),
    ];

    /// Feeds `data` to the target's entry point; `Err` carries the error of a rejected input.
    pub fn run(self, data: &[u8]) -> Result<()> {
        match self {
            Target::Cdr => {
                ros_messages(data);
                Ok(())
            }
            Target::Json => {
                json_messages(data);
                Ok(())
            }
            Target::Psins => {
                let avp = psins_avp(data);
                psins(data).and(avp).map(drop)
            }
            Target::Csv => csv(data).map(drop),
            Target::Replay => replay_bytes(data).map(drop),
            Target::Calibration => calibration_file(data).map(drop),
            Target::Scenario => scenario(data),
        }
    }

    /// Valid inputs to start mutating from.
    pub fn seeds(self) -> Vec<Vec<u8>> {
        match self {
            Target::Cdr => cdr_seeds(),
            Target::Json => json_seeds(),
            Target::Psins => vec![
                PSINS_SEED.as_bytes().to_vec(),
                PSINS_AVP_SEED.as_bytes().to_vec(),
            ],
            Target::Csv => vec![CSV_SEED.as_bytes().to_vec()],
            Target::Replay => vec![mcap_seed(true), mcap_seed(false)],
            Target::Calibration => vec![CALIBRATION_SEED.as_bytes().to_vec()],
            Target::Scenario => vec![SCENARIO_SEED.as_bytes().to_vec()],
        }
    }
}

/// Every role, so that each decoder converts the message for everything it can serve.
fn all_roles() -> RoleSet {
    Role::ALL.into_iter().collect()
}

/// Decodes `data` as one message of `kind` for every role it serves.
pub fn decode_message(kind: MessageKind, data: &[u8]) -> std::result::Result<Decoded, DecodeError> {
    kind.decode(data, 0, all_roles())
}

/// Decodes `data` with every ROS 2 CDR decoder, the transform tree's included; returns how
/// many accepted it.
pub fn ros_messages(data: &[u8]) -> usize {
    let tf = usize::from(tf_message(data) > 0);
    decode_each(data, |k| k.is_ros()) + tf
}

/// Decodes `data` with every JSON decoder; returns how many accepted it.
pub fn json_messages(data: &[u8]) -> usize {
    decode_each(data, |k| !k.is_ros())
}

fn decode_each(data: &[u8], pick: impl Fn(MessageKind) -> bool) -> usize {
    MessageKind::ALL
        .into_iter()
        .filter(|k| pick(*k))
        .filter(|k| decode_message(*k, data).is_ok())
        .count()
}

fn text(data: &[u8]) -> Box<Cursor<Vec<u8>>> {
    Box::new(Cursor::new(data.to_vec()))
}

/// Reads `data` as a PSINS file; returns the records read before the end or the first error.
pub fn psins(data: &[u8]) -> Result<usize> {
    let reader = PsinsReader::from_reader(Path::new("fuzz.imu"), text(data))?;
    count_records(reader)
}

/// Reads `data` as a PSINS avp file (degrees); returns the records read before the end or the
/// first error.
pub fn psins_avp(data: &[u8]) -> Result<usize> {
    let reader = AvpReader::from_reader(Path::new("fuzz.avp"), text(data), AngleUnit::Deg);
    count_records(reader)
}

/// Reads `data` as a CSV IMU file; returns the records read before the end or the first error.
pub fn csv(data: &[u8]) -> Result<usize> {
    let reader = CsvReader::from_reader(Path::new("fuzz.csv"), text(data), CsvOptions::default());
    count_records(reader)
}

fn count_records<T>(records: impl Iterator<Item = Result<T>>) -> Result<usize> {
    let mut n = 0;
    for r in records {
        r?;
        n += 1;
    }
    Ok(n)
}

fn utf8<'a>(data: &'a [u8], name: &str) -> Result<&'a str> {
    std::str::from_utf8(data).map_err(|e| Error::data(format!("{name}: not UTF-8: {e}")))
}

/// Reads `data` as a calibration file of `accalign apply`.
pub fn calibration_file(data: &[u8]) -> Result<AppliedModel> {
    let name = "fuzz.json";
    AppliedModel::from_json(utf8(data, name)?, Path::new(name))
}

/// Reads `data` as a scenario file of `accalign simulate` and plans its trajectory.
pub fn scenario(data: &[u8]) -> Result<()> {
    let name = "fuzz.toml";
    let source = Source::from_text(utf8(data, name)?.to_owned(), "fuzz", Path::new(name))?;
    Trajectory::new(&source.scenario)
        .map(drop)
        .map_err(|e| Error::data(format!("{name}: {}", e.0)))
}

/// Replays `data` as an MCAP log (written to a temporary file) with the default options into
/// a sink that drops the output.
pub fn replay_bytes(data: &[u8]) -> Result<Summary> {
    let mut file = tempfile::NamedTempFile::new().map_err(|e| Error::internal(e.to_string()))?;
    file.write_all(data)
        .map_err(|e| Error::internal(e.to_string()))?;
    let mut opts = ReplayOptions::new(file.path().to_owned());
    opts.progress = false;
    replay(&opts, &mut Discard)
}

fn header(t_ns: u64, frame_id: &str) -> Header {
    Header {
        stamp: Time::from_ns(t_ns),
        frame_id: frame_id.into(),
    }
}

fn vector3(x: f64, y: f64, z: f64) -> Vector3 {
    Vector3 { x, y, z }
}

/// A resting, level IMU in FLU at `t_ns`.
fn imu_at(t_ns: u64) -> Imu {
    let mut orientation_covariance = [0.0; 9];
    orientation_covariance[0] = -1.0;
    Imu {
        header: header(t_ns, "imu_link"),
        orientation_covariance,
        angular_velocity: vector3(1e-5, 0.0, 5e-5),
        linear_acceleration: vector3(0.01, -0.02, 9.806),
        ..Imu::default()
    }
}

fn fix_at(t_ns: u64) -> NavSatFix {
    NavSatFix {
        header: header(t_ns, "gps"),
        status: NavSatStatus {
            status: 0,
            service: 1,
        },
        latitude: 48.1,
        longitude: 11.6,
        altitude: 520.0,
        ..NavSatFix::default()
    }
}

fn encoded<M: RosMessage>(m: &M) -> Vec<u8> {
    m.encode().unwrap_or_default()
}

fn cdr_seeds() -> Vec<Vec<u8>> {
    let twist = TwistStamped {
        header: header(1, "map"),
        ..TwistStamped::default()
    };
    let attitude = QuaternionStamped {
        header: header(1, "map"),
        ..QuaternionStamped::default()
    };
    let odometry = Odometry {
        header: header(1, "odom"),
        child_frame_id: "base_link".into(),
        ..Odometry::default()
    };
    vec![
        encoded(&imu_at(1)),
        encoded(&fix_at(1)),
        encoded(&twist),
        encoded(&attitude),
        encoded(&PoseStamped::default()),
        encoded(&odometry),
        encoded(&tf_seed()),
    ]
}

/// A transform tree of three frames (the last CDR seed, after one per ROS message kind).
fn tf_seed() -> TfMessage {
    let transform = |parent: &str, child: &str, z: f64| TransformStamped {
        header: header(1, parent),
        child_frame_id: child.into(),
        transform: Transform {
            rotation: Quaternion {
                x: 0.0,
                y: 0.0,
                z,
                w: (1.0 - z * z).sqrt(),
            },
            ..Transform::default()
        },
    };
    TfMessage {
        transforms: vec![
            transform("base_link", "imu_mount", 0.5),
            transform("imu_mount", "imu_link", -0.25),
        ],
    }
}

/// Decodes `data` as a `tf2_msgs/msg/TFMessage`, builds its transform tree and looks up the
/// rotation between every pair of its frames; returns the pairs connected.
pub fn tf_message(data: &[u8]) -> usize {
    let mut tree = TransformTree::default();
    tree.add_bytes(data, true);
    let Ok(msg) = TfMessage::decode(data) else {
        return 0;
    };
    let frames: std::collections::BTreeSet<&str> = msg
        .transforms
        .iter()
        .flat_map(|t| [t.child_frame_id.as_str(), t.header.frame_id.as_str()])
        .take(64)
        .collect();
    frames
        .iter()
        .flat_map(|a| frames.iter().map(move |b| (*a, *b)))
        .filter(|(a, b)| tree.rotation(a, b).is_some())
        .count()
}

fn json_seeds() -> Vec<Vec<u8>> {
    let timestamp = Some(JsonTime { sec: 1, nsec: 2 });
    let imu = JsonImu {
        timestamp,
        frame_id: "imu".into(),
        linear_acceleration: Some(vector3(0.0, 0.0, -9.8)),
        angular_velocity: Some(vector3(0.0, 0.0, 0.0)),
        ..JsonImu::default()
    };
    let increments = JsonImu {
        timestamp,
        frame_id: "imu".into(),
        delta_v: Some(vector3(0.0, 0.0, -0.098)),
        delta_theta: Some(vector3(1e-6, 0.0, 0.0)),
        interval_s: Some(0.01),
        ..JsonImu::default()
    };
    let nav = NavState {
        timestamp,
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
    let fix = LocationFix {
        timestamp,
        latitude: 1.5,
        longitude: 2.5,
        altitude: 3.5,
        ..LocationFix::default()
    };
    [
        imu.encode(),
        nav.encode(),
        fix.encode(),
        increments.encode(),
    ]
    .into_iter()
    .map(|m| m.unwrap_or_default())
    .collect()
}

const PSINS_SEED: &str = "% seed\n0 0 -90.6 0 0 0\n34.246048 108.909664 380 0 10 9.780327\n\
0.1 0.1 0.1 125 125 125\n1 2 3 0 0 80\n0 0 0 8 -8 80\n-1 0 2 0 1 79\n";

const PSINS_AVP_SEED: &str = "% pitch roll yaw vE vN vU lat lon h t\n\
1.5 -2 90.5 1 12 -0.1 50.45 30.52 180 0.01\n1.4 -2.1 90.4 1.1 12 -0.1 50.450001 30.520002 180 0.02\n\
1.3 -2.2 90.3 1.2 12.1 0 50.450002 30.520004 180.1 0.03\n";

const CSV_SEED: &str = "# seed\nt,ax,ay,az,gx,gy,gz\n0,0.01,0,-9.81,0,0,1e-5\n\
0.01,0.02,0,-9.80,0,0,1e-5\n0.02,0,0.01,-9.81,1e-5,0,0\n";

const CALIBRATION_SEED: &str = r#"{"schema": "accalign.Calibration", "axes": "FRD",
"bias_mps2": [0.001, -0.002, 0.0005],
"error_matrix": [[1e-4, 2e-4, 0], [0, -5e-5, 1e-4], [0, 0, 2e-4]]}"#;

const SCENARIO_SEED: &str = r#"name = "seed"
seed = 1
[start]
latitude_deg = 55.0
longitude_deg = 3.0
height_m = 45.0
speed_mps = 6.0
course_deg = 30.0
[rates]
imu_hz = 100.0
gnss_hz = 10.0
[accelerometer]
bias_mg = [0.5, 0.3, -0.8]
[[segment]]
type = "straight"
duration_s = 20.0
[[segment]]
type = "swing"
duration_s = 40.0
roll_amplitude_deg = 6.0
roll_period_s = 9.0
heave_amplitude_m = 1.5
heave_period_s = 8.0
[[segment]]
type = "turn"
heading_change_deg = 40.0
duration_s = 60.0
"#;

/// A four-second resting log: IMU at 25 Hz, fix at 5 Hz; zstd chunks with a summary
/// (`compressed`), or plain chunks without one (the linear reading path).
fn mcap_seed(compressed: bool) -> Vec<u8> {
    let options = if compressed {
        mcap::WriteOptions::new()
    } else {
        mcap::WriteOptions::new()
            .compression(None)
            .emit_summary_records(false)
            .emit_summary_offsets(false)
            .emit_chunk_indexes(false)
            .emit_statistics(false)
    };
    let mut out = Cursor::new(Vec::new());
    let written = write_seed_log(options.profile("ros2"), &mut out);
    written.map(|()| out.into_inner()).unwrap_or_default()
}

fn write_seed_log(
    options: mcap::WriteOptions,
    out: &mut Cursor<Vec<u8>>,
) -> std::result::Result<(), mcap::McapError> {
    let mut w = options.create(out)?;
    let meta = BTreeMap::new();
    let imu_schema = w.add_schema(Imu::TYPE_NAME, "ros2msg", Imu::SCHEMA_TEXT.as_bytes())?;
    let imu = w.add_channel(imu_schema, "/imu", "cdr", &meta)?;
    let fix_schema = w.add_schema(
        NavSatFix::TYPE_NAME,
        "ros2msg",
        NavSatFix::SCHEMA_TEXT.as_bytes(),
    )?;
    let fix = w.add_channel(fix_schema, "/fix", "cdr", &meta)?;
    let t0 = 1_000_000_000;
    for i in 0..100u32 {
        let t = t0 + u64::from(i) * 40_000_000;
        let mut message = |channel_id, data: &[u8]| {
            let header = MessageHeader {
                channel_id,
                sequence: i,
                log_time: t,
                publish_time: t,
            };
            w.write_to_known_channel(&header, data)
        };
        message(imu, &encoded(&imu_at(t)))?;
        if i % 5 == 0 {
            message(fix, &encoded(&fix_at(t)))?;
        }
    }
    w.finish().map(drop)
}
