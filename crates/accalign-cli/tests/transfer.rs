//! Transfer alignment with the gyros (theory §12) on simulated logs with known truth: the
//! mounting, gyro bias and time offset of `vehicle_transfer` over five seeds, the gain over
//! specific force alone, the lever arm of `pod_transfer`, the fallbacks and bad inputs.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use common::{f3, scenario, simulate};

use std::path::{Path, PathBuf};

use accalign_cli::msg::ros::{Imu, QuaternionStamped, RosMessage};
use accalign_cli::replay::summary::Summary;
use accalign_cli::replay::{Discard, ReplayOptions, replay};
use accalign_cli::simulate::writer::Format;
use accalign_cli::simulate::{self, Files, Source};
use serde_json::Value;

fn run(log: &Path, edit: impl FnOnce(&mut ReplayOptions)) -> Value {
    let mut opts = ReplayOptions::new(log.to_owned());
    opts.progress = false;
    opts.copy_input = false;
    edit(&mut opts);
    let s: Summary = replay(&opts, &mut Discard).unwrap();
    serde_json::to_value(s).unwrap()
}

fn sigma3(v: &Value) -> [f64; 3] {
    core::array::from_fn(|i| v[i].as_f64().unwrap_or(f64::NAN))
}

#[test]
fn vehicle_transfer_recovers_mounting_gyro_bias_and_time_offset_over_five_seeds() {
    let dir = tempfile::tempdir().unwrap();
    for seed in 1..=5 {
        let (log, truth) = simulate(dir.path(), "vehicle_transfer.toml", seed);
        let s = run(&log, |_| {});
        let e = &s["estimate"];
        assert_eq!(e["method"], "specific_force+attitude");
        let (mu, mu_sigma) = (
            f3(&e["misalignment_rad"]),
            sigma3(&e["misalignment_sigma_rad"]),
        );
        let mu_true = f3(&truth["accelerometer"]["misalignment_rad"]);
        for i in 0..3 {
            let err = mu[i] - mu_true[i];
            assert!(
                err.abs().to_degrees() < 0.005 && err.abs() < 3.0 * mu_sigma[i],
                "seed {seed} μ[{i}]: error {:.5}° (σ {:.5}°)",
                err.to_degrees(),
                mu_sigma[i].to_degrees()
            );
            assert!(mu_sigma[i].to_degrees() <= 0.01, "seed {seed} σ(μ[{i}])");
        }
        let (bg, bg_sigma) = (
            f3(&e["gyro_bias_radps"]),
            sigma3(&e["gyro_bias_sigma_radps"]),
        );
        let bg_true = f3(&truth["gyroscope"]["bias_flu_radps"]);
        for i in 0..3 {
            assert!(
                (bg[i] - bg_true[i]).abs() < 3.0 * bg_sigma[i],
                "seed {seed} b_g[{i}]: {} vs {} (σ {})",
                bg[i],
                bg_true[i],
                bg_sigma[i]
            );
        }
        let tau = e["time_offset_s"].as_f64().unwrap();
        let tau_true = truth["installation"]["time_offset_s"].as_f64().unwrap();
        assert!(
            (tau - tau_true).abs() < 1e-3,
            "seed {seed} τ {tau} vs {tau_true}"
        );
        if seed == 1 {
            // Specific force alone on the same log: the estimate the gyros improve on.
            let alone = run(&log, |o| o.gyros = false);
            let a = &alone["estimate"];
            assert_eq!(a["method"], "specific_force");
            assert!(a["gyro_bias_radps"].is_null() && a["time_offset_s"].is_null());
            let worst = sigma3(&a["misalignment_sigma_rad"])
                .iter()
                .map(|s| if s.is_nan() { f64::INFINITY } else { *s })
                .fold(0.0, f64::max);
            let with = mu_sigma.iter().copied().fold(0.0, f64::max);
            assert!(
                worst > 10.0 * with,
                "alone {worst:e} vs with gyros {with:e}"
            );
        }
    }
}

#[test]
fn pod_transfer_estimates_the_lever_arm_within_two_centimetres() {
    let dir = tempfile::tempdir().unwrap();
    let (log, truth) = simulate(dir.path(), "pod_transfer.toml", 1);
    let s = run(&log, |o| o.estimate_lever_arm = true);
    let e = &s["estimate"];
    // The lever arm in the IMU's own axes: the body's turned by the mounting, (I + [μ×]) r.
    let mu = nalgebra::Vector3::from(f3(&truth["accelerometer"]["misalignment_rad"]));
    let r_body = nalgebra::Vector3::from(f3(&truth["installation"]["lever_arm_flu_m"]));
    let r_imu = r_body + mu.cross(&r_body);
    let r = f3(&e["lever_arm_m"]);
    for i in 0..3 {
        assert!(
            (r[i] - r_imu[i]).abs() < 0.02,
            "lever arm[{i}] {} vs {}",
            r[i],
            r_imu[i]
        );
    }
    let est = f3(&e["misalignment_rad"]);
    for i in 0..3 {
        let err = (est[i] - mu[i]).to_degrees();
        assert!(err.abs() < 0.005, "μ[{i}] error {err:.5}°");
    }
    assert!(
        e["observability_reason"]["lever_arm_x"]
            .as_str()
            .unwrap()
            .starts_with("angular rates")
    );
}

/// `log` rewritten with `imu` applied to every IMU message and `att` to every attitude one.
fn rewrite(
    log: &Path,
    out: &Path,
    mut imu: impl FnMut(&mut Imu),
    mut att: impl FnMut(u64, &mut QuaternionStamped),
) {
    common::rewrite_log(log, out, |topic, log_time, data| match topic {
        "/imu/data" => {
            let mut msg = Imu::decode(data).unwrap();
            imu(&mut msg);
            msg.encode().unwrap()
        }
        "/reference/attitude" => {
            let mut msg = QuaternionStamped::decode(data).unwrap();
            att(log_time, &mut msg);
            msg.encode().unwrap()
        }
        _ => data.to_vec(),
    });
}

#[test]
fn without_rates_or_attitude_the_replay_falls_back_to_specific_force_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let (log, _) = simulate(dir.path(), "vehicle_transfer.toml", 1);
    let zero = dir.path().join("zero_rates.mcap");
    rewrite(
        &log,
        &zero,
        |m| m.angular_velocity = Default::default(),
        |_, _| {},
    );
    let s = run(&zero, |_| {});
    assert_eq!(s["estimate"]["method"], "specific_force");
    let warnings = s["warnings"].to_string();
    assert!(warnings.contains("carry no angular rate"), "{warnings}");
    let no_attitude = run(&log, |o| o.overrides.attitude_topic = Some("none".into()));
    assert_eq!(no_attitude["estimate"]["method"], "specific_force");
    assert!(
        no_attitude["estimate"]["method_reason"]
            .as_str()
            .unwrap()
            .contains("no reference attitude")
    );
}

#[test]
fn a_reference_that_jumps_by_half_a_turn_is_counted_and_does_not_spoil_the_estimate() {
    let dir = tempfile::tempdir().unwrap();
    let (log, truth) = simulate(dir.path(), "vehicle_transfer.toml", 2);
    let jumped = dir.path().join("jump.mcap");
    let t0 = 1_700_000_050_000_000_000u64;
    rewrite(
        &log,
        &jumped,
        |_| {},
        |t, q| {
            // 0.2 s of the reference turned by 180° about the vertical, mid-log.
            if (t0..t0 + 200_000_000).contains(&t) {
                let p = q.quaternion;
                (
                    q.quaternion.w,
                    q.quaternion.x,
                    q.quaternion.y,
                    q.quaternion.z,
                ) = (-p.z, -p.y, p.x, p.w);
            }
        },
    );
    let s = run(&jumped, |_| {});
    let warnings = s["warnings"].to_string();
    assert!(
        warnings.contains("attitude windows were dropped"),
        "{warnings}"
    );
    let mu = f3(&s["estimate"]["misalignment_rad"]);
    let mu_true = f3(&truth["accelerometer"]["misalignment_rad"]);
    for i in 0..3 {
        assert!((mu[i] - mu_true[i]).abs().to_degrees() < 0.01, "μ[{i}]");
    }
}

#[test]
fn a_time_offset_beyond_the_search_range_is_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let (log, _) = simulate(dir.path(), "vehicle_transfer.toml", 3);
    let s = run(&log, |o| o.max_time_offset_s = 0.01);
    let warnings = s["warnings"].to_string();
    assert!(warnings.contains("edge of the search range"), "{warnings}");
}

#[test]
fn one_sigma_covers_the_truth_in_68_percent_of_50_seeds() {
    let dir = tempfile::tempdir().unwrap();
    let states = [
        ("bias_mps2", "bias_sigma_mps2", "accelerometer", "bias_mps2"),
        (
            "misalignment_rad",
            "misalignment_sigma_rad",
            "accelerometer",
            "misalignment_rad",
        ),
        (
            "gyro_bias_radps",
            "gyro_bias_sigma_radps",
            "gyroscope",
            "bias_flu_radps",
        ),
    ];
    let mut covered = [[0u32; 3]; 3];
    let mut tau_covered = 0;
    let seeds = 50;
    for seed in 100..100 + seeds {
        let (log, truth) = simulate(dir.path(), "vehicle_transfer.toml", seed);
        let e = run(&log, |_| {})["estimate"].clone();
        for (k, (value, sigma, group, key)) in states.iter().enumerate() {
            let (x, s, t) = (f3(&e[value]), sigma3(&e[sigma]), f3(&truth[group][key]));
            for i in 0..3 {
                covered[k][i] += u32::from((x[i] - t[i]).abs() <= s[i]);
            }
        }
        let tau = e["time_offset_s"].as_f64().unwrap();
        let tau_sigma = e["time_offset_sigma_s"].as_f64().unwrap();
        tau_covered += u32::from((tau - 0.015).abs() <= tau_sigma);
        std::fs::remove_file(&log).unwrap();
    }
    let fraction = |n: u32| f64::from(n) / f64::from(seeds as u32);
    let mut outside = Vec::new();
    for ((value, ..), counts) in states.iter().zip(&covered) {
        for (i, &n) in counts.iter().enumerate() {
            eprintln!("{value}[{i}]: 1σ covers {:.2}", fraction(n));
            if !(0.58..=0.78).contains(&fraction(n)) {
                outside.push(format!("{value}[{i}] {:.2}", fraction(n)));
            }
        }
    }
    let f = fraction(tau_covered);
    eprintln!("time_offset: 1σ covers {f:.2}");
    if !(0.58..=0.78).contains(&f) {
        outside.push(format!("time offset {f:.2}"));
    }
    assert!(
        outside.is_empty(),
        "1σ coverage outside 68 ± 10 %: {outside:?}"
    );
}

#[test]
fn increments_and_rates_of_the_same_motion_give_the_same_estimate() {
    // Without noise and with the reference at 100 Hz (the JSON log carries the attitude in its
    // NavState messages), the two logs differ only in how the IMU records the motion.
    let text = std::fs::read_to_string(scenario("vehicle_transfer.toml")).unwrap();
    let mut text = text.replace("gnss_hz = 10.0", "gnss_hz = 100.0");
    for key in [
        "noise_density_ug_per_rthz",
        "noise_deg_per_rth",
        "horizontal_sigma_m",
        "vertical_sigma_m",
        "velocity_sigma_mps",
    ] {
        let start = text.find(&format!("{key} = ")).unwrap();
        let end = start + text[start..].find('\n').unwrap();
        text.replace_range(start..end, &format!("{key} = 0.0"));
    }
    let dir = tempfile::tempdir().unwrap();
    let estimate = |format: Format, name: &str| {
        let source =
            Source::from_text(text.clone(), "vehicle_transfer", Path::new("inline")).unwrap();
        let log = dir.path().join(format!("{name}.mcap"));
        let files = Files {
            log: log.clone(),
            truth: simulate::default_truth_path(&log),
            force: true,
        };
        simulate::run(&source, format, Some(&files), false, &mut ()).unwrap();
        run(&log, |_| {})["estimate"].clone()
    };
    let (rates, increments) = (
        estimate(Format::Json, "rates"),
        estimate(Format::JsonIncrements, "increments"),
    );
    assert_eq!(increments["method"], "specific_force+attitude");
    let (a, b) = (
        f3(&rates["misalignment_rad"]),
        f3(&increments["misalignment_rad"]),
    );
    for i in 0..3 {
        assert!(
            (a[i] - b[i]).abs() < 1e-6,
            "μ[{i}]: rates {} increments {}",
            a[i],
            b[i]
        );
    }
    let dt =
        rates["time_offset_s"].as_f64().unwrap() - increments["time_offset_s"].as_f64().unwrap();
    assert!(dt.abs() < 1e-5, "time offsets differ by {dt} s");
}

/// Collects what the simulator wrote: the IMU readings at their stamps and the truth.
#[derive(Default)]
struct Recorder {
    imu: Vec<(u64, accalign_cli::simulate::sensor::ImuReading)>,
    truth: Vec<(u64, accalign_cli::simulate::trajectory::TruthSample)>,
}

impl simulate::Observer for Recorder {
    fn imu(
        &mut self,
        t_ns: u64,
        truth: &accalign_cli::simulate::trajectory::TruthSample,
        reading: &accalign_cli::simulate::sensor::ImuReading,
    ) {
        self.imu.push((t_ns, *reading));
        self.truth.push((t_ns, *truth));
    }
}

const ARCSEC: f64 = std::f64::consts::PI / 648_000.0;
const PSINS_G: f64 = 9.780327;
const GYRO_ARCSEC_PER_COUNT: f64 = 1e-4;
const ACCEL_UG_S_PER_COUNT: f64 = 1e-3;

/// Integer counts of running sums, the rounding carried over so that it never accumulates.
struct Quantizer {
    sum: [f64; 6],
    counted: [i64; 6],
}

impl Quantizer {
    fn counts(&mut self, increments: [f64; 6]) -> [i64; 6] {
        core::array::from_fn(|i| {
            self.sum[i] += increments[i];
            let total = self.sum[i].round() as i64;
            let n = total - self.counted[i];
            self.counted[i] = total;
            n
        })
    }
}

/// FLU components as FRD.
fn frd(v: [f64; 3]) -> [f64; 3] {
    [v[0], -v[1], -v[2]]
}

/// FRD components as PSINS's right-forward-up.
fn rfu(v: [f64; 3]) -> [f64; 3] {
    [v[1], v[0], -v[2]]
}

/// Writes the recorded IMU as a PSINS increment file and the truth, every `every`-th sample, as
/// a PSINS avp file (degrees), both on a clock that starts at `start_ns`; the IMU stamps are
/// `offset_s` late, as in the simulated log.
fn write_psins(
    rec: &Recorder,
    start_ns: u64,
    offset_s: f64,
    every: usize,
    dir: &Path,
) -> [PathBuf; 2] {
    use std::fmt::Write as _;
    let seconds = |t_ns: u64| (t_ns - start_ns) as f64 * 1e-9;
    let dt = rec.imu[0].1.interval_s;
    let (lat, lon, h) = {
        let nav = &rec.truth[0].1.nav;
        (nav.lat_rad.to_degrees(), nav.lon_rad.to_degrees(), nav.h_m)
    };
    let t0 = seconds(rec.imu[0].0) + offset_s - dt;
    let mut imu = format!(
        "% simulated vehicle_transfer\n0 0 0 0 0 0\n{lat:.9} {lon:.9} {h:.3} {t0:.9} {} {PSINS_G}\n{g} {g} {g} {a} {a} {a}\n",
        dt * 1e3,
        g = GYRO_ARCSEC_PER_COUNT,
        a = ACCEL_UG_S_PER_COUNT
    );
    let mut q = Quantizer {
        sum: [0.0; 6],
        counted: [0; 6],
    };
    for (_, r) in &rec.imu {
        let (w, f) = (
            rfu(r.angular_rate_radps.to_array()),
            rfu(r.specific_force_mps2.to_array()),
        );
        let increments: [f64; 6] = core::array::from_fn(|i| {
            if i < 3 {
                w[i] * dt / (GYRO_ARCSEC_PER_COUNT * ARCSEC)
            } else {
                f[i - 3] * dt / (ACCEL_UG_S_PER_COUNT * 1e-6 * PSINS_G)
            }
        });
        let c = q.counts(increments);
        writeln!(imu, "{} {} {} {} {} {}", c[0], c[1], c[2], c[3], c[4], c[5]).unwrap();
    }
    let mut avp = String::from("% pitch roll yaw (deg) vE vN vU (m/s) lat lon (deg) h (m) t (s)\n");
    for (t_ns, truth) in rec.truth.iter().step_by(every) {
        // PSINS m2att of C_rfu^enu (navigation ENU, body right-forward-up).
        let m = truth.c_bn.matrix();
        let c = |r: usize, k: usize| {
            let (row, col) = ([1, 0, 2][r], [1, 0, 2][k]);
            let sign = if (r == 2) != (k == 2) { -1.0 } else { 1.0 };
            sign * m[(row, col)]
        };
        let pitch = c(2, 1).asin();
        let roll = (-c(2, 0)).atan2(c(2, 2));
        let yaw = (-c(0, 1)).atan2(c(1, 1));
        let v = truth.nav.v_ned_mps;
        writeln!(
            avp,
            "{:.12} {:.12} {:.12} {:.9} {:.9} {:.9} {:.12} {:.12} {:.6} {:.9}",
            pitch.to_degrees(),
            roll.to_degrees(),
            yaw.to_degrees(),
            v.east(),
            v.north(),
            -v.down(),
            truth.nav.lat_rad.to_degrees(),
            truth.nav.lon_rad.to_degrees(),
            truth.nav.h_m,
            seconds(*t_ns)
        )
        .unwrap();
    }
    let paths = [dir.join("imu.txt"), dir.join("avp.txt")];
    std::fs::write(&paths[0], imu).unwrap();
    std::fs::write(&paths[1], avp).unwrap();
    paths
}

/// `accalign convert psins IMU AVP -o LOG`.
fn convert(imu: &Path, avp: &Path, log: &Path) -> std::process::Output {
    common::accalign()
        .args(["convert", "psins"])
        .args([imu, avp])
        .arg("-o")
        .arg(log)
        .output()
        .unwrap()
}

#[test]
fn psins_files_converted_to_a_log_give_the_transfer_estimate() {
    let dir = tempfile::tempdir().unwrap();
    let mut source = Source::from_file(&scenario("vehicle_transfer.toml")).unwrap();
    source.scenario.seed = 3;
    let mut rec = Recorder::default();
    let truth = simulate::run(&source, Format::JsonIncrements, None, false, &mut rec).unwrap();
    let truth = serde_json::to_value(truth).unwrap();
    let offset_s = truth["installation"]["time_offset_s"].as_f64().unwrap();
    let [imu, avp] = write_psins(&rec, source.scenario.start_time_ns, offset_s, 4, dir.path());
    let log = dir.path().join("converted.mcap");
    let out = convert(&imu, &avp, &log);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let said = String::from_utf8_lossy(&out.stdout);
    let expected = format!(
        "{} IMU messages ({} ms increments)",
        rec.imu.len(),
        rec.imu[0].1.interval_s * 1e3
    );
    assert!(said.contains(&expected), "{said}");
    let e = run(&log, |_| {})["estimate"].clone();
    assert_eq!(e["method"], "specific_force+attitude");
    let (mu, sigma) = (
        f3(&e["misalignment_rad"]),
        sigma3(&e["misalignment_sigma_rad"]),
    );
    // The truth is in the simulated log's FLU axes, the converted log's are FRD.
    let mu_true = frd(f3(&truth["accelerometer"]["misalignment_rad"]));
    for i in 0..3 {
        let err = mu[i] - mu_true[i];
        assert!(
            err.abs().to_degrees() < 0.005 && err.abs() < 3.0 * sigma[i],
            "μ[{i}]: error {:.5}° (σ {:.5}°)",
            err.to_degrees(),
            sigma[i].to_degrees()
        );
    }
    let tau = e["time_offset_s"].as_f64().unwrap();
    assert!((tau - offset_s).abs() < 1e-3, "τ {tau} vs {offset_s}");
    let (bg, bg_sigma) = (
        f3(&e["gyro_bias_radps"]),
        sigma3(&e["gyro_bias_sigma_radps"]),
    );
    let bg_true = frd(f3(&truth["gyroscope"]["bias_flu_radps"]));
    for i in 0..3 {
        assert!(
            (bg[i] - bg_true[i]).abs() < 3.0 * bg_sigma[i],
            "b_g[{i}] {} vs {}",
            bg[i],
            bg_true[i]
        );
    }
}

#[test]
fn convert_refuses_bad_psins_files_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let imu = dir.path().join("imu.txt");
    let avp = dir.path().join("avp.txt");
    std::fs::write(
        &imu,
        "0 0 0 0 0 0\n34 108 380 0 10 9.780327\n1 1 1 1 1 1\n0 0 0 0 0 80\n",
    )
    .unwrap();
    let cases = [
        (
            "0 0 0 0 0 0 34 108 380 0.01\n0 0 0 0 0 0 34 108 380 0.005\n",
            65,
            "does not increase",
        ),
        ("0 0 0 0 0 0 34 108\n", 65, "expected 10 numbers"),
        ("% nothing\n", 65, "no samples"),
    ];
    let log = dir.path().join("out.mcap");
    for (text, code, what) in cases {
        std::fs::write(&avp, text).unwrap();
        let out = convert(&imu, &avp, &log);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{text:?}: {err}");
        assert!(err.contains(what) && err.lines().count() == 1, "{err}");
        assert!(!log.exists(), "an output was left after {text:?}");
    }
    let missing = convert(&imu, &dir.path().join("absent.txt"), &log);
    assert_eq!(missing.status.code(), Some(66));
}

#[test]
fn the_compensated_imu_has_the_running_gyro_bias_removed() {
    use accalign_cli::msg::accalign::Alignment;
    let dir = tempfile::tempdir().unwrap();
    let (log, truth) = simulate(dir.path(), "vehicle_transfer.toml", 2);
    let out = dir.path().join("out.mcap");
    let mut opts = ReplayOptions::new(log);
    opts.progress = false;
    accalign_cli::replay::run_to_file(&opts, &out, false, None).unwrap();
    let data = std::fs::read(&out).unwrap();
    let stamp = |imu: &Imu| (imu.header.stamp.sec, imu.header.stamp.nanosec);
    let mut input = std::collections::HashMap::new();
    for m in mcap::MessageStream::new(&data).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == "/imu/data" {
            let imu = Imu::decode(&m.data).unwrap();
            input.insert(stamp(&imu), imu.angular_velocity);
        }
    }
    let (mut bias, mut checked, mut corrected) = (None::<[f64; 3]>, 0, 0);
    for m in mcap::MessageStream::new(&data).unwrap() {
        let m = m.unwrap();
        match m.channel.topic.as_str() {
            "/accalign/alignment" => {
                let a = Alignment::decode(&m.data).unwrap();
                assert!(a.gyros_used);
                bias = Some(a.gyro_bias_radps);
            }
            "/accalign/imu_compensated" => {
                let imu = Imu::decode(&m.data).unwrap();
                let w_in = input[&stamp(&imu)];
                let b = bias.unwrap_or_default();
                let w = imu.angular_velocity;
                let expected = [w_in.x - b[0], w_in.y - b[1], w_in.z - b[2]];
                assert_eq!([w.x, w.y, w.z], expected, "at {:?}", stamp(&imu));
                checked += 1;
                corrected += usize::from(bias.is_some());
            }
            _ => {}
        }
    }
    assert!(
        checked > 19_000 && corrected > checked * 9 / 10,
        "{checked} {corrected}"
    );
    // The last running estimate is the truth's gyro bias, well within the 0.05°/s it removes.
    let b_true = f3(&truth["gyroscope"]["bias_flu_radps"]);
    let b = bias.unwrap();
    for i in 0..3 {
        assert!(
            (b[i] - b_true[i]).abs() < 0.05 * b_true[i].abs(),
            "b_g[{i}] {} vs {}",
            b[i],
            b_true[i]
        );
    }
}
