//! `accalign calibrate INPUT [-o CAL.json]`: static leveling, two-position and multi-position
//! calibration of an accelerometer triad from a static session (see [`CALIBRATE_ABOUT`]).
//!
//! Exit codes (conventions §6): 65 when the multi-position calibration is refused because the
//! poses are too few (< 9) or too alike (the report is still printed, no file is written), or
//! the input is malformed; 66 unreadable input; 3 no IMU channel in an MCAP; 2 no place and no
//! `--gravity`, or a bad command line; 73 output exists (without `--force`) or cannot be written.

use std::io::Write;
use std::path::PathBuf;

use accalign_core::calibration_multi::{
    CalibrationBounds, MultiPositionOptions, OffDiagonal, calibrate_multi_position,
};
use clap::{Args, ValueEnum};

use super::Context;
use crate::calibration::file::{CalibrationFile, FitContext, Source};
use crate::calibration::leveling::level;
use crate::calibration::poses::{Pose, group};
use crate::calibration::report::{
    CalibrateReport, InputReport, MultiPositionReport, PlaceReport, PoseReport, StaticsReport,
    TwoPositionReport, render_text,
};
use crate::calibration::session::{InputFormat, Place, Session, SessionOptions, read_session};
use crate::calibration::two_position::calibrate_axes;
use crate::cli::{Format, InputArgs, parse_position, parse_positive_seconds};
use crate::error::{Error, Result, write_stdout};
use crate::gravity_check::{GravityComparison, normal_gravity_at};
use crate::msg::sample::GeoPosition;
use crate::output::AtomicOutput;
use crate::readers::SensorAxes;
use crate::readers::csv::CsvOptions;
use crate::statics::StaticConfig;
use crate::units::{self, Quantity};

/// Long help of `accalign calibrate`.
pub const CALIBRATE_ABOUT: &str = "\
Calibrate an accelerometer triad from a static session: an MCAP log (IMU channel \
sensor_msgs/msg/Imu or accalign.Imu), a PSINS quantized text file (.imu: header lines, then \
integer increments; body axes X right, Y forward, Z up; accel counts scaled by the header's \
µg·s per count with µg = 1e-6 × the header's g) or a CSV file t,ax,ay,az[,gx,gy,gz] (s, m/s², \
rad/s; see --axes, --accel-unit).

1. Static intervals are found automatically: windows whose |f| scatter and |ω| RMS stay below a \
threshold adapted to the noise measured on the log itself (reported); intervals pointing the \
same way (within --pose-merge) form one pose.
2. Leveling of every pose (theory §3): tilt of the apparent vertical from the body up axis, \
roll, pitch, and |f| against WGS-84 normal gravity γ(φ, h) at the place (--position, the PSINS \
header, or the mean of the MCAP fix channel; --gravity overrides γ).
3. Two-position calibration (theory §2) of every axis seen pointing up and down: a0, a1 and \
their 1-sigma.
4. Multi-position calibration of the full model of conventions §3, f_true = (I + E)^-1 (f_raw − b): \
bias (3), scale factors (3) and 3 non-orthogonality terms, fitted so that |f_true| = γ at every \
pose (bounded Gauss–Newton, clarabel). Static magnitudes cannot see a rotation of the whole \
triad, so only 3 of the 6 off-diagonal terms are observable: --off-diagonal symmetric \
(default, E = diag(s) + N) or lower-triangular (the x axis defines the frame). It needs at \
least 9 well-spread poses (e.g. each axis up and down and the 8 corners); with fewer, or with \
poses too alike (condition number of the normalised Jacobian above --max-condition), it is \
REFUSED with exit 65 and a message naming what is missing, after the report of steps 1–3. \
1-sigma comes from the Jacobian and the pose noise, scaled up by the residuals when they \
scatter more (χ²/dof).

-o CAL.json writes the calibration (model in words, units, 1-sigma, correlations, fit quality) \
for `accalign apply`; --level-only stops after step 3 (exit 0).";

/// Off-diagonal layout (the gauge) of the multi-position model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum Gauge {
    /// E = diag(s) + N, N symmetric: the non-orthogonality N_xy, N_xz, N_yz (conventions §3).
    #[default]
    Symmetric,
    /// E lower triangular (E_yx, E_zx, E_zy): x axis defines the frame, y in the x–y plane.
    LowerTriangular,
}

impl From<Gauge> for OffDiagonal {
    fn from(g: Gauge) -> Self {
        match g {
            Gauge::Symmetric => OffDiagonal::Symmetric,
            Gauge::LowerTriangular => OffDiagonal::LowerTriangular,
        }
    }
}

fn angle_deg(s: &str) -> std::result::Result<f64, String> {
    units::parse_positive(s, Quantity::Angle, "deg")
}

/// Arguments of `accalign calibrate`.
#[derive(Args, Debug)]
pub struct CalibrateArgs {
    /// The static session: an MCAP log, a PSINS .imu file or a CSV file (never modified).
    #[arg(value_name = "INPUT")]
    pub input: PathBuf,
    /// Write the multi-position calibration to this JSON file (atomically).
    #[arg(short, long, value_name = "CAL.json", conflicts_with = "level_only")]
    pub output: Option<PathBuf>,
    /// Replace an existing output file.
    #[arg(long)]
    pub force: bool,
    /// Report format on stdout.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Format of INPUT [default: from the extension .mcap/.imu/.csv, else the first bytes].
    #[arg(long, value_enum, default_value_t = InputFormat::Auto)]
    pub input_format: InputFormat,
    /// MCAP input channels.
    #[command(flatten)]
    pub channels: InputArgs,
    /// Place of the session: latitude (deg), longitude (deg), height (m above the WGS-84
    /// ellipsoid), e.g. --position=34.246,108.91,380. Overrides the PSINS header and the fix
    /// channel.
    #[arg(long, value_name = "LAT,LON,H", value_parser = parse_position, allow_hyphen_values = true)]
    pub position: Option<GeoPosition>,
    /// Local gravity to fit to instead of WGS-84 normal gravity (acceleration: m/s2 (default
    /// unit), g, mg, ug, Gal, mGal), e.g. from an absolute gravimeter.
    #[arg(long, allow_hyphen_values = true, value_name = "ACCEL", value_parser = |s: &str| units::parse_positive(s, Quantity::Acceleration, "m/s2"))]
    pub gravity: Option<f64>,
    /// Layout of the 3 observable off-diagonal terms of E.
    #[arg(long, value_enum, default_value_t = Gauge::Symmetric)]
    pub off_diagonal: Gauge,
    /// Only detect poses, level them and run the two-position calibrations (no multi-position
    /// calibration, no refusal).
    #[arg(long)]
    pub level_only: bool,
    /// Fewest distinct poses for the multi-position calibration (at least 9).
    #[arg(long, value_name = "N", default_value_t = 9, value_parser = clap::value_parser!(u32).range(9..))]
    pub min_poses: u32,
    /// Largest condition number of the normalised Jacobian (dimensionless) accepted.
    #[arg(long, value_name = "X", default_value = "1000", value_parser = |s: &str| units::parse_positive(s, Quantity::Ratio, ""))]
    pub max_condition: f64,
    /// Static intervals whose mean specific force directions are within this angle form one
    /// pose (angle: deg (default unit), rad, mrad, urad, arcmin, arcsec).
    #[arg(long, value_name = "ANGLE", default_value = "3deg", value_parser = angle_deg)]
    pub pose_merge: f64,
    /// Largest angle of a pose from an axis for the two-position calibration (angle: deg
    /// (default unit), rad, mrad, urad, arcmin, arcsec); it biases a1 by up to 1 − cos α.
    #[arg(long, value_name = "ANGLE", default_value = "2deg", value_parser = angle_deg)]
    pub axis_tolerance: f64,
    /// Window length of the static detector (seconds).
    #[arg(long, value_name = "SECONDS", default_value_t = 0.5, value_parser = parse_positive_seconds)]
    pub static_window: f64,
    /// Shortest static interval used (seconds).
    #[arg(long, value_name = "SECONDS", default_value_t = 2.0, value_parser = parse_positive_seconds)]
    pub min_static: f64,
    /// Bound on |bias| per axis in the fit (acceleration: m/s2 (default unit), g, mg, ug, mGal).
    #[arg(long, allow_hyphen_values = true, value_name = "ACCEL", default_value = "1m/s2", value_parser = |s: &str| units::parse_positive(s, Quantity::Acceleration, "m/s2"))]
    pub max_bias: f64,
    /// Bound on |scale-factor error| per axis (ratio: plain number (default), ppm, %).
    #[arg(long, allow_hyphen_values = true, value_name = "RATIO", default_value = "0.1", value_parser = |s: &str| units::parse_positive(s, Quantity::Ratio, ""))]
    pub max_scale_error: f64,
    /// Bound on |off-diagonal term| (angle: rad (default unit), mrad, urad, deg, arcmin, arcsec).
    #[arg(long, allow_hyphen_values = true, value_name = "ANGLE", default_value = "0.1rad", value_parser = |s: &str| units::parse_positive(s, Quantity::Angle, "rad"))]
    pub max_off_diagonal: f64,
    /// CSV only: axes of the columns (FRD forward-right-down, FLU forward-left-up, RFU
    /// right-forward-up).
    #[arg(long, value_enum, default_value_t = SensorAxes::Frd)]
    pub axes: SensorAxes,
    /// CSV only: unit of the acceleration columns (m/s2, g, mg, ug, Gal, mGal).
    #[arg(long, allow_hyphen_values = true, value_name = "UNIT", default_value = "m/s2", value_parser = |s: &str| units::unit_size(s, Quantity::Acceleration))]
    pub accel_unit: f64,
    /// CSV only: unit of the angular-rate columns (rad/s, deg/s, deg/h).
    #[arg(long, allow_hyphen_values = true, value_name = "UNIT", default_value = "rad/s", value_parser = |s: &str| units::unit_size(s, Quantity::AngularRate))]
    pub gyro_unit: f64,
}

impl CalibrateArgs {
    fn session_options(&self, ctx: &Context) -> SessionOptions {
        SessionOptions {
            format: self.input_format,
            csv: CsvOptions {
                axes: self.axes,
                accel_scale: self.accel_unit,
                gyro_scale: self.gyro_unit,
            },
            overrides: self.channels.overrides(),
            statics: self.static_config(),
            progress: ctx.progress,
        }
    }

    fn static_config(&self) -> StaticConfig {
        StaticConfig {
            window_s: self.static_window,
            min_duration_s: self.min_static,
            ..StaticConfig::default()
        }
    }

    fn solver_options(&self) -> MultiPositionOptions {
        MultiPositionOptions {
            off_diagonal: self.off_diagonal.into(),
            bounds: CalibrationBounds {
                max_bias_mps2: self.max_bias,
                max_scale_error: self.max_scale_error,
                max_off_diagonal_rad: self.max_off_diagonal,
            },
            min_poses: self.min_poses as usize,
            max_condition: self.max_condition,
            ..MultiPositionOptions::default()
        }
    }
}

/// Runs `accalign calibrate`.
pub fn run(ctx: &Context, args: &CalibrateArgs) -> Result<()> {
    crate::interrupt::install();
    let out = args
        .output
        .as_ref()
        .map(|p| AtomicOutput::create(p, args.force))
        .transpose()?;
    let session = read_session(&args.input, &args.session_options(ctx))?;
    let report = build_report(args, &session)?;
    if let (MultiPositionReport::Done { calibration }, Some(out)) = (&report.multi_position, out) {
        write_calibration(calibration, out, args.force)?;
    }
    print_report(&report, args.format)?;
    match &report.multi_position {
        MultiPositionReport::Refused { reason } => Err(Error::data(format!(
            "{}: multi-position calibration refused: {reason}",
            args.input.display()
        ))),
        _ => Ok(()),
    }
}

/// Poses, leveling, two-position and multi-position calibration of a session.
fn build_report(args: &CalibrateArgs, session: &Session) -> Result<CalibrateReport> {
    let place = args
        .position
        .map(|position| Place {
            position,
            source: "--position".into(),
        })
        .or_else(|| session.place.clone());
    let place = place_report(args.gravity, place.as_ref())?;
    let gamma = place.gravity_mps2;
    let axes = session.sensor_axes;
    let poses = group(&session.statics.intervals, args.pose_merge);
    let (calibrated, missing) = calibrate_axes(&poses, gamma, args.axis_tolerance)?;
    let multi = multi_position(args, session, &poses, &place);
    Ok(CalibrateReport {
        accalign_version: env!("CARGO_PKG_VERSION"),
        input: InputReport::new(session),
        statics: StaticsReport::new(session, &args.static_config()),
        pose_merge_deg: args.pose_merge.to_degrees(),
        poses: poses
            .iter()
            .enumerate()
            .map(|(i, p)| PoseReport::new(i, p, axes))
            .collect(),
        leveling: poses
            .iter()
            .enumerate()
            .map(|(i, p)| level(i, p, gamma, axes))
            .collect(),
        warnings: warnings(session, &poses, gamma),
        two_position: TwoPositionReport {
            tolerance_deg: args.axis_tolerance.to_degrees(),
            axes: calibrated,
            missing,
        },
        output: match (&multi, &args.output) {
            (MultiPositionReport::Done { .. }, Some(p)) => Some(p.display().to_string()),
            _ => None,
        },
        place,
        multi_position: multi,
    })
}

fn place_report(gravity: Option<f64>, place: Option<&Place>) -> Result<PlaceReport> {
    let position = place.map(|p| {
        let q = p.position;
        [q.lat_rad.to_degrees(), q.lon_rad.to_degrees(), q.h_m]
    });
    let (gravity_mps2, gravity_source) = match (gravity, place) {
        (Some(g), _) => (g, "--gravity".to_owned()),
        (None, Some(p)) => (
            normal_gravity_at(&p.position),
            "WGS-84 normal gravity γ(φ, h) at the place, closed form".to_owned(),
        ),
        (None, None) => {
            return Err(Error::usage(
                "the input gives no place: name it with --position LAT,LON,H (degrees, degrees, metres) or give --gravity",
            ));
        }
    };
    Ok(PlaceReport {
        position_deg_deg_m: position,
        position_source: place.map(|p| p.source.clone()),
        gravity_mps2,
        gravity_source,
    })
}

fn multi_position(
    args: &CalibrateArgs,
    session: &Session,
    poses: &[Pose],
    place: &PlaceReport,
) -> MultiPositionReport {
    if args.level_only {
        return MultiPositionReport::Skipped;
    }
    let solver_poses: Vec<_> = poses.iter().map(Pose::for_solver).collect();
    match calibrate_multi_position(&solver_poses, place.gravity_mps2, &args.solver_options()) {
        Ok(fit) => {
            let ctx = FitContext {
                gravity_mps2: place.gravity_mps2,
                gravity_source: place.gravity_source.clone(),
                sensor_axes: session.sensor_axes,
                source: Source {
                    path: session.path.display().to_string(),
                    format: format!("{:?}", session.format).to_lowercase(),
                    imu_topic: session.imu_topic.clone(),
                    position_deg_deg_m: place.position_deg_deg_m,
                },
            };
            MultiPositionReport::Done {
                calibration: Box::new(CalibrationFile::from_fit(&fit, ctx)),
            }
        }
        Err(e) => MultiPositionReport::Refused {
            reason: e.to_string(),
        },
    }
}

fn warnings(session: &Session, poses: &[Pose], gamma: f64) -> Vec<String> {
    let mut w = Vec::new();
    if poses.is_empty() {
        w.push(format!(
            "no static interval found (detector threshold {:.3e} m/s² on the |f| scatter): is the triad ever at rest? Try --static-window or --min-static",
            session.statics.accel_threshold_mps2
        ));
    }
    for (i, p) in poses.iter().enumerate() {
        if let Some(msg) = GravityComparison::new(p.mean_f_mps2().norm(), gamma).warning() {
            w.push(format!("pose {i}: {msg}"));
        }
    }
    if session.skipped_samples > 0 {
        w.push(format!(
            "{} IMU samples were skipped (non-finite values)",
            session.skipped_samples
        ));
    }
    w
}

fn write_calibration(c: &CalibrationFile, out: AtomicOutput, force: bool) -> Result<()> {
    let target = out.target().display().to_string();
    let mut json = serde_json::to_string_pretty(c)
        .map_err(|e| Error::internal(format!("serialising the calibration: {e}")))?;
    json.push('\n');
    out.file()
        .write_all(json.as_bytes())
        .map_err(|e| Error::cant_create(format!("{target}: {e}")))?;
    out.commit(force)
}

fn print_report(r: &CalibrateReport, format: Format) -> Result<()> {
    let text = match format {
        Format::Text => render_text(r),
        Format::Json => {
            let json = serde_json::to_string_pretty(r)
                .map_err(|e| Error::internal(format!("serialising the report: {e}")))?;
            json + "\n"
        }
    };
    write_stdout(&text)
}
