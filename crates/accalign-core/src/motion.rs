//! Motion of the base: the navigation state, the paper's parameterisation and the motion term
//! `D^n = a_rel + 2 Ω × v` (theory §5, §6; conventions §1).
//!
//! The motion term comes in four models ([`DModel`]): exact ([`d_exact`], the default),
//! Harlan 1968 eq. 17 ([`d_up_harlan_mps2`], vertical only), the paper's spherical level
//! ([`d_paper_spherical`]) and the paper's geocentric formulas ([`d_paper_geocentric`]).
//! The Eötvös corrections of theory §6.3 are [`eotvos_exact_mps2`], [`eotvos_harlan_mps2`]
//! and [`eotvos_classic_mps2`].

pub mod lanes;

use crate::earth::Ellipsoid;
use crate::frames::{Ned, Vector};
use crate::gravity::{Deflection, gravity_ned};
use crate::math::{cos, sin, tan};

/// Position, NED velocity and NED acceleration of the base (conventions §1).
///
/// `a_ned_mps2` is the time derivative of the NED velocity components `dv^n/dt`, what
/// differentiating a logged NED velocity gives.
///
/// # Examples
///
/// A base at rest anywhere has no motion term, `D^n = 0` (theory §5.7): its specific force is
/// `−g^n` alone.
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::motion::{NavState, d_exact};
/// use approx::assert_abs_diff_eq;
///
/// let state = NavState { lat_rad: 0.8, lon_rad: 0.5, h_m: 5000.0, ..NavState::default() };
/// let d = d_exact(&WGS84, &state);
/// assert_abs_diff_eq!(d.norm(), 0.0, epsilon = 1e-18);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NavState {
    /// Geodetic latitude φ (rad).
    pub lat_rad: f64,
    /// Longitude λ (rad), east positive.
    pub lon_rad: f64,
    /// Height above the ellipsoid h (m).
    pub h_m: f64,
    /// Velocity relative to the Earth in NED (m/s).
    pub v_ned_mps: Vector<Ned>,
    /// `dv^n/dt`, the derivative of the NED velocity components (m/s²).
    pub a_ned_mps2: Vector<Ned>,
}

/// The paper's motion parameters (theory §0, §6.3–6.4): horizontal ground speed V, course k
/// (clockwise from north), vertical speed ḣ and their rates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PaperMotion {
    /// Horizontal ground speed V (m/s).
    pub speed_mps: f64,
    /// Course k (rad), clockwise from north: `V_N = V cos k`, `V_E = V sin k`.
    pub course_rad: f64,
    /// Vertical speed ḣ (m/s), up positive.
    pub hdot_mps: f64,
    /// Rate of speed V̇ (m/s²).
    pub speed_rate_mps2: f64,
    /// Rate of course k̇ (rad/s).
    pub course_rate_radps: f64,
    /// Vertical acceleration ḧ (m/s²), up positive.
    pub hddot_mps2: f64,
}

/// The paper's D terms (theory §0, conclusion 3; conventions §1): north, east and **up**
/// components of `D^n`, so that `(f_N, f_E, f_Up) = (γζ + D1, γη + D2, γ + D)`.
///
/// # Examples
///
/// The `D_terms` case "general_manoeuvre_south" of `tests/data/test_vectors.json` (230 m/s,
/// course 235°, turning at 0.01 rad/s, accelerating, descending at 33.9°S, 8 km): D1 =
/// 1.43692789408774, D2 = −1.98330685404995, D = −0.285480981782974 m/s².
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::motion::{DTerms, NavState, PaperMotion, d_exact};
/// use approx::assert_relative_eq;
///
/// let m = PaperMotion { speed_mps: 230.0, course_rad: 235f64.to_radians(), hdot_mps: -7.0,
///     speed_rate_mps2: 0.8, course_rate_radps: 0.01, hddot_mps2: -0.3 };
/// let state = NavState::from_paper((-33.9f64).to_radians(), 151.2f64.to_radians(), 8000.0, &m);
/// let d = DTerms::from_ned(&d_exact(&WGS84, &state));
/// assert_relative_eq!(d.d1_mps2, 1.436_927_894_087_74, max_relative = 1e-12);
/// assert_relative_eq!(d.d2_mps2, -1.983_306_854_049_95, max_relative = 1e-12);
/// assert_relative_eq!(d.d_mps2, -0.285_480_981_782_974, max_relative = 1e-12);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DTerms {
    /// D1 = D_N (m/s²).
    pub d1_mps2: f64,
    /// D2 = D_E (m/s²).
    pub d2_mps2: f64,
    /// D = −D_D, the vertical (up) term (m/s²).
    pub d_mps2: f64,
}

impl DTerms {
    /// From the NED motion term: `D1 = D_N`, `D2 = D_E`, `D = −D_D` (conventions §1).
    pub fn from_ned(d: &Vector<Ned>) -> Self {
        Self {
            d1_mps2: d.north(),
            d2_mps2: d.east(),
            d_mps2: -d.down(),
        }
    }

    /// Back to the NED motion term `(D1, D2, −D)`.
    pub fn to_ned(&self) -> Vector<Ned> {
        Vector::new(self.d1_mps2, self.d2_mps2, -self.d_mps2)
    }
}

impl NavState {
    /// The navigation state of a base at `(lat_rad, lon_rad, h_m)` moving with the paper's
    /// parameters `m`: `v^n = (V cos k, V sin k, −ḣ)`,
    /// `dv^n/dt = (V̇ cos k − V k̇ sin k, V̇ sin k + V k̇ cos k, −ḧ)` (conventions §1).
    ///
    /// # Examples
    ///
    /// Heading east (k = 90°) at 78 m/s, speeding up at 0.5 m/s² and turning right at
    /// 0.01 rad/s, climbing at 2 m/s: the turn's centripetal acceleration `V k̇` = 0.78 m/s²
    /// points south.
    ///
    /// ```
    /// use accalign_core::motion::{NavState, PaperMotion};
    /// use approx::assert_relative_eq;
    /// use nalgebra::Vector3;
    ///
    /// let m = PaperMotion { speed_mps: 78.0, course_rad: 90f64.to_radians(), hdot_mps: 2.0,
    ///     speed_rate_mps2: 0.5, course_rate_radps: 0.01, ..PaperMotion::default() };
    /// let s = NavState::from_paper(0.8, 0.0, 0.0, &m);
    /// let (v, a) = (s.v_ned_mps.as_nalgebra(), s.a_ned_mps2.as_nalgebra());
    /// assert_relative_eq!(*v, Vector3::new(0.0, 78.0, -2.0), epsilon = 1e-14);
    /// assert_relative_eq!(*a, Vector3::new(-0.78, 0.5, 0.0), epsilon = 1e-15);
    /// ```
    pub fn from_paper(lat_rad: f64, lon_rad: f64, h_m: f64, m: &PaperMotion) -> Self {
        let (s, c) = (sin(m.course_rad), cos(m.course_rad));
        let v = m.speed_mps;
        Self {
            lat_rad,
            lon_rad,
            h_m,
            v_ned_mps: Vector::new(v * c, v * s, -m.hdot_mps),
            a_ned_mps2: Vector::new(
                m.speed_rate_mps2 * c - v * m.course_rate_radps * s,
                m.speed_rate_mps2 * s + v * m.course_rate_radps * c,
                -m.hddot_mps2,
            ),
        }
    }

    /// The paper's parameters of this state, inverse of [`Self::from_paper`]. At zero
    /// horizontal speed the course is undefined: it is returned as 0 and k̇ as 0.
    ///
    /// # Examples
    ///
    /// Flying due west at 10 m/s and sinking at 2 m/s: V = 10 m/s, k = 270°, ḣ = −2 m/s.
    ///
    /// ```
    /// use accalign_core::frames::Vector;
    /// use accalign_core::motion::NavState;
    /// use approx::assert_relative_eq;
    ///
    /// let state = NavState { v_ned_mps: Vector::new(0.0, -10.0, 2.0), ..NavState::default() };
    /// let m = state.to_paper();
    /// assert_relative_eq!(m.speed_mps, 10.0, max_relative = 1e-15);
    /// assert_relative_eq!(m.course_rad, 270f64.to_radians(), max_relative = 1e-15);
    /// assert_relative_eq!(m.hdot_mps, -2.0, max_relative = 1e-15);
    /// ```
    pub fn to_paper(&self) -> PaperMotion {
        let (vn, ve) = (self.v_ned_mps.north(), self.v_ned_mps.east());
        let (an, ae) = (self.a_ned_mps2.north(), self.a_ned_mps2.east());
        let v = crate::math::sqrt(vn * vn + ve * ve);
        let (course_rad, speed_rate_mps2, course_rate_radps) = if v > 0.0 {
            let k = crate::math::atan2(ve, vn);
            let k = if k < 0.0 {
                k + 2.0 * core::f64::consts::PI
            } else {
                k
            };
            (k, (vn * an + ve * ae) / v, (vn * ae - ve * an) / (v * v))
        } else {
            (0.0, 0.0, 0.0)
        };
        PaperMotion {
            speed_mps: v,
            course_rad,
            hdot_mps: -self.v_ned_mps.down(),
            speed_rate_mps2,
            course_rate_radps,
            hddot_mps2: -self.a_ned_mps2.down(),
        }
    }
}

/// Time derivatives of geodetic coordinates: `(φ̇, λ̇, ḣ)` (rad/s, rad/s, m/s) or their second
/// derivatives `(φ̈, λ̈, ḧ)` (rad/s², rad/s², m/s²).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GeodeticRates {
    /// Latitude rate (rad/s) or acceleration (rad/s²).
    pub lat: f64,
    /// Longitude rate (rad/s) or acceleration (rad/s²).
    pub lon: f64,
    /// Height rate (m/s) or acceleration (m/s²), up positive.
    pub h: f64,
}

impl NavState {
    /// The state of a point moving along geodetic coordinates with first derivatives `d1` and
    /// second derivatives `d2` (theory §6.1, conventions §1): `v_N = (M+h) φ̇`,
    /// `v_E = (N+h) cos φ λ̇`, `v_D = −ḣ`, and `a^n = dv^n/dt` by the chain rule,
    /// `a_N = (M+h) φ̈ + (M' φ̇ + ḣ) φ̇`,
    /// `a_E = (N+h) cos φ λ̈ + [(N' φ̇ + ḣ) cos φ − (N+h) sin φ φ̇] λ̇`, `a_D = −ḧ`.
    ///
    /// # Examples
    ///
    /// On the equator `M = a (1 − e²)`, `N = a` and `M' = N' = 0`, so at constant rates
    /// `v = (a (1 − e²) φ̇, a λ̇, −ḣ)` and `a^n = (ḣ φ̇, ḣ λ̇, 0)` (WGS-84 a = 6378137 m,
    /// e² = 0.00669437999014):
    ///
    /// ```
    /// use accalign_core::earth::WGS84;
    /// use accalign_core::motion::{GeodeticRates, NavState};
    /// use approx::assert_relative_eq;
    /// use nalgebra::Vector3;
    ///
    /// let (a, e2) = (6_378_137.0, 6.694_379_990_14e-3);
    /// let d1 = GeodeticRates { lat: 1e-5, lon: 2e-5, h: 3.0 };
    /// let d2 = GeodeticRates::default();
    /// let s = NavState::from_geodetic_rates(&WGS84, 0.0, 0.0, 0.0, &d1, &d2);
    /// let v_want = Vector3::new(a * (1.0 - e2) * 1e-5, a * 2e-5, -3.0);
    /// assert_relative_eq!(*s.v_ned_mps.as_nalgebra(), v_want, max_relative = 1e-13);
    /// let a_want = Vector3::new(3e-5, 6e-5, 0.0);
    /// assert_relative_eq!(*s.a_ned_mps2.as_nalgebra(), a_want, max_relative = 1e-13);
    /// ```
    pub fn from_geodetic_rates(
        ell: &Ellipsoid,
        lat_rad: f64,
        lon_rad: f64,
        h_m: f64,
        d1: &GeodeticRates,
        d2: &GeodeticRates,
    ) -> Self {
        let (rm, rn) = radii_at_height_m(ell, lat_rad, h_m);
        let (dm, dn) = ell.radii_derivatives(lat_rad);
        let (s, c) = (sin(lat_rad), cos(lat_rad));
        let a_n = rm * d2.lat + (dm * d1.lat + d1.h) * d1.lat;
        let a_e = rn * c * d2.lon + ((dn * d1.lat + d1.h) * c - rn * s * d1.lat) * d1.lon;
        Self {
            lat_rad,
            lon_rad,
            h_m,
            v_ned_mps: Vector::new(rm * d1.lat, rn * c * d1.lon, -d1.h),
            a_ned_mps2: Vector::new(a_n, a_e, -d2.h),
        }
    }
}

/// Earth rate in NED `Ω_ie^n = Ω (cos φ, 0, −sin φ)` (rad/s) (conventions §1).
///
/// # Examples
///
/// Horizontal and northward on the equator, straight up (−down) at the north pole, with
/// WGS-84's Ω = 7.292115e-5 rad/s:
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::motion::earth_rate_ned;
/// use approx::assert_relative_eq;
/// use nalgebra::Vector3;
///
/// let omega = 7.292_115e-5;
/// let equator = earth_rate_ned(&WGS84, 0.0);
/// assert_relative_eq!(*equator.as_nalgebra(), Vector3::new(omega, 0.0, 0.0), epsilon = 1e-20);
/// let pole = earth_rate_ned(&WGS84, 90f64.to_radians());
/// assert_relative_eq!(*pole.as_nalgebra(), Vector3::new(0.0, 0.0, -omega), epsilon = 1e-20);
/// ```
pub fn earth_rate_ned(ell: &Ellipsoid, lat_rad: f64) -> Vector<Ned> {
    let w = ell.omega_radps;
    Vector::new(w * cos(lat_rad), 0.0, -w * sin(lat_rad))
}

/// The radii of curvature at the point's height, `(M + h, N + h)` (m), with M, N the meridian
/// and prime-vertical radii at geodetic latitude `lat_rad` (theory §6.1, §6.3).
///
/// # Examples
///
/// 1 km above the equator: `(a (1 − e²) + h, a + h)` (WGS-84 a = 6378137 m,
/// e² = 0.00669437999014):
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::motion::radii_at_height_m;
/// use approx::assert_relative_eq;
///
/// let (a, e2) = (6_378_137.0, 6.694_379_990_14e-3);
/// let (m_h, n_h) = radii_at_height_m(&WGS84, 0.0, 1000.0);
/// assert_relative_eq!(m_h, a * (1.0 - e2) + 1000.0, max_relative = 1e-14);
/// assert_relative_eq!(n_h, a + 1000.0, max_relative = 1e-15);
/// ```
pub fn radii_at_height_m(ell: &Ellipsoid, lat_rad: f64, h_m: f64) -> (f64, f64) {
    let r = ell.radii(lat_rad);
    (r.meridian_m + h_m, r.prime_vertical_m + h_m)
}

/// Transport rate `ω_en^n = (v_E/(N+h), −v_N/(M+h), −v_E tan φ/(N+h))` (rad/s) (conventions §1).
///
/// # Examples
///
/// 100 m/s east on the equator turns the local frame about north at `V/a` (a = 6378137 m):
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::frames::Vector;
/// use accalign_core::motion::{NavState, transport_rate_ned};
/// use approx::assert_relative_eq;
/// use nalgebra::Vector3;
///
/// let state = NavState { v_ned_mps: Vector::new(0.0, 100.0, 0.0), ..NavState::default() };
/// let w = transport_rate_ned(&WGS84, &state);
/// let want = Vector3::new(100.0 / 6_378_137.0, 0.0, 0.0);
/// assert_relative_eq!(*w.as_nalgebra(), want, epsilon = 1e-20, max_relative = 1e-15);
/// ```
pub fn transport_rate_ned(ell: &Ellipsoid, state: &NavState) -> Vector<Ned> {
    let (rm, rn) = radii_at_height_m(ell, state.lat_rad, state.h_m);
    transport_rate_with_radii(state, rm, rn)
}

/// `ω_en^n` with the meridian radius `rm` standing for M + h and `rn` for N + h (m).
fn transport_rate_with_radii(state: &NavState, rm: f64, rn: f64) -> Vector<Ned> {
    let v = &state.v_ned_mps;
    Vector::new(
        v.east() / rn,
        -v.north() / rm,
        -v.east() * tan(state.lat_rad) / rn,
    )
}

/// `D^n = dv^n/dt + (2 Ω_ie^n + ω_en^n) × v^n` with `rm`, `rn` standing for M + h, N + h (m).
fn d_with_radii(ell: &Ellipsoid, state: &NavState, rm: f64, rn: f64) -> Vector<Ned> {
    let w = earth_rate_ned(ell, state.lat_rad) * 2.0 + transport_rate_with_radii(state, rm, rn);
    state.a_ned_mps2 + w.cross(&state.v_ned_mps)
}

/// The Coriolis acceleration `2 Ω_ie^n × v^n` (m/s²) (conventions §1).
///
/// # Examples
///
/// 100 m/s east on the equator: `2 Ω V` = 0.0145842 m/s² pointing down (Ω = 7.292115e-5
/// rad/s), the Coriolis part of the Eötvös effect.
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::frames::Vector;
/// use accalign_core::motion::{NavState, coriolis_ned};
/// use approx::assert_relative_eq;
/// use nalgebra::Vector3;
///
/// let state = NavState { v_ned_mps: Vector::new(0.0, 100.0, 0.0), ..NavState::default() };
/// let c = coriolis_ned(&WGS84, &state);
/// let want = Vector3::new(0.0, 0.0, 2.0 * 7.292_115e-5 * 100.0);
/// assert_relative_eq!(*c.as_nalgebra(), want, epsilon = 1e-18, max_relative = 1e-15);
/// ```
pub fn coriolis_ned(ell: &Ellipsoid, state: &NavState) -> Vector<Ned> {
    (earth_rate_ned(ell, state.lat_rad) * 2.0).cross(&state.v_ned_mps)
}

/// The motion term, exact on the ellipsoid (theory §6.3–6.4, §5.7; conventions §1):
/// `D^n = dv^n/dt + (2 Ω_ie^n + ω_en^n) × v^n` (m/s²), the inertial acceleration minus that
/// of an Earth-fixed point at the same place. Zero at rest.
///
/// # Examples
///
/// Level, unaccelerated flight due east at 78 m/s at 45°N (theory §6.5; the `D_terms` case
/// "east_level_45deg_78mps" of `tests/data/test_vectors.json`): D = −899.611998926919 mGal,
/// D1 = +899.611998926919 mGal, D2 = 0, i.e. `D^n = (D1, D2, −D)`.
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::motion::{NavState, PaperMotion, d_exact};
/// use approx::{assert_abs_diff_eq, assert_relative_eq};
///
/// let m = PaperMotion { speed_mps: 78.0, course_rad: 90f64.to_radians(), ..Default::default() };
/// let d = d_exact(&WGS84, &NavState::from_paper(45f64.to_radians(), 0.5236, 0.0, &m));
/// assert_relative_eq!(d.north(), 8.996_119_989_269_19e-3, max_relative = 1e-12);
/// assert_abs_diff_eq!(d.east(), 0.0, epsilon = 1e-15);
/// assert_relative_eq!(d.down(), 8.996_119_989_269_19e-3, max_relative = 1e-12);
/// ```
pub fn d_exact(ell: &Ellipsoid, state: &NavState) -> Vector<Ned> {
    Site::new(ell, state).d_exact(ell, state)
}

/// What the exact terms of one sample share: `sin φ`, `cos φ` and the radii `M + h`, `N + h`,
/// computed once (one `sin`, one `cos`, one `sqrt`) for [`d_exact`], [`coriolis_ned`] and
/// [`eotvos_exact_mps2`] together.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Site {
    sin_lat: f64,
    cos_lat: f64,
    rm: f64,
    rn: f64,
}

impl Site {
    #[inline]
    pub(crate) fn new(ell: &Ellipsoid, state: &NavState) -> Self {
        let (sin_lat, cos_lat) = (sin(state.lat_rad), cos(state.lat_rad));
        let r = ell.radii_from_sin(sin_lat);
        Self {
            sin_lat,
            cos_lat,
            rm: r.meridian_m + state.h_m,
            rn: r.prime_vertical_m + state.h_m,
        }
    }

    /// `2 Ω_ie^n` (rad/s).
    #[inline]
    fn twice_earth_rate(&self, ell: &Ellipsoid) -> Vector<Ned> {
        let w = ell.omega_radps;
        Vector::new(w * self.cos_lat, 0.0, -w * self.sin_lat) * 2.0
    }

    /// [`d_exact`]; `tan φ` as `sin φ / cos φ`.
    #[inline]
    pub(crate) fn d_exact(&self, ell: &Ellipsoid, state: &NavState) -> Vector<Ned> {
        let v = &state.v_ned_mps;
        let transport = Vector::new(
            v.east() / self.rn,
            -v.north() / self.rm,
            -v.east() * (self.sin_lat / self.cos_lat) / self.rn,
        );
        let w = self.twice_earth_rate(ell) + transport;
        state.a_ned_mps2 + w.cross(v)
    }

    /// [`coriolis_ned`].
    #[inline]
    pub(crate) fn coriolis(&self, ell: &Ellipsoid, state: &NavState) -> Vector<Ned> {
        self.twice_earth_rate(ell).cross(&state.v_ned_mps)
    }

    /// [`eotvos_exact_mps2`].
    #[inline]
    pub(crate) fn eotvos(&self, ell: &Ellipsoid, state: &NavState) -> f64 {
        let (vn, ve) = (state.v_ned_mps.north(), state.v_ned_mps.east());
        vn * vn / self.rm + ve * ve / self.rn + 2.0 * ell.omega_radps * ve * self.cos_lat
    }
}

/// The acceleration relative to the Earth `a_rel^n = D^n − 2 Ω_ie^n × v^n` (m/s²)
/// (conventions §1, "motion acceleration").
///
/// # Examples
///
/// Steady 100 m/s east on the equator follows a circle of radius a about the centre: the
/// relative acceleration is the centripetal `V²/a` pointing down (a = 6378137 m).
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::frames::Vector;
/// use accalign_core::motion::{NavState, relative_acceleration_ned};
/// use approx::assert_relative_eq;
/// use nalgebra::Vector3;
///
/// let state = NavState { v_ned_mps: Vector::new(0.0, 100.0, 0.0), ..NavState::default() };
/// let a = relative_acceleration_ned(&WGS84, &state);
/// let want = Vector3::new(0.0, 0.0, 100.0 * 100.0 / 6_378_137.0);
/// assert_relative_eq!(*a.as_nalgebra(), want, epsilon = 1e-17, max_relative = 1e-13);
/// ```
pub fn relative_acceleration_ned(ell: &Ellipsoid, state: &NavState) -> Vector<Ned> {
    d_exact(ell, state) - coriolis_ned(ell, state)
}

/// Specific force in NED `f^n = D^n − g^n` (m/s²) (conventions §1, theory §0 conclusion 3),
/// with g^n the closed-form normal gravity at the point and the given deflection.
///
/// # Examples
///
/// At rest on the equator a triad reads `(0, 0, −γ_e)`, γ_e = 9.7803253359 m/s² (WGS-84);
/// flying east at 78 m/s at 45°N with ζ = 5e-5 rad, η = −3e-5 rad it reads case
/// "east_level_45deg_78mps" of `specific_force_vector` in `tests/data/test_vectors.json`
/// (there north, east, up, with Somigliana's γ: the closed form agrees to 4e-12 m/s²).
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::gravity::Deflection;
/// use accalign_core::motion::{NavState, PaperMotion, specific_force_ned};
/// use approx::assert_relative_eq;
///
/// let rest = specific_force_ned(&WGS84, &NavState::default(), Deflection::default());
/// assert_relative_eq!(rest.down(), -9.780_325_335_9, max_relative = 1e-12);
/// let m = PaperMotion { speed_mps: 78.0, course_rad: 90f64.to_radians(), ..Default::default() };
/// let state = NavState::from_paper(45f64.to_radians(), 0.0, 0.0, &m);
/// let f = specific_force_ned(&WGS84, &state, Deflection { zeta_rad: 5e-5, eta_rad: -3e-5 });
/// assert_relative_eq!(f.north(), 9.486_429_877_737_85e-3, max_relative = 1e-12);
/// assert_relative_eq!(f.east(), -2.941_859_330_811_97e-4, max_relative = 1e-12);
/// assert_relative_eq!(f.down(), -9.797_201_649_383_97, max_relative = 1e-12);
/// ```
pub fn specific_force_ned(
    ell: &Ellipsoid,
    state: &NavState,
    deflection: Deflection,
) -> Vector<Ned> {
    d_exact(ell, state) - gravity_ned(ell, state.lat_rad, state.h_m, deflection)
}

/// The vertical acceleration ḧ = −dv_D/dt of a state (m/s², up positive).
fn hddot_mps2(state: &NavState) -> f64 {
    -state.a_ned_mps2.down()
}

/// How the motion term is modelled (theory §5.7, §6.3–6.4). [`DModel::Exact`], the physical
/// one, is the default.
///
/// # Examples
///
/// The vertical term of the four models for 78 m/s due east at 45°N, against the case
/// "east_level_45deg_78mps" of `D_terms` in `tests/data/test_vectors.json` (m/s²):
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::motion::{DModel, NavState, PaperMotion};
/// use approx::assert_relative_eq;
///
/// let m = PaperMotion { speed_mps: 78.0, course_rad: 90f64.to_radians(), ..Default::default() };
/// let state = NavState::from_paper(45f64.to_radians(), 0.0, 0.0, &m);
/// let d = |model: DModel| model.d_up_mps2(&WGS84, &state);
/// assert_relative_eq!(d(DModel::Exact), -8.996_119_989_269_19e-3, max_relative = 1e-12);
/// assert_relative_eq!(d(DModel::PaperGeocentric), -8.996_119_989_269_19e-3, max_relative = 1e-12);
/// assert_relative_eq!(d(DModel::PaperSpherical), -8.999_319_522_845_32e-3, max_relative = 1e-12);
/// assert_relative_eq!(d(DModel::Harlan), -8.996_118_646_653_27e-3, max_relative = 1e-12);
/// assert!(DModel::Harlan.d_ned(&WGS84, &state).is_none()); // vertical channel only
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum DModel {
    /// Exact on the ellipsoid, `D^n = dv^n/dt + (2 Ω_ie^n + ω_en^n) × v^n`: [`d_exact`]
    /// (theory §6.3 "(11-exact)", §6.4).
    #[default]
    Exact,
    /// Harlan (1968) eq. 17, first order in the flattening, vertical channel only:
    /// [`d_up_harlan_mps2`] (theory §6.3 "(11-Harlan)").
    Harlan,
    /// The paper level: M + h and N + h replaced by the spherical radius r = r0 + h with the
    /// paper's r0 = a (1 − e sin²φ): [`d_paper_spherical`] (theory §6.3 "(11-paper-level)",
    /// §6.4).
    PaperSpherical,
    /// The paper's geocentric formulas of conclusion 3 with exact geocentric coordinates of the
    /// point: [`d_paper_geocentric`] (theory §5.7). Equal to `Exact` up to rounding.
    PaperGeocentric,
}

crate::named!(
    DModel,
    "D model",
    [
        (Exact, "exact"),
        (Harlan, "harlan"),
        (PaperSpherical, "paper_spherical"),
        (PaperGeocentric, "paper_geocentric"),
    ]
);

impl DModel {
    /// The vertical (up) term D (m/s²) of this model (theory §5.7, §6.3); defined for every
    /// model.
    pub fn d_up_mps2(self, ell: &Ellipsoid, state: &NavState) -> f64 {
        match self.d_ned(ell, state) {
            Some(d) => -d.down(),
            None => d_up_harlan_mps2(ell, state),
        }
    }

    /// The full motion term `D^n` (m/s², NED) of this model, `None` for [`DModel::Harlan`],
    /// which has a vertical channel only (theory §5.7, §6.3–6.4).
    pub fn d_ned(self, ell: &Ellipsoid, state: &NavState) -> Option<Vector<Ned>> {
        match self {
            Self::Exact => Some(d_exact(ell, state)),
            Self::Harlan => None,
            Self::PaperSpherical => Some(d_paper_spherical(ell, state)),
            Self::PaperGeocentric => Some(d_paper_geocentric(ell, state)),
        }
    }

    /// The paper's `(D1, D2, D)` (m/s²) of this model, `None` for [`DModel::Harlan`]
    /// (theory §5.7, §6.3–6.4; conventions §1).
    pub fn d_terms(self, ell: &Ellipsoid, state: &NavState) -> Option<DTerms> {
        self.d_ned(ell, state).map(|d| DTerms::from_ned(&d))
    }
}

/// The paper's spherical radius `r = r0 + h` (m) with its first-order geocentric radius
/// `r0 = a (1 − e sin²φ)`, `e` the flattening (theory §6.1 eq. (7), §6.3 "(11-paper-level)").
///
/// This r0, not the exact geocentric radius, is what reproduces the spec's
/// `method_paper_level_spherical_r0_plus_h` vectors to 1e-12 m/s².
///
/// # Examples
///
/// At 45° `r0 = a (1 − f/2)` = 6367444.65712259 m (`height_terms[0]` of
/// `tests/data/test_vectors.json`), plus the height:
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::motion::paper_spherical_radius_m;
/// use approx::assert_relative_eq;
///
/// let r = paper_spherical_radius_m(&WGS84, 45f64.to_radians(), 3000.0);
/// assert_relative_eq!(r, 6_367_444.657_122_59 + 3000.0, max_relative = 1e-14);
/// ```
pub fn paper_spherical_radius_m(ell: &Ellipsoid, lat_rad: f64, h_m: f64) -> f64 {
    ell.geocentric_radius_paper_m(lat_rad) + h_m
}

/// The motion term with both M + h and N + h replaced by one radius `radius_m` (m)
/// (theory §6.3 "(11-paper-level)", §6.4 last bullets), in NED (m/s²):
/// `D = ḧ − V²/r − 2 Ω V_E cos φ`, `D1 = V̇_N + V_N ḣ/r + V_E² tan φ/r + 2 Ω V_E sin φ`,
/// `D2 = V̇_E + V_E ḣ/r − V_N V_E tan φ/r − 2 Ω V_N sin φ + 2 Ω ḣ cos φ`.
///
/// # Examples
///
/// 100 m/s east on the equator on a sphere of R = 6371 km: `D = −V²/R − 2 Ω V`, D1 = D2 = 0
/// (Ω = 7.292115e-5 rad/s).
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::frames::Vector;
/// use accalign_core::motion::{NavState, d_spherical};
/// use approx::{assert_abs_diff_eq, assert_relative_eq};
///
/// let (v, r, omega) = (100.0, 6_371_000.0, 7.292_115e-5);
/// let state = NavState { v_ned_mps: Vector::new(0.0, v, 0.0), ..NavState::default() };
/// let d = d_spherical(&WGS84, &state, r);
/// assert_relative_eq!(-d.down(), -v * v / r - 2.0 * omega * v, max_relative = 1e-14);
/// assert_abs_diff_eq!(d.north().hypot(d.east()), 0.0, epsilon = 1e-18);
/// ```
pub fn d_spherical(ell: &Ellipsoid, state: &NavState, radius_m: f64) -> Vector<Ned> {
    d_with_radii(ell, state, radius_m, radius_m)
}

/// The paper-level motion term (m/s², NED): [`d_spherical`] with
/// [`paper_spherical_radius_m`] (theory §6.3 "(11-paper-level)", §6.4). Errs versus
/// [`d_exact`] by ≈ −(V²/a)·2e[cos²k cos 2φ − sin²k sin²φ], up to ≈ 2 mGal at 200 m/s.
///
/// # Examples
///
/// 78 m/s due east at 45°N: D = −D1 = −0.00899931952284532 m/s², the
/// `method_paper_level_spherical_r0_plus_h` value of case "east_level_45deg_78mps" in
/// `tests/data/test_vectors.json`, 0.32 mGal below the exact −0.00899611998926919:
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::motion::{NavState, PaperMotion, d_paper_spherical};
/// use approx::assert_relative_eq;
///
/// let m = PaperMotion { speed_mps: 78.0, course_rad: 90f64.to_radians(), ..Default::default() };
/// let d = d_paper_spherical(&WGS84, &NavState::from_paper(45f64.to_radians(), 0.0, 0.0, &m));
/// assert_relative_eq!(d.north(), 8.999_319_522_845_32e-3, max_relative = 1e-12);
/// assert_relative_eq!(-d.down(), -8.999_319_522_845_32e-3, max_relative = 1e-12);
/// ```
pub fn d_paper_spherical(ell: &Ellipsoid, state: &NavState) -> Vector<Ned> {
    let r = paper_spherical_radius_m(ell, state.lat_rad, state.h_m);
    d_spherical(ell, state, r)
}

/// The exact Eötvös correction (m/s²) (theory §6.3 "Relation to the Eötvös correction"):
/// `E = V_N²/(M+h) + V_E²/(N+h) + 2 Ω V_E cos φ`, so that `D = ḧ − E` exactly.
///
/// # Examples
///
/// 100 m/s east on the equator, where `N = a`: the classic `2 Ω V cos φ + V²/R` with R = a
/// (Ω = 7.292115e-5 rad/s, a = 6378137 m), 1615.2 mGal:
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::frames::Vector;
/// use accalign_core::motion::{NavState, eotvos_exact_mps2};
/// use approx::assert_relative_eq;
///
/// let (v, omega, a) = (100.0, 7.292_115e-5, 6_378_137.0);
/// let state = NavState { v_ned_mps: Vector::new(0.0, v, 0.0), ..NavState::default() };
/// let classic = 2.0 * omega * v * 0f64.cos() + v * v / a;
/// assert_relative_eq!(eotvos_exact_mps2(&WGS84, &state), classic, max_relative = 1e-14);
/// assert_relative_eq!(classic, 1.615_208_594_288_74e-2, max_relative = 1e-14);
/// ```
pub fn eotvos_exact_mps2(ell: &Ellipsoid, state: &NavState) -> f64 {
    Site::new(ell, state).eotvos(ell, state)
}

/// Harlan's (1968) eq. 17 Eötvös correction (m/s²), first order in the flattening `e`,
/// velocity at flight height (theory §6.3 "(11-Harlan)"):
/// `E = (V_N²/a)[1 − h/a + e(2 − 3 sin²φ)] + (V_E²/a)[1 − h/a − e sin²φ] + 2 Ω V_E cos φ`.
///
/// # Examples
///
/// 78 m/s due east at 45°N: E = 0.00899611864665327 m/s² (`harlan1968_eq17_D` = −E of case
/// "east_level_45deg_78mps" in `tests/data/test_vectors.json`), 0.00013 mGal from the exact:
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::motion::{NavState, PaperMotion, eotvos_harlan_mps2};
/// use approx::assert_relative_eq;
///
/// let m = PaperMotion { speed_mps: 78.0, course_rad: 90f64.to_radians(), ..Default::default() };
/// let state = NavState::from_paper(45f64.to_radians(), 0.0, 0.0, &m);
/// let e = eotvos_harlan_mps2(&WGS84, &state);
/// assert_relative_eq!(e, 8.996_118_646_653_27e-3, max_relative = 1e-12);
/// ```
pub fn eotvos_harlan_mps2(ell: &Ellipsoid, state: &NavState) -> f64 {
    let (a, e) = (ell.a_m, ell.flattening);
    let s2 = sin(state.lat_rad) * sin(state.lat_rad);
    let (vn, ve) = (state.v_ned_mps.north(), state.v_ned_mps.east());
    let height = 1.0 - state.h_m / a;
    vn * vn / a * (height + e * (2.0 - 3.0 * s2))
        + ve * ve / a * (height - e * s2)
        + 2.0 * ell.omega_radps * ve * cos(state.lat_rad)
}

/// The classic spherical Eötvös correction (m/s²) `E = 2 Ω V cos φ sin k + V²/R`
/// (theory §6.3), with `V sin k = V_E`, V the horizontal ground speed and `radius_m` the
/// sphere's radius R (m), e.g. N + h or a mean Earth radius.
///
/// # Examples
///
/// 100 m/s due east at 60°N on the mean sphere R = 6371 km, by hand: `2 Ω V cos 60° + V²/R`
/// = Ω V + V²/R, 886.17 mGal (Ω = 7.292115e-5 rad/s):
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::motion::{NavState, PaperMotion, eotvos_classic_mps2};
/// use approx::assert_relative_eq;
///
/// let (v, r, omega) = (100.0, 6_371_000.0, 7.292_115e-5);
/// let m = PaperMotion { speed_mps: v, course_rad: 90f64.to_radians(), ..Default::default() };
/// let state = NavState::from_paper(60f64.to_radians(), 0.0, 0.0, &m);
/// let e = eotvos_classic_mps2(&WGS84, &state, r);
/// assert_relative_eq!(e, omega * v + v * v / r, max_relative = 1e-14);
/// assert_relative_eq!(e, 8.861_727e-3, max_relative = 1e-6);
/// ```
pub fn eotvos_classic_mps2(ell: &Ellipsoid, state: &NavState, radius_m: f64) -> f64 {
    let (vn, ve) = (state.v_ned_mps.north(), state.v_ned_mps.east());
    2.0 * ell.omega_radps * ve * cos(state.lat_rad) + (vn * vn + ve * ve) / radius_m
}

/// The vertical term of Harlan (1968) eq. 17, `D = ḧ − E_Harlan` (m/s², up positive)
/// (theory §6.3 "(11-Harlan)"); within 0.0063 mGal of the exact D in the spec's cases.
///
/// # Examples
///
/// The `D_terms` case "general_manoeuvre_south" of `tests/data/test_vectors.json`
/// (`harlan1968_eq17_D` = −0.285480918374313 m/s², 0.0063 mGal from the exact D):
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::motion::{NavState, PaperMotion, d_up_harlan_mps2};
/// use approx::assert_relative_eq;
///
/// let m = PaperMotion { speed_mps: 230.0, course_rad: 235f64.to_radians(), hdot_mps: -7.0,
///     speed_rate_mps2: 0.8, course_rate_radps: 0.01, hddot_mps2: -0.3 };
/// let state = NavState::from_paper((-33.9f64).to_radians(), 151.2f64.to_radians(), 8000.0, &m);
/// let d = d_up_harlan_mps2(&WGS84, &state);
/// assert_relative_eq!(d, -0.285_480_918_374_313, max_relative = 1e-12);
/// ```
pub fn d_up_harlan_mps2(ell: &Ellipsoid, state: &NavState) -> f64 {
    hddot_mps2(state) - eotvos_harlan_mps2(ell, state)
}

/// Exact geocentric spherical coordinates of the moving point and their first and second time
/// derivatives relative to the Earth (theory §5.3, §5.7): the inputs of the paper's
/// geocentric formulas.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GeocentricKinematics {
    /// Geocentric radius r of the point (m).
    pub r_m: f64,
    /// Geocentric latitude φc of the point (rad).
    pub phic_rad: f64,
    /// ξ = φ − φc of the point (rad).
    pub xi_rad: f64,
    /// ṙ (m/s).
    pub rdot_mps: f64,
    /// r̈ (m/s²).
    pub rddot_mps2: f64,
    /// φ̇c (rad/s).
    pub phicdot_radps: f64,
    /// φ̈c (rad/s²).
    pub phicddot_radps2: f64,
    /// λ̇, the longitude rate relative to the Earth (rad/s).
    pub lamdot_radps: f64,
    /// λ̈ (rad/s²).
    pub lamddot_radps2: f64,
}

/// Rates of the meridian-plane coordinates ρ = (N+h) cos φ, z = (N(1−e2)+h) sin φ (m/s, m/s²).
struct MeridianRates {
    rho: f64,
    rho_dot: f64,
    z_dot: f64,
    rho_ddot: f64,
    z_ddot: f64,
}

/// `(ρ̇, ż)` is `(V_N, ḣ)` turned by φ (∂ρ/∂φ = −(M+h) sin φ, ∂z/∂φ = (M+h) cos φ), and
/// `(ρ̈, z̈)` follows with `φ̇ = V_N/(M+h)`.
fn meridian_rates(ell: &Ellipsoid, state: &NavState) -> MeridianRates {
    let (rm, _) = radii_at_height_m(ell, state.lat_rad, state.h_m);
    let (s, c) = (sin(state.lat_rad), cos(state.lat_rad));
    let (vn, hd) = (state.v_ned_mps.north(), -state.v_ned_mps.down());
    let (an, hdd) = (state.a_ned_mps2.north(), hddot_mps2(state));
    let phidot = vn / rm;
    let (rho_dot, z_dot) = (-vn * s + hd * c, vn * c + hd * s);
    MeridianRates {
        rho: ell.meridian_plane(state.lat_rad, state.h_m).0,
        rho_dot,
        z_dot,
        rho_ddot: -an * s + hdd * c - phidot * z_dot,
        z_ddot: an * c + hdd * s + phidot * rho_dot,
    }
}

/// The exact geocentric coordinates r, φc, ξ of the point and their rates ṙ, r̈, φ̇c, φ̈c,
/// λ̇, λ̈ from a navigation state (theory §5.3, §5.7, §6.1 "exact relations"), by turning the
/// meridian-plane velocity and acceleration into polar components. Singular at the poles
/// (λ̇ = V_E/ρ), where the values are not finite.
///
/// # Examples
///
/// The `derived.geocentric` values of case "general_manoeuvre_south" in
/// `tests/data/test_vectors.json`:
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::motion::{NavState, PaperMotion, geocentric_kinematics};
/// use approx::assert_relative_eq;
///
/// let m = PaperMotion { speed_mps: 230.0, course_rad: 235f64.to_radians(), hdot_mps: -7.0,
///     speed_rate_mps2: 0.8, course_rate_radps: 0.01, hddot_mps2: -0.3 };
/// let state = NavState::from_paper((-33.9f64).to_radians(), 151.2f64.to_radians(), 8000.0, &m);
/// let g = geocentric_kinematics(&WGS84, &state);
/// assert_relative_eq!(g.r_m, 6_379_523.037_018_72, max_relative = 1e-14);
/// assert_relative_eq!(g.phic_rad, -0.588_564_988_783_694, max_relative = 1e-14);
/// assert_relative_eq!(g.rdot_mps, -7.409_140_395_549_73, max_relative = 1e-12);
/// assert_relative_eq!(g.lamdot_radps, -3.550_728_722_592_59e-5, max_relative = 1e-12);
/// ```
pub fn geocentric_kinematics(ell: &Ellipsoid, state: &NavState) -> GeocentricKinematics {
    let (lat, h) = (state.lat_rad, state.h_m);
    let r = ell.geocentric_radius_at_height_m(lat, h);
    let phic = ell.geocentric_latitude_rad(lat, h);
    let (sc, cc) = (sin(phic), cos(phic));
    let m = meridian_rates(ell, state);
    let rdot = m.rho_dot * cc + m.z_dot * sc;
    let phicdot = (m.z_dot * cc - m.rho_dot * sc) / r;
    let radial = m.rho_ddot * cc + m.z_ddot * sc; // r̈ − r φ̇c²
    let transverse = m.z_ddot * cc - m.rho_ddot * sc; // r φ̈c + 2 ṙ φ̇c
    let lamdot = state.v_ned_mps.east() / m.rho;
    GeocentricKinematics {
        r_m: r,
        phic_rad: phic,
        xi_rad: ell.xi_rad(lat, h),
        rdot_mps: rdot,
        rddot_mps2: radial + r * phicdot * phicdot,
        phicdot_radps: phicdot,
        phicddot_radps2: (transverse - 2.0 * rdot * phicdot) / r,
        lamdot_radps: lamdot,
        lamddot_radps2: (state.a_ned_mps2.east() - m.rho_dot * lamdot) / m.rho,
    }
}

/// The paper's geocentric formulas of conclusion 3 (theory §5.7), in NED `(D1, D2, −D)`
/// (m/s²), at geodetic latitude `lat_rad` from geocentric kinematics `g`:
/// `D1 = (r φ̈c + 2ṙ φ̇c) cos ξ − (r̈ − r φ̇c²) sin ξ + r λ̇² cos φc sin φ + 2 Ω r λ̇ cos φc sin φ`,
/// `D2 = r λ̈ cos φc + 2 ṙ λ̇ cos φc − 2 r φ̇c λ̇ sin φc + 2 Ω ṙ cos φc − 2 Ω r φ̇c sin φc`,
/// `D = (r φ̈c + 2ṙ φ̇c) sin ξ + (r̈ − r φ̇c²) cos ξ − r λ̇² cos φc cos φ − 2 Ω r λ̇ cos φc cos φ`.
pub fn d_geocentric(ell: &Ellipsoid, lat_rad: f64, g: &GeocentricKinematics) -> Vector<Ned> {
    let w = ell.omega_radps;
    let (r, rd, pd, ld) = (g.r_m, g.rdot_mps, g.phicdot_radps, g.lamdot_radps);
    let (spc, cpc) = (sin(g.phic_rad), cos(g.phic_rad));
    let (sxi, cxi) = (sin(g.xi_rad), cos(g.xi_rad));
    let (sphi, cphi) = (sin(lat_rad), cos(lat_rad));
    let transverse = r * g.phicddot_radps2 + 2.0 * rd * pd;
    let radial = g.rddot_mps2 - r * pd * pd;
    let spin = r * ld * ld * cpc + 2.0 * w * r * ld * cpc;
    DTerms {
        d1_mps2: transverse * cxi - radial * sxi + spin * sphi,
        d2_mps2: r * g.lamddot_radps2 * cpc + 2.0 * rd * ld * cpc - 2.0 * r * pd * ld * spc
            + 2.0 * w * rd * cpc
            - 2.0 * w * r * pd * spc,
        d_mps2: transverse * sxi + radial * cxi - spin * cphi,
    }
    .to_ned()
}

/// The motion term from the paper's geocentric formulas with the exact geocentric coordinates
/// of the point (m/s², NED) (theory §5.7): [`d_geocentric`] of [`geocentric_kinematics`].
/// Exact, i.e. equal to [`d_exact`] up to rounding; singular at the poles.
///
/// # Examples
///
/// The `method_paper_geocentric_formulas_exact_coords` values of case
/// "general_manoeuvre_south" in `tests/data/test_vectors.json` (m/s²):
///
/// ```
/// use accalign_core::earth::WGS84;
/// use accalign_core::motion::{DTerms, NavState, PaperMotion, d_paper_geocentric};
/// use approx::assert_relative_eq;
///
/// let m = PaperMotion { speed_mps: 230.0, course_rad: 235f64.to_radians(), hdot_mps: -7.0,
///     speed_rate_mps2: 0.8, course_rate_radps: 0.01, hddot_mps2: -0.3 };
/// let state = NavState::from_paper((-33.9f64).to_radians(), 151.2f64.to_radians(), 8000.0, &m);
/// let d = DTerms::from_ned(&d_paper_geocentric(&WGS84, &state));
/// assert_relative_eq!(d.d1_mps2, 1.436_927_894_087_74, max_relative = 1e-12);
/// assert_relative_eq!(d.d2_mps2, -1.983_306_854_049_95, max_relative = 1e-12);
/// assert_relative_eq!(d.d_mps2, -0.285_480_981_782_974, max_relative = 1e-12);
/// ```
pub fn d_paper_geocentric(ell: &Ellipsoid, state: &NavState) -> Vector<Ned> {
    d_geocentric(ell, state.lat_rad, &geocentric_kinematics(ell, state))
}
