"""accalign.replay and accalign.simulate run the command-line tool's own code: the same
estimates as ``accalign replay --summary``, the same files as ``accalign replay -o`` and
``accalign simulate -o``, arrays of consistent shapes, and the tool's exit classes as Python
exceptions.

The CLI binary is ``$ACCALIGN_BIN`` when set, else built with ``cargo build -p accalign-cli``
(a no-op after ``cargo test`` in scripts/test-all); the comparisons with it are skipped when
neither is available.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import struct
import subprocess
from pathlib import Path

import numpy as np
import pytest

import accalign

REPO = Path(__file__).resolve().parents[3]
SURVEY_LOG = REPO / "data" / "survey_line.mcap"
SURVEY_SCENARIO = REPO / "data" / "scenarios" / "survey_line.toml"

#: A short scenario (20 s at 50 Hz): level flight, a turn, a roll swing.
SHORT_SCENARIO = """
name = "short"
seed = 11

[start]
latitude_deg = 46.8
longitude_deg = 8.2
height_m = 500.0
speed_mps = 40.0
course_deg = 90.0

[rates]
imu_hz = 50.0

[accelerometer]
bias_mg = [2.0, -1.5, 3.0]
misalignment_deg = [0.2, -0.15, 0.05]
noise_density_ug_per_rthz = 50.0

[[segment]]
type = "straight"
duration_s = 5.0

[[segment]]
type = "swing"
duration_s = 10.0
roll_amplitude_deg = 10.0
roll_period_s = 5.0

[[segment]]
type = "straight"
duration_s = 5.0
"""

SAMPLE_KEYS_1 = (
    "t", "vertical_compensated_mps2", "eotvos_mps2", "normal_gravity_mps2", "theta_rad",
    "theta_comp_rad", "gamma_mps2",
)
SAMPLE_KEYS_3 = (
    "f_meas_mps2", "f_comp_mps2", "motion_accel_mps2", "d_terms_mps2", "position",
    "velocity_ned_mps", "accel_ned_mps2",
)
ALIGNMENT_KEYS_3 = ("bias_mps2", "bias_sigma_mps2", "misalignment_rad", "misalignment_sigma_rad")


@pytest.fixture(scope="session")
def survey_log(tmp_path_factory) -> Path:
    """The repository's sample log, else one simulated from its scenario."""
    if SURVEY_LOG.exists():
        return SURVEY_LOG
    out = tmp_path_factory.mktemp("survey") / "survey_line.mcap"
    accalign.simulate(SURVEY_SCENARIO, output=out)
    return out


@pytest.fixture(scope="session")
def survey(survey_log) -> dict:
    return accalign.replay(survey_log)


def _build_cli() -> Path:
    if shutil.which("cargo") is None:
        pytest.skip("no ACCALIGN_BIN and no cargo to build the CLI")
    run = subprocess.run(
        ["cargo", "build", "-p", "accalign-cli", "--bin", "accalign", "--message-format=json"],
        cwd=REPO, capture_output=True, text=True,
    )
    if run.returncode != 0:
        pytest.skip(f"cargo build -p accalign-cli failed:\n{run.stderr[-2000:]}")
    for line in run.stdout.splitlines():
        try:
            msg = json.loads(line)
        except ValueError:
            continue
        if msg.get("reason") == "compiler-artifact" and msg.get("target", {}).get("name") == "accalign":
            exe = msg.get("executable")
            if exe:
                return Path(exe)
    pytest.skip("cargo build did not report the accalign executable")


@pytest.fixture(scope="session")
def cli() -> Path:
    env = os.environ.get("ACCALIGN_BIN")
    exe = Path(env) if env else _build_cli()
    if not exe.exists():
        pytest.skip(f"ACCALIGN_BIN={exe} does not exist")
    return exe


def _run_cli(cli: Path, *args) -> subprocess.CompletedProcess:
    run = subprocess.run([str(cli), "--no-progress", *map(str, args)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return run


def _assert_same_numbers(got, want, path="summary"):
    """Equal structure; floats equal to 1e-9 relative (the CLI may be a debug build)."""
    if isinstance(want, dict):
        assert isinstance(got, dict) and set(got) == set(want), (path, got, want)
        for k in want:
            _assert_same_numbers(got[k], want[k], f"{path}.{k}")
    elif isinstance(want, list):
        assert isinstance(got, list) and len(got) == len(want), (path, got, want)
        for i, (g, w) in enumerate(zip(got, want)):
            _assert_same_numbers(g, w, f"{path}[{i}]")
    elif isinstance(want, float) and not isinstance(want, bool):
        assert isinstance(got, (int, float)) and math.isclose(got, want, rel_tol=1e-9, abs_tol=1e-15), (path, got, want)
    else:
        assert got == want, (path, got, want)


# ---------------------------------------------------------------------------------------------
# replay
# ---------------------------------------------------------------------------------------------


def test_replay_arrays_have_consistent_lengths(survey):
    n = survey["summary"]["counts"]["imu_compensated"]
    assert n > 1000
    for k in SAMPLE_KEYS_1:
        assert survey[k].shape == (n,) and survey[k].dtype == np.float64, k
    for k in SAMPLE_KEYS_3:
        assert survey[k].shape == (n, 3) and survey[k].dtype == np.float64, k
    assert np.all(np.diff(survey["t"]) > 0)
    a = survey["alignment"]
    m = a["t"].shape[0]
    assert m >= 10 and np.all(np.diff(a["t"]) > 0)
    assert survey["t"][0] <= a["t"][0] and a["t"][-1] <= survey["t"][-1]
    for k in ALIGNMENT_KEYS_3:
        assert a[k].shape == (m, 3), k
    # Physics: the compensated vertical channel is γ up to the triad's errors (a few mg; more
    # at the ends of the log, where the differentiator of the GNSS velocity has no data), the
    # position in radians, the D terms of an aircraft below 1 m/s².
    residual = np.abs(survey["vertical_compensated_mps2"] - survey["normal_gravity_mps2"])
    assert np.median(residual) < 0.05 and np.all(residual < 0.5)
    assert np.all(np.abs(survey["position"][:, 0]) < math.pi / 2)
    assert np.all(np.abs(survey["d_terms_mps2"]) < 10.0)


def test_replay_estimates_the_triad_errors_of_the_truth(survey, survey_log):
    truth_path = survey_log.with_suffix(".truth.json")
    if not truth_path.exists():
        pytest.skip("no truth JSON beside the log")
    truth = json.loads(truth_path.read_text())
    est = survey["summary"]["estimate"]
    assert survey["summary"]["input"]["sensor_axes"] == "FLU"
    flu = truth["accelerometer"]  # the truth in the input's axes
    # Scale factors are not estimated by default: the bias absorbs s·f (≈ s_z g on z).
    absorbed = {"bias_mps2": np.abs(flu["scale_error"]) * 9.81, "misalignment_rad": 0.0}
    for key, sigma_key in (("bias_mps2", "bias_sigma_mps2"), ("misalignment_rad", "misalignment_sigma_rad")):
        want = np.asarray(flu[key])
        got, sigma = np.asarray(est[key]), np.asarray(est[sigma_key], dtype=float)
        assert np.all(np.abs(got - want) <= 4 * sigma + absorbed[key] + 1e-4), (key, got, want, sigma)
    # The running estimate ends at (nearly) the final one.
    assert np.allclose(survey["alignment"]["misalignment_rad"][-1], est["misalignment_rad"], atol=1e-3)


def test_replay_summary_matches_the_cli(survey_log, cli, tmp_path):
    out, summary = tmp_path / "cli.accalign.mcap", tmp_path / "summary.json"
    _run_cli(cli, "replay", survey_log, "-o", out, "--summary", summary)
    want = json.loads(summary.read_text())
    py_out = tmp_path / "py" / "cli.accalign.mcap"
    py_out.parent.mkdir()
    got = accalign.replay(survey_log, output=py_out)["summary"]
    _assert_same_numbers(got, want)
    # The file is written by the CLI's code path: the same bytes (same name, same options).
    assert py_out.read_bytes() == out.read_bytes()


def test_replay_with_options_matches_the_cli(survey_log, cli, tmp_path):
    flags = dict(platform="track", window_s=3.0, gap_limit_s=0.5, max_bias=0.01,
                 max_misalignment_deg=0.1, scale_factors=True, alignment_period_s=5.0)
    _run_cli(
        cli, "replay", survey_log, "-o", tmp_path / "o.mcap", "--summary", tmp_path / "s.json",
        "--no-copy-input", "--platform", "track", "--window", "3", "--gap-limit", "0.5",
        "--max-bias", "0.01", "--max-misalignment", "0.1", "--scale-factors", "--alignment-period", "5",
    )
    want = json.loads((tmp_path / "s.json").read_text())
    r = accalign.replay(survey_log, **flags)
    _assert_same_numbers(r["summary"], want)
    assert r["summary"]["estimate"]["scale_factor_error"] is not None
    assert len(r["alignment"]["t"]) == pytest.approx(len(r["t"]) / 500, abs=2)
    # Tight bounds are reported with the summary's state names.
    assert r["summary"]["estimate"]["active_bounds"], r["summary"]["estimate"]
    for name in r["summary"]["estimate"]["active_bounds"]:
        state, side = name.split(":")
        assert side in ("upper", "lower") and state.rsplit("_", 1)[1] in "xyz"


def test_replay_output_copies_the_input_and_refuses_to_overwrite(survey_log, tmp_path):
    out = tmp_path / "out.mcap"
    r = accalign.replay(survey_log, output=out)
    size = out.stat().st_size
    assert size > survey_log.stat().st_size  # the inputs are copied, outputs added
    # The written file replays: its IMU is ambiguous (input + compensated), so name it.
    again = accalign.replay(out, imu_topic="/imu/data", fix_topic="/gnss/fix")
    assert np.array_equal(again["f_meas_mps2"], r["f_meas_mps2"])
    with pytest.raises(FileExistsError, match="force=True"):
        accalign.replay(survey_log, output=out)
    accalign.replay(survey_log, output=out, force=True, copy_input=False)
    assert out.stat().st_size < size
    with pytest.raises(ValueError, match="overwrite the input"):
        accalign.replay(out, output=out, force=True, imu_topic="/accalign/imu_compensated")
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_replay_argument_errors(survey_log):
    with pytest.raises(ValueError, match="platform must be one of"):
        accalign.replay(survey_log, platform="level")
    with pytest.raises(ValueError, match="window_s must be > 0"):
        accalign.replay(survey_log, window_s=0)
    with pytest.raises(ValueError, match="position: latitude 95"):
        accalign.replay(survey_log, position=(95.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="position must have three values"):
        accalign.replay(survey_log, position=(45.0, 0.0))
    with pytest.raises(TypeError, match="imu_topic must be a topic name"):
        accalign.replay(survey_log, imu_topic=3)
    with pytest.raises(TypeError, match="path must be a path"):
        accalign.replay(None)
    with pytest.raises(accalign.ChannelError, match="/nope"):
        accalign.replay(survey_log, imu_topic="/nope")


def test_replay_of_a_missing_file_raises_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError, match="missing.mcap"):
        accalign.replay(tmp_path / "missing.mcap")


def test_replay_of_a_corrupt_file_raises_value_error(tmp_path):
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 64)
    with pytest.raises(ValueError):
        accalign.replay(bad)


def _mcap_string(s: str) -> bytes:
    b = s.encode()
    return struct.pack("<I", len(b)) + b


def _mcap_record(op: int, body: bytes) -> bytes:
    return struct.pack("<BQ", op, len(body)) + body


def _log_without_imu(path: Path) -> None:
    """A minimal MCAP (no summary) with one NavSatFix channel and no IMU."""
    magic = b"\x89MCAP0\r\n"
    schema = b"uint8 status\n"
    body = [
        _mcap_record(0x01, _mcap_string("ros2") + _mcap_string("test")),
        _mcap_record(0x03, struct.pack("<H", 1) + _mcap_string("sensor_msgs/msg/NavSatFix")
                     + _mcap_string("ros2msg") + struct.pack("<I", len(schema)) + schema),
        _mcap_record(0x04, struct.pack("<HH", 1, 1) + _mcap_string("/fix") + _mcap_string("cdr")
                     + struct.pack("<I", 0)),
        _mcap_record(0x0F, struct.pack("<I", 0)),
        _mcap_record(0x02, struct.pack("<QQI", 0, 0, 0)),
    ]
    path.write_bytes(magic + b"".join(body) + magic)


def test_log_without_imu_raises_the_channel_error(tmp_path):
    log = tmp_path / "no_imu.mcap"
    _log_without_imu(log)
    with pytest.raises(accalign.ChannelError, match="IMU") as e:
        accalign.replay(log)
    assert isinstance(e.value, ValueError)
    assert accalign.ChannelError.__module__ == "accalign"


# ---------------------------------------------------------------------------------------------
# simulate
# ---------------------------------------------------------------------------------------------

SIM_KEYS_3 = (
    "f_true_mps2", "f_meas_mps2", "omega_true_radps", "omega_meas_radps", "bias_mps2",
    "position", "velocity_ned_mps", "accel_ned_mps2", "d_ned_mps2", "vehicle_euler_rad",
)


def test_simulate_arrays_and_truth():
    s = accalign.simulate(SHORT_SCENARIO)
    stats = s["truth"]["trajectory"]["stats"]
    n = stats["imu_samples"]
    assert n == 1001  # 20 s at 50 Hz, both ends included
    assert s["t"].shape == (n,) and np.allclose(np.diff(s["t"]), 0.02, atol=1e-6)
    for k in SIM_KEYS_3:
        assert s[k].shape == (n, 3) and s[k].dtype == np.float64, k
    assert s["q_nb"].shape == (n, 4) and np.allclose(np.linalg.norm(s["q_nb"], axis=1), 1.0)
    g = s["gnss"]
    m = stats["gnss_epochs"]
    assert m == 201 and g["t"].shape == (m,) and g["position"].shape == (m, 3)
    assert np.array_equal(g["t"], s["t"][::5])
    # f_true is C_n^b (D^n − g^n): |f| ≈ g, and f_meas carries the scenario's bias (FRD).
    assert np.allclose(np.linalg.norm(s["f_true_mps2"], axis=1), 9.8, atol=0.3)
    assert np.allclose(s["bias_mps2"][0], np.array([2.0, -1.5, 3.0]) * 9.80665e-3, rtol=1e-9)
    assert s["truth"]["scenario"] == "short" and s["truth"]["seed"] == 11
    # The true specific force agrees with the core's Compensator for the same state.
    comp = accalign.Compensator()
    state = accalign.NavState(lat=s["position"][:, 0], h=s["position"][:, 2],
                              v_ned=s["velocity_ned_mps"], a_ned=s["accel_ned_mps2"])
    assert np.allclose(comp.expected_reading(s["q_nb"], state), s["f_true_mps2"], atol=1e-9)


def test_simulate_is_deterministic_per_seed():
    a = accalign.simulate(SHORT_SCENARIO)
    b = accalign.simulate(SHORT_SCENARIO)
    c = accalign.simulate(SHORT_SCENARIO, seed=12)
    for k, v in a.items():
        if isinstance(v, np.ndarray):
            assert np.array_equal(v, b[k]), k
    assert np.array_equal(a["f_true_mps2"], c["f_true_mps2"])
    assert not np.array_equal(a["f_meas_mps2"], c["f_meas_mps2"])
    assert c["truth"]["seed"] == 12


def test_simulate_writes_the_files_of_the_cli(cli, tmp_path):
    scenario = tmp_path / "short.toml"
    scenario.write_text(SHORT_SCENARIO)
    (tmp_path / "cli").mkdir()
    (tmp_path / "py").mkdir()
    _run_cli(cli, "simulate", scenario, "-o", tmp_path / "cli" / "log.mcap", "--seed", "5")
    s = accalign.simulate(scenario, output=tmp_path / "py" / "log.mcap", seed=5)
    for name in ("log.mcap", "log.truth.json"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert s["truth"] == json.loads((tmp_path / "cli" / "log.truth.json").read_text())
    # Arrays without a file are those of the written run.
    t = accalign.simulate(str(scenario), seed=5)
    assert np.array_equal(t["f_meas_mps2"], s["f_meas_mps2"])
    # The CLI refuses to overwrite; so does simulate, unless force.
    with pytest.raises(FileExistsError, match="force=True"):
        accalign.simulate(scenario, output=tmp_path / "py" / "log.mcap")
    accalign.simulate(scenario, output=tmp_path / "py" / "log.mcap", seed=5, force=True)
    assert (tmp_path / "py" / "log.mcap").read_bytes() == (tmp_path / "cli" / "log.mcap").read_bytes()


def test_simulated_log_replays(tmp_path):
    log = tmp_path / "short.mcap"
    s = accalign.simulate(SHORT_SCENARIO, output=log)
    assert (tmp_path / "short.truth.json").exists()
    r = accalign.replay(log)
    n = len(s["t"])
    assert n - 5 <= len(r["t"]) <= n
    # The replay's inputs are the simulated truth, in the log's FLU axes.
    i = np.searchsorted(s["t"], r["t"])
    flu = np.array([1.0, -1.0, -1.0])
    assert np.allclose(r["f_meas_mps2"], s["f_meas_mps2"][i] * flu, atol=1e-9)
    assert np.allclose(r["position"][:, 2], s["position"][i, 2], atol=1.0)


def test_simulate_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="missing.toml"):
        accalign.simulate(tmp_path / "missing.toml")
    with pytest.raises(FileNotFoundError, match="missing.toml"):
        accalign.simulate(str(tmp_path / "missing.toml"))
    with pytest.raises(ValueError, match="<string>"):
        accalign.simulate("name = 3\n")
    with pytest.raises(ValueError, match="seed must be in"):
        accalign.simulate(SHORT_SCENARIO, seed=-1)
    with pytest.raises(TypeError, match="seed must be an int"):
        accalign.simulate(SHORT_SCENARIO, seed=1.5)
    with pytest.raises(ValueError, match="format must be one of"):
        accalign.simulate(SHORT_SCENARIO, format="csv")
    with pytest.raises(ValueError, match="give output too"):
        accalign.simulate(SHORT_SCENARIO, truth=tmp_path / "t.json")
    with pytest.raises(ValueError, match="--truth must differ"):
        accalign.simulate(SHORT_SCENARIO, output=tmp_path / "a.mcap", truth=tmp_path / "a.mcap")


# ---------------------------------------------------------------------------------------------
# plot
# ---------------------------------------------------------------------------------------------


def test_plot_of_a_real_replay_is_a_png(survey, survey_log, tmp_path):
    pytest.importorskip("matplotlib")
    from accalign.plot import plot_replay

    out = tmp_path / "survey.png"
    plot_replay(survey, out, title="survey line")
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    # Five panels: the sample log is replayed with the gyros, so the gyro bias is drawn too.
    assert (width, height) == (900, 1200)
    without = tmp_path / "survey_no_gyros.png"
    plot_replay(accalign.replay(survey_log, gyros=False), without)
    data = without.read_bytes()
    assert int.from_bytes(data[20:24], "big") == 960  # four panels: no gyro states


def test_replay_with_gyros_returns_the_gyro_states(survey_log):
    r = accalign.replay(survey_log)
    e, a = r["summary"]["estimate"], r["alignment"]
    assert e["method"] == "specific_force+attitude"
    assert np.asarray(a["gyro_bias_radps"]).shape == (len(a["t"]), 3)
    assert np.isfinite(a["time_offset_s"]).all()
    # The last running estimate (before the last samples and the bounded solve) is the final
    # one within a small part of its 1-sigma.
    diff = np.abs(np.asarray(a["gyro_bias_radps"][-1]) - e["gyro_bias_radps"])
    assert (diff < 0.1 * np.asarray(e["gyro_bias_sigma_radps"])).all(), diff
    alone = accalign.replay(survey_log, gyros=False)
    assert alone["summary"]["estimate"]["method"] == "specific_force"
    assert np.isnan(alone["alignment"]["gyro_bias_radps"]).all()
    with pytest.raises(ValueError, match="max_time_offset_s"):
        accalign.replay(survey_log, max_time_offset_s=11.0)
    with pytest.raises(TypeError, match="lever_arm_m"):
        accalign.replay(survey_log, lever_arm_m="1,2,3")


# ---------------------------------------------------------------------------------------------
# Ctrl-C
# ---------------------------------------------------------------------------------------------

_INTERRUPT_SCRIPT = r"""
import _thread, os, sys, threading, time
import accalign

long = sys.argv[1].replace('duration_s = 5.0', 'duration_s = 20000.0').replace('imu_hz = 50.0', 'imu_hz = 1000.0')
out = os.path.join(sys.argv[2], "long.mcap")
threading.Timer(0.1, _thread.interrupt_main).start()
t0 = time.monotonic()
try:
    accalign.simulate(long, output=out)
    print("completed")
except KeyboardInterrupt:
    print("interrupted", time.monotonic() - t0)
print(sorted(os.listdir(sys.argv[2])))
print("again", len(accalign.simulate(sys.argv[1])["t"]))
"""


def test_ctrl_c_stops_a_run_and_leaves_no_file(tmp_path):
    """SIGINT while a simulation runs without the GIL stops it like the CLI's Ctrl-C: a
    KeyboardInterrupt, no output (not even the temporary file), and the next run works.
    (In a subprocess: a stray KeyboardInterrupt must not hit pytest.)"""
    import sys

    run = subprocess.run(
        [sys.executable, "-c", _INTERRUPT_SCRIPT, SHORT_SCENARIO, str(tmp_path)],
        capture_output=True, text=True, timeout=600,
    )
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert lines[0].startswith("interrupted"), run.stdout
    assert lines[1] == "[]", run.stdout  # stopped: a finished run (20M samples) leaves two files
    assert lines[2] == "again 1001", run.stdout


def test_replay_mounting_auto_reports_the_fitted_mounting(survey_log):
    result = accalign.replay(survey_log, mounting="auto", gyros=False)
    m = result["summary"]["mounting"]
    assert m["source"] == "auto"
    # The sample flight's IMU sits in its body within a few tenths of a degree.
    assert all(abs(a) < 1.0 for a in m["roll_pitch_yaw_deg"]), m
    assert len(m["sigma_deg"]) == 3 and all(s is None or s > 0 for s in m["sigma_deg"])
    # The same as the CLI's flag spelling in ROS axes: pitch and yaw change sign.
    r, p, y = m["roll_pitch_yaw_deg"]
    assert m["ros_roll_pitch_yaw_deg"] == pytest.approx([r, -p, -y], abs=1e-9)
    plain = accalign.replay(survey_log, gyros=False)["summary"]["mounting"]
    assert plain["source"] == "identity" and plain["sigma_deg"] is None
    with pytest.raises(ValueError, match="mounting"):
        accalign.replay(survey_log, mounting="sideways")
    with pytest.raises(ValueError, match="exclude"):
        accalign.replay(survey_log, mounting="auto", mounting_deg=(0, 0, 90))
