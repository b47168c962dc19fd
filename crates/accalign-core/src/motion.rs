//! Motion of the base: the navigation state, the paper's parameterisation and the motion term
//! `D^n = a_rel + 2 Ω × v` (theory §5, §6; contract §1).

use crate::earth::Ellipsoid;
use crate::frames::{Ned, Vector};
use crate::gravity::{Deflection, gravity_ned};
use crate::math::{cos, sin, tan};

/// Position, NED velocity and NED acceleration of the base (contract §1).
///
/// `a_ned_mps2` is the time derivative of the NED velocity components `dv^n/dt`, what
/// differentiating a logged NED velocity gives.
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

/// The paper's D terms (theory §0, conclusion 3; contract §1): north, east and **up**
/// components of `D^n`, so that `(f_N, f_E, f_Up) = (γζ + D1, γη + D2, γ + D)`.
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
    /// From the NED motion term: `D1 = D_N`, `D2 = D_E`, `D = −D_D` (contract §1).
    pub fn from_ned(d: &Vector<Ned>) -> Self {
        Self { d1_mps2: d.north(), d2_mps2: d.east(), d_mps2: -d.down() }
    }

    /// Back to the NED motion term `(D1, D2, −D)`.
    pub fn to_ned(&self) -> Vector<Ned> {
        Vector::new(self.d1_mps2, self.d2_mps2, -self.d_mps2)
    }
}

impl NavState {
    /// The navigation state of a base at `(lat_rad, lon_rad, h_m)` moving with the paper's
    /// parameters `m`: `v^n = (V cos k, V sin k, −ḣ)`,
    /// `dv^n/dt = (V̇ cos k − V k̇ sin k, V̇ sin k + V k̇ cos k, −ḧ)` (contract §1).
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
    pub fn to_paper(&self) -> PaperMotion {
        let (vn, ve) = (self.v_ned_mps.north(), self.v_ned_mps.east());
        let (an, ae) = (self.a_ned_mps2.north(), self.a_ned_mps2.east());
        let v = crate::math::sqrt(vn * vn + ve * ve);
        let (course_rad, speed_rate_mps2, course_rate_radps) = if v > 0.0 {
            let k = crate::math::atan2(ve, vn);
            let k = if k < 0.0 { k + 2.0 * core::f64::consts::PI } else { k };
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

/// Earth rate in NED `Ω_ie^n = Ω (cos φ, 0, −sin φ)` (rad/s) (contract §1).
pub fn earth_rate_ned(ell: &Ellipsoid, lat_rad: f64) -> Vector<Ned> {
    let w = ell.omega_radps;
    Vector::new(w * cos(lat_rad), 0.0, -w * sin(lat_rad))
}

/// Transport rate `ω_en^n = (v_E/(N+h), −v_N/(M+h), −v_E tan φ/(N+h))` (rad/s) (contract §1).
pub fn transport_rate_ned(ell: &Ellipsoid, state: &NavState) -> Vector<Ned> {
    let r = ell.radii(state.lat_rad);
    let (rm, rn) = (r.meridian_m + state.h_m, r.prime_vertical_m + state.h_m);
    let v = &state.v_ned_mps;
    Vector::new(v.east() / rn, -v.north() / rm, -v.east() * tan(state.lat_rad) / rn)
}

/// The Coriolis acceleration `2 Ω_ie^n × v^n` (m/s²) (contract §1).
pub fn coriolis_ned(ell: &Ellipsoid, state: &NavState) -> Vector<Ned> {
    (earth_rate_ned(ell, state.lat_rad) * 2.0).cross(&state.v_ned_mps)
}

/// The motion term, exact on the ellipsoid (theory §6.3–6.4, §5.7; contract §1):
/// `D^n = dv^n/dt + (2 Ω_ie^n + ω_en^n) × v^n` (m/s²), the inertial acceleration minus that
/// of an Earth-fixed point at the same place. Zero at rest.
pub fn d_exact(ell: &Ellipsoid, state: &NavState) -> Vector<Ned> {
    let w = earth_rate_ned(ell, state.lat_rad) * 2.0 + transport_rate_ned(ell, state);
    state.a_ned_mps2 + w.cross(&state.v_ned_mps)
}

/// The acceleration relative to the Earth `a_rel^n = D^n − 2 Ω_ie^n × v^n` (m/s²)
/// (contract §1, "motion acceleration").
pub fn relative_acceleration_ned(ell: &Ellipsoid, state: &NavState) -> Vector<Ned> {
    d_exact(ell, state) - coriolis_ned(ell, state)
}

/// Specific force in NED `f^n = D^n − g^n` (m/s²) (contract §1, theory §0 conclusion 3),
/// with g^n the closed-form normal gravity at the point and the given deflection.
pub fn specific_force_ned(ell: &Ellipsoid, state: &NavState, deflection: Deflection) -> Vector<Ned> {
    d_exact(ell, state) - gravity_ned(ell, state.lat_rad, state.h_m, deflection)
}
