//! The replay engine: the time-ordered input stream in, compensated samples and the running
//! alignment estimate out to a [`Sink`] (an MCAP writer in the CLI, arrays in Python).

use std::collections::{BTreeMap, VecDeque};

use accalign_core::alignment::AlignmentEstimate;
use accalign_core::compensate::{Compensated, Compensator};
use accalign_core::frames::{Body, Ned, RollPitchYaw, Rotation, Vector};
use accalign_core::gravity::{GravityCache, MGAL_MPS2};
use accalign_core::motion::NavState;
use accalign_core::mounting::MountingFit;
use accalign_core::vertical::horizontal_specific_force_mps2;

use super::estimator::{Estimator, FinalEstimate};
use super::method::{Choice, Method};
use super::nav::{AttitudeSeries, NavMiss, NavTrack, TimeNs};
use super::records::{AlignmentRecord, VelocitySource};
use super::transfer::{Transfer, TransferSample};
use super::{Platform, ReplayOptions};
use crate::error::{Error, Result};
use crate::input::{LogMessage, Roles, StreamItem};
use crate::msg::Role;
use crate::msg::json::Axes;
use crate::msg::sample::{ImuSample, Rejection, Velocity};

/// One compensated IMU sample handed to a sink.
pub struct SampleOut<'a> {
    /// IMU time (ns).
    pub t_ns: TimeNs,
    /// The decoded input sample.
    pub imu: &'a ImuSample,
    /// The raw input message of the sample.
    pub raw: &'a LogMessage,
    /// Navigation state used.
    pub state: NavState,
    /// Attitude of the sensor axes `C_b^n` used.
    pub c_bn: Rotation<Body, Ned>,
    /// Where the velocity came from.
    pub velocity_source: VelocitySource,
    /// The compensation.
    pub out: Compensated,
    /// Tilt of the sensor's down axis from the vertical (rad).
    pub epsilon_rad: f64,
    /// Horizontal specific force |f_h| (m/s²).
    pub f_h_mps2: f64,
}

/// Where the engine's results go.
pub trait Sink {
    /// Called once before the stream, with the log's table of contents.
    fn begin(&mut self, info: &crate::input::LogInfo) -> Result<()> {
        let _ = info;
        Ok(())
    }
    /// An input message to copy unchanged.
    fn copy(&mut self, msg: &LogMessage) -> Result<()>;
    /// One compensated IMU sample.
    fn sample(&mut self, s: &SampleOut<'_>) -> Result<()>;
    /// A running estimate of the alignment.
    fn alignment(&mut self, t_ns: TimeNs, rec: &AlignmentRecord) -> Result<()>;
    /// A navigation velocity as the track receives it (NED, m/s), before any smoothing.
    fn nav_velocity(&mut self, t_ns: TimeNs, v_ned_mps: &Vector<Ned>) {
        let _ = (t_ns, v_ned_mps);
    }
    /// A navigation position as the track receives it: latitude, longitude (rad), height (m).
    fn nav_position(&mut self, t_ns: TimeNs, lat_rad: f64, lon_rad: f64, h_m: f64) {
        let _ = (t_ns, lat_rad, lon_rad, h_m);
    }
}

/// A sink that drops every result: the engine's own cost, or a run for its summary only.
#[derive(Clone, Copy, Debug, Default)]
pub struct Discard;

impl Sink for Discard {
    fn copy(&mut self, _: &LogMessage) -> Result<()> {
        Ok(())
    }
    fn sample(&mut self, _: &SampleOut<'_>) -> Result<()> {
        Ok(())
    }
    fn alignment(&mut self, _: TimeNs, _: &AlignmentRecord) -> Result<()> {
        Ok(())
    }
}

/// Why a message or an IMU sample was not used: the keys of the summary's `counts.rejected`
/// (conventions §5.6), as [`Rejected::key`] spells them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Rejected {
    /// A message of the role decoded to an unusable sample (`role:reason`).
    Sample(Role, Rejection),
    /// A navigation sample older than the previous one of its role (`role:out_of_order`).
    OutOfOrder(Role),
    /// A velocity in body axes with no attitude to rotate it
    /// (`velocity:no_attitude_for_body_twist`).
    NoAttitudeForBodyTwist,
    /// An IMU sample whose navigation data are missing (`imu:nav_gap`,
    /// `imu:outside_nav_span`).
    Navigation(NavMiss),
}

impl Rejected {
    /// The key in the summary, e.g. `imu:nav_gap`.
    pub fn key(self) -> String {
        match self {
            Self::Sample(role, r) => format!("{}:{}", role.name(), r.key()),
            Self::OutOfOrder(role) => format!("{}:out_of_order", role.name()),
            Self::NoAttitudeForBodyTwist => "velocity:no_attitude_for_body_twist".into(),
            Self::Navigation(miss) => format!("imu:{}", miss.key()),
        }
    }
}

/// Running statistics of one D term (mGal).
#[derive(Clone, Copy, Debug, Default)]
pub struct TermStats {
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    sum_sq: f64,
    n: u64,
}

impl TermStats {
    fn push(&mut self, x: f64) {
        if self.n == 0 {
            (self.min, self.max) = (x, x);
        }
        self.min = self.min.min(x);
        self.max = self.max.max(x);
        self.sum_sq += x * x;
        self.n += 1;
    }

    /// Root mean square.
    pub fn rms(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            (self.sum_sq / self.n as f64).sqrt()
        }
    }
}

/// What the engine counted and estimated.
#[derive(Clone, Debug, Default)]
pub struct EngineResult {
    /// IMU messages seen.
    pub imu_messages: u64,
    /// IMU samples compensated.
    pub imu_compensated: u64,
    /// Rejected or flagged samples by reason.
    pub rejected: BTreeMap<Rejected, u64>,
    /// D1, D2, D statistics (mGal).
    pub d_terms_mgal: [TermStats; 3],
    /// Sum of |f_meas| and of |f_expected| (m/s²), for the scale check.
    pub norm_sums: (f64, f64),
    /// Axes of the input IMU messages.
    pub sensor_axes: Axes,
    /// First and last IMU time compensated (ns).
    pub span_ns: Option<(TimeNs, TimeNs)>,
    /// Measured against expected specific force, for the mounting check (theory §13).
    pub mounting_fit: MountingFit,
    /// The same in batches of [`MOUNTING_BATCH_NS`] of IMU time, for the scatter of
    /// `--mounting auto`.
    pub mounting_batches: Vec<MountingFit>,
    /// Samples whose attitude was the IMU message's own orientation (no attitude channel).
    pub imu_orientation_samples: u64,
    /// The `frame_id` of the first IMU message (empty for logs without one).
    pub imu_frame_id: Option<String>,
}

/// Length of a batch of [`EngineResult::mounting_batches`] (ns of IMU time).
pub const MOUNTING_BATCH_NS: u64 = 10_000_000_000;
/// Most mounting batches kept (11 hours; later samples join the last).
const MAX_MOUNTING_BATCHES: usize = 4096;

/// The engine's state between stream items.
pub struct Engine<'a> {
    opts: &'a ReplayOptions,
    roles: &'a Roles,
    comp: Compensator,
    /// Normal gravity evaluated exactly every few hundred metres (within 1e-12 m/s²).
    gravity: GravityCache,
    track: NavTrack,
    attitudes: AttitudeSeries,
    pending: VecDeque<(ImuSample, LogMessage)>,
    next_alignment_ns: Option<TimeNs>,
    last_nav_ns: [Option<TimeNs>; 3],
    /// The estimate of the triad's errors from specific force alone, fed with every compensated
    /// sample when the gyros are not used.
    pub estimator: Estimator,
    /// The estimate with the gyros (theory §12), when the method uses them.
    pub transfer: Option<Transfer>,
    /// The coarse time offset subtracted from the IMU stamps for the navigation lookup (ns).
    time_shift_ns: i64,
    /// Counters and statistics.
    pub result: EngineResult,
}

impl<'a> Engine<'a> {
    /// A new engine for the detected `roles`.
    pub fn new(opts: &'a ReplayOptions, roles: &'a Roles, method: &Choice) -> Result<Self> {
        if roles.position.is_none() && opts.position.is_none() {
            return Err(Error::channel(
                "no position: the log has no fix channel (NavSatFix, accalign.NavState, foxglove.LocationFix); give --position LAT,LON,H",
            ));
        }
        let comp = Compensator {
            model: opts.d_model,
            gravity_model: opts.gravity_model,
            ..Compensator::new(opts.ellipsoid)
        };
        Ok(Self {
            opts,
            roles,
            comp,
            gravity: GravityCache::new(),
            track: NavTrack::default(),
            attitudes: AttitudeSeries::default(),
            pending: VecDeque::new(),
            next_alignment_ns: None,
            last_nav_ns: [None; 3],
            estimator: Estimator::new(opts.states, opts.bounds, opts.nav.half_window_ns),
            transfer: match &method.method {
                Method::SpecificForceAttitude(t) => Some(Transfer::new(*t)),
                Method::SpecificForce(_) => None,
            },
            time_shift_ns: match &method.method {
                Method::SpecificForceAttitude(t) => (t.coarse_time_offset_s * 1e9).round() as i64,
                Method::SpecificForce(_) => 0,
            },
            result: EngineResult::default(),
        })
    }

    fn count(&mut self, why: Rejected) {
        *self.result.rejected.entry(why).or_default() += 1;
    }

    /// Feeds one stream item.
    pub fn push(&mut self, item: StreamItem, sink: &mut dyn Sink) -> Result<()> {
        if self.opts.copy_input {
            sink.copy(&item.message)?;
        }
        let d = item.decoded;
        let rejections: Vec<Rejected> = d
            .rejections()
            .map(|(role, r)| Rejected::Sample(role, r))
            .collect();
        for why in rejections {
            self.count(why);
        }
        if let Some(Ok(p)) = d.position
            && self.in_order(0, p.time.time_ns)
        {
            let g = p.position;
            self.track
                .push_position(p.time.time_ns, g.lat_rad, g.lon_rad, g.h_m);
            sink.nav_position(p.time.time_ns, g.lat_rad, g.lon_rad, g.h_m);
        }
        if let Some(Ok(a)) = d.attitude
            && self.in_order(2, a.time.time_ns)
        {
            self.attitudes.push(a.time.time_ns, &a.body_to_ned);
        }
        if let Some(Ok(v)) = d.velocity
            && let Some(v_ned) = self.push_velocity(v.time.time_ns, &v.velocity)
        {
            sink.nav_velocity(v.time.time_ns, &v_ned);
        }
        if let Some(imu) = d.imu {
            self.result.imu_messages += 1;
            if let Ok(s) = imu {
                self.result.sensor_axes = s.sensor_axes;
                if self.result.imu_frame_id.is_none() {
                    self.result.imu_frame_id = Some(s.frame_id.clone());
                }
                self.pending.push_back((s, item.message));
            }
        }
        self.drain(sink)
    }

    /// Nav samples must come in time order per channel; late ones are counted and dropped.
    fn in_order(&mut self, channel: usize, t: TimeNs) -> bool {
        if self.last_nav_ns[channel].is_some_and(|last| t < last) {
            let role = [Role::Position, Role::Velocity, Role::Attitude][channel];
            self.count(Rejected::OutOfOrder(role));
            return false;
        }
        self.last_nav_ns[channel] = Some(t);
        true
    }

    /// Adds a velocity to the track; returns it in NED when it was used.
    fn push_velocity(&mut self, t: TimeNs, v: &Velocity) -> Option<Vector<Ned>> {
        let v_ned = match v {
            Velocity::Ned(v) => Some(*v),
            Velocity::Body(vb) => self
                .attitudes
                .at(t, self.opts.nav.gap_limit_ns)
                .ok()
                .map(|c| c * *vb),
        };
        match v_ned {
            Some(v) if self.in_order(1, t) => {
                self.track.push_velocity(t, &v);
                return Some(v);
            }
            Some(_) => {}
            None => self.count(Rejected::NoAttitudeForBodyTwist),
        }
        None
    }

    /// Ends the stream: every held sample is resolved.
    pub fn finish(&mut self, sink: &mut dyn Sink) -> Result<()> {
        self.track.close();
        self.attitudes.close();
        self.drain(sink)?;
        if let Some((_, last)) = self.result.span_ns {
            let rec = match &mut self.transfer {
                Some(t) => {
                    let g = t.update();
                    self.record(last, &g.accel, Some(&g))
                }
                None => self.record(last, &self.estimator.estimate(), None),
            };
            sink.alignment(last, &rec)?;
        }
        Ok(())
    }

    /// The final estimate of the method in use, after [`Self::finish`].
    pub fn finish_estimate(&mut self, method: Choice) -> FinalEstimate {
        match &mut self.transfer {
            Some(t) => FinalEstimate::with_gyros(t.finish(), t.mismatches, method),
            None => self.estimator.finish(method),
        }
    }

    /// Adds a sample to the mounting batch of its time (a new batch every
    /// [`MOUNTING_BATCH_NS`] from the first sample).
    fn push_mounting_batch(&mut self, t: TimeNs, f: &Vector<Body>, expected: &Vector<Body>) {
        let start = self.result.span_ns.map_or(t, |(first, _)| first);
        let k =
            ((t.saturating_sub(start) / MOUNTING_BATCH_NS) as usize).min(MAX_MOUNTING_BATCHES - 1);
        let batches = &mut self.result.mounting_batches;
        while batches.len() <= k {
            batches.push(MountingFit::default());
        }
        batches[k].push(f, expected);
    }

    fn drain(&mut self, sink: &mut dyn Sink) -> Result<()> {
        while let Some((imu, _)) = self.pending.front() {
            let t = imu.time.time_ns.saturating_add_signed(-self.time_shift_ns);
            match self.resolve(t, imu) {
                Err(NavMiss::Wait) => break,
                Err(miss) => {
                    self.count(Rejected::Navigation(miss));
                    self.pending.pop_front();
                }
                Ok((state, c_bn, source)) => {
                    if let Some((imu, raw)) = self.pending.pop_front() {
                        self.process(&imu, &raw, state, c_bn, source, sink)?;
                    }
                }
            }
        }
        let oldest = self.pending.front().map(|(s, _)| s.time.time_ns);
        if let Some(t) = oldest {
            self.track.prune_before(t, &self.opts.nav);
            self.attitudes
                .prune_before(t.saturating_sub(self.opts.nav.gap_limit_ns));
        }
        Ok(())
    }

    fn resolve(
        &self,
        t: TimeNs,
        imu: &ImuSample,
    ) -> std::result::Result<(NavState, Rotation<Body, Ned>, VelocitySource), NavMiss> {
        let ell = &self.opts.ellipsoid;
        let (state, source) = match self.opts.position {
            Some(p) => {
                let mut state = NavState {
                    lat_rad: p.lat_rad,
                    lon_rad: p.lon_rad,
                    h_m: p.h_m,
                    ..Default::default()
                };
                if self.roles.velocity.is_none() {
                    (state, VelocitySource::Zero)
                } else {
                    (state.v_ned_mps, state.a_ned_mps2) =
                        self.track.velocity_at(t, &self.opts.nav)?;
                    (state, VelocitySource::Channel)
                }
            }
            None => {
                let source = if self.roles.velocity.is_none() {
                    VelocitySource::DerivedFromPosition
                } else {
                    VelocitySource::Channel
                };
                (self.track.state_at(ell, t, &self.opts.nav)?, source)
            }
        };
        let c_bn = self.attitude(t, imu, &state)?;
        Ok((state, c_bn, source))
    }

    /// `C_b^n` of the sensor axes: the reference attitude channel (with the mounting), else the
    /// IMU's own orientation, else the platform assumption (with the mounting).
    fn attitude(
        &self,
        t: TimeNs,
        imu: &ImuSample,
        state: &NavState,
    ) -> std::result::Result<Rotation<Body, Ned>, NavMiss> {
        let mounting = &self.opts.mounting;
        if self.roles.attitude.is_some() {
            return Ok(mounting.and_then(&self.attitudes.at(t, self.opts.nav.gap_limit_ns)?));
        }
        if let Some(c) = imu.attitude {
            return Ok(c);
        }
        let platform = match self.opts.platform {
            Platform::Ned => Rotation::identity(),
            Platform::Track => {
                let v = &state.v_ned_mps;
                Rotation::from_roll_pitch_yaw(RollPitchYaw::yaw(v.east().atan2(v.north())))
            }
        };
        Ok(mounting.and_then(&platform))
    }

    fn process(
        &mut self,
        imu: &ImuSample,
        raw: &LogMessage,
        state: NavState,
        c_bn: Rotation<Body, Ned>,
        source: VelocitySource,
        sink: &mut dyn Sink,
    ) -> Result<()> {
        let t = imu.time.time_ns;
        let f = imu.specific_force_mps2;
        let out = self
            .comp
            .compensate_cached(&mut self.gravity, &c_bn, &state, &f);
        let expected = out.expected_mps2;
        match &mut self.transfer {
            Some(tr) => tr.push(
                &TransferSample {
                    t_ns: t.saturating_add_signed(-self.time_shift_ns),
                    y: f - expected,
                    f: expected,
                    rate: imu.angular_rate_radps,
                    c_bn: &c_bn,
                    state: &state,
                    increment: imu.increment,
                },
                &self.opts.ellipsoid,
            ),
            None => self.estimator.push(t, &(f - expected), &expected),
        }
        self.result.imu_compensated += 1;
        if self.roles.attitude.is_none() && imu.attitude.is_some() {
            self.result.imu_orientation_samples += 1;
        }
        self.result.norm_sums.0 += f.norm();
        self.result.norm_sums.1 += expected.norm();
        self.result.mounting_fit.push(&f, &expected);
        self.push_mounting_batch(t, &f, &expected);
        let d = out.d_terms;
        for (s, x) in self
            .result
            .d_terms_mgal
            .iter_mut()
            .zip([d.d1_mps2, d.d2_mps2, d.d_mps2])
        {
            s.push(x / MGAL_MPS2);
        }
        self.result.span_ns = Some(self.result.span_ns.map_or((t, t), |(a, _)| (a, t)));
        let epsilon_rad = c_bn.matrix()[(2, 2)].clamp(-1.0, 1.0).acos();
        let f_h_mps2 = horizontal_specific_force_mps2(&(c_bn * f));
        let s = SampleOut {
            t_ns: t,
            imu,
            raw,
            state,
            c_bn,
            velocity_source: source,
            out,
            epsilon_rad,
            f_h_mps2,
        };
        sink.sample(&s)?;
        self.maybe_alignment(t, sink)
    }

    fn maybe_alignment(&mut self, t: TimeNs, sink: &mut dyn Sink) -> Result<()> {
        let period = self.opts.alignment_period_ns;
        let next = *self
            .next_alignment_ns
            .get_or_insert(t.saturating_add(period));
        if t >= next {
            self.next_alignment_ns = Some(t.saturating_add(period));
            let rec = match &mut self.transfer {
                Some(tr) => {
                    let g = tr.update();
                    self.record(t, &g.accel, Some(&g))
                }
                None => {
                    let est = self.estimator.update();
                    self.record(t, &est, None)
                }
            };
            sink.alignment(t, &rec)?;
        }
        Ok(())
    }

    fn record(
        &self,
        t: TimeNs,
        est: &AlignmentEstimate,
        gyro: Option<&super::transfer::TransferEstimate>,
    ) -> AlignmentRecord {
        AlignmentRecord::new(
            t,
            est,
            gyro,
            self.result.sensor_axes,
            self.opts.states.scale_factor,
        )
    }
}

/// The measured |f| against the expected one, for the scale warning (fraction, e.g. 0.02).
pub fn scale_mismatch(result: &EngineResult) -> Option<f64> {
    let (meas, exp) = result.norm_sums;
    (result.imu_compensated > 0 && exp > 0.0).then(|| meas / exp - 1.0)
}
