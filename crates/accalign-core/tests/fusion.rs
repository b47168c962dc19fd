//! The fusion of many logs' estimates (theory §14) against closed forms and a joint least
//! squares over all logs' rows solved independently.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

use accalign_core::fusion::{CHI2_99, Contribution, FUSED_STATES, Fusion};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use rand::{Rng, SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, StandardNormal};

const NAN: f64 = f64::NAN;

fn diagonal(x: [f64; FUSED_STATES], sigma: [f64; FUSED_STATES], shared: bool) -> Contribution {
    let corr = core::array::from_fn(|i| core::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }));
    Contribution::new(x, sigma, corr, shared)
}

#[test]
fn two_logs_give_the_inverse_variance_mean() {
    let a = diagonal(
        [0.1, 0.2, 0.3, 1e-3, 2e-3, NAN],
        [0.01, 0.01, 0.01, 1e-4, 2e-4, NAN],
        false,
    );
    let b = diagonal(
        [9.0, 9.0, 9.0, 2e-3, 1e-3, 5e-3],
        [0.02, 0.02, 0.02, 2e-4, 2e-4, 1e-3],
        false,
    );
    let mut f = Fusion::default();
    f.add(&a);
    f.add(&b);
    let e = f.estimate();
    // the biases are per log: not fused
    assert!(e.x[..3].iter().all(|v| v.is_nan()));
    let w = [1e8, 2.5e7];
    let mean = (w[0] * 1e-3 + w[1] * 2e-3) / (w[0] + w[1]);
    assert!((e.x[3] - mean).abs() < 1e-15, "{}", e.x[3]);
    assert!((e.sigma[3] - (w[0] + w[1]).powf(-0.5)).abs() < 1e-15);
    assert!((e.x[4] - 1.5e-3).abs() < 1e-15);
    // only the second log sees yaw
    assert!((e.x[5] - 5e-3).abs() < 1e-15 && (e.sigma[5] - 1e-3).abs() < 1e-15);
    // the first against the second: d = −1e-3 and +1e-3, χ² = Σ d² / (σ_a² + σ_b²)
    let c = f.consistency(&a);
    assert_eq!(c.dof, 2);
    let chi2 = 1e-6 / (1e-8 + 4e-8) + 1e-6 / (4e-8 + 4e-8);
    assert!((c.chi2 - chi2).abs() < 1e-9 * chi2, "{} {chi2}", c.chi2);
    assert!(c.flagged);
    assert!((c.misalignment_angle_rad() - 2f64.sqrt() * 1e-3).abs() < 1e-15);
}

#[test]
fn the_quantiles_are_those_of_chi2() {
    // two degrees of freedom: P(χ² > q) = exp(−q/2)
    assert!((CHI2_99[1] - (-2.0 * 0.01f64.ln())).abs() < 1e-6);
    // one: the square of the normal quantile 2.5758293035489
    assert!((CHI2_99[0] - 2.575_829_303_548_9f64.powi(2)).abs() < 1e-6);
    assert!(CHI2_99.windows(2).all(|w| w[0] < w[1]));
}

/// Rows `y = b + μ × f + noise` of one log with its own bias, `f` tilting about x and y.
fn log_rows(
    rng: &mut StdRng,
    bias: Vector3<f64>,
    mu: Vector3<f64>,
) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    (0..200)
        .map(|_| {
            let f = Vector3::new(
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                -9.8,
            );
            let noise = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0) * 0.02);
            (f, bias + mu.cross(&f) + noise)
        })
        .collect()
}

/// The Jacobian of `b + μ × f` on (b, μ), 3 × 6.
fn jacobian(f: &Vector3<f64>) -> [[f64; 6]; 3] {
    let skew = Matrix3::new(0.0, f.z, -f.y, -f.z, 0.0, f.x, f.y, -f.x, 0.0);
    core::array::from_fn(|r| {
        core::array::from_fn(|c| {
            if c < 3 {
                f64::from(r == c)
            } else {
                skew[(r, c - 3)]
            }
        })
    })
}

/// Least squares of `rows` with `states` columns; `col(log, k)` the column of state k (of 6).
fn least_squares(
    logs: &[Vec<(Vector3<f64>, Vector3<f64>)>],
    states: usize,
    col: impl Fn(usize, usize) -> usize,
) -> (DVector<f64>, DMatrix<f64>) {
    let n: usize = logs.iter().map(|l| 3 * l.len()).sum();
    let mut a = DMatrix::zeros(n, states);
    let mut y = DVector::zeros(n);
    let mut row = 0;
    for (i, log) in logs.iter().enumerate() {
        for (f, obs) in log {
            let j = jacobian(f);
            for r in 0..3 {
                for (k, v) in j[r].iter().enumerate() {
                    a[(row, col(i, k))] = *v;
                }
                y[row] = obs[r];
                row += 1;
            }
        }
    }
    let h = a.transpose() * &a;
    let p = h.clone().try_inverse().unwrap();
    (&p * a.transpose() * y, p)
}

fn contribution(x: &DVector<f64>, p: &DMatrix<f64>, shared: bool) -> Contribution {
    let sigma: [f64; 6] = core::array::from_fn(|i| p[(i, i)].sqrt());
    let corr =
        core::array::from_fn(|i| core::array::from_fn(|j| p[(i, j)] / (sigma[i] * sigma[j])));
    Contribution::new(core::array::from_fn(|i| x[i]), sigma, corr, shared)
}

#[test]
fn fusion_equals_the_joint_solve_of_all_rows() {
    let mut rng = StdRng::seed_from_u64(7);
    let mu = Vector3::new(1e-3, -2e-3, 3e-3);
    let logs: Vec<_> = (0..5)
        .map(|i| log_rows(&mut rng, Vector3::new(0.01 * i as f64, -0.02, 0.03), mu))
        .collect();
    for shared in [false, true] {
        let mut fusion = Fusion::default();
        for log in &logs {
            let (x, p) = least_squares(std::slice::from_ref(log), 6, |_, k| k);
            fusion.add(&contribution(&x, &p, shared));
        }
        let e = fusion.estimate();
        // all rows at once: one μ, and one bias per log or a shared one
        let (x, p) = if shared {
            least_squares(&logs, 6, |_, k| k)
        } else {
            least_squares(&logs, 3 + 3 * logs.len(), |i, k| {
                if k < 3 { 3 + 3 * i + k } else { k - 3 }
            })
        };
        let (mu_at, x_mu) = if shared {
            (3, x.rows(3, 3))
        } else {
            (0, x.rows(0, 3))
        };
        for a in 0..3 {
            assert!(
                (e.x[3 + a] - x_mu[a]).abs() < 1e-12,
                "shared {shared}: {} {}",
                e.x[3 + a],
                x_mu[a]
            );
            let s = p[(mu_at + a, mu_at + a)].sqrt();
            assert!((e.sigma[3 + a] - s).abs() < 1e-9 * s);
        }
        if shared {
            assert!((e.x[0] - x[0]).abs() < 1e-12);
        }
    }
}

#[test]
fn consistent_logs_are_flagged_one_time_in_a_hundred() {
    let mut rng = StdRng::seed_from_u64(11);
    let (mut flagged, mut tests) = (0, 0);
    for _ in 0..400 {
        let logs: Vec<Contribution> = (0..5)
            .map(|_| {
                let s: [f64; 6] = core::array::from_fn(|_| rng.random_range(0.5..2.0));
                let x = core::array::from_fn(|i| s[i] * gauss(&mut rng));
                diagonal(x, s, true)
            })
            .collect();
        let mut f = Fusion::default();
        logs.iter().for_each(|c| f.add(c));
        for c in &logs {
            let k = f.consistency(c);
            assert_eq!(k.dof, 6);
            flagged += usize::from(k.flagged);
            tests += 1;
        }
    }
    let rate = flagged as f64 / tests as f64;
    assert!((0.004..0.02).contains(&rate), "false alarms {rate}");
}

fn gauss(rng: &mut StdRng) -> f64 {
    StandardNormal.sample(rng)
}
