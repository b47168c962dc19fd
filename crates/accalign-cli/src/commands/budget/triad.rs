//! `accalign budget triad`: the rms total direction error σ of a triad (theory §4,
//! [`accalign_core::budget::triad`]).

use accalign_core::budget::triad::{
    DirectionErrorModel, ExtremeOrientation, SigmaExtreme, TriadSigmas, direction_angles_rad,
    direction_error_rad, direction_error_range, orientation_function,
};
use accalign_core::frames::{Body, Vector};
use clap::{Args, ValueEnum};
use serde::Serialize;

use super::{Table, emit};
use crate::cli::Format;
use crate::error::{Error, Result};
use crate::units::{self, Quantity, STANDARD_GRAVITY_MPS2};

/// Long help of `accalign budget triad`.
pub const TRIAD_ABOUT: &str = "\
Rms total direction error σ of a triad of three orthogonal accelerometers (theory §4) from the \
rms misalignment σ_sa of each sensitive axis from its mark, the bias σ_a0 and the scale-factor \
error σ_a1, all independent: σ² = A + B F(γ), with F(γ) = 3(c1²c2² + c2²c3² + c3²c1²) of the \
direction cosines of the specific force (0 along an instrument axis, 1 on a cube diagonal).

Physical model (default, Monte-Carlo verified; σ_sa the rms total angle): \
σ² = σ_sa² + 2σ_a0² + (2σ_a1² − σ_sa²) F/3. With --model per-component (σ_sa the rms of each \
of its two components): σ² = 2σ_sa² + 2σ_a0² + (2/3)(σ_a1² − σ_sa²) F. --paper adds the \
paper-compatible P1, σ² = σ_sa² + 4σ_a0² + σ_a1² F, which reproduces the paper's printed 0.141 \
and 0.173 mrad for σ_sa = 0.1 mrad, σ_a0 = 5e-5 g, σ_a1 = 1e-4 (the physical values are 0.122 \
and 0.135 mrad; theory §4.2).

Prints σ at --direction (if given), σ_min and σ_max and where they occur.";

/// Which physical model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum PhysicalModel {
    /// σ_sa is the rms of the total misalignment angle (the paper's definition).
    #[default]
    TotalAngle,
    /// σ_sa is the rms of each of the two misalignment components.
    PerComponent,
}

/// Arguments of `accalign budget triad`.
#[derive(Args, Debug)]
pub struct TriadArgs {
    /// Rms misalignment of each sensitive axis from its mark (angle: rad (default unit), mrad,
    /// urad, deg, arcmin, arcsec), e.g. 0.1mrad.
    #[arg(long, allow_hyphen_values = true, value_name = "ANGLE", value_parser = |s: &str| units::parse_non_negative(s, Quantity::Angle, "rad"))]
    pub sigma_sa: f64,
    /// Rms bias (acceleration: g (default unit, 9.80665 m/s²), mg, ug, m/s2, Gal, mGal), e.g.
    /// 5e-5g; used as a fraction of g.
    #[arg(long, allow_hyphen_values = true, value_name = "ACCEL", value_parser = |s: &str| units::parse_non_negative(s, Quantity::Acceleration, "g"))]
    pub sigma_a0: f64,
    /// Rms scale-factor error (ratio: plain number (default), ppm, %), e.g. 1e-4 or 100ppm.
    #[arg(long, allow_hyphen_values = true, value_name = "RATIO", value_parser = |s: &str| units::parse_non_negative(s, Quantity::Ratio, ""))]
    pub sigma_a1: f64,
    /// Direction of the specific force in triad axes, X,Y,Z (any length, not zero), e.g. 1,1,1.
    #[arg(long, value_name = "X,Y,Z", value_parser = units::parse_numbers::<3>, allow_hyphen_values = true)]
    pub direction: Option<[f64; 3]>,
    /// The physical model's reading of σ_sa.
    #[arg(long, value_enum, default_value_t = PhysicalModel::TotalAngle)]
    pub model: PhysicalModel,
    /// Also give the paper-compatible formula P1 (reproduces the paper's 0.141/0.173 mrad).
    #[arg(long)]
    pub paper: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// σ at the requested direction.
#[derive(Clone, Debug, Serialize)]
pub struct AtDirection {
    /// Unit direction (triad axes).
    pub unit: [f64; 3],
    /// Angles γ_i to the three axes (deg).
    pub angles_deg: [f64; 3],
    /// Orientation function F (0 on an axis, 1 on a cube diagonal).
    pub orientation_function: f64,
    /// σ there (rad).
    pub sigma_rad: f64,
}

/// An extreme of σ.
#[derive(Clone, Debug, Serialize)]
pub struct Extreme {
    /// σ (rad).
    pub sigma_rad: f64,
    /// Where: `axis`, `cube_diagonal` or `everywhere`.
    pub location: &'static str,
    /// In words, with the angles.
    pub description: &'static str,
}

/// The result of one model.
#[derive(Clone, Debug, Serialize)]
pub struct ModelResult {
    /// Model name.
    pub model: &'static str,
    /// Its formula.
    pub formula: &'static str,
    /// σ at `--direction`.
    pub at_direction: Option<AtDirection>,
    /// σ_min.
    pub min: Extreme,
    /// σ_max.
    pub max: Extreme,
}

/// The report.
#[derive(Clone, Debug, Serialize)]
pub struct TriadReport {
    /// σ_sa (rad).
    pub sigma_sa_rad: f64,
    /// σ_a0 (fraction of g; g = 9.80665 m/s²).
    pub sigma_a0_g: f64,
    /// σ_a1 (dimensionless).
    pub sigma_a1: f64,
    /// One entry per model.
    pub models: Vec<ModelResult>,
}

fn describe(o: ExtremeOrientation) -> (&'static str, &'static str) {
    match o {
        ExtremeOrientation::Axis => ("axis", "f along an instrument axis, γ = (0°, 90°, 90°)"),
        ExtremeOrientation::CubeDiagonal => (
            "cube_diagonal",
            "f on a cube diagonal, every γ_i = 54.7356° or 125.2644°",
        ),
        ExtremeOrientation::Everywhere => ("everywhere", "σ does not depend on the orientation"),
    }
}

fn extreme(e: &SigmaExtreme) -> Extreme {
    let (location, description) = describe(e.orientation);
    Extreme {
        sigma_rad: e.sigma_rad,
        location,
        description,
    }
}

fn model_info(m: DirectionErrorModel) -> (&'static str, &'static str) {
    match m {
        DirectionErrorModel::PhysicalPerComponent => (
            "physical_per_component",
            "σ² = 2σ_sa² + 2σ_a0² + (2/3)(σ_a1² − σ_sa²) F",
        ),
        DirectionErrorModel::PaperP1 => ("paper_p1", "σ² = σ_sa² + 4σ_a0² + σ_a1² F"),
        _ => (
            "physical_total_angle",
            "σ² = σ_sa² + 2σ_a0² + (2σ_a1² − σ_sa²) F/3",
        ),
    }
}

fn evaluate(
    s: &TriadSigmas,
    m: DirectionErrorModel,
    dir: Option<&Vector<Body>>,
) -> Result<ModelResult> {
    let usage = |e: &dyn std::fmt::Display| Error::usage(e.to_string());
    let range = direction_error_range(s, m).map_err(|e| usage(&e))?;
    let at_direction = match dir {
        Some(d) => {
            let n = d.norm();
            Some(AtDirection {
                unit: d.to_array().map(|c| c / n),
                angles_deg: direction_angles_rad(d)
                    .map_err(|e| usage(&e))?
                    .map(f64::to_degrees),
                orientation_function: orientation_function(d).map_err(|e| usage(&e))?,
                sigma_rad: direction_error_rad(s, d, m).map_err(|e| usage(&e))?,
            })
        }
        None => None,
    };
    let (model, formula) = model_info(m);
    Ok(ModelResult {
        model,
        formula,
        at_direction,
        min: extreme(&range.min),
        max: extreme(&range.max),
    })
}

/// Runs `accalign budget triad`.
pub fn run(args: &TriadArgs) -> Result<()> {
    let sigmas = TriadSigmas {
        sigma_sa_rad: args.sigma_sa,
        sigma_a0_g: args.sigma_a0 / STANDARD_GRAVITY_MPS2,
        sigma_a1: args.sigma_a1,
    };
    let direction = args.direction.map(|[x, y, z]| Vector::<Body>::new(x, y, z));
    let physical = match args.model {
        PhysicalModel::TotalAngle => DirectionErrorModel::PhysicalTotalAngle,
        PhysicalModel::PerComponent => DirectionErrorModel::PhysicalPerComponent,
    };
    let mut models = vec![evaluate(&sigmas, physical, direction.as_ref())?];
    if args.paper {
        models.push(evaluate(
            &sigmas,
            DirectionErrorModel::PaperP1,
            direction.as_ref(),
        )?);
    }
    let report = TriadReport {
        sigma_sa_rad: sigmas.sigma_sa_rad,
        sigma_a0_g: sigmas.sigma_a0_g,
        sigma_a1: sigmas.sigma_a1,
        models,
    };
    emit(args.format, &report, || render(&report))
}

/// `rad` as mrad and arcsec.
fn angle_cells(rad: f64) -> [String; 2] {
    [
        format!("{:.6}", rad * 1e3),
        format!("{:.4}", rad.to_degrees() * 3600.0),
    ]
}

fn render(r: &TriadReport) -> String {
    let mut out = format!(
        "Triad direction error (theory §4): σ_sa = {:.4e} rad, σ_a0 = {:.4e} g, σ_a1 = {:.4e}\n",
        r.sigma_sa_rad, r.sigma_a0_g, r.sigma_a1
    );
    for m in &r.models {
        out.push_str(&format!("\n{}: {}\n", m.model, m.formula));
        let mut t = Table::with_text_columns(&[3]);
        t.row(["", "σ (mrad)", "σ (arcsec)", "where"]);
        if let Some(d) = &m.at_direction {
            let [a, b] = angle_cells(d.sigma_rad);
            let at = format!(
                "γ = ({:.2}°, {:.2}°, {:.2}°), F = {:.4}",
                d.angles_deg[0], d.angles_deg[1], d.angles_deg[2], d.orientation_function
            );
            t.row(["at direction".to_owned(), a, b, at]);
        }
        for (name, e) in [("σ_min", &m.min), ("σ_max", &m.max)] {
            let [a, b] = angle_cells(e.sigma_rad);
            t.row([name.to_owned(), a, b, e.description.to_owned()]);
        }
        out.push_str(&t.render("  "));
    }
    out
}
