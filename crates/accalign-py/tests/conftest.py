"""Shared fixtures: the spec's test vectors and the core's tolerances (theory §11)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

#: The core crate's copy of the spec's vectors (crates/accalign-core/tests/data/README.md).
VECTORS_PATH = Path(__file__).resolve().parents[2] / "accalign-core" / "tests" / "data" / "test_vectors.json"

#: Closed-form tolerance: 1e-12 absolute or 1e-12 relative.
CLOSED_FORM_TOL = 1e-12
#: Tolerance of the Monte-Carlo entries: ±0.5 %.
MC_TOL = 5e-3


def load_vectors() -> dict:
    with open(VECTORS_PATH, encoding="utf-8") as f:
        return json.load(f)


@pytest.fixture(scope="session")
def vectors() -> dict:
    return load_vectors()


def assert_close(what: str, got, want, tol: float = CLOSED_FORM_TOL) -> None:
    """|got − want| ≤ tol absolute or ≤ tol·|want|, elementwise, naming what was compared."""
    got = np.asarray(got, dtype=float)
    want = np.asarray(want, dtype=float)
    err = np.abs(got - want)
    ok = (err <= tol) | (err <= tol * np.abs(want))
    assert np.all(ok), f"{what}: got {got!r}, want {want!r} (diff {err!r}, tol {tol:e})"


def neu_to_ned(v) -> np.ndarray:
    """A NEU vector of the JSON (n, e, u) as NED (n, e, −u)."""
    n, e, u = (float(x) for x in v)
    return np.array([n, e, -u])


def case_inputs(case: dict) -> dict:
    """The paper parameters of a ``D_terms`` case as keyword arguments of d_terms_paper."""
    i = case["inputs"]
    return dict(
        lat=i["lat_rad"], h=i["h_m"], V=i["V_mps"], k=i["k_rad"], hdot=i["hdot_mps"],
        Vdot=i["Vdot_mps2"], kdot=i["kdot_radps"], hddot=i["hddot_mps2"],
    )


def d_case(vectors: dict, name: str) -> dict:
    for c in vectors["D_terms"]:
        if c["name"] == name:
            return c
    raise KeyError(name)


DEG = math.pi / 180.0
