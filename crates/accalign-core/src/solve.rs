//! Convex solvers built on clarabel (needs the `std` feature): bounded least squares from
//! accumulated normal equations (the alignment estimate of [`crate::alignment`], multi-position
//! calibration).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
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
/// positive semi-definite; infinite bounds are allowed and left out of the cone.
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
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .build()
        .map_err(|e| SolveError::NotSolved(e.to_string()))?;
    let cones = [NonnegativeConeT(b.len())];
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
        .map_err(|e| SolveError::NotSolved(e.to_string()))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let x = DVector::from_column_slice(&solver.solution.x);
            let active = active_bounds(&x, lo, hi);
            Ok(BoundedSolution { x, active })
        }
        other => Err(SolveError::NotSolved(format!("{other:?}"))),
    }
}

fn upper_triangle_csc(h: &DMatrix<f64>) -> CscMatrix<f64> {
    let n = h.ncols();
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
    for j in 0..n {
        for i in 0..=j {
            let v = 0.5 * (h[(i, j)] + h[(j, i)]);
            if v != 0.0 {
                rowval.push(i);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(n, n, colptr, rowval, nzval)
}

/// Rows `x_i ≤ hi_i` and `−x_i ≤ −lo_i` for the finite bounds only, as `A x ≤ b`.
fn box_rows(lo: &[f64], hi: &[f64]) -> (CscMatrix<f64>, Vec<f64>) {
    let n = lo.len();
    let upper: Vec<usize> = (0..n).filter(|&i| hi[i].is_finite()).collect();
    let lower: Vec<usize> = (0..n).filter(|&i| lo[i].is_finite()).collect();
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
    for j in 0..n {
        if let Some(r) = upper.iter().position(|&i| i == j) {
            rowval.push(r);
            nzval.push(1.0);
        }
        if let Some(r) = lower.iter().position(|&i| i == j) {
            rowval.push(upper.len() + r);
            nzval.push(-1.0);
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(upper.len() + lower.len(), n, colptr, rowval, nzval);
    let b = upper
        .iter()
        .map(|&i| hi[i])
        .chain(lower.iter().map(|&i| -lo[i]))
        .collect();
    (a, b)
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
    fn rejects_crossed_bounds() {
        let h = DMatrix::identity(1, 1);
        let g = DVector::from_vec(vec![0.0]);
        assert_eq!(
            bounded_least_squares(&h, &g, &[1.0], &[0.0]),
            Err(SolveError::InvalidInput)
        );
    }
}
