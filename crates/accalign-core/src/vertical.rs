//! True vs apparent vertical (theory §3, eq. (1)) and the error Γ of a tilted vertical
//! accelerometer from the horizontal specific force (theory §7, conclusion 5).
//!
//! Signs follow conventions §1: in NED a triad at rest reads `f^n = −g^n`, so the apparent
//! vertical angle θ is the angle between `f` and `−g` (the paper's "f = g at rest", NEU
//! components). Only the horizontal specific force `(γζ + D1, γη + D2)` tilts `f`; the
//! vertical motion term D changes `|f|` but not its direction (theory §3).

use crate::frames::{Body, Frame, Ned, Vector};
use crate::gravity::Deflection;
use crate::math::{abs, acos, atan2, hypot, sin, sqrt};
use crate::motion::DTerms;
use crate::sensor::InvalidInput;

/// Why a vertical-angle computation has no result (theory §3, §7).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum VerticalError {
    /// An input is outside its domain.
    #[error(transparent)]
    Invalid(#[from] InvalidInput),
    /// The paper's eq. (1) `arccos(f_z/g)` is undefined because `|f_z/g| > 1`.
    #[error("arccos(f_z/g) is undefined: f_z/g = {ratio}")]
    OutsideArccosDomain {
        /// The ratio `f_z/g`.
        ratio: f64,
    },
}

/// Exact apparent-vertical angle θ (rad, in [0, π]) between the specific force `f` (m/s²) and
/// the reaction to gravity `−g`, `g` (m/s²) the gravity vector in the same frame, e.g.
/// [`crate::gravity::gravity_ned`] (theory §3, conventions §1):
/// `θ = atan2(|g × f|, −g·f)`, the robust form of `cos θ = (g·f)/(|g||f|)` with the paper's
/// `f = g` at rest. Both vectors must be finite and non-zero.
///
/// ```
/// use accalign_core::frames::{Ned, Vector};
/// use accalign_core::vertical::apparent_vertical_angle_rad;
/// let g = Vector::<Ned>::new(0.0, 0.0, 9.80665);
/// let f = Vector::<Ned>::new(0.05, 0.0, -9.70);
/// let theta = apparent_vertical_angle_rad(&f, &g).unwrap();
/// assert!((theta - 5.154593522540471e-3).abs() < 1e-15);
/// ```
pub fn apparent_vertical_angle_rad<F: Frame>(
    f: &Vector<F>,
    g: &Vector<F>,
) -> Result<f64, VerticalError> {
    let f = InvalidInput::unit("f_mps2", f)?;
    let up = -InvalidInput::unit("g_mps2", g)?;
    Ok(atan2(up.cross(&f).norm(), up.dot(&f)))
}

/// Small-angle tilt of `f` (m/s², NED) from the ellipsoid normal, `θ ≈ sqrt(f_N² + f_E²)/|f|`
/// (rad) (theory §3, the recommended small-angle form: it is `sin θ` exactly). `f` must be
/// finite and non-zero.
///
/// # Examples
///
/// The second case of `apparent_vertical_angle` in `tests/data/test_vectors.json`,
/// f = (0.05, 0, 9.70) m/s² north, east, up: 0.005154570696454762 rad.
///
/// ```
/// use accalign_core::frames::{Ned, Vector};
/// use accalign_core::vertical::apparent_vertical_angle_small_rad;
/// use approx::assert_relative_eq;
///
/// let theta = apparent_vertical_angle_small_rad(&Vector::<Ned>::new(0.05, 0.0, -9.70))?;
/// assert_relative_eq!(theta, 5.154_570_696_454_762e-3, max_relative = 1e-14);
/// # Ok::<(), accalign_core::vertical::VerticalError>(())
/// ```
pub fn apparent_vertical_angle_small_rad(f: &Vector<Ned>) -> Result<f64, VerticalError> {
    let norm = InvalidInput::positive("|f_mps2|", f.norm())?;
    Ok(horizontal_specific_force_mps2(f) / norm)
}

/// Small-angle tilt `θ ≈ sqrt(f_N² + f_E²)/g` (rad) of `f` (m/s², NED) over the gravity
/// magnitude `g_mps2` (m/s², > 0) (theory §3, the brief's form, equal to
/// [`apparent_vertical_angle_small_rad`] only if `|f| = g`). With the motion term `D^n` as
/// `f` it is the tilt caused by base motion, `sqrt(D1² + D2²)/g`; with the compensation
/// residual `δD^n`, the remaining angle `sqrt(δD1² + δD2²)/g` (theory §9, conclusion 4).
pub fn apparent_vertical_angle_small_over_g_rad(
    f: &Vector<Ned>,
    g_mps2: f64,
) -> Result<f64, VerticalError> {
    let g = InvalidInput::positive("g_mps2", g_mps2)?;
    Ok(horizontal_specific_force_mps2(f) / g)
}

/// **Legacy, do not use for new work.** The paper's eq. (1) as printed, `θ = arccos(f_z/g)`
/// (rad), with `f_z = −f_D` the up component of `f` (m/s², NED) and `g_mps2` (m/s², > 0)
/// the gravity magnitude (theory §3, error 3 of §10).
///
/// It holds only when `|f| = g` exactly: any change of `|f|` (e.g. the vertical motion term
/// D, which does not tilt `f` at all) is misread as a tilt (f = (0.05, 0, 9.70) m/s² gives
/// 0.1476 rad instead of 5.15e-3 rad), and it is ill-conditioned for small θ (an error ε in
/// `f_z/g` becomes an angle error ≈ sqrt(2ε)). [`VerticalError::OutsideArccosDomain`] when
/// `|f_z| > g`. Use [`apparent_vertical_angle_rad`] instead.
///
/// # Examples
///
/// The 0.1476 rad above, `theta_paper_eq1_arccos_fz_over_g` of `apparent_vertical_angle[1]`
/// in `tests/data/test_vectors.json`, where the true angle is 5.15e-3 rad:
///
/// ```
/// use accalign_core::frames::{Ned, Vector};
/// use accalign_core::vertical::paper_eq1_angle_legacy_rad;
/// use approx::assert_relative_eq;
///
/// let theta = paper_eq1_angle_legacy_rad(&Vector::<Ned>::new(0.05, 0.0, -9.70), 9.80665)?;
/// assert_relative_eq!(theta, 0.147_614_651_757_035_6, max_relative = 1e-12);
/// # Ok::<(), accalign_core::vertical::VerticalError>(())
/// ```
pub fn paper_eq1_angle_legacy_rad(f: &Vector<Ned>, g_mps2: f64) -> Result<f64, VerticalError> {
    let g = InvalidInput::positive("g_mps2", g_mps2)?;
    let ratio = -InvalidInput::finite("f_mps2.down", f.down())? / g;
    if (-1.0..=1.0).contains(&ratio) {
        Ok(acos(ratio))
    } else {
        Err(VerticalError::OutsideArccosDomain { ratio })
    }
}

/// Tilt of the apparent vertical from the ellipsoid normal, split into the directions it
/// leans toward (theory §3; conventions §5 `accalign.Vertical`): the apparent up is tilted toward
/// north by `north_rad` and toward east by `east_rad`, with the same sign convention as the
/// deflection ζ, η (conventions §1).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Tilt {
    /// Northward component (rad).
    pub north_rad: f64,
    /// Eastward component (rad).
    pub east_rad: f64,
}

impl Tilt {
    /// Total tilt angle `sqrt(north² + east²)` (rad), in [0, π].
    pub fn angle_rad(&self) -> f64 {
        sqrt(self.north_rad * self.north_rad + self.east_rad * self.east_rad)
    }
}

/// Tilt of `f` (m/s², NED, finite and non-zero) from the ellipsoid normal (theory §3):
/// the exact angle `θ = atan2(sqrt(f_N² + f_E²), −f_D)` along the horizontal direction of `f`,
/// i.e. `(north, east) = θ (f_N, f_E)/sqrt(f_N² + f_E²)`. If `f` is vertical the direction
/// is undefined and θ (0 or π) is returned as the north component. At rest this is the
/// deflection (ζ, η) to first order.
///
/// # Examples
///
/// At rest with ζ = 5e-5 rad, η = −3e-5 rad a triad reads `f = −g^n = γ (ζ, η, −1)`: the tilt
/// is (ζ, η) to first order, and its angle is `theta_f_vs_ellipsoid_normal_rad` =
/// 5.83095188823689e-5 rad of `specific_force_vector[0]` in `tests/data/test_vectors.json`.
///
/// ```
/// use accalign_core::frames::{Ned, Vector};
/// use accalign_core::vertical::tilt_ned;
/// use approx::assert_relative_eq;
///
/// let (zeta, eta, gamma) = (5e-5, -3e-5, 9.806_197_769_373_24);
/// let tilt = tilt_ned(&Vector::<Ned>::new(gamma * zeta, gamma * eta, -gamma))?;
/// assert_relative_eq!(tilt.north_rad, zeta, max_relative = 1e-8);
/// assert_relative_eq!(tilt.east_rad, eta, max_relative = 1e-8);
/// assert_relative_eq!(tilt.angle_rad(), 5.830_951_888_236_89e-5, max_relative = 1e-13);
/// # Ok::<(), accalign_core::vertical::VerticalError>(())
/// ```
pub fn tilt_ned(f: &Vector<Ned>) -> Result<Tilt, VerticalError> {
    InvalidInput::unit("f_mps2", f)?;
    let h = horizontal_specific_force_mps2(f);
    let theta = atan2(h, -f.down());
    if h == 0.0 {
        return Ok(Tilt {
            north_rad: theta,
            east_rad: 0.0,
        });
    }
    Ok(Tilt {
        north_rad: theta * f.north() / h,
        east_rad: theta * f.east() / h,
    })
}

/// First-order error Γ (m/s²) of a vertical accelerometer tilted by `tilt_rad` = ε (rad) from
/// the vertical, from the horizontal specific force of `f` (m/s², NED) (theory §7):
/// `Γ = |ε| sqrt(f_N² + f_E²)`, the worst case over the azimuth of the tilt.
pub fn gamma_mps2(tilt_rad: f64, f: &Vector<Ned>) -> f64 {
    abs(tilt_rad) * horizontal_specific_force_mps2(f)
}

/// Γ (m/s²) in its general form (theory §7): `Γ = |ε| sqrt((gζ + D1)² + (gη + D2)²)`, for a
/// tilt `tilt_rad` = ε (rad), gravity magnitude `g_mps2` (m/s²), deflection of the vertical
/// and the paper's motion terms `d` (m/s²). Valid for any motion, also along a parallel.
pub fn gamma_general_mps2(tilt_rad: f64, g_mps2: f64, deflection: &Deflection, d: &DTerms) -> f64 {
    let sensed_gravity = Vector::new(
        g_mps2 * deflection.zeta_rad,
        g_mps2 * deflection.eta_rad,
        -g_mps2,
    );
    gamma_mps2(tilt_rad, &(d.to_ned() + sensed_gravity))
}

/// Horizontal specific force (m/s²) of unaccelerated level flight on a great circle,
/// `|f_h| = 2 Ω3 V |sin φ|` (theory §7): only the Coriolis part remains. `omega_radps` = Ω3
/// (rad/s), `speed_mps` = V (m/s), `lat_rad` = φ (rad).
pub fn horizontal_force_great_circle_mps2(omega_radps: f64, speed_mps: f64, lat_rad: f64) -> f64 {
    abs(2.0 * omega_radps * speed_mps * sin(lat_rad))
}

/// Γ (m/s²) for great-circle flight, `Γ ≈ 2 Ω3 V |ε sin φ|` (theory §7, the paper's formula):
/// tilt `tilt_rad` = ε (rad), other arguments as in [`horizontal_force_great_circle_mps2`].
/// The paper's example (Ω3 = 7.3e-5, pole, 78 m/s, ε = 2.9e-4) gives 3.3e-6 m/s² ≈ 0.3 mGal.
///
/// # Examples
///
/// The paper's example, by hand `2 Ω3 V ε` = 3.30e-6 m/s²:
///
/// ```
/// use accalign_core::vertical::gamma_great_circle_mps2;
/// use approx::assert_relative_eq;
///
/// let gamma = gamma_great_circle_mps2(2.9e-4, 7.3e-5, 78.0, 90f64.to_radians());
/// assert_relative_eq!(gamma, 2.0 * 7.3e-5 * 78.0 * 2.9e-4, max_relative = 1e-14);
/// assert_relative_eq!(gamma, 3.3e-6, max_relative = 1e-3); // ≈ 0.33 mGal
/// ```
pub fn gamma_great_circle_mps2(
    tilt_rad: f64,
    omega_radps: f64,
    speed_mps: f64,
    lat_rad: f64,
) -> f64 {
    abs(tilt_rad) * horizontal_force_great_circle_mps2(omega_radps, speed_mps, lat_rad)
}

/// Second-order tilt error of the vertical channel `g ε²/2` (m/s²) for gravity `g_mps2`
/// (m/s²) and tilt `tilt_rad` = ε (rad) (theory §7): 4.1e-7 m/s² at 1′, negligible.
pub fn gamma_second_order_mps2(tilt_rad: f64, g_mps2: f64) -> f64 {
    0.5 * g_mps2 * tilt_rad * tilt_rad
}

/// The criterion of conclusion 5 (theory §7, §9): the horizontal components may be neglected
/// when `|Γ| ≤ Γ_allowed` (both m/s²; the paper uses 1e-5 m/s²). False for non-finite input.
pub fn is_negligible(gamma_mps2: f64, gamma_allowed_mps2: f64) -> bool {
    abs(gamma_mps2) <= gamma_allowed_mps2
}

/// Largest tilt ε (rad, first order) for which `Γ = ε |f_h| ≤ Γ_allowed` (theory §7), given
/// `gamma_allowed_mps2` (m/s², ≥ 0) and the horizontal specific force `f_h_mps2` (m/s²).
/// `f64::INFINITY` when `f_h = 0` (no tilt produces an error).
pub fn max_tilt_rad(gamma_allowed_mps2: f64, f_h_mps2: f64) -> Result<f64, VerticalError> {
    let allowed = InvalidInput::non_negative("gamma_allowed_mps2", gamma_allowed_mps2)?;
    let fh = abs(InvalidInput::finite("f_h_mps2", f_h_mps2)?);
    Ok(if fh == 0.0 {
        f64::INFINITY
    } else {
        allowed / fh
    })
}

/// Largest tilt ε (rad, first order) for which the great-circle Γ stays within
/// `gamma_allowed_mps2` (m/s², ≥ 0) at speed `speed_mps` (m/s) and latitude `lat_rad` (rad)
/// with Earth rate `omega_radps` (rad/s): `ε = Γ_allowed/(2 Ω3 V |sin φ|)` (theory §7; 1 mGal
/// at 78 m/s at the pole allows ≈ 3.0′). `f64::INFINITY` on the equator or at V = 0.
///
/// # Examples
///
/// 1 mGal at 78 m/s at the pole, Ω3 = 7.292115e-5 rad/s: by hand `1e-5 / (2 Ω3 V)` =
/// 8.79e-4 rad = 3.02′.
///
/// ```
/// use accalign_core::vertical::max_tilt_great_circle_rad;
/// use approx::assert_relative_eq;
///
/// let (omega, v) = (7.292_115e-5, 78.0);
/// let eps = max_tilt_great_circle_rad(1e-5, omega, v, 90f64.to_radians())?;
/// assert_relative_eq!(eps, 1e-5 / (2.0 * omega * v), max_relative = 1e-14);
/// assert_relative_eq!(eps.to_degrees() * 60.0, 3.022, max_relative = 1e-3); // arcmin
/// assert!(max_tilt_great_circle_rad(1e-5, omega, v, 0.0)?.is_infinite());
/// # Ok::<(), accalign_core::vertical::VerticalError>(())
/// ```
pub fn max_tilt_great_circle_rad(
    gamma_allowed_mps2: f64,
    omega_radps: f64,
    speed_mps: f64,
    lat_rad: f64,
) -> Result<f64, VerticalError> {
    max_tilt_rad(
        gamma_allowed_mps2,
        horizontal_force_great_circle_mps2(omega_radps, speed_mps, lat_rad),
    )
}

/// The horizontal specific force `|f_h| = sqrt(f_N² + f_E²)` (m/s²) of `f` (m/s², NED),
/// the quantity that tilts the apparent vertical and makes Γ (theory §3, §7).
pub fn horizontal_specific_force_mps2(f: &Vector<Ned>) -> f64 {
    sqrt(f.north() * f.north() + f.east() * f.east())
}

/// The static leveling of a triad at rest (theory §3): from its mean specific force in body
/// FRD, the tilt of the apparent vertical from the body's up axis and the roll and pitch that
/// level the body (3-2-1 angles of `C_b^n` with yaw 0). `inspect`, `calibrate` and the replay's
/// checks use it alike.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leveling {
    /// Angle between the mean specific force and body up (FRD −z), rad in [0, π]; 0 for a zero
    /// force. Above π/2 the triad is upside down.
    pub tilt_rad: f64,
    /// Roll `atan2(−f_y, −f_z)` (rad).
    pub roll_rad: f64,
    /// Pitch `atan2(f_x, sqrt(f_y² + f_z²))` (rad).
    pub pitch_rad: f64,
}

/// [`Leveling`] of the mean specific force `f` (m/s², body FRD).
///
/// # Examples
///
/// A triad pitched up by 10° at rest reads `f = g (sin 10°, 0, −cos 10°)`:
///
/// ```
/// use accalign_core::frames::Vector;
/// use accalign_core::vertical::level_body;
/// use approx::assert_relative_eq;
///
/// let p = 10f64.to_radians();
/// let l = level_body(&Vector::new(9.8 * p.sin(), 0.0, -9.8 * p.cos()));
/// assert_relative_eq!(l.pitch_rad, p, max_relative = 1e-15);
/// assert_relative_eq!(l.tilt_rad, p, max_relative = 1e-14);
/// assert_eq!(l.roll_rad, 0.0);
/// ```
pub fn level_body(f: &Vector<Body>) -> Leveling {
    let up = Vector::<Body>::new(0.0, 0.0, -1.0);
    let n = f.norm();
    let tilt_rad = if n == 0.0 {
        0.0
    } else {
        acos((f.dot(&up) / n).clamp(-1.0, 1.0))
    };
    Leveling {
        tilt_rad,
        roll_rad: atan2(-f.y(), -f.z()),
        pitch_rad: atan2(f.x(), hypot(f.y(), f.z())),
    }
}
