//! The exact motion term of [`LANES`] samples at once (theory §6.3 "(11-exact)", §6.4), for
//! callers with many samples (the Python `d_terms`): the samples side by side in
//! [`NavLanes`], evaluated without branches so that the compiler keeps the lanes in SIMD
//! registers, `sin φ`/`cos φ` included ([`sin_cos_lanes`]).
//!
//! The formulas are [`d_exact`](crate::motion::d_exact)'s; the evaluation differs in two
//! ways, which bound the difference to the scalar path (see [`d_exact`]):
//! `sin φ` and `cos φ` may round differently in their last bit, and the six divisions of the
//! scalar path are one here: with `w = √(1 − e² sin²φ)`, `M + h = p/w³` and `N + h = q/w`
//! (`p = a(1 − e²) + h w³`, `q = a + h w`), and `1/(p q cos φ)` gives `1/(M + h)`,
//! `1/(N + h)` and `tan φ/(N + h)`, each then a few roundings away from the quotient (one
//! division instead of two took the Python `d_terms` on 1e6 samples from 6.4 to 6.15 ms on
//! two cores).

use crate::earth::Ellipsoid;
use crate::frames::Vector;
use crate::math::{abs, sin_cos_lanes, sqrt};
use crate::motion::NavState;

/// Samples per call of [`d_exact`]: eight, two 256-bit registers per quantity.
pub const LANES: usize = 8;

/// Largest `|h|` (m) that [`d_exact`] evaluates in lanes, far above any
/// vehicle: the product `(M + h)(N + h) cos φ` it divides by must not overflow (as it would
/// from 10¹⁵⁴ m).
pub const MAX_HEIGHT_M: f64 = 1e9;

/// The navigation states of [`LANES`] samples side by side, one array per quantity (what
/// [`NavState`] holds for one sample; the longitude is not needed), in this order: geodetic
/// latitude φ (rad), height above the ellipsoid h (m), the NED velocity relative to the Earth
/// v_N, v_E, v_D (m/s), and `dv^n/dt` by component N, E, D (m/s²). Value `k` of sample `l`
/// is at `[k][l]`: a plain array, so that a caller's buffer of samples in lanes is passed as
/// it is, without a copy.
pub type NavLanes = [[f64; LANES]; 8];

/// The states of `states` side by side (their longitudes are not kept).
pub fn from_states(states: &[NavState; LANES]) -> NavLanes {
    let column = |f: &dyn Fn(&NavState) -> f64| core::array::from_fn(|i| f(&states[i]));
    let [vn, ve, vd] = [0, 1, 2].map(|k| column(&|s| s.v_ned_mps.to_array()[k]));
    let [an, ae, ad] = [0, 1, 2].map(|k| column(&|s| s.a_ned_mps2.to_array()[k]));
    [
        column(&|s| s.lat_rad),
        column(&|s| s.h_m),
        vn,
        ve,
        vd,
        an,
        ae,
        ad,
    ]
}

/// Sample `i` (< [`LANES`]) of `s` as a [`NavState`] (longitude 0).
fn state(s: &NavLanes, i: usize) -> NavState {
    let [lat, h, vn, ve, vd, an, ae, ad] = s;
    NavState {
        lat_rad: lat[i],
        lon_rad: 0.0,
        h_m: h[i],
        v_ned_mps: Vector::new(vn[i], ve[i], vd[i]),
        a_ned_mps2: Vector::new(an[i], ae[i], ad[i]),
    }
}

/// [`d_exact`](crate::motion::d_exact) of the [`LANES`] samples of `s`: `D^n` (m/s²) by
/// component N, E, D.
///
/// With every `|φ| ≤` [`SIN_COS_LANES_MAX_RAD`](crate::math::SIN_COS_LANES_MAX_RAD) the
/// lanes are evaluated together (module doc). Measured on 10⁶ random states (`|φ| ≤ π/2`,
/// h to 20 km, speeds to 300 m/s; tests/d_terms.rs): each component within 2⁻⁵⁰ ≈
/// 8.9·10⁻¹⁶ of the scale of its terms, `|a_c| + (|2Ω_j| + |ω_j|)|v_m| + (|2Ω_m| +
/// |ω_m|)|v_j|` (largest 5.8·10⁻¹⁶; a bound relative to the component itself cannot hold
/// where its terms cancel, for any two evaluations that round differently), and 98.9 % of
/// the components equal to the bit. Otherwise (a latitude out of that range, or not finite)
/// every lane takes the scalar path, as it does for a height beyond [`MAX_HEIGHT_M`].
#[inline(always)]
pub fn d_exact(ell: &Ellipsoid, s: &NavLanes) -> [[f64; LANES]; 3] {
    let [lat_rad, h_m, vn, ve, vd, an, ae, ad] = s;
    let heights_ok = h_m
        .iter()
        .fold(true, |ok, h| ok & (abs(*h) <= MAX_HEIGHT_M));
    let sines = sin_cos_lanes(lat_rad).filter(|_| heights_ok);
    let Some((sin_lat, cos_lat)) = sines else {
        let d: [_; LANES] = core::array::from_fn(|i| crate::motion::d_exact(ell, &state(s, i)));
        return [0, 1, 2].map(|k| d.map(|d| d.to_array()[k]));
    };
    let (e2, a_m, w_ie) = (ell.e2(), ell.a_m, ell.omega_radps);
    let mut d = [*an, *ae, *ad];
    for i in 0..LANES {
        let (sl, cl, h) = (sin_lat[i], cos_lat[i], h_m[i]);
        // With w = √(1 − e² sin²φ): M + h = p/w³, N + h = q/w.
        let w = sqrt(1.0 - e2 * sl * sl);
        let w3 = w * w * w;
        let (p, q) = (a_m * (1.0 - e2) + h * w3, a_m + h * w);
        // 1/(M + h), 1/(N + h) and tan φ/(N + h) from one division.
        let (pc, r) = (p * cl, 1.0 / (p * cl * q));
        let (inv_rm, inv_rn) = (w3 * q * cl * r, w * pc * r);
        let tan_over_rn = sl * w * p * r;
        // ω = 2 Ω_ie^n + ω_en^n, D = a + ω × v (Site::d_exact).
        let wn = 2.0 * w_ie * cl + ve[i] * inv_rn;
        let we = -vn[i] * inv_rm;
        let wd = -2.0 * w_ie * sl - ve[i] * tan_over_rn;
        d[0][i] += we * vd[i] - wd * ve[i];
        d[1][i] += wd * vn[i] - wn * vd[i];
        d[2][i] += wn * ve[i] - we * vn[i];
    }
    d
}
