"""Plots of a replay result (needs the ``accalign[plot]`` extra: matplotlib).

:func:`plot_replay` draws a **replay result** — the dict that :func:`accalign.replay` returns —
into a PNG file. It reads these keys (arrays float64, SI units; other keys are ignored):

====================================  ================  ==========================================
key                                   shape             content
====================================  ================  ==========================================
``"t"``                               (N,)              sample times (s, any epoch: the plot
                                                        starts at ``t[0]``), increasing
``"d_terms_mps2"``                    (N, 3)            the paper's D terms D1, D2, D (m/s²);
                                                        a mapping ``{"D1": (N,), "D2": (N,),
                                                        "D": (N,)}`` or a
                                                        :class:`accalign.DTerms` works too
``"vertical_compensated_mps2"``       (N,)              compensated vertical channel: the
                                                        up component of the compensated
                                                        specific force in NED (m/s²), ≈ γ
``"normal_gravity_mps2"`` (optional)  (N,)              γ at the point (m/s²); when given, the
                                                        vertical panel shows the residual
                                                        ``vertical − γ`` in mGal
``"theta_rad"``                       (N,)              apparent-vertical angle θ (rad) of the
                                                        raw specific force
``"theta_comp_rad"`` (optional)       (N,)              the same after compensation (rad)
``"alignment"`` (optional)            mapping           running misalignment estimate:
                                                        ``"t"`` (M,) s (default: ``t``, M = N),
                                                        ``"misalignment_rad"`` (M, 3),
                                                        ``"misalignment_sigma_rad"`` (M, 3)
                                                        1-sigma (NaN where unobservable)
====================================  ================  ==========================================

The scalar keys are also those of :meth:`accalign.Compensator.compensate`, so a result can be
assembled from a compensation run with :func:`replay_result_from_compensated`.
"""

from __future__ import annotations

import os
from typing import Any, Dict, Mapping, Optional, Union

import numpy as np

from ._accalign import MGAL_MPS2 as MGAL

__all__ = ["plot_replay", "replay_result_from_compensated"]

PathLike = Union[str, "os.PathLike[str]"]


def _require_matplotlib() -> Any:
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError(
            "accalign.plot needs matplotlib: pip install 'accalign[plot]'"
        ) from e
    return Figure, FigureCanvasAgg


def _series(name: str, value: Any, n: Optional[int], width: Optional[int] = None) -> np.ndarray:
    a = np.asarray(value, dtype=np.float64)
    want = (n,) if width is None else (n, width)
    if a.ndim != len(want) or (n is not None and a.shape[0] != n) or (
        width is not None and a.shape[1] != width
    ):
        shape = "(N,)" if width is None else f"(N, {width})"
        raise ValueError(f"result[{name!r}] must have shape {shape} with N = {n}, got {a.shape}")
    return a


def replay_result_from_compensated(t: Any, compensated: Mapping[str, Any], c_bn: Any = None) -> Dict[str, Any]:
    """A replay result (module doc) from the times ``t`` (N,) (s) and the dict of
    :meth:`accalign.Compensator.compensate` for N samples. The compensated vertical channel is
    the up component of ``C_b^n f_comp`` (m/s²) when the attitudes ``c_bn`` ((N, 3, 3)
    ``C_b^n``) are given, else minus the body-down component of ``f_comp`` (a level triad)."""
    f_comp = np.asarray(compensated["f_comp_mps2"], dtype=np.float64)
    if c_bn is not None:
        up = -np.einsum("...j,...j->...", np.asarray(c_bn, dtype=np.float64)[..., 2, :], f_comp)
    else:
        up = -f_comp[..., 2]
    return {
        "t": np.asarray(t, dtype=np.float64),
        "d_terms_mps2": np.stack(
            [np.asarray(compensated[k], dtype=np.float64) for k in ("d1_mps2", "d2_mps2", "d_mps2")],
            axis=-1,
        ),
        "vertical_compensated_mps2": up,
        "normal_gravity_mps2": compensated["normal_gravity_mps2"],
        "theta_rad": compensated["theta_rad"],
        "theta_comp_rad": compensated["theta_comp_rad"],
    }


def _d_terms(value: Any, n: int) -> Dict[str, np.ndarray]:
    """The D terms of a result as three (N,) series, from an (N, 3) array or a mapping."""
    if hasattr(value, "_asdict"):
        value = value._asdict()
    if isinstance(value, Mapping):
        return {k: _series(f"d_terms_mps2.{k}", value[k], n) for k in ("D1", "D2", "D")}
    a = _series("d_terms_mps2", value, n, 3)
    return {"D1": a[:, 0], "D2": a[:, 1], "D": a[:, 2]}


def _state_panel(ax, ta, m, alignment, key, sigma_key, unit, symbol, ylabel, title) -> None:
    """One running estimate per axis with its 1-sigma band, framed on the 5–95 % range."""
    x = _series(f"alignment.{key}", alignment[key], m, 3)
    sig = _series(f"alignment.{sigma_key}", alignment[sigma_key], m, 3)
    for i, axis in enumerate("xyz"):
        line = ax.plot(ta, x[:, i] * unit, linewidth=1.0, label=f"{symbol}_{axis}")[0]
        ax.fill_between(
            ta, (x[:, i] - sig[:, i]) * unit, (x[:, i] + sig[:, i]) * unit,
            color=line.get_color(), alpha=0.2, linewidth=0,
        )
    finite = x[np.isfinite(x)] * unit
    if finite.size:
        # Early estimates of a barely observable state can be far off: frame the bulk.
        lo, hi = np.percentile(finite, [5.0, 95.0])
        pad = max(0.5 * (hi - lo), 0.05)
        ax.set_ylim(lo - pad, hi + pad)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize="small")
    ax.legend(loc="upper right", fontsize="small")
    ax.grid(True, alpha=0.3)


def plot_replay(
    result: Mapping[str, Any],
    path: PathLike,
    *,
    title: Optional[str] = None,
    dpi: int = 100,
) -> str:
    """Draws a replay result (:func:`accalign.replay`; layout in the module doc) into the PNG
    file ``path``.

    Panels, over the time since the first sample (s): the D terms D1, D2, D (mGal); the
    compensated vertical channel (its residual against γ in mGal when
    ``normal_gravity_mps2`` is given, else m/s²); the apparent-vertical angle θ (mrad, raw
    and compensated); and, if ``alignment`` is given, the misalignment estimate per axis
    (mrad) with its 1-sigma band (framing the 5–95 % range of the estimates, so that early,
    poorly determined values do not hide the converged ones), and when the gyros were used
    (``alignment["gyro_bias_radps"]`` finite) the gyro bias (°/h) with its band.

    Returns
    -------
    str
        ``path`` as a string.

    Raises
    ------
    KeyError
        A required key is missing.
    ValueError
        An array has the wrong shape.
    ImportError
        matplotlib is not installed.
    """
    Figure, FigureCanvasAgg = _require_matplotlib()
    for key in ("t", "d_terms_mps2", "vertical_compensated_mps2", "theta_rad"):
        if key not in result:
            raise KeyError(f"replay result has no {key!r} (see accalign.plot for the layout)")
    t_abs = np.asarray(result["t"], dtype=np.float64)
    if t_abs.ndim != 1 or t_abs.size == 0:
        raise ValueError(f"result['t'] must have shape (N,) with N >= 1, got {t_abs.shape}")
    n = t_abs.shape[0]
    t0 = float(t_abs[0])
    t = t_abs - t0
    d_series = _d_terms(result["d_terms_mps2"], n)
    vertical = _series("vertical_compensated_mps2", result["vertical_compensated_mps2"], n)
    theta = _series("theta_rad", result["theta_rad"], n)
    alignment = result.get("alignment")

    gyro = alignment is not None and np.isfinite(
        np.asarray(alignment.get("gyro_bias_radps", [[np.nan] * 3]), dtype=np.float64)
    ).any()
    rows = 3 + (alignment is not None) + bool(gyro)
    fig = Figure(figsize=(9.0, 2.4 * rows), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, 1, sharex=True)
    if title:
        fig.suptitle(title)

    ax = axes[0]
    for k, style in (("D1", "-"), ("D2", "--"), ("D", "-")):
        ax.plot(t, d_series[k] / MGAL, style, label=k, linewidth=1.0)
    ax.set_ylabel("D terms (mGal)")
    ax.legend(loc="upper right", fontsize="small")
    ax.grid(True, alpha=0.3)

    ax = axes[1]
    if "normal_gravity_mps2" in result:
        gamma = _series("normal_gravity_mps2", result["normal_gravity_mps2"], n)
        ax.plot(t, (vertical - gamma) / MGAL, linewidth=1.0, color="C3")
        ax.set_ylabel("vertical − γ (mGal)")
    else:
        ax.plot(t, vertical, linewidth=1.0, color="C3")
        ax.set_ylabel("vertical (m/s²)")
    ax.set_title("compensated vertical channel", fontsize="small")
    ax.grid(True, alpha=0.3)

    ax = axes[2]
    ax.plot(t, theta * 1e3, linewidth=1.0, label="raw")
    if "theta_comp_rad" in result:
        ax.plot(t, _series("theta_comp_rad", result["theta_comp_rad"], n) * 1e3, linewidth=1.0, label="compensated")
        ax.legend(loc="upper right", fontsize="small")
    ax.set_ylabel("θ (mrad)")
    ax.set_title("apparent-vertical angle", fontsize="small")
    ax.grid(True, alpha=0.3)

    if alignment is not None:
        ta = np.asarray(alignment.get("t", t_abs), dtype=np.float64) - t0
        m = ta.shape[0] if ta.ndim == 1 else None
        if m is None:
            raise ValueError(f"result['alignment']['t'] must have shape (M,), got {ta.shape}")
        _state_panel(
            axes[3], ta, m, alignment, "misalignment_rad", "misalignment_sigma_rad", 1e3,
            "μ", "misalignment (mrad)", "misalignment estimate ± 1σ",
        )
        if gyro:
            _state_panel(
                axes[4], ta, m, alignment, "gyro_bias_radps", "gyro_bias_sigma_radps",
                180.0 / np.pi * 3600.0, "b_g", "gyro bias (°/h)", "gyro bias estimate ± 1σ",
            )

    axes[-1].set_xlabel("t − t₀ (s)")
    out = os.fspath(path)
    fig.savefig(out, format="png")
    return out
