//! The corpus test of the robustness issue: every sample log shipped in `data/` is cut at 200
//! evenly spaced points and mutated in 1,000 seeded ways, and each damaged copy is replayed by
//! the binary. Every run must end within a time bound with exit 0, 3 or 65; a failing run with
//! exactly one `error:` line on stderr and nothing at the output path (no temporary file
//! either); no run may panic.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use std::path::{Path, PathBuf};
use std::time::Duration;

use common::accalign;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const CUTS: usize = 200;
const MUTATIONS: u64 = 1000;
/// Far above the ≈ 0.4 s a sample log takes: only a hang reaches it.
const TIME_BOUND: Duration = Duration::from_secs(60);

/// The sample logs of `data/` (replay outputs, `*.accalign.mcap`, excluded).
fn sample_logs() -> Vec<PathBuf> {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data");
    let mut logs: Vec<PathBuf> = std::fs::read_dir(&data)
        .unwrap_or_else(|e| panic!("{}: {e}", data.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            name.ends_with(".mcap") && !name.ends_with(".accalign.mcap")
        })
        .collect();
    logs.sort();
    assert!(!logs.is_empty(), "no sample log in {}", data.display());
    logs
}

/// Replays `bytes` from a fresh directory; returns a description of what went wrong, if
/// anything did.
fn replay_damaged(bytes: &[u8]) -> Option<String> {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("tempdir: {e}"));
    let input = dir.path().join("in.mcap");
    std::fs::write(&input, bytes).unwrap_or_else(|e| panic!("write: {e}"));
    let out_dir = dir.path().join("out");
    std::fs::create_dir(&out_dir).unwrap_or_else(|e| panic!("mkdir: {e}"));
    let output = out_dir.join("out.mcap");
    let run = accalign()
        .timeout(TIME_BOUND)
        .args(["replay", "--no-copy-input", "-o"])
        .arg(&output)
        .arg(&input)
        .output()
        .unwrap_or_else(|e| panic!("run: {e}"));
    let stderr = String::from_utf8_lossy(&run.stderr);
    let code = run.status.code();
    let errors = stderr.lines().filter(|l| l.starts_with("error:")).count();
    let left: Vec<_> = std::fs::read_dir(&out_dir)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.file_name())).collect())
        .unwrap_or_default();
    let problem = match code {
        None => Some("killed: no exit within the time bound (hang?)".to_string()),
        _ if stderr.contains("panicked") => Some("panic".into()),
        Some(0) if left.len() == 1 && output.exists() => None,
        Some(0) => Some(format!("exit 0 but the output folder holds {left:?}")),
        Some(3 | 65) if errors != 1 => Some(format!("{errors} error lines")),
        Some(3 | 65) if !left.is_empty() => Some(format!("left behind: {left:?}")),
        Some(3 | 65) => None,
        Some(c) => Some(format!("exit {c}")),
    };
    problem.map(|p| format!("{p}; stderr: {}", stderr.trim_end()))
}

/// Runs `cases` (name, damaged bytes) and fails listing every case that went wrong.
fn run_all(cases: impl Iterator<Item = (String, Vec<u8>)>) {
    let mut failures = Vec::new();
    let mut n = 0;
    for (name, bytes) in cases {
        n += 1;
        if let Some(problem) = replay_damaged(&bytes) {
            failures.push(format!("{name}: {problem}"));
        }
    }
    assert!(n > 0);
    assert!(
        failures.is_empty(),
        "{} of {n} cases failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn every_truncation_of_the_sample_logs() {
    for log in sample_logs() {
        let bytes = std::fs::read(&log).unwrap_or_else(|e| panic!("{}: {e}", log.display()));
        let name = log.display().to_string();
        run_all((0..CUTS).map(|i| {
            let cut = bytes.len() * i / CUTS;
            (format!("{name} cut at {cut}"), bytes[..cut].to_vec())
        }));
    }
}

/// One mutation: 1 to 8 bytes of the log set to random values, positions and values from a
/// ChaCha8 stream seeded with the case number.
fn mutate(bytes: &[u8], seed: u64) -> Vec<u8> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = bytes.to_vec();
    for _ in 0..rng.random_range(1..=8) {
        let at = rng.random_range(0..out.len());
        out[at] = rng.random();
    }
    out
}

fn mutations(range: std::ops::Range<u64>) {
    for log in sample_logs() {
        let bytes = std::fs::read(&log).unwrap_or_else(|e| panic!("{}: {e}", log.display()));
        let name = log.display().to_string();
        run_all(
            range
                .clone()
                .map(|seed| (format!("{name} mutation {seed}"), mutate(&bytes, seed))),
        );
    }
}

// The 1,000 mutations in two halves, so that the test harness runs them on both cores.
#[test]
fn first_half_of_the_mutations_of_the_sample_logs() {
    mutations(0..MUTATIONS / 2);
}

#[test]
fn second_half_of_the_mutations_of_the_sample_logs() {
    mutations(MUTATIONS / 2..MUTATIONS);
}
