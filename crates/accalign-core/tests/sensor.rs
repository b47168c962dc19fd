//! The single-axis instrument (theory §1, JSON `single_axis_model`) and the triad error model
//! (conventions §3).
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use accalign_core::frames::{Body, Vector};
use accalign_core::sensor::{
    AxisModel, NonOrthogonality, SensorError, SingleAxisInstrument, TriadErrors,
};
use common::{CLOSED_FORM_TOL, assert_close, num, vectors};
use nalgebra::Matrix3;
use proptest::prelude::*;

const G: f64 = 9.80665;

fn json_instrument() -> (SingleAxisInstrument, serde_json::Value) {
    let case = vectors()["single_axis_model"].clone();
    let i = &case["inputs"];
    let inst = SingleAxisInstrument::new(
        num(i, "m_kg"),
        num(i, "c_Nspm"),
        num(i, "k_Npm"),
        num(i, "delta_k_Npm"),
        num(i, "x0_m"),
    )
    .unwrap();
    (inst, case["expected"].clone())
}

#[test]
fn single_axis_model_matches_json() {
    let (inst, e) = json_instrument();
    let tol = CLOSED_FORM_TOL;
    assert_close(
        "omega_n",
        inst.natural_frequency_radps(),
        num(&e, "omega_n_radps"),
        tol,
    );
    assert_close("zeta", inst.damping_ratio(), num(&e, "zeta"), tol);
    assert_close(
        "static gain",
        inst.static_gain_m_per_mps2(),
        num(&e, "static_gain_m_per_mps2"),
        tol,
    );
    assert_close("a0", inst.bias_mps2(), num(&e, "a0_mps2"), tol);
    assert_close(
        "a0 (model)",
        inst.axis_model().a0_mps2,
        num(&e, "a0_mps2"),
        tol,
    );
    assert_close("a1 exact", inst.axis_model().a1, num(&e, "a1_exact"), tol);
    assert_close(
        "a1 first order",
        inst.axis_model_first_order().a1,
        num(&e, "a1_first_order"),
        tol,
    );
    assert_close(
        "δa1 exact",
        inst.scale_factor_error(),
        num(&e, "delta_a1_exact"),
        tol,
    );
    assert_close(
        "δa1 exact (model)",
        inst.axis_model().scale_factor_error(),
        num(&e, "delta_a1_exact"),
        tol,
    );
    assert_close(
        "δa1 first order",
        inst.scale_factor_error_first_order(),
        num(&e, "delta_a1_first_order"),
        tol,
    );
}

#[test]
fn normalised_steady_state_output_is_a0_plus_a1_f() {
    // (A3) normalised by the nominal gain k/m must equal (A4) with the exact a0, a1.
    let (inst, _) = json_instrument();
    for f in [-3.0 * G, -1.0, 0.0, 0.37, G, 5.0 * G] {
        let x_star = inst.steady_state_output_m(f) / inst.static_gain_m_per_mps2();
        assert_close(
            "x* = (k/m) x",
            x_star,
            inst.axis_model().output_mps2(f),
            1e-14,
        );
    }
}

#[test]
fn reading_projects_on_the_normalised_axis() {
    let m = AxisModel {
        a0_mps2: 0.01,
        a1: 1.001,
    };
    let f = Vector::<Body>::new(1.0, 2.0, -9.0);
    let axis = Vector::<Body>::new(0.0, 3.0, 4.0); // unit (0, 0.6, 0.8)
    let want = 0.01 + 1.001 * (2.0 * 0.6 - 9.0 * 0.8);
    assert_close("x*", m.reading_mps2(&f, &axis).unwrap(), want, 1e-15);
    assert!(matches!(
        m.reading_mps2(&f, &Vector::zeros()),
        Err(SensorError::Invalid(_))
    ));
}

#[test]
fn servo_residual_angle_matches_json_and_series() {
    let case = &vectors()["two_position_calibration"][4];
    let m = AxisModel {
        a0_mps2: num(case, "a0_g") * G,
        a1: num(case, "a1"),
    };
    let exact = m.servo_residual_angle_rad(G).unwrap();
    // The JSON value is math.acos(1 - 1e-5) in float64, whose conditioning error is
    // ~eps/θ² ≈ 5e-12 relative; the series acos(1−x) = sqrt(2x)(1 + x/12 + 3x²/160 + …) is
    // exact to ~x³ here.
    assert_close("θ_res vs JSON", exact, num(case, "theta_rad"), 1e-10);
    let x = 1e-5_f64;
    let series = (2.0 * x).sqrt() * (1.0 + x / 12.0 + 3.0 * x * x / 160.0);
    assert_close("θ_res vs series", exact, series, 1e-14);
    let approx = m.servo_residual_angle_approx_rad(G).unwrap();
    assert_close("θ_res sqrt approx", approx, (2.0 * x).sqrt(), 1e-14);
    // theory §1: the test value 4.47213968e-3 rad.
    assert_close("θ_res printed", exact, 4.47213968e-3, 1e-9);
}

#[test]
fn servo_without_real_solution_is_an_error() {
    // a0/|f| + δa1 < 0: a negative bias, or a scale factor below 1 with no bias.
    for m in [
        AxisModel {
            a0_mps2: -1e-5 * G,
            a1: 1.0,
        },
        AxisModel {
            a0_mps2: 0.0,
            a1: 1.0 - 1e-4,
        },
    ] {
        assert!(matches!(
            m.servo_residual_angle_rad(G),
            Err(SensorError::NoServoSolution { cos_theta }) if cos_theta > 1.0
        ));
        assert!(matches!(
            m.servo_residual_angle_approx_rad(G),
            Err(SensorError::NoServoSolution { .. })
        ));
    }
    // The bias exceeds the full reading: cos θ < −1.
    let m = AxisModel {
        a0_mps2: 3.0 * G,
        a1: 1.0,
    };
    assert!(matches!(
        m.servo_residual_angle_rad(G),
        Err(SensorError::NoServoSolution { cos_theta }) if cos_theta < -1.0
    ));
    // A perfect instrument matches exactly.
    assert_eq!(AxisModel::IDEAL.servo_residual_angle_rad(G).unwrap(), 0.0);
    assert!(matches!(
        AxisModel::IDEAL.servo_residual_angle_rad(0.0),
        Err(SensorError::Invalid(_))
    ));
}

#[test]
fn invalid_instrument_parameters_are_rejected() {
    assert!(SingleAxisInstrument::new(0.0, 1.0, 100.0, 0.0, 0.0).is_err());
    assert!(SingleAxisInstrument::new(0.01, -1.0, 100.0, 0.0, 0.0).is_err());
    assert!(SingleAxisInstrument::new(0.01, 1.0, 100.0, -100.0, 0.0).is_err());
    assert!(SingleAxisInstrument::new(0.01, 1.0, 100.0, 0.0, f64::NAN).is_err());
}

fn sample_errors() -> TriadErrors {
    TriadErrors {
        bias_mps2: Vector::new(0.02, -0.01, 0.03),
        scale_error: [1e-3, -2e-3, 5e-4],
        misalignment_rad: Vector::new(1e-3, -2e-3, 3e-3),
        non_orthogonality: NonOrthogonality {
            xy_rad: 4e-4,
            xz_rad: -5e-4,
            yz_rad: 6e-4,
        },
    }
}

#[test]
fn error_matrix_acts_as_scale_plus_cross_plus_symmetric() {
    // conventions §3: E f = s∘f + μ × f + N f, checked through the cross product of the frames
    // module and an explicitly written N.
    let t = sample_errors();
    let f = Vector::<Body>::new(0.3, -1.7, 9.5);
    let (fx, fy, fz) = (f.x(), f.y(), f.z());
    let [sx, sy, sz] = t.scale_error;
    let n = t.non_orthogonality;
    let n_f = Vector::<Body>::new(
        n.xy_rad * fy + n.xz_rad * fz,
        n.xy_rad * fx + n.yz_rad * fz,
        n.xz_rad * fx + n.yz_rad * fy,
    );
    let want = Vector::new(sx * fx, sy * fy, sz * fz) + t.misalignment_rad.cross(&f) + n_f;
    let got = Vector::<Body>::from_nalgebra(t.error_matrix() * f.as_nalgebra());
    assert!((got - want).norm() < 1e-16, "{got:?} vs {want:?}");
    let measured = t.measure(&f);
    assert!((measured - (f + want + t.bias_mps2)).norm() < 1e-15);
}

#[test]
fn singular_error_matrix_is_an_error() {
    let t = TriadErrors {
        scale_error: [-1.0, 0.0, 0.0],
        ..TriadErrors::default()
    };
    assert!(matches!(
        t.correct(&Vector::new(1.0, 2.0, 3.0)),
        Err(SensorError::SingularErrorMatrix { .. })
    ));
    let nan = TriadErrors {
        scale_error: [f64::NAN, 0.0, 0.0],
        ..TriadErrors::default()
    };
    assert!(nan.correction().is_err());
}

#[test]
fn ideal_triad_is_the_identity() {
    let f = Vector::<Body>::new(0.1, 0.2, -9.8);
    let t = TriadErrors::default();
    assert_eq!(t.measure(&f), f);
    assert_eq!(t.correct(&f).unwrap(), f);
}

fn small() -> impl Strategy<Value = f64> {
    -1e-2..1e-2_f64
}

fn triad_errors() -> impl Strategy<Value = TriadErrors> {
    (
        prop::array::uniform3(-1.0..1.0_f64),
        prop::array::uniform3(small()),
        prop::array::uniform3(small()),
        prop::array::uniform3(small()),
    )
        .prop_map(|(b, s, m, n)| TriadErrors {
            bias_mps2: Vector::new(b[0], b[1], b[2]),
            scale_error: s,
            misalignment_rad: Vector::new(m[0], m[1], m[2]),
            non_orthogonality: NonOrthogonality {
                xy_rad: n[0],
                xz_rad: n[1],
                yz_rad: n[2],
            },
        })
}

proptest! {
    #[test]
    fn correct_inverts_measure(t in triad_errors(), f in prop::array::uniform3(-50.0..50.0_f64)) {
        let f = Vector::<Body>::new(f[0], f[1], f[2]);
        let back = t.correct(&t.measure(&f)).unwrap();
        // Relative to the size of what was subtracted: |f| + |b|.
        let scale = f.norm() + t.bias_mps2.norm();
        prop_assert!((back - f).norm() <= 1e-12 * scale, "{back:?} vs {f:?}");
    }

    #[test]
    fn decomposition_round_trips(e in prop::array::uniform9(-0.1..0.1_f64)) {
        let e = Matrix3::from_row_slice(&e);
        let parts = TriadErrors::from_error_matrix(&e, Vector::new(1.0, 2.0, 3.0));
        prop_assert!((parts.error_matrix() - e).abs().max() <= 1e-16);
        // The parts of a matrix built from parts are the parts.
        let again = TriadErrors::from_error_matrix(&parts.error_matrix(), parts.bias_mps2);
        prop_assert!((again.misalignment_rad - parts.misalignment_rad).norm() <= 1e-16);
        prop_assert_eq!(again.scale_error, parts.scale_error);
        let (n1, n2) = (again.non_orthogonality, parts.non_orthogonality);
        prop_assert!((n1.xy_rad - n2.xy_rad).abs() <= 1e-16);
        prop_assert!((n1.xz_rad - n2.xz_rad).abs() <= 1e-16);
        prop_assert!((n1.yz_rad - n2.yz_rad).abs() <= 1e-16);
        // μ is the antisymmetric part: E − Eᵀ = 2[μ]×.
        let m = parts.misalignment_rad;
        prop_assert!((e.m32 - e.m23 - 2.0 * m.x()).abs() <= 1e-16);
        prop_assert!((e.m13 - e.m31 - 2.0 * m.y()).abs() <= 1e-16);
        prop_assert!((e.m21 - e.m12 - 2.0 * m.z()).abs() <= 1e-16);
    }
}
