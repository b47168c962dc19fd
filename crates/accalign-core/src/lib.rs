//! # accalign-core
//!
//! The physics of strapdown compensation of an accelerometer triad on a moving base, after
//! "Alignment of accelerometer measuring axes when placed on a moving base" (Visnyk NAU, 2006,
//! No. 4) as rebuilt in the project's `docs/theory.md`, with the frames and signs of `docs/conventions.md`.
//!
//! | module | content | docs/theory.md |
//! | --- | --- | --- |
//! | [`frames`] | frame-typed vectors and rotations (NED, ENU, body FRD, FLU, ECEF) | conventions §1 |
//! | [`earth`] | WGS-84 / GRS80, radii M and N, geocentric radius and latitude, ξ | §0, §5.3, §6.1 |
//! | [`gravity`] | Somigliana, closed-form normal gravity at height, eqs. (8), (9), g^n | §6.2, §6.2a |
//! | [`motion`] | navigation state, paper parameters, D^n exact / Harlan / spherical / geocentric, Eötvös, f^n; the exact D^n of eight samples at once ([`motion::lanes`]) | §5, §6 |
//! | [`sensitivity`] | analytic ∂D/∂p, ∂D1/∂p, ∂D2/∂p | §8 |
//! | [`budget`] | allowed-error allocation (§8), triad direction error σ(γ) (§4) | §4, §8 |
//! | [`sensor`] | single-axis model, triad error model | §1, conventions §3 |
//! | [`calibration`] | two-position calibration, null-orientation accuracy | §2 |
//! | `calibration_multi` (std) | multi-position calibration: bias, scale factors, non-orthogonality from static poses, bounded Gauss–Newton | conventions §3 |
//! | [`vertical`] | apparent-vertical angle θ, Γ | §3, §7 |
//! | [`alignment`] | bias, misalignment, scale estimation from compensated readings | §9, conventions §3, §5 |
//! | [`compensate`] | streaming compensator | §9, conventions §1 |
//! | [`mounting`] | the IMU's mounting from its specific force: Wahba's fit, the 24 axis-aligned rotations | §13 |
//! | [`names`] | the names of the model choices (`Named`, `FromStr`) | conventions §7 |
//!
//! Everything is SI (m, s, rad, m/s, m/s²) and `no_std` without allocation; the
//! clarabel-based solvers ([`solve`]) need the `std` feature.

#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod alignment;
pub mod budget;
pub mod calibration;
#[cfg(feature = "std")]
pub mod calibration_multi;
pub mod compensate;
pub mod earth;
pub mod frames;
pub mod fusion;
pub mod gravity;
pub mod lsq;
pub mod math;
pub mod motion;
pub mod mounting;
pub mod names;
pub mod sensitivity;
pub mod sensor;
#[cfg(feature = "std")]
pub mod solve;
pub mod transfer;
pub mod vertical;

pub use earth::{Ellipsoid, GRS80, WGS84};
pub use frames::{Body, Ecef, Enu, Flu, Frame, Ned, Rotation, Vector};
