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
//!
//! A master INS's solution comes as a separate `avp` text file ([`AvpReader`]): ten numbers per
//! line, `pitch roll yaw vE vN vU lat lon h t`, in PSINS's frames (navigation ENU, body RFU,
//! Euler angles of `a2mat`, [`psins_attitude`]). `accalign convert psins` joins the two into a
//! log the replay reads.

use std::io::BufRead;
use std::path::Path;

use accalign_core::frames::{Body, Ned, Rotation, Vector};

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

/// The numbered, comment-skipping lines of a PSINS file; ended for good by the end of the
/// file or by an error.
struct RowSource {
    lines: TextLines,
    done: bool,
}

impl RowSource {
    fn new(lines: TextLines) -> Self {
        Self { lines, done: false }
    }

    /// The next row made into a record by `record`; `None` at the end and after an error.
    fn next_record<const N: usize, R>(
        &mut self,
        record: impl FnOnce(&Self, &[f64; N]) -> Result<R>,
    ) -> Option<Result<R>> {
        if self.done {
            return None;
        }
        let item = match self.next_row() {
            Ok(Some(row)) => Some(record(self, &row)),
            Ok(None) => None,
            Err(e) => Some(Err(e)),
        };
        self.done = !matches!(item, Some(Ok(_)));
        item
    }

    fn error(&self, what: &str) -> Error {
        self.lines.error(what)
    }

    /// The next non-comment line as `N` numbers, or `None` at the end.
    fn next_row<const N: usize>(&mut self) -> Result<Option<[f64; N]>> {
        match self.lines.next_line()? {
            Some(text) => self.numbers(&text).map(Some),
            None => Ok(None),
        }
    }

    fn numbers<const N: usize>(&self, text: &str) -> Result<[f64; N]> {
        let fields: Vec<&str> = text.split_whitespace().collect();
        if fields.len() != N {
            return Err(self.error(&format!("expected {N} numbers, found {}", fields.len())));
        }
        let mut out = [0.0; N];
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
        let mut rows = RowSource::new(lines);
        let header = rows.header()?;
        Ok(Self {
            rows,
            header,
            index: 0,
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
}

/// The record of the `index`-th increment line `row`.
fn imu_record(h: &PsinsHeader, index: u64, rows: &RowSource, row: &[f64; 6]) -> Result<ImuRecord> {
    let arcsec = std::f64::consts::PI / 648_000.0;
    let dt = h.interval_s;
    let omega: [f64; 3] =
        std::array::from_fn(|i| row[i] * h.gyro_arcsec_per_count[i] * arcsec / dt);
    let f: [f64; 3] =
        std::array::from_fn(|i| row[3 + i] * h.accel_ug_s_per_count[i] * 1e-6 * h.g_mps2 / dt);
    let t_s = h.t0_s + (index + 1) as f64 * dt;
    let place = || rows.lines.place();
    Ok(ImuRecord {
        t_ns: seconds_to_ns(t_s, &place)?,
        f_mps2: SensorAxes::Rfu.to_frd(f),
        omega_radps: SensorAxes::Rfu.to_frd(omega),
    })
}

impl Iterator for PsinsReader {
    type Item = Result<ImuRecord>;

    fn next(&mut self) -> Option<Self::Item> {
        let (header, index) = (&self.header, self.index);
        let item = self
            .rows
            .next_record(|rows, row| imu_record(header, index, rows, row));
        self.index += 1;
        item
    }
}

/// The unit of the angles of a PSINS `avp` file (attitude, latitude, longitude).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum AngleUnit {
    /// Degrees.
    #[default]
    Deg,
    /// Radians (PSINS's own `avp` arrays in MATLAB).
    Rad,
}

impl AngleUnit {
    fn to_radians(self, angle: f64) -> f64 {
        match self {
            AngleUnit::Deg => angle.to_radians(),
            AngleUnit::Rad => angle,
        }
    }
}

/// One line of a PSINS `avp` file: the reference navigation solution at `t_ns`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AvpRecord {
    /// Validity time (ns on the file's clock).
    pub t_ns: u64,
    /// Attitude `C_b^n`, body FRD → NED.
    pub c_bn: Rotation<Body, Ned>,
    /// Velocity relative to the Earth, NED (m/s).
    pub v_ned_mps: Vector<Ned>,
    /// Position (WGS-84).
    pub position: GeoPosition,
}

/// `C_b^n` (body FRD → NED) of the PSINS Euler angles (rad): PSINS's `a2mat`,
/// `C_rfu^enu = R_z(yaw) R_x(pitch) R_y(roll)` (yaw positive from north towards west), with
/// the RFU → FRD and ENU → NED axis swaps on either side.
pub fn psins_attitude(pitch_rad: f64, roll_rad: f64, yaw_rad: f64) -> Rotation<Body, Ned> {
    let about = |axis, angle| *nalgebra::Rotation3::from_axis_angle(&axis, angle).matrix();
    let c_rfu_enu = about(nalgebra::Vector3::z_axis(), yaw_rad)
        * about(nalgebra::Vector3::x_axis(), pitch_rad)
        * about(nalgebra::Vector3::y_axis(), roll_rad);
    // The RFU → FRD swap is also ENU → NED, and its own inverse.
    let swap = SensorAxes::Rfu.to_frd_matrix();
    Rotation::from_matrix_unchecked(swap * c_rfu_enu * swap)
}

/// A PSINS `avp` text file read line by line: `%` comments, then one line per epoch of ten
/// numbers `pitch roll yaw vE vN vU lat lon h t` (angles in [`AngleUnit`], m/s, m, s), the
/// times increasing.
pub struct AvpReader {
    rows: RowSource,
    unit: AngleUnit,
    last_t_ns: Option<u64>,
}

impl AvpReader {
    /// Opens `path` (exit 66 if unreadable).
    pub fn open(path: &Path, unit: AngleUnit) -> Result<Self> {
        Ok(Self::with_lines(TextLines::open(path, '%')?, unit))
    }

    /// Reads the file's text from `reader`, naming it `name` in errors.
    pub fn from_reader(name: &Path, reader: Box<dyn BufRead + Send>, unit: AngleUnit) -> Self {
        Self::with_lines(TextLines::new(name, reader, '%'), unit)
    }

    fn with_lines(lines: TextLines, unit: AngleUnit) -> Self {
        Self {
            rows: RowSource::new(lines),
            unit,
            last_t_ns: None,
        }
    }
}

/// The record of the avp line `row`, whose time must come after `last_t_ns`.
fn avp_record(
    unit: AngleUnit,
    last_t_ns: Option<u64>,
    rows: &RowSource,
    row: &[f64; 10],
) -> Result<AvpRecord> {
    let [pitch, roll, yaw, ve, vn, vu, lat, lon, h, t_s] = *row;
    let angle = |a| unit.to_radians(a);
    let lat_deg = angle(lat).to_degrees();
    let position = GeoPosition::from_degrees(lat_deg, angle(lon).to_degrees(), h)
        .map_err(|_| rows.error(&format!("latitude {lat_deg}° is outside [-90, 90]")))?;
    let place = || rows.lines.place();
    let t_ns = seconds_to_ns(t_s, &place)?;
    if last_t_ns.is_some_and(|last| t_ns <= last) {
        return Err(rows.error(&format!("time {t_s} s does not increase")));
    }
    Ok(AvpRecord {
        t_ns,
        c_bn: psins_attitude(angle(pitch), angle(roll), angle(yaw)),
        v_ned_mps: Vector::new(vn, ve, -vu),
        position,
    })
}

impl Iterator for AvpReader {
    type Item = Result<AvpRecord>;

    fn next(&mut self) -> Option<Self::Item> {
        let (unit, last_t_ns) = (self.unit, self.last_t_ns);
        let item = self
            .rows
            .next_record(|rows, row| avp_record(unit, last_t_ns, rows, row));
        if let Some(Ok(r)) = &item {
            self.last_t_ns = Some(r.t_ns);
        }
        item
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

    #[test]
    fn psins_attitude_is_a2mat() {
        // PSINS a2mat, written out: i = pitch, j = roll, k = yaw, C_rfu^enu.
        let (i, j, k) = (0.3_f64, -0.7_f64, 2.1_f64);
        let (si, ci, sj, cj, sk, ck) = (i.sin(), i.cos(), j.sin(), j.cos(), k.sin(), k.cos());
        let a2mat = nalgebra::Matrix3::new(
            cj * ck - si * sj * sk,
            -ci * sk,
            sj * ck + si * cj * sk,
            cj * sk + si * sj * ck,
            ci * ck,
            sj * sk - si * cj * ck,
            -ci * sj,
            si,
            ci * cj,
        );
        let c = psins_attitude(i, j, k);
        let swap = SensorAxes::Rfu.to_frd_matrix();
        assert!((swap * c.matrix() * swap - a2mat).abs().max() < 1e-15);
        // Yaw 90° faces west; pitch 30° lifts the nose; roll 30° lowers the right side.
        let forward = Vector::<Body>::new(1.0, 0.0, 0.0);
        let right = Vector::<Body>::new(0.0, 1.0, 0.0);
        let west = psins_attitude(0.0, 0.0, 90f64.to_radians()).apply(&forward);
        assert!((west.east() + 1.0).abs() < 1e-15, "{west:?}");
        let up = psins_attitude(30f64.to_radians(), 0.0, 0.0).apply(&forward);
        assert!((up.down() + 0.5).abs() < 1e-15, "{up:?}");
        let down = psins_attitude(0.0, 30f64.to_radians(), 0.0).apply(&right);
        assert!((down.down() - 0.5).abs() < 1e-15, "{down:?}");
    }

    #[test]
    fn avp_lines_become_ned_records() {
        let f = file(
            "% pitch roll yaw vE vN vU lat lon h t\n0 0 90 1 2 3 34.2 108.9 380 0.01\n0 0 0 0 0 0 34.2 108.9 380 0.02\n",
        );
        let recs: Vec<AvpRecord> = AvpReader::open(f.path(), AngleUnit::Deg)
            .unwrap()
            .map(|r| r.unwrap())
            .collect();
        assert_eq!(recs.len(), 2);
        assert_eq!(recs[0].t_ns, 10_000_000);
        assert_eq!(recs[0].v_ned_mps.to_array(), [2.0, 1.0, -3.0]);
        assert!((recs[0].position.lat_rad.to_degrees() - 34.2).abs() < 1e-12);
        let rad = file("0 0 1.5707963267948966 0 0 0 0.5969 1.9007 380 0.01\n");
        let r = AvpReader::open(rad.path(), AngleUnit::Rad)
            .unwrap()
            .next()
            .unwrap()
            .unwrap();
        assert!((r.position.lat_rad - 0.5969).abs() < 1e-15);
        assert!((r.c_bn.matrix() - recs[0].c_bn.matrix()).abs().max() < 1e-15);
    }

    #[test]
    fn avp_rejects_bad_lines_with_65() {
        let cases = [
            ("0 0 0 0 0 0 34 108 380\n", "expected 10"),
            ("0 0 0 0 0 0 95 108 380 1\n", "outside"),
            (
                "0 0 0 0 0 0 34 108 380 2\n0 0 0 0 0 0 34 108 380 2\n",
                "does not increase",
            ),
            ("0 0 0 0 0 0 34 108 380 -1\n", "non-negative"),
        ];
        for (text, what) in cases {
            let f = file(text);
            let e = AvpReader::open(f.path(), AngleUnit::Deg)
                .unwrap()
                .find_map(|r| r.err())
                .unwrap_or_else(|| panic!("{text:?} accepted"));
            assert_eq!(e.exit_code(), 65);
            assert!(
                e.message().contains(what) && e.message().contains("line"),
                "{e}"
            );
        }
    }
}
