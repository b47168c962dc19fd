"""Apparent vertical and Γ (core ``vertical``) against ``apparent_vertical_angle``,
``Gamma_horizontal`` and ``specific_force_vector``. The JSON is NEU with the paper's "f = g at
rest"; the API is NED with f^n = D^n − g^n (conventions §1): the JSON's g is −g^n."""

from __future__ import annotations

import math

import numpy as np
import pytest

import accalign
from conftest import assert_close, case_inputs, d_case, neu_to_ned

MGAL = 1e-5


def test_apparent_vertical_angle_cases(vectors):
    for case in vectors["apparent_vertical_angle"]:
        f = neu_to_ned(case["f"])
        g = -neu_to_ned(case["g"])
        assert_close("exact", accalign.theta(f, g), case["theta_exact_rad"])
        assert_close("small", accalign.theta(f, method="small"), case["theta_small_sqrt_fx2_fy2_over_absf"])
        assert_close("small /g", accalign.theta(f, g, method="small_over_g"), case["theta_small_sqrt_fx2_fy2_over_g"])
        legacy = accalign.theta(f, g, method="legacy_eq1")
        want = case["theta_paper_eq1_arccos_fz_over_g"]
        if want is None:
            assert math.isnan(legacy)
        else:
            assert_close("eq. (1)", legacy, want)


def test_theta_vectorised_over_the_cases(vectors):
    cases = vectors["apparent_vertical_angle"]
    f = np.array([neu_to_ned(c["f"]) for c in cases])
    g = np.array([-neu_to_ned(c["g"]) for c in cases])
    assert_close("exact", accalign.theta(f, g), [c["theta_exact_rad"] for c in cases])
    # One g for all f broadcasts.
    assert_close("broadcast g", accalign.theta(f, g[0]), [c["theta_exact_rad"] for c in cases])
    with pytest.raises(ValueError, match="g is required for method='exact'"):
        accalign.theta(f)
    with pytest.raises(ValueError, match=r"sample 0: f_mps2 = 0 is invalid"):
        accalign.theta(np.zeros((2, 3)), g[:2])


def test_gamma_horizontal_cases(vectors):
    for case in vectors["Gamma_horizontal"]:
        om, v, eps = case["Omega3"], case["V_mps"], case["eps_rad"]
        lat = math.radians(case["lat_deg"])
        gamma = accalign.gamma_great_circle(eps, v, lat, omega=om)
        assert_close("Γ", gamma, case["Gamma_mps2"])
        assert_close("Γ mGal", gamma / MGAL, case["Gamma_mGal"])
        assert_close("g ε²/2", accalign.gamma_second_order(eps, 9.80665), case["second_order_g_eps2_over_2_mps2"])
        fh = case["fh_mps2"]
        f = np.array([0.6 * fh, -0.8 * fh, -9.8])
        assert_close("Γ from f", accalign.gamma(-eps, f), gamma, 1e-15)
        assert_close("ε_max", accalign.max_tilt(gamma, fh), abs(eps), 1e-12)


def test_max_tilt_edges():
    assert accalign.max_tilt(1e-5, 0.0) == math.inf
    with pytest.raises(ValueError, match="gamma_allowed_mps2 = -1 is invalid"):
        accalign.max_tilt(-1.0, 1e-2)
    # theory §7: Γ reaches 1 mGal at ε ≈ 3.0′ for 78 m/s at the pole.
    eps = accalign.max_tilt(MGAL, 2 * 7.292115e-5 * 78.0)
    assert abs(math.degrees(eps) * 60 - 3.0) < 0.05


def test_specific_force_vector_angles(vectors):
    for sfv in vectors["specific_force_vector"]:
        i = case_inputs(d_case(vectors, sfv["case"]))
        v, a = accalign.paper_to_ned(i["V"], i["k"], i["hdot"], i["Vdot"], i["kdot"], i["hddot"])
        zeta, eta = sfv["zeta_rad"], sfv["eta_rad"]
        f = accalign.specific_force(i["lat"], i["h"], v, a, zeta=zeta, eta=eta, gravity_model="paper_eq9")
        g = accalign.gravity_vector(i["lat"], i["h"], zeta=zeta, eta=eta, model="paper_eq9")
        assert_close("θ true vertical", accalign.theta(f, g), sfv["theta_f_vs_true_vertical_rad"])
        assert_close("θ normal", accalign.tilt(f).angle, sfv["theta_f_vs_ellipsoid_normal_rad"])
        d = accalign.d_terms(i["lat"], i["h"], v, a)
        d_ned = np.array([d.D1, d.D2, -d.D])
        # sqrt(D1² + D2²)/|g| with |g| = γ: the gravity vector without deflection.
        g0 = accalign.gravity_vector(i["lat"], i["h"], model="paper_eq9")
        small = accalign.theta(d_ned, g0, method="small_over_g")
        assert_close("θ small D", small, sfv["theta_small_angle_sqrt_D1sq_D2sq_over_g_rad"])


def test_tilt_at_rest_is_the_deflection():
    zeta, eta = 5e-5, -3e-5
    f = -accalign.gravity_vector(0.8, 0.0, zeta=zeta, eta=eta)
    t = accalign.tilt(f)
    assert_close("north", t.north, zeta, 1e-8)
    assert_close("east", t.east, eta, 1e-8)
    assert_close("angle", t.angle, math.hypot(t.north, t.east), 1e-15)
    v = accalign.tilt([[0.0, 0.0, -9.8], [0.1, 0.0, -9.8]])
    assert v.north.shape == (2,) and v.north[0] == 0.0 and v.north[1] > 0
