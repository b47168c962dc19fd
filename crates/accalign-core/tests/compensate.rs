//! The streaming compensator against the spec's `specific_force_vector` cases (theory §9
//! conclusion 4) and closed-form identities of conventions §1, at random attitudes.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use accalign_core::compensate::Compensator;
use accalign_core::frames::{Body, Ned, RollPitchYaw, Rotation, Vector};
use accalign_core::gravity::{Deflection, GravityModel, normal_gravity_mps2};
use accalign_core::motion::{NavState, coriolis_ned, d_exact};
use common::{assert_close, num, state_of, vectors};
use proptest::prelude::*;
use serde_json::Value;

fn neu_to_ned(v: &Value) -> Vector<Ned> {
    let c = |i: usize| v[i].as_f64().expect("number");
    Vector::new(c(0), c(1), -c(2))
}

#[test]
fn compensation_returns_sensed_gravity_for_every_spec_case() {
    let all = vectors();
    for sfv in all["specific_force_vector"].as_array().unwrap() {
        let name = sfv["case"].as_str().unwrap();
        let case = all["D_terms"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .unwrap();
        let state = state_of(case);
        let deflection = Deflection {
            zeta_rad: num(sfv, "zeta_rad"),
            eta_rad: num(sfv, "eta_rad"),
        };
        // The spec's g at the point is the paper's linear g0 + D_h,lin (eq. 9).
        let comp = Compensator {
            deflection,
            gravity_model: GravityModel::PaperEq9Linear,
            ..Default::default()
        };
        // Body axes coincide with NED: the triad reads f^n itself.
        let c_bn = Rotation::<Body, Ned>::identity();
        let f_ned = neu_to_ned(&sfv["f_mps2"]);
        let f_meas = Vector::<Body>::from_nalgebra(*f_ned.as_nalgebra());
        let out = comp.compensate(&c_bn, &state, &f_meas);
        let g = num(sfv, "g_at_point_mps2");
        assert_close(&format!("{name} γ"), out.normal_gravity_mps2, g, 1e-12);
        let expected = neu_to_ned(&sfv["compensated_f_minus_D"]);
        for (k, (got, want)) in out
            .f_comp_mps2
            .to_array()
            .iter()
            .zip(expected.to_array())
            .enumerate()
        {
            assert_close(&format!("{name} f_comp[{k}]"), *got, want, 1e-12);
        }
        let e = comp.expected_reading(&c_bn, &state);
        for (k, (got, want)) in e.to_array().iter().zip(f_meas.to_array()).enumerate() {
            assert_close(&format!("{name} expected f[{k}]"), *got, want, 1e-12);
        }
        // The physical closed form differs from the paper's linear eq. (9) by < 0.8 mGal per km here.
        let closed = normal_gravity_mps2(&comp.ellipsoid, state.lat_rad, state.h_m);
        assert!(
            (closed - g).abs() < 8e-6 * (state.h_m / 1000.0) + 1e-11,
            "{name}: {closed} vs {g}"
        );
        let tilt = out.tilt_raw.angle_rad();
        assert_close(
            &format!("{name} θ"),
            tilt,
            num(sfv, "theta_f_vs_ellipsoid_normal_rad"),
            1e-10,
        );
    }
}

fn any_state() -> impl Strategy<Value = NavState> {
    (
        -1.4f64..1.4,
        -3.1f64..3.1,
        0.0f64..10_000.0,
        prop::array::uniform3(-250.0f64..250.0),
        prop::array::uniform3(-3.0f64..3.0),
    )
        .prop_map(|(lat, lon, h, v, a)| NavState {
            lat_rad: lat,
            lon_rad: lon,
            h_m: h,
            v_ned_mps: Vector::new(v[0], v[1], v[2] / 20.0),
            a_ned_mps2: Vector::new(a[0], a[1], a[2]),
        })
}

proptest! {
    /// A perfect triad, any attitude: f_comp = −C_n^b g^n and a_rel = C_n^b (D − 2Ω×v).
    #[test]
    fn perfect_triad_compensates_to_gravity(state in any_state(), rpy in prop::array::uniform3(-3.1f64..3.1)) {
        let comp = Compensator::default();
        let c_bn = Rotation::<Body, Ned>::from_roll_pitch_yaw(RollPitchYaw { roll_rad: rpy[0] / 2.0, pitch_rad: rpy[1] / 2.0, yaw_rad: rpy[2] });
        let f_meas = comp.expected_reading(&c_bn, &state);
        let out = comp.compensate(&c_bn, &state, &f_meas);
        let want = c_bn.inverse() * (-out.gravity_ned_mps2);
        prop_assert!((out.f_comp_mps2 - want).norm() < 1e-12);
        let ell = accalign_core::WGS84;
        let a_rel = c_bn.inverse() * (d_exact(&ell, &state) - coriolis_ned(&ell, &state));
        prop_assert!((out.motion_accel_mps2 - a_rel).norm() < 1e-12);
    }
}
