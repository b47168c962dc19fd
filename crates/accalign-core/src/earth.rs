//! The reference ellipsoid: WGS-84 and GRS80 constants, radii of curvature, geocentric radius
//! and latitude (theory §0, §5.3, §6.1; conventions §2).
//!
//! Notation: the paper's `e = (a − b)/a` is the **flattening** `f`; the first eccentricity
//! squared is written `e2 = f (2 − f)` (theory §0, error 13 of §10).

use crate::frames::{Ecef, Vector};
use crate::math::{atan2, cos, sin, sqrt};

/// A rotating reference ellipsoid with its normal gravity field (conventions §2).
///
/// # Examples
///
/// The derived geometric constants of [`WGS84`] and [`GRS80`] against their published values
/// (NGA.STND.0036 / TR8350.2 table 3.3: b = 6356752.3142 m, e² = 6.69437999014e-3,
/// E = 521854.00842339 m; Moritz 2000: b = 6356752.3141 m for GRS80):
///
/// ```
/// use accalign_core::earth::{GRS80, WGS84};
/// use approx::assert_relative_eq;
///
/// assert_relative_eq!(WGS84.b_m(), 6_356_752.314_2, max_relative = 1e-11); // 0.06 mm
/// assert_relative_eq!(WGS84.e2(), 6.694_379_990_14e-3, max_relative = 1e-12);
/// let linear_eccentricity = WGS84.linear_eccentricity_m();
/// assert_relative_eq!(linear_eccentricity, 521_854.008_423_39, max_relative = 1e-13);
/// assert_relative_eq!(GRS80.b_m(), 6_356_752.314_1, max_relative = 1e-11);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Ellipsoid {
    /// Semi-major axis `a` (m).
    pub a_m: f64,
    /// Flattening `f = (a − b)/a` (dimensionless); the paper's `e`.
    pub flattening: f64,
    /// Earth rotation rate `Ω3` (rad/s).
    pub omega_radps: f64,
    /// Geocentric gravitational constant `GM` (m³/s²).
    pub gm_m3ps2: f64,
    /// Normal gravity at the equator `γ_e` (m/s²), Somigliana's constant.
    pub gamma_equator_mps2: f64,
    /// Somigliana's `k = b γ_p / (a γ_e) − 1` (dimensionless).
    pub somigliana_k: f64,
}

/// WGS-84 (NGA.STND.0036 / TR8350.2, tables 3.1 and 3.4).
pub const WGS84: Ellipsoid = Ellipsoid {
    a_m: 6_378_137.0,
    flattening: 1.0 / 298.257_223_563,
    omega_radps: 7.292_115e-5,
    gm_m3ps2: 3.986_004_418e14,
    gamma_equator_mps2: 9.780_325_335_9,
    somigliana_k: 0.001_931_852_652_41,
};

/// GRS80 (Moritz 2000, Geodetic Reference System 1980).
pub const GRS80: Ellipsoid = Ellipsoid {
    a_m: 6_378_137.0,
    flattening: 1.0 / 298.257_222_101,
    omega_radps: 7.292_115e-5,
    gm_m3ps2: 3.986_005e14,
    gamma_equator_mps2: 9.780_326_771_5,
    somigliana_k: 0.001_931_851_353,
};

impl Default for Ellipsoid {
    fn default() -> Self {
        WGS84
    }
}

/// The two principal radii of curvature at a geodetic latitude (m), theory §6.1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Radii {
    /// Meridian radius `M = a (1 − e2) / (1 − e2 sin²φ)^{3/2}` (m).
    pub meridian_m: f64,
    /// Prime-vertical radius `N = a / (1 − e2 sin²φ)^{1/2}` (m).
    pub prime_vertical_m: f64,
}

impl Ellipsoid {
    /// First eccentricity squared `e2 = f (2 − f)`.
    pub fn e2(&self) -> f64 {
        self.flattening * (2.0 - self.flattening)
    }

    /// Semi-minor axis `b = a (1 − f)` (m).
    pub fn b_m(&self) -> f64 {
        self.a_m * (1.0 - self.flattening)
    }

    /// Linear eccentricity `E = sqrt(a² − b²)` (m), theory §6.2a.
    pub fn linear_eccentricity_m(&self) -> f64 {
        self.a_m * sqrt(self.e2())
    }

    /// Meridian and prime-vertical radii `M`, `N` at geodetic latitude `lat_rad` (theory §6.1).
    ///
    /// # Examples
    ///
    /// On the equator `N = a` and `M = a (1 − e²) = b²/a`; at the pole both equal the polar
    /// radius of curvature `c = a²/b` = 6399593.6258 m (TR8350.2 table 3.3):
    ///
    /// ```
    /// use accalign_core::earth::WGS84;
    /// use approx::assert_relative_eq;
    /// use core::f64::consts::FRAC_PI_2;
    ///
    /// let (a, b) = (6_378_137.0, 6_356_752.314_245); // m, TR8350.2 table 3.3
    /// let equator = WGS84.radii(0.0);
    /// assert_relative_eq!(equator.prime_vertical_m, a, max_relative = 1e-15);
    /// assert_relative_eq!(equator.meridian_m, b * b / a, max_relative = 1e-13);
    /// let pole = WGS84.radii(FRAC_PI_2);
    /// assert_relative_eq!(pole.meridian_m, 6_399_593.625_8, max_relative = 1e-11);
    /// assert_relative_eq!(pole.prime_vertical_m, a * a / b, max_relative = 1e-13);
    /// ```
    pub fn radii(&self, lat_rad: f64) -> Radii {
        self.radii_from_sin(sin(lat_rad))
    }

    /// [`Self::radii`] from `s = sin φ`, for callers that already have it.
    #[inline]
    pub(crate) fn radii_from_sin(&self, s: f64) -> Radii {
        let w2 = 1.0 - self.e2() * s * s;
        let n = self.a_m / sqrt(w2);
        Radii {
            meridian_m: n * (1.0 - self.e2()) / w2,
            prime_vertical_m: n,
        }
    }

    /// Latitude derivatives of the radii `(dM/dφ, dN/dφ)` (m/rad) (theory §8):
    /// `M' = 3 M e2 sin φ cos φ / (1 − e2 sin²φ)`, `N' = N e2 sin φ cos φ / (1 − e2 sin²φ)`.
    ///
    /// # Examples
    ///
    /// Both vanish on the equator; at 45° `N' = a e²/2 / (1 − e²/2)^{3/2}`, by hand from
    /// `N = a / (1 − e² sin²φ)^{1/2}`:
    ///
    /// ```
    /// use accalign_core::earth::WGS84;
    /// use approx::{assert_abs_diff_eq, assert_relative_eq};
    ///
    /// let (a, e2): (f64, f64) = (6_378_137.0, 6.694_379_990_141_32e-3); // m, TR8350.2
    /// let (dm, dn) = WGS84.radii_derivatives(0.0);
    /// assert_abs_diff_eq!(dm, 0.0, epsilon = 1e-9);
    /// assert_abs_diff_eq!(dn, 0.0, epsilon = 1e-9);
    /// let (_, dn) = WGS84.radii_derivatives(core::f64::consts::FRAC_PI_4);
    /// let w = 1.0 - 0.5 * e2;
    /// assert_relative_eq!(dn, a * 0.5 * e2 / (w * w.sqrt()), max_relative = 1e-12);
    /// ```
    pub fn radii_derivatives(&self, lat_rad: f64) -> (f64, f64) {
        let (s, c) = (sin(lat_rad), cos(lat_rad));
        let r = self.radii(lat_rad);
        let q = self.e2() * s * c / (1.0 - self.e2() * s * s);
        (3.0 * r.meridian_m * q, r.prime_vertical_m * q)
    }

    /// Exact geocentric radius of the ellipsoid surface (m) at geodetic latitude `lat_rad`:
    /// `r0² = (a⁴cos²φ + b⁴sin²φ)/(a²cos²φ + b²sin²φ)` (theory §6.1).
    ///
    /// # Examples
    ///
    /// `a` on the equator, `b` at the poles, and at 45° the 50-digit reference
    /// `height_terms[0].r0_exact_m` of `tests/data/test_vectors.json`:
    ///
    /// ```
    /// use accalign_core::earth::WGS84;
    /// use approx::assert_relative_eq;
    /// use core::f64::consts::{FRAC_PI_2, FRAC_PI_4};
    ///
    /// let r0 = |lat_rad| WGS84.geocentric_radius_m(lat_rad);
    /// assert_relative_eq!(r0(0.0), 6_378_137.0, max_relative = 1e-15);
    /// assert_relative_eq!(r0(FRAC_PI_2), 6_356_752.314_2, max_relative = 1e-11);
    /// assert_relative_eq!(r0(FRAC_PI_4), 6_367_489.543_863_47, max_relative = 1e-14);
    /// ```
    pub fn geocentric_radius_m(&self, lat_rad: f64) -> f64 {
        self.geocentric_radius_at_height_m(lat_rad, 0.0)
    }

    /// The paper's first-order geocentric radius `r0 = a (1 − e sin²φ)` (m), `e` the
    /// flattening (theory §6.1, eq. (7)).
    ///
    /// # Examples
    ///
    /// At 45° it is `a (1 − f/2)`, the reference `height_terms[0].r0_paper_a_1_minus_e_sin2_m`
    /// of `tests/data/test_vectors.json`, 45 m below the exact 6367489.54 m:
    ///
    /// ```
    /// use accalign_core::earth::WGS84;
    /// use approx::assert_relative_eq;
    ///
    /// let r0 = WGS84.geocentric_radius_paper_m(core::f64::consts::FRAC_PI_4);
    /// let (a, f) = (6_378_137.0, 1.0 / 298.257_223_563); // WGS-84 defining constants
    /// assert_relative_eq!(r0, a * (1.0 - 0.5 * f), max_relative = 1e-15);
    /// assert_relative_eq!(r0, 6_367_444.657_122_59, max_relative = 1e-14);
    /// ```
    pub fn geocentric_radius_paper_m(&self, lat_rad: f64) -> f64 {
        let s = sin(lat_rad);
        self.a_m * (1.0 - self.flattening * s * s)
    }

    /// Geocentric radius `r = |r_e|` (m) of the point at geodetic latitude `lat_rad` and
    /// ellipsoidal height `h_m` (theory §5.3).
    ///
    /// # Examples
    ///
    /// On the equator and at the pole the normal passes through the centre: `a + h` and `b + h`
    /// (b = 6356752.3142 m, TR8350.2 table 3.3):
    ///
    /// ```
    /// use accalign_core::earth::WGS84;
    /// use approx::assert_relative_eq;
    /// use core::f64::consts::FRAC_PI_2;
    ///
    /// let r = |lat, h| WGS84.geocentric_radius_at_height_m(lat, h);
    /// assert_relative_eq!(r(0.0, 10_000.0), 6_388_137.0, max_relative = 1e-15);
    /// assert_relative_eq!(r(FRAC_PI_2, 10_000.0), 6_366_752.314_2, max_relative = 1e-11);
    /// ```
    pub fn geocentric_radius_at_height_m(&self, lat_rad: f64, h_m: f64) -> f64 {
        let (rho, z) = self.meridian_plane(lat_rad, h_m);
        sqrt(rho * rho + z * z)
    }

    /// Geocentric latitude `φc` (rad) of the point at `(lat_rad, h_m)`; with `h_m = 0` that of
    /// the surface point below it (theory §0, §5.3).
    ///
    /// # Examples
    ///
    /// On the surface `tan φc = (b/a)² tan φ`, so at 45° `φc = atan((1 − f)²)` =
    /// 0.782039744721287 rad (`height_terms[0].phic_rad` of `tests/data/test_vectors.json`):
    ///
    /// ```
    /// use accalign_core::earth::WGS84;
    /// use approx::assert_relative_eq;
    ///
    /// let f: f64 = 1.0 / 298.257_223_563; // WGS-84 flattening: b/a = 1 − f
    /// let phic = WGS84.geocentric_latitude_rad(core::f64::consts::FRAC_PI_4, 0.0);
    /// assert_relative_eq!(phic, ((1.0 - f) * (1.0 - f)).atan(), max_relative = 1e-15);
    /// assert_relative_eq!(phic, 0.782_039_744_721_287, max_relative = 1e-14);
    /// ```
    pub fn geocentric_latitude_rad(&self, lat_rad: f64, h_m: f64) -> f64 {
        let (rho, z) = self.meridian_plane(lat_rad, h_m);
        atan2(z, rho)
    }

    /// `ξ = φ − φc` (rad), the angle between the ellipsoid normal and the geocentric radius
    /// of the point at `(lat_rad, h_m)` (theory §0; the paper's "deviation from the vertical").
    ///
    /// # Examples
    ///
    /// At 45° on the surface ξ = 0.00335841867616142 rad (`height_terms[0].xi_exact_rad` of
    /// `tests/data/test_vectors.json`), slightly more than the paper's `e sin 2φ` = f:
    ///
    /// ```
    /// use accalign_core::earth::WGS84;
    /// use approx::assert_relative_eq;
    /// use core::f64::consts::FRAC_PI_4;
    ///
    /// let xi = WGS84.xi_rad(FRAC_PI_4, 0.0);
    /// assert_relative_eq!(xi, 3.358_418_676_161_42e-3, max_relative = 1e-12);
    /// let f = 1.0 / 298.257_223_563; // WGS-84 flattening
    /// assert_relative_eq!(WGS84.xi_paper_rad(FRAC_PI_4), f, max_relative = 1e-15);
    /// ```
    pub fn xi_rad(&self, lat_rad: f64, h_m: f64) -> f64 {
        lat_rad - self.geocentric_latitude_rad(lat_rad, h_m)
    }

    /// The paper's first-order `ξ ≈ e sin 2φ` (rad), `e` the flattening (theory §6.1, eq. (6)).
    pub fn xi_paper_rad(&self, lat_rad: f64) -> f64 {
        self.flattening * sin(2.0 * lat_rad)
    }

    /// Distance from the polar axis `ρ = (N + h) cos φ` and height above the equatorial plane
    /// `z = (N (1 − e2) + h) sin φ` (m).
    ///
    /// # Examples
    ///
    /// The pole is at `(0, b + h)` (b = 6356752.3142 m, TR8350.2 table 3.3):
    ///
    /// ```
    /// use accalign_core::earth::WGS84;
    /// use approx::{assert_abs_diff_eq, assert_relative_eq};
    ///
    /// let (rho, z) = WGS84.meridian_plane(core::f64::consts::FRAC_PI_2, 100.0);
    /// assert_abs_diff_eq!(rho, 0.0, epsilon = 1e-9);
    /// assert_relative_eq!(z, 6_356_852.314_2, max_relative = 1e-11);
    /// ```
    pub fn meridian_plane(&self, lat_rad: f64, h_m: f64) -> (f64, f64) {
        let n = self.radii(lat_rad).prime_vertical_m;
        (
            (n + h_m) * cos(lat_rad),
            (n * (1.0 - self.e2()) + h_m) * sin(lat_rad),
        )
    }

    /// ECEF position (m) of geodetic `(lat_rad, lon_rad, h_m)`.
    ///
    /// # Examples
    ///
    /// On the equator at 90°E the point is on the y axis at `a + h`; the north pole is on the
    /// z axis at `b` = 6356752.3142 m (TR8350.2 table 3.3):
    ///
    /// ```
    /// use accalign_core::earth::WGS84;
    /// use approx::assert_relative_eq;
    /// use core::f64::consts::FRAC_PI_2;
    /// use nalgebra::Vector3;
    ///
    /// let p = WGS84.ecef(0.0, FRAC_PI_2, 1000.0);
    /// let want = Vector3::new(0.0, 6_379_137.0, 0.0);
    /// assert_relative_eq!(*p.as_nalgebra(), want, epsilon = 1e-8);
    /// let pole = WGS84.ecef(FRAC_PI_2, 0.0, 0.0);
    /// let want = Vector3::new(0.0, 0.0, 6_356_752.314_2);
    /// assert_relative_eq!(*pole.as_nalgebra(), want, epsilon = 1e-4); // 0.1 mm
    /// ```
    pub fn ecef(&self, lat_rad: f64, lon_rad: f64, h_m: f64) -> Vector<Ecef> {
        let (rho, z) = self.meridian_plane(lat_rad, h_m);
        Vector::new(rho * cos(lon_rad), rho * sin(lon_rad), z)
    }

    /// Geodetic `(lat_rad, lon_rad, h_m)` — latitude φ (rad, in [−π/2, π/2]), longitude λ
    /// (rad, in (−π, π]) and ellipsoidal height h (m) — of the ECEF position `r` (m), the
    /// inverse of [`Self::ecef`] (theory §0, §5.3).
    ///
    /// Bowring's (1976) iteration on the reduced latitude β,
    /// `tan φ = (z + e'² b sin³β) / (ρ − e2 a cos³β)`, `tan β = (1 − f) tan φ`, started from
    /// `tan β = a z / (b ρ)` and run three times (two already reach 1 ulp of φ from 10 km below
    /// the ellipsoid to 4·10⁷ m above it), then `h = ρ cos φ + z sin φ − a √(1 − e2 sin²φ)`,
    /// which has no division by cos φ. On the polar axis (ρ = 0) φ = ±π/2 (+π/2 at the
    /// centre), λ = 0 and h = |z| − b. Deep inside the ellipsoid (near its centre) the foot of
    /// the normal is not unique and the result is one of them. No allocation; no_std.
    pub fn geodetic(&self, r: &Vector<Ecef>) -> (f64, f64, f64) {
        let (x, y, z) = (r.x(), r.y(), r.z());
        let rho = sqrt(x * x + y * y);
        let (a, b, e2) = (self.a_m, self.b_m(), self.e2());
        if rho == 0.0 {
            let lat = if z < 0.0 {
                -core::f64::consts::FRAC_PI_2
            } else {
                core::f64::consts::FRAC_PI_2
            };
            return (lat, 0.0, z.abs() - b);
        }
        let ep2 = e2 / (1.0 - e2);
        let mut beta = atan2(a * z, b * rho);
        let mut lat = beta;
        for _ in 0..3 {
            let (sb, cb) = (sin(beta), cos(beta));
            lat = atan2(z + ep2 * b * sb * sb * sb, rho - e2 * a * cb * cb * cb);
            beta = atan2((1.0 - self.flattening) * sin(lat), cos(lat));
        }
        let (s, c) = (sin(lat), cos(lat));
        let h = rho * c + z * s - a * sqrt(1.0 - e2 * s * s);
        (lat, atan2(y, x), h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wgs84_derived_constants() {
        assert!((WGS84.e2() - 0.006_694_379_990_141_32).abs() < 1e-17);
        assert!((WGS84.b_m() - 6_356_752.314_245_18).abs() < 1e-6);
    }

    #[test]
    fn geodetic_inverts_ecef() {
        for ell in [WGS84, GRS80] {
            for i in 0..=36 {
                let lat = (-90.0 + 5.0 * f64::from(i)).to_radians();
                for h in [-10_000.0, 0.0, 8_000.0, 1.0e6, 3.6e7] {
                    let lon = (10.0 * f64::from(i) - 179.0).to_radians();
                    let (phi, lam, hh) = ell.geodetic(&ell.ecef(lat, lon, h));
                    assert!((phi - lat).abs() < 1e-14, "lat {lat} h {h}: {phi}");
                    assert!((hh - h).abs() < 5e-8, "lat {lat} h {h}: {hh}");
                    if i != 0 && i != 36 {
                        assert!((lam - lon).abs() < 1e-14, "lat {lat} h {h}: {lam}");
                    }
                }
            }
        }
        let r = WGS84.ecef(0.0, 0.0, 0.0);
        assert_eq!(WGS84.geodetic(&r), (0.0, 0.0, 0.0));
        let (lat, lon, h) = WGS84.geodetic(&Vector::new(0.0, 0.0, -WGS84.b_m() - 5.0));
        assert_eq!((lat, lon), (-core::f64::consts::FRAC_PI_2, 0.0));
        assert!((h - 5.0).abs() < 1e-9);
    }
}
