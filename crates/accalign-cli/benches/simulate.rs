//! Timed benchmark of `accalign simulate`: one hour of 200 Hz IMU with 10 Hz GNSS (and the
//! reference attitude at the IMU rate), a survey pattern of long lines and 180° turns with a
//! noisy navigation-grade triad, written as a ROS 2 MCAP to a temporary file.
//!
//! Run: `cargo bench -p accalign-cli --bench simulate`. Target: under 10 s on the project's
//! 2-core machine. Prints the time of the trajectory alone (planning, RK4 integration, true
//! readings) and of the whole run (plus sensor models, CDR encoding, zstd, file).
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

use std::fs::File;
use std::io::BufWriter;
use std::time::Instant;

use accalign_cli::progress::Progress;
use accalign_cli::simulate::scenario::Scenario;
use accalign_cli::simulate::trajectory::Trajectory;
use accalign_cli::simulate::writer::Format;
use accalign_cli::simulate::{RunNames, simulate};

/// Target wall time of the whole run (s).
const TARGET_S: f64 = 10.0;

/// One hour: a calibration swing, then six lines of ≈ 9.1 min joined by five 180° turns (3600 s in all).
fn one_hour_scenario() -> String {
    let mut text = String::from(
        r#"
name = "bench_one_hour"
seed = 1
[start]
latitude_deg = 46.8
longitude_deg = 8.2
height_m = 1500.0
speed_mps = 70.0
course_deg = 90.0
[rates]
imu_hz = 200.0
gnss_hz = 10.0
[accelerometer]
bias_mg = [2.0, -1.5, 3.0]
scale_error_ppm = [150.0, -100.0, 200.0]
misalignment_deg = [0.2, -0.15, 0.05]
noise_density_ug_per_rthz = 50.0
bias_random_walk_ug_per_rts = 0.5
[gyroscope]
noise_deg_per_rth = 0.003
[gnss]
horizontal_sigma_m = 0.05
vertical_sigma_m = 0.1
velocity_sigma_mps = 0.01
[[segment]]
type = "swing"
duration_s = 60.0
roll_amplitude_deg = 10.0
roll_period_s = 10.0
pitch_amplitude_deg = 5.0
pitch_period_s = 7.0
"#,
    );
    for i in 0..6u32 {
        text.push_str("[[segment]]\ntype = \"straight\"\nduration_s = 545.75\n");
        if i < 5 {
            let sign = if i.is_multiple_of(2) { 1.0 } else { -1.0 };
            text.push_str(&format!(
                "[[segment]]\ntype = \"turn\"\nheading_change_deg = {}\nbank_deg = 25.0\n",
                180.0 * sign
            ));
        }
    }
    text
}

fn main() {
    let text = one_hour_scenario();
    let scenario = match Scenario::from_toml(&text, "bench") {
        Ok(s) => s,
        Err(e) => return eprintln!("scenario: {e}"),
    };
    let traj = match Trajectory::new(&scenario) {
        Ok(t) => t,
        Err(e) => return eprintln!("trajectory: {e}"),
    };
    let rate = scenario.rates.imu_hz;
    let n = traj.sample_count(rate);

    let t0 = Instant::now();
    let mut prop = traj.propagator(rate, scenario.rates.substeps);
    let mut check = 0.0;
    for k in 0..n {
        match prop.sample(k) {
            Ok(s) => check += s.specific_force_mps2.z(),
            Err(e) => return eprintln!("{e}"),
        }
    }
    let truth_s = t0.elapsed().as_secs_f64();

    let dir = match tempfile::tempdir() {
        Ok(d) => d,
        Err(e) => return eprintln!("tempdir: {e}"),
    };
    let path = dir.path().join("bench.mcap");
    let t1 = Instant::now();
    let file = match File::create(&path) {
        Ok(f) => f,
        Err(e) => return eprintln!("{}: {e}", path.display()),
    };
    let names = RunNames {
        scenario_file: "bench.toml",
        scenario_text: &text,
        mcap_file: "bench.mcap",
        truth_file: "bench.truth.json",
    };
    let progress = Progress::new(false, None, "bench");
    let sink = BufWriter::with_capacity(1 << 20, file);
    let report = match simulate(&scenario, &traj, Format::Ros2, &names, sink, &progress) {
        Ok((sink, report)) => {
            drop(sink);
            report
        }
        Err(e) => return eprintln!("simulate: {e}"),
    };
    let total_s = t1.elapsed().as_secs_f64();
    let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    let stats = &report.trajectory.stats;
    println!(
        "simulate one hour: {:.1} s of trajectory, {} IMU samples at {rate} Hz, {} GNSS epochs, {} attitude messages",
        report.trajectory.duration_s, stats.imu_samples, stats.gnss_epochs, stats.attitude_messages
    );
    println!("  trajectory + true readings only: {truth_s:.2} s (checksum {check:.3})");
    println!(
        "  whole run to MCAP (zstd):        {total_s:.2} s, {:.1} MB, {:.0} IMU samples/s",
        size as f64 / 1e6,
        stats.imu_samples as f64 / total_s
    );
    let verdict = if total_s < TARGET_S { "within" } else { "OVER" };
    println!("  target {TARGET_S} s: {verdict}");
}
