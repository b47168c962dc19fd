//! The motion term D^n against every `D_terms` case of the spec (theory §6.5).

mod common;

use accalign_core::WGS84;
use accalign_core::motion::{DTerms, NavState, PaperMotion, d_exact};
use common::{CLOSED_FORM_TOL, assert_close, num, vectors};
use serde_json::Value;

fn state_of(case: &Value) -> NavState {
    let i = &case["inputs"];
    let m = PaperMotion {
        speed_mps: num(i, "V_mps"),
        course_rad: num(i, "k_rad"),
        hdot_mps: num(i, "hdot_mps"),
        speed_rate_mps2: num(i, "Vdot_mps2"),
        course_rate_radps: num(i, "kdot_radps"),
        hddot_mps2: num(i, "hddot_mps2"),
    };
    NavState::from_paper(num(i, "lat_rad"), num(i, "lon_rad"), num(i, "h_m"), &m)
}

#[test]
fn exact_d_terms_match_every_case() {
    for case in vectors()["D_terms"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let d = DTerms::from_ned(&d_exact(&WGS84, &state_of(case)));
        let e = &case["expected"];
        assert_close(
            &format!("{name} D1"),
            d.d1_mps2,
            num(e, "D1_mps2"),
            CLOSED_FORM_TOL,
        );
        assert_close(
            &format!("{name} D2"),
            d.d2_mps2,
            num(e, "D2_mps2"),
            CLOSED_FORM_TOL,
        );
        assert_close(
            &format!("{name} D"),
            d.d_mps2,
            num(e, "D_mps2"),
            CLOSED_FORM_TOL,
        );
    }
}
