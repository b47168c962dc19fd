"""Reference ellipsoid and normal gravity (core modules ``earth`` and ``gravity``; theory §0,
§6.1, §6.2, §6.2a; conventions §1, §2)."""

from __future__ import annotations

from typing import Any, NamedTuple

from . import _accalign as _native
from ._args import pack

__all__ = ["ELLIPSOIDS", "GRAVITY_MODELS", "Radii", "radii", "normal_gravity", "gravity_vector"]

#: Reference ellipsoids every ``ellipsoid=`` argument accepts (conventions §2). Default WGS84.
ELLIPSOIDS = ("WGS84", "GRS80")

#: Normal-gravity models of the ``model=`` / ``gravity_model=`` arguments (theory §6.2):
#: ``"closed_form"`` — exact closed form at any height h ≥ 0 (physical, default);
#: ``"paper_eq8"`` — Somigliana plus the paper's height term exact in eq. (8);
#: ``"paper_eq9"`` — Somigliana plus the paper's linear height term of eq. (9).
GRAVITY_MODELS = ("closed_form", "paper_eq8", "paper_eq9")


class Radii(NamedTuple):
    """Principal radii of curvature of the ellipsoid (m), theory §6.1."""

    M: Any
    """Meridian radius ``M = a (1 − e²) / (1 − e² sin²φ)^{3/2}`` (m)."""
    N: Any
    """Prime-vertical radius ``N = a / (1 − e² sin²φ)^{1/2}`` (m)."""


def radii(lat: Any, *, ellipsoid: str = "WGS84") -> Radii:
    """Meridian and prime-vertical radii of curvature at geodetic latitude ``lat``.

    Parameters
    ----------
    lat : float or array_like, shape (...)
        Geodetic latitude φ (rad).
    ellipsoid : {"WGS84", "GRS80"}
        Reference ellipsoid.

    Returns
    -------
    Radii
        ``(M, N)`` (m), each shaped like ``lat`` (a float for a scalar ``lat``). Add the
        height h for the radii at the point, ``M + h`` and ``N + h``.
    """
    p = pack(("lat", lat, ()))
    out = _native.radii(p.columns, ellipsoid)
    return Radii(p.scalar(out, 0), p.scalar(out, 1))


def normal_gravity(
    lat: Any, h: Any = 0.0, *, model: str = "closed_form", ellipsoid: str = "WGS84"
) -> Any:
    """Magnitude of normal gravity γ(φ, h) (m/s²).

    Parameters
    ----------
    lat : float or array_like, shape (...)
        Geodetic latitude φ (rad).
    h : float or array_like, shape (...)
        Height above the ellipsoid (m); broadcast against ``lat``. ``"closed_form"`` is
        defined for h ≥ 0 (slightly below the ellipsoid it is extrapolated).
    model : {"closed_form", "paper_eq8", "paper_eq9"}
        See :data:`GRAVITY_MODELS`. ``"paper_eq9"`` errs by ≈ 3 G0 h²/r0² (1 mGal at 3.7 km).
    ellipsoid : {"WGS84", "GRS80"}

    Returns
    -------
    float or numpy.ndarray
        γ (m/s²), shape of ``lat`` and ``h`` broadcast together.

    Examples
    --------
    >>> import math, accalign
    >>> round(float(accalign.normal_gravity(math.radians(45.0), 0.0)), 12)
    9.806197769377
    """
    p = pack(("lat", lat, ()), ("h", h, ()))
    return p.scalar(_native.normal_gravity(p.columns, model, ellipsoid))


def gravity_vector(
    lat: Any,
    h: Any = 0.0,
    *,
    zeta: Any = 0.0,
    eta: Any = 0.0,
    model: str = "closed_form",
    ellipsoid: str = "WGS84",
) -> Any:
    """Gravity vector in NED, ``g^n = γ(φ, h) (−ζ, −η, 1)`` (m/s², conventions §1).

    Parameters
    ----------
    lat, h : float or array_like, shape (...)
        Geodetic latitude (rad) and height above the ellipsoid (m).
    zeta, eta : float or array_like, shape (...)
        Deflection of the vertical (rad): the astronomic up is tilted north by ζ and east by η.
    model : {"closed_form", "paper_eq8", "paper_eq9"}
        Model of γ, see :func:`normal_gravity`.
    ellipsoid : {"WGS84", "GRS80"}

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        ``(g_N, g_E, g_D)`` (m/s², NED; g_D = γ > 0). A level triad at rest reads ``−g^n``.
    """
    p = pack(("lat", lat, ()), ("h", h, ()), ("zeta", zeta, ()), ("eta", eta, ()))
    return p.vector(_native.gravity_vector(p.columns, model, ellipsoid))
