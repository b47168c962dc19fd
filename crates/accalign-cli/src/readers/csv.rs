//! Plain CSV IMU logs: one sample per line, `t,ax,ay,az` or `t,ax,ay,az,gx,gy,gz`.
//!
//! * `t` in seconds (≥ 0), the specific force `ax, ay, az` in m/s² (or the unit given with
//!   `--accel-unit`), the optional angular rate `gx, gy, gz` in rad/s (or `--gyro-unit`).
//! * An optional header line names the columns (`t,ax,ay,az[,gx,gy,gz]`, any order, extra
//!   columns ignored); without one the columns are taken in that order.
//! * Lines starting with `#` and blank lines are skipped; the separator is a comma.
//! * The vectors are in the axes given with `--axes` (default FRD) and converted to FRD.

use std::io::BufRead;
use std::path::Path;

use super::{ImuRecord, SensorAxes, TextLines, seconds_to_ns};
use crate::error::Result;

/// How to read a CSV file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CsvOptions {
    /// Axes of the vectors.
    pub axes: SensorAxes,
    /// m/s² per unit of the acceleration columns.
    pub accel_scale: f64,
    /// rad/s per unit of the angular-rate columns.
    pub gyro_scale: f64,
}

impl Default for CsvOptions {
    fn default() -> Self {
        Self {
            axes: SensorAxes::Frd,
            accel_scale: 1.0,
            gyro_scale: 1.0,
        }
    }
}

/// Column indexes of `t`, the accelerations and (optionally) the rates.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Columns {
    t: usize,
    accel: [usize; 3],
    gyro: Option<[usize; 3]>,
}

impl Columns {
    const POSITIONAL: Self = Self {
        t: 0,
        accel: [1, 2, 3],
        gyro: Some([4, 5, 6]),
    };

    /// From a header line, or `None` if the line is data (its first field is a number).
    fn from_header(line: &str) -> Option<std::result::Result<Self, String>> {
        let names: Vec<String> = line.split(',').map(|s| s.trim().to_lowercase()).collect();
        if names.first().is_some_and(|n| n.parse::<f64>().is_ok()) {
            return None;
        }
        let at = |n: &str| names.iter().position(|x| x == n);
        let need = |n: &str| {
            at(n).ok_or_else(|| format!("the header has no column '{n}' (needs t,ax,ay,az)"))
        };
        let build = || -> std::result::Result<Self, String> {
            let gyro = match (at("gx"), at("gy"), at("gz")) {
                (Some(x), Some(y), Some(z)) => Some([x, y, z]),
                _ => None,
            };
            Ok(Self {
                t: need("t")?,
                accel: [need("ax")?, need("ay")?, need("az")?],
                gyro,
            })
        };
        Some(build())
    }
}

/// A CSV file being read sample by sample.
pub struct CsvReader {
    lines: TextLines,
    columns: Option<Columns>,
    opts: CsvOptions,
    done: bool,
}

impl CsvReader {
    /// Opens `path` (exit 66 if it cannot be read).
    pub fn open(path: &Path, opts: CsvOptions) -> Result<Self> {
        Ok(Self::with_lines(TextLines::open(path, '#')?, opts))
    }

    /// Reads CSV text from `reader`, naming it `name` in errors.
    pub fn from_reader(name: &Path, reader: Box<dyn BufRead + Send>, opts: CsvOptions) -> Self {
        Self::with_lines(TextLines::new(name, reader, '#'), opts)
    }

    fn with_lines(lines: TextLines, opts: CsvOptions) -> Self {
        Self {
            lines,
            columns: None,
            opts,
            done: false,
        }
    }

    /// The next data line, having consumed a header if it is the first line.
    fn next_data_line(&mut self) -> Result<Option<String>> {
        while let Some(text) = self.lines.next_line()? {
            if self.columns.is_none() {
                match Columns::from_header(&text) {
                    Some(Ok(c)) => {
                        self.columns = Some(c);
                        continue;
                    }
                    Some(Err(e)) => return Err(self.lines.error(&e)),
                    None => self.columns = Some(Columns::POSITIONAL),
                }
            }
            return Ok(Some(text));
        }
        Ok(None)
    }

    fn record(&self, text: &str) -> Result<ImuRecord> {
        let c = self.columns.unwrap_or(Columns::POSITIONAL);
        let fields: Vec<&str> = text.split(',').map(str::trim).collect();
        let num = |i: usize| -> Result<f64> {
            let f = fields.get(i).ok_or_else(|| {
                self.lines.error(&format!(
                    "expected at least {} fields, found {}",
                    i + 1,
                    fields.len()
                ))
            })?;
            f.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| self.lines.error(&format!("'{f}' is not a finite number")))
        };
        let t_ns = seconds_to_ns(num(c.t)?, &|| self.lines.place())?;
        let a = [num(c.accel[0])?, num(c.accel[1])?, num(c.accel[2])?];
        // Positional files may stop after az: no rates then.
        let gyro = match c.gyro {
            Some(g) if c != Columns::POSITIONAL || fields.len() > 4 => {
                [num(g[0])?, num(g[1])?, num(g[2])?]
            }
            _ => [0.0; 3],
        };
        let (sa, sg) = (self.opts.accel_scale, self.opts.gyro_scale);
        Ok(ImuRecord {
            t_ns,
            f_mps2: self.opts.axes.to_frd(a.map(|v| v * sa)),
            omega_radps: self.opts.axes.to_frd(gyro.map(|v| v * sg)),
        })
    }
}

impl Iterator for CsvReader {
    type Item = Result<ImuRecord>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let item = match self.next_data_line() {
            Ok(Some(line)) => self.record(&line),
            Ok(None) => {
                self.done = true;
                return None;
            }
            Err(e) => Err(e),
        };
        if item.is_err() {
            self.done = true;
        }
        Some(item)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str, opts: CsvOptions) -> Result<Vec<ImuRecord>> {
        let reader = Box::new(std::io::Cursor::new(text.as_bytes().to_vec()));
        CsvReader::from_reader(Path::new("test.csv"), reader, opts).collect()
    }

    #[test]
    fn header_positional_and_axes() {
        let r = read("# x\nt,az,ay,ax\n0.5,-9.8,0,1\n", CsvOptions::default()).unwrap();
        assert_eq!(r[0].t_ns, 500_000_000);
        assert_eq!(r[0].f_mps2.to_array(), [1.0, 0.0, -9.8]);
        let opts = CsvOptions {
            axes: SensorAxes::Flu,
            accel_scale: 9.80665,
            ..Default::default()
        };
        let r = read("0,0,0,1\n0.01,0,0,1,0.1,0,0\n", opts).unwrap();
        assert_eq!(r.len(), 2);
        assert!((r[0].f_mps2.z() + 9.80665).abs() < 1e-12);
        assert_eq!(r[1].omega_radps.x(), 0.1);
    }

    #[test]
    fn bad_lines_are_data_errors_with_the_line() {
        let e = read("t,ax,ay,az\n0,1,2\n", CsvOptions::default()).unwrap_err();
        assert_eq!(e.exit_code(), 65);
        assert!(e.message().contains("line 2"), "{e}");
        let e = read("time,ax\n", CsvOptions::default()).unwrap_err();
        assert!(e.message().contains("no column 't'"), "{e}");
        let e = read("-1,0,0,9.8\n", CsvOptions::default()).unwrap_err();
        assert!(e.message().contains("non-negative"), "{e}");
    }
}
