//! `accalign simulate SCENARIO.toml -o LOG.mcap`: a realistic IMU/GNSS log with known truth,
//! plus `LOG.truth.json` beside it (see [`crate::simulate`] and `data/scenarios/README.md`).
//!
//! Exit codes (conventions §6): 65 when the scenario is malformed or cannot be flown (TOML syntax,
//! unknown key, wrong type, value out of range, a segment that cannot follow the previous one,
//! a trajectory reaching the poles); 66 when it cannot be read; 73 when an output exists
//! (without `--force`) or cannot be written; 2 for a wrong command line.

use std::path::PathBuf;

use accalign_core::names::Named;
use clap::Args;

use super::Context;
use crate::cli::named;
use crate::error::{Result, write_stdout};
use crate::simulate::writer::Format;
use crate::simulate::{self, Files, Source, default_truth_path};

/// Long help of `accalign simulate`.
pub const SIMULATE_ABOUT: &str = "\
Simulate a realistic IMU + GNSS log with known truth from a scenario file (TOML; format in \
data/scenarios/README.md): a start position, a sequence of segments (static poses, straight and \
level, coordinated turns with bank, climbs/descents, speed changes, roll/pitch swings and \
heave), rates, the accelerometer triad's errors (conventions §3: bias, scale factors, \
misalignment, non-orthogonality, white noise, bias random walk), gyro and GNSS noise, and a \
seed. The trajectory is integrated on the WGS-84 ellipsoid; the true specific force is \
f = C_n^b (D^n - g^n) from the core.

Output: an MCAP file (zstd, with summary) with sensor_msgs/msg/Imu (body FLU, no orientation), \
sensor_msgs/msg/NavSatFix, geometry_msgs/msg/TwistStamped (ENU) and the reference attitude as \
geometry_msgs/msg/QuaternionStamped (body FLU in ENU) — or, with --format json, accalign.Imu and \
accalign.NavState — and a truth JSON beside it with the error parameters and trajectory \
statistics. The same scenario and seed give byte-identical files. Files are written to a \
temporary name and renamed on success; existing files are kept unless --force.

A malformed scenario (syntax, unknown key, value out of range, a segment that cannot follow the \
previous one) exits with 65, an unreadable one with 66, an existing or unwritable output with 73.";

fn format_help(f: Format) -> &'static str {
    match f {
        Format::Ros2 => "ROS 2 messages (CDR, ros2msg schemas), profile `ros2`",
        Format::Json => "The project's JSON schemas `accalign.Imu` and `accalign.NavState`",
        Format::JsonIncrements => {
            "As json, the IMU as velocity and angle increments (delta_v, delta_theta, interval_s)"
        }
    }
}

/// Arguments of `accalign simulate`.
#[derive(Args, Debug, Clone)]
pub struct SimulateArgs {
    /// The scenario file (TOML).
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: PathBuf,
    /// The MCAP log to write.
    #[arg(short, long, value_name = "LOG.mcap")]
    pub output: PathBuf,
    /// Where to write the truth JSON [default: beside the log, LOG.truth.json].
    #[arg(long, value_name = "FILE.json")]
    pub truth: Option<PathBuf>,
    /// Message format of the log.
    #[arg(long, default_value = "ros2", value_parser = named(format_help))]
    pub format: Format,
    /// Override the scenario's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
}

/// Runs `accalign simulate`.
pub fn run(ctx: &Context, args: &SimulateArgs) -> Result<()> {
    crate::interrupt::install();
    let mut source = Source::from_file(&args.scenario)?;
    if let Some(seed) = args.seed {
        source.scenario.seed = seed;
    }
    let files = Files {
        log: args.output.clone(),
        truth: args
            .truth
            .clone()
            .unwrap_or_else(|| default_truth_path(&args.output)),
        force: args.force,
    };
    let report = simulate::run(&source, args.format, Some(&files), ctx.progress, &mut ())?;
    let stats = &report.trajectory.stats;
    write_stdout(&format!(
        "wrote {} ({} format: {} IMU samples at {} Hz, {} GNSS epochs, {:.1} s) and {}\n",
        args.output.display(),
        args.format.name(),
        stats.imu_samples,
        source.scenario.rates.imu_hz,
        stats.gnss_epochs,
        report.trajectory.duration_s,
        files.truth.display()
    ))
}
