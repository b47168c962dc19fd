//! Attitude matching against closed-form rotations (theory §12): exact increments of a body
//! swinging about all three axes, with a known mounting μ, gyro bias and time offset.
#![allow(clippy::unwrap_used)]

use accalign_core::alignment::StateSelection;
use accalign_core::frames::{Body, Ned, RollPitchYaw, Rotation, Vector};
use accalign_core::transfer::{
    AttitudeMatcher, AttitudeStep, Feedback, JointState, LagCorrelator, LagPeak, MatchOutcome,
    TransferAccumulator, TransferSelection, coning_increment, rate_increment, rotation_from_vector,
    vector_from_rotation,
};
use nalgebra::{Matrix3, Vector3};

const EARTH_RATE: f64 = 7.292115e-5;
const LAT: f64 = 0.8;

fn omega_ie() -> Vector3<f64> {
    Vector3::new(EARTH_RATE * LAT.cos(), 0.0, -EARTH_RATE * LAT.sin())
}

/// `C_b^n(t)` of the reference body: roll, pitch and yaw swings at different periods.
fn body(t: f64) -> Matrix3<f64> {
    let a = RollPitchYaw {
        roll_rad: 0.5 * (2.0 * std::f64::consts::PI * t / 3.0).sin(),
        pitch_rad: 0.2 * (2.0 * std::f64::consts::PI * t / 4.3).sin(),
        yaw_rad: 0.3 + 0.25 * (2.0 * std::f64::consts::PI * t / 7.1).sin(),
    };
    *Rotation::<Body, Ned>::from_roll_pitch_yaw(a).matrix()
}

/// `C_s^i(t)` up to a constant: the sensor `s` with `C_b^s = exp([μ×])` at a fixed place.
fn sensor_inertial(t: f64, mu: &Vector3<f64>) -> Matrix3<f64> {
    rotation_from_vector(&(omega_ie() * t)) * body(t) * rotation_from_vector(mu).transpose()
}

struct Truth {
    mu: Vector3<f64>,
    bias: Vector3<f64>,
    tau: f64,
}

/// Runs the matcher over 60 s at 100 Hz and solves for μ, b_g and δτ from attitude rows only;
/// with `feedback` the true gyro bias is removed before integration.
fn solve(truth: &Truth, feedback: bool) -> accalign_core::transfer::TransferSolution {
    let dt = 0.01;
    let mut matcher = AttitudeMatcher::new(2.0, 0.05, 0.1);
    let mut acc = TransferAccumulator::default();
    let b = Vector::<Body>::from_nalgebra(truth.bias);
    for k in 1..6000 {
        let (t0, t1) = ((k - 1) as f64 * dt, k as f64 * dt);
        let (c0, c1) = (
            sensor_inertial(t0 - truth.tau, &truth.mu),
            sensor_inertial(t1 - truth.tau, &truth.mu),
        );
        let inc = vector_from_rotation(&(c0.transpose() * c1));
        // The instantaneous rate at the sample (a message's angular_velocity), central difference.
        let h = 1e-5;
        let (ca, cb) = (
            sensor_inertial(t1 - truth.tau - h, &truth.mu),
            sensor_inertial(t1 - truth.tau + h, &truth.mu),
        );
        let rate = vector_from_rotation(&(ca.transpose() * cb)) / (2.0 * h) + truth.bias;
        let step = AttitudeStep {
            dt_s: dt,
            increment_rad: Vector::from_nalgebra(inc) + b * dt,
            rate_radps: Vector::from_nalgebra(rate),
            omega_in_radps: Vector::from_nalgebra(omega_ie()),
            reference: Rotation::from_matrix_unchecked(body(t1)),
        };
        let applied = if feedback {
            Feedback {
                gyro_bias: truth.bias,
                misalignment: truth.mu,
            }
        } else {
            Feedback::default()
        };
        if let MatchOutcome::Row { row, .. } = matcher.push(&step, &applied) {
            assert!(acc.push_attitude(&row));
        }
    }
    let sel = TransferSelection {
        accel: StateSelection {
            bias: false,
            misalignment: true,
            scale_factor: false,
        },
        gyro_bias: true,
        lever_arm: false,
        time_offset: true,
    };
    acc.solve(&sel)
}

fn group(x: &nalgebra::SVector<f64, 16>, g: JointState) -> Vector3<f64> {
    Vector3::new(x[g.index(0)], x[g.index(1)], x[g.index(2)])
}

#[test]
fn attitude_matching_recovers_mounting_gyro_bias_and_time_offset() {
    // The time offset enters to first order; what is left is of order τ² ẇ (4 ms: 1.2e-6 rad,
    // 1 ms: 8e-8 rad), which is why the replay corrects the stamps by the coarse offset first.
    for (tau, tol_mu, tol_bg, tol_tau) in [
        (0.004, 3e-6, 5e-7, 2e-7),
        (0.001, 2e-7, 5e-8, 5e-9),
        (0.0, 1e-12, 1e-12, 1e-12),
    ] {
        let truth = Truth {
            mu: Vector3::new(-0.09f64, 0.04, -0.29).map(f64::to_radians),
            bias: Vector3::new(2e-4, -1e-4, 3e-4),
            tau,
        };
        let s = solve(&truth, true);
        let mu = group(&s.x, JointState::Misalignment);
        let bg = group(&s.x, JointState::GyroBias);
        let found = s.x[JointState::TimeOffset.index(0)];
        assert!((mu - truth.mu).norm() < tol_mu, "μ {:?}", mu - truth.mu);
        assert!(
            (bg - truth.bias).norm() < tol_bg,
            "b_g {:?}",
            bg - truth.bias
        );
        assert!((found - tau).abs() < tol_tau, "τ {found} vs {tau}");
        assert!(s.observable[3..6].iter().all(|&o| o));
    }
}

#[test]
fn without_time_offset_mounting_and_bias_are_exact_to_second_order() {
    let truth = Truth {
        mu: Vector3::new(-0.09f64, 0.04, -0.29).map(f64::to_radians),
        bias: Vector3::new(2e-4, -1e-4, 3e-4),
        tau: 0.0,
    };
    // Linearised about zero, the second-order term (½ C0μ × Cμ) leaves 4e-6 rad; linearised
    // about the estimate (as the replay does with its running one) nothing is left.
    let first = group(&solve(&truth, false).x, JointState::Misalignment);
    assert!((first - truth.mu).norm() < 5e-6, "μ {:?}", first - truth.mu);
    let s = solve(&truth, true);
    let mu = group(&s.x, JointState::Misalignment);
    assert!((mu - truth.mu).norm() < 1e-9, "μ {:?}", mu - truth.mu);
    assert!(s.x[JointState::TimeOffset.index(0)].abs() < 1e-6);
}

#[test]
fn without_errors_the_estimate_is_zero() {
    let s = solve(
        &Truth {
            mu: Vector3::zeros(),
            bias: Vector3::zeros(),
            tau: 0.0,
        },
        false,
    );
    assert!(s.x.norm() < 1e-9, "{:?}", s.x);
}

#[test]
fn rotation_vector_round_trip_and_coning() {
    for v in [
        Vector3::new(1e-9, -2e-9, 3e-9),
        Vector3::new(0.3, -0.2, 0.1),
        Vector3::new(2.0, 1.0, -0.5),
    ] {
        let back = vector_from_rotation(&rotation_from_vector(&v));
        assert!(
            (back - v).norm() < 1e-15 * (1.0 + v.norm() * 10.0),
            "{v:?} → {back:?}"
        );
    }
    // A rate varying linearly over one step, ω(t) = a + (b − a) t/T, about changing axes: the
    // increment with the coning term against the product of many small rotations.
    let (a, b, dt) = (
        Vector3::new(3.0, 0.0, 0.2),
        Vector3::new(0.0, 3.0, -0.4),
        0.01,
    );
    let n = 2000;
    let mut exact = Matrix3::identity();
    for i in 0..n {
        let u = (i as f64 + 0.5) / n as f64;
        exact *= rotation_from_vector(&((a + (b - a) * u) * (dt / n as f64)));
    }
    let exact = vector_from_rotation(&exact);
    let (a, b) = (
        Vector::<Body>::from_nalgebra(a),
        Vector::<Body>::from_nalgebra(b),
    );
    let with = rate_increment(&a, &b, dt);
    let plain = (a + b) * (0.5 * dt);
    let err_with = (with.as_nalgebra() - exact).norm();
    let err_plain = (plain.as_nalgebra() - exact).norm();
    assert!(err_with < err_plain / 100.0, "{err_with} vs {err_plain}");
    // Classical coning, ω = (w cos Ωt, w sin Ωt, 0): the angle increments of two steps and the
    // exact rotation of the second; the corrected increment is much closer than the plain one.
    let (w, big, dt) = (0.5, 20.0, 0.01);
    let cone = |t: f64| Vector3::new(w * (big * t).cos(), w * (big * t).sin(), 0.0);
    let step = |t0: f64| {
        let mut rot = Matrix3::identity();
        let mut angle = Vector3::zeros();
        for i in 0..n {
            let d = cone(t0 + (i as f64 + 0.5) * dt / n as f64) * (dt / n as f64);
            rot *= rotation_from_vector(&d);
            angle += d;
        }
        (
            Vector::<Body>::from_nalgebra(angle),
            vector_from_rotation(&rot),
        )
    };
    let ((previous, _), (current, exact)) = (step(0.0), step(dt));
    let corrected = coning_increment(&previous, &current);
    let err_with = (corrected.as_nalgebra() - exact).norm();
    let err_plain = (current.as_nalgebra() - exact).norm();
    assert!(err_with < err_plain / 10.0, "{err_with} vs {err_plain}");
}

#[test]
fn lag_correlator_finds_a_known_delay() {
    let mut c = LagCorrelator::<256>::new(0.01, 0.5).unwrap();
    let signal = |t: f64| (1.3 * t).sin().abs() + 0.5 * (0.37 * t).sin() + (5.1 * t).cos() * 0.2;
    let lag = 0.137;
    for k in 0..20_000 {
        let t = k as f64 * 0.005;
        c.push(0, t, signal(t - lag));
        if k % 2 == 0 {
            c.push(1, t, signal(t));
        }
    }
    let LagPeak::Found { lag_s, correlation } = c.best_lag() else {
        panic!("no peak")
    };
    assert!((lag_s - lag).abs() < 0.003, "{lag_s}");
    assert!(correlation > 0.99);
    // A lag beyond the range shows at its edge.
    let mut far = LagCorrelator::<256>::new(0.01, 0.05).unwrap();
    for k in 0..20_000 {
        let t = k as f64 * 0.005;
        far.push(0, t, signal(t - lag));
        far.push(1, t, signal(t));
    }
    assert!(matches!(far.best_lag(), LagPeak::AtEdge(l) if (l - 0.05).abs() < 1e-12));
}

/// The correlation of [`LagCorrelator`] computed the plain way: every cell's mean kept, each
/// lag's sums over all cells of `a` in time order, the same peak rule.
fn naive_best_lag(samples: &[(usize, f64, f64)], cell_s: f64, lags: i64) -> LagPeak {
    use std::collections::BTreeMap;
    let mut cells: [BTreeMap<i64, (f64, u32)>; 2] = Default::default();
    let mut newest = [i64::MIN; 2];
    for &(series, t, v) in samples {
        let cell = (t / cell_s).floor() as i64;
        if cell < newest[series] {
            continue;
        }
        newest[series] = cell;
        let c = cells[series].entry(cell).or_insert((0.0, 0));
        c.0 += v;
        c.1 += 1;
    }
    let mean = |series: usize, cell: i64| cells[series].get(&cell).map(|c| c.0 / f64::from(c.1));
    let last = newest[0].min(newest[1]) - lags;
    let rho: Vec<f64> = (0..=2 * lags)
        .map(|l| {
            let mut s = [0.0f64; 6];
            for (&k, _) in cells[0].range(..=last) {
                if let (Some(a), Some(b)) = (mean(0, k), mean(1, k - l + lags)) {
                    for (acc, v) in s.iter_mut().zip([a * b, a, b, a * a, b * b, 1.0]) {
                        *acc += v;
                    }
                }
            }
            let [ab, a, b, aa, bb, n] = s;
            let den = ((aa - a * a / n) * (bb - b * b / n)).sqrt();
            if n > 10.0 && den > 0.0 {
                (ab - a * b / n) / den
            } else {
                f64::NAN
            }
        })
        .collect();
    let (best, peak) = rho
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, r)| r.is_finite())
        .max_by(|x, y| x.1.total_cmp(&y.1))
        .unwrap();
    let lag = |l: f64| (l - lags as f64) * cell_s;
    if best == 0 || best + 1 == rho.len() {
        return LagPeak::AtEdge(lag(best as f64));
    }
    let (r0, r2) = (rho[best - 1], rho[best + 1]);
    let den = r0 - 2.0 * peak + r2;
    let shift = if den < 0.0 {
        0.5 * (r0 - r2) / den
    } else {
        0.0
    };
    LagPeak::Found {
        lag_s: lag(best as f64 + shift),
        correlation: peak,
    }
}

#[test]
fn lag_correlator_equals_the_plain_correlation_to_the_bit() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let signal = |t: f64| (1.3 * t).sin().abs() + 0.5 * (0.37 * t).sin() + (5.1 * t).cos() * 0.2;
    // Two series at different rates with noise, gaps in each (shorter than the ring: a longer
    // one-sided gap lets the ring drop cells the plain way keeps), late values (dropped).
    let mut samples = Vec::new();
    for k in 0..60_000 {
        let t = k as f64 * 0.005;
        let gap_a = (40.0..41.0).contains(&t) || (150.0..150.3).contains(&t);
        let gap_b = (80.0..81.5).contains(&t) || (200.0..200.07).contains(&t);
        if !gap_a {
            samples.push((0, t, signal(t - 0.21) + rng.random_range(-0.05..0.05)));
        }
        if k % 3 == 0 && !gap_b {
            samples.push((1, t + 0.001, signal(t) + rng.random_range(-0.05..0.05)));
        }
        if k % 997 == 0 {
            samples.push((1, t - 2.0, 5.0));
        }
    }
    let mut c = LagCorrelator::<256>::new(0.01, 0.5).unwrap();
    for &(series, t, v) in &samples {
        c.push(series, t, v);
    }
    let got = c.best_lag();
    assert_eq!(got, naive_best_lag(&samples, 0.01, 50));
    let LagPeak::Found { lag_s, .. } = got else {
        panic!("{got:?}")
    };
    assert!((lag_s - 0.21).abs() < 0.005, "{lag_s}");
}
