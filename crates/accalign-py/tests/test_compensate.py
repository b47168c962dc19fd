"""The streaming compensator (core ``compensate``): spec cases, per-sample versus vectorised,
DCM versus quaternion, closed-form identities at random attitudes, input checks."""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest

import accalign
from conftest import assert_close, case_inputs, d_case, neu_to_ned


def rot_rpy(roll, pitch, yaw):
    """C_b^n of the aerospace 3-2-1 sequence, Rz(ψ) Ry(θ) Rx(φ), vectorised."""
    roll, pitch, yaw = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (roll, pitch, yaw)))
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    m = np.empty(roll.shape + (3, 3))
    m[..., 0, 0] = cy * cp
    m[..., 0, 1] = cy * sp * sr - sy * cr
    m[..., 0, 2] = cy * sp * cr + sy * sr
    m[..., 1, 0] = sy * cp
    m[..., 1, 1] = sy * sp * sr + cy * cr
    m[..., 1, 2] = sy * sp * cr - cy * sr
    m[..., 2, 0] = -sp
    m[..., 2, 1] = cp * sr
    m[..., 2, 2] = cp * cr
    return m


def dcm_to_quat_xyzw(m):
    """Hamilton q_nb (x, y, z, w) of C_b^n (for rotations away from 180°)."""
    w = 0.5 * np.sqrt(1.0 + m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2])
    x = (m[..., 2, 1] - m[..., 1, 2]) / (4 * w)
    y = (m[..., 0, 2] - m[..., 2, 0]) / (4 * w)
    z = (m[..., 1, 0] - m[..., 0, 1]) / (4 * w)
    return np.stack([x, y, z, w], axis=-1)


def test_compensation_returns_sensed_gravity_for_every_spec_case(vectors):
    for sfv in vectors["specific_force_vector"]:
        i = case_inputs(d_case(vectors, sfv["case"]))
        comp = accalign.Compensator(zeta=sfv["zeta_rad"], eta=sfv["eta_rad"], gravity_model="paper_eq9")
        state = accalign.NavState.from_paper(i["lat"], i["h"], i["V"], i["k"], i["hdot"], i["Vdot"], i["kdot"], i["hddot"])
        f_meas = neu_to_ned(sfv["f_mps2"])  # body axes = NED
        out = comp.compensate(np.eye(3), state, f_meas)
        assert set(out) == {k for k, _ in accalign.COMPENSATED_FIELDS}
        assert_close(f"{sfv['case']} γ", out["normal_gravity_mps2"], sfv["g_at_point_mps2"])
        assert_close(f"{sfv['case']} f_comp", out["f_comp_mps2"], neu_to_ned(sfv["compensated_f_minus_D"]))
        assert_close(f"{sfv['case']} expected", comp.expected_reading(np.eye(3), state), f_meas)
        assert_close(f"{sfv['case']} θ", out["theta_rad"], sfv["theta_f_vs_ellipsoid_normal_rad"], 1e-10)
        e = d_case(vectors, sfv["case"])["expected"]
        assert_close("D terms", [out["d1_mps2"], out["d2_mps2"], out["d_mps2"]], [e["D1_mps2"], e["D2_mps2"], e["D_mps2"]])
        assert isinstance(out["d_mps2"], float) and out["f_comp_mps2"].shape == (3,)


def _random_case(n, seed=1):
    rng = np.random.default_rng(seed)
    c_bn = rot_rpy(rng.uniform(-1.5, 1.5, n), rng.uniform(-1.4, 1.4, n), rng.uniform(-3.1, 3.1, n))
    state = accalign.NavState(
        lat=rng.uniform(-1.4, 1.4, n), h=rng.uniform(0, 10000, n),
        v_ned=rng.uniform(-250, 250, (n, 3)) * [1, 1, 0.05], a_ned=rng.uniform(-3, 3, (n, 3)),
    )
    return c_bn, state, rng


def test_perfect_triad_compensates_to_gravity_at_random_attitudes():
    c_bn, state, _ = _random_case(500)
    comp = accalign.Compensator()
    f = comp.expected_reading(c_bn, state)
    assert f.shape == (500, 3)
    out = comp.compensate(c_bn, state, f)
    c_nb = np.swapaxes(c_bn, -1, -2)
    want = np.einsum("nij,nj->ni", c_nb, -out["gravity_ned_mps2"])
    assert np.max(np.abs(out["f_comp_mps2"] - want)) < 1e-12
    # a_rel^b = C_n^b (D^n − 2 Ω_ie^n × v^n)
    lat = np.asarray(state.lat)
    omega = 7.292115e-5 * np.stack([np.cos(lat), np.zeros_like(lat), -np.sin(lat)], axis=-1)
    coriolis = np.cross(2 * omega, state.v_ned)
    a_rel = np.einsum("nij,nj->ni", c_nb, out["d_ned_mps2"] - coriolis)
    assert np.max(np.abs(out["motion_accel_mps2"] - a_rel)) < 1e-12
    assert_close("θ_comp = 0", out["theta_comp_rad"], 0.0, 1e-12)


def test_per_sample_path_equals_vectorised_path():
    c_bn, state, rng = _random_case(20, seed=5)
    comp = accalign.Compensator(zeta=2e-5, eta=-1e-5, d_model="paper_spherical")
    f = comp.expected_reading(c_bn, state) + rng.normal(0, 0.01, (20, 3))
    many = comp.compensate(c_bn, state, f)
    for i in range(20):
        s = accalign.NavState(lat=state.lat[i], h=state.h[i], v_ned=state.v_ned[i], a_ned=state.a_ned[i])
        one = comp.compensate(c_bn[i], s, f[i])
        for key, value in one.items():
            assert np.array_equal(np.asarray(value), many[key][i]), key


def test_quaternions_equal_matrices_and_scalar_first():
    _, state, rng = _random_case(50, seed=9)
    # well away from 180° rotations, where this quaternion formula loses accuracy
    c_bn = rot_rpy(rng.uniform(-0.5, 0.5, 50), rng.uniform(-0.5, 0.5, 50), rng.uniform(-2.0, 2.0, 50))
    comp = accalign.Compensator()
    f = rng.normal(0, 10, (50, 3))
    q = dcm_to_quat_xyzw(c_bn)
    a = comp.compensate(c_bn, state, f)
    b = comp.compensate(q, state, f)
    c = comp.compensate(q[:, [3, 0, 1, 2]], state, f, scalar_first=True)
    for key in a:
        assert np.allclose(a[key], b[key], rtol=0, atol=1e-11), key
        assert np.array_equal(b[key], c[key]), key
    one = comp.compensate(q[0].tolist(), {"lat": state.lat[0], "h": state.h[0], "v_ned": state.v_ned[0], "a_ned": state.a_ned[0]}, f[0])
    assert np.allclose(one["f_comp_mps2"], a["f_comp_mps2"][0], atol=1e-11)


def test_state_broadcasts_against_many_attitudes():
    comp = accalign.Compensator()
    yaw = np.linspace(0, 2 * np.pi, 8)
    c_bn = rot_rpy(0.0, 0.0, yaw)
    state = accalign.NavState.from_paper(math.radians(45), 0.0, 78.0, math.pi / 2)
    f = comp.expected_reading(c_bn, state)
    out = comp.compensate(c_bn, state, f)
    assert out["d_mps2"].shape == (8,)
    assert_close("D = −899.612 mGal", out["d_mps2"] * 1e5, -899.61199893, 1e-6)
    assert_close("level: f_comp = (0, 0, −γ)", out["f_comp_mps2"][:, 2], -out["normal_gravity_mps2"], 1e-12)


def test_attitude_and_state_checks():
    comp = accalign.Compensator()
    state = accalign.NavState(lat=0.5, h=0.0)
    f = [0.0, 0.0, -9.8]
    with pytest.raises(ValueError, match="c_bn must be a rotation matrix C_b\\^n"):
        comp.compensate(2 * np.eye(3), state, f)
    with pytest.raises(ValueError, match=r"sample 1: c_bn must be a rotation matrix"):
        comp.compensate(np.stack([np.eye(3), np.diag([1.0, 1.0, -1.0])]), state, f)
    with pytest.raises(ValueError, match="c_bn must be a unit quaternion"):
        comp.compensate([0.0, 0.0, 0.0, 2.0], state, f)
    with pytest.raises(ValueError, match=r"c_bn must be a rotation matrix C_b\^n of shape \(3, 3\) or \(N, 3, 3\), or a unit quaternion"):
        comp.compensate(np.eye(2), state, f)
    with pytest.raises(ValueError, match=r"state.v_ned must have shape \(3,\)"):
        comp.compensate(np.eye(3), accalign.NavState(lat=0.5, v_ned=[1.0, 2.0]), f)
    with pytest.raises(ValueError, match=r"state.lat must be finite"):
        comp.compensate(np.eye(3), accalign.NavState(lat=math.nan), f)
    with pytest.raises(ValueError, match=r"f must be finite, got f\[2\]"):
        comp.compensate(np.eye(3), state, [0.0, 0.0, math.inf])
    with pytest.raises(TypeError, match="state must be an accalign.NavState or a mapping"):
        comp.compensate(np.eye(3), (0.5, 0.0), f)
    with pytest.raises(ValueError, match="state is missing"):
        comp.compensate(np.eye(3), {"lat": 0.5}, f)
    with pytest.raises(ValueError, match="d_model must be one of"):
        accalign.Compensator(d_model="flat")
    with pytest.raises(TypeError, match="zeta must be a real number"):
        accalign.Compensator(zeta="0.1")


def test_properties_and_repr():
    c = accalign.Compensator(ellipsoid="grs80", zeta=1e-5, gravity_model="paper_eq8", d_model="harlan")
    assert (c.ellipsoid, c.zeta, c.eta, c.gravity_model, c.d_model) == ("GRS80", 1e-5, 0.0, "paper_eq8", "harlan")
    assert "Compensator(ellipsoid='GRS80'" in repr(c)


def test_long_vectorised_calls_run_in_threads():
    # The native loop releases the GIL: several threads may compensate at once.
    c_bn, state, rng = _random_case(20000, seed=3)
    comp = accalign.Compensator()
    f = rng.normal(0, 10, (20000, 3))
    results = []
    threads = [threading.Thread(target=lambda: results.append(comp.compensate(c_bn, state, f)["d_mps2"])) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 4 and all(np.array_equal(r, results[0]) for r in results)


def test_native_loop_releases_the_gil():
    # While one thread runs a long native loop, the main thread keeps running Python code: the
    # longest pause it sees is far shorter than the call (holding the GIL, it would see none).
    from accalign import _accalign

    n = 3_000_000
    columns = [np.broadcast_to(np.array([[0.7]]), (n, 1)), np.broadcast_to(np.array([[100.0]]), (n, 1))]
    timing = {}

    def work():
        t0 = time.perf_counter()
        _accalign.normal_gravity(columns, "closed_form", "WGS84")
        timing["duration"] = time.perf_counter() - t0

    worker = threading.Thread(target=work)
    last, longest = time.perf_counter(), 0.0
    worker.start()
    while worker.is_alive():
        now = time.perf_counter()
        longest, last = max(longest, now - last), now
    worker.join()
    assert timing["duration"] > 0.05, timing
    assert longest < 0.5 * timing["duration"], (longest, timing)
