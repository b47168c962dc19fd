"""Radii of curvature (core ``earth``) against the ``D_terms`` derived M and N."""

from __future__ import annotations

import numpy as np

import accalign
from conftest import assert_close


def test_radii_match_every_case(vectors):
    for case in vectors["D_terms"]:
        r = accalign.radii(case["inputs"]["lat_rad"])
        assert_close(f"{case['name']} M", r.M, case["derived"]["M_m"])
        assert_close(f"{case['name']} N", r.N, case["derived"]["N_m"])
        assert isinstance(r.M, float)


def test_radii_vectorised_and_at_the_equator():
    lat = np.array([[0.0], [np.pi / 2]])
    m, n = accalign.radii(lat)
    assert m.shape == (2, 1) and n.shape == (2, 1)
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    assert_close("N(0) = a", n[0, 0], a)
    assert_close("M(0) = a(1 − e²)", m[0, 0], a * (1 - e2))
    assert_close("M(90°) = N(90°)", m[1, 0], n[1, 0])
