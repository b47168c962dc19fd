//! Replay of simulated flights with known truth (issue: replay test (a)): the bias and
//! misalignment estimates are within their reported 3-sigma of the truth, the tilt angles
//! within 0.005°, and the compensated output matches −C_n^b g^n within the noise.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use std::path::Path;

use common::accalign;
use serde_json::Value;

const SCENARIO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/replay_truth.toml");

fn json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// 1-sigma of the slope of a least-squares cubic through `n` samples spaced `dt` (s), at the
/// centre, per unit sample noise: the smoothing differentiator's noise gain (1/s).
fn cubic_slope_gain(n: usize, dt: f64) -> f64 {
    let h = (n / 2) as i64;
    let mut m = nalgebra::Matrix4::<f64>::zeros();
    for k in -h..=h {
        let t = k as f64 * dt;
        let p = nalgebra::Vector4::new(1.0, t, t * t, t * t * t);
        m += p * p.transpose();
    }
    m.try_inverse().unwrap()[(1, 1)].sqrt()
}

#[test]
fn estimates_recover_the_simulated_truth() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("flight.mcap");
    let out = dir.path().join("flight.accalign.mcap");
    let summary = dir.path().join("summary.json");
    accalign()
        .args(["simulate", SCENARIO, "-o"])
        .arg(&log)
        .assert()
        .success();
    accalign()
        .arg("replay")
        .arg(&log)
        .arg("-o")
        .arg(&out)
        .arg("--summary")
        .arg(&summary)
        .assert()
        .success();
    let s = json(&summary);
    let truth = json(&dir.path().join("flight.truth.json"));
    let t = &truth["accelerometer"];
    assert_eq!(
        s["input"]["sensor_axes"], t["axes"],
        "truth and estimate in the same axes"
    );
    let e = &s["estimate"];
    for (key, sigma_key) in [
        ("bias_mps2", "bias_sigma_mps2"),
        ("misalignment_rad", "misalignment_sigma_rad"),
    ] {
        for i in 0..3 {
            let (est, want) = (e[key][i].as_f64().unwrap(), t[key][i].as_f64().unwrap());
            let sigma = e[sigma_key][i]
                .as_f64()
                .unwrap_or_else(|| panic!("{key}[{i}] not observable"));
            assert!(
                (est - want).abs() < 3.0 * sigma,
                "{key}[{i}]: {est:e} vs truth {want:e}, 3σ = {:e}",
                3.0 * sigma
            );
        }
    }
    for i in 0..2 {
        let err = (e["misalignment_rad"][i].as_f64().unwrap()
            - t["misalignment_rad"][i].as_f64().unwrap())
        .to_degrees();
        assert!(err.abs() < 0.005, "tilt {i}: error {err:.5}° ≥ 0.005°");
    }
    // Compensated minus −C_n^b g^n, after removing the fitted triad errors, is the noise: the
    // IMU's white noise and the GNSS velocity noise through the differentiator (2 s cubic).
    let imu_hz = truth["log"]["imu_hz"].as_f64().unwrap();
    let sigma_imu = 50e-6 * 9.80665 * imu_hz.sqrt();
    let sigma_nav = 0.002 * cubic_slope_gain(21, 0.1);
    let expected = (sigma_imu.powi(2) + sigma_nav.powi(2)).sqrt();
    for (i, r) in s["residual"]["rms_mps2"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        let r = r.as_f64().unwrap();
        assert!(
            r < 1.5 * expected && r > 0.5 * sigma_imu,
            "residual[{i}] {r:e} vs noise {expected:e}"
        );
    }
}
