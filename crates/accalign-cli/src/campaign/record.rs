//! One log's result in a campaign: its few hundred numbers, the same whether the replay ran on
//! this machine's threads or as a Dask task elsewhere (JSON between them).

use std::collections::BTreeMap;

use accalign_core::fusion::FUSED_STATES;
use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::replay::summary::Summary;

/// A log of a campaign: where it is, where its output went, and its estimate or its error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogRecord {
    /// The log.
    pub path: String,
    /// Its output MCAP (none when the plan refused one).
    pub output: Option<String>,
    /// Exit code of the log's replay (conventions §6): 0, or its error's class.
    pub exit_code: u8,
    /// The error line, without `error: `.
    pub error: Option<String>,
    /// The log's metadata records, `NAME.KEY` → value (empty when it has none or cannot be
    /// opened), for `--group-by metadata:NAME.KEY`.
    #[serde(default)]
    pub metadata: BTreeMap<String, String>,
    /// The estimate, for a replay that succeeded.
    pub estimate: Option<LogEstimate>,
}

/// What a campaign keeps of a log's summary (conventions §5.6): the estimate in the input's
/// axes with its covariance (1-sigma and correlation), counts and warnings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogEstimate {
    /// Span of the compensated IMU samples (s).
    pub duration_s: f64,
    /// IMU messages in the log.
    pub imu_messages: u64,
    /// IMU samples compensated.
    pub imu_compensated: u64,
    /// `frame_id` of the IMU messages.
    pub imu_frame_id: Option<String>,
    /// `FLU` or `FRD`.
    pub sensor_axes: String,
    /// `specific_force` or `specific_force+attitude`.
    pub method: String,
    /// The nominal mounting the misalignment is relative to, roll, pitch, yaw (°, FRD).
    pub mounting_deg: [f64; 3],
    /// Where the mounting came from.
    pub mounting_source: String,
    /// Bias (m/s²).
    pub bias_mps2: [f64; 3],
    /// Its 1-sigma.
    pub bias_sigma_mps2: [Option<f64>; 3],
    /// Misalignment (rad).
    pub misalignment_rad: [f64; 3],
    /// Its 1-sigma.
    pub misalignment_sigma_rad: [Option<f64>; 3],
    /// Correlation of bias and misalignment.
    pub correlation: [[Option<f64>; FUSED_STATES]; FUSED_STATES],
    /// Gyro bias (rad/s), with gyros.
    pub gyro_bias_radps: Option<[f64; 3]>,
    /// Its 1-sigma.
    pub gyro_bias_sigma_radps: Option<[Option<f64>; 3]>,
    /// Time offset of the IMU stamps (s), with gyros.
    pub time_offset_s: Option<f64>,
    /// Its 1-sigma.
    pub time_offset_sigma_s: Option<f64>,
    /// Observability per group (`bias`, `misalignment`, …).
    pub observable: BTreeMap<String, [bool; 3]>,
    /// RMS residual per axis (m/s²).
    pub residual_rms_mps2: [f64; 3],
    /// The summary's warnings.
    pub warnings: Vec<String>,
}

impl LogRecord {
    /// The record of a replay of `path` into `output` that gave `summary`.
    pub fn from_summary(path: &str, output: Option<String>, s: &Summary) -> Self {
        let e = &s.estimate;
        Self {
            path: path.to_owned(),
            output,
            exit_code: 0,
            error: None,
            metadata: BTreeMap::new(),
            estimate: Some(LogEstimate {
                duration_s: s.input.duration_s,
                imu_messages: s.counts.imu_messages,
                imu_compensated: s.counts.imu_compensated,
                imu_frame_id: s.input.imu_frame_id.clone(),
                sensor_axes: s.input.sensor_axes.name().to_owned(),
                method: e.method.to_owned(),
                mounting_deg: s.mounting.roll_pitch_yaw_deg,
                mounting_source: s.mounting.source.to_owned(),
                bias_mps2: e.bias_mps2,
                bias_sigma_mps2: e.bias_sigma_mps2,
                misalignment_rad: e.misalignment_rad,
                misalignment_sigma_rad: e.misalignment_sigma_rad,
                correlation: e.correlation,
                gyro_bias_radps: e.gyro_bias_radps,
                gyro_bias_sigma_radps: e.gyro_bias_sigma_radps,
                time_offset_s: e.time_offset_s,
                time_offset_sigma_s: e.time_offset_sigma_s,
                observable: e.observable.clone(),
                residual_rms_mps2: s.residual.rms_mps2,
                warnings: s.warnings.clone(),
            }),
        }
    }

    /// This record with the metadata of its log (none when it cannot be read).
    pub fn with_metadata_of(mut self, log: &std::path::Path) -> Self {
        let input = crate::input::Input::open(log, Default::default());
        self.metadata = input.and_then(|i| i.metadata()).unwrap_or_default();
        self
    }

    /// The record of a log whose replay failed with `error`.
    pub fn failed(path: &str, output: Option<String>, error: &Error) -> Self {
        Self {
            path: path.to_owned(),
            output,
            exit_code: error.exit_code(),
            error: Some(error.message().to_owned()),
            metadata: BTreeMap::new(),
            estimate: None,
        }
    }
}
