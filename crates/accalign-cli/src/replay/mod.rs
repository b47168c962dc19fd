//! `accalign replay`: compensate an MCAP log end to end (conventions §4–§6).
//!
//! [`replay`] opens the log, detects the channel roles, runs the [`engine`] over the
//! time-ordered stream and hands every result to a [`Sink`]: [`output::McapSink`] writes the
//! output MCAP of conventions §5, the Python package collects arrays. The [`estimator`] owns the
//! estimate of the triad's errors; its final bounded solve (clarabel) is reported in a
//! [`summary::Summary`], which only formats.

pub mod arrays;
pub mod engine;
pub mod estimator;
pub mod file;
pub mod method;
pub mod mounting;
pub mod nav;
pub mod output;
pub mod records;
pub mod summary;
pub mod transfer;

use std::path::PathBuf;

use accalign_core::Ellipsoid;
use accalign_core::alignment::{AlignmentBounds, StateSelection};
use accalign_core::frames::{Body, RollPitchYaw, Rotation};
use accalign_core::gravity::GravityModel;
use accalign_core::motion::DModel;

pub use engine::{Discard, Engine, EngineResult, Rejected, SampleOut, Sink};
pub use file::{default_output, run_to_file, run_to_temporary};
pub use nav::NavOptions;

use crate::error::{Error, Result};
use crate::input::{Input, InputOptions, RoleOverrides, Roles, Scope};
use crate::msg::Role;
use crate::msg::sample::{GeoPosition, Rejection};
use crate::progress::Progress;

/// How the triad sits when the log has no attitude source (conventions §4 "Roles").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Platform {
    /// Level, axes along north, east, down (the paper's set-up).
    #[default]
    Ned,
    /// Level, x along the ground track (course from the velocity).
    Track,
}

accalign_core::named!(Platform, "platform", [(Ned, "ned"), (Track, "track")]);

/// A fixed position from degrees and metres (`--position`, Python's `position`): latitude in
/// [−90°, 90°], longitude in [−180°, 360°], height above the WGS-84 ellipsoid, all finite.
pub fn fixed_position(
    lat_deg: f64,
    lon_deg: f64,
    h_m: f64,
) -> std::result::Result<GeoPosition, String> {
    if !(-180.0..=360.0).contains(&lon_deg) {
        return Err(format!("longitude {lon_deg}° is outside [-180, 360]"));
    }
    GeoPosition::from_degrees(lat_deg, lon_deg, h_m)
        .map_err(|_| format!("latitude {lat_deg}° must be in [-90, 90] and all values finite"))
}

/// The mounting `C_imu^body` from roll, pitch, yaw in degrees (3-2-1 sequence; `--mounting`,
/// Python's `mounting_deg`), all finite.
pub fn mounting_from_degrees(
    roll_deg: f64,
    pitch_deg: f64,
    yaw_deg: f64,
) -> std::result::Result<Rotation<Body, Body>, String> {
    if ![roll_deg, pitch_deg, yaw_deg].iter().all(|x| x.is_finite()) {
        return Err(format!(
            "expected three finite angles ROLL,PITCH,YAW in degrees, got {roll_deg},{pitch_deg},{yaw_deg}"
        ));
    }
    Ok(Rotation::from_roll_pitch_yaw(RollPitchYaw::from_degrees(
        roll_deg, pitch_deg, yaw_deg,
    )))
}

/// Whole nanoseconds of a positive, finite number of seconds (the options' periods).
pub fn seconds_ns(s: f64) -> std::result::Result<u64, String> {
    if s.is_finite() && s > 0.0 {
        Ok((s * 1e9).round() as u64)
    } else {
        Err(format!("expected a positive number of seconds, got {s}"))
    }
}

/// Everything a replay needs besides the sink.
#[derive(Clone, Debug)]
pub struct ReplayOptions {
    /// The input log.
    pub input: PathBuf,
    /// Topic overrides of the roles.
    pub overrides: RoleOverrides,
    /// Fixed position for logs without a fix channel.
    pub position: Option<GeoPosition>,
    /// Rotation from the IMU's axes to the body whose attitude the log gives (or the
    /// platform): `C_imu^body`, applied as `C_imu^n = C_body^n C_imu^body`.
    pub mounting: Rotation<Body, Body>,
    /// Platform assumption without an attitude source.
    pub platform: Platform,
    /// Smoothing window and gap limit.
    pub nav: NavOptions,
    /// Which states to estimate.
    pub states: StateSelection,
    /// Bounds of the final estimate.
    pub bounds: AlignmentBounds,
    /// Copy the input channels into the output.
    pub copy_input: bool,
    /// Period of the running estimate on `/accalign/alignment` (ns of log time).
    pub alignment_period_ns: u64,
    /// Largest fraction of IMU samples with non-finite values tolerated before exit 65.
    pub non_finite_tolerance: f64,
    /// Earth model.
    pub ellipsoid: Ellipsoid,
    /// Gravity model (closed form by default).
    pub gravity_model: GravityModel,
    /// D model (exact by default).
    pub d_model: DModel,
    /// Draw a progress bar on stderr (when it is a terminal).
    pub progress: bool,
    /// Use the gyros against the reference attitude when the log has both (theory §12).
    pub gyros: bool,
    /// Search range of the coarse time offset of the IMU stamps (s); 0: none.
    pub max_time_offset_s: f64,
    /// Lever arm of the IMU from the reference point, in the IMU message axes (m).
    pub lever_arm_m: [f64; 3],
    /// Estimate the lever arm (else it is held at `lever_arm_m`).
    pub estimate_lever_arm: bool,
    /// The output file's channels, record encoding and compression (when one is written).
    pub output: output::OutputOptions,
    /// Where `mounting` comes from; with [`mounting::MountingSource::Auto`] it is the nominal
    /// mounting that a first pass over the log corrects (theory §13).
    pub mounting_source: mounting::MountingSource,
}

impl ReplayOptions {
    /// Defaults for `input`: auto-detected roles, NED platform, 2 s smoothing window, 1 s gap
    /// limit, bias and misalignment estimated within 0.5 m/s² and 5°, inputs copied.
    pub fn new(input: PathBuf) -> Self {
        Self {
            input,
            overrides: RoleOverrides::default(),
            position: None,
            mounting: Rotation::identity(),
            platform: Platform::Ned,
            nav: NavOptions::default(),
            states: StateSelection::default(),
            bounds: AlignmentBounds {
                max_bias_mps2: 0.5,
                max_misalignment_rad: 5f64.to_radians(),
                max_scale_factor_error: 0.05,
            },
            copy_input: true,
            alignment_period_ns: 1_000_000_000,
            non_finite_tolerance: 0.01,
            ellipsoid: accalign_core::WGS84,
            gravity_model: GravityModel::ClosedForm,
            d_model: DModel::Exact,
            progress: true,
            gyros: true,
            max_time_offset_s: 0.5,
            lever_arm_m: [0.0; 3],
            estimate_lever_arm: false,
            output: output::OutputOptions::default(),
            mounting_source: mounting::MountingSource::Identity,
        }
    }
}

/// Replays the log of `opts` into `sink`; returns the summary. Exit classes per conventions §6.
pub fn replay(opts: &ReplayOptions, sink: &mut dyn Sink) -> Result<summary::Summary> {
    let input = Input::open(&opts.input, InputOptions::default())?;
    let roles = Roles::detect(input.info(), &opts.overrides)?;
    let (resolved, report) = resolve_mounting(opts, &input, &roles)?;
    let opts = &resolved;
    let scope = if opts.copy_input {
        Scope::AllChannels
    } else {
        Scope::RoleChannels
    };
    let mut stream = input.stream(&roles, scope)?;
    let total = if opts.copy_input {
        input.info().message_count
    } else {
        None
    };
    let progress = Progress::new(opts.progress, total, "replay");
    let method = method::choose(opts, &input, &roles)?;
    let mut engine = Engine::new(opts, &roles, &method)?;
    sink.begin(input.info())?;
    while let Some(item) = stream.next() {
        crate::interrupt::check()?;
        engine.push(item?, sink)?;
        progress.update(stream.position());
    }
    engine.finish(sink)?;
    progress.finish();
    check_non_finite(opts, &engine.result)?;
    if engine.result.imu_compensated == 0 {
        return Err(Error::data(format!(
            "{}: no IMU sample could be compensated ({})",
            opts.input.display(),
            summary::rejection_text(&summary::rejection_counts(&engine.result.rejected))
        )));
    }
    if let mounting::Verdict::Wrong(why) = mounting::check(
        &opts.mounting,
        &engine.result.mounting_fit,
        engine.result.sensor_axes,
    ) {
        return Err(Error::data(format!("{}: {why}", opts.input.display())));
    }
    let estimate = engine.finish_estimate(method);
    summary::Summary::build(
        opts,
        input.info(),
        &roles,
        stream.stats(),
        &engine.result,
        &estimate,
    )
    .map(|s| s.with_mounting(report))
}

/// Without a mounting given: the one of the log's transform tree, if it has one that connects
/// the IMU to the body (else identity, with a note why).
fn from_tf(
    mut resolved: ReplayOptions,
    input: &Input,
    roles: &Roles,
) -> Result<(ReplayOptions, mounting::MountingReport)> {
    let identity = mounting::MountingSource::Identity;
    let mut report = mounting::MountingReport::new(identity, &resolved.mounting, None);
    match mounting::from_tf(input, roles)? {
        None => {}
        Some(Err(why)) => report.note = Some(why),
        Some(Ok(tf)) => {
            resolved.mounting = tf.rotation;
            resolved.mounting_source = mounting::MountingSource::Tf;
            report = mounting::MountingReport::new(resolved.mounting_source, &tf.rotation, None);
            report.chain = Some(tf.chain);
        }
    }
    Ok((resolved, report))
}

/// The options with the mounting to use, and its report: with `--mounting auto` a first pass
/// over the role channels (specific force alone, nothing written) fits the mounting to the
/// data (theory §13).
fn resolve_mounting(
    opts: &ReplayOptions,
    input: &Input,
    roles: &Roles,
) -> Result<(ReplayOptions, mounting::MountingReport)> {
    let mut resolved = opts.clone();
    match opts.mounting_source {
        mounting::MountingSource::Auto => {}
        mounting::MountingSource::Identity => return from_tf(resolved, input, roles),
        source => {
            let report = mounting::MountingReport::new(source, &opts.mounting, None);
            return Ok((resolved, report));
        }
    }
    resolved.gyros = false;
    let choice = method::Choice::specific_force("the mounting pass", vec![]);
    let mut engine = Engine::new(&resolved, roles, &choice)?;
    for item in input.stream(roles, Scope::RoleChannels)? {
        crate::interrupt::check()?;
        engine.push(item?, &mut Discard)?;
    }
    engine.finish(&mut Discard)?;
    let r = &engine.result;
    let Some((found, sigma)) = mounting::auto(&opts.mounting, &r.mounting_fit, &r.mounting_batches)
    else {
        return Err(Error::data(format!(
            "{}: --mounting auto: no IMU sample could be compensated to fit the mounting",
            opts.input.display()
        )));
    };
    resolved.gyros = opts.gyros;
    resolved.mounting = found;
    let report = mounting::MountingReport::new(opts.mounting_source, &found, Some(sigma));
    Ok((resolved, report))
}

fn check_non_finite(opts: &ReplayOptions, r: &EngineResult) -> Result<()> {
    let bad: u64 = r
        .rejected
        .iter()
        .filter(|(why, _)| matches!(why, Rejected::Sample(Role::Imu, Rejection::NonFinite(_))))
        .map(|(_, n)| n)
        .sum();
    let n = r.imu_messages.max(1);
    if bad > 0 && bad as f64 / n as f64 > opts.non_finite_tolerance {
        return Err(Error::data(format!(
            "{}: {bad} of {n} IMU messages have non-finite values (NaN or Inf), more than the tolerated {:.1} %",
            opts.input.display(),
            100.0 * opts.non_finite_tolerance
        )));
    }
    Ok(())
}
