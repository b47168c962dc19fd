"""Analytic sensitivities (core ``sensitivity``) against ``D_sensitivities`` and
``D1_D2_sensitivities``, finite differences, and the envelope worst case."""

from __future__ import annotations

import math

import numpy as np
import pytest

import accalign

SIX = [("V", "dD_dV_per_s"), ("k", "dD_dk_mps2_per_rad"), ("phi", "dD_dphi_mps2_per_rad"),
       ("h", "dD_dh_per_s2"), ("hdot", "dD_dhdot_per_s"), ("hddot", "dD_dhddot")]


def assert_partial(what, got, want, rel=1e-12):
    """Relative 1e-12; a spec zero (e.g. ∂D/∂k at the rounded k = 90°) absolutely ≤ 1e-15."""
    if want == 0.0:
        assert abs(got) <= 1e-15, f"{what}: got {got:e}, want 0"
    else:
        assert abs(got - want) <= rel * abs(want), f"{what}: got {got:e}, want {want:e}"


def _point(c):
    i = c["inputs"]
    return dict(lat=i["lat_rad"], h=i["h_m"], V=i["V_mps"], k=i["k_rad"], hddot=i["hddot_mps2"])


def test_d_sensitivities_every_case(vectors):
    for c in vectors["D_sensitivities"]:
        name, p = c["case"], _point(c)
        motion = accalign.sensitivities(**p, term="D")
        assert list(motion) == list(accalign.PARAMETERS)
        for key, jkey in SIX:
            assert_partial(f"{name} motion {key}", motion[key], c["partials_D_motion_exact"][jkey])
        ht = accalign.sensitivities(**p, term="height", height_term="linear")
        assert_partial(f"{name} height h", ht["h"], c["partials_height_term"]["dDh_dh_per_s2"])
        assert_partial(f"{name} height phi", ht["phi"], c["partials_height_term"]["dDh_dphi_mps2_per_rad"])
        total = accalign.sensitivities(**p, term="D_total", height_term="linear")
        for key, jkey in SIX:
            assert_partial(f"{name} total {key}", total[key], c["partials_D_total"][jkey])
        pl = accalign.sensitivities(**p, term="D_paper_spherical")
        for key in ("V", "k", "phi", "h", "hdot", "hddot"):
            assert_partial(f"{name} paper {key}", pl[key], c["partials_paper_level_spherical"][key])
        # D depends on neither V̇ nor k̇.
        assert motion["Vdot"] == 0.0 and motion["kdot"] == 0.0


def test_d_sensitivities_vectorised(vectors):
    cases = vectors["D_sensitivities"]
    cols = {k: np.array([_point(c)[k] for c in cases]) for k in _point(cases[0])}
    total = accalign.sensitivities(**cols, term="D_total", height_term="linear")
    for key, jkey in SIX:
        want = np.array([c["partials_D_total"][jkey] for c in cases])
        assert total[key].shape == (len(cases),)
        for i, w in enumerate(want):
            assert_partial(f"{cases[i]['case']} {key}", total[key][i], w)


def test_eq8_height_term_differs_above_the_ellipsoid(vectors):
    for c in vectors["D_sensitivities"]:
        p = _point(c)
        eq8 = accalign.sensitivities(**p, term="height")["h"]  # default height_term="eq8"
        want = c["partials_height_term"]["dDh_dh_per_s2"]
        rel = abs(eq8 - want) / abs(want)
        assert rel < 1e-12 if p["h"] == 0.0 else rel > 1e-4


def test_d1_d2_sensitivities_manoeuvre_case(vectors):
    v = vectors["D1_D2_sensitivities"]
    i = v["inputs"]
    args = dict(lat=i["lat_rad"], h=i["h_m"], V=i["V_mps"], k=i["k_rad"], hdot=i["hdot_mps"],
                Vdot=i["Vdot_mps2"], kdot=i["kdot_radps"], hddot=i["hddot_mps2"])
    for label in ("D1", "D2"):
        s = accalign.sensitivities(**args, term=label)
        for key in accalign.PARAMETERS:
            assert_partial(f"{label} {key}", s[key], v["partials"][label][f"d{label}_d{key}"])


def test_sensitivities_match_central_differences():
    args = dict(lat=0.9, h=3000.0, V=150.0, k=2.0, hdot=3.0, Vdot=0.4, kdot=0.02, hddot=-0.1)
    s = accalign.sensitivities(**args, term="D1")
    names = {"V": "V", "k": "k", "phi": "lat", "h": "h", "hdot": "hdot", "hddot": "hddot",
             "Vdot": "Vdot", "kdot": "kdot"}
    steps = {"V": 1e-3, "k": 1e-6, "phi": 1e-7, "h": 1.0, "hdot": 1e-3, "hddot": 1e-3, "Vdot": 1e-3, "kdot": 1e-6}
    for p, arg in names.items():
        hi, lo = dict(args), dict(args)
        hi[arg] += steps[p]
        lo[arg] -= steps[p]
        fd = (accalign.d_terms_paper(**hi).D1 - accalign.d_terms_paper(**lo).D1) / (2 * steps[p])
        assert abs(fd - s[p]) <= 1e-6 * max(abs(s[p]), 1e-6), f"{p}: fd {fd:e} vs {s[p]:e}"


def test_worst_case_over_the_envelope():
    grid = (0.0, 2 * math.pi, 361)
    w = accalign.worst_case_sensitivities(0.0, 78.0, lat=(0.0, math.radians(80.0), 9), course=grid)
    assert all(float(x) >= 0.0 for x in w.values())
    # The envelope bounds every point of it.
    for lat in np.radians([0.0, 30.0, 80.0]):
        for k in (0.0, 1.0, 3.0):
            s = accalign.sensitivities(lat, 0.0, 78.0, k)
            for p in accalign.PARAMETERS:
                assert abs(s[p]) <= w[p] * (1 + 1e-12) + 1e-300
    # A one-point envelope is the absolute sensitivity there.
    one = accalign.worst_case_sensitivities(0.0, 78.0, lat=0.7, course=1.2)
    s = accalign.sensitivities(0.7, 0.0, 78.0, 1.2)
    for p in accalign.PARAMETERS:
        assert one[p] == abs(s[p])
    # Vectorised over speeds.
    many = accalign.worst_case_sensitivities([50.0, 100.0, 200.0], [78.0] * 3, lat=0.5)
    assert many["V"].shape == (3,)
    with pytest.raises(ValueError, match="lat steps must be an int >= 1"):
        accalign.worst_case_sensitivities(0.0, 78.0, lat=(0.0, 1.0, 0))


def test_unknown_term():
    with pytest.raises(ValueError, match="term must be one of 'D', 'height', 'D_total'"):
        accalign.sensitivities(0.5, 0.0, 78.0, 1.0, term="D3")
