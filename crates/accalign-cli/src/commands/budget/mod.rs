//! `accalign budget triad|motion|horizontal`: error budgets from the core (theory §4, §7, §8),
//! printed as a table or, with `--format json`, as one JSON document. Every quantity flag takes a
//! unit suffix ([`crate::units`]); an unknown or wrong-kind unit is a usage error (exit 2).

pub mod horizontal;
pub mod motion;
pub mod triad;

use clap::{Args, Subcommand};
use serde::Serialize;

use super::Context;
use crate::cli::Format;
use crate::error::{Error, Result, write_stdout};

/// Long help of `accalign budget`.
pub const BUDGET_ABOUT: &str = "\
Error budgets of the paper, with physical models and the paper's own numbers:

  triad       the triad's total direction error σ from σ_sa, σ_a0, σ_a1 (theory §4): at a \
direction, and σ_min/σ_max with where they occur; --paper adds the paper-compatible P1.
  motion      sensitivities of D, D1, D2 to the navigation parameters and the allowed \
measurement errors for an allowed |δD| (theory §8): single, equal worst-case, equal RSS and the \
optimal weighted allocation, as the worst case over a flight envelope.
  horizontal  the largest tilt of the vertical accelerometer for which Γ = ε |f_h| stays below \
a threshold at a speed and latitude (theory §7).

Quantities take unit suffixes: angles rad, mrad, urad, deg, arcmin, arcsec; accelerations \
m/s2, g, mg, ug, Gal, mGal, uGal; speeds m/s, km/h, kn; lengths m, km; angular rates rad/s, \
deg/s, deg/h; ratios ppm, %. A bare number takes the unit each flag documents.";

/// Arguments of `accalign budget`.
#[derive(Args, Debug)]
pub struct BudgetArgs {
    /// Which budget.
    #[command(subcommand)]
    pub command: BudgetCommand,
}

/// The budgets.
#[derive(Subcommand, Debug)]
pub enum BudgetCommand {
    /// Total direction error of a triad of accelerometers (theory §4).
    #[command(long_about = triad::TRIAD_ABOUT)]
    Triad(triad::TriadArgs),
    /// Allowed navigation-parameter errors for an allowed error of D (theory §8).
    #[command(long_about = motion::MOTION_ABOUT)]
    Motion(motion::MotionArgs),
    /// Largest tilt for which the horizontal-force error Γ stays below a threshold (theory §7).
    #[command(long_about = horizontal::HORIZONTAL_ABOUT)]
    Horizontal(horizontal::HorizontalArgs),
}

/// Runs `accalign budget …`.
pub fn run(_ctx: &Context, args: &BudgetArgs) -> Result<()> {
    match &args.command {
        BudgetCommand::Triad(a) => triad::run(a),
        BudgetCommand::Motion(a) => motion::run(a),
        BudgetCommand::Horizontal(a) => horizontal::run(a),
    }
}

/// Prints `report` as JSON, or `text()` as the table.
fn emit<T: Serialize>(format: Format, report: &T, text: impl FnOnce() -> String) -> Result<()> {
    let out = match format {
        Format::Text => text(),
        Format::Json => {
            serde_json::to_string_pretty(report)
                .map_err(|e| Error::internal(format!("serialising the budget: {e}")))?
                + "\n"
        }
    };
    write_stdout(&out)
}

/// A text table with aligned columns: the first (and any named text column) left-aligned, the
/// others right-aligned.
#[derive(Default)]
struct Table {
    rows: Vec<Vec<String>>,
    text_columns: Vec<usize>,
}

impl Table {
    /// A table whose `columns` (besides the first) hold text and are left-aligned.
    fn with_text_columns(columns: &[usize]) -> Self {
        Self {
            rows: Vec::new(),
            text_columns: columns.to_vec(),
        }
    }

    fn row<S: Into<String>>(&mut self, cells: impl IntoIterator<Item = S>) {
        self.rows.push(cells.into_iter().map(Into::into).collect());
    }

    fn render(&self, indent: &str) -> String {
        let cols = self.rows.iter().map(Vec::len).max().unwrap_or(0);
        let width: Vec<usize> = (0..cols)
            .map(|c| {
                self.rows
                    .iter()
                    .filter_map(|r| r.get(c))
                    .map(|s| s.chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let mut out = String::new();
        for r in &self.rows {
            let cells: Vec<String> = r
                .iter()
                .enumerate()
                .map(|(c, s)| {
                    let pad = " ".repeat(width[c] - s.chars().count());
                    if c == 0 || self.text_columns.contains(&c) {
                        format!("{s}{pad}")
                    } else {
                        format!("{pad}{s}")
                    }
                })
                .collect();
            out.push_str(indent);
            out.push_str(cells.join("  ").trim_end());
            out.push('\n');
        }
        out
    }
}

/// `x` with 4 significant digits in scientific notation, or `—` for `None`.
fn sci(x: Option<f64>) -> String {
    x.map_or_else(|| "—".to_owned(), |v| format!("{v:.4e}"))
}
