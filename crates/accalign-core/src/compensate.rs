//! Streaming compensation of triad readings (the paper's conclusion 4, theory §9; conventions §1):
//! given the attitude `C_b^n`, the navigation state and a raw reading, subtract the motion
//! term and report what was subtracted. No allocation, no_std.
//!
//! ```
//! use accalign_core::compensate::Compensator;
//! use accalign_core::frames::{Body, Rotation, Vector, RollPitchYaw};
//! use accalign_core::motion::{NavState, PaperMotion};
//! // Level, eastward flight at 78 m/s at 45°N: a perfect triad reads C_n^b (D^n − g^n).
//! let m = PaperMotion { speed_mps: 78.0, course_rad: core::f64::consts::FRAC_PI_2, ..Default::default() };
//! let state = NavState::from_paper(45f64.to_radians(), 0.0, 0.0, &m);
//! let comp = Compensator::default();
//! let c_bn = Rotation::from_roll_pitch_yaw(RollPitchYaw::yaw(m.course_rad));
//! let f_meas = comp.expected_reading(&c_bn, &state);
//! let out = comp.compensate(&c_bn, &state, &f_meas);
//! assert!((out.d_terms.d_mps2 + 8.99611998927e-3).abs() < 1e-13); // theory §6.5: D = −899.612 mGal
//! // compensated: −C_n^b g^n, i.e. (0, 0, −γ) for a level triad
//! assert!((out.f_comp_mps2.z() + out.normal_gravity_mps2).abs() < 1e-12);
//! assert!(out.f_comp_mps2.x().abs() < 1e-15 && out.f_comp_mps2.y().abs() < 1e-15);
//! ```

use crate::earth::Ellipsoid;
use crate::frames::{Body, Ned, Rotation, Vector};
use crate::gravity::{Deflection, GravityCache, GravityModel};
use crate::math::acos;
use crate::motion::{DModel, DTerms, NavState, Site, coriolis_ned, eotvos_exact_mps2};
use crate::vertical::{Tilt, gamma_mps2, tilt_ned};

/// One compensated sample. Vectors in the triad's body axes are `Vector<Body>`; all in m/s²
/// unless named otherwise.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Compensated {
    /// `f_comp^b = f_meas^b − C_n^b D^n`: for a perfect, aligned triad `−C_n^b g^n`.
    pub f_comp_mps2: Vector<Body>,
    /// `a_rel^b = f_meas^b + C_n^b g^n − C_n^b (2 Ω_ie^n × v^n)`: acceleration relative to
    /// the Earth, free of gravity and Earth rate (conventions §1).
    pub motion_accel_mps2: Vector<Body>,
    /// What a perfect, aligned triad would read: `C_n^b (D^n − g^n)`.
    pub expected_mps2: Vector<Body>,
    /// The motion term `D^n` (NED).
    pub d_ned_mps2: Vector<Ned>,
    /// The paper's `(D1, D2, D)`.
    pub d_terms: DTerms,
    /// The exact Eötvös correction E, with `D = ḧ − E` (theory §6.3).
    pub eotvos_mps2: f64,
    /// Gravity vector at the point (NED).
    pub gravity_ned_mps2: Vector<Ned>,
    /// Normal gravity γ(φ, h) at the point; `g^n = γ (−ζ, −η, 1)`, so this is `g_D`.
    pub normal_gravity_mps2: f64,
    /// Tilt of the raw apparent vertical (direction of `C_b^n f_meas`) from the ellipsoid
    /// normal, north and east components (rad) (theory §3).
    pub tilt_raw: Tilt,
    /// Tilt of the compensated apparent vertical (`C_b^n f_comp`) from the ellipsoid normal
    /// (rad): the deflection plus what remains of the triad's own errors.
    pub tilt_compensated: Tilt,
    /// Γ (m/s²): the error a vertical accelerometer along the body's down axis makes from the
    /// horizontal specific force, `ε · |f_h|`, ε the body's tilt from the local vertical
    /// (theory §7).
    pub gamma_mps2: f64,
}

/// Streaming compensator (theory §9 conclusion 4): stateless per sample, holds the Earth
/// model, the deflection of the vertical, the gravity model and the D model (the physical
/// ones by default).
///
/// # Examples
///
/// A level triad heading east at 100 m/s on the equator: the motion term is the Eötvös
/// correction `E = 2 Ω V + V²/a` (theory §6.3; WGS-84 Ω = 7.292115e-5 rad/s, a = 6378137 m),
/// the triad reads `E − γ_e` on its down axis (γ_e = 9.7803253359 m/s²), and compensation
/// leaves `−γ_e`.
///
/// ```
/// use accalign_core::compensate::Compensator;
/// use accalign_core::frames::{Rotation, Vector, RollPitchYaw};
/// use accalign_core::motion::NavState;
/// use approx::assert_relative_eq;
///
/// let (omega, a, v, gamma_e) = (7.292_115e-5, 6_378_137.0, 100.0, 9.780_325_335_9);
/// let eotvos = 2.0 * omega * v + v * v / a;
/// let state = NavState { v_ned_mps: Vector::new(0.0, v, 0.0), ..NavState::default() };
/// let c_bn = Rotation::from_roll_pitch_yaw(RollPitchYaw::yaw(90f64.to_radians()));
/// let comp = Compensator::default();
/// let f_meas = comp.expected_reading(&c_bn, &state);
/// assert_relative_eq!(f_meas.z(), eotvos - gamma_e, max_relative = 1e-12);
/// let out = comp.compensate(&c_bn, &state, &f_meas);
/// assert_relative_eq!(out.d_terms.d_mps2, -eotvos, max_relative = 1e-12);
/// assert_relative_eq!(out.f_comp_mps2.z(), -gamma_e, max_relative = 1e-12);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Compensator {
    /// Reference ellipsoid and its normal gravity (WGS-84 by default).
    pub ellipsoid: Ellipsoid,
    /// Deflection of the vertical at the site (zero by default).
    pub deflection: Deflection,
    /// Model of gravity at height (physical closed form by default).
    pub gravity_model: GravityModel,
    /// Model of the motion term. [`DModel::Harlan`] has no horizontal terms; the compensator
    /// then uses the exact horizontal terms and Harlan's vertical one.
    pub model: DModel,
}

impl Compensator {
    /// A compensator for the given ellipsoid, no deflection, exact D.
    pub fn new(ellipsoid: Ellipsoid) -> Self {
        Self {
            ellipsoid,
            ..Self::default()
        }
    }

    /// The motion term `D^n` (m/s², NED) under [`Self::model`].
    pub fn d_ned(&self, state: &NavState) -> Vector<Ned> {
        let ell = &self.ellipsoid;
        self.model.d_ned(ell, state).unwrap_or_else(|| {
            let exact = DModel::Exact.d_ned(ell, state).unwrap_or_default();
            let up = self.model.d_up_mps2(ell, state);
            Vector::new(exact.north(), exact.east(), -up)
        })
    }

    /// The reading of a perfect triad with attitude `c_bn` at `state`:
    /// `f^b = C_n^b (D^n − g^n)` (m/s²) (conventions §1).
    pub fn expected_reading(&self, c_bn: &Rotation<Body, Ned>, state: &NavState) -> Vector<Body> {
        c_bn.inverse() * (self.d_ned(state) - self.gravity(state))
    }

    fn gravity(&self, state: &NavState) -> Vector<Ned> {
        let ell = &self.ellipsoid;
        self.gravity_model
            .gravity_ned(ell, state.lat_rad, state.h_m, self.deflection)
    }

    /// Compensates one raw reading `f_meas` (m/s², body axes) taken with attitude `c_bn`
    /// (`C_b^n`) at navigation state `state` (conventions §1, theory §9).
    pub fn compensate(
        &self,
        c_bn: &Rotation<Body, Ned>,
        state: &NavState,
        f_meas: &Vector<Body>,
    ) -> Compensated {
        self.compensate_with_gravity(c_bn, state, f_meas, self.gravity(state))
    }

    /// [`Self::compensate`] with the normal gravity from `cache`
    /// ([`GravityCache`]: the exact value every few metres, a first-order expansion between):
    /// every output within 1e-12 m/s² of [`Self::compensate`], at a fraction of the cost when
    /// consecutive samples are close together, as those of a stream are. Keep one cache per
    /// stream.
    pub fn compensate_cached(
        &self,
        cache: &mut GravityCache,
        c_bn: &Rotation<Body, Ned>,
        state: &NavState,
        f_meas: &Vector<Body>,
    ) -> Compensated {
        let g_ned = cache.gravity_ned(
            self.gravity_model,
            &self.ellipsoid,
            state.lat_rad,
            state.h_m,
            self.deflection,
        );
        self.compensate_with_gravity(c_bn, state, f_meas, g_ned)
    }

    #[inline]
    fn compensate_with_gravity(
        &self,
        c_bn: &Rotation<Body, Ned>,
        state: &NavState,
        f_meas: &Vector<Body>,
        g_ned: Vector<Ned>,
    ) -> Compensated {
        let c_nb = c_bn.inverse();
        let ell = &self.ellipsoid;
        // The exact model shares sin φ, cos φ and the radii among D, Coriolis and Eötvös.
        let (d_ned, coriolis, eotvos) = if self.model == DModel::Exact {
            let site = Site::new(ell, state);
            (
                site.d_exact(ell, state),
                site.coriolis(ell, state),
                site.eotvos(ell, state),
            )
        } else {
            (
                self.d_ned(state),
                coriolis_ned(ell, state),
                eotvos_exact_mps2(ell, state),
            )
        };
        let f_comp = *f_meas - c_nb * d_ned;
        let f_raw_ned = *c_bn * *f_meas;
        let body_down = c_bn.matrix()[(2, 2)].clamp(-1.0, 1.0);
        Compensated {
            f_comp_mps2: f_comp,
            motion_accel_mps2: *f_meas + c_nb * (g_ned - coriolis),
            expected_mps2: c_nb * (d_ned - g_ned),
            d_ned_mps2: d_ned,
            d_terms: DTerms::from_ned(&d_ned),
            eotvos_mps2: eotvos,
            gravity_ned_mps2: g_ned,
            normal_gravity_mps2: g_ned.down(),
            tilt_raw: tilt_ned(&f_raw_ned).unwrap_or_default(),
            tilt_compensated: tilt_ned(&(*c_bn * f_comp)).unwrap_or_default(),
            gamma_mps2: gamma_mps2(acos(body_down), &f_raw_ned),
        }
    }
}
