"""Two-position calibration of one accelerometer axis (core module ``calibration``; theory
§2). Multi-position calibration of a triad will join here (``calibrate``)."""

from __future__ import annotations

from typing import Any, NamedTuple

from . import _accalign as _native
from ._args import pack

__all__ = ["AxisModel", "TwoPositionSigma", "two_position", "two_position_sigma"]


class AxisModel(NamedTuple):
    """Normalised output model of one axis, ``x* = a0 + a1 (f·1sa)`` (theory §1, eq. (A4))."""

    a0: Any
    """Bias a0 (m/s²)."""
    a1: Any
    """Scale factor a1 (dimensionless), nominally 1; the scale-factor error is a1 − 1."""


class TwoPositionSigma(NamedTuple):
    """One-sigma uncertainty of a two-position calibration (theory §2)."""

    a0: Any
    """σ_a0 = σ_x/√2 (m/s²)."""
    a1: Any
    """σ_a1 = σ_x/(√2 |g|) (dimensionless)."""


def two_position(x1: Any, x2: Any, g: Any) -> AxisModel:
    """Bias and scale factor from readings with the sensitive axis along and against gravity
    (theory §2, eqs. (B1), (B2)): ``a0 = (x1 + x2)/2``, ``a1 = (x1 − x2)/(2|g|)``.

    Parameters
    ----------
    x1 : float or array_like
        Normalised reading (m/s²) with the sensitive axis along g (pointing up: it reads +g).
    x2 : float or array_like
        Normalised reading (m/s²) with the sensitive axis against g.
    g : float or array_like
        Local gravity magnitude |g| (m/s², > 0), e.g. :func:`accalign.normal_gravity`.

    Returns
    -------
    AxisModel
        ``(a0, a1)``.

    Raises
    ------
    ValueError
        g not > 0, or x1 == x2 (the scale factor would be 0).

    Examples
    --------
    >>> import accalign
    >>> m = accalign.two_position(9.8081209975, -9.8071403325, 9.80665)
    >>> round(float(m.a0), 10), round(float(m.a1), 12)
    (0.0004903325, 1.0001)
    """
    p = pack(("x1", x1, ()), ("x2", x2, ()), ("g", g, ()))
    out = _native.two_position(p.columns)
    return AxisModel(p.scalar(out, 0), p.scalar(out, 1))


def two_position_sigma(sigma_x: Any, g: Any) -> TwoPositionSigma:
    """One-sigma of ``a0`` and ``a1`` from independent reading noise ``sigma_x`` (m/s², 1σ,
    ≥ 0, the same in both positions) and gravity ``g`` (m/s², > 0) (theory §2)."""
    p = pack(("sigma_x", sigma_x, ()), ("g", g, ()))
    out = _native.two_position_sigma(p.columns)
    return TwoPositionSigma(p.scalar(out, 0), p.scalar(out, 1))
