//! The motion-term models of theory §5.7 and §6.3–6.4 and the Eötvös corrections against every
//! `D_terms` case of the spec.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use accalign_core::WGS84;
use accalign_core::motion::*;
use common::{CLOSED_FORM_TOL, assert_close, num, state_of, vectors};
use serde_json::Value;

fn cases() -> Vec<Value> {
    vectors()["D_terms"].as_array().unwrap().clone()
}

fn name(case: &Value) -> &str {
    case["name"].as_str().unwrap()
}

/// Asserts the three D terms against a JSON method block `{D, D1, D2}`; returns the max error.
fn assert_terms(what: &str, d: &DTerms, want: &Value) -> f64 {
    let pairs = [(d.d1_mps2, "D1"), (d.d2_mps2, "D2"), (d.d_mps2, "D")];
    let mut max_err = 0.0f64;
    for (got, key) in pairs {
        assert_close(
            &format!("{what} {key}"),
            got,
            num(want, key),
            CLOSED_FORM_TOL,
        );
        max_err = max_err.max((got - num(want, key)).abs());
    }
    max_err
}

#[test]
fn default_model_is_exact() {
    assert_eq!(DModel::default(), DModel::Exact);
    for case in cases() {
        let s = state_of(&case);
        let d = DModel::default().d_terms(&WGS84, &s).unwrap();
        assert_terms(name(&case), &d, &case["method_closed_form_nav_exact"]);
    }
}

#[test]
fn harlan_eq17_matches_every_case() {
    let mut max_err = 0.0f64;
    for case in cases() {
        let s = state_of(&case);
        let want = num(&case, "harlan1968_eq17_D");
        let got = DModel::Harlan.d_up_mps2(&WGS84, &s);
        assert_close(name(&case), got, want, CLOSED_FORM_TOL);
        assert_eq!(got, d_up_harlan_mps2(&WGS84, &s));
        assert!(DModel::Harlan.d_ned(&WGS84, &s).is_none());
        // The spec's Harlan-minus-exact difference in mGal.
        let diff_mgal = (got - num(&case["expected"], "D_mps2")) * 1e5;
        assert_close(
            name(&case),
            diff_mgal,
            num(&case, "harlan17_minus_exact_D_mGal"),
            1e-6,
        );
        max_err = max_err.max((got - want).abs());
    }
    println!("Harlan eq. 17 D: max |error| {max_err:e} m/s²");
}

#[test]
fn paper_level_spherical_matches_every_case_with_paper_r0() {
    let mut max_err = 0.0f64;
    for case in cases() {
        let s = state_of(&case);
        let want = &case["method_paper_level_spherical_r0_plus_h"];
        let d = DModel::PaperSpherical.d_terms(&WGS84, &s).unwrap();
        max_err = max_err.max(assert_terms(name(&case), &d, want));
        assert_eq!(DModel::PaperSpherical.d_up_mps2(&WGS84, &s), d.d_mps2);
        let pl = &case["paper_level_minus_exact_mGal"];
        let diff_mgal = (d.d_mps2 - num(&case["expected"], "D_mps2")) * 1e5;
        assert_close(name(&case), diff_mgal, num(pl, "D"), 1e-6);
    }
    println!("paper-level spherical (r0 = a(1 − e sin²φ)): max |error| {max_err:e} m/s²");
}

#[test]
fn exact_geocentric_radius_does_not_reproduce_the_paper_level_vectors() {
    // Documents the choice of r0 in `paper_spherical_radius_m`: with the exact geocentric
    // radius the moving cases miss the spec's paper-level D by far more than 1e-12 m/s².
    let mut worst = 0.0f64;
    for case in cases() {
        let s = state_of(&case);
        let r = WGS84.geocentric_radius_m(s.lat_rad) + s.h_m;
        let d = DTerms::from_ned(&d_spherical(&WGS84, &s, r));
        let want = num(&case["method_paper_level_spherical_r0_plus_h"], "D");
        worst = worst.max((d.d_mps2 - want).abs());
    }
    println!("spherical with the exact r0: worst |D − paper-level| {worst:e} m/s²");
    assert!(worst > 1e-9, "exact r0 unexpectedly matches: {worst:e}");
}

#[test]
fn geocentric_kinematics_match_every_case() {
    let keys = [
        "r", "phic", "xi", "rdot", "rddot", "phicdot", "phicddot", "lamdot", "lamddot",
    ];
    let mut max_rel = 0.0f64;
    for case in cases() {
        let g = geocentric_kinematics(&WGS84, &state_of(&case));
        let got = [
            g.r_m,
            g.phic_rad,
            g.xi_rad,
            g.rdot_mps,
            g.rddot_mps2,
            g.phicdot_radps,
            g.phicddot_radps2,
            g.lamdot_radps,
            g.lamddot_radps2,
        ];
        let want = &case["derived"]["geocentric"];
        for (key, got) in keys.iter().zip(got) {
            let w = num(want, key);
            let what = format!("{} {key}", name(&case));
            // Relative where the value is not zero: several of these are ~1e-11. (Zeros are
            // only zero to the rounding of the JSON's 15-digit inputs, e.g. k = 1.5707963267949.)
            if w != 0.0 {
                let rel = (got - w).abs() / w.abs();
                assert!(
                    rel <= 1e-12,
                    "{what}: got {got:e}, want {w:e} (rel {rel:e})"
                );
                max_rel = max_rel.max(rel);
            }
            assert_close(&what, got, w, CLOSED_FORM_TOL);
        }
        // Longitude rates equal the geodetic ones of the trajectory.
        assert_close(
            name(&case),
            g.lamdot_radps,
            num(&case["derived"], "lamdot"),
            1e-18,
        );
    }
    println!("geocentric kinematics: max relative error {max_rel:e}");
}

#[test]
fn paper_geocentric_formulas_match_every_case() {
    let mut max_err = 0.0f64;
    for case in cases() {
        let s = state_of(&case);
        let want = &case["method_paper_geocentric_formulas_exact_coords"];
        let d = DModel::PaperGeocentric.d_terms(&WGS84, &s).unwrap();
        max_err = max_err.max(assert_terms(name(&case), &d, want));
    }
    println!("paper geocentric formulas (§5.7): max |error| {max_err:e} m/s²");
}

#[test]
fn eotvos_exact_gives_d_equals_hddot_minus_e() {
    for case in cases() {
        let s = state_of(&case);
        let e = eotvos_exact_mps2(&WGS84, &s);
        let hddot = num(&case["inputs"], "hddot_mps2");
        let d = DTerms::from_ned(&d_exact(&WGS84, &s)).d_mps2;
        assert_close(name(&case), hddot - e, d, 1e-15);
        assert_close(
            name(&case),
            hddot - e,
            num(&case["expected"], "D_mps2"),
            CLOSED_FORM_TOL,
        );
        let harlan = eotvos_harlan_mps2(&WGS84, &s);
        assert_close(
            name(&case),
            hddot - harlan,
            num(&case, "harlan1968_eq17_D"),
            CLOSED_FORM_TOL,
        );
    }
}

#[test]
fn eotvos_at_78_mps_east_45_deg_is_899_61_mgal() {
    let case = cases()
        .into_iter()
        .find(|c| name(c) == "east_level_45deg_78mps")
        .unwrap();
    let s = state_of(&case);
    let e = eotvos_exact_mps2(&WGS84, &s);
    // theory §6.3: E = 899.61 mGal; the spec's D = −E = −8.99611998927e-3 m/s² (ḧ = 0).
    assert!((e * 1e5 - 899.61).abs() < 0.005, "E = {} mGal", e * 1e5);
    assert_close("E", -e, num(&case["expected"], "D_mps2"), CLOSED_FORM_TOL);
    // Due east the classic form with R = N + h is the exact one (h = 0 here).
    let n = num(&case["derived"], "N_m");
    let classic = eotvos_classic_mps2(&WGS84, &s, n + s.h_m);
    assert_close(
        "classic, R = N",
        -classic,
        num(&case["expected"], "D_mps2"),
        CLOSED_FORM_TOL,
    );
    // With a spherical R = a the classic form is within 0.2 mGal.
    let classic_a = eotvos_classic_mps2(&WGS84, &s, WGS84.a_m);
    assert!((classic_a - e).abs() * 1e5 < 0.2);
}

#[test]
fn radii_at_height_match_the_derived_m_and_n() {
    for case in cases() {
        let s = state_of(&case);
        let (rm, rn) = radii_at_height_m(&WGS84, s.lat_rad, s.h_m);
        assert_close(
            name(&case),
            rm - s.h_m,
            num(&case["derived"], "M_m"),
            CLOSED_FORM_TOL,
        );
        assert_close(
            name(&case),
            rn - s.h_m,
            num(&case["derived"], "N_m"),
            CLOSED_FORM_TOL,
        );
    }
}
