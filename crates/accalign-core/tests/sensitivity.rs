//! Analytic sensitivities of D, D1, D2 (theory §8) against the spec's `D_sensitivities` and
//! `D1_D2_sensitivities`, and against central finite differences of the D functions.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use accalign_core::gravity::{height_term_linear_mps2, height_term_mps2};
use accalign_core::motion::{DModel, DTerms, NavState, PaperMotion};
use accalign_core::sensitivity::*;
use accalign_core::{Ellipsoid, WGS84};
use common::{motion_of, num, vectors};
use proptest::prelude::*;

/// |got − want| ≤ rel·|want|, or ≤ 1e-15 absolute where the spec has an exact zero.
#[track_caller]
fn assert_rel(what: &str, got: f64, want: f64, rel: f64) -> f64 {
    let err = (got - want).abs();
    let ok = if want == 0.0 {
        err <= 1e-15
    } else {
        err <= rel * want.abs()
    };
    assert!(ok, "{what}: got {got:e}, want {want:e} (diff {err:e})");
    if want == 0.0 { 0.0 } else { err / want.abs() }
}

/// The six D partials of a JSON block with keys `dD_dV_per_s`, ... `dD_dhddot`.
fn six(s: &Sensitivities) -> [(f64, &'static str); 6] {
    [
        (s.v, "dD_dV_per_s"),
        (s.k, "dD_dk_mps2_per_rad"),
        (s.phi, "dD_dphi_mps2_per_rad"),
        (s.h, "dD_dh_per_s2"),
        (s.hdot, "dD_dhdot_per_s"),
        (s.hddot, "dD_dhddot"),
    ]
}

/// The JSON value of a zero-by-symmetry partial (∂D/∂k at k = 90°) is 0 while the rounded
/// input k_rad = 1.5707963267949 leaves ~1e-17; compare those absolutely.
#[track_caller]
fn assert_partial(what: &str, got: f64, want: f64) -> f64 {
    if want == 0.0 {
        assert!(got.abs() <= 1e-15, "{what}: got {got:e}, want 0");
        0.0
    } else {
        assert_rel(what, got, want, 1e-12)
    }
}

#[test]
fn d_sensitivities_match_every_case() {
    let mut max_rel = 0.0f64;
    for c in vectors()["D_sensitivities"].as_array().unwrap() {
        let name = c["case"].as_str().unwrap();
        let i = &c["inputs"];
        let (lat, h, m) = (num(i, "lat_rad"), num(i, "h_m"), motion_of(i));
        let motion = d_motion_exact(&WGS84, lat, h, &m);
        for (got, key) in six(&motion) {
            let want = num(&c["partials_D_motion_exact"], key);
            max_rel = max_rel.max(assert_partial(&format!("{name} motion {key}"), got, want));
        }
        let ht = height_term(&WGS84, lat, h, HeightTerm::Linear);
        let want_ht = &c["partials_height_term"];
        let pairs = [(ht.h, "dDh_dh_per_s2"), (ht.phi, "dDh_dphi_mps2_per_rad")];
        for (got, key) in pairs {
            let r = assert_partial(&format!("{name} height {key}"), got, num(want_ht, key));
            max_rel = max_rel.max(r);
        }
        let total = d_total(&WGS84, lat, h, &m, HeightTerm::Linear);
        for (got, key) in six(&total) {
            let want = num(&c["partials_D_total"], key);
            max_rel = max_rel.max(assert_partial(&format!("{name} total {key}"), got, want));
        }
        let pl = d_paper_spherical(&WGS84, lat, h, &m);
        let want_pl = &c["partials_paper_level_spherical"];
        let pairs = [
            (pl.v, "V"),
            (pl.k, "k"),
            (pl.phi, "phi"),
            (pl.h, "h"),
            (pl.hdot, "hdot"),
            (pl.hddot, "hddot"),
        ];
        for (got, key) in pairs {
            let r = assert_partial(&format!("{name} paper {key}"), got, num(want_pl, key));
            max_rel = max_rel.max(r);
        }
        // The spec's own finite-difference check of the total agrees too (to its FD accuracy).
        let fd = &c["finite_difference_check_D_total"];
        assert_rel(name, total.k, num(fd, "dD_dk"), 1e-9);
        assert_rel(name, total.phi, num(fd, "dD_dphi"), 1e-12);
    }
    println!("D_sensitivities: max relative error {max_rel:e}");
}

#[test]
fn d_sensitivities_use_the_linear_height_term() {
    // The spec's height partials are those of D_h,lin (theory §8); at h > 0 the eq. (8) form
    // differs by ≈ 3h/r0 relative.
    for c in vectors()["D_sensitivities"].as_array().unwrap() {
        let i = &c["inputs"];
        let (lat, h) = (num(i, "lat_rad"), num(i, "h_m"));
        let want = num(&c["partials_height_term"], "dDh_dh_per_s2");
        let eq8 = height_term(&WGS84, lat, h, HeightTerm::Eq8).h;
        let rel = (eq8 - want).abs() / want.abs();
        if h == 0.0 {
            assert!(rel < 1e-12);
        } else {
            assert!(rel > 1e-4, "h = {h}: eq8 {eq8:e} vs {want:e}");
        }
    }
}

#[test]
fn d1_d2_sensitivities_match_the_manoeuvre_case() {
    let v = &vectors()["D1_D2_sensitivities"];
    assert!(v["units"].as_str().unwrap().contains("dD/dkdot [m/s/rad]"));
    let i = &v["inputs"];
    let (lat, h, m) = (num(i, "lat_rad"), num(i, "h_m"), motion_of(i));
    let mut max_rel = 0.0f64;
    for (label, s) in [
        ("D1", d1_exact(&WGS84, lat, h, &m)),
        ("D2", d2_exact(&WGS84, lat, h, &m)),
    ] {
        let want = &v["partials"][label];
        let keys = ["V", "k", "phi", "h", "hdot", "hddot", "Vdot", "kdot"];
        let got = [s.v, s.k, s.phi, s.h, s.hdot, s.hddot, s.vdot, s.kdot];
        for (key, got) in keys.iter().zip(got) {
            let k = format!("d{label}_d{key}");
            max_rel = max_rel.max(assert_rel(&k, got, num(want, &k), 1e-12));
        }
    }
    println!("D1_D2_sensitivities: max relative error {max_rel:e}");
}

#[test]
fn per_parameter_round_trips() {
    let s = Sensitivities::from_array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
    assert_eq!(s.to_array(), [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
    assert_eq!((s + s).to_array(), s.map(|x| 2.0 * x).to_array());
    assert_eq!(PerParameter::splat(1u8).to_array(), [1; PARAMETER_COUNT]);
}

// ---------------------------------------------------------------------------------------------
// Finite-difference checks over random states.

/// A random operating point: latitude, height and the paper's motion.
#[derive(Clone, Copy, Debug)]
struct Point {
    lat: f64,
    h: f64,
    m: PaperMotion,
}

impl Point {
    /// Parameter `i` (order V, k, φ, h, ḣ, ḧ, V̇, k̇) shifted by `d`.
    fn shifted(mut self, i: usize, d: f64) -> Self {
        let m = &mut self.m;
        match i {
            0 => m.speed_mps += d,
            1 => m.course_rad += d,
            2 => self.lat += d,
            3 => self.h += d,
            4 => m.hdot_mps += d,
            5 => m.hddot_mps2 += d,
            6 => m.speed_rate_mps2 += d,
            _ => m.course_rate_radps += d,
        }
        self
    }

    fn state(&self) -> NavState {
        NavState::from_paper(self.lat, 0.3, self.h, &self.m)
    }
}

/// Steps per parameter (V m/s, k rad, φ rad, h m, ḣ m/s, ḧ, V̇ m/s², k̇ rad/s).
const STEPS: [f64; PARAMETER_COUNT] = [1e-2, 1e-3, 1e-3, 10.0, 1e-2, 1e-2, 1e-2, 1e-4];

/// Fourth-order central difference of `f` in parameter `i`, and a rounding-noise floor.
fn central_difference(p: Point, i: usize, f: &dyn Fn(&Point) -> f64) -> (f64, f64) {
    let d = STEPS[i];
    let [m2, m1, p1, p2] = [-2.0, -1.0, 1.0, 2.0].map(|k| f(&p.shifted(i, k * d)));
    let fd = (m2 - 8.0 * m1 + 8.0 * p1 - p2) / (12.0 * d);
    let scale = [m2, m1, p1, p2].iter().fold(1.0f64, |a, x| a.max(x.abs()));
    (fd, 64.0 * f64::EPSILON * scale / d)
}

/// Every parameter of `s` equals the central difference of `f` to 1e-6 relative (plus the
/// rounding floor).
fn check_all(what: &str, p: Point, s: &Sensitivities, f: &dyn Fn(&Point) -> f64) {
    for (i, an) in s.to_array().into_iter().enumerate() {
        let (fd, floor) = central_difference(p, i, f);
        let err = (fd - an).abs();
        assert!(
            err <= 1e-6 * an.abs() + floor,
            "{what} parameter {i}: analytic {an:e}, finite difference {fd:e} at {p:?}"
        );
    }
}

fn d_terms(ell: &Ellipsoid, model: DModel, p: &Point) -> DTerms {
    model.d_terms(ell, &p.state()).unwrap()
}

fn point() -> impl Strategy<Value = Point> {
    let deg = core::f64::consts::PI / 180.0;
    (
        (
            -80.0 * deg..80.0 * deg,
            0.0..10_000.0f64,
            0.0..300.0f64,
            0.0..2.0 * core::f64::consts::PI,
        ),
        (-20.0..20.0f64, -2.0..2.0f64, -3.0..3.0f64, -0.1..0.1f64),
    )
        .prop_map(|((lat, h, v, k), (hdot, hddot, vdot, kdot))| Point {
            lat,
            h,
            m: PaperMotion {
                speed_mps: v,
                course_rad: k,
                hdot_mps: hdot,
                speed_rate_mps2: vdot,
                course_rate_radps: kdot,
                hddot_mps2: hddot,
            },
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn exact_d_d1_d2_partials_equal_finite_differences(p in point()) {
        let e = &WGS84;
        let up = |q: &Point| d_terms(e, DModel::Exact, q).d_mps2;
        check_all("D", p, &d_motion_exact(e, p.lat, p.h, &p.m), &up);
        let d1 = |q: &Point| d_terms(e, DModel::Exact, q).d1_mps2;
        check_all("D1", p, &d1_exact(e, p.lat, p.h, &p.m), &d1);
        let d2 = |q: &Point| d_terms(e, DModel::Exact, q).d2_mps2;
        check_all("D2", p, &d2_exact(e, p.lat, p.h, &p.m), &d2);
    }

    #[test]
    fn height_and_total_partials_equal_finite_differences(p in point()) {
        let e = &WGS84;
        let lin = |q: &Point| height_term_linear_mps2(e, q.lat, q.h);
        check_all("D_h,lin", p, &height_term(e, p.lat, p.h, HeightTerm::Linear), &lin);
        // Eq. (8) is evaluated at h ≥ 2 steps so that the stencil stays above the ellipsoid.
        let q = Point { h: p.h + 2.0 * STEPS[3], ..p };
        let eq8 = |q: &Point| height_term_mps2(e, q.lat, q.h);
        check_all("D_h,eq8", q, &height_term(e, q.lat, q.h, HeightTerm::Eq8), &eq8);
        let total = |q: &Point| d_terms(e, DModel::Exact, q).d_mps2 + height_term_mps2(e, q.lat, q.h);
        check_all("D + D_h", q, &d_total(e, q.lat, q.h, &q.m, HeightTerm::Eq8), &total);
    }

    #[test]
    fn paper_level_partials_equal_finite_differences(p in point()) {
        let e = &WGS84;
        let up = |q: &Point| DModel::PaperSpherical.d_up_mps2(e, &q.state());
        check_all("paper-level D", p, &d_paper_spherical(e, p.lat, p.h, &p.m), &up);
    }
}
