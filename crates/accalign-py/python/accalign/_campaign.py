"""Many logs: :func:`replay_many` replays a campaign or a fleet — ``accalign replay LOG...``
(conventions §5.9, theory §14) — on this machine's threads or as Dask tasks, and returns the
campaign table as a pandas DataFrame with the fused estimate of each installation.

Every log runs the command-line tool's own replay with the GIL released and writes its output
MCAP and summary as the tool does; only its small record (a few hundred numbers) comes back.
The records are tabulated and fused by the same native function whatever ran them, in path
order, so the table does not depend on ``jobs`` or on the cluster.
"""

from __future__ import annotations

import inspect
import io
import json
import os
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Dict, Iterable, List, Optional, Tuple

from . import _accalign as _native
from ._io import PathLike, _flag, _optional_path, _path, _replay_options, replay

__all__ = ["replay_many"]

#: The defaults of :func:`replay`'s options, which :func:`replay_many` takes by keyword.
_REPLAY_DEFAULTS: Dict[str, Any] = {
    name: p.default
    for name, p in inspect.signature(replay).parameters.items()
    if p.kind is inspect.Parameter.KEYWORD_ONLY and name not in ("output", "force")
}

_EXTRA = 'pip install "accalign[dask]"'


def _require_pandas() -> Any:
    try:
        import pandas
    except ImportError:
        raise ImportError(f"replay_many returns a pandas DataFrame: {_EXTRA}") from None
    return pandas


def _replay_record(task: Tuple[str, str, Optional[str]], force: bool, options: Dict[str, Any]) -> str:
    """One log of a campaign (a Dask task): its record as JSON, its failure inside it."""
    log, output, refused = task
    _, record = _native.replay(log, output=output, force=force, record=True, refused=refused, **options)
    return record


def replay_many(
    paths: Iterable[PathLike],
    *,
    jobs: Optional[int] = None,
    client: Any = None,
    fuse: bool = False,
    per_log_bias: bool = True,
    group_by: str = "all",
    output_dir: Optional[PathLike] = None,
    force: bool = False,
    **options: Any,
) -> Tuple[Any, List[Dict[str, Any]]]:
    """Replays every log of ``paths`` as :func:`replay` does and tabulates them —
    ``accalign replay LOG... --table --fuse`` (conventions §5.9).

    Parameters
    ----------
    paths : iterable of str or os.PathLike
        The logs (read only); sorted and deduplicated.
    jobs : int, optional
        Logs replayed at once on this machine (default: the number of cores). Ignored with
        ``client``.
    client : dask.distributed.Client, optional
        Replay each log as a Dask task on the cluster's workers (which must see the paths:
        shared storage). Needs ``accalign[dask]``.
    fuse : bool
        Fuse the logs of each group into one misalignment with its 1-sigma and test every log
        against the others (χ², 99 %; theory §14).
    per_log_bias : bool
        With ``fuse``: a bias per log (biases change between power cycles); false shares one.
    group_by : {"all", "frame", "dir:N", "metadata:NAME.KEY"}
        With ``fuse``: the installations — one, by the IMU messages' ``frame_id``, by the
        directory ``N`` levels above each log, or by a key of the logs' MCAP metadata.
    output_dir : str or os.PathLike, optional
        Write each output ``NAME.accalign.mcap`` and its summary ``NAME.accalign.json`` here
        (created if missing) instead of beside its log. Two logs with one output: the second
        is refused (exit code 73 in its row).
    force : bool
        Replace existing outputs.
    **options
        Any option of :func:`replay` (``position``, ``mounting_deg``, ``gyros``, …).

    Returns
    -------
    (pandas.DataFrame, list of dict)
        The table, one row per log sorted by path, with the columns of ``--table`` (``path``,
        ``exit_code``, ``error``, the estimates with 1-sigma, ``chi2``, ``inconsistent``, …);
        and per group its fused estimate (``misalignment_rad``, ``misalignment_sigma_rad``,
        ``inconsistent`` paths, ``warnings``), empty without ``fuse``. A failing log does not
        raise: its row carries its exit code and error line.

    Raises
    ------
    ImportError
        pandas (or, with ``client``, dask) is not installed: ``pip install "accalign[dask]"``.
    TypeError, ValueError
        A bad argument or option, before any log is replayed.
    KeyboardInterrupt
        Ctrl-C: the logs in progress leave no output.
    """
    pandas = _require_pandas()
    unknown = sorted(set(options) - set(_REPLAY_DEFAULTS))
    if unknown:
        raise TypeError(f"replay_many got unknown options: {', '.join(unknown)}")
    native_options = _replay_options(**{**_REPLAY_DEFAULTS, **options})
    force = _flag("force", force)
    fuse = _flag("fuse", fuse)
    per_log_bias = _flag("per_log_bias", per_log_bias)
    _native.campaign_table([], fuse, per_log_bias, group_by)  # checks group_by
    if isinstance(paths, (str, bytes, os.PathLike)):
        raise TypeError("paths must be an iterable of paths (a list), not one path")
    logs = [_path("paths", p) for p in paths]
    out_dir = _optional_path("output_dir", output_dir)
    if out_dir is not None:
        os.makedirs(out_dir, exist_ok=True)
    tasks = _native.campaign_plan(logs, out_dir)
    if client is None:
        workers = jobs if jobs is not None else (os.cpu_count() or 1)
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ValueError(f"jobs must be a positive int, got {jobs!r}")
        with ThreadPoolExecutor(max_workers=workers) as pool:
            records = list(pool.map(lambda t: _replay_record(t, force, native_options), tasks))
    else:
        futures = client.map(_replay_record, tasks, force=force, options=native_options, pure=False)
        records = client.gather(futures)
    csv, campaign = _native.campaign_table(records, fuse, per_log_bias, group_by)
    frame = pandas.read_csv(io.StringIO(csv), keep_default_na=False, na_values=[""])
    return frame, json.loads(campaign)["fused"]
