"""Two-position calibration (core ``calibration``) against ``two_position_calibration``."""

from __future__ import annotations

import numpy as np
import pytest

import accalign
from conftest import assert_close


def test_entry0_bias_and_scale_factor(vectors):
    e = vectors["two_position_calibration"][0]
    i, x = e["inputs"], e["expected"]
    m = accalign.two_position(i["x1_mps2"], i["x2_mps2"], i["g_mps2"])
    assert_close("a0", m.a0, x["a0_mps2"])
    assert_close("a1", m.a1, x["a1"])
    assert isinstance(m.a0, float)


def test_entry2_sigma(vectors):
    e = vectors["two_position_calibration"][2]
    g = 9.80665
    s = accalign.two_position_sigma(5e-7 * g, g)
    assert_close("σ_a0 [g]", s.a0 / g, e["sigma_a0_g"])
    assert_close("σ_a1", s.a1, e["sigma_a1"])


def test_vectorised_round_trip():
    g = accalign.normal_gravity(np.radians([0.0, 30.0, 60.0]), 0.0)
    a0, a1 = np.array([1e-3, -2e-3, 5e-4]), np.array([1.0001, 0.9998, 1.0])
    m = accalign.two_position(a0 + a1 * g, a0 - a1 * g, g)
    assert m.a0.shape == (3,)
    assert_close("a0", m.a0, a0, 1e-13)
    assert_close("a1", m.a1, a1, 1e-14)


def test_errors_name_the_input_and_sample():
    with pytest.raises(ValueError, match="readings are equal"):
        accalign.two_position(1.0, 1.0, 9.8)
    with pytest.raises(ValueError, match=r"sample 1: g_mps2 = 0 is invalid: it must be finite and > 0"):
        accalign.two_position([9.8, 9.8], [-9.8, -9.8], [9.8, 0.0])
    with pytest.raises(ValueError, match="sigma_x_mps2 = -1 is invalid"):
        accalign.two_position_sigma(-1.0, 9.8)
