//! Multi-position calibration of a triad from static poses (conventions §3; needs `std`).
//!
//! At rest relative to the Earth the true specific force has the magnitude of normal gravity,
//! `|f_true| = γ(φ, h)` (conventions §1, D = 0). With the error model
//! `f_raw = (I + E) f_true + b` (conventions §3) every static pose `k` with mean reading `f_k`
//! gives one equation
//!
//! ```text
//! r_k(p) = |(I + E)^-1 (f_k − b)| − γ = 0
//! ```
//!
//! in the 9 parameters `p = (b_x, b_y, b_z, s_x, s_y, s_z, o_1, o_2, o_3)`: bias `b` (m/s²),
//! scale-factor errors `s` (the diagonal of E) and three off-diagonal terms `o` (rad).
//!
//! **What the magnitudes cannot see.** A rotation `Q` of the whole triad leaves every `|f|`
//! unchanged: `(I + E)` and `(I + E) Q` fit equally well. Only `(I + E)(I + E)ᵀ` is
//! observable, so only 3 of the 6 off-diagonal entries of E are; the other 3 (the mounting
//! rotation μ of conventions §3) need an attitude reference. The [`OffDiagonal`] gauge fixes them:
//!
//! * [`OffDiagonal::Symmetric`] (default): `E = diag(s) + N`, N symmetric with a zero diagonal
//!   (the non-orthogonality of conventions §3), μ = 0. `I + E` is the symmetric factor of the
//!   polar decomposition.
//! * [`OffDiagonal::LowerTriangular`]: `E` lower triangular (`E_yx`, `E_zx`, `E_zy`): the x
//!   sensitive axis defines the frame's x axis and the y axis lies in its x–y plane.
//!
//! **Solver.** Gauss–Newton from `b = 0, E = 0`; each step is the bounded linear least squares
//! `min ‖W^½ (r + J δ)‖²` subject to `lo ≤ p + δ ≤ hi`, solved with clarabel
//! ([`crate::solve::bounded_least_squares`]) on column-normalised variables, with step halving
//! when the cost would grow. `W = diag(1/σ_k²)`, σ_k the standard error of pose k's `|f|`.
//!
//! **Uncertainty.** `Cov(p) = (Jᵀ W J)^-1 · max(χ²/(n − 9), 1)` at the solution, i.e. the pose
//! noise, inflated when the residuals show more scatter than the noise explains (bias drift,
//! vibration, model error). With n = 9 poses there is no redundancy and only the pose noise
//! counts ([`MultiPositionFit::redundancy`] = 0).
//!
//! **Conditioning.** Before fitting, the poses are checked: at least
//! [`MultiPositionOptions::min_poses`] (≥ 9), and the condition number of the normalised
//! Jacobian (columns scaled to unit length) at most [`MultiPositionOptions::max_condition`].
//! Too few or too alike poses are refused with [`MultiPositionError`] naming what is missing.

use nalgebra::{DMatrix, DVector, Matrix3, SymmetricEigen, Vector3};

use crate::frames::{Body, Vector};
use crate::sensor::TriadErrors;
use crate::solve::{SolveError, bounded_least_squares};

/// A normalised step bound beyond this cannot bind (see `bounded_step`).
const FAR_BOUND: f64 = 1e9;

/// Number of estimated parameters: bias 3, scale factors 3, off-diagonal terms 3.
pub const PARAMETER_COUNT: usize = 9;

/// Smallest pose count accepted: one equation per parameter.
pub const MIN_POSES: usize = PARAMETER_COUNT;

/// Floor (m/s²) of a pose's standard error, so that noiseless (synthetic) poses keep a finite
/// weight: 1e-9 m/s² = 1e-4 mGal.
pub const SIGMA_FLOOR_MPS2: f64 = 1e-9;

/// How the three observable off-diagonal terms of E are laid out (the gauge, see module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum OffDiagonal {
    /// `E = diag(s) + N`, `N = [[0, o1, o2], [o1, 0, o3], [o2, o3, 0]]`: the non-orthogonality
    /// `N_xy, N_xz, N_yz` of conventions §3 (rad); mounting rotation μ = 0.
    #[default]
    Symmetric,
    /// `E = [[s_x, 0, 0], [o1, s_y, 0], [o2, o3, s_z]]`: `E_yx, E_zx, E_zy` (rad); the x axis
    /// defines the frame, y lies in the x–y plane.
    LowerTriangular,
}

/// (row, column) of the three off-diagonal parameters below the diagonal: yx, zx, zy.
const LOWER: [(usize, usize); 3] = [(1, 0), (2, 0), (2, 1)];

impl OffDiagonal {
    /// Names of the three off-diagonal parameters (rad).
    pub fn names(self) -> [&'static str; 3] {
        match self {
            Self::Symmetric => ["N_xy", "N_xz", "N_yz"],
            Self::LowerTriangular => ["E_yx", "E_zx", "E_zy"],
        }
    }

    /// `∂(I + E)/∂o_j` for off-diagonal parameter `j` (0..3).
    fn basis(self, j: usize) -> Matrix3<f64> {
        let (r, c) = LOWER[j];
        let mut b = Matrix3::zeros();
        b[(r, c)] = 1.0;
        if self == Self::Symmetric {
            b[(c, r)] = 1.0;
        }
        b
    }

    /// The error matrix E (dimensionless) of scale errors `s` and off-diagonal terms `o`.
    pub fn error_matrix(self, s: [f64; 3], o: [f64; 3]) -> Matrix3<f64> {
        let mut e = Matrix3::from_diagonal(&Vector3::from(s));
        for (j, oj) in o.iter().enumerate() {
            e += self.basis(j) * *oj;
        }
        e
    }

    /// The model equivalent to `errors` in this gauge: same bias, and `I + E'` with
    /// `(I + E')(I + E')ᵀ = (I + E)(I + E)ᵀ` — the symmetric square root (polar decomposition)
    /// or the lower Cholesky factor. It gives the same `|f_true|` for every reading, so it is
    /// what a magnitude-only calibration can recover (the remaining rotation is the mounting).
    /// `None` if `I + E` is singular or not finite.
    pub fn equivalent(self, errors: &TriadErrors) -> Option<TriadErrors> {
        let m = Matrix3::identity() + errors.error_matrix();
        let p = m * m.transpose();
        if !p.iter().all(|v| v.is_finite()) {
            return None;
        }
        let factor = match self {
            Self::Symmetric => {
                let eig = SymmetricEigen::new(p);
                if eig.eigenvalues.iter().any(|&l| l <= 0.0) {
                    return None;
                }
                let root = Matrix3::from_diagonal(&eig.eigenvalues.map(f64::sqrt));
                eig.eigenvectors * root * eig.eigenvectors.transpose()
            }
            Self::LowerTriangular => p.cholesky()?.l(),
        };
        let e = factor - Matrix3::identity();
        Some(TriadErrors::from_error_matrix(&e, errors.bias_mps2))
    }

    /// The 9 parameters `(b, s, o)` of a model already in this gauge (see [`Self::equivalent`]).
    pub fn parameters(self, errors: &TriadErrors) -> [f64; PARAMETER_COUNT] {
        let e = errors.error_matrix();
        let o: [f64; 3] = core::array::from_fn(|j| {
            let (r, c) = LOWER[j];
            match self {
                Self::Symmetric => 0.5 * (e[(r, c)] + e[(c, r)]),
                Self::LowerTriangular => e[(r, c)],
            }
        });
        let b = errors.bias_mps2.to_array();
        [b[0], b[1], b[2], e.m11, e.m22, e.m33, o[0], o[1], o[2]]
    }
}

/// One static pose: the mean raw reading and its uncertainty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Mean raw specific force `f_k` over the pose (m/s², body axes).
    pub mean_f_mps2: Vector<Body>,
    /// Standard error of `|f_k|` (m/s², 1σ), e.g. the per-axis scatter over √n; floored at
    /// [`SIGMA_FLOOR_MPS2`].
    pub sigma_mps2: f64,
}

/// Box bounds of the parameters (each |parameter| ≤ its bound).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CalibrationBounds {
    /// Largest |bias| per axis (m/s²).
    pub max_bias_mps2: f64,
    /// Largest |scale-factor error| per axis (dimensionless).
    pub max_scale_error: f64,
    /// Largest |off-diagonal term| (rad).
    pub max_off_diagonal_rad: f64,
}

impl Default for CalibrationBounds {
    /// ±1 m/s² (≈ 0.1 g), ±0.1, ±0.1 rad: the small-error model's range (conventions §3).
    fn default() -> Self {
        Self {
            max_bias_mps2: 1.0,
            max_scale_error: 0.1,
            max_off_diagonal_rad: 0.1,
        }
    }
}

/// Settings of [`calibrate_multi_position`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MultiPositionOptions {
    /// Gauge of the off-diagonal terms.
    pub off_diagonal: OffDiagonal,
    /// Parameter bounds.
    pub bounds: CalibrationBounds,
    /// Fewest poses accepted (values below [`MIN_POSES`] count as [`MIN_POSES`]); default 9.
    pub min_poses: usize,
    /// Largest condition number of the normalised Jacobian accepted; default 1e3.
    pub max_condition: f64,
    /// Most Gauss–Newton iterations; default 50.
    pub max_iterations: usize,
}

impl Default for MultiPositionOptions {
    fn default() -> Self {
        Self {
            off_diagonal: OffDiagonal::Symmetric,
            bounds: CalibrationBounds::default(),
            min_poses: MIN_POSES,
            max_condition: 1e3,
            max_iterations: 50,
        }
    }
}

/// How well the poses determine the parameters.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Conditioning {
    /// Number of poses.
    pub poses: usize,
    /// Condition number of the Jacobian with unit-length columns (∞ if rank deficient).
    pub condition_number: f64,
    /// Eigenvalues (ascending, sum 1) of the direction scatter `Σ û_k û_kᵀ / n` of the unit
    /// mean readings: 1/3 each for well-spread poses, ≈ 0 for a direction never visited.
    pub scatter_eigenvalues: [f64; 3],
    /// `|Σ û_k| / n`: 0 when the poses are balanced (each direction also visited reversed),
    /// 1 when they all point the same way.
    pub mean_direction_norm: f64,
    /// The parameters (by name) that make up the worst-determined combination (the right
    /// singular vector of the smallest singular value, components ≥ 0.3 in magnitude).
    pub weakest: Vec<&'static str>,
}

/// Result of a multi-position calibration.
#[derive(Clone, Debug, PartialEq)]
pub struct MultiPositionFit {
    /// The fitted model, body axes (in the gauge of [`Self::off_diagonal`]).
    pub errors: TriadErrors,
    /// Gauge of the off-diagonal terms.
    pub off_diagonal: OffDiagonal,
    /// Parameters `(b_x, b_y, b_z [m/s²], s_x, s_y, s_z [–], o_1, o_2, o_3 [rad])`.
    pub parameters: [f64; PARAMETER_COUNT],
    /// 1-sigma of each parameter (same units).
    pub sigma: [f64; PARAMETER_COUNT],
    /// Covariance of the parameters (row-major 9×9, units as products of the above).
    pub covariance: [[f64; PARAMETER_COUNT]; PARAMETER_COUNT],
    /// Residuals `|f_true,k| − γ` at the solution (m/s²), one per pose.
    pub residuals_mps2: Vec<f64>,
    /// `χ² / (n − 9)` of the noise-weighted residuals (`None` when n = 9).
    pub chi2_per_dof: Option<f64>,
    /// n − 9.
    pub redundancy: usize,
    /// Gauss–Newton iterations done.
    pub iterations: usize,
    /// True if the last step was negligible (below 1e-6 of a standard error).
    pub converged: bool,
    /// Parameters that ended on a bound: `(index, at_upper)`. Their sigma is not meaningful.
    pub active_bounds: Vec<(usize, bool)>,
    /// Conditioning at the solution.
    pub conditioning: Conditioning,
}

impl MultiPositionFit {
    /// The names of the 9 parameters, in the order of [`Self::parameters`].
    pub fn parameter_names(&self) -> [&'static str; PARAMETER_COUNT] {
        parameter_names(self.off_diagonal)
    }

    /// RMS of the residuals (m/s²).
    pub fn residual_rms_mps2(&self) -> f64 {
        let n = self.residuals_mps2.len().max(1) as f64;
        (self.residuals_mps2.iter().map(|r| r * r).sum::<f64>() / n).sqrt()
    }

    /// The 1-sigma of each element of E (dimensionless / rad), row-major; an entry fixed by the
    /// gauge has 0.
    pub fn error_matrix_sigma(&self) -> Matrix3<f64> {
        self.off_diagonal.error_matrix(
            [self.sigma[3], self.sigma[4], self.sigma[5]],
            [self.sigma[6], self.sigma[7], self.sigma[8]],
        )
    }
}

/// The names of the 9 parameters for a gauge: `b_x, b_y, b_z, s_x, s_y, s_z` and the
/// off-diagonal names of [`OffDiagonal::names`].
pub fn parameter_names(gauge: OffDiagonal) -> [&'static str; PARAMETER_COUNT] {
    let [o1, o2, o3] = gauge.names();
    ["b_x", "b_y", "b_z", "s_x", "s_y", "s_z", o1, o2, o3]
}

/// Why a multi-position calibration was refused or failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MultiPositionError {
    /// Fewer poses than parameters (or than the configured minimum).
    #[error(
        "a multi-position calibration needs at least {needed} distinct static poses, well spread over all directions (each axis up and down, and between the axes); found {found}"
    )]
    TooFewPoses {
        /// Poses given.
        found: usize,
        /// Poses needed.
        needed: usize,
    },
    /// The poses do not determine all parameters.
    #[error("{}", poses_too_alike_text(.conditioning, *.limit))]
    PosesTooAlike {
        /// The conditioning found.
        conditioning: Conditioning,
        /// The accepted maximum condition number.
        limit: f64,
    },
    /// γ or a pose is not finite, or γ ≤ 0.
    #[error("invalid input: {0}")]
    Invalid(&'static str),
    /// The normal matrix could not be inverted for the covariance.
    #[error("the normal matrix is singular at the solution")]
    Singular,
    /// The bounded least-squares step failed.
    #[error(transparent)]
    Solve(#[from] SolveError),
}

fn poses_too_alike_text(c: &Conditioning, limit: f64) -> String {
    let [l0, _, _] = c.scatter_eigenvalues;
    format!(
        "the {} static poses are too alike for a multi-position calibration: the normalised Jacobian has condition number {:.3e} (limit {:.0e}); worst determined: {}; direction spread: smallest scatter eigenvalue {:.3} (1/3 when well spread), mean-direction length {:.2} (0 when balanced). {}",
        c.poses,
        c.condition_number,
        limit,
        c.weakest.join(" + "),
        l0,
        c.mean_direction_norm,
        missing_hint(&c.weakest)
    )
}

/// What poses would help, from the names of the weakest combination.
fn missing_hint(weakest: &[&str]) -> String {
    let axes = ["x", "y", "z"];
    let mut need_updown: Vec<&str> = axes
        .iter()
        .copied()
        .filter(|a| {
            weakest.contains(&format!("b_{a}").as_str())
                || weakest.contains(&format!("s_{a}").as_str())
        })
        .collect();
    need_updown.dedup();
    let between = weakest
        .iter()
        .any(|n| n.starts_with("N_") || n.starts_with("E_"));
    let mut hint = String::from("Add poses");
    if !need_updown.is_empty() {
        hint.push_str(&format!(
            " with the {} axis pointing up and down",
            need_updown.join(", ")
        ));
    }
    if between {
        if !need_updown.is_empty() {
            hint.push_str(" and");
        }
        hint.push_str(" with gravity between the axes (e.g. the 8 corner poses, every axis 54.7° from vertical)");
    }
    if need_updown.is_empty() && !between {
        hint.push_str(" spread over all directions");
    }
    hint.push('.');
    hint
}

/// Fits the model `|(I + E)^-1 (f_k − b)| = γ` to the static `poses` (conventions §3, module docs)
/// with `gamma_mps2` = γ(φ, h), normal gravity at the place (m/s², > 0).
///
/// Refuses with [`MultiPositionError::TooFewPoses`] below `opts.min_poses` (at least 9) and
/// with [`MultiPositionError::PosesTooAlike`] when the normalised Jacobian at the starting
/// point (b = 0, E = 0) is worse conditioned than `opts.max_condition`.
pub fn calibrate_multi_position(
    poses: &[Pose],
    gamma_mps2: f64,
    opts: &MultiPositionOptions,
) -> Result<MultiPositionFit, MultiPositionError> {
    check_inputs(poses, gamma_mps2)?;
    let needed = opts.min_poses.max(MIN_POSES);
    if poses.len() < needed {
        return Err(MultiPositionError::TooFewPoses {
            found: poses.len(),
            needed,
        });
    }
    let problem = Problem::new(poses, gamma_mps2, opts.off_diagonal);
    let start = [0.0; PARAMETER_COUNT];
    let initial = problem.conditioning(&start);
    let acceptable = initial.condition_number <= opts.max_condition; // false for NaN
    if !acceptable {
        return Err(MultiPositionError::PosesTooAlike {
            conditioning: initial,
            limit: opts.max_condition,
        });
    }
    let (lo, hi) = bounds(&opts.bounds);
    let (p, iterations, converged) = problem.gauss_newton(start, &lo, &hi, opts.max_iterations)?;
    problem.fit(p, &lo, &hi, iterations, converged)
}

/// The conditioning of `poses` at the starting point `b = 0, E = 0` for the gauge, as checked
/// by [`calibrate_multi_position`] (γ only scales the Jacobian; any positive value works).
pub fn pose_conditioning(
    poses: &[Pose],
    gamma_mps2: f64,
    off_diagonal: OffDiagonal,
) -> Result<Conditioning, MultiPositionError> {
    check_inputs(poses, gamma_mps2)?;
    Ok(Problem::new(poses, gamma_mps2, off_diagonal).conditioning(&[0.0; PARAMETER_COUNT]))
}

fn check_inputs(poses: &[Pose], gamma_mps2: f64) -> Result<(), MultiPositionError> {
    if !(gamma_mps2.is_finite() && gamma_mps2 > 0.0) {
        return Err(MultiPositionError::Invalid(
            "gamma_mps2 must be finite and > 0",
        ));
    }
    let finite = |p: &Pose| p.mean_f_mps2.is_finite() && p.mean_f_mps2.norm() > 0.0;
    if !poses.iter().all(|p| finite(p) && !p.sigma_mps2.is_nan()) {
        return Err(MultiPositionError::Invalid(
            "every pose needs a finite, non-zero mean reading and a sigma",
        ));
    }
    Ok(())
}

fn bounds(b: &CalibrationBounds) -> ([f64; PARAMETER_COUNT], [f64; PARAMETER_COUNT]) {
    let hi: [f64; PARAMETER_COUNT] = core::array::from_fn(|i| match i / 3 {
        0 => b.max_bias_mps2.abs(),
        1 => b.max_scale_error.abs(),
        _ => b.max_off_diagonal_rad.abs(),
    });
    (hi.map(|v| -v), hi)
}

/// The least-squares problem: poses, weights, γ and gauge.
struct Problem<'a> {
    poses: &'a [Pose],
    /// 1/σ_k.
    weight: Vec<f64>,
    gamma: f64,
    gauge: OffDiagonal,
}

/// Weighted residuals and Jacobian at one parameter vector.
struct Linearised {
    r: DVector<f64>,
    j: DMatrix<f64>,
}

impl Linearised {
    fn cost(&self) -> f64 {
        self.r.norm_squared()
    }

    /// Column norms of J, the scaling of the normalised variables (0 columns stay 0).
    fn column_norms(&self) -> DVector<f64> {
        DVector::from_iterator(PARAMETER_COUNT, self.j.column_iter().map(|c| c.norm()))
    }
}

impl<'a> Problem<'a> {
    fn new(poses: &'a [Pose], gamma: f64, gauge: OffDiagonal) -> Self {
        let weight = poses
            .iter()
            .map(|p| 1.0 / p.sigma_mps2.abs().max(SIGMA_FLOOR_MPS2))
            .collect();
        Self {
            poses,
            weight,
            gamma,
            gauge,
        }
    }

    fn sensitivity(&self, p: &[f64; PARAMETER_COUNT]) -> Matrix3<f64> {
        Matrix3::identity()
            + self
                .gauge
                .error_matrix([p[3], p[4], p[5]], [p[6], p[7], p[8]])
    }

    /// Weighted residuals and Jacobian; `None` if `I + E` is singular.
    fn linearise(&self, p: &[f64; PARAMETER_COUNT]) -> Option<Linearised> {
        let m_inv = self.sensitivity(p).try_inverse()?;
        let b = Vector3::new(p[0], p[1], p[2]);
        let n = self.poses.len();
        let mut r = DVector::zeros(n);
        let mut j = DMatrix::zeros(n, PARAMETER_COUNT);
        let basis: [Matrix3<f64>; 3] = core::array::from_fn(|k| self.gauge.basis(k));
        for (k, pose) in self.poses.iter().enumerate() {
            let u = m_inv * (pose.mean_f_mps2.as_nalgebra() - b);
            let norm = u.norm();
            let w = m_inv.transpose() * (u / norm);
            let wk = self.weight[k];
            r[k] = wk * (norm - self.gamma);
            for i in 0..3 {
                j[(k, i)] = -wk * w[i];
                j[(k, 3 + i)] = -wk * w[i] * u[i];
                j[(k, 6 + i)] = -wk * w.dot(&(basis[i] * u));
            }
        }
        Some(Linearised { r, j })
    }

    fn conditioning(&self, p: &[f64; PARAMETER_COUNT]) -> Conditioning {
        let names = parameter_names(self.gauge);
        let (condition_number, weakest) = match self.linearise(p) {
            Some(lin) => normalised_condition(&lin, &names),
            None => (f64::INFINITY, Vec::new()),
        };
        let (scatter_eigenvalues, mean_direction_norm) = direction_spread(self.poses);
        Conditioning {
            poses: self.poses.len(),
            condition_number,
            scatter_eigenvalues,
            mean_direction_norm,
            weakest,
        }
    }

    /// Gauss–Newton with bounded steps; returns the parameters, iterations and convergence.
    fn gauss_newton(
        &self,
        mut p: [f64; PARAMETER_COUNT],
        lo: &[f64; PARAMETER_COUNT],
        hi: &[f64; PARAMETER_COUNT],
        max_iterations: usize,
    ) -> Result<([f64; PARAMETER_COUNT], usize, bool), MultiPositionError> {
        let mut lin = self.linearise(&p).ok_or(MultiPositionError::Singular)?;
        for iteration in 1..=max_iterations {
            let (delta, step_size) = bounded_step(&lin, &p, lo, hi)?;
            let Some((next, next_lin)) = self.damped(&p, &delta, lin.cost()) else {
                return Ok((p, iteration, true));
            };
            p = next;
            lin = next_lin;
            if step_size < 1e-6 {
                return Ok((p, iteration, true));
            }
        }
        Ok((p, max_iterations, false))
    }

    /// `p + t δ` for the largest `t = 1, ½, ¼, …` (10 halvings) that does not raise the cost.
    fn damped(
        &self,
        p: &[f64; PARAMETER_COUNT],
        delta: &[f64; PARAMETER_COUNT],
        cost: f64,
    ) -> Option<([f64; PARAMETER_COUNT], Linearised)> {
        let mut t = 1.0;
        for _ in 0..=10 {
            let trial: [f64; PARAMETER_COUNT] = core::array::from_fn(|i| p[i] + t * delta[i]);
            if let Some(lin) = self.linearise(&trial)
                && lin.cost() <= cost
            {
                return Some((trial, lin));
            }
            t *= 0.5;
        }
        None
    }

    fn fit(
        &self,
        p: [f64; PARAMETER_COUNT],
        lo: &[f64; PARAMETER_COUNT],
        hi: &[f64; PARAMETER_COUNT],
        iterations: usize,
        converged: bool,
    ) -> Result<MultiPositionFit, MultiPositionError> {
        let lin = self.linearise(&p).ok_or(MultiPositionError::Singular)?;
        let n = self.poses.len();
        let redundancy = n - PARAMETER_COUNT;
        let chi2_per_dof = (redundancy > 0).then(|| lin.cost() / redundancy as f64);
        let factor = chi2_per_dof.map_or(1.0, |c| c.max(1.0));
        let cov = (lin.j.transpose() * &lin.j)
            .try_inverse()
            .ok_or(MultiPositionError::Singular)?
            * factor;
        let covariance: [[f64; PARAMETER_COUNT]; PARAMETER_COUNT] =
            core::array::from_fn(|i| core::array::from_fn(|k| cov[(i, k)]));
        let sigma = core::array::from_fn(|i| cov[(i, i)].max(0.0).sqrt());
        let residuals_mps2 = lin.r.iter().zip(&self.weight).map(|(r, w)| r / w).collect();
        let e = self.sensitivity(&p) - Matrix3::identity();
        Ok(MultiPositionFit {
            errors: TriadErrors::from_error_matrix(&e, Vector::new(p[0], p[1], p[2])),
            off_diagonal: self.gauge,
            parameters: p,
            sigma,
            covariance,
            residuals_mps2,
            chi2_per_dof,
            redundancy,
            iterations,
            converged,
            active_bounds: active_bounds(&p, lo, hi),
            conditioning: self.conditioning(&p),
        })
    }
}

/// The bounded Gauss–Newton step δ and its size in normalised units (max |d_i δ_i|).
fn bounded_step(
    lin: &Linearised,
    p: &[f64; PARAMETER_COUNT],
    lo: &[f64; PARAMETER_COUNT],
    hi: &[f64; PARAMETER_COUNT],
) -> Result<([f64; PARAMETER_COUNT], f64), MultiPositionError> {
    let d = lin.column_norms();
    if d.iter().any(|&v| !(v > 0.0 && v.is_finite())) {
        return Err(MultiPositionError::Singular);
    }
    let scale = DMatrix::from_diagonal(&d.map(|v| 1.0 / v));
    let js = &lin.j * &scale;
    let h = js.transpose() * &js;
    let g = -(js.transpose() * &lin.r);
    let c = g.amax();
    if c == 0.0 {
        return Ok(([0.0; PARAMETER_COUNT], 0.0));
    }
    // z = D δ / c keeps every variable and datum O(1) for clarabel. The unconstrained z is at
    // most cond² ≈ 1e6 (cond ≤ 1e3); bounds far beyond cannot bind and are left out (∞).
    let far = |z: f64| {
        if z.abs() > FAR_BOUND {
            z.signum() * f64::INFINITY
        } else {
            z
        }
    };
    let zlo: Vec<f64> = (0..PARAMETER_COUNT)
        .map(|i| far((lo[i] - p[i]) * d[i] / c))
        .collect();
    let zhi: Vec<f64> = (0..PARAMETER_COUNT)
        .map(|i| far((hi[i] - p[i]) * d[i] / c))
        .collect();
    let sol = bounded_least_squares(&h, &(g / c), &zlo, &zhi)?;
    let delta = core::array::from_fn(|i| sol.x[i] * c / d[i]);
    Ok((delta, sol.x.amax() * c))
}

/// Condition number of J with unit columns and the weakest combination's parameter names.
fn normalised_condition(
    lin: &Linearised,
    names: &[&'static str; PARAMETER_COUNT],
) -> (f64, Vec<&'static str>) {
    let d = lin.column_norms();
    let zero: Vec<&'static str> = (0..PARAMETER_COUNT)
        .filter(|&i| d[i].is_nan() || d[i] <= 1e-12 * d.amax())
        .map(|i| names[i])
        .collect();
    if !zero.is_empty() || lin.j.nrows() < PARAMETER_COUNT {
        return (f64::INFINITY, zero);
    }
    let scaled = &lin.j * DMatrix::from_diagonal(&d.map(|v| 1.0 / v));
    // Eigen-decomposition of the 9×9 normal matrix: singular values are the square roots.
    let eig = SymmetricEigen::new(scaled.transpose() * scaled);
    let (mut imin, mut imax) = (0, 0);
    for (i, &l) in eig.eigenvalues.iter().enumerate() {
        if l < eig.eigenvalues[imin] {
            imin = i;
        }
        if l > eig.eigenvalues[imax] {
            imax = i;
        }
    }
    let (lmin, lmax) = (eig.eigenvalues[imin], eig.eigenvalues[imax]);
    let cond = if lmin > 0.0 {
        (lmax / lmin).sqrt()
    } else {
        f64::INFINITY
    };
    let v = eig.eigenvectors.column(imin);
    let weakest = (0..PARAMETER_COUNT)
        .filter(|&i| v[i].abs() >= 0.3)
        .map(|i| names[i])
        .collect();
    (cond, weakest)
}

/// Ascending eigenvalues of `Σ û ûᵀ / n` and `|Σ û| / n` of the unit mean readings.
fn direction_spread(poses: &[Pose]) -> ([f64; 3], f64) {
    if poses.is_empty() {
        return ([0.0; 3], 0.0);
    }
    let n = poses.len() as f64;
    let mut scatter = Matrix3::zeros();
    let mut sum = Vector3::zeros();
    for p in poses {
        let u = p.mean_f_mps2.as_nalgebra().normalize();
        scatter += u * u.transpose();
        sum += u;
    }
    let mut l: [f64; 3] = SymmetricEigen::new(scatter / n).eigenvalues.into();
    l.sort_by(f64::total_cmp);
    (l.map(|v| v.max(0.0)), sum.norm() / n)
}

fn active_bounds(
    p: &[f64; PARAMETER_COUNT],
    lo: &[f64; PARAMETER_COUNT],
    hi: &[f64; PARAMETER_COUNT],
) -> Vec<(usize, bool)> {
    (0..PARAMETER_COUNT)
        .filter_map(|i| {
            let tol = 1e-6 * (hi[i] - lo[i]);
            if hi[i] - p[i] <= tol {
                Some((i, true))
            } else if p[i] - lo[i] <= tol {
                Some((i, false))
            } else {
                None
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 14 poses of the static_calibration scenario: 6 axis poses and 8 corners.
    fn directions() -> Vec<Vector3<f64>> {
        let mut v = Vec::new();
        for i in 0..3 {
            for s in [1.0, -1.0] {
                let mut u = Vector3::zeros();
                u[i] = s;
                v.push(u);
            }
        }
        for sx in [1.0, -1.0] {
            for sy in [1.0, -1.0] {
                for sz in [1.0, -1.0] {
                    v.push(Vector3::new(sx, sy, sz).normalize());
                }
            }
        }
        v
    }

    fn truth() -> TriadErrors {
        let e = OffDiagonal::Symmetric.error_matrix([3e-4, -2e-4, 1e-4], [2e-4, -3e-4, 1.5e-4]);
        TriadErrors::from_error_matrix(&e, Vector::new(0.01, -0.02, 0.005))
    }

    fn poses(t: &TriadErrors, gamma: f64) -> Vec<Pose> {
        directions()
            .into_iter()
            .map(|u| Pose {
                mean_f_mps2: t.measure(&Vector::from_nalgebra(u * gamma)),
                sigma_mps2: 0.0,
            })
            .collect()
    }

    #[test]
    fn noiseless_poses_give_the_truth() {
        let g = 9.81;
        let t = truth();
        let fit =
            calibrate_multi_position(&poses(&t, g), g, &MultiPositionOptions::default()).unwrap();
        let want = OffDiagonal::Symmetric.parameters(&t);
        for (i, (got, want)) in fit.parameters.iter().zip(want).enumerate() {
            assert!((got - want).abs() < 1e-9, "{i}: {fit:?}");
        }
        assert!(fit.converged && fit.active_bounds.is_empty());
    }

    #[test]
    fn gauges_agree_on_gram_matrix() {
        let t = truth();
        let m = |e: &TriadErrors| {
            let m = Matrix3::identity() + e.error_matrix();
            m * m.transpose()
        };
        for g in [OffDiagonal::Symmetric, OffDiagonal::LowerTriangular] {
            let eq = g.equivalent(&t).unwrap();
            assert!(
                (m(&eq) - m(&t)).amax() < 1e-13,
                "{}",
                (m(&eq) - m(&t)).amax()
            );
            let back = g.error_matrix(
                [
                    eq.error_matrix().m11,
                    eq.error_matrix().m22,
                    eq.error_matrix().m33,
                ],
                {
                    let p = g.parameters(&eq);
                    [p[6], p[7], p[8]]
                },
            );
            assert!((back - eq.error_matrix()).amax() < 1e-15);
        }
    }

    #[test]
    fn one_direction_is_refused() {
        let g = 9.81;
        let p: Vec<Pose> = (0..12)
            .map(|_| Pose {
                mean_f_mps2: Vector::new(0.0, 0.0, -g),
                sigma_mps2: 1e-5,
            })
            .collect();
        let err = calibrate_multi_position(&p, g, &MultiPositionOptions::default()).unwrap_err();
        assert!(
            matches!(err, MultiPositionError::PosesTooAlike { .. }),
            "{err}"
        );
    }
}
