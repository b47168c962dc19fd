//! Least squares on summed normal equations, for any fixed number of states `N` (theory §9.2,
//! §9.6, §12.5): the solve restricted to what the information determines ([`Restricted`], the
//! same in any axes of the triad), and the batch ("cluster-robust") sandwich covariance for
//! residuals correlated in time. No allocation, no_std.

use nalgebra::allocator::Allocator;
use nalgebra::{
    Const, DefaultAllocator, DimMin, DimName, Matrix3, OMatrix, SMatrix, SVector, SymmetricEigen,
};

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
        let tht = Padded::from_fn(|i, j| {
            if inside(i, j) {
                t[i] * h[(i, j)] * t[j]
            } else {
                0.0
            }
        });
        let (w, w_root, null) = group_roots(&tht, &live, groups);
        let s = tp * w;
        let c = s.transpose() * hp * s;
        let eig = SymmetricEigen::new(c);
        let lmax = eig.eigenvalues.iter().copied().fold(0.0, f64::max);
        let determined = |l: f64| lmax > 0.0 && l > NULL_EIGENVALUE * lmax;
        let is_unobservable = |l: f64| !(lmax > 0.0 && l >= OBSERVABILITY_THRESHOLD * lmax);
        let c_cov = spectral(&eig, |l| if determined(l) { 1.0 / l } else { 0.0 });
        let c_inv = spectral(&eig, |l| if is_unobservable(l) { 0.0 } else { 1.0 / l });
        let unobservable = spectral(&eig, |l| if is_unobservable(l) { 1.0 } else { 0.0 });
        // each unobservable direction in the states (group-scaled units), and each state's
        // part in it
        let directions = w + null;
        let mut weight = [0.0; N];
        for (k, _) in eig
            .eigenvalues
            .iter()
            .enumerate()
            .filter(|(_, l)| is_unobservable(**l))
        {
            let d = directions * eig.eigenvectors.column(k);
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
        let h_reg = s_inv.transpose() * (c + unobservable * lmax.max(1.0)) * s_inv;
        let sg = s.transpose() * gp;
        let g_reg = s_inv.transpose() * (sg - unobservable * sg);
        let x = s * (c_inv * sg);
        Self {
            // exactly +0 for the states that are not live (a row of zeros times the rest
            // can sum to −0)
            x: SVector::from_fn(|i, _| if live[i] { x[i] } else { 0.0 }),
            p: SMatrix::from_fn(|i, j| p[(i, j)]),
            observable: core::array::from_fn(|i| live[i] && weight[i] <= 0.25),
            h: SMatrix::from_fn(|i, j| h_reg[(i, j)]),
            g: SVector::from_fn(|i, _| g_reg[i]),
        }
    }
}

/// `(B^-1/2, B^1/2, null projector)` of the block-diagonal part `B` of `a` whose blocks are the
/// live states of each group (`groups[i]` for state `i`; states that are not live are null):
/// each block decomposed on its own, its eigenvalues below [`NULL_EIGENVALUE`] taken as zero.
fn group_roots<const N: usize>(
    a: &Padded,
    live: &[bool; N],
    groups: &[usize; N],
) -> (Padded, Padded, Padded) {
    let mut roots = (Padded::zeros(), Padded::zeros(), Padded::identity());
    for first in 0..N {
        let is_first = live[first] && (0..first).all(|j| !(live[j] && groups[j] == groups[first]));
        if !is_first {
            continue;
        }
        let mut members = [0usize; MAX_STATES];
        let mut k = 0;
        for i in (first..N).filter(|&i| live[i] && groups[i] == groups[first]) {
            members[k] = i;
            k += 1;
        }
        let members = &members[..k];
        let entry = |i: usize, j: usize| match (members.get(i), members.get(j)) {
            (Some(&m), Some(&n)) => a[(m, n)],
            _ => 0.0,
        };
        // a block padded with zeros gains null directions orthogonal to every member, which
        // leave the roots and the null projector on the members unchanged
        if k <= 3 {
            block_roots(
                &SymmetricEigen::new(Matrix3::from_fn(entry)),
                members,
                &mut roots,
            );
        } else {
            block_roots(
                &SymmetricEigen::new(Padded::from_fn(entry)),
                members,
                &mut roots,
            );
        }
    }
    roots
}

/// Writes the roots and null projector of one block, from its eigendecomposition `eig`, into
/// `roots` at the states `members` (the block's first rows).
fn block_roots<D: DimName>(
    eig: &SymmetricEigen<f64, D>,
    members: &[usize],
    roots: &mut (Padded, Padded, Padded),
) where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    let positive = |l: f64| l > NULL_EIGENVALUE;
    let inv = spectral(eig, |l| if positive(l) { 1.0 / sqrt(l) } else { 0.0 });
    let root = spectral(eig, |l| if positive(l) { sqrt(l) } else { 0.0 });
    let null = spectral(eig, |l| if positive(l) { 0.0 } else { 1.0 });
    for (i, &m) in members.iter().enumerate() {
        for (j, &n) in members.iter().enumerate() {
            roots.0[(m, n)] = inv[(i, j)];
            roots.1[(m, n)] = root[(i, j)];
            roots.2[(m, n)] = null[(i, j)];
        }
    }
}

/// `V f(Λ) Vᵀ` of the eigendecomposition `eig`: the function `f` of the symmetric matrix.
fn spectral<D: DimName>(eig: &SymmetricEigen<f64, D>, f: impl Fn(f64) -> f64) -> OMatrix<f64, D, D>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    let mut scaled = eig.eigenvectors.clone();
    for (k, &l) in eig.eigenvalues.iter().enumerate() {
        scaled.column_mut(k).scale_mut(f(l));
    }
    &scaled * eig.eigenvectors.transpose()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// A symmetric positive semi-definite matrix of rank `rank` from a fixed sequence.
    fn psd(rank: usize, seed: u64) -> Padded {
        let mut x = seed;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let a =
            SMatrix::<f64, MAX_STATES, MAX_STATES>::from_fn(
                |i, _| if i < rank { next() } else { 0.0 },
            );
        a.transpose() * a
    }

    /// The roots the plain way: the block-diagonal matrix decomposed as a whole.
    fn dense_roots(a: &Padded, live: &[bool], groups: &[usize]) -> (Padded, Padded, Padded) {
        let b = Padded::from_fn(|i, j| {
            let inside = i < live.len() && j < live.len() && live[i] && live[j];
            if inside && groups[i] == groups[j] {
                a[(i, j)]
            } else {
                0.0
            }
        });
        let eig = SymmetricEigen::new(b);
        let positive = |l: f64| l > NULL_EIGENVALUE;
        (
            spectral(&eig, |l| if positive(l) { 1.0 / sqrt(l) } else { 0.0 }),
            spectral(&eig, |l| if positive(l) { sqrt(l) } else { 0.0 }),
            spectral(&eig, |l| if positive(l) { 0.0 } else { 1.0 }),
        )
    }

    #[test]
    fn group_roots_equal_the_roots_of_the_whole_block_diagonal() {
        // groups of 3, 1 and 5 states (the last through the padded path), not contiguous,
        // one state not live, and one group whose block is singular (rank 2 of 3)
        let groups = [0, 0, 1, 0, 2, 2, 2, 2, 2, 3, 3, 3, 4, 5];
        let mut live = [true; 14];
        live[13] = false;
        let mut a = psd(16, 1);
        let singular = psd(2, 2);
        for (p, &i) in [9usize, 10, 11].iter().enumerate() {
            for (q, &j) in [9usize, 10, 11].iter().enumerate() {
                a[(i, j)] = singular[(p, q)];
            }
        }
        let got = group_roots(&a, &live, &groups);
        let want = dense_roots(&a, &live, &groups);
        for (g, w) in [(got.0, want.0), (got.1, want.1), (got.2, want.2)] {
            assert!((g - w).norm() < 1e-10 * w.norm().max(1.0), "{g} vs {w}");
        }
        // null: the two padding states, the state not live, the singular block's direction
        assert!((got.2.trace() - 4.0).abs() < 1e-12, "{}", got.2.trace());
    }
}
