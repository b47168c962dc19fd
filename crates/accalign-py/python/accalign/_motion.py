"""Motion of the base: navigation state, the paper's parameters, the D terms, Eötvös and the
specific force (core module ``motion``; theory §5, §6; conventions §1)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, List, Mapping, NamedTuple, Optional, Tuple, Union

import numpy as np

from . import _accalign as _native
from ._args import pack, pack_and_call
from ._gravity import radii

__all__ = [
    "D_MODELS",
    "EOTVOS_MODELS",
    "NavState",
    "PaperMotion",
    "DTerms",
    "paper_to_ned",
    "ned_to_paper",
    "d_terms",
    "d_terms_paper",
    "eotvos",
    "specific_force",
]

#: Models of the motion term D^n (``model=`` / ``d_model=``; theory §5.7, §6.3–6.4):
#: ``"exact"`` — exact on the ellipsoid (default);
#: ``"harlan"`` — Harlan (1968) eq. 17 for the vertical D, with the exact D1, D2 (Harlan has
#: no horizontal terms);
#: ``"paper_spherical"`` — the paper's level: M + h, N + h replaced by r0 + h,
#: r0 = a (1 − f sin²φ);
#: ``"paper_geocentric"`` — the paper's geocentric formulas with exact geocentric coordinates
#: (equal to ``"exact"`` up to rounding; singular at the poles, where its D2 is meaningless).
D_MODELS: Tuple[str, ...] = tuple(_native.D_MODELS)

#: Eötvös corrections of :func:`eotvos` (theory §6.3): ``"exact"``, ``"harlan"``,
#: ``"classic"`` (spherical, ``2 Ω V_E cos φ + V²/R``).
EOTVOS_MODELS = ("exact", "harlan", "classic")


@dataclass(frozen=True, eq=False)  # fields may be arrays: identity equality, hashable
class NavState:
    """Navigation state of the base (conventions §1). Every field may be a scalar or an array;
    the functions taking a state broadcast its fields against their other arguments.

    Attributes
    ----------
    lat : float or array_like, shape (...)
        Geodetic latitude φ (rad).
    h : float or array_like, shape (...)
        Height above the ellipsoid (m).
    v_ned : array_like, shape (3,) or (..., 3)
        Velocity relative to the Earth in NED (m/s).
    a_ned : array_like, shape (3,) or (..., 3)
        ``dv^n/dt``, the time derivative of the NED velocity components (m/s²) — what
        differentiating a logged NED velocity gives (not the acceleration relative to the Earth).
    lon : float or array_like
        Longitude λ (rad), east positive. No formula depends on it; it is carried for logs.
    """

    lat: Any
    h: Any = 0.0
    v_ned: Any = field(default=(0.0, 0.0, 0.0))
    a_ned: Any = field(default=(0.0, 0.0, 0.0))
    lon: Any = 0.0

    @classmethod
    def from_paper(
        cls,
        lat: Any,
        h: Any,
        V: Any,
        k: Any,
        hdot: Any = 0.0,
        Vdot: Any = 0.0,
        kdot: Any = 0.0,
        hddot: Any = 0.0,
        *,
        lon: Any = 0.0,
    ) -> "NavState":
        """The state of a base moving with the paper's parameters (see :func:`paper_to_ned`)."""
        v, a = paper_to_ned(V, k, hdot, Vdot, kdot, hddot)
        return cls(lat=lat, h=h, v_ned=v, a_ned=a, lon=lon)


StateLike = Union[NavState, Mapping[str, Any]]


def state_fields(state: StateLike) -> tuple[Any, Any, Any, Any]:
    """``(lat, h, v_ned, a_ned)`` of a :class:`NavState` or a mapping with those keys."""
    if isinstance(state, NavState):
        return state.lat, state.h, state.v_ned, state.a_ned
    if isinstance(state, Mapping):
        missing = [k for k in ("lat", "h", "v_ned") if k not in state]
        if missing:
            raise ValueError(f"state is missing {missing} (needs lat, h, v_ned, a_ned)")
        return state["lat"], state["h"], state["v_ned"], state.get("a_ned", (0.0, 0.0, 0.0))
    raise TypeError(f"state must be an accalign.NavState or a mapping, got {type(state).__name__}")


class PaperMotion(NamedTuple):
    """The paper's motion parameters (theory §0, §6.3–6.4)."""

    V: Any
    """Horizontal ground speed V (m/s)."""
    k: Any
    """Course k (rad), clockwise from north, in [0, 2π)."""
    hdot: Any
    """Vertical speed ḣ (m/s), up positive."""
    Vdot: Any
    """Rate of speed V̇ (m/s²)."""
    kdot: Any
    """Rate of course k̇ (rad/s)."""
    hddot: Any
    """Vertical acceleration ḧ (m/s²), up positive."""


class DTerms(NamedTuple):
    """The paper's D terms (m/s²): north, east and **up** components of the motion term
    ``D^n = dv^n/dt + (2 Ω_ie^n + ω_en^n) × v^n`` (conventions §1), so that the NEU specific
    force is ``(γζ + D1, γη + D2, γ + D)``. 1 mGal = 1e-5 m/s²."""

    D1: Any
    """D1 = D_N (m/s²)."""
    D2: Any
    """D2 = D_E (m/s²)."""
    D: Any
    """D = −D_D, the vertical (up) term (m/s²)."""


def paper_to_ned(
    V: Any, k: Any, hdot: Any = 0.0, Vdot: Any = 0.0, kdot: Any = 0.0, hddot: Any = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """NED velocity and ``dv^n/dt`` from the paper's parameters (conventions §1):
    ``v^n = (V cos k, V sin k, −ḣ)``,
    ``dv^n/dt = (V̇ cos k − V k̇ sin k, V̇ sin k + V k̇ cos k, −ḧ)``.

    Parameters
    ----------
    V : float or array_like
        Horizontal ground speed (m/s).
    k : float or array_like
        Course (rad), clockwise from north.
    hdot, Vdot, kdot, hddot : float or array_like
        ḣ (m/s, up), V̇ (m/s²), k̇ (rad/s), ḧ (m/s², up).

    Returns
    -------
    (v_ned, a_ned) : numpy.ndarray, shape (..., 3) each
        m/s and m/s², NED.
    """
    p = pack(
        ("V", V, ()), ("k", k, ()), ("hdot", hdot, ()),
        ("Vdot", Vdot, ()), ("kdot", kdot, ()), ("hddot", hddot, ()),
    )
    out = _native.paper_to_ned(p.columns)
    return p.vector(out, 0), p.vector(out, 3)


def ned_to_paper(v_ned: Any, a_ned: Any = (0.0, 0.0, 0.0)) -> PaperMotion:
    """The paper's parameters of a NED velocity (m/s) and ``dv^n/dt`` (m/s²), each
    shape (3,) or (..., 3); inverse of :func:`paper_to_ned`. At zero horizontal speed the
    course is undefined and returned as 0, with k̇ = 0."""
    p = pack(("v_ned", v_ned, (3,)), ("a_ned", a_ned, (3,)))
    out = _native.ned_to_paper(p.columns)
    return PaperMotion(*(p.scalar(out, i) for i in range(6)))


def d_terms(
    lat: Any,
    h: Any,
    v_ned: Any,
    a_ned: Any = (0.0, 0.0, 0.0),
    *,
    model: str = "exact",
    ellipsoid: str = "WGS84",
) -> DTerms:
    """The paper's D terms from NED velocity and acceleration (theory §5, §6; conventions §1).

    Parameters
    ----------
    lat, h : float or array_like, shape (...)
        Geodetic latitude (rad) and height above the ellipsoid (m).
    v_ned : array_like, shape (3,) or (..., 3)
        Velocity relative to the Earth, NED (m/s).
    a_ned : array_like, shape (3,) or (..., 3)
        ``dv^n/dt`` (m/s², NED), see :class:`NavState`.
    model : {"exact", "harlan", "paper_spherical", "paper_geocentric"}
        See :data:`D_MODELS`.
    ellipsoid : {"WGS84", "GRS80"}

    Returns
    -------
    DTerms
        ``(D1, D2, D)`` (m/s²), each of the broadcast sample shape. Zero at rest.
    """
    specs = (("lat", lat, ()), ("h", h, ()), ("v_ned", v_ned, (3,)), ("a_ned", a_ned, (3,)))

    def native(columns: List[np.ndarray]) -> np.ndarray:
        # Written once by the native loop: no zero fill first (np.empty, not np.zeros).
        out = np.empty((3, columns[0].shape[0]))
        _native.d_terms(columns, out, model, ellipsoid)
        return out.T

    p, out = pack_and_call(specs, native)
    return DTerms(p.scalar(out, 0), p.scalar(out, 1), p.scalar(out, 2))


def d_terms_paper(
    lat: Any,
    h: Any,
    V: Any,
    k: Any,
    hdot: Any = 0.0,
    Vdot: Any = 0.0,
    kdot: Any = 0.0,
    hddot: Any = 0.0,
    *,
    model: str = "exact",
    ellipsoid: str = "WGS84",
) -> DTerms:
    """The paper's D terms from its motion parameters (theory §0, §6.3–6.4).

    Parameters
    ----------
    lat, h : float or array_like
        Geodetic latitude (rad), height above the ellipsoid (m).
    V, k : float or array_like
        Horizontal ground speed (m/s) and course (rad, clockwise from north).
    hdot, Vdot, kdot, hddot : float or array_like
        ḣ (m/s, up), V̇ (m/s²), k̇ (rad/s), ḧ (m/s², up).
    model, ellipsoid
        As in :func:`d_terms`.

    Returns
    -------
    DTerms
        ``(D1, D2, D)`` (m/s²).

    Examples
    --------
    Level flight due east at 78 m/s at 45°N (theory §6.5): D = −899.612 mGal.

    >>> import math, accalign
    >>> d = accalign.d_terms_paper(math.radians(45), 0.0, 78.0, math.pi / 2)
    >>> round(float(d.D) * 1e5, 3)
    -899.612
    """
    v, a = paper_to_ned(V, k, hdot, Vdot, kdot, hddot)
    return d_terms(lat, h, v, a, model=model, ellipsoid=ellipsoid)


def eotvos(
    lat: Any,
    h: Any,
    v_ned: Any,
    *,
    model: str = "exact",
    radius: Optional[Any] = None,
    ellipsoid: str = "WGS84",
) -> Any:
    """Eötvös correction E (m/s²), with ``D = ḧ − E`` for the exact model (theory §6.3).

    Parameters
    ----------
    lat, h : float or array_like
        Geodetic latitude (rad), height above the ellipsoid (m).
    v_ned : array_like, shape (3,) or (..., 3)
        Velocity relative to the Earth, NED (m/s); the down component is not used.
    model : {"exact", "harlan", "classic"}
        ``"exact"``: ``V_N²/(M+h) + V_E²/(N+h) + 2 Ω V_E cos φ``;
        ``"harlan"``: Harlan (1968) eq. 17, first order in the flattening;
        ``"classic"``: ``2 Ω V_E cos φ + V²/R`` on a sphere of radius ``radius``.
    radius : float or array_like, optional
        R (m) of ``"classic"``; default N + h at the point (then exact due east). Only
        allowed with ``model="classic"``.
    ellipsoid : {"WGS84", "GRS80"}

    Returns
    -------
    float or numpy.ndarray
        E (m/s²), broadcast sample shape.
    """
    if radius is not None and model != "classic":
        raise ValueError(f"radius is used by model='classic' only, got model={model!r}")
    if model == "classic" and radius is None:
        radius = np.add(radii(lat, ellipsoid=ellipsoid).N, h)
    if radius is None:
        radius = 0.0
    p = pack(("lat", lat, ()), ("h", h, ()), ("v_ned", v_ned, (3,)), ("radius", radius, ()))
    return p.scalar(_native.eotvos(p.columns, model, ellipsoid))


def specific_force(
    lat: Any,
    h: Any,
    v_ned: Any,
    a_ned: Any = (0.0, 0.0, 0.0),
    *,
    zeta: Any = 0.0,
    eta: Any = 0.0,
    gravity_model: str = "closed_form",
    d_model: str = "exact",
    ellipsoid: str = "WGS84",
) -> np.ndarray:
    """Specific force in NED, ``f^n = D^n − g^n`` (m/s², conventions §1): what a perfect triad
    aligned with NED reads. At rest ``f^n = −g^n = (γζ, γη, −γ)``.

    Parameters
    ----------
    lat, h, v_ned, a_ned
        As in :func:`d_terms`.
    zeta, eta : float or array_like
        Deflection of the vertical (rad), see :func:`gravity_vector`.
    gravity_model : {"closed_form", "paper_eq8", "paper_eq9"}
    d_model : {"exact", "harlan", "paper_spherical", "paper_geocentric"}
    ellipsoid : {"WGS84", "GRS80"}

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        ``(f_N, f_E, f_D)`` (m/s², NED). Its NEU components are the paper's
        ``(γζ + D1, γη + D2, γ + D)``.
    """
    p = pack(
        ("lat", lat, ()), ("h", h, ()), ("v_ned", v_ned, (3,)), ("a_ned", a_ned, (3,)),
        ("zeta", zeta, ()), ("eta", eta, ()),
    )
    return p.vector(_native.specific_force(p.columns, gravity_model, d_model, ellipsoid))
