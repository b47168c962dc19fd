//! Multi-position calibration (conventions §3): a simulated session — a known `TriadErrors`
//! applied to gravity at well-spread poses, with noise — is recovered within 3 sigma; too few
//! or too alike poses are refused; bounds hold; both gauges fit.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

use accalign_core::calibration_multi::{
    CalibrationBounds, MultiPositionError, MultiPositionOptions, OffDiagonal, Pose,
    calibrate_multi_position, pose_conditioning,
};
use accalign_core::frames::{Body, Vector};
use accalign_core::sensor::{NonOrthogonality, TriadErrors};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};

const G: f64 = 9.8102;

/// A triad like the `static_calibration` scenario's: biases of mg, scale errors of 100s of
/// ppm, a mounting rotation of 0.1° and non-orthogonality of 0.01–0.02°.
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

/// The 6 axis poses (each axis up and down).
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

/// The 8 corner poses (every axis 54.7° from the vertical).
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

/// Poses of `truth` at the directions (true f = γ u), each a mean of `samples` readings with
/// white noise `sigma` (m/s²) per axis, from the seeded generator.
fn session(
    t: &TriadErrors,
    dirs: &[Vector3<f64>],
    sigma: f64,
    samples: usize,
    seed: u64,
) -> Vec<Pose> {
    let mut rng = StdRng::seed_from_u64(seed);
    let se = sigma / (samples as f64).sqrt();
    let noise = Normal::new(0.0, se).unwrap();
    dirs.iter()
        .map(|u| {
            let f = t.measure(&Vector::<Body>::from_nalgebra(u * G));
            let n = Vector::new(
                noise.sample(&mut rng),
                noise.sample(&mut rng),
                noise.sample(&mut rng),
            );
            Pose {
                mean_f_mps2: f + n,
                sigma_mps2: se,
            }
        })
        .collect()
}

fn fourteen() -> Vec<Vector3<f64>> {
    let mut d = axis_directions();
    d.extend(corner_directions());
    d
}

#[test]
fn fourteen_noisy_poses_recover_the_truth_within_three_sigma() {
    let t = truth();
    for gauge in [OffDiagonal::Symmetric, OffDiagonal::LowerTriangular] {
        let want = gauge.parameters(&gauge.equivalent(&t).unwrap());
        let opts = MultiPositionOptions {
            off_diagonal: gauge,
            ..Default::default()
        };
        for seed in 0..5 {
            // 50 µg/√Hz at 100 Hz over 60 s: σ per sample 4.9e-3 m/s².
            let poses = session(&t, &fourteen(), 4.9e-3, 6000, seed);
            let fit = calibrate_multi_position(&poses, G, &opts).unwrap();
            assert!(fit.converged, "{fit:?}");
            assert!(fit.active_bounds.is_empty());
            assert_eq!(fit.redundancy, 5);
            for (i, w) in want.iter().enumerate() {
                let err = fit.parameters[i] - w;
                assert!(
                    err.abs() <= 3.0 * fit.sigma[i],
                    "{gauge:?} seed {seed} {}: error {err:e} > 3σ = {:e}",
                    fit.parameter_names()[i],
                    3.0 * fit.sigma[i]
                );
                assert!(
                    fit.sigma[i] > 0.0 && fit.sigma[i] < 1e-4,
                    "{}",
                    fit.sigma[i]
                );
            }
            assert!(
                fit.conditioning.condition_number < 100.0,
                "{:?}",
                fit.conditioning
            );
        }
    }
}

#[test]
fn the_sigmas_are_honest_over_many_sessions() {
    // The normalised errors of 40 sessions have unit rms (within sampling scatter).
    let t = truth();
    let want = OffDiagonal::Symmetric.parameters(&OffDiagonal::Symmetric.equivalent(&t).unwrap());
    let (mut sum, mut count) = (0.0, 0.0);
    for seed in 100..140 {
        let poses = session(&t, &fourteen(), 4.9e-3, 6000, seed);
        let fit = calibrate_multi_position(&poses, G, &MultiPositionOptions::default()).unwrap();
        for (i, w) in want.iter().enumerate() {
            let z = (fit.parameters[i] - w) / fit.sigma[i];
            sum += z * z;
            count += 1.0;
        }
    }
    let rms = (sum / count).sqrt();
    assert!((0.7..1.3).contains(&rms), "rms of normalised errors {rms}");
}

#[test]
fn the_corrected_readings_have_the_magnitude_of_gravity() {
    let t = truth();
    let poses = session(&t, &fourteen(), 0.0, 1, 0);
    let fit = calibrate_multi_position(&poses, G, &MultiPositionOptions::default()).unwrap();
    let c = fit.errors.correction().unwrap();
    for u in [
        Vector3::new(0.3, -0.5, 0.812404).normalize(),
        Vector3::new(-0.9, 0.1, 0.2).normalize(),
    ] {
        let raw = t.measure(&Vector::from_nalgebra(u * G));
        let e = c.apply(&raw).norm() - G;
        assert!(e.abs() < 1e-9, "{e:e} {fit:?}");
    }
    assert!(fit.residual_rms_mps2() < 1e-9);
}

#[test]
fn fewer_than_nine_poses_are_refused() {
    let t = truth();
    let poses = session(&t, &corner_directions(), 4.9e-3, 6000, 1);
    match calibrate_multi_position(&poses, G, &MultiPositionOptions::default()) {
        Err(MultiPositionError::TooFewPoses {
            found: 8,
            needed: 9,
        }) => {}
        other => panic!("{other:?}"),
    }
    let msg = MultiPositionError::TooFewPoses {
        found: 1,
        needed: 9,
    }
    .to_string();
    assert!(
        msg.contains("at least 9") && msg.contains("found 1"),
        "{msg}"
    );
}

#[test]
fn poses_all_alike_are_refused_naming_what_is_missing() {
    let t = truth();
    // Twelve poses within a few degrees of z up.
    let dirs: Vec<Vector3<f64>> = (0..12)
        .map(|k| {
            let a = k as f64 * 0.5;
            Vector3::new(0.05 * a.cos(), 0.05 * a.sin(), -1.0).normalize()
        })
        .collect();
    let poses = session(&t, &dirs, 4.9e-3, 6000, 2);
    let err = calibrate_multi_position(&poses, G, &MultiPositionOptions::default()).unwrap_err();
    let MultiPositionError::PosesTooAlike { conditioning, .. } = &err else {
        panic!("{err:?}")
    };
    assert!(conditioning.condition_number > 1e3);
    assert!(conditioning.scatter_eigenvalues[0] < 0.01);
    assert!(conditioning.mean_direction_norm > 0.99);
    let msg = err.to_string();
    assert!(
        msg.contains("too alike") && msg.contains("Add poses"),
        "{msg}"
    );
}

#[test]
fn axis_poses_only_leave_the_off_diagonal_terms_unseen() {
    // Each axis up and down, three times (12 poses), but never between the axes.
    let t = truth();
    let dirs: Vec<Vector3<f64>> = axis_directions().into_iter().cycle().take(12).collect();
    let poses = session(&t, &dirs, 4.9e-3, 6000, 3);
    let c = pose_conditioning(&poses, G, OffDiagonal::Symmetric).unwrap();
    assert!(c.condition_number > 1e3, "{c:?}");
    assert!(c.weakest.iter().any(|n| n.starts_with("N_")), "{c:?}");
    let err = calibrate_multi_position(&poses, G, &MultiPositionOptions::default()).unwrap_err();
    assert!(err.to_string().contains("between the axes"), "{err}");
}

#[test]
fn nine_well_spread_poses_are_enough_without_redundancy() {
    let t = truth();
    let mut dirs = axis_directions();
    dirs.extend(corner_directions().into_iter().take(3));
    let poses = session(&t, &dirs, 4.9e-3, 6000, 4);
    let fit = calibrate_multi_position(&poses, G, &MultiPositionOptions::default()).unwrap();
    assert_eq!(fit.redundancy, 0);
    assert!(fit.chi2_per_dof.is_none());
    assert!(fit.residual_rms_mps2() < 1e-8, "exact fit with 9 equations");
}

#[test]
fn bounds_hold_and_are_reported() {
    let t = truth();
    let poses = session(&t, &fourteen(), 4.9e-3, 6000, 5);
    let opts = MultiPositionOptions {
        bounds: CalibrationBounds {
            max_bias_mps2: 0.01,
            ..Default::default()
        },
        ..Default::default()
    };
    let fit = calibrate_multi_position(&poses, G, &opts).unwrap();
    let b = fit.errors.bias_mps2.to_array();
    assert!(b.iter().all(|v| v.abs() <= 0.01 * (1.0 + 1e-6)), "{b:?}");
    // b_y = −0.0196 wants beyond −0.01: its lower bound is active.
    assert!(
        fit.active_bounds.contains(&(1, false)),
        "{:?}",
        fit.active_bounds
    );
}

#[test]
fn invalid_inputs_are_errors_not_panics() {
    let t = truth();
    let mut poses = session(&t, &fourteen(), 4.9e-3, 6000, 6);
    assert!(calibrate_multi_position(&poses, 0.0, &MultiPositionOptions::default()).is_err());
    poses[3].mean_f_mps2 = Vector::new(f64::NAN, 0.0, 0.0);
    assert!(matches!(
        calibrate_multi_position(&poses, G, &MultiPositionOptions::default()),
        Err(MultiPositionError::Invalid(_))
    ));
}
