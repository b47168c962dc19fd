//! Writes the seed inputs of every fuzz target (`accalign_cli::fuzzing::Target::seeds`) into
//! `DIR/<target>/seed-<n>`, the corpus layout of cargo-fuzz.
//!
//! Usage: `cargo run -p accalign-cli --example fuzz_seeds -- DIR` (scripts/fuzz-smoke).
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

use std::path::PathBuf;

use accalign_cli::fuzzing::Target;

fn main() -> std::io::Result<()> {
    let dir = PathBuf::from(
        std::env::args_os()
            .nth(1)
            .unwrap_or_else(|| "fuzz/corpus".into()),
    );
    for (name, target) in Target::ALL {
        let sub = dir.join(name);
        std::fs::create_dir_all(&sub)?;
        for (n, seed) in target.seeds().iter().enumerate() {
            std::fs::write(sub.join(format!("seed-{n}")), seed)?;
        }
    }
    Ok(())
}
