//! `accalign replay LOG.mcap`: the product's main job (conventions §4–§6).

use std::io::BufWriter;
use std::path::{Path, PathBuf};

use accalign_core::frames::{Body, Rotation};
use accalign_core::gravity::GravityModel;
use accalign_core::motion::DModel;
use clap::{Args, ValueEnum};

use super::Context;
use crate::cli::{Format, InputArgs, parse_position, parse_positive_seconds};
use crate::error::{Error, Result, write_stdout};
use crate::input::{LogInfo, LogMessage};
use crate::msg::sample::GeoPosition;
use crate::replay::nav::TimeNs;
use crate::replay::output::McapSink;
use crate::replay::records::AlignmentRecord;
use crate::replay::summary::Summary;
use crate::replay::{NavOptions, Platform, ReplayOptions, SampleOut, Sink, replay};
use crate::simulate::writer::AtomicOutput;

/// Long help of `accalign replay`.
pub const REPLAY_ABOUT: &str = "\
Compensate the accelerometer triad of an MCAP log for the motion of its base and estimate its \
bias and mounting misalignment (conventions §4–§5).

For every IMU sample the navigation state (position, NED velocity, dv/dt) and attitude are \
interpolated at the IMU stamp, the motion term D^n = a_rel + 2 Ω × v is computed on the WGS-84 \
ellipsoid, and f_comp = f_meas − C_n^b D^n is written to /accalign/imu_compensated. For a \
perfect, aligned triad f_comp = −C_n^b g^n; what remains is the triad's own error, fitted by \
least squares as bias b and small misalignment angles μ (f_meas = f_true + μ × f_true + b), \
bounded by --max-bias and --max-misalignment and solved with clarabel.

Velocity and acceleration come from a velocity channel (TwistStamped, Odometry, \
accalign.NavState), else from positions by a centred quadratic least-squares (Savitzky–Golay) \
fit over --window seconds: zero delay, half gain near periods of 1.3 × window. IMU samples whose \
navigation data are more than --gap-limit apart are flagged and counted, not compensated.

Without an attitude channel the IMU's own orientation is used, else the triad is taken to sit \
on a level platform aligned with NED or with the ground track (--platform), and the estimate is \
then its tilt and rotation relative to that platform.

The output (zstd MCAP) holds /accalign/{imu_compensated, motion_accel, d_terms, vertical, \
alignment} and the input channels (unless --no-copy-input). It is written to a temporary file \
beside the target and renamed on success; the input is never modified.";

/// Gravity model choice on the command line.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum GravityArg {
    /// Closed-form normal gravity at height (exact for h ≥ 0).
    #[default]
    ClosedForm,
    /// The paper's Somigliana + eq. (8) height term.
    PaperEq8,
    /// The paper's Somigliana + linear eq. (9) height term.
    PaperEq9,
}

/// D model choice on the command line.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum DModelArg {
    /// Exact on the ellipsoid.
    #[default]
    Exact,
    /// Harlan (1968) eq. 17 vertical term, exact horizontal terms.
    Harlan,
    /// The paper's spherical radius r0 + h.
    PaperSpherical,
    /// The paper's geocentric formulas.
    PaperGeocentric,
}

/// Platform choice.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum PlatformArg {
    /// Level, axes north-east-down.
    #[default]
    Ned,
    /// Level, x along the ground track.
    Track,
}

/// Arguments of `accalign replay`.
#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// The MCAP log to replay (read only).
    pub log: PathBuf,
    /// Output MCAP [default: LOG with the extension .accalign.mcap, beside it].
    #[arg(short, long, value_name = "OUT.mcap")]
    pub output: Option<PathBuf>,
    /// Overwrite an existing output file.
    #[arg(long)]
    pub force: bool,
    /// Do not copy the input channels into the output.
    #[arg(long)]
    pub no_copy_input: bool,
    /// Also write the summary as JSON to this file.
    #[arg(long, value_name = "FILE.json")]
    pub summary: Option<PathBuf>,
    /// Format of the summary on stdout.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Channel choice.
    #[command(flatten)]
    pub input: InputArgs,
    /// Fixed position LAT,LON,H (degrees, degrees, metres above the ellipsoid), used instead of
    /// any fix channel: for static or local logs. The velocity then comes from a velocity
    /// channel if there is one, else the base is taken to be at rest.
    #[arg(long, value_name = "LAT,LON,H", value_parser = parse_position, allow_hyphen_values = true)]
    pub position: Option<GeoPosition>,
    /// Fixed rotation of the IMU's axes in the body whose attitude the log gives, as
    /// ROLL,PITCH,YAW in degrees (3-2-1 sequence), e.g. 0,0,90 for an IMU turned to the right.
    #[arg(long, value_name = "ROLL,PITCH,YAW", value_parser = parse_mounting, allow_hyphen_values = true)]
    pub mounting: Option<[f64; 3]>,
    /// Without an attitude source: level platform aligned with NED, or along the ground track.
    #[arg(long, value_enum, default_value_t = PlatformArg::Ned)]
    pub platform: PlatformArg,
    /// Length of the smoothing differentiator window (seconds).
    #[arg(long, value_name = "SECONDS", default_value_t = 2.0, value_parser = parse_positive_seconds)]
    pub window: f64,
    /// Largest spacing of navigation samples that may be bridged (seconds).
    #[arg(long, value_name = "SECONDS", default_value_t = 1.0, value_parser = parse_positive_seconds)]
    pub gap_limit: f64,
    /// Bound on each bias component of the estimate (m/s²).
    #[arg(long, value_name = "M/S2", default_value_t = 0.5, value_parser = parse_positive)]
    pub max_bias: f64,
    /// Bound on each misalignment angle of the estimate (degrees).
    #[arg(long, value_name = "DEG", default_value_t = 5.0, value_parser = parse_positive)]
    pub max_misalignment: f64,
    /// Also estimate the three scale-factor errors (off by default: they need large,
    /// varied specific force to separate from the bias).
    #[arg(long)]
    pub scale_factors: bool,
    /// Normal gravity model.
    #[arg(long, value_enum, default_value_t = GravityArg::ClosedForm)]
    pub gravity: GravityArg,
    /// Model of the motion term D.
    #[arg(long, value_enum, default_value_t = DModelArg::Exact)]
    pub d_model: DModelArg,
    /// Period of the running estimate on /accalign/alignment (seconds of log time).
    #[arg(long, value_name = "SECONDS", default_value_t = 1.0, value_parser = parse_positive_seconds)]
    pub alignment_period: f64,
}

fn parse_positive(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("expected a positive number, got '{s}'")),
    }
}

/// Parses `ROLL,PITCH,YAW` in degrees.
pub fn parse_mounting(s: &str) -> std::result::Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| format!("expected ROLL,PITCH,YAW in degrees, got '{s}'"))?;
    match v.as_slice() {
        [r, p, y] if v.iter().all(|x| x.is_finite()) => Ok([*r, *p, *y]),
        _ => Err(format!(
            "expected three finite angles ROLL,PITCH,YAW in degrees, got '{s}'"
        )),
    }
}

fn secs_ns(s: f64) -> u64 {
    (s * 1e9).round() as u64
}

impl ReplayArgs {
    /// The engine options of these arguments.
    pub fn options(&self, ctx: &Context) -> ReplayOptions {
        let mut o = ReplayOptions::new(self.log.clone());
        o.overrides = self.input.overrides();
        o.position = self.position;
        if let Some([r, p, y]) = self.mounting {
            o.mounting = Rotation::<Body, Body>::from_roll_pitch_yaw(
                r.to_radians(),
                p.to_radians(),
                y.to_radians(),
            );
        }
        o.platform = match self.platform {
            PlatformArg::Ned => Platform::Ned,
            PlatformArg::Track => Platform::Track,
        };
        o.nav = NavOptions {
            half_window_ns: secs_ns(self.window / 2.0),
            gap_limit_ns: secs_ns(self.gap_limit),
        };
        o.states.scale_factor = self.scale_factors;
        o.bounds.max_bias_mps2 = self.max_bias;
        o.bounds.max_misalignment_rad = self.max_misalignment.to_radians();
        o.copy_input = !self.no_copy_input;
        o.alignment_period_ns = secs_ns(self.alignment_period);
        o.gravity_model = match self.gravity {
            GravityArg::ClosedForm => GravityModel::ClosedForm,
            GravityArg::PaperEq8 => GravityModel::PaperEq8,
            GravityArg::PaperEq9 => GravityModel::PaperEq9Linear,
        };
        o.d_model = match self.d_model {
            DModelArg::Exact => DModel::Exact,
            DModelArg::Harlan => DModel::Harlan,
            DModelArg::PaperSpherical => DModel::PaperSpherical,
            DModelArg::PaperGeocentric => DModel::PaperGeocentric,
        };
        o.progress = ctx.progress;
        o
    }

    /// The output path: `--output`, else the log's name with `.accalign.mcap`.
    pub fn output_path(&self) -> PathBuf {
        self.output
            .clone()
            .unwrap_or_else(|| default_output(&self.log))
    }
}

/// `dir/name.mcap` → `dir/name.accalign.mcap`.
pub fn default_output(log: &Path) -> PathBuf {
    let stem = log
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "replay".into());
    log.with_file_name(format!("{stem}.accalign.mcap"))
}

/// Runs `accalign replay`.
pub fn run(ctx: &Context, args: &ReplayArgs) -> Result<()> {
    crate::interrupt::install();
    let opts = args.options(ctx);
    let target = args.output_path();
    let (out, summary) = replay_to_temporary(&opts, &target, args.force, None)?;
    let summary_file = args
        .summary
        .as_ref()
        .map(|p| AtomicOutput::create(p, true))
        .transpose()?;
    if let Some(file) = &summary_file {
        serde_json::to_writer_pretty(file.file(), &summary)
            .map_err(|e| Error::cant_create(format!("{}: {e}", file.target().display())))?;
    }
    out.commit(args.force)?;
    if let Some(file) = summary_file {
        file.commit(true)?;
    }
    print_summary(&summary, args.format, &target)
}

/// Replays `opts` into the output MCAP `target` exactly as `accalign replay` writes it (refused
/// over the input, or over an existing file unless `force`; written to a temporary file and
/// renamed on success), also handing every result to `also` (the Python package's
/// [`crate::replay::arrays::ArraySink`]). Neither prints nor installs the Ctrl-C handler.
pub fn write_replay_file(
    opts: &ReplayOptions,
    target: &Path,
    force: bool,
    also: Option<&mut dyn Sink>,
) -> Result<Summary> {
    let (out, summary) = replay_to_temporary(opts, target, force, also)?;
    out.commit(force)?;
    Ok(summary)
}

fn replay_to_temporary(
    opts: &ReplayOptions,
    target: &Path,
    force: bool,
    also: Option<&mut dyn Sink>,
) -> Result<(AtomicOutput, Summary)> {
    if same_file(target, &opts.input) {
        return Err(Error::usage(format!(
            "{}: the output would overwrite the input",
            target.display()
        )));
    }
    let out = AtomicOutput::create(target, force)?;
    let summary = write_replay(opts, &out, also)?;
    Ok((out, summary))
}

fn write_replay(
    opts: &ReplayOptions,
    out: &AtomicOutput,
    also: Option<&mut dyn Sink>,
) -> Result<Summary> {
    let file = out
        .file()
        .try_clone()
        .map_err(|e| Error::cant_create(format!("{}: {e}", out.target().display())))?;
    let mut sink = Tee {
        mcap: McapSink::new(BufWriter::new(file))?,
        also,
    };
    let result = replay(opts, &mut sink);
    // Finish even after a failure: the mcap writer must not be dropped unfinished.
    let finished = sink.mcap.finish();
    let summary = result?;
    finished?;
    Ok(summary)
}

/// The output MCAP and, optionally, another sink fed with the same results.
struct Tee<'a, M: Sink> {
    mcap: M,
    also: Option<&'a mut dyn Sink>,
}

impl<M: Sink> Sink for Tee<'_, M> {
    fn begin(&mut self, info: &LogInfo) -> Result<()> {
        self.mcap.begin(info)?;
        self.also.as_mut().map_or(Ok(()), |s| s.begin(info))
    }

    fn copy(&mut self, msg: &LogMessage) -> Result<()> {
        self.mcap.copy(msg)?;
        self.also.as_mut().map_or(Ok(()), |s| s.copy(msg))
    }

    fn sample(&mut self, s: &SampleOut<'_>) -> Result<()> {
        self.mcap.sample(s)?;
        self.also.as_mut().map_or(Ok(()), |a| a.sample(s))
    }

    fn alignment(&mut self, t_ns: TimeNs, rec: &AlignmentRecord) -> Result<()> {
        self.mcap.alignment(t_ns, rec)?;
        self.also
            .as_mut()
            .map_or(Ok(()), |s| s.alignment(t_ns, rec))
    }
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

fn print_summary(summary: &Summary, format: Format, target: &Path) -> Result<()> {
    match format {
        Format::Text => write_stdout(&format!("{}\nwrote {}\n", summary.text(), target.display())),
        Format::Json => {
            let text = serde_json::to_string_pretty(summary)
                .map_err(|e| Error::internal(e.to_string()))?;
            write_stdout(&format!("{text}\n"))
        }
    }
}
