//! Accelerometer error models: the single-axis instrument of Fig. 1 (theory §1) and the error
//! model of one triad (conventions §3).
//!
//! * [`SingleAxisInstrument`]: proof mass, damper and spring, eqs. (A1)–(A6); its dynamics
//!   (ω_n, ζ_d, static gain) and its normalised output model [`AxisModel`];
//! * [`AxisModel`]: `x* = a0 + a1 (f·1sa)` (eq. (A4)) and the residual angle of servo matching
//!   to `|f|` (theory §1);
//! * [`TriadErrors`]: `f_meas = (I + E) f_true + b`, `E = diag(s) + [μ]× + N` (conventions §3),
//!   forward ([`TriadErrors::measure`]) and inverse ([`TriadErrors::correct`]).
//!
//! [`InvalidInput`] is the rejected-scalar error shared by [`crate::calibration`],
//! [`crate::vertical`] and [`crate::budget::triad`].

use nalgebra::Matrix3;

use crate::frames::{Body, Frame, Vector};
use crate::math::{abs, asin, sqrt};

/// A scalar input outside its domain: its name, its value and the requirement it failed.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("{name} = {value} is invalid: it must be {requirement}")]
pub struct InvalidInput {
    /// Name of the argument or field, with its unit suffix (e.g. `"g_mps2"`).
    pub name: &'static str,
    /// The rejected value (for a vector: its norm).
    pub value: f64,
    /// What the value must be, e.g. `"finite and > 0"`.
    pub requirement: &'static str,
}

impl InvalidInput {
    /// `value` if it is finite, else the error.
    pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64, Self> {
        Self::check(name, value, value.is_finite(), "finite")
    }

    /// `value` if it is finite and strictly positive, else the error.
    pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, Self> {
        Self::check(
            name,
            value,
            value.is_finite() && value > 0.0,
            "finite and > 0",
        )
    }

    /// `value` if it is finite and not negative, else the error.
    pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64, Self> {
        Self::check(
            name,
            value,
            value.is_finite() && value >= 0.0,
            "finite and >= 0",
        )
    }

    /// `v / |v|` if `v` is finite and non-zero, else the error (carrying `|v|`).
    pub(crate) fn unit<F: Frame>(name: &'static str, v: &Vector<F>) -> Result<Vector<F>, Self> {
        let n = v.norm();
        Self::check(name, n, n.is_finite() && n > 0.0, "finite and non-zero")?;
        Ok(*v * (1.0 / n))
    }

    fn check(
        name: &'static str,
        value: f64,
        ok: bool,
        requirement: &'static str,
    ) -> Result<f64, Self> {
        if ok {
            Ok(value)
        } else {
            Err(Self {
                name,
                value,
                requirement,
            })
        }
    }
}

/// Why a sensor-model computation has no result (theory §1, conventions §3).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SensorError {
    /// An input is outside its domain.
    #[error(transparent)]
    Invalid(#[from] InvalidInput),
    /// Servo matching `a0 + a1 |f| cos θ = |f|` has no real solution: `cos θ` would be
    /// outside [−1, 1]; for `cos θ > 1`, i.e. `a0/|f| + δa1 < 0`, the servo stops at the
    /// maximum reading (theory §1).
    #[error(
        "servo matching has no real solution: (1 - a0/|f|)/a1 = {cos_theta} is outside [-1, 1]"
    )]
    NoServoSolution {
        /// The value `(1 − a0/|f|)/a1` that `cos θ` would have to take.
        cos_theta: f64,
    },
    /// `I + E` is singular (or nearly so), so measurements cannot be corrected (conventions §3).
    #[error("I + E is singular (det = {det}): the error model cannot be inverted")]
    SingularErrorMatrix {
        /// `det(I + E)`.
        det: f64,
    },
}

// ---------------------------------------------------------------------------------------------
// Single-axis instrument, theory §1
// ---------------------------------------------------------------------------------------------

/// The single-axis instrument of Fig. 1 (theory §1, eq. (A1)): a proof mass `m` on a spring of
/// stiffness `k + Δk` with damping `c`, its displacement `x` read on a scale with zero reading
/// `x(0)`: `m p² x + c p x + k x = m (f·1sa)`.
///
/// # Examples
///
/// `single_axis_model` of `tests/data/test_vectors.json`: m = 0.01 kg, c = 1 N·s/m,
/// k = 100 N/m, Δk = 0.01 N/m, x(0) = 1e-7 m give ω_n = sqrt(k/m) = 100 rad/s,
/// ζ_d = c/(2 sqrt(km)) = 0.5, a0 = (k/m) x(0) = 1e-3 m/s² and a1 = k/(k + Δk) = 100/100.01.
///
/// ```
/// use accalign_core::sensor::{SensorError, SingleAxisInstrument};
/// use approx::assert_relative_eq;
///
/// let inst = SingleAxisInstrument::new(0.01, 1.0, 100.0, 0.01, 1e-7)?;
/// assert_relative_eq!(inst.natural_frequency_radps(), 100.0, max_relative = 1e-15);
/// assert_relative_eq!(inst.damping_ratio(), 0.5, max_relative = 1e-15);
/// assert_relative_eq!(inst.bias_mps2(), 1e-3, max_relative = 1e-14);
/// assert_relative_eq!(inst.axis_model().a1, 0.999_900_009_999_000_1, max_relative = 1e-15);
/// assert_relative_eq!(inst.scale_factor_error_first_order(), -1e-4, max_relative = 1e-14);
/// # Ok::<(), SensorError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingleAxisInstrument {
    mass_kg: f64,
    damping_nspm: f64,
    stiffness_npm: f64,
    stiffness_change_npm: f64,
    zero_reading_m: f64,
}

impl SingleAxisInstrument {
    /// Checked constructor (theory §1).
    ///
    /// * `mass_kg` — proof mass m (kg), finite and > 0;
    /// * `damping_nspm` — damping coefficient c (N·s/m), finite and ≥ 0;
    /// * `stiffness_npm` — nominal spring stiffness k (N/m), finite and > 0;
    /// * `stiffness_change_npm` — random stiffness change Δk (N/m), with `k + Δk > 0`;
    /// * `zero_reading_m` — zero reading of the scale x(0) (m), finite.
    pub fn new(
        mass_kg: f64,
        damping_nspm: f64,
        stiffness_npm: f64,
        stiffness_change_npm: f64,
        zero_reading_m: f64,
    ) -> Result<Self, SensorError> {
        InvalidInput::finite("stiffness_change_npm", stiffness_change_npm)?;
        InvalidInput::positive(
            "stiffness_npm + stiffness_change_npm",
            stiffness_npm + stiffness_change_npm,
        )?;
        Ok(Self {
            mass_kg: InvalidInput::positive("mass_kg", mass_kg)?,
            damping_nspm: InvalidInput::non_negative("damping_nspm", damping_nspm)?,
            stiffness_npm: InvalidInput::positive("stiffness_npm", stiffness_npm)?,
            stiffness_change_npm,
            zero_reading_m: InvalidInput::finite("zero_reading_m", zero_reading_m)?,
        })
    }

    /// Undamped natural frequency `ω_n = sqrt(k/m)` (rad/s) of the nominal instrument
    /// (theory §1, dynamics of (A1)).
    pub fn natural_frequency_radps(&self) -> f64 {
        sqrt(self.stiffness_npm / self.mass_kg)
    }

    /// Damping ratio `ζ_d = c / (2 sqrt(k m))` (dimensionless) (theory §1).
    pub fn damping_ratio(&self) -> f64 {
        self.damping_nspm / (2.0 * sqrt(self.stiffness_npm * self.mass_kg))
    }

    /// Nominal static gain `m/k` (m of displacement per m/s² of `f·1sa`, i.e. s²)
    /// (theory §1, eq. (A2)).
    pub fn static_gain_m_per_mps2(&self) -> f64 {
        self.mass_kg / self.stiffness_npm
    }

    /// Steady-state displacement `x = m (f·1sa)/(k + Δk) + x(0)` (m) for a constant
    /// `f_along_axis_mps2 = f·1sa` (m/s²) (theory §1, eq. (A3)).
    pub fn steady_state_output_m(&self, f_along_axis_mps2: f64) -> f64 {
        self.mass_kg * f_along_axis_mps2 / (self.stiffness_npm + self.stiffness_change_npm)
            + self.zero_reading_m
    }

    /// Zero offset of the normalised output `a0 = (k/m) x(0)` (m/s²) (theory §1, eq. (A5)).
    pub fn bias_mps2(&self) -> f64 {
        self.zero_reading_m / self.static_gain_m_per_mps2()
    }

    /// Exact scale-factor error `δa1 = k/(k + Δk) − 1 = −Δk/(k + Δk)` (dimensionless)
    /// (theory §1, eq. (A6)), computed without cancellation.
    pub fn scale_factor_error(&self) -> f64 {
        -self.stiffness_change_npm / (self.stiffness_npm + self.stiffness_change_npm)
    }

    /// First-order scale-factor error `δa1 ≈ −Δk/k` (dimensionless) (theory §1, eq. (A6)).
    pub fn scale_factor_error_first_order(&self) -> f64 {
        -self.stiffness_change_npm / self.stiffness_npm
    }

    /// The exact normalised output model, `a0 = (k/m) x(0)`, `a1 = k/(k + Δk)`
    /// (theory §1, eqs. (A4), (A5)).
    pub fn axis_model(&self) -> AxisModel {
        AxisModel::from_scale_error(self.bias_mps2(), self.scale_factor_error())
    }

    /// The first-order normalised output model, `a0 = (k/m) x(0)`, `a1 ≈ 1 − Δk/k`
    /// (theory §1, eq. (A5)).
    pub fn axis_model_first_order(&self) -> AxisModel {
        AxisModel::from_scale_error(self.bias_mps2(), self.scale_factor_error_first_order())
    }
}

/// Normalised output model of one accelerometer axis, `x* = a0 + a1 (f·1sa)` (theory §1,
/// eq. (A4); conventions §3 per-axis view: `a1 = 1 + s`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AxisModel {
    /// Zero offset (bias) `a0` (m/s²).
    pub a0_mps2: f64,
    /// Scale factor `a1` (dimensionless), nominally 1.
    pub a1: f64,
}

impl Default for AxisModel {
    fn default() -> Self {
        Self::IDEAL
    }
}

impl AxisModel {
    /// The error-free axis: `a0 = 0`, `a1 = 1`.
    pub const IDEAL: Self = Self {
        a0_mps2: 0.0,
        a1: 1.0,
    };

    /// From the bias `a0_mps2` (m/s²) and the scale-factor error `δa1` (dimensionless):
    /// `a1 = 1 + δa1` (theory §1, eq. (A6)).
    pub fn from_scale_error(a0_mps2: f64, delta_a1: f64) -> Self {
        Self {
            a0_mps2,
            a1: 1.0 + delta_a1,
        }
    }

    /// Scale-factor error `δa1 = a1 − 1` (dimensionless) (theory §1, eq. (A6)).
    pub fn scale_factor_error(&self) -> f64 {
        self.a1 - 1.0
    }

    /// Normalised output `x* = a0 + a1 f_along_axis` (m/s²) for the projection
    /// `f_along_axis_mps2 = f·1sa` (m/s²) (theory §1, eq. (A4)).
    pub fn output_mps2(&self, f_along_axis_mps2: f64) -> f64 {
        self.a0_mps2 + self.a1 * f_along_axis_mps2
    }

    /// Normalised output `x* = a0 + a1 (f·1sa)` (m/s²) for a specific force `f` (m/s²) and a
    /// sensitive-axis direction in the same frame (normalised here; it must be non-zero)
    /// (theory §1, eq. (A4)).
    pub fn reading_mps2<F: Frame>(
        &self,
        f: &Vector<F>,
        sensitive_axis: &Vector<F>,
    ) -> Result<f64, SensorError> {
        let axis = InvalidInput::unit("sensitive_axis", sensitive_axis)?;
        Ok(self.output_mps2(f.dot(&axis)))
    }

    /// Exact residual angle (rad) of servo matching the axis to `f` by nulling `x* − |f|`:
    /// `θ_res = arccos[(1 − a0/|f|)/a1]` (theory §1), evaluated without cancellation as
    /// `2 asin(sqrt((a0/|f| + δa1)/(2 a1)))`. `f_norm_mps2 = |f|` (m/s²) must be > 0 and
    /// `a1 > 0`; [`SensorError::NoServoSolution`] when there is no real solution.
    ///
    /// # Examples
    ///
    /// No bias and a scale-factor error of 1e-4: `θ_res = arccos(1/1.0001)` ≈ `sqrt(2e-4)` =
    /// 0.0141 rad, a 1e-4 error made a 49′ angle error by the square-root law.
    ///
    /// ```
    /// use accalign_core::sensor::{AxisModel, SensorError};
    /// use approx::assert_relative_eq;
    ///
    /// let axis = AxisModel::from_scale_error(0.0, 1e-4);
    /// let theta = axis.servo_residual_angle_rad(9.80665)?;
    /// assert_relative_eq!(theta, (1.0f64 / 1.0001).acos(), max_relative = 1e-10);
    /// let approx_theta = axis.servo_residual_angle_approx_rad(9.80665)?;
    /// assert_relative_eq!(approx_theta, 2e-4f64.sqrt(), max_relative = 1e-12);
    /// # Ok::<(), SensorError>(())
    /// ```
    pub fn servo_residual_angle_rad(&self, f_norm_mps2: f64) -> Result<f64, SensorError> {
        let one_minus_cos = self.servo_one_minus_cos(f_norm_mps2)?;
        Ok(2.0 * asin(sqrt(0.5 * one_minus_cos)))
    }

    /// Small-angle residual servo angle `θ_res ≈ sqrt(2 (a0/|f| + δa1))` (rad) (theory §1), the
    /// square-root law that makes matching to `|f|` inaccurate. Same domain as
    /// [`Self::servo_residual_angle_rad`].
    pub fn servo_residual_angle_approx_rad(&self, f_norm_mps2: f64) -> Result<f64, SensorError> {
        let one_minus_cos = self.servo_one_minus_cos(f_norm_mps2)?;
        Ok(sqrt(2.0 * one_minus_cos * self.a1))
    }

    /// `1 − cos θ_res = (a0/|f| + δa1)/a1`, checked to lie in [0, 2].
    fn servo_one_minus_cos(&self, f_norm_mps2: f64) -> Result<f64, SensorError> {
        let f = InvalidInput::positive("f_norm_mps2", f_norm_mps2)?;
        let a1 = InvalidInput::positive("a1", self.a1)?;
        let a0 = InvalidInput::finite("a0_mps2", self.a0_mps2)?;
        let one_minus_cos = (a0 / f + self.scale_factor_error()) / a1;
        if (0.0..=2.0).contains(&one_minus_cos) {
            Ok(one_minus_cos)
        } else {
            Err(SensorError::NoServoSolution {
                cos_theta: 1.0 - one_minus_cos,
            })
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Triad error model, conventions §3
// ---------------------------------------------------------------------------------------------

/// Non-orthogonality `N` of a triad (rad): the symmetric, zero-diagonal part of `E`
/// (conventions §3), `N = [[0, xy, xz], [xy, 0, yz], [xz, yz, 0]]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NonOrthogonality {
    /// `N_xy = N_yx` (rad).
    pub xy_rad: f64,
    /// `N_xz = N_zx` (rad).
    pub xz_rad: f64,
    /// `N_yz = N_zy` (rad).
    pub yz_rad: f64,
}

/// The error parameters of one triad, in its body axes (conventions §3):
///
/// ```text
/// f_meas = (I + E) f_true + b,     E = diag(s) + [μ]× + N
/// ```
///
/// with `[μ]×` the skew matrix of `μ` (`[μ]× f = μ × f`) and `N` symmetric with a zero
/// diagonal. Row `i` of `I + E` is the sensitive axis of instrument `i` scaled by its scale
/// factor `a1_i = 1 + s_i` (theory §1). The default has no error.
///
/// # Examples
///
/// A level triad at rest (true `f = (0, 0, −9.8)` m/s²) with a z scale error of 1e-3, a z
/// bias of 0.01 m/s² and a mounting rotation of 1 mrad about x: by hand
/// `f_z = −9.8 · 1.001 + 0.01` and `f_y = (μ × f)_y = −μ_x f_z = 9.8e-3` m/s²;
/// [`TriadErrors::correct`] undoes it.
///
/// ```
/// use accalign_core::frames::{Body, Vector};
/// use accalign_core::sensor::{SensorError, TriadErrors};
/// use approx::{assert_abs_diff_eq, assert_relative_eq};
///
/// let errors = TriadErrors {
///     bias_mps2: Vector::new(0.0, 0.0, 0.01), // m/s²
///     scale_error: [0.0, 0.0, 1e-3],
///     misalignment_rad: Vector::new(1e-3, 0.0, 0.0),
///     ..TriadErrors::default()
/// };
/// let f_true = Vector::<Body>::new(0.0, 0.0, -9.8);
/// let f_meas = errors.measure(&f_true);
/// assert_relative_eq!(f_meas.z(), -9.8 * 1.001 + 0.01, max_relative = 1e-15);
/// assert_relative_eq!(f_meas.y(), 9.8e-3, max_relative = 1e-14);
/// assert_abs_diff_eq!((errors.correct(&f_meas)? - f_true).norm(), 0.0, epsilon = 1e-14);
/// # Ok::<(), SensorError>(())
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TriadErrors {
    /// Bias `b` (m/s²), body FRD axes.
    pub bias_mps2: Vector<Body>,
    /// Scale-factor errors `s = (δa1_x, δa1_y, δa1_z)` (dimensionless).
    pub scale_error: [f64; 3],
    /// Mounting rotation `μ` (rad, small angles), body FRD axes: the antisymmetric part of `E`.
    pub misalignment_rad: Vector<Body>,
    /// Non-orthogonality `N` (rad): the symmetric off-diagonal part of `E`.
    pub non_orthogonality: NonOrthogonality,
}

/// Relative threshold below which `I + E` counts as singular: `|det| ≤ 1e-12 ‖I + E‖_F³`.
const SINGULAR_REL_TOL: f64 = 1e-12;

impl TriadErrors {
    /// The error matrix `E = diag(s) + [μ]× + N` (dimensionless) (conventions §3).
    pub fn error_matrix(&self) -> Matrix3<f64> {
        let [sx, sy, sz] = self.scale_error;
        let (mx, my, mz) = (
            self.misalignment_rad.x(),
            self.misalignment_rad.y(),
            self.misalignment_rad.z(),
        );
        let NonOrthogonality {
            xy_rad: nxy,
            xz_rad: nxz,
            yz_rad: nyz,
        } = self.non_orthogonality;
        #[rustfmt::skip]
        let e = Matrix3::new(
            sx,       nxy - mz, nxz + my,
            nxy + mz, sy,       nyz - mx,
            nxz - my, nyz + mx, sz,
        );
        e
    }

    /// Splits a general error matrix `E` (dimensionless) into its parts (conventions §3): the
    /// diagonal `s`, the antisymmetric part `[μ]× = (E − Eᵀ)/2` and the symmetric off-diagonal
    /// part `N = (E + Eᵀ)/2 − diag(s)`; `bias_mps2` is the bias `b` (m/s²). Inverse of
    /// [`Self::error_matrix`].
    pub fn from_error_matrix(e: &Matrix3<f64>, bias_mps2: Vector<Body>) -> Self {
        let half = |a: f64, b: f64| 0.5 * (a + b);
        Self {
            bias_mps2,
            scale_error: [e.m11, e.m22, e.m33],
            misalignment_rad: Vector::new(
                half(e.m32, -e.m23),
                half(e.m13, -e.m31),
                half(e.m21, -e.m12),
            ),
            non_orthogonality: NonOrthogonality {
                xy_rad: half(e.m12, e.m21),
                xz_rad: half(e.m13, e.m31),
                yz_rad: half(e.m23, e.m32),
            },
        }
    }

    /// Applies the errors to a true specific force (m/s², body axes):
    /// `f_meas = (I + E) f_true + b` (conventions §3), noise excluded.
    pub fn measure(&self, f_true: &Vector<Body>) -> Vector<Body> {
        Vector::from_nalgebra(self.sensitivity_matrix() * f_true.as_nalgebra()) + self.bias_mps2
    }

    /// Removes the errors from a measured specific force (m/s², body axes):
    /// `f_true = (I + E)^-1 (f_meas − b)` (conventions §3, "apply calibration").
    /// [`SensorError::SingularErrorMatrix`] if `I + E` is singular.
    pub fn correct(&self, f_meas: &Vector<Body>) -> Result<Vector<Body>, SensorError> {
        Ok(self.correction()?.apply(f_meas))
    }

    /// The inverse model, precomputed for correcting many samples (conventions §3).
    /// [`SensorError::SingularErrorMatrix`] if `I + E` is singular, i.e.
    /// `|det(I + E)| ≤ 1e-12 ‖I + E‖_F³`; [`SensorError::Invalid`] if a parameter is not finite.
    pub fn correction(&self) -> Result<TriadCorrection, SensorError> {
        InvalidInput::finite("|bias_mps2|", self.bias_mps2.norm())?;
        let m = self.sensitivity_matrix();
        let norm = InvalidInput::finite("|I + E|", m.norm())?;
        let det = m.determinant();
        match m.try_inverse() {
            Some(inverse) if abs(det) > SINGULAR_REL_TOL * norm * norm * norm => {
                Ok(TriadCorrection {
                    inverse,
                    bias_mps2: self.bias_mps2,
                })
            }
            _ => Err(SensorError::SingularErrorMatrix { det }),
        }
    }

    /// `I + E`: row `i` is instrument `i`'s sensitive axis times its scale factor.
    fn sensitivity_matrix(&self) -> Matrix3<f64> {
        Matrix3::identity() + self.error_matrix()
    }
}

/// The inverse of a [`TriadErrors`] model, `f_true = (I + E)^-1 (f_meas − b)` (conventions §3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriadCorrection {
    inverse: Matrix3<f64>,
    bias_mps2: Vector<Body>,
}

impl TriadCorrection {
    /// The corrected specific force `(I + E)^-1 (f_meas − b)` (m/s², body axes) of a measured
    /// one (m/s², body axes) (conventions §3).
    pub fn apply(&self, f_meas: &Vector<Body>) -> Vector<Body> {
        Vector::from_nalgebra(self.inverse * (*f_meas - self.bias_mps2).as_nalgebra())
    }
}
