//! Quantities with unit suffixes on the command line: the one parser every flag uses.
//!
//! A value is a number followed, optionally and with or without a space, by a unit symbol:
//! `0.1mrad`, `5e-5 g`, `78m/s`, `1mGal`. It is converted to SI (rad, m/s², m/s, m, rad/s,
//! dimensionless). A bare number takes the flag's documented default unit. A unit of the wrong
//! kind (`--speed 3mrad`) or an unknown one is rejected with a message listing the accepted
//! units (clap turns it into one `error:` line, exit 2).
//!
//! | quantity | SI | units |
//! | --- | --- | --- |
//! | angle | rad | `rad`, `mrad`, `urad` (`µrad`), `deg` (`°`), `arcmin`, `arcsec` |
//! | acceleration | m/s² | `m/s2` (`m/s^2`, `m/s²`), `g` (9.80665 m/s²), `mg`, `ug` (`µg`), `Gal`, `mGal`, `uGal` |
//! | speed | m/s | `m/s`, `km/h`, `kn` (1852 m/h) |
//! | length | m | `m`, `km` |
//! | angular rate | rad/s | `rad/s`, `deg/s`, `deg/h` |
//! | ratio | 1 | `ppm`, `%` (bare number: the plain ratio) |

use std::f64::consts::PI;
use std::fmt;

pub use accalign_core::gravity::{MGAL_MPS2, STANDARD_GRAVITY_MPS2};

/// The kind of a quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// Angle (SI: rad).
    Angle,
    /// Acceleration (SI: m/s²).
    Acceleration,
    /// Speed (SI: m/s).
    Speed,
    /// Length (SI: m).
    Length,
    /// Angular rate (SI: rad/s).
    AngularRate,
    /// Dimensionless ratio (SI: 1).
    Ratio,
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Quantity::Angle => "an angle",
            Quantity::Acceleration => "an acceleration",
            Quantity::Speed => "a speed",
            Quantity::Length => "a length",
            Quantity::AngularRate => "an angular rate",
            Quantity::Ratio => "a dimensionless ratio",
        })
    }
}

/// One unit: its symbols (first = canonical), kind and size in SI.
struct Unit {
    symbols: &'static [&'static str],
    quantity: Quantity,
    si: f64,
}

const fn unit(symbols: &'static [&'static str], quantity: Quantity, si: f64) -> Unit {
    Unit {
        symbols,
        quantity,
        si,
    }
}

const G0: f64 = STANDARD_GRAVITY_MPS2;

/// Every unit known. Symbols are matched exactly (case matters: `mg` ≠ `mGal`), except that
/// `mgal`, `ugal`, `gal` are accepted for the Gal family.
const UNITS: &[Unit] = &[
    unit(&["rad"], Quantity::Angle, 1.0),
    unit(&["mrad"], Quantity::Angle, 1e-3),
    unit(&["urad", "µrad", "μrad"], Quantity::Angle, 1e-6),
    unit(&["deg", "°"], Quantity::Angle, PI / 180.0),
    unit(&["arcmin", "'"], Quantity::Angle, PI / 10_800.0),
    unit(&["arcsec", "\""], Quantity::Angle, PI / 648_000.0),
    unit(&["m/s2", "m/s^2", "m/s²"], Quantity::Acceleration, 1.0),
    unit(&["g"], Quantity::Acceleration, G0),
    unit(&["mg"], Quantity::Acceleration, 1e-3 * G0),
    unit(&["ug", "µg", "μg"], Quantity::Acceleration, 1e-6 * G0),
    unit(&["Gal", "gal"], Quantity::Acceleration, 1e-2),
    unit(&["mGal", "mgal"], Quantity::Acceleration, MGAL_MPS2),
    unit(&["uGal", "ugal", "µGal"], Quantity::Acceleration, 1e-8),
    unit(&["m/s"], Quantity::Speed, 1.0),
    unit(&["km/h", "kmh"], Quantity::Speed, 1.0 / 3.6),
    unit(&["kn", "kt"], Quantity::Speed, 1852.0 / 3600.0),
    unit(&["m"], Quantity::Length, 1.0),
    unit(&["km"], Quantity::Length, 1000.0),
    unit(&["rad/s"], Quantity::AngularRate, 1.0),
    unit(&["deg/s"], Quantity::AngularRate, PI / 180.0),
    unit(&["deg/h"], Quantity::AngularRate, PI / 180.0 / 3600.0),
    unit(&["ppm"], Quantity::Ratio, 1e-6),
    unit(&["%"], Quantity::Ratio, 1e-2),
];

fn find(symbol: &str) -> Option<&'static Unit> {
    UNITS.iter().find(|u| u.symbols.contains(&symbol))
}

/// The canonical symbols of every unit of `q`, comma separated.
pub fn units_of(q: Quantity) -> String {
    let names: Vec<&str> = UNITS
        .iter()
        .filter(|u| u.quantity == q)
        .map(|u| u.symbols[0])
        .collect();
    names.join(", ")
}

/// The size in SI of the unit `symbol`, which must be of kind `q`.
pub fn unit_size(symbol: &str, q: Quantity) -> Result<f64, String> {
    match find(symbol) {
        Some(u) if u.quantity == q => Ok(u.si),
        Some(u) => Err(format!(
            "'{symbol}' is a unit of {}, but {q} is expected (units: {})",
            u.quantity,
            units_of(q)
        )),
        None => Err(format!(
            "unknown unit '{symbol}' for {q} (units: {})",
            units_of(q)
        )),
    }
}

/// Splits `text` into its longest leading number and the rest (trimmed).
fn split_number(text: &str) -> Option<(f64, &str)> {
    let text = text.trim();
    text.char_indices()
        .map(|(i, c)| i + c.len_utf8())
        .rev()
        .find_map(|end| {
            let number = text[..end].trim_end().parse::<f64>().ok()?;
            Some((number, text[end..].trim()))
        })
}

/// Parses `text` as a quantity of kind `q`, returning its SI value; a bare number is in the
/// unit `default_unit` (a symbol of kind `q`, or `""` for SI). Non-finite numbers are rejected.
pub fn parse(text: &str, q: Quantity, default_unit: &str) -> Result<f64, String> {
    let Some((number, symbol)) = split_number(text) else {
        return Err(format!(
            "'{text}' is not a number with an optional unit ({q}: {})",
            units_of(q)
        ));
    };
    if !number.is_finite() {
        return Err(format!("'{text}' is not a finite number"));
    }
    let symbol = if symbol.is_empty() {
        default_unit
    } else {
        symbol
    };
    if symbol.is_empty() {
        return Ok(number);
    }
    Ok(number * unit_size(symbol, q)?)
}

/// [`parse`] that also requires the value to be ≥ 0 (a sigma, an allowed error).
pub fn parse_non_negative(text: &str, q: Quantity, default_unit: &str) -> Result<f64, String> {
    let v = parse(text, q, default_unit)?;
    if v < 0.0 {
        return Err(format!("'{text}' must not be negative"));
    }
    Ok(v)
}

/// [`parse`] that also requires the value to be > 0.
pub fn parse_positive(text: &str, q: Quantity, default_unit: &str) -> Result<f64, String> {
    let v = parse(text, q, default_unit)?;
    if v <= 0.0 {
        return Err(format!("'{text}' must be positive"));
    }
    Ok(v)
}

/// `n` comma-separated plain numbers, e.g. a direction `1,1,1`.
pub fn parse_numbers<const N: usize>(text: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(format!(
            "expected {N} comma-separated numbers, got '{text}'"
        ));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("'{p}' in '{text}' is not a finite number"))?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-15 * b.abs().max(1e-300)
    }

    #[test]
    fn converts_every_suffix_to_si() {
        let cases = [
            ("0.1mrad", Quantity::Angle, 1e-4),
            ("1 arcmin", Quantity::Angle, PI / 10_800.0),
            ("3600arcsec", Quantity::Angle, PI / 180.0),
            ("90", Quantity::Angle, PI / 2.0), // default deg below
            ("5e-5g", Quantity::Acceleration, 5e-5 * G0),
            ("1mGal", Quantity::Acceleration, 1e-5),
            ("2 mg", Quantity::Acceleration, 2e-3 * G0),
            ("50ug", Quantity::Acceleration, 50e-6 * G0),
            ("0.01m/s2", Quantity::Acceleration, 0.01),
            ("36km/h", Quantity::Speed, 10.0),
            ("1kn", Quantity::Speed, 1852.0 / 3600.0),
            ("78m/s", Quantity::Speed, 78.0),
            ("2km", Quantity::Length, 2000.0),
            ("15deg/h", Quantity::AngularRate, 15.0 * PI / 180.0 / 3600.0),
            ("100ppm", Quantity::Ratio, 1e-4),
        ];
        for (text, q, want) in cases {
            let got = parse(text, q, "deg")
                .or_else(|_| parse(text, q, "m/s2"))
                .unwrap();
            assert!(close(got, want), "{text}: {got} vs {want}");
        }
    }

    #[test]
    fn rejects_unknown_and_wrong_kind_units() {
        let e = parse("3furlongs", Quantity::Length, "m").unwrap_err();
        assert!(
            e.contains("unknown unit 'furlongs'") && e.contains("m, km"),
            "{e}"
        );
        let e = parse("3mrad", Quantity::Speed, "m/s").unwrap_err();
        assert!(e.contains("'mrad' is a unit of an angle"), "{e}");
        assert!(parse("abc", Quantity::Angle, "rad").is_err());
        assert!(parse("inf", Quantity::Angle, "rad").is_err());
        assert!(parse_non_negative("-1mGal", Quantity::Acceleration, "mGal").is_err());
        assert!(parse_positive("0", Quantity::Speed, "m/s").is_err());
    }

    #[test]
    fn numbers_lists() {
        assert_eq!(parse_numbers::<3>("1, 0,-2").unwrap(), [1.0, 0.0, -2.0]);
        assert!(parse_numbers::<3>("1,2").is_err());
        assert!(parse_numbers::<3>("1,x,2").is_err());
    }
}
