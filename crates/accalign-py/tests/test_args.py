"""Broadcasting, dtype and shape checks shared by every vectorised function (accalign._args)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import accalign

# (function, positional arguments of one valid sample, index of a vector argument or None)
CALLS = [
    (accalign.normal_gravity, (0.5, 100.0), None),
    (accalign.gravity_vector, (0.5, 100.0), None),
    (accalign.radii, (0.5,), None),
    (accalign.d_terms, (0.5, 100.0, [10.0, 20.0, -1.0], [0.1, 0.0, 0.0]), 2),
    (accalign.d_terms_paper, (0.5, 100.0, 78.0, 1.0), None),
    (accalign.eotvos, (0.5, 100.0, [10.0, 20.0, 0.0]), 2),
    (accalign.specific_force, (0.5, 100.0, [10.0, 20.0, 0.0]), 2),
    (accalign.paper_to_ned, (78.0, 1.0), None),
    (accalign.ned_to_paper, ([10.0, 20.0, 0.0],), 0),
    (accalign.sensitivities, (0.5, 100.0, 78.0, 1.0), None),
    (accalign.sigma_triad, (1e-4, 5e-5, 1e-4, [1.0, 1.0, 1.0]), 3),
    (accalign.orientation_function, ([1.0, 1.0, 0.0],), 0),
    (accalign.theta, ([0.1, 0.0, -9.8], [0.0, 0.0, 9.8]), 0),
    (accalign.tilt, ([0.1, 0.0, -9.8],), 0),
    (accalign.gamma, (1e-3, [0.1, 0.0, -9.8]), 1),
    (accalign.gamma_great_circle, (1e-3, 78.0, 1.0), None),
    (accalign.gamma_second_order, (1e-3, 9.8), None),
    (accalign.max_tilt, (1e-5, 0.01), None),
    (accalign.two_position, (9.81, -9.8, 9.8), None),
    (accalign.two_position_sigma, (1e-5, 9.8), None),
]
IDS = [c[0].__name__ for c in CALLS]

BAD_DTYPES = [
    ("complex", 1 + 2j),
    ("str", "0.5"),
    ("object", object()),
    ("None", None),
    ("bool", True),
    ("bool array", np.array([True, False])),
    ("datetime", np.datetime64("2024-01-01")),
]


@pytest.mark.parametrize("fn,args,_", CALLS, ids=IDS)
@pytest.mark.parametrize("label,bad", BAD_DTYPES, ids=[b[0] for b in BAD_DTYPES])
def test_wrong_dtype_is_a_type_error_naming_the_argument(fn, args, _, label, bad):
    args = list(args)
    args[0] = bad
    with pytest.raises(TypeError, match=r"must be a real number or an array of real numbers"):
        fn(*args)


@pytest.mark.parametrize("fn,args,vec", CALLS, ids=IDS)
def test_non_finite_is_a_value_error_naming_the_argument(fn, args, vec):
    args = list(args)
    i = 0 if vec is None else vec
    args[i] = math.nan if vec is None else [1.0, math.inf, 0.0]
    with pytest.raises(ValueError, match=r"must be finite"):
        fn(*args)


@pytest.mark.parametrize("fn,args,vec", [c for c in CALLS if c[2] is not None], ids=[c[0].__name__ for c in CALLS if c[2] is not None])
def test_wrong_vector_shape_is_a_value_error(fn, args, vec):
    args = list(args)
    args[vec] = [1.0, 2.0]
    with pytest.raises(ValueError, match=r"must have shape \(3,\) or \(N, 3\), got shape \(2,\)"):
        fn(*args)
    args[vec] = 1.0
    with pytest.raises(ValueError, match=r"got shape \(\)"):
        fn(*args)


def _outputs(result):
    if isinstance(result, dict):
        return list(result.values())
    if isinstance(result, tuple):
        return list(result)
    return [result]


@pytest.mark.parametrize("fn,args,vec", CALLS, ids=IDS)
def test_single_samples_give_scalars_and_arrays_broadcast(fn, args, vec):
    one = _outputs(fn(*args))
    for a in one:
        if np.ndim(a) == 0:
            assert isinstance(a, float)
    # Stack the first argument 4 times: every output gains a leading axis of 4 equal entries.
    args4 = list(args)
    args4[0] = np.stack([np.asarray(args[0], dtype=float)] * 4)
    many = _outputs(fn(*args4))
    assert len(many) == len(one)
    for a, b in zip(one, many):
        b = np.asarray(b)
        assert b.shape[0] == 4 and b.shape[1:] == np.shape(a)
        assert np.array_equal(b, np.broadcast_to(a, b.shape), equal_nan=True)


def test_outer_broadcasting_and_integer_and_float32_inputs():
    lat = np.radians([0.0, 30.0, 60.0])[:, None]  # (3, 1)
    h = np.array([0, 1000, 5000])  # (3,), integer dtype
    g = accalign.normal_gravity(lat, h)
    assert g.shape == (3, 3)
    for i in range(3):
        for j in range(3):
            assert g[i, j] == accalign.normal_gravity(float(lat[i, 0]), float(h[j]))
    g32 = accalign.normal_gravity(lat.astype(np.float32), h)
    assert g32.dtype == np.float64
    assert accalign.normal_gravity(0, 0) == accalign.normal_gravity(0.0, 0.0)
    v = np.zeros((2, 4, 3))
    d = accalign.d_terms(0.5, 0.0, v)
    assert d.D.shape == (2, 4)


def test_strided_and_fortran_order_inputs():
    rng = np.random.default_rng(0)
    v = rng.normal(0, 100, (10, 3))
    want = accalign.d_terms(0.5, 0.0, v)
    fortran = accalign.d_terms(0.5, 0.0, np.asfortranarray(v))
    assert np.array_equal(fortran.D, want.D)
    wide = np.zeros((10, 6))
    wide[:, ::2] = v
    strided = accalign.d_terms(0.5, 0.0, wide[:, ::2])
    assert np.array_equal(strided.D2, want.D2)
    every_other = accalign.d_terms(0.5, 0.0, v[::2])
    assert np.array_equal(every_other.D1, want.D1[::2])


def test_incompatible_shapes_name_every_argument():
    with pytest.raises(ValueError, match=r"arguments cannot be broadcast together: lat \(3,\), h \(4,\)"):
        accalign.normal_gravity(np.zeros(3), np.zeros(4))
    # vectors are named by their sample shape (the trailing 3 is the vector itself)
    with pytest.raises(ValueError, match=r"lat \(2,\), h \(\), v_ned \(3,\), a_ned \(\)"):
        accalign.d_terms(np.zeros(2), 0.0, np.zeros((3, 3)))


def test_empty_inputs_give_empty_outputs():
    assert accalign.normal_gravity(np.zeros(0)).shape == (0,)
    assert accalign.gravity_vector(np.zeros((0, 2))).shape == (0, 2, 3)


def test_results_are_contiguous_float64():
    out = accalign.gravity_vector(np.zeros(5))
    assert out.flags.c_contiguous and out.dtype == np.float64
    d = accalign.d_terms(np.zeros(5), 0.0, np.ones((5, 3)))
    assert d.D.flags.c_contiguous


def test_ragged_input():
    with pytest.raises((ValueError, TypeError)):
        accalign.d_terms(0.5, 0.0, [[1.0, 2.0, 3.0], [1.0, 2.0]])
