//! `accalign gravity LOG.mcap`: the gravity disturbance along the track (theory §15).

use std::path::{Path, PathBuf};

use clap::Args;

use super::Context;
use crate::cli::{InputArgs, named, parse_position};
use crate::error::{Error, Result, write_stdout};
use crate::gravity::filter::Filter;
use crate::gravity::ties::{DEFAULT_MAX_DRIFT_MGAL_PER_H, TieSpec};
use crate::gravity::{self, DEFAULT_MAX_LAG_S, DEFAULT_RATE_HZ, Gravity, GravityOptions, output};
use crate::msg::sample::GeoPosition;
use crate::replay::ReplayOptions;
use crate::simulate::field::GravimeterUnits;

/// Long help of `accalign gravity`.
pub const GRAVITY_ABOUT: &str = "\
The free-air gravity disturbance along the track of an airborne or shipborne survey (theory §15): \
per epoch the measured upward specific force f_up, the motion term D = ḧ − E (vertical \
acceleration and Eötvös correction, exact on the WGS-84 ellipsoid), normal gravity γ(φ, h) at \
the sensor's height, and δg = f_up − D − γ, every term filtered by the same zero-phase low-pass.

The measurement is a scalar gravimeter channel (std_msgs/msg/Float64 or accalign.Gravimeter, \
found by schema or named with --gravimeter-topic, in mGal or m/s² with --gravimeter-units), else \
the IMU's vertical channel through the log's attitude. Its lag against the navigation data is \
found by cross-correlating its fast part with the navigation's vertical acceleration within \
±--max-lag (or given with --lag) and removed. Readings at rest at a base station tie the \
profile to absolute gravity and remove a linear drift: --tie START,END,GRAVITY_mGal (seconds from \
the log's first message, the absolute gravity at the sensor), repeatable; without --tie the \
intervals at rest are found and taken at normal gravity.

The predicted 1-sigma of each epoch propagates the log's own white noises through the filter: \
the measurement's (from its third differences), the navigation velocity's (the same, or \
--nav-sigma) through the vertical acceleration and the Eötvös term (for a log without a \
velocity channel, the fixes' position noise through the same derivatives), and the ties'.

    accalign gravity survey.mcap -o survey.gravity.csv --filter gaussian:60s \\
        --tie 5,295,980512.3 --tie 4105,4395,980498.7

With --crossovers, every log is profiled (NAME.gravity.csv beside it), the straight lines of \
all of them are found, and where two lines cross their disturbances are compared: the RMS \
crossover error, before and after a bias per line fitted over the network, on stdout and in \
the -o CSV:

    accalign gravity --crossovers line1.mcap line2.mcap -o crossovers.csv \\
        --tie line1=5,295,980512.3 --tie line2=10,280,980498.7";

fn units_help(u: GravimeterUnits) -> &'static str {
    match u {
        GravimeterUnits::Mgal => "mGal (1e-5 m/s²)",
        GravimeterUnits::Mps2 => "m/s²",
    }
}

/// Arguments of `accalign gravity`.
#[derive(Args, Debug)]
pub struct GravityArgs {
    /// The MCAP log(s) (read only); several only with --crossovers.
    #[arg(value_name = "LOG.mcap", required = true)]
    pub logs: Vec<PathBuf>,
    /// The profile CSV (default: LOG.gravity.csv beside the log); with --crossovers the
    /// crossover CSV (default: none).
    #[arg(short, long, value_name = "FILE.csv")]
    pub output: Option<PathBuf>,
    /// Also write the profile as /accalign/gravity (accalign_msgs/msg/Gravity, CDR) to this
    /// MCAP.
    #[arg(long, value_name = "OUT.mcap")]
    pub mcap: Option<PathBuf>,
    /// Also write the summary (filter, lag, ties, drift, noise) as JSON.
    #[arg(long, value_name = "FILE.json")]
    pub summary: Option<PathBuf>,
    /// Topic of the scalar gravimeter (std_msgs/msg/Float64 or accalign.Gravimeter).
    #[arg(long, value_name = "TOPIC")]
    pub gravimeter_topic: Option<String>,
    /// Units of the gravimeter's values.
    #[arg(long, value_parser = named::<GravimeterUnits>(units_help), default_value = "mgal")]
    pub gravimeter_units: GravimeterUnits,
    /// The zero-phase low-pass applied to every term: gaussian:SIGMA[s][:CUT] (kernel cut at
    /// ±CUT σ, default 6) or butterworth:ORDER:CUTOFF[Hz] (forward and backward).
    #[arg(long, value_name = "SPEC", default_value = "gaussian:60s")]
    pub filter: Filter,
    /// Epoch rate of the profile (Hz): the samples are averaged in blocks of 1/RATE s.
    #[arg(long, value_name = "HZ", default_value_t = DEFAULT_RATE_HZ, value_parser = parse_rate)]
    pub rate: f64,
    /// Search range of the measurement's lag (s); 0: no lag.
    #[arg(long, value_name = "SECONDS", default_value_t = DEFAULT_MAX_LAG_S, value_parser = parse_max_lag)]
    pub max_lag: f64,
    /// The measurement's lag, when known (s): its value stamped t is the force at t − LAG.
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true, conflicts_with = "max_lag", value_parser = parse_lag)]
    pub lag: Option<f64>,
    /// Position of the sensor from the navigation point (GNSS antenna), IMU message axes (m).
    #[arg(long, value_name = "X,Y,Z", value_parser = super::replay::parse_lever_arm, allow_hyphen_values = true)]
    pub lever_arm: Option<[f64; 3]>,
    /// A tie: [LOG=]START,END,GRAVITY_mGal (s from the log's first message; absolute gravity
    /// at the sensor; LOG the file name or stem of the log it belongs to, else every log).
    /// Repeatable; two or more per log remove a linear drift.
    #[arg(long, value_name = "[LOG=]START,END,GRAVITY")]
    pub tie: Vec<TieSpec>,
    /// Largest drift the ties may show (mGal/h); beyond it they disagree (exit 65).
    #[arg(long, value_name = "MGAL_PER_H", default_value_t = DEFAULT_MAX_DRIFT_MGAL_PER_H, value_parser = super::replay::parse_positive)]
    pub max_drift: f64,
    /// Navigation velocity noise per epoch (m/s) for the predicted 1-sigma (default: estimated
    /// from the log's velocities; a log without a velocity channel uses its fixes' noise).
    #[arg(long, value_name = "MPS", value_parser = super::replay::parse_positive)]
    pub nav_sigma: Option<f64>,
    /// Fixed position LAT,LON,HEIGHT for logs without a fix channel.
    #[arg(long, value_name = "LAT,LON,H", value_parser = parse_position, allow_hyphen_values = true)]
    pub position: Option<GeoPosition>,
    /// Profile every log and compare the disturbances where their lines cross.
    #[arg(long)]
    pub crossovers: bool,
    /// Replace existing outputs.
    #[arg(long)]
    pub force: bool,
    /// Topics of the input roles.
    #[command(flatten)]
    pub input: InputArgs,
}

fn parse_rate(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 100.0 => Ok(v),
        _ => Err(format!("expected a rate in (0, 100] Hz, got '{s}'")),
    }
}

fn parse_max_lag(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && (0.0..=60.0).contains(&v) => Ok(v),
        _ => Err(format!(
            "expected a number of seconds in [0, 60], got '{s}'"
        )),
    }
}

fn parse_lag(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v.abs() <= 60.0 => Ok(v),
        _ => Err(format!(
            "expected a number of seconds within ±60, got '{s}'"
        )),
    }
}

impl GravityArgs {
    fn options(&self, log: &Path, ctx: &Context) -> GravityOptions {
        let mut r = ReplayOptions::new(log.to_owned());
        r.overrides = self.input.overrides();
        r.position = self.position;
        r.progress = ctx.progress;
        GravityOptions {
            gravimeter_topic: self.gravimeter_topic.clone(),
            gravimeter_units: self.gravimeter_units,
            filter: self.filter,
            rate_hz: self.rate,
            lag_s: self.lag,
            max_lag_s: self.max_lag,
            lever_arm_m: self.lever_arm.unwrap_or_default(),
            ties: self.tie.clone(),
            max_drift_mgal_per_h: self.max_drift,
            nav_sigma_mps: self.nav_sigma,
            ..GravityOptions::new(r)
        }
    }
}

/// `LOG.gravity.csv` beside `LOG.mcap`.
pub fn default_profile_path(log: &Path) -> PathBuf {
    log.with_extension("gravity.csv")
}

fn warn(g: &Gravity) {
    for w in &g.warnings {
        eprintln!("warning: {}: {w}", g.input);
    }
}

/// Runs `accalign gravity`.
pub fn run(ctx: &Context, args: &GravityArgs) -> Result<()> {
    if args.crossovers {
        return run_crossovers(ctx, args);
    }
    let [log] = args.logs.as_slice() else {
        return Err(Error::usage(
            "one LOG.mcap at a time; several logs are profiled together with --crossovers",
        ));
    };
    if args.mcap.as_deref() == Some(log.as_path()) {
        return Err(Error::usage("--mcap must not be the input log"));
    }
    gravity::check_tie_logs(&args.tie, &[log.as_path()])?;
    let g = gravity::run(&args.options(log, ctx))?;
    warn(&g);
    let csv = args
        .output
        .clone()
        .unwrap_or_else(|| default_profile_path(log));
    output::write_csv(&g, &csv, args.force)?;
    if let Some(path) = &args.summary {
        output::write_json(&output::summary(&g), path, args.force)?;
    }
    if let Some(path) = &args.mcap {
        output::write_mcap(&g, path, args.force)?;
    }
    write_stdout(&output::text(&g))
}

fn run_crossovers(ctx: &Context, args: &GravityArgs) -> Result<()> {
    if args.mcap.is_some() || args.summary.is_some() {
        return Err(Error::usage(
            "--mcap and --summary profile one log; with --crossovers each profile goes beside its log",
        ));
    }
    let jobs: Vec<GravityOptions> = args.logs.iter().map(|log| args.options(log, ctx)).collect();
    let (profiles, net) = gravity::crossovers(&jobs)?;
    for (g, log) in profiles.iter().zip(&args.logs) {
        warn(g);
        output::write_csv(g, &default_profile_path(log), args.force)?;
    }
    if let Some(path) = &args.output {
        output::write_crossovers(&net, path, args.force)?;
    }
    write_stdout(&output::network_text(&net))
}
