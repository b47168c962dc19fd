//! Triad direction error σ(γ) (theory §4) against JSON `three_accelerometer_direction_error`,
//! and a Monte-Carlo simulation of the triad itself.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use accalign_core::budget::triad::{
    DirectionErrorModel, ExtremeOrientation, TriadError, TriadSigmas, direction_angles_rad,
    direction_error_rad, direction_error_range, direction_error_variance_rad2,
    orientation_function, sum_cos4,
};
use accalign_core::frames::{Body, Vector};
use accalign_core::sensor::TriadErrors;
use common::{CLOSED_FORM_TOL, assert_close, num, vectors};
use nalgebra::{Matrix3, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use serde_json::Value;

/// Tolerance of the JSON's Monte-Carlo entries (theory §11): ±0.5 %.
const MC_TOL: f64 = 5e-3;

fn triple(v: &Value) -> [f64; 3] {
    let a = v.as_array().expect("a 3-array");
    [0, 1, 2].map(|i| a[i].as_f64().expect("a number"))
}

fn json_sigmas() -> TriadSigmas {
    let i = &vectors()["three_accelerometer_direction_error"]["inputs"];
    TriadSigmas {
        sigma_sa_rad: num(i, "sigma_sa_rad"),
        sigma_a0_g: num(i, "sigma_a0_g"),
        sigma_a1: num(i, "sigma_a1"),
    }
}

fn mrad(s: &TriadSigmas, u: &Vector<Body>, model: DirectionErrorModel) -> f64 {
    direction_error_rad(s, u, model).unwrap() * 1e3
}

#[test]
fn every_orientation_of_the_json() {
    use DirectionErrorModel::*;
    let s = json_sigmas();
    let tol = CLOSED_FORM_TOL;
    for o in vectors()["three_accelerometer_direction_error"]["orientations"]
        .as_array()
        .unwrap()
    {
        let name = o["orientation"].as_str().unwrap();
        let [x, y, z] = triple(&o["u"]);
        // Not normalised on purpose: the functions must normalise.
        let u = Vector::<Body>::new(x, y, z) * 2.5;
        let angles = direction_angles_rad(&u).unwrap();
        for (i, want) in triple(&o["gamma_deg"]).into_iter().enumerate() {
            assert_close(&format!("{name} γ{i}"), angles[i].to_degrees(), want, tol);
        }
        assert_close(
            &format!("{name} F"),
            orientation_function(&u).unwrap(),
            num(o, "F_gamma"),
            tol,
        );
        assert_close(
            &format!("{name} S4"),
            sum_cos4(&u).unwrap(),
            num(o, "S4"),
            tol,
        );
        let total = mrad(&s, &u, PhysicalTotalAngle);
        let per_component = mrad(&s, &u, PhysicalPerComponent);
        assert_close(
            &format!("{name} total"),
            total,
            num(o, "sigma_phys_total_mrad"),
            tol,
        );
        assert_close(
            &format!("{name} per component"),
            per_component,
            num(o, "sigma_phys_per_component_mrad"),
            tol,
        );
        let want = num(o, "sigma_paper_compatible_mrad");
        assert_close(&format!("{name} P1"), mrad(&s, &u, PaperP1), want, tol);
        assert_close(
            &format!("{name} MC total"),
            total,
            num(o, "sigma_MC_total_mrad"),
            MC_TOL,
        );
        let want = num(o, "sigma_MC_per_component_mrad");
        assert_close(
            &format!("{name} MC per component"),
            per_component,
            want,
            MC_TOL,
        );
        // The default model is the physical total-angle one.
        let default = direction_error_rad(&s, &u, DirectionErrorModel::default()).unwrap();
        assert_eq!(default * 1e3, total);
        // Equivalent S4 form of theory §4.1: 2σ_a0² + (σ_sa²/2)(1 + S4) + σ_a1²(1 − S4).
        let s4 = num(o, "S4");
        let via_s4 = 2.0 * s.sigma_a0_g.powi(2)
            + 0.5 * s.sigma_sa_rad.powi(2) * (1.0 + s4)
            + s.sigma_a1.powi(2) * (1.0 - s4);
        let var = direction_error_variance_rad2(&s, &u, PhysicalTotalAngle).unwrap();
        assert_close(&format!("{name} S4 form"), var, via_s4, tol);
    }
}

#[test]
fn paper_variants_reproduce_the_printed_numbers() {
    // theory §4.2: P1, P2 and P3 all give exactly 0.141421 mrad along an axis and 0.173205 mrad
    // on the diagonal for the paper's inputs (σ² = 0.02 + 0.01 F mrad²).
    let s = json_sigmas();
    let axis = Vector::<Body>::new(0.0, -1.0, 0.0);
    let diagonal = Vector::<Body>::new(-1.0, 1.0, 1.0);
    for model in [
        DirectionErrorModel::PaperP1,
        DirectionErrorModel::PaperP2,
        DirectionErrorModel::PaperP3,
    ] {
        assert_close("axis", mrad(&s, &axis, model), 0.02_f64.sqrt(), 1e-12);
        assert_close(
            "diagonal",
            mrad(&s, &diagonal, model),
            0.03_f64.sqrt(),
            1e-12,
        );
    }
}

#[test]
fn extremes_and_where_they_occur() {
    use DirectionErrorModel::*;
    let s = json_sigmas();
    let o = &vectors()["three_accelerometer_direction_error"]["orientations"];
    // 2σ_a1² > σ_sa²: minimum along an axis, maximum on the cube diagonal (theory §4.1).
    let r = direction_error_range(&s, PhysicalTotalAngle).unwrap();
    assert_eq!(r.min.orientation, ExtremeOrientation::Axis);
    assert_eq!(r.max.orientation, ExtremeOrientation::CubeDiagonal);
    assert_close(
        "σ_min",
        r.min.sigma_rad * 1e3,
        num(&o[0], "sigma_phys_total_mrad"),
        1e-12,
    );
    assert_close(
        "σ_max",
        r.max.sigma_rad * 1e3,
        num(&o[1], "sigma_phys_total_mrad"),
        1e-12,
    );
    let r = direction_error_range(&s, PaperP1).unwrap();
    assert_close(
        "P1 σ_min",
        r.min.sigma_rad * 1e3,
        num(&o[0], "sigma_paper_compatible_mrad"),
        1e-12,
    );
    assert_close(
        "P1 σ_max",
        r.max.sigma_rad * 1e3,
        num(&o[1], "sigma_paper_compatible_mrad"),
        1e-12,
    );
    // σ_a1 = σ_sa in the per-component model: constant.
    let r = direction_error_range(&s, PhysicalPerComponent).unwrap();
    assert_eq!(r.min.orientation, ExtremeOrientation::Everywhere);
    assert_close(
        "constant",
        r.max.sigma_rad * 1e3,
        num(&o[0], "sigma_phys_per_component_mrad"),
        1e-12,
    );
    // 2σ_a1² < σ_sa²: the opposite; σ² = σ_sa² (axis) and (2σ_sa² + 2σ_a1²)/3 (diagonal).
    let t = TriadSigmas {
        sigma_sa_rad: 1e-4,
        sigma_a0_g: 0.0,
        sigma_a1: 1e-5,
    };
    let r = direction_error_range(&t, PhysicalTotalAngle).unwrap();
    assert_eq!(r.min.orientation, ExtremeOrientation::CubeDiagonal);
    assert_eq!(r.max.orientation, ExtremeOrientation::Axis);
    assert_close("σ_max = σ_sa", r.max.sigma_rad, 1e-4, 1e-14);
    assert_close(
        "σ_min",
        r.min.sigma_rad,
        ((2e-8 + 2e-10) / 3.0_f64).sqrt(),
        1e-14,
    );
    // The representative directions are where F is 0 and 1.
    let f = |o: ExtremeOrientation| orientation_function(&o.representative_direction()).unwrap();
    assert_eq!(f(ExtremeOrientation::Axis), 0.0);
    assert_close(
        "F(diagonal)",
        f(ExtremeOrientation::CubeDiagonal),
        1.0,
        1e-15,
    );
}

#[test]
fn invalid_inputs_are_errors() {
    let s = json_sigmas();
    let u = Vector::<Body>::new(1.0, 0.0, 0.0);
    let bad = TriadSigmas {
        sigma_a1: -1e-4,
        ..s
    };
    let m = DirectionErrorModel::default();
    assert!(matches!(
        direction_error_rad(&bad, &u, m),
        Err(TriadError::Invalid(_))
    ));
    assert!(matches!(
        direction_error_rad(&s, &Vector::zeros(), m),
        Err(TriadError::Invalid(_))
    ));
    let nan = Vector::<Body>::new(f64::NAN, 0.0, 1.0);
    assert!(orientation_function(&nan).is_err());
    assert!(
        direction_error_range(
            &TriadSigmas {
                sigma_sa_rad: f64::INFINITY,
                ..s
            },
            m
        )
        .is_err()
    );
}

// ---------------------------------------------------------------------------------------------
// Monte Carlo of the triad itself
// ---------------------------------------------------------------------------------------------

const G: f64 = 9.80665;

fn normal(rng: &mut StdRng) -> f64 {
    rng.sample(StandardNormal)
}

/// One random triad (theory §4.1): axis i is `(e_i + δ_i)/|e_i + δ_i|` with `δ_i ⟂ e_i`
/// isotropic, `E|δ_i|² = σ_sa²` (each component σ_sa/√2), scaled by `1 + δa1_i`; bias
/// `a0_i g`. Returned as the conventions §3 model with `I + E` = the scaled axes as rows.
fn random_triad(rng: &mut StdRng, s: &TriadSigmas) -> TriadErrors {
    let component = s.sigma_sa_rad * core::f64::consts::FRAC_1_SQRT_2;
    let mut rows = Matrix3::zeros();
    let mut bias = [0.0; 3];
    for (i, b) in bias.iter_mut().enumerate() {
        let mut axis = Vector3::zeros();
        axis[i] = 1.0;
        axis[(i + 1) % 3] = component * normal(rng);
        axis[(i + 2) % 3] = component * normal(rng);
        let scale = 1.0 + s.sigma_a1 * normal(rng);
        rows.set_row(i, &(axis.normalize() * scale).transpose());
        *b = s.sigma_a0_g * G * normal(rng);
    }
    TriadErrors::from_error_matrix(
        &(rows - Matrix3::identity()),
        Vector::new(bias[0], bias[1], bias[2]),
    )
}

/// Rms angle (rad) between the indicated direction (exact, nonlinear: the normalised
/// measured vector) and the true one over `n` random triads.
fn monte_carlo_sigma(rng: &mut StdRng, s: &TriadSigmas, u: &Vector<Body>, n: usize) -> f64 {
    let f_true = *u * G;
    let sum: f64 = (0..n)
        .map(|_| {
            let f = random_triad(rng, s).measure(&f_true);
            let angle = f.cross(u).norm().atan2(f.dot(u));
            angle * angle
        })
        .sum();
    (sum / n as f64).sqrt()
}

fn random_direction(rng: &mut StdRng) -> Vector<Body> {
    let v = Vector::<Body>::new(normal(rng), normal(rng), normal(rng));
    v * (1.0 / v.norm())
}

#[test]
fn monte_carlo_of_the_triad_matches_the_physical_sigma() {
    let mut rng = StdRng::seed_from_u64(0x4163_6341_6c69_676e);
    let sets = [
        json_sigmas(),
        // Scale factor dominant: σ grows by ~4x from axis to diagonal.
        TriadSigmas {
            sigma_sa_rad: 5e-5,
            sigma_a0_g: 2e-5,
            sigma_a1: 3e-4,
        },
        // Misalignment dominant: σ is largest along an axis.
        TriadSigmas {
            sigma_sa_rad: 3e-4,
            sigma_a0_g: 1e-5,
            sigma_a1: 2e-5,
        },
    ];
    let n = 200_000;
    let mut worst: f64 = 0.0;
    for s in &sets {
        for _ in 0..3 {
            let u = random_direction(&mut rng);
            let mc = monte_carlo_sigma(&mut rng, s, &u, n);
            let model =
                direction_error_rad(s, &u, DirectionErrorModel::PhysicalTotalAngle).unwrap();
            let rel = (mc / model - 1.0).abs();
            worst = worst.max(rel);
            assert!(
                rel < 0.01,
                "{s:?} u = {u:?}: MC {mc:e} vs model {model:e} ({rel:e})"
            );
        }
    }
    eprintln!("worst Monte-Carlo deviation from the physical sigma: {worst:e}");
}
