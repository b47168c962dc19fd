//! Normal gravity and the paper's height terms against `height_terms` (theory §6.2, §6.2a).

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
