//! Bad inputs: each gives its exit code (conventions §6), exactly one `error:` line on stderr, and
//! no panic.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use std::io::Read;

use common::*;
use predicates::prelude::*;

/// Runs `accalign inspect ARGS…`, checks the exit code and that stderr is one `error:` line;
/// returns that line.
fn fails_with(code: i32, args: &[&str]) -> String {
    let out = accalign().arg("inspect").args(args).output().expect("run");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(
        out.status.code(),
        Some(code),
        "args {args:?}, stderr: {stderr}"
    );
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "exactly one line on stderr, got {stderr:?}");
    assert!(lines[0].starts_with("error: "), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    lines[0].to_owned()
}

#[test]
fn missing_file_is_66_and_names_it() {
    let line = fails_with(66, &["/nonexistent/dir/log.mcap"]);
    assert!(line.contains("/nonexistent/dir/log.mcap"), "{line}");
}

#[test]
fn a_directory_is_66() {
    let dir = tempfile::tempdir().expect("tempdir");
    fails_with(66, &[dir.path().to_str().expect("utf-8")]);
}

#[test]
fn garbage_bytes_are_65() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("garbage.mcap");
    let bytes: Vec<u8> = (0..10_000u64)
        .map(|i| (noise(i) * 127.0) as i8 as u8)
        .collect();
    std::fs::write(&path, bytes).expect("write");
    let line = fails_with(65, &[path.to_str().expect("utf-8")]);
    assert!(line.contains("not an MCAP file"), "{line}");
    // An empty file, and the MCAP magic followed by garbage.
    std::fs::write(&path, b"").expect("write");
    fails_with(65, &[path.to_str().expect("utf-8")]);
    let mut magic = b"\x89MCAP0\r\n".to_vec();
    magic.extend((0..5000u64).map(|i| (noise(i + 99) * 127.0) as i8 as u8));
    std::fs::write(&path, magic).expect("write");
    fails_with(65, &[path.to_str().expect("utf-8")]);
}

/// Decision (documented in `commands::inspect`): a file cut off in the middle of a record — what
/// a crashed recorder leaves — is read up to the cut and reported with a warning, exit 0; a cut
/// before the first message leaves nothing to report and is 65.
#[test]
fn truncated_jackal_reads_what_is_there() {
    let mut full = Vec::new();
    std::fs::File::open(jackal())
        .expect("open")
        .read_to_end(&mut full)
        .expect("read");
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("truncated.mcap");
    std::fs::write(&path, &full[..full.len() * 6 / 10]).expect("write");
    let out = accalign()
        .args([
            "inspect",
            path.to_str().expect("utf-8"),
            "--format",
            "json",
            "--position",
            "42.36,-71.09,10",
        ])
        .output()
        .expect("run");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["file"]["truncated"], true);
    let messages = v["file"]["messages"].as_u64().expect("count");
    assert!(messages > 1000 && messages < 6121, "{messages}");
    assert!(v["warnings"].to_string().contains("truncated"));
    // The static interval at the start is still found.
    assert!(
        !v["statics"]["intervals"]
            .as_array()
            .expect("array")
            .is_empty()
    );

    std::fs::write(&path, &full[..100]).expect("write");
    let line = fails_with(65, &[path.to_str().expect("utf-8")]);
    assert!(line.contains("truncated"), "{line}");
}

#[test]
fn no_imu_channel_is_3() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("fix_only.mcap");
    let msgs: Vec<_> = (0..10)
        .map(|i| {
            (
                0,
                i * 100_000_000,
                fix_cdr(i * 100_000_000 + 1, 45.0, 7.0, 200.0, 0),
            )
        })
        .collect();
    write_mcap(&path, indexed_options(), &[Channel::fix("/fix")], &msgs);
    let line = fails_with(3, &[path.to_str().expect("utf-8")]);
    assert!(
        line.contains("no IMU channel") && line.contains("/fix"),
        "{line}"
    );
}

#[test]
fn two_imu_channels_need_a_flag() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("two_imus.mcap");
    let mut msgs = resting_imu(0, 1_000_000_000, 300, 9.81);
    msgs.extend(resting_imu(1, 1_000_000_000, 300, 9.81));
    msgs.sort_by_key(|m| m.1);
    write_mcap(
        &path,
        indexed_options(),
        &[Channel::imu("/imu_a"), Channel::imu("/imu_b")],
        &msgs,
    );
    let p = path.to_str().expect("utf-8");
    let line = fails_with(3, &[p]);
    assert!(
        line.contains("/imu_a") && line.contains("/imu_b") && line.contains("--imu-topic"),
        "{line}"
    );
    accalign()
        .args(["inspect", p, "--imu-topic", "/imu_b"])
        .assert()
        .success()
        .stdout(predicate::str::contains("/imu_b"));
    let line = fails_with(3, &[p, "--imu-topic", "/imu_c"]);
    assert!(
        line.contains("/imu_c") && line.contains("no such topic"),
        "{line}"
    );
}

#[test]
fn an_undecodable_imu_message_is_65_naming_channel_and_record() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("xcdr2.mcap");
    let mut msgs = resting_imu(0, 1_000_000_000, 20, 9.81);
    msgs[5].2[1] = 0x07; // XCDR2 little endian
    write_mcap(&path, indexed_options(), &[Channel::imu("/imu")], &msgs);
    let line = fails_with(65, &[path.to_str().expect("utf-8")]);
    assert!(
        line.contains("'/imu'") && line.contains("message #6") && line.contains("XCDR2"),
        "{line}"
    );
}

#[test]
fn usage_errors_are_2_on_one_line() {
    for args in [
        vec!["inspect"],
        vec!["inspect", "x.mcap", "--bogus"],
        vec!["inspect", "x.mcap", "--position", "1,2"],
        vec![],
    ] {
        let out = accalign().args(&args).output().expect("run");
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.starts_with("error: "), "{stderr}");
    }
}

#[test]
fn help_teaches_every_flag_with_its_unit() {
    let out = accalign()
        .args(["inspect", "--help"])
        .output()
        .expect("run");
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "--position",
        "degrees",
        "metres above the WGS-84 ellipsoid",
        "--static-window",
        "(seconds)",
        "--imu-topic",
        "m/s",
        "--format",
    ] {
        assert!(help.contains(needle), "missing {needle:?} in\n{help}");
    }
    accalign()
        .arg("--help")
        .assert()
        .success()
        .stdout(predicate::str::contains("Exit codes"));
    accalign().arg("--version").assert().success();
}

#[test]
fn a_closed_stdout_pipe_is_success() {
    use std::process::{Command, Stdio};
    let bin = assert_cmd::cargo::cargo_bin("accalign");
    let mut child = Command::new(bin)
        .args([
            "--no-progress",
            "inspect",
            conformance_bag().to_str().expect("utf-8"),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    drop(child.stdout.take()); // the reader goes away before anything is written
    let out = child.wait_with_output().expect("wait");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
