"""Error budgets (core ``budget::allocation``, ``budget::triad``) against the
``allowed_errors_*`` blocks and ``three_accelerometer_direction_error`` (closed forms 1e-12,
Monte Carlo ±0.5 %)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import accalign
from conftest import CLOSED_FORM_TOL, MC_TOL, assert_close

RULES = ("single", "equal_worst_case", "equal_rss")
SIX = ("V", "k", "phi", "h", "hdot", "hddot")


def _block(c, key):
    i = c["inputs"]
    p = dict(lat=i["lat_rad"], h=i["h_m"], V=i["V_mps"], k=i["k_rad"], hddot=i["hddot_mps2"])
    if key.endswith("D_total"):
        return accalign.sensitivities(**p, term="D_total", height_term="linear")
    return accalign.sensitivities(**p, term="D")


@pytest.mark.parametrize("block", ["allowed_errors_for_deltaD_1mGal_D_total", "allowed_errors_for_deltaD_1mGal_D_motion_only"])
def test_allowed_errors_every_case(vectors, block):
    for c in vectors["D_sensitivities"]:
        want = c[block]
        s = _block(c, block)
        for rule in RULES:
            a = accalign.allocate(want["deltaD_mps2"], s, rule=rule)
            assert a.n_constrained == want["n_nonzero"]
            assert isinstance(a.n_constrained, int)
            for p in SIX:
                w = want["per_parameter"][p][rule]
                got = a.allowed[p]
                if w is None:
                    assert math.isnan(got), f"{c['case']} {p} {rule}: {got}"
                else:
                    assert abs(got - w) <= 1e-12 * abs(w), f"{c['case']} {p} {rule}: {got} vs {w}"
            assert math.isnan(a.allowed["Vdot"]) and math.isnan(a.allowed["kdot"])


def test_allocation_identities():
    s = accalign.sensitivities(0.7, 2000.0, 120.0, 0.4, hdot=2.0, term="D_total")
    delta = 1e-5
    lin = accalign.allocate(delta, s, rule="equal_worst_case")
    rss = accalign.allocate(delta, s, rule="equal_rss")
    used = [p for p in accalign.PARAMETERS if not math.isnan(lin.allowed[p])]
    assert_close("Σ|s|δp = Δ", sum(abs(s[p]) * lin.allowed[p] for p in used), delta, 1e-12)
    assert_close("rss = Δ", math.sqrt(sum((s[p] * rss.allowed[p]) ** 2 for p in used)), delta, 1e-12)
    # Equal weights reproduce the equal rules; an array in PARAMETERS order works too.
    ones = {p: 1.0 for p in accalign.PARAMETERS}
    wl = accalign.allocate(delta, s, rule="weighted_linear", weights=ones)
    arr = np.array([s[p] for p in accalign.PARAMETERS])
    wr = accalign.allocate(delta, arr, rule="weighted_rss", weights=np.ones(8))
    for p in used:
        assert_close(p, wl.allowed[p], lin.allowed[p], 1e-14)
        assert_close(p, wr.allowed[p], rss.allowed[p], 1e-14)
    # A zero weight allows no error on that parameter.
    w0 = accalign.allocate(delta, s, rule="weighted_linear", weights={"V": 0.0, "h": 1.0})
    assert w0.allowed["V"] == 0.0 and w0.allowed["h"] > 0


def test_allocation_broadcasts_over_delta():
    s = accalign.sensitivities(0.7, 0.0, 78.0, 1.5707963267949)
    a = accalign.allocate(np.array([1e-5, 2e-5]), s, rule="single")
    assert a.allowed["V"].shape == (2,) and a.n_constrained.dtype.kind == "i"
    assert_close("linear in Δ", a.allowed["V"][1], 2 * a.allowed["V"][0], 1e-15)


def test_allocation_errors():
    s = {"V": 1e-4, "h": 3e-6}
    with pytest.raises(ValueError, match="allowed error of D must be finite and positive"):
        accalign.allocate(0.0, s)
    with pytest.raises(ValueError, match="weights must be finite, non-negative"):
        accalign.allocate(1e-5, s, rule="weighted_linear", weights={"V": -1.0})
    with pytest.raises(ValueError, match="needs weights"):
        accalign.allocate(1e-5, s, rule="weighted_rss")
    with pytest.raises(ValueError, match="weights are used by the weighted rules only"):
        accalign.allocate(1e-5, s, weights={"V": 1.0})
    with pytest.raises(ValueError, match=r"unknown parameters \['speed'\]"):
        accalign.allocate(1e-5, {"speed": 1.0})
    with pytest.raises(ValueError, match="rule must be one of"):
        accalign.allocate(1e-5, s, rule="equal")
    with pytest.raises(ValueError, match=r"sensitivities must have shape \(8,\)"):
        accalign.allocate(1e-5, np.ones(6))


def _sigmas(vectors):
    i = vectors["three_accelerometer_direction_error"]["inputs"]
    return i["sigma_sa_rad"], i["sigma_a0_g"], i["sigma_a1"]


def test_sigma_triad_every_orientation(vectors):
    sa, a0, a1 = _sigmas(vectors)
    for o in vectors["three_accelerometer_direction_error"]["orientations"]:
        name = o["orientation"]
        u = np.array(o["u"]) * 2.5  # not normalised on purpose
        total = accalign.sigma_triad(sa, a0, a1, u) * 1e3
        per_comp = accalign.sigma_triad(sa, a0, a1, u, model="physical_per_component") * 1e3
        p1 = accalign.sigma_triad(sa, a0, a1, u, model="paper_p1") * 1e3
        assert_close(f"{name} total", total, o["sigma_phys_total_mrad"])
        assert_close(f"{name} per component", per_comp, o["sigma_phys_per_component_mrad"])
        assert_close(f"{name} P1", p1, o["sigma_paper_compatible_mrad"])
        assert_close(f"{name} MC total", total, o["sigma_MC_total_mrad"], MC_TOL)
        assert_close(f"{name} MC per component", per_comp, o["sigma_MC_per_component_mrad"], MC_TOL)
        assert_close(f"{name} F", accalign.orientation_function(u), o["F_gamma"])


def test_sigma_triad_vectorised_and_paper_variants(vectors):
    sa, a0, a1 = _sigmas(vectors)
    os_ = vectors["three_accelerometer_direction_error"]["orientations"]
    u = np.array([o["u"] for o in os_])
    got = accalign.sigma_triad(sa, a0, a1, u) * 1e3
    assert got.shape == (len(os_),)
    assert_close("total", got, [o["sigma_phys_total_mrad"] for o in os_])
    # theory §4.2: P1, P2, P3 all give 0.141 mrad on an axis, 0.173 on the diagonal.
    for model in ("paper_p1", "paper_p2", "paper_p3"):
        s = accalign.sigma_triad(sa, a0, a1, [[0, -1, 0], [-1, 1, 1]], model=model) * 1e3
        assert_close(model, s, [math.sqrt(0.02), math.sqrt(0.03)], 1e-12)
    # Sigmas broadcast too.
    s = accalign.sigma_triad(np.array([0.0, sa]), 0.0, 0.0, [1.0, 0.0, 0.0])
    assert_close("σ_sa alone on an axis", s, [0.0, sa], CLOSED_FORM_TOL)


def test_sigma_triad_errors_name_the_input():
    with pytest.raises(ValueError, match="sigma_sa_rad = -1 is invalid"):
        accalign.sigma_triad(-1.0, 0.0, 0.0, [1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"sample 1: direction = 0 is invalid: it must be finite and non-zero"):
        accalign.sigma_triad(1e-4, 0.0, 0.0, [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="model must be one of 'physical_total_angle'"):
        accalign.sigma_triad(1e-4, 0.0, 0.0, [1.0, 0.0, 0.0], model="physical")
