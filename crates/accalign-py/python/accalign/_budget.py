"""Error budgets: allowed navigation-parameter errors for an allowed |δD| (theory §8) and the
triad's total direction error σ(γ) (theory §4) (core modules ``budget::allocation`` and
``budget::triad``)."""

from __future__ import annotations

from typing import Any, Dict, Mapping, NamedTuple, Optional, Union

import numpy as np

from . import _accalign as _native
from ._args import as_real, pack
from ._sensitivity import PARAMETERS

__all__ = [
    "ALLOCATION_RULES",
    "TRIAD_MODELS",
    "Allocation",
    "allocate",
    "sigma_triad",
    "orientation_function",
]

#: How the allowed error Δ is shared, ``δp_i = w_i Δ/|s_i|`` (theory §8):
#: ``"single"`` (w = 1, each parameter alone), ``"equal_worst_case"`` (w = 1/n, so
#: Σ|s_i|δp_i ≤ Δ), ``"equal_rss"`` (w = 1/√n, so the rss is Δ), ``"weighted_linear"``
#: (given weights scaled to Σw = 1), ``"weighted_rss"`` (scaled to Σw² = 1); n counts the
#: parameters with non-zero sensitivity.
ALLOCATION_RULES = ("single", "equal_worst_case", "equal_rss", "weighted_linear", "weighted_rss")

#: Closed forms of σ²(γ) = A + B F(γ) (theory §4): ``"physical_total_angle"`` (σ_sa the rms
#: total misalignment angle; Monte-Carlo verified; default), ``"physical_per_component"`` (σ_sa
#: per component), ``"paper_p1"`` (reproduces the paper's 0.141 / 0.173 mrad, not physically
#: derived), ``"paper_p2"``, ``"paper_p3"`` (documented variants).
TRIAD_MODELS = (
    "physical_total_angle",
    "physical_per_component",
    "paper_p1",
    "paper_p2",
    "paper_p3",
)

SensitivityLike = Union[Mapping[str, Any], Any]


class Allocation(NamedTuple):
    """Allowed parameter errors for |δD| ≤ Δ (theory §8)."""

    allowed: Dict[str, Any]
    """``{p: δp}`` in the unit of each parameter (see :data:`accalign.PARAMETERS`); NaN where
    the sensitivity is zero (the parameter is not constrained by this D)."""
    n_constrained: Any
    """Number of parameters with non-zero sensitivity (int, or an int array)."""


def _per_parameter(name: str, value: SensitivityLike, default: float) -> Any:
    """A mapping ``{p: value}`` (missing p → ``default``) or an array ``(..., 8)`` as an
    array of shape ``(..., 8)`` in :data:`PARAMETERS` order."""
    if isinstance(value, Mapping):
        unknown = sorted(set(value) - set(PARAMETERS))
        if unknown:
            raise ValueError(f"{name} has unknown parameters {unknown}; known: {list(PARAMETERS)}")
        cols = [as_real(f"{name}[{p!r}]", value.get(p, default)) for p in PARAMETERS]
        return np.stack(np.broadcast_arrays(*cols), axis=-1)
    return value


def allocate(
    delta: Any,
    sensitivities: SensitivityLike,
    *,
    rule: str = "single",
    weights: Optional[SensitivityLike] = None,
) -> Allocation:
    """Allowed navigation-parameter errors keeping |δD| ≤ Δ (theory §8).

    Parameters
    ----------
    delta : float or array_like
        Allowed error Δ of D (m/s², > 0; 1 mGal = 1e-5 m/s²).
    sensitivities : dict or array_like, shape (8,) or (..., 8)
        ∂D/∂p as returned by :func:`accalign.sensitivities` or
        :func:`accalign.worst_case_sensitivities` (missing keys count as 0), or an array in
        :data:`accalign.PARAMETERS` order. |s| ≤ 1e-15 counts as zero.
    rule : {"single", "equal_worst_case", "equal_rss", "weighted_linear", "weighted_rss"}
        See :data:`ALLOCATION_RULES`.
    weights : dict or array_like, optional
        Weights (≥ 0) of the weighted rules (missing keys count as 0); not allowed with the
        other rules.

    Returns
    -------
    Allocation
        ``(allowed, n_constrained)``.

    Raises
    ------
    ValueError
        Δ not > 0, weights negative or all zero on the constrained parameters.
    """
    weighted = rule in ("weighted_linear", "weighted_rss")
    if weights is not None and not weighted:
        raise ValueError(f"weights are used by the weighted rules only, got rule={rule!r}")
    if weighted and weights is None:
        raise ValueError(f"rule={rule!r} needs weights")
    s = _per_parameter("sensitivities", sensitivities, 0.0)
    w = _per_parameter("weights", weights, 0.0) if weights is not None else np.ones(8)
    p = pack(("delta", delta, ()), ("sensitivities", s, (8,)), ("weights", w, (8,)))
    out = _native.allocate(p.columns, rule)
    allowed = {name: p.scalar(out, i) for i, name in enumerate(PARAMETERS)}
    n = p.scalar(out, 8)
    return Allocation(allowed, n.astype(int) if isinstance(n, np.ndarray) else int(n))


def sigma_triad(
    sigma_sa: Any,
    sigma_a0: Any,
    sigma_a1: Any,
    direction: Any,
    *,
    model: str = "physical_total_angle",
) -> Any:
    """Rms total direction error σ (rad) of a triad of three orthogonal accelerometers for a
    specific force along ``direction`` (theory §4, conclusion 2): σ² = A + B F(γ).

    Parameters
    ----------
    sigma_sa : float or array_like
        1σ misalignment between mark and sensitive axis (rad): the rms total angle for the
        ``physical_total_angle`` and paper models, per component for
        ``physical_per_component``.
    sigma_a0 : float or array_like
        1σ bias as a fraction of |f| = g (dimensionless, "in g").
    sigma_a1 : float or array_like
        1σ scale-factor error (dimensionless).
    direction : array_like, shape (3,) or (..., 3)
        Direction of the specific force in the triad's axes (any non-zero length).
    model : {"physical_total_angle", "physical_per_component", "paper_p1", "paper_p2", "paper_p3"}
        See :data:`TRIAD_MODELS`.

    Returns
    -------
    float or numpy.ndarray
        σ (rad).

    Raises
    ------
    ValueError
        A negative sigma or a zero direction (the message names it and the sample).
    """
    p = pack(
        ("sigma_sa", sigma_sa, ()), ("sigma_a0", sigma_a0, ()), ("sigma_a1", sigma_a1, ()),
        ("direction", direction, (3,)),
    )
    return p.scalar(_native.sigma_triad(p.columns, model))


def orientation_function(direction: Any) -> Any:
    """Orientation function ``F(γ) = 3 (c1²c2² + c2²c3² + c3²c1²)`` (dimensionless, in
    [0, 1]) of ``direction`` (shape (3,) or (..., 3), triad axes, any non-zero length),
    theory §4.1: 0 along an instrument axis, 1 on the eight cube diagonals."""
    p = pack(("direction", direction, (3,)))
    return p.scalar(_native.orientation_function(p.columns))
