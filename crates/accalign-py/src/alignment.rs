//! `AlignmentEstimator`: the core's alignment accumulator (theory §9, conventions §3 and §5) —
//! push residuals and expected specific forces, solve for bias, misalignment and scale at any
//! time, unconstrained or within bounds.

use accalign_core::alignment::{
    AlignmentAccumulator, AlignmentBounds, AlignmentEstimate, STATES, StateSelection,
};
use accalign_core::frames::Body;
use numpy::ndarray::ArrayView2;
use pyo3::prelude::*;

use crate::convert::{Columns, Samples, vec3};
use crate::error::CoreError;

/// An estimate as plain values: states `x` (b [m/s²], μ [rad], s), their 1-sigma, the
/// observability flags, the residual rms per axis (m/s²), the sample count and, for a bounded
/// solve, the active bound per state (`True` upper, `False` lower, `None` inside).
pub type EstimateParts = (
    [f64; STATES],
    [f64; STATES],
    [bool; STATES],
    [f64; 3],
    u64,
    Vec<Option<bool>>,
);

fn parts(e: &AlignmentEstimate, active: Vec<Option<bool>>) -> EstimateParts {
    (
        e.states(),
        e.sigmas(),
        e.observability(),
        e.residual_rms_mps2,
        e.count,
        active,
    )
}

/// Running least-squares estimate of the triad's bias, mounting misalignment and (optionally)
/// scale-factor errors, in the triad's axes.
#[pyclass(name = "AlignmentEstimator", module = "accalign._accalign")]
pub struct PyAlignmentEstimator {
    inner: AlignmentAccumulator,
    selection: StateSelection,
}

#[pymethods]
impl PyAlignmentEstimator {
    /// An empty estimator of the selected state groups.
    #[new]
    #[pyo3(signature = (bias, misalignment, scale_factor))]
    fn new(bias: bool, misalignment: bool, scale_factor: bool) -> Self {
        Self {
            inner: AlignmentAccumulator::new(),
            selection: StateSelection {
                bias,
                misalignment,
                scale_factor,
            },
        }
    }

    /// Number of samples summed so far.
    #[getter]
    fn count(&self) -> u64 {
        self.inner.count()
    }

    /// The selected state groups `(bias, misalignment, scale_factor)`.
    #[getter]
    fn selection(&self) -> (bool, bool, bool) {
        let s = self.selection;
        (s.bias, s.misalignment, s.scale_factor)
    }

    /// Adds samples: `columns` `y` (3) = f_meas − f_true and `f_true` (3), m/s², body axes.
    /// Returns the number of samples added (non-finite samples are refused by the core).
    fn push(&mut self, py: Python<'_>, columns: Columns<'_>) -> PyResult<u64> {
        let views: Vec<ArrayView2<'_, f64>> = columns.iter().map(|c| c.as_array()).collect();
        let samples = Samples::<6>::new(&views)?;
        let acc = &mut self.inner;
        let added = py.detach(|| {
            let mut added = 0;
            samples
                .try_for_each(0..samples.len(), |_, r| {
                    added += u64::from(acc.push(&vec3::<Body>(&r[..3]), &vec3::<Body>(&r[3..])));
                    Ok(())
                })
                .map(|()| added)
        })?;
        Ok(added)
    }

    /// Adds the sums of another estimator (e.g. of another log segment).
    fn merge(slf: &Bound<'_, Self>, other: &Bound<'_, Self>) {
        let other_sums = other.borrow().inner.clone();
        slf.borrow_mut().inner.merge(&other_sums);
    }

    /// Forgets every sample.
    fn reset(&mut self) {
        self.inner = AlignmentAccumulator::new();
    }

    /// The estimate: unconstrained, or with `bounds` = (max |b| m/s², max |μ| rad, max |s|).
    #[pyo3(signature = (bounds=None))]
    fn estimate(&self, py: Python<'_>, bounds: Option<(f64, f64, f64)>) -> PyResult<EstimateParts> {
        if self.inner.count() == 0 {
            return Err(
                CoreError::invalid("estimate()", "needs at least one pushed sample").into(),
            );
        }
        let (acc, sel) = (&self.inner, &self.selection);
        match bounds {
            None => Ok(py.detach(|| parts(&acc.solve_unconstrained(sel), vec![None; STATES]))),
            Some((b, m, s)) => {
                for (name, v) in [
                    ("max_bias_mps2", b),
                    ("max_misalignment_rad", m),
                    ("max_scale_factor_error", s),
                ] {
                    let valid = v >= 0.0; // false for NaN
                    if !valid {
                        return Err(CoreError::invalid(
                            name,
                            format_args!("must be >= 0 (inf for no bound), got {v}"),
                        )
                        .into());
                    }
                }
                let bounds = AlignmentBounds {
                    max_bias_mps2: b,
                    max_misalignment_rad: m,
                    max_scale_factor_error: s,
                };
                let solved = py
                    .detach(|| acc.solve_bounded(sel, &bounds))
                    .map_err(CoreError::from)?;
                Ok(parts(&solved.estimate, solved.active.to_vec()))
            }
        }
    }

    fn __repr__(&self) -> String {
        let s = self.selection;
        format!(
            "AlignmentEstimator(bias={}, misalignment={}, scale_factor={}, count={})",
            py_bool(s.bias),
            py_bool(s.misalignment),
            py_bool(s.scale_factor),
            self.inner.count()
        )
    }
}

fn py_bool(b: bool) -> &'static str {
    if b { "True" } else { "False" }
}
