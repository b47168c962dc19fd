//! Normal gravity of the level ellipsoid: Somigliana at the surface, the closed form at any
//! height, the paper's height corrections eqs. (8), (9), and the gravity vector in NED
//! (theory §0, §5.6, §6.2, §6.2a; conventions §1).

use crate::earth::Ellipsoid;
use crate::frames::{Ned, Vector};
use crate::math::{abs, atan2, cos, sin, sqrt};

/// One milligal in m/s² (1 mGal = 1e-5 m/s²), the unit of gravimetry (conventions §2).
pub const MGAL_MPS2: f64 = 1e-5;

/// mGal per m/s², exactly 1e5: multiplying by it is correctly rounded, while `1.0 /
/// MGAL_MPS2` is not exactly 1e5 in binary (so `x * MPS2_TO_MGAL` and `x / MGAL_MPS2` can
/// differ in the last bit; each report keeps the one it was written with).
pub const MPS2_TO_MGAL: f64 = 1e5;

/// Standard gravity g0 = 9.80665 m/s² (CGPM 1901), the unit `g` of accelerometer
/// specifications (1 mg = 9.80665e-3 m/s²; conventions §2).
pub const STANDARD_GRAVITY_MPS2: f64 = 9.80665;

/// Deflection of the vertical (rad): the astronomic up is tilted toward north by `zeta_rad`
/// and toward east by `eta_rad` (theory §0, conventions §1). Default: none.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Deflection {
    /// Meridian component ζ (rad), positive toward north.
    pub zeta_rad: f64,
    /// Prime-vertical component η (rad), positive toward east.
    pub eta_rad: f64,
}

/// Somigliana's normal gravity on the ellipsoid surface (m/s²):
/// `γ = γ_e (1 + k sin²φ) / sqrt(1 − e2 sin²φ)` (theory §0).
///
/// # Examples
///
/// Normal gravity on the equator is `γ_e` = 9.7803253359 m/s² and at both poles `γ_p` =
/// 9.8321849378 m/s² (WGS-84, NGA.STND.0036 table 3.4); at 45° it is 9.80619776937324 m/s²
/// (`height_terms[0].g0_somigliana_mps2` of `tests/data/test_vectors.json`):
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::gravity::somigliana_mps2;
/// use approx::assert_relative_eq;
/// use core::f64::consts::{FRAC_PI_2, FRAC_PI_4};
///
/// let gamma = |lat_rad| somigliana_mps2(&WGS84, lat_rad);
/// assert_relative_eq!(gamma(0.0), 9.780_325_335_9, max_relative = 1e-15);
/// assert_relative_eq!(gamma(FRAC_PI_2), 9.832_184_937_8, max_relative = 1e-11);
/// assert_relative_eq!(gamma(-FRAC_PI_2), 9.832_184_937_8, max_relative = 1e-11);
/// assert_relative_eq!(gamma(FRAC_PI_4), 9.806_197_769_373_24, max_relative = 1e-14);
/// ```
pub fn somigliana_mps2(ell: &Ellipsoid, lat_rad: f64) -> f64 {
    let s2 = sin(lat_rad) * sin(lat_rad);
    ell.gamma_equator_mps2 * (1.0 + ell.somigliana_k * s2) / sqrt(1.0 - ell.e2() * s2)
}

/// Magnitude of normal gravity (m/s²) at geodetic latitude `lat_rad` and ellipsoidal height
/// `h_m ≥ 0`, in closed form from ellipsoidal-harmonic coordinates (theory §6.2a; Li & Götze
/// 2001, Hofmann-Wellenhof & Moritz 2006 eqs. 2-113 ff.). Equals [`somigliana_mps2`] at h = 0
/// to 4e-12 m/s², the rounding of the published γ_e (theory §6.2a). Below the ellipsoid
/// (h < 0) the formula is outside its domain; callers that may go there should use
/// [`normal_gravity_free_air_2nd_order_mps2`].
///
/// # Examples
///
/// On the ellipsoid it is Somigliana's γ: `γ_e` = 9.7803253359 m/s² on the equator, `γ_p` =
/// 9.8321849378 m/s² at the pole (WGS-84, NGA.STND.0036 table 3.4), 9.806197769377 m/s² at
/// 45° (theory §6.2a, evaluated with mpmath). 10 km above the equator
/// it follows the second-order free-air formula of Hofmann-Wellenhof & Moritz (2006)
/// eq. 2-124, `γ_e [1 − 2 (1 + f + m) h/a + 3 h²/a²]`, m = ω²a²b/GM = 0.00344978650684
/// (TR8350.2 table 3.3), to that formula's first-order error (here 1.2 µm/s²):
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::gravity::normal_gravity_mps2;
/// use approx::assert_relative_eq;
///
/// let gamma = |lat_rad: f64, h_m| normal_gravity_mps2(&WGS84, lat_rad, h_m);
/// assert_relative_eq!(gamma(0.0, 0.0), 9.780_325_335_9, max_relative = 1e-12);
/// assert_relative_eq!(gamma(90f64.to_radians(), 0.0), 9.832_184_937_8, max_relative = 1e-11);
/// assert_relative_eq!(gamma(45f64.to_radians(), 0.0), 9.806_197_769_377, epsilon = 2e-12);
/// let (a, f, m, h) = (6_378_137.0, 1.0 / 298.257_223_563, 3.449_786_506_84e-3, 10_000.0);
/// let free_air = 9.780_325_335_9 * (1.0 - 2.0 * (1.0 + f + m) * h / a + 3.0 * h * h / (a * a));
/// assert_relative_eq!(gamma(0.0, h), free_air, epsilon = 2e-6); // 0.2 mGal of 3086 mGal
/// ```
pub fn normal_gravity_mps2(ell: &Ellipsoid, lat_rad: f64, h_m: f64) -> f64 {
    let (rho, z) = ell.meridian_plane(lat_rad, h_m);
    let ee = ell.linear_eccentricity_m();
    let (e2l, b, a) = (ee * ee, ell.b_m(), ell.a_m);
    let w = ell.omega_radps;
    let s = rho * rho + z * z - e2l;
    let u2 = 0.5 * s * (1.0 + sqrt(1.0 + 4.0 * e2l * z * z / (s * s)));
    let u = sqrt(u2);
    let beta = atan2(z * sqrt(u2 + e2l), u * rho);
    let (sb, cb) = (sin(beta), cos(beta));
    let q0 = q0_of(ee / b);
    let q_prime = q_prime_of(ee / u);
    let wfac = sqrt((u2 + e2l * sb * sb) / (u2 + e2l));
    let num = ell.gm_m3ps2 / (u2 + e2l)
        + (0.5 * sb * sb - 1.0 / 6.0) * a * a * ee * q_prime * w * w / ((u2 + e2l) * q0)
        - cb * cb * u * w * w;
    num / wfac
}

/// Terms kept by the series of [`q0_of`] and [`q_prime_of`]: for `x² ≤ 0.04` the first
/// neglected one is below `0.04^15 ≈ 1e-21` of the sum.
const Q_SERIES_TERMS: usize = 15;

/// Largest `x = E/u` (squared) for which the series are used.
const Q_SERIES_MAX_X2: f64 = 0.04;

/// Coefficients `c_n`, n = 1…[`Q_SERIES_TERMS`], of `Σ (−1)^{n+1} c_n x^{2(n−1)}`:
/// `4n / ((2n+1)(2n+3))` for [`q0_of`] (`q0 = ½ x³ Σ`) and `1 / ((2n+1)(2n+3))` for
/// [`q_prime_of`] (`q' = 6 x² Σ`).
const Q_COEFFICIENTS: ([f64; Q_SERIES_TERMS], [f64; Q_SERIES_TERMS]) = {
    let (mut q0, mut qp) = ([0.0; Q_SERIES_TERMS], [0.0; Q_SERIES_TERMS]);
    let mut k = 0;
    while k < Q_SERIES_TERMS {
        let n = (k + 1) as f64;
        let d = (2.0 * n + 1.0) * (2.0 * n + 3.0);
        q0[k] = 4.0 * n / d;
        qp[k] = 1.0 / d;
        k += 1;
    }
    (q0, qp)
};

/// `Σ_{k} (−1)^k c_k y^k` by Horner's rule.
fn alternating_series(c: &[f64; Q_SERIES_TERMS], y: f64) -> f64 {
    c.iter().rev().fold(0.0, |sum, ck| ck - y * sum)
}

/// `q0 = ½ [(1 + 3/x²) atan x − 3/x]` with `x = E/b` (HWM 2-58): as printed it is the
/// difference of two numbers ≈ 36.7 that leaves ≈ 7.3e-5, so near the Earth (x ≈ 0.082) it is
/// summed as its alternating series `½ Σ_{n≥1} (−1)^{n+1} 4n x^{2n+1} / ((2n+1)(2n+3))`,
/// which loses nothing.
fn q0_of(x: f64) -> f64 {
    let x2 = x * x;
    if x2 > Q_SERIES_MAX_X2 {
        return 0.5 * ((1.0 + 3.0 / x2) * atan2(x, 1.0) - 3.0 / x);
    }
    0.5 * x * x2 * alternating_series(&Q_COEFFICIENTS.0, x2)
}

/// `q' = 3 (1 + 1/x²) (1 − atan(x)/x) − 1` with `x = E/u` (HWM 2-113 ff.), summed as
/// `6 Σ_{n≥1} (−1)^{n+1} x^{2n} / ((2n+1)(2n+3))` near the Earth: the printed form cancels
/// ≈ 2.7 digits in `1 − atan(x)/x` and the `− 1`, which made γ noisy at the 1e-12 m/s²
/// level (second differences of 2.5e-12 m/s² between points 1 mm apart; 1.5e-14 with the
/// series).
fn q_prime_of(x: f64) -> f64 {
    let x2 = x * x;
    if x2 > Q_SERIES_MAX_X2 {
        return 3.0 * (1.0 + 1.0 / x2) * (1.0 - atan2(x, 1.0) / x) - 1.0;
    }
    6.0 * x2 * alternating_series(&Q_COEFFICIENTS.1, x2)
}

/// Second-order free-air normal gravity (m/s²) (Hofmann-Wellenhof & Moritz 2006 eq. 2-124):
/// `γ_h = γ0 [1 − 2/a (1 + f + m − 2 f sin²φ) h + 3 h²/a²]`, `m = ω² a² b / GM`.
/// First order in f and m: errs by up to ≈ 1.1e-10 s⁻² × h against [`normal_gravity_mps2`]
/// (0.011 mGal per km, 0.07 mGal at 10 km); usable slightly below the ellipsoid too.
pub fn normal_gravity_free_air_2nd_order_mps2(ell: &Ellipsoid, lat_rad: f64, h_m: f64) -> f64 {
    let (a, f) = (ell.a_m, ell.flattening);
    let m = ell.omega_radps * ell.omega_radps * a * a * ell.b_m() / ell.gm_m3ps2;
    let s2 = sin(lat_rad) * sin(lat_rad);
    somigliana_mps2(ell, lat_rad)
        * (1.0 - 2.0 / a * (1.0 + f + m - 2.0 * f * s2) * h_m + 3.0 * h_m * h_m / (a * a))
}

/// Normal gravity at any height (m/s²): [`normal_gravity_mps2`] (the closed form) at and
/// above the ellipsoid, [`normal_gravity_free_air_2nd_order_mps2`] below it, where the closed
/// form is outside its domain (theory §6.2a). The policy `inspect` and `calibrate` follow for
/// logs recorded below the ellipsoid (the Dead Sea, mines, a wrong datum).
///
/// # Examples
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::gravity::{normal_gravity_any_height_mps2, normal_gravity_mps2};
///
/// let lat = 31.5f64.to_radians();
/// assert_eq!(normal_gravity_any_height_mps2(&WGS84, lat, 10.0), normal_gravity_mps2(&WGS84, lat, 10.0));
/// // 430 m below the ellipsoid gravity is larger by ≈ 0.3086 mGal/m × 430 m ≈ 133 mGal.
/// let below = normal_gravity_any_height_mps2(&WGS84, lat, -430.0) - normal_gravity_mps2(&WGS84, lat, 0.0);
/// assert!((below / 1e-5 - 132.8).abs() < 0.5, "{}", below / 1e-5);
/// ```
pub fn normal_gravity_any_height_mps2(ell: &Ellipsoid, lat_rad: f64, h_m: f64) -> f64 {
    if h_m >= 0.0 {
        normal_gravity_mps2(ell, lat_rad, h_m)
    } else {
        normal_gravity_free_air_2nd_order_mps2(ell, lat_rad, h_m)
    }
}

/// Gravitation (mass attraction only) at the ellipsoid surface below the point (m/s²):
/// `G0 = g0 + Ω3² r0 cos φc cos φ`, i.e. the paper's relation `g = G0 − Ω3² r0 cos φc cos φ`
/// solved for G0, with g0 Somigliana and r0, φc exact (theory §6.2).
///
/// # Examples
///
/// On the equator `G0 = γ_e + Ω² a`; at 45° it is 9.82318407438536 m/s²
/// (`height_terms[0].G0_mps2` of `tests/data/test_vectors.json`):
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::gravity::gravitation_surface_mps2;
/// use approx::assert_relative_eq;
///
/// let (gamma_e, omega, a) = (9.780_325_335_9, 7.292_115e-5, 6_378_137.0); // WGS-84
/// let g0 = gravitation_surface_mps2(&WGS84, 0.0);
/// assert_relative_eq!(g0, gamma_e + omega * omega * a, max_relative = 1e-15);
/// let g45 = gravitation_surface_mps2(&WGS84, core::f64::consts::FRAC_PI_4);
/// assert_relative_eq!(g45, 9.823_184_074_385_36, max_relative = 1e-14);
/// ```
pub fn gravitation_surface_mps2(ell: &Ellipsoid, lat_rad: f64) -> f64 {
    let r0 = ell.geocentric_radius_m(lat_rad);
    let phic = ell.geocentric_latitude_rad(lat_rad, 0.0);
    let w = ell.omega_radps;
    somigliana_mps2(ell, lat_rad) + w * w * r0 * cos(phic) * cos(lat_rad)
}

/// The paper's eq. (8): gravitation at height `G_z = G0 (1 + h/r0)^−2` (m/s²) (theory §6.2).
pub fn gravitation_eq8_mps2(ell: &Ellipsoid, lat_rad: f64, h_m: f64) -> f64 {
    let q = 1.0 + h_m / ell.geocentric_radius_m(lat_rad);
    gravitation_surface_mps2(ell, lat_rad) / (q * q)
}

/// The paper's eq. (9), linear in h: `G_z ≈ G0 (1 − 2h/r0)` (m/s²) (theory §6.2). Errs by
/// ≈ 3 G0 h²/r0², more than 1 mGal above 3.7 km.
pub fn gravitation_eq9_mps2(ell: &Ellipsoid, lat_rad: f64, h_m: f64) -> f64 {
    gravitation_surface_mps2(ell, lat_rad) * (1.0 - 2.0 * h_m / ell.geocentric_radius_m(lat_rad))
}

/// The paper's height term, exact in eq. (8) (m/s²):
/// `D_h = G0 [(1 + h/r0)^−2 − 1] − Ω3² h cos φc cos φ` (theory §6.2), so that gravity at the
/// point is `g0 + D_h`.
///
/// # Examples
///
/// 10 km above the equator (`height_terms[3]` of `tests/data/test_vectors.json`): the exact
/// eq. (8) term is −0.030755582943602 m/s², the linear one of eq. (9)
/// −0.0308278072260457 m/s², which is `−(2 G0/a + Ω²) h` with `G0 = γ_e + Ω² a`:
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::gravity::{height_term_linear_mps2, height_term_mps2};
/// use approx::assert_relative_eq;
///
/// let (gamma_e, omega, a, h) = (9.780_325_335_9, 7.292_115e-5, 6_378_137.0, 10_000.0);
/// let g0 = gamma_e + omega * omega * a;
/// let linear = height_term_linear_mps2(&WGS84, 0.0, h);
/// assert_relative_eq!(linear, -(2.0 * g0 / a + omega * omega) * h, max_relative = 1e-13);
/// assert_relative_eq!(linear, -3.082_780_722_604_57e-2, max_relative = 1e-12);
/// let exact = height_term_mps2(&WGS84, 0.0, h);
/// assert_relative_eq!(exact, -3.075_558_294_360_2e-2, max_relative = 1e-12);
/// ```
pub fn height_term_mps2(ell: &Ellipsoid, lat_rad: f64, h_m: f64) -> f64 {
    gravitation_eq8_mps2(ell, lat_rad, h_m)
        - gravitation_surface_mps2(ell, lat_rad)
        - centrifugal_height_part(ell, lat_rad, h_m)
}

/// The paper's linear height term `D_h,lin = −2 G0 h/r0 − Ω3² h cos φc cos φ` (m/s²) from
/// eq. (9) (theory §6.2): the free-air gradient ≈ −0.3088 mGal/m.
pub fn height_term_linear_mps2(ell: &Ellipsoid, lat_rad: f64, h_m: f64) -> f64 {
    gravitation_eq9_mps2(ell, lat_rad, h_m)
        - gravitation_surface_mps2(ell, lat_rad)
        - centrifugal_height_part(ell, lat_rad, h_m)
}

fn centrifugal_height_part(ell: &Ellipsoid, lat_rad: f64, h_m: f64) -> f64 {
    let w = ell.omega_radps;
    w * w * h_m * cos(ell.geocentric_latitude_rad(lat_rad, 0.0)) * cos(lat_rad)
}

/// How gravity at height is modelled. The physical closed form is the default; the paper's
/// variants are Somigliana plus its height term `g0 + D_h`, from eq. (8) or linear from
/// eq. (9) (theory §6.2). The spec's `specific_force_vector` uses the linear one, which errs by
/// ≈ 3 G0 h²/r0² plus the ellipsoidal part of the gradient (1.5 mGal at 2 km).
///
/// # Examples
///
/// At 45°N the closed form is 9.806197769377 m/s² on the ellipsoid (theory §6.2a), where the
/// paper's variants are Somigliana's g0 = 9.80619776937324 m/s²; 1 km up they are `g0 + D_h`
/// of `height_terms[1]` in `tests/data/test_vectors.json` (D_h = −0.00308735917978055 from
/// eq. (8), −0.00308808586466121 linear, m/s²):
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::gravity::GravityModel;
/// use approx::assert_relative_eq;
///
/// let g = |model: GravityModel, h_m| model.magnitude_mps2(&WGS84, 45f64.to_radians(), h_m);
/// assert_eq!(GravityModel::default(), GravityModel::ClosedForm);
/// assert_relative_eq!(g(GravityModel::ClosedForm, 0.0), 9.806_197_769_377, epsilon = 2e-12);
/// let g0 = 9.806_197_769_373_24;
/// assert_relative_eq!(g(GravityModel::PaperEq9Linear, 0.0), g0, max_relative = 1e-14);
/// let eq8 = g(GravityModel::PaperEq8, 1000.0);
/// assert_relative_eq!(eq8, g0 - 3.087_359_179_780_55e-3, max_relative = 1e-14);
/// let eq9 = g(GravityModel::PaperEq9Linear, 1000.0);
/// assert_relative_eq!(eq9, g0 - 3.088_085_864_661_21e-3, max_relative = 1e-14);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum GravityModel {
    /// [`normal_gravity_mps2`], exact for any h ≥ 0 (theory §6.2a).
    #[default]
    ClosedForm,
    /// `g0 + D_h`: [`somigliana_mps2`] + [`height_term_mps2`] (theory §6.2, eq. (8)).
    PaperEq8,
    /// `g0 + D_h,lin`: [`somigliana_mps2`] + [`height_term_linear_mps2`] (theory §6.2, eq. (9)).
    PaperEq9Linear,
}

crate::named!(
    GravityModel,
    "gravity model",
    [
        (ClosedForm, "closed_form"),
        (PaperEq8, "paper_eq8"),
        (PaperEq9Linear, "paper_eq9"),
    ]
);

impl GravityModel {
    /// Normal gravity magnitude (m/s²) at `(lat_rad, h_m)` under this model.
    pub fn magnitude_mps2(self, ell: &Ellipsoid, lat_rad: f64, h_m: f64) -> f64 {
        match self {
            Self::ClosedForm => normal_gravity_mps2(ell, lat_rad, h_m),
            Self::PaperEq8 => somigliana_mps2(ell, lat_rad) + height_term_mps2(ell, lat_rad, h_m),
            Self::PaperEq9Linear => {
                somigliana_mps2(ell, lat_rad) + height_term_linear_mps2(ell, lat_rad, h_m)
            }
        }
    }

    /// Gravity vector in NED (m/s²): `g^n = γ (−ζ, −η, 1)` with γ from this model
    /// (conventions §1, theory §5.6).
    pub fn gravity_ned(
        self,
        ell: &Ellipsoid,
        lat_rad: f64,
        h_m: f64,
        deflection: Deflection,
    ) -> Vector<Ned> {
        let g = self.magnitude_mps2(ell, lat_rad, h_m);
        Vector::new(-g * deflection.zeta_rad, -g * deflection.eta_rad, g)
    }
}

/// Gravity vector in NED (m/s²): `g^n = γ(φ, h) (−ζ, −η, 1)` with γ the closed-form normal
/// gravity at the point (conventions §1, theory §5.6).
///
/// # Examples
///
/// Straight down with magnitude `γ_e` = 9.7803253359 m/s² on the equator (WGS-84); at 45°N
/// with the deflection ζ = 5e-5 rad, η = −3e-5 rad it is minus the reading at rest of
/// `specific_force_vector[0]` in `tests/data/test_vectors.json` (there north, east, up, with
/// Somigliana's γ, which the closed form reproduces to 4e-12 m/s²):
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::gravity::{Deflection, gravity_ned};
/// use approx::{assert_abs_diff_eq, assert_relative_eq};
///
/// let g = gravity_ned(&WGS84, 0.0, 0.0, Deflection::default());
/// assert_abs_diff_eq!(g.north().hypot(g.east()), 0.0);
/// assert_relative_eq!(g.down(), 9.780_325_335_9, max_relative = 1e-12);
/// let deflection = Deflection { zeta_rad: 5e-5, eta_rad: -3e-5 };
/// let g = gravity_ned(&WGS84, 45f64.to_radians(), 0.0, deflection);
/// assert_relative_eq!(g.north(), -4.903_098_884_686_62e-4, max_relative = 1e-12);
/// assert_relative_eq!(g.east(), 2.941_859_330_811_97e-4, max_relative = 1e-12);
/// assert_relative_eq!(g.down(), 9.806_197_769_373_24, max_relative = 1e-12);
/// ```
pub fn gravity_ned(ell: &Ellipsoid, lat_rad: f64, h_m: f64, deflection: Deflection) -> Vector<Ned> {
    GravityModel::ClosedForm.gravity_ned(ell, lat_rad, h_m, deflection)
}

/// Normal gravity of a moving point, evaluated exactly only every few tens of metres: the
/// magnitude and its first and second derivatives in latitude and height are computed at a
/// base point (the closed form costs an `atan2`, five `sqrt` and five `sin`/`cos`), and
/// reused as the expansion `γ0 + γ_φ Δφ + γ_h Δh + ½ γ_φφ Δφ² + γ_φh Δφ Δh + ½ γ_hh Δh²`
/// while the point
/// stays within [`Self::MAX_DLAT_RAD`] (≈ 320 m) and [`Self::MAX_DH_M`] of it. A 200 Hz IMU at
/// 70 m/s moves 0.35 m per sample, so one base serves about a thousand samples.
///
/// Accuracy: the neglected third-order terms, `γ_φφφ Δφ³/6` (`|γ_φφφ| ≤ 0.21 m/s²`),
/// `γ_hhh Δh³/6` (`|γ_hhh| ≈ 24 γ/a³ ≤ 1e-18 s⁻²/m²`) and the mixed ones, stay below 3e-14
/// m/s² in the box; the differences of the derivatives (steps 1e-4 rad and 100 m, wide enough
/// not to amplify the rounding noise of the model, ≈ 1e-14 m/s² for the closed form; one-sided
/// upwards within 100 m of the ellipsoid) add up to ≈ 8e-14 m/s². Every value is within
/// 1e-12 m/s² of [`GravityModel::magnitude_mps2`]: test `gravity_cache_matches_exact_path`
/// finds at most 1e-13 m/s² over latitudes 0–89°, heights 0–20 km, all models and both
/// ellipsoids. Non-finite inputs bypass the cache.
///
/// # Examples
///
/// Northward from the equator one exact evaluation serves the first 100 m, every value within
/// 5e-12 m/s² (the closed form reproduces the published γ_e to 4e-12 m/s², theory §6.2a) of
/// Somigliana's series near the equator, `γ_e (1 + (k + e²/2) φ²)`, which rises by 1.3e-11
/// m/s² over those 100 m (WGS-84: γ_e = 9.7803253359 m/s², k = 0.00193185265241,
/// e² = 0.00669437999014):
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::gravity::{GravityCache, GravityModel};
/// use approx::assert_abs_diff_eq;
///
/// let (gamma_e, k, e2) = (9.780_325_335_9, 1.931_852_652_41e-3, 6.694_379_990_14e-3);
/// let mut cache = GravityCache::new();
/// for i in 0..=100 {
///     let lat_rad = 1.6e-7 * f64::from(i); // ≈ 1 m steps
///     let gamma = cache.magnitude_mps2(GravityModel::ClosedForm, &WGS84, lat_rad, 0.0);
///     let series = gamma_e * (1.0 + (k + 0.5 * e2) * lat_rad * lat_rad);
///     assert_abs_diff_eq!(gamma, series, epsilon = 5e-12);
/// }
/// assert_eq!(cache.refreshes(), 1);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GravityCache {
    base: Option<GravityBase>,
    refreshes: u64,
}

/// The base point of a [`GravityCache`] and the expansion computed there.
#[derive(Clone, Copy, Debug, PartialEq)]
struct GravityBase {
    model: GravityModel,
    ellipsoid: Ellipsoid,
    lat_rad: f64,
    h_m: f64,
    gamma_mps2: f64,
    d_dlat: f64,
    d_dh: f64,
    half_d2_dlat2: f64,
    half_d2_dh2: f64,
    d2_dlat_dh: f64,
}

impl GravityCache {
    /// Largest latitude distance from the base point (rad), ≈ 320 m.
    pub const MAX_DLAT_RAD: f64 = 5e-5;
    /// Largest height distance from the base point (m).
    pub const MAX_DH_M: f64 = 25.0;
    /// Latitude step of the differences (rad).
    const STEP_LAT_RAD: f64 = 1e-4;
    /// Height step of the differences (m).
    const STEP_H_M: f64 = 100.0;

    /// An empty cache.
    pub const fn new() -> Self {
        Self {
            base: None,
            refreshes: 0,
        }
    }

    /// How many times the exact magnitude was evaluated at a new base point.
    pub fn refreshes(&self) -> u64 {
        self.refreshes
    }

    /// Normal gravity magnitude (m/s²) at `(lat_rad, h_m)` under `model`, within 1e-12 m/s²
    /// of [`GravityModel::magnitude_mps2`].
    #[inline]
    pub fn magnitude_mps2(
        &mut self,
        model: GravityModel,
        ell: &Ellipsoid,
        lat_rad: f64,
        h_m: f64,
    ) -> f64 {
        if let Some(b) = &self.base {
            let (dlat, dh) = (lat_rad - b.lat_rad, h_m - b.h_m);
            if abs(dlat) <= Self::MAX_DLAT_RAD
                && abs(dh) <= Self::MAX_DH_M
                && b.model == model
                && b.ellipsoid == *ell
            {
                return b.gamma_mps2
                    + dlat * (b.d_dlat + dlat * b.half_d2_dlat2 + dh * b.d2_dlat_dh)
                    + dh * (b.d_dh + dh * b.half_d2_dh2);
            }
        }
        self.refresh(model, ell, lat_rad, h_m)
    }

    #[cold]
    fn refresh(&mut self, model: GravityModel, ell: &Ellipsoid, lat_rad: f64, h_m: f64) -> f64 {
        let gamma = model.magnitude_mps2(ell, lat_rad, h_m);
        if !(lat_rad.is_finite() && h_m.is_finite()) {
            return gamma;
        }
        let (sl, sh) = (Self::STEP_LAT_RAD, Self::STEP_H_M);
        let at = |dlat: f64, dh: f64| model.magnitude_mps2(ell, lat_rad + dlat, h_m + dh);
        let (north, south) = (at(sl, 0.0), at(-sl, 0.0));
        // The closed form is defined for h ≥ 0 only: near 0, difference upwards.
        let up = at(0.0, sh);
        let (d_dh, d2_dh2) = if model == GravityModel::ClosedForm && h_m < sh {
            let up2 = at(0.0, 2.0 * sh);
            (
                (4.0 * up - up2 - 3.0 * gamma) / (2.0 * sh),
                (gamma - 2.0 * up + up2) / (sh * sh),
            )
        } else {
            let down = at(0.0, -sh);
            (
                (up - down) / (2.0 * sh),
                (up - 2.0 * gamma + down) / (sh * sh),
            )
        };
        // Forward cross difference: its O(s) error is below 1e-16 m/s² in the box.
        let d2_dlat_dh = (at(sl, sh) - north - up + gamma) / (sl * sh);
        self.base = Some(GravityBase {
            model,
            ellipsoid: *ell,
            lat_rad,
            h_m,
            gamma_mps2: gamma,
            d_dlat: (north - south) / (2.0 * sl),
            d_dh,
            half_d2_dlat2: 0.5 * (north - 2.0 * gamma + south) / (sl * sl),
            half_d2_dh2: 0.5 * d2_dh2,
            d2_dlat_dh,
        });
        self.refreshes += 1;
        gamma
    }

    /// Gravity vector in NED (m/s²) `g^n = γ (−ζ, −η, 1)` with γ from
    /// [`Self::magnitude_mps2`].
    #[inline]
    pub fn gravity_ned(
        &mut self,
        model: GravityModel,
        ell: &Ellipsoid,
        lat_rad: f64,
        h_m: f64,
        deflection: Deflection,
    ) -> Vector<Ned> {
        let g = self.magnitude_mps2(model, ell, lat_rad, h_m);
        Vector::new(-g * deflection.zeta_rad, -g * deflection.eta_rad, g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::earth::{GRS80, WGS84};

    /// A deterministic uniform draw in [0, 1).
    fn uniform(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The worst case of the expansion: points spread over the whole box around many bases,
    /// latitudes 0–89° both hemispheres, heights 0–20 km, every model, two ellipsoids.
    #[test]
    fn gravity_cache_matches_exact_path() {
        let mut rng = 7u64;
        let mut worst = 0.0f64;
        let models = [
            GravityModel::ClosedForm,
            GravityModel::PaperEq8,
            GravityModel::PaperEq9Linear,
        ];
        for ell in [WGS84, GRS80] {
            for model in models {
                for k in 0..400 {
                    let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                    let lat0 = sign * (89.0 * uniform(&mut rng)).to_radians();
                    let h0 = match k % 4 {
                        0 => 3.0 * uniform(&mut rng), // close to the ellipsoid
                        _ => 20_000.0 * uniform(&mut rng),
                    };
                    let mut cache = GravityCache::new();
                    assert_eq!(cache.magnitude_mps2(model, &ell, lat0, h0), {
                        model.magnitude_mps2(&ell, lat0, h0)
                    });
                    for _ in 0..50 {
                        let dlat = GravityCache::MAX_DLAT_RAD * (2.0 * uniform(&mut rng) - 1.0);
                        let dh = GravityCache::MAX_DH_M * (2.0 * uniform(&mut rng) - 1.0);
                        let (lat, h) = (lat0 + dlat, (h0 + dh).max(0.0));
                        let cached = cache.magnitude_mps2(model, &ell, lat, h);
                        let exact = model.magnitude_mps2(&ell, lat, h);
                        worst = worst.max(abs(cached - exact));
                    }
                    assert_eq!(cache.refreshes(), 1, "one base serves the whole box");
                }
            }
        }
        println!("worst deviation {worst:e} m/s²");
        assert!(worst < 2e-13, "worst deviation {worst:e} m/s²");
    }

    #[test]
    fn gravity_cache_follows_a_trajectory_and_changes_of_model() {
        let mut cache = GravityCache::new();
        let ell = WGS84;
        let mut worst = 0.0f64;
        // 10 minutes at 200 Hz, 70 m/s north-east, climbing at 5 m/s.
        for k in 0..120_000 {
            let t = k as f64 / 200.0;
            let lat = 0.8 + 50.0 * t / 6.4e6;
            let h = 1000.0 + 5.0 * t;
            let got = cache.magnitude_mps2(GravityModel::ClosedForm, &ell, lat, h);
            worst = worst.max(abs(got - normal_gravity_mps2(&ell, lat, h)));
        }
        println!("worst deviation {worst:e} m/s²");
        assert!(worst < 2e-13, "worst deviation {worst:e} m/s²");
        assert!(cache.refreshes() < 200, "{} refreshes", cache.refreshes()); // ≥ 600 samples each
        let eq9 = cache.magnitude_mps2(GravityModel::PaperEq9Linear, &ell, 0.8, 1000.0);
        assert_eq!(
            eq9,
            GravityModel::PaperEq9Linear.magnitude_mps2(&ell, 0.8, 1000.0)
        );
        let grs = cache.magnitude_mps2(GravityModel::PaperEq9Linear, &GRS80, 0.8, 1000.0);
        assert_eq!(
            grs,
            GravityModel::PaperEq9Linear.magnitude_mps2(&GRS80, 0.8, 1000.0)
        );
        assert!(
            cache
                .magnitude_mps2(GravityModel::ClosedForm, &ell, f64::NAN, 0.0)
                .is_nan()
        );
    }
}
