//! `accalign calibrate` and `accalign apply` end to end: the real PSINS file (leveling, and the
//! refusal of a multi-position calibration from one pose), simulated multi-position sessions
//! (CSV written here from a known `TriadErrors`, and an MCAP from `accalign simulate`) recovered
//! within 3 sigma, degenerate pose sets refused, the calibration applied to an MCAP.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use accalign_core::WGS84;
use accalign_core::calibration_multi::OffDiagonal;
use accalign_core::frames::{Body, Vector};
use accalign_core::gravity::normal_gravity_mps2;
use accalign_core::sensor::{NonOrthogonality, TriadErrors};
use common::*;
use nalgebra::{Matrix3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde_json::Value;

const LAT_DEG: f64 = 50.0;
const H_M: f64 = 200.0;
const POSITION: &str = "--position=50,10,200";

fn psins() -> PathBuf {
    real_data("psins-lasergyro/lasergyro.imu")
}

fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = accalign().args(args).output().expect("run accalign");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs and expects success; returns stdout as JSON.
fn json_ok(args: &[&str]) -> Value {
    let (code, stdout, stderr) = run(args);
    assert_eq!(code, Some(0), "{args:?}: {stderr}");
    serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("JSON: {e}: {stdout}"))
}

/// Runs and expects exit `code` with exactly one `error:` line; returns it and stdout.
fn fails(code: i32, args: &[&str]) -> (String, String) {
    let (got, stdout, stderr) = run(args);
    assert_eq!(got, Some(code), "{args:?}: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line on stderr: {stderr:?}");
    assert!(
        lines[0].starts_with("error: ") && !stderr.contains("panicked"),
        "{stderr}"
    );
    (lines[0].to_owned(), stdout)
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

// ---------------------------------------------------------------------------------------------
// PSINS: one static pose of a navigation-grade IMU
// ---------------------------------------------------------------------------------------------

#[test]
fn psins_file_levels_to_the_documented_tilt_and_gravity() {
    let r = json_ok(&[
        "calibrate",
        psins().to_str().unwrap(),
        "--level-only",
        "--format",
        "json",
    ]);
    assert_eq!(r["input"]["format"], "psins");
    assert_eq!(r["input"]["sensor_axes"], "RFU");
    assert_eq!(r["input"]["imu_samples"], 184_718);
    assert_eq!(r["poses"].as_array().unwrap().len(), 1, "one pose");
    // Normal gravity at the header's place (theory §6.2a): 9.795526168855 m/s².
    assert!((num(&r["place"]["gravity_mps2"]) - 9.795_526_168_855).abs() < 1e-9);
    let l = &r["leveling"][0];
    // data/real/README.md: tilt ≈ 0.99°, |f| = 9.795484 vs γ 9.795526 (≈ −4 mGal).
    let tilt = num(&l["tilt_from_body_up_deg"]);
    assert!((tilt - 0.99).abs() <= 0.01, "tilt {tilt}°");
    let d = num(&l["f_minus_gamma_mgal"]);
    assert!((d + 4.0).abs() <= 1.0, "|f| − γ = {d} mGal");
    // The gyros see the Earth rate (15.04 °/h; the README's mean |ω| is 14.85 °/h).
    assert!((num(&l["omega_norm_deg_per_h"]) - 15.0).abs() < 0.5);
    // The noise-adapted threshold is reported.
    let s = &r["statics"];
    assert!(num(&s["accel_noise_floor_mps2"]) > 0.0 && num(&s["accel_threshold_mps2"]) > 0.0);
    assert_eq!(r["multi_position"]["status"], "skipped");
    assert_eq!(r["two_position"]["missing"].as_array().unwrap().len(), 3);
}

#[test]
fn psins_file_refuses_a_multi_position_calibration_and_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cal.json");
    let (line, stdout) = fails(
        65,
        &[
            "calibrate",
            psins().to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ],
    );
    assert!(
        line.contains("at least 9") && line.contains("found 1"),
        "{line}"
    );
    assert!(line.contains("lasergyro.imu"), "names the file: {line}");
    // The leveling report is still printed, and no file is written.
    assert!(
        stdout.contains("Poses (1 distinct") && stdout.contains("REFUSED"),
        "{stdout}"
    );
    assert!(!out.exists());
}

// ---------------------------------------------------------------------------------------------
// Simulated sessions
// ---------------------------------------------------------------------------------------------

/// A triad like the `static_calibration` scenario's (FRD).
fn truth() -> TriadErrors {
    TriadErrors {
        bias_mps2: Vector::new(0.0098, -0.0196, 0.0049),
        scale_error: [3e-4, -2e-4, 1e-4],
        misalignment_rad: Vector::new(8.7e-4, -1.4e-3, 2.1e-3),
        non_orthogonality: NonOrthogonality {
            xy_rad: 1.7e-4,
            xz_rad: -3.5e-4,
            yz_rad: 2.6e-4,
        },
    }
}

fn axis_directions() -> Vec<Vector3<f64>> {
    (0..3)
        .flat_map(|i| {
            [1.0, -1.0].map(|s| {
                let mut u = Vector3::zeros();
                u[i] = s;
                u
            })
        })
        .collect()
}

fn corner_directions() -> Vec<Vector3<f64>> {
    let mut v = Vec::new();
    for sx in [1.0, -1.0] {
        for sy in [1.0, -1.0] {
            for sz in [1.0, -1.0] {
                v.push(Vector3::new(sx, sy, sz).normalize());
            }
        }
    }
    v
}

/// A CSV session (FRD, m/s²): 30 s at 100 Hz per pose with white noise 4.9e-3 m/s² (50 µg/√Hz),
/// poses separated by 5 s without samples (the detector splits there).
fn write_session(path: &Path, t: &TriadErrors, dirs: &[Vector3<f64>], seed: u64) {
    let gamma = normal_gravity_mps2(&WGS84, LAT_DEG.to_radians(), H_M);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, 4.9e-3).unwrap();
    let mut text = String::from("t,ax,ay,az\n");
    for (k, u) in dirs.iter().enumerate() {
        let f = t.measure(&Vector::<Body>::from_nalgebra(u * gamma));
        for i in 0..3000 {
            let time = k as f64 * 35.0 + i as f64 * 0.01;
            let [x, y, z] = f.to_array().map(|c| c + noise.sample(&mut rng));
            writeln!(text, "{time:.2},{x:.7},{y:.7},{z:.7}").unwrap();
        }
    }
    std::fs::write(path, text).unwrap();
}

/// The truth in the fit's gauge, as the 9 parameters (b, s, o).
fn truth_parameters(t: &TriadErrors, gauge: OffDiagonal) -> [f64; 9] {
    gauge.parameters(&gauge.equivalent(t).unwrap())
}

/// Checks the calibration file's parameters against `want` within 3 sigma; returns the
/// normalised errors.
fn within_three_sigma(cal: &Value, want: &[f64; 9]) -> Vec<f64> {
    let names: Vec<String> = cal["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_owned())
        .collect();
    let value = |i: usize| -> (f64, f64) {
        match i {
            0..3 => (num(&cal["bias_mps2"][i]), num(&cal["bias_sigma_mps2"][i])),
            3..6 => (
                num(&cal["scale_error"][i - 3]),
                num(&cal["scale_error_sigma"][i - 3]),
            ),
            _ => (
                num(&cal["off_diagonal_rad"][&names[i]]),
                num(&cal["off_diagonal_sigma_rad"][&names[i]]),
            ),
        }
    };
    (0..9)
        .map(|i| {
            let (v, s) = value(i);
            let z = (v - want[i]) / s;
            assert!(
                z.abs() <= 3.0,
                "{}: {v:e} vs truth {:e}, σ {s:e} ({z:.2}σ)",
                names[i],
                want[i]
            );
            z
        })
        .collect()
}

/// Every top-level key of the file is a property of `schemas/accalign.Calibration.json`, and
/// every property is present.
fn matches_schema(cal: &Value) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../schemas/accalign.Calibration.json");
    let schema: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let props = schema["properties"].as_object().unwrap();
    let keys = cal.as_object().unwrap();
    for k in keys.keys() {
        assert!(props.contains_key(k), "{k} is not in the schema");
    }
    for k in props.keys() {
        assert!(keys.contains_key(k), "schema property {k} is missing");
    }
}

fn fourteen() -> Vec<Vector3<f64>> {
    let mut d = axis_directions();
    d.extend(corner_directions());
    d
}

#[test]
fn a_csv_session_of_fourteen_poses_recovers_the_truth_within_three_sigma() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("session.csv");
    write_session(&csv, &truth(), &fourteen(), 7);
    for (gauge, flag) in [
        (OffDiagonal::Symmetric, "symmetric"),
        (OffDiagonal::LowerTriangular, "lower-triangular"),
    ] {
        let out = dir.path().join(format!("cal-{flag}.json"));
        let r = json_ok(&[
            "calibrate",
            csv.to_str().unwrap(),
            POSITION,
            "--off-diagonal",
            flag,
            "-o",
            out.to_str().unwrap(),
            "--format",
            "json",
        ]);
        assert_eq!(r["poses"].as_array().unwrap().len(), 14);
        assert_eq!(r["multi_position"]["status"], "done");
        let cal: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        assert_eq!(cal["schema"], "accalign.Calibration");
        assert!(
            cal["model"]
                .as_str()
                .unwrap()
                .contains("f_true = (I + E)^-1 (f_raw - b)")
        );
        assert_eq!(cal["axes"], "FRD");
        matches_schema(&cal);
        let z = within_three_sigma(&cal, &truth_parameters(&truth(), gauge));
        eprintln!("{flag}: normalised errors {z:.2?}");
        let fit = &cal["fit"];
        assert!(fit["converged"].as_bool().unwrap());
        assert!(num(&fit["condition_number"]) < 10.0);
        assert_eq!(fit["residuals_mgal"].as_array().unwrap().len(), 14);
        // Two-position calibration of every axis: a0 ≈ the bias within 3σ (+ the cross-axis
        // terms, negligible for these errors).
        let axes = r["two_position"]["axes"].as_array().unwrap();
        assert_eq!(axes.len(), 3);
        for (i, a) in axes.iter().enumerate() {
            let b = truth().bias_mps2.to_array()[i];
            assert!(
                (num(&a["a0_mps2"]) - b).abs() < 3.0 * num(&a["a0_sigma_mps2"]) + 1e-5,
                "{a}"
            );
        }
    }
}

#[test]
fn degenerate_pose_sets_are_refused_naming_what_is_missing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cal.json");
    // Fewer than 9 poses: the six axis poses (a two-position calibration of every axis works).
    let six = dir.path().join("six.csv");
    write_session(&six, &truth(), &axis_directions(), 1);
    let (line, stdout) = fails(
        65,
        &[
            "calibrate",
            six.to_str().unwrap(),
            POSITION,
            "-o",
            out.to_str().unwrap(),
            "--format",
            "json",
        ],
    );
    assert!(
        line.contains("at least 9") && line.contains("found 6"),
        "{line}"
    );
    let r: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(r["two_position"]["axes"].as_array().unwrap().len(), 3);
    assert_eq!(r["multi_position"]["status"], "refused");
    assert!(!out.exists());
    // Twelve poses, all within a few degrees of z up: too alike.
    let alike: Vec<Vector3<f64>> = (0..12)
        .map(|k| {
            let a = k as f64 * 0.5;
            Vector3::new(
                0.07 * (1.0 + k as f64 / 12.0) * a.cos(),
                0.07 * a.sin(),
                -1.0,
            )
            .normalize()
        })
        .collect();
    let csv = dir.path().join("alike.csv");
    write_session(&csv, &truth(), &alike, 2);
    let (line, _) = fails(
        65,
        &[
            "calibrate",
            csv.to_str().unwrap(),
            POSITION,
            "--pose-merge",
            "0.5deg",
            "-o",
            out.to_str().unwrap(),
        ],
    );
    assert!(
        line.contains("too alike")
            && line.contains("condition number")
            && line.contains("Add poses"),
        "{line}"
    );
    assert!(!out.exists());
}

#[test]
fn a_session_without_a_place_needs_position_or_gravity() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("s.csv");
    write_session(&csv, &truth(), &axis_directions()[..2], 3);
    let (line, _) = fails(2, &["calibrate", csv.to_str().unwrap()]);
    assert!(line.contains("--position"), "{line}");
    let r = json_ok(&[
        "calibrate",
        csv.to_str().unwrap(),
        "--gravity",
        "9.81m/s2",
        "--level-only",
        "--format",
        "json",
    ]);
    assert_eq!(num(&r["place"]["gravity_mps2"]), 9.81);
    let (line, _) = fails(
        2,
        &[
            "calibrate",
            csv.to_str().unwrap(),
            "--pose-merge",
            "3parsec",
        ],
    );
    assert!(line.contains("unknown unit 'parsec'"), "{line}");
}

/// The `static_calibration` scenario with the bias random walk switched off (the fitted bias is
/// a mean over the session; with a random walk the initial bias in the truth file would not be
/// what was measured).
fn simulate_static_session(dir: &Path) -> (PathBuf, Value) {
    let scenario =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/scenarios/static_calibration.toml");
    let text = std::fs::read_to_string(scenario).unwrap().replace(
        "bias_random_walk_ug_per_rts = 0.2",
        "bias_random_walk_ug_per_rts = 0.0",
    );
    let toml = dir.join("static_calibration.toml");
    std::fs::write(&toml, text).unwrap();
    let log = dir.join("static.mcap");
    let (code, _, stderr) = run(&[
        "simulate",
        toml.to_str().unwrap(),
        "-o",
        log.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    let truth: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("static.truth.json")).unwrap())
            .unwrap();
    (log, truth)
}

fn truth_from_json(t: &Value) -> TriadErrors {
    let a = &t["accelerometer_frd"];
    assert_eq!(a["axes"], "FRD");
    let e = Matrix3::from_fn(|i, j| num(&a["error_matrix"][i][j]));
    let b = |i: usize| num(&a["bias_mps2"][i]);
    TriadErrors::from_error_matrix(&e, Vector::new(b(0), b(1), b(2)))
}

#[test]
fn a_simulated_mcap_session_is_calibrated_and_the_calibration_applied() {
    let dir = tempfile::tempdir().unwrap();
    let (log, truth_json) = simulate_static_session(dir.path());
    let cal_path = dir.path().join("cal.json");
    let r = json_ok(&[
        "calibrate",
        log.to_str().unwrap(),
        "-o",
        cal_path.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(r["input"]["imu_topic"], "/imu/data");
    assert_eq!(r["input"]["sensor_axes"], "FLU");
    assert!(
        r["place"]["position_source"]
            .as_str()
            .unwrap()
            .contains("/gnss/fix")
    );
    assert_eq!(r["poses"].as_array().unwrap().len(), 14);
    let cal: Value = serde_json::from_str(&std::fs::read_to_string(&cal_path).unwrap()).unwrap();
    let truth = truth_from_json(&truth_json);
    let z = within_three_sigma(&cal, &truth_parameters(&truth, OffDiagonal::Symmetric));
    eprintln!("simulated MCAP: normalised errors {z:.2?}");
    // The same model in the messages' FLU axes: y and z flip sign.
    let flu = &cal["input_axes"];
    assert_eq!(flu["axes"], "FLU");
    assert!((num(&flu["bias_mps2"][1]) + num(&cal["bias_mps2"][1])).abs() < 1e-15);
    assert!((num(&flu["error_matrix"][0][1]) + num(&cal["error_matrix"][0][1])).abs() < 1e-15);

    // apply: every channel copied, the IMU corrected; calibrating the result finds nothing left.
    let corrected = dir.path().join("corrected.mcap");
    let s = json_ok(&[
        "apply",
        cal_path.to_str().unwrap(),
        log.to_str().unwrap(),
        "-o",
        corrected.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(s["imu_corrected"], 97_001);
    assert_eq!(s["imu_uncorrected"], 0);
    let info = json_ok(&["inspect", corrected.to_str().unwrap(), "--format", "json"]);
    let topics: Vec<&str> = info["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["topic"].as_str().unwrap())
        .collect();
    for t in [
        "/imu/data",
        "/gnss/fix",
        "/gnss/velocity",
        "/reference/attitude",
    ] {
        assert!(topics.contains(&t), "{t} copied: {topics:?}");
    }
    let again = json_ok(&["calibrate", corrected.to_str().unwrap(), "--format", "json"]);
    let c = &again["multi_position"]["calibration"];
    for i in 0..3 {
        assert!(num(&c["bias_mps2"][i]).abs() < 1e-7, "{}", c["bias_mps2"]);
        assert!(
            num(&c["scale_error"][i]).abs() < 1e-8,
            "{}",
            c["scale_error"]
        );
    }
    // The output exists now: without --force apply refuses (73) and leaves it alone.
    let before = std::fs::metadata(&corrected).unwrap().len();
    let (line, _) = fails(
        73,
        &[
            "apply",
            cal_path.to_str().unwrap(),
            log.to_str().unwrap(),
            "-o",
            corrected.to_str().unwrap(),
        ],
    );
    assert!(line.contains("exists"), "{line}");
    assert_eq!(std::fs::metadata(&corrected).unwrap().len(), before);
}

#[test]
fn apply_rejects_bad_calibration_files() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("rest.mcap");
    write_mcap(
        &log,
        indexed_options(),
        &[Channel::imu("/imu")],
        &resting_imu(0, 1_000_000_000, 200, 9.81),
    );
    let out = dir.path().join("out.mcap");
    let apply = |cal: &Path| {
        [
            "apply".to_owned(),
            cal.display().to_string(),
            log.display().to_string(),
            "-o".into(),
            out.display().to_string(),
        ]
    };
    let case = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let missing = dir.path().join("missing.json");
    let a = apply(&missing);
    let (line, _) = fails(66, &a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(line.contains("missing.json"), "{line}");
    for (name, text, needle) in [
        ("garbage.json", "{not json", "not a calibration file"),
        (
            "singular.json",
            r#"{"axes": "FRD", "bias_mps2": [0,0,0], "error_matrix": [[-1,0,0],[0,0,0],[0,0,0]]}"#,
            "singular",
        ),
        (
            "flu.json",
            r#"{"axes": "FLU", "bias_mps2": [0,0,0], "error_matrix": [[0,0,0],[0,0,0],[0,0,0]]}"#,
            "FRD",
        ),
    ] {
        let a = apply(&case(name, text));
        let (line, _) = fails(65, &a.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(line.contains(needle) && line.contains(name), "{line}");
        assert!(!out.exists());
    }
    // A minimal hand-written model works: a bias of 0.01 m/s² on FRD z.
    let ok = case(
        "bias.json",
        r#"{"axes": "FRD", "bias_mps2": [0,0,0.01], "error_matrix": [[0,0,0],[0,0,0],[0,0,0]]}"#,
    );
    let a = apply(&ok);
    let (code, _, stderr) = run(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, Some(0), "{stderr}");
    let r = json_ok(&["inspect", out.to_str().unwrap(), "--format", "json"]);
    assert_eq!(r["channels"][0]["messages"], 200);
    assert_eq!(r["imu"]["samples"], 200);
    // The static |f| moved by the bias: level FLU z up reads 9.81, FRD z −9.81, corrected −9.82.
    let f = num(&r["statics"]["intervals"][0]["f_norm_mps2"]);
    assert!((f - 9.82).abs() < 2e-3, "{f}");
}

#[test]
fn help_names_every_unit() {
    let (code, help, _) = run(&["calibrate", "--help"]);
    assert_eq!(code, Some(0));
    for needle in [
        "--position",
        "deg",
        "m/s2",
        "mGal",
        "--pose-merge",
        "arcsec",
        "ppm",
        "exit 65",
        "at least 9",
    ] {
        assert!(help.contains(needle), "calibrate --help lacks {needle:?}");
    }
    let (_, help, _) = run(&["apply", "--help"]);
    assert!(help.contains("(I + E)^-1") && help.contains("--force"));
}
