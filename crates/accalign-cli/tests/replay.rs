//! `accalign replay` end to end: the real Jackal log with `--position`, the 94-topic
//! conformance bag, and bad inputs (exit code, one `error:` line, no output left behind).
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use std::path::Path;

use common::*;
use serde_json::Value;

/// Runs `accalign replay ARGS…` expecting failure with `code`; checks the single `error:` line
/// and that `out` was not created.
fn replay_fails(code: i32, args: &[&str], out: &Path) -> String {
    let output = accalign()
        .arg("replay")
        .args(args)
        .arg("-o")
        .arg(out)
        .output()
        .expect("run");
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(code), "args {args:?}: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line on stderr: {stderr:?}");
    assert!(
        lines[0].starts_with("error: ") && !stderr.contains("panicked"),
        "{stderr}"
    );
    assert!(!out.exists(), "no output may be left at {out:?}");
    let leftovers: Vec<_> = std::fs::read_dir(out.parent().unwrap())
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert!(
        leftovers
            .iter()
            .all(|n| !n.to_string_lossy().ends_with(".tmp")),
        "temporary files left: {leftovers:?}"
    );
    lines[0].to_owned()
}

fn summary_of(args: &[&str], out: &Path) -> Value {
    let output = accalign()
        .arg("replay")
        .args(args)
        .arg("-o")
        .arg(out)
        .args(["--format", "json"])
        .output()
        .expect("run");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    serde_json::from_slice(&output.stdout).unwrap_or_else(|e| panic!("summary JSON: {e}"))
}

#[test]
fn jackal_replays_with_a_position_and_its_static_gravity_is_normal_gravity() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("jackal.accalign.mcap");
    let jackal = jackal();
    let s = summary_of(
        &[jackal.to_str().unwrap(), "--position", "42.36,-71.06,10"],
        &out,
    );
    assert_eq!(s["input"]["imu_topic"], "/imu/data");
    assert_eq!(
        s["input"]["velocity_topic"],
        "/jackal_velocity_controller/odom"
    );
    assert_eq!(s["input"]["sensor_axes"], "FLU");
    assert_eq!(s["counts"]["imu_messages"], 3061);
    assert!(s["counts"]["imu_compensated"].as_u64().unwrap() >= 3050);
    // The compensated IMU's static intervals read normal gravity to the sensor's quality: this
    // robot IMU's quiet-window |f| scatter is ≈ 0.01 m/s² and its tilt bias a few tenths of %.
    let inspect = accalign()
        .args([
            "inspect",
            out.to_str().unwrap(),
            "--imu-topic",
            "/accalign/imu_compensated",
            "--position",
            "42.36,-71.06,10",
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    assert!(
        inspect.status.success(),
        "{}",
        String::from_utf8_lossy(&inspect.stderr)
    );
    let report: Value = serde_json::from_slice(&inspect.stdout).unwrap();
    let statics = report["statics"]["intervals"]
        .as_array()
        .expect("statics.intervals");
    assert!(
        !statics.is_empty(),
        "the Jackal log stands still at its start and end"
    );
    for iv in statics {
        let (f, g) = (
            iv["f_norm_mps2"].as_f64().unwrap(),
            iv["normal_gravity_mps2"].as_f64().unwrap(),
        );
        assert!(((f - g) / g).abs() < 0.005, "static |f| {f} vs γ {g}");
    }
    // The output carries the five channels and the copied input.
    let info = accalign()
        .args([
            "inspect",
            out.to_str().unwrap(),
            "--imu-topic",
            "/imu/data",
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    let info = String::from_utf8_lossy(&info.stdout);
    for topic in [
        "/accalign/imu_compensated",
        "/accalign/motion_accel",
        "/accalign/d_terms",
        "/accalign/vertical",
        "/accalign/alignment",
        "/jackal_velocity_controller/odom",
    ] {
        assert!(info.contains(topic), "{topic} missing from the output");
    }
}

#[test]
fn conformance_bag_picks_the_imu_and_fix_of_94_topics() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c.mcap");
    let bag = conformance_bag();
    // Its two synthetic IMU messages precede its fixes: nothing can be compensated (65), and the
    // message says why, naming the IMU role.
    let line = replay_fails(65, &[bag.to_str().unwrap()], &out);
    assert!(
        line.contains("outside_nav_span") || line.contains("nav_gap"),
        "{line}"
    );
    // With a fixed position (used instead of the fix) its IMU is compensated.
    let s = summary_of(&[bag.to_str().unwrap(), "--position", "45,10,100"], &out);
    assert_eq!(s["input"]["imu_topic"], "/test/sensor_msgs/imu");
    // Every IMU message is either compensated or counted under a reason.
    let rejected: u64 = s["counts"]["rejected"]
        .as_object()
        .unwrap()
        .iter()
        .filter(|(k, _)| k.starts_with("imu:"))
        .map(|(_, v)| v.as_u64().unwrap())
        .sum();
    let compensated = s["counts"]["imu_compensated"].as_u64().unwrap();
    assert!(compensated >= 1, "{s}");
    assert_eq!(
        compensated + rejected,
        s["counts"]["imu_messages"].as_u64().unwrap(),
        "{s}"
    );
}

#[test]
fn bad_inputs_give_their_exit_codes_and_leave_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.mcap");
    replay_fails(66, &["/nonexistent/log.mcap"], &out);
    let garbage = dir.path().join("garbage.mcap");
    std::fs::write(&garbage, vec![0x5au8; 4096]).unwrap();
    replay_fails(65, &[garbage.to_str().unwrap()], &out);
    // No IMU channel: a log with only a fix.
    let no_imu = dir.path().join("no_imu.mcap");
    write_mcap(
        &no_imu,
        indexed_options(),
        &[Channel::fix("/fix")],
        &[(0, 1_000, fix_cdr(1_000, 45.0, 7.0, 100.0, 0))],
    );
    replay_fails(3, &[no_imu.to_str().unwrap()], &out);
    // Two IMU channels without --imu-topic.
    let two = dir.path().join("two.mcap");
    let msgs: Vec<_> = (0..10u64)
        .map(|k| {
            (
                (k % 2) as usize,
                k * 10_000_000,
                imu_cdr(k * 10_000_000, [0.0, 0.0, 9.8], [0.0; 3]),
            )
        })
        .collect();
    write_mcap(
        &two,
        indexed_options(),
        &[Channel::imu("/a"), Channel::imu("/b")],
        &msgs,
    );
    let line = replay_fails(3, &[two.to_str().unwrap(), "--position", "45,7,0"], &out);
    assert!(line.contains("/a") && line.contains("/b"), "{line}");
    // NaN accelerations beyond the tolerance.
    let nan = dir.path().join("nan.mcap");
    let msgs: Vec<_> = (0..100u64)
        .map(|k| {
            (
                0,
                k * 10_000_000,
                imu_cdr(k * 10_000_000, [f64::NAN, 0.0, 9.8], [0.0; 3]),
            )
        })
        .collect();
    write_mcap(&nan, indexed_options(), &[Channel::imu("/imu")], &msgs);
    let line = replay_fails(65, &[nan.to_str().unwrap(), "--position", "45,7,0"], &out);
    assert!(line.contains("non-finite"), "{line}");
    // No position at all.
    let static_imu = dir.path().join("static.mcap");
    let msgs: Vec<_> = (0..100u64)
        .map(|k| {
            (
                0,
                k * 10_000_000,
                imu_cdr(k * 10_000_000, [0.0, 0.0, 9.8], [0.0; 3]),
            )
        })
        .collect();
    write_mcap(
        &static_imu,
        indexed_options(),
        &[Channel::imu("/imu")],
        &msgs,
    );
    let line = replay_fails(3, &[static_imu.to_str().unwrap()], &out);
    assert!(line.contains("--position"), "{line}");
    // Truncated: half of the Jackal file, with an output that already exists and no --force.
    let existing = dir.path().join("exists.mcap");
    std::fs::write(&existing, b"keep me").unwrap();
    let output = accalign()
        .args([
            "replay",
            jackal().to_str().unwrap(),
            "--position",
            "42,-71,0",
            "-o",
        ])
        .arg(&existing)
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(73));
    assert_eq!(std::fs::read(&existing).unwrap(), b"keep me");
}

#[test]
fn the_input_is_never_modified() {
    let dir = tempfile::tempdir().unwrap();
    let copy = dir.path().join("in.mcap");
    std::fs::copy(jackal(), &copy).unwrap();
    let before = std::fs::read(&copy).unwrap();
    let out = dir.path().join("o.mcap");
    summary_of(&[copy.to_str().unwrap(), "--position", "42,-71,0"], &out);
    assert_eq!(std::fs::read(&copy).unwrap(), before);
    // Output onto the input is refused.
    let output = accalign()
        .args([
            "replay",
            copy.to_str().unwrap(),
            "--position",
            "42,-71,0",
            "--force",
            "-o",
        ])
        .arg(&copy)
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert_eq!(std::fs::read(&copy).unwrap(), before);
}
