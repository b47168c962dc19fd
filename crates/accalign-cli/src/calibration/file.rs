//! The calibration file (`accalign calibrate -o CAL.json`, read by `accalign apply`): the
//! model in words, its parameters with units and 1-sigma, their correlation, the fit's
//! quality and where the data came from (schema `accalign.Calibration`).

use std::collections::BTreeMap;
use std::path::Path;

use accalign_core::calibration_multi::{MultiPositionFit, OffDiagonal, PARAMETER_COUNT};
use accalign_core::frames::{Body, Vector};
use accalign_core::sensor::{TriadCorrection, TriadErrors};
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::readers::SensorAxes;
use crate::units::MGAL_MPS2;

/// Schema name of the calibration file.
pub const SCHEMA: &str = "accalign.Calibration";

/// The model, in words, as every calibration file states it (conventions §3).
pub const MODEL_TEXT: &str = "f_true = (I + E)^-1 (f_raw - b). f_raw is the raw specific force \
the triad reports and f_true the calibrated one (m/s^2, in the axes named by 'axes'); b is the \
bias (m/s^2); E is the 3x3 error matrix (dimensionless): its diagonal holds the scale-factor \
errors s = a1 - 1 of the three instruments, its off-diagonal entries the non-orthogonality of \
their sensitive axes (rad, small angles), laid out as 'off_diagonal' says. Equivalently \
f_raw = (I + E) f_true + b: row i of (I + E) is sensitive axis i times its scale factor. \
The mounting rotation of the whole triad cannot be seen in static |f| and is not part of this \
model (it is zero here); estimate it against an attitude reference (accalign replay).";

/// The words for each gauge.
fn gauge_text(g: OffDiagonal) -> &'static str {
    match g {
        OffDiagonal::Symmetric => {
            "symmetric: E_xy = E_yx = N_xy, E_xz = E_zx = N_xz, E_yz = E_zy = N_yz (the non-orthogonality N of conventions §3)"
        }
        OffDiagonal::LowerTriangular => {
            "lower_triangular: E_yx, E_zx, E_zy, the entries above the diagonal are 0 (the x sensitive axis defines the frame's x axis, y lies in its x-y plane)"
        }
    }
}

/// Bias and error matrix in one set of axes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxesModel {
    /// Axes of the vectors (`FRD`, `FLU`, `RFU`).
    pub axes: String,
    /// Bias b (m/s²).
    pub bias_mps2: [f64; 3],
    /// 1σ of b (m/s²).
    pub bias_sigma_mps2: [f64; 3],
    /// E, row-major (dimensionless; off-diagonal entries rad).
    pub error_matrix: [[f64; 3]; 3],
    /// 1σ of each entry of E (0 where the gauge fixes it).
    pub error_matrix_sigma: [[f64; 3]; 3],
}

/// How well the model fits the poses.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitQuality {
    /// Number of poses used.
    pub poses: usize,
    /// Normal gravity γ the poses were fitted to (m/s²).
    pub gravity_mps2: f64,
    /// Where γ came from.
    pub gravity_source: String,
    /// Residuals `|f_true| − γ` per pose (mGal).
    pub residuals_mgal: Vec<f64>,
    /// RMS of the residuals (mGal).
    pub residual_rms_mgal: f64,
    /// χ²/(n − 9) of the noise-weighted residuals; null with 9 poses.
    pub chi2_per_dof: Option<f64>,
    /// Factor applied to the pose-noise covariance, max(χ²/(n − 9), 1).
    pub sigma_scale: f64,
    /// Gauss–Newton iterations.
    pub iterations: usize,
    /// The last step was negligible.
    pub converged: bool,
    /// Condition number of the normalised Jacobian at the solution.
    pub condition_number: f64,
    /// Eigenvalues of the direction scatter of the poses (1/3 each when well spread).
    pub scatter_eigenvalues: [f64; 3],
    /// |mean direction| of the poses (0 when balanced).
    pub mean_direction_norm: f64,
    /// Parameters on a bound (their sigma is not meaningful).
    pub active_bounds: Vec<String>,
}

/// Where the data came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Source {
    /// Input file.
    pub path: String,
    /// Its format.
    pub format: String,
    /// IMU topic (MCAP).
    pub imu_topic: Option<String>,
    /// Latitude (deg), longitude (deg), height (m) of the session (null with `--gravity` only).
    pub position_deg_deg_m: Option<[f64; 3]>,
}

/// The calibration file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CalibrationFile {
    /// Always [`SCHEMA`].
    pub schema: String,
    /// Version of the tool that wrote it.
    pub accalign_version: String,
    /// The model in words ([`MODEL_TEXT`]).
    pub model: String,
    /// Axes of `bias_mps2` and `error_matrix`: always `FRD` (x forward, y right, z down).
    pub axes: String,
    /// The off-diagonal layout in words.
    pub off_diagonal: String,
    /// Bias b (m/s²), FRD.
    pub bias_mps2: [f64; 3],
    /// 1σ of b (m/s²).
    pub bias_sigma_mps2: [f64; 3],
    /// Scale-factor errors s = a1 − 1 (dimensionless).
    pub scale_error: [f64; 3],
    /// 1σ of s.
    pub scale_error_sigma: [f64; 3],
    /// The three off-diagonal parameters (rad), by name.
    pub off_diagonal_rad: BTreeMap<String, f64>,
    /// Their 1σ (rad).
    pub off_diagonal_sigma_rad: BTreeMap<String, f64>,
    /// E, row-major, FRD.
    pub error_matrix: [[f64; 3]; 3],
    /// 1σ of each entry of E.
    pub error_matrix_sigma: [[f64; 3]; 3],
    /// Parameter order of `correlation`.
    pub parameters: Vec<String>,
    /// Correlation matrix of the 9 parameters.
    pub correlation: Vec<Vec<f64>>,
    /// The same model in the axes of the input's vectors.
    pub input_axes: AxesModel,
    /// Quality of the fit.
    pub fit: FitQuality,
    /// Origin of the data.
    pub source: Source,
}

/// What the fit is set in: gravity, its source, the input and its axes.
pub struct FitContext {
    /// γ (m/s²).
    pub gravity_mps2: f64,
    /// Where γ came from.
    pub gravity_source: String,
    /// Input axes.
    pub sensor_axes: SensorAxes,
    /// Data source.
    pub source: Source,
}

fn rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

/// The model in other axes: `b_s = Cᵀ b`, `E_s = Cᵀ E C` for `v_frd = C v_s`; a signed
/// permutation moves each sigma with its entry.
fn in_axes(
    axes: SensorAxes,
    bias: [f64; 3],
    bias_sigma: [f64; 3],
    e: &Matrix3<f64>,
    e_sigma: &Matrix3<f64>,
) -> AxesModel {
    let c = axes.to_frd_matrix();
    let abs_c = c.abs();
    let b = c.transpose() * nalgebra::Vector3::from(bias);
    let bs = abs_c.transpose() * nalgebra::Vector3::from(bias_sigma);
    AxesModel {
        axes: axes.name().to_owned(),
        bias_mps2: b.into(),
        bias_sigma_mps2: bs.into(),
        error_matrix: rows(&(c.transpose() * e * c)),
        error_matrix_sigma: rows(&(abs_c.transpose() * e_sigma * abs_c)),
    }
}

impl CalibrationFile {
    /// The file for a multi-position fit.
    pub fn from_fit(fit: &MultiPositionFit, ctx: FitContext) -> Self {
        let names = fit.parameter_names();
        let p = fit.parameters;
        let s = fit.sigma;
        let e = fit.errors.error_matrix();
        let e_sigma = fit.error_matrix_sigma();
        let off = |v: &[f64]| -> BTreeMap<String, f64> {
            names[6..]
                .iter()
                .zip(v)
                .map(|(n, x)| ((*n).to_owned(), *x))
                .collect()
        };
        let corr = (0..PARAMETER_COUNT)
            .map(|i| {
                (0..PARAMETER_COUNT)
                    .map(|j| fit.covariance[i][j] / (s[i] * s[j]).max(f64::MIN_POSITIVE))
                    .collect()
            })
            .collect();
        let bias = [p[0], p[1], p[2]];
        let bias_sigma = [s[0], s[1], s[2]];
        Self {
            schema: SCHEMA.to_owned(),
            accalign_version: env!("CARGO_PKG_VERSION").to_owned(),
            model: MODEL_TEXT.to_owned(),
            axes: "FRD".to_owned(),
            off_diagonal: gauge_text(fit.off_diagonal).to_owned(),
            bias_mps2: bias,
            bias_sigma_mps2: bias_sigma,
            scale_error: [p[3], p[4], p[5]],
            scale_error_sigma: [s[3], s[4], s[5]],
            off_diagonal_rad: off(&p[6..]),
            off_diagonal_sigma_rad: off(&s[6..]),
            error_matrix: rows(&e),
            error_matrix_sigma: rows(&e_sigma),
            parameters: names.iter().map(|n| (*n).to_owned()).collect(),
            correlation: corr,
            input_axes: in_axes(ctx.sensor_axes, bias, bias_sigma, &e, &e_sigma),
            fit: quality(fit, ctx.gravity_mps2, ctx.gravity_source),
            source: ctx.source,
        }
    }
}

fn quality(fit: &MultiPositionFit, gravity_mps2: f64, gravity_source: String) -> FitQuality {
    let names = fit.parameter_names();
    let c = &fit.conditioning;
    FitQuality {
        poses: fit.residuals_mps2.len(),
        gravity_mps2,
        gravity_source,
        residuals_mgal: fit.residuals_mps2.iter().map(|r| r / MGAL_MPS2).collect(),
        residual_rms_mgal: fit.residual_rms_mps2() / MGAL_MPS2,
        chi2_per_dof: fit.chi2_per_dof,
        sigma_scale: fit.chi2_per_dof.map_or(1.0, |v| v.max(1.0)),
        iterations: fit.iterations,
        converged: fit.converged,
        condition_number: c.condition_number,
        scatter_eigenvalues: c.scatter_eigenvalues,
        mean_direction_norm: c.mean_direction_norm,
        active_bounds: fit
            .active_bounds
            .iter()
            .map(|&(i, upper)| {
                format!(
                    "{} at its {} bound",
                    names[i],
                    if upper { "upper" } else { "lower" }
                )
            })
            .collect(),
    }
}

/// The part of a calibration file `accalign apply` needs (other fields are ignored, so a
/// hand-written file with just these works).
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct AppliedModel {
    /// Must be [`SCHEMA`] when present.
    #[serde(default)]
    pub schema: Option<String>,
    /// Must be `FRD`.
    pub axes: String,
    /// Bias (m/s²).
    pub bias_mps2: [f64; 3],
    /// E, row-major.
    pub error_matrix: [[f64; 3]; 3],
}

impl AppliedModel {
    /// Reads and checks `path` (exit 66 unreadable, 65 malformed or singular).
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::input_io(path, &e))?;
        Self::from_json(&text, path)
    }

    /// Parses and checks the text of a calibration file, naming it `path` in errors (exit 65
    /// malformed or singular).
    pub fn from_json(text: &str, path: &Path) -> Result<Self> {
        let bad = |what: String| Error::data(format!("{}: {what}", path.display()));
        let m: Self =
            serde_json::from_str(text).map_err(|e| bad(format!("not a calibration file: {e}")))?;
        if m.schema.as_deref().is_some_and(|s| s != SCHEMA) {
            return Err(bad(format!(
                "schema is '{}', expected '{SCHEMA}'",
                m.schema.unwrap_or_default()
            )));
        }
        if m.axes != "FRD" {
            return Err(bad(format!(
                "axes '{}' are not supported: the model must be in FRD",
                m.axes
            )));
        }
        m.correction().map_err(|e| bad(e.message().to_owned()))?;
        Ok(m)
    }

    /// The error model, body FRD.
    pub fn errors(&self) -> TriadErrors {
        let e = Matrix3::from_fn(|i, j| self.error_matrix[i][j]);
        let [x, y, z] = self.bias_mps2;
        TriadErrors::from_error_matrix(&e, Vector::<Body>::new(x, y, z))
    }

    /// The correction `(I + E)^-1 (f − b)`; exit 65 if E is not finite or I + E is singular.
    pub fn correction(&self) -> Result<TriadCorrection> {
        let finite = self
            .error_matrix
            .iter()
            .flatten()
            .chain(&self.bias_mps2)
            .all(|v| v.is_finite());
        if !finite {
            return Err(Error::data(
                "the bias or the error matrix has a non-finite value",
            ));
        }
        self.errors()
            .correction()
            .map_err(|e| Error::data(format!("the calibration cannot be applied: {e}")))
    }
}
