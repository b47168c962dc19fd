//! Shared helpers of the integration tests: the spec's test vectors and tolerances.

#![allow(dead_code)]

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
