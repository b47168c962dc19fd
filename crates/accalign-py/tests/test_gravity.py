"""Normal gravity and the gravity vector (core ``gravity``, ``earth``) against ``height_terms``,
the closed-form reference points and ``specific_force_vector``."""

from __future__ import annotations

import math

import numpy as np
import pytest

import accalign
from conftest import CLOSED_FORM_TOL, assert_close


def test_height_terms_every_case(vectors):
    for c in vectors["height_terms"]:
        lat, h = c["lat_rad"], c["h_m"]
        tag = f"lat {lat} h {h}"
        # g0 + D_h exact in eq. (8) = the paper's stationary f_z.
        got = accalign.normal_gravity(lat, h, model="paper_eq8")
        assert_close(f"{tag} eq8", got, c["fz_stationary_exact_mps2"])
        want9 = c["g0_somigliana_mps2"] + c["height_term_linear_mps2"]
        assert_close(f"{tag} eq9", accalign.normal_gravity(lat, h, model="paper_eq9"), want9)
        assert isinstance(got, float)
        if h == 0.0:
            assert_close(f"{tag} closed form = Somigliana", accalign.normal_gravity(lat, 0.0),
                         c["g0_somigliana_mps2"])


def test_height_terms_vectorised_at_once(vectors):
    cases = vectors["height_terms"]
    lat = np.array([c["lat_rad"] for c in cases])
    h = np.array([c["h_m"] for c in cases])
    got = accalign.normal_gravity(lat, h, model="paper_eq8")
    assert got.shape == (len(cases),) and got.dtype == np.float64
    assert_close("eq8 vectorised", got, [c["fz_stationary_exact_mps2"] for c in cases])


def test_closed_form_reference_points():
    # theory §6.2a: γ(45°, 0) and the PSINS lasergyro site (2e-12 as in the core's test).
    assert_close("γ(45°,0)", accalign.normal_gravity(math.radians(45.0), 0.0), 9.806197769377, 2e-12)
    site = accalign.normal_gravity(math.radians(34.246048), 380.0)
    assert_close("γ(lasergyro)", site, 9.795526168855, 2e-12)


def test_closed_form_is_default_and_decreases_with_height():
    lat = math.radians(50.0)
    assert accalign.normal_gravity(lat, 1000.0) == accalign.normal_gravity(lat, 1000.0, model="closed_form")
    g = accalign.normal_gravity(lat, np.array([0.0, 1000.0, 10000.0]))
    assert np.all(np.diff(g) < 0)
    # free-air gradient ≈ −0.3086 mGal/m
    assert abs((g[1] - g[0]) / 1000.0 / 1e-5 + 0.3086) < 0.001


def test_grs80_is_selectable_and_differs_slightly():
    lat = 0.7
    w, r = accalign.normal_gravity(lat, 0.0), accalign.normal_gravity(lat, 0.0, ellipsoid="GRS80")
    assert w != r and abs(w - r) < 1e-5
    with pytest.raises(ValueError, match="ellipsoid must be one of 'WGS84', 'GRS80'"):
        accalign.normal_gravity(lat, 0.0, ellipsoid="Clarke1866")


def test_unknown_model_names_the_argument():
    with pytest.raises(ValueError, match=r"^model must be one of 'closed_form', 'paper_eq8', 'paper_eq9', got 'eq7'"):
        accalign.normal_gravity(0.5, 0.0, model="eq7")
    with pytest.raises(TypeError):
        accalign.normal_gravity(0.5, 0.0, model=8)


def test_gravity_vector_with_deflection(vectors):
    for sfv in vectors["specific_force_vector"]:
        case = next(c for c in vectors["D_terms"] if c["name"] == sfv["case"])
        lat, h = case["inputs"]["lat_rad"], case["inputs"]["h_m"]
        zeta, eta = sfv["zeta_rad"], sfv["eta_rad"]
        g = accalign.gravity_vector(lat, h, zeta=zeta, eta=eta, model="paper_eq9")
        gm = sfv["g_at_point_mps2"]
        assert g.shape == (3,)
        assert_close(f"{sfv['case']} g^n", g, [-gm * zeta, -gm * eta, gm])


def test_gravity_vector_broadcasts_deflections():
    g = accalign.gravity_vector(0.8, 0.0, zeta=np.array([0.0, 1e-5, 2e-5]))
    assert g.shape == (3, 3)
    assert_close("g_N", g[:, 0], -g[:, 2] * np.array([0.0, 1e-5, 2e-5]), CLOSED_FORM_TOL)
    assert np.all(g[:, 1] == 0.0)
