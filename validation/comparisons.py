"""accalign against independent implementations on the same inputs (docs/validation.md).

One function per comparison, each returning a :class:`Record`: what is compared, on which
inputs, the largest deviation found, its tolerance, the oracle and its version, and the
oracle's own error with the reason for it. The functions are pure and deterministic (the
Monte-Carlo is seeded) and the whole suite runs in a few seconds. ``validation/
test_validation.py`` asserts every figure against its tolerance; ``scripts/validate`` renders
the same records as ``docs/validation.md``.

The oracles share no code with accalign:

* normal gravity — ``boule`` (closed form of Li & Götze 2001 from a, f, GM, ω);
* radii of curvature — ``pymap3d.rcurve`` and meridian arc lengths of ``geographiclib``;
* geodetic ↔ ECEF — ``pymap3d.geodetic2ecef`` / ``ecef2geodetic`` (You 2000);
* the motion term D^n and the Eötvös correction — ECEF positions of an analytic trajectory from
  ``pymap3d.geodetic2ecef``, differentiated twice by 8th-order central differences
  (:func:`fd_motion_term`), and ``dgp-lib`` (Harlan 1968);
* the triad budget σ(γ) — a NumPy Monte-Carlo of the triad's instrument errors.

Units: SI and radians inside; figures in the unit each record names (1 mGal = 1e-5 m/s²).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from importlib import metadata
from typing import Callable, Sequence

import numpy as np

import accalign

MGAL = 1e-5
"""1 mGal in m/s²."""


# ---------------------------------------------------------------------------------------------
# The record of one comparison
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Record:
    """One comparison of docs/validation.md."""

    key: str
    """Identifier (the pytest id)."""
    title: str
    """Short name of the comparison (the table's first column)."""
    compared: str
    """What is compared with what."""
    inputs: str
    """The inputs (grid, trajectory, draws)."""
    figure: float
    """The largest deviation found (in :attr:`unit`)."""
    unit: str
    tolerance: float
    """The test fails when :attr:`figure` exceeds it (same unit)."""
    oracle: str
    """The independent implementation, with its version."""
    oracle_error: float
    """The oracle's own error on these inputs (same unit), estimated as :attr:`oracle_error_why`
    says."""
    oracle_error_why: str
    oracle_error_brief: str
    """A few words of :attr:`oracle_error_why` for the table."""
    method: str
    """How the comparison is made (a paragraph of the page)."""
    informational: bool = False
    """A model that is not exact (the paper's forms): its expected deviation is its tolerance."""
    notes: tuple = ()
    """Further figures worth printing, as sentences."""

    @property
    def passed(self) -> bool:
        return bool(self.figure <= self.tolerance)


def version(package: str) -> str:
    """Installed version of a distribution."""
    return metadata.version(package)


def _oracle(package: str, what: str = "") -> str:
    return f"{package} {version(package)}" + (f" ({what})" if what else "")


# ---------------------------------------------------------------------------------------------
# Reference ellipsoid of the oracles (pymap3d's and boule's constants, not accalign's)
# ---------------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=None)
def _pymap3d_ellipsoid(name: str):
    import pymap3d

    return pymap3d.Ellipsoid.from_name(name.lower())


def _boule_ellipsoid(name: str):
    import boule

    return {"WGS84": boule.WGS84, "GRS80": boule.GRS80}[name]


# ---------------------------------------------------------------------------------------------
# Normal gravity against boule
# ---------------------------------------------------------------------------------------------

GRAVITY_LAT_DEG = np.arange(-90.0, 90.0 + 1e-9, 1.0)
GRAVITY_H_M = np.arange(0.0, 10_000.0 + 1e-9, 500.0)
GRAVITY_TOL_MGAL = 1e-5


def gravity_deviation_mgal(ellipsoid: str = "WGS84", model: str = "closed_form") -> float:
    """max |γ_accalign − γ_boule| (mGal) over :data:`GRAVITY_LAT_DEG` × :data:`GRAVITY_H_M`."""
    lat, h = np.meshgrid(GRAVITY_LAT_DEG, GRAVITY_H_M, indexing="ij")
    oracle = _boule_ellipsoid(ellipsoid).normal_gravity((None, lat, h))  # mGal
    ours = accalign.normal_gravity(np.radians(lat), h, model=model, ellipsoid=ellipsoid) / MGAL
    return float(np.max(np.abs(ours - oracle)))


def _series(x2: float, coefficients: np.ndarray) -> float:
    return float(np.sum(coefficients * (-x2) ** np.arange(coefficients.size)))


def boule_rounding_mgal(ellipsoid: str) -> float:
    """Estimate of boule's own error on the grid (mGal): the jitter of its γ (largest residual
    of a straight line through 7 values 1 mm apart in height, at every grid point) plus the
    cancellation of the printed forms of q0 and q' it uses (HWM 2-58, 2-113, differences of
    numbers ≈ 37 that leave ≈ 7e-5), against their alternating series, propagated through
    the ω² term ≈ 0.034 m/s² of γ."""
    b = _boule_ellipsoid(ellipsoid)
    lat, h = np.meshgrid(GRAVITY_LAT_DEG, GRAVITY_H_M, indexing="ij")
    k = np.arange(-3, 4) * 1e-3
    g = np.stack([b.normal_gravity((None, lat, h + dh + 3e-3)) for dh in k], axis=-1)
    design = np.stack([np.ones_like(k), k], axis=-1)
    fit = np.linalg.lstsq(design, g.reshape(-1, k.size).T, rcond=None)[0]
    jitter = float(np.max(np.abs(g.reshape(-1, k.size) - (design @ fit).T)))
    big_e, c, a, w = b.linear_eccentricity, b.semiminor_axis, b.semimajor_axis, b.angular_velocity
    n = np.arange(1, 20)
    x2 = (big_e / c) ** 2
    q0_series = 0.5 * (big_e / c) ** 3 * _series(x2, 4 * n / ((2 * n + 1) * (2 * n + 3)))
    qp_series = 6 * x2 * _series(x2, 1 / ((2 * n + 1) * (2 * n + 3)))
    q0_printed = 0.5 * ((1 + 3 * (c / big_e) ** 2) * np.arctan2(big_e, c) - 3 * c / big_e)
    qp_printed = 3 * (1 + (c / big_e) ** 2) * (1 - c / big_e * np.arctan2(big_e, c)) - 1
    omega_term = a**2 * big_e * qp_series * w**2 / (3 * (c**2 + big_e**2) * q0_series)
    cancel = omega_term * abs(qp_printed / qp_series - q0_printed / q0_series) / MGAL
    return jitter + cancel


def normal_gravity_boule(ellipsoid: str = "WGS84") -> Record:
    """``accalign.normal_gravity`` (closed form) against ``boule``'s normal gravity."""
    fig = gravity_deviation_mgal(ellipsoid)
    eq8 = gravity_deviation_mgal(ellipsoid, "paper_eq8")
    eq9 = gravity_deviation_mgal(ellipsoid, "paper_eq9")
    own = boule_rounding_mgal(ellipsoid)
    return Record(
        key=f"normal_gravity_{ellipsoid.lower()}",
        title=f"Normal gravity γ(φ, h), {ellipsoid}",
        compared=f"`accalign.normal_gravity(lat, h, ellipsoid='{ellipsoid}')` (closed form) vs "
        f"`boule.{ellipsoid}.normal_gravity((None, lat, h))`",
        inputs=f"φ = −90°…90° every 1°, h = 0…10 km every 500 m "
        f"({GRAVITY_LAT_DEG.size * GRAVITY_H_M.size} points)",
        figure=fig,
        unit="mGal",
        tolerance=GRAVITY_TOL_MGAL,
        oracle=_oracle("boule", "Li & Götze 2001 closed form"),
        oracle_error=own,
        oracle_error_brief="boule's rounding: its printed q0, q′ cancel; jitter",
        oracle_error_why="rounding: the jitter of boule's γ between points 1 mm apart plus the "
        "cancellation in its printed q0, q' (HWM 2-58, 2-113) against their series",
        method="boule evaluates the exact normal gravity of the level ellipsoid from its four "
        "defining constants (a, f, GM, ω) in ellipsoidal-harmonic coordinates (Li & Götze 2001); "
        "accalign evaluates the same closed form from its own code and constants (it also "
        "stores TR8350.2's rounded γ_e and k for Somigliana). boule returns mGal. The "
        "tolerance (1e-5 mGal = 1e-10 m/s²) is far above rounding and far below any model "
        "error: the paper's eq. (9), Somigliana plus the linear height term, is off by "
        f"{eq9:.2f} mGal on this grid (at 10 km) and eq. (8) by {eq8:.2f} mGal, so either in "
        "place of the closed form fails the test.",
    )


# ---------------------------------------------------------------------------------------------
# Radii of curvature against pymap3d and geographiclib
# ---------------------------------------------------------------------------------------------

RADII_LAT_DEG = np.arange(-90.0, 90.0 + 1e-9, 0.5)
RADII_TOL_M = 1e-6
MERIDIAN_LAT_DEG = np.arange(-89.0, 89.0 + 1e-9, 1.0)
MERIDIAN_STEP_RAD = 1e-3
MERIDIAN_TOL_M = 2e-5


def radii_deviation_m(radii: Callable = accalign.radii) -> float:
    """max over φ of |ΔM|, |ΔN| (m) between ``radii(lat)`` and ``pymap3d.rcurve``."""
    import pymap3d.rcurve as rcurve

    lat = np.radians(RADII_LAT_DEG)
    ell = _pymap3d_ellipsoid("WGS84")
    m, n = radii(lat)
    dm = np.abs(m - rcurve.meridian(lat, ell, deg=False))
    dn = np.abs(n - rcurve.transverse(lat, ell, deg=False))
    return float(max(dm.max(), dn.max()))


def radii_pymap3d() -> Record:
    """``accalign.radii`` against ``pymap3d.rcurve.meridian`` / ``transverse``."""
    fig = radii_deviation_m()
    ulp = float(np.spacing(6.4e6))
    return Record(
        key="radii_pymap3d",
        title="Radii of curvature M, N",
        compared="`accalign.radii(lat)` vs `pymap3d.rcurve.meridian` (M) and "
        "`pymap3d.rcurve.transverse` (N)",
        inputs=f"φ = −90°…90° every 0.5° ({RADII_LAT_DEG.size} latitudes), WGS84",
        figure=fig,
        unit="m",
        tolerance=RADII_TOL_M,
        oracle=_oracle("pymap3d", "rcurve"),
        oracle_error=4 * ulp,
        oracle_error_brief="rounding, a few ulp",
        oracle_error_why="rounding of the closed forms M = a(1−e²)/W³, N = a/W (W² = 1 − e² "
        "sin²φ, pymap3d's e² from its own a, b): a few ulp of 6.4e6 m",
        method="pymap3d computes M and N from its own ellipsoid (a, b → e) and formulas; "
        "accalign from its constants (a, f → e² = f(2 − f)). The tolerance, 1 µm, is hundreds of "
        "times the rounding; a spherical Earth (M = N = a) or e² replaced by f is off by "
        "kilometres.",
    )


def _meridian_arc_m(lat_deg: np.ndarray) -> np.ndarray:
    """Signed meridian arc length from the equator (m) by geographiclib's geodesic inverse."""
    from geographiclib.geodesic import Geodesic

    g = Geodesic.WGS84
    return np.array(
        [np.sign(p) * g.Inverse(0.0, 0.0, abs(p), 0.0, Geodesic.DISTANCE)["s12"] for p in lat_deg]
    )


def _meridian_radius_geodesic(lat_deg: np.ndarray, step_rad: float) -> np.ndarray:
    """M = ds/dφ (m/rad) by the 4th-order central difference of geographiclib's arc lengths."""
    d = np.degrees(step_rad)
    s = {k: _meridian_arc_m(lat_deg + k * d) for k in (-2, -1, 1, 2)}
    return (-s[2] + 8 * s[1] - 8 * s[-1] + s[-2]) / (12 * step_rad)


def meridian_radius_geographiclib() -> Record:
    """``accalign.radii(lat).M`` against the derivative of geographiclib's meridian arcs."""
    lat = MERIDIAN_LAT_DEG
    oracle = _meridian_radius_geodesic(lat, MERIDIAN_STEP_RAD)
    other = _meridian_radius_geodesic(lat, 3 * MERIDIAN_STEP_RAD)
    fig = float(np.max(np.abs(accalign.radii(np.radians(lat)).M - oracle)))
    own = float(np.max(np.abs(oracle - other)))
    return Record(
        key="meridian_radius_geographiclib",
        title="Meridian radius M from geodesic arcs",
        compared="`accalign.radii(lat).M` vs ds/dφ of `geographiclib.geodesic.Geodesic.WGS84"
        ".Inverse` meridian arcs (4th-order central difference, δ = 1e-3 rad)",
        inputs=f"φ = −89°…89° every 1° ({lat.size} latitudes), WGS84",
        figure=fig,
        unit="m",
        tolerance=MERIDIAN_TOL_M,
        oracle=_oracle("geographiclib", "geodesic inverse"),
        oracle_error=own,
        oracle_error_brief="stencil: s12 rounding / δ and δ⁴ truncation",
        oracle_error_why="change of the differentiated arc between δ = 1e-3 and 3e-3 rad: "
        "geographiclib's nanometre rounding of s12 divided by δ, and the δ⁴ truncation",
        method="geographiclib solves the inverse geodesic problem between (0°, 0°) and (φ, 0°) "
        "(Karney 2013), i.e. the meridian arc s(φ); M is its derivative ds/dφ, taken by the "
        "4th-order stencil (−s(φ+2δ) + 8s(φ+δ) − 8s(φ−δ) + s(φ−2δ))/(12δ). This checks M "
        "against a definition (arc length), not against its closed form. The tolerance (20 µm, "
        "3e-12 relative) sits above the stencil's error and far below any formula error.",
    )


# ---------------------------------------------------------------------------------------------
# Geodetic ↔ ECEF against pymap3d
# ---------------------------------------------------------------------------------------------

ECEF_LAT_DEG = np.arange(-90.0, 90.0 + 1e-9, 2.5)
ECEF_LON_DEG = np.arange(-180.0, 180.0 + 1e-9, 5.0)
ECEF_H_FORWARD_M = np.array([-1.0e4, 0.0, 8.0e3, 1.0e5, 1.0e6, 3.6e7])
ECEF_H_INVERSE_M = np.array([-1.0e4, 0.0, 8.0e3, 1.0e5])
ECEF_FORWARD_TOL_M = 1e-6
ECEF_INVERSE_TOL_M = 1e-5


def _ecef_grid(heights: np.ndarray):
    lat, lon, h = np.meshgrid(
        np.radians(ECEF_LAT_DEG), np.radians(ECEF_LON_DEG), heights, indexing="ij"
    )
    return lat, lon, h


def _pymap3d_ecef(lat, lon, h) -> np.ndarray:
    import pymap3d

    x, y, z = pymap3d.geodetic2ecef(lat, lon, h, ell=_pymap3d_ellipsoid("WGS84"), deg=False)
    return np.stack([x, y, z], axis=-1)


def ecef_forward_pymap3d() -> Record:
    """``accalign.geodetic_to_ecef`` against ``pymap3d.geodetic2ecef``."""
    lat, lon, h = _ecef_grid(ECEF_H_FORWARD_M)
    ours = accalign.geodetic_to_ecef(lat, lon, h)
    fig = float(np.max(np.abs(ours - _pymap3d_ecef(lat, lon, h))))
    ulp = float(np.spacing(np.max(np.abs(ours))))
    return Record(
        key="geodetic_to_ecef_pymap3d",
        title="Geodetic → ECEF",
        compared="`accalign.geodetic_to_ecef(lat, lon, h)` vs `pymap3d.geodetic2ecef`",
        inputs=f"φ = −90°…90° every 2.5°, λ = −180°…180° every 5°, h ∈ "
        f"{{−10 km, 0, 8 km, 100 km, 1000 km, 36 000 km}} ({lat.size} points), WGS84",
        figure=fig,
        unit="m",
        tolerance=ECEF_FORWARD_TOL_M,
        oracle=_oracle("pymap3d", "geodetic2ecef"),
        oracle_error=2 * ulp,
        oracle_error_brief="rounding, ≈ 1 ulp of |r|",
        oracle_error_why="rounding of ((N+h)cosφ cosλ, (N+h)cosφ sinλ, (N(1−e²)+h) sinφ): "
        "about an ulp of |r| ≤ 4.2e7 m",
        method="Both evaluate the closed form, each from its own constants (pymap3d: a, b; "
        "accalign: a, f). The deviation is a few ulp of the largest coordinate; the "
        "tolerance is 1 µm.",
    )


def ecef_inverse_deviation_m(to_geodetic: Callable = accalign.ecef_to_geodetic) -> tuple:
    """``(max deviation from pymap3d, max deviation from the generating coordinates)`` (m) of
    ``to_geodetic`` on ECEF positions made by pymap3d from :func:`_ecef_grid`: the larger of
    |Δφ|(M+h), |Δλ|(N+h)cos φ and |Δh|."""
    import pymap3d

    lat, lon, h = _ecef_grid(ECEF_H_INVERSE_M)
    r = _pymap3d_ecef(lat, lon, h)
    ell = _pymap3d_ellipsoid("WGS84")
    plat, plon, ph = pymap3d.ecef2geodetic(r[..., 0], r[..., 1], r[..., 2], ell=ell, deg=False)
    ours = to_geodetic(r)
    m, n = _own_radii(lat)

    def dist(a_lat, a_lon, a_h, b_lat, b_lon, b_h):
        dlon = np.angle(np.exp(1j * (a_lon - b_lon)))
        return np.maximum.reduce([
            np.abs(a_lat - b_lat) * (m + h),
            np.abs(dlon) * (n + h) * np.cos(lat),
            np.abs(a_h - b_h),
        ]).max()

    return (
        float(dist(ours.lat, ours.lon, ours.h, plat, plon, ph)),
        float(dist(plat, plon, ph, lat, lon, h)),
        float(dist(ours.lat, ours.lon, ours.h, lat, lon, h)),
    )


def ecef_inverse_pymap3d() -> Record:
    """``accalign.ecef_to_geodetic`` against ``pymap3d.ecef2geodetic``."""
    fig, own, truth = ecef_inverse_deviation_m()
    lat, _, _ = _ecef_grid(ECEF_H_INVERSE_M)
    return Record(
        key="ecef_to_geodetic_pymap3d",
        title="ECEF → geodetic",
        compared="`accalign.ecef_to_geodetic(r)` vs `pymap3d.ecef2geodetic`, on positions from "
        "`pymap3d.geodetic2ecef`",
        inputs=f"φ = −90°…90° every 2.5°, λ = −180°…180° every 5°, h ∈ {{−10 km, 0, 8 km, "
        f"100 km}} ({lat.size} points), WGS84; deviation = max(|Δφ|(M+h), |Δλ|(N+h)cos φ, |Δh|)",
        figure=fig,
        unit="m",
        tolerance=ECEF_INVERSE_TOL_M,
        oracle=_oracle("pymap3d", "ecef2geodetic, You 2000"),
        oracle_error=own,
        oracle_error_brief="You (2000) one-step method, grows with h",
        oracle_error_why="pymap3d's result against the coordinates the positions were made "
        "from: its non-iterative method (one correction step) loses accuracy with height "
        "(2e-13 rad at 100 km, 1e-9 rad at 1000 km, hence the heights kept here)",
        method="The positions are pymap3d's own geodetic2ecef of a grid of known coordinates; "
        "accalign inverts them by Bowring's iteration (three steps; core "
        "`Ellipsoid::geodetic`), pymap3d by You's (2000) closed form. Longitude differences "
        "are wrapped and weighted by the parallel's radius, so the pole, where λ is "
        "undefined, counts as a point.",
        notes=(
            f"accalign against the generating coordinates: {truth:.2e} m (the round trip "
            "through pymap3d's forward transform).",
        ),
    )


# ---------------------------------------------------------------------------------------------
# Analytic trajectories (the common input of the D-term and Eötvös comparisons)
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Flight:
    """A smooth analytic flight: a circle of turn rate ``turn_radps`` and speed ``speed_mps``
    drifting at ``(drift_n, drift_e)`` m/s, mapped to geodetic coordinates by
    φ = φ0 + n(t)/a, λ = λ0 + e(t)/(a cos φ0); height h0 + climb·t + h_amp sin(2πt/h_period)."""

    name: str
    lat0_deg: float
    lon0_deg: float
    speed_mps: float = 200.0
    turn_radps: float = 0.02
    drift_n: float = 50.0
    drift_e: float = 30.0
    h0_m: float = 8000.0
    climb_mps: float = 5.0
    h_amp_m: float = 150.0
    h_period_s: float = 100.0
    duration_s: float = 600.0
    rate_hz: float = 1.0

    @property
    def t(self) -> np.ndarray:
        n = int(round(self.duration_s * self.rate_hz))
        return np.arange(n + 1) / self.rate_hz

    def geodetic(self, t: np.ndarray, order: int = 0):
        """``(φ, λ, h)`` (rad, rad, m) at ``t`` (s), or their ``order``-th time derivative."""
        a = 6378137.0
        w, r = self.turn_radps, self.speed_mps / self.turn_radps
        wt = w * t
        c0 = np.cos(np.radians(self.lat0_deg))
        wh = 2 * np.pi / self.h_period_s
        if order == 0:
            n = r * np.sin(wt) + self.drift_n * t
            e = r * (1 - np.cos(wt)) + self.drift_e * t
            h = self.h0_m + self.climb_mps * t + self.h_amp_m * np.sin(wh * t)
            return np.radians(self.lat0_deg) + n / a, np.radians(self.lon0_deg) + e / (a * c0), h
        if order == 1:
            n = r * w * np.cos(wt) + self.drift_n
            e = r * w * np.sin(wt) + self.drift_e
            h = self.climb_mps + self.h_amp_m * wh * np.cos(wh * t)
        elif order == 2:
            n = -r * w * w * np.sin(wt)
            e = r * w * w * np.cos(wt)
            h = -self.h_amp_m * wh * wh * np.sin(wh * t)
        else:
            raise ValueError(order)
        return n / a, e / (a * c0), h


#: The flights of the finite-difference oracle: 200 m/s at 8 km, turning at 0.02 rad/s (a 10 km
#: circle, 4 m/s² centripetal) while drifting, climbing 5 m/s with a ±150 m, 100 s undulation;
#: speeds 140–260 m/s, courses all round, vertical acceleration up to 0.59 m/s².
FD_FLIGHTS = (
    Flight("45°S", -45.0, 170.0),
    Flight("equator", 0.0, 10.0, drift_n=-40.0, drift_e=45.0),
    Flight("30°N", 30.0, -100.0),
    Flight("60°N", 60.0, 25.0, drift_n=30.0, drift_e=-50.0),
    Flight("85°N", 85.0, -60.0),
)

#: Smooth survey lines for dgp-lib (10 Hz, as its eotvos_correction assumes): 120 m/s on a
#: course of about 30° with a gentle S (2 km, 600 s), at 5 km climbing 0.5 m/s with a ±20 m,
#: 300 s undulation.
SURVEY_FLIGHTS = tuple(
    Flight(name, lat, lon, speed_mps=2000.0 * 2 * np.pi / 600.0, turn_radps=2 * np.pi / 600.0,
           drift_n=104.0, drift_e=60.0, h0_m=5000.0, climb_mps=0.5, h_amp_m=20.0,
           h_period_s=300.0, duration_s=1200.0, rate_hz=10.0)
    for name, lat, lon in (("survey 45°N", 45.0, 8.0), ("survey 30°S", -30.0, 140.0))
)


def _own_radii(lat: np.ndarray, ellipsoid: str = "WGS84"):
    """M, N (m) of pymap3d's ellipsoid constants, written here (not accalign's code)."""
    ell = _pymap3d_ellipsoid(ellipsoid)
    a = ell.semimajor_axis
    e2 = 1.0 - (ell.semiminor_axis / a) ** 2
    w2 = 1.0 - e2 * np.sin(lat) ** 2
    return a * (1.0 - e2) / w2**1.5, a / np.sqrt(w2)


def ned_state(flight: Flight, t: np.ndarray):
    """``(lat, h, v_ned, a_ned)`` of ``flight`` at ``t``: accalign's inputs, from the analytic
    rates with the radii of :func:`_own_radii` (validation code, not accalign's
    ``from_geodetic_rates``): v = ((M+h)φ̇, (N+h)cos φ λ̇, −ḣ) and its time derivative,
    a_N = (M+h)φ̈ + (M'φ̇ + ḣ)φ̇, a_E = (N+h)cos φ λ̈ + [(N'φ̇ + ḣ)cos φ − (N+h) sin φ φ̇] λ̇,
    a_D = −ḧ, with M' = 3M e² sin φ cos φ/W², N' = N e² sin φ cos φ/W²."""
    (lat, _, h), d1, d2 = (flight.geodetic(t, k) for k in (0, 1, 2))
    m, n = _own_radii(lat)
    ell = _pymap3d_ellipsoid("WGS84")
    e2 = 1.0 - (ell.semiminor_axis / ell.semimajor_axis) ** 2
    s, c = np.sin(lat), np.cos(lat)
    q = e2 * s * c / (1.0 - e2 * s * s)
    dm, dn = 3.0 * m * q, n * q
    v = np.stack([(m + h) * d1[0], (n + h) * c * d1[1], -d1[2]], axis=-1)
    a = np.stack(
        [
            (m + h) * d2[0] + (dm * d1[0] + d1[2]) * d1[0],
            (n + h) * c * d2[1] + ((dn * d1[0] + d1[2]) * c - (n + h) * s * d1[0]) * d1[1],
            -d2[2],
        ],
        axis=-1,
    )
    return lat, h, v, a


# ---------------------------------------------------------------------------------------------
# The finite-difference oracle of the motion term, in ECEF
# ---------------------------------------------------------------------------------------------

#: 8th-order central-difference weights c_1…c_4 of the first and second derivatives
#: (f'(t) ≈ Σ c_k (f(t+kΔ) − f(t−kΔ))/Δ, f''(t) ≈ (c_0 f(t) + Σ c_k (f(t+kΔ) + f(t−kΔ)))/Δ²).
FD1 = np.array([4 / 5, -1 / 5, 4 / 105, -1 / 280])
FD2 = np.array([8 / 5, -1 / 5, 8 / 315, -1 / 560])
FD2_0 = -205 / 72
#: The step: rounding of the ECEF positions (≈ 1e-9 m) grows as 1/Δ², truncation of the
#: height undulation as Δ⁸; 3 s balances them at ≈ 1e-4 mGal (2 s and 4 s double it).
FD_STEP_S = 3.0
FD_CHECK_STEP_S = 2.0


def _omega_ie(ellipsoid: str = "WGS84") -> float:
    """Earth rate Ω (rad/s) from boule's ellipsoid."""
    return float(_boule_ellipsoid(ellipsoid).angular_velocity)


def fd_motion_term(flight: Flight, t: np.ndarray, step_s: float = FD_STEP_S) -> np.ndarray:
    """The oracle: ``D^n = C_e^n (r̈_e + 2 Ω_ie × ṙ_e)`` (m/s², NED, shape (len(t), 3)).

    r_e(t) = ``pymap3d.geodetic2ecef`` of the flight's analytic (φ, λ, h)(t); ṙ_e and r̈_e by
    8th-order central differences of step ``step_s`` in the Earth-fixed frame (so r̈_e is the
    acceleration relative to the Earth, and D^n = dv^n/dt + (2Ω_ie + ω_en) × v^n); Ω_ie =
    (0, 0, Ω) with boule's Ω; C_e^n the NED rotation at (φ, λ). The centripetal Ω × (Ω × r)
    belongs to gravity, not to D, and is not added. Shares no code with accalign."""

    def r(tt):
        return _pymap3d_ecef(*flight.geodetic(tt))

    r0 = r(t)
    rd = np.zeros_like(r0)
    rdd = FD2_0 * r0
    for k, (c1, c2) in enumerate(zip(FD1, FD2), start=1):
        rp, rm = r(t + k * step_s), r(t - k * step_s)
        rd += c1 * (rp - rm)
        rdd += c2 * (rp + rm)
    rd /= step_s
    rdd /= step_s**2
    acc = rdd + 2.0 * np.cross(np.array([0.0, 0.0, _omega_ie()]), rd)
    lat, lon, _ = flight.geodetic(t)
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    c_en = np.stack(
        [
            np.stack([-sl * co, -sl * so, cl], axis=-1),
            np.stack([-so, co, np.zeros_like(so)], axis=-1),
            np.stack([-cl * co, -cl * so, -sl], axis=-1),
        ],
        axis=-2,
    )
    return np.einsum("nij,nj->ni", c_en, acc)


@functools.lru_cache(maxsize=None)
def _fd_flight(flight: Flight):
    """Per flight: accalign's inputs, the oracle D^n at the chosen step and at the check step."""
    t = flight.t
    lat, h, v, a = ned_state(flight, t)
    return (lat, h, v, a), fd_motion_term(flight, t), fd_motion_term(flight, t, FD_CHECK_STEP_S)


def _ned(d: accalign.DTerms) -> np.ndarray:
    return np.stack([d.D1, d.D2, -d.D], axis=-1)


DFun = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def d_terms_function(model: str = "exact") -> DFun:
    """``(lat, h, v, a) → D^n`` (NED, m/s²) of ``accalign.d_terms(model=...)``."""
    return lambda lat, h, v, a: _ned(accalign.d_terms(lat, h, v, a, model=model))


def coriolis_ned(lat: np.ndarray, v: np.ndarray) -> np.ndarray:
    """2 Ω_ie^n × v^n (m/s², NED), Ω_ie^n = Ω (cos φ, 0, −sin φ) with boule's Ω."""
    w = _omega_ie()
    omega = np.stack([w * np.cos(lat), np.zeros_like(lat), -w * np.sin(lat)], axis=-1)
    return 2.0 * np.cross(omega, v)


def with_flipped_coriolis(d_fun: DFun) -> DFun:
    """``d_fun`` with the Coriolis term of the wrong sign: a deliberately wrong formula."""
    return lambda lat, h, v, a: d_fun(lat, h, v, a) - 2.0 * coriolis_ned(lat, v)


def d_fd_deviation_mgal(d_fun: DFun, flights: Sequence[Flight] = FD_FLIGHTS,
                        components=slice(None)) -> dict:
    """max |D_fun − D_oracle| (mGal) per flight over the chosen NED ``components``."""
    out = {}
    for f in flights:
        (lat, h, v, a), oracle, _ = _fd_flight(f)
        out[f.name] = float(np.max(np.abs(d_fun(lat, h, v, a) - oracle)[:, components]) / MGAL)
    return out


def fd_oracle_error_mgal(flights: Sequence[Flight] = FD_FLIGHTS, components=slice(None)) -> float:
    """max |D_oracle(Δ) − D_oracle(Δ_check)| (mGal): the oracle's own error estimate."""
    return max(
        float(np.max(np.abs(_fd_flight(f)[1] - _fd_flight(f)[2])[:, components]) / MGAL)
        for f in flights
    )


FD_TOL_MGAL = 2e-3
HARLAN_TOL_MGAL = 0.03

_FD_INPUTS = (
    "five analytic flights of 600 s sampled at 1 Hz (45°S, equator, 30°N, 60°N, 85°N): "
    "200 m/s at 8 km turning at 0.02 rad/s while drifting (speed 140–260 m/s, every course), "
    "climbing 5 m/s with a ±150 m, 100 s undulation (|ḧ| ≤ 0.59 m/s²), 3005 states"
)
_FD_ORACLE_WHY = (
    "max change of the oracle between Δ = 3 s and 2 s: rounding of the ECEF positions "
    "(≈ 1e-9 m, through the stencil ∝ 1/Δ²) and 8th-order truncation (∝ Δ⁸)"
)
_FD_INPUTS_AGAIN = "the five flights of the exact motion-term row (3005 states)"
_FD_AGAIN = "Same oracle and inputs as the exact motion term (method there)."
_FD_BRIEF = "finite differences: rounding ∝ 1/Δ², truncation ∝ Δ⁸"
_FD_METHOD = (
    "The oracle differentiates ECEF positions of the analytic trajectory "
    "(pymap3d.geodetic2ecef of φ(t), λ(t), h(t)) twice by 8th-order central differences with "
    "Δ = 3 s in the Earth-fixed frame and forms D^n = C_e^n (r̈_e + 2 Ω_ie × ṙ_e), Ω from "
    "boule: the inertial acceleration minus Ω × (Ω × r), which belongs to gravity. It shares "
    "no code with accalign. accalign is given the state (φ, h, v^n, dv^n/dt), written from "
    "the analytic rates with radii computed in the validation code (v_N = (M+h)φ̇, "
    "v_E = (N+h) cos φ λ̇, v_D = −ḣ and their time derivatives), and forms "
    "D^n = dv^n/dt + (2Ω_ie + ω_en) × v^n in closed form. The three NED components are compared "
    "at every state."
)


def d_terms_fd(model: str = "exact") -> Record:
    """``accalign.d_terms(model=...)`` against the finite-difference ECEF oracle."""
    dev = d_fd_deviation_mgal(d_terms_function(model))
    own = fd_oracle_error_mgal()
    per_flight = ", ".join(f"{k} {v:.1e}" for k, v in dev.items())
    common = dict(unit="mGal", oracle=_oracle("pymap3d", "geodetic2ecef + 8th-order central "
                                               "differences, ECEF"),
                  oracle_error=own, oracle_error_why=_FD_ORACLE_WHY,
                  oracle_error_brief=_FD_BRIEF,
                  inputs=_FD_INPUTS if model == "exact" else _FD_INPUTS_AGAIN,
                  notes=(f"Per flight (mGal): {per_flight}.",))
    if model == "exact":
        return Record(
            key="d_terms_exact_fd", title="Motion term D^n (exact)",
            compared="`accalign.d_terms(lat, h, v_ned, a_ned)` (D1, D2, D) vs the "
            "finite-difference ECEF oracle",
            figure=max(dev.values()), tolerance=FD_TOL_MGAL,
            method=_FD_METHOD + f" The tolerance, 2 µGal, is {FD_TOL_MGAL / own:.0f} times the "
            "oracle's error estimate; Harlan's "
            "first-order vertical term (≈ 0.02 mGal here), the paper's spherical radii (mGal) "
            "or a Coriolis term of the wrong sign (≈ 4ΩV, thousands of mGal) all fail it.",
            **common,
        )
    if model == "paper_geocentric":
        return Record(
            key="d_terms_paper_geocentric_fd", title="Motion term D^n (paper, geocentric)",
            compared="`accalign.d_terms(..., model='paper_geocentric')` (the paper's conclusion-3 "
            "formulas with exact geocentric r, φc, ξ and their rates) vs the oracle",
            figure=max(dev.values()), tolerance=FD_TOL_MGAL,
            method=_FD_AGAIN + " The paper's geocentric formulas with exact geocentric coordinates "
            "are exact too (singular only at the pole), so they get the same tolerance.",
            **common,
        )
    if model == "harlan":
        return Record(
            key="d_terms_harlan_fd", title="Motion term D^n (Harlan vertical)",
            compared="`accalign.d_terms(..., model='harlan')` (Harlan 1968 eq. 17 for D, exact "
            "D1, D2) vs the oracle",
            figure=max(dev.values()), tolerance=HARLAN_TOL_MGAL,
            method=_FD_AGAIN + " Harlan's Eötvös term is first order in the flattening and in "
            "h/a: it errs by O(f² + f h/a + (h/a)²)·V²/a ≈ 1.7e-5 × 1060 mGal ≈ 0.02 mGal at "
            "260 m/s and 8 km, hence the 0.03 mGal tolerance; a wrong sign of its flattening "
            "terms would be off by ≈ 2fV²/a ≈ 7 mGal.",
            **common,
        )
    raise ValueError(model)


def _paper_spherical_prediction_mgal(flight: Flight) -> np.ndarray:
    """First-order deviation of the paper-level vertical D from the exact one (mGal),
    ``D_sph − D_exact = (V²/a)·2f[cos²k cos 2φ − sin²k sin²φ]``: with D = ḧ − E,
    1/(M+h) ≈ (1 + 2f − 3f sin²φ)/a, 1/(N+h) ≈ (1 − f sin²φ)/a and 1/(r0+h) ≈ (1 + f sin²φ)/a
    (theory §6.3; written here, to first order in f, dropping h/a)."""
    (lat, _, v, _), _, _ = _fd_flight(flight)
    a, f = 6378137.0, 1 / 298.257223563
    vn, ve = v[:, 0], v[:, 1]
    return (2 * f / a) * (vn**2 * np.cos(2 * lat) - ve**2 * np.sin(lat) ** 2) / MGAL


PAPER_SPHERICAL_MARGIN_MGAL = 0.1


def d_terms_paper_spherical_fd() -> Record:
    """The paper's spherical level (informational): vertical D against the oracle, with the
    theory's first-order prediction of its deviation as the tolerance."""
    fun = d_terms_function("paper_spherical")
    dev = d_fd_deviation_mgal(fun, components=slice(2, 3))
    horiz = d_fd_deviation_mgal(fun, components=slice(0, 2))
    own = fd_oracle_error_mgal(components=slice(2, 3))
    pred = max(float(np.max(np.abs(_paper_spherical_prediction_mgal(f)))) for f in FD_FLIGHTS)
    resid = 0.0
    for f in FD_FLIGHTS:
        (lat, h, v, a), oracle, _ = _fd_flight(f)
        meas = (-(fun(lat, h, v, a)[:, 2]) + oracle[:, 2]) / MGAL  # D_up(model) − D_up(oracle)
        resid = max(resid, float(np.max(np.abs(meas - _paper_spherical_prediction_mgal(f)))))
    return Record(
        key="d_terms_paper_spherical_fd", title="Vertical D, paper's spherical level",
        compared="`accalign.d_terms(..., model='paper_spherical')` vertical D (M+h, N+h → "
        "r0 + h, r0 = a(1 − f sin²φ)) vs the oracle",
        inputs=_FD_INPUTS_AGAIN, figure=max(dev.values()), unit="mGal",
        tolerance=pred + PAPER_SPHERICAL_MARGIN_MGAL,
        oracle=_oracle("pymap3d", "geodetic2ecef + 8th-order central differences, ECEF"),
        oracle_error=own, oracle_error_why=_FD_ORACLE_WHY, oracle_error_brief=_FD_BRIEF,
        method=_FD_AGAIN + " Informational: the paper's spherical level is not exact. Its "
        "deviation is expected to follow theory §6.3's first-order "
        "D_sph − D_exact ≈ (V²/a)·2f[cos²k cos 2φ − sin²k sin²φ]; the tolerance is that prediction's "
        f"largest value on these flights ({pred:.2f} mGal) plus {PAPER_SPHERICAL_MARGIN_MGAL} "
        f"mGal, and the measured deviation follows the prediction sample by sample to "
        f"{resid:.3f} mGal.",
        informational=True,
        notes=(
            "Per flight (mGal): " + ", ".join(f"{k} {v:.2f}" for k, v in dev.items()) + ".",
            "Its horizontal D1, D2 deviate by up to (mGal): "
            + ", ".join(f"{k} {v:.2f}" for k, v in horiz.items())
            + " (the V_E² tan φ / r terms near the pole).",
        ),
    )


# ---------------------------------------------------------------------------------------------
# Eötvös: against the finite-difference oracle and against dgp-lib (Harlan 1968)
# ---------------------------------------------------------------------------------------------


def eotvos_fd_deviation_mgal(model: str = "exact", flights: Sequence[Flight] = FD_FLIGHTS) -> float:
    """max |E_accalign − (ḧ − D_up,oracle)| (mGal): the exact identity D = ḧ − E turns the
    oracle's vertical D and the trajectory's analytic ḧ into an Eötvös correction."""
    worst = 0.0
    for f in flights:
        (lat, h, v, a), oracle, _ = _fd_flight(f)
        e_oracle = -a[:, 2] - (-oracle[:, 2])  # ḧ − D_up
        e = accalign.eotvos(lat, h, v, model=model)
        worst = max(worst, float(np.max(np.abs(e - e_oracle)) / MGAL))
    return worst


def eotvos_fd(model: str = "exact") -> Record:
    """``accalign.eotvos(model=...)`` against ḧ − D_up of the finite-difference oracle."""
    fig = eotvos_fd_deviation_mgal(model)
    own = fd_oracle_error_mgal(components=slice(2, 3))
    base = dict(
        inputs=_FD_INPUTS_AGAIN, figure=fig, unit="mGal",
        oracle=_oracle("pymap3d", "geodetic2ecef + 8th-order central differences, ECEF"),
        oracle_error=own, oracle_error_why=_FD_ORACLE_WHY, oracle_error_brief=_FD_BRIEF,
    )
    text = ("The oracle's Eötvös correction is E = ḧ − D_up with the analytic ḧ of the "
            "trajectory and the vertical component of the finite-difference D^n (see the motion "
            "term, exact row); the identity is exact for E = V_N²/(M+h) + V_E²/(N+h) + 2ΩV_E cos φ.")
    if model == "exact":
        return Record(
            key="eotvos_exact_fd", title="Eötvös correction (exact)",
            compared="`accalign.eotvos(lat, h, v_ned)` vs ḧ − D_up of the finite-difference oracle",
            tolerance=FD_TOL_MGAL, method=text, **base)
    if model == "harlan":
        return Record(
            key="eotvos_harlan_fd", title="Eötvös correction (Harlan 1968)",
            compared="`accalign.eotvos(..., model='harlan')` vs ḧ − D_up of the "
            "finite-difference oracle",
            tolerance=HARLAN_TOL_MGAL,
            method=text + " Harlan's eq. 17 is first order in f and h/a (≈ 0.02 mGal here, "
            "see the Harlan D row).", **base)
    raise ValueError(model)


def _dgp():
    import dgplib.transform.gravity as dgp_gravity

    return dgp_gravity


def _dgp_frame(flight: Flight):
    import pandas as pd

    lat, lon, h = flight.geodetic(flight.t)
    return pd.DataFrame({"lat": np.degrees(lat), "long": np.degrees(lon), "ell_ht": h})


#: Samples dropped at each end of a dgp-lib series (its central differences pad the ends).
DGP_EDGE = 2
DGP_HARLAN_TOL_MGAL = 1e-6
DGP_D_TOL_MGAL = 0.5

EotvosFun = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def eotvos_harlan_function(lat, h, v):
    return accalign.eotvos(lat, h, v, model="harlan")


def dgp_harlan_deviation_mgal(eotvos_fun: EotvosFun = eotvos_harlan_function) -> dict:
    """dgp-lib's ``fo_eotvos`` (Harlan 1968 eq. 17) against ``eotvos_fun`` on dgp-lib's own
    velocities (``gps_velocities``): ``{"figure", "velocity", "end_to_end"}``, the last two
    the error of dgp-lib's velocities (m/s) and of its E end to end against the analytic
    velocities (mGal)."""
    dgp = _dgp()
    fig = vel = e2e = const = 0.0
    s = slice(DGP_EDGE, -DGP_EDGE)
    df_flat = dgp.ecc - 1 / 298.257223563
    for f in SURVEY_FLIGHTS:
        df = _dgp_frame(f)
        e_dgp = np.asarray(dgp.fo_eotvos(df))  # mGal
        ve, vn, vu = dgp.gps_velocities(df, output="array")
        lat = np.deg2rad(df["lat"].values)
        h = df["ell_ht"].values
        ours = eotvos_fun(lat, h, np.stack([vn, ve, -vu], axis=-1)) / MGAL
        fig = max(fig, float(np.max(np.abs(ours - e_dgp)[s])))
        s2 = np.sin(lat) ** 2
        shift = df_flat * (vn**2 * (2 - 3 * s2) - ve**2 * s2) / dgp.a / MGAL
        const = max(const, float(np.max(np.abs(shift)[s])))
        _, _, v, _ = ned_state(f, f.t)
        vel = max(vel, float(np.max(np.abs(np.stack([vn, ve], -1) - v[:, :2])[s])))
        e2e = max(e2e, float(np.max(np.abs(e_dgp - eotvos_fun(lat, h, v) / MGAL)[s])))
    return {"figure": fig, "velocity": vel, "end_to_end": e2e, "constants": const}


_SURVEY_INPUTS = (
    "two survey flights of 1200 s at 10 Hz (45°N and 30°S): 120 m/s on a course of ≈ 30° "
    "with a gentle S (±2 km, 600 s), at 5 km climbing 0.5 m/s with a ±20 m, 300 s "
    "undulation; the first and last two samples dropped (24 002 samples)"
)
_DGP_INSTALL = (
    "dgp-lib 1.0.0b2 (2020) pins numpy==1.19.0, pandas==1.0.5, scipy==1.5.1 and tables==3.6.1, "
    "which do not install on Python 3.11 (numpy 1.19's source build fails with "
    "`ModuleNotFoundError: No module named 'distutils.msvccompiler'`); it is installed with "
    "`pip install --no-deps` next to current numpy, pandas and scipy, with which its "
    "`dgplib.transform.gravity` imports and runs (tables is only needed by its file readers)."
)


def eotvos_harlan_dgp() -> Record:
    """``accalign.eotvos(model='harlan')`` against dgp-lib's ``fo_eotvos``."""
    r = dgp_harlan_deviation_mgal()
    return Record(
        key="eotvos_harlan_dgp", title="Eötvös correction (Harlan) vs DGP",
        compared="`accalign.eotvos(lat, h, v_ned, model='harlan')` vs "
        "`dgplib.transform.gravity.fo_eotvos` on the same (φ, h, v_N, v_E)",
        inputs=_SURVEY_INPUTS + "; both sides get dgp-lib's own velocities "
        "(`gps_velocities`, 2nd-order central differences of φ, λ, h)",
        figure=r["figure"], unit="mGal", tolerance=DGP_HARLAN_TOL_MGAL,
        oracle=_oracle("dgp-lib", "Harlan 1968 eq. 17"),
        oracle_error=r["constants"],
        oracle_error_brief="its rounded b = 6356752.3142 m: f off by 7e-12",
        oracle_error_why="dgp-lib's flattening comes from its rounded semi-minor axis "
        "b = 6356752.3142 m (WGS84: 6356752.314245 m), Δf ≈ 7e-12, which moves its E by "
        "Δf·[V_N²(2 − 3 sin²φ) − V_E² sin²φ]/a on these flights (rounding, ≈ 1e-13 mGal, "
        "is far below)",
        method="dgp-lib's `fo_eotvos` evaluates Harlan's (1968) first-order Eötvös correction "
        "E = (V_N²/a)[1 − h/a + f(2 − 3 sin²φ)] + (V_E²/a)[1 − h/a − f sin²φ] + 2ΩV_E cos φ "
        "on velocities it differentiates from (φ, λ, h) itself. accalign's Harlan model is "
        "given those same velocities, so the comparison isolates the formula; a flattening "
        "term of the wrong sign (≈ 2fV²/a ≈ 1.5 mGal at 120 m/s) or a dropped h/a (≈ 0.2 mGal at "
        "5 km) would be orders of magnitude above the tolerance. " + _DGP_INSTALL,
        notes=(
            "dgp-lib's `gps_velocities` computes the radii with the flattening where the "
            "first eccentricity belongs (N = a/√(1 − f² sin²φ), M = (1 − f²) N³/a²), so its "
            f"velocities err by up to {r['velocity']:.2f} m/s on these flights and `fo_eotvos` "
            f"end to end (its own velocities) differs from Harlan's formula on the true "
            f"velocities by up to {r['end_to_end']:.1f} mGal — an error of the oracle's "
            "differentiation, not of the formula, which is why both sides are given the same "
            "velocities.",
        ),
    )


def dgp_d_deviation_mgal(d_fun: DFun = d_terms_function("exact")) -> dict:
    """dgp-lib's ``eotvos_correction`` (Harlan 1968, vector form): its ``eotvos + kin_accel``
    is the down component of D^n. ``{"figure", "oracle", "truncation"}``: max |D_up(d_fun) −
    D_up(dgp)| (mGal), max |D_up(dgp) − D_up(finite-difference oracle)| (mGal, the oracle's
    own error measured without accalign), and the share of dgp-lib's 3-point differences
    (dgp-lib with the analytic derivatives instead, mGal)."""
    dgp = _dgp()
    fig = own = trunc = split = 0.0
    s = slice(DGP_EDGE, -DGP_EDGE)
    for f in SURVEY_FLIGHTS:
        df = _dgp_frame(f)
        out = dgp.eotvos_correction(df)  # mGal, down positive
        d_dgp = -(out["eotvos"].values + out["kin_accel"].values)  # D_up (mGal)
        lat, h, v, a = ned_state(f, f.t)
        ours = -d_fun(lat, h, v, a)[:, 2] / MGAL
        fd = -fd_motion_term(f, f.t)[:, 2] / MGAL
        fig = max(fig, float(np.max(np.abs(ours - d_dgp)[s])))
        e_ours = accalign.eotvos(lat, h, v) / MGAL
        split = max(split, float(np.max(np.abs(out["eotvos"].values - e_ours)[s])))
        own = max(own, float(np.max(np.abs(fd - d_dgp)[s])))
        derivs = _analytic_differentiator(df, f)
        out_a = dgp.eotvos_correction(df, differentiator=derivs)
        d_an = -(out_a["eotvos"].values + out_a["kin_accel"].values)
        trunc = max(trunc, float(np.max(np.abs(d_an - d_dgp)[s])))
    return {"figure": fig, "oracle": own, "truncation": trunc, "split": split}


def _analytic_differentiator(df, flight: Flight):
    """A stand-in for dgp-lib's differentiator that returns the analytic derivatives of the
    flight's φ, λ (rad) and h (m), to split dgp-lib's error into its differencing and its
    geometry (used for the notes only)."""
    t = flight.t
    d1, d2 = flight.geodetic(t, 1), flight.geodetic(t, 2)
    series = {
        "lat": np.deg2rad(df["lat"].values),
        "long": np.deg2rad(df["long"].values),
        "ell_ht": df["ell_ht"].values,
    }

    def differentiator(x, n=1, dt=0.1):
        for i, key in enumerate(("lat", "long", "ell_ht")):
            if np.array_equal(x, series[key]):
                return (d1 if n == 1 else d2)[i]
        raise KeyError("not a trajectory column")

    return differentiator


def d_vertical_dgp() -> Record:
    """Vertical D (= ḧ − E) of accalign against dgp-lib's ``eotvos_correction``."""
    r = dgp_d_deviation_mgal()
    r_sph = dgp_d_deviation_mgal(d_terms_function("paper_spherical"))["figure"]
    r_cor = dgp_d_deviation_mgal(with_flipped_coriolis(d_terms_function()))["figure"]
    return Record(
        key="d_vertical_dgp", title="Vertical D = ḧ − E vs DGP (Harlan vector form)",
        compared="`accalign.d_terms(lat, h, v_ned, a_ned).D` vs −(eotvos + kin_accel) of "
        "`dgplib.transform.gravity.eotvos_correction`",
        inputs=_SURVEY_INPUTS + "; dgp-lib gets (φ, λ, h) and differentiates them itself, "
        "accalign gets the analytic state",
        figure=r["figure"], unit="mGal", tolerance=DGP_D_TOL_MGAL,
        oracle=_oracle("dgp-lib", "Harlan 1968 vector form"),
        oracle_error=r["oracle"],
        oracle_error_brief="first order in f: O(f²)·a_h; 3-point differences",
        oracle_error_why="dgp-lib against the finite-difference ECEF oracle on the same "
        "flights (no accalign involved): first order in the flattening (r' = a(1 − f sin²φ), "
        "deviation atan(f sin 2φ)), so O(f²) times the horizontal acceleration, plus its "
        "3-point differences at 10 Hz",
        method="dgp-lib's `eotvos_correction` writes the aircraft's position in the local "
        "level frame with Harlan's first-order geocentric radius and deviation of the normal, "
        "differentiates φ, λ, h by 3-point central differences at its hard-coded 0.1 s, and "
        "returns the down components of 2ω × ṙ + ω̇ × r + ω × (ω × r) − Ω × (Ω × r) ('eotvos') "
        "and of r̈ ('kin_accel'); their sum is the down component of D^n, and since D = ḧ − E "
        "exactly, the same comparison is one of the Eötvös correction for a given ḧ "
        "(only the sum: dgp-lib's 'kin_accel' is the second derivative of its r_z, which holds "
        "≈ f·a_N·sin 2φ besides −ḧ, and its 'eotvos' the opposite, so its 'eotvos' alone "
        f"differs from accalign's E = ḧ − D by up to {r['split']:.0f} mGal here). The smooth "
        "survey flight keeps the oracle's O(f²)·a_h error small; the 0.5 mGal tolerance still "
        f"catches a wrong Coriolis sign (4ΩV_E cos φ, {r_cor:.0f} mGal here) or the paper's "
        f"spherical radii ({r_sph:.2f} mGal here).",
        notes=(
            f"dgp-lib's 3-point differences alone contribute {r['truncation']:.1e} mGal "
            "(dgp-lib run with the analytic derivatives as its differentiator); the rest of "
            "its error is its first-order geometry. Its ω̇ has λ̇ in place of λ̈ in the north "
            "component, which does not reach the down component compared here.",
        ),
    )


# ---------------------------------------------------------------------------------------------
# Triad direction error σ(γ) against a Monte-Carlo
# ---------------------------------------------------------------------------------------------

#: (σ_sa rad, σ_a0 in g, σ_a1): one set with B = (2σ_a1² − σ_sa²)/3 > 0, one with B < 0.
TRIAD_SIGMAS = ((1.0e-4, 5.0e-5, 1.0e-4), (2.0e-4, 3.0e-5, 5.0e-5))
#: Directions of the specific force in the triad's axes: an axis, a face diagonal, the cube
#: diagonal (F = 1) and two generic ones.
TRIAD_DIRECTIONS = (
    (1.0, 0.0, 0.0),
    (1.0, 1.0, 0.0),
    (1.0, 1.0, 1.0),
    (np.cos(np.radians(30.0)), np.cos(np.radians(70.0)), None),
    (0.2, -0.5, 0.84),
)
TRIAD_DRAWS = 200_000
TRIAD_SEED = 20240601
TRIAD_TOL_REL = 6e-3


def _unit(d) -> np.ndarray:
    x, y, z = d
    if z is None:
        z = np.sqrt(max(0.0, 1.0 - x * x - y * y))
    u = np.array([x, y, z], dtype=float)
    return u / np.linalg.norm(u)


def monte_carlo_sigma(sigmas, direction, draws: int = TRIAD_DRAWS, seed: int = TRIAD_SEED):
    """``(σ, standard error)`` (rad) of the total direction error of a triad by Monte-Carlo.

    Each instrument i (nominal axis e_i) gets a sensitive axis tilted by δ_i ⟂ e_i with two
    independent N(0, σ_sa²/2) components (so E|δ_i|² = σ_sa², σ_sa the rms total angle), a bias
    N(0, σ_a0²) in units of |f| and a scale factor 1 + N(0, σ_a1²); it reads
    m_i = (1 + δa1_i) ŝ_i · u + a0_i for a unit specific force u. The indicated direction is
    Σ m_i e_i; the error is its exact angle to u. σ = √mean(θ²), its standard error
    std(θ²)/(2σ√N)."""
    s_sa, s_a0, s_a1 = sigmas
    rng = np.random.default_rng(seed)
    u = _unit(direction)
    eye = np.eye(3)
    m = np.empty((draws, 3))
    for i in range(3):
        p, q = eye[(i + 1) % 3], eye[(i + 2) % 3]
        g = rng.standard_normal((draws, 2)) * (s_sa / np.sqrt(2.0))
        axis = eye[i] + g[:, :1] * p + g[:, 1:] * q
        axis /= np.linalg.norm(axis, axis=1, keepdims=True)
        m[:, i] = (1.0 + s_a1 * rng.standard_normal(draws)) * (axis @ u) + s_a0 * rng.standard_normal(draws)
    theta = np.arctan2(np.linalg.norm(np.cross(m, u), axis=1), m @ u)
    t2 = theta**2
    sigma = float(np.sqrt(t2.mean()))
    return sigma, float(t2.std(ddof=1) / (2.0 * sigma * np.sqrt(draws)))


@functools.lru_cache(maxsize=None)
def _monte_carlo_table():
    return tuple(
        (sig, d, *monte_carlo_sigma(sig, d, seed=TRIAD_SEED + 7 * k))
        for k, (sig, d) in enumerate((s, d) for s in TRIAD_SIGMAS for d in TRIAD_DIRECTIONS)
    )


def triad_deviation(model: str = "physical_total_angle") -> tuple:
    """``(max relative deviation, max relative standard error)`` of ``accalign.sigma_triad``
    against the Monte-Carlo over :data:`TRIAD_SIGMAS` × :data:`TRIAD_DIRECTIONS`."""
    dev = se = 0.0
    for sig, d, mc, mc_se in _monte_carlo_table():
        ours = float(accalign.sigma_triad(*sig, _unit(d), model=model))
        dev = max(dev, abs(ours / mc - 1.0))
        se = max(se, mc_se / mc)
    return dev, se


def triad_monte_carlo() -> Record:
    """``accalign.sigma_triad`` (physical total angle) against a Monte-Carlo."""
    dev, se = triad_deviation()
    p1, _ = triad_deviation("paper_p1")
    per = ", ".join(
        f"{float(accalign.sigma_triad(*sig, _unit(d))) * 1e6:.2f}/{mc * 1e6:.2f}"
        for sig, d, mc, _ in _monte_carlo_table()
    )
    return Record(
        key="triad_monte_carlo", title="Triad direction error σ(γ)",
        compared="`accalign.sigma_triad(σ_sa, σ_a0, σ_a1, u)` (physical total angle, "
        "σ² = σ_sa² + 2σ_a0² + (2σ_a1² − σ_sa²)F/3) vs a NumPy Monte-Carlo",
        inputs=f"(σ_sa, σ_a0, σ_a1) = {TRIAD_SIGMAS[0]} and {TRIAD_SIGMAS[1]} (rad, g, –) × 5 "
        "directions (an axis, a face diagonal, the cube diagonal, (cos 30°, cos 70°, ·), "
        f"(0.2, −0.5, 0.84)/‖·‖); {TRIAD_DRAWS} draws each, seeded",
        figure=dev * 100, unit="% rel.", tolerance=TRIAD_TOL_REL * 100,
        oracle=_oracle("numpy", "Monte-Carlo"),
        oracle_error=se * 100,
        oracle_error_brief="Monte-Carlo standard error",
        oracle_error_why="the Monte-Carlo's standard error std(θ²)/(2σ√N), ≈ 1/(2√N) to "
        "1/√(2N) relative",
        method="The Monte-Carlo draws each instrument's errors as the model defines them — a "
        "tilt of the sensitive axis with isotropic components of rms σ_sa/√2 each (σ_sa the "
        "rms total angle), a bias σ_a0 in units of |f| = g and a scale-factor error σ_a1 — "
        "forms the indicated specific force from the three readings along the nominal axes and "
        "takes its exact angle to the true direction; σ is the rms angle. No linearisation "
        "is made on the Monte-Carlo side (the second-order terms are ~1e-4 relative). The "
        "tolerance (0.6 %) is about four standard errors; the paper-compatible P1 model "
        f"differs by {p1 * 100:.0f} % and fails it.",
        notes=(f"σ accalign/Monte-Carlo (µrad), set 1 then set 2, directions in order: {per}.",),
    )


# ---------------------------------------------------------------------------------------------
# The list the test and the page run
# ---------------------------------------------------------------------------------------------

COMPARISONS: tuple = (
    ("normal_gravity_wgs84", lambda: normal_gravity_boule("WGS84")),
    ("normal_gravity_grs80", lambda: normal_gravity_boule("GRS80")),
    ("radii_pymap3d", radii_pymap3d),
    ("meridian_radius_geographiclib", meridian_radius_geographiclib),
    ("geodetic_to_ecef_pymap3d", ecef_forward_pymap3d),
    ("ecef_to_geodetic_pymap3d", ecef_inverse_pymap3d),
    ("d_terms_exact_fd", lambda: d_terms_fd("exact")),
    ("d_terms_paper_geocentric_fd", lambda: d_terms_fd("paper_geocentric")),
    ("d_terms_harlan_fd", lambda: d_terms_fd("harlan")),
    ("d_terms_paper_spherical_fd", d_terms_paper_spherical_fd),
    ("eotvos_exact_fd", lambda: eotvos_fd("exact")),
    ("eotvos_harlan_fd", lambda: eotvos_fd("harlan")),
    ("eotvos_harlan_dgp", eotvos_harlan_dgp),
    ("d_vertical_dgp", d_vertical_dgp),
    ("triad_monte_carlo", triad_monte_carlo),
)
"""``(key, function)`` of every comparison, in the page's order."""


@functools.lru_cache(maxsize=None)
def run(key: str) -> Record:
    """The record of comparison ``key`` (computed once per process)."""
    fun = dict(COMPARISONS)[key]
    rec = fun()
    assert rec.key == key, (rec.key, key)
    return rec


def run_all() -> list:
    """Every record, in order."""
    return [run(k) for k, _ in COMPARISONS]


ORACLE_PACKAGES = ("boule", "pymap3d", "geographiclib", "dgp-lib", "pandas", "scipy", "numpy")
"""Distributions whose versions the page records."""


def environment() -> dict:
    """Versions of Python, accalign and the oracle packages."""
    import platform

    env = {"python": platform.python_version(), "accalign": accalign.__version__}
    env.update({p: version(p) for p in ORACLE_PACKAGES})
    return env


__all__ = [
    "Record",
    "Flight",
    "COMPARISONS",
    "run",
    "run_all",
    "environment",
]

