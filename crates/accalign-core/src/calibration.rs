//! Two-position calibration of one accelerometer axis and the accuracy of setting its
//! sensitive axis normal to gravity (theory §2).
//!
//! With `1sa` first along `g`, then opposite to it, the normalised readings are
//! `x1 = a0 + a1 |g|` and `x2 = a0 − a1 |g|`, so `a0 = (x1 + x2)/2` (B1) and
//! `a1 = (x1 − x2)/(2|g|)` (B2). All readings are normalised outputs `x*` in m/s² (theory §1).

use crate::math::{sin, sqrt};
use crate::sensor::{AxisModel, InvalidInput};

/// Why a calibration computation has no result (theory §2).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CalibrationError {
    /// An input is outside its domain.
    #[error(transparent)]
    Invalid(#[from] InvalidInput),
    /// The two readings are equal, so the scale factor would be zero: the positions were not
    /// opposite or the instrument does not respond.
    #[error("two-position readings are equal ({reading_mps2} m/s^2): the scale factor would be 0")]
    DegenerateReadings {
        /// The common reading (m/s²).
        reading_mps2: f64,
    },
}

/// Bias and scale factor from the two readings (theory §2, eqs. (B1), (B2)):
/// `a0 = (x1 + x2)/2` (m/s²), `a1 = (x1 − x2)/(2|g|)`.
///
/// * `x_along_g_mps2` — normalised reading `x1` (m/s²) with `1sa` along `g`;
/// * `x_against_g_mps2` — normalised reading `x2` (m/s²) with `1sa` opposite to `g`;
/// * `g_mps2` — local gravity magnitude |g| (m/s²), > 0.
///
/// ```
/// use accalign_core::calibration::two_position;
/// let m = two_position(9.8081209975, -9.8071403325, 9.80665).unwrap();
/// assert!((m.a0_mps2 - 4.903325e-4).abs() < 1e-15);
/// assert!((m.a1 - 1.0001).abs() < 1e-15);
/// ```
pub fn two_position(
    x_along_g_mps2: f64,
    x_against_g_mps2: f64,
    g_mps2: f64,
) -> Result<AxisModel, CalibrationError> {
    let x1 = InvalidInput::finite("x_along_g_mps2", x_along_g_mps2)?;
    let x2 = InvalidInput::finite("x_against_g_mps2", x_against_g_mps2)?;
    let g = InvalidInput::positive("g_mps2", g_mps2)?;
    if x1 == x2 {
        return Err(CalibrationError::DegenerateReadings { reading_mps2: x1 });
    }
    Ok(AxisModel {
        a0_mps2: 0.5 * (x1 + x2),
        a1: (x1 - x2) / (2.0 * g),
    })
}

/// One-sigma uncertainty of a two-position calibration (theory §2).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TwoPositionSigma {
    /// `σ_a0 = σ_x/√2` (m/s²).
    pub a0_mps2: f64,
    /// `σ_a1 = σ_x/(√2 |g|)` (dimensionless).
    pub a1: f64,
}

/// One-sigma uncertainty of `a0` and `a1` from independent reading noise `σ_x` (m/s², 1σ,
/// the same in both positions) and gravity `g_mps2` = |g| (m/s², > 0) (theory §2):
/// `σ_a0 = σ_x/√2`, `σ_a1 = σ_x/(√2 |g|)`.
pub fn two_position_sigma(
    sigma_x_mps2: f64,
    g_mps2: f64,
) -> Result<TwoPositionSigma, CalibrationError> {
    let sx = InvalidInput::non_negative("sigma_x_mps2", sigma_x_mps2)?;
    let g = InvalidInput::positive("g_mps2", g_mps2)?;
    let a0_mps2 = sx * core::f64::consts::FRAC_1_SQRT_2;
    Ok(TwoPositionSigma {
        a0_mps2,
        a1: a0_mps2 / g,
    })
}

/// Relative projection error `1 − cos α` (dimensionless) of a reading whose axis is `alpha_rad`
/// (rad) off the intended direction (theory §2: the instrument reads `|g| cos α`; ≈ α²/2, so
/// 1 mrad gives 5e-7). Evaluated as `2 sin²(α/2)`, free of cancellation. In a two-position
/// calibration with the same α in both positions this is the relative error of `a1`; `a0` is
/// unaffected.
pub fn projection_error(alpha_rad: f64) -> f64 {
    let s = sin(0.5 * alpha_rad);
    2.0 * s * s
}

/// Accuracy (rad, 1σ) of setting `1sa` normal to `g` by nulling `x* − â0`, counting only the
/// calibration uncertainty of the bias: `δ = σ_a0/(a1 |g|)` (theory §2).
///
/// * `sigma_a0_mps2` — 1σ of the bias estimate â0 (m/s²), ≥ 0;
/// * `a1` — scale factor (dimensionless), > 0;
/// * `g_mps2` — |g| (m/s²), > 0.
///
/// The paper's 3.5e-4 mrad (< 0.1″) is this value; see
/// [`null_orientation_accuracy_with_reading_noise_rad`] for the honest figure.
pub fn null_orientation_accuracy_rad(
    sigma_a0_mps2: f64,
    a1: f64,
    g_mps2: f64,
) -> Result<f64, CalibrationError> {
    null_orientation_accuracy_with_reading_noise_rad(sigma_a0_mps2, 0.0, a1, g_mps2)
}

/// Accuracy (rad, 1σ) of setting `1sa` normal to `g` when the null reading itself has noise
/// `sigma_null_mps2` (m/s², 1σ, ≥ 0): `δ = sqrt(σ_a0² + σ_null²)/(a1 |g|)` (theory §2, caveat
/// \[E\]: with the paper's numbers 0.126″, not < 0.1″). Other arguments as in
/// [`null_orientation_accuracy_rad`].
pub fn null_orientation_accuracy_with_reading_noise_rad(
    sigma_a0_mps2: f64,
    sigma_null_mps2: f64,
    a1: f64,
    g_mps2: f64,
) -> Result<f64, CalibrationError> {
    let sa0 = InvalidInput::non_negative("sigma_a0_mps2", sigma_a0_mps2)?;
    let sn = InvalidInput::non_negative("sigma_null_mps2", sigma_null_mps2)?;
    let a1 = InvalidInput::positive("a1", a1)?;
    let g = InvalidInput::positive("g_mps2", g_mps2)?;
    Ok(sqrt(sa0 * sa0 + sn * sn) / (a1 * g))
}
