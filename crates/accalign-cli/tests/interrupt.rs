//! Interruption (robustness issue): SIGINT and SIGKILL in the middle of a replay leave nothing
//! at the output path and the input byte-identical. SIGINT also removes the temporary file and
//! exits 130; after SIGKILL only the hidden temporary file (`.NAME.*.tmp`) can remain beside the
//! target, and the next run writes the target normally.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn sample_log() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/survey_line.mcap")
}

fn start_replay(input: &Path, output: &Path) -> Child {
    Command::new(assert_cmd::cargo::cargo_bin!("accalign"))
        .args(["--no-progress", "replay"])
        .arg(input)
        .arg("-o")
        .arg(output)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn")
}

/// Waits until the replay has created its temporary file in `dir` (it is writing), or fails
/// if the process ends first.
fn wait_until_writing(child: &mut Child, dir: &Path) {
    let deadline = Instant::now() + Duration::from_secs(60);
    while Instant::now() < deadline {
        let entries = std::fs::read_dir(dir).expect("read_dir").count();
        if entries > 0 {
            return;
        }
        if let Some(status) = child.try_wait().expect("try_wait") {
            panic!("the replay ended ({status}) before it started writing");
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    panic!("the replay did not start writing within 60 s");
}

fn signal(child: &Child, name: &str) {
    let status = Command::new("kill")
        .arg(format!("-{name}"))
        .arg(child.id().to_string())
        .status()
        .expect("kill");
    assert!(status.success());
}

fn names(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .expect("read_dir")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect()
}

/// A copy of the sample log in a fresh folder, an empty output folder, and the log's bytes.
fn setup() -> (tempfile::TempDir, PathBuf, PathBuf, Vec<u8>) {
    let dir = tempfile::tempdir().expect("tempdir");
    let input = dir.path().join("in.mcap");
    std::fs::copy(sample_log(), &input).expect("copy");
    let out_dir = dir.path().join("out");
    std::fs::create_dir(&out_dir).expect("mkdir");
    let before = std::fs::read(&input).expect("read");
    (dir, input, out_dir, before)
}

#[test]
fn sigint_during_replay_exits_130_and_leaves_nothing() {
    let (_dir, input, out_dir, before) = setup();
    let output = out_dir.join("out.mcap");
    let mut child = start_replay(&input, &output);
    wait_until_writing(&mut child, &out_dir);
    signal(&child, "INT");
    let out = child.wait_with_output().expect("wait");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(!output.exists());
    assert!(names(&out_dir).is_empty(), "{:?}", names(&out_dir));
    assert!(
        std::fs::read(&input).expect("read") == before,
        "input changed"
    );
}

#[test]
fn sigkill_during_replay_leaves_no_partial_output() {
    let (_dir, input, out_dir, before) = setup();
    let output = out_dir.join("out.mcap");
    let mut child = start_replay(&input, &output);
    wait_until_writing(&mut child, &out_dir);
    signal(&child, "KILL");
    let status = child.wait().expect("wait");
    assert_eq!(status.code(), None, "killed by the signal");
    assert!(!output.exists(), "a partial file at the output path");
    for name in names(&out_dir) {
        assert!(
            name.starts_with(".out.mcap.") && name.ends_with(".tmp"),
            "{name}"
        );
    }
    assert!(
        std::fs::read(&input).expect("read") == before,
        "input changed"
    );
    // The next run is not disturbed by the leftover temporary file.
    let status = start_replay(&input, &output).wait().expect("wait");
    assert!(status.success());
    assert!(output.exists());
}
