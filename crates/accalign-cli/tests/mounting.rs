//! The mounting check and the mounting flags on the real Jackal log with its IMU messages
//! rotated (conventions §4 "Mounting", theory §13): every one of the 24 axis-aligned rotations
//! and three arbitrary ones is refused with exit 65 naming the mounting that fits, and with that
//! mounting given the estimate is the unrotated one in the rotated axes; damaged `/tf_static`
//! messages are refused or set aside, never a panic.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use std::path::Path;

use accalign_cli::msg::ros::{
    Header, Imu, Quaternion, RosMessage, TfMessage, Transform, TransformStamped, Vector3,
};
use accalign_cli::replay::mounting::{MountingSource, from_ros, to_ros};
use accalign_cli::replay::summary::Summary;
use accalign_cli::replay::{Discard, ReplayOptions, fixed_position, replay};
use accalign_core::frames::{Body, RollPitchYaw, Rotation};
use accalign_core::mounting::axis_aligned_rotations;
use nalgebra::{Matrix3, UnitQuaternion, Vector3 as V3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const ARBITRARY_ROS_DEG: [[f64; 3]; 3] = [
    [30.0, -20.0, 75.0],
    [-120.0, 45.0, 10.0],
    [170.0, -60.0, -100.0],
];

fn v3(v: &Vector3) -> V3<f64> {
    V3::new(v.x, v.y, v.z)
}

fn ros_v3(v: V3<f64>) -> Vector3 {
    Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

/// `log` as an IMU mounted with `m` (imu_link in base_link, FLU) would record it: vectors
/// `mᵀ v`, orientation `q m`.
fn rotate_imu(log: &Path, m: &Matrix3<f64>, out: &Path) {
    rotate_imu_with_tf(log, m, out, None);
}

/// [`rotate_imu`], with the IMU messages in the frame `imu_link` and, with a `parent`, a
/// `/tf_static` giving `imu_link` in it.
fn rotate_imu_with_tf(log: &Path, m: &Matrix3<f64>, out: &Path, parent: Option<&str>) {
    let tf = parent.is_some();
    let q_m = UnitQuaternion::from_matrix(m);
    let extra = parent.map(|parent| common::Extra {
        topic: "/tf_static",
        schema_name: TfMessage::TYPE_NAME,
        schema_text: TfMessage::SCHEMA_TEXT,
        data: TfMessage {
            transforms: vec![TransformStamped {
                header: Header {
                    frame_id: parent.to_owned(),
                    ..Header::default()
                },
                child_frame_id: "imu_link".to_owned(),
                transform: Transform {
                    rotation: Quaternion {
                        x: q_m.i,
                        y: q_m.j,
                        z: q_m.k,
                        w: q_m.w,
                    },
                    ..Transform::default()
                },
            }],
        }
        .encode()
        .unwrap(),
    });
    common::rewrite_log_with(
        log,
        out,
        |topic, _, data| {
            if topic != "/imu/data" {
                return data.to_vec();
            }
            let mut imu = Imu::decode(data).unwrap();
            imu.linear_acceleration = ros_v3(m.transpose() * v3(&imu.linear_acceleration));
            imu.angular_velocity = ros_v3(m.transpose() * v3(&imu.angular_velocity));
            let o = imu.orientation;
            let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(o.w, o.x, o.y, o.z))
                * q_m;
            imu.orientation = Quaternion {
                x: q.i,
                y: q.j,
                z: q.k,
                w: q.w,
            };
            if tf {
                imu.header.frame_id = "imu_link".to_owned();
            }
            imu.encode().unwrap()
        },
        extra,
    );
}

fn options(log: &Path, mounting: Rotation<Body, Body>) -> ReplayOptions {
    let mut o = ReplayOptions::new(log.to_owned());
    o.progress = false;
    o.copy_input = false;
    o.position = Some(fixed_position(42.36, -71.06, 10.0).unwrap());
    o.mounting = mounting;
    // Wide bounds: the Jackal's y bias (≈ −1.27 m/s²) lies beyond the default box.
    o.bounds.max_bias_mps2 = 5.0;
    o.bounds.max_misalignment_rad = 20f64.to_radians();
    o
}

/// `--mounting-ros=R,P,Y` named in `message` (the first one), as a rotation matrix.
fn named_ros_mounting(message: &str) -> Matrix3<f64> {
    let at = message.find("--mounting-ros=").unwrap() + "--mounting-ros=".len();
    let text: String = message[at..]
        .chars()
        .take_while(|c| c.is_ascii_digit() || matches!(c, '-' | '.' | ','))
        .collect();
    let a: Vec<f64> = text.split(',').map(|x| x.parse().unwrap()).collect();
    let r =
        Rotation::<Body, Body>::from_roll_pitch_yaw(RollPitchYaw::from_degrees(a[0], a[1], a[2]));
    *r.matrix()
}

fn angle(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    (((a * b.transpose()).trace() - 1.0) / 2.0)
        .clamp(-1.0, 1.0)
        .acos()
}

fn ros_rotation(deg: [f64; 3]) -> Matrix3<f64> {
    *Rotation::<Body, Body>::from_roll_pitch_yaw(RollPitchYaw::from_degrees(deg[0], deg[1], deg[2]))
        .matrix()
}

/// The estimate's vectors (message axes, FLU) mapped by `m` back into the unrotated axes.
fn unrotated(s: &Summary, m: &Matrix3<f64>) -> Vec<V3<f64>> {
    let e = &s.estimate;
    let mut out = vec![m * V3::from(e.bias_mps2), m * V3::from(e.misalignment_rad)];
    if let Some(g) = e.gyro_bias_radps {
        out.push(m * V3::from(g));
    }
    out
}

#[test]
fn every_rotated_jackal_is_refused_naming_the_mounting_and_fits_with_it() {
    let dir = tempfile::tempdir().unwrap();
    let reference = replay(
        &options(&common::jackal(), Rotation::identity()),
        &mut Discard,
    )
    .unwrap();
    let want = unrotated(&reference, &Matrix3::identity());
    let mut no_gyros = options(&common::jackal(), Rotation::identity());
    no_gyros.gyros = false;
    let want_no_gyros = unrotated(
        &replay(&no_gyros, &mut Discard).unwrap(),
        &Matrix3::identity(),
    );
    let rotations: Vec<(Matrix3<f64>, bool)> = axis_aligned_rotations()
        .into_iter()
        .skip(1)
        .map(|m| (m, true))
        .chain(ARBITRARY_ROS_DEG.map(|d| (ros_rotation(d), false)))
        .collect();
    assert_eq!(rotations.len(), 26);
    for (k, (m, axis_aligned)) in rotations.iter().enumerate() {
        let log = dir.path().join(format!("rotated{k}.mcap"));
        rotate_imu(&common::jackal(), m, &log);
        let e = replay(&options(&log, Rotation::identity()), &mut Discard).unwrap_err();
        assert_eq!(e.exit_code(), 65, "{e}");
        let named = named_ros_mounting(e.message());
        if *axis_aligned {
            assert!(angle(&named, m) < 1e-9, "rotation {k}: {e}");
        } else {
            // The fitted mounting within the Jackal's own disagreement of tilt (5.5°) and of
            // heading (11°, several degrees more when rotated: its odometry sees heading
            // poorly), and the axis-aligned mounting named the one nearest to it.
            let fitted = named_ros_mounting(&e.message()[e.message().find("fitted").unwrap()..]);
            assert!(angle(&fitted, m).to_degrees() < 20.0, "rotation {k}: {e}");
            let nearest = axis_aligned_rotations()
                .into_iter()
                .min_by(|a, b| angle(a, &fitted).total_cmp(&angle(b, &fitted)))
                .unwrap();
            assert!(angle(&named, &nearest) < 1e-9, "rotation {k}: {e}");
        }
        let mounting = from_ros(&Rotation::from_matrix_unchecked(*m));
        assert!((to_ros(&mounting).matrix() - m).abs().max() < 1e-12);
        // The estimate with the gyros and from specific force alone: the same in any axes
        // (the solves whiten each vector of states as a whole, theory §9.6).
        for (gyros, want) in [(true, &want), (false, &want_no_gyros)] {
            let mut opts = options(&log, mounting);
            opts.gyros = gyros;
            let got = unrotated(&replay(&opts, &mut Discard).unwrap(), m);
            assert_eq!(got.len(), want.len());
            for (g, w) in got.iter().zip(want) {
                let d = (g - w).abs().max();
                assert!(d < 1e-4, "rotation {k} (gyros {gyros}): {g:?} vs {w:?}");
            }
        }
    }
}

/// The mounting `--mounting auto` finds for `log`, as a matrix, and its 1-sigma (deg).
fn auto_mounting(log: &Path) -> (Matrix3<f64>, [f64; 3]) {
    let mut o = options(log, Rotation::identity());
    o.mounting_source = MountingSource::Auto;
    let s = replay(&o, &mut Discard).unwrap();
    assert_eq!(s.mounting.source, "auto");
    let [r, p, y] = s.mounting.roll_pitch_yaw_deg;
    let m = Rotation::<Body, Body>::from_roll_pitch_yaw(RollPitchYaw::from_degrees(r, p, y));
    (*m.matrix(), s.mounting.sigma_deg.unwrap())
}

/// The angle (deg) between two rotations, from their difference (precise near zero).
fn angle_deg(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    let d = a * b.transpose();
    let v = V3::new(
        d[(2, 1)] - d[(1, 2)],
        d[(0, 2)] - d[(2, 0)],
        d[(1, 0)] - d[(0, 1)],
    );
    (v.norm() / 2.0).atan2((d.trace() - 1.0) / 2.0).to_degrees()
}

#[test]
fn mounting_auto_finds_the_rotation_of_a_rotated_log() {
    let dir = tempfile::tempdir().unwrap();
    // The Jackal: whatever its IMU's own mounting, the rotated log's is that one turned by m.
    let (jackal, jackal_sigma) = auto_mounting(&common::jackal());
    assert!(
        jackal_sigma.iter().all(|s| s.is_finite()),
        "{jackal_sigma:?}"
    );
    // A simulated drive with roll swings: the truth is the small-angle μ, f = (I + [μ×]) f_true,
    // i.e. the mounting exp(−[μ×]) in FRD.
    let (drive, truth) = common::simulate(dir.path(), "vehicle_transfer.toml", 4);
    let [x, y, z] = common::f3(&truth["accelerometer"]["misalignment_rad"]); // FLU
    let mu = [x, -y, -z];
    let mu_mounting = *Rotation::<Body, Body>::from_matrix_unchecked(
        *nalgebra::Rotation3::from_scaled_axis(-V3::from(mu)).matrix(),
    )
    .matrix();
    // The coarse mounting, then the fine estimate on top: the horizontal bias (2 mg here) shows in
    // the coarse tilt (0.1°), the joint estimate separates them.
    let (found, sigma) = auto_mounting(&drive);
    assert!(
        angle_deg(&found, &mu_mounting) < 0.3,
        "{found:?} vs {mu_mounting:?} (σ {sigma:?})"
    );
    let mut o = options(&drive, Rotation::identity());
    o.mounting_source = MountingSource::Auto;
    let s = replay(&o, &mut Discard).unwrap();
    let [x, y, z] = s.estimate.misalignment_rad; // FLU
    let fine = *nalgebra::Rotation3::from_scaled_axis(-V3::new(x, -y, -z)).matrix();
    let total = found * fine;
    assert!(
        angle_deg(&total, &mu_mounting) < 0.1,
        "{total:?} vs {mu_mounting:?}"
    );
    for (k, deg) in [[90.0, 0.0, 0.0], [0.0, 180.0, 90.0], ARBITRARY_ROS_DEG[0]]
        .iter()
        .enumerate()
    {
        let m_ros = ros_rotation(*deg);
        let m = *from_ros(&Rotation::from_matrix_unchecked(m_ros)).matrix();
        for (name, log, base) in [
            ("jackal", common::jackal(), jackal),
            ("drive", drive.clone(), found),
        ] {
            let rotated = dir.path().join(format!("{name}{k}.mcap"));
            rotate_imu(&log, &m_ros, &rotated);
            let (got, sigma) = auto_mounting(&rotated);
            // Equal but for the tie-breaking identity pairs of the fit (1e-9 of its weight).
            let want = base * m;
            assert!(
                angle_deg(&got, &want) < 1e-4,
                "{name} {deg:?}: {got:?} vs {want:?} (σ {sigma:?})"
            );
        }
    }
}

#[test]
fn a_tf_static_transform_gives_the_mounting_without_a_flag() {
    let dir = tempfile::tempdir().unwrap();
    for (k, deg) in [[90.0, 0.0, 0.0], ARBITRARY_ROS_DEG[0]].iter().enumerate() {
        let m = ros_rotation(*deg);
        let log = dir.path().join(format!("tf{k}.mcap"));
        rotate_imu_with_tf(&common::jackal(), &m, &log, Some("base_link"));
        let mut flagged = options(&log, from_ros(&Rotation::from_matrix_unchecked(m)));
        flagged.gyros = false;
        flagged.mounting_source = MountingSource::Flag;
        let want = replay(&flagged, &mut Discard).unwrap();
        let mut plain = options(&log, Rotation::identity());
        plain.gyros = false;
        let got = replay(&plain, &mut Discard).unwrap();
        assert_eq!(got.mounting.source, "tf_static");
        assert_eq!(
            got.mounting.chain.as_deref(),
            Some(&["imu_link".to_owned(), "base_link".to_owned()][..])
        );
        for (g, w) in unrotated(&got, &m).iter().zip(&unrotated(&want, &m)) {
            assert!((g - w).abs().max() < 1e-9, "{deg:?}: {g:?} vs {w:?}");
        }
    }
    // A tree that does not reach the body is said, and the mounting stays identity.
    let log = dir.path().join("tf-miss.mcap");
    rotate_imu_with_tf(&common::jackal(), &Matrix3::identity(), &log, Some("mast"));
    let s = replay(&options(&log, Rotation::identity()), &mut Discard).unwrap();
    assert_eq!(s.mounting.source, "identity");
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("does not connect the IMU's frame imu_link to base_link")),
        "{:?}",
        s.warnings
    );
}

#[test]
fn inspect_names_the_axis_that_points_up_and_the_mounting_from_tf_static() {
    let dir = tempfile::tempdir().unwrap();
    let rolled = dir.path().join("rolled.mcap");
    rotate_imu(&common::jackal(), &ros_rotation([90.0, 0.0, 0.0]), &rolled);
    let out = common::accalign()
        .args([
            "inspect",
            "--format",
            "json",
            "--position",
            "42.36,-71.06,10",
        ])
        .arg(&rolled)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let warnings: Vec<&str> = report["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    let at_rest: Vec<&&str> = warnings
        .iter()
        .filter(|w| w.contains("at rest the IMU's +y axis (FLU) points up"))
        .collect();
    assert!(
        !at_rest.is_empty() && at_rest.iter().all(|w| w.contains("--mounting-ros=90,0,0")),
        "{warnings:?}"
    );
    assert_eq!(report["mounting"]["source"], "identity");
    let tf = dir.path().join("tf.mcap");
    rotate_imu_with_tf(
        &common::jackal(),
        &ros_rotation([90.0, 0.0, 0.0]),
        &tf,
        Some("base_link"),
    );
    let out = common::accalign()
        .args(["inspect", "--position", "42.36,-71.06,10"])
        .arg(&tf)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("mounting  tf_static imu_link → base_link: 90.00,0.00,0.00° (--mounting; ROS 90.00,0.00,0.00)"),
        "{text}"
    );
}

#[test]
fn a_simulated_car_with_its_mounting_in_tf_static_replays_without_a_flag() {
    let dir = tempfile::tempdir().unwrap();
    let (log, truth) = common::simulate(dir.path(), "car_sideways_imu.toml", 1);
    let mut o = ReplayOptions::new(log.clone());
    o.progress = false;
    o.copy_input = false;
    let s = replay(&o, &mut Discard).unwrap();
    assert_eq!(s.mounting.source, "tf_static");
    assert_eq!(
        s.mounting.chain.as_deref(),
        Some(&["imu_link".to_owned(), "base_link".to_owned()][..])
    );
    // The IMU is turned by +90° of yaw in the car (FRD); ROS sees −90° (FLU, z up).
    let [r, p, y] = s.mounting.roll_pitch_yaw_deg;
    assert!(
        r.abs() < 1e-9 && p.abs() < 1e-9 && (y - 90.0).abs() < 1e-9,
        "{:?}",
        s.mounting
    );
    assert!((s.mounting.ros_roll_pitch_yaw_deg[2] + 90.0).abs() < 1e-9);
    // The estimate is the truth's small misalignment, in the IMU message axes (FLU).
    let mu = s.estimate.misalignment_rad;
    let mu_true = common::f3(&truth["accelerometer"]["misalignment_rad"]);
    for i in 0..3 {
        let sigma = s.estimate.misalignment_sigma_rad[i].unwrap();
        assert!(
            (mu[i] - mu_true[i]).abs() < 4.0 * sigma.max(1e-4),
            "μ[{i}] {} vs {} (σ {sigma})",
            mu[i],
            mu_true[i]
        );
    }
    // Without the transform the same attitude says the IMU is turned: refused, naming it.
    let bare = dir.path().join("bare.mcap");
    common::rewrite_log(&log, &bare, |topic, _, data| {
        if topic == "/tf_static" {
            TfMessage::default().encode().unwrap()
        } else {
            data.to_vec()
        }
    });
    let e = replay(&options_plain(&bare), &mut Discard).unwrap_err();
    assert_eq!(e.exit_code(), 65);
    assert!(e.message().contains("--mounting=0,0,90"), "{e}");
}

fn options_plain(log: &Path) -> ReplayOptions {
    let mut o = ReplayOptions::new(log.to_owned());
    o.progress = false;
    o.copy_input = false;
    o
}

#[test]
fn the_imus_own_orientation_as_attitude_is_named_with_its_limits() {
    let mut o = options(&common::jackal(), Rotation::identity());
    o.overrides.attitude_topic = Some("none".into());
    o.overrides.velocity_topic = Some("none".into());
    let s = replay(&o, &mut Discard).unwrap();
    assert!(s.input.frames["attitude"].starts_with("the IMU messages' own orientation"));
    let said = s
        .warnings
        .iter()
        .find(|w| w.contains("IMU's own orientation"))
        .unwrap();
    assert!(
        said.starts_with(&format!(
            "{} of {} samples",
            s.counts.imu_compensated, s.counts.imu_compensated
        )),
        "{said}"
    );
}

/// `data` damaged in the way `seed` picks: bytes flipped, cut short, or the transform count
/// (the first sequence length after the 4-byte CDR header) made huge.
fn damage(data: &[u8], seed: u64) -> Vec<u8> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut d = data.to_vec();
    match seed % 3 {
        0 => {
            for _ in 0..rng.random_range(1..8) {
                let i = rng.random_range(0..d.len());
                d[i] ^= 1 << rng.random_range(0..8);
            }
        }
        1 => d.truncate(rng.random_range(0..d.len())),
        _ => d[4..8].copy_from_slice(&rng.random_range(2u32..u32::MAX).to_le_bytes()),
    }
    d
}

#[test]
fn damaged_transform_messages_are_refused_or_set_aside_never_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("tf.mcap");
    rotate_imu_with_tf(
        &common::jackal(),
        &ros_rotation([90.0, 0.0, 0.0]),
        &good,
        Some("base_link"),
    );
    let mut outcomes = std::collections::BTreeMap::<String, u32>::new();
    for seed in 0..45 {
        let log = dir.path().join(format!("tf-damaged{seed}.mcap"));
        common::rewrite_log(&good, &log, |topic, _, data| {
            if topic == "/tf_static" {
                damage(data, seed)
            } else {
                data.to_vec()
            }
        });
        let mut opts = options(&log, Rotation::identity());
        opts.gyros = false;
        let run = std::panic::catch_unwind(|| replay(&opts, &mut Discard));
        let outcome = match run {
            Err(_) => panic!("seed {seed}: the replay panicked"),
            Ok(Ok(s)) => s.mounting.source.to_owned(),
            Ok(Err(e)) => {
                assert_eq!(e.exit_code(), 65, "seed {seed}: {e}");
                "exit 65".to_owned()
            }
        };
        *outcomes.entry(outcome).or_default() += 1;
    }
    // a message that no longer decodes (or names other frames) leaves the IMU unrotated: the
    // mounting check refuses it; one whose damage the decoder does not see still fits
    assert!(
        outcomes
            .keys()
            .all(|k| ["exit 65", "tf_static"].contains(&k.as_str())),
        "{outcomes:?}"
    );
    assert!(
        outcomes.get("exit 65").copied().unwrap_or(0) >= 15,
        "{outcomes:?}"
    );
}
