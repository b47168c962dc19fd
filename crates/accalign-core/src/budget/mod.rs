//! Error budgets: how good the instruments and the navigation data must be.
//!
//! * [`triad`]: the triad's total direction error σ(γ) from σ_sa, σ_a0, σ_a1 (theory §4);
//! * [`allocation`]: allowed navigation-parameter errors for an allowed |δD| (theory §8).

pub mod allocation;
pub mod triad;
