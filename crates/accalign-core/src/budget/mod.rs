//! Error budgets: how good the instruments and the navigation data must be.
//!
//! * [`triad`]: the triad's total direction error σ(γ) from σ_sa, σ_a0, σ_a1 (theory §4);
//! * [`allocation`]: allowed navigation-parameter errors for an allowed |δD| (theory §8);
//! * `optimal` (std): the weighted-log-utility optimum over a flight envelope (theory §8).

pub mod allocation;
#[cfg(feature = "std")]
pub mod optimal;
pub mod triad;
