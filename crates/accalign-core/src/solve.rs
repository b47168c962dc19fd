//! Convex solvers built on clarabel (needs the `std` feature): bounded least squares from
//! accumulated normal equations (the alignment estimate of [`crate::alignment`], multi-position
//! calibration) and the weighted-log-utility allocation of [`crate::budget::optimal`].

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, ExponentialConeT, IPSolver, NonnegativeConeT,
    SecondOrderConeT, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector};

/// Why a solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SolveError {
    /// Matrix, vector and bound sizes disagree.
    #[error("dimension mismatch: {0}")]
    Dimension(&'static str),
    /// A lower bound exceeds its upper bound, or a bound or datum is not finite (NaN).
    #[error("invalid bounds or non-finite data")]
    InvalidInput,
    /// The solver did not reach an optimal point.
    #[error("solver stopped without a solution: {0}")]
    NotSolved(String),
}

/// Solution of a bounded least-squares problem.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundedSolution {
    /// The minimiser `x`.
    pub x: DVector<f64>,
    /// For each variable: `Some(true)` at its upper bound, `Some(false)` at its lower bound,
    /// `None` strictly inside (within 1e-6 of the box width).
    pub active: Vec<Option<bool>>,
}

/// Minimises `½ xᵀ H x − gᵀ x` subject to `lo ≤ x ≤ hi`, i.e. the least-squares problem
/// `min ‖J x − y‖²/2` given its normal equations `H = JᵀJ`, `g = Jᵀy`. `H` must be symmetric
/// positive semi-definite; infinite bounds are allowed and left out of the cone. A variable
/// whose bounds meet (`lo = hi`) comes back exactly at them.
pub fn bounded_least_squares(
    h: &DMatrix<f64>,
    g: &DVector<f64>,
    lo: &[f64],
    hi: &[f64],
) -> Result<BoundedSolution, SolveError> {
    let n = g.len();
    if h.nrows() != n || h.ncols() != n || lo.len() != n || hi.len() != n {
        return Err(SolveError::Dimension(
            "H, g, lo and hi must all have n rows",
        ));
    }
    let data_finite = h.iter().chain(g.iter()).all(|v| v.is_finite());
    let bounds_ok = lo
        .iter()
        .zip(hi)
        .all(|(l, u)| l <= u && !l.is_nan() && !u.is_nan());
    if !data_finite || !bounds_ok {
        return Err(SolveError::InvalidInput);
    }
    let p = upper_triangle_csc(h);
    let q: Vec<f64> = g.iter().map(|v| -v).collect();
    let (a, b) = box_rows(lo, hi);
    let x = solve_conic(&p, &q, &a, &b, &[NonnegativeConeT(b.len())])?;
    // the interior-point solution is only within tolerance of a bound: a variable the bounds
    // fix (lo = hi, a state held) gets exactly that value, not a rounding either side of it
    let x = DVector::from_iterator(
        n,
        x.iter()
            .zip(lo.iter().zip(hi))
            .map(|(&v, (&l, &u))| if l == u { u } else { v }),
    );
    let active = active_bounds(&x, lo, hi);
    Ok(BoundedSolution { x, active })
}

fn upper_triangle_csc(h: &DMatrix<f64>) -> CscMatrix<f64> {
    let n = h.ncols();
    let triplets: Vec<_> = (0..n)
        .flat_map(|j| (0..=j).map(move |i| (i, j)))
        .map(|(i, j)| (i, j, 0.5 * (h[(i, j)] + h[(j, i)])))
        .collect();
    csc_from_triplets(n, n, &triplets)
}

/// Rows `x_i ≤ hi_i` and `−x_i ≤ −lo_i` for the finite bounds only, as `A x ≤ b`.
fn box_rows(lo: &[f64], hi: &[f64]) -> (CscMatrix<f64>, Vec<f64>) {
    let upper = (0..lo.len())
        .filter(|&i| hi[i].is_finite())
        .map(|i| (i, 1.0, hi[i]));
    let lower = (0..lo.len())
        .filter(|&i| lo[i].is_finite())
        .map(|i| (i, -1.0, -lo[i]));
    let rows: Vec<(usize, f64, f64)> = upper.chain(lower).collect();
    let triplets: Vec<_> = rows
        .iter()
        .enumerate()
        .map(|(r, &(i, sign, _))| (r, i, sign))
        .collect();
    let b = rows.iter().map(|r| r.2).collect();
    (csc_from_triplets(rows.len(), lo.len(), &triplets), b)
}

fn active_bounds(x: &DVector<f64>, lo: &[f64], hi: &[f64]) -> Vec<Option<bool>> {
    x.iter()
        .zip(lo.iter().zip(hi))
        .map(|(&v, (&l, &u))| {
            let tol = 1e-6
                * if (u - l).is_finite() {
                    u - l
                } else {
                    v.abs().max(1.0)
                };
            if u.is_finite() && u - v <= tol {
                Some(true)
            } else if l.is_finite() && v - l <= tol {
                Some(false)
            } else {
                None
            }
        })
        .collect()
}

/// How per-parameter contributions `a_i u_i` combine under one constraint of
/// [`max_weighted_log`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Combination {
    /// Worst-case sum `Σ a_i u_i ≤ 1` (a linear cone row).
    Linear,
    /// Root-sum-square `sqrt(Σ (a_i u_i)²) ≤ 1` (a second-order cone).
    Rss,
}

/// Maximises `Σ w_i log u_i` over `u > 0` subject to one constraint per row `a` of `rows`
/// (`a_i ≥ 0`, one coefficient per variable), combined as `combination`, ≤ 1. Each
/// `log u_i` is bounded by an exponential cone `(t_i, 1, u_i) ∈ K_exp`, each RSS constraint is
/// a second-order cone. Variables with `w_i = 0` must not be unbounded: give them a
/// non-zero coefficient in some row.
pub fn max_weighted_log(
    weights: &[f64],
    rows: &[Vec<f64>],
    combination: Combination,
) -> Result<Vec<f64>, SolveError> {
    let n = weights.len();
    if rows.is_empty() || rows.iter().any(|r| r.len() != n) {
        return Err(SolveError::Dimension(
            "every row needs one coefficient per weight",
        ));
    }
    let ok = |v: &f64| v.is_finite() && *v >= 0.0;
    if !weights.iter().all(ok) || !rows.iter().flatten().all(ok) {
        return Err(SolveError::InvalidInput);
    }
    // Variables x = [t_1..t_n, u_1..u_n]; minimise −Σ w_i t_i.
    let q: Vec<f64> = weights
        .iter()
        .map(|w| -w)
        .chain(core::iter::repeat_n(0.0, n))
        .collect();
    let mut triplets: Vec<(usize, usize, f64)> = Vec::new();
    let mut b = Vec::new();
    let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
    for i in 0..n {
        // s = b − A x = (t_i, 1, u_i) ∈ K_exp
        let r = b.len();
        triplets.push((r, i, -1.0));
        triplets.push((r + 2, n + i, -1.0));
        b.extend([0.0, 1.0, 0.0]);
        cones.push(ExponentialConeT());
    }
    for a in rows {
        let r = b.len();
        match combination {
            Combination::Linear => {
                triplets.extend(a.iter().enumerate().map(|(i, &ai)| (r, n + i, ai)));
                b.push(1.0);
                cones.push(NonnegativeConeT(1));
            }
            Combination::Rss => {
                triplets.extend(a.iter().enumerate().map(|(i, &ai)| (r + 1 + i, n + i, -ai)));
                b.push(1.0);
                b.extend(core::iter::repeat_n(0.0, n));
                cones.push(SecondOrderConeT(n + 1));
            }
        }
    }
    let a = csc_from_triplets(b.len(), 2 * n, &triplets);
    let p = CscMatrix::zeros((2 * n, 2 * n));
    let x = solve_conic(&p, &q, &a, &b, &cones)?;
    Ok(x[n..].to_vec())
}

fn csc_from_triplets(m: usize, n: usize, triplets: &[(usize, usize, f64)]) -> CscMatrix<f64> {
    let mut sorted: Vec<_> = triplets.iter().filter(|t| t.2 != 0.0).copied().collect();
    sorted.sort_by_key(|&(r, c, _)| (c, r));
    let mut colptr = vec![0usize; n + 1];
    for &(_, c, _) in &sorted {
        colptr[c + 1] += 1;
    }
    for c in 0..n {
        colptr[c + 1] += colptr[c];
    }
    let rowval = sorted.iter().map(|t| t.0).collect();
    let nzval = sorted.iter().map(|t| t.2).collect();
    CscMatrix::new(m, n, colptr, rowval, nzval)
}

fn solve_conic(
    p: &CscMatrix<f64>,
    q: &[f64],
    a: &CscMatrix<f64>,
    b: &[f64],
    cones: &[SupportedConeT<f64>],
) -> Result<Vec<f64>, SolveError> {
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .map_err(|e| SolveError::NotSolved(e.to_string()))?;
    let mut solver = DefaultSolver::new(p, q, a, b, cones, settings)
        .map_err(|e| SolveError::NotSolved(e.to_string()))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(solver.solution.x.clone()),
        other => Err(SolveError::NotSolved(format!("{other:?}"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unconstrained_optimum_inside_the_box() {
        // H = diag(2, 4), g = (2, 4) → x = (1, 1), inside [−5, 5]².
        let h = DMatrix::from_diagonal(&DVector::from_vec(vec![2.0, 4.0]));
        let g = DVector::from_vec(vec![2.0, 4.0]);
        let s = bounded_least_squares(&h, &g, &[-5.0; 2], &[5.0; 2]).unwrap();
        assert!((s.x[0] - 1.0).abs() < 1e-7 && (s.x[1] - 1.0).abs() < 1e-7);
        assert_eq!(s.active, vec![None, None]);
    }

    #[test]
    fn clamps_at_the_bound_and_reports_it() {
        let h = DMatrix::identity(2, 2);
        let g = DVector::from_vec(vec![3.0, -3.0]);
        let s = bounded_least_squares(&h, &g, &[-1.0, -1.0], &[1.0, f64::INFINITY]).unwrap();
        assert!((s.x[0] - 1.0).abs() < 1e-6 && (s.x[1] + 1.0).abs() < 1e-6);
        assert_eq!(s.active, vec![Some(true), Some(false)]);
    }

    #[test]
    fn a_variable_fixed_by_its_bounds_is_exactly_there() {
        // coupled to a free variable pulled away from zero: the solver alone returns the
        // fixed one only within its tolerance
        let h = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
        let g = DVector::from_vec(vec![-3.0, 5.0]);
        let s = bounded_least_squares(&h, &g, &[-0.0, -10.0], &[0.0, 10.0]).unwrap();
        assert_eq!(s.x[0].to_bits(), 0.0f64.to_bits());
        assert!((s.x[1] - 2.5).abs() < 1e-6, "{}", s.x[1]);
    }

    #[test]
    fn rejects_crossed_bounds() {
        let h = DMatrix::identity(1, 1);
        let g = DVector::from_vec(vec![0.0]);
        assert_eq!(
            bounded_least_squares(&h, &g, &[1.0], &[0.0]),
            Err(SolveError::InvalidInput)
        );
    }
}
