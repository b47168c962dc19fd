//! `accalign gravity` against simulated surveys with known truth (theory §15): the recovered
//! disturbance against the true field filtered by the same filter, the lag, the drift, the
//! crossovers, the predicted 1-sigma's coverage over 20 seeds, and bad inputs.
#![allow(clippy::unwrap_used)]

mod common;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use accalign_cli::gravity::filter::Filter;
use accalign_cli::gravity::ties::TieSpec;
use accalign_cli::gravity::{self, Gravity, GravityOptions, LagSource, crossover};
use accalign_cli::replay::ReplayOptions;
use accalign_cli::simulate::field::GravityField;
use accalign_cli::simulate::scenario::Scenario;
use accalign_cli::simulate::writer::Format;
use accalign_cli::simulate::{self, Files, Source};
use accalign_core::gravity::MPS2_TO_MGAL;
use serde_json::Value;

use common::{accalign, scenario};

/// A simulated log, its truth and its scenario.
struct Survey {
    _dir: tempfile::TempDir,
    log: PathBuf,
    truth: Value,
    scenario: Scenario,
}

fn fly(text: &str, name: &str) -> Survey {
    fly_as(text, name, Format::Ros2)
}

fn fly_as(text: &str, name: &str, format: Format) -> Survey {
    let dir = tempfile::tempdir().unwrap();
    let source = Source::from_text(text.to_owned(), name, Path::new(name)).unwrap();
    let log = dir.path().join(format!("{name}.mcap"));
    let files = Files {
        log: log.clone(),
        truth: simulate::default_truth_path(&log),
        force: true,
    };
    let truth = simulate::run(&source, format, Some(&files), false, &mut ()).unwrap();
    Survey {
        _dir: dir,
        log,
        truth: serde_json::to_value(truth).unwrap(),
        scenario: source.scenario,
    }
}

fn survey() -> &'static Survey {
    static SURVEY: OnceLock<Survey> = OnceLock::new();
    SURVEY.get_or_init(|| {
        let text = std::fs::read_to_string(scenario("gravity_survey.toml")).unwrap();
        fly(&text, "gravity_survey")
    })
}

/// The truth's rest intervals as ties (trimmed by 5 s), with their true gravity.
fn true_ties(truth: &Value) -> Vec<TieSpec> {
    truth["gravity"]["rest"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| TieSpec {
            log: None,
            start_s: r["start_s"].as_f64().unwrap() + 5.0,
            end_s: r["end_s"].as_f64().unwrap() - 5.0,
            gravity_mgal: r["gravity_mgal"].as_f64(),
        })
        .collect()
}

fn options(log: &Path, truth: &Value, filter: Filter) -> GravityOptions {
    let mut r = ReplayOptions::new(log.to_owned());
    r.progress = false;
    GravityOptions {
        filter,
        ties: true_ties(truth),
        ..GravityOptions::new(r)
    }
}

/// The true disturbance at the profile's epochs (mGal), filtered by the profile's filter.
fn filtered_truth(g: &Gravity, field: &GravityField) -> Vec<f64> {
    let p = &g.profile;
    let raw: Vec<f64> = (0..p.t_s.len())
        .map(|i| {
            field.disturbance_mps2(
                p.lat_deg[i].to_radians(),
                p.lon_deg[i].to_radians(),
                p.h_m[i],
            ) * MPS2_TO_MGAL
        })
        .collect();
    g.filter.apply(&raw, g.rate_hz)
}

/// Errors of the interior epochs (mGal) and their predicted 1-sigma.
fn errors(g: &Gravity, field: &GravityField) -> Vec<(f64, f64)> {
    let truth = filtered_truth(g, field);
    let p = &g.profile;
    (0..p.t_s.len())
        .filter(|&i| !p.edge[i])
        .map(|i| (p.disturbance_mgal[i] - truth[i], p.sigma_mgal[i]))
        .collect()
}

fn rms(e: &[(f64, f64)]) -> f64 {
    (e.iter().map(|(x, _)| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

fn check_recovery(filter: Filter, min_epochs: usize) -> Gravity {
    let s = survey();
    let g = gravity::run(&options(&s.log, &s.truth, filter)).unwrap();
    let field = s.scenario.gravity_field.as_ref().unwrap();
    let e = errors(&g, field);
    let max = e.iter().fold(0.0f64, |m, (x, _)| m.max(x.abs()));
    assert!(e.len() > min_epochs, "{} interior epochs", e.len());
    eprintln!(
        "{filter}: {} interior epochs, RMS error {:.3} mGal, max {max:.3} mGal",
        e.len(),
        rms(&e)
    );
    assert!(rms(&e) <= 0.5, "{filter}: RMS error {} mGal", rms(&e));
    assert!(max <= 2.0, "{filter}: max error {max} mGal");
    g
}

#[test]
fn survey_disturbance_lag_and_drift_match_the_truth() {
    let g = check_recovery("gaussian:60s".parse().unwrap(), 3000);
    let gm = &survey().truth["gravity"]["gravimeter"];
    let LagSource::Estimated(lag) = g.lag else {
        panic!("lag not estimated: {:?}", g.lag)
    };
    let true_lag = gm["lag_s"].as_f64().unwrap();
    assert!((lag.lag_s - true_lag).abs() < 0.010, "{lag:?}");
    assert!(lag.sigma_s < 0.01, "{lag:?}");
    let true_drift = gm["drift_mps2_per_s"].as_f64().unwrap() * MPS2_TO_MGAL * 3600.0;
    assert!(
        (g.drift.drift_mgal_per_h - true_drift).abs() < 0.1,
        "drift {} against {true_drift}",
        g.drift.drift_mgal_per_h
    );
    // The noise estimated from the log's own series: the gravimeter's 2 mGal per reading and
    // the GNSS velocity's 0.01 m/s per epoch.
    let n = g.noise;
    assert!(
        (n.measurement_sigma_mps2 * MPS2_TO_MGAL / 2.0 - 1.0).abs() < 0.05,
        "{n:?}"
    );
    for s in n.velocity_sigma_mps {
        assert!((s / 0.01 - 1.0).abs() < 0.05, "{n:?}");
    }
}

#[test]
fn survey_recovers_with_a_butterworth_filter_too() {
    check_recovery("butterworth:4:0.004Hz".parse().unwrap(), 2000);
}

#[test]
fn survey_crossovers_after_adjustment_are_within_one_mgal() {
    let s = survey();
    let g = gravity::run(&options(&s.log, &s.truth, Filter::default())).unwrap();
    let lines = crossover::lines(&g.profile, 0, "survey");
    let net = crossover::network(&[&g.profile], lines);
    // Six lines crossed by two tie lines.
    assert_eq!(net.crossings.len(), 12, "{net:#?}");
    assert!(net.rms_adjusted_mgal <= 1.0, "{}", net.rms_adjusted_mgal);
    assert!(net.rms_adjusted_mgal < net.rms_mgal);
}

/// A short survey line for the Monte-Carlo runs: rest, take-off, 15 minutes in turbulence,
/// landing, rest; a 20 Hz IMU.
fn short_line(seed: u64, velocity_sigma_mps: f64) -> String {
    let text = std::fs::read_to_string(scenario("gravity_survey.toml")).unwrap();
    let head = text.split("[[segment]]").next().unwrap();
    let head = head
        .replace("seed = 20261217", &format!("seed = {seed}"))
        .replace("imu_hz = 100.0", "imu_hz = 20.0")
        .replace("attitude_hz = 25.0", "attitude_hz = 10.0")
        .replace(
            "velocity_sigma_mps = 0.01",
            &format!("velocity_sigma_mps = {velocity_sigma_mps}"),
        );
    let line = "[[segment]]\ntype = \"swing\"\nduration_s = 900.0\nroll_amplitude_deg = 1.0\nroll_period_s = 7.0\npitch_amplitude_deg = 0.5\npitch_period_s = 11.0\nheave_amplitude_m = 1.0\nheave_period_s = 15.0\n";
    format!(
        "{head}[[segment]]\ntype = \"static\"\nduration_s = 200.0\n[[segment]]\ntype = \"speed_change\"\nspeed_mps = 70.0\nduration_s = 40.0\n[[segment]]\ntype = \"climb\"\nheight_change_m = 1000.0\nduration_s = 200.0\n{line}[[segment]]\ntype = \"descent\"\nheight_change_m = -1000.0\nduration_s = 200.0\n[[segment]]\ntype = \"speed_change\"\nspeed_mps = 0.0\nduration_s = 40.0\n[[segment]]\ntype = \"static\"\nduration_s = 200.0\n"
    )
}

/// Over 20 seeds: the share of interior epochs whose error is within the predicted 1-sigma,
/// and the RMS of error and prediction (mGal). Two threads, ten seeds each.
fn coverage(velocity_sigma_mps: f64) -> (f64, f64, f64) {
    let run = |seeds: std::ops::Range<u64>| {
        let mut out = Vec::new();
        for seed in seeds {
            let s = fly(&short_line(1000 + seed, velocity_sigma_mps), "short_line");
            let g = gravity::run(&options(&s.log, &s.truth, Filter::default())).unwrap();
            out.extend(errors(&g, s.scenario.gravity_field.as_ref().unwrap()));
        }
        out
    };
    let all: Vec<(f64, f64)> = std::thread::scope(|sc| {
        let a = sc.spawn(|| run(0..10));
        let b = run(10..20);
        let mut a = a.join().unwrap();
        a.extend(b);
        a
    });
    let inside = all.iter().filter(|(e, s)| e.abs() <= *s).count() as f64 / all.len() as f64;
    let sigma = (all.iter().map(|(_, s)| s * s).sum::<f64>() / all.len() as f64).sqrt();
    (inside, rms(&all), sigma)
}

#[test]
fn predicted_sigma_covers_two_thirds_of_the_errors_and_follows_noisier_gnss() {
    let (inside, err, sigma) = coverage(0.01);
    assert!(
        (0.58..=0.78).contains(&inside),
        "coverage {inside}, RMS error {err}, sigma {sigma}"
    );
    // GNSS velocity noise ×10: the real error grows, the prediction with it.
    let (inside10, err10, sigma10) = coverage(0.1);
    eprintln!(
        "coverage {inside:.3} / {inside10:.3}, RMS error {err:.3} / {err10:.3} mGal, predicted {sigma:.3} / {sigma10:.3} mGal"
    );
    assert!(
        (0.58..=0.78).contains(&inside10),
        "coverage {inside10}, RMS error {err10}, sigma {sigma10}"
    );
    assert!(err10 > 3.0 * err, "{err10} {err}");
    assert!((sigma10 / err10 - 1.0).abs() < 0.2, "{sigma10} {err10}");
}

#[test]
fn a_json_log_with_its_gravimeter_in_mps2_gives_the_profile_too() {
    // accalign.Imu + accalign.NavState + accalign.Gravimeter, the readings in m/s².
    let text = short_line(11, 0.01).replace("units = \"mgal\"", "units = \"mps2\"");
    let s = fly_as(&text, "json_line", Format::Json);
    let mut o = options(&s.log, &s.truth, Filter::default());
    o.gravimeter_units = accalign_cli::simulate::field::GravimeterUnits::Mps2;
    let g = gravity::run(&o).unwrap();
    let e = errors(&g, s.scenario.gravity_field.as_ref().unwrap());
    assert!(
        e.len() > 600 && rms(&e) < 0.5,
        "{} epochs, RMS {}",
        e.len(),
        rms(&e)
    );
    assert!(
        matches!(g.lag, LagSource::Estimated(l) if (l.lag_s - 0.35).abs() < 0.01),
        "{:?}",
        g.lag
    );
    // Read as mGal, the same readings are 1e5 times too small: refused, naming the units.
    o.gravimeter_units = accalign_cli::simulate::field::GravimeterUnits::Mgal;
    let e = gravity::run(&o).unwrap_err();
    assert_eq!(e.exit_code(), 65);
    assert!(
        e.message().contains("check --gravimeter-units"),
        "{}",
        e.message()
    );
}

#[test]
fn without_ties_the_intervals_at_rest_are_found_and_taken_at_normal_gravity() {
    let s = survey();
    let mut o = options(&s.log, &s.truth, Filter::default());
    o.ties.clear();
    let g = gravity::run(&o).unwrap();
    let found: Vec<(f64, f64, &str)> = g
        .drift
        .ties
        .iter()
        .map(|t| (t.start_s, t.end_s, t.source))
        .collect();
    assert_eq!(found.len(), 2, "{found:?}");
    for ((a, b, source), truth) in found.iter().zip(true_ties(&s.truth)) {
        assert_eq!(*source, "normal gravity");
        // The replay's speed is smoothed over ±1 s: the edges of rest move by up to 2 s.
        assert!(
            (a - truth.start_s).abs() < 2.5 && (b - truth.end_s).abs() < 2.5,
            "{found:?}"
        );
    }
    assert!(
        g.warnings
            .iter()
            .any(|w| w.contains("taken at normal gravity")),
        "{:?}",
        g.warnings
    );
}

#[test]
fn the_binary_writes_the_profile_the_summary_and_the_mcap() {
    let s = survey();
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("p.csv");
    let json = dir.path().join("p.json");
    let mcap = dir.path().join("p.mcap");
    let ties: Vec<String> = true_ties(&s.truth)
        .iter()
        .map(|t| {
            format!(
                "--tie={},{},{}",
                t.start_s,
                t.end_s,
                t.gravity_mgal.unwrap()
            )
        })
        .collect();
    accalign()
        .arg("gravity")
        .arg(&s.log)
        .args([
            "-o",
            csv.to_str().unwrap(),
            "--summary",
            json.to_str().unwrap(),
        ])
        .args(["--mcap", mcap.to_str().unwrap()])
        .args(&ties)
        .assert()
        .success();
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("# accalign gravity"));
    assert!(text.contains("# filter: gaussian, sigma 60 s, kernel cut at +-6 sigma (+-360 s)"));
    let header = text.lines().find(|l| !l.starts_with('#')).unwrap();
    assert_eq!(
        header.split(',').collect::<Vec<_>>(),
        gravity::output::COLUMNS
    );
    let summary: Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(summary["filter"]["sigma_s"], 60.0);
    assert_eq!(summary["drift"]["ties"].as_array().unwrap().len(), 2);
    let data = std::fs::read(&mcap).unwrap();
    let count = mcap::MessageStream::new(&data)
        .unwrap()
        .filter(|m| m.as_ref().unwrap().channel.topic == "/accalign/gravity")
        .count();
    assert_eq!(count as u64, summary["epochs"].as_u64().unwrap());
}

fn gravity_cmd(log: &Path) -> assert_cmd::Command {
    let mut c = accalign();
    c.arg("gravity").arg(log);
    c
}

#[test]
fn bad_inputs_get_one_line_and_their_exit_code() {
    let s = survey();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.csv");
    let o = ["-o", out.to_str().unwrap(), "--force"];
    // No gravimeter and no attitude: no vertical channel.
    let sample = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/survey_line.mcap");
    let a = gravity_cmd(&sample)
        .args(o)
        .args(["--attitude-topic", "none"])
        .assert()
        .code(3);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(err.contains("no vertical channel"), "{err}");
    // A gravimeter topic that is not in the log.
    gravity_cmd(&s.log)
        .args(o)
        .args(["--gravimeter-topic", "/nope"])
        .assert()
        .code(3);
    // A filter longer than the log.
    let a = gravity_cmd(&s.log)
        .args(o)
        .args(["--filter", "gaussian:2000s"])
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(err.contains("longer than the data"), "{err}");
    // Ties that disagree: the second station 100 mGal off makes a drift of ~ −95 mGal/h.
    let ties = true_ties(&s.truth);
    let tie = |t: &TieSpec, dg: f64| {
        format!(
            "--tie={},{},{}",
            t.start_s,
            t.end_s,
            t.gravity_mgal.unwrap() + dg
        )
    };
    let a = gravity_cmd(&s.log)
        .args(o)
        .arg(tie(&ties[0], 0.0))
        .arg(tie(&ties[1], 100.0))
        .assert()
        .code(65);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(
        err.contains("the ties disagree") && err.lines().count() == 1,
        "{err}"
    );
    // A tie for a log that is not in the run.
    let a = gravity_cmd(&s.log)
        .args(o)
        .arg(format!(
            "--tie=other.mcap={},{},{}",
            ties[0].start_s, ties[0].end_s, 980000.0
        ))
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(
        err.contains("no log of this run is named other.mcap"),
        "{err}"
    );
    // A 15-minute line does not cross itself.
    let straight = fly(&short_line(7, 0.01), "one_line");
    let a = accalign()
        .args(["gravity", "--crossovers"])
        .arg(&straight.log)
        .assert()
        .code(65);
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(err.contains("do not cross"), "{err}");
    assert!(!out.exists());
}
