//! Least squares on summed normal equations, for any fixed number of states `N` (theory §9.2,
//! §12.5): which states the information determines, the solve restricted to them, and the
//! batch ("cluster-robust") sandwich covariance for residuals correlated in time. No
//! allocation, no_std.

use nalgebra::{Const, DimMin, SMatrix, SVector, SymmetricEigen};

use crate::math::sqrt;

/// The most states [`observable`] handles.
pub const MAX_STATES: usize = 16;

/// Relative eigenvalue of the correlation-scaled information below which the states in its
/// eigenvector are called unobservable (|correlation| above 1 − 1e-4 between states).
pub const OBSERVABILITY_THRESHOLD: f64 = 1e-4;

/// Which of the selected states (`sel`) the information matrix `h` determines. A state is
/// unobservable when its column is (numerically) zero, or when it takes part (weight > 1/4) in
/// an eigenvector of the correlation-scaled information whose eigenvalue is below
/// [`OBSERVABILITY_THRESHOLD`] times the largest — e.g. a yaw misalignment without horizontal
/// specific force, or a horizontal bias against a tilt when the attitude never changes.
pub fn observable<const N: usize>(h: &SMatrix<f64, N, N>, sel: &[bool; N]) -> [bool; N] {
    const { assert!(N <= MAX_STATES) };
    let max_diag = (0..N).map(|i| h[(i, i)]).fold(0.0, f64::max);
    let mut obs: [bool; N] =
        core::array::from_fn(|i| sel[i] && h[(i, i)] > 1e-12 * max_diag && max_diag > 0.0);
    // The correlation matrix of the candidates, padded to the largest size with an identity
    // block (eigenvalue 1, eigenvectors outside the states).
    let scale: [f64; N] =
        core::array::from_fn(|i| if obs[i] { 1.0 / sqrt(h[(i, i)]) } else { 0.0 });
    let corr =
        SMatrix::<f64, MAX_STATES, MAX_STATES>::from_fn(|i, j| match (i < N && j < N, i == j) {
            (true, _) => h[(i, j)] * scale[i] * scale[j],
            (false, true) => 1.0,
            (false, false) => 0.0,
        });
    let eig = SymmetricEigen::new(corr);
    let lmax = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
    for (k, &l) in eig.eigenvalues.iter().enumerate() {
        if l >= OBSERVABILITY_THRESHOLD * lmax {
            continue;
        }
        for (i, o) in obs.iter_mut().enumerate() {
            let v = eig.eigenvectors[(i, k)];
            if v * v > 0.25 {
                *o = false;
            }
        }
    }
    obs
}

/// `h` and `g` with the rows and columns of the states not in `keep` zeroed.
pub fn restrict<const N: usize>(
    h: &SMatrix<f64, N, N>,
    g: &SVector<f64, N>,
    keep: &[bool; N],
) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
    let h = SMatrix::from_fn(|i, j| if keep[i] && keep[j] { h[(i, j)] } else { 0.0 });
    let g = SVector::from_fn(|i, _| if keep[i] { g[i] } else { 0.0 });
    (h, g)
}

/// Inverse on the subspace of non-zero rows (zero rows and columns stay zero); zero when that
/// block is singular.
pub fn pseudo_inverse<const N: usize>(h: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N>
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    let keep: [bool; N] = core::array::from_fn(|i| h[(i, i)] > 0.0);
    let padded = SMatrix::<f64, N, N>::from_fn(|i, j| match (keep[i], i == j) {
        (true, _) => h[(i, j)],
        (false, true) => 1.0,
        (false, false) => 0.0,
    });
    let inv = padded.try_inverse().unwrap_or_else(SMatrix::zeros);
    SMatrix::from_fn(|i, j| if keep[i] && keep[j] { inv[(i, j)] } else { 0.0 })
}

/// The batch sandwich `Cov(x̂) = H⁻¹ G H⁻¹`: the score `g_b = Σ_{i∈b} Jᵢᵀ wᵢ rᵢ` of each batch
/// of consecutive rows is summed into `G = Σ_b g_b g_bᵀ`. With independent residuals it equals
/// the usual `σ² H⁻¹`; with correlated ones it counts each batch, not each row, as
/// independent. Batches must be much longer than the correlation time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sandwich<const N: usize> {
    score: SVector<f64, N>,
    meat: SMatrix<f64, N, N>,
    batches: u64,
}

impl<const N: usize> Default for Sandwich<N> {
    fn default() -> Self {
        Self {
            score: SVector::zeros(),
            meat: SMatrix::zeros(),
            batches: 0,
        }
    }
}

impl<const N: usize> Sandwich<N> {
    /// Adds the score `j · r` of one row (`j` the row's Jacobian times its weight, `r` its
    /// residual under the reference estimate).
    pub fn push(&mut self, j: &SVector<f64, N>, r: f64) {
        self.score += j * r;
    }

    /// Closes the current batch.
    pub fn end_batch(&mut self) {
        self.meat += self.score * self.score.transpose();
        self.score = SVector::zeros();
        self.batches += 1;
    }

    /// Number of closed batches.
    pub fn batches(&self) -> u64 {
        self.batches
    }

    /// The 1-sigma of each state from `p meat p`, `p` the (pseudo-)inverse information of the
    /// observable states (m/s², rad … in the states' units).
    pub fn sigma(&self, p: &SMatrix<f64, N, N>) -> [f64; N] {
        let cov = self.covariance(p);
        core::array::from_fn(|i| sqrt(cov[(i, i)].max(0.0)))
    }

    /// The covariance `p meat p` (the states' units squared).
    pub fn covariance(&self, p: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        p * self.meat * p
    }
}

/// The correlation matrix of the covariance `cov`: `cov_ij / sqrt(cov_ii cov_jj)`, NaN in the
/// rows and columns of states whose variance is not positive (not estimated, not observable).
pub fn correlation<const N: usize>(cov: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    SMatrix::from_fn(|i, j| {
        let (a, b) = (cov[(i, i)], cov[(j, j)]);
        if a > 0.0 && b > 0.0 {
            (cov[(i, j)] / sqrt(a * b)).clamp(-1.0, 1.0)
        } else {
            f64::NAN
        }
    })
}
