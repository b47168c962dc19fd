//! The motion term D^n against every `D_terms` case of the spec (theory §6.5).
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use accalign_core::gravity::{Deflection, gravity_ned};
use accalign_core::motion::lanes::{self, NavLanes};
use accalign_core::motion::specific_force_ned;
use accalign_core::motion::{DTerms, NavState, PaperMotion, d_exact};
use accalign_core::{Vector, WGS84};
use common::{CLOSED_FORM_TOL, assert_close, num, state_of, vectors};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};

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

/// The states of `states` side by side, in lanes of [`lanes::LANES`] (the last one padded with
/// the first state).
fn in_lanes(states: &[NavState]) -> Vec<NavLanes> {
    states
        .chunks(lanes::LANES)
        .map(|chunk| {
            lanes::from_states(&core::array::from_fn(|i| {
                *chunk.get(i).unwrap_or(&chunk[0])
            }))
        })
        .collect()
}

#[test]
fn lanes_match_every_case() {
    let cases = vectors()["D_terms"].as_array().unwrap().clone();
    let states: Vec<NavState> = cases.iter().map(state_of).collect();
    for (k, l) in in_lanes(&states).iter().enumerate() {
        let d = lanes::d_exact(&WGS84, l);
        for i in 0..lanes::LANES.min(cases.len() - k * lanes::LANES) {
            let case = &cases[k * lanes::LANES + i];
            let (name, e) = (case["name"].as_str().unwrap(), &case["expected"]);
            for (what, got, key) in [("D1", d[0][i], "D1_mps2"), ("D2", d[1][i], "D2_mps2")]
                .into_iter()
                .chain([("D", -d[2][i], "D_mps2")])
            {
                assert_close(&format!("{name} {what}"), got, num(e, key), CLOSED_FORM_TOL);
            }
        }
    }
}

/// The scale of the terms of each component of `D^n = a + (2 Ω_ie^n + ω_en^n) × v`, every
/// term by its absolute value: `|a_c| + (|2Ω_j| + |ω_j|)|v_m| + (|2Ω_m| + |ω_m|)|v_j|`.
fn term_scale(s: &NavState) -> [f64; 3] {
    use accalign_core::motion::{earth_rate_ned, transport_rate_ned};
    let earth = earth_rate_ned(&WGS84, s.lat_rad).to_array();
    let transport = transport_rate_ned(&WGS84, s).to_array();
    let o: [f64; 3] = core::array::from_fn(|k| 2.0 * earth[k].abs() + transport[k].abs());
    let (a, v) = (s.a_ned_mps2.to_array(), s.v_ned_mps.to_array());
    core::array::from_fn(|c| {
        let (j, m) = ((c + 1) % 3, (c + 2) % 3);
        a[c].abs() + o[j] * v[m].abs() + o[m] * v[j].abs()
    })
}

/// The lanes against the scalar path on 10⁶ random states: each component within 2⁻⁵⁰ of
/// the scale of its terms (the bound documented on `lanes::d_exact`), most of them equal.
#[test]
fn lanes_agree_with_the_scalar_path() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(16);
    let states: Vec<NavState> = (0..1_000_000)
        .map(|_| NavState {
            lat_rad: rng.random_range(-core::f64::consts::FRAC_PI_2..=core::f64::consts::FRAC_PI_2),
            lon_rad: 0.0,
            h_m: rng.random_range(-400.0..20_000.0),
            v_ned_mps: Vector::new(
                rng.random_range(-300.0..300.0),
                rng.random_range(-300.0..300.0),
                rng.random_range(-30.0..30.0),
            ),
            a_ned_mps2: Vector::new(
                rng.random_range(-5.0..5.0),
                rng.random_range(-5.0..5.0),
                rng.random_range(-5.0..5.0),
            ),
        })
        .collect();
    let (mut worst, mut equal) = (0.0f64, 0usize);
    for (k, l) in in_lanes(&states).iter().enumerate() {
        let d = lanes::d_exact(&WGS84, l);
        for i in 0..lanes::LANES {
            let s = &states[k * lanes::LANES + i];
            let scalar = d_exact(&WGS84, s).to_array();
            let scale = term_scale(s);
            for c in 0..3 {
                worst = worst.max((d[c][i] - scalar[c]).abs() / scale[c]);
                equal += usize::from(d[c][i] == scalar[c]);
            }
        }
    }
    eprintln!(
        "worst {worst:e} = 2^{:.2}, equal {equal} of 3e6",
        worst.log2()
    );
    assert!(worst <= 2f64.powi(-50), "worst scaled difference {worst:e}");
    assert!(
        equal > 2_900_000,
        "only {equal} of 3e6 components equal to the bit"
    );
}

/// A latitude beyond the lanes' range, or a height beyond theirs, sends the whole group
/// through the scalar path: the same bits as `d_exact`.
#[test]
fn lanes_out_of_range_take_the_scalar_path() {
    let state = |lat_rad: f64, h_m: f64| NavState {
        lat_rad,
        h_m,
        v_ned_mps: Vector::new(120.0, -40.0, 2.0),
        a_ned_mps2: Vector::new(0.1, 0.0, -0.2),
        ..NavState::default()
    };
    for odd in [
        state(2.5, 0.0),
        state(-7.0, 0.0),
        state(0.3, 2e9),
        state(f64::NAN, 0.0),
    ] {
        let mut states = vec![state(0.5, 100.0); lanes::LANES];
        states[3] = odd;
        let d = lanes::d_exact(&WGS84, &in_lanes(&states)[0]);
        for (i, s) in states.iter().enumerate() {
            let scalar = d_exact(&WGS84, s).to_array();
            for c in 0..3 {
                assert_eq!(
                    d[c][i].to_bits(),
                    scalar[c].to_bits(),
                    "lane {i} component {c}"
                );
            }
        }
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
