//! `Compensator`: the core's streaming compensator (theory §9 conclusion 4, conventions §1) behind
//! a per-sample call and a vectorised one. Both return the same flat row, laid out by
//! [`COMPENSATED_FIELDS`], which the Python layer turns into a dict.

use accalign_core::compensate::{Compensated, Compensator};
use accalign_core::frames::{Body, Ned, Rotation};
use pyo3::prelude::*;

use crate::convert::{
    Attitude, Columns, all_finite, compensator, finite, map_rows, nav_state, vec3,
};
use crate::error::CoreError;

/// Names and widths of the values of one compensated sample, in row order (units: m/s² for
/// `_mps2`, rad for `_rad`; body FRD axes for `f_comp`, `motion_accel`, `expected`; NED for
/// `d_ned`, `gravity_ned`).
pub const COMPENSATED_FIELDS: [(&str, usize); 17] = [
    ("f_comp_mps2", 3),
    ("motion_accel_mps2", 3),
    ("expected_mps2", 3),
    ("d_ned_mps2", 3),
    ("d1_mps2", 1),
    ("d2_mps2", 1),
    ("d_mps2", 1),
    ("eotvos_mps2", 1),
    ("gravity_ned_mps2", 3),
    ("normal_gravity_mps2", 1),
    ("theta_rad", 1),
    ("theta_north_rad", 1),
    ("theta_east_rad", 1),
    ("theta_comp_rad", 1),
    ("theta_comp_north_rad", 1),
    ("theta_comp_east_rad", 1),
    ("gamma_mps2", 1),
];

/// Number of values in one compensated row.
pub const COMPENSATED_WIDTH: usize = 27;

/// Packed state columns after the attitude: `lat`, `h`, `v_ned` (3), `a_ned` (3).
const STATE_WIDTH: usize = 8;

/// One compensated sample as a row laid out by [`COMPENSATED_FIELDS`].
pub fn compensated_row(c: &Compensated) -> [f64; COMPENSATED_WIDTH] {
    let mut row = [0.0; COMPENSATED_WIDTH];
    let parts: [&[f64]; 17] = [
        &c.f_comp_mps2.to_array(),
        &c.motion_accel_mps2.to_array(),
        &c.expected_mps2.to_array(),
        &c.d_ned_mps2.to_array(),
        &[c.d_terms.d1_mps2],
        &[c.d_terms.d2_mps2],
        &[c.d_terms.d_mps2],
        &[c.eotvos_mps2],
        &c.gravity_ned_mps2.to_array(),
        &[c.normal_gravity_mps2],
        &[c.tilt_raw.angle_rad()],
        &[c.tilt_raw.north_rad],
        &[c.tilt_raw.east_rad],
        &[c.tilt_compensated.angle_rad()],
        &[c.tilt_compensated.north_rad],
        &[c.tilt_compensated.east_rad],
        &[c.gamma_mps2],
    ];
    let mut at = 0;
    for p in parts {
        row[at..at + p.len()].copy_from_slice(p);
        at += p.len();
    }
    row
}

/// The streaming compensator of the core: Earth model, deflection of the vertical, gravity
/// model and D model, fixed at construction.
#[pyclass(name = "Compensator", module = "accalign._accalign", frozen)]
pub struct PyCompensator {
    inner: Compensator,
    names: [String; 3],
}

impl PyCompensator {
    fn one(&self, c_bn: &Rotation<Body, Ned>, row: &[f64], f: &[f64]) -> [f64; COMPENSATED_WIDTH] {
        let s = nav_state(row[0], row[1], &row[2..5], &row[5..8]);
        compensated_row(&self.inner.compensate(c_bn, &s, &vec3(f)))
    }
}

#[pymethods]
impl PyCompensator {
    /// A compensator; `ellipsoid` "WGS84" | "GRS80", deflection `zeta`, `eta` (rad),
    /// `gravity_model` "closed_form" | "paper_eq8" | "paper_eq9", `d_model` "exact" |
    /// "harlan" | "paper_spherical" | "paper_geocentric".
    #[new]
    #[pyo3(signature = (ellipsoid, zeta, eta, gravity_model, d_model))]
    fn new(
        ellipsoid: &str,
        zeta: f64,
        eta: f64,
        gravity_model: &str,
        d_model: &str,
    ) -> PyResult<Self> {
        let inner = compensator(ellipsoid, zeta, eta, gravity_model, d_model)?;
        let canonical = |s: &str| s.to_ascii_lowercase();
        Ok(Self {
            inner,
            names: [
                ellipsoid.to_ascii_uppercase(),
                canonical(gravity_model),
                canonical(d_model),
            ],
        })
    }

    /// Reference ellipsoid name.
    #[getter]
    fn ellipsoid(&self) -> &str {
        &self.names[0]
    }

    /// Deflection of the vertical, north component ζ (rad).
    #[getter]
    fn zeta(&self) -> f64 {
        self.inner.deflection.zeta_rad
    }

    /// Deflection of the vertical, east component η (rad).
    #[getter]
    fn eta(&self) -> f64 {
        self.inner.deflection.eta_rad
    }

    /// Gravity model name.
    #[getter]
    fn gravity_model(&self) -> &str {
        &self.names[1]
    }

    /// Motion-term model name.
    #[getter]
    fn d_model(&self) -> &str {
        &self.names[2]
    }

    /// One sample: `attitude` (9 row-major DCM values or a quaternion (x, y, z, w)), `lat`
    /// (rad), `h` (m), `v_ned` (m/s), `a_ned` (m/s²), `f` (m/s², body) → the row of
    /// `COMPENSATED_FIELDS`.
    #[allow(clippy::too_many_arguments)]
    fn compensate_one(
        &self,
        attitude: Vec<f64>,
        lat: f64,
        h: f64,
        v_ned: [f64; 3],
        a_ned: [f64; 3],
        f: [f64; 3],
    ) -> PyResult<Vec<f64>> {
        let kind = match attitude.len() {
            9 => Attitude::Dcm,
            4 => Attitude::QuatXyzw,
            n => {
                return Err(CoreError::invalid(
                    "c_bn",
                    format_args!("must have 9 (DCM) or 4 (quaternion) values, got {n}"),
                )
                .into());
            }
        };
        all_finite("c_bn", &attitude)?;
        finite("lat", lat)?;
        finite("h", h)?;
        all_finite("v_ned", &v_ned)?;
        all_finite("a_ned", &a_ned)?;
        all_finite("f", &f)?;
        let c_bn = kind.rotation(&attitude)?;
        let row = [
            lat, h, v_ned[0], v_ned[1], v_ned[2], a_ned[0], a_ned[1], a_ned[2],
        ];
        Ok(self.one(&c_bn, &row, &f).to_vec())
    }

    /// Vectorised: `columns` attitude (9 or 4, per `attitude` "dcm" | "quat"), `lat`,
    /// `h`, `v_ned` (3), `a_ned` (3), `f` (3) → `(N, 27)` rows of `COMPENSATED_FIELDS`.
    fn compensate_many<'py>(
        &self,
        py: Python<'py>,
        columns: Columns<'py>,
        attitude: &str,
    ) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        match Attitude::parse(attitude)? {
            Attitude::Dcm => map_rows(py, &columns, |r: &[f64; 9 + STATE_WIDTH + 3]| {
                let c = Attitude::Dcm.rotation(r)?;
                Ok(self.one(&c, &r[9..17], &r[17..20]))
            }),
            Attitude::QuatXyzw => map_rows(py, &columns, |r: &[f64; 4 + STATE_WIDTH + 3]| {
                let c = Attitude::QuatXyzw.rotation(r)?;
                Ok(self.one(&c, &r[4..12], &r[12..15]))
            }),
        }
    }

    /// Vectorised reading of a perfect triad `C_n^b (D^n − g^n)` (m/s², body): `columns` attitude (9 or 4), `lat`, `h`, `v_ned` (3), `a_ned` (3) → `(N, 3)`.
    fn expected_reading_many<'py>(
        &self,
        py: Python<'py>,
        columns: Columns<'py>,
        attitude: &str,
    ) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let expected = |c: Rotation<Body, Ned>, r: &[f64]| {
            let s = nav_state(r[0], r[1], &r[2..5], &r[5..8]);
            self.inner.expected_reading(&c, &s).to_array()
        };
        match Attitude::parse(attitude)? {
            Attitude::Dcm => map_rows(py, &columns, |r: &[f64; 9 + STATE_WIDTH]| {
                Ok(expected(Attitude::Dcm.rotation(r)?, &r[9..]))
            }),
            Attitude::QuatXyzw => map_rows(py, &columns, |r: &[f64; 4 + STATE_WIDTH]| {
                Ok(expected(Attitude::QuatXyzw.rotation(r)?, &r[4..]))
            }),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Compensator(ellipsoid='{}', zeta={:e}, eta={:e}, gravity_model='{}', d_model='{}')",
            self.names[0],
            self.inner.deflection.zeta_rad,
            self.inner.deflection.eta_rad,
            self.names[1],
            self.names[2]
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use accalign_core::motion::PaperMotion;

    #[test]
    fn layout_width_matches_the_fields() {
        let width: usize = COMPENSATED_FIELDS.iter().map(|(_, w)| w).sum();
        assert_eq!(width, COMPENSATED_WIDTH);
    }

    #[test]
    fn row_of_a_perfect_level_triad() {
        let comp = Compensator::default();
        let m = PaperMotion {
            speed_mps: 78.0,
            course_rad: core::f64::consts::FRAC_PI_2,
            ..Default::default()
        };
        let s =
            accalign_core::motion::NavState::from_paper(core::f64::consts::FRAC_PI_4, 0.0, 0.0, &m);
        let c = Rotation::identity();
        let f = comp.expected_reading(&c, &s);
        let row = compensated_row(&comp.compensate(&c, &s, &f));
        // f_comp = (0, 0, −γ); D = −899.612 mGal (theory §6.5).
        assert!((row[2] + row[19]).abs() < 1e-12, "{row:?}");
        assert!((row[14] + 8.99611998927e-3).abs() < 1e-13);
        // expected = f_meas.
        assert_eq!(&row[6..9], &f.to_array());
    }
}
