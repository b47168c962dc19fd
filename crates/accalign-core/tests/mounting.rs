//! The mounting fit (theory §13) on synthetic specific forces with a known rotation.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

use accalign_core::frames::{Body, RollPitchYaw, Rotation, Vector};
use accalign_core::mounting::{MountingFit, axis_aligned_rotations};
use nalgebra::Matrix3;

fn rotation(roll: f64, pitch: f64, yaw: f64) -> Rotation<Body, Body> {
    Rotation::from_roll_pitch_yaw(RollPitchYaw::from_degrees(roll, pitch, yaw))
}

/// The angle of the rotation `a bᵀ` (rad).
fn angle_between(a: &Rotation<Body, Body>, b: &Rotation<Body, Body>) -> f64 {
    let m = a.matrix() * b.matrix().transpose();
    ((m.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos()
}

/// A deterministic pseudo-random number in [−1, 1).
fn noise(k: u64) -> f64 {
    let x = k.wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(17) ^ 0xD1B5_4A32_D192_ED03;
    (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

#[test]
fn the_24_axis_aligned_rotations_are_distinct_proper_rotations() {
    let all = axis_aligned_rotations();
    assert_eq!(all[0], Matrix3::identity());
    for (i, a) in all.iter().enumerate() {
        assert!((a.transpose() * a - Matrix3::identity()).abs().max() == 0.0);
        assert_eq!(a.determinant(), 1.0);
        for b in &all[..i] {
            assert_ne!(a, b);
        }
    }
}

#[test]
fn a_rotated_imu_at_rest_gives_its_tilt_and_the_smallest_axis_aligned_rotation() {
    // At rest, level: the expected specific force is "up", (0, 0, −g) in FRD; the IMU reads
    // f = R e with R a roll of 90°.
    let g = 9.80665;
    let r_true = rotation(90.0, 0.0, 0.0);
    let mut fit = MountingFit::default();
    for k in 0..1000 {
        let e = Vector::<Body>::new(0.0, 0.0, -g);
        let w = Vector::new(noise(3 * k), noise(3 * k + 1), noise(3 * k + 2)) * 0.01;
        fit.push(&(r_true.apply(&e) + w), &e);
    }
    assert!((fit.mean_angle_rad().unwrap().to_degrees() - 90.0).abs() < 0.01);
    let nearest = fit.nearest_axis_aligned();
    assert!(
        angle_between(&nearest, &r_true) < 1e-12,
        "{:?}",
        nearest.matrix()
    );
    let r = fit.rotation().unwrap();
    // The tilt is found; the rotation about the vertical (z of the nominal axes) is unseen and
    // stays minimal.
    assert!(angle_between(&r.rotation, &r_true) < 1e-3);
    assert!(r.sigma_rad[0] < 1e-4 && r.sigma_rad[1] < 1e-4);
    assert!(r.sigma_rad[2].is_infinite(), "{:?}", r.sigma_rad);
    assert!((r.residual_rms_mps2 - 0.01 / 3f64.sqrt()).abs() < 0.002);
}

#[test]
fn varied_specific_force_gives_the_whole_rotation_within_its_sigma() {
    let r_true = rotation(30.0, -20.0, 75.0);
    let mut fit = MountingFit::default();
    for k in 0..5000 {
        let t = k as f64 * 0.01;
        // Gravity plus horizontal accelerations of a few m/s², in changing directions.
        let e = Vector::<Body>::new(3.0 * (0.7 * t).sin(), 2.0 * (0.3 * t).cos(), -9.8);
        let w = Vector::new(noise(3 * k), noise(3 * k + 1), noise(3 * k + 2)) * 0.05;
        fit.push(&(r_true.apply(&e) + w), &e);
    }
    let r = fit.rotation().unwrap();
    let err = angle_between(&r.rotation, &r_true);
    let sigma = r.sigma_rad.iter().copied().fold(0.0, f64::max);
    assert!(
        err < 4.0 * sigma && sigma < 1e-3,
        "error {err:e}, σ {:?}",
        r.sigma_rad
    );
    // The nearest axis-aligned rotation of a 30°/−20°/75° mounting is the 90° yaw.
    let nearest = fit.nearest_axis_aligned();
    assert!(angle_between(&nearest, &rotation(0.0, 0.0, 90.0)) < 1e-12);
    let mut halves = (MountingFit::default(), MountingFit::default());
    for k in 0..10u64 {
        let e = Vector::<Body>::new(k as f64, 1.0, -9.8);
        let f = r_true.apply(&e);
        if k % 2 == 0 {
            &mut halves.0
        } else {
            &mut halves.1
        }
        .push(&f, &e);
    }
    halves.0.merge(&halves.1);
    assert_eq!(halves.0.count(), 10);
    assert!(angle_between(&halves.0.rotation().unwrap().rotation, &r_true) < 1e-9);
}
