//! The restricted solve (theory §9.6): the same estimate in any axes of the triad, the
//! minimum-norm solution on the observable subspace, and the bounded problem's minimiser.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

use accalign_core::lsq::Restricted;
use nalgebra::{Rotation3, SMatrix, SVector, Vector3};
use rand::{Rng, SeedableRng, rngs::StdRng};

const N: usize = 9;
/// bias, misalignment as vectors, three scalars
const GROUPS: [usize; N] = [0, 0, 0, 1, 1, 1, 2, 3, 4];

/// `J`: rows of `y = b + μ × f + c·(w, u, v)` for random `f`, and a scalar that follows one
/// component of f (so that the scalars are not rotated).
fn information(rng: &mut StdRng, tilt: f64) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
    let mut h = SMatrix::zeros();
    let mut g = SVector::zeros();
    let x_true = SVector::<f64, N>::from_fn(|i, _| 0.01 * (i as f64 + 1.0));
    for _ in 0..300 {
        let mut horizontal = || {
            if tilt > 0.0 {
                rng.random_range(-tilt..tilt)
            } else {
                0.0
            }
        };
        let f = Vector3::new(horizontal(), horizontal(), -9.8);
        let scal = [
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ];
        for (axis, scalar) in scal.iter().enumerate() {
            let e = Vector3::ith(axis, 1.0);
            let m = f.cross(&e);
            let j = SVector::<f64, N>::from_fn(|k, _| match k {
                0..=2 => f64::from(k == axis),
                3..=5 => m[k - 3],
                _ if k - 6 == axis => *scalar,
                _ => 0.0,
            });
            let y = (j.transpose() * x_true)[0] + 1e-3 * rng.random_range(-1.0..1.0);
            h += j * j.transpose();
            g += j * y;
        }
    }
    (h, g)
}

/// The block-diagonal map of a rotation of the triad on (b, μ) and identity on the scalars.
fn turn(r: &Rotation3<f64>) -> SMatrix<f64, N, N> {
    let m = r.matrix();
    SMatrix::from_fn(|i, j| match (i / 3, j / 3) {
        (a, b) if a == b && a < 2 => m[(i % 3, j % 3)],
        (2, 2) => f64::from(i == j),
        _ => 0.0,
    })
}

#[test]
fn the_solution_turns_with_the_triad() {
    let mut rng = StdRng::seed_from_u64(3);
    let sel = [true; N];
    // a well-observed case and one whose yaw is barely seen (small tilts: the information's
    // condition number is 1e8, and the rounding of the rotated problem grows with it). There
    // the covariance also holds the two bias–tilt directions of whitened eigenvalue ≈ 1e-9,
    // which the rounding of the rotated problem moves by 10 %: only its solution (those
    // directions held at zero) is compared.
    for (tilt, tol) in [(3.0, 1e-9), (1e-3, 1e-6)] {
        let (h, g) = information(&mut rng, tilt);
        let base = Restricted::new(&h, &g, &sel, &GROUPS);
        for angles in [(0.3, -1.1, 2.0), (1.0, 0.5, -0.2)] {
            let t = turn(&Rotation3::from_euler_angles(angles.0, angles.1, angles.2));
            let turned = Restricted::new(&(t * h * t.transpose()), &(t * g), &sel, &GROUPS);
            let dx = (turned.x - t * base.x).abs().max();
            let scale = base.x.abs().max();
            assert!(dx < tol * scale, "tilt {tilt}: {dx} of {scale}");
            let dp = (turned.p - t * base.p * t.transpose()).abs().max();
            let p_scale = base.p.abs().max();
            assert!(
                tilt < 1.0 || dp < tol * p_scale,
                "tilt {tilt}: {dp} of {p_scale}"
            );
        }
    }
}

#[test]
fn a_vanishing_yaw_is_unobservable_and_held_at_zero_in_the_bounded_problem() {
    let mut rng = StdRng::seed_from_u64(5);
    // f along z only: μ_z has no column
    let (h, g) = information(&mut rng, 0.0);
    let sel = [true; N];
    let r = Restricted::new(&h, &g, &sel, &GROUPS);
    // b_x against μ_y and b_y against μ_x (y = b − g μ_y …), μ_z without a column; b_z and
    // the scalars seen
    let want = [false, false, true, false, false, false, true, true, true];
    assert_eq!(r.observable, want);
    // the bounded problem's minimiser (h strictly convex) is the restricted solution
    let x = r.h.try_inverse().unwrap() * r.g;
    assert!((x - r.x).abs().max() < 1e-9, "{x} vs {}", r.x);
    assert!(r.x[5].abs() < 1e-12);
}

#[test]
fn full_information_gives_the_plain_least_squares() {
    let mut rng = StdRng::seed_from_u64(9);
    let (h, g) = information(&mut rng, 3.0);
    let r = Restricted::new(&h, &g, &[true; N], &GROUPS);
    let inv = h.try_inverse().unwrap();
    assert!(r.observable.iter().all(|&o| o));
    assert!((r.x - inv * g).abs().max() < 1e-10);
    assert!((r.p - inv).abs().max() < 1e-8 * inv.abs().max());
    // a state not selected is zero, and pinned in the bounded problem
    let mut sel = [true; N];
    sel[7] = false;
    let r = Restricted::new(&h, &g, &sel, &GROUPS);
    assert_eq!(r.x[7], 0.0);
    assert!(!r.observable[7]);
    let x = r.h.try_inverse().unwrap() * r.g;
    assert!((x - r.x).abs().max() < 1e-9);
}
