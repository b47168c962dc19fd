//! The reference ellipsoid: WGS-84 and GRS80 constants, radii of curvature, geocentric radius
//! and latitude (theory §0, §5.3, §6.1; conventions §2).
//!
//! Notation: the paper's `e = (a − b)/a` is the **flattening** `f`; the first eccentricity
//! squared is written `e2 = f (2 − f)` (theory §0, error 13 of §10).

use crate::frames::{Ecef, Vector};
use crate::math::{atan2, cos, sin, sqrt};

/// A rotating reference ellipsoid with its normal gravity field (conventions §2).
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
    pub fn radii_derivatives(&self, lat_rad: f64) -> (f64, f64) {
        let (s, c) = (sin(lat_rad), cos(lat_rad));
        let r = self.radii(lat_rad);
        let q = self.e2() * s * c / (1.0 - self.e2() * s * s);
        (3.0 * r.meridian_m * q, r.prime_vertical_m * q)
    }

    /// Exact geocentric radius of the ellipsoid surface (m) at geodetic latitude `lat_rad`:
    /// `r0² = (a⁴cos²φ + b⁴sin²φ)/(a²cos²φ + b²sin²φ)` (theory §6.1).
    pub fn geocentric_radius_m(&self, lat_rad: f64) -> f64 {
        self.geocentric_radius_at_height_m(lat_rad, 0.0)
    }

    /// The paper's first-order geocentric radius `r0 = a (1 − e sin²φ)` (m), `e` the
    /// flattening (theory §6.1, eq. (7)).
    pub fn geocentric_radius_paper_m(&self, lat_rad: f64) -> f64 {
        let s = sin(lat_rad);
        self.a_m * (1.0 - self.flattening * s * s)
    }

    /// Geocentric radius `r = |r_e|` (m) of the point at geodetic latitude `lat_rad` and
    /// ellipsoidal height `h_m` (theory §5.3).
    pub fn geocentric_radius_at_height_m(&self, lat_rad: f64, h_m: f64) -> f64 {
        let (rho, z) = self.meridian_plane(lat_rad, h_m);
        sqrt(rho * rho + z * z)
    }

    /// Geocentric latitude `φc` (rad) of the point at `(lat_rad, h_m)`; with `h_m = 0` that of
    /// the surface point below it (theory §0, §5.3).
    pub fn geocentric_latitude_rad(&self, lat_rad: f64, h_m: f64) -> f64 {
        let (rho, z) = self.meridian_plane(lat_rad, h_m);
        atan2(z, rho)
    }

    /// `ξ = φ − φc` (rad), the angle between the ellipsoid normal and the geocentric radius
    /// of the point at `(lat_rad, h_m)` (theory §0; the paper's "deviation from the vertical").
    pub fn xi_rad(&self, lat_rad: f64, h_m: f64) -> f64 {
        lat_rad - self.geocentric_latitude_rad(lat_rad, h_m)
    }

    /// The paper's first-order `ξ ≈ e sin 2φ` (rad), `e` the flattening (theory §6.1, eq. (6)).
    pub fn xi_paper_rad(&self, lat_rad: f64) -> f64 {
        self.flattening * sin(2.0 * lat_rad)
    }

    /// Distance from the polar axis `ρ = (N + h) cos φ` and height above the equatorial plane
    /// `z = (N (1 − e2) + h) sin φ` (m).
    pub fn meridian_plane(&self, lat_rad: f64, h_m: f64) -> (f64, f64) {
        let n = self.radii(lat_rad).prime_vertical_m;
        (
            (n + h_m) * cos(lat_rad),
            (n * (1.0 - self.e2()) + h_m) * sin(lat_rad),
        )
    }

    /// ECEF position (m) of geodetic `(lat_rad, lon_rad, h_m)`.
    pub fn ecef(&self, lat_rad: f64, lon_rad: f64, h_m: f64) -> Vector<Ecef> {
        let (rho, z) = self.meridian_plane(lat_rad, h_m);
        Vector::new(rho * cos(lon_rad), rho * sin(lon_rad), z)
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
}
