//! Shared helpers of the integration tests: the spec's test vectors and tolerances.

#![allow(dead_code)]

use accalign_core::motion::{NavState, PaperMotion};
use serde_json::Value;

/// Closed-form tolerance of the spec (theory §11): 1e-12 m/s² absolute or 1e-12 relative.
pub const CLOSED_FORM_TOL: f64 = 1e-12;

/// The spec's test vectors (`tests/data/test_vectors.json`).
pub fn vectors() -> Value {
    serde_json::from_str(include_str!("../data/test_vectors.json")).expect("fixture parses")
}

/// `v[key]` as f64; panics with the key's name when absent (a broken fixture).
pub fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("fixture has no number at {key:?}: {v}"))
}

/// Asserts `got ≈ want` within `tol` absolute or `tol` relative, naming what was compared.
#[track_caller]
pub fn assert_close(what: &str, got: f64, want: f64, tol: f64) {
    let err = (got - want).abs();
    assert!(
        err <= tol || err <= tol * want.abs(),
        "{what}: got {got:e}, want {want:e} (diff {err:e}, tol {tol:e})"
    );
}

/// The paper's motion parameters of a JSON `inputs` block; absent rates count as zero.
pub fn motion_of(i: &Value) -> PaperMotion {
    let opt = |key: &str| i[key].as_f64().unwrap_or(0.0);
    PaperMotion {
        speed_mps: num(i, "V_mps"),
        course_rad: num(i, "k_rad"),
        hdot_mps: opt("hdot_mps"),
        speed_rate_mps2: opt("Vdot_mps2"),
        course_rate_radps: opt("kdot_radps"),
        hddot_mps2: num(i, "hddot_mps2"),
    }
}

/// The navigation state of a `D_terms` case.
pub fn state_of(case: &Value) -> NavState {
    let i = &case["inputs"];
    NavState::from_paper(
        num(i, "lat_rad"),
        num(i, "lon_rad"),
        num(i, "h_m"),
        &motion_of(i),
    )
}
