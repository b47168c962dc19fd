//! `accalign simulate SCENARIO.toml -o LOG.mcap`: a realistic IMU/GNSS log with known truth,
//! plus `LOG.truth.json` beside it (see [`crate::simulate`] and `data/scenarios/README.md`).
//!
//! Exit codes (conventions §6): 65 when the scenario is malformed or cannot be flown (TOML syntax,
//! unknown key, wrong type, value out of range, a segment that cannot follow the previous one,
//! a trajectory reaching the poles); 66 when it cannot be read; 73 when an output exists
//! (without `--force`) or cannot be written; 2 for a wrong command line.

use std::fs;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use clap::Args;

use super::Context;
use crate::error::{Error, Result, write_stdout};
use crate::progress::Progress;
use crate::simulate::scenario::Scenario;
use crate::simulate::trajectory::Trajectory;
use crate::simulate::truth::TruthReport;
use crate::simulate::writer::{AtomicOutput, Format};
use crate::simulate::{Observer, RunNames, simulate_observed};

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
    #[arg(long, value_enum, default_value_t = Format::Ros2)]
    pub format: Format,
    /// Override the scenario's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
}

/// `LOG.truth.json` beside `LOG.mcap`.
pub fn default_truth_path(log: &Path) -> PathBuf {
    log.with_extension("truth.json")
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Checks the text of the scenario file `path` (65 when malformed).
pub fn parse_scenario(path: &Path, text: &str) -> Result<Scenario> {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    Scenario::from_toml(text, &stem)
        .map_err(|e| Error::data(format!("{}: {}", path.display(), e.0)))
}

/// Runs `accalign simulate`.
pub fn run(ctx: &Context, args: &SimulateArgs) -> Result<()> {
    crate::interrupt::install();
    let text =
        fs::read_to_string(&args.scenario).map_err(|e| Error::input_io(&args.scenario, &e))?;
    let mut scenario = parse_scenario(&args.scenario, &text)?;
    if let Some(seed) = args.seed {
        scenario.seed = seed;
    }
    let (report, truth_path) = write_simulation(ctx, args, &text, &scenario, &mut ())?;
    let stats = &report.trajectory.stats;
    write_stdout(&format!(
        "wrote {} ({} format: {} IMU samples at {} Hz, {} GNSS epochs, {:.1} s) and {}\n",
        args.output.display(),
        args.format.name(),
        stats.imu_samples,
        scenario.rates.imu_hz,
        stats.gnss_epochs,
        report.trajectory.duration_s,
        truth_path.display()
    ))
}

/// Simulates `scenario` (parsed from `text`, the file `args.scenario`, with `args.seed` applied)
/// into `args.output` and its truth JSON exactly as `accalign simulate` writes them (temporary
/// files renamed on success, existing ones kept unless `args.force`), handing every sample to
/// `observer` (the Python package collects arrays). Returns the truth report and the truth
/// file's path. Neither prints nor installs the Ctrl-C handler.
pub fn write_simulation(
    ctx: &Context,
    args: &SimulateArgs,
    text: &str,
    scenario: &Scenario,
    observer: &mut dyn Observer,
) -> Result<(TruthReport, PathBuf)> {
    let in_scenario = |e: String| Error::data(format!("{}: {e}", args.scenario.display()));
    let trajectory = Trajectory::new(scenario).map_err(|e| in_scenario(e.0))?;
    let n = trajectory.sample_count(scenario.rates.imu_hz);
    let truth_path = args
        .truth
        .clone()
        .unwrap_or_else(|| default_truth_path(&args.output));
    if truth_path == args.output {
        return Err(Error::usage("--truth must differ from --output"));
    }
    let log_out = AtomicOutput::create(&args.output, args.force)?;
    let truth_out = AtomicOutput::create(&truth_path, args.force)?;
    let names = RunNames {
        scenario_file: &file_name(&args.scenario),
        scenario_text: text,
        mcap_file: &file_name(&args.output),
        truth_file: &file_name(&truth_path),
    };
    let progress = Progress::new(ctx.progress, Some(n), "simulate");
    let sink = BufWriter::with_capacity(1 << 20, log_out.file());
    let result = simulate_observed(
        scenario,
        &trajectory,
        args.format,
        &names,
        sink,
        &progress,
        observer,
    );
    progress.finish();
    let (sink, report) = result.map_err(|e| {
        if e.exit_code() == 65 {
            in_scenario(e.message().to_owned())
        } else {
            e.context(args.output.display())
        }
    })?;
    sink.into_inner()
        .map_err(|e| Error::cant_create(format!("{}: {}", args.output.display(), e.error())))?;
    let mut json = serde_json::to_string_pretty(&report)
        .map_err(|e| Error::internal(format!("serialising the truth report: {e}")))?;
    json.push('\n');
    {
        use std::io::Write;
        truth_out
            .file()
            .write_all(json.as_bytes())
            .map_err(|e| Error::cant_create(format!("{}: {e}", truth_path.display())))?;
    }
    log_out.commit(args.force)?;
    truth_out.commit(args.force)?;
    Ok((report, truth_path))
}
