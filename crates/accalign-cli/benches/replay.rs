//! Replay throughput (issue "Benchmarks"): `accalign replay` of a simulated 200 Hz flight
//! (ROS 2 MCAP, zstd) in this process — `replay::replay` into an `output::McapSink` on a
//! temporary file, with and without the input copied — against the **read floor**: a raw read
//! of the same file with the mcap crate (`MessageStream`: chunks decompressed, records parsed)
//! plus the CDR decode of every message into its ROS type.
//!
//! Run: `cargo bench -p accalign-cli --bench replay` (criterion, on a six-minute flight made
//! from `bench/six_minutes.toml`). After criterion, the bench measures the floor and both
//! replays in interleaved rounds on `ACCALIGN_BENCH_LOG` (default: that six-minute flight;
//! `bench/run.sh` passes a one-hour one) and prints `RESULT` lines: input messages per second,
//! output messages per second, and the ratio of each replay's time to the floor's in the same
//! round (median over `ACCALIGN_BENCH_ROUNDS`, default 3). `ACCALIGN_BENCH_SUMMARY_ONLY=1`
//! skips criterion.
//!
//! The **write floor** (issue 16) is what any program producing the replay's output must do:
//! the read floor above, then the replay's own output messages (recorded once from a replay,
//! already encoded) written with the mcap crate at the replay's writer options (compression,
//! level, chunk size), single-threaded, with and without the input copied. The replay's time
//! over it (`ratio_to_floor`) says how much of the replay is more than moving those bytes.
//!
//! The **two-core bound** (`RESULT replay.two_core_bound_*`): half the CPU work of a replay
//! with this engine (the engine into a null sink, plus the write floor less its read), the
//! shortest wall time two cores could give with perfect overlap.
//!
//! The **size floor** (`RESULT replay.output_size`): the output of `--no-copy-input` against
//! the input, as files and as the content of their messages compressed per channel by zstd at
//! level 1 and 19 (what any writer of the same messages would have to store).
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

use std::fs::File;
use std::hint::black_box;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use accalign_cli::input::{LogInfo, LogMessage};
use accalign_cli::msg::ros::{Imu, NavSatFix, QuaternionStamped, RosMessage, TwistStamped};
use accalign_cli::progress::Progress;
use accalign_cli::replay::nav::TimeNs;
use accalign_cli::replay::output::{McapSink, OutputCompression, write_options};
use accalign_cli::replay::records::AlignmentRecord;
use accalign_cli::replay::{Discard, ReplayOptions, SampleOut, Sink, replay};
use accalign_cli::simulate::scenario::Scenario;
use accalign_cli::simulate::trajectory::Trajectory;
use accalign_cli::simulate::writer::Format;
use accalign_cli::simulate::{RunNames, simulate};
use criterion::{Criterion, Throughput};

/// The output MCAP and the number of messages written to it.
struct Counting<S> {
    inner: S,
    messages: u64,
}

impl<S: Sink> Sink for Counting<S> {
    fn begin(&mut self, info: &LogInfo) -> accalign_cli::Result<()> {
        self.inner.begin(info)
    }
    fn copy(&mut self, msg: &LogMessage) -> accalign_cli::Result<()> {
        self.messages += 1;
        self.inner.copy(msg)
    }
    fn sample(&mut self, s: &SampleOut<'_>) -> accalign_cli::Result<()> {
        self.messages += 4; // imu_compensated, motion_accel, d_terms, vertical
        self.inner.sample(s)
    }
    fn alignment(&mut self, t_ns: TimeNs, rec: &AlignmentRecord) -> accalign_cli::Result<()> {
        self.messages += 1;
        self.inner.alignment(t_ns, rec)
    }
}

/// What one run did.
#[derive(Clone, Copy, Debug, Default)]
struct Run {
    input_messages: u64,
    output_messages: u64,
    seconds: f64,
}

/// The read floor: the file read into memory, every message decompressed, parsed and
/// CDR-decoded into its type (the values are summed so that nothing is optimised away).
fn read_decode(path: &Path, decode: bool) -> Run {
    let t0 = Instant::now();
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let stream = mcap::MessageStream::new(&bytes).unwrap_or_else(|e| panic!("{e}"));
    let (mut n, mut sum) = (0u64, 0.0f64);
    for m in stream {
        let m = m.unwrap_or_else(|e| panic!("{e}"));
        n += 1;
        if !decode {
            sum += m.data.len() as f64;
            continue;
        }
        let schema = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
        sum += match schema {
            "sensor_msgs/msg/Imu" => Imu::decode(&m.data).map_or(0.0, |x| x.linear_acceleration.z),
            "sensor_msgs/msg/NavSatFix" => NavSatFix::decode(&m.data).map_or(0.0, |x| x.latitude),
            "geometry_msgs/msg/TwistStamped" => {
                TwistStamped::decode(&m.data).map_or(0.0, |x| x.twist.linear.x)
            }
            "geometry_msgs/msg/QuaternionStamped" => {
                QuaternionStamped::decode(&m.data).map_or(0.0, |x| x.quaternion.w)
            }
            other => panic!("unexpected schema {other}"),
        };
    }
    black_box(sum);
    Run {
        input_messages: n,
        output_messages: 0,
        seconds: t0.elapsed().as_secs_f64(),
    }
}

/// The messages of an MCAP file, already encoded: its channels (topic, message encoding,
/// schema name, encoding and text) and every message (channel index, log and publish time,
/// bytes), in file order.
struct Recorded {
    channels: Vec<(String, String, String, String, Vec<u8>)>,
    messages: Vec<(usize, u64, u64, Vec<u8>)>,
}

fn record(path: &Path) -> Recorded {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut ids = std::collections::BTreeMap::new();
    let mut rec = Recorded {
        channels: Vec::new(),
        messages: Vec::new(),
    };
    for m in mcap::MessageStream::new(&bytes).unwrap_or_else(|e| panic!("{e}")) {
        let m = m.unwrap_or_else(|e| panic!("{e}"));
        let c = &m.channel;
        let index = *ids.entry(c.id).or_insert_with(|| {
            let s = c
                .schema
                .as_ref()
                .unwrap_or_else(|| panic!("{}: no schema", c.topic));
            let spec = (
                c.topic.clone(),
                c.message_encoding.clone(),
                s.name.clone(),
                s.encoding.clone(),
                s.data.to_vec(),
            );
            rec.channels.push(spec);
            rec.channels.len() - 1
        });
        rec.messages
            .push((index, m.log_time, m.publish_time, m.data.to_vec()));
    }
    rec
}

/// Bytes of each channel's messages compressed for [`content_bytes`] (the first ones; the
/// simulated channels are stationary, so the rest compress alike).
const CONTENT_SAMPLE_BYTES: usize = 16 << 20;

/// What the messages of `rec` hold once compressed at zstd `level`, channel by channel (each
/// channel's messages concatenated, as a compressor would see them with nothing else in
/// between): from the first [`CONTENT_SAMPLE_BYTES`] of each channel, scaled to all of its
/// messages.
fn content_bytes(rec: &Recorded, level: i32) -> f64 {
    (0..rec.channels.len())
        .map(|c| {
            let messages: Vec<&[u8]> = rec
                .messages
                .iter()
                .filter(|m| m.0 == c)
                .map(|m| m.3.as_slice())
                .collect();
            let mut sample = Vec::new();
            let mut n = 0usize;
            for m in &messages {
                if sample.len() >= CONTENT_SAMPLE_BYTES {
                    break;
                }
                sample.extend_from_slice(m);
                n += 1;
            }
            let packed = zstd::bulk::compress(&sample, level).unwrap_or_else(|e| panic!("{e}"));
            packed.len() as f64 / n.max(1) as f64 * messages.len() as f64
        })
        .sum()
}

/// The output's size against the input's (`--no-copy-input`): the files, and their messages'
/// content compressed at the replay's zstd level 1 and at level 19, zstd's strongest short of
/// its ultra levels. The content ratio is what no chunking, index or compressor setting of the
/// writer changes.
fn size_floor(log: &Path, out: &Path, input: &Recorded, output: &Recorded) {
    let file = |p: &Path| std::fs::metadata(p).map_or(0.0, |m| m.len() as f64);
    let ratio = |level: i32| content_bytes(output, level) / content_bytes(input, level);
    println!(
        "RESULT replay.output_size input_bytes={:.0} output_bytes={:.0} file_ratio={:.2} content_ratio_zstd1={:.2} content_ratio_zstd19={:.2}",
        file(log),
        file(out),
        file(out) / file(log),
        ratio(1),
        ratio(19),
    );
}

/// The write floor: [`read_decode`] of `log`, then `rec` written to `out` with the replay's
/// writer options, on this thread.
fn floor_run(log: &Path, rec: &Recorded, out: &Path) -> Run {
    let t0 = Instant::now();
    let read = read_decode(log, true);
    let file = File::create(out).unwrap_or_else(|e| panic!("{}: {e}", out.display()));
    let mut w = write_options(OutputCompression::Zstd)
        .create(BufWriter::new(file))
        .unwrap_or_else(|e| panic!("{e}"));
    let meta = std::collections::BTreeMap::new();
    let ids: Vec<u16> = rec
        .channels
        .iter()
        .map(|(topic, encoding, name, schema_encoding, data)| {
            let schema = w
                .add_schema(name, schema_encoding, data)
                .unwrap_or_else(|e| panic!("{e}"));
            w.add_channel(schema, topic, encoding, &meta)
                .unwrap_or_else(|e| panic!("{e}"))
        })
        .collect();
    for (sequence, (i, log_time, publish_time, data)) in rec.messages.iter().enumerate() {
        let header = mcap::records::MessageHeader {
            channel_id: ids[*i],
            sequence: sequence as u32,
            log_time: *log_time,
            publish_time: *publish_time,
        };
        w.write_to_known_channel(&header, data)
            .unwrap_or_else(|e| panic!("{e}"));
    }
    w.finish().unwrap_or_else(|e| panic!("{e}"));
    Run {
        input_messages: read.input_messages,
        output_messages: rec.messages.len() as u64,
        seconds: t0.elapsed().as_secs_f64(),
    }
}

/// `accalign replay LOG -o OUT [--no-copy-input]` in this process.
fn replay_run(log: &Path, out: &Path, copy_input: bool, gyros: bool) -> Run {
    let mut opts = ReplayOptions::new(log.to_owned());
    opts.copy_input = copy_input;
    opts.gyros = gyros;
    opts.progress = false;
    let t0 = Instant::now();
    let file = File::create(out).unwrap_or_else(|e| panic!("{}: {e}", out.display()));
    let sink = McapSink::new(BufWriter::new(file), &opts.output).unwrap_or_else(|e| panic!("{e}"));
    let mut sink = Counting {
        inner: sink,
        messages: 0,
    };
    let summary = replay(&opts, &mut sink).unwrap_or_else(|e| panic!("{e}"));
    let output_messages = sink.messages;
    sink.inner.finish().unwrap_or_else(|e| panic!("{e}"));
    let seconds = t0.elapsed().as_secs_f64();
    black_box(&summary);
    Run {
        input_messages: read_count(log),
        output_messages,
        seconds,
    }
}

/// The input layer alone: open, detect roles, stream every channel in log-time order with
/// the role channels decoded (what `replay` reads).
fn stream_only(log: &Path) -> Run {
    use accalign_cli::input::{Input, RoleOverrides, Roles, Scope};
    let t0 = Instant::now();
    let input = Input::open(log, Default::default()).unwrap_or_else(|e| panic!("{e}"));
    let roles =
        Roles::detect(input.info(), &RoleOverrides::default()).unwrap_or_else(|e| panic!("{e}"));
    let mut n = 0u64;
    for item in input
        .stream(&roles, Scope::AllChannels)
        .unwrap_or_else(|e| panic!("{e}"))
    {
        black_box(item.unwrap_or_else(|e| panic!("{e}")));
        n += 1;
    }
    Run {
        input_messages: n,
        output_messages: 0,
        seconds: t0.elapsed().as_secs_f64(),
    }
}

/// `replay` into a sink that drops everything (input copies handed over).
fn engine_only(log: &Path) -> Run {
    let mut opts = ReplayOptions::new(log.to_owned());
    opts.progress = false;
    let t0 = Instant::now();
    let summary = replay(&opts, &mut Discard).unwrap_or_else(|e| panic!("{e}"));
    black_box(&summary);
    Run {
        input_messages: read_count(log),
        output_messages: 0,
        seconds: t0.elapsed().as_secs_f64(),
    }
}

fn read_count(log: &Path) -> u64 {
    let input =
        accalign_cli::input::Input::open(log, Default::default()).unwrap_or_else(|e| panic!("{e}"));
    input.info().message_count.unwrap_or(0)
}

/// The six-minute flight of `bench/six_minutes.toml`, simulated into `dir`.
fn six_minute_log(dir: &Path) -> PathBuf {
    let scenario_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../bench/six_minutes.toml");
    let text = std::fs::read_to_string(&scenario_path)
        .unwrap_or_else(|e| panic!("{}: {e}", scenario_path.display()));
    let scenario = Scenario::from_toml(&text, "six_minutes").unwrap_or_else(|e| panic!("{e}"));
    let traj = Trajectory::new(&scenario).unwrap_or_else(|e| panic!("{e}"));
    let path = dir.join("six_minutes.mcap");
    let file = File::create(&path).unwrap_or_else(|e| panic!("{e}"));
    let names = RunNames {
        scenario_file: "six_minutes.toml",
        scenario_text: &text,
        mcap_file: "six_minutes.mcap",
        truth_file: "six_minutes.truth.json",
    };
    let progress = Progress::new(false, None, "bench");
    let sink = BufWriter::with_capacity(1 << 20, file);
    simulate(&scenario, &traj, Format::Ros2, &names, sink, &progress)
        .unwrap_or_else(|e| panic!("{e}"));
    path
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

fn criterion_benches(c: &mut Criterion, log: &Path, out: &Path) {
    let n = read_count(log);
    let mut group = c.benchmark_group("replay/six_minutes");
    group.throughput(Throughput::Elements(n));
    group.sample_size(10);
    group.bench_function("read_only", |b| b.iter(|| read_decode(log, false)));
    group.bench_function("read_decode", |b| b.iter(|| read_decode(log, true)));
    group.bench_function("replay_copy_input", |b| {
        b.iter(|| replay_run(log, out, true, true))
    });
    group.bench_function("replay_no_copy_input", |b| {
        b.iter(|| replay_run(log, out, false, true))
    });
    group.finish();
}

/// Interleaved rounds (floor, replay, replay without copies, …) on `log`.
fn summary(log: &Path, out: &Path, rounds: usize) {
    let _ = read_decode(log, true); // warm the page cache
    replay_run(log, out, true, true);
    let with_copies = record(out);
    replay_run(log, out, false, true);
    let without_copies = record(out);
    size_floor(log, out, &record(log), &without_copies);
    let mut runs: Vec<[Run; 9]> = Vec::new();
    for _ in 0..rounds {
        runs.push([
            read_decode(log, false),
            read_decode(log, true),
            replay_run(log, out, true, true),
            replay_run(log, out, false, true),
            stream_only(log),
            engine_only(log),
            replay_run(log, out, true, false),
            floor_run(log, &with_copies, out),
            floor_run(log, &without_copies, out),
        ]);
    }
    let col = |f: &dyn Fn(&[Run; 9]) -> f64| {
        let mut v: Vec<f64> = runs.iter().map(f).collect();
        median(&mut v)
    };
    let r0 = runs[0];
    println!(
        "RESULT replay.log path={} input_messages={} rounds={rounds}",
        log.display(),
        r0[1].input_messages
    );
    for (k, name) in [
        (0usize, "read_only"),
        (1, "read_decode"),
        (4, "input_stream"),
        (5, "engine_null_sink"),
    ] {
        println!(
            "RESULT replay.{name} seconds={:.3} input_msgs_per_s={:.0} ratio_to_read_decode={:.2}",
            col(&|r| r[k].seconds),
            col(&|r| r[k].input_messages as f64 / r[k].seconds),
            col(&|r| r[k].seconds / r[1].seconds),
        );
    }
    // The estimate with the gyros (attitude matching, theory §12) against specific force alone.
    println!(
        "RESULT replay.gyros seconds={:.3} seconds_no_gyros={:.3} ratio_to_no_gyros={:.2}",
        col(&|r| r[2].seconds),
        col(&|r| r[6].seconds),
        col(&|r| r[2].seconds / r[6].seconds),
    );
    // The work of a replay on any number of threads: the engine (with its own reading) and the
    // writing of its output (the floor less its read); on two cores the wall time cannot be
    // below half of it, whatever overlaps.
    for (floor, name) in [(7usize, "copy_input"), (8, "no_copy_input")] {
        let bound = |r: &[Run; 9]| (r[5].seconds + r[floor].seconds - r[1].seconds) / 2.0;
        println!(
            "RESULT replay.two_core_bound_{name} seconds={:.3} input_msgs_per_s={:.0} ratio_to_floor={:.2}",
            col(&bound),
            col(&|r| r[1].input_messages as f64 / bound(r)),
            col(&|r| bound(r) / r[floor].seconds),
        );
    }
    for (k, floor, name) in [(2usize, 7usize, "copy_input"), (3, 8, "no_copy_input")] {
        println!(
            "RESULT replay.{name} seconds={:.3} input_msgs_per_s={:.0} output_messages={} output_msgs_per_s={:.0} ratio_to_read_decode={:.2} floor_seconds={:.3} ratio_to_floor={:.2}",
            col(&|r| r[k].seconds),
            col(&|r| r[k].input_messages as f64 / r[k].seconds),
            r0[k].output_messages,
            col(&|r| r[k].output_messages as f64 / r[k].seconds),
            col(&|r| r[k].seconds / r[1].seconds),
            col(&|r| r[floor].seconds),
            col(&|r| r[k].seconds / r[floor].seconds),
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let listing = args.iter().any(|a| a == "--list" || a == "--test");
    let summary_only = std::env::var_os("ACCALIGN_BENCH_SUMMARY_ONLY").is_some();
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let out = dir.path().join("out.accalign.mcap");
    let given = std::env::var_os("ACCALIGN_BENCH_LOG").map(PathBuf::from);
    let short = (!summary_only || given.is_none()).then(|| six_minute_log(dir.path()));
    if !summary_only && let Some(short) = &short {
        let mut c = Criterion::default()
            .warm_up_time(Duration::from_secs(1))
            .measurement_time(Duration::from_secs(10))
            .configure_from_args();
        criterion_benches(&mut c, short, &out);
        c.final_summary();
    }
    if !listing {
        let rounds = std::env::var("ACCALIGN_BENCH_ROUNDS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(3);
        let log = given.or(short).unwrap_or_default();
        summary(&log, &out, rounds);
    }
}
