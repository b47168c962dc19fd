//! Shared helpers: paths of the real data, tiny MCAP fixtures, the binary under test.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use accalign_cli::msg::json::{JsonImu, JsonMessage};
use accalign_cli::msg::ros::{Header, Imu, NavSatFix, NavSatStatus, RosMessage, Time, Vector3};
use accalign_cli::simulate::writer::Format;
use accalign_cli::simulate::{self, Files, Source};
use mcap::records::MessageHeader;
use serde_json::Value;

/// A file of the repository's real data (`data/real/`, read in place, never copied).
pub fn real_data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/real")
        .join(rel)
}

/// The real Jackal robot log (BSD-3-Clause, see data/real/README.md).
pub fn jackal() -> PathBuf {
    real_data("ros2-jackal/jackal_imu_odom.mcap")
}

/// The rosbags-rs conformance bag (94 topics, Apache-2.0).
pub fn conformance_bag() -> PathBuf {
    real_data("rosbags-rs/test_bag_mcap.mcap")
}

/// The `accalign` binary, with progress bars off.
pub fn accalign() -> assert_cmd::Command {
    let mut cmd =
        assert_cmd::Command::cargo_bin("accalign").unwrap_or_else(|e| panic!("binary: {e}"));
    cmd.arg("--no-progress");
    cmd
}

/// One channel of a fixture.
#[derive(Clone)]
pub struct Channel {
    pub topic: &'static str,
    pub schema: &'static str,
    pub schema_encoding: &'static str,
    pub schema_text: &'static str,
    pub message_encoding: &'static str,
}

impl Channel {
    pub fn imu(topic: &'static str) -> Self {
        Self {
            topic,
            schema: Imu::TYPE_NAME,
            schema_encoding: "ros2msg",
            schema_text: Imu::SCHEMA_TEXT,
            message_encoding: "cdr",
        }
    }
    pub fn fix(topic: &'static str) -> Self {
        Self {
            topic,
            schema: NavSatFix::TYPE_NAME,
            schema_encoding: "ros2msg",
            schema_text: NavSatFix::SCHEMA_TEXT,
            message_encoding: "cdr",
        }
    }
    pub fn json_imu(topic: &'static str) -> Self {
        Self {
            topic,
            schema: JsonImu::SCHEMA.name,
            schema_encoding: "jsonschema",
            schema_text: JsonImu::SCHEMA.text,
            message_encoding: "json",
        }
    }
}

/// Writes `messages` (channel index, log time ns, payload) to `path` with `options`.
pub fn write_mcap(
    path: &Path,
    options: mcap::WriteOptions,
    channels: &[Channel],
    messages: &[(usize, u64, Vec<u8>)],
) {
    let file =
        BufWriter::new(File::create(path).unwrap_or_else(|e| panic!("create {path:?}: {e}")));
    let mut w = options
        .create(file)
        .unwrap_or_else(|e| panic!("writer: {e}"));
    let meta = BTreeMap::from([("offered_qos_profiles".to_string(), String::new())]);
    let ids: Vec<u16> = channels
        .iter()
        .map(|c| {
            let schema = w
                .add_schema(c.schema, c.schema_encoding, c.schema_text.as_bytes())
                .unwrap_or_else(|e| panic!("{e}"));
            w.add_channel(schema, c.topic, c.message_encoding, &meta)
                .unwrap_or_else(|e| panic!("{e}"))
        })
        .collect();
    for (seq, (ch, t, data)) in messages.iter().enumerate() {
        let header = MessageHeader {
            channel_id: ids[*ch],
            sequence: seq as u32,
            log_time: *t,
            publish_time: *t,
        };
        w.write_to_known_channel(&header, data)
            .unwrap_or_else(|e| panic!("{e}"));
    }
    w.finish().unwrap_or_else(|e| panic!("finish: {e}"));
}

/// Default (zstd chunks, summary) writer options with the ros2 profile.
pub fn indexed_options() -> mcap::WriteOptions {
    mcap::WriteOptions::new().profile("ros2")
}

/// A writer that leaves no summary section (as a crashed or streaming recorder does).
pub fn no_summary_options() -> mcap::WriteOptions {
    mcap::WriteOptions::new()
        .profile("ros2")
        .emit_summary_records(false)
        .emit_summary_offsets(false)
        .emit_statistics(false)
        .emit_chunk_indexes(false)
        .emit_attachment_indexes(false)
        .emit_metadata_indexes(false)
}

/// A CDR `sensor_msgs/msg/Imu` with stamp `t_ns`, specific force and rate in body FLU.
pub fn imu_cdr(t_ns: u64, f_flu: [f64; 3], w_flu: [f64; 3]) -> Vec<u8> {
    let v = |a: [f64; 3]| Vector3 {
        x: a[0],
        y: a[1],
        z: a[2],
    };
    let mut orientation_covariance = [0.0; 9];
    orientation_covariance[0] = -1.0;
    let m = Imu {
        header: Header {
            stamp: Time::from_ns(t_ns),
            frame_id: "imu_link".into(),
        },
        orientation_covariance,
        angular_velocity: v(w_flu),
        linear_acceleration: v(f_flu),
        ..Imu::default()
    };
    m.encode().unwrap_or_else(|e| panic!("{e}"))
}

/// A CDR `sensor_msgs/msg/NavSatFix` at `t_ns`.
pub fn fix_cdr(t_ns: u64, lat_deg: f64, lon_deg: f64, h_m: f64, status: i8) -> Vec<u8> {
    let m = NavSatFix {
        header: Header {
            stamp: Time::from_ns(t_ns),
            frame_id: "gps".into(),
        },
        status: NavSatStatus { status, service: 1 },
        latitude: lat_deg,
        longitude: lon_deg,
        altitude: h_m,
        ..NavSatFix::default()
    };
    m.encode().unwrap_or_else(|e| panic!("{e}"))
}

/// Deterministic pseudo-noise in [-1, 1].
pub fn noise(i: u64) -> f64 {
    let x = (i
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407)
        >> 11) as f64;
    2.0 * (x / (1u64 << 53) as f64) - 1.0
}

/// `n` IMU messages at 100 Hz from `t0_ns`, at rest, level, reading `g` on the up axis.
pub fn resting_imu(channel: usize, t0_ns: u64, n: u64, g: f64) -> Vec<(usize, u64, Vec<u8>)> {
    (0..n)
        .map(|i| {
            let t = t0_ns + i * 10_000_000;
            let f = [
                0.01 * noise(3 * i),
                0.01 * noise(3 * i + 1),
                g + 0.01 * noise(3 * i + 2),
            ];
            (channel, t, imu_cdr(t, f, [0.001 * noise(7 * i), 0.0, 0.0]))
        })
        .collect()
}

/// `log` copied to `out` (indexed, zstd) with every message's bytes replaced by
/// `edit(topic, log_time, data)`; channels, schemas, sequences and times kept.
pub fn rewrite_log(log: &Path, out: &Path, edit: impl FnMut(&str, u64, &[u8]) -> Vec<u8>) {
    rewrite_log_with(log, out, edit, None);
}

/// A message added to a rewritten log: topic, its `ros2msg` schema (name, text) and the CDR
/// bytes, written at the log's first message time.
pub struct Extra {
    pub topic: &'static str,
    pub schema_name: &'static str,
    pub schema_text: &'static str,
    pub data: Vec<u8>,
}

/// [`rewrite_log`] with `extra` written first, on its own channel.
pub fn rewrite_log_with(
    log: &Path,
    out: &Path,
    mut edit: impl FnMut(&str, u64, &[u8]) -> Vec<u8>,
    extra: Option<Extra>,
) {
    let data = std::fs::read(log).unwrap_or_else(|e| panic!("{}: {e}", log.display()));
    let file = File::create(out).unwrap_or_else(|e| panic!("{}: {e}", out.display()));
    let mut w = indexed_options()
        .create(BufWriter::new(file))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut ids = std::collections::HashMap::new();
    let mut extra = extra;
    for m in mcap::MessageStream::new(&data).unwrap_or_else(|e| panic!("{e}")) {
        let m = m.unwrap_or_else(|e| panic!("{e}"));
        if let Some(x) = extra.take() {
            let schema = w
                .add_schema(x.schema_name, "ros2msg", x.schema_text.as_bytes())
                .unwrap_or_else(|e| panic!("{e}"));
            let id = w
                .add_channel(schema, x.topic, "cdr", &BTreeMap::new())
                .unwrap_or_else(|e| panic!("{e}"));
            let header = MessageHeader {
                channel_id: id,
                sequence: 0,
                log_time: m.log_time,
                publish_time: m.log_time,
            };
            w.write_to_known_channel(&header, &x.data)
                .unwrap_or_else(|e| panic!("{e}"));
        }
        let id = *ids.entry(m.channel.id).or_insert_with(|| {
            let schema = match m.channel.schema.as_ref() {
                Some(s) => w.add_schema(&s.name, &s.encoding, &s.data),
                None => Ok(0),
            }
            .unwrap_or_else(|e| panic!("{e}"));
            w.add_channel(
                schema,
                &m.channel.topic,
                &m.channel.message_encoding,
                &m.channel.metadata,
            )
            .unwrap_or_else(|e| panic!("{e}"))
        });
        let payload = edit(&m.channel.topic, m.log_time, &m.data);
        let header = MessageHeader {
            channel_id: id,
            sequence: m.sequence,
            log_time: m.log_time,
            publish_time: m.publish_time,
        };
        w.write_to_known_channel(&header, &payload)
            .unwrap_or_else(|e| panic!("{e}"));
    }
    w.finish().unwrap_or_else(|e| panic!("{e}"));
}

/// A scenario file of `data/scenarios/`.
pub fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/scenarios")
        .join(name)
}

/// Simulates `name` with `seed` into `dir`; returns the log and its truth.
pub fn simulate(dir: &Path, name: &str, seed: u64) -> (PathBuf, Value) {
    let mut source = Source::from_file(&scenario(name)).unwrap();
    source.scenario.seed = seed;
    let log = dir.join(format!("{name}.{seed}.mcap"));
    let files = Files {
        log: log.clone(),
        truth: simulate::default_truth_path(&log),
        force: true,
    };
    let truth = simulate::run(&source, Format::Ros2, Some(&files), false, &mut ()).unwrap();
    (log, serde_json::to_value(truth).unwrap())
}

/// A JSON array of three numbers.
pub fn f3(v: &Value) -> [f64; 3] {
    core::array::from_fn(|i| v[i].as_f64().unwrap())
}
