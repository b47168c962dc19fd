//! Least squares on summed normal equations, for any fixed number of states `N` (theory §9.2,
//! §9.6, §12.5): the solve restricted to what the information determines ([`Restricted`], the
//! same in any axes of the triad), and the batch ("cluster-robust") sandwich covariance for
//! residuals correlated in time. No allocation, no_std.

use nalgebra::{Const, DimMin, SMatrix, SVector, SymmetricEigen};

use crate::math::sqrt;

/// The most states [`Restricted`] handles.
pub const MAX_STATES: usize = 16;

/// Relative eigenvalue of the whitened information below which its eigenvector is an
/// unobservable direction (a canonical correlation above 1 − 1e-4 between vectors of states).
pub const OBSERVABILITY_THRESHOLD: f64 = 1e-4;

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

/// The solve restricted to what the information determines, in a form that does not depend on
/// the axes the states are given in (theory §9.6, §13): states in a group of `groups` (a
/// bias, a misalignment, a lever arm: three components of one vector) are whitened together by
/// the square root of their block of the information, not one by one, so turning the triad's
/// axes turns the unobservable directions, the solution and its covariance with them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Restricted<const N: usize> {
    /// The minimum-norm solution on the observable subspace (units of the states).
    pub x: SVector<f64, N>,
    /// The covariance per unit weight: the inverse information on every direction it
    /// determines at all (whitened eigenvalue above 1e-12 of the largest), so that a weakly
    /// determined direction held at zero in `x` keeps its uncertainty.
    pub p: SMatrix<f64, N, N>,
    /// Per state: selected, with information, and not mostly (weight > 1/4) in a direction
    /// whose whitened eigenvalue is below [`OBSERVABILITY_THRESHOLD`] times the largest.
    pub observable: [bool; N],
    /// A strictly convex problem `min ½ xᵀ h x − gᵀ x` with the same minimiser `x`: the
    /// unobservable directions and the states not selected held at zero, for a bounded solve.
    pub h: SMatrix<f64, N, N>,
    /// Its linear term.
    pub g: SVector<f64, N>,
}

type Padded = SMatrix<f64, MAX_STATES, MAX_STATES>;

/// Eigenvalues of the group blocks (each scaled to a mean diagonal of 1), and of the whitened
/// information relative to its largest, below this are null.
const NULL_EIGENVALUE: f64 = 1e-12;

impl<const N: usize> Restricted<N> {
    /// The normal equations `h x = g` of the selected states (`sel`), state `i` in group
    /// `groups[i]`.
    pub fn new(
        h: &SMatrix<f64, N, N>,
        g: &SVector<f64, N>,
        sel: &[bool; N],
        groups: &[usize; N],
    ) -> Self {
        const { assert!(N <= MAX_STATES) };
        let max_diag = (0..N)
            .filter(|&i| sel[i])
            .map(|i| h[(i, i)])
            .fold(0.0, f64::max);
        let live: [bool; N] =
            core::array::from_fn(|i| sel[i] && max_diag > 0.0 && h[(i, i)] > 1e-12 * max_diag);
        // T: one scale per group, its live diagonal to a mean of 1
        let t: [f64; N] = core::array::from_fn(|i| {
            let (sum, n) = (0..N)
                .filter(|&j| live[i] && live[j] && groups[j] == groups[i])
                .fold((0.0, 0.0), |(s, n), j| (s + h[(j, j)], n + 1.0));
            if n > 0.0 { 1.0 / sqrt(sum / n) } else { 0.0 }
        });
        let inside = |i: usize, j: usize| i < N && j < N && live[i] && live[j];
        let hp = Padded::from_fn(|i, j| if inside(i, j) { h[(i, j)] } else { 0.0 });
        let tp = Padded::from_fn(|i, j| if i == j && i < N { t[i] } else { 0.0 });
        let t_inv = Padded::from_fn(|i, j| {
            if i != j {
                0.0
            } else if i < N && t[i] > 0.0 {
                1.0 / t[i]
            } else {
                1.0
            }
        });
        // the group blocks of T H T: their inverse and direct square roots and null space
        let blocks = Padded::from_fn(|i, j| {
            if inside(i, j) && groups[i] == groups[j] {
                t[i] * h[(i, j)] * t[j]
            } else {
                0.0
            }
        });
        let (w, w_root, null) = roots(&blocks);
        let s = tp * w;
        let c = s.transpose() * hp * s;
        let eig = SymmetricEigen::new(c);
        let lmax = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
        let mut c_inv = Padded::zeros();
        let mut c_cov = Padded::zeros();
        let mut unobservable = Padded::zeros();
        let mut weight = [0.0; N];
        for (k, &l) in eig.eigenvalues.iter().enumerate() {
            let v = eig.eigenvectors.column(k);
            if lmax > 0.0 && l > NULL_EIGENVALUE * lmax {
                c_cov += v * v.transpose() / l;
            }
            if lmax > 0.0 && l >= OBSERVABILITY_THRESHOLD * lmax {
                c_inv += v * v.transpose() / l;
                continue;
            }
            unobservable += v * v.transpose();
            // the direction in the states (group-scaled units) and each state's part in it
            let d = (w + null) * v;
            let norm2 = d.norm_squared();
            if norm2 > 0.0 {
                for (i, wt) in weight.iter_mut().enumerate() {
                    *wt += d[i] * d[i] / norm2;
                }
            }
        }
        let gp =
            SVector::<f64, MAX_STATES>::from_fn(|i, _| if i < N && live[i] { g[i] } else { 0.0 });
        let p = s * c_cov * s.transpose();
        let s_inv = (w_root + null) * t_inv;
        let observable_part = Padded::identity() - unobservable;
        let h_reg = s_inv.transpose() * (c + unobservable * lmax.max(1.0)) * s_inv;
        let g_reg = s_inv.transpose() * observable_part * s.transpose() * gp;
        let x = s * c_inv * s.transpose() * gp;
        Self {
            x: SVector::from_fn(|i, _| x[i]),
            p: SMatrix::from_fn(|i, j| p[(i, j)]),
            observable: core::array::from_fn(|i| live[i] && weight[i] <= 0.25),
            h: SMatrix::from_fn(|i, j| h_reg[(i, j)]),
            g: SVector::from_fn(|i, _| g_reg[i]),
        }
    }
}

/// `(B^-1/2, B^1/2, null projector)` of the symmetric positive semi-definite `b`, its
/// eigenvalues below [`NULL_EIGENVALUE`] taken as zero.
fn roots(b: &Padded) -> (Padded, Padded, Padded) {
    let eig = SymmetricEigen::new(*b);
    let (mut inv, mut root, mut null) = (Padded::zeros(), Padded::zeros(), Padded::zeros());
    for (k, &l) in eig.eigenvalues.iter().enumerate() {
        let v = eig.eigenvectors.column(k);
        let vv = v * v.transpose();
        if l > NULL_EIGENVALUE {
            inv += vv / sqrt(l);
            root += vv * sqrt(l);
        } else {
            null += vv;
        }
    }
    (inv, root, null)
}
