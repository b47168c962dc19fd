//! Corrupt and unusual files: the linear fallback with every chunk compression, a record length
//! that overruns its chunk (mcap 0.26's own streaming reader underflows there), and a small
//! deterministic mutation run — every outcome is an exit code with one `error:` line, never a
//! panic.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use accalign_cli::input::{Access, Input, InputOptions, RoleOverrides, Roles, Scope};
use common::*;

fn count_linear(path: &std::path::Path) -> usize {
    let input = Input::open(path, InputOptions::default()).expect("open");
    assert!(
        matches!(input.info().access, Access::Linear(_)),
        "{:?}",
        input.info().access
    );
    let roles = Roles::detect(input.info(), &RoleOverrides::default()).expect("roles");
    let items: Vec<_> = input
        .stream(&roles, Scope::AllChannels)
        .expect("stream")
        .collect();
    items
        .into_iter()
        .filter(|i| i.as_ref().map(|_| true).expect("item"))
        .count()
}

#[test]
fn linear_fallback_reads_every_chunk_compression() {
    let dir = tempfile::tempdir().expect("tempdir");
    for (name, compression) in [
        ("none", None),
        ("zstd", Some(mcap::Compression::Zstd)),
        ("lz4", Some(mcap::Compression::Lz4)),
    ] {
        let path = dir.path().join(format!("{name}.mcap"));
        let options = no_summary_options()
            .compression(compression)
            .chunk_size(Some(4096));
        write_mcap(
            &path,
            options,
            &[Channel::imu("/imu")],
            &resting_imu(0, 1_000_000_000, 300, 9.81),
        );
        assert_eq!(count_linear(&path), 300, "{name}");
    }
}

/// A message record inside an uncompressed chunk whose length field claims more bytes than the
/// chunk holds: exit 65, no panic, no huge allocation.
#[test]
fn record_longer_than_its_chunk_is_65() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("overrun.mcap");
    let msgs = resting_imu(0, 1_000_000_000, 50, 9.81);
    let payload = msgs[0].2.clone();
    write_mcap(
        &path,
        no_summary_options().compression(None),
        &[Channel::imu("/imu")],
        &msgs,
    );
    let mut bytes = std::fs::read(&path).expect("read");
    let at = bytes
        .windows(payload.len())
        .position(|w| w == payload.as_slice())
        .expect("payload in file");
    // Message record: opcode (1), length (8), channel (2), sequence (4), log/publish time (16).
    let record = at - 31;
    assert_eq!(bytes[record], 0x05, "message opcode");
    for claimed in [u64::MAX, 1 << 40, 100_000] {
        bytes[record + 1..record + 9].copy_from_slice(&claimed.to_le_bytes());
        std::fs::write(&path, &bytes).expect("write");
        let out = accalign()
            .args(["inspect", path.to_str().expect("utf-8")])
            .output()
            .expect("run");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(65), "claimed {claimed}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
    }
}

/// Deterministic mutations of the conformance bag (uncompressed chunks) and the Jackal log (zstd)
/// with the footer cut off, so that the linear reader sees the damage.
#[test]
fn mutated_logs_never_panic() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("mutated.mcap");
    let sources = [
        std::fs::read(conformance_bag()).expect("read"),
        std::fs::read(jackal()).expect("read"),
    ];
    for case in 0..40u64 {
        let src = &sources[(case % 2) as usize];
        let mut bytes = src[..src.len() - 30].to_vec();
        for k in 0..(1 + case % 7) {
            let at =
                ((noise(case * 31 + k).abs() * bytes.len() as f64) as usize).min(bytes.len() - 1);
            bytes[at] = (noise(case * 17 + k) * 127.0) as i8 as u8;
        }
        std::fs::write(&path, &bytes).expect("write");
        let out = accalign()
            .args(["inspect", path.to_str().expect("utf-8"), "--format", "json"])
            .output()
            .expect("run");
        let stderr = String::from_utf8_lossy(&out.stderr);
        let code = out.status.code();
        assert!(
            matches!(code, Some(0 | 3 | 65)),
            "case {case}: {code:?} {stderr}"
        );
        assert!(!stderr.contains("panicked"), "case {case}: {stderr}");
        if code != Some(0) {
            assert_eq!(stderr.lines().count(), 1, "case {case}: {stderr}");
        }
    }
}

/// One flipped bit in a message of an uncompressed chunk decodes fine; the chunk's CRC catches
/// it on both reading paths (exit 65) instead of replaying a wrong value.
#[test]
fn a_damaged_chunk_fails_its_crc_on_both_paths() {
    let dir = tempfile::tempdir().expect("tempdir");
    let msgs = resting_imu(0, 1_000_000_000, 300, 9.81);
    let payload = msgs[100].2.clone();
    for (name, options) in [
        ("indexed", indexed_options().compression(None)),
        ("linear", no_summary_options().compression(None)),
    ] {
        let path = dir.path().join(format!("{name}.mcap"));
        write_mcap(&path, options, &[Channel::imu("/imu")], &msgs);
        let mut bytes = std::fs::read(&path).expect("read");
        let at = bytes
            .windows(payload.len())
            .position(|w| w == payload.as_slice())
            .expect("payload in file");
        bytes[at + payload.len() - 1] ^= 0x01; // the last byte of its acceleration z
        std::fs::write(&path, &bytes).expect("write");
        let out = accalign()
            .args(["replay", "--position", "45,7,0", "--no-copy-input", "-o"])
            .arg(dir.path().join(format!("{name}.out.mcap")))
            .arg(&path)
            .output()
            .expect("run");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(65), "{name}: {stderr}");
        assert!(stderr.contains("Chunk CRC failed"), "{name}: {stderr}");
    }
}
