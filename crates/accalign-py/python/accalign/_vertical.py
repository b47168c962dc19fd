"""True versus apparent vertical and the error Γ of a tilted vertical accelerometer (core
module ``vertical``; theory §3, §7; conventions §1).

Signs (conventions §1): in NED a triad at rest reads ``f^n = −g^n``; the apparent-vertical angle
θ is the angle between ``f`` and ``−g``. Only the horizontal specific force tilts ``f``.
"""

from __future__ import annotations

from typing import Any, NamedTuple, Optional

from . import _accalign as _native
from ._args import pack

__all__ = [
    "THETA_METHODS",
    "Tilt",
    "theta",
    "tilt",
    "gamma",
    "gamma_great_circle",
    "gamma_second_order",
    "max_tilt",
]

#: Forms of the apparent-vertical angle of :func:`theta` (theory §3):
#: ``"exact"`` — ``atan2(|g × f|, −g·f)``, the angle between f and −g (default);
#: ``"small"`` — ``sqrt(f_N² + f_E²)/|f|`` (= sin θ from the ellipsoid normal; g unused);
#: ``"small_over_g"`` — ``sqrt(f_N² + f_E²)/|g|``;
#: ``"legacy_eq1"`` — the paper's eq. (1) as printed, ``arccos(f_up/|g|)``: **legacy, do not
#: use for new work** (any change of |f| is misread as a tilt); NaN where |f_up| > |g|.
THETA_METHODS = ("exact", "small", "small_over_g", "legacy_eq1")

#: Earth rotation rate of WGS-84 (rad/s), the default ``omega`` of :func:`gamma_great_circle`.
OMEGA_WGS84 = 7.292115e-5


class Tilt(NamedTuple):
    """Tilt of the apparent vertical from the ellipsoid normal (rad), theory §3; the apparent
    up leans north by ``north`` and east by ``east`` (same sign convention as ζ, η)."""

    north: Any
    """Northward component (rad)."""
    east: Any
    """Eastward component (rad)."""
    angle: Any
    """Total angle θ = atan2(sqrt(f_N² + f_E²), −f_D) (rad), in [0, π]."""


def theta(f: Any, g: Optional[Any] = None, *, method: str = "exact") -> Any:
    """Apparent-vertical angle θ (rad) of the specific force ``f`` (theory §3).

    Parameters
    ----------
    f : array_like, shape (3,) or (..., 3)
        Specific force (m/s², NED), e.g. from :func:`accalign.specific_force`; finite, non-zero.
    g : array_like, shape (3,) or (..., 3), optional
        Gravity vector ``g^n`` (m/s², NED, down positive), e.g. from
        :func:`accalign.gravity_vector`. Required except for ``method="small"``.
    method : {"exact", "small", "small_over_g", "legacy_eq1"}
        See :data:`THETA_METHODS`.

    Returns
    -------
    float or numpy.ndarray
        θ (rad), broadcast sample shape.
    """
    if g is None:
        if method != "small":
            raise ValueError(f"g is required for method={method!r}")
        g = (0.0, 0.0, 0.0)
    p = pack(("f", f, (3,)), ("g", g, (3,)))
    return p.scalar(_native.theta(p.columns, method))


def tilt(f: Any) -> Tilt:
    """Tilt of ``f`` (m/s², NED, shape (3,) or (..., 3), finite and non-zero) from the
    ellipsoid normal, split into north and east components (theory §3; the
    ``theta_north_rad`` / ``theta_east_rad`` of the replay output). For a vertical ``f`` the
    direction is undefined and θ is returned as the north component."""
    p = pack(("f", f, (3,)))
    out = _native.tilt(p.columns)
    return Tilt(p.scalar(out, 0), p.scalar(out, 1), p.scalar(out, 2))


def gamma(eps: Any, f: Any) -> Any:
    """First-order error Γ = |ε| sqrt(f_N² + f_E²) (m/s²) of a vertical accelerometer tilted
    by ``eps`` (rad) from the vertical, for the specific force ``f`` (m/s², NED, shape (3,)
    or (..., 3)); the worst case over the tilt's azimuth (theory §7)."""
    p = pack(("eps", eps, ()), ("f", f, (3,)))
    return p.scalar(_native.gamma(p.columns))


def gamma_great_circle(eps: Any, V: Any, lat: Any, *, omega: Any = OMEGA_WGS84) -> Any:
    """Γ ≈ 2 Ω V |ε sin φ| (m/s²) of unaccelerated level flight on a great circle (theory §7,
    the paper's formula): tilt ``eps`` (rad), speed ``V`` (m/s), latitude ``lat`` (rad),
    Earth rate ``omega`` (rad/s). The paper's example (Ω = 7.3e-5, pole, 78 m/s,
    ε = 2.9e-4) gives 3.3e-6 m/s² ≈ 0.33 mGal."""
    p = pack(("eps", eps, ()), ("V", V, ()), ("lat", lat, ()), ("omega", omega, ()))
    return p.scalar(_native.gamma_great_circle(p.columns))


def gamma_second_order(eps: Any, g: Any) -> Any:
    """Second-order tilt error of the vertical channel, ``g ε²/2`` (m/s²), for gravity ``g``
    (m/s²) and tilt ``eps`` (rad) (theory §7): 4.1e-7 m/s² at 1′."""
    p = pack(("eps", eps, ()), ("g", g, ()))
    return p.scalar(_native.gamma_second_order(p.columns))


def max_tilt(gamma_allowed: Any, f_h: Any) -> Any:
    """Largest tilt ε = Γ_allowed/|f_h| (rad, first order) keeping Γ ≤ ``gamma_allowed``
    (m/s², ≥ 0) for the horizontal specific force ``f_h`` (m/s²); ``inf`` where f_h = 0
    (theory §7)."""
    p = pack(("gamma_allowed", gamma_allowed, ()), ("f_h", f_h, ()))
    return p.scalar(_native.max_tilt(p.columns))
