//! The alignment estimator recovers known bias and misalignment from synthetic readings
//! (conventions §3, §5), within its own 3-sigma, and flags what the motion cannot observe.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

use accalign_core::alignment::{AlignmentAccumulator, AlignmentBounds, StateSelection};
use accalign_core::frames::{Body, Ned, RollPitchYaw, Rotation, Vector};
use rand::{Rng, SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, Normal};

const G: f64 = 9.80665;

/// Readings of a triad with bias `b` and misalignment `mu` at the attitudes `attitudes`,
/// white noise `sigma` (m/s²). Returns the accumulator of `y = f_meas − f_true`.
fn accumulate(
    b: [f64; 3],
    mu: [f64; 3],
    attitudes: &[(f64, f64, f64)],
    sigma: f64,
) -> AlignmentAccumulator {
    let mut rng = StdRng::seed_from_u64(7);
    let noise = Normal::new(0.0, sigma).unwrap();
    let (b, mu) = (
        Vector::<Body>::new(b[0], b[1], b[2]),
        Vector::<Body>::new(mu[0], mu[1], mu[2]),
    );
    let mut acc = AlignmentAccumulator::new();
    for &(roll, pitch, yaw) in attitudes {
        let c_nb: Rotation<Ned, Body> = Rotation::<Body, Ned>::from_roll_pitch_yaw(RollPitchYaw {
            roll_rad: roll,
            pitch_rad: pitch,
            yaw_rad: yaw,
        })
        .inverse();
        let f_true = c_nb * Vector::<Ned>::new(0.0, 0.0, -G);
        let n = Vector::new(
            noise.sample(&mut rng),
            noise.sample(&mut rng),
            noise.sample(&mut rng),
        );
        let f_meas = f_true + mu.cross(&f_true) + b + n;
        assert!(acc.push(&(f_meas - f_true), &f_true));
    }
    acc
}

fn swinging(n: usize) -> Vec<(f64, f64, f64)> {
    let mut rng = StdRng::seed_from_u64(3);
    (0..n)
        .map(|_| {
            (
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.2..0.2),
                rng.random_range(0.0..std::f64::consts::TAU),
            )
        })
        .collect()
}

#[test]
fn recovers_bias_and_misalignment_within_three_sigma() {
    let b = [0.02, -0.01, 0.005];
    let mu = [1e-3, -5e-4, 2e-3];
    let acc = accumulate(b, mu, &swinging(20_000), 0.01);
    let est = acc.solve_unconstrained(&StateSelection::default());
    let truth = [b[0], b[1], b[2], mu[0], mu[1], mu[2]];
    let (x, sigma, observable) = (est.states(), est.sigmas(), est.observability());
    for (i, want) in truth.iter().enumerate() {
        assert!(observable[i], "state {i} should be observable");
        let err = (x[i] - want).abs();
        assert!(
            err < 3.0 * sigma[i],
            "state {i}: err {err:e} vs 3σ {:e}",
            3.0 * sigma[i]
        );
        assert!(
            sigma[i] < 1e-3,
            "state {i}: σ {:e} too large for 20k samples",
            sigma[i]
        );
    }
    assert_eq!(est.bias.value, [x[0], x[1], x[2]]);
    assert_eq!(est.misalignment.sigma, [sigma[3], sigma[4], sigma[5]]);
    for r in est.residual_rms_mps2 {
        assert!((r - 0.01).abs() < 5e-4, "residual rms {r} vs noise 0.01");
    }
}

#[test]
fn level_static_data_cannot_separate_yaw_or_horizontal_bias() {
    // One attitude only: b_x ↔ μ_y and b_y ↔ μ_x are collinear, and μ_z has no lever.
    let acc = accumulate(
        [0.01, 0.0, 0.0],
        [0.0; 3],
        &vec![(0.0, 0.0, 0.0); 1000],
        1e-3,
    );
    let est = acc.solve_unconstrained(&StateSelection::default());
    assert_eq!(est.bias.observable, [false, false, true]);
    assert_eq!(est.misalignment.observable, [false; 3]);
    assert!(est.misalignment.sigma[0].is_nan() && est.misalignment.value[2] == 0.0);
    assert!(est.bias.value[2].abs() < 1e-4);
}

#[test]
fn bounded_solve_matches_unconstrained_inside_and_clamps_outside() {
    let acc = accumulate(
        [0.02, -0.01, 0.005],
        [1e-3, -5e-4, 2e-3],
        &swinging(5_000),
        0.01,
    );
    let sel = StateSelection::default();
    let free = acc.solve_unconstrained(&sel);
    let wide = AlignmentBounds {
        max_bias_mps2: 1.0,
        max_misalignment_rad: 0.1,
        max_scale_factor_error: 0.01,
    };
    let bounded = acc.solve_bounded(&sel, &wide).unwrap();
    for i in 0..6 {
        assert!(
            (bounded.estimate.states()[i] - free.states()[i]).abs() < 1e-7,
            "state {i}"
        );
        assert_eq!(bounded.active[i], None);
    }
    let tight = AlignmentBounds {
        max_misalignment_rad: 1e-3,
        ..wide
    };
    let clamped = acc.solve_bounded(&sel, &tight).unwrap();
    assert_eq!(
        clamped.active[5],
        Some(true),
        "μ_z = 2e-3 exceeds the 1e-3 bound"
    );
    assert!((clamped.estimate.misalignment.value[2] - 1e-3).abs() < 1e-8);
}

#[test]
fn non_finite_samples_are_refused() {
    let mut acc = AlignmentAccumulator::new();
    let f = Vector::<Body>::new(0.0, 0.0, -G);
    assert!(!acc.push(&Vector::new(f64::NAN, 0.0, 0.0), &f));
    assert_eq!(acc.count(), 0);
}

/// One run of `n` samples whose noise is held over `hold` samples: the estimate, its naive σ
/// and its batch-sandwich σ (batches of 400).
fn correlated_run(seed: u64, n: usize, hold: usize) -> ([f64; 9], [f64; 9], [f64; 9]) {
    use accalign_core::alignment::BatchScores;
    let mut rng = StdRng::seed_from_u64(seed);
    let noise = Normal::new(0.0, 0.01).unwrap();
    let mut acc = AlignmentAccumulator::new();
    let mut samples = Vec::with_capacity(n);
    let mut held = Vector::<Body>::zeros();
    for (i, &(roll, pitch, yaw)) in swinging(n).iter().enumerate() {
        let c_nb = Rotation::<Body, Ned>::from_roll_pitch_yaw(RollPitchYaw {
            roll_rad: roll,
            pitch_rad: pitch,
            yaw_rad: yaw,
        })
        .inverse();
        let f = c_nb * Vector::<Ned>::new(0.0, 0.0, -G);
        if i % hold == 0 {
            held = Vector::new(
                noise.sample(&mut rng),
                noise.sample(&mut rng),
                noise.sample(&mut rng),
            );
        }
        acc.push(&held, &f);
        samples.push((held, f));
    }
    let sel = StateSelection::default();
    let est = acc.solve_unconstrained(&sel);
    let mut scores = BatchScores::default();
    for (i, (y, f)) in samples.iter().enumerate() {
        scores.push(&est, y, f);
        if i % 400 == 399 {
            scores.end_batch();
        }
    }
    (est.states(), est.sigmas(), scores.sigma(&acc, &est, &sel))
}

#[test]
fn batch_sandwich_sigma_matches_the_monte_carlo_spread_of_correlated_noise() {
    // Truth is zero; the spread of 60 estimates is the reference. Noise held over 25 samples
    // makes the naive σ (white assumption) too small; the sandwich must follow the spread.
    let runs: Vec<_> = (0..60)
        .map(|seed| correlated_run(100 + seed, 12_000, 25))
        .collect();
    for i in [2usize, 3, 4, 5] {
        let spread = (runs.iter().map(|r| r.0[i] * r.0[i]).sum::<f64>() / runs.len() as f64).sqrt();
        let naive = runs.iter().map(|r| r.1[i]).sum::<f64>() / runs.len() as f64;
        let robust = runs.iter().map(|r| r.2[i]).sum::<f64>() / runs.len() as f64;
        assert!(
            (robust / spread - 1.0).abs() < 0.3,
            "state {i}: sandwich {robust:e} vs spread {spread:e}"
        );
        // A bias sees the held noise undiluted (its Jacobian is constant): the white-noise σ is
        // ≈ 5× too small there. Rotations see it through random attitudes, which decorrelate.
        if i == 2 {
            assert!(
                naive < 0.4 * spread,
                "bias_z: naive {naive:e} should underestimate {spread:e}"
            );
        }
    }
    // White noise: the sandwich agrees with the usual σ.
    let (_, naive, robust) = correlated_run(1, 12_000, 1);
    for i in 0..6 {
        assert!(
            (robust[i] / naive[i] - 1.0).abs() < 0.25,
            "white, state {i}: {} vs {}",
            robust[i],
            naive[i]
        );
    }
}
