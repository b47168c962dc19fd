//! The estimate with the gyros (theory §12): attitude matching of the IMU's gyros against the
//! log's reference attitude, jointly with the specific-force rows of the accelerometer-only
//! estimate, the gyro bias, the time offset of the IMU stamps and the lever arm.
//!
//! One owner: [`Transfer`] takes every compensated sample, keeps the running solution that
//! linearises the next attitude window and scores the batch sandwich, and solves at the end.
//! The coarse time offset comes from a pass over the log's rates before the replay
//! ([`CoarseOffset`]).

use std::collections::VecDeque;

use accalign_core::Ellipsoid;
use accalign_core::alignment::{AlignmentEstimate, StateGroup};
use accalign_core::frames::{Body, Ned, Rotation, Vector};
use accalign_core::lsq::{self, Sandwich};
use accalign_core::motion::{NavState, earth_rate_ned, transport_rate_ned};
use accalign_core::transfer::{
    AccelRows, AttitudeMatcher, AttitudeStep, Feedback, JOINT_STATES, JointMatrix, JointState,
    LagCorrelator, LagPeak, MatchOutcome, TransferAccumulator, TransferSelection, TransferSolution,
    coning_increment, lever_arm_matrix, rate_increment, rotation_from_vector, vector_from_rotation,
};
use nalgebra::Vector3;

use super::nav::TimeNs;
use crate::msg::sample::Increment;

/// Samples on either side of the centre of the angular-acceleration fit (lever-arm terms).
const HALF_SPAN: usize = 30;
/// The largest attitude difference accepted in a window (rad): beyond it the reference and the
/// gyro disagree (a jump of the reference, a wrong mounting) and the window restarts.
const MAX_MISMATCH_RAD: f64 = 0.1;
/// Interval of the attitude rows (s): the gyro integrates over it, so the reference attitude is
/// never differentiated at its own rate (theory §12.2).
const EPOCH_S: f64 = 0.1;
/// A step longer than this (s) restarts the attitude window (a gap in the IMU stream).
const MAX_STEP_S: f64 = 0.5;
/// Batches of the sandwich with fewer than this many are not trusted.
const MIN_BATCHES: u64 = 5;
/// Batches kept for the sandwich; when full, neighbours merge (longer batches, constant memory:
/// 4.4 KB each).
const MAX_BATCHES: usize = 256;

/// What the estimate with gyros needs from the options.
#[derive(Clone, Copy, Debug)]
pub struct TransferOptions {
    /// Which states to estimate.
    pub selection: TransferSelection,
    /// The lever arm held fixed, or the start of its estimate (m, body FRD).
    pub lever_arm_m: Vector3<f64>,
    /// Window of attitude matching = batch of the sandwich (s).
    pub window_s: f64,
    /// The coarse time offset applied to the IMU stamps (s).
    pub coarse_time_offset_s: f64,
    /// Bound on |x_i| per joint state of the final solve (infinite: none).
    pub limits: [f64; JOINT_STATES],
}

/// A compensated sample waiting for the angular-acceleration fit.
#[derive(Clone, Copy, Debug)]
struct Held {
    t_s: f64,
    y: Vector<Body>,
    f: Vector<Body>,
    rate: Vector<Body>,
}

/// The previous IMU sample of the attitude integration.
#[derive(Clone, Copy, Debug)]
struct Previous {
    t_s: f64,
    rate: Vector<Body>,
    c_bn: Rotation<Body, Ned>,
    omega_in: Vector<Ned>,
    /// Angle increment (rad) and interval (s) of an integrating IMU.
    increment: Option<(Vector<Body>, f64)>,
}

/// The rotation halfway between `a` and `b` (on the geodesic).
fn halfway(a: &Rotation<Body, Ned>, b: &Rotation<Body, Ned>) -> Rotation<Body, Ned> {
    let (a, b) = (a.matrix(), b.matrix());
    let half = vector_from_rotation(&(a.transpose() * b)) * 0.5;
    Rotation::from_matrix_unchecked(a * rotation_from_vector(&half))
}

/// The estimator with gyros over one replay.
#[derive(Clone, Debug)]
pub struct Transfer {
    opts: TransferOptions,
    matcher: AttitudeMatcher,
    /// The sums of the closed batches, and of the open one.
    accumulator: TransferAccumulator,
    batch: TransferAccumulator,
    /// The closed batches, for the sandwich at the final estimate (at most [`MAX_BATCHES`]).
    batches: Vec<TransferAccumulator>,
    running: Option<TransferSolution>,
    held: VecDeque<Held>,
    previous: Option<Previous>,
    /// The angle increment of the last step, for the coning correction.
    last_increment: Option<Vector<Body>>,
    started: bool,
    t0_ns: Option<TimeNs>,
    /// Windows dropped because the reference and the gyro disagreed, and the largest angle.
    pub mismatches: (u64, f64),
}

/// One sample for [`Transfer::push`].
pub struct TransferSample<'a> {
    /// Time of the sample on the reference's clock (ns).
    pub t_ns: TimeNs,
    /// `f_meas − f_expected` (m/s², body FRD).
    pub y: Vector<Body>,
    /// The expected specific force (m/s², body FRD).
    pub f: Vector<Body>,
    /// The measured angular rate (rad/s, body FRD).
    pub rate: Vector<Body>,
    /// The reference attitude with the nominal mounting.
    pub c_bn: &'a Rotation<Body, Ned>,
    /// The navigation state (for Earth and transport rate).
    pub state: &'a NavState,
    /// The increments of an integrating IMU (the sample's time is mid-interval).
    pub increment: Option<Increment>,
}

/// The final estimate with gyros, in the solver's units and body FRD.
#[derive(Clone, Debug)]
pub struct TransferEstimate {
    /// Accelerometer bias, misalignment and scale factors as in the accelerometer-only estimate.
    pub accel: AlignmentEstimate,
    /// Gyro bias (rad/s).
    pub gyro_bias: StateGroup,
    /// Lever arm (m): the given one plus the estimated correction.
    pub lever_arm: StateGroup,
    /// Time offset τ (s) with its 1-sigma and observability: the coarse one plus the refinement.
    pub time_offset: (f64, f64, bool),
    /// RMS of the attitude residual (rad).
    pub attitude_rms_rad: f64,
    /// Specific-force samples and attitude rows used.
    pub counts: (u64, u64),
    /// Batches of the sandwich.
    pub batches: u64,
    /// Per state of the joint vector, why it is or is not observable.
    pub reasons: Vec<(String, String)>,
    /// Correlation of the joint states, of the sandwich when it has enough batches, else of
    /// the white-noise covariance (NaN for states not observable).
    pub correlation: JointMatrix,
}

impl Transfer {
    /// An estimator for `opts`.
    pub fn new(opts: TransferOptions) -> Self {
        Self {
            opts,
            matcher: AttitudeMatcher::new(opts.window_s, EPOCH_S, MAX_MISMATCH_RAD),
            accumulator: TransferAccumulator::default(),
            batch: TransferAccumulator::default(),
            batches: Vec::new(),
            running: None,
            held: VecDeque::with_capacity(2 * HALF_SPAN + 1),
            previous: None,
            last_increment: None,
            started: false,
            t0_ns: None,
            mismatches: (0, 0.0),
        }
    }

    /// One compensated sample.
    pub fn push(&mut self, s: &TransferSample<'_>, ell: &Ellipsoid) {
        // Seconds from the first sample: absolute epochs in f64 would lose 0.2 µs.
        let t0 = *self.t0_ns.get_or_insert(s.t_ns);
        let t_s = s.t_ns.saturating_sub(t0) as f64 * 1e-9;
        self.push_attitude(s, t_s, ell);
        self.held.push_back(Held {
            t_s,
            y: s.y,
            f: s.f,
            rate: s.rate,
        });
        if self.held.len() == 2 * HALF_SPAN + 1 {
            if !self.started {
                // The first samples are fitted over what there is after them.
                self.started = true;
                for c in 0..HALF_SPAN {
                    self.push_accel(c);
                }
            }
            self.push_accel(HALF_SPAN);
            self.held.pop_front();
        }
    }

    fn push_attitude(&mut self, s: &TransferSample<'_>, t_s: f64, ell: &Ellipsoid) {
        let now = Previous {
            t_s,
            rate: s.rate,
            c_bn: *s.c_bn,
            omega_in: earth_rate_ned(ell, s.state.lat_rad) + transport_rate_ned(ell, s.state),
            increment: s.increment.map(|i| (i.delta_theta, i.interval_s)),
        };
        let previous = self.previous.replace(now);
        let dt = previous.map_or(0.0, |p| t_s - p.t_s);
        let Some(p) = previous.filter(|_| dt > 0.0 && dt <= MAX_STEP_S) else {
            self.matcher.restart();
            self.last_increment = None;
            return;
        };
        let step = match p.increment {
            // An increment's sample sits mid-interval: its step ends halfway to the next one,
            // and the angle increments get the two-sample coning correction.
            Some((delta_theta, interval_s)) => AttitudeStep {
                dt_s: interval_s,
                increment_rad: match self.last_increment.replace(delta_theta) {
                    Some(before) => coning_increment(&before, &delta_theta),
                    None => delta_theta,
                },
                rate_radps: p.rate,
                omega_in_radps: p.omega_in,
                reference: halfway(&p.c_bn, &now.c_bn),
            },
            None => AttitudeStep {
                dt_s: dt,
                increment_rad: rate_increment(&p.rate, &now.rate, dt),
                rate_radps: now.rate,
                omega_in_radps: now.omega_in,
                reference: now.c_bn,
            },
        };
        match self.matcher.push(&step, &self.feedback()) {
            MatchOutcome::Started | MatchOutcome::Integrating => {}
            MatchOutcome::Mismatch(angle) => {
                self.mismatches.0 += 1;
                self.mismatches.1 = self.mismatches.1.max(angle);
            }
            MatchOutcome::Row { row, window_end } => {
                self.batch.push_attitude(&row);
                if window_end {
                    self.end_batch();
                }
            }
        }
    }

    /// The specific-force rows of held sample `centre`, with the angular acceleration and the
    /// rate of the expected specific force from a cubic least-squares fit over the held samples
    /// (Savitzky–Golay: no bias from the curvature of a swing, unlike a straight-line slope).
    fn push_accel(&mut self, centre: usize) {
        let c = self.held[centre];
        let mut m = [0.0; 3];
        let (mut w1, mut w3) = (Vector::<Body>::zeros(), Vector::<Body>::zeros());
        let (mut f1, mut f3) = (Vector::<Body>::zeros(), Vector::<Body>::zeros());
        for h in &self.held {
            let d = h.t_s - c.t_s;
            let (d2, d3) = (d * d, d * d * d);
            m[0] += d2;
            m[1] += d2 * d2;
            m[2] += d3 * d3;
            w1 += (h.rate - c.rate) * d;
            w3 += (h.rate - c.rate) * d3;
            f1 += (h.f - c.f) * d;
            f3 += (h.f - c.f) * d3;
        }
        let det = m[0] * m[2] - m[1] * m[1];
        let slope = |s1: Vector<Body>, s3: Vector<Body>| {
            if det > 0.0 {
                (s1 * m[2] - s3 * m[1]) * (1.0 / det)
            } else if m[0] > 0.0 {
                s1 * (1.0 / m[0])
            } else {
                Vector::zeros()
            }
        };
        let l = lever_arm_matrix(&c.rate, &slope(w1, w3));
        let rows = AccelRows::new(&c.y, &c.f, &slope(f1, f3), &l, &self.opts.lever_arm_m);
        self.batch.push_accel(&rows);
    }

    /// Closes the current batch (an attitude window): its sums join the total and the list of
    /// batches, whose neighbours merge pairwise when the list is full.
    fn end_batch(&mut self) {
        self.accumulator.merge(&self.batch);
        self.batches.push(std::mem::take(&mut self.batch));
        if self.batches.len() == MAX_BATCHES {
            let merged = self
                .batches
                .chunks(2)
                .map(|pair| {
                    let mut a = pair[0];
                    pair.iter().skip(1).for_each(|b| a.merge(b));
                    a
                })
                .collect();
            self.batches = merged;
        }
    }

    /// The total sums with the open batch.
    fn total(&self) -> TransferAccumulator {
        let mut t = self.accumulator;
        t.merge(&self.batch);
        t
    }

    /// The running estimate's μ̂ and b̂_g, about which the next window is linearised.
    fn feedback(&self) -> Feedback {
        self.running.map_or_else(Feedback::default, |s| Feedback {
            gyro_bias: group(&s.x, JointState::GyroBias),
            misalignment: group(&s.x, JointState::Misalignment),
        })
    }

    /// Solves what was pushed; the solution becomes the running one.
    pub fn update(&mut self) -> TransferEstimate {
        let sol = self.total().solve(&self.opts.selection);
        self.running = Some(sol);
        self.estimate(&sol)
    }

    /// The final estimate from everything pushed, solved within the bounds (the unbounded
    /// solution when the bounded solve fails, with why); the bounds active per state.
    pub fn finish(
        &mut self,
    ) -> (
        TransferEstimate,
        [Option<bool>; JOINT_STATES],
        Option<String>,
    ) {
        // The last samples (all of them in a log too short to fill the span) are fitted over
        // what there is before them.
        let first = if self.started { HALF_SPAN } else { 0 };
        for c in first..self.held.len() {
            self.push_accel(c);
        }
        self.held.clear();
        self.end_batch();
        match self
            .accumulator
            .solve_bounded(&self.opts.selection, &self.opts.limits)
        {
            Ok((sol, active)) => (self.estimate(&sol), active, None),
            Err(e) => {
                let sol = self.accumulator.solve(&self.opts.selection);
                (
                    self.estimate(&sol),
                    [None; JOINT_STATES],
                    Some(e.to_string()),
                )
            }
        }
    }

    /// The estimate of `sol` with each 1-sigma the larger of the white-noise one and the batch
    /// sandwich at `sol` (theory §12.5).
    fn estimate(&self, sol: &TransferSolution) -> TransferEstimate {
        let mut sandwich = Sandwich::<JOINT_STATES>::default();
        for b in self
            .batches
            .iter()
            .chain([&self.batch])
            .filter(|b| b.counts() != (0, 0))
        {
            sandwich.push(&b.score(sol), 1.0);
            sandwich.end_batch();
        }
        let trusted = sandwich.batches() >= MIN_BATCHES;
        let robust = trusted.then(|| sandwich.sigma(&sol.covariance_unit));
        let c = lsq::correlation(&if trusted {
            sandwich.covariance(&sol.covariance_unit)
        } else {
            sol.covariance_unit
        });
        let obs = &sol.observable;
        let correlation = JointMatrix::from_fn(|i, j| {
            if obs[i] && obs[j] {
                c[(i, j)]
            } else {
                f64::NAN
            }
        });
        let sigma: [f64; JOINT_STATES] = core::array::from_fn(|i| match robust {
            Some(r) if sol.sigma[i].is_finite() => sol.sigma[i].max(r[i]),
            _ => sol.sigma[i],
        });
        let g = |state: JointState, offset: [f64; 3]| StateGroup {
            value: core::array::from_fn(|a| sol.x[state.index(a)] + offset[a]),
            sigma: core::array::from_fn(|a| sigma[state.index(a)]),
            observable: core::array::from_fn(|a| sol.observable[state.index(a)]),
        };
        let (n_accel, n_attitude) = self.total().counts();
        let tau = JointState::TimeOffset.index(0);
        let r0 = self.opts.lever_arm_m;
        TransferEstimate {
            accel: AlignmentEstimate {
                bias: g(JointState::AccelBias, [0.0; 3]),
                misalignment: g(JointState::Misalignment, [0.0; 3]),
                scale_factor: g(JointState::ScaleFactor, [0.0; 3]),
                residual_rms_mps2: [sol.residual_rms.0; 3],
                count: n_accel,
            },
            gyro_bias: g(JointState::GyroBias, [0.0; 3]),
            lever_arm: g(JointState::LeverArm, [r0.x, r0.y, r0.z]),
            time_offset: (
                self.opts.coarse_time_offset_s + sol.x[tau],
                sigma[tau],
                sol.observable[tau],
            ),
            attitude_rms_rad: sol.residual_rms.1,
            counts: (n_accel, n_attitude),
            batches: sandwich.batches(),
            reasons: reasons(
                sol,
                self.total().observable_alone(&self.opts.selection),
                &self.opts.selection,
            ),
            correlation,
        }
    }
}

fn group(x: &accalign_core::transfer::JointVector, g: JointState) -> Vector3<f64> {
    Vector3::new(x[g.index(0)], x[g.index(1)], x[g.index(2)])
}

const AXES: [&str; 3] = ["forward (x)", "right (y)", "down (z)"];

/// Why each estimated state is or is not observable, in words (theory §12.5).
fn reasons(
    sol: &TransferSolution,
    alone: ([bool; JOINT_STATES], [bool; JOINT_STATES]),
    sel: &TransferSelection,
) -> Vec<(String, String)> {
    let mask = sel.mask();
    let mut out = Vec::new();
    let groups = [
        ("bias", JointState::AccelBias),
        ("misalignment", JointState::Misalignment),
        ("scale_factor", JointState::ScaleFactor),
        ("gyro_bias", JointState::GyroBias),
        ("lever_arm", JointState::LeverArm),
    ];
    for (name, state) in groups {
        for (a, axis) in AXES.iter().enumerate() {
            let i = state.index(a);
            if mask[i] {
                let why = reason((sol.observable[i], alone.0[i], alone.1[i]), state, axis);
                out.push((format!("{name}_{}", ["x", "y", "z"][a]), why));
            }
        }
    }
    let tau = JointState::TimeOffset.index(0);
    if mask[tau] {
        let why = if sol.observable[tau] {
            "from attitude matching: the angular rate changes".to_owned()
        } else {
            "not observable: the angular rate barely changes; the coarse offset is kept".to_owned()
        };
        out.push(("time_offset".into(), why));
    }
    out
}

/// The reason for a state observable `(jointly, from specific force alone, from attitude
/// alone)`.
fn reason((joint, sf, att): (bool, bool, bool), state: JointState, axis: &str) -> String {
    match (state, joint, sf, att) {
        (JointState::Misalignment, true, true, true) => {
            "attitude matching and specific force".into()
        }
        (JointState::Misalignment, true, true, false) => {
            format!("rotation only about the {axis} axis: μ about it from specific force alone")
        }
        (JointState::Misalignment, true, false, true) => {
            "attitude matching alone (specific force does not separate it from the bias)".into()
        }
        (JointState::Misalignment, true, false, false) => {
            "attitude matching and specific force together (neither alone)".into()
        }
        (JointState::GyroBias, true, _, _) => "attitude matching over the windows".into(),
        (JointState::LeverArm, true, _, _) => "angular rates and accelerations of the body".into(),
        (JointState::LeverArm, false, _, _) => {
            "not observable: too little rotation; held at the given lever arm".into()
        }
        (_, true, _, _) => "specific force".into(),
        (_, false, _, _) => {
            format!("not observable from this log (about the {axis} axis); held at 0")
        }
    }
}

/// The coarse time offset of the IMU stamps against the reference attitude (theory §12.3):
/// the IMU's `|ω|` against the reference's `|ω_nb|`, cross-correlated over `±max_s`.
#[derive(Clone, Debug)]
pub struct CoarseOffset {
    correlator: LagCorrelator<CELLS>,
    previous: Option<(TimeNs, Rotation<Body, Ned>)>,
    /// IMU samples with a non-zero angular rate, and all IMU samples seen.
    pub rates: (u64, u64),
}

const CELLS: usize = 1024;

impl CoarseOffset {
    /// A search over `±max_s` seconds (> 0).
    pub fn new(max_s: f64) -> Option<Self> {
        let cell_s = (max_s / 250.0).max(0.01);
        Some(Self {
            correlator: LagCorrelator::new(cell_s, max_s)?,
            previous: None,
            rates: (0, 0),
        })
    }

    /// An IMU sample at `t` with its measured rate (rad/s).
    pub fn imu(&mut self, t: TimeNs, rate: &Vector<Body>) {
        self.rates.1 += 1;
        if rate.norm() > 0.0 {
            self.rates.0 += 1;
        }
        self.correlator.push(0, t as f64 * 1e-9, rate.norm());
    }

    /// A reference attitude at `t`: the rate between it and the previous one.
    pub fn attitude(&mut self, t: TimeNs, c: &Rotation<Body, Ned>) {
        if let Some((t0, c0)) = self.previous.replace((t, *c))
            && t > t0
        {
            let dt = (t - t0) as f64 * 1e-9;
            let turn = vector_from_rotation(&(c0.matrix().transpose() * c.matrix()));
            let mid = (t0 as f64 + t as f64) * 0.5e-9;
            self.correlator.push(1, mid, turn.norm() / dt);
        }
    }

    /// The result of the search: a peak with a correlation below 0.3 counts as none.
    pub fn result(&mut self) -> LagPeak {
        match self.correlator.best_lag() {
            LagPeak::Found { correlation, .. } if correlation < 0.3 => LagPeak::NoPeak,
            other => other,
        }
    }
}
