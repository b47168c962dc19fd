//! `accalign inspect` on the real logs and on small fixtures.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use common::*;
use serde_json::Value;

fn inspect_json(args: &[&str]) -> Value {
    let out = accalign()
        .arg("inspect")
        .args(args)
        .args(["--format", "json"])
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("json report")
}

fn role<'a>(report: &'a Value, name: &str) -> Option<&'a Value> {
    report["roles"]
        .as_array()?
        .iter()
        .find(|r| r["role"] == name)
}

#[test]
fn conformance_bag_picks_imu_and_fix_among_94_topics() {
    let r = inspect_json(&[conformance_bag().to_str().expect("utf-8")]);
    assert_eq!(r["channels"].as_array().map(Vec::len), Some(94));
    assert_eq!(
        role(&r, "imu").expect("imu")["topic"],
        "/test/sensor_msgs/imu"
    );
    assert_eq!(
        role(&r, "position").expect("position")["topic"],
        "/test/sensor_msgs/nav_sat_fix"
    );
    assert_eq!(role(&r, "imu").expect("imu")["chosen_by"], "detected");
    assert!(
        role(&r, "imu").expect("imu")["frame"]
            .as_str()
            .expect("frame")
            .contains("FLU")
    );
    // The fix channel gives the position for normal gravity.
    assert_eq!(r["gravity"]["position_source"], "channel");
}

/// Measured on this file (see the crate report): the Jackal stands still for ~1 s at the start
/// and ~1.7 s at the end; |mean f| = 9.8079 and 9.8096 m/s², +0.04 % and +0.06 % against normal
/// gravity at 42.36° N. The recording site is not documented, but over all latitudes normal
/// gravity spans 9.780–9.832 m/s², so |f| lies within 0.3 % of it wherever the robot was: the
/// 0.5 % bound below holds for any position and is ten times what was measured, and a 1 % unit
/// or scale mistake would still fail it.
#[test]
fn jackal_static_intervals_match_normal_gravity() {
    let r = inspect_json(&[
        jackal().to_str().expect("utf-8"),
        "--position",
        "42.36,-71.09,10",
    ]);
    let intervals = r["statics"]["intervals"].as_array().expect("intervals");
    assert!(intervals.len() >= 2, "{intervals:?}");
    let total: f64 = intervals
        .iter()
        .map(|i| i["duration_s"].as_f64().expect("duration"))
        .sum();
    assert!(total >= 2.0, "{total}");
    for i in intervals {
        let diff = i["relative_diff"].as_f64().expect("diff");
        assert!(
            diff.abs() < 0.005,
            "|f| = {} vs γ = {}",
            i["f_norm_mps2"],
            i["normal_gravity_mps2"]
        );
        // A level, upright FLU IMU: specific force along body up, i.e. FRD z ≈ −g.
        assert!(i["mean_f_frd_mps2"][2].as_f64().expect("z") < -9.7);
        assert!(i["tilt_deg"].as_f64().expect("tilt") < 10.0);
    }
    // At rest at the start and the end of the log, not during the drive.
    assert!(intervals[0]["start_s"].as_f64().expect("start") < 0.5);
    assert!(
        intervals.last().expect("last")["start_s"]
            .as_f64()
            .expect("start")
            > 55.0
    );
    assert_eq!(
        r["statics"]["speed_limit_mps"], 0.05,
        "odometry speed gates the detector"
    );
    assert_eq!(r["gravity"]["position_source"], "flag");
    assert!(
        r["warnings"]
            .as_array()
            .expect("warnings")
            .iter()
            .all(|w| !w.to_string().contains("wrong units"))
    );
    assert_eq!(
        role(&r, "velocity").expect("velocity")["topic"],
        "/jackal_velocity_controller/odom"
    );
    let imu = role(&r, "imu").expect("imu");
    assert_eq!(imu["timing"]["messages"], 3061);
    assert_eq!(imu["timing"]["gaps"], 0);
}

#[test]
fn jackal_text_report_without_position_says_it_assumed_one() {
    let out = accalign()
        .args(["inspect", jackal().to_str().expect("utf-8")])
        .output()
        .expect("run");
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "/imu/data",
        "nav_msgs/msg/Odometry",
        "50.00",
        "static intervals: 2",
        "assumed",
        "45°N",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
}

/// An IMU that reports in g instead of m/s² is caught by the gravity check.
#[test]
fn imu_in_g_units_is_flagged() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("in_g.mcap");
    let mut msgs = resting_imu(0, 1_000_000_000, 500, 1.0);
    msgs.push((
        1,
        1_000_000_000,
        fix_cdr(1_000_000_000, 45.0, 7.0, 200.0, 0),
    ));
    msgs.sort_by_key(|m| m.1);
    write_mcap(
        &path,
        indexed_options(),
        &[Channel::imu("/imu"), Channel::fix("/fix")],
        &msgs,
    );
    let r = inspect_json(&[path.to_str().expect("utf-8")]);
    let warnings = r["warnings"].to_string();
    assert!(warnings.contains("wrong units or scale?"), "{warnings}");
    assert_eq!(r["gravity"]["position_source"], "channel");
    assert!((r["gravity"]["latitude_deg"].as_f64().expect("lat") - 45.0).abs() < 1e-9);
}

/// An upside-down triad (or a driver that publishes gravity instead of specific force) reads
/// the right |f| but the wrong sign: the orientation warning catches it.
#[test]
fn gravity_instead_of_specific_force_is_flagged() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("sign.mcap");
    write_mcap(
        &path,
        indexed_options(),
        &[Channel::imu("/imu")],
        &resting_imu(0, 1_000_000_000, 500, -9.81),
    );
    let r = inspect_json(&[path.to_str().expect("utf-8"), "--position", "45,7,200"]);
    let warnings = r["warnings"].to_string();
    assert!(warnings.contains("upside down"), "{warnings}");
    assert!(!warnings.contains("wrong units"), "{warnings}");
}

/// A JSON `accalign.Imu` channel in FRD axes is read like a ROS one.
#[test]
fn json_imu_channel_in_frd() {
    use accalign_cli::msg::json::{Axes, JsonImu, JsonMessage, JsonTime};
    use accalign_cli::msg::ros::Vector3;
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("json.mcap");
    let msgs: Vec<_> = (0..400u64)
        .map(|i| {
            let t = 2_000_000_000 + i * 5_000_000;
            let m = JsonImu {
                timestamp: Some(JsonTime::from_ns(t)),
                frame_id: "imu".into(),
                axes: Axes::Frd,
                linear_acceleration: Some(Vector3 {
                    x: 0.005 * noise(i),
                    y: 0.0,
                    z: -9.8062 + 0.005 * noise(i + 1),
                }),
                angular_velocity: Some(Vector3 {
                    x: 0.0,
                    y: 0.0,
                    z: 1e-4,
                }),
                ..JsonImu::default()
            };
            (0, t, m.encode().expect("encode"))
        })
        .collect();
    write_mcap(
        &path,
        indexed_options(),
        &[Channel::json_imu("/imu_json")],
        &msgs,
    );
    let r = inspect_json(&[path.to_str().expect("utf-8"), "--position", "45,0,0"]);
    assert_eq!(role(&r, "imu").expect("imu")["schema"], "accalign.Imu");
    let i = &r["statics"]["intervals"][0];
    assert!(
        i["relative_diff"].as_f64().expect("diff").abs() < 1e-3,
        "{i}"
    );
    assert_eq!(r["imu"]["samples"], 400);
}
