"""``accalign.gravity`` and ``accalign.gravity_crossovers`` (theory §15) on simulated survey
lines: the disturbance against the scenario's field computed here independently (NumPy, the
closed forms of theory §15.6) and filtered by an independent Gaussian; the Python arrays against
the CLI's CSV; the ``/accalign/gravity`` channel decoded by the official ``mcap-ros2-support``
from the embedded schema only; the plots; bad arguments.

The CLI under test is ``$ACCALIGN_BIN`` (set by scripts/test-all), else target/debug/accalign.
"""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import tomllib
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

import accalign
import accalign.plot

ROOT = Path(__file__).resolve().parents[3]
SURVEY = ROOT / "data" / "scenarios" / "gravity_survey.toml"
A, F = 6378137.0, 1.0 / 298.257223563
G = 6.6743e-11


def line_scenario(seed: int, lat_deg: float, lon_deg: float, course_deg: float) -> str:
    """A 15-minute survey line of gravity_survey.toml's field, flown from (lat, lon) on
    ``course_deg`` after a rest and a climb, then a rest again; 20 Hz IMU."""
    head = SURVEY.read_text().split("[[segment]]")[0]
    head = (
        head.replace("seed = 20261217", f"seed = {seed}")
        .replace("imu_hz = 100.0", "imu_hz = 20.0")
        .replace("attitude_hz = 25.0", "attitude_hz = 10.0")
        .replace("[start]\nlatitude_deg = 46.8\nlongitude_deg = 8.2", f"[start]\nlatitude_deg = {lat_deg}\nlongitude_deg = {lon_deg}")
        .replace("course_deg = 90.0", f"course_deg = {course_deg}")
    )
    segments = [
        {"type": "static", "duration_s": 200.0},
        {"type": "speed_change", "speed_mps": 70.0, "duration_s": 40.0},
        {"type": "climb", "height_change_m": 1000.0, "duration_s": 200.0},
        {"type": "swing", "duration_s": 900.0, "roll_amplitude_deg": 1.0, "roll_period_s": 7.0,
         "pitch_amplitude_deg": 0.5, "pitch_period_s": 11.0, "heave_amplitude_m": 1.0,
         "heave_period_s": 15.0},
        {"type": "descent", "height_change_m": -1000.0, "duration_s": 200.0},
        {"type": "speed_change", "speed_mps": 0.0, "duration_s": 40.0},
        {"type": "static", "duration_s": 200.0},
    ]
    body = "".join(
        "[[segment]]\n" + "".join(f"{k} = {json.dumps(v)}\n" for k, v in s.items()) for s in segments
    )
    return head + body


def fly(tmp: Path, name: str, text: str) -> tuple[Path, dict]:
    log = tmp / f"{name}.mcap"
    accalign.simulate(text, output=log, force=True)
    return log, json.loads(log.with_suffix(".truth.json").read_text())


def true_ties(truth: dict) -> list[tuple[float, float, float]]:
    return [(r["start_s"] + 5.0, r["end_s"] - 5.0, r["gravity_mgal"]) for r in truth["gravity"]["rest"]]


def field_mgal(lat_deg, lon_deg, h_m) -> np.ndarray:
    """The field of gravity_survey.toml on the plane of its origin (theory §15.6); the radii
    are taken at the origin and the start's height, as the simulator does."""
    sc = tomllib.loads(SURVEY.read_text())
    e2 = F * (2 - F)
    gf = sc["gravity_field"]
    lat0, lon0 = math.radians(gf["origin_latitude_deg"]), math.radians(gf["origin_longitude_deg"])
    h0 = max(sc["start"]["height_m"], 0.0)
    w = math.sqrt(1 - e2 * math.sin(lat0) ** 2)
    m, n = A * (1 - e2) / w**3 + h0, A / w + h0
    north = (np.radians(lat_deg) - lat0) * m
    east = (np.radians(lon_deg) - lon0) * n * math.cos(lat0)
    g = np.zeros_like(north)
    for a in sc["gravity_field"]["gaussian"]:
        r2 = (north - 1e3 * a["north_km"]) ** 2 + (east - 1e3 * a["east_km"]) ** 2
        g += a["amplitude_mgal"] * np.exp(-r2 / (2 * (1e3 * a["sigma_km"]) ** 2))
    for s in sc["gravity_field"]["sphere"]:
        z = h_m + s["depth_m"]
        r2 = (north - 1e3 * s["north_km"]) ** 2 + (east - 1e3 * s["east_km"]) ** 2
        mass = 4.0 / 3.0 * math.pi * s["radius_m"] ** 3 * s["density_contrast_kg_m3"]
        g += 1e5 * G * mass * z / (r2 + z * z) ** 1.5
    return g


def gaussian(x: np.ndarray, sigma: float, cut: float = 6.0) -> np.ndarray:
    """Gaussian of ``sigma`` epochs cut at ±cut σ, renormalised at the ends."""
    k = np.arange(-int(cut * sigma), int(cut * sigma) + 1)
    w = np.exp(-(k**2) / (2 * sigma**2))
    return np.convolve(x, w, "same") / np.convolve(np.ones_like(x), w, "same")


@pytest.fixture(scope="module")
def exe() -> Path:
    path = Path(os.environ.get("ACCALIGN_BIN", ROOT / "target" / "debug" / "accalign"))
    assert path.is_file(), f"the CLI under test is missing: {path}"
    return path


@pytest.fixture(scope="module")
def east(tmp_path_factory) -> tuple[Path, dict]:
    return fly(tmp_path_factory.mktemp("east"), "east", line_scenario(5, 46.8, 8.2, 90.0))


@pytest.fixture(scope="module")
def profile(east) -> dict:
    log, truth = east
    return accalign.gravity(log, ties=true_ties(truth))


def test_disturbance_matches_the_field_computed_independently(profile):
    p = profile
    truth = gaussian(field_mgal(p["latitude_deg"], p["longitude_deg"], p["height_m"]), 60.0)
    inner = ~p["edge"]
    err = p["disturbance_mgal"][inner] - truth[inner]
    assert inner.sum() > 600
    assert np.sqrt(np.mean(err**2)) < 0.5, np.sqrt(np.mean(err**2))
    assert np.abs(err).max() < 2.0
    # δg = f_up − D − γ holds term by term, and ḧ = D + E.
    np.testing.assert_allclose(
        p["disturbance_mgal"], p["f_up_mgal"] - p["d_mgal"] - p["normal_gravity_mgal"], atol=1e-6
    )
    np.testing.assert_allclose(p["hddot_mgal"], p["d_mgal"] + p["eotvos_mgal"], atol=1e-6)
    s = p["summary"]
    assert s["lag"]["source"] == "estimated" and abs(s["lag"]["lag_s"] - 0.35) < 0.01
    assert abs(s["drift"]["drift_mgal_per_h"] - 1.5) < 0.2
    assert s["filter"] == {
        "spec": "gaussian:60s:6", "kind": "gaussian", "sigma_s": 60.0, "cut_sigma": 6.0,
        "half_power_hz": pytest.approx(math.sqrt(math.log(2) / 2) / (math.pi * 60.0)),
        "half_span_s": 360.0,
    }


def test_python_equals_the_cli_csv_and_the_mcap_decodes_from_its_schema(exe, east, profile, tmp_path):
    log, truth = east
    out, mcap = tmp_path / "p.csv", tmp_path / "p.mcap"
    ties = [f"--tie={a},{b},{g}" for a, b, g in true_ties(truth)]
    run = subprocess.run(
        [str(exe), "--no-progress", "gravity", str(log), "-o", str(out), "--mcap", str(mcap), *ties],
        capture_output=True, text=True, timeout=600,
    )
    assert run.returncode == 0, run.stderr
    rows = list(csv.DictReader(line for line in out.read_text().splitlines() if not line.startswith("#")))
    assert len(rows) == len(profile["t"])
    cli = np.array([float(r["disturbance_mgal"]) for r in rows])
    np.testing.assert_allclose(cli, profile["disturbance_mgal"], atol=1e-6)
    with open(mcap, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        schema = next(iter(reader.get_summary().schemas.values()))
        decoded = [(m.disturbance_mgal, m.edge) for _, _, _, m in reader.iter_decoded_messages()]
    msg = (ROOT / "accalign_msgs" / "msg" / "Gravity.msg").read_text()
    assert schema.name == "accalign_msgs/msg/Gravity"
    assert schema.data.decode().startswith(msg)
    assert len(decoded) == len(rows)
    np.testing.assert_allclose([d for d, _ in decoded], profile["disturbance_mgal"], atol=1e-9)
    assert [e for _, e in decoded] == list(profile["edge"])


def test_crossing_lines_and_the_plots(east, tmp_path):
    log_e, truth_e = east
    # Northbound from 28 km south and 30 km east: it crosses the eastbound line at 1500 m.
    log_n, truth_n = fly(tmp_path, "north", line_scenario(6, 46.55, 8.6, 0.0))
    with pytest.raises(ValueError, match="do not cross"):
        accalign.gravity_crossovers([log_e], ties=true_ties(truth_e))
    with pytest.raises(ValueError, match="no log of this run is named nope"):
        accalign.gravity_crossovers([log_e, log_n], ties={"nope": true_ties(truth_n)})
    ties = {log_e: true_ties(truth_e), "north": true_ties(truth_n)}
    net_e = accalign.gravity_crossovers([log_e, log_n], ties=ties)
    p_n = net_e["profiles"][1]
    assert p_n["summary"]["drift"]["ties"][0]["source"] == "given"
    assert len(net_e["crossings"]) == 1
    c = net_e["crossings"][0]
    assert {c["line_a"].split("#")[0], c["line_b"].split("#")[0]} == {"east", "north"}
    lat, lon = c["position_deg"]
    assert abs(lat - 46.8) < 0.01 and abs(lon - 8.6) < 0.01
    # Both lines measured the same field there: their difference is their errors'.
    assert abs(c["difference_mgal"]) < 1.5, c
    png = accalign.plot.plot_gravity(p_n, tmp_path / "profile.png", title="north")
    assert Path(png).stat().st_size > 20_000
    png = accalign.plot.plot_crossovers(net_e, tmp_path / "map.png")
    assert Path(png).stat().st_size > 20_000


def test_bad_arguments_are_refused_before_any_work(east):
    log, _ = east
    with pytest.raises(ValueError, match="filter"):
        accalign.gravity(log, filter="box:3")
    with pytest.raises(ValueError, match="ties"):
        accalign.gravity(log, ties=[(1.0, 2.0)])
    with pytest.raises(ValueError, match="the tie's END"):
        accalign.gravity(log, ties=[(5.0, 1.0, 980000.0)])
    with pytest.raises(accalign.ChannelError, match="no such channel"):
        accalign.gravity(log, gravimeter_topic="/nope")
    with pytest.raises(accalign.ChannelError, match="no vertical channel"):
        accalign.gravity(ROOT / "data" / "survey_line.mcap", attitude_topic="none")
    with pytest.raises(TypeError):
        accalign.gravity_crossovers([log], bogus=1)
