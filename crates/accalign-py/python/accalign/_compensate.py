"""Streaming compensation of triad readings (core module ``compensate``; theory §9
conclusion 4; conventions §1): ``f_comp^b = f_meas^b − C_n^b D^n``."""

from __future__ import annotations

from typing import Any, Dict, Tuple

import numpy as np

from . import _accalign as _native
from ._args import as_real, pack
from ._motion import StateLike, state_fields

__all__ = ["COMPENSATED_FIELDS", "Compensator"]

#: Keys of a compensation result, in order, with their widths (3: a vector ``(..., 3)``; 1: a
#: value of the sample shape). Units: ``_mps2`` m/s², ``_rad`` rad. Body FRD axes (those of
#: ``f``): ``f_comp_mps2`` (``f_meas − C_n^b D^n``; for a perfect, aligned triad
#: ``−C_n^b g^n``), ``motion_accel_mps2`` (``a_rel^b = f_meas + C_n^b g^n − C_n^b (2Ω×v)``,
#: acceleration relative to the Earth free of gravity and Earth rate), ``expected_mps2``
#: (``C_n^b (D^n − g^n)``, what a perfect triad reads). NED: ``d_ned_mps2`` (``D^n``),
#: ``gravity_ned_mps2`` (``g^n``). Scalars: ``d1_mps2``, ``d2_mps2``, ``d_mps2`` (the paper's
#: D1, D2, D), ``eotvos_mps2`` (exact Eötvös E, D = ḧ − E), ``normal_gravity_mps2`` (γ at the
#: point), ``theta_rad``, ``theta_north_rad``, ``theta_east_rad`` (tilt of the raw apparent
#: vertical ``C_b^n f_meas`` from the ellipsoid normal), ``theta_comp_rad``,
#: ``theta_comp_north_rad``, ``theta_comp_east_rad`` (the same of ``C_b^n f_comp``: the
#: deflection plus the triad's own errors), ``gamma_mps2`` (Γ of a vertical accelerometer
#: along the body's down axis, theory §7).
COMPENSATED_FIELDS: Tuple[Tuple[str, int], ...] = tuple(
    (str(name), int(width)) for name, width in _native.COMPENSATED_FIELDS
)


def _attitude(c_bn: Any, scalar_first: bool) -> Tuple[np.ndarray, str]:
    """``c_bn`` as a checked float64 array and its kind, ``"dcm"`` or ``"quat"``."""
    shape = np.shape(c_bn)
    if len(shape) >= 2 and tuple(shape[-2:]) == (3, 3):
        return as_real("c_bn", c_bn, (3, 3)), "dcm"
    if len(shape) >= 1 and shape[-1] == 4:
        q = as_real("c_bn", c_bn, (4,))
        return (q[..., [1, 2, 3, 0]] if scalar_first else q), "quat"
    raise ValueError(
        "c_bn must be a rotation matrix C_b^n of shape (3, 3) or (N, 3, 3), or a unit "
        f"quaternion q_nb of shape (4,) or (N, 4), got shape {tuple(shape)}"
    )


def _single(a: np.ndarray, core: int) -> bool:
    return a.ndim == core


class Compensator:
    """Streaming compensator (theory §9 conclusion 4): stateless per sample; holds the Earth
    model, the deflection of the vertical at the site, the gravity model and the D model.

    Parameters
    ----------
    ellipsoid : {"WGS84", "GRS80"}
    zeta, eta : float
        Deflection of the vertical at the site (rad), see :func:`accalign.gravity_vector`.
    gravity_model : {"closed_form", "paper_eq8", "paper_eq9"}
        See :data:`accalign.GRAVITY_MODELS`.
    d_model : {"exact", "harlan", "paper_spherical", "paper_geocentric"}
        See :data:`accalign.D_MODELS`.

    Notes
    -----
    Attitudes ``c_bn`` are ``C_b^n`` (body FRD to NED) as a rotation matrix (orthonormal
    within 1e-6, det +1), or the equivalent Hamilton unit quaternion ``q_nb`` rotating body
    vectors into NED, given **scalar last** ``(x, y, z, w)`` like the project's JSON schemas,
    ROS and ``scipy.spatial.transform.Rotation.as_quat()`` (``scalar_first=True`` for
    ``(w, x, y, z)``). A ROS attitude (body FLU in world ENU) must first be converted to
    FRD in NED.
    """

    __slots__ = ("_inner",)

    def __init__(
        self,
        *,
        ellipsoid: str = "WGS84",
        zeta: float = 0.0,
        eta: float = 0.0,
        gravity_model: str = "closed_form",
        d_model: str = "exact",
    ) -> None:
        z, e = as_real("zeta", zeta), as_real("eta", eta)
        if z.ndim or e.ndim:
            raise ValueError("zeta and eta must be numbers (one site per compensator)")
        self._inner = _native.Compensator(ellipsoid, float(z), float(e), gravity_model, d_model)

    @property
    def ellipsoid(self) -> str:
        """Reference ellipsoid name."""
        return self._inner.ellipsoid

    @property
    def zeta(self) -> float:
        """Deflection of the vertical, north component ζ (rad)."""
        return self._inner.zeta

    @property
    def eta(self) -> float:
        """Deflection of the vertical, east component η (rad)."""
        return self._inner.eta

    @property
    def gravity_model(self) -> str:
        """Gravity model name."""
        return self._inner.gravity_model

    @property
    def d_model(self) -> str:
        """Motion-term model name."""
        return self._inner.d_model

    def __repr__(self) -> str:
        return repr(self._inner)

    def compensate(
        self, c_bn: Any, state: StateLike, f: Any, *, scalar_first: bool = False
    ) -> Dict[str, Any]:
        """Compensates raw readings ``f`` taken with attitude ``c_bn`` at ``state``.

        One sample (``c_bn`` (3, 3) or (4,), scalar state fields, ``f`` (3,)) takes a fast
        per-sample path; arrays of samples (``c_bn`` (N, 3, 3) or (N, 4), state fields (N,)
        and (N, 3), ``f`` (N, 3), broadcast together) are compensated in one native call
        with the GIL released.

        Parameters
        ----------
        c_bn : array_like, shape (3, 3), (..., 3, 3), (4,) or (..., 4)
            Attitude ``C_b^n`` or quaternion ``q_nb`` (see the class notes).
        state : NavState or mapping
            Navigation state with ``lat`` (rad), ``h`` (m), ``v_ned`` (m/s, NED) and
            ``a_ned`` (``dv^n/dt``, m/s², NED).
        f : array_like, shape (3,) or (..., 3)
            Raw specific-force reading (m/s²) in the triad's body FRD axes.
        scalar_first : bool
            Quaternions given as ``(w, x, y, z)``.

        Returns
        -------
        dict
            The keys of :data:`COMPENSATED_FIELDS`; floats and (3,) arrays for one sample,
            arrays of the broadcast sample shape (and ``(..., 3)``) otherwise.
        """
        att, kind = _attitude(c_bn, scalar_first)
        lat, h, v_ned, a_ned = state_fields(state)
        core = 2 if kind == "dcm" else 1
        args = [
            as_real("state.lat", lat), as_real("state.h", h),
            as_real("state.v_ned", v_ned, (3,)), as_real("state.a_ned", a_ned, (3,)),
            as_real("f", f, (3,)),
        ]
        if _single(att, core) and all(_single(a, c) for a, c in zip(args, (0, 0, 1, 1, 1))):
            row = self._inner.compensate_one(
                att.ravel().tolist(), float(args[0]), float(args[1]),
                args[2].tolist(), args[3].tolist(), args[4].tolist(),
            )
            return _unflatten(np.asarray(row)[None, :], None)
        p = pack(
            ("c_bn", att, att.shape[att.ndim - core :]), ("state.lat", args[0], ()),
            ("state.h", args[1], ()), ("state.v_ned", args[2], (3,)),
            ("state.a_ned", args[3], (3,)), ("f", args[4], (3,)),
        )
        return _unflatten(self._inner.compensate_many(p.columns, kind), p)

    def expected_reading(self, c_bn: Any, state: StateLike, *, scalar_first: bool = False) -> Any:
        """What a perfect, aligned triad reads, ``C_n^b (D^n − g^n)`` (m/s², body FRD axes),
        shape ``(..., 3)``; arguments as in :meth:`compensate`. Use it to simulate readings."""
        att, kind = _attitude(c_bn, scalar_first)
        lat, h, v_ned, a_ned = state_fields(state)
        core = att.shape[att.ndim - (2 if kind == "dcm" else 1) :]
        p = pack(
            ("c_bn", att, core), ("state.lat", lat, ()), ("state.h", h, ()),
            ("state.v_ned", v_ned, (3,)), ("state.a_ned", a_ned, (3,)),
        )
        return p.vector(self._inner.expected_reading_many(p.columns, kind))


def _unflatten(out: np.ndarray, p: Any) -> Dict[str, Any]:
    """A native result (N, 27) as the dict of :data:`COMPENSATED_FIELDS` (``p`` None: one
    sample, floats and (3,) arrays)."""
    result: Dict[str, Any] = {}
    col = 0
    for name, width in COMPENSATED_FIELDS:
        if p is None:
            result[name] = out[0, col : col + width].copy() if width > 1 else float(out[0, col])
        elif width > 1:
            result[name] = p.vector(out, col, width)
        else:
            result[name] = p.scalar(out, col)
        col += width
    return result
