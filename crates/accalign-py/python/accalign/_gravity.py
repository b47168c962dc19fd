"""Reference ellipsoid and normal gravity (core modules ``earth`` and ``gravity``; theory §0,
§6.1, §6.2, §6.2a; conventions §1, §2)."""

from __future__ import annotations

from typing import Any, NamedTuple, Tuple

from . import _accalign as _native
from ._args import pack

__all__ = [
    "ELLIPSOIDS",
    "GRAVITY_MODELS",
    "Radii",
    "radii",
    "Geodetic",
    "geodetic_to_ecef",
    "ecef_to_geodetic",
    "normal_gravity",
    "gravity_vector",
]

#: Reference ellipsoids every ``ellipsoid=`` argument accepts (conventions §2). Default WGS84.
ELLIPSOIDS = ("WGS84", "GRS80")

#: Normal-gravity models of the ``model=`` / ``gravity_model=`` arguments (theory §6.2):
#: ``"closed_form"`` — exact closed form at any height h ≥ 0 (physical, default);
#: ``"paper_eq8"`` — Somigliana plus the paper's height term exact in eq. (8);
#: ``"paper_eq9"`` — Somigliana plus the paper's linear height term of eq. (9).
GRAVITY_MODELS: Tuple[str, ...] = tuple(_native.GRAVITY_MODELS)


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


class Geodetic(NamedTuple):
    """Geodetic coordinates of a point (theory §0, §5.3)."""

    lat: Any
    """Geodetic latitude φ (rad), in [−π/2, π/2]."""
    lon: Any
    """Longitude λ (rad), east positive, in (−π, π]."""
    h: Any
    """Height above the ellipsoid along its normal (m)."""


def geodetic_to_ecef(lat: Any, lon: Any, h: Any = 0.0, *, ellipsoid: str = "WGS84") -> Any:
    """ECEF position ``r_e = ((N+h) cos φ cos λ, (N+h) cos φ sin λ, (N(1−e²)+h) sin φ)`` (m)
    of geodetic coordinates (theory §0, §5.3).

    Parameters
    ----------
    lat, lon : float or array_like, shape (...)
        Geodetic latitude φ and longitude λ (rad).
    h : float or array_like, shape (...)
        Height above the ellipsoid (m).
    ellipsoid : {"WGS84", "GRS80"}

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        ``(x, y, z)`` (m), Earth-centred Earth-fixed, z along the polar axis.
    """
    p = pack(("lat", lat, ()), ("lon", lon, ()), ("h", h, ()))
    return p.vector(_native.geodetic_to_ecef(p.columns, ellipsoid))


def ecef_to_geodetic(r_ecef: Any, *, ellipsoid: str = "WGS84") -> Geodetic:
    """Geodetic coordinates of an ECEF position, the inverse of :func:`geodetic_to_ecef`
    (theory §0, §5.3): Bowring's iteration, to 1 ulp of φ and ≈ 1e-8 m of h from 10 km below
    the ellipsoid to 4·10⁷ m above it. On the polar axis λ = 0.

    Parameters
    ----------
    r_ecef : array_like, shape (3,) or (..., 3)
        ECEF position (m).
    ellipsoid : {"WGS84", "GRS80"}

    Returns
    -------
    Geodetic
        ``(lat, lon, h)`` (rad, rad, m), each of the sample shape (floats for one position).
    """
    p = pack(("r_ecef", r_ecef, (3,)))
    out = _native.ecef_to_geodetic(p.columns, ellipsoid)
    return Geodetic(p.scalar(out, 0), p.scalar(out, 1), p.scalar(out, 2))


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
