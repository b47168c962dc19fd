//! Normal gravity and the paper's height terms against `height_terms` (theory §6.2, §6.2a).
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use accalign_core::WGS84;
use accalign_core::gravity::*;
use common::{CLOSED_FORM_TOL, assert_close, num, vectors};

#[test]
fn height_terms_match_every_case() {
    for c in vectors()["height_terms"].as_array().unwrap() {
        let (lat, h) = (num(c, "lat_rad"), num(c, "h_m"));
        let tag = format!("lat {lat} h {h}");
        let t = CLOSED_FORM_TOL;
        assert_close(
            &tag,
            somigliana_mps2(&WGS84, lat),
            num(c, "g0_somigliana_mps2"),
            t,
        );
        assert_close(
            &tag,
            gravitation_surface_mps2(&WGS84, lat),
            num(c, "G0_mps2"),
            t,
        );
        assert_close(
            &tag,
            gravitation_eq8_mps2(&WGS84, lat, h),
            num(c, "Gz_eq8_mps2"),
            t,
        );
        assert_close(
            &tag,
            gravitation_eq9_mps2(&WGS84, lat, h),
            num(c, "Gz_eq9_mps2"),
            t,
        );
        assert_close(
            &tag,
            height_term_mps2(&WGS84, lat, h),
            num(c, "height_term_exact_mps2"),
            t,
        );
        let lin = height_term_linear_mps2(&WGS84, lat, h);
        assert_close(&tag, lin, num(c, "height_term_linear_mps2"), t);
        let fz = somigliana_mps2(&WGS84, lat) + height_term_mps2(&WGS84, lat, h);
        assert_close(&tag, fz, num(c, "fz_stationary_exact_mps2"), t);
    }
}

#[test]
fn closed_form_normal_gravity_reference_points() {
    // theory §6.2a: γ(45°, 0) and the PSINS lasergyro site.
    let g45 = normal_gravity_mps2(&WGS84, 45f64.to_radians(), 0.0);
    assert_close("γ(45°,0)", g45, 9.806197769377, 2e-12);
    let site = normal_gravity_mps2(&WGS84, 34.246048f64.to_radians(), 380.0);
    assert_close("γ(lasergyro)", site, 9.795526168855, 2e-12);
}

#[test]
fn closed_form_reproduces_the_defining_constants_of_both_ellipsoids() {
    // γ_e and γ_p are published constants; the closed form derives them from a, f, GM, ω only
    // (NGA TR8350.2 table 3.4; Moritz 2000 for GRS80).
    use accalign_core::GRS80;
    let pole = std::f64::consts::FRAC_PI_2;
    assert_close(
        "WGS84 γe",
        normal_gravity_mps2(&WGS84, 0.0, 0.0),
        9.7803253359,
        1e-10,
    );
    assert_close(
        "WGS84 γp",
        normal_gravity_mps2(&WGS84, pole, 0.0),
        9.8321849378,
        1e-10,
    );
    assert_close(
        "GRS80 γe",
        normal_gravity_mps2(&GRS80, 0.0, 0.0),
        9.7803267715,
        1e-10,
    );
    assert_close(
        "GRS80 γp",
        normal_gravity_mps2(&GRS80, pole, 0.0),
        9.8321863685,
        1e-10,
    );
    assert_close(
        "GRS80 Somigliana",
        somigliana_mps2(&GRS80, 0.7),
        normal_gravity_mps2(&GRS80, 0.7, 0.0),
        1e-10,
    );
}

#[test]
fn second_order_free_air_tracks_the_closed_form_at_low_height() {
    // HWM 2-124 is first order in f and m: its gradient errs by O(f²) ≈ 3e-5 relative,
    // i.e. up to 1.1e-10 s⁻² × h (0.011 mGal per km, measured at the equator).
    for lat_deg in [0.0f64, 30.0, 60.0, 89.0] {
        let lat = lat_deg.to_radians();
        for h in [100.0, 1000.0, 3000.0, 10_000.0] {
            let tol = 1.2e-10 * h;
            let exact = normal_gravity_mps2(&WGS84, lat, h);
            let series = normal_gravity_free_air_2nd_order_mps2(&WGS84, lat, h);
            assert!(
                (exact - series).abs() < tol,
                "lat {lat_deg} h {h}: {exact} vs {series}"
            );
        }
    }
}

#[test]
fn gravity_vector_carries_the_deflection() {
    let d = Deflection {
        zeta_rad: 5e-5,
        eta_rad: -3e-5,
    };
    let g = gravity_ned(&WGS84, 0.8, 500.0, d);
    let gm = normal_gravity_mps2(&WGS84, 0.8, 500.0);
    assert_close("g_N", g.north(), -gm * 5e-5, 1e-15);
    assert_close("g_E", g.east(), gm * 3e-5, 1e-15);
    assert_close("g_D", g.down(), gm, 1e-15);
}
