//! Estimation of the triad's bias, mounting misalignment and (optionally) scale factors from
//! compensated readings on a moving base (theory §9 conclusion 4, conventions §3 and §5).
//!
//! Model, in the triad's axes (conventions §5):
//! `f_meas = f_true + μ × f_true + diag(s) f_true + b`, with `f_true = C_n^b (D^n − g^n)` known
//! from the navigation data. The residual `y = f_meas − f_true` (equal to `f_comp + C_n^b g^n`)
//! is linear in the nine states `x = (b, μ, s)`:
//! `y = b + μ × f_true + diag(f_true) s`.
//!
//! [`AlignmentAccumulator`] sums the normal equations of this least-squares problem sample by
//! sample, in constant memory and without allocation (no_std); the estimate is solved from
//! those sums at any time: unconstrained by [`AlignmentAccumulator::solve_unconstrained`]
//! (cheap, for a running estimate) or with bounds by `solve_bounded` (std, clarabel).

use nalgebra::{SMatrix, SVector, Vector3};

use crate::frames::{Body, Vector};
use crate::lsq::{self, Restricted, Sandwich};
use crate::math::sqrt;

/// Number of states: bias (3), misalignment (3), scale-factor error (3).
pub const STATES: usize = 9;

type Info = SMatrix<f64, STATES, STATES>;

/// The vectors of the states: bias, misalignment, each scale factor alone.
const GROUPS: [usize; STATES] = [0, 0, 0, 1, 1, 1, 2, 3, 4];
type StateVec = SVector<f64, STATES>;

/// Which groups of states are estimated. Bias and misalignment by default, scale factors off
/// (conventions §5, issue "scale factors optional, off by default").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StateSelection {
    /// Estimate the accelerometer bias b (m/s²).
    pub bias: bool,
    /// Estimate the small mounting misalignment angles μ (rad).
    pub misalignment: bool,
    /// Estimate the scale-factor errors s (dimensionless).
    pub scale_factor: bool,
}

impl Default for StateSelection {
    fn default() -> Self {
        Self {
            bias: true,
            misalignment: true,
            scale_factor: false,
        }
    }
}

impl StateSelection {
    /// Whether state index `i` (0–2 bias, 3–5 misalignment, 6–8 scale) is estimated.
    pub fn includes(&self, i: usize) -> bool {
        match i / 3 {
            0 => self.bias,
            1 => self.misalignment,
            _ => self.scale_factor,
        }
    }

    /// [`Self::includes`] for every state.
    pub fn mask(&self) -> [bool; STATES] {
        core::array::from_fn(|i| self.includes(i))
    }
}

/// Running sums of the normal equations, per sensor axis (constant memory, no allocation).
#[derive(Clone, Debug, PartialEq)]
pub struct AlignmentAccumulator {
    info: [Info; 3],
    rhs: [StateVec; 3],
    yy: [f64; 3],
    count: u64,
}

impl Default for AlignmentAccumulator {
    fn default() -> Self {
        Self {
            info: [Info::zeros(); 3],
            rhs: [StateVec::zeros(); 3],
            yy: [0.0; 3],
            count: 0,
        }
    }
}

/// One group of three states of an estimate, one per axis of the triad (x, y, z): the value,
/// its 1-sigma and whether it is observable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateGroup {
    /// Value per axis, in the group's unit; zero when not estimated.
    pub value: [f64; 3],
    /// 1-sigma per axis from the residuals; NaN when not estimated or not observable.
    pub sigma: [f64; 3],
    /// Whether each is observable from the data (see [`AlignmentEstimate::observability`]).
    pub observable: [bool; 3],
}

/// Estimate of the triad's errors with 1-sigma and observability, in the triad's axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlignmentEstimate {
    /// Bias b (m/s²).
    pub bias: StateGroup,
    /// Misalignment μ (rad): the small rotation angles about the triad's x, y, z axes.
    pub misalignment: StateGroup,
    /// Scale-factor errors s (dimensionless).
    pub scale_factor: StateGroup,
    /// RMS of the residual per axis after the fit (m/s²).
    pub residual_rms_mps2: [f64; 3],
    /// Number of samples summed.
    pub count: u64,
}

impl AlignmentAccumulator {
    /// An empty accumulator.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of samples summed so far.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Adds one sample: the measured (or compensated, see the module doc) residual
    /// `y = f_meas − f_true` (m/s²) and the expected specific force `f_true` (m/s²), both in
    /// the triad's axes. Non-finite samples are ignored and `false` is returned.
    pub fn push(&mut self, y: &Vector<Body>, f_true: &Vector<Body>) -> bool {
        if !(y.is_finite() && f_true.is_finite()) {
            return false;
        }
        for axis in 0..3 {
            let j = jacobian_row(axis, f_true.as_nalgebra());
            let yi = y.as_nalgebra()[axis];
            self.info[axis] += j * j.transpose();
            self.rhs[axis] += j * yi;
            self.yy[axis] += yi * yi;
        }
        self.count += 1;
        true
    }

    /// Adds the sums of another accumulator (e.g. of another log segment).
    pub fn merge(&mut self, other: &Self) {
        for axis in 0..3 {
            self.info[axis] += other.info[axis];
            self.rhs[axis] += other.rhs[axis];
            self.yy[axis] += other.yy[axis];
        }
        self.count += other.count;
    }

    /// The summed information matrix `Σ JᵀJ` over the three axes and its right-hand side
    /// `Σ Jᵀy`, restricted to `sel` (rows and columns of other states are zero).
    pub fn normal_equations(&self, sel: &StateSelection) -> (Info, StateVec) {
        let mut h = self.info[0] + self.info[1] + self.info[2];
        let mut g = self.rhs[0] + self.rhs[1] + self.rhs[2];
        for i in (0..STATES).filter(|&i| !sel.includes(i)) {
            h.row_mut(i).fill(0.0);
            h.column_mut(i).fill(0.0);
            g[i] = 0.0;
        }
        (h, g)
    }

    /// Residual RMS per axis (m/s²) for a given state vector `x`.
    pub fn residual_rms_mps2(&self, x: &[f64; STATES]) -> [f64; 3] {
        let x = StateVec::from_column_slice(x);
        let n = self.count.max(1) as f64;
        core::array::from_fn(|a| {
            let rss =
                self.yy[a] - 2.0 * x.dot(&self.rhs[a]) + (x.transpose() * self.info[a] * x)[0];
            sqrt(rss.max(0.0) / n)
        })
    }

    /// Least-squares estimate without bounds: unobservable directions are held at zero (the
    /// solve is restricted to the observable states). 1-sigma from the residual variance.
    pub fn solve_unconstrained(&self, sel: &StateSelection) -> AlignmentEstimate {
        let r = self.restricted(sel);
        let mut x_arr = [0.0; STATES];
        x_arr.copy_from_slice(r.x.as_slice());
        self.estimate(x_arr, &r.p, r.observable, sel)
    }

    /// The normal equations of `sel` restricted to what they determine, whitened per vector
    /// (bias, misalignment; each scale factor alone): the same in any axes of the triad.
    pub fn restricted(&self, sel: &StateSelection) -> Restricted<STATES> {
        let (h, g) = self.normal_equations(sel);
        Restricted::new(&h, &g, &sel.mask(), &GROUPS)
    }

    /// Builds the estimate for a solution `x`: residuals, σ from `cov_unit` (the inverse
    /// information restricted to the observable states).
    pub fn estimate(
        &self,
        x: [f64; STATES],
        cov_unit: &Info,
        observable: [bool; STATES],
        sel: &StateSelection,
    ) -> AlignmentEstimate {
        let residual_rms_mps2 = self.residual_rms_mps2(&x);
        let dof = (3 * self.count) as f64 - observable.iter().filter(|&&o| o).count() as f64;
        let s2 = if dof > 0.0 {
            residual_rms_mps2.iter().map(|r| r * r).sum::<f64>() * self.count as f64 / dof
        } else {
            f64::NAN
        };
        let sigma: [f64; STATES] = core::array::from_fn(|i| {
            if sel.includes(i) && observable[i] {
                sqrt(s2 * cov_unit[(i, i)])
            } else {
                f64::NAN
            }
        });
        let group = |k: usize| StateGroup {
            value: core::array::from_fn(|i| x[3 * k + i]),
            sigma: core::array::from_fn(|i| sigma[3 * k + i]),
            observable: core::array::from_fn(|i| observable[3 * k + i]),
        };
        AlignmentEstimate {
            bias: group(0),
            misalignment: group(1),
            scale_factor: group(2),
            residual_rms_mps2,
            count: self.count,
        }
    }
}

impl AlignmentEstimate {
    /// The groups in the order of the state vector: bias, misalignment, scale factor.
    pub fn groups(&self) -> [&StateGroup; 3] {
        [&self.bias, &self.misalignment, &self.scale_factor]
    }

    /// [`Self::groups`], to change.
    pub fn groups_mut(&mut self) -> [&mut StateGroup; 3] {
        [
            &mut self.bias,
            &mut self.misalignment,
            &mut self.scale_factor,
        ]
    }

    /// The nine states `(b [m/s²] ×3, μ [rad] ×3, s ×3)` in the solver's order.
    pub fn states(&self) -> [f64; STATES] {
        let g = self.groups();
        core::array::from_fn(|i| g[i / 3].value[i % 3])
    }

    /// The nine 1-sigma in the order of [`Self::states`].
    pub fn sigmas(&self) -> [f64; STATES] {
        let g = self.groups();
        core::array::from_fn(|i| g[i / 3].sigma[i % 3])
    }

    /// The nine observability flags in the order of [`Self::states`].
    pub fn observability(&self) -> [bool; STATES] {
        let g = self.groups();
        core::array::from_fn(|i| g[i / 3].observable[i % 3])
    }

    /// The model residual `y − (b + μ × f + diag(f) s)` (m/s²) of one sample under this
    /// estimate, `y = f_meas − f_true`, `f` = `f_true`, both in the triad's axes.
    pub fn residual(&self, y: &Vector<Body>, f_true: &Vector<Body>) -> Vector<Body> {
        let x = &self.states();
        let (b, mu) = (
            Vector3::new(x[0], x[1], x[2]),
            Vector3::new(x[3], x[4], x[5]),
        );
        let f = f_true.as_nalgebra();
        let model = b + mu.cross(f) + Vector3::new(x[6] * f.x, x[7] * f.y, x[8] * f.z);
        Vector::from_nalgebra(y.as_nalgebra() - model)
    }
}

/// Batch ("cluster-robust") covariance for time-correlated residuals: the score
/// `g_b = Σ_{i∈b} Jᵢᵀ rᵢ` of each batch of consecutive samples is summed into
/// `G = Σ_b g_b g_bᵀ`, and `Cov(x̂) = H⁻¹ G H⁻¹` (the sandwich estimator, H the information).
/// With independent residuals it equals the usual `σ² H⁻¹`; with correlated ones (e.g. a
/// navigation-derived acceleration smoothed over a window) it counts each batch, not each
/// sample, as independent — in the direction of each state. Batches must be much longer than
/// the correlation time. Constant memory, no_std.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BatchScores(Sandwich<STATES>);

impl BatchScores {
    /// Adds one sample's score, its residual taken under the (running) estimate `est`:
    /// `y = f_meas − f_true` and `f_true` (m/s², triad axes) as in
    /// [`AlignmentAccumulator::push`].
    pub fn push(&mut self, est: &AlignmentEstimate, y: &Vector<Body>, f_true: &Vector<Body>) {
        let r = est.residual(y, f_true);
        for axis in 0..3 {
            self.0.push(
                &jacobian_row(axis, f_true.as_nalgebra()),
                r.as_nalgebra()[axis],
            );
        }
    }

    /// Closes the current batch.
    pub fn end_batch(&mut self) {
        self.0.end_batch();
    }

    /// Number of closed batches.
    pub fn batches(&self) -> u64 {
        self.0.batches()
    }

    /// The 1-sigma of `est` from the sandwich `H⁻¹ G H⁻¹` over the observable states of
    /// `acc`; NaN for states not estimated or not observable. With fewer than 5 batches the
    /// sandwich is unreliable and `est`'s own σ are returned.
    pub fn sigma(
        &self,
        acc: &AlignmentAccumulator,
        est: &AlignmentEstimate,
        sel: &StateSelection,
    ) -> [f64; STATES] {
        let sigma = est.sigmas();
        if self.batches() < 5 {
            return sigma;
        }
        let robust = self.0.sigma(&observable_inverse(acc, sel));
        core::array::from_fn(|i| {
            if sigma[i].is_nan() {
                f64::NAN
            } else {
                robust[i]
            }
        })
    }

    /// The correlation matrix of `est` (the solver's order, [`AlignmentEstimate::states`]):
    /// of the batch sandwich with 5 batches or more, else of the white-noise covariance; NaN in
    /// the rows and columns of states not estimated or not observable (theory §9.8).
    pub fn correlation(
        &self,
        acc: &AlignmentAccumulator,
        est: &AlignmentEstimate,
        sel: &StateSelection,
    ) -> SMatrix<f64, STATES, STATES> {
        let p = observable_inverse(acc, sel);
        let c = if self.batches() < 5 {
            lsq::correlation(&p)
        } else {
            lsq::correlation(&self.0.covariance(&p))
        };
        let obs = est.observability();
        SMatrix::from_fn(|i, j| {
            if obs[i] && obs[j] {
                c[(i, j)]
            } else {
                f64::NAN
            }
        })
    }
}

/// The inverse information on the observable subspace (zero elsewhere).
fn observable_inverse(acc: &AlignmentAccumulator, sel: &StateSelection) -> Info {
    acc.restricted(sel).p
}

/// Row `axis` of the Jacobian of `y = b + μ × f + diag(f) s` with respect to `(b, μ, s)`.
pub(crate) fn jacobian_row(axis: usize, f: &Vector3<f64>) -> StateVec {
    let mut j = StateVec::zeros();
    j[axis] = 1.0;
    // (μ × f)_axis = μ · (f × e_axis)
    let e = Vector3::ith(axis, 1.0);
    let m = f.cross(&e);
    j.fixed_rows_mut::<3>(3).copy_from(&m);
    j[6 + axis] = f[axis];
    j
}

#[cfg(feature = "std")]
mod bounded {
    use super::*;
    use crate::solve::{BoundedSolution, SolveError, bounded_least_squares};
    use nalgebra::{DMatrix, DVector};

    /// Box bounds on the states: |b_i| ≤ `max_bias_mps2`, |μ_i| ≤ `max_misalignment_rad`,
    /// |s_i| ≤ `max_scale_factor_error`.
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub struct AlignmentBounds {
        /// Largest accepted |bias| per axis (m/s²).
        pub max_bias_mps2: f64,
        /// Largest accepted |misalignment| per axis (rad).
        pub max_misalignment_rad: f64,
        /// Largest accepted |scale-factor error| per axis.
        pub max_scale_factor_error: f64,
    }

    /// Bounded estimate: the unconstrained estimate's fields plus the bounds that are active.
    #[derive(Clone, Debug, PartialEq)]
    pub struct BoundedEstimate {
        /// Estimate, 1-sigma, observability, residuals.
        pub estimate: AlignmentEstimate,
        /// For each state: `Some(true)` at its upper bound, `Some(false)` at its lower bound.
        pub active: [Option<bool>; STATES],
    }

    impl AlignmentAccumulator {
        /// Least-squares estimate within `bounds`, solved as a QP with clarabel (conventions §5).
        /// Unobservable states are held at zero.
        pub fn solve_bounded(
            &self,
            sel: &StateSelection,
            bounds: &AlignmentBounds,
        ) -> Result<BoundedEstimate, SolveError> {
            let r = self.restricted(sel);
            let observable = r.observable;
            let limits = [
                bounds.max_bias_mps2,
                bounds.max_misalignment_rad,
                bounds.max_scale_factor_error,
            ];
            let hi: Vec<f64> = (0..STATES)
                .map(|i| if sel.includes(i) { limits[i / 3] } else { 0.0 })
                .collect();
            let lo: Vec<f64> = hi.iter().map(|v| -v).collect();
            let hd = DMatrix::from_fn(STATES, STATES, |i, j| r.h[(i, j)]);
            let gd = DVector::from_column_slice(r.g.as_slice());
            let BoundedSolution { x, active } = bounded_least_squares(&hd, &gd, &lo, &hi)?;
            let mut x_arr = [0.0; STATES];
            x_arr.copy_from_slice(x.as_slice());
            let estimate = self.estimate(x_arr, &r.p, observable, sel);
            let active = core::array::from_fn(|i| if observable[i] { active[i] } else { None });
            Ok(BoundedEstimate { estimate, active })
        }
    }
}

#[cfg(feature = "std")]
pub use bounded::{AlignmentBounds, BoundedEstimate};
