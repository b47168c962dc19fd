"""accalign.d_terms on 1e6 samples against a vectorised NumPy implementation of the same
formulas (issue "Benchmarks", item 2). Run by bench/run.sh with the package installed into
.venv; standalone: ``.venv/bin/python bench/py_bench.py [--samples N] [--rounds R]``.

Both compute the exact motion term of theory §6.3–6.4 on WGS-84,
``D^n = dv^n/dt + (2 Ω_ie^n + ω_en^n) × v^n`` with ``M + h``, ``N + h`` from the radii of
curvature, and return ``(D1, D2, D) = (D_N, D_E, −D_D)``. The rounds alternate the two
(native, NumPy, native, …) so that a busy machine slows both alike; the ratio is taken within
each round and the median printed. The two results must agree to 1e-12 m/s².
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import accalign

# WGS-84 (NGA.STND.0036), as in accalign-core's earth.rs.
A_M = 6_378_137.0
FLATTENING = 1.0 / 298.257_223_563
OMEGA_RADPS = 7.292_115e-5
E2 = FLATTENING * (2.0 - FLATTENING)


def d_terms_numpy(lat, h, v_ned, a_ned):
    """(D1, D2, D) (m/s²), exact model, vectorised with NumPy."""
    s, c = np.sin(lat), np.cos(lat)
    w2 = 1.0 - E2 * s * s
    n = A_M / np.sqrt(w2)
    rm = n * (1.0 - E2) / w2 + h
    rn = n + h
    vn, ve, vd = v_ned[:, 0], v_ned[:, 1], v_ned[:, 2]
    # ω = 2 Ω_ie^n + ω_en^n
    wn = 2.0 * OMEGA_RADPS * c + ve / rn
    we = -vn / rm
    wd = -2.0 * OMEGA_RADPS * s - ve * np.tan(lat) / rn
    d_n = a_ned[:, 0] + (we * vd - wd * ve)
    d_e = a_ned[:, 1] + (wd * vn - wn * vd)
    d_d = a_ned[:, 2] + (wn * ve - we * vn)
    return d_n, d_e, -d_d


def flight(n: int, seed: int = 1):
    """n samples of a moving base: latitudes 0–80°, heights 0–10 km, speeds to 250 m/s."""
    rng = np.random.default_rng(seed)
    lat = np.radians(rng.uniform(-80.0, 80.0, n))
    h = rng.uniform(0.0, 10_000.0, n)
    v_ned = rng.normal(0.0, [120.0, 120.0, 5.0], (n, 3))
    a_ned = rng.normal(0.0, [1.0, 1.0, 0.5], (n, 3))
    return lat, h, np.ascontiguousarray(v_ned), np.ascontiguousarray(a_ned)


def timed(f):
    t0 = time.perf_counter()
    out = f()
    return time.perf_counter() - t0, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=1_000_000)
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    lat, h, v, a = flight(args.samples)

    def native():
        return accalign.d_terms(lat, h, v, a)

    def numpy_impl():
        return d_terms_numpy(lat, h, v, a)

    # The native function alone, on columns packed once (what accalign.d_terms adds around
    # it: argument checks, broadcasting to (N, w) columns, the DTerms of three columns).
    from accalign import _accalign as _native

    columns = [lat.reshape(-1, 1), h.reshape(-1, 1), v, a]

    def native_core():
        out = np.empty((3, len(lat)))
        _native.d_terms(columns, out, "exact", "WGS84")
        return out

    # The memory floor of any implementation, on one core: read the 64 bytes of input of
    # every sample once and write its 24 bytes of result into a fresh array.
    def memory_floor():
        out = np.empty((3, n))
        out.fill(0.0)
        return lat.sum() + h.sum() + v.sum() + a.sum(), out

    n = args.samples
    native()  # warm up (page in, first-call costs)
    numpy_impl()
    t_native, t_numpy, t_core, t_floor, ratios = [], [], [], [], []
    for _ in range(args.rounds):
        tn, d_native = timed(native)
        tp, d_np = timed(numpy_impl)
        tc, _ = timed(native_core)
        tf, _ = timed(memory_floor)
        t_native.append(tn)
        t_numpy.append(tp)
        t_core.append(tc)
        t_floor.append(tf)
        ratios.append(tp / tn)
    worst = max(
        float(np.max(np.abs(np.asarray(x) - y)))
        for x, y in zip((d_native.D1, d_native.D2, d_native.D), d_np)
    )
    assert worst < 1e-12, f"native and NumPy differ by {worst:e} m/s²"
    tn, tp = statistics.median(t_native), statistics.median(t_numpy)
    print(
        f"RESULT py.d_terms samples={n} rounds={args.rounds} "
        f"native_s={tn:.4f} native_ns_per_sample={tn / n * 1e9:.1f} "
        f"numpy_s={tp:.4f} numpy_ns_per_sample={tp / n * 1e9:.1f} "
        f"speedup={statistics.median(ratios):.2f} max_abs_diff_mps2={worst:.1e}"
    )
    tc = statistics.median(t_core)
    print(
        f"RESULT py.d_terms_native_only native_s={tc:.4f} "
        f"ns_per_sample={tc / n * 1e9:.1f} wrapper_share={(tn - tc) / tn:.2f}"
    )
    tf = statistics.median(t_floor)
    print(
        f"RESULT py.d_terms_memory_floor floor_s={tf:.4f} "
        f"native_over_floor={tn / tf:.2f} numpy_over_floor={tp / tf:.2f}"
    )


if __name__ == "__main__":
    main()
