"""The motion term in both parameterisations, every model, Eötvös and the specific force
(core ``motion``) against every ``D_terms`` and ``specific_force_vector`` case."""

from __future__ import annotations

import math

import numpy as np
import pytest

import accalign
from conftest import assert_close, case_inputs, d_case, neu_to_ned

METHODS = {
    "exact": "method_closed_form_nav_exact",
    "paper_spherical": "method_paper_level_spherical_r0_plus_h",
    "paper_geocentric": "method_paper_geocentric_formulas_exact_coords",
}


def _terms(d) -> tuple:
    return (d.D1, d.D2, d.D)


@pytest.mark.parametrize("model", sorted(METHODS))
def test_every_case_and_model_from_paper_parameters(vectors, model):
    for case in vectors["D_terms"]:
        d = accalign.d_terms_paper(**case_inputs(case), model=model)
        want = case[METHODS[model]]
        for got, key in zip(_terms(d), ("D1", "D2", "D")):
            assert_close(f"{case['name']} {model} {key}", got, want[key])
        if model == "exact":
            e = case["expected"]
            assert_close(case["name"], _terms(d), (e["D1_mps2"], e["D2_mps2"], e["D_mps2"]))


def test_every_case_from_ned_velocity_and_acceleration(vectors):
    for case in vectors["D_terms"]:
        i = case_inputs(case)
        v, a = accalign.paper_to_ned(i["V"], i["k"], i["hdot"], i["Vdot"], i["kdot"], i["hddot"])
        assert v.shape == (3,) and a.shape == (3,)
        d = accalign.d_terms(i["lat"], i["h"], v, a)
        e = case["expected"]
        assert_close(case["name"], _terms(d), (e["D1_mps2"], e["D2_mps2"], e["D_mps2"]))
        # NavState.from_paper builds the same vectors.
        s = accalign.NavState.from_paper(i["lat"], i["h"], i["V"], i["k"], i["hdot"], i["Vdot"], i["kdot"], i["hddot"])
        assert np.array_equal(s.v_ned, v) and np.array_equal(s.a_ned, a)


def test_harlan_vertical_and_exact_horizontal(vectors):
    for case in vectors["D_terms"]:
        h = accalign.d_terms_paper(**case_inputs(case), model="harlan")
        assert_close(f"{case['name']} Harlan D", h.D, case["harlan1968_eq17_D"])
        e = case["expected"]
        assert_close(f"{case['name']} D1", h.D1, e["D1_mps2"])
        assert_close(f"{case['name']} D2", h.D2, e["D2_mps2"])
        diff_mgal = (h.D - e["D_mps2"]) * 1e5
        assert_close(case["name"], diff_mgal, case["harlan17_minus_exact_D_mGal"], 1e-6)


def test_all_cases_in_one_vectorised_call(vectors):
    cases = vectors["D_terms"]
    cols = {k: np.array([case_inputs(c)[k] for c in cases]) for k in case_inputs(cases[0])}
    d = accalign.d_terms_paper(**cols)
    assert d.D.shape == (len(cases),)
    assert_close("D", d.D, [c["expected"]["D_mps2"] for c in cases])
    assert_close("D1", d.D1, [c["expected"]["D1_mps2"] for c in cases])
    assert_close("D2", d.D2, [c["expected"]["D2_mps2"] for c in cases])
    # paper_to_ned / ned_to_paper round trip (k in [0, 2π)).
    v, a = accalign.paper_to_ned(cols["V"], cols["k"], cols["hdot"], cols["Vdot"], cols["kdot"], cols["hddot"])
    m = accalign.ned_to_paper(v, a)
    moving = cols["V"] > 0
    assert_close("V", m.V, cols["V"], 1e-12)
    assert_close("k", m.k[moving], np.mod(cols["k"], 2 * np.pi)[moving], 1e-12)
    assert_close("Vdot", m.Vdot[moving], cols["Vdot"][moving], 1e-12)
    assert_close("kdot", m.kdot[moving], cols["kdot"][moving], 1e-12)
    assert_close("hdot", m.hdot, cols["hdot"], 1e-15)
    assert_close("hddot", m.hddot, cols["hddot"], 1e-15)


def test_eotvos_models(vectors):
    for case in vectors["D_terms"]:
        i = case_inputs(case)
        v, _ = accalign.paper_to_ned(i["V"], i["k"], i["hdot"])
        e = accalign.eotvos(i["lat"], i["h"], v)
        assert_close(case["name"], i["hddot"] - e, case["expected"]["D_mps2"])
        eh = accalign.eotvos(i["lat"], i["h"], v, model="harlan")
        assert_close(case["name"], i["hddot"] - eh, case["harlan1968_eq17_D"])


def test_eotvos_classic_due_east(vectors):
    case = d_case(vectors, "east_level_45deg_78mps")
    i = case_inputs(case)
    v, _ = accalign.paper_to_ned(i["V"], i["k"])
    e = accalign.eotvos(i["lat"], i["h"], v)
    assert abs(e * 1e5 - 899.61) < 0.005  # theory §6.3
    # Due east the classic form with R = N + h (the default) is the exact one.
    assert_close("classic", -accalign.eotvos(i["lat"], i["h"], v, model="classic"), case["expected"]["D_mps2"])
    assert_close("classic R=N", accalign.eotvos(i["lat"], i["h"], v, model="classic", radius=case["derived"]["N_m"]), e)
    # A spherical R = a is within 0.2 mGal.
    assert abs(accalign.eotvos(i["lat"], i["h"], v, model="classic", radius=6378137.0) - e) < 0.2e-5
    with pytest.raises(ValueError, match="radius is used by model='classic' only"):
        accalign.eotvos(i["lat"], i["h"], v, radius=6378137.0)
    with pytest.raises(ValueError, match="model must be one of 'exact', 'harlan', 'classic'"):
        accalign.eotvos(i["lat"], i["h"], v, model="spherical")


def test_specific_force_vector_cases(vectors):
    for sfv in vectors["specific_force_vector"]:
        case = d_case(vectors, sfv["case"])
        i = case_inputs(case)
        v, a = accalign.paper_to_ned(i["V"], i["k"], i["hdot"], i["Vdot"], i["kdot"], i["hddot"])
        f = accalign.specific_force(i["lat"], i["h"], v, a, zeta=sfv["zeta_rad"], eta=sfv["eta_rad"], gravity_model="paper_eq9")
        assert_close(f"{sfv['case']} f", f, neu_to_ned(sfv["f_mps2"]))
        # f − D = (γζ, γη, γ) NEU
        d = accalign.d_terms(i["lat"], i["h"], v, a)
        comp = f - np.array([d.D1, d.D2, -d.D])
        assert_close(f"{sfv['case']} f − D", comp, neu_to_ned(sfv["compensated_f_minus_D"]))


def test_specific_force_at_rest_is_minus_gravity():
    lat, h = np.linspace(-1.4, 1.4, 7), np.linspace(0, 5000, 7)
    f = accalign.specific_force(lat, h, (0.0, 0.0, 0.0))
    g = accalign.gravity_vector(lat, h)
    assert f.shape == (7, 3)
    assert_close("f = −g", f, -g, 1e-15)


def test_d_terms_zero_at_rest_and_named_shape_errors():
    d = accalign.d_terms([0.1, 0.2, 0.3], 0.0, [0.0, 0.0, 0.0])
    assert np.all(d.D == 0) and np.all(d.D1 == 0)
    with pytest.raises(ValueError, match=r"v_ned must have shape \(3,\) or \(N, 3\), got shape \(2,\)"):
        accalign.d_terms(0.1, 0.0, [1.0, 2.0])
    with pytest.raises(ValueError, match="d_model|model must be one of"):
        accalign.d_terms(0.1, 0.0, [1.0, 2.0, 0.0], model="flat")

