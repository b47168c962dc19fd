//! The PSINS quantized strapdown-IMU text format (Gongmin Yan's PSINS toolbox), as in
//! `data/real/psins-lasergyro/lasergyro.imu` (see `data/real/README.md`).
//!
//! * Lines starting with `%` are comments; blank lines are skipped.
//! * Three header lines of six numbers each:
//!   1. `pitch0 roll0 yaw0` (deg), `VE0 VN0 VU0` (m/s) — the initial attitude, "maybe inaccurate";
//!   2. `lat0` (deg), `lon0` (deg), `h0` (m), `t0` (s), sampling interval (ms), `g` (m/s²);
//!   3. gyro scale (arcsec per count) ×3, accelerometer scale (µg·s per count) ×3.
//! * Then one sample per line: integer increments `dθx dθy dθz dvx dvy dvz` over one interval.
//!
//! Conversion: `ω = count · gf [arcsec] / Δt` (rad/s), `f = count · af · 1e-6 · g / Δt` (m/s²)
//! with the header's `g` as the µg unit (PSINS defines µg = 1e-6 · its g0 = 9.780327 m/s²; with
//! it the file's static |f| is 9.795484 m/s², 4 mGal below normal gravity, as documented).
//! Sample `i` is at `t0 + (i + 1) Δt`, the end of its increment interval. Body axes are
//! X right, Y forward, Z up ([`SensorAxes::Rfu`]); records are converted to FRD.

use std::io::BufRead;
use std::path::Path;

use super::{ImuRecord, SensorAxes, TextLines, seconds_to_ns};
use crate::error::{Error, Result};
use crate::msg::sample::GeoPosition;

/// The three header lines.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PsinsHeader {
    /// Initial pitch, roll, yaw (deg), as given (the format says "maybe inaccurate").
    pub attitude_deg: [f64; 3],
    /// Initial velocity east, north, up (m/s).
    pub velocity_enu_mps: [f64; 3],
    /// Position (WGS-84).
    pub position: GeoPosition,
    /// Time of the start of the first increment (s).
    pub t0_s: f64,
    /// Sampling interval (s).
    pub interval_s: f64,
    /// The file's g (m/s²), the unit of its µg.
    pub g_mps2: f64,
    /// Gyro scale (arcsec per count), x, y, z.
    pub gyro_arcsec_per_count: [f64; 3],
    /// Accelerometer scale (µg·s per count), x, y, z.
    pub accel_ug_s_per_count: [f64; 3],
}

/// The numbered, comment-skipping lines of a PSINS file.
struct RowSource {
    lines: TextLines,
}

impl RowSource {
    fn error(&self, what: &str) -> Error {
        self.lines.error(what)
    }

    /// The next non-comment line as six numbers, or `None` at the end.
    fn next_row(&mut self) -> Result<Option<[f64; 6]>> {
        match self.lines.next_line()? {
            Some(text) => self.six_numbers(&text).map(Some),
            None => Ok(None),
        }
    }

    fn six_numbers(&self, text: &str) -> Result<[f64; 6]> {
        let fields: Vec<&str> = text.split_whitespace().collect();
        if fields.len() != 6 {
            return Err(self.error(&format!("expected 6 numbers, found {}", fields.len())));
        }
        let mut out = [0.0; 6];
        for (o, f) in out.iter_mut().zip(&fields) {
            *o = f
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| self.error(&format!("'{f}' is not a finite number")))?;
        }
        Ok(out)
    }

    fn header(&mut self) -> Result<PsinsHeader> {
        let mut rows = [[0.0; 6]; 3];
        for (i, row) in rows.iter_mut().enumerate() {
            *row = self.next_row()?.ok_or_else(|| {
                self.error(&format!("the file ends before header line {}", i + 1))
            })?;
        }
        let [r1, r2, r3] = rows;
        let position = GeoPosition::from_degrees(r2[0], r2[1], r2[2])
            .map_err(|_| self.error(&format!("latitude {}° is outside [-90, 90]", r2[0])))?;
        let interval_s = r2[4] * 1e-3;
        if interval_s <= 0.0 {
            return Err(self.error("the sampling interval (header line 2, ms) must be > 0"));
        }
        if r2[5] <= 0.0 {
            return Err(self.error("g (header line 2, m/s^2) must be > 0"));
        }
        Ok(PsinsHeader {
            attitude_deg: [r1[0], r1[1], r1[2]],
            velocity_enu_mps: [r1[3], r1[4], r1[5]],
            position,
            t0_s: r2[3],
            interval_s,
            g_mps2: r2[5],
            gyro_arcsec_per_count: [r3[0], r3[1], r3[2]],
            accel_ug_s_per_count: [r3[3], r3[4], r3[5]],
        })
    }
}

/// A PSINS file being read sample by sample.
pub struct PsinsReader {
    rows: RowSource,
    header: PsinsHeader,
    index: u64,
    done: bool,
}

impl PsinsReader {
    /// Opens `path` and reads its header (exit 66 if unreadable, 65 if malformed).
    pub fn open(path: &Path) -> Result<Self> {
        Self::with_lines(TextLines::open(path, '%')?)
    }

    /// Reads the file's text from `reader`, naming it `name` in errors (exit 65 if malformed).
    pub fn from_reader(name: &Path, reader: Box<dyn BufRead + Send>) -> Result<Self> {
        Self::with_lines(TextLines::new(name, reader, '%'))
    }

    fn with_lines(lines: TextLines) -> Result<Self> {
        let mut rows = RowSource { lines };
        let header = rows.header()?;
        Ok(Self {
            rows,
            header,
            index: 0,
            done: false,
        })
    }

    /// The header.
    pub fn header(&self) -> &PsinsHeader {
        &self.header
    }

    /// The axes of the file's vectors.
    pub fn axes(&self) -> SensorAxes {
        SensorAxes::Rfu
    }

    fn record(&self, row: &[f64; 6]) -> Result<ImuRecord> {
        let h = &self.header;
        let arcsec = std::f64::consts::PI / 648_000.0;
        let dt = h.interval_s;
        let omega: [f64; 3] =
            std::array::from_fn(|i| row[i] * h.gyro_arcsec_per_count[i] * arcsec / dt);
        let f: [f64; 3] =
            std::array::from_fn(|i| row[3 + i] * h.accel_ug_s_per_count[i] * 1e-6 * h.g_mps2 / dt);
        let t_s = h.t0_s + (self.index + 1) as f64 * dt;
        let place = || self.rows.lines.place();
        Ok(ImuRecord {
            t_ns: seconds_to_ns(t_s, &place)?,
            f_mps2: SensorAxes::Rfu.to_frd(f),
            omega_radps: SensorAxes::Rfu.to_frd(omega),
        })
    }
}

impl Iterator for PsinsReader {
    type Item = Result<ImuRecord>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let item = match self.rows.next_row() {
            Ok(Some(row)) => self.record(&row),
            Ok(None) => {
                self.done = true;
                return None;
            }
            Err(e) => Err(e),
        };
        self.index += 1;
        if item.is_err() {
            self.done = true;
        }
        Some(item)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn file(text: &str) -> tempfile::NamedTempFile {
        let mut f = tempfile::NamedTempFile::new().unwrap_or_else(|e| panic!("{e}"));
        f.write_all(text.as_bytes())
            .unwrap_or_else(|e| panic!("{e}"));
        f
    }

    const HEADER: &str = "% comment\n\n0 0 -90.6 0 0 0\n34.246048 108.909664 380 0 10 9.780327\n0.1 0.1 0.1 125 125 125\n";

    #[test]
    fn converts_counts_to_frd_si() {
        let f = file(&format!("{HEADER}1 2 3 0 0 80\n0 0 0 8 -8 80\n"));
        let r = PsinsReader::open(f.path()).unwrap();
        assert!((r.header().position.lat_rad.to_degrees() - 34.246048).abs() < 1e-12);
        let recs: Vec<ImuRecord> = r.map(|x| x.unwrap()).collect();
        assert_eq!(recs.len(), 2);
        assert_eq!(recs[0].t_ns, 10_000_000);
        // 80 counts · 125 µg·s / 10 ms = 1 g (the file's g), along Z up = FRD −z.
        assert!((recs[0].f_mps2.z() + 9.780327).abs() < 1e-12);
        // dv_x (right) = 8 counts → FRD y; dv_y (forward) = −8 → FRD x.
        assert!((recs[1].f_mps2.y() - 0.9780327).abs() < 1e-12);
        assert!((recs[1].f_mps2.x() + 0.9780327).abs() < 1e-12);
        // 1 count · 0.1″ / 10 ms about X (right) → FRD y.
        let w = 0.1 * std::f64::consts::PI / 648_000.0 / 0.01;
        assert!((recs[0].omega_radps.y() - w).abs() < 1e-18);
    }

    #[test]
    fn malformed_lines_name_the_line() {
        let f = file(&format!("{HEADER}1 2 3 0 0\n"));
        let mut r = PsinsReader::open(f.path()).unwrap();
        let e = r.next().unwrap().unwrap_err();
        assert_eq!(e.exit_code(), 65);
        assert!(
            e.message().contains("line 6") && e.message().contains("expected 6"),
            "{e}"
        );
        let f = file("% only a comment\n0 0 0 0 0 0\n");
        assert_eq!(
            PsinsReader::open(f.path()).err().map(|e| e.exit_code()),
            Some(65)
        );
    }
}
