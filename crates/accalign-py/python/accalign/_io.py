"""MCAP logs: :func:`replay` compensates a log end to end and :func:`simulate` makes one with
known truth — the ``accalign replay`` and ``accalign simulate`` commands (conventions §4–§6) run
from Python, returning NumPy arrays and writing the same files when asked.

Both run the command-line tool's own code (crate ``accalign-cli``) with the GIL released; a
Ctrl-C stops them as it stops the tool (no output file is left behind; it stops every run in
progress, in any thread) and raises ``KeyboardInterrupt``. Errors follow the tool's exit codes
(conventions §6):

========================  ===========  ===================================================
exception                 exit code    when
========================  ===========  ===================================================
``FileNotFoundError``     66           the log or scenario file is missing or unreadable
``ChannelError``          3            a needed channel is missing or ambiguous (a
                                       ``ValueError``; name it with the ``*_topic``
                                       arguments)
``ValueError``            65, 2        malformed data (corrupt MCAP, undecodable message,
                                       too many non-finite values, a bad scenario) or bad
                                       arguments (also raised before the run, naming the
                                       argument)
``FileExistsError``       73           the output exists and ``force`` is false
``OSError``               73           an output cannot be created or written
``KeyboardInterrupt``     130          interrupted
========================  ===========  ===================================================
"""

from __future__ import annotations

import json
import math
import numbers
import os
from typing import Any, Dict, Optional, Sequence, Tuple, Union

from . import _accalign as _native
from ._accalign import ChannelError
from ._args import check_choice
from ._gravity import GRAVITY_MODELS
from ._motion import D_MODELS

__all__ = ["ChannelError", "PLATFORMS", "LOG_FORMATS", "replay", "simulate"]

PathLike = Union[str, "os.PathLike[str]"]

#: Platform assumptions of :func:`replay` when the log has no attitude source.
PLATFORMS: Tuple[str, ...] = tuple(_native.PLATFORMS)
#: Message formats of :func:`simulate`'s MCAP.
LOG_FORMATS: Tuple[str, ...] = tuple(_native.LOG_FORMATS)



def _path(name: str, value: Any) -> str:
    if isinstance(value, bytes) or not isinstance(value, (str, os.PathLike)):
        raise TypeError(f"{name} must be a path (str or os.PathLike), got {type(value).__name__}")
    out = os.fspath(value)
    if not isinstance(out, str):
        raise TypeError(f"{name} must be a str path, got {type(out).__name__}")
    return out


def _optional_path(name: str, value: Any) -> Optional[str]:
    return None if value is None else _path(name, value)


def _real(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__}")
    out = float(value)
    if not math.isfinite(out):
        raise ValueError(f"{name} must be finite, got {out}")
    return out


def _positive(name: str, value: Any) -> float:
    out = _real(name, value)
    if out <= 0.0:
        raise ValueError(f"{name} must be > 0, got {out}")
    return out


def _triple(name: str, value: Any, what: str) -> Optional[Tuple[float, float, float]]:
    if value is None:
        return None
    try:
        if isinstance(value, (str, bytes)):
            raise TypeError
        items = list(value)
    except TypeError:
        raise TypeError(f"{name} must be three numbers {what}, got {type(value).__name__}") from None
    if len(items) != 3:
        raise ValueError(f"{name} must have three values {what}, got {len(items)}")
    a, b, c = (_real(f"{name}[{i}]", v) for i, v in enumerate(items))
    return (a, b, c)


def _topic(name: str, value: Any) -> Optional[str]:
    if value is not None and not isinstance(value, str):
        raise TypeError(f"{name} must be a topic name (str) or None, got {type(value).__name__}")
    return value


def _time_offset(name: str, value: Any) -> float:
    out = _real(name, value)
    if not 0.0 <= out <= 10.0:
        raise ValueError(f"{name} must be in [0, 10] s, got {out}")
    return out


def _flag(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise TypeError(f"{name} must be True or False, got {type(value).__name__}")
    return value


def replay(
    path: PathLike,
    *,
    output: Optional[PathLike] = None,
    force: bool = False,
    copy_input: bool = True,
    position: Optional[Sequence[float]] = None,
    imu_topic: Optional[str] = None,
    fix_topic: Optional[str] = None,
    velocity_topic: Optional[str] = None,
    attitude_topic: Optional[str] = None,
    platform: str = "ned",
    window_s: float = 2.0,
    gap_limit_s: float = 1.0,
    max_bias: float = 0.5,
    max_misalignment_deg: float = 5.0,
    scale_factors: bool = False,
    mounting_deg: Optional[Sequence[float]] = None,
    alignment_period_s: float = 1.0,
    gravity_model: str = "closed_form",
    d_model: str = "exact",
    gyros: bool = True,
    max_time_offset_s: float = 0.5,
    lever_arm_m: Optional[Sequence[float]] = None,
    estimate_lever_arm: bool = False,
    mounting: Optional[str] = None,
) -> Dict[str, Any]:
    """Compensates the accelerometer triad of the MCAP log ``path`` for the motion of its base
    and estimates its bias and mounting misalignment — ``accalign replay`` (conventions §4–§5).

    For every IMU sample the navigation state is interpolated at its stamp, the motion term
    ``D^n`` computed on the WGS-84 ellipsoid and ``f_comp = f_meas − C_n^b D^n`` formed; the
    triad's errors are fitted as ``f_meas = f_true + μ × f_true + b`` (+ scale factors),
    within the bounds, in the axes of the input IMU messages (``summary["input"]
    ["sensor_axes"]``: ``"FLU"`` for ROS logs, ``"FRD"`` for ``accalign.Imu``).

    Parameters
    ----------
    path : str or os.PathLike
        The log (read only).
    output : str or os.PathLike, optional
        Also write the output MCAP of conventions §5 here, exactly as ``accalign replay -o``
        writes it (temporary file renamed on success). Default: no file.
    force : bool
        Replace an existing ``output`` (``--force``).
    copy_input : bool
        Copy the input channels into ``output`` (``--no-copy-input`` when false). Without
        ``output`` only the channels that serve a role are read, and the summary's
        ``counts.channels`` lists only those.
    position : (lat_deg, lon_deg, h_m), optional
        Fixed position (degrees, degrees, metres above the WGS-84 ellipsoid) instead of any fix
        channel, for static or local logs (``--position``).
    imu_topic, fix_topic, velocity_topic, attitude_topic : str, optional
        The channel of a role, when the log has several candidates (default: detected by
        schema).
    platform : {"ned", "track"}
        Without an attitude source: a level platform aligned with NED, or with x along the
        ground track.
    window_s : float
        Length of the smoothing differentiator window for velocities from positions (s).
    gap_limit_s : float
        Largest spacing of navigation samples that may be bridged (s); IMU samples in longer
        gaps are flagged and counted, not compensated.
    max_bias : float
        Bound on each bias component of the final estimate (m/s²).
    max_misalignment_deg : float
        Bound on each misalignment angle of the final estimate (degrees).
    scale_factors : bool
        Also estimate the three scale-factor errors (dimensionless).
    mounting_deg : (roll, pitch, yaw), optional
        Fixed rotation of the IMU's axes in the body whose attitude the log gives (degrees,
        3-2-1 sequence, FRD axes as ``--mounting``).
    mounting : {"auto"}, optional
        ``"auto"``: find the mounting from the data by a first pass (gravity for the tilt,
        horizontal accelerations for the heading; ``--mounting auto``), reported in
        ``result["summary"]["mounting"]`` with its 1-sigma. Not with ``mounting_deg``. Whatever
        the mounting, a replay whose data disagree with it by more than 10° of tilt or 45° of
        heading raises ``ValueError`` naming one that fits.
    alignment_period_s : float
        Period of the running estimate (s of log time): the rows of ``result["alignment"]``
        and of ``/accalign/alignment``.
    gravity_model : {"closed_form", "paper_eq8", "paper_eq9"}
        Normal gravity model (see :data:`accalign.GRAVITY_MODELS`).
    d_model : {"exact", "harlan", "paper_spherical", "paper_geocentric"}
        Model of the motion term (see :data:`accalign.D_MODELS`).
    gyros : bool
        With a reference attitude channel and angular rates in the IMU messages, integrate the
        gyros against the reference (transfer alignment, theory §12): mounting, gyro bias and
        time offset jointly with the accelerometer states (``--no-gyros`` when false).
    max_time_offset_s : float
        Search range of the time offset of the IMU stamps (s, in [0, 10]; 0: stamps as they
        are).
    lever_arm_m : (x, y, z), optional
        Position of the IMU from the reference point in the IMU message axes (m).
    estimate_lever_arm : bool
        Estimate the lever arm, starting from ``lever_arm_m``.

    Returns
    -------
    dict
        One row per compensated IMU sample (N), float64 arrays; body vectors in the input's
        axes (``sensor_axes``), NED vectors north, east, down:

        * ``t`` (N,): IMU time (s since the Unix epoch);
        * ``f_meas_mps2``, ``f_comp_mps2``, ``motion_accel_mps2`` (N, 3): measured and
          compensated specific force and the motion acceleration ``a_rel^b`` (m/s²);
        * ``d_terms_mps2`` (N, 3): the paper's D1, D2, D (m/s²);
        * ``vertical_compensated_mps2`` (N,): up component of the compensated specific force
          in NED (m/s², ≈ γ);
        * ``eotvos_mps2``, ``normal_gravity_mps2``, ``gamma_mps2`` (N,): Eötvös term, normal
          gravity γ at the point, Γ (m/s²);
        * ``theta_rad``, ``theta_comp_rad`` (N,): apparent-vertical angle of the raw and the
          compensated specific force (rad);
        * ``position`` (N, 3): latitude (rad), longitude (rad), height (m) used;
          ``velocity_ned_mps`` (N, 3) (m/s) and ``accel_ned_mps2`` (N, 3) (``dv^n/dt``,
          m/s²) used;
        * ``alignment``: the running estimate, M rows: ``t`` (M,) s, ``bias_mps2``,
          ``bias_sigma_mps2`` (M, 3) m/s², ``misalignment_rad``, ``misalignment_sigma_rad``
          (M, 3) rad (1-sigma NaN where not observable); with the gyros also
          ``gyro_bias_radps``, ``gyro_bias_sigma_radps`` (M, 3) rad/s, ``time_offset_s``,
          ``time_offset_sigma_s`` (M,) s, ``lever_arm_m``, ``lever_arm_sigma_m`` (M, 3) m
          (NaN without gyros);
        * ``summary``: the summary of ``accalign replay --summary`` as a dict (final bounded
          estimate with 1-sigma, counts, residuals, D-term statistics in mGal, warnings).

        :func:`accalign.plot.plot_replay` draws it.

    Raises
    ------
    FileNotFoundError
        The log is missing or unreadable (exit code 66 of the CLI).
    ChannelError
        A needed channel is missing or ambiguous (3): name it with the ``*_topic`` arguments.
    ValueError
        Malformed data (65: corrupt MCAP, undecodable messages, too many non-finite values,
        no sample could be compensated) or a bad argument (2; checked before the run).
    FileExistsError
        ``output`` exists and ``force`` is false.
    OSError
        ``output`` cannot be created or written (73).
    KeyboardInterrupt
        Ctrl-C (130): the run stops and leaves no output file.
    TypeError
        An argument of the wrong type.
    """
    arrays, summary = _native.replay(
        _path("path", path),
        output=_optional_path("output", output),
        force=_flag("force", force),
        **_replay_options(
            copy_input=copy_input,
            position=position,
            imu_topic=imu_topic,
            fix_topic=fix_topic,
            velocity_topic=velocity_topic,
            attitude_topic=attitude_topic,
            platform=platform,
            window_s=window_s,
            gap_limit_s=gap_limit_s,
            max_bias=max_bias,
            max_misalignment_deg=max_misalignment_deg,
            scale_factors=scale_factors,
            mounting_deg=mounting_deg,
            alignment_period_s=alignment_period_s,
            gravity_model=gravity_model,
            d_model=d_model,
            gyros=gyros,
            max_time_offset_s=max_time_offset_s,
            lever_arm_m=lever_arm_m,
            estimate_lever_arm=estimate_lever_arm,
            mounting=mounting,
        ),
    )
    arrays["summary"] = json.loads(summary)
    return arrays


def _replay_options(
    *,
    copy_input: Any,
    position: Any,
    imu_topic: Any,
    fix_topic: Any,
    velocity_topic: Any,
    attitude_topic: Any,
    platform: Any,
    window_s: Any,
    gap_limit_s: Any,
    max_bias: Any,
    max_misalignment_deg: Any,
    scale_factors: Any,
    mounting_deg: Any,
    alignment_period_s: Any,
    gravity_model: Any,
    d_model: Any,
    gyros: Any,
    max_time_offset_s: Any,
    lever_arm_m: Any,
    estimate_lever_arm: Any,
    mounting: Any,
) -> Dict[str, Any]:
    """The options of :func:`replay` (all but ``path``, ``output``, ``force``), checked and
    converted to the native keyword arguments."""
    return dict(
        copy_input=_flag("copy_input", copy_input),
        position=_triple("position", position, "(lat_deg, lon_deg, h_m)"),
        imu_topic=_topic("imu_topic", imu_topic),
        fix_topic=_topic("fix_topic", fix_topic),
        velocity_topic=_topic("velocity_topic", velocity_topic),
        attitude_topic=_topic("attitude_topic", attitude_topic),
        platform=check_choice("platform", platform, PLATFORMS),
        window_s=_positive("window_s", window_s),
        gap_limit_s=_positive("gap_limit_s", gap_limit_s),
        max_bias=_positive("max_bias", max_bias),
        max_misalignment_deg=_positive("max_misalignment_deg", max_misalignment_deg),
        scale_factors=_flag("scale_factors", scale_factors),
        mounting_deg=_triple("mounting_deg", mounting_deg, "(roll, pitch, yaw) in degrees"),
        alignment_period_s=_positive("alignment_period_s", alignment_period_s),
        gravity_model=check_choice("gravity_model", gravity_model, GRAVITY_MODELS),
        d_model=check_choice("d_model", d_model, D_MODELS),
        gyros=_flag("gyros", gyros),
        max_time_offset_s=_time_offset("max_time_offset_s", max_time_offset_s),
        lever_arm_m=_triple("lever_arm_m", lever_arm_m, "(x, y, z) in metres"),
        estimate_lever_arm=_flag("estimate_lever_arm", estimate_lever_arm),
        mounting_auto=_mounting_auto(mounting, mounting_deg),
    )


def _mounting_auto(mounting: Any, mounting_deg: Any) -> bool:
    """``True`` for ``mounting="auto"``; ``ValueError`` for another value or with ``mounting_deg``."""
    if mounting is None:
        return False
    if mounting != "auto":
        raise ValueError(f"mounting must be 'auto' or None, got {mounting!r}")
    if mounting_deg is not None:
        raise ValueError("mounting='auto' and mounting_deg exclude each other")
    return True


def _scenario(value: Any) -> Tuple[Optional[str], Optional[str]]:
    """``(path, None)`` or ``(None, toml_text)``."""
    if isinstance(value, os.PathLike):
        return _path("scenario", value), None
    if not isinstance(value, str):
        raise TypeError(f"scenario must be a path or a TOML string, got {type(value).__name__}")
    if "\n" not in value and (value.endswith(".toml") or os.path.isfile(value)):
        return value, None
    return None, value


def simulate(
    scenario: Union[PathLike, str],
    *,
    output: Optional[PathLike] = None,
    seed: Optional[int] = None,
    truth: Optional[PathLike] = None,
    format: str = "ros2",
    force: bool = False,
) -> Dict[str, Any]:
    """Simulates an IMU + GNSS log with known truth from a scenario — ``accalign simulate``.

    The trajectory is integrated on the WGS-84 ellipsoid, the true specific force is
    ``f = C_n^b (D^n − g^n)`` from the core, and the triad's errors (conventions §3), noise and
    the GNSS noise come from ChaCha8 generators seeded with the scenario's seed: the same
    scenario and seed give identical arrays and byte-identical files (those of the CLI).

    Parameters
    ----------
    scenario : str or os.PathLike
        A scenario file (TOML; format in ``data/scenarios/README.md``), or the TOML text
        itself: a ``str`` is a path when it has no newline and ends in ``.toml`` or names an
        existing file, else TOML text (named ``<string>`` in messages and in the MCAP).
    output : str or os.PathLike, optional
        Write the MCAP log here and the truth JSON beside it (``LOG.truth.json``), exactly as
        ``accalign simulate -o`` does. Default: no file.
    seed : int, optional
        Overrides the scenario's seed (0 ≤ seed < 2⁶⁴).
    truth : str or os.PathLike, optional
        Where to write the truth JSON instead (with ``output`` only).
    format : {"ros2", "json"}
        Message format of the MCAP: ROS 2 CDR (``sensor_msgs/msg/Imu`` in body FLU,
        ``NavSatFix``, ``TwistStamped`` ENU, ``QuaternionStamped``) or the project's
        ``accalign.Imu`` / ``accalign.NavState``.
    force : bool
        Replace existing output files.

    Returns
    -------
    dict
        One row per IMU sample (N), float64 arrays; body vectors in the IMU's **FRD** axes
        (the MCAP stores them in FLU), NED vectors north, east, down:

        * ``t`` (N,): sample time (s since the Unix epoch);
        * ``f_true_mps2``, ``f_meas_mps2`` (N, 3): true and measured specific force (m/s²);
        * ``omega_true_radps``, ``omega_meas_radps`` (N, 3): true and measured angular rate
          ``ω_ib^b`` (rad/s);
        * ``bias_mps2`` (N, 3): accelerometer bias in effect (initial bias + random walk,
          m/s²);
        * ``position`` (N, 3): latitude (rad), longitude (rad, not wrapped), height above the
          ellipsoid (m); ``velocity_ned_mps`` (N, 3) (m/s); ``accel_ned_mps2`` (N, 3)
          (``dv^n/dt``, m/s²); ``d_ned_mps2`` (N, 3): the motion term ``D^n`` (m/s²);
        * ``q_nb`` (N, 4): attitude of the IMU, Hamilton unit quaternion ``(x, y, z, w)``
          rotating body FRD vectors into NED (``C_b^n``);
        * ``vehicle_euler_rad`` (N, 3): roll, pitch, yaw of the vehicle body (rad), before
          the mounting rotation;
        * ``gnss``: the GNSS epochs written (M): ``t`` (M,) s, ``position`` (M, 3) rad, rad,
          m and ``velocity_ned_mps`` (M, 3) m/s, with noise;
        * ``truth``: the truth report (the truth JSON of the CLI) as a dict: the triad's
          error parameters in FRD and FLU, noise, segments, trajectory statistics.

    Raises
    ------
    FileNotFoundError
        The scenario file cannot be read.
    ValueError
        The scenario is malformed or cannot be flown (syntax, unknown key, value out of range,
        a trajectory reaching the poles), or ``truth`` equals ``output``.
    FileExistsError
        An output file exists and ``force`` is false.
    OSError
        An output cannot be created or written.
    KeyboardInterrupt
        Ctrl-C: the run stops and leaves no output file.
    TypeError
        An argument of the wrong type.
    """
    scenario_path, scenario_text = _scenario(scenario)
    out = _optional_path("output", output)
    truth_path = _optional_path("truth", truth)
    if truth_path is not None and out is None:
        raise ValueError("truth is the path of the truth JSON written beside output; give output too")
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, int):
            raise TypeError(f"seed must be an int, got {type(seed).__name__}")
        if not 0 <= seed < 2**64:
            raise ValueError(f"seed must be in [0, 2**64), got {seed}")
    fmt = check_choice("format", format, LOG_FORMATS)
    arrays, report = _native.simulate(
        scenario_path=scenario_path,
        scenario_text=scenario_text,
        output=out,
        truth=truth_path,
        seed=seed,
        format=fmt,
        force=_flag("force", force),
    )
    arrays["truth"] = json.loads(report)
    return arrays
