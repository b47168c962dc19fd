"""Type stubs of the private native module ``accalign._accalign`` (crates/accalign-py/src).

Use the public package ``accalign`` instead: it checks and broadcasts the arguments for these
functions. Every vectorised function takes ``columns``, a sequence of float64 arrays of shape
``(N, w)`` — one per argument, in the order given ("Columns"), any strides (broadcast views
welcome) — and returns an ``(N, O)`` float64 array, releasing the GIL while it loops. Units: SI and radians; vectors are
NED (navigation) or FRD (body) as stated. Errors of the core (and rejected inputs) raise
``ValueError`` naming the argument and the sample (``"sample 3: g_mps2 = 0 is invalid: ..."``);
``columns`` of the wrong widths or lengths raise ``ValueError``, of the wrong dtype
``TypeError``. ``replay`` and ``simulate`` run the command-line tool's code on MCAP logs and
raise by its exit class: ``FileNotFoundError`` (66), ``ValueError`` (65, 2),
``ChannelError`` (3, a ``ValueError``), ``FileExistsError``/``OSError`` (73),
``KeyboardInterrupt`` (130).
"""

from os import PathLike
from typing import Any, Dict, Final, List, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

_F64 = npt.NDArray[np.float64]
#: One ``(N, w)`` float64 array per argument (any strides), in the documented order.
_Cols = Sequence[_F64]

__all__ = [
    "AlignmentEstimator",
    "ChannelError",
    "Compensator",
    "allocate",
    "campaign_plan",
    "campaign_table",
    "d_terms",
    "ecef_to_geodetic",
    "eotvos",
    "gamma",
    "gamma_great_circle",
    "gamma_second_order",
    "geodetic_to_ecef",
    "gravity_profiles",
    "gravity_vector",
    "max_tilt",
    "ned_to_paper",
    "normal_gravity",
    "orientation_function",
    "paper_to_ned",
    "radii",
    "campaign_plan",
    "campaign_table",
    "replay",
    "sensitivities",
    "simulate",
    "sigma_triad",
    "specific_force",
    "theta",
    "tilt",
    "two_position",
    "two_position_sigma",
    "worst_case_sensitivities",
    "__version__",
    "PARAMETERS",
    "GRAVITY_MODELS",
    "D_MODELS",
    "HEIGHT_TERMS",
    "PLATFORMS",
    "LOG_FORMATS",
    "COMPENSATED_FIELDS",
    "ROTATION_TOL",
    "MGAL_MPS2",
    "STANDARD_GRAVITY_MPS2",
]

__version__: Final[str]
#: Navigation parameters of theory §8, in the core's order.
PARAMETERS: Final[List[str]]
#: The names of the core's choices (``accalign_core::names``), the default first.
GRAVITY_MODELS: Final[List[str]]
D_MODELS: Final[List[str]]
HEIGHT_TERMS: Final[List[str]]
PLATFORMS: Final[List[str]]
LOG_FORMATS: Final[List[str]]
#: ``(key, width)`` of the values of one compensated row, in order (27 values).
COMPENSATED_FIELDS: Final[List[Tuple[str, int]]]
#: Tolerance of the attitude checks: ``max|CᵀC − I|`` and ``| |q| − 1 |``.
ROTATION_TOL: Final[float]
#: 1 mGal in m/s² (1e-5).
MGAL_MPS2: Final[float]
#: Standard gravity g0 = 9.80665 m/s².
STANDARD_GRAVITY_MPS2: Final[float]

def normal_gravity(columns: _Cols, model: str, ellipsoid: str) -> _F64:
    """Columns ``lat`` (rad), ``h`` (m) → γ (m/s²). ``model``: "closed_form" | "paper_eq8" |
    "paper_eq9"; ``ellipsoid``: "WGS84" | "GRS80"."""

def gravity_vector(columns: _Cols, model: str, ellipsoid: str) -> _F64:
    """Columns ``lat``, ``h``, ``zeta``, ``eta`` (rad) → ``g^n`` (m/s², NED), 3 columns."""

def radii(columns: _Cols, ellipsoid: str) -> _F64:
    """Column ``lat`` (rad) → ``M``, ``N`` (m)."""

def geodetic_to_ecef(columns: _Cols, ellipsoid: str) -> _F64:
    """Columns ``lat``, ``lon`` (rad), ``h`` (m) → ``x, y, z`` (m, ECEF)."""

def ecef_to_geodetic(columns: _Cols, ellipsoid: str) -> _F64:
    """Column ``r_ecef`` (3, m) → ``lat``, ``lon`` (rad), ``h`` (m)."""

def paper_to_ned(columns: _Cols) -> _F64:
    """Columns ``V`` (m/s), ``k`` (rad), ``hdot`` (m/s), ``Vdot`` (m/s²), ``kdot`` (rad/s),
    ``hddot`` (m/s²) → ``v_ned`` (m/s), ``a_ned`` (m/s²), 6 columns."""

def ned_to_paper(columns: _Cols) -> _F64:
    """Columns ``v_ned`` (3), ``a_ned`` (3) → ``V, k, hdot, Vdot, kdot, hddot``."""

def d_terms(columns: _Cols, out: _F64, model: str, ellipsoid: str) -> None:
    """Columns ``lat``, ``h``, ``v_ned`` (3), ``a_ned`` (3) → ``D1, D2, D`` (m/s²) into the rows
    of ``out``, a C-contiguous (3, N) float64 array. ``model``: "exact" | "harlan" |
    "paper_spherical" | "paper_geocentric". ``ValueError`` for a value that is not finite."""

def eotvos(columns: _Cols, model: str, ellipsoid: str) -> _F64:
    """Columns ``lat``, ``h``, ``v_ned`` (3), ``radius`` (m, "classic" only) → E (m/s²).
    ``model``: "exact" | "harlan" | "classic"."""

def specific_force(columns: _Cols, gravity_model: str, d_model: str, ellipsoid: str) -> _F64:
    """Columns ``lat``, ``h``, ``v_ned`` (3), ``a_ned`` (3), ``zeta``, ``eta`` → ``f^n``
    (m/s², NED), 3 columns."""

def sensitivities(columns: _Cols, term: str, height_term: str, ellipsoid: str) -> _F64:
    """Columns ``lat``, ``h``, ``V``, ``k``, ``hdot``, ``Vdot``, ``kdot``, ``hddot`` → 8
    columns ∂D/∂p in ``PARAMETERS`` order. ``term``: "D" | "height" | "D_total" |
    "D_paper_spherical" | "D1" | "D2"; ``height_term``: "eq8" | "linear"."""

def worst_case_sensitivities(
    columns: _Cols,
    course: Tuple[float, float, int],
    lat: Tuple[float, float, int],
    term: str,
    height_term: str,
    ellipsoid: str,
) -> _F64:
    """Columns ``h``, ``V``, ``hdot``, ``Vdot``, ``kdot``, ``hddot`` → 8 columns max |∂D/∂p|
    over the ``(min, max, steps)`` grids of ``course`` and ``lat`` (rad)."""

def allocate(columns: _Cols, rule: str) -> _F64:
    """Columns ``delta`` (m/s²), 8 sensitivities, 8 weights → 8 allowed errors (NaN where
    unconstrained) and ``n_constrained``. ``rule``: "single" | "equal_worst_case" |
    "equal_rss" | "weighted_linear" | "weighted_rss"."""

def sigma_triad(columns: _Cols, model: str) -> _F64:
    """Columns ``sigma_sa`` (rad), ``sigma_a0`` (g), ``sigma_a1``, ``direction`` (3, body) → σ
    (rad). ``model``: "physical_total_angle" | "physical_per_component" | "paper_p1" |
    "paper_p2" | "paper_p3"."""

def orientation_function(columns: _Cols) -> _F64:
    """Columns ``direction`` (3, body) → F(γ)."""

def theta(columns: _Cols, method: str) -> _F64:
    """Columns ``f`` (3, NED), ``g`` (3, NED) → θ (rad). ``method``: "exact" | "small" |
    "small_over_g" | "legacy_eq1" (NaN where arccos is undefined)."""

def tilt(columns: _Cols) -> _F64:
    """Columns ``f`` (3, NED) → north, east, angle (rad)."""

def gamma(columns: _Cols) -> _F64:
    """Columns ``eps`` (rad), ``f`` (3, NED) → Γ (m/s²)."""

def gamma_great_circle(columns: _Cols) -> _F64:
    """Columns ``eps`` (rad), ``V`` (m/s), ``lat`` (rad), ``omega`` (rad/s) → Γ (m/s²)."""

def gamma_second_order(columns: _Cols) -> _F64:
    """Columns ``eps`` (rad), ``g`` (m/s²) → g ε²/2 (m/s²)."""

def max_tilt(columns: _Cols) -> _F64:
    """Columns ``gamma_allowed`` (m/s²), ``f_h`` (m/s²) → ε (rad)."""

def two_position(columns: _Cols) -> _F64:
    """Columns ``x1``, ``x2``, ``g`` (m/s²) → ``a0`` (m/s²), ``a1``."""

def two_position_sigma(columns: _Cols) -> _F64:
    """Columns ``sigma_x``, ``g`` (m/s²) → ``σ_a0`` (m/s²), ``σ_a1``."""

@final
class Compensator:
    """The core's streaming compensator (theory §9 conclusion 4)."""

    def __new__(
        cls, ellipsoid: str, zeta: float, eta: float, gravity_model: str, d_model: str
    ) -> "Compensator": ...
    @property
    def ellipsoid(self) -> str: ...
    @property
    def zeta(self) -> float: ...
    @property
    def eta(self) -> float: ...
    @property
    def gravity_model(self) -> str: ...
    @property
    def d_model(self) -> str: ...
    def compensate_one(
        self,
        attitude: List[float],
        lat: float,
        h: float,
        v_ned: List[float],
        a_ned: List[float],
        f: List[float],
    ) -> List[float]:
        """One sample: ``attitude`` 9 row-major ``C_b^n`` values or a quaternion
        ``(x, y, z, w)``; ``lat`` (rad), ``h`` (m), ``v_ned`` (m/s), ``a_ned`` (m/s²), ``f``
        (m/s², body) → the 27 values of ``COMPENSATED_FIELDS``."""
    def compensate_many(self, columns: _Cols, attitude: str) -> _F64:
        """Columns attitude (9 for "dcm", 4 for "quat"), ``lat``, ``h``, ``v_ned`` (3),
        ``a_ned`` (3), ``f`` (3) → (N, 27)."""
    def expected_reading_many(self, columns: _Cols, attitude: str) -> _F64:
        """Columns attitude (9 or 4), ``lat``, ``h``, ``v_ned`` (3), ``a_ned`` (3) →
        ``C_n^b (D^n − g^n)`` (m/s², body), (N, 3)."""

@final
class AlignmentEstimator:
    """The core's alignment accumulator (theory §9, conventions §3, §5)."""

    def __new__(cls, bias: bool, misalignment: bool, scale_factor: bool) -> "AlignmentEstimator": ...
    @property
    def count(self) -> int: ...
    @property
    def selection(self) -> Tuple[bool, bool, bool]: ...
    def push(self, columns: _Cols) -> int:
        """Columns ``y`` (3) = f_meas − f_true, ``f_true`` (3), m/s², body → samples added."""
    def merge(self, other: "AlignmentEstimator") -> None: ...
    def reset(self) -> None: ...
    def estimate(
        self, bounds: Optional[Tuple[float, float, float]] = None
    ) -> Tuple[
        List[float], List[float], List[bool], List[float], int, List[Optional[bool]]
    ]:
        """``(x, sigma, observable, residual_rms_mps2, count, active)``; 9 states ordered
        b (m/s²), μ (rad), s; ``bounds`` = (max |b|, max |μ|, max |s|)."""

class ChannelError(ValueError):
    """A channel the replay needs is missing from the log or ambiguous (CLI exit code 3)."""

_Path = Union[str, PathLike[str]]

def replay(
    path: _Path,
    *,
    output: Optional[_Path] = None,
    force: bool = False,
    copy_input: bool = True,
    position: Optional[Tuple[float, float, float]] = None,
    imu_topic: Optional[str] = None,
    fix_topic: Optional[str] = None,
    velocity_topic: Optional[str] = None,
    attitude_topic: Optional[str] = None,
    platform: str = "ned",
    window_s: float = 2.0,
    gap_limit_s: float = 1.0,
    max_bias: float = 0.5,
    max_misalignment_deg: float = 5.0,
    scale_factors: bool = False,
    mounting_deg: Optional[Tuple[float, float, float]] = None,
    alignment_period_s: float = 1.0,
    gravity_model: str = "closed_form",
    d_model: str = "exact",
    gyros: bool = True,
    max_time_offset_s: float = 0.5,
    lever_arm_m: Optional[Tuple[float, float, float]] = None,
    estimate_lever_arm: bool = False,
    mounting_auto: bool = False,
    record: bool = False,
    refused: Optional[str] = None,
) -> Tuple[Optional[Dict[str, Any]], str]:
    """``accalign replay`` of the log ``path`` with the options of ``ReplayOptions`` by
    keyword (``position`` deg, deg, m; ``window_s``, ``gap_limit_s``, ``alignment_period_s``
    s; ``max_bias`` m/s²; ``max_misalignment_deg`` and ``mounting_deg`` degrees) → (the
    per-sample arrays and ``"alignment"`` of ``accalign.replay``, the summary as JSON text);
    writes ``output`` as the CLI does. GIL released; errors by the CLI's exit class
    (``accalign._io``). With ``record``: one log of a campaign, its output (default beside
    it) and summary written, or refused with the message ``refused`` (exit 73) → (None, the
    campaign record as JSON); the log's failure is inside the record, not raised (except
    Ctrl-C)."""

def gravity_profiles(
    paths: List[_Path],
    crossovers: bool = False,
    filter: str = "gaussian:60s",
    rate_hz: float = 1.0,
    lag_s: Optional[float] = None,
    max_lag_s: float = 2.0,
    gravimeter_topic: Optional[str] = None,
    gravimeter_units: str = "mgal",
    lever_arm_m: Optional[Tuple[float, float, float]] = None,
    ties: Optional[List[Tuple[Optional[str], float, float, float]]] = None,
    max_drift_mgal_per_h: float = 10.0,
    nav_sigma_mps: Optional[float] = None,
    position: Optional[Tuple[float, float, float]] = None,
    imu_topic: Optional[str] = None,
    fix_topic: Optional[str] = None,
    velocity_topic: Optional[str] = None,
    attitude_topic: Optional[str] = None,
) -> Tuple[List[Tuple[Dict[str, Any], str]], Optional[str]]:
    """The gravity profile of each log (arrays, summary JSON) and, with ``crossovers``, the
    network of their lines as JSON (``accalign-cli`` ``gravity``, theory §15)."""

def campaign_plan(
    paths: List[_Path], output_dir: Optional[_Path] = None
) -> List[Tuple[str, str, Optional[str]]]:
    """The logs sorted and deduplicated, each with its output and, when another log already
    has that output, the message of its refusal (``accalign-cli`` ``campaign::plan``)."""

def campaign_table(
    records: List[str], fuse: bool = False, per_log_bias: bool = True, group_by: str = "all"
) -> Tuple[str, str]:
    """The campaign records (JSON, any order) → (the table as CSV, the campaign as JSON with
    ``rows``, ``fused`` and ``exit_code``), fused per group when ``fuse`` (theory §14)."""

def simulate(
    *,
    scenario_path: Optional[_Path] = None,
    scenario_text: Optional[str] = None,
    output: Optional[_Path] = None,
    truth: Optional[_Path] = None,
    seed: Optional[int] = None,
    format: str = "ros2",
    force: bool = False,
) -> Tuple[Dict[str, Any], str]:
    """``accalign simulate`` of the scenario file or TOML text → (the arrays of
    ``accalign.simulate``, the truth report as JSON text); writes ``output`` (and the truth
    JSON) as the CLI does. ``format``: one of ``LOG_FORMATS``. GIL released."""
