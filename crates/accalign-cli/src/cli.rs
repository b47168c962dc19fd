//! Command-line arguments (clap derive). Validation only; the commands turn them into the
//! library's types.

use std::path::PathBuf;

use accalign_core::names::Named;
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::input::RoleOverrides;
use crate::msg::sample::GeoPosition;

const EXIT_CODES: &str = "\
Exit codes: 0 success, 1 internal error, 2 usage error, 3 a needed channel is missing or \
ambiguous, 65 malformed input data, 66 input file missing or unreadable, 73 output cannot be \
created, 130 interrupted. A failure prints one line 'error: ...' on stderr.

Frames: the core works in NED (north-east-down) and body FRD (forward-right-down), SI units. \
ROS inputs (REP-103: world ENU, body FLU) are converted when read.";

/// accalign: strapdown compensation of accelerometer triads on a moving base.
#[derive(Parser, Debug)]
#[command(name = "accalign", version, propagate_version = true, after_help = EXIT_CODES)]
pub struct Cli {
    /// Never draw progress bars (they are hidden anyway when stderr is not a terminal).
    #[arg(long, global = true)]
    pub no_progress: bool,
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Compensate an MCAP log for the motion of its base and estimate the triad's bias and
    /// mounting misalignment (the main job).
    #[command(long_about = crate::commands::replay::REPLAY_ABOUT)]
    Replay(Box<crate::commands::replay::ReplayArgs>),
    /// Show what a log holds: channels, time span, the channel and frame of each input role,
    /// static intervals of the IMU and their |f| against WGS-84 normal gravity.
    #[command(long_about = INSPECT_ABOUT)]
    Inspect(InspectArgs),
    /// Simulate an IMU + GNSS log with known truth from a scenario file (TOML).
    #[command(long_about = crate::commands::simulate::SIMULATE_ABOUT)]
    Simulate(crate::commands::simulate::SimulateArgs),
    /// Calibrate a triad from a static session (MCAP, PSINS or CSV): static poses, leveling,
    /// two-position and multi-position calibration (bias, scale factors, non-orthogonality).
    #[command(long_about = crate::commands::calibrate::CALIBRATE_ABOUT)]
    Calibrate(crate::commands::calibrate::CalibrateArgs),
    /// Apply a calibration file to the IMU channel of an MCAP log (all channels copied).
    #[command(long_about = crate::commands::apply::APPLY_ABOUT)]
    Apply(crate::commands::apply::ApplyArgs),
    /// Error budgets: triad direction error, motion-term allowed errors, horizontal-force tilt.
    #[command(long_about = crate::commands::budget::BUDGET_ABOUT)]
    Budget(crate::commands::budget::BudgetArgs),
    /// The gravity disturbance along the track (airborne and marine gravimetry): lag, ties and
    /// drift, a zero-phase filter on every term, the predicted 1-sigma, crossovers.
    #[command(long_about = crate::commands::gravity::GRAVITY_ABOUT)]
    Gravity(Box<crate::commands::gravity::GravityArgs>),
    /// Convert another toolbox's files into an MCAP log the replay reads (PSINS increments
    /// with a PSINS avp reference).
    #[command(long_about = crate::commands::convert::CONVERT_ABOUT)]
    Convert(crate::commands::convert::ConvertArgs),
}

const INSPECT_ABOUT: &str = "\
Show what an MCAP log holds: every channel (topic, schema, encoding, message count, rate in Hz), \
the time span, the channel chosen for each input role (IMU, position, velocity, attitude) and the \
frame its data is taken to be in, the stamp timing (out-of-order, duplicate, gap events), and the \
static intervals of the IMU with the magnitude of the specific force |f| compared with WGS-84 \
normal gravity at the log's position. A difference above 1 % is flagged: it means wrong units \
(g instead of m/s²), a wrong scale factor or a wrong driver.

Roles are detected by schema: IMU sensor_msgs/msg/Imu or accalign.Imu; position \
sensor_msgs/msg/NavSatFix, accalign.NavState or foxglove.LocationFix; velocity \
geometry_msgs/msg/TwistStamped, nav_msgs/msg/Odometry or accalign.NavState; attitude \
geometry_msgs/msg/QuaternionStamped, PoseStamped, Odometry, another IMU's orientation or \
accalign.NavState. Name a topic with the --*-topic flags when a log has several candidates.";

/// A parser of a [`Named`] choice for clap: the names in kebab-case (snake_case accepted as
/// an alias), each listed with its `help` in `--help`.
pub fn named<T: Named + Send + Sync + Clone>(
    help: fn(T) -> &'static str,
) -> impl TypedValueParser<Value = T> {
    let values = T::ALL.iter().map(|&c| {
        let kebab = c.name().replace('_', "-");
        let value = PossibleValue::new(kebab.clone()).help(help(c));
        if kebab == c.name() {
            value
        } else {
            value.alias(c.name())
        }
    });
    PossibleValuesParser::new(values).try_map(|s| T::from_name(&s))
}

/// Output format of a report.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A readable table.
    #[default]
    Text,
    /// One JSON document (stable field names, SI units in the names).
    Json,
}

/// Choice of input channels, shared by the commands that read a log.
#[derive(Args, Debug, Clone, Default)]
pub struct InputArgs {
    /// Topic of the IMU channel (sensor_msgs/msg/Imu or accalign.Imu); needed when the log has
    /// several.
    #[arg(long, value_name = "TOPIC")]
    pub imu_topic: Option<String>,
    /// Topic of the position channel (NavSatFix, accalign.NavState or foxglove.LocationFix;
    /// latitude/longitude in degrees, height in metres above the WGS-84 ellipsoid).
    #[arg(long, value_name = "TOPIC")]
    pub fix_topic: Option<String>,
    /// Topic of the velocity channel (TwistStamped in ENU, Odometry twist in body axes, or
    /// accalign.NavState in NED; m/s).
    #[arg(long, value_name = "TOPIC")]
    pub velocity_topic: Option<String>,
    /// Topic of the reference-attitude channel (QuaternionStamped, PoseStamped, Odometry pose,
    /// another IMU's orientation, or accalign.NavState); `none` for no attitude channel (as for
    /// --fix-topic and --velocity-topic).
    #[arg(long, value_name = "TOPIC")]
    pub attitude_topic: Option<String>,
}

impl InputArgs {
    /// The topic overrides for role detection.
    pub fn overrides(&self) -> RoleOverrides {
        RoleOverrides {
            imu_topic: self.imu_topic.clone(),
            fix_topic: self.fix_topic.clone(),
            velocity_topic: self.velocity_topic.clone(),
            attitude_topic: self.attitude_topic.clone(),
        }
    }
}

/// Arguments of `accalign inspect`.
#[derive(Args, Debug)]
pub struct InspectArgs {
    /// The MCAP log to read (never modified).
    #[arg(value_name = "LOG.mcap")]
    pub log: PathBuf,
    /// Report format on stdout.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Input channels.
    #[command(flatten)]
    pub input: InputArgs,
    /// Position for normal gravity: latitude (degrees, north positive), longitude (degrees, east
    /// positive), height (metres above the WGS-84 ellipsoid), e.g. --position=-33.92,18.42,10.
    /// Overrides the fix channel; without either, 45°, 0°, 0 m is assumed (and said).
    #[arg(long, value_name = "LAT,LON,H", value_parser = parse_position, allow_hyphen_values = true)]
    pub position: Option<GeoPosition>,
    /// Window length of the static detector (seconds).
    #[arg(long, value_name = "SECONDS", default_value_t = 0.5, value_parser = parse_positive_seconds)]
    pub static_window: f64,
    /// Shortest static interval to report (seconds).
    #[arg(long, value_name = "SECONDS", default_value_t = 1.0, value_parser = parse_positive_seconds)]
    pub min_static: f64,
}

/// Parses `LAT,LON,H` (degrees, degrees, metres).
pub fn parse_position(s: &str) -> Result<GeoPosition, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [lat, lon, h] = parts.as_slice() else {
        return Err(format!(
            "expected LAT,LON,H (degrees, degrees, metres), got '{s}'"
        ));
    };
    let num = |v: &str, what: &str| {
        v.parse::<f64>()
            .map_err(|_| format!("{what} '{v}' is not a number"))
    };
    let (lat, lon, h) = (
        num(lat, "latitude")?,
        num(lon, "longitude")?,
        num(h, "height")?,
    );
    crate::replay::fixed_position(lat, lon, h)
}

/// Parses a positive, finite number of seconds.
pub fn parse_positive_seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("expected a positive number of seconds, got '{s}'")),
    }
}
