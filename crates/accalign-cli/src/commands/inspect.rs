//! `accalign inspect LOG.mcap`: what a log holds and whether its IMU is plausible.
//!
//! One pass over every channel: counts and rates per channel, the stamp timing of the role
//! channels, the static detector on the IMU, the fixes of the position channel. Then each static
//! interval's `|mean f|` is compared with WGS-84 normal gravity at the position (the nearest fix,
//! else `--position`, else 45°, 0 m). Warnings go into the report, not stderr.
//!
//! A truncated file (cut in the middle of a record, as a crashed recorder leaves it) is reported
//! with what could be read and a warning, exit 0; a corrupt one is exit 65.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use accalign_core::frames::Rotation;
use serde::Serialize;

use super::Context;
use crate::cli::{Format, InspectArgs};
use crate::error::{Error, Result, write_stdout};
use crate::gravity_check::{self, GravityComparison};
use crate::input::{ChannelStats, Input, InputOptions, LogInfo, Roles, Scope, StreamStats, tf};
use crate::msg::json::Axes;
use crate::msg::sample::{GeoPosition, ImuSample, Velocity};
use crate::msg::{Decoded, Role};
use crate::progress::Progress;
use crate::replay::mounting::{self, MountingReport, MountingSource};
use crate::replay::summary;
use crate::statics::{StaticConfig, StaticDetector, StaticInterval, StaticReport};

/// Fraction of IMU messages with non-finite values above which the input counts as malformed
/// (exit 65).
pub const NON_FINITE_TOLERANCE: f64 = 0.01;

/// Runs the command.
pub fn run(ctx: &Context, args: &InspectArgs) -> Result<()> {
    crate::interrupt::install();
    let input = Input::open(&args.log, InputOptions::default())?;
    let roles = Roles::detect(input.info(), &args.input.overrides())?;
    let pass = read_all(ctx, &input, &roles, args)?;
    check_non_finite(input.info(), &roles, &pass.stats)?;
    let mounting = tf_mounting(&input, &roles)?;
    let report = build_report(input.info(), &roles, args, pass, mounting);
    let text = match args.format {
        Format::Text => render_text(&report),
        Format::Json => {
            let json = serde_json::to_string_pretty(&report)
                .map_err(|e| Error::internal(format!("serializing the report: {e}")))?;
            json + "\n"
        }
    };
    write_stdout(&text)
}

/// The mounting the replay would use without a flag: the log's transform tree, else identity.
fn tf_mounting(input: &Input, roles: &Roles) -> Result<MountingReport> {
    let identity = Rotation::identity();
    let mut report = MountingReport::new(MountingSource::Identity, &identity, None);
    match mounting::from_tf(input, roles)? {
        None => {}
        Some(Err(why)) => report.note = Some(why),
        Some(Ok(tf)) => {
            report = MountingReport::new(MountingSource::Tf, &tf.rotation, None);
            report.chain = Some(tf.chain);
        }
    }
    Ok(report)
}

/// What the pass over the log collected.
struct Pass {
    stats: StreamStats,
    statics: StaticReport,
    samples: Samples,
}

/// Per-sample bookkeeping during the pass.
#[derive(Default)]
struct Samples {
    /// Position fixes, at most one per second: (time ns, position).
    fixes: Vec<(u64, GeoPosition)>,
    /// `frame_id` of the first usable sample of each role.
    frame_ids: BTreeMap<Role, String>,
    imu_samples: u64,
    imu_with_orientation: u64,
    imu_first_ns: Option<u64>,
    /// Axes of the first IMU sample's message.
    imu_axes: Option<Axes>,
}

impl Samples {
    fn note_frame(&mut self, role: Role, frame_id: &str) {
        self.frame_ids
            .entry(role)
            .or_insert_with(|| frame_id.to_owned());
    }

    fn on_item(&mut self, d: &Decoded, detector: &mut StaticDetector) {
        if let Some(Ok(imu)) = &d.imu {
            self.on_imu(imu, detector);
        }
        if let Some(Ok(p)) = &d.position {
            self.note_frame(Role::Position, &p.frame_id);
            let t = p.time.time_ns;
            if self
                .fixes
                .last()
                .is_none_or(|(last, _)| t.abs_diff(*last) >= 1_000_000_000)
            {
                self.fixes.push((t, p.position));
            }
        }
        if let Some(Ok(v)) = &d.velocity {
            self.note_frame(Role::Velocity, &v.frame_id);
            detector.push_speed(speed_mps(&v.velocity));
        }
        if let Some(Ok(a)) = &d.attitude {
            self.note_frame(Role::Attitude, &a.frame_id);
        }
    }

    fn on_imu(&mut self, imu: &ImuSample, detector: &mut StaticDetector) {
        self.note_frame(Role::Imu, &imu.frame_id);
        self.imu_samples += 1;
        self.imu_with_orientation += u64::from(imu.attitude.is_some());
        self.imu_first_ns.get_or_insert(imu.time.time_ns);
        self.imu_axes.get_or_insert(imu.sensor_axes);
        detector.push(
            imu.time.time_ns,
            &imu.specific_force_mps2,
            &imu.angular_rate_radps,
        );
    }
}

/// How often (messages) the pass looks for Ctrl-C.
const INTERRUPT_POLL: u64 = 4096;

fn read_all(ctx: &Context, input: &Input, roles: &Roles, args: &InspectArgs) -> Result<Pass> {
    let cfg = StaticConfig {
        window_s: args.static_window,
        min_duration_s: args.min_static,
        ..StaticConfig::default()
    };
    let mut detector = StaticDetector::new(cfg);
    let mut samples = Samples::default();
    let progress = Progress::new(ctx.progress, input.info().message_count, "inspect");
    let mut stream = input.stream(roles, Scope::AllChannels)?;
    while let Some(item) = stream.next() {
        let item = item?;
        let done = stream.position();
        progress.update(done);
        if done.is_multiple_of(INTERRUPT_POLL) {
            crate::interrupt::check()?;
        }
        samples.on_item(&item.decoded, &mut detector);
    }
    progress.finish();
    Ok(Pass {
        stats: stream.stats().clone(),
        statics: detector.finish(),
        samples,
    })
}

fn speed_mps(v: &Velocity) -> f64 {
    match v {
        Velocity::Ned(v) => v.norm(),
        Velocity::Body(v) => v.norm(),
    }
}

/// Exit 65 when too many IMU samples are non-finite (conventions §6).
fn check_non_finite(info: &LogInfo, roles: &Roles, stats: &StreamStats) -> Result<()> {
    let Some(c) = stats.channels.get(&roles.imu.channel_id) else {
        return Ok(());
    };
    let bad = c.rejected.get("non_finite").copied().unwrap_or(0);
    if c.messages > 0 && bad as f64 > NON_FINITE_TOLERANCE * c.messages as f64 {
        return Err(Error::data(format!(
            "{}: channel '{}': {bad} of {} IMU messages have non-finite values (tolerance {} %)",
            info.path.display(),
            roles.imu.topic,
            c.messages,
            NON_FINITE_TOLERANCE * 100.0
        )));
    }
    Ok(())
}

/// The report (`--format json` prints it as is; field names carry units).
#[derive(Debug, Serialize)]
pub struct InspectReport {
    /// Version of the tool.
    pub accalign_version: &'static str,
    /// The file.
    pub file: FileReport,
    /// Channels in id order.
    pub channels: Vec<ChannelReport>,
    /// The channel of each role.
    pub roles: Vec<RoleReport>,
    /// The IMU channel.
    pub imu: ImuReport,
    /// Static detector and intervals.
    pub statics: StaticsReport,
    /// Position used for normal gravity.
    pub gravity: GravityReport,
    /// Everything worth a second look.
    pub warnings: Vec<String>,
    /// The mounting the replay would use without a flag, and where from.
    pub mounting: MountingReport,
}

/// The file.
#[derive(Debug, Serialize)]
pub struct FileReport {
    /// Path as given.
    pub path: String,
    /// Size (bytes).
    pub size_bytes: u64,
    /// How it was read.
    pub access: String,
    /// Cut off in the middle of a record.
    pub truncated: bool,
    /// Messages read.
    pub messages: u64,
    /// First log time (ns).
    pub start_ns: Option<u64>,
    /// Last log time (ns).
    pub end_ns: Option<u64>,
    /// Log-time span (s).
    pub duration_s: Option<f64>,
}

/// One channel.
#[derive(Debug, Serialize)]
pub struct ChannelReport {
    /// MCAP channel id.
    pub id: u16,
    /// Topic.
    pub topic: String,
    /// Schema name.
    pub schema: String,
    /// Schema encoding.
    pub schema_encoding: String,
    /// Message encoding.
    pub message_encoding: String,
    /// Messages read.
    pub messages: u64,
    /// Mean rate over the channel's own log-time span (Hz).
    pub rate_hz: Option<f64>,
    /// Roles it serves.
    pub roles: Vec<Role>,
    /// Why accalign cannot decode it, if so.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub not_decodable: Option<String>,
}

/// One role.
#[derive(Debug, Serialize)]
pub struct RoleReport {
    /// The role.
    pub role: Role,
    /// Topic.
    pub topic: String,
    /// Schema name.
    pub schema: String,
    /// `flag` or `detected`.
    pub chosen_by: crate::input::ChoiceSource,
    /// The frame the data is taken to be in.
    pub frame: String,
    /// `frame_id` of the first usable sample.
    pub frame_id: Option<String>,
    /// Stamp timing and rejections.
    pub timing: TimingReport,
}

/// Stamp timing of a role channel.
#[derive(Debug, Default, Serialize)]
pub struct TimingReport {
    /// Messages read.
    pub messages: u64,
    /// Stamps earlier than the previous one.
    pub out_of_order: u64,
    /// Stamps equal to the previous one.
    pub duplicate_stamps: u64,
    /// Intervals longer than 5 × the nominal period.
    pub gaps: u64,
    /// Nominal sample rate from the median of the first intervals (Hz).
    pub nominal_rate_hz: Option<f64>,
    /// Longest interval between samples (s).
    pub longest_interval_s: f64,
    /// Rejected samples by reason.
    pub rejected: BTreeMap<&'static str, u64>,
}

/// The IMU channel.
#[derive(Debug, Serialize)]
pub struct ImuReport {
    /// Usable samples.
    pub samples: u64,
    /// Samples that carry an orientation estimate.
    pub with_orientation: u64,
}

/// The static detector.
#[derive(Debug, Serialize)]
pub struct StaticsReport {
    /// Window length (s).
    pub window_s: f64,
    /// Noise floor: low quantile of the window std of |f| (m/s²).
    pub accel_noise_mps2: f64,
    /// Threshold on the window std of |f| (m/s²).
    pub accel_threshold_mps2: f64,
    /// Floor of the window RMS of |ω| (rad/s).
    pub gyro_floor_radps: f64,
    /// Threshold on the window RMS of |ω| (rad/s).
    pub gyro_threshold_radps: f64,
    /// Windows examined.
    pub windows: usize,
    /// Quiet windows.
    pub quiet_windows: usize,
    /// Speed limit of a static window (m/s), when the log has a velocity source.
    pub speed_limit_mps: Option<f64>,
    /// Static intervals.
    pub intervals: Vec<IntervalReport>,
}

/// One static interval and its gravity check.
#[derive(Debug, Serialize)]
pub struct IntervalReport {
    /// First sample stamp (ns).
    pub start_ns: u64,
    /// Last sample stamp (ns).
    pub end_ns: u64,
    /// Start relative to the first IMU sample (s).
    pub start_s: f64,
    /// Duration (s).
    pub duration_s: f64,
    /// Samples.
    pub samples: u64,
    /// Mean specific force, body FRD (m/s²).
    pub mean_f_frd_mps2: [f64; 3],
    /// Mean angular rate, body FRD (rad/s).
    pub mean_omega_frd_radps: [f64; 3],
    /// |mean f| (m/s²).
    pub f_norm_mps2: f64,
    /// Standard error of |mean f| (m/s²).
    pub f_norm_std_error_mps2: f64,
    /// Standard deviation of |f| within the interval (m/s²).
    pub norm_f_std_mps2: f64,
    /// Angle of the mean specific force from body up (deg).
    pub tilt_deg: f64,
    /// Normal gravity at the position (m/s²).
    pub normal_gravity_mps2: f64,
    /// |f| / γ − 1.
    pub relative_diff: f64,
    /// |f| − γ (mGal).
    pub diff_mgal: f64,
}

/// Position used for normal gravity.
#[derive(Debug, Serialize)]
pub struct GravityReport {
    /// `flag`, `channel` or `assumed`.
    pub position_source: &'static str,
    /// Latitude (deg) (of the first interval's position, or the only one).
    pub latitude_deg: f64,
    /// Longitude (deg).
    pub longitude_deg: f64,
    /// Height above the WGS-84 ellipsoid (m).
    pub height_m: f64,
    /// Normal gravity there (m/s²).
    pub normal_gravity_mps2: f64,
    /// Relative tolerance of the check.
    pub tolerance: f64,
}

fn channel_reports(info: &LogInfo, roles: &Roles, stats: &StreamStats) -> Vec<ChannelReport> {
    info.channels
        .values()
        .map(|c| {
            let s = stats.channels.get(&c.id);
            ChannelReport {
                id: c.id,
                topic: c.topic.clone(),
                schema: c.schema_name.clone(),
                schema_encoding: c.schema_encoding.clone(),
                message_encoding: c.message_encoding.clone(),
                messages: s.map_or(0, |s| s.messages),
                rate_hz: s.and_then(ChannelStats::rate_hz),
                roles: roles.roles_of(c.id).iter().collect(),
                not_decodable: c.kind.as_ref().err().cloned(),
            }
        })
        .collect()
}

fn timing_report(stats: Option<&ChannelStats>) -> TimingReport {
    let Some(s) = stats else {
        return TimingReport::default();
    };
    let t = s.timing.clone().unwrap_or_default();
    TimingReport {
        messages: s.messages,
        out_of_order: t.out_of_order,
        duplicate_stamps: t.duplicate_stamps,
        gaps: t.gaps,
        nominal_rate_hz: t
            .nominal_period_ns
            .filter(|p| *p > 0)
            .map(|p| 1e9 / p as f64),
        longest_interval_s: t.longest_interval_ns as f64 * 1e-9,
        rejected: s.rejected.clone(),
    }
}

fn role_reports(roles: &Roles, pass: &Pass) -> Vec<RoleReport> {
    roles
        .iter()
        .map(|c| RoleReport {
            role: c.role,
            topic: c.topic.clone(),
            schema: c.kind.schema_name().to_owned(),
            chosen_by: c.source,
            frame: c.kind.frame_note(c.role).to_owned(),
            frame_id: pass.samples.frame_ids.get(&c.role).cloned(),
            timing: timing_report(pass.stats.channels.get(&c.channel_id)),
        })
        .collect()
}

/// Where the position for normal gravity comes from.
enum PositionSource<'a> {
    Flag(GeoPosition),
    Channel(&'a [(u64, GeoPosition)]),
    Assumed,
}

impl PositionSource<'_> {
    fn name(&self) -> &'static str {
        match self {
            PositionSource::Flag(_) => "flag",
            PositionSource::Channel(_) => "channel",
            PositionSource::Assumed => "assumed",
        }
    }

    /// The position at time `t_ns` (nearest fix for a channel).
    fn at(&self, t_ns: u64) -> GeoPosition {
        match self {
            PositionSource::Flag(p) => *p,
            PositionSource::Channel(fixes) => fixes
                .iter()
                .min_by_key(|(t, _)| t.abs_diff(t_ns))
                .map_or(gravity_check::ASSUMED_POSITION, |(_, p)| *p),
            PositionSource::Assumed => gravity_check::ASSUMED_POSITION,
        }
    }
}

fn interval_report(s: &StaticInterval, t0: u64, position: &PositionSource<'_>) -> IntervalReport {
    let mid = s.start_ns + (s.end_ns - s.start_ns) / 2;
    let gamma = gravity_check::normal_gravity_at(&position.at(mid));
    let cmp = GravityComparison::new(s.f_norm_mps2(), gamma);
    IntervalReport {
        start_ns: s.start_ns,
        end_ns: s.end_ns,
        start_s: s.start_ns.saturating_sub(t0) as f64 * 1e-9,
        duration_s: s.duration_s(),
        samples: s.samples,
        mean_f_frd_mps2: s.mean_f_mps2.to_array(),
        mean_omega_frd_radps: s.mean_omega_radps.to_array(),
        f_norm_mps2: cmp.f_norm_mps2,
        f_norm_std_error_mps2: s.f_norm_std_error_mps2(),
        norm_f_std_mps2: s.norm_f_std_mps2,
        tilt_deg: gravity_check::tilt_from_up_rad(&s.mean_f_mps2).to_degrees(),
        normal_gravity_mps2: gamma,
        relative_diff: cmp.relative_diff,
        diff_mgal: cmp.diff_mgal(),
    }
}

fn statics_warnings(
    statics: &StaticReport,
    reports: &[IntervalReport],
    axes: Axes,
    warnings: &mut Vec<String>,
) {
    if statics.intervals.is_empty() {
        warnings.push(
            "no static interval found: the gravity check needs the IMU at rest for a few seconds"
                .into(),
        );
    }
    for (i, (s, r)) in statics.intervals.iter().zip(reports).enumerate() {
        let cmp = GravityComparison::new(r.f_norm_mps2, r.normal_gravity_mps2);
        if let Some(w) = cmp.warning() {
            warnings.push(format!("static interval #{}: {w}", i + 1));
        }
        if let Some(w) = mounting::at_rest_warning(&s.mean_f_mps2, axes) {
            warnings.push(format!("static interval #{}: {w}", i + 1));
        }
        if let Some(w) = gravity_check::orientation_warning(&s.mean_f_mps2) {
            warnings.push(format!("static interval #{}: {w}", i + 1));
        }
    }
}

fn timing_warnings(roles: &[RoleReport], warnings: &mut Vec<String>) {
    for r in roles {
        let t = &r.timing;
        let events = [
            (t.out_of_order, "stamps out of order"),
            (t.duplicate_stamps, "duplicate stamps"),
            (t.gaps, "gaps"),
        ];
        for (n, what) in events.into_iter().filter(|(n, _)| *n > 0) {
            warnings.push(format!("{} channel '{}': {n} {what}", r.role, r.topic));
        }
        for (reason, n) in &t.rejected {
            warnings.push(format!(
                "{} channel '{}': {n} samples rejected ({reason})",
                r.role, r.topic
            ));
        }
    }
}

fn build_report(
    info: &LogInfo,
    roles: &Roles,
    args: &InspectArgs,
    pass: Pass,
    mounting: MountingReport,
) -> InspectReport {
    let mut warnings = roles.warnings.clone();
    if pass.stats.truncated || info.truncated {
        warnings.push("the file ends in the middle of a record (truncated recording?): the report covers what could be read".into());
    }
    let position = match (args.position, pass.samples.fixes.is_empty()) {
        (Some(p), _) => PositionSource::Flag(p),
        (None, false) => PositionSource::Channel(&pass.samples.fixes),
        (None, true) => {
            warnings.push("no position (no fix channel, no --position): normal gravity at an assumed 45°N, 0°E, 0 m".into());
            PositionSource::Assumed
        }
    };
    let t0 = pass.samples.imu_first_ns.unwrap_or(0);
    let intervals: Vec<IntervalReport> = pass
        .statics
        .intervals
        .iter()
        .map(|s| interval_report(s, t0, &position))
        .collect();
    let axes = pass.samples.imu_axes.unwrap_or_default();
    statics_warnings(&pass.statics, &intervals, axes, &mut warnings);
    if let Some(note) = &mounting.note {
        warnings.push(format!("{note}: the replay takes the mounting as identity"));
    }
    let role_reports = role_reports(roles, &pass);
    timing_warnings(&role_reports, &mut warnings);
    let first_pos = position.at(pass.statics.intervals.first().map_or(t0, |s| s.start_ns));
    let stats = &pass.stats;
    let (start, end) = log_span(stats);
    InspectReport {
        accalign_version: env!("CARGO_PKG_VERSION"),
        file: FileReport {
            path: info.path.display().to_string(),
            size_bytes: info.file_len,
            access: info.access.describe(),
            truncated: stats.truncated || info.truncated,
            messages: stats.total_messages(),
            start_ns: start,
            end_ns: end,
            duration_s: start
                .zip(end)
                .map(|(a, b)| b.saturating_sub(a) as f64 * 1e-9),
        },
        channels: channel_reports(info, roles, stats),
        roles: role_reports,
        imu: ImuReport {
            samples: pass.samples.imu_samples,
            with_orientation: pass.samples.imu_with_orientation,
        },
        statics: StaticsReport {
            window_s: args.static_window,
            accel_noise_mps2: pass.statics.accel_noise_mps2,
            accel_threshold_mps2: pass.statics.accel_threshold_mps2,
            gyro_floor_radps: pass.statics.gyro_floor_radps,
            gyro_threshold_radps: pass.statics.gyro_threshold_radps,
            windows: pass.statics.windows,
            quiet_windows: pass.statics.quiet_windows,
            speed_limit_mps: pass.statics.speed_limit_mps,
            intervals,
        },
        gravity: GravityReport {
            position_source: position.name(),
            latitude_deg: first_pos.lat_rad.to_degrees(),
            longitude_deg: first_pos.lon_rad.to_degrees(),
            height_m: first_pos.h_m,
            normal_gravity_mps2: gravity_check::normal_gravity_at(&first_pos),
            tolerance: gravity_check::RELATIVE_TOLERANCE,
        },
        mounting,
        warnings,
    }
}

fn log_span(stats: &StreamStats) -> (Option<u64>, Option<u64>) {
    let start = stats
        .channels
        .values()
        .filter_map(|c| c.first_log_time_ns)
        .min();
    let end = stats
        .channels
        .values()
        .filter_map(|c| c.last_log_time_ns)
        .max();
    (start, end)
}

fn opt(v: Option<f64>, prec: usize) -> String {
    v.map_or_else(|| "-".into(), |x| format!("{x:.prec$}"))
}

/// The report as a readable table.
pub fn render_text(r: &InspectReport) -> String {
    let mut o = String::new();
    let f = &r.file;
    let _ = writeln!(
        o,
        "file      {} ({} bytes, {})",
        f.path, f.size_bytes, f.access
    );
    let _ = writeln!(
        o,
        "span      {} messages over {} s (log time {} .. {} ns)",
        f.messages,
        opt(f.duration_s, 3),
        f.start_ns.map_or("-".into(), |v| v.to_string()),
        f.end_ns.map_or("-".into(), |v| v.to_string())
    );
    let _ = writeln!(o, "\nchannels ({})", r.channels.len());
    let _ = writeln!(
        o,
        "  {:>4}  {:<40} {:<36} {:<8} {:>9} {:>9}  role",
        "id", "topic", "schema", "encoding", "messages", "rate Hz"
    );
    for c in &r.channels {
        let roles: Vec<&str> = c.roles.iter().map(|r| r.name()).collect();
        let note = match &c.not_decodable {
            None => String::new(),
            Some(_) if tf::is_tf_schema(&c.schema) => "mounting".into(),
            Some(_) => "(not read)".into(),
        };
        let role = if roles.is_empty() {
            note
        } else {
            roles.join("+")
        };
        let _ = writeln!(
            o,
            "  {:>4}  {:<40} {:<36} {:<8} {:>9} {:>9}  {role}",
            c.id,
            c.topic,
            c.schema,
            c.message_encoding,
            c.messages,
            opt(c.rate_hz, 2)
        );
    }
    let _ = writeln!(o, "\nroles");
    for role in Role::ALL {
        match r.roles.iter().find(|x| x.role == role) {
            Some(x) => {
                let fid = x
                    .frame_id
                    .as_deref()
                    .map_or(String::new(), |f| format!(", frame_id '{f}'"));
                let by = match x.chosen_by {
                    crate::input::ChoiceSource::Flag => "flag",
                    crate::input::ChoiceSource::Detected => "detected",
                };
                let _ = writeln!(
                    o,
                    "  {:<9} {} ({}, {by}{fid})",
                    role.name(),
                    x.topic,
                    x.schema
                );
                let _ = writeln!(o, "            frame: {}", x.frame);
                let t = &x.timing;
                let _ = writeln!(
                    o,
                    "            timing: {} messages, nominal {} Hz, longest interval {:.3} s, {} out of order, {} duplicate, {} gaps",
                    t.messages,
                    opt(t.nominal_rate_hz, 2),
                    t.longest_interval_s,
                    t.out_of_order,
                    t.duplicate_stamps,
                    t.gaps
                );
            }
            None => {
                let _ = writeln!(o, "  {:<9} (none)", role.name());
            }
        }
    }
    render_statics(&mut o, r);
    let _ = writeln!(
        o,
        "\nmounting  {} (what the replay uses without a flag)",
        summary::mounting_text(&r.mounting)
    );
    if !r.warnings.is_empty() {
        let _ = writeln!(o, "\nwarnings");
        for w in &r.warnings {
            let _ = writeln!(o, "  - {w}");
        }
    }
    o
}

fn render_statics(o: &mut String, r: &InspectReport) {
    let s = &r.statics;
    let g = &r.gravity;
    let _ = writeln!(
        o,
        "\nstatic intervals: {} ({} of {} windows of {} s quiet; |f| std floor {:.5} m/s², threshold {:.5} m/s²; |ω| RMS floor {:.5} rad/s, threshold {:.5} rad/s; speed {})",
        s.intervals.len(),
        s.quiet_windows,
        s.windows,
        s.window_s,
        s.accel_noise_mps2,
        s.accel_threshold_mps2,
        s.gyro_floor_radps,
        s.gyro_threshold_radps,
        s.speed_limit_mps
            .map_or("not available".to_owned(), |v| format!("≤ {v} m/s"))
    );
    let _ = writeln!(
        o,
        "gravity:  position {:.6}°, {:.6}°, {:.1} m ({}), normal gravity {:.6} m/s²",
        g.latitude_deg, g.longitude_deg, g.height_m, g.position_source, g.normal_gravity_mps2
    );
    if s.intervals.is_empty() {
        return;
    }
    let _ = writeln!(
        o,
        "  {:>3} {:>9} {:>8} {:>7} {:>10} {:>10} {:>10} {:>9} {:>10} {:>7}",
        "#",
        "start s",
        "dur s",
        "samples",
        "|f| m/s²",
        "±1σ m/s²",
        "γ m/s²",
        "diff %",
        "diff mGal",
        "tilt °"
    );
    for (i, x) in s.intervals.iter().enumerate() {
        let _ = writeln!(
            o,
            "  {:>3} {:>9.3} {:>8.3} {:>7} {:>10.5} {:>10.5} {:>10.5} {:>+9.4} {:>+10.1} {:>7.2}",
            i + 1,
            x.start_s,
            x.duration_s,
            x.samples,
            x.f_norm_mps2,
            x.f_norm_std_error_mps2,
            x.normal_gravity_mps2,
            x.relative_diff * 100.0,
            x.diff_mgal,
            x.tilt_deg
        );
    }
}
