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

:func:`plot_gravity` draws a **gravity profile** — the dict :func:`accalign.gravity` returns —
along the track's distance: the disturbance with its predicted 1-sigma band (epochs near the
ends, where the filter is cut, left out), the corrections that made it (ḧ, Eötvös, and the
measured f_up − γ) and the height. :func:`plot_crossovers` draws the lines of a campaign (the
dict of :func:`accalign.gravity_crossovers`) coloured by disturbance, with each crossing's
difference after the line adjustment.
"""

from __future__ import annotations

import os
from typing import Any, Dict, Mapping, Optional, Union

import numpy as np

from ._accalign import MGAL_MPS2 as MGAL

__all__ = ["plot_replay", "replay_result_from_compensated", "plot_gravity", "plot_crossovers"]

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


def _profile_series(profile: Mapping[str, Any], keys: Any) -> Dict[str, np.ndarray]:
    for key in keys:
        if key not in profile:
            raise KeyError(f"gravity profile has no {key!r} (see accalign.gravity)")
    n = np.asarray(profile[keys[0]]).shape[0]
    return {k: _series(k, profile[k], n) for k in keys}


def plot_gravity(
    profile: Mapping[str, Any],
    path: PathLike,
    *,
    title: Optional[str] = None,
    dpi: int = 110,
) -> str:
    """Draws the gravity ``profile`` of :func:`accalign.gravity` into the PNG file ``path``
    (returned): the disturbance ± 1σ, the corrections and the height, against distance (km).

    Raises ``KeyError`` for a missing key, ``ValueError`` for a wrong shape, ``ImportError``
    without matplotlib.
    """
    Figure, FigureCanvasAgg = _require_matplotlib()
    keys = (
        "distance_km", "disturbance_mgal", "sigma_mgal", "hddot_mgal", "eotvos_mgal",
        "f_up_mgal", "normal_gravity_mgal", "height_m",
    )
    p = _profile_series(profile, keys)
    edge = np.asarray(profile.get("edge", np.zeros(p["distance_km"].shape, dtype=bool)), dtype=bool)
    x = p["distance_km"]
    inside = np.where(edge, np.nan, 1.0)
    fig = Figure(figsize=(9.0, 8.0), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(3, 1, sharex=True, height_ratios=[2.0, 1.4, 0.8])
    if title:
        fig.suptitle(title)

    ax = axes[0]
    dg, sg = p["disturbance_mgal"], p["sigma_mgal"]
    ax.fill_between(x, (dg - sg) * inside, (dg + sg) * inside, color="C0", alpha=0.3, linewidth=0, label="± 1σ predicted")
    ax.plot(x, dg * inside, color="C0", linewidth=1.2, label="δg = f_up − D − γ")
    ax.set_ylabel("disturbance (mGal)")
    ax.set_title("free-air disturbance (epochs within the filter's reach of an end not drawn)", fontsize="small")
    ax.legend(loc="best", fontsize="small")
    ax.grid(True, alpha=0.3)

    ax = axes[1]
    ax.plot(x, p["hddot_mgal"], linewidth=1.0, label="ḧ")
    ax.plot(x, p["eotvos_mgal"], linewidth=1.0, label="Eötvös E")
    ax.plot(x, p["f_up_mgal"] - p["normal_gravity_mgal"], linewidth=1.0, label="f_up − γ")
    ax.set_ylabel("filtered terms (mGal)")
    ax.set_title("corrections: δg = (f_up − γ) − ḧ + E", fontsize="small")
    ax.legend(loc="best", fontsize="small")
    ax.grid(True, alpha=0.3)

    ax = axes[2]
    ax.plot(x, p["height_m"], color="C2", linewidth=1.0)
    ax.set_ylabel("height (m)")
    ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("distance along the track (km)")
    out = os.fspath(path)
    fig.savefig(out, format="png")
    return out


def plot_crossovers(
    network: Mapping[str, Any],
    path: PathLike,
    *,
    title: Optional[str] = None,
    dpi: int = 110,
) -> str:
    """Draws the lines of a campaign (:func:`accalign.gravity_crossovers`) on a map,
    coloured by disturbance, and its crossings labelled with their adjusted difference (mGal),
    into the PNG file ``path`` (returned)."""
    Figure, FigureCanvasAgg = _require_matplotlib()
    for key in ("profiles", "lines", "crossings"):
        if key not in network:
            raise KeyError(f"crossover network has no {key!r} (see accalign.gravity_crossovers)")
    fig = Figure(figsize=(8.0, 7.0), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    profiles = network["profiles"]
    values = [
        np.asarray(p["disturbance_mgal"], dtype=np.float64)[~np.asarray(p["edge"], dtype=bool)]
        for p in profiles
    ]
    finite = np.concatenate([v[np.isfinite(v)] for v in values]) if values else np.zeros(1)
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    scatter = None
    by_stem = {}
    for p in profiles:
        stem = os.path.splitext(os.path.basename(str(p["summary"]["input"])))[0]
        by_stem[stem] = p
    for line in network["lines"]:
        stem = line["name"].rsplit("#", 1)[0]
        p = by_stem.get(stem, profiles[0])
        sl = slice(line["first"], line["last"] + 1)
        scatter = ax.scatter(
            np.asarray(p["longitude_deg"])[sl], np.asarray(p["latitude_deg"])[sl],
            c=np.asarray(p["disturbance_mgal"])[sl], s=4, cmap="viridis", vmin=lo, vmax=hi,
        )
    for c in network["crossings"]:
        lat, lon = c["position_deg"]
        ax.plot(lon, lat, "k+", markersize=8)
        ax.annotate(f"{c['adjusted_mgal']:+.2f}", (lon, lat), textcoords="offset points", xytext=(4, 4), fontsize="x-small")
    if scatter is not None:
        fig.colorbar(scatter, ax=ax, label="disturbance (mGal)")
    rms = network.get("rms_mgal", float("nan"))
    rms_adj = network.get("rms_adjusted_mgal", float("nan"))
    ax.set_title(title or f"crossovers: RMS {rms:.2f} mGal, after line biases {rms_adj:.2f} mGal", fontsize="small")
    ax.set_xlabel("longitude (deg)")
    ax.set_ylabel("latitude (deg)")
    ax.grid(True, alpha=0.3)
    out = os.fspath(path)
    fig.savefig(out, format="png")
    return out
