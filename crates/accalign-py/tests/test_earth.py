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


def test_geodetic_to_ecef_and_back():
    a, f = 6378137.0, 1 / 298.257223563
    b = a * (1 - f)
    assert_close("equator", accalign.geodetic_to_ecef(0.0, 0.0, 0.0), [a, 0.0, 0.0])
    assert_close("north pole z", accalign.geodetic_to_ecef(np.pi / 2, 0.3, 10.0)[2], b + 10.0)
    lat = np.radians(np.linspace(-89.5, 89.5, 37))[:, None]
    lon = np.radians(np.linspace(-179.0, 179.0, 37))[:, None]
    h = np.array([-1e4, 0.0, 8e3, 1e6, 3.6e7])
    r = accalign.geodetic_to_ecef(lat, lon, h)
    assert r.shape == (37, 5, 3)
    g = accalign.ecef_to_geodetic(r)
    assert isinstance(g, accalign.Geodetic) and g.lat.shape == (37, 5)
    assert_close("lat", g.lat, np.broadcast_to(lat, (37, 5)), 1e-14)
    assert_close("lon", g.lon, np.broadcast_to(lon, (37, 5)), 1e-14)
    assert np.abs(g.h - h).max() < 5e-8
    for ell in accalign.ELLIPSOIDS:
        one = accalign.ecef_to_geodetic(accalign.geodetic_to_ecef(0.7, -2.0, 8e3, ellipsoid=ell), ellipsoid=ell)
        assert isinstance(one.lat, float)
        assert_close(ell, [one.lat, one.lon, one.h], [0.7, -2.0, 8e3], 1e-12)
    polar = accalign.ecef_to_geodetic([0.0, 0.0, -b - 5.0])
    assert_close("south pole", [polar.lat, polar.lon, polar.h], [-np.pi / 2, 0.0, 5.0], 1e-9)
