//! The estimate of one installation from many logs (theory §14): each log's bias and
//! misalignment with their covariance become information, summed in the order given (so the
//! same logs in the same order give the same bits), and every log is tested against the
//! others. No allocation, no_std: a log's contribution is 6 + 36 numbers.
//!
//! The states are the accelerometer bias `b` (m/s², three axes) and misalignment `μ` (rad,
//! three axes) in that order, as in [`crate::alignment::AlignmentEstimate::states`]. With a
//! bias per log (biases change between power cycles) only `μ` is shared: each log's marginal
//! covariance of `μ` (its `μ` block, the bias marginalised out) gives the information. That is
//! the same as solving the logs' normal equations together with one bias per log.

use nalgebra::{SMatrix, SVector};

use crate::lsq::pseudo_inverse;
use crate::math::sqrt;

/// Number of states of a log's contribution: bias ×3, misalignment ×3.
pub const FUSED_STATES: usize = 6;

type Matrix = SMatrix<f64, FUSED_STATES, FUSED_STATES>;
type Vector = SVector<f64, FUSED_STATES>;

/// The 99 % quantiles of the χ² distribution with 1 to 6 degrees of freedom.
pub const CHI2_99: [f64; FUSED_STATES] = [
    6.634_897, 9.210_340, 11.344_867, 13.276_704, 15.086_272, 16.811_894,
];

/// One log's estimate as information on the shared states.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contribution {
    x: Vector,
    cov: Matrix,
    info: Matrix,
}

impl Contribution {
    /// A log's estimate `x` (bias m/s², misalignment rad), its 1-sigma (NaN where not
    /// observable) and correlation matrix (NaN where undefined). With `shared_bias` false only
    /// the misalignment is shared. States without a finite, positive 1-sigma carry no
    /// information.
    pub fn new(
        x: [f64; FUSED_STATES],
        sigma: [f64; FUSED_STATES],
        correlation: [[f64; FUSED_STATES]; FUSED_STATES],
        shared_bias: bool,
    ) -> Self {
        let keep = |i: usize| (shared_bias || i >= 3) && sigma[i].is_finite() && sigma[i] > 0.0;
        let cov = Matrix::from_fn(|i, j| {
            let r = if i == j { 1.0 } else { correlation[i][j] };
            if keep(i) && keep(j) && r.is_finite() {
                r * sigma[i] * sigma[j]
            } else {
                0.0
            }
        });
        let x = Vector::from_fn(|i, _| {
            if keep(i) && x[i].is_finite() {
                x[i]
            } else {
                0.0
            }
        });
        Self {
            x,
            cov,
            info: pseudo_inverse(&cov),
        }
    }

    /// Whether state `i` carries information.
    pub fn observable(&self, i: usize) -> bool {
        self.cov[(i, i)] > 0.0
    }
}

/// The sum of the logs' information.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fusion {
    info: Matrix,
    rhs: Vector,
    logs: u32,
}

impl Default for Fusion {
    fn default() -> Self {
        Self {
            info: Matrix::zeros(),
            rhs: Vector::zeros(),
            logs: 0,
        }
    }
}

/// The fused estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fused {
    /// The states (bias m/s², misalignment rad); NaN where no log observes them.
    pub x: [f64; FUSED_STATES],
    /// Their 1-sigma; NaN where no log observes them.
    pub sigma: [f64; FUSED_STATES],
    /// Logs summed.
    pub logs: u32,
}

/// One log against the fused estimate of all the others.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Consistency {
    /// `d = x_log − x_others` over the states both observe (zero elsewhere).
    pub deviation: [f64; FUSED_STATES],
    /// `dᵀ (P_log + P_others)⁻¹ d`.
    pub chi2: f64,
    /// States compared.
    pub dof: usize,
    /// `chi2` beyond the 99 % quantile of χ² with `dof` degrees of freedom.
    pub flagged: bool,
}

impl Consistency {
    /// The angle of the misalignment deviation (rad): the norm of its three components.
    pub fn misalignment_angle_rad(&self) -> f64 {
        let d = &self.deviation[3..];
        sqrt(d.iter().map(|v| v * v).sum())
    }
}

impl Fusion {
    /// Adds one log.
    pub fn add(&mut self, c: &Contribution) {
        self.info += c.info;
        self.rhs += c.info * c.x;
        self.logs += 1;
    }

    /// Logs added.
    pub fn logs(&self) -> u32 {
        self.logs
    }

    /// The estimate of everything added: `x = (Σ Iᵢ)⁻¹ Σ Iᵢ xᵢ`, covariance `(Σ Iᵢ)⁻¹`.
    pub fn estimate(&self) -> Fused {
        let (x, p) = solve(&self.info, &self.rhs, &self.info);
        let seen = |i: usize| p[(i, i)] > 0.0;
        Fused {
            x: core::array::from_fn(|i| if seen(i) { x[i] } else { f64::NAN }),
            sigma: core::array::from_fn(|i| if seen(i) { sqrt(p[(i, i)]) } else { f64::NAN }),
            logs: self.logs,
        }
    }

    /// The log `c` (one of those added) against the fused estimate of the others: its
    /// deviation, χ² with the covariance of both and the 99 % test. With no other log
    /// observing a state, that state is not compared.
    pub fn consistency(&self, c: &Contribution) -> Consistency {
        let (others, p_others) = solve(
            &(self.info - c.info),
            &(self.rhs - c.info * c.x),
            &self.info,
        );
        let both = |i: usize| c.observable(i) && p_others[(i, i)] > 0.0;
        let d = Vector::from_fn(|i, _| if both(i) { c.x[i] - others[i] } else { 0.0 });
        let cov = Matrix::from_fn(|i, j| {
            if both(i) && both(j) {
                c.cov[(i, j)] + p_others[(i, j)]
            } else {
                0.0
            }
        });
        let chi2 = (d.transpose() * pseudo_inverse(&cov) * d)[(0, 0)].max(0.0);
        let dof = (0..FUSED_STATES).filter(|&i| both(i)).count();
        Consistency {
            deviation: core::array::from_fn(|i| d[i]),
            chi2,
            dof,
            flagged: dof > 0 && chi2 > CHI2_99[dof - 1],
        }
    }
}

/// The solution and covariance of the information `h x = g` on the states it determines
/// (zero elsewhere): those whose information is more than 1e-9 of the `total`'s, so that a
/// difference `Σ − Iᵢ` that cancels to rounding is dropped.
fn solve(h: &Matrix, g: &Vector, total: &Matrix) -> (Vector, Matrix) {
    let keep = |i: usize| h[(i, i)] > 1e-9 * total[(i, i)] && h[(i, i)] > 0.0;
    let h = Matrix::from_fn(|i, j| if keep(i) && keep(j) { h[(i, j)] } else { 0.0 });
    let p = pseudo_inverse(&h);
    (p * g, p)
}
