//! The estimate of the triad's errors over a replay, with one owner (theory §9): the streaming
//! normal equations of bias, misalignment and scale factors, the running estimate, the batch
//! scores of the robust 1-sigma, the final bounded solve and the observability.

use accalign_core::alignment::{
    AlignmentAccumulator, AlignmentBounds, AlignmentEstimate, BatchScores, STATES, StateSelection,
};
use accalign_core::frames::{Body, Vector};
use accalign_core::fusion::FUSED_STATES;
use nalgebra::SMatrix;

use accalign_core::transfer::JOINT_STATES;

use super::method::Choice;
use super::nav::TimeNs;
use super::transfer::TransferEstimate;

/// The shortest batch of the sandwich 1-sigma (ns).
const MIN_BATCH_NS: u64 = 5_000_000_000;

/// The final estimate of a replay.
#[derive(Clone, Debug)]
pub struct FinalEstimate {
    /// The bounded estimate (the unconstrained one when the bounded solve failed), each 1-sigma
    /// the larger of the white-noise one and the batch sandwich; observability per state.
    pub estimate: AlignmentEstimate,
    /// Per state: `Some(true)` at its upper bound, `Some(false)` at its lower one (body FRD).
    pub active: [Option<bool>; STATES],
    /// Why the bounded solve failed, when it did.
    pub solve_failure: Option<String>,
    /// Batches of the sandwich 1-sigma (below 5 only the white-noise one counts).
    pub sigma_batches: u64,
    /// The method and why it was chosen.
    pub method: Choice,
    /// The states only the gyros give, when they were used (theory §12).
    pub gyros: Option<GyroStates>,
    /// Correlation of bias and misalignment (b ×3, μ ×3, body FRD; NaN for a state not
    /// observable), of the covariance the 1-sigma come from (theory §9.8, §14).
    pub correlation: Correlation,
}

/// The correlation matrix of bias and misalignment, [`FUSED_STATES`] square.
pub type Correlation = [[f64; FUSED_STATES]; FUSED_STATES];

/// The bias-and-misalignment block of a correlation matrix in the solvers' order (both start
/// with b, μ).
fn fused_block<const N: usize>(c: &SMatrix<f64, N, N>) -> Correlation {
    core::array::from_fn(|i| core::array::from_fn(|j| c[(i, j)]))
}

/// The states of the estimate with gyros beyond the accelerometer's (theory §12.5).
#[derive(Clone, Debug)]
pub struct GyroStates {
    /// Gyro bias, lever arm, time offset, residual and reasons.
    pub estimate: TransferEstimate,
    /// Attitude windows dropped because the reference and the gyro disagreed, and the largest
    /// disagreement (rad).
    pub mismatches: (u64, f64),
}

impl FinalEstimate {
    /// The final estimate with gyros, `active` the bounds at which each joint state sits (the
    /// accelerometer's bounds; the gyro states have none).
    pub fn with_gyros(
        (estimate, active, solve_failure): (
            TransferEstimate,
            [Option<bool>; JOINT_STATES],
            Option<String>,
        ),
        mismatches: (u64, f64),
        method: Choice,
    ) -> Self {
        Self {
            correlation: fused_block(&estimate.correlation),
            estimate: estimate.accel,
            active: core::array::from_fn(|i| active[i]),
            solve_failure,
            sigma_batches: estimate.batches,
            method,
            gyros: Some(GyroStates {
                estimate,
                mismatches,
            }),
        }
    }
}

/// Accumulates the compensated samples of a replay and solves for the triad's errors.
#[derive(Clone, Debug)]
pub struct Estimator {
    states: StateSelection,
    bounds: AlignmentBounds,
    batch_ns: u64,
    accumulator: AlignmentAccumulator,
    scores: BatchScores,
    /// The latest running estimate: the reference of the batch scores.
    running: Option<AlignmentEstimate>,
    next_batch_ns: Option<TimeNs>,
}

impl Estimator {
    /// An estimator of `states` within `bounds`. Batches are five smoothing windows long
    /// (`half_window_ns` is half of one), at least 5 s: much longer than the correlation the
    /// differentiator gives the navigation-derived acceleration.
    pub fn new(states: StateSelection, bounds: AlignmentBounds, half_window_ns: u64) -> Self {
        Self {
            states,
            bounds,
            batch_ns: (10 * half_window_ns).max(MIN_BATCH_NS),
            accumulator: AlignmentAccumulator::default(),
            scores: BatchScores::default(),
            running: None,
            next_batch_ns: None,
        }
    }

    /// One compensated sample at `t`: the residual `y = f_meas − f_expected` and the expected
    /// specific force `f` (m/s², body FRD).
    pub fn push(&mut self, t: TimeNs, y: &Vector<Body>, f: &Vector<Body>) {
        self.accumulator.push(y, f);
        let Some(est) = &self.running else { return };
        self.scores.push(est, y, f);
        let next = *self
            .next_batch_ns
            .get_or_insert(t.saturating_add(self.batch_ns));
        if t >= next {
            self.scores.end_batch();
            self.next_batch_ns = Some(t.saturating_add(self.batch_ns));
        }
    }

    /// The unconstrained estimate of everything pushed so far, with robust 1-sigma.
    pub fn estimate(&self) -> AlignmentEstimate {
        let est = self.accumulator.solve_unconstrained(&self.states);
        self.with_robust_sigma(est)
    }

    /// [`Self::estimate`], which from now on is the reference of the batch scores.
    pub fn update(&mut self) -> AlignmentEstimate {
        let est = self.estimate();
        self.running = Some(est);
        est
    }

    /// The bounded solve of everything pushed (clarabel), falling back to the unconstrained
    /// estimate when it fails; `method` says why this estimate was made.
    pub fn finish(&self, method: Choice) -> FinalEstimate {
        let (estimate, active, solve_failure) =
            match self.accumulator.solve_bounded(&self.states, &self.bounds) {
                Ok(b) => (self.with_robust_sigma(b.estimate), b.active, None),
                Err(e) => (self.estimate(), [None; STATES], Some(e.to_string())),
            };
        let correlation = fused_block(&self.scores.correlation(
            &self.accumulator,
            &estimate,
            &self.states,
        ));
        FinalEstimate {
            correlation,
            estimate,
            active,
            solve_failure,
            sigma_batches: self.scores.batches(),
            method,
            gyros: None,
        }
    }

    /// `est` with each 1-sigma the larger of the white-noise one and the batch sandwich (which
    /// allows for residuals correlated in time, e.g. by the smoothing differentiator).
    fn with_robust_sigma(&self, mut est: AlignmentEstimate) -> AlignmentEstimate {
        let robust = self.scores.sigma(&self.accumulator, &est, &self.states);
        for (k, g) in est.groups_mut().into_iter().enumerate() {
            for (s, rb) in g.sigma.iter_mut().zip(&robust[3 * k..3 * k + 3]) {
                *s = s.max(*rb);
            }
        }
        est
    }
}
