//! Optimal allocation of the allowed |δD| ≤ Δ among the navigation parameters (theory §8,
//! extended): maximise `Σ w_i log δp_i` subject to the error bound holding at every point of a
//! flight envelope, worst-case `Σ |s_i| δp_i ≤ Δ` or RSS `sqrt(Σ (s_i δp_i)²) ≤ Δ`. The
//! weight `w_i` says how much a looser tolerance on parameter i is worth, i.e. what it costs
//! to measure it well. Solved with clarabel's exponential and second-order cones (std only).
//!
//! At a single operating point the optimum has a closed form, the weighted rule of
//! [`super::allocation`]: `δp_i = (w_i/Σw) Δ/|s_i|` (linear) or `δp_i = sqrt(w_i/Σw) Δ/|s_i|`
//! (RSS); over an envelope the constraints of all points bind together and it does not.
//! The objective is flat at its optimum, so the interior-point solution is accurate to about
//! 1e-5 relative in δp (the constraint itself holds to 1e-9): ample for a tolerance budget.

use super::allocation::{Allocation, AllocationError, ZERO_SENSITIVITY};
use crate::sensitivity::{PARAMETER_COUNT, PerParameter, Sensitivities};
pub use crate::solve::Combination;
use crate::solve::{SolveError, max_weighted_log};

/// Why an optimal allocation failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OptimalError {
    /// Invalid Δ or weights.
    #[error(transparent)]
    Allocation(#[from] AllocationError),
    /// No envelope point was given.
    #[error("the envelope has no points")]
    EmptyEnvelope,
    /// The conic solver failed.
    #[error(transparent)]
    Solve(#[from] SolveError),
}

/// Default weights: how much a looser tolerance on each parameter is worth. Height, speed and
/// course come from the same GNSS/INS solution and are cheap to improve (weight 1); latitude
/// is nearly free (0.5, since δφ allowed is kilometres); the vertical acceleration ḧ, the
/// dominant and hardest term of airborne gravimetry, gets the most slack (2); ḣ, V̇, k̇ 1.
pub const DEFAULT_WEIGHTS: PerParameter<f64> = PerParameter {
    v: 1.0,
    k: 1.0,
    phi: 0.5,
    h: 1.0,
    hdot: 1.0,
    hddot: 2.0,
    vdot: 1.0,
    kdot: 1.0,
};

/// The allowed errors maximising `Σ w_i log δp_i` with the bound `delta_mps2` (m/s²) holding,
/// as `combination`, at every envelope point's sensitivities `points` (m/s² per SI unit).
/// Parameters whose sensitivity is zero at every point are unconstrained (`None`), as are
/// those of weight zero.
pub fn allocate_optimal(
    delta_mps2: f64,
    points: &[Sensitivities],
    weights: &PerParameter<f64>,
    combination: Combination,
) -> Result<Allocation, OptimalError> {
    if !(delta_mps2.is_finite() && delta_mps2 > 0.0) {
        return Err(AllocationError::InvalidDelta.into());
    }
    let w = weights.to_array();
    if w.iter().any(|x| !x.is_finite() || *x < 0.0) {
        return Err(AllocationError::InvalidWeights.into());
    }
    let rows: Vec<[f64; PARAMETER_COUNT]> =
        points.iter().map(|s| s.to_array().map(f64::abs)).collect();
    let scale: [f64; PARAMETER_COUNT] =
        core::array::from_fn(|i| rows.iter().map(|r| r[i]).fold(0.0, f64::max));
    let active: Vec<usize> = (0..PARAMETER_COUNT)
        .filter(|&i| scale[i] > ZERO_SENSITIVITY && w[i] > 0.0)
        .collect();
    if points.is_empty() {
        return Err(OptimalError::EmptyEnvelope);
    }
    if active.is_empty() {
        return Ok(Allocation {
            n_constrained: 0,
            allowed: PerParameter::splat(None),
        });
    }
    // Solve in u_i = δp_i |s_i|_max / Δ, so every variable is O(1).
    let norm_rows: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| active.iter().map(|&i| r[i] / scale[i]).collect())
        .collect();
    let aw: Vec<f64> = active.iter().map(|&i| w[i]).collect();
    let u = max_weighted_log(&aw, &norm_rows, combination)?;
    let mut allowed = [None; PARAMETER_COUNT];
    for (&i, ui) in active.iter().zip(u) {
        allowed[i] = Some(ui * delta_mps2 / scale[i]);
    }
    Ok(Allocation {
        n_constrained: active.len(),
        allowed: PerParameter::from_array(allowed),
    })
}

/// The worst value over `points` of the combined error `Σ |s_i| δp_i` (linear) or
/// `sqrt(Σ (s_i δp_i)²)` (RSS) (m/s²) of an allocation; unconstrained parameters count 0.
pub fn worst_error_mps2(
    alloc: &Allocation,
    points: &[Sensitivities],
    combination: Combination,
) -> f64 {
    let d = alloc.allowed.to_array().map(|x| x.unwrap_or(0.0));
    points
        .iter()
        .map(|s| {
            let terms = s
                .to_array()
                .into_iter()
                .zip(d)
                .map(|(si, di)| (si * di).abs());
            match combination {
                Combination::Linear => terms.sum::<f64>(),
                Combination::Rss => terms.map(|t| t * t).sum::<f64>().sqrt(),
            }
        })
        .fold(0.0, f64::max)
}

/// The objective `Σ w_i log δp_i` over the parameters that have an allowed error.
pub fn log_utility(alloc: &Allocation, weights: &PerParameter<f64>) -> f64 {
    let w = weights.to_array();
    alloc
        .allowed
        .to_array()
        .iter()
        .zip(w)
        .filter_map(|(d, wi)| d.map(|d| wi * d.ln()))
        .sum()
}
