"""What a viewer sees in a replay's output: every message of every channel decodes with a decoder
that knows only the schema embedded in the file (the official ``mcap-ros2-support`` for CDR,
``jsonschema`` for JSON), the ``accalign_msgs`` schemas are the package's ``.msg`` files, the JSON
Schemas use only what every consumer reads, and the CDR and JSON records carry the same numbers.

The CLI under test is ``$ACCALIGN_BIN`` (set by scripts/test-all), else target/debug/accalign.
"""

from __future__ import annotations

import collections
import json
import math
import os
import subprocess
from pathlib import Path

import jsonschema
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

ROOT = Path(__file__).resolve().parents[1]
SURVEY = ROOT / "data" / "survey_line.mcap"
JACKAL = ROOT / "data" / "real" / "ros2-jackal" / "jackal_imu_odom.mcap"
MSG_DIR = ROOT / "accalign_msgs" / "msg"
RECORDS = {"/accalign/d_terms": "DTerms", "/accalign/vertical": "Vertical", "/accalign/alignment": "Alignment"}
SEPARATOR = "\n" + "=" * 80 + "\n"

#: The replays whose outputs are checked: the sample flight with the gyros, without, with
#: scale factors, and the real Jackal log (FLU IMU, odometry attitude, no fix channel).
REPLAYS = {
    "survey": [SURVEY],
    "survey-no-gyros-scale": [SURVEY, "--no-gyros", "--scale-factors"],
    "jackal": [JACKAL, "--position", "42.36,-71.06,10"],
}


@pytest.fixture(scope="module")
def exe() -> Path:
    path = Path(os.environ.get("ACCALIGN_BIN", ROOT / "target" / "debug" / "accalign"))
    assert path.is_file(), f"the CLI under test is missing: {path} (set ACCALIGN_BIN or run cargo test)"
    return path


def replay(exe: Path, out: Path, *args) -> dict:
    summary = out.with_suffix(".summary.json")
    run = subprocess.run(
        [str(exe), "--no-progress", "replay", *map(str, args), "-o", str(out), "--summary", str(summary)],
        capture_output=True, text=True, timeout=600,
    )
    assert run.returncode == 0, run.stderr
    return json.loads(summary.read_text())


def messages(path: Path):
    """(topic, schema name, decoded message) of every message, decoded by the embedded schema only."""
    validators: dict[int, jsonschema.protocols.Validator] = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message in reader.iter_messages():
            if channel.message_encoding == "cdr":
                decoded = decoder(reader, schema)(message.data)
            else:
                assert channel.message_encoding == "json" and schema.encoding == "jsonschema", channel
                if schema.id not in validators:
                    doc = json.loads(schema.data)
                    jsonschema.Draft202012Validator.check_schema(doc)
                    validators[schema.id] = jsonschema.Draft202012Validator(doc)
                decoded = json.loads(message.data)
                errors = list(validators[schema.id].iter_errors(decoded))
                assert not errors, f"{channel.topic} message {message.sequence}: {errors[0].message}"
            yield channel.topic, schema.name, decoded


_DECODERS: dict[int, object] = {}


def decoder(reader, schema):
    if schema.id not in _DECODERS:
        _DECODERS[schema.id] = DecoderFactory().decoder_for("cdr", schema)
    return _DECODERS[schema.id]


@pytest.fixture(scope="module", params=sorted(REPLAYS))
def cdr_output(request, exe, tmp_path_factory):
    out = tmp_path_factory.mktemp(request.param) / "out.mcap"
    summary = replay(exe, out, *REPLAYS[request.param])
    _DECODERS.clear()
    return request.param, out, summary


def test_every_message_of_every_channel_decodes_with_the_embedded_schema(cdr_output):
    name, out, summary = cdr_output
    counts = collections.Counter()
    schemas = {}
    for topic, schema, _ in messages(out):
        counts[topic] += 1
        schemas[topic] = schema
    compensated = summary["counts"]["imu_compensated"]
    for topic in ("/accalign/imu_compensated", "/accalign/motion_accel", "/accalign/d_terms", "/accalign/vertical"):
        assert counts[topic] == compensated, (name, topic, counts)
    assert counts["/accalign/alignment"] > 0
    for topic, msg in RECORDS.items():
        assert schemas[topic] == f"accalign_msgs/msg/{msg}"
    # The input channels are copied whole.
    for topic, n in summary["counts"]["channels"].items():
        assert counts[topic] == n, (topic, counts[topic], n)


def test_cdr_alignment_marks_what_is_not_estimated_with_nan_and_false(cdr_output):
    name, out, summary = cdr_output
    last = [m for topic, _, m in messages(out) if topic == "/accalign/alignment"][-1]
    e = summary["estimate"]
    if e["scale_factor_error"] is None:
        assert all(math.isnan(x) for x in last.scale_factor_error)
        assert not any(last.scale_factor_observable)
    else:
        assert all(math.isfinite(x) for x in last.scale_factor_error)
    assert last.gyros_used == (e["gyro_bias_radps"] is not None)
    if not last.gyros_used:
        assert all(math.isnan(x) for x in [*last.gyro_bias_radps, last.time_offset_s, *last.lever_arm_m])
        assert not any([*last.gyro_bias_observable, last.time_offset_observable, *last.lever_arm_estimated])
    for k in range(3):
        assert last.bias_observable[k] == math.isfinite(last.bias_sigma_mps2[k])
    assert last.sensor_axes == summary["input"]["sensor_axes"]


@pytest.mark.parametrize("name", sorted(REPLAYS))
def test_json_records_validate_and_equal_the_cdr_ones(name, exe, tmp_path):
    cdr_out, json_out = tmp_path / "cdr.mcap", tmp_path / "json.mcap"
    records = ("--no-copy-input", "--outputs", "d_terms,vertical,alignment")
    replay(exe, cdr_out, *REPLAYS[name], *records)
    replay(exe, json_out, *REPLAYS[name], *records, "--output-encoding", "json")
    _DECODERS.clear()
    cdr = collections.defaultdict(list)
    for topic, _, m in messages(cdr_out):
        cdr[topic].append(m)
    _DECODERS.clear()
    js = collections.defaultdict(list)
    for topic, schema, m in messages(json_out):  # validates every JSON message
        js[topic].append(m)
        if topic in RECORDS:
            assert schema == f"accalign.{RECORDS[topic]}"
    for topic in RECORDS:
        assert len(js[topic]) == len(cdr[topic]) > 0, topic
    for c, j in zip(cdr["/accalign/d_terms"], js["/accalign/d_terms"]):
        assert (c.d1_mps2, c.d2_mps2, c.d_mps2, c.normal_gravity_mps2) == (
            j["d1_mps2"], j["d2_mps2"], j["d_mps2"], j["normal_gravity_mps2"])
        assert (c.latitude_deg, c.velocity_ned.z) == (j["nav"]["latitude"], j["nav"]["velocity_ned"]["down"])
        assert (c.header.stamp.sec, c.header.stamp.nanosec) == (j["timestamp"]["sec"], j["timestamp"]["nsec"])
    for c, j in zip(cdr["/accalign/vertical"], js["/accalign/vertical"]):
        assert (c.theta_rad, c.gamma_mgal) == (j["theta_rad"], j["gamma_mgal"])
    for c, j in zip(cdr["/accalign/alignment"], js["/accalign/alignment"]):
        assert list(c.bias_mps2) == j["bias_mps2"] and list(c.misalignment_rad) == j["misalignment_rad"]
        for s, t in zip(c.misalignment_sigma_rad, j["misalignment_sigma_rad"]):
            assert (math.isnan(s) and t is None) or s == t


def test_accalign_msgs_schemas_are_the_package_files(exe, tmp_path):
    out = tmp_path / "out.mcap"
    replay(exe, out, SURVEY, "--no-copy-input")
    header = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n"
    time = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
    vector3 = "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n"
    deps = {"DTerms": [header, time, vector3], "Vertical": [header, time], "Alignment": [header, time]}
    with open(out, "rb") as f:
        summary = make_reader(f).get_summary()
    found = {s.name: s for s in summary.schemas.values()}
    for msg, parts in deps.items():
        schema = found[f"accalign_msgs/msg/{msg}"]
        assert schema.encoding == "ros2msg"
        text = (MSG_DIR / f"{msg}.msg").read_text(encoding="utf-8")
        assert schema.data.decode("utf-8") == text + "".join(SEPARATOR + p for p in parts), msg
    package = (ROOT / "accalign_msgs" / "CMakeLists.txt").read_text(encoding="utf-8")
    for msg in deps:
        assert f'"msg/{msg}.msg"' in package


def test_outputs_and_compression_choose_what_is_written(exe, tmp_path):
    for compression in ("lz4", "none"):
        out = tmp_path / f"{compression}.mcap"
        replay(exe, out, SURVEY, "--no-copy-input", "--outputs", "d_terms,alignment", "--compression", compression)
        _DECODERS.clear()
        topics = collections.Counter(topic for topic, _, _ in messages(out))
        assert set(topics) == {"/accalign/d_terms", "/accalign/alignment"}, topics
        with open(out, "rb") as f:
            chunks = make_reader(f).get_summary().chunk_indexes
        assert {c.compression for c in chunks} == {"" if compression == "none" else compression}


def schema_nodes(node, path=""):
    """Every sub-schema of a JSON Schema document with its path."""
    if isinstance(node, dict):
        yield path, node
        for key in ("properties", "$defs"):
            for k, v in node.get(key, {}).items():
                yield from schema_nodes(v, f"{path}/{k}")
        if isinstance(node.get("items"), dict):
            yield from schema_nodes(node["items"], f"{path}[]")


@pytest.mark.parametrize("path", sorted((ROOT / "schemas").glob("*.json")), ids=lambda p: p.name)
def test_json_schemas_use_only_what_every_consumer_reads(path):
    doc = json.loads(path.read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator.check_schema(doc)
    for where, node in schema_nodes(doc):
        for word in ("$ref", "oneOf", "anyOf", "allOf", "$defs"):
            assert word not in node, f"{path.name}{where}: {word}"
        assert "type" in node, f"{path.name}{where}: no type"
