"""accalign.plot draws a replay result (the dict of accalign.replay, documented layout) into a
valid PNG; test_io.py plots a real replay."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("matplotlib")

import accalign
from accalign.plot import plot_replay, replay_result_from_compensated

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def synthetic_result(n=600, m=60):
    t = np.linspace(0.0, 600.0, n)
    d = accalign.d_terms_paper(math.radians(45.0), 1000.0, 78.0 + 5 * np.sin(t / 50), t / 100, kdot=0.01)
    gamma = accalign.normal_gravity(math.radians(45.0), 1000.0) * np.ones(n)
    ta = np.linspace(0.0, 600.0, m)
    mu = np.stack([1e-3 * (1 - np.exp(-ta / 100)), -5e-4 * np.ones(m), 2e-3 * np.tanh(ta / 200)], axis=-1)
    sigma = np.stack([1e-3 / np.sqrt(1 + ta)] * 3, axis=-1)
    sigma[:5, 2] = np.nan  # not yet observable
    return {
        "t": 1.7e9 + t,  # like a replay: seconds since the Unix epoch
        "d_terms_mps2": np.stack([d.D1, d.D2, d.D], axis=-1),
        "vertical_compensated_mps2": gamma + 1e-5 * np.sin(t / 7),
        "normal_gravity_mps2": gamma,
        "theta_rad": np.hypot(d.D1, d.D2) / gamma,
        "theta_comp_rad": 1e-5 * np.ones(n),
        "alignment": {"t": 1.7e9 + ta, "misalignment_rad": mu, "misalignment_sigma_rad": sigma},
    }


def test_plot_writes_a_valid_png(tmp_path):
    out = tmp_path / "replay.png"
    assert plot_replay(synthetic_result(), out, title="synthetic replay") == str(out)
    data = out.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert len(data) > 20_000, len(data)
    # IHDR: width and height of a 9 in × 9.6 in figure at 100 dpi.
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert (width, height) == (900, 960)


def test_minimal_result_without_optional_keys(tmp_path):
    r = synthetic_result()
    for key in ("alignment", "normal_gravity_mps2", "theta_comp_rad"):
        del r[key]
    d = r["d_terms_mps2"]
    r["d_terms_mps2"] = accalign.DTerms(D1=d[:, 0], D2=d[:, 1], D=d[:, 2])  # a DTerms works too
    out = tmp_path / "minimal.png"
    plot_replay(r, out)
    data = out.read_bytes()
    assert data[:8] == PNG_SIGNATURE and len(data) > 10_000


def test_result_from_a_compensation_run(tmp_path):
    n = 200
    t = np.arange(n) * 0.1
    comp = accalign.Compensator()
    state = accalign.NavState.from_paper(0.8, 500.0, 60.0, 0.1 * t, kdot=0.1)
    c_bn = np.broadcast_to(np.eye(3), (n, 3, 3))
    f = comp.expected_reading(c_bn, state) + 1e-4
    r = replay_result_from_compensated(t, comp.compensate(c_bn, state, f), c_bn)
    assert r["d_terms_mps2"].shape == (n, 3)
    assert np.allclose(r["vertical_compensated_mps2"], r["normal_gravity_mps2"] - 1e-4, atol=1e-9)
    out = tmp_path / "run.png"
    plot_replay(r, out)
    assert out.read_bytes()[:8] == PNG_SIGNATURE


def test_layout_errors(tmp_path):
    r = synthetic_result()
    del r["theta_rad"]
    with pytest.raises(KeyError, match="replay result has no 'theta_rad'"):
        plot_replay(r, tmp_path / "x.png")
    r = synthetic_result()
    r["vertical_compensated_mps2"] = r["vertical_compensated_mps2"][:-1]
    with pytest.raises(ValueError, match=r"result\['vertical_compensated_mps2'\] must have shape \(N,\) with N = 600"):
        plot_replay(r, tmp_path / "x.png")
    r = synthetic_result()
    r["alignment"]["misalignment_rad"] = r["alignment"]["misalignment_rad"][:, :2]
    with pytest.raises(ValueError, match=r"must have shape \(N, 3\)"):
        plot_replay(r, tmp_path / "x.png")
    r = synthetic_result()
    r["d_terms_mps2"] = r["d_terms_mps2"][:, :2]
    with pytest.raises(ValueError, match=r"result\['d_terms_mps2'\] must have shape \(N, 3\)"):
        plot_replay(r, tmp_path / "x.png")
