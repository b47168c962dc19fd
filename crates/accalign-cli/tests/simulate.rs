//! `accalign simulate`: the true specific force against an independent inertial path, static
//! |f| against normal gravity, the frame conventions of the written log, determinism, and the
//! exit codes of bad scenarios.
//!
//! Run with `--nocapture` to see the per-segment-type error table of the inertial check.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::Path;

use accalign_cli::msg::json::{JsonImu, JsonMessage, NavState as JsonNavState};
use accalign_cli::msg::ros::{Imu, QuaternionStamped, RosMessage};
use accalign_cli::msg::sample::{attitude_from_ned_quaternion, attitude_from_ros_quaternion};
use accalign_cli::progress::Progress;
use accalign_cli::simulate::scenario::Scenario;
use accalign_cli::simulate::trajectory::{Trajectory, TruthSample};
use accalign_cli::simulate::writer::{self, Format};
use accalign_cli::simulate::{RunNames, simulate};
use accalign_core::WGS84;
use accalign_core::compensate::Compensator;
use accalign_core::frames::{Body, Flu, Vector, flu_to_frd};
use accalign_core::gravity::{Deflection, gravity_ned, normal_gravity_mps2};
use accalign_core::motion::NavState;
use nalgebra::{Matrix3, Vector3};

// ---------------------------------------------------------------------------------------------
// Scenarios
// ---------------------------------------------------------------------------------------------

/// Every segment type, error- and noise-free, at 40 Hz with 8 RK4 sub-steps.
const ALL_SEGMENTS: &str = r#"
name = "all_segments"
seed = 3
[start]
latitude_deg = 52.3
longitude_deg = 179.95
height_m = 300.0
course_deg = 20.0
[rates]
imu_hz = 40.0
gnss_hz = 10.0
substeps = 8
[[segment]]
type = "static"
duration_s = 20.0
roll_deg = 30.0
pitch_deg = -20.0
yaw_deg = 60.0
slew_s = 12.0
[[segment]]
type = "static"
duration_s = 10.0
roll_deg = 0.0
pitch_deg = 0.0
slew_s = 8.0
[[segment]]
type = "speed_change"
speed_mps = 80.0
duration_s = 40.0
ramp_s = 8.0
[[segment]]
type = "straight"
duration_s = 20.0
[[segment]]
type = "turn"
heading_change_deg = 200.0
bank_deg = 30.0
ramp_s = 6.0
[[segment]]
type = "climb"
height_change_m = 400.0
duration_s = 50.0
ramp_s = 10.0
[[segment]]
type = "swing"
duration_s = 60.0
roll_amplitude_deg = 12.0
roll_period_s = 9.0
pitch_amplitude_deg = 6.0
pitch_period_s = 6.0
heave_amplitude_m = 3.0
heave_period_s = 7.0
ramp_s = 9.0
[[segment]]
type = "turn"
heading_change_deg = -120.0
duration_s = 40.0
coordinated = false
ramp_s = 8.0
[[segment]]
type = "descent"
height_change_m = -250.0
duration_s = 40.0
ramp_s = 8.0
[[segment]]
type = "speed_change"
speed_mps = 0.0
duration_s = 40.0
ramp_s = 8.0
[[segment]]
type = "static"
duration_s = 20.0
"#;

fn scenario(text: &str) -> Scenario {
    Scenario::from_toml(text, "test").unwrap_or_else(|e| panic!("scenario: {e}"))
}

// ---------------------------------------------------------------------------------------------
// The independent path: ECEF position → inertial frame → 8th-order second difference
// ---------------------------------------------------------------------------------------------

/// `C_n^e` (NED → ECEF) at geodetic `(lat, lon)`, written out here (not taken from the core).
fn c_ne(lat: f64, lon: f64) -> Matrix3<f64> {
    let (sp, cp) = lat.sin_cos();
    let (sl, cl) = lon.sin_cos();
    #[rustfmt::skip]
    let m = Matrix3::new(
        -sp * cl, -sl, -cp * cl,
        -sp * sl,  cl, -cp * sl,
         cp,      0.0, -sp,
    );
    m
}

/// `R_z(θ)`: ECEF → the inertial frame that coincided with it at t = 0, `r_i = R_z(Ω t) r_e`.
fn r_z(theta: f64) -> Matrix3<f64> {
    let (s, c) = theta.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

fn omega() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, WGS84.omega_radps)
}

fn ecef(nav: &NavState) -> Vector3<f64> {
    *WGS84.ecef(nav.lat_rad, nav.lon_rad, nav.h_m).as_nalgebra()
}

/// Inertial position (m) of a sample.
fn r_inertial(s: &TruthSample) -> Vector3<f64> {
    r_z(WGS84.omega_radps * s.t_s) * ecef(&s.nav)
}

/// Gravitation in the inertial frame: `G = g + Ω × (Ω × r)` (gravity `g = G − Ω × (Ω × r)`,
/// the centrifugal acceleration `−Ω × (Ω × r)` pointing away from the axis), g^n from the core.
fn gravitation_inertial(s: &TruthSample) -> Vector3<f64> {
    let g_n = *gravity_ned(&WGS84, s.nav.lat_rad, s.nav.h_m, Deflection::default()).as_nalgebra();
    let r = ecef(&s.nav);
    let w = omega();
    let g_e = c_ne(s.nav.lat_rad, s.nav.lon_rad) * g_n + w.cross(&w.cross(&r));
    r_z(WGS84.omega_radps * s.t_s) * g_e
}

/// The simulator's specific force rotated into the inertial frame: `R_z C_n^e C_b^n f^b`.
fn f_sim_inertial(s: &TruthSample) -> Vector3<f64> {
    let f_n = s.c_bn * s.specific_force_mps2;
    r_z(WGS84.omega_radps * s.t_s) * c_ne(s.nav.lat_rad, s.nav.lon_rad) * f_n.as_nalgebra()
}

/// Central second difference of order 8 (9 points, spacing `h`).
const D2_STENCIL: [f64; 9] = [
    -1.0 / 560.0,
    8.0 / 315.0,
    -1.0 / 5.0,
    8.0 / 5.0,
    -205.0 / 72.0,
    8.0 / 5.0,
    -1.0 / 5.0,
    8.0 / 315.0,
    -1.0 / 560.0,
];

#[test]
fn specific_force_matches_double_differentiated_inertial_position() {
    let sc = scenario(ALL_SEGMENTS);
    let traj = Trajectory::new(&sc).unwrap_or_else(|e| panic!("{e}"));
    let rate = sc.rates.imu_hz;
    let mut prop = traj.propagator(rate, sc.rates.substeps);
    let n = traj.sample_count(rate);
    let samples: Vec<TruthSample> = (0..n)
        .map(|k| prop.sample(k).unwrap_or_else(|e| panic!("{e}")))
        .collect();
    let r: Vec<Vector3<f64>> = samples.iter().map(r_inertial).collect();
    // Stencil spacing 0.25 s: rounding of the ECEF coordinates (~1e-9 m) costs ≈ 2e-7 m/s².
    let m = 10usize;
    let h = m as f64 / rate;
    let joins = traj.joins_s();
    let spans = traj.segments();
    let mut worst: BTreeMap<&str, (f64, usize)> = BTreeMap::new();
    for k in 4 * m..samples.len() - 4 * m {
        let s = &samples[k];
        let (lo, hi) = (s.t_s - 4.0 * h - 1e-6, s.t_s + 4.0 * h + 1e-6);
        if joins.iter().any(|&t| t > lo && t < hi) {
            continue; // the stencil straddles a C² join: not smooth there
        }
        let acc: Vector3<f64> = D2_STENCIL
            .iter()
            .enumerate()
            .map(|(i, c)| r[k + i * m - 4 * m] * *c)
            .sum::<Vector3<f64>>()
            / (h * h);
        let f_fd = acc - gravitation_inertial(s);
        let err = (f_fd - f_sim_inertial(s)).norm();
        let kind = spans
            .iter()
            .find(|p| s.t_s >= p.start_s && s.t_s < p.end_s)
            .map_or("end", |p| p.kind);
        let e = worst.entry(kind).or_insert((0.0, 0));
        e.0 = e.0.max(err);
        e.1 += 1;
    }
    println!("max |f_sim − (r̈_i − G)| per segment type (m/s²), 8th-order stencil, h = {h} s:");
    for (kind, (err, count)) in &worst {
        println!("  {kind:<13} {err:.3e}  ({count} samples)");
    }
    for kind in [
        "static",
        "speed_change",
        "straight",
        "turn",
        "climb",
        "swing",
        "descent",
    ] {
        let (err, count) = worst.get(kind).copied().unwrap_or((f64::NAN, 0));
        assert!(count > 20, "{kind}: only {count} samples checked");
        assert!(err < 1e-6, "{kind}: max error {err:e} m/s²");
    }
}

#[test]
fn turns_bank_and_flat_turns_stay_level() {
    // Coordinated: the body's lateral specific force is tiny (only Earth-rate terms and the
    // bank law's use of a constant g); flat turn: the body stays level.
    let sc = scenario(ALL_SEGMENTS);
    let traj = Trajectory::new(&sc).unwrap_or_else(|e| panic!("{e}"));
    let mut prop = traj.propagator(sc.rates.imu_hz, sc.rates.substeps);
    let spans = traj.segments();
    let turns: Vec<_> = spans.iter().filter(|s| s.kind == "turn").collect();
    let mid = |i: usize| 0.5 * (turns[i].start_s + turns[i].end_s);
    let at = |prop: &mut accalign_cli::simulate::trajectory::Propagator<'_>, t: f64| {
        prop.sample((t * sc.rates.imu_hz).round() as u64)
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let coordinated = at(&mut prop, mid(0));
    assert!((coordinated.vehicle_euler_rad[0].to_degrees() - 30.0).abs() < 1e-6);
    // What remains is the horizontal Coriolis and transport-rate part, ≈ 2 Ω V sin φ ≈ 9e-3.
    assert!(
        coordinated.specific_force_mps2.y().abs() < 1.5e-2,
        "{:?}",
        coordinated.specific_force_mps2
    );
    let flat = at(&mut prop, mid(1));
    assert_eq!(flat.vehicle_euler_rad[0], 0.0);
    assert!(
        flat.specific_force_mps2.y().abs() > 0.5,
        "centripetal force is lateral in a flat turn"
    );
}

// ---------------------------------------------------------------------------------------------
// Through the file
// ---------------------------------------------------------------------------------------------

/// Simulates into memory and returns the MCAP bytes.
fn simulate_bytes(text: &str, format: Format) -> Vec<u8> {
    let sc = scenario(text);
    let traj = Trajectory::new(&sc).unwrap_or_else(|e| panic!("{e}"));
    let names = RunNames {
        scenario_file: "t.toml",
        scenario_text: text,
        mcap_file: "t.mcap",
        truth_file: "t.truth.json",
    };
    let progress = Progress::new(false, None, "test");
    let (out, _) = simulate(
        &sc,
        &traj,
        format,
        &names,
        Cursor::new(Vec::new()),
        &progress,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    out.into_inner()
}

/// `(topic, log_time, data)` of every message.
fn messages(bytes: &[u8]) -> Vec<(String, u64, Vec<u8>)> {
    mcap::MessageStream::new(bytes)
        .unwrap_or_else(|e| panic!("{e}"))
        .map(|m| {
            let m = m.unwrap_or_else(|e| panic!("{e}"));
            (m.channel.topic.clone(), m.log_time, m.data.into_owned())
        })
        .collect()
}

const STATIC_POSES: &str = r#"
seed = 5
[start]
latitude_deg = -33.9
longitude_deg = 18.4
height_m = 1200.0
[rates]
imu_hz = 50.0
gnss_hz = 5.0
[[segment]]
type = "static"
duration_s = 5.0
[[segment]]
type = "static"
duration_s = 10.0
roll_deg = 180.0
slew_s = 5.0
[[segment]]
type = "static"
duration_s = 10.0
pitch_deg = 90.0
yaw_deg = 135.0
slew_s = 5.0
[[segment]]
type = "static"
duration_s = 10.0
roll_deg = -135.0
pitch_deg = -35.26
yaw_deg = -80.0
slew_s = 5.0
"#;

#[test]
fn static_log_reads_normal_gravity_and_its_attitude_turns_it_vertical() {
    let bytes = simulate_bytes(STATIC_POSES, Format::Ros2);
    let (lat, h) = ((-33.9f64).to_radians(), 1200.0);
    let gamma = normal_gravity_mps2(&WGS84, lat, h);
    let msgs = messages(&bytes);
    let imus: Vec<Imu> = msgs
        .iter()
        .filter(|m| m.0 == writer::IMU_TOPIC)
        .map(|m| Imu::decode(&m.2).unwrap_or_else(|e| panic!("{e}")))
        .collect();
    let atts: Vec<QuaternionStamped> = msgs
        .iter()
        .filter(|m| m.0 == writer::ATTITUDE_TOPIC)
        .map(|m| QuaternionStamped::decode(&m.2).unwrap_or_else(|e| panic!("{e}")))
        .collect();
    assert_eq!(imus.len(), 1751);
    assert_eq!(atts.len(), imus.len());
    let mut worst_norm = 0.0f64;
    let mut worst_dir = 0.0f64;
    let mut up_axes = std::collections::BTreeSet::new();
    for (imu, att) in imus.iter().zip(&atts) {
        assert_eq!(
            imu.orientation_covariance[0], -1.0,
            "orientation is left unset"
        );
        assert_eq!(imu.header.stamp, att.header.stamp);
        let f_flu: Vector<Flu> = imu.linear_acceleration.to_core();
        worst_norm = worst_norm.max((f_flu.norm() - gamma).abs());
        // Through the reader's ROS boundary: C_b^n from the body-FLU-in-ENU quaternion.
        let c_bn =
            attitude_from_ros_quaternion(&att.quaternion).unwrap_or_else(|e| panic!("{e:?}"));
        let f_n = c_bn * (flu_to_frd() * f_flu);
        worst_dir = worst_dir.max((f_n - Vector::new(0.0, 0.0, -gamma)).norm());
        let a = f_flu.to_array();
        if let Some(i) = (0..3).find(|&i| a[i].abs() > 0.99 * gamma) {
            up_axes.insert((i, a[i] > 0.0));
        }
    }
    println!(
        "static: max ||f| − γ| = {worst_norm:.2e} m/s², max |C_b^n f − (0, 0, −γ)| = {worst_dir:.2e} m/s²"
    );
    assert!(worst_norm < 1e-9, "{worst_norm:e}");
    assert!(worst_dir < 1e-9, "{worst_dir:e}");
    // Level (FLU z up reads +g), upside down (z down), nose up (x up).
    assert!(
        up_axes.contains(&(2, true))
            && up_axes.contains(&(2, false))
            && up_axes.contains(&(0, true)),
        "{up_axes:?}"
    );
}

#[test]
fn json_log_is_consistent_with_the_core() {
    // The JSON NavState carries dv^n/dt and q_nb: recompute C_n^b (D^n − g^n) from the file
    // and compare with the IMU message at the same stamp (no errors, no noise).
    let bytes = simulate_bytes(ALL_SEGMENTS, Format::Json);
    let msgs = messages(&bytes);
    let mut imu_at = BTreeMap::new();
    for (topic, t, data) in &msgs {
        if topic == writer::IMU_TOPIC {
            let m = JsonImu::decode(data).unwrap_or_else(|e| panic!("{e}"));
            imu_at.insert(*t, m);
        }
    }
    let comp = Compensator::default();
    let mut worst = 0.0f64;
    let mut count = 0;
    for (topic, t, data) in &msgs {
        if topic != writer::NAV_TOPIC {
            continue;
        }
        let nav = JsonNavState::decode(data).unwrap_or_else(|e| panic!("{e}"));
        let (v, a) = (
            nav.velocity_ned.unwrap_or_default(),
            nav.acceleration_ned.unwrap_or_default(),
        );
        let state = NavState {
            lat_rad: nav.latitude.to_radians(),
            lon_rad: nav.longitude.to_radians(),
            h_m: nav.height,
            v_ned_mps: Vector::new(v.north, v.east, v.down),
            a_ned_mps2: Vector::new(a.north, a.east, a.down),
        };
        let q = nav.attitude.unwrap_or_default();
        let c_bn = attitude_from_ned_quaternion(&q).unwrap_or_else(|e| panic!("{e:?}"));
        let expected: Vector<Body> = comp.expected_reading(&c_bn, &state);
        let imu = &imu_at[t];
        let got = flu_to_frd() * imu.linear_acceleration.unwrap().to_core::<Flu>();
        worst = worst.max((got - expected).norm());
        count += 1;
    }
    println!("json: {count} epochs, max |f_imu − C_n^b (D − g)| = {worst:.2e} m/s²");
    assert!(count > 1000);
    // Degrees in the JSON position round-trip to ~1e-15 rad: far below 1e-9 m/s².
    assert!(worst < 1e-9, "{worst:e}");
}

// ---------------------------------------------------------------------------------------------
// The command
// ---------------------------------------------------------------------------------------------

fn accalign() -> assert_cmd::Command {
    let mut cmd =
        assert_cmd::Command::cargo_bin("accalign").unwrap_or_else(|e| panic!("binary: {e}"));
    cmd.arg("--no-progress");
    cmd
}

fn scenarios_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/scenarios")
}

/// A short noisy scenario (the survey line's sensor, two segments).
fn noisy() -> String {
    let text = std::fs::read_to_string(scenarios_dir().join("survey_line.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let head = text
        .split("[[segment]]")
        .next()
        .unwrap_or_default()
        .to_owned();
    head + "[[segment]]\ntype = \"straight\"\nduration_s = 5.0\n[[segment]]\ntype = \"turn\"\nheading_change_deg = 30\nbank_deg = 20\n"
}

fn run_ok(args: &[&str]) {
    let out = accalign()
        .arg("simulate")
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn same_seed_gives_identical_bytes_and_another_seed_differs() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let scen = dir.path().join("noisy.toml");
    std::fs::write(&scen, noisy()).unwrap_or_else(|e| panic!("{e}"));
    for sub in ["a", "b", "c"] {
        std::fs::create_dir(dir.path().join(sub)).unwrap_or_else(|e| panic!("{e}"));
    }
    let path = |sub: &str, f: &str| dir.path().join(sub).join(f).to_string_lossy().into_owned();
    let s = scen.to_string_lossy().into_owned();
    run_ok(&[&s, "-o", &path("a", "log.mcap")]);
    run_ok(&[&s, "-o", &path("b", "log.mcap")]);
    run_ok(&[&s, "-o", &path("c", "log.mcap"), "--seed", "99"]);
    let read = |sub: &str, f: &str| std::fs::read(path(sub, f)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        read("a", "log.mcap"),
        read("b", "log.mcap"),
        "same seed, same MCAP bytes"
    );
    assert_eq!(
        read("a", "log.truth.json"),
        read("b", "log.truth.json"),
        "same seed, same truth"
    );
    assert_ne!(
        read("a", "log.mcap"),
        read("c", "log.mcap"),
        "another seed, another log"
    );
    // The truth JSON parses and states the seed used.
    let truth: serde_json::Value =
        serde_json::from_slice(&read("c", "log.truth.json")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(truth["seed"], 99);
    assert_eq!(truth["accelerometer"]["axes"], "FLU");
    // No temporary file is left behind.
    let left: Vec<_> = std::fs::read_dir(dir.path().join("a"))
        .into_iter()
        .flatten()
        .flatten()
        .collect();
    assert_eq!(left.len(), 2, "{left:?}");
}

/// Runs `accalign simulate ARGS…`, checks the exit code and one `error:` line; returns it.
fn fails_with(code: i32, args: &[&str]) -> String {
    let out = accalign()
        .arg("simulate")
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{e}"));
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line on stderr: {stderr:?}");
    assert!(
        lines[0].starts_with("error: ") && !stderr.contains("panicked"),
        "{stderr}"
    );
    lines[0].to_owned()
}

#[test]
fn bad_scenarios_exit_65_with_one_error_line() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let good = noisy();
    let cases: [(&str, String, &str); 9] = [
        (
            "syntax",
            good.replace("seed = 20240611", "seed = = 1"),
            "line",
        ),
        (
            "unknown_key",
            good.replace("imu_hz = 100.0", "imu_hz = 100.0\nimu_rate = 3"),
            "imu_rate",
        ),
        (
            "wrong_type",
            good.replace("imu_hz = 100.0", "imu_hz = \"fast\""),
            "imu_hz = \"fast\"",
        ),
        ("missing_seed", good.replace("seed = 20240611", ""), "seed"),
        (
            "negative_duration",
            good.replace("duration_s = 5.0", "duration_s = -5.0"),
            "duration_s",
        ),
        (
            "gnss_rate",
            good.replace("gnss_hz = 10.0", "gnss_hz = 30.0"),
            "rates.gnss_hz",
        ),
        (
            "latitude",
            good.replace("latitude_deg = 46.8", "latitude_deg = 95"),
            "latitude_deg",
        ),
        (
            "static_while_moving",
            good + "[[segment]]\ntype = \"static\"\nduration_s = 3\n",
            "stopped",
        ),
        (
            "unknown_segment",
            noisy() + "[[segment]]\ntype = \"loop\"\nduration_s = 3\n",
            "loop",
        ),
    ];
    for (name, text, needle) in &cases {
        let path = dir.path().join(format!("{name}.toml"));
        std::fs::write(&path, text).unwrap_or_else(|e| panic!("{e}"));
        let out = dir.path().join(format!("{name}.mcap"));
        let line = fails_with(65, &[&path.to_string_lossy(), "-o", &out.to_string_lossy()]);
        assert!(
            line.contains(&format!("{name}.toml")) && line.contains(needle),
            "{name}: {line}"
        );
        assert!(!out.exists(), "{name}: no output on failure");
        println!("{name}: {line}");
    }
}

#[test]
fn io_and_usage_errors_have_their_codes() {
    let dir = tempfile::tempdir().unwrap_or_else(|e| panic!("{e}"));
    let scen = dir.path().join("s.toml");
    std::fs::write(&scen, noisy()).unwrap_or_else(|e| panic!("{e}"));
    let s = scen.to_string_lossy().into_owned();
    let out = dir.path().join("x.mcap").to_string_lossy().into_owned();
    let line = fails_with(66, &["/nonexistent/s.toml", "-o", &out]);
    assert!(line.contains("/nonexistent/s.toml"), "{line}");
    fails_with(2, &[&s]); // no -o
    fails_with(2, &[&s, "-o", &out, "--format", "bag"]);
    fails_with(73, &[&s, "-o", "/nonexistent/dir/x.mcap"]);
    run_ok(&[&s, "-o", &out]);
    let line = fails_with(73, &[&s, "-o", &out]);
    assert!(line.contains("--force"), "{line}");
    run_ok(&[&s, "-o", &out, "--force"]);
}

#[test]
fn shipped_scenarios_are_valid() {
    for name in [
        "survey_line",
        "ship_swell",
        "car_sideways_imu",
        "static_calibration",
    ] {
        let path = scenarios_dir().join(format!("{name}.toml"));
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let sc = Scenario::from_toml(&text, name).unwrap_or_else(|e| panic!("{name}: {e}"));
        let traj = Trajectory::new(&sc).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(traj.duration_s() > 60.0, "{name}");
        if name == "static_calibration" {
            let poses = traj
                .segments()
                .iter()
                .filter(|s| s.kind == "static")
                .count();
            assert!(poses >= 12, "{name}: {poses} poses");
        }
    }
}
