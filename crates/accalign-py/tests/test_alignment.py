"""The alignment estimator (core ``alignment``) recovers known bias and misalignment from
synthetic readings within its own 3-sigma, flags what the motion cannot observe, and solves
with bounds."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import accalign
from test_compensate import rot_rpy

G_STATE = accalign.NavState(lat=math.radians(45.0), h=100.0)


def _readings(n, b, mu, sigma, attitudes, seed=7):
    rng = np.random.default_rng(seed)
    comp = accalign.Compensator()
    f_true = comp.expected_reading(attitudes, G_STATE)
    f_meas = f_true + np.cross(mu, f_true) + b + rng.normal(0.0, sigma, (n, 3))
    return comp, f_meas


def _swinging(n, seed=3):
    rng = np.random.default_rng(seed)
    return rot_rpy(rng.uniform(-0.3, 0.3, n), rng.uniform(-0.2, 0.2, n), rng.uniform(0, 2 * np.pi, n))


def test_recovers_bias_and_misalignment_within_three_sigma():
    n = 20000
    b, mu = np.array([0.02, -0.01, 0.005]), np.array([1e-3, -5e-4, 2e-3])
    c_bn = _swinging(n)
    comp, f_meas = _readings(n, b, mu, 0.01, c_bn)
    est = accalign.AlignmentEstimator()
    out = comp.compensate(c_bn, G_STATE, f_meas)
    assert est.push_compensated(f_meas, out) == n
    assert est.count == n == len(est)
    e = est.estimate()
    for key, sig, truth in (("bias_mps2", "bias_sigma_mps2", b), ("misalignment_rad", "misalignment_sigma_rad", mu)):
        err = np.abs(e[key] - truth)
        assert np.all(err < 3 * e[sig]), (key, err, e[sig])
        assert np.all(e[sig] < 1e-3)
    assert e["observable"] == {"bias": [True] * 3, "misalignment": [True] * 3}
    assert e["scale_factor_error"] is None and e["scale_factor_error_sigma"] is None
    assert np.all(np.abs(e["residual_rms_mps2"] - 0.01) < 5e-4)
    assert e["samples_used"] == n and e["active_bounds"] == []


def test_level_static_data_cannot_separate_yaw_or_horizontal_bias():
    n = 1000
    c_bn = np.broadcast_to(np.eye(3), (n, 3, 3))
    comp, f_meas = _readings(n, np.array([0.01, 0.0, 0.0]), np.zeros(3), 1e-3, c_bn)
    est = accalign.AlignmentEstimator()
    f_true = comp.expected_reading(c_bn, G_STATE)
    est.push(f_meas - f_true, f_true)
    e = est.estimate()
    assert e["observable"]["bias"] == [False, False, True]
    assert e["observable"]["misalignment"] == [False, False, False]
    assert math.isnan(e["misalignment_sigma_rad"][0]) and e["misalignment_rad"][2] == 0.0


def test_bounded_solve_and_scale_factors():
    n = 5000
    b, mu = np.array([0.02, -0.01, 0.005]), np.array([1e-3, -5e-4, 2e-3])
    c_bn = _swinging(n)
    comp, f_meas = _readings(n, b, mu, 0.01, c_bn)
    f_true = comp.expected_reading(c_bn, G_STATE)
    est = accalign.AlignmentEstimator()
    est.push(f_meas - f_true, f_true)
    free = est.estimate()
    wide = est.estimate(bounds={"max_bias_mps2": 1.0, "max_misalignment_rad": 0.1})
    assert np.allclose(wide["misalignment_rad"], free["misalignment_rad"], atol=1e-7)
    tight = est.estimate(bounds={"max_misalignment_rad": 1e-3, "max_bias_mps2": 1.0})
    # The replay summary's names (crates/accalign-cli/src/replay/summary.rs STATE_NAMES).
    assert "misalignment_z:upper" in tight["active_bounds"]
    assert all(
        re.fullmatch(r"(bias|misalignment|scale_factor)_[xyz]:(upper|lower)", a) for a in tight["active_bounds"]
    ), tight["active_bounds"]
    assert abs(tight["misalignment_rad"][2] - 1e-3) < 1e-8
    with pytest.raises(ValueError, match="max_bias_mps2 must be >= 0"):
        est.estimate(bounds={"max_bias_mps2": -1.0})
    with pytest.raises(ValueError, match=r"unknown keys \['max_bias'\]"):
        est.estimate(bounds={"max_bias": 1.0})
    with_scale = accalign.AlignmentEstimator(scale_factor=True)
    with_scale.push(f_meas - f_true, f_true)
    e = with_scale.estimate()
    assert e["scale_factor_error"].shape == (3,) and "scale_factor" in e["observable"]
    bounded = with_scale.estimate(bounds={"max_scale_factor_error": 1e-6, "max_bias_mps2": 1.0, "max_misalignment_rad": 0.1})
    assert any(a.startswith("scale_factor_") for a in bounded["active_bounds"]), bounded["active_bounds"]


def test_merge_reset_and_errors():
    n = 400
    c_bn = _swinging(2 * n)
    comp, f_meas = _readings(2 * n, np.array([0.01, 0.0, -0.02]), np.zeros(3), 1e-3, c_bn)
    f_true = comp.expected_reading(c_bn, G_STATE)
    whole, a, b = accalign.AlignmentEstimator(), accalign.AlignmentEstimator(), accalign.AlignmentEstimator()
    whole.push(f_meas - f_true, f_true)
    a.push(f_meas[:n] - f_true[:n], f_true[:n])
    b.push(f_meas[n:] - f_true[n:], f_true[n:])
    a.merge(b)
    assert a.count == whole.count
    assert np.allclose(a.estimate()["bias_mps2"], whole.estimate()["bias_mps2"], atol=1e-12)
    a.merge(a)  # merging with itself doubles the sums
    assert a.count == 4 * n
    a.reset()
    assert a.count == 0
    with pytest.raises(ValueError, match="needs at least one pushed sample"):
        a.estimate()
    with pytest.raises(ValueError, match="y must be finite"):
        a.push([math.nan, 0.0, 0.0], [0.0, 0.0, -9.8])
    with pytest.raises(ValueError, match=r"f_true must have shape \(3,\)"):
        a.push([0.0, 0.0, 0.0], [0.0, -9.8])
    with pytest.raises(TypeError, match="other must be an AlignmentEstimator"):
        a.merge(object())
    assert "AlignmentEstimator(bias=True, misalignment=True, scale_factor=False, count=0)" == repr(a)
