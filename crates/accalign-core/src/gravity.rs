//! Normal gravity of the level ellipsoid: Somigliana at the surface, the closed form at any
//! height, the paper's height corrections eqs. (8), (9), and the gravity vector in NED
//! (theory §0, §5.6, §6.2, §6.2a; contract §1).

use crate::earth::Ellipsoid;
use crate::frames::{Ned, Vector};
use crate::math::{atan2, cos, sin, sqrt};

/// Deflection of the vertical (rad): the astronomic up is tilted toward north by `zeta_rad`
/// and toward east by `eta_rad` (theory §0, contract §1). Default: none.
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
pub fn somigliana_mps2(ell: &Ellipsoid, lat_rad: f64) -> f64 {
    let s2 = sin(lat_rad) * sin(lat_rad);
    ell.gamma_equator_mps2 * (1.0 + ell.somigliana_k * s2) / sqrt(1.0 - ell.e2() * s2)
}

/// Magnitude of normal gravity (m/s²) at geodetic latitude `lat_rad` and ellipsoidal height
/// `h_m ≥ 0`, in closed form from ellipsoidal-harmonic coordinates (theory §6.2a; Li & Götze
/// 2001, Hofmann-Wellenhof & Moritz 2006 eqs. 2-113 ff.). Equals [`somigliana_mps2`] at h = 0
/// to 1e-12 m/s². Below the ellipsoid (h < 0) the formula is outside its domain; callers that
/// may go there should use [`normal_gravity_free_air_2nd_order_mps2`].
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
    let q0 = 0.5 * ((1.0 + 3.0 * b * b / e2l) * atan2(ee, b) - 3.0 * b / ee);
    let q_prime = 3.0 * (1.0 + u2 / e2l) * (1.0 - (u / ee) * atan2(ee, u)) - 1.0;
    let wfac = sqrt((u2 + e2l * sb * sb) / (u2 + e2l));
    let num = ell.gm_m3ps2 / (u2 + e2l)
        + (0.5 * sb * sb - 1.0 / 6.0) * a * a * ee * q_prime * w * w / ((u2 + e2l) * q0)
        - cb * cb * u * w * w;
    num / wfac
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

/// Gravitation (mass attraction only) at the ellipsoid surface below the point (m/s²):
/// `G0 = g0 + Ω3² r0 cos φc cos φ`, i.e. the paper's relation `g = G0 − Ω3² r0 cos φc cos φ`
/// solved for G0, with g0 Somigliana and r0, φc exact (theory §6.2).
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
    /// (contract §1, theory §5.6).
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
/// gravity at the point (contract §1, theory §5.6).
pub fn gravity_ned(ell: &Ellipsoid, lat_rad: f64, h_m: f64, deflection: Deflection) -> Vector<Ned> {
    GravityModel::ClosedForm.gravity_ned(ell, lat_rad, h_m, deflection)
}
