//! `accalign replay LOG.mcap`: the product's main job (conventions §4–§6).

use std::path::{Path, PathBuf};

use accalign_core::frames::{Body, Rotation};
use accalign_core::gravity::GravityModel;
use accalign_core::motion::DModel;
use clap::Args;

use super::Context;
use crate::campaign::{self, Campaign, FuseOptions, GroupBy};
use crate::cli::{Format, InputArgs, named, parse_position, parse_positive_seconds};
use crate::error::{Error, ExitClass, Result, write_stdout};
use crate::msg::sample::GeoPosition;
use crate::output::AtomicOutput;
use crate::progress::CampaignProgress;
use crate::replay::mounting::{self, MountingSource};
use crate::replay::output::{OutputChannel, OutputCompression, OutputOptions, RecordEncoding};
use crate::replay::summary::Summary;
use crate::replay::{
    NavOptions, Platform, ReplayOptions, default_output, mounting_from_degrees, run_to_temporary,
    seconds_ns,
};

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

With a reference attitude channel (an INS, odometry orientation) and angular rates in the IMU \
messages, the gyros are integrated against the reference on windows of a few seconds \
(transfer alignment, theory §12): the mounting angles that specific force alone misses, the \
gyro bias and the time offset of the IMU stamps (found first by correlation within \
--max-time-offset, then refined) are estimated jointly with the accelerometer states, with the \
lever arm of --lever-arm (or estimated with --estimate-lever-arm). --no-gyros gives the \
estimate from specific force alone; the summary names the method used and why. Example, an \
IMU 0.8 m behind and 0.3 m left of the INS, in the IMU message axes (FLU):

    accalign replay drive.mcap --lever-arm=-0.8,0.3,0 --max-time-offset 0.2

The output MCAP holds /accalign/{imu_compensated, motion_accel, d_terms, vertical, alignment} \
(choose with --outputs) and the input channels (unless --no-copy-input). Every channel is CDR \
with its ros2msg schema embedded (sensor_msgs, geometry_msgs and the project's accalign_msgs, \
shipped as a ROS 2 package in accalign_msgs/), so Foxglove, Lichtblick, PlotJuggler and the \
ROS 2 tools open it as it is; --output-encoding json writes the three record channels as JSON \
with their JSON Schemas instead, for scripts. Chunks are zstd (level 1) by default, lz4 or \
uncompressed with --compression. The file is written to a temporary file beside the target and \
renamed on success; the input is never modified. Example, only the D terms, as JSON:

    accalign replay flight.mcap --outputs d_terms --output-encoding json --no-copy-input";

fn gravity_help(m: GravityModel) -> &'static str {
    match m {
        GravityModel::ClosedForm => "Closed-form normal gravity at height (exact for h ≥ 0)",
        GravityModel::PaperEq8 => "The paper's Somigliana + eq. (8) height term",
        GravityModel::PaperEq9Linear => "The paper's Somigliana + linear eq. (9) height term",
    }
}

fn d_model_help(m: DModel) -> &'static str {
    match m {
        DModel::Exact => "Exact on the ellipsoid",
        DModel::Harlan => "Harlan (1968) eq. 17 vertical term, exact horizontal terms",
        DModel::PaperSpherical => "The paper's spherical radius r0 + h",
        DModel::PaperGeocentric => "The paper's geocentric formulas",
    }
}

fn output_channel_help(c: OutputChannel) -> &'static str {
    match c {
        OutputChannel::Imu => "/accalign/imu_compensated: f_comp as sensor_msgs/msg/Imu",
        OutputChannel::Motion => "/accalign/motion_accel: a_rel^b as Vector3Stamped",
        OutputChannel::DTerms => "/accalign/d_terms: D1, D2, D, Eötvös, normal gravity",
        OutputChannel::Vertical => "/accalign/vertical: apparent vertical and Γ",
        OutputChannel::Alignment => "/accalign/alignment: the running estimate",
    }
}

fn encoding_help(e: RecordEncoding) -> &'static str {
    match e {
        RecordEncoding::Cdr => "CDR, schemas accalign_msgs/msg/* (every viewer, ROS 2 tools)",
        RecordEncoding::Json => "JSON, schemas accalign.* (scripts)",
    }
}

fn compression_help(c: OutputCompression) -> &'static str {
    match c {
        OutputCompression::Zstd => "zstd level 1",
        OutputCompression::Lz4 => "LZ4 (larger, faster)",
        OutputCompression::None => "uncompressed chunks",
    }
}

fn platform_help(p: Platform) -> &'static str {
    match p {
        Platform::Ned => "Level, axes north-east-down",
        Platform::Track => "Level, x along the ground track",
    }
}

/// Arguments of `accalign replay`.
#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// The MCAP log(s) to replay (read only). With several, or with --dir, each is replayed on
    /// its own (see CAMPAIGNS below).
    #[arg(value_name = "LOG", required_unless_present = "dir")]
    pub logs: Vec<PathBuf>,
    /// Also replay every *.mcap below this directory (recursively; replay outputs
    /// *.accalign.mcap are skipped).
    #[arg(long, value_name = "DIR")]
    pub dir: Option<PathBuf>,
    /// Output MCAP of a single log [default: LOG with the extension .accalign.mcap, beside it].
    #[arg(short, long, value_name = "OUT.mcap")]
    pub output: Option<PathBuf>,
    /// Campaign: logs replayed at once [default: the number of cores].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Campaign: write each output (and its summary NAME.accalign.json) in this directory
    /// instead of beside its log.
    #[arg(long, value_name = "DIR")]
    pub output_dir: Option<PathBuf>,
    /// Campaign: write the table, one row per log, as CSV.
    #[arg(long, value_name = "FILE.csv")]
    pub table: Option<PathBuf>,
    /// Campaign: fuse the logs of each installation (--group-by) into one misalignment with
    /// its 1-sigma, and test every log against the others (χ², 99 %).
    #[arg(long)]
    pub fuse: bool,
    /// With --fuse: a bias per log (biases change between power cycles); false shares one.
    #[arg(long, value_name = "BOOL", default_value_t = true, action = clap::ArgAction::Set)]
    pub per_log_bias: bool,
    /// With --fuse: the installations: all (one), frame (the IMU messages' frame_id), dir:N
    /// (the directory N levels above each log, 1 its own) or metadata:NAME.KEY (a key of the
    /// logs' MCAP metadata, e.g. metadata:robot.serial).
    #[arg(long, value_name = "KEY", default_value = "all", value_parser = GroupBy::parse)]
    pub group_by: GroupBy,
    /// Overwrite an existing output file.
    #[arg(long)]
    pub force: bool,
    /// Do not copy the input channels into the output.
    #[arg(long)]
    pub no_copy_input: bool,
    /// The output channels to write, comma-separated: imu (/accalign/imu_compensated), motion
    /// (/accalign/motion_accel), d_terms, vertical, alignment.
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        default_value = "imu,motion,d_terms,vertical,alignment",
        value_parser = named(output_channel_help)
    )]
    pub outputs: Vec<OutputChannel>,
    /// Encoding of /accalign/d_terms, vertical and alignment.
    #[arg(long, default_value = "cdr", value_parser = named(encoding_help))]
    pub output_encoding: RecordEncoding,
    /// Compression of the output's chunks.
    #[arg(long, default_value = "zstd", value_parser = named(compression_help))]
    pub compression: OutputCompression,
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
    /// Rotation of the IMU's axes in the body whose attitude the log gives, as ROLL,PITCH,YAW
    /// in degrees (3-2-1 sequence) between FRD axes (x forward, y right, z down), e.g. 0,0,90 for
    /// an IMU turned to the right; or `auto`: found from the data by a first pass (gravity for
    /// the tilt, horizontal accelerations for the heading) and reported with its 1-sigma.
    /// Without this flag or --mounting-ros, the log's /tf_static (and /tf) transforms from the
    /// IMU's frame_id to the attitude's body (base_link) give it, else the identity. The
    /// replay refuses (exit 65) a mounting that disagrees with the data by more than 10° of tilt
    /// or 45° of heading, naming one that fits.
    #[arg(long, value_name = "ROLL,PITCH,YAW|auto", value_parser = parse_mounting_flag, allow_hyphen_values = true)]
    pub mounting: Option<MountingFlag>,
    /// The same rotation as ROS gives it: roll, pitch, yaw (degrees) of the IMU's frame in the
    /// body's (imu_link in base_link, REP-103 axes x forward, y left, z up), as `ros2 run tf2_ros
    /// tf2_echo base_link imu_link` prints them. A ROS mount of (30, -20, 75) is
    /// --mounting-ros=30,-20,75, the same as --mounting=30,20,-75.
    #[arg(long, value_name = "ROLL,PITCH,YAW", value_parser = parse_mounting, allow_hyphen_values = true, conflicts_with = "mounting")]
    pub mounting_ros: Option<Rotation<Body, Body>>,
    /// Without an attitude source: level platform aligned with NED, or along the ground track.
    #[arg(long, default_value = "ned", value_parser = named(platform_help))]
    pub platform: Platform,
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
    #[arg(long, default_value = "closed-form", value_parser = named(gravity_help))]
    pub gravity: GravityModel,
    /// Model of the motion term D.
    #[arg(long, default_value = "exact", value_parser = named(d_model_help))]
    pub d_model: DModel,
    /// Period of the running estimate on /accalign/alignment (seconds of log time).
    #[arg(long, value_name = "SECONDS", default_value_t = 1.0, value_parser = parse_positive_seconds)]
    pub alignment_period: f64,
    /// Estimate from specific force alone: do not integrate the gyros against the reference
    /// attitude.
    #[arg(long)]
    pub no_gyros: bool,
    /// Search range of the time offset of the IMU stamps against the reference (seconds; 0:
    /// take the stamps as they are).
    #[arg(long, value_name = "SECONDS", default_value_t = 0.5, value_parser = parse_time_offset)]
    pub max_time_offset: f64,
    /// Position of the IMU relative to the reference point of the attitude and position data,
    /// X,Y,Z in metres in the IMU message axes (FLU for ROS).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_lever_arm, allow_hyphen_values = true)]
    pub lever_arm: Option<[f64; 3]>,
    /// Estimate the lever arm (needs angular acceleration: roll swings, manoeuvres), starting
    /// from --lever-arm.
    #[arg(long)]
    pub estimate_lever_arm: bool,
}

fn parse_time_offset(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if (0.0..=10.0).contains(&v) => Ok(v),
        _ => Err(format!(
            "expected a number of seconds in [0, 10], got '{s}'"
        )),
    }
}

/// `X,Y,Z` in metres, each within ±100 m.
pub fn parse_lever_arm(s: &str) -> std::result::Result<[f64; 3], String> {
    let r = parse_triple(s, "X,Y,Z in metres")?;
    if r.iter().all(|c| c.is_finite() && c.abs() <= 100.0) {
        Ok(r)
    } else {
        Err(format!(
            "expected three finite lengths X,Y,Z within ±100 m, got '{s}'"
        ))
    }
}

/// A finite number > 0.
pub fn parse_positive(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("expected a positive number, got '{s}'")),
    }
}

/// Three comma-separated numbers; `what` names them in the error.
fn parse_triple(s: &str, what: &str) -> std::result::Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| format!("expected {what}, got '{s}'"))?;
    <[f64; 3]>::try_from(v).map_err(|_| format!("expected three numbers {what}, got '{s}'"))
}

/// The value of `--mounting`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MountingFlag {
    /// `auto`: fitted to the data.
    Auto,
    /// Given angles.
    Angles(Rotation<Body, Body>),
}

/// Parses `auto` or `ROLL,PITCH,YAW` in degrees.
pub fn parse_mounting_flag(s: &str) -> std::result::Result<MountingFlag, String> {
    if s.trim() == "auto" {
        return Ok(MountingFlag::Auto);
    }
    parse_mounting(s).map(MountingFlag::Angles)
}

/// Parses `ROLL,PITCH,YAW` in degrees.
pub fn parse_mounting(s: &str) -> std::result::Result<Rotation<Body, Body>, String> {
    let [r, p, y] = parse_triple(s, "ROLL,PITCH,YAW in degrees")?;
    mounting_from_degrees(r, p, y)
}

impl ReplayArgs {
    /// The engine options of these arguments (each already checked by its parser).
    pub fn options(&self, ctx: &Context) -> Result<ReplayOptions> {
        let ns =
            |what: &str, s: f64| seconds_ns(s).map_err(|e| Error::usage(format!("--{what}: {e}")));
        let first = self.logs.first().cloned().unwrap_or_default();
        let mut o = ReplayOptions::new(first);
        o.overrides = self.input.overrides();
        o.position = self.position;
        (o.mounting, o.mounting_source) = match (self.mounting, self.mounting_ros) {
            (Some(MountingFlag::Angles(m)), _) => (m, MountingSource::Flag),
            (Some(MountingFlag::Auto), _) => (Rotation::identity(), MountingSource::Auto),
            (None, Some(ros)) => (mounting::from_ros(&ros), MountingSource::Flag),
            (None, None) => (Rotation::identity(), MountingSource::Identity),
        };
        o.platform = self.platform;
        o.nav = NavOptions {
            half_window_ns: ns("window", self.window / 2.0)?,
            gap_limit_ns: ns("gap-limit", self.gap_limit)?,
        };
        o.states.scale_factor = self.scale_factors;
        o.bounds.max_bias_mps2 = self.max_bias;
        o.bounds.max_misalignment_rad = self.max_misalignment.to_radians();
        o.copy_input = !self.no_copy_input;
        o.alignment_period_ns = ns("alignment-period", self.alignment_period)?;
        o.gravity_model = self.gravity;
        o.d_model = self.d_model;
        o.progress = ctx.progress;
        o.gyros = !self.no_gyros;
        o.max_time_offset_s = self.max_time_offset;
        o.lever_arm_m = self.lever_arm.unwrap_or_default();
        o.estimate_lever_arm = self.estimate_lever_arm;
        o.output = OutputOptions {
            channels: self.outputs.clone(),
            encoding: self.output_encoding,
            compression: self.compression,
        };
        Ok(o)
    }

    /// The output path of a single log: `--output`, else the log's name with `.accalign.mcap`.
    pub fn output_path(&self, log: &Path) -> PathBuf {
        self.output.clone().unwrap_or_else(|| default_output(log))
    }

    /// Whether these arguments ask for a campaign (several logs, or a campaign flag).
    fn is_campaign(&self) -> bool {
        self.logs.len() > 1
            || self.dir.is_some()
            || self.table.is_some()
            || self.fuse
            || self.output_dir.is_some()
            || self.jobs.is_some()
    }
}

/// Runs `accalign replay`.
pub fn run(ctx: &Context, args: &ReplayArgs) -> Result<()> {
    crate::interrupt::install();
    if args.is_campaign() {
        return run_campaign(ctx, args);
    }
    let opts = args.options(ctx)?;
    let target = args.output_path(&opts.input);
    let (out, summary) = run_to_temporary(&opts, &target, args.force, None)?;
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

/// Runs `accalign replay` on many logs: the plan, the replays on `--jobs` threads, the table
/// and the fusion; exit with the largest exit code of the logs.
fn run_campaign(ctx: &Context, args: &ReplayArgs) -> Result<()> {
    if args.output.is_some() || args.summary.is_some() {
        return Err(Error::usage(
            "--output and --summary name one log's files; with several logs use --output-dir \
             (each summary is written beside its output as NAME.accalign.json) and --table",
        ));
    }
    let mut logs = args.logs.clone();
    if let Some(dir) = &args.dir {
        logs.extend(campaign::find_logs(dir)?);
    }
    if let Some(dir) = &args.output_dir {
        std::fs::create_dir_all(dir)
            .map_err(|e| Error::cant_create(format!("{}: {e}", dir.display())))?;
    }
    let planned = campaign::plan(&logs, args.output_dir.as_deref());
    let template = args.options(ctx)?;
    let jobs = args.jobs.map_or_else(default_jobs, usize::from);
    let bytes = planned
        .iter()
        .map(|p| std::fs::metadata(&p.log).map_or(0, |m| m.len()))
        .sum();
    let progress = CampaignProgress::new(ctx.progress, bytes);
    let records = campaign::run::run(&template, &planned, jobs, args.force, &progress);
    let fuse = args.fuse.then(|| FuseOptions {
        per_log_bias: args.per_log_bias,
        group_by: args.group_by.clone(),
    });
    let table = campaign::tabulate(records, fuse.as_ref());
    if let Some(path) = &args.table {
        let file = AtomicOutput::create(path, true)?;
        std::io::Write::write_all(&mut file.file(), table.csv()?.as_bytes())
            .map_err(|e| Error::cant_create(format!("{}: {e}", path.display())))?;
        file.commit(true)?;
    }
    print_campaign(&table, args.format)?;
    let failed = table
        .rows
        .iter()
        .filter(|r| r.record.exit_code != 0)
        .count();
    match ExitClass::from_code(table.exit_code) {
        None => Ok(()),
        Some(class) => Err(Error::new(
            class,
            format!(
                "{failed} of {} logs failed (the largest exit code is {}); each row of the table names its error",
                table.rows.len(),
                table.exit_code
            ),
        )),
    }
}

/// The number of cores, at least one.
fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

fn print_campaign(table: &Campaign, format: Format) -> Result<()> {
    match format {
        Format::Text => write_stdout(&table.text()),
        Format::Json => {
            let text =
                serde_json::to_string_pretty(table).map_err(|e| Error::internal(e.to_string()))?;
            write_stdout(&format!("{text}\n"))
        }
    }
}
