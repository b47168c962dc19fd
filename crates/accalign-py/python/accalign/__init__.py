"""accalign — strapdown compensation of accelerometer triads on a moving base.

The Python face of ``accalign-core`` (conventions §7): WGS-84 normal gravity, the motion (D)
terms and the Eötvös correction, analytic sensitivities and error budgets, the apparent
vertical, two-position calibration, a streaming :class:`Compensator` and an
:class:`AlignmentEstimator` — and the command-line tool's jobs on MCAP logs: :func:`replay`
(compensate a log, estimate the triad's bias and misalignment) and :func:`simulate` (a log
with known truth), returning NumPy arrays and writing the tool's files when asked.

Conventions (conventions §1–§2)
----------------------------
* SI units and radians everywhere: m, s, rad, m/s, m/s²; 1 mGal = 1e-5 m/s².
* Navigation frame n is local geodetic **NED** along the ellipsoid normal; the body frame b is
  the triad's **FRD**. ``c_bn`` is ``C_b^n`` (body to NED); quaternions are Hamilton
  ``q_nb``, given scalar last ``(x, y, z, w)``.
* Specific force ``f = a_inertial − G``: a level triad at rest reads ``f^n = (0, 0, −g)``.
  The motion term is ``D^n = dv^n/dt + (2 Ω_ie^n + ω_en^n) × v^n`` and ``f^n = D^n − g^n``;
  the paper's ``(D1, D2, D)`` are its north, east and **up** components.
* Every function is vectorised: scalar arguments are floats or arrays of any shape ``(...)``,
  vector arguments ``(3,)`` or ``(..., 3)``; all broadcast together by NumPy's rules and the
  results have the broadcast shape (a float for scalar inputs). Inputs must be real numbers
  (converted to float64) and finite: a wrong dtype raises ``TypeError``, a wrong shape, a
  non-finite value or an input outside a formula's domain ``ValueError``, naming the argument
  (and the sample). Long calls release the GIL.

Submodules
----------
``accalign.plot`` (needs the ``accalign[plot]`` extra, matplotlib) draws a replay result, a
gravity profile and a campaign's crossovers.
"""

from __future__ import annotations

from ._accalign import __version__
from ._alignment import AlignmentEstimator
from ._budget import (
    ALLOCATION_RULES,
    TRIAD_MODELS,
    Allocation,
    allocate,
    orientation_function,
    sigma_triad,
)
from ._calibration import AxisModel, TwoPositionSigma, two_position, two_position_sigma
from ._compensate import COMPENSATED_FIELDS, Compensator
from ._gravity import (
    ELLIPSOIDS,
    GRAVITY_MODELS,
    Geodetic,
    Radii,
    ecef_to_geodetic,
    geodetic_to_ecef,
    gravity_vector,
    normal_gravity,
    radii,
)
from ._motion import (
    D_MODELS,
    EOTVOS_MODELS,
    DTerms,
    NavState,
    PaperMotion,
    d_terms,
    d_terms_paper,
    eotvos,
    ned_to_paper,
    paper_to_ned,
    specific_force,
)
from ._sensitivity import (
    PARAMETERS,
    SENSITIVITY_TERMS,
    sensitivities,
    worst_case_sensitivities,
)
from ._vertical import (
    THETA_METHODS,
    Tilt,
    gamma,
    gamma_great_circle,
    gamma_second_order,
    max_tilt,
    theta,
    tilt,
)

from ._io import LOG_FORMATS, PLATFORMS, ChannelError, replay, simulate
from ._campaign import replay_many
from ._gravimetry import gravity, gravity_crossovers


__all__ = [
    "__version__",
    # gravity and the ellipsoid
    "ELLIPSOIDS",
    "GRAVITY_MODELS",
    "Radii",
    "radii",
    "Geodetic",
    "geodetic_to_ecef",
    "ecef_to_geodetic",
    "normal_gravity",
    "gravity_vector",
    # motion
    "D_MODELS",
    "EOTVOS_MODELS",
    "NavState",
    "PaperMotion",
    "DTerms",
    "paper_to_ned",
    "ned_to_paper",
    "d_terms",
    "d_terms_paper",
    "eotvos",
    "specific_force",
    # sensitivities and budgets
    "PARAMETERS",
    "SENSITIVITY_TERMS",
    "sensitivities",
    "worst_case_sensitivities",
    "ALLOCATION_RULES",
    "Allocation",
    "allocate",
    "TRIAD_MODELS",
    "sigma_triad",
    "orientation_function",
    # vertical
    "THETA_METHODS",
    "Tilt",
    "theta",
    "tilt",
    "gamma",
    "gamma_great_circle",
    "gamma_second_order",
    "max_tilt",
    # calibration
    "AxisModel",
    "TwoPositionSigma",
    "two_position",
    "two_position_sigma",
    # streaming
    "COMPENSATED_FIELDS",
    "Compensator",
    "AlignmentEstimator",
    # MCAP logs (the command-line tool's replay and simulator)
    "PLATFORMS",
    "LOG_FORMATS",
    "ChannelError",
    "replay",
    "replay_many",
    "gravity",
    "gravity_crossovers",
    "simulate",
]
