"""Estimation of the triad's bias, mounting misalignment and scale factors from compensated
readings on a moving base (core module ``alignment``; theory §9, conventions §3 and §5).

Model, in the triad's axes: ``f_meas = f_true + μ × f_true + diag(s) f_true + b``, with
``f_true = C_n^b (D^n − g^n)`` known from the navigation data (``expected_mps2`` of
:meth:`accalign.Compensator.compensate`). The residual ``y = f_meas − f_true`` is linear in
the nine states ``(b, μ, s)``; the estimator sums its normal equations in constant memory.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np

from . import _accalign as _native
from ._args import pack

__all__ = ["AlignmentEstimator"]

_BOUND_KEYS = ("max_bias_mps2", "max_misalignment_rad", "max_scale_factor_error")
# (value key, sigma key, observable key) of the state groups b, μ, s, in the core's order.
_GROUPS = (
    ("bias_mps2", "bias_sigma_mps2", "bias"),
    ("misalignment_rad", "misalignment_sigma_rad", "misalignment"),
    ("scale_factor_error", "scale_factor_error_sigma", "scale_factor"),
)


class AlignmentEstimator:
    """Running least-squares estimate of bias b (m/s²), small-angle mounting misalignment μ
    (rad) and, optionally, scale-factor errors s, in the triad's axes (conventions §3, §5).

    Parameters
    ----------
    bias, misalignment, scale_factor : bool
        Which state groups to estimate (bias and misalignment by default, scale factors off).
    """

    __slots__ = ("_inner",)

    def __init__(self, *, bias: bool = True, misalignment: bool = True, scale_factor: bool = False) -> None:
        self._inner = _native.AlignmentEstimator(bool(bias), bool(misalignment), bool(scale_factor))

    @property
    def count(self) -> int:
        """Number of samples summed so far."""
        return self._inner.count

    def __len__(self) -> int:
        return self._inner.count

    def __repr__(self) -> str:
        return repr(self._inner)

    def push(self, y: Any, f_true: Any) -> int:
        """Adds samples (GIL released for arrays).

        Parameters
        ----------
        y : array_like, shape (3,) or (..., 3)
            Residual ``f_meas − f_true`` (m/s², body axes).
        f_true : array_like, shape (3,) or (..., 3)
            Expected specific force ``C_n^b (D^n − g^n)`` (m/s², body axes).

        Returns
        -------
        int
            Number of samples added.
        """
        p = pack(("y", y, (3,)), ("f_true", f_true, (3,)))
        return self._inner.push(p.columns)

    def push_compensated(self, f_meas: Any, compensated: Mapping[str, Any]) -> int:
        """Adds the readings ``f_meas`` (m/s², body, (3,) or (..., 3)) with the result of
        :meth:`accalign.Compensator.compensate` for them: ``f_true`` is its
        ``expected_mps2`` and ``y = f_meas − f_true``."""
        f_true = compensated["expected_mps2"]
        return self.push(np.subtract(f_meas, f_true), f_true)

    def merge(self, other: "AlignmentEstimator") -> None:
        """Adds the sums of another estimator (e.g. of another log segment)."""
        if not isinstance(other, AlignmentEstimator):
            raise TypeError(f"other must be an AlignmentEstimator, got {type(other).__name__}")
        self._inner.merge(other._inner)

    def reset(self) -> None:
        """Forgets every sample."""
        self._inner.reset()

    def estimate(self, *, bounds: Optional[Mapping[str, float]] = None) -> Dict[str, Any]:
        """The estimate from the samples so far: unconstrained least squares (unobservable
        states held at 0), or within ``bounds`` (a QP solved with clarabel).

        Parameters
        ----------
        bounds : mapping, optional
            Box bounds ``max_bias_mps2`` (m/s²), ``max_misalignment_rad`` (rad),
            ``max_scale_factor_error`` (dimensionless), each |state| ≤ bound; a missing key is
            no bound.

        Returns
        -------
        dict
            Keys as the ``estimate`` block of the replay summary (conventions §5) and the
            ``accalign.Alignment`` schema: ``bias_mps2``, ``bias_sigma_mps2``,
            ``misalignment_rad``, ``misalignment_sigma_rad`` (arrays (3,)),
            ``scale_factor_error``, ``scale_factor_error_sigma`` (arrays (3,), or None when not
            estimated), ``observable`` (``{"bias": [bool]*3, "misalignment": [...],
            "scale_factor": [...]}``), ``active_bounds`` (the states at a bound, as in the
            replay summary: ``"bias_x:upper"``, ``"misalignment_z:lower"``,
            ``"scale_factor_y:upper"``, …), ``residual_rms_mps2`` (array (3,)) and
            ``samples_used`` (int).
            Sigmas are NaN for states not estimated or not observable.

        Raises
        ------
        ValueError
            No sample pushed yet, a negative bound, or the bounded solve failed.
        """
        native_bounds: Optional[Tuple[float, float, float]] = None
        if bounds is not None:
            unknown = sorted(set(bounds) - set(_BOUND_KEYS))
            if unknown:
                raise ValueError(f"bounds has unknown keys {unknown}; known: {list(_BOUND_KEYS)}")
            b, m, s = (float(bounds.get(k, math.inf)) for k in _BOUND_KEYS)
            native_bounds = (b, m, s)
        x_list, sigma_list, observable, residual, count, active = self._inner.estimate(native_bounds)
        x, sigma = np.asarray(x_list), np.asarray(sigma_list)
        selected = self._inner.selection
        out: Dict[str, Any] = {}
        for g, (key, sigma_key, _) in enumerate(_GROUPS):
            scale_off = g == 2 and not selected[2]  # reported as None, like the summary JSON
            out[key] = None if scale_off else x[3 * g : 3 * g + 3].copy()
            out[sigma_key] = None if scale_off else sigma[3 * g : 3 * g + 3].copy()
        out["observable"] = {
            name: [bool(o) for o in observable[3 * g : 3 * g + 3]]
            for g, (_, _, name) in enumerate(_GROUPS)
            if g < 2 or selected[2]
        }
        out["active_bounds"] = [
            f"{_GROUPS[i // 3][2]}_{'xyz'[i % 3]}:{'upper' if a else 'lower'}"
            for i, a in enumerate(active)
            if a is not None
        ]
        out["residual_rms_mps2"] = np.asarray(residual)
        out["samples_used"] = int(count)
        return out
