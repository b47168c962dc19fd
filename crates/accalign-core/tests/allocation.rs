//! Allowed navigation-parameter errors for an allowed |δD| (theory §8) against the spec's
//! `D_sensitivities[].allowed_errors_*` and the §8 table.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use accalign_core::WGS84;
use accalign_core::budget::allocation::*;
use accalign_core::motion::PaperMotion;
use accalign_core::sensitivity::*;
use common::{motion_of, num, vectors};
use proptest::prelude::*;
use serde_json::Value;

const DEG: f64 = core::f64::consts::PI / 180.0;

fn case(name: &str) -> Value {
    let all = vectors()["D_sensitivities"].as_array().unwrap().clone();
    all.into_iter().find(|c| c["case"] == name).unwrap()
}

/// Checks one `allowed_errors_*` block; returns the max relative error.
fn assert_block(what: &str, s: &Sensitivities, block: &Value) -> f64 {
    let delta = num(block, "deltaD_mps2");
    let rules = [
        (Rule::Single, "single"),
        (Rule::EqualWorstCase, "equal_worst_case"),
        (Rule::EqualRss, "equal_rss"),
    ];
    let keys = ["V", "k", "phi", "h", "hdot", "hddot"];
    let mut max_rel = 0.0f64;
    for (rule, label) in rules {
        let a = allocate(delta, s, &rule).unwrap();
        assert_eq!(
            a.n_constrained as u64,
            block["n_nonzero"].as_u64().unwrap(),
            "{what} n"
        );
        let got = a.allowed.to_array();
        for (key, got) in keys.iter().zip(got) {
            let want = &block["per_parameter"][key][label];
            let tag = format!("{what} {key} {label}");
            match (got, want.as_f64()) {
                (None, None) => assert!(want.is_null(), "{tag}"),
                (Some(g), Some(w)) => {
                    let rel = (g - w).abs() / w.abs();
                    assert!(rel <= 1e-12, "{tag}: got {g:e}, want {w:e} (rel {rel:e})");
                    max_rel = max_rel.max(rel);
                }
                (g, _) => panic!("{tag}: got {g:?}, want {want}"),
            }
        }
        // D depends on neither V̇ nor k̇: unconstrained.
        assert_eq!((a.allowed.vdot, a.allowed.kdot), (None, None), "{what}");
    }
    max_rel
}

#[test]
fn allowed_errors_match_every_case() {
    let mut max_rel = 0.0f64;
    for c in vectors()["D_sensitivities"].as_array().unwrap() {
        let name = c["case"].as_str().unwrap();
        let i = &c["inputs"];
        let (lat, h, m) = (num(i, "lat_rad"), num(i, "h_m"), motion_of(i));
        let total = d_total(&WGS84, lat, h, &m, HeightTerm::Linear);
        let r = assert_block(name, &total, &c["allowed_errors_for_deltaD_1mGal_D_total"]);
        max_rel = max_rel.max(r);
        let motion = d_motion_exact(&WGS84, lat, h, &m);
        let r = assert_block(
            name,
            &motion,
            &c["allowed_errors_for_deltaD_1mGal_D_motion_only"],
        );
        max_rel = max_rel.max(r);
    }
    println!("allowed errors: max relative error {max_rel:e}");
}

#[test]
fn theory_table_northward_flight_allows_1_243e_3_rad_of_course() {
    let c = case("north_level_45deg_78mps");
    let i = &c["inputs"];
    let s = d_total(
        &WGS84,
        num(i, "lat_rad"),
        num(i, "h_m"),
        &motion_of(i),
        HeightTerm::Linear,
    );
    let a = allocate(1e-5, &s, &Rule::Single).unwrap();
    let dk = a.allowed.k.unwrap();
    assert!((dk - 1.243e-3).abs() < 5e-7, "δk = {dk:e}");
    assert!((dk.to_degrees() - 0.071).abs() < 5e-4);
}

#[test]
fn theory_table_east_flight() {
    // theory §8 table: east, 78 m/s, φ = 45°, h = 0, height term included, Δ = 1 mGal.
    let c = case("east_level_45deg_78mps");
    let i = &c["inputs"];
    let s = d_total(
        &WGS84,
        num(i, "lat_rad"),
        num(i, "h_m"),
        &motion_of(i),
        HeightTerm::Linear,
    );
    let single = allocate(1e-5, &s, &Rule::Single).unwrap().allowed;
    let equal = allocate(1e-5, &s, &Rule::EqualWorstCase).unwrap();
    assert_eq!(equal.n_constrained, 4);
    assert!((single.v.unwrap() - 0.0784).abs() < 5e-5);
    assert!((single.phi.unwrap() - 1.2427e-3).abs() < 5e-8);
    assert!((single.h.unwrap() - 3.238).abs() < 5e-4);
    assert!((equal.allowed.v.unwrap() - 0.0196).abs() < 5e-5);
    assert!((equal.allowed.h.unwrap() - 0.810).abs() < 5e-4);
    assert_eq!(single.k, None);
}

#[test]
fn envelope_over_headings_takes_the_largest_sensitivities() {
    // At φ = 45°, 78 m/s, h = 0 over every degree of heading: the worst |∂D/∂V| and |∂D/∂φ| are
    // those of eastward flight, the worst |∂D/∂k| (within the V² sin 2k ellipsoidal term,
    // ~1e-6 relative) that of northward flight.
    let (east, north) = (
        case("east_level_45deg_78mps"),
        case("north_level_45deg_78mps"),
    );
    let (ie, inn) = (&east["inputs"], &north["inputs"]);
    let env = Envelope {
        course_rad: GridRange::full_circle(361),
        lat_rad: GridRange::point(num(ie, "lat_rad")),
    };
    let worst = worst_case(&env, |lat, k| {
        let m = PaperMotion {
            course_rad: k,
            ..motion_of(ie)
        };
        d_total(&WGS84, lat, num(ie, "h_m"), &m, HeightTerm::Linear)
    });
    let pe = &east["partials_D_total"];
    let pn = &north["partials_D_total"];
    let rel = |got: f64, want: f64| (got - want.abs()).abs() / want.abs();
    assert!(rel(worst.v, num(pe, "dD_dV_per_s")) < 1e-12);
    assert!(rel(worst.phi, num(pe, "dD_dphi_mps2_per_rad")) < 1e-12);
    let wk = num(pn, "dD_dk_mps2_per_rad");
    assert!(worst.k >= wk.abs() * (1.0 - 1e-12) && rel(worst.k, wk) < 1e-5);
    assert_eq!((worst.hddot, worst.hdot), (1.0, 0.0));
    // Allocation on the envelope: 1 mGal allows the table's δk ≈ 1.243e-3 rad and δV of the
    // eastward flight.
    let a = allocate(1e-5, &worst, &Rule::Single).unwrap().allowed;
    assert!((a.k.unwrap() - 1.243e-3).abs() < 5e-7);
    let v_east = num(
        &east["allowed_errors_for_deltaD_1mGal_D_total"]["per_parameter"]["V"],
        "single",
    );
    assert!(rel(a.v.unwrap(), v_east) < 1e-12);
    assert_eq!(num(inn, "V_mps"), num(ie, "V_mps"));
}

#[test]
fn envelope_over_latitudes_dominates_every_point() {
    let env = Envelope {
        course_rad: GridRange::full_circle(73),
        lat_rad: GridRange {
            min: -80.0 * DEG,
            max: 80.0 * DEG,
            steps: 33,
        },
    };
    let m = PaperMotion {
        speed_mps: 200.0,
        ..PaperMotion::default()
    };
    let s_at = |lat: f64, k: f64| {
        d_total(
            &WGS84,
            lat,
            3000.0,
            &PaperMotion { course_rad: k, ..m },
            HeightTerm::Eq8,
        )
    };
    let worst = worst_case(&env, s_at);
    for i in 0..33 {
        for j in 0..73 {
            let s = s_at(env.lat_rad.value(i), env.course_rad.value(j)).to_array();
            for (w, x) in worst.to_array().iter().zip(s) {
                assert!(*w >= x.abs());
            }
        }
    }
    assert_eq!(env.lat_rad.value(32), 80.0 * DEG);
    assert_eq!(
        GridRange {
            min: 1.0,
            max: 2.0,
            steps: 0
        }
        .value(5),
        1.0
    );
}

#[test]
fn invalid_inputs_are_errors() {
    let s = Sensitivities {
        v: 1.0,
        ..Sensitivities::default()
    };
    for delta in [0.0, -1e-5, f64::NAN, f64::INFINITY] {
        assert_eq!(
            allocate(delta, &s, &Rule::Single),
            Err(AllocationError::InvalidDelta)
        );
    }
    let neg = PerParameter {
        v: -1.0,
        ..PerParameter::splat(1.0)
    };
    assert_eq!(
        allocate(1e-5, &s, &Rule::WeightedLinear(neg)),
        Err(AllocationError::InvalidWeights)
    );
    // All weight on an unconstrained parameter.
    let off = PerParameter {
        k: 1.0,
        ..PerParameter::splat(0.0)
    };
    assert_eq!(
        allocate(1e-5, &s, &Rule::WeightedRss(off)),
        Err(AllocationError::InvalidWeights)
    );
    // Nothing constrained: every entry None.
    let none = allocate(1e-5, &Sensitivities::default(), &Rule::EqualRss).unwrap();
    assert_eq!(none.n_constrained, 0);
    assert_eq!(none.allowed.to_array(), [None; PARAMETER_COUNT]);
}

fn sensitivities() -> impl Strategy<Value = Sensitivities> {
    // Magnitudes spread over many decades, some exactly zero, either sign.
    let one = prop_oneof![
        Just(0.0),
        (-12.0..2.0f64, any::<bool>()).prop_map(|(e, neg)| if neg {
            -(10f64.powf(e))
        } else {
            10f64.powf(e)
        })
    ];
    proptest::array::uniform8(one).prop_map(Sensitivities::from_array)
}

fn weights() -> impl Strategy<Value = PerParameter<f64>> {
    proptest::array::uniform8(0.01..10.0f64).prop_map(PerParameter::from_array)
}

proptest! {
    #[test]
    fn rules_meet_their_bounds(s in sensitivities(), w in weights(), delta in 1e-7..1e-3f64) {
        let sens = s.to_array();
        let contrib = |a: &Allocation| -> [f64; PARAMETER_COUNT] {
            let al = a.allowed.to_array();
            core::array::from_fn(|i| al[i].map_or(0.0, |x| x * sens[i].abs()))
        };
        let linear = |a: &Allocation| contrib(a).iter().sum::<f64>();
        let rss = |a: &Allocation| contrib(a).iter().map(|x| x * x).sum::<f64>().sqrt();
        let n = sens.iter().filter(|x| x.abs() > ZERO_SENSITIVITY).count();
        prop_assume!(n > 0);
        let tol = 1e-12 * delta;
        let a = allocate(delta, &s, &Rule::EqualWorstCase).unwrap();
        prop_assert!((linear(&a) - delta).abs() <= tol);
        let a = allocate(delta, &s, &Rule::EqualRss).unwrap();
        prop_assert!((rss(&a) - delta).abs() <= tol);
        let a = allocate(delta, &s, &Rule::WeightedLinear(w)).unwrap();
        prop_assert!((linear(&a) - delta).abs() <= tol);
        let a = allocate(delta, &s, &Rule::WeightedRss(w)).unwrap();
        prop_assert!((rss(&a) - delta).abs() <= tol);
        // Equal weights reproduce the equal rules; every single bound uses all of Δ.
        let eq = allocate(delta, &s, &Rule::WeightedRss(PerParameter::splat(3.0))).unwrap();
        prop_assert_eq!(eq.n_constrained, n);
        let er = allocate(delta, &s, &Rule::EqualRss).unwrap();
        for (x, y) in eq.allowed.to_array().iter().zip(er.allowed.to_array()) {
            match (x, y) {
                (Some(x), Some(y)) => prop_assert!((x - y).abs() <= 1e-14 * y),
                (x, y) => prop_assert_eq!(*x, y),
            }
        }
        let single = allocate(delta, &s, &Rule::Single).unwrap();
        for (c, x) in contrib(&single).iter().zip(sens) {
            let want = if x.abs() > ZERO_SENSITIVITY { delta } else { 0.0 };
            prop_assert!((c - want).abs() <= tol);
        }
    }
}
