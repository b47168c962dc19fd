//! Mean-square total direction error of a triad of three orthogonal accelerometers
//! (theory §4, conclusion 2).
//!
//! Each instrument `i` has a misaligned sensitive axis `e_i + δ_i` (`δ_i ⟂ e_i`), a bias `a0_i`
//! and a scale-factor error `δa1_i`, all independent with zero mean. For a specific force along
//! the unit direction `u = (cos γ1, cos γ2, cos γ3)` in triad axes, the rms angle between the
//! indicated and the true direction is, to first order, `σ² = A + B F(γ)` with the orientation
//! function `F(γ) = 3 (c1²c2² + c2²c3² + c3²c1²)` (0 along an axis, 1 on a cube diagonal) and
//! `A`, `B` set by the [`DirectionErrorModel`].

use crate::frames::{Body, Vector};
use crate::math::{acos, sqrt};
use crate::sensor::InvalidInput;

/// Why a direction-error computation has no result (theory §4).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TriadError {
    /// An input is outside its domain (negative sigma, zero direction, non-finite value).
    #[error(transparent)]
    Invalid(#[from] InvalidInput),
}

/// One-sigma instrument errors of the triad, the same for its three axes (theory §4.1).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TriadSigmas {
    /// σ_sa (rad): misalignment between mark and sensitive axis. The rms of the total angle
    /// for [`DirectionErrorModel::PhysicalTotalAngle`] (the paper's definition), of each of its
    /// two components for [`DirectionErrorModel::PhysicalPerComponent`].
    pub sigma_sa_rad: f64,
    /// σ_a0: bias, as a fraction of |f| = g (dimensionless, "in g").
    pub sigma_a0_g: f64,
    /// σ_a1: scale-factor error (dimensionless).
    pub sigma_a1: f64,
}

/// Which closed form of σ²(γ) to use (theory §4). All are `σ² = A + B F(γ)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum DirectionErrorModel {
    /// Physical, σ_sa the rms total misalignment angle (theory §4.1, Monte-Carlo verified):
    /// `σ² = σ_sa² + 2σ_a0² + (2σ_a1² − σ_sa²) F/3`.
    #[default]
    PhysicalTotalAngle,
    /// Physical, σ_sa the rms of each misalignment component (theory §4.1):
    /// `σ² = 2σ_sa² + 2σ_a0² + (2/3)(σ_a1² − σ_sa²) F`.
    PhysicalPerComponent,
    /// Paper-compatible (P1), reproduces the printed 0.141 / 0.173 mrad but is not physically
    /// derived (theory §4.2): `σ² = σ_sa² + 4σ_a0² + σ_a1² F`.
    PaperP1,
    /// Documented variant (P2), bias ignored (theory §4.2): `σ² = 2σ_sa² + σ_a1² F`.
    PaperP2,
    /// Documented variant (P3) (theory §4.2): `σ² = 1.5σ_sa² + 2σ_a0² + σ_a1² F`.
    PaperP3,
}

impl DirectionErrorModel {
    /// The coefficients `(A, B)` (rad²) of `σ² = A + B F(γ)` for the given sigmas, which must
    /// be finite and ≥ 0 (theory §4).
    pub fn coefficients_rad2(&self, s: &TriadSigmas) -> Result<(f64, f64), TriadError> {
        let sa = InvalidInput::non_negative("sigma_sa_rad", s.sigma_sa_rad)?;
        let a0 = InvalidInput::non_negative("sigma_a0_g", s.sigma_a0_g)?;
        let a1 = InvalidInput::non_negative("sigma_a1", s.sigma_a1)?;
        let (sa2, a02, a12) = (sa * sa, a0 * a0, a1 * a1);
        Ok(match self {
            Self::PhysicalTotalAngle => (sa2 + 2.0 * a02, (2.0 * a12 - sa2) / 3.0),
            Self::PhysicalPerComponent => (2.0 * sa2 + 2.0 * a02, 2.0 * (a12 - sa2) / 3.0),
            Self::PaperP1 => (sa2 + 4.0 * a02, a12),
            Self::PaperP2 => (2.0 * sa2, a12),
            Self::PaperP3 => (1.5 * sa2 + 2.0 * a02, a12),
        })
    }
}

/// Direction cosines `(cos γ1, cos γ2, cos γ3)` of `direction` (any length, finite and
/// non-zero) in triad axes (theory §4).
pub fn direction_cosines(direction: &Vector<Body>) -> Result<[f64; 3], TriadError> {
    Ok(InvalidInput::unit("direction", direction)?.to_array())
}

/// Angles `γ_i` (rad, in [0, π]) between `direction` and the triad axes (theory §4).
pub fn direction_angles_rad(direction: &Vector<Body>) -> Result<[f64; 3], TriadError> {
    Ok(direction_cosines(direction)?.map(acos))
}

/// `S4 = Σ cos⁴γ_i` (dimensionless, in [1/3, 1]) of `direction` (theory §4.1).
pub fn sum_cos4(direction: &Vector<Body>) -> Result<f64, TriadError> {
    Ok(direction_cosines(direction)?
        .iter()
        .map(|c| c * c * c * c)
        .sum())
}

/// Orientation function `F(γ) = 3 (c1²c2² + c2²c3² + c3²c1²) = (3/2)(1 − S4)` (dimensionless,
/// in [0, 1]) of `direction`, normalised here (theory §4.1): 0 along an instrument axis, 1 on
/// the eight cube diagonals.
pub fn orientation_function(direction: &Vector<Body>) -> Result<f64, TriadError> {
    let [a, b, c] = direction_cosines(direction)?.map(|c| c * c);
    Ok(3.0 * (a * b + b * c + c * a))
}

/// Mean-square direction error `σ²` (rad²) of the triad for a specific force along
/// `direction` (triad axes, any length) (theory §4).
pub fn direction_error_variance_rad2(
    sigmas: &TriadSigmas,
    direction: &Vector<Body>,
    model: DirectionErrorModel,
) -> Result<f64, TriadError> {
    let (a, b) = model.coefficients_rad2(sigmas)?;
    Ok(a + b * orientation_function(direction)?)
}

/// Rms total direction error `σ` (rad) of the triad for a specific force along `direction`
/// (triad axes, any length): the theory's `sigma_total(σ_sa, σ_a0, σ_a1, u, model)` (§4).
///
/// ```
/// use accalign_core::budget::triad::{direction_error_rad, DirectionErrorModel, TriadSigmas};
/// use accalign_core::frames::{Body, Vector};
/// let s = TriadSigmas { sigma_sa_rad: 1e-4, sigma_a0_g: 5e-5, sigma_a1: 1e-4 };
/// let axis = Vector::<Body>::new(1.0, 0.0, 0.0);
/// let sigma = direction_error_rad(&s, &axis, DirectionErrorModel::default()).unwrap();
/// assert!((sigma - 1.2247448713915891e-4).abs() < 1e-16);
/// ```
pub fn direction_error_rad(
    sigmas: &TriadSigmas,
    direction: &Vector<Body>,
    model: DirectionErrorModel,
) -> Result<f64, TriadError> {
    Ok(sqrt(direction_error_variance_rad2(
        sigmas, direction, model,
    )?))
}

/// Where an extreme of σ(γ) occurs (theory §4.1–4.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ExtremeOrientation {
    /// Along any instrument axis, γ = (0°, 90°, 90°): F = 0.
    Axis,
    /// Along any of the eight cube diagonals, γ_i = 54.7356° or 125.2644°: F = 1.
    CubeDiagonal,
    /// σ does not depend on the orientation (B = 0, e.g. 2σ_a1² = σ_sa² in the total-angle
    /// model).
    Everywhere,
}

impl ExtremeOrientation {
    /// One direction (unit, triad axes) where the extreme occurs: the x axis for
    /// [`Self::Axis`] and [`Self::Everywhere`], `(1, 1, 1)/√3` for [`Self::CubeDiagonal`].
    pub fn representative_direction(&self) -> Vector<Body> {
        match self {
            Self::CubeDiagonal => {
                let c = 1.0 / sqrt(3.0);
                Vector::new(c, c, c)
            }
            Self::Axis | Self::Everywhere => Vector::new(1.0, 0.0, 0.0),
        }
    }
}

/// One extreme of σ(γ) over all orientations (theory §4).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SigmaExtreme {
    /// The extreme value of σ (rad).
    pub sigma_rad: f64,
    /// Where it occurs.
    pub orientation: ExtremeOrientation,
}

/// The smallest and largest σ(γ) over all orientations (theory §4).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SigmaRange {
    /// σ_min and where it occurs.
    pub min: SigmaExtreme,
    /// σ_max and where it occurs.
    pub max: SigmaExtreme,
}

/// σ_min and σ_max (rad) over all orientations and where they occur (theory §4.1–4.2). Since
/// `σ² = A + B F` with F in [0, 1], the extremes are along an axis (F = 0) and on a cube
/// diagonal (F = 1): for B > 0 (total-angle model: 2σ_a1² > σ_sa²) the minimum is along an
/// axis, for B < 0 on the diagonal, for B = 0 σ is constant.
pub fn direction_error_range(
    sigmas: &TriadSigmas,
    model: DirectionErrorModel,
) -> Result<SigmaRange, TriadError> {
    let (a, b) = model.coefficients_rad2(sigmas)?;
    let axis = SigmaExtreme {
        sigma_rad: sqrt(a),
        orientation: ExtremeOrientation::Axis,
    };
    let diagonal = SigmaExtreme {
        sigma_rad: sqrt(a + b),
        orientation: ExtremeOrientation::CubeDiagonal,
    };
    Ok(if b > 0.0 {
        SigmaRange {
            min: axis,
            max: diagonal,
        }
    } else if b < 0.0 {
        SigmaRange {
            min: diagonal,
            max: axis,
        }
    } else {
        let everywhere = SigmaExtreme {
            orientation: ExtremeOrientation::Everywhere,
            ..axis
        };
        SigmaRange {
            min: everywhere,
            max: everywhere,
        }
    })
}
