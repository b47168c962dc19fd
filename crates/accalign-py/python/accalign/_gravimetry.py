"""The gravity disturbance along the track (``accalign gravity``, theory §15): the profile of
a log as NumPy arrays, and the crossovers of a campaign's lines."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

from . import _accalign as _native
from ._io import PathLike, _path, _positive, _real, _topic, _triple

__all__ = ["gravity", "gravity_crossovers"]


def _triples(name: str, value: Any) -> List[Tuple[float, float, float]]:
    if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
        raise TypeError(f"{name} must be a sequence of (start_s, end_s, gravity_mgal)")
    out = []
    for i, tie in enumerate(value):
        t = _triple(f"{name}[{i}]", tie, "(start_s, end_s, gravity_mgal)")
        assert t is not None
        out.append(t)
    return out


def _ties(value: Any) -> List[Tuple[Optional[str], float, float, float]]:
    """Ties for every log (a sequence of triples) or per log (a mapping from a log's path,
    file name or stem to its triples)."""
    if isinstance(value, Mapping):
        return [
            (os.path.basename(_path("ties key", log)), *t)
            for log, triples in value.items()
            for t in _triples(f"ties[{log!r}]", triples)
        ]
    return [(None, *t) for t in _triples("ties", value)]


def _options(
    filter: str,
    rate_hz: float,
    lag_s: Optional[float],
    max_lag_s: float,
    gravimeter_topic: Optional[str],
    gravimeter_units: str,
    lever_arm_m: Any,
    ties: Iterable[Any],
    max_drift_mgal_per_h: float,
    nav_sigma_mps: Optional[float],
    position: Any,
    imu_topic: Optional[str],
    fix_topic: Optional[str],
    velocity_topic: Optional[str],
    attitude_topic: Optional[str],
) -> Dict[str, Any]:
    if not isinstance(filter, str):
        raise TypeError(f"filter must be a str such as 'gaussian:60s', got {type(filter).__name__}")
    if not isinstance(gravimeter_units, str):
        raise TypeError(f"gravimeter_units must be 'mgal' or 'mps2', got {type(gravimeter_units).__name__}")
    return dict(
        filter=filter,
        rate_hz=_positive("rate_hz", rate_hz),
        lag_s=None if lag_s is None else _real("lag_s", lag_s),
        max_lag_s=_real("max_lag_s", max_lag_s),
        gravimeter_topic=_topic("gravimeter_topic", gravimeter_topic),
        gravimeter_units=gravimeter_units,
        lever_arm_m=_triple("lever_arm_m", lever_arm_m, "(x, y, z) in metres"),
        ties=_ties(ties),
        max_drift_mgal_per_h=_positive("max_drift_mgal_per_h", max_drift_mgal_per_h),
        nav_sigma_mps=None if nav_sigma_mps is None else _positive("nav_sigma_mps", nav_sigma_mps),
        position=_triple("position", position, "(lat_deg, lon_deg, h_m)"),
        imu_topic=_topic("imu_topic", imu_topic),
        fix_topic=_topic("fix_topic", fix_topic),
        velocity_topic=_topic("velocity_topic", velocity_topic),
        attitude_topic=_topic("attitude_topic", attitude_topic),
    )


def _profile(arrays: Dict[str, Any], summary: str) -> Dict[str, Any]:
    out = dict(arrays)
    out["summary"] = json.loads(summary)
    return out


def gravity(
    path: PathLike,
    *,
    filter: str = "gaussian:60s",
    rate_hz: float = 1.0,
    lag_s: Optional[float] = None,
    max_lag_s: float = 2.0,
    gravimeter_topic: Optional[str] = None,
    gravimeter_units: str = "mgal",
    lever_arm_m: Optional[Sequence[float]] = None,
    ties: Union[Iterable[Sequence[float]], Mapping[PathLike, Iterable[Sequence[float]]]] = (),
    max_drift_mgal_per_h: float = 10.0,
    nav_sigma_mps: Optional[float] = None,
    position: Optional[Sequence[float]] = None,
    imu_topic: Optional[str] = None,
    fix_topic: Optional[str] = None,
    velocity_topic: Optional[str] = None,
    attitude_topic: Optional[str] = None,
) -> Dict[str, Any]:
    """The gravity profile of the log at ``path``, as ``accalign gravity`` makes it.

    Returns one array per column, one row per epoch of ``1/rate_hz`` s, each of shape (N,)
    unless stated: ``t`` (s from the log's first message), ``latitude_deg``,
    ``longitude_deg``, ``height_m``, ``distance_km``, ``velocity_ne_mps`` (N, 2) in m/s, the filtered terms ``f_up_mgal``, ``d_mgal`` (D = ḧ − E),
    ``hddot_mgal``, ``eotvos_mgal``, ``normal_gravity_mgal``, the disturbance
    ``disturbance_mgal`` = f_up − D − γ and ``disturbance_raw_mgal`` (unfiltered), its predicted
    1-sigma ``sigma_mgal``, the flags ``edge`` (within the filter's reach of an end or a gap)
    and ``gap``; and ``summary``, the summary JSON as a dict (filter, lag, ties, drift, noise).

    ``filter`` is ``"gaussian:SIGMAs[:CUT]"`` or ``"butterworth:ORDER:CUTOFFHz"``; ``ties`` are
    ``(start_s, end_s, gravity_mgal)`` (seconds from the log's first message, absolute gravity
    at the sensor), or a mapping from a log (path, file name or stem) to its ties; without ties
    the intervals at rest are found and taken at normal gravity.
    ``lag_s`` fixes the measurement's lag, else it is searched within ±``max_lag_s``.
    Errors raise as for :func:`replay` (``ChannelError`` for a missing vertical channel,
    ``ValueError`` for a bad argument or disagreeing ties).
    """
    opts = _options(
        filter, rate_hz, lag_s, max_lag_s, gravimeter_topic, gravimeter_units, lever_arm_m,
        ties, max_drift_mgal_per_h, nav_sigma_mps, position, imu_topic, fix_topic,
        velocity_topic, attitude_topic,
    )
    profiles, _ = _native.gravity_profiles([_path("path", path)], **opts)
    return _profile(*profiles[0])


def gravity_crossovers(paths: Iterable[PathLike], **options: Any) -> Dict[str, Any]:
    """The profiles of ``paths`` (options as :func:`gravity`, the same for every log; give
    ``ties`` as a mapping from each log to its own) and the crossovers of their lines: a dict with ``profiles`` (one :func:`gravity` result per log),
    ``lines`` (name ``STEM#k``, ``first``/``last`` epoch, ``course_deg``, ``span_s``),
    ``crossings`` (``line_a``, ``line_b``, ``position_deg``, ``t_s``, ``disturbance_mgal``,
    ``sigma_mgal``, ``difference_mgal``, ``adjusted_mgal``), ``line_bias_mgal``, ``rms_mgal``
    and ``rms_adjusted_mgal`` (theory §15.8). Disturbances are in mGal (1e-5 m/s²), times in
    s, positions in deg. Lines that do not cross raise ``ValueError``, as the CLI exits 65."""
    names = [_path(f"paths[{i}]", p) for i, p in enumerate(paths)]
    if not names:
        raise ValueError("paths must name at least one log")
    defaults = dict(
        filter="gaussian:60s", rate_hz=1.0, lag_s=None, max_lag_s=2.0, gravimeter_topic=None,
        gravimeter_units="mgal", lever_arm_m=None, ties=(), max_drift_mgal_per_h=10.0,
        nav_sigma_mps=None, position=None, imu_topic=None, fix_topic=None,
        velocity_topic=None, attitude_topic=None,
    )
    unknown = set(options) - set(defaults)
    if unknown:
        raise TypeError(f"gravity_crossovers() got unexpected keyword arguments: {sorted(unknown)}")
    defaults.update(options)
    opts = _options(**defaults)
    profiles, network = _native.gravity_profiles(names, crossovers=True, **opts)
    out = json.loads(network)
    out["profiles"] = [_profile(a, s) for a, s in profiles]
    return out
