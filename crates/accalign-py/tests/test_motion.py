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



def _d_exact_numpy(lat, h, v, a):
    """The exact D^n in NumPy (theory §6.3–6.4), with the scale of its terms per component
    (every term by its absolute value), for comparisons that allow for rounding."""
    A, F, W = 6_378_137.0, 1.0 / 298.257_223_563, 7.292_115e-5
    e2 = F * (2.0 - F)
    s, c = np.sin(lat), np.cos(lat)
    n = A / np.sqrt(1.0 - e2 * s * s)
    rm, rn = n * (1.0 - e2) / (1.0 - e2 * s * s) + h, n + h
    earth = np.stack([2 * W * c, 0 * c, -2 * W * s], axis=-1)
    transport = np.stack([v[:, 1] / rn, -v[:, 0] / rm, -v[:, 1] * np.tan(lat) / rn], axis=-1)
    d = a + np.cross(earth + transport, v)
    o = np.abs(earth) + np.abs(transport)
    av = np.abs(v)
    scale = np.abs(a) + np.stack(
        [o[:, (k + 1) % 3] * av[:, (k + 2) % 3] + o[:, (k + 2) % 3] * av[:, (k + 1) % 3] for k in range(3)],
        axis=-1,
    )
    return np.stack([d[:, 0], d[:, 1], -d[:, 2]], axis=-1), scale


def _random_states(rng, n):
    lat = rng.uniform(-np.pi / 2, np.pi / 2, n)
    h = rng.uniform(-400.0, 20_000.0, n)
    v = rng.uniform(-300.0, 300.0, (n, 3))
    a = rng.uniform(-5.0, 5.0, (n, 3))
    return lat, h, v, a


@pytest.mark.parametrize("n", [*range(1, 20), 3 * 16_384 + 17])
def test_exact_d_terms_in_lanes_for_every_length(n):
    # Groups of eight samples, a padded last group, and blocks over two threads (≥ 2 · 16384).
    lat, h, v, a = _random_states(np.random.default_rng(n), n)
    d = accalign.d_terms(lat, h, v, a)
    want, scale = _d_exact_numpy(lat, h, v, a)
    got = np.stack([d.D1, d.D2, d.D], axis=-1)
    # NumPy rounds differently again (np.tan, six divisions): a few ulp of the terms' scale.
    assert np.max(np.abs(got - want) / scale) < 8 * 2.0**-52
    # One sample at a time (each its own padded group) gives the same bits.
    k = n // 2
    one = accalign.d_terms(lat[k], h[k], v[k], a[k])
    assert (float(one.D1), float(one.D2), float(one.D)) == (d.D1[k], d.D2[k], d.D[k])


def test_exact_d_terms_beyond_the_lanes_latitude_range_and_non_finite_inputs():
    # |φ| > 2.35 rad is not a latitude but is accepted; those groups take the scalar path.
    lat = np.array([0.3, 2.5, -3.0, 0.1, 7.0, 0.2, 0.3, 0.4, 0.5])
    v = np.tile([100.0, 50.0, 1.0], (9, 1))
    d = accalign.d_terms(lat, 100.0, v)
    # Those samples alone take the scalar path too: the same bits as in their group.
    for k in np.flatnonzero(np.abs(lat) > 2.35):
        single = accalign.d_terms(lat[k], 100.0, v[k], model="exact")
        assert float(single.D) == d.D[k]
    want, scale = _d_exact_numpy(lat, np.full(9, 100.0), v, np.zeros((9, 3)))
    assert np.max(np.abs(np.stack([d.D1, d.D2, d.D], -1) - want) / scale) < 8 * 2.0**-52
    # The native loop proves the inputs finite; the error still names the argument and element.
    for model in ("exact", "harlan"):
        big = np.zeros((40, 3))
        big[37, 2] = np.inf
        with pytest.raises(ValueError, match=r"a_ned must be finite, got a_ned\[\(37, 2\)\] = .*inf"):
            accalign.d_terms(np.zeros(40), 0.0, np.ones(3), big, model=model)
        with pytest.raises(ValueError, match=r"h must be finite, got h\[3\] = .*nan"):
            accalign.d_terms(0.1, [0.0, 1.0, 2.0, np.nan], np.ones(3), model=model)
    # Huge but finite values are not refused (the check is x·0, which does not overflow), and
    # a height beyond 1e9 m takes the scalar path (the lanes' divisor would overflow).
    v = np.array([[100.0, 50.0, 1.0]] * 9)
    h = np.array([0.0, 1e300, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 5e8])
    d = accalign.d_terms(0.1, h, v)
    want, scale = _d_exact_numpy(np.full(9, 0.1), h, v, np.zeros((9, 3)))
    assert np.max(np.abs(np.stack([d.D1, d.D2, d.D], -1) - want) / scale) < 8 * 2.0**-52
    with np.errstate(over="ignore", invalid="ignore"):
        assert accalign.d_terms(0.1, 0.0, [1e300, 1e300, 1e300]).D1.dtype == np.float64
