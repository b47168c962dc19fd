"""accalign.replay_many (conventions §5.9, theory §14): a small simulated campaign of one
installation with per-log biases replayed on threads and as Dask tasks on a LocalCluster, the
same table either way, a log with a rotated IMU named, and failures kept in their rows."""

from __future__ import annotations

import math
from pathlib import Path

import pandas
import pandas.testing
import pytest

import accalign

MISALIGNMENT_DEG = (0.20, -0.15, 0.05)


def flight(k: int, extra_z_deg: float = 0.0) -> str:
    """A 50-60 s flight with swings and a turn; log k's own course and bias, the shared
    misalignment (plus extra_z_deg about z)."""
    m = (MISALIGNMENT_DEG[0], MISALIGNMENT_DEG[1], MISALIGNMENT_DEG[2] + extra_z_deg)
    return f"""
name = "line{k}"
seed = {100 + k}
start_time_unix_s = 1700000000
[start]
latitude_deg = 46.0
longitude_deg = 8.2
height_m = 1500.0
speed_mps = 70.0
course_deg = {(67 * k) % 360}
[rates]
imu_hz = 100.0
gnss_hz = 10.0
attitude_hz = 25.0
substeps = 2
[accelerometer]
bias_mg = [{k - 2.0}, {1.5 - k}, {0.5 * k}]
misalignment_deg = [{m[0]}, {m[1]}, {m[2]}]
noise_density_ug_per_rthz = 50.0
[gyroscope]
bias_deg_per_h = [0.01, -0.02, 0.015]
noise_deg_per_rth = 0.003
[gnss]
horizontal_sigma_m = 0.05
vertical_sigma_m = 0.10
velocity_sigma_mps = 0.01
[[segment]]
type = "straight"
duration_s = 5.0
[[segment]]
type = "swing"
duration_s = {25 + 3 * k}
roll_amplitude_deg = 15.0
roll_period_s = 10.0
pitch_amplitude_deg = 8.0
pitch_period_s = 8.0
ramp_s = 3.0
[[segment]]
type = "turn"
heading_change_deg = {120 if k % 2 else -150}
bank_deg = 25.0
ramp_s = 3.0
"""


@pytest.fixture(scope="module")
def campaign(tmp_path_factory) -> list:
    """Six consistent logs and one whose IMU sits 0.5° further rotated about z."""
    d = tmp_path_factory.mktemp("campaign")
    logs = []
    for k in range(7):
        log = d / f"line{k}.mcap"
        accalign.simulate(flight(k, 0.5 if k == 6 else 0.0), output=log)
        logs.append(log)
    return logs


def test_fuses_names_the_rotated_log_and_does_not_depend_on_jobs(campaign, tmp_path) -> None:
    out = tmp_path / "out"
    one, fused_one = accalign.replay_many(campaign, jobs=1, fuse=True, output_dir=out)
    two, fused_two = accalign.replay_many(list(reversed(campaign)), jobs=2, fuse=True, output_dir=out, force=True)
    pandas.testing.assert_frame_equal(one, two)
    assert fused_one == fused_two
    assert list(one["path"]) == sorted(str(p) for p in campaign)
    assert (one["exit_code"] == 0).all()
    assert all((out / f"line{k}.accalign.mcap").is_file() for k in range(7))
    assert all((out / f"line{k}.accalign.json").is_file() for k in range(7))
    (g,) = fused_one
    assert g["inconsistent"] == [str(campaign[6])]
    assert g["logs"] == 6
    # the fused misalignment (FLU) against the truth, and below the best log's sigma
    truth = (MISALIGNMENT_DEG[0], -MISALIGNMENT_DEG[1], -MISALIGNMENT_DEG[2])
    for a, axis in enumerate("xyz"):
        x = math.degrees(g["misalignment_rad"][a])
        s = math.degrees(g["misalignment_sigma_rad"][a])
        assert abs(x - truth[a]) < 4 * s + 1e-3, (axis, x, s)
        assert s < one[f"misalignment_{axis}_sigma_deg"].min()
    row = one.iloc[6]
    assert row["inconsistent"] == True  # noqa: E712 (a numpy bool)
    assert abs(row["deviation_deg"] - 0.5) < 0.05


def test_dask_gives_the_same_table(campaign, tmp_path) -> None:
    distributed = pytest.importorskip("distributed")
    out = tmp_path / "out"
    local, fused_local = accalign.replay_many(campaign[:4], jobs=2, fuse=True, output_dir=out)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            remote, fused_remote = accalign.replay_many(campaign[:4], client=client, fuse=True, output_dir=out, force=True)
    pandas.testing.assert_frame_equal(local, remote)
    assert fused_local == fused_remote


def test_failures_keep_their_rows(campaign, tmp_path) -> None:
    missing = tmp_path / "missing.mcap"
    table, fused = accalign.replay_many([campaign[0], missing], output_dir=tmp_path / "o")
    assert fused == []
    rows = {Path(p).name: r for p, r in zip(table["path"], table.to_dict("records"))}
    assert rows["line0.mcap"]["exit_code"] == 0
    assert rows["missing.mcap"]["exit_code"] == 66
    assert "missing.mcap" in rows["missing.mcap"]["error"]
    assert not (tmp_path / "o" / "missing.accalign.mcap").exists()


def test_bad_arguments_are_refused_before_any_replay(campaign) -> None:
    with pytest.raises(TypeError, match="unknown options: windw_s"):
        accalign.replay_many(campaign, windw_s=3.0)
    with pytest.raises(ValueError, match="jobs"):
        accalign.replay_many(campaign, jobs=0)
    with pytest.raises(TypeError, match="iterable of paths"):
        accalign.replay_many(campaign[0])
    with pytest.raises(ValueError, match="group_by"):
        accalign.replay_many(campaign[:1], fuse=True, group_by="dir:x")
