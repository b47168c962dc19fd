//! # accalign-py
//!
//! The native module `accalign._accalign` of the Python package `accalign` (conventions §7): a
//! thin pyo3 layer over `accalign-core`. The public API, its documentation and the argument
//! checking and NumPy broadcasting live in `python/accalign/`; this crate only
//!
//! * turns float64 arrays (one row per sample, one array per argument) into core types, calls
//!   the core and returns arrays ([`convert::map_rows`], which releases the GIL while it loops
//!   and splits large inputs over the available cores),
//! * wraps the core's streaming [`accalign_core::compensate::Compensator`] and
//!   [`accalign_core::alignment::AlignmentAccumulator`] as Python classes,
//! * runs the command-line tool's replay engine and simulator (`accalign-cli`) and returns
//!   their results as arrays ([`io`]),
//! * maps every core error to a Python `ValueError`, and every error of the tool to the
//!   exception of its exit class, in one place ([`error`]).
//!
//! | module | content |
//! | --- | --- |
//! | [`functions`] | vectorised gravity, radii, geodetic ↔ ECEF, D terms, Eötvös, specific force, sensitivities, allocation, triad σ, θ, Γ, two-position calibration |
//! | [`compensate`] | `Compensator` |
//! | [`alignment`] | `AlignmentEstimator` |
//! | [`convert`] | argument arrays ↔ core types, option names, attitude checks, the sample loop |
//! | [`io`] | `replay` and `simulate` (MCAP logs, through `accalign-cli`) |
//! | [`simd`] | runtime choice of AVX2 for the sample loops (the crate's only `unsafe`) |
//! | [`error`] | core errors → `ValueError`; tool errors → the exception of their exit class |

#![deny(unsafe_code)]
#![deny(missing_docs)]

pub mod alignment;
pub mod compensate;
pub mod convert;
pub mod error;
pub mod functions;
pub mod gravimetry;
pub mod io;
pub mod simd;

use pyo3::prelude::*;

/// The native module; import the package `accalign`, not this.
#[pymodule]
mod _accalign {
    #[pymodule_export]
    use crate::alignment::PyAlignmentEstimator;
    #[pymodule_export]
    use crate::compensate::PyCompensator;
    #[pymodule_export]
    use crate::error::ChannelError;
    #[pymodule_export]
    use crate::functions::{
        allocate, d_terms, ecef_to_geodetic, eotvos, gamma, gamma_great_circle, gamma_second_order,
        geodetic_to_ecef, gravity_vector, max_tilt, ned_to_paper, normal_gravity,
        orientation_function, paper_to_ned, radii, sensitivities, sigma_triad, specific_force,
        theta, tilt, two_position, two_position_sigma, worst_case_sensitivities,
    };
    #[pymodule_export]
    use crate::gravimetry::gravity_profiles;
    #[pymodule_export]
    use crate::io::{campaign_plan, campaign_table, replay, simulate};
    use accalign_cli::replay::Platform;
    use accalign_cli::simulate::writer::Format as LogFormat;
    use accalign_core::gravity::GravityModel;
    use accalign_core::motion::DModel;
    use accalign_core::sensitivity::{HeightTerm, Parameter};

    use super::*;
    use crate::convert::names;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        // The names of every choice, from the core (conventions §7).
        m.add("PARAMETERS", names::<Parameter>())?;
        m.add("GRAVITY_MODELS", names::<GravityModel>())?;
        m.add("D_MODELS", names::<DModel>())?;
        m.add("HEIGHT_TERMS", names::<HeightTerm>())?;
        m.add("PLATFORMS", names::<Platform>())?;
        m.add("LOG_FORMATS", names::<LogFormat>())?;
        m.add(
            "COMPENSATED_FIELDS",
            crate::compensate::COMPENSATED_FIELDS.to_vec(),
        )?;
        m.add("ROTATION_TOL", crate::convert::ROTATION_TOL)?;
        m.add("MGAL_MPS2", accalign_core::gravity::MGAL_MPS2)?;
        m.add(
            "STANDARD_GRAVITY_MPS2",
            accalign_core::gravity::STANDARD_GRAVITY_MPS2,
        )?;
        Ok(())
    }
}
