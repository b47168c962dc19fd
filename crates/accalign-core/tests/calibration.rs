//! Two-position calibration and null orientation (theory §2) against every entry of JSON
//! `two_position_calibration`.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use accalign_core::calibration::{
    CalibrationError, null_orientation_accuracy_rad,
    null_orientation_accuracy_with_reading_noise_rad, projection_error, two_position,
    two_position_sigma,
};
use accalign_core::sensor::AxisModel;
use common::{CLOSED_FORM_TOL, assert_close, num, vectors};
use serde_json::Value;

fn entry(i: usize) -> Value {
    vectors()["two_position_calibration"][i].clone()
}

fn arcsec(rad: f64) -> f64 {
    rad.to_degrees() * 3600.0
}

#[test]
fn entry0_bias_and_scale_factor() {
    let e = entry(0);
    let (i, x) = (&e["inputs"], &e["expected"]);
    let g = num(i, "g_mps2");
    let m = two_position(num(i, "x1_mps2"), num(i, "x2_mps2"), g).unwrap();
    assert_close("a0", m.a0_mps2, num(x, "a0_mps2"), CLOSED_FORM_TOL);
    assert_close("a1", m.a1, num(x, "a1"), CLOSED_FORM_TOL);
    // theory §2: the readings were made with a0 = 5e-5 g and a1 = 1.0001.
    assert_close("a0 = 5e-5 g", m.a0_mps2, 5e-5 * g, 1e-12);
    assert_close("a1 = 1.0001", m.a1, 1.0001, 1e-14);
}

#[test]
fn entry1_projection_error_of_1_mrad() {
    let e = entry(1);
    let got = projection_error(1e-3);
    // The JSON value is 1 − cos(1e-3) in float64, off by ~1.6e-11 relative through
    // cancellation; the series α²/2 − α⁴/24 + α⁶/720 is exact to ~α⁸ here.
    assert_close("1 − cos α vs JSON", got, num(&e, "value"), 1e-10);
    let a2 = 1e-6_f64;
    assert_close(
        "1 − cos α vs series",
        got,
        a2 / 2.0 - a2 * a2 / 24.0 + a2 * a2 * a2 / 720.0,
        1e-15,
    );
    assert!(got <= 5e-7, "the paper's claim: ≤ 5e-7");
}

#[test]
fn entry1_orientation_error_enters_a1_only() {
    // theory §2: the same α in both positions scales a1 by cos α and leaves a0 unchanged.
    let (g, alpha) = (9.80665, 1e-3_f64);
    let truth = AxisModel {
        a0_mps2: 4.9e-4,
        a1: 1.0001,
    };
    let proj = g * alpha.cos();
    let m = two_position(truth.output_mps2(proj), truth.output_mps2(-proj), g).unwrap();
    // Absolute (m/s²): (x1 + x2)/2 cancels two ±9.8 m/s² readings.
    assert_close("a0 unaffected", m.a0_mps2, truth.a0_mps2, 1e-14);
    assert_close(
        "a1 cos α",
        m.a1,
        truth.a1 * (1.0 - projection_error(alpha)),
        1e-15,
    );
}

#[test]
fn entry2_sigma_of_a0_and_a1() {
    let e = entry(2);
    let g = 9.80665;
    let s = two_position_sigma(5e-7 * g, g).unwrap();
    assert_close(
        "σ_a0 [g]",
        s.a0_mps2 / g,
        num(&e, "sigma_a0_g"),
        CLOSED_FORM_TOL,
    );
    assert_close("σ_a1", s.a1, num(&e, "sigma_a1"), CLOSED_FORM_TOL);
}

#[test]
fn entry3_null_orientation_accuracy() {
    let e = entry(3);
    let g = 9.80665;
    // theory §2 uses the rounded σ_a0 = 3.5e-7 g for δ, the unrounded one with null noise.
    let d = null_orientation_accuracy_rad(3.5e-7 * g, 1.0, g).unwrap();
    assert_close("δ", d, num(&e, "delta_rad"), CLOSED_FORM_TOL);
    assert_close("δ mrad", d * 1e3, num(&e, "delta_mrad"), CLOSED_FORM_TOL);
    assert_close(
        "δ arcsec",
        arcsec(d),
        num(&e, "delta_arcsec"),
        CLOSED_FORM_TOL,
    );
    assert!(arcsec(d) < 0.1, "the paper's < 0.1 arcsec");

    let sigma_a0 = two_position_sigma(5e-7 * g, g).unwrap().a0_mps2;
    let dn = null_orientation_accuracy_with_reading_noise_rad(sigma_a0, 5e-7 * g, 1.0, g).unwrap();
    let want = num(&e, "delta_with_null_reading_noise_rad");
    assert_close("δ with null noise", dn, want, CLOSED_FORM_TOL);
    let want = num(&e, "delta_with_null_reading_noise_arcsec");
    assert_close(
        "δ with null noise arcsec",
        arcsec(dn),
        want,
        CLOSED_FORM_TOL,
    );
    assert!(arcsec(dn) > 0.1, "caveat [E]: above 0.1 arcsec");
}

#[test]
fn entry4_servo_residual_angle() {
    let e = entry(4);
    let g = 9.80665;
    let m = AxisModel {
        a0_mps2: num(&e, "a0_g") * g,
        a1: num(&e, "a1"),
    };
    // JSON value: float64 acos(1 − 1e-5), conditioning error ~5e-12 relative (see tests/sensor.rs).
    assert_close(
        "θ_res",
        m.servo_residual_angle_rad(g).unwrap(),
        num(&e, "theta_rad"),
        1e-10,
    );
}

#[test]
fn invalid_inputs_are_errors() {
    assert!(matches!(
        two_position(1.0, 1.0, 9.8),
        Err(CalibrationError::DegenerateReadings { .. })
    ));
    assert!(matches!(
        two_position(9.8, -9.8, 0.0),
        Err(CalibrationError::Invalid(_))
    ));
    assert!(matches!(
        two_position(f64::NAN, -9.8, 9.8),
        Err(CalibrationError::Invalid(_))
    ));
    assert!(two_position_sigma(-1.0, 9.8).is_err());
    assert!(null_orientation_accuracy_rad(1e-6, 0.0, 9.8).is_err());
    assert!(null_orientation_accuracy_with_reading_noise_rad(1e-6, -1.0, 1.0, 9.8).is_err());
}
