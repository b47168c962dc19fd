"""Every comparison of docs/validation.md as a test: its figure within its tolerance, the
tolerance above the oracle's own error — and deliberately wrong formulas that must fail the
same tolerances, to show the tests can fail."""

from __future__ import annotations

import math

import numpy as np
import pytest

import accalign
from validation import comparisons as c

KEYS = [key for key, _ in c.COMPARISONS]


@pytest.mark.parametrize("key", KEYS)
def test_figure_within_tolerance(key):
    r = c.run(key)
    assert math.isfinite(r.figure) and r.figure >= 0.0
    assert r.figure <= r.tolerance, (
        f"{r.title}: {r.figure:.3e} {r.unit} exceeds the tolerance {r.tolerance:.1e} {r.unit} "
        f"(oracle {r.oracle}, own error {r.oracle_error:.1e})"
    )


@pytest.mark.parametrize("key", KEYS)
def test_tolerance_is_above_the_oracles_own_error(key):
    r = c.run(key)
    assert 0.0 < r.oracle_error < r.tolerance, (r.oracle_error, r.tolerance)
    assert r.oracle and r.oracle_error_why and r.method and r.inputs and r.unit


def test_comparisons_are_deterministic():
    assert c.triad_monte_carlo() == c.run("triad_monte_carlo")
    assert c.d_terms_fd("exact") == c.run("d_terms_exact_fd")


# --- Perturbed formulas: each must leave its tolerance ---------------------------------------


def test_linear_height_term_of_eq9_fails():
    assert c.gravity_deviation_mgal("WGS84", "paper_eq9") > 100 * c.GRAVITY_TOL_MGAL
    assert c.gravity_deviation_mgal("WGS84", "paper_eq8") > 100 * c.GRAVITY_TOL_MGAL


def test_spherical_earth_radii_fail():
    a = 6378137.0

    def sphere(lat):
        return accalign.Radii(np.full_like(lat, a), np.full_like(lat, a))

    assert c.radii_deviation_m(sphere) > 1e3 * c.RADII_TOL_M


def test_geocentric_latitude_in_place_of_geodetic_fails():
    def geocentric(r):
        g = accalign.ecef_to_geodetic(r)
        return accalign.Geodetic(np.arctan2(r[..., 2], np.hypot(r[..., 0], r[..., 1])), g.lon, g.h)

    fig, _, _ = c.ecef_inverse_deviation_m(geocentric)
    assert fig > c.ECEF_INVERSE_TOL_M


def test_wrong_sign_of_coriolis_fails():
    flipped = c.with_flipped_coriolis(c.d_terms_function("exact"))
    assert max(c.d_fd_deviation_mgal(flipped).values()) > 1e3 * c.FD_TOL_MGAL
    assert c.dgp_d_deviation_mgal(flipped)["figure"] > 100 * c.DGP_D_TOL_MGAL


def test_paper_spherical_and_harlan_fail_the_exact_tolerance():
    for model in ("paper_spherical", "harlan"):
        dev = c.d_fd_deviation_mgal(c.d_terms_function(model))
        assert max(dev.values()) > 3 * c.FD_TOL_MGAL, model
    assert c.eotvos_fd_deviation_mgal("harlan") > 3 * c.FD_TOL_MGAL


def test_harlan_flattening_sign_flipped_fails():
    a, f = 6378137.0, 1 / 298.257223563

    def flipped(lat, h, v):
        s2 = np.sin(lat) ** 2
        terms = v[..., 0] ** 2 / a * f * (2 - 3 * s2) - v[..., 1] ** 2 / a * f * s2
        return c.eotvos_harlan_function(lat, h, v) - 2.0 * terms

    assert c.dgp_harlan_deviation_mgal(flipped)["figure"] > 1e3 * c.DGP_HARLAN_TOL_MGAL


def test_paper_p1_triad_model_fails_the_monte_carlo():
    dev, _ = c.triad_deviation("paper_p1")
    assert dev > 10 * c.TRIAD_TOL_REL
    dev, _ = c.triad_deviation("physical_per_component")
    assert dev > c.TRIAD_TOL_REL


def test_the_finite_difference_oracle_on_known_cases():
    """The oracle alone: a base at rest has D = 0; level flight due east has
    D_up = −(V_E²/(N+h) + 2Ω V_E cos φ) (written here)."""
    still = dict(speed_mps=1e-9, turn_radps=1e-3, drift_n=0.0, climb_mps=0.0, h_amp_m=0.0)
    rest = c.Flight("rest", 45.0, 0.0, drift_e=0.0, **still)
    assert np.max(np.abs(c.fd_motion_term(rest, rest.t))) < 1e-3 * c.MGAL
    east = c.Flight("east", 45.0, 0.0, drift_e=78.0, **still)
    lat, h, v, _ = c.ned_state(east, east.t)
    _, n = c._own_radii(lat)
    v_e = v[:, 1]
    d_up = -(v_e**2 / (n + h) + 2 * 7.292115e-5 * v_e * np.cos(lat))
    assert np.max(np.abs(-c.fd_motion_term(east, east.t)[:, 2] - d_up)) < 1e-3 * c.MGAL


def test_paper_spherical_fails_the_dgp_tolerance():
    fig = c.dgp_d_deviation_mgal(c.d_terms_function("paper_spherical"))["figure"]
    assert fig > c.DGP_D_TOL_MGAL
