//! The optimal (weighted log-utility) allocation of theory §8, solved with clarabel's cones:
//! it meets its constraint, reduces to the closed-form weighted rule at one operating point,
//! and is never worse in its objective than the equal allocations.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

use accalign_core::WGS84;
use accalign_core::budget::allocation::{Envelope, GridRange, Rule, allocate};
use accalign_core::budget::optimal::{
    Combination, DEFAULT_WEIGHTS, allocate_optimal, log_utility, worst_error_mps2,
};
use accalign_core::motion::PaperMotion;
use accalign_core::sensitivity::{HeightTerm, PerParameter, Sensitivities, d_total};

const DELTA: f64 = 1e-5; // 1 mGal

fn east_78(lat_rad: f64, course_rad: f64) -> Sensitivities {
    let m = PaperMotion {
        speed_mps: 78.0,
        course_rad,
        ..Default::default()
    };
    d_total(&WGS84, lat_rad, 0.0, &m, HeightTerm::Linear)
}

fn envelope_points() -> Vec<Sensitivities> {
    let env = Envelope {
        course_rad: GridRange::full_circle(72),
        lat_rad: GridRange {
            min: 30f64.to_radians(),
            max: 60f64.to_radians(),
            steps: 7,
        },
    };
    let mut pts = Vec::new();
    for i in 0..env.lat_rad.points() {
        for j in 0..env.course_rad.points() {
            pts.push(east_78(env.lat_rad.value(i), env.course_rad.value(j)));
        }
    }
    pts
}

#[test]
fn at_one_point_the_optimum_is_the_closed_form_weighted_rule() {
    let s = east_78(45f64.to_radians(), 1.0);
    for (comb, rule) in [
        (Combination::Linear, Rule::WeightedLinear(DEFAULT_WEIGHTS)),
        (
            Combination::Rss,
            Rule::WeightedRss(DEFAULT_WEIGHTS.map(f64::sqrt)),
        ),
    ] {
        let opt = allocate_optimal(DELTA, &[s], &DEFAULT_WEIGHTS, comb).unwrap();
        let closed = allocate(DELTA, &s, &rule).unwrap();
        for (o, c) in opt.allowed.to_array().iter().zip(closed.allowed.to_array()) {
            match (o, c) {
                (Some(o), Some(c)) => assert!((o / c - 1.0).abs() < 1e-4, "{comb:?}: {o} vs {c}"),
                (None, None) => {}
                other => panic!("{comb:?}: constrained sets differ: {other:?}"),
            }
        }
    }
}

#[test]
fn over_an_envelope_the_bound_holds_and_beats_equal_allocation() {
    let pts = envelope_points();
    let worst = accalign_core::budget::allocation::worst_case(
        &Envelope {
            course_rad: GridRange::full_circle(72),
            lat_rad: GridRange {
                min: 30f64.to_radians(),
                max: 60f64.to_radians(),
                steps: 7,
            },
        },
        east_78,
    );
    for (comb, equal) in [
        (Combination::Linear, Rule::EqualWorstCase),
        (Combination::Rss, Rule::EqualRss),
    ] {
        let opt = allocate_optimal(DELTA, &pts, &DEFAULT_WEIGHTS, comb).unwrap();
        let err = worst_error_mps2(&opt, &pts, comb);
        assert!(
            err <= DELTA * (1.0 + 1e-6),
            "{comb:?}: worst error {err:e} > Δ"
        );
        assert!(
            err >= DELTA * (1.0 - 1e-4),
            "{comb:?}: the bound should be tight, got {err:e}"
        );
        let eq = allocate(DELTA, &worst, &equal).unwrap();
        assert!(worst_error_mps2(&eq, &pts, comb) <= DELTA * (1.0 + 1e-9));
        let (uo, ue) = (
            log_utility(&opt, &DEFAULT_WEIGHTS),
            log_utility(&eq, &DEFAULT_WEIGHTS),
        );
        assert!(
            uo >= ue - 1e-9,
            "{comb:?}: optimal {uo} worse than equal {ue}"
        );
    }
}

#[test]
fn equal_weights_at_one_point_give_the_equal_rule() {
    let s = east_78(45f64.to_radians(), 0.3);
    let ones = PerParameter::splat(1.0);
    let opt = allocate_optimal(DELTA, &[s], &ones, Combination::Linear).unwrap();
    let eq = allocate(DELTA, &s, &Rule::EqualWorstCase).unwrap();
    assert_eq!(opt.n_constrained, eq.n_constrained);
    for (o, e) in opt.allowed.to_array().iter().zip(eq.allowed.to_array()) {
        if let (Some(o), Some(e)) = (o, e) {
            assert!((o / e - 1.0).abs() < 1e-4, "{o} vs {e}");
        }
    }
}

#[test]
fn invalid_inputs_are_errors() {
    let s = east_78(0.7, 0.0);
    assert!(allocate_optimal(0.0, &[s], &DEFAULT_WEIGHTS, Combination::Linear).is_err());
    assert!(allocate_optimal(DELTA, &[], &DEFAULT_WEIGHTS, Combination::Linear).is_err());
    let bad = PerParameter {
        v: -1.0,
        ..DEFAULT_WEIGHTS
    };
    assert!(allocate_optimal(DELTA, &[s], &bad, Combination::Rss).is_err());
}
