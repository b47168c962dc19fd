//! Apparent vertical and Γ (theory §3, §7, §9) against JSON `apparent_vertical_angle`,
//! `Gamma_horizontal` and `specific_force_vector`.
//!
//! The JSON uses NEU components with the paper's "f = g at rest"; the code uses NED with
//! `f^n = D^n − g^n` (conventions §1). A NEU vector `(n, e, u)` is the NED vector `(n, e, −u)`, and
//! the JSON's `g` (what f equals at rest) is `−g^n`.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use accalign_core::WGS84;
use accalign_core::frames::{Ned, Vector};
use accalign_core::gravity::{Deflection, height_term_linear_mps2, somigliana_mps2};
use accalign_core::motion::{DTerms, NavState, d_exact};
use accalign_core::vertical::{
    VerticalError, apparent_vertical_angle_rad, apparent_vertical_angle_small_over_g_rad,
    apparent_vertical_angle_small_rad, gamma_general_mps2, gamma_great_circle_mps2, gamma_mps2,
    gamma_second_order_mps2, horizontal_force_great_circle_mps2, is_negligible,
    max_tilt_great_circle_rad, max_tilt_rad, paper_eq1_angle_legacy_rad, tilt_ned,
};
use common::{CLOSED_FORM_TOL, assert_close, num, state_of, vectors};
use core::f64::consts::FRAC_PI_2;
use serde_json::Value;

const MGAL: f64 = 1e-5;

fn triple(v: &Value) -> [f64; 3] {
    let a = v.as_array().expect("a 3-array");
    [0, 1, 2].map(|i| a[i].as_f64().expect("a number"))
}

/// NEU components (JSON) as a NED vector.
fn neu_to_ned(v: &Value) -> Vector<Ned> {
    let [n, e, u] = triple(v);
    Vector::new(n, e, -u)
}

fn ned_to_neu(v: &Vector<Ned>) -> [f64; 3] {
    [v.north(), v.east(), -v.down()]
}

#[test]
fn apparent_vertical_angle_cases() {
    for case in vectors()["apparent_vertical_angle"].as_array().unwrap() {
        let f = neu_to_ned(&case["f"]);
        let g_ned = -neu_to_ned(&case["g"]);
        let g = g_ned.norm();
        let want = num(case, "theta_exact_rad");
        assert_close(
            "θ exact",
            apparent_vertical_angle_rad(&f, &g_ned).unwrap(),
            want,
            CLOSED_FORM_TOL,
        );
        let want = num(case, "theta_small_sqrt_fx2_fy2_over_absf");
        assert_close(
            "θ small /|f|",
            apparent_vertical_angle_small_rad(&f).unwrap(),
            want,
            CLOSED_FORM_TOL,
        );
        let want = num(case, "theta_small_sqrt_fx2_fy2_over_g");
        let got = apparent_vertical_angle_small_over_g_rad(&f, g).unwrap();
        assert_close("θ small /g", got, want, CLOSED_FORM_TOL);
        match &case["theta_paper_eq1_arccos_fz_over_g"] {
            Value::Null => assert!(matches!(
                paper_eq1_angle_legacy_rad(&f, g),
                Err(VerticalError::OutsideArccosDomain { ratio }) if ratio > 1.0
            )),
            v => assert_close(
                "θ eq. (1)",
                paper_eq1_angle_legacy_rad(&f, g).unwrap(),
                v.as_f64().unwrap(),
                CLOSED_FORM_TOL,
            ),
        }
    }
}

#[test]
fn angle_is_independent_of_the_frame_and_of_vector_lengths() {
    let f = Vector::<Ned>::new(0.3, -0.2, -9.7);
    let g = Vector::<Ned>::new(0.001, 0.002, 9.8);
    let a = apparent_vertical_angle_rad(&f, &g).unwrap();
    let b = apparent_vertical_angle_rad(&(f * 3.0), &(g * 0.1)).unwrap();
    assert_close("scale invariance", a, b, 1e-15);
    let via_enu = apparent_vertical_angle_rad(&f.to_enu(), &g.to_enu()).unwrap();
    assert_close("frame invariance", a, via_enu, 1e-15);
    assert!(apparent_vertical_angle_rad(&Vector::<Ned>::zeros(), &g).is_err());
    assert!(apparent_vertical_angle_small_rad(&Vector::zeros()).is_err());
    assert!(apparent_vertical_angle_small_over_g_rad(&f, 0.0).is_err());
}

#[test]
fn gamma_horizontal_cases() {
    for case in vectors()["Gamma_horizontal"].as_array().unwrap() {
        let (om, v, eps) = (
            num(case, "Omega3"),
            num(case, "V_mps"),
            num(case, "eps_rad"),
        );
        let lat = num(case, "lat_deg").to_radians();
        let fh = horizontal_force_great_circle_mps2(om, v, lat);
        assert_close("f_h", fh, num(case, "fh_mps2"), CLOSED_FORM_TOL);
        let gamma = gamma_great_circle_mps2(eps, om, v, lat);
        assert_close("Γ", gamma, num(case, "Gamma_mps2"), CLOSED_FORM_TOL);
        assert_close(
            "Γ mGal",
            gamma / MGAL,
            num(case, "Gamma_mGal"),
            CLOSED_FORM_TOL,
        );
        let second = gamma_second_order_mps2(eps, 9.80665);
        assert_close(
            "g ε²/2",
            second,
            num(case, "second_order_g_eps2_over_2_mps2"),
            CLOSED_FORM_TOL,
        );
        // Conclusion 5: with ε ≤ 1′ and a 1e-5 m/s² requirement f_x, f_y may be neglected.
        assert!(is_negligible(gamma, 1e-5));
        // The same Γ from a specific-force vector with that horizontal part.
        let f = Vector::<Ned>::new(0.6 * fh, -0.8 * fh, -9.8);
        assert_close("Γ from f", gamma_mps2(-eps, &f), gamma, 1e-15);
    }
}

#[test]
fn largest_tilt_for_an_allowed_gamma() {
    let om = WGS84.omega_radps;
    // theory §7: Γ reaches 1 mGal at ε ≈ 3.0 arcmin for 78 m/s at the pole.
    let eps = max_tilt_great_circle_rad(MGAL, om, 78.0, FRAC_PI_2).unwrap();
    assert_close("ε_max", eps, MGAL / (2.0 * om * 78.0), 1e-15);
    let arcmin = eps.to_degrees() * 60.0;
    assert!((arcmin - 3.0).abs() < 0.05, "ε_max = {arcmin} arcmin");
    assert_close(
        "Γ(ε_max)",
        gamma_great_circle_mps2(eps, om, 78.0, FRAC_PI_2),
        MGAL,
        1e-15,
    );
    assert!(is_negligible(
        gamma_great_circle_mps2(eps, om, 78.0, FRAC_PI_2),
        MGAL * (1.0 + 1e-12)
    ));
    assert!(!is_negligible(
        gamma_great_circle_mps2(1.1 * eps, om, 78.0, FRAC_PI_2),
        MGAL
    ));
    assert_eq!(
        max_tilt_great_circle_rad(MGAL, om, 78.0, 0.0).unwrap(),
        f64::INFINITY
    );
    assert!(max_tilt_rad(-1.0, 1e-2).is_err());
    assert!(max_tilt_rad(MGAL, f64::NAN).is_err());
}

#[test]
fn general_gamma_equals_great_circle_form_on_a_great_circle() {
    // Unaccelerated level flight on a great circle: V̇_N, V̇_E cancel the transport terms
    // (theory §7), leaving |f_h| = 2 Ω3 V |sin φ|.
    let (lat, h, v, k, eps) = (1.1_f64, 500.0, 120.0, 0.7_f64, 2.9e-4);
    let r = WGS84.radii(lat);
    let (rn, t) = (r.prime_vertical_m + h, lat.tan());
    let (vn, ve) = (v * k.cos(), v * k.sin());
    let state = NavState {
        lat_rad: lat,
        lon_rad: 0.3,
        h_m: h,
        v_ned_mps: Vector::new(vn, ve, 0.0),
        a_ned_mps2: Vector::new(-ve * ve * t / rn, vn * ve * t / rn, 0.0),
    };
    let d = DTerms::from_ned(&d_exact(&WGS84, &state));
    let general = gamma_general_mps2(eps, 9.8, &Deflection::default(), &d);
    let great_circle = gamma_great_circle_mps2(eps, WGS84.omega_radps, v, lat);
    assert_close("general vs great circle", general, great_circle, 1e-12);
    // At rest, only the deflection tilts f: Γ = ε g sqrt(ζ² + η²).
    let defl = Deflection {
        zeta_rad: 5e-5,
        eta_rad: -3e-5,
    };
    let at_rest = gamma_general_mps2(eps, 9.8, &defl, &DTerms::default());
    assert_close(
        "Γ at rest",
        at_rest,
        eps * 9.8 * (5e-5_f64).hypot(3e-5),
        1e-15,
    );
}

fn d_case(name: &str) -> Value {
    let all = vectors()["D_terms"].as_array().unwrap().clone();
    all.into_iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no D_terms case {name}"))
}

#[test]
fn specific_force_vector_cases() {
    for case in vectors()["specific_force_vector"].as_array().unwrap() {
        let name = case["case"].as_str().unwrap();
        let state = state_of(&d_case(name));
        let d = d_exact(&WGS84, &state);
        // Gravity at the point as the spec builds it: Somigliana plus the linear height term.
        let g = somigliana_mps2(&WGS84, state.lat_rad)
            + height_term_linear_mps2(&WGS84, state.lat_rad, state.h_m);
        assert_close(
            &format!("{name} g"),
            g,
            num(case, "g_at_point_mps2"),
            CLOSED_FORM_TOL,
        );
        let (zeta, eta) = (num(case, "zeta_rad"), num(case, "eta_rad"));
        let g_ned = Vector::<Ned>::new(-g * zeta, -g * eta, g); // conventions §1
        let f = d - g_ned; // conventions §1: f^n = D^n − g^n
        let compensated = f - d; // conclusion 4: f_meas − D_vec
        for (what, got, want) in [
            ("f", ned_to_neu(&f), triple(&case["f_mps2"])),
            (
                "f − D",
                ned_to_neu(&compensated),
                triple(&case["compensated_f_minus_D"]),
            ),
            (
                "f − D = (gζ, gη, g)",
                ned_to_neu(&compensated),
                [g * zeta, g * eta, g],
            ),
        ] {
            for i in 0..3 {
                assert_close(
                    &format!("{name} {what}[{i}]"),
                    got[i],
                    want[i],
                    CLOSED_FORM_TOL,
                );
            }
        }
        let theta = apparent_vertical_angle_rad(&f, &g_ned).unwrap();
        let want = num(case, "theta_f_vs_true_vertical_rad");
        assert_close(
            &format!("{name} θ true vertical"),
            theta,
            want,
            CLOSED_FORM_TOL,
        );
        let tilt = tilt_ned(&f).unwrap();
        let want = num(case, "theta_f_vs_ellipsoid_normal_rad");
        assert_close(
            &format!("{name} θ normal"),
            tilt.angle_rad(),
            want,
            CLOSED_FORM_TOL,
        );
        let small = apparent_vertical_angle_small_over_g_rad(&d, g).unwrap();
        let want = num(case, "theta_small_angle_sqrt_D1sq_D2sq_over_g_rad");
        assert_close(&format!("{name} θ small D"), small, want, CLOSED_FORM_TOL);
        // The compensated force is the sensed gravity: no apparent-vertical angle is left.
        assert!(apparent_vertical_angle_rad(&compensated, &g_ned).unwrap() < 1e-15);
    }
}

#[test]
fn tilt_components_at_rest_are_the_deflection() {
    let (zeta, eta, g) = (5e-5, -3e-5, 9.80619776937324);
    let f = -Vector::<Ned>::new(-g * zeta, -g * eta, g);
    let tilt = tilt_ned(&f).unwrap();
    // atan(ζ) along the direction (ζ, η): equal to (ζ, η) to third order.
    assert_close("north", tilt.north_rad, zeta, 1e-8);
    assert_close("east", tilt.east_rad, eta, 1e-8);
    let vertical = tilt_ned(&Vector::new(0.0, 0.0, -9.8)).unwrap();
    assert_eq!((vertical.north_rad, vertical.east_rad), (0.0, 0.0));
    assert!(tilt_ned(&Vector::zeros()).is_err());
}
