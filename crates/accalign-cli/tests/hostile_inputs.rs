//! Hostile content (robustness issue): non-finite values, duplicated, out-of-order and
//! backward stamps, hour-long gaps, zero-length messages, megabyte frame ids, a schema with the
//! right name and the wrong layout, and length fields that claim 4 GiB. Each log is replayed by
//! the binary under a 1 GiB address-space limit and a time bound: the run ends with a
//! documented exit code, one `error:` line when it fails, nothing left at the output path, and
//! no 4 GiB allocation (which the limit would turn into an abort).
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use accalign_cli::msg::ros::{Header, Imu, RosMessage, Time};
use common::*;
use serde_json::Value;

const IMU_HZ: u64 = 100;
const STEP_NS: u64 = 1_000_000_000 / IMU_HZ;
const T0_NS: u64 = 100_000_000_000;

/// The outcome of one replay.
struct Run {
    code: Option<i32>,
    stderr: String,
    summary: Option<Value>,
}

/// Replays `log` with `--format json` under `ulimit -v` 1 GiB and a 60 s bound, checking the
/// invariants every outcome shares.
fn replay(log: &Path, extra: &[&str]) -> Run {
    let out_dir = log.with_extension("out");
    std::fs::create_dir_all(&out_dir).expect("mkdir");
    let output = out_dir.join("out.mcap");
    let bin = assert_cmd::cargo::cargo_bin!("accalign");
    let mut cmd = Command::new("sh");
    cmd.arg("-c")
        .arg(r#"ulimit -v 1048576 && exec "$@""#)
        .arg("sh")
        .arg(bin)
        .args([
            "--no-progress",
            "replay",
            "--no-copy-input",
            "--format",
            "json",
        ])
        .arg(log)
        .arg("-o")
        .arg(&output)
        .args(extra);
    let started = Instant::now();
    let out = assert_cmd::Command::from_std(cmd)
        .timeout(Duration::from_secs(60))
        .output()
        .expect("run");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        started.elapsed() < Duration::from_secs(60),
        "{log:?}: no exit within 60 s"
    );
    assert!(!stderr.contains("panicked"), "{log:?}: {stderr}");
    assert!(
        !stderr.contains("memory allocation"),
        "{log:?}: allocation beyond 1 GiB: {stderr}"
    );
    let code = out.status.code();
    let left: Vec<_> = std::fs::read_dir(&out_dir)
        .expect("read_dir")
        .flatten()
        .map(|e| e.file_name())
        .collect();
    if code == Some(0) {
        assert_eq!(left.len(), 1, "{log:?}: {left:?}");
    } else {
        assert!(left.is_empty(), "{log:?}: left behind {left:?}");
        let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
        assert_eq!(errors.len(), 1, "{log:?}: {stderr}");
    }
    std::fs::remove_dir_all(&out_dir).expect("clean");
    let summary = (code == Some(0)).then(|| serde_json::from_slice(&out.stdout).expect("JSON"));
    Run {
        code,
        stderr,
        summary,
    }
}

fn succeeds(log: &Path) -> Value {
    let run = replay(log, &[]);
    assert_eq!(run.code, Some(0), "{log:?}: {}", run.stderr);
    run.summary.expect("summary")
}

fn fails(log: &Path, code: i32) -> String {
    let run = replay(log, &[]);
    assert_eq!(run.code, Some(code), "{log:?}: {}", run.stderr);
    run.stderr
}

type Messages = Vec<(usize, u64, Vec<u8>)>;

/// A resting IMU (channel 0, 100 Hz) and a fix (channel 1, 10 Hz) over `seconds` from `t0_ns`.
fn resting_log(t0_ns: u64, seconds: u64) -> Messages {
    let n = seconds * IMU_HZ;
    let mut msgs = resting_imu(0, t0_ns, n, 9.806);
    for i in (0..n).step_by(10) {
        let t = t0_ns + i * STEP_NS;
        msgs.push((1, t, fix_cdr(t, 45.0, 7.0, 300.0, 0)));
    }
    msgs.sort_by_key(|m| m.1);
    msgs
}

fn channels() -> [Channel; 2] {
    [Channel::imu("/imu"), Channel::fix("/fix")]
}

struct Dir(tempfile::TempDir);

impl Dir {
    fn new() -> Self {
        Self(tempfile::tempdir().expect("tempdir"))
    }
    fn log(&self, name: &str, options: mcap::WriteOptions, msgs: &Messages) -> PathBuf {
        let path = self.0.path().join(name);
        write_mcap(&path, options, &channels(), msgs);
        path
    }
}

fn count(summary: &Value, key: &str) -> u64 {
    summary["counts"][key]
        .as_u64()
        .unwrap_or_else(|| panic!("{key}: {summary}"))
}

fn rejected(summary: &Value, reason: &str) -> u64 {
    summary["counts"]["rejected"][reason].as_u64().unwrap_or(0)
}

/// An IMU message whose acceleration is `f` (FLU) at `t_ns`.
fn imu_with(t_ns: u64, f: [f64; 3]) -> Vec<u8> {
    imu_cdr(t_ns, f, [0.0; 3])
}

#[test]
fn non_finite_values_are_counted_or_refused() {
    let dir = Dir::new();
    let mut msgs = resting_log(T0_NS, 20);
    let imu_at = |msgs: &Messages, k: usize| {
        msgs.iter()
            .enumerate()
            .filter(|(_, m)| m.0 == 0)
            .nth(k)
            .map(|(i, _)| i)
            .expect("imu message")
    };
    for (k, f) in [
        (500, [f64::NAN, 0.0, 9.8]),
        (900, [0.0, f64::INFINITY, 9.8]),
    ] {
        let i = imu_at(&msgs, k);
        msgs[i].2 = imu_with(msgs[i].1, f);
    }
    let fix = msgs
        .iter()
        .position(|m| m.0 == 1 && m.1 > T0_NS + 5_000_000_000);
    let fix = fix.expect("fix");
    msgs[fix].2 = fix_cdr(msgs[fix].1, f64::NAN, 7.0, f64::INFINITY, 0);
    let s = succeeds(&dir.log("few.mcap", indexed_options(), &msgs));
    let summary = s.to_string();
    assert_eq!(rejected(&s, "imu:non_finite"), 2, "{summary}");
    assert_eq!(rejected(&s, "position:non_finite"), 1, "{summary}");
    assert_eq!(count(&s, "imu_messages"), 2000);
    // Every IMU sample beyond the two bad ones and the smoothing window's edges is used.
    assert!(count(&s, "imu_compensated") > 1700, "{summary}");
    // Non-finite accelerations throughout: refused with 65.
    for m in msgs.iter_mut().filter(|m| m.0 == 0) {
        m.2 = imu_with(m.1, [f64::NAN; 3]);
    }
    let line = fails(&dir.log("all.mcap", indexed_options(), &msgs), 65);
    assert!(line.contains("non-finite"), "{line}");
}

#[test]
fn duplicated_out_of_order_and_backward_stamps() {
    let dir = Dir::new();
    let base = resting_log(T0_NS, 20);
    // Every tenth message twice.
    let mut dup = Vec::new();
    for (i, m) in base.iter().enumerate() {
        dup.push(m.clone());
        if i % 10 == 0 {
            dup.push(m.clone());
        }
    }
    let s = succeeds(&dir.log("dup.mcap", indexed_options(), &dup));
    assert!(count(&s, "imu_compensated") > 1700, "{s}");
    // Neighbours swapped in a log without a summary (read front to back).
    let mut swapped = base.clone();
    for pair in swapped.chunks_mut(2) {
        pair.reverse();
    }
    let s = succeeds(&dir.log("swapped.mcap", no_summary_options(), &swapped));
    assert!(count(&s, "imu_compensated") > 1700, "{s}");
    // The second half of the log stamped 15 s earlier: time goes backwards mid-file.
    let half = base.len() / 2;
    let mut back = base.clone();
    for m in &mut back[half..] {
        m.1 -= 15_000_000_000;
        m.2 = match m.0 {
            0 => imu_with(m.1, [0.0, 0.0, 9.806]),
            _ => fix_cdr(m.1, 45.0, 7.0, 300.0, 0),
        };
    }
    for options in [no_summary_options(), indexed_options()] {
        let run = replay(&dir.log("back.mcap", options, &back), &[]);
        assert!(matches!(run.code, Some(0 | 65)), "{}", run.stderr);
    }
}

#[test]
fn an_hour_long_gap_is_flagged_not_filled() {
    let dir = Dir::new();
    let mut msgs = resting_log(T0_NS, 10);
    msgs.extend(resting_log(T0_NS + 3_610_000_000_000, 10));
    let s = succeeds(&dir.log("gap.mcap", indexed_options(), &msgs));
    assert_eq!(count(&s, "imu_messages"), 2000);
    // Both stretches are compensated (less the smoothing window at their edges), nothing in
    // between is invented.
    let used = count(&s, "imu_compensated");
    assert!((1600..=2000).contains(&used), "{s}");
}

#[test]
fn zero_length_messages_are_malformed_data() {
    let dir = Dir::new();
    let mut msgs = resting_log(T0_NS, 10);
    let i = msgs
        .iter()
        .position(|m| m.0 == 0 && m.1 > T0_NS + 2_000_000_000);
    msgs[i.expect("imu")].2.clear();
    let line = fails(&dir.log("empty_imu.mcap", indexed_options(), &msgs), 65);
    assert!(line.contains("'/imu'"), "{line}");
    let mut msgs = resting_log(T0_NS, 10);
    let i = msgs
        .iter()
        .position(|m| m.0 == 1 && m.1 > T0_NS + 2_000_000_000);
    msgs[i.expect("fix")].2.clear();
    let line = fails(&dir.log("empty_fix.mcap", indexed_options(), &msgs), 65);
    assert!(line.contains("'/fix'"), "{line}");
}

#[test]
fn megabyte_frame_ids_pass_through() {
    let dir = Dir::new();
    let mut msgs = resting_log(T0_NS, 10);
    let long = "x".repeat(1 << 20);
    for m in msgs.iter_mut().filter(|m| m.0 == 0).step_by(100) {
        let mut imu = Imu::decode(&m.2).expect("decode");
        imu.header = Header {
            stamp: Time::from_ns(m.1),
            frame_id: long.clone(),
        };
        m.2 = imu.encode().expect("encode");
    }
    let s = succeeds(&dir.log("long_frame.mcap", indexed_options(), &msgs));
    assert!(count(&s, "imu_compensated") > 700, "{s}");
}

#[test]
fn right_schema_name_wrong_layout() {
    let dir = Dir::new();
    // The IMU channel carries NavSatFix bytes.
    let mut msgs = resting_log(T0_NS, 10);
    for m in msgs.iter_mut().filter(|m| m.0 == 0) {
        m.2 = fix_cdr(m.1, 45.0, 7.0, 300.0, 0);
    }
    let line = fails(&dir.log("imu_as_fix.mcap", indexed_options(), &msgs), 65);
    assert!(line.contains("'/imu'"), "{line}");
    // The fix channel carries IMU bytes: whatever they decode to, no panic, a documented code.
    let mut msgs = resting_log(T0_NS, 10);
    for m in msgs.iter_mut().filter(|m| m.0 == 1) {
        m.2 = imu_with(m.1, [0.0, 0.0, 9.8]);
    }
    let run = replay(&dir.log("fix_as_imu.mcap", indexed_options(), &msgs), &[]);
    assert!(matches!(run.code, Some(0 | 3 | 65)), "{}", run.stderr);
}

/// Byte offset of the first record with `opcode` at or after `from`, walking records.
fn find_record(bytes: &[u8], mut at: usize, opcode: u8) -> usize {
    while at + 9 <= bytes.len() {
        if bytes[at] == opcode {
            return at;
        }
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().expect("8 bytes"));
        at += 9 + len as usize;
    }
    panic!("no record {opcode:#x}");
}

const HEADER_END: usize = 8;
const FOUR_GIB: u64 = 1 << 32;

fn patch_u64(bytes: &mut [u8], at: usize, value: u64) {
    bytes[at..at + 8].copy_from_slice(&value.to_le_bytes());
}

#[test]
fn four_gib_length_claims_are_not_allocated() {
    let dir = Dir::new();
    let msgs = resting_log(T0_NS, 5);
    let plain = std::fs::read(dir.log("plain.mcap", no_summary_options().compression(None), &msgs))
        .expect("read");
    let zstd = std::fs::read(dir.log("zstd.mcap", no_summary_options(), &msgs)).expect("read");
    let indexed = std::fs::read(dir.log("indexed.mcap", indexed_options(), &msgs)).expect("read");
    let write = |name: &str, bytes: &[u8]| {
        let path = dir.0.path().join(name);
        std::fs::write(&path, bytes).expect("write");
        path
    };
    let mut cases: Vec<(&str, Vec<u8>)> = Vec::new();
    // A chunk that claims 4 GiB once uncompressed (linear path).
    let mut b = zstd.clone();
    let chunk = find_record(&b, HEADER_END, 0x06);
    patch_u64(&mut b, chunk + 25, FOUR_GIB);
    cases.push(("chunk_uncompressed", b));
    // A chunk record whose own length claims 4 GiB.
    let mut b = zstd.clone();
    patch_u64(&mut b, chunk + 1, FOUR_GIB);
    cases.push(("chunk_length", b));
    // The first record inside an uncompressed chunk (a schema) claims 4 GiB.
    let mut b = plain.clone();
    let chunk = find_record(&b, HEADER_END, 0x06);
    let compression_len = u32::from_le_bytes(b[chunk + 37..chunk + 41].try_into().expect("4"));
    let first = chunk + 41 + compression_len as usize + 8;
    patch_u64(&mut b, first + 1, FOUR_GIB);
    cases.push(("record_in_chunk", b));
    // A CDR string (the first IMU message's frame_id) that claims 4 GiB − 1 bytes.
    let mut b = plain.clone();
    let frame = b
        .windows(9)
        .position(|w| w == b"imu_link\0")
        .expect("frame id");
    b[frame - 4..frame].copy_from_slice(&u32::MAX.to_le_bytes());
    cases.push(("cdr_string", b));
    // The summary's chunk index claims 4 GiB uncompressed (indexed path).
    let mut b = indexed.clone();
    let footer = b.len() - 8 - 29;
    let summary_start =
        u64::from_le_bytes(b[footer + 9..footer + 17].try_into().expect("8")) as usize;
    b[footer + 25..footer + 29].copy_from_slice(&[0; 4]); // no summary CRC to fail first
    let index = find_record(&b, summary_start, 0x08) + 9;
    let map_len = u32::from_le_bytes(b[index + 32..index + 36].try_into().expect("4")) as usize;
    let compression = index + 36 + map_len + 8;
    let compression_len =
        u32::from_le_bytes(b[compression..compression + 4].try_into().expect("4")) as usize;
    let sizes = compression + 4 + compression_len;
    patch_u64(&mut b, sizes + 8, FOUR_GIB);
    cases.push(("chunk_index_uncompressed", b.clone()));
    patch_u64(&mut b, sizes, FOUR_GIB);
    cases.push(("chunk_index_compressed", b));
    // The header's profile string claims 4 GiB − 1 bytes (found by the replay fuzz target:
    // mcap reserved the claimed length before reading it).
    let mut b = plain.clone();
    b[HEADER_END + 9..HEADER_END + 13].copy_from_slice(&u32::MAX.to_le_bytes());
    cases.push(("header_string", b));
    for (name, bytes) in cases {
        let line = fails(&write(&format!("{name}.mcap"), &bytes), 65);
        assert!(
            line.contains("MCAP") || line.contains("message"),
            "{name}: {line}"
        );
    }
    // A schema name in the summary claims 4 GiB − 1 bytes: the summary is unreadable, the
    // data section is intact and is read front to back.
    let mut b = indexed.clone();
    b[footer + 25..footer + 29].copy_from_slice(&[0; 4]);
    let schema = find_record(&b, summary_start, 0x03) + 9;
    b[schema + 2..schema + 6].copy_from_slice(&u32::MAX.to_le_bytes());
    let s = succeeds(&write("summary_schema.mcap", &b));
    assert!(count(&s, "imu_compensated") > 300, "{s}");
}
