"""Analytic sensitivities of the D terms to the navigation parameters and their worst case over
a flight envelope (core modules ``sensitivity`` and ``budget::allocation``; theory §8)."""

from __future__ import annotations

import math
from typing import Any, Dict, Tuple, Union

import numpy as np

from . import _accalign as _native
from ._args import as_real, pack

__all__ = ["PARAMETERS", "SENSITIVITY_TERMS", "sensitivities", "worst_case_sensitivities"]

#: The navigation parameters of theory §8, in the core's order, with the unit of each
#: sensitivity ∂D/∂p: V (1/s), k (m/s² per rad), phi (m/s² per rad), h (1/s²), hdot (1/s),
#: hddot (dimensionless), Vdot (dimensionless), kdot (m/s per rad). As allowed errors
#: (:func:`accalign.allocate`) each is in the unit of p: m/s, rad, rad, m, m/s, m/s², m/s²,
#: rad/s.
PARAMETERS: Tuple[str, ...] = tuple(_native.PARAMETERS)

#: Which D the sensitivities are of (``term=``; theory §8):
#: ``"D"`` — the exact vertical motion term ``ḧ − V²cos²k/(M+h) − V²sin²k/(N+h) − 2ΩV sin k cos φ``;
#: ``"height"`` — the height term D_h of theory §6.2 (``height_term=`` picks eq. (8) or linear);
#: ``"D_total"`` — D + D_h, for when g is the surface value;
#: ``"D_paper_spherical"`` — the paper-level D with r = r0 + h;
#: ``"D1"``, ``"D2"`` — the exact horizontal terms.
SENSITIVITY_TERMS = ("D", "height", "D_total", "D_paper_spherical", "D1", "D2")

Grid = Union[float, Tuple[float, float, int]]


def _as_dict(p: Any, out: np.ndarray) -> Dict[str, Any]:
    return {name: p.scalar(out, i) for i, name in enumerate(PARAMETERS)}


def sensitivities(
    lat: Any,
    h: Any,
    V: Any,
    k: Any,
    hdot: Any = 0.0,
    Vdot: Any = 0.0,
    kdot: Any = 0.0,
    hddot: Any = 0.0,
    *,
    term: str = "D",
    height_term: str = "eq8",
    ellipsoid: str = "WGS84",
) -> Dict[str, Any]:
    """Partial derivatives ∂D/∂p of a D term at an operating point (theory §8).

    Parameters
    ----------
    lat, h : float or array_like
        Geodetic latitude (rad), height above the ellipsoid (m).
    V, k, hdot, Vdot, kdot, hddot : float or array_like
        The paper's motion parameters (m/s, rad, m/s, m/s², rad/s, m/s²), see
        :func:`accalign.paper_to_ned`. All arguments broadcast together.
    term : {"D", "height", "D_total", "D_paper_spherical", "D1", "D2"}
        See :data:`SENSITIVITY_TERMS`.
    height_term : {"eq8", "linear"}
        Height term of ``"height"`` and ``"D_total"``: exact in eq. (8) (default) or the
        linear eq. (9) form whose partials theory §8 prints (and the spec's vectors use).
    ellipsoid : {"WGS84", "GRS80"}

    Returns
    -------
    dict
        ``{p: ∂D/∂p}`` for every p of :data:`PARAMETERS`, in that order; units listed there.
        Each value has the broadcast sample shape.
    """
    p = pack(
        ("lat", lat, ()), ("h", h, ()), ("V", V, ()), ("k", k, ()), ("hdot", hdot, ()),
        ("Vdot", Vdot, ()), ("kdot", kdot, ()), ("hddot", hddot, ()),
    )
    return _as_dict(p, _native.sensitivities(p.columns, term, height_term, ellipsoid))


def _grid(name: str, value: Grid) -> Tuple[float, float, int]:
    if isinstance(value, tuple) and len(value) == 3:
        lo, hi, steps = value
        if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
            raise ValueError(f"{name} steps must be an int >= 1, got {steps!r}")
        lo_hi = as_real(name, [lo, hi], (2,))
        return float(lo_hi[0]), float(lo_hi[1]), int(steps)
    a = as_real(name, value)
    if a.ndim != 0:
        raise ValueError(f"{name} must be a number or a (min, max, steps) tuple, got shape {a.shape}")
    return float(a), float(a), 1


def worst_case_sensitivities(
    h: Any,
    V: Any,
    hdot: Any = 0.0,
    Vdot: Any = 0.0,
    kdot: Any = 0.0,
    hddot: Any = 0.0,
    *,
    lat: Grid,
    course: Grid = (0.0, 2.0 * math.pi, 361),
    term: str = "D",
    height_term: str = "eq8",
    ellipsoid: str = "WGS84",
) -> Dict[str, Any]:
    """The largest |∂D/∂p| over a flight envelope of courses and latitudes (theory §8: "at
    least over heading 0–360° and latitude"); feed the result to :func:`accalign.allocate`.

    Parameters
    ----------
    h, V, hdot, Vdot, kdot, hddot : float or array_like
        Height (m) and motion parameters (see :func:`sensitivities`), broadcast together;
        the envelope is searched for every sample.
    lat : float or (min, max, steps)
        Geodetic latitude (rad): one value or an evenly spaced grid, both ends included.
    course : float or (min, max, steps)
        Course k (rad, clockwise from north); default every degree of the full circle.
    term, height_term, ellipsoid
        As in :func:`sensitivities`.

    Returns
    -------
    dict
        ``{p: max |∂D/∂p|}`` (≥ 0) for every p of :data:`PARAMETERS`.
    """
    p = pack(
        ("h", h, ()), ("V", V, ()), ("hdot", hdot, ()),
        ("Vdot", Vdot, ()), ("kdot", kdot, ()), ("hddot", hddot, ()),
    )
    out = _native.worst_case_sensitivities(
        p.columns, _grid("course", course), _grid("lat", lat), term, height_term, ellipsoid
    )
    return _as_dict(p, out)
