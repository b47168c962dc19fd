//! Readers of IMU text formats other than MCAP, for `accalign calibrate` and
//! `accalign convert`: the PSINS quantized increment format and its `avp` reference files
//! ([`psins`]) and plain CSV ([`csv`]). The IMU readers yield [`ImuRecord`]s in the core's body
//! FRD axes (m/s², rad/s), converted from the file's own [`SensorAxes`].

pub mod csv;
pub mod psins;

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

use accalign_core::frames::{Body, Vector};
use nalgebra::Matrix3;

use crate::error::{Error, Result};

/// The axes a file's vectors are given in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "UPPERCASE")]
pub enum SensorAxes {
    /// x forward, y right, z down (the core's body frame, conventions §1).
    #[default]
    Frd,
    /// x forward, y left, z up (ROS REP-103).
    Flu,
    /// x right, y forward, z up (the PSINS convention).
    Rfu,
}

impl SensorAxes {
    /// `"FRD"`, `"FLU"` or `"RFU"`.
    pub fn name(self) -> &'static str {
        match self {
            SensorAxes::Frd => "FRD",
            SensorAxes::Flu => "FLU",
            SensorAxes::Rfu => "RFU",
        }
    }

    /// The signed permutation `C` with `v_frd = C v_sensor`.
    pub fn to_frd_matrix(self) -> Matrix3<f64> {
        match self {
            SensorAxes::Frd => Matrix3::identity(),
            SensorAxes::Flu => Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, -1.0, -1.0)),
            #[rustfmt::skip]
            SensorAxes::Rfu => Matrix3::new(
                0.0, 1.0, 0.0,
                1.0, 0.0, 0.0,
                0.0, 0.0, -1.0,
            ),
        }
    }

    /// A vector given in these axes, in body FRD.
    pub fn to_frd(self, v: [f64; 3]) -> Vector<Body> {
        Vector::from_nalgebra(self.to_frd_matrix() * nalgebra::Vector3::from(v))
    }

    /// A body FRD vector in these axes.
    pub fn from_frd(self, v: &Vector<Body>) -> [f64; 3] {
        (self.to_frd_matrix().transpose() * v.as_nalgebra()).into()
    }
}

/// One IMU sample read from a file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuRecord {
    /// Sample time (ns from the file's time origin).
    pub t_ns: u64,
    /// Specific force, body FRD (m/s²).
    pub f_mps2: Vector<Body>,
    /// Angular rate, body FRD (rad/s).
    pub omega_radps: Vector<Body>,
}

/// A time in seconds (≥ 0, finite) as nanoseconds; exit 65 otherwise, naming `place`.
pub(crate) fn seconds_to_ns(t_s: f64, place: &dyn Fn() -> String) -> Result<u64> {
    if !(t_s.is_finite() && (0.0..1.8e10).contains(&t_s)) {
        return Err(Error::data(format!(
            "{}: time {t_s} s is not a finite, non-negative number of seconds",
            place()
        )));
    }
    Ok((t_s * 1e9).round() as u64)
}

/// Longest line a text reader accepts (bytes): a file without line breaks fails here instead
/// of being read into memory whole.
pub const MAX_LINE_BYTES: usize = 64 * 1024;

/// The numbered lines of a text file, blank lines and comment lines skipped, each at most
/// [`MAX_LINE_BYTES`] long and UTF-8.
pub(crate) struct TextLines {
    name: PathBuf,
    reader: Box<dyn BufRead + Send>,
    comment: char,
    line_no: usize,
    buf: Vec<u8>,
}

impl TextLines {
    /// Opens `path` (exit 66 if it cannot be read).
    pub(crate) fn open(path: &Path, comment: char) -> Result<Self> {
        let file = File::open(path).map_err(|e| Error::input_io(path, &e))?;
        Ok(Self::new(path, Box::new(BufReader::new(file)), comment))
    }

    /// Lines of `reader`, named `name` in error messages.
    pub(crate) fn new(name: &Path, reader: Box<dyn BufRead + Send>, comment: char) -> Self {
        Self {
            name: name.to_owned(),
            reader,
            comment,
            line_no: 0,
            buf: Vec::new(),
        }
    }

    /// `file: line N` of the line read last.
    pub(crate) fn place(&self) -> String {
        format!("{}: line {}", self.name.display(), self.line_no)
    }

    /// An exit-65 error at the line read last.
    pub(crate) fn error(&self, what: &str) -> Error {
        Error::data(format!("{}: {what}", self.place()))
    }

    /// The next line that is neither blank nor a comment, trimmed; `None` at the end.
    pub(crate) fn next_line(&mut self) -> Result<Option<String>> {
        loop {
            self.buf.clear();
            let limit = MAX_LINE_BYTES as u64 + 1;
            let n = (&mut self.reader)
                .take(limit)
                .read_until(b'\n', &mut self.buf)
                .map_err(|e| Error::data(format!("{}: {e}", self.name.display())))?;
            if n == 0 {
                return Ok(None);
            }
            self.line_no += 1;
            if self.buf.len() > MAX_LINE_BYTES {
                return Err(self.error(&format!("longer than {MAX_LINE_BYTES} bytes")));
            }
            let text = std::str::from_utf8(&self.buf)
                .map_err(|_| self.error("not UTF-8 text"))?
                .trim();
            if !(text.is_empty() || text.starts_with(self.comment)) {
                return Ok(Some(text.to_owned()));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_round_trip_and_map_up() {
        for axes in [SensorAxes::Frd, SensorAxes::Flu, SensorAxes::Rfu] {
            let v = [0.1, -0.2, 0.3];
            assert_eq!(axes.from_frd(&axes.to_frd(v)), v);
        }
        // Up in FLU and RFU (z = +1) is FRD −z.
        assert_eq!(SensorAxes::Flu.to_frd([0.0, 0.0, 1.0]).z(), -1.0);
        assert_eq!(SensorAxes::Rfu.to_frd([0.0, 0.0, 1.0]).z(), -1.0);
        // RFU forward (y) is FRD x, right (x) is FRD y.
        assert_eq!(SensorAxes::Rfu.to_frd([0.0, 1.0, 0.0]).x(), 1.0);
        assert_eq!(SensorAxes::Rfu.to_frd([1.0, 0.0, 0.0]).y(), 1.0);
    }
}
