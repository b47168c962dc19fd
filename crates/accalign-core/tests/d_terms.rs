//! The motion term D^n against every `D_terms` case of the spec (theory §6.5).
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use accalign_core::gravity::{Deflection, gravity_ned};
use accalign_core::motion::specific_force_ned;
use accalign_core::motion::{DTerms, NavState, PaperMotion, d_exact};
use accalign_core::{Vector, WGS84};
use common::{CLOSED_FORM_TOL, assert_close, num, state_of, vectors};
use proptest::prelude::*;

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

fn any_position() -> impl Strategy<Value = (f64, f64, f64)> {
    (-1.5f64..1.5, -3.1f64..3.1, -400.0f64..20_000.0)
}

proptest! {
    /// D^n vanishes identically for a base at rest relative to the Earth (theory §0).
    #[test]
    fn d_is_zero_at_rest((lat, lon, h) in any_position()) {
        let state = NavState { lat_rad: lat, lon_rad: lon, h_m: h, ..Default::default() };
        prop_assert_eq!(d_exact(&WGS84, &state).norm(), 0.0);
    }

    /// f^n + g^n = D^n for any motion (conventions §1).
    #[test]
    fn specific_force_plus_gravity_is_d(
        (lat, lon, h) in any_position(),
        v in prop::array::uniform3(-300.0f64..300.0),
        a in prop::array::uniform3(-5.0f64..5.0),
        zeta in -1e-4f64..1e-4,
        eta in -1e-4f64..1e-4,
    ) {
        let state = NavState {
            lat_rad: lat,
            lon_rad: lon,
            h_m: h.max(0.0),
            v_ned_mps: Vector::new(v[0], v[1], v[2] / 10.0),
            a_ned_mps2: Vector::new(a[0], a[1], a[2]),
        };
        let defl = Deflection { zeta_rad: zeta, eta_rad: eta };
        let f = specific_force_ned(&WGS84, &state, defl);
        let g = gravity_ned(&WGS84, state.lat_rad, state.h_m, defl);
        prop_assert!((f + g - d_exact(&WGS84, &state)).norm() < 1e-13);
    }

    /// The paper's parameters and the NED state convert both ways (conventions §1).
    #[test]
    fn paper_parameters_round_trip(
        v in 0.1f64..300.0, k in 0.0f64..6.2, hdot in -20.0f64..20.0,
        vdot in -3.0f64..3.0, kdot in -0.1f64..0.1, hddot in -3.0f64..3.0,
    ) {
        let m = PaperMotion { speed_mps: v, course_rad: k, hdot_mps: hdot, speed_rate_mps2: vdot, course_rate_radps: kdot, hddot_mps2: hddot };
        let back = NavState::from_paper(0.7, 0.1, 100.0, &m).to_paper();
        for (got, want) in [(back.speed_mps, v), (back.course_rad, k), (back.hdot_mps, hdot), (back.speed_rate_mps2, vdot), (back.course_rate_radps, kdot), (back.hddot_mps2, hddot)] {
            prop_assert!((got - want).abs() < 1e-12 * (1.0 + want.abs()), "{} vs {}", got, want);
        }
    }
}
