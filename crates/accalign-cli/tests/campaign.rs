//! `accalign replay` on many logs (theory §14, conventions §5.9): a simulated campaign of one
//! installation with per-log biases and two logs whose IMU sits 0.5° further rotated, the
//! fusion and its consistency test, reproducibility across --jobs, and the bad inputs of a
//! campaign.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use std::path::{Path, PathBuf};

use accalign_cli::simulate::writer::Format;
use accalign_cli::simulate::{self, Files, Source};
use common::accalign;
use serde_json::Value;

/// The installation's misalignment (FRD, °) and the odd logs' extra rotation about z.
const MISALIGNMENT_DEG: [f64; 3] = [0.20, -0.15, 0.05];
const ODD_EXTRA_DEG: f64 = 0.5;

/// A short flight of log `k`: its own course, swings, turn and bias; the shared misalignment
/// (plus `extra_z_deg` about z).
fn flight(k: u64, seed: u64, extra_z_deg: f64) -> String {
    let f = |a: u64, m: u64| ((k * a + seed * 7) % m) as f64;
    let mis = [
        MISALIGNMENT_DEG[0],
        MISALIGNMENT_DEG[1],
        MISALIGNMENT_DEG[2] + extra_z_deg,
    ];
    format!(
        r#"
name = "line{k}"
seed = {seed_k}
start_time_unix_s = 1700000000
[start]
latitude_deg = {lat}
longitude_deg = 8.2
height_m = 1500.0
speed_mps = 70.0
course_deg = {course}
[rates]
imu_hz = 100.0
gnss_hz = 10.0
attitude_hz = 25.0
substeps = 2
[accelerometer]
bias_mg = [{bx}, {by}, {bz}]
misalignment_deg = [{m0}, {m1}, {m2}]
noise_density_ug_per_rthz = 50.0
[gyroscope]
bias_deg_per_h = [0.01, -0.02, 0.015]
noise_deg_per_rth = 0.003
[gnss]
horizontal_sigma_m = 0.05
vertical_sigma_m = 0.10
velocity_sigma_mps = 0.01
[[segment]]
type = "straight"
duration_s = 5.0
[[segment]]
type = "swing"
duration_s = {swing}
roll_amplitude_deg = {roll}
roll_period_s = 10.0
pitch_amplitude_deg = {pitch}
pitch_period_s = 8.0
ramp_s = 3.0
[[segment]]
type = "turn"
heading_change_deg = {turn}
bank_deg = 25.0
ramp_s = 3.0
[[segment]]
type = "straight"
duration_s = 5.0
"#,
        seed_k = seed * 1000 + k,
        lat = 45.0 + f(3, 5),
        course = f(37, 360),
        bx = f(5, 7) - 3.0,
        by = f(3, 5) - 2.0,
        bz = f(7, 9) - 4.0,
        m0 = mis[0],
        m1 = mis[1],
        m2 = mis[2],
        swing = 20.0 + f(11, 20),
        roll = 10.0 + f(13, 10),
        pitch = 5.0 + f(17, 8),
        turn = if k.is_multiple_of(2) { 120.0 } else { -150.0 },
    )
}

/// Writes a campaign of `n` consistent logs and the logs named in `odd` into `dir`.
fn campaign(dir: &Path, n: u64, odd: &[u64], seed: u64) -> Vec<PathBuf> {
    (0..n + odd.len() as u64)
        .map(|k| {
            let extra = if k >= n { ODD_EXTRA_DEG } else { 0.0 };
            let text = flight(k, seed, extra);
            let log = dir.join(format!("line{k:02}.mcap"));
            let source = Source::from_text(text, "line", &log).unwrap();
            let files = Files {
                log: log.clone(),
                truth: simulate::default_truth_path(&log),
                force: true,
            };
            simulate::run(&source, Format::Ros2, Some(&files), false, &mut ()).unwrap();
            log
        })
        .collect()
}

fn replay_campaign(dir: &Path, extra: &[&str]) -> (Value, i32) {
    let out = accalign()
        .args(["replay", "--dir"])
        .arg(dir)
        .args(["--format", "json", "--force"])
        .args(extra)
        .output()
        .unwrap();
    let json = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)));
    (json, out.status.code().unwrap_or(-1))
}

fn deg(v: &Value) -> f64 {
    v.as_f64().unwrap().to_degrees()
}

/// One campaign of `seed`: the fused misalignment with a sigma √10 below the best log's (and,
/// for the first seed, within 3 sigma of the truth), both rotated logs named and excluded;
/// returns which of the 40 consistent logs were flagged.
fn check_campaign(seed: u64) -> Vec<bool> {
    let tmp = tempfile::tempdir().unwrap();
    let logs = campaign(tmp.path(), 40, &[40, 41], seed);
    assert_eq!(logs.len(), 42);
    let (json, code) = replay_campaign(tmp.path(), &["--fuse", "--jobs", "2"]);
    assert_eq!(code, 0, "{json}");
    let rows = json["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 42);
    let g = &json["fused"][0];
    // the two rotated logs are excluded from the fusion (and a few of the 40 by chance: at
    // 1 % each, three or more in 8 % of campaigns)
    let fused = g["logs"].as_u64().unwrap();
    eprintln!("seed {seed}: {fused} logs fused");
    assert!((36..=40).contains(&fused), "{fused}");
    // the fused misalignment against the truth (FLU: y and z change sign)
    let truth = [
        MISALIGNMENT_DEG[0],
        -MISALIGNMENT_DEG[1],
        -MISALIGNMENT_DEG[2],
    ];
    let best = (0..3)
        .map(|a| {
            rows.iter()
                .map(|r| deg(&r["estimate"]["misalignment_sigma_rad"][a]))
                .fold(f64::INFINITY, f64::min)
        })
        .collect::<Vec<_>>();
    for a in 0..3 {
        let (x, s) = (
            deg(&g["misalignment_rad"][a]),
            deg(&g["misalignment_sigma_rad"][a]),
        );
        eprintln!("seed {seed} axis {a}: z = {:.2}", (x - truth[a]) / s);
        if seed == 1 {
            assert!(
                (x - truth[a]).abs() < 3.0 * s,
                "axis {a}: {x} ± {s} vs {}",
                truth[a]
            );
        }
        assert!(
            s * 10f64.sqrt() <= best[a],
            "axis {a}: fused σ {s}, best log {}",
            best[a]
        );
    }
    let inconsistent: Vec<&str> = g["inconsistent"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_str().unwrap())
        .collect();
    assert!(
        inconsistent.iter().any(|p| p.ends_with("line40.mcap")),
        "{inconsistent:?}"
    );
    assert!(
        inconsistent.iter().any(|p| p.ends_with("line41.mcap")),
        "{inconsistent:?}"
    );
    assert!(inconsistent.len() <= 6, "{inconsistent:?}");
    // the odd logs' deviation is the extra rotation, about z
    for r in &rows[40..] {
        let k = &r["consistency"];
        assert!(k["flagged"].as_bool().unwrap() && !k["fused"].as_bool().unwrap());
        let dz = k["deviation_deg"][2].as_f64().unwrap();
        assert!((dz.abs() - ODD_EXTRA_DEG).abs() < 0.05, "{dz}");
    }
    rows[..40]
        .iter()
        .map(|r| r["consistency"]["flagged"].as_bool().unwrap())
        .collect()
}

#[test]
fn forty_logs_fuse_within_3_sigma_and_the_two_rotated_ones_are_named() {
    let mut flagged = [0u32; 40];
    for seed in 1..=10 {
        for (n, f) in flagged.iter_mut().zip(check_campaign(seed)) {
            *n += u32::from(f);
        }
    }
    // at the 99 % level a consistent log is flagged about once in a hundred campaigns
    assert!(flagged.iter().all(|&n| n <= 2), "{flagged:?}");
}

#[test]
fn jobs_do_not_change_the_table_and_outputs_go_where_asked() {
    let tmp = tempfile::tempdir().unwrap();
    let logs = tmp.path().join("logs");
    std::fs::create_dir(&logs).unwrap();
    campaign(&logs, 4, &[], 3);
    let mut tables = Vec::new();
    for jobs in ["1", "2"] {
        let out = tmp.path().join(format!("out{jobs}"));
        let table = tmp.path().join(format!("table{jobs}.csv"));
        let (_, code) = replay_campaign(
            &logs,
            &[
                "--fuse",
                "--jobs",
                jobs,
                "--output-dir",
                out.to_str().unwrap(),
                "--table",
                table.to_str().unwrap(),
            ],
        );
        assert_eq!(code, 0);
        for k in 0..4 {
            assert!(out.join(format!("line{k:02}.accalign.mcap")).is_file());
            assert!(out.join(format!("line{k:02}.accalign.json")).is_file());
        }
        let text = std::fs::read_to_string(&table).unwrap();
        tables.push(text.replace(out.to_str().unwrap(), "OUT"));
    }
    assert_eq!(tables[0], tables[1]);
    assert_eq!(tables[0].lines().count(), 5);
    assert!(tables[0].starts_with("path,group,exit_code,error,output,"));
    // one installation per scenario name of the simulator's metadata, and per directory
    let key = "metadata:accalign.simulate.scenario";
    let (json, _) = replay_campaign(
        &logs,
        &[
            "--fuse",
            "--group-by",
            key,
            "--output-dir",
            tmp.path().join("out1").to_str().unwrap(),
        ],
    );
    let groups: Vec<&str> = json["fused"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| g["group"].as_str().unwrap())
        .collect();
    assert_eq!(groups, ["line0", "line1", "line2", "line3"]);
    assert!(
        json["fused"]
            .as_array()
            .unwrap()
            .iter()
            .all(|g| g["logs"] == 1)
    );
    let (json, _) = replay_campaign(
        &logs,
        &[
            "--fuse",
            "--group-by",
            "dir:1",
            "--output-dir",
            tmp.path().join("out1").to_str().unwrap(),
        ],
    );
    assert_eq!(json["fused"][0]["group"], "logs");
    assert_eq!(json["fused"][0]["logs"], 4);
    // nothing was written beside the logs
    let beside = std::fs::read_dir(&logs).unwrap().count();
    assert_eq!(beside, 8, "4 logs and their truth files only");
}

#[test]
fn bad_logs_get_their_row_and_the_worst_exit_code() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("c");
    std::fs::create_dir_all(dir.join("a")).unwrap();
    std::fs::create_dir_all(dir.join("b")).unwrap();
    let good = campaign(&dir.join("a"), 2, &[], 5);
    // a truncated log, a log with no IMU, and a log whose output collides with another's
    let bytes = std::fs::read(&good[0]).unwrap();
    std::fs::write(dir.join("a/cut.mcap"), &bytes[..bytes.len() / 3]).unwrap();
    let fixes: Vec<_> = (0..20u64)
        .map(|i| {
            (
                0,
                i * 100_000_000,
                common::fix_cdr(i * 100_000_000, 45.0, 7.0, 200.0, 0),
            )
        })
        .collect();
    let no_imu = dir.join("a/no_imu.mcap");
    common::write_mcap(
        &no_imu,
        common::indexed_options(),
        &[common::Channel::fix("/fix")],
        &fixes,
    );
    std::fs::copy(&good[1], dir.join("b/line01.mcap")).unwrap();
    let out = tmp.path().join("out");
    let table = tmp.path().join("t.csv");
    let (json, code) = replay_campaign(
        &dir,
        &[
            "--output-dir",
            out.to_str().unwrap(),
            "--table",
            table.to_str().unwrap(),
        ],
    );
    let rows = json["rows"].as_array().unwrap();
    let row = |name: &str| {
        rows.iter()
            .find(|r| r["path"].as_str().unwrap().ends_with(name))
            .unwrap_or_else(|| panic!("{name}"))
    };
    assert_eq!(row("a/line00.mcap")["exit_code"], 0);
    assert_eq!(row("a/line01.mcap")["exit_code"], 0);
    assert_eq!(row("b/line01.mcap")["exit_code"], 73);
    assert!(
        row("b/line01.mcap")["error"]
            .as_str()
            .unwrap()
            .contains("already that of")
    );
    let cut = row("a/cut.mcap")["exit_code"].as_u64().unwrap();
    let no_imu = row("a/no_imu.mcap")["exit_code"].as_u64().unwrap();
    assert!([0, 65].contains(&cut), "{cut}");
    assert_eq!(no_imu, 3, "{}", row("a/no_imu.mcap"));
    assert_eq!(code as u64, *[cut, no_imu, 73].iter().max().unwrap());
    assert!(table.is_file());
    // the good logs' outputs are complete MCAPs; no temporary files remain
    for name in std::fs::read_dir(&out).unwrap() {
        let name = name.unwrap().file_name().into_string().unwrap();
        assert!(
            name.ends_with(".accalign.mcap") || name.ends_with(".accalign.json"),
            "{name}"
        );
    }
    let written = std::fs::read(out.join("line00.accalign.mcap")).unwrap();
    assert!(mcap::Summary::read(&written).unwrap().is_some());
}

#[test]
fn a_directory_without_logs_is_exit_66() {
    let tmp = tempfile::tempdir().unwrap();
    let out = accalign()
        .args(["replay", "--dir"])
        .arg(tmp.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(66));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no *.mcap logs"), "{err}");
}
