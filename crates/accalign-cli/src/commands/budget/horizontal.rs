//! `accalign budget horizontal`: the largest tilt ε of the vertical accelerometer for which the
//! horizontal-force error Γ = ε |f_h| stays below a threshold (theory §7;
//! [`accalign_core::vertical`]).

use accalign_core::WGS84;
use accalign_core::gravity::somigliana_mps2;
use accalign_core::vertical::{
    gamma_great_circle_mps2, gamma_second_order_mps2, horizontal_force_great_circle_mps2,
    is_negligible, max_tilt_great_circle_rad,
};
use clap::Args;
use serde::Serialize;

use super::{Table, emit};
use crate::cli::Format;
use crate::error::{Error, Result};
use crate::units::{self, MGAL_MPS2, Quantity};

/// Long help of `accalign budget horizontal`.
pub const HORIZONTAL_ABOUT: &str = "\
A vertical accelerometer tilted by ε also reads the horizontal specific force f_h: the error is \
Γ = ε |f_h| (theory §7). In unaccelerated level flight on a great circle only the Coriolis part \
remains, |f_h| = 2 Ω V |sin φ|, so Γ ≈ 2 Ω V ε |sin φ|, largest at the pole. This prints |f_h|, \
the largest tilt ε_max = Γ_allowed / |f_h| for which Γ stays below --allowed, and, with --tilt, \
Γ at that tilt (and the second-order term g ε²/2) and whether it is negligible (conclusion 5). \
Paper example: V = 78 m/s, φ = 90°, ε = 2.9e-4 rad, Ω = 7.3e-5 rad/s gives Γ = 0.330 mGal; \
1 mGal allows ≈ 3.0 arcmin. For accelerated flight or flight along a parallel use the general \
Γ = ε sqrt((gζ + D1)² + (gη + D2)²) (accalign budget motion prints D1, D2 sensitivities).";

/// Arguments of `accalign budget horizontal`.
#[derive(Args, Debug)]
pub struct HorizontalArgs {
    /// Ground speed V (speed: m/s (default unit), km/h, kn).
    #[arg(long, allow_hyphen_values = true, value_name = "SPEED", value_parser = |s: &str| units::parse_non_negative(s, Quantity::Speed, "m/s"))]
    pub speed: f64,
    /// Geodetic latitude φ (angle: deg (default unit), rad, mrad, arcmin, arcsec).
    #[arg(long, value_name = "ANGLE", allow_hyphen_values = true, value_parser = |s: &str| units::parse(s, Quantity::Angle, "deg"))]
    pub lat: f64,
    /// Allowed Γ (acceleration: mGal (default unit), uGal, m/s2, mg, ug, g).
    #[arg(long, allow_hyphen_values = true, value_name = "ACCEL", default_value = "1mGal", value_parser = |s: &str| units::parse_non_negative(s, Quantity::Acceleration, "mGal"))]
    pub allowed: f64,
    /// A tilt to evaluate Γ at (angle: arcmin (default unit), arcsec, deg, rad, mrad, urad).
    #[arg(long, allow_hyphen_values = true, value_name = "ANGLE", value_parser = |s: &str| units::parse_non_negative(s, Quantity::Angle, "arcmin"))]
    pub tilt: Option<f64>,
    /// Earth rotation rate Ω (angular rate: rad/s (default unit), deg/h, deg/s) [default:
    /// WGS-84 7.292115e-5 rad/s; the paper uses 7.3e-5].
    #[arg(long, allow_hyphen_values = true, value_name = "RATE", value_parser = |s: &str| units::parse_positive(s, Quantity::AngularRate, "rad/s"))]
    pub earth_rate: Option<f64>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// Γ at a given tilt.
#[derive(Clone, Debug, Serialize)]
pub struct AtTilt {
    /// ε (rad).
    pub tilt_rad: f64,
    /// Γ = ε |f_h| (m/s²).
    pub gamma_mps2: f64,
    /// g ε²/2 (m/s²), the second-order tilt error of the vertical channel.
    pub second_order_mps2: f64,
    /// Γ ≤ allowed.
    pub negligible: bool,
}

/// The report.
#[derive(Clone, Debug, Serialize)]
pub struct HorizontalReport {
    /// V (m/s).
    pub speed_mps: f64,
    /// φ (rad).
    pub lat_rad: f64,
    /// Ω used (rad/s).
    pub earth_rate_radps: f64,
    /// Γ allowed (m/s²).
    pub allowed_mps2: f64,
    /// |f_h| = 2 Ω V |sin φ| (m/s²).
    pub horizontal_force_mps2: f64,
    /// ε_max (rad); null when |f_h| = 0 (no tilt makes an error).
    pub max_tilt_rad: Option<f64>,
    /// Γ at `--tilt`.
    pub at_tilt: Option<AtTilt>,
}

/// Runs `accalign budget horizontal`.
pub fn run(args: &HorizontalArgs) -> Result<()> {
    if args.lat.abs() > std::f64::consts::FRAC_PI_2 {
        return Err(Error::usage(format!(
            "--lat {}° is outside [-90°, 90°]",
            args.lat.to_degrees()
        )));
    }
    let omega = args.earth_rate.unwrap_or(WGS84.omega_radps);
    let fh = horizontal_force_great_circle_mps2(omega, args.speed, args.lat);
    let max_tilt = max_tilt_great_circle_rad(args.allowed, omega, args.speed, args.lat)
        .map_err(|e| Error::usage(e.to_string()))?;
    let g = somigliana_mps2(&WGS84, args.lat);
    let at_tilt = args.tilt.map(|eps| {
        let gamma = gamma_great_circle_mps2(eps, omega, args.speed, args.lat);
        AtTilt {
            tilt_rad: eps,
            gamma_mps2: gamma,
            second_order_mps2: gamma_second_order_mps2(eps, g),
            negligible: is_negligible(gamma, args.allowed),
        }
    });
    let report = HorizontalReport {
        speed_mps: args.speed,
        lat_rad: args.lat,
        earth_rate_radps: omega,
        allowed_mps2: args.allowed,
        horizontal_force_mps2: fh,
        max_tilt_rad: max_tilt.is_finite().then_some(max_tilt),
        at_tilt,
    };
    emit(args.format, &report, || render(&report))
}

fn tilt_cells(rad: f64) -> [String; 3] {
    [
        format!("{rad:.4e} rad"),
        format!("{:.4} arcmin", rad.to_degrees() * 60.0),
        format!("{:.2} arcsec", rad.to_degrees() * 3600.0),
    ]
}

fn render(r: &HorizontalReport) -> String {
    let mut out = format!(
        "Horizontal-force error Γ (theory §7): V = {} m/s, φ = {}°, Ω = {:.6e} rad/s, allowed Γ = {} mGal\n",
        r.speed_mps,
        r.lat_rad.to_degrees(),
        r.earth_rate_radps,
        r.allowed_mps2 / MGAL_MPS2
    );
    let mut t = Table::with_text_columns(&[1, 2, 3]);
    t.row([
        "|f_h| = 2ΩV|sin φ|".to_owned(),
        format!("{:.6e} m/s²", r.horizontal_force_mps2),
        format!("{:.3} mGal", r.horizontal_force_mps2 / MGAL_MPS2),
        String::new(),
    ]);
    match r.max_tilt_rad {
        Some(eps) => {
            let [a, b, c] = tilt_cells(eps);
            t.row(["largest tilt ε_max".to_owned(), a, b, c]);
        }
        None => t.row(["largest tilt ε_max", "unlimited (|f_h| = 0)", "", ""]),
    }
    if let Some(a) = &r.at_tilt {
        let [x, y, z] = tilt_cells(a.tilt_rad);
        t.row(["tilt ε".to_owned(), x, y, z]);
        t.row([
            "Γ = ε |f_h|".to_owned(),
            format!("{:.6e} m/s²", a.gamma_mps2),
            format!("{:.4} mGal", a.gamma_mps2 / MGAL_MPS2),
            if a.negligible {
                "≤ allowed: negligible".to_owned()
            } else {
                "> allowed".to_owned()
            },
        ]);
        t.row([
            "second order g ε²/2".to_owned(),
            format!("{:.4e} m/s²", a.second_order_mps2),
            format!("{:.4} mGal", a.second_order_mps2 / MGAL_MPS2),
            String::new(),
        ]);
    }
    out.push_str(&t.render("  "));
    out
}
