//! Analytic sensitivities of the paper's D terms to the navigation parameters (theory §8):
//! the total differential `δD = Σ ∂D/∂p δp` over `p = V, k, φ, h, ḣ, ḧ` (and V̇, k̇ for D1, D2).
//!
//! * [`d_motion_exact`]: the exact vertical motion term D of theory §6.3;
//! * [`height_term`]: the height term D_h of theory §6.2, linear (the form printed in §8 and
//!   used by the spec's vectors) or exact in eq. (8);
//! * [`d_total`]: D + D_h, for when g is the surface value;
//! * [`d_paper_spherical`]: the paper-level D with r = r0 + h;
//! * [`d1_exact`], [`d2_exact`]: the horizontal terms D1, D2 of theory §6.4.
//!
//! All partials are taken at fixed values of the other paper parameters ([`PaperMotion`], φ, h).

use core::ops::Add;

use crate::earth::Ellipsoid;
use crate::gravity::gravitation_surface_mps2;
use crate::math::{cos, sin, sqrt, tan};
use crate::motion::{PaperMotion, paper_spherical_radius_m, radii_at_height_m};

/// The number of navigation parameters of theory §8 (V, k, φ, h, ḣ, ḧ, V̇, k̇).
pub const PARAMETER_COUNT: usize = 8;

/// One value per navigation parameter of theory §8, in the order V, k, φ, h, ḣ, ḧ, V̇, k̇.
///
/// As [`Sensitivities`] each field is `∂D/∂p` in m/s² per unit of p (units below); as allowed
/// errors (see [`crate::budget::allocation`]) each field is δp in the unit of p.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PerParameter<T> {
    /// Horizontal ground speed V: sensitivity in 1/s, error in m/s.
    pub v: T,
    /// Course k: sensitivity in m/s² per rad, error in rad.
    pub k: T,
    /// Geodetic latitude φ: sensitivity in m/s² per rad, error in rad.
    pub phi: T,
    /// Ellipsoidal height h: sensitivity in 1/s², error in m.
    pub h: T,
    /// Vertical speed ḣ: sensitivity in 1/s, error in m/s.
    pub hdot: T,
    /// Vertical acceleration ḧ: sensitivity dimensionless, error in m/s².
    pub hddot: T,
    /// Rate of speed V̇: sensitivity dimensionless, error in m/s².
    pub vdot: T,
    /// Rate of course k̇: sensitivity in m/s (m/s² per rad/s), error in rad/s.
    pub kdot: T,
}

/// Partial derivatives `∂D/∂p` (units per field of [`PerParameter`]) (theory §8).
pub type Sensitivities = PerParameter<f64>;

impl<T: Copy> PerParameter<T> {
    /// The same value for every parameter.
    pub fn splat(x: T) -> Self {
        Self::from_array([x; PARAMETER_COUNT])
    }

    /// The values in the order V, k, φ, h, ḣ, ḧ, V̇, k̇.
    pub fn to_array(&self) -> [T; PARAMETER_COUNT] {
        [
            self.v, self.k, self.phi, self.h, self.hdot, self.hddot, self.vdot, self.kdot,
        ]
    }

    /// From values in the order V, k, φ, h, ḣ, ḧ, V̇, k̇.
    pub fn from_array(a: [T; PARAMETER_COUNT]) -> Self {
        let [v, k, phi, h, hdot, hddot, vdot, kdot] = a;
        Self {
            v,
            k,
            phi,
            h,
            hdot,
            hddot,
            vdot,
            kdot,
        }
    }

    /// Applies `f` to every value.
    pub fn map<U: Copy>(&self, f: impl FnMut(T) -> U) -> PerParameter<U> {
        PerParameter::from_array(self.to_array().map(f))
    }
}

impl Add for Sensitivities {
    type Output = Self;

    /// Parameter-wise sum: the sensitivities of a sum of terms, e.g. D + D_h.
    fn add(self, rhs: Self) -> Self {
        let (a, b) = (self.to_array(), rhs.to_array());
        Self::from_array(core::array::from_fn(|i| a[i] + b[i]))
    }
}

/// Which height term D_h (theory §6.2) the sensitivities are of.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum HeightTerm {
    /// The linear `D_h,lin = −2 G0 h/r0 − Ω² h cos φc cos φ` of eq. (9), whose partials theory
    /// §8 prints and the spec's `D_sensitivities` use
    /// ([`crate::gravity::height_term_linear_mps2`]).
    Linear,
    /// The term exact in eq. (8), `D_h = G0 [(1 + h/r0)^−2 − 1] − Ω² h cos φc cos φ`
    /// ([`crate::gravity::height_term_mps2`]); theory §6.2 recommends it above a few km.
    #[default]
    Eq8,
}

crate::named!(
    HeightTerm,
    "height term",
    [(Eq8, "eq8"), (Linear, "linear")]
);

/// One navigation parameter of theory §8, in the order of [`PerParameter`]'s fields (and of
/// [`PerParameter::to_array`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Parameter {
    /// Ground speed V (m/s).
    V,
    /// Course k (rad).
    K,
    /// Geodetic latitude φ (rad).
    Phi,
    /// Height h (m).
    H,
    /// Vertical speed ḣ (m/s).
    Hdot,
    /// Vertical acceleration ḧ (m/s²).
    Hddot,
    /// Along-track acceleration V̇ (m/s²).
    Vdot,
    /// Turn rate k̇ (rad/s).
    Kdot,
}

crate::named!(
    Parameter,
    "parameter",
    [
        (V, "V"),
        (K, "k"),
        (Phi, "phi"),
        (H, "h"),
        (Hdot, "hdot"),
        (Hddot, "hddot"),
        (Vdot, "Vdot"),
        (Kdot, "kdot"),
    ]
);

/// The geometry at the point: sines, radii at height and their φ-derivatives.
struct Local {
    sin_phi: f64,
    cos_phi: f64,
    tan_phi: f64,
    /// M + h, N + h (m).
    rm: f64,
    rn: f64,
    /// M' = dM/dφ, N' = dN/dφ (m/rad).
    dm: f64,
    dn: f64,
    /// Ω (rad/s).
    w: f64,
}

impl Local {
    /// M', N' from [`Ellipsoid::radii_derivatives`] (theory §8).
    fn new(ell: &Ellipsoid, lat_rad: f64, h_m: f64) -> Self {
        let (rm, rn) = radii_at_height_m(ell, lat_rad, h_m);
        let (dm, dn) = ell.radii_derivatives(lat_rad);
        Self {
            sin_phi: sin(lat_rad),
            cos_phi: cos(lat_rad),
            tan_phi: tan(lat_rad),
            rm,
            rn,
            dm,
            dn,
            w: ell.omega_radps,
        }
    }

    /// `∂/∂φ [tan φ/(N+h)] = sec²φ/(N+h) − tan φ N'/(N+h)²` (1/(m rad)).
    fn d_tan_over_rn(&self) -> f64 {
        1.0 / (self.cos_phi * self.cos_phi * self.rn) - self.tan_phi * self.dn / (self.rn * self.rn)
    }
}

/// Speed, sine and cosine of the course and the NE velocity of a motion.
struct Course {
    v: f64,
    s: f64,
    c: f64,
    vn: f64,
    ve: f64,
}

impl Course {
    fn new(m: &PaperMotion) -> Self {
        let (s, c) = (sin(m.course_rad), cos(m.course_rad));
        Self {
            v: m.speed_mps,
            s,
            c,
            vn: m.speed_mps * c,
            ve: m.speed_mps * s,
        }
    }
}

/// Sensitivities of the exact vertical motion term
/// `D = ḧ − V² cos²k/(M+h) − V² sin²k/(N+h) − 2 Ω V sin k cos φ` (theory §8, §6.3) at geodetic
/// latitude `lat_rad` (rad), height `h_m` (m) and motion `m`: ∂D/∂ḣ = 0, ∂D/∂ḧ = 1, and
/// D does not depend on V̇, k̇.
pub fn d_motion_exact(ell: &Ellipsoid, lat_rad: f64, h_m: f64, m: &PaperMotion) -> Sensitivities {
    let g = Local::new(ell, lat_rad, h_m);
    let u = Course::new(m);
    let (v2, c2, s2) = (u.v * u.v, u.c * u.c, u.s * u.s);
    let (rm2, rn2) = (g.rm * g.rm, g.rn * g.rn);
    Sensitivities {
        v: -2.0 * u.v * (c2 / g.rm + s2 / g.rn) - 2.0 * g.w * u.s * g.cos_phi,
        k: -v2 * 2.0 * u.s * u.c * (1.0 / g.rn - 1.0 / g.rm) - 2.0 * g.w * u.v * u.c * g.cos_phi,
        phi: v2 * c2 * g.dm / rm2 + v2 * s2 * g.dn / rn2 + 2.0 * g.w * u.v * u.s * g.sin_phi,
        h: v2 * c2 / rm2 + v2 * s2 / rn2,
        hdot: 0.0,
        hddot: 1.0,
        vdot: 0.0,
        kdot: 0.0,
    }
}

/// Surface quantities of the height term and their φ-derivatives (theory §6.2).
struct Surface {
    /// Exact geocentric radius r0 (m) and dr0/dφ = −M sin ξ (m/rad).
    r0: f64,
    dr0: f64,
    /// Surface gravitation G0 (m/s²) and dG0/dφ (m/s² per rad).
    g0: f64,
    dg0: f64,
    /// cos φc cos φ = N cos²φ / r0 and its φ-derivative (1/rad).
    cc: f64,
    dcc: f64,
}

/// `dγ/dφ` of Somigliana's formula (m/s² per rad):
/// `γ_e sin 2φ [k (1 − e2 sin²φ) + e2 (1 + k sin²φ)/2] / (1 − e2 sin²φ)^{3/2}`.
fn somigliana_derivative(ell: &Ellipsoid, lat_rad: f64) -> f64 {
    let s2 = sin(lat_rad) * sin(lat_rad);
    let (k, e2) = (ell.somigliana_k, ell.e2());
    let w2 = 1.0 - e2 * s2;
    ell.gamma_equator_mps2 * sin(2.0 * lat_rad) * (k * w2 + 0.5 * e2 * (1.0 + k * s2))
        / (w2 * sqrt(w2))
}

impl Surface {
    /// Uses `r0 cos φc = N cos φ` (so `G0 = g0 + Ω² N cos²φ`), `d(N cos φ)/dφ = −M sin φ`
    /// (so `d(N cos²φ)/dφ = −(M + N) sin φ cos φ`) and `dr0/dφ = −M sin ξ`.
    fn new(ell: &Ellipsoid, lat_rad: f64) -> Self {
        let (s, c) = (sin(lat_rad), cos(lat_rad));
        let radii = ell.radii(lat_rad);
        let n = radii.prime_vertical_m;
        let r0 = ell.geocentric_radius_m(lat_rad);
        let dr0 = -radii.meridian_m * sin(ell.xi_rad(lat_rad, 0.0));
        let (centrifugal, d_centrifugal) = (n * c * c, -(radii.meridian_m + n) * s * c);
        let w2 = ell.omega_radps * ell.omega_radps;
        Self {
            r0,
            dr0,
            g0: gravitation_surface_mps2(ell, lat_rad),
            dg0: somigliana_derivative(ell, lat_rad) + w2 * d_centrifugal,
            cc: centrifugal / r0,
            dcc: (d_centrifugal * r0 - centrifugal * dr0) / (r0 * r0),
        }
    }
}

/// Sensitivities of the height term D_h (theory §8, §6.2) at geodetic latitude `lat_rad`
/// (rad) and height `h_m` (m); only `h` (1/s²) and `phi` (m/s² per rad) are non-zero.
///
/// * Linear: `∂D_h/∂h = −2 G0/r0 − Ω² cos φc cos φ` (≈ −3.088e-6 s⁻²),
///   `∂D_h/∂φ = h [−2 ∂(G0/r0)/∂φ − Ω² ∂(cos φc cos φ)/∂φ]`;
/// * Eq8: `∂D_h/∂h = −2 G0/(r0 q³) − Ω² cos φc cos φ`, `q = 1 + h/r0`,
///   `∂D_h/∂φ = G0' (q⁻² − 1) + 2 G0 h r0'/(r0² q³) − Ω² h ∂(cos φc cos φ)/∂φ`;
///
/// all analytic, with `r0' = −M sin ξ` and `G0' = γ' + Ω² d(N cos²φ)/dφ` (γ Somigliana's).
pub fn height_term(ell: &Ellipsoid, lat_rad: f64, h_m: f64, model: HeightTerm) -> Sensitivities {
    let s = Surface::new(ell, lat_rad);
    let w2 = ell.omega_radps * ell.omega_radps;
    let (dh, dphi) = match model {
        HeightTerm::Linear => {
            let d_ratio = (s.dg0 * s.r0 - s.g0 * s.dr0) / (s.r0 * s.r0);
            (
                -2.0 * s.g0 / s.r0 - w2 * s.cc,
                h_m * (-2.0 * d_ratio - w2 * s.dcc),
            )
        }
        HeightTerm::Eq8 => {
            let q = 1.0 + h_m / s.r0;
            let q3 = q * q * q;
            let dphi = s.dg0 * (1.0 / (q * q) - 1.0)
                + 2.0 * s.g0 * h_m * s.dr0 / (s.r0 * s.r0 * q3)
                - w2 * h_m * s.dcc;
            (-2.0 * s.g0 / (s.r0 * q3) - w2 * s.cc, dphi)
        }
    };
    Sensitivities {
        phi: dphi,
        h: dh,
        ..Sensitivities::default()
    }
}

/// Sensitivities of D + D_h (theory §8, "plus D_h if the height term is inside D"): the sum of
/// [`d_motion_exact`] and [`height_term`]. Units per field of [`PerParameter`].
pub fn d_total(
    ell: &Ellipsoid,
    lat_rad: f64,
    h_m: f64,
    m: &PaperMotion,
    height: HeightTerm,
) -> Sensitivities {
    d_motion_exact(ell, lat_rad, h_m, m) + height_term(ell, lat_rad, h_m, height)
}

/// Sensitivities of the paper-level `D = ḧ − V²/r − 2 Ω V sin k cos φ`, r = r0 + h,
/// r0 = a (1 − e sin²φ) (theory §8 "Paper-level", §6.3): ∂D/∂V = −2V/r − 2Ω sin k cos φ,
/// ∂D/∂k = −2ΩV cos k cos φ, ∂D/∂φ = 2ΩV sin k sin φ − V² a e sin 2φ/r², ∂D/∂h = V²/r².
pub fn d_paper_spherical(
    ell: &Ellipsoid,
    lat_rad: f64,
    h_m: f64,
    m: &PaperMotion,
) -> Sensitivities {
    let r = paper_spherical_radius_m(ell, lat_rad, h_m);
    let dr0 = -ell.a_m * ell.flattening * sin(2.0 * lat_rad);
    let u = Course::new(m);
    let w = ell.omega_radps;
    let (sphi, cphi) = (sin(lat_rad), cos(lat_rad));
    Sensitivities {
        v: -2.0 * u.v / r - 2.0 * w * u.s * cphi,
        k: -2.0 * w * u.v * u.c * cphi,
        phi: 2.0 * w * u.v * u.s * sphi + u.v * u.v * dr0 / (r * r),
        h: u.v * u.v / (r * r),
        hdot: 0.0,
        hddot: 1.0,
        vdot: 0.0,
        kdot: 0.0,
    }
}

/// Sensitivities of the exact
/// `D1 = V̇_N + V_N ḣ/(M+h) + V_E² tan φ/(N+h) + 2 Ω V_E sin φ` (theory §8, §6.4), with
/// `V̇_N = V̇ cos k − V k̇ sin k`; ∂D1/∂ḧ = 0.
pub fn d1_exact(ell: &Ellipsoid, lat_rad: f64, h_m: f64, m: &PaperMotion) -> Sensitivities {
    let g = Local::new(ell, lat_rad, h_m);
    let u = Course::new(m);
    let (hd, vd, kd) = (m.hdot_mps, m.speed_rate_mps2, m.course_rate_radps);
    let (w, t) = (g.w, g.tan_phi);
    Sensitivities {
        v: -kd * u.s
            + u.c * hd / g.rm
            + 2.0 * u.v * u.s * u.s * t / g.rn
            + 2.0 * w * u.s * g.sin_phi,
        k: -vd * u.s - u.v * kd * u.c - u.ve * hd / g.rm
            + 2.0 * u.vn * u.ve * t / g.rn
            + 2.0 * w * u.vn * g.sin_phi,
        phi: -u.vn * hd * g.dm / (g.rm * g.rm)
            + u.ve * u.ve * g.d_tan_over_rn()
            + 2.0 * w * u.ve * g.cos_phi,
        h: -u.vn * hd / (g.rm * g.rm) - u.ve * u.ve * t / (g.rn * g.rn),
        hdot: u.vn / g.rm,
        hddot: 0.0,
        vdot: u.c,
        kdot: -u.ve,
    }
}

/// Sensitivities of the exact `D2 = V̇_E + V_E ḣ/(N+h) − V_N V_E tan φ/(N+h) − 2 Ω V_N sin φ
/// + 2 Ω ḣ cos φ` (theory §8, §6.4), with `V̇_E = V̇ sin k + V k̇ cos k`; ∂D2/∂ḧ = 0.
pub fn d2_exact(ell: &Ellipsoid, lat_rad: f64, h_m: f64, m: &PaperMotion) -> Sensitivities {
    let g = Local::new(ell, lat_rad, h_m);
    let u = Course::new(m);
    let (hd, vd, kd) = (m.hdot_mps, m.speed_rate_mps2, m.course_rate_radps);
    let (w, t) = (g.w, g.tan_phi);
    let cos_2k = u.c * u.c - u.s * u.s;
    Sensitivities {
        v: kd * u.c + u.s * hd / g.rn
            - 2.0 * u.v * u.s * u.c * t / g.rn
            - 2.0 * w * u.c * g.sin_phi,
        k: vd * u.c - u.v * kd * u.s + u.vn * hd / g.rn - u.v * u.v * cos_2k * t / g.rn
            + 2.0 * w * u.ve * g.sin_phi,
        phi: -u.ve * hd * g.dn / (g.rn * g.rn)
            - u.vn * u.ve * g.d_tan_over_rn()
            - 2.0 * w * u.vn * g.cos_phi
            - 2.0 * w * hd * g.sin_phi,
        h: -u.ve * hd / (g.rn * g.rn) + u.vn * u.ve * t / (g.rn * g.rn),
        hdot: u.ve / g.rn + 2.0 * w * g.cos_phi,
        hddot: 0.0,
        vdot: u.s,
        kdot: u.vn,
    }
}
