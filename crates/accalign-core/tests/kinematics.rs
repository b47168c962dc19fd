//! Geodetic-rate kinematics (theory §6.1, conventions §1): the spec's derived φ̇, λ̇, φ̈, λ̈ of
//! every D_terms case rebuild the same navigation state, hence the same D terms.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use accalign_core::WGS84;
use accalign_core::motion::{DTerms, GeodeticRates, NavState, d_exact};
use common::{CLOSED_FORM_TOL, assert_close, num, vectors};

#[test]
fn spec_geodetic_derivatives_reproduce_every_d_terms_case() {
    for case in vectors()["D_terms"].as_array().unwrap() {
        let (i, d) = (&case["inputs"], &case["derived"]);
        let d1 = GeodeticRates {
            lat: num(d, "phidot"),
            lon: num(d, "lamdot"),
            h: num(i, "hdot_mps"),
        };
        let d2 = GeodeticRates {
            lat: num(d, "phiddot"),
            lon: num(d, "lamddot"),
            h: num(i, "hddot_mps2"),
        };
        let (lat, lon, h) = (num(i, "lat_rad"), num(i, "lon_rad"), num(i, "h_m"));
        let state = NavState::from_geodetic_rates(&WGS84, lat, lon, h, &d1, &d2);
        let t = DTerms::from_ned(&d_exact(&WGS84, &state));
        let e = &case["expected"];
        let name = case["name"].as_str().unwrap();
        // The derived rates are printed to 15 digits: allow 1e-10 relative on top.
        assert_close(
            &format!("{name} D1"),
            t.d1_mps2,
            num(e, "D1_mps2"),
            CLOSED_FORM_TOL.max(1e-10),
        );
        assert_close(
            &format!("{name} D2"),
            t.d2_mps2,
            num(e, "D2_mps2"),
            CLOSED_FORM_TOL.max(1e-10),
        );
        assert_close(
            &format!("{name} D"),
            t.d_mps2,
            num(e, "D_mps2"),
            CLOSED_FORM_TOL.max(1e-10),
        );
    }
}

#[test]
fn acceleration_is_the_derivative_of_the_ned_velocity() {
    // φ(t), λ(t), h(t) quadratic; a^n from the chain rule vs a central difference of v^n.
    let (d1, d2) = (
        GeodeticRates {
            lat: 2e-5,
            lon: -3e-5,
            h: 8.0,
        },
        GeodeticRates {
            lat: 1e-7,
            lon: 2e-7,
            h: -0.5,
        },
    );
    let at = |t: f64| {
        let p = |x0: f64, v: f64, a: f64| x0 + v * t + 0.5 * a * t * t;
        let r = GeodeticRates {
            lat: d1.lat + d2.lat * t,
            lon: d1.lon + d2.lon * t,
            h: d1.h + d2.h * t,
        };
        NavState::from_geodetic_rates(
            &WGS84,
            p(0.9, d1.lat, d2.lat),
            p(0.2, d1.lon, d2.lon),
            p(3000.0, d1.h, d2.h),
            &r,
            &d2,
        )
    };
    let dt = 1e-2;
    let fd = (at(dt).v_ned_mps - at(-dt).v_ned_mps) * (0.5 / dt);
    let a = at(0.0).a_ned_mps2;
    assert!(
        (fd - a).norm() < 1e-9,
        "chain rule {a:?} vs difference {fd:?}"
    );
}
