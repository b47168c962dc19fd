//! `accalign simulate`: realistic IMU and trajectory logs with known truth.
//!
//! A [scenario] (TOML) describes the start, the motion as a list of segments, the
//! rates, the triad's truth (conventions §3) and the GNSS noise. The [trajectory] is integrated
//! on WGS-84; the true readings come from the core (`f^b = C_n^b (D^n − g^n)`,
//! `ω_ib^b = C_n^b (Ω_ie^n + ω_en^n) + ω_nb^b`); the [sensor] models add the errors and the
//! noise; the [writer] streams a ROS 2 (or JSON) MCAP; [truth] gathers the truth JSON.
//!
//! | module | content |
//! | --- | --- |
//! | [`scenario`] | the TOML format and its checks |
//! | [`field`] | the gravity disturbance field and the scalar gravimeter |
//! | [`profile`] | smooth C² time profiles with closed-form derivatives |
//! | [`trajectory`] | segment planning, RK4 position integration, true readings |
//! | [`sensor`] | accelerometer/gyro/GNSS error models (ChaCha8, fixed streams) |
//! | [`writer`] | the simulated MCAP (ros2 / json) |
//! | [`truth`] | the truth JSON |

pub mod field;
pub mod profile;
pub mod scenario;
pub mod sensor;
pub mod trajectory;
pub mod truth;
pub mod writer;

use std::fs;
use std::io::{self, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use accalign_core::frames::{Body, Ned, Rotation};

use crate::error::{Error, Result};
use crate::output::{AtomicOutput, refuse_input};
use crate::progress::Progress;

use field::GravimeterModel;
use scenario::Scenario;
use sensor::{GnssModel, GnssReading, ImuModel, ImuReading};
use trajectory::{Trajectory, TruthSample};
use truth::{ReportInputs, TrajectoryStats, TruthReport};
use writer::{Format, LogInfo, LogWriter};

/// IMU samples between two polls of Ctrl-C ([`crate::interrupt::check`]).
const INTERRUPT_POLL: u64 = 4096;

/// Names of the files around one run (for the metadata record and the truth JSON).
#[derive(Clone, Debug)]
pub struct RunNames<'a> {
    /// Scenario file name.
    pub scenario_file: &'a str,
    /// Scenario text.
    pub scenario_text: &'a str,
    /// Log file name.
    pub mcap_file: &'a str,
    /// Truth file name.
    pub truth_file: &'a str,
}

/// Sees every simulated sample as it is written (the Python package collects arrays); both
/// methods do nothing by default.
pub trait Observer {
    /// One IMU sample at `t_ns` (ns since the epoch): the truth and the reading written.
    fn imu(&mut self, t_ns: u64, truth: &TruthSample, reading: &ImuReading) {
        let _ = (t_ns, truth, reading);
    }
    /// One GNSS epoch at `t_ns`, as written.
    fn gnss(&mut self, t_ns: u64, reading: &GnssReading) {
        let _ = (t_ns, reading);
    }
}

/// Observes nothing.
impl Observer for () {}

/// Where a simulation is written: the MCAP log and its truth JSON (`LOG.truth.json` beside
/// it by default, [`default_truth_path`]), replacing existing files only with `force`.
#[derive(Clone, Debug)]
pub struct Files {
    /// The MCAP log.
    pub log: PathBuf,
    /// The truth JSON.
    pub truth: PathBuf,
    /// Replace existing files.
    pub force: bool,
}

/// A scenario to simulate: parsed and checked, with the text and the name of its source (a
/// file path, or a label for text given directly).
#[derive(Clone, Debug)]
pub struct Source {
    /// The scenario (with any seed override applied).
    pub scenario: Scenario,
    /// Its TOML text, attached to the log.
    pub text: String,
    /// Where it came from, for messages and the log's metadata.
    pub path: PathBuf,
}

impl Source {
    /// The scenario file `path` (66 when unreadable, 65 when malformed).
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = fs::read_to_string(path).map_err(|e| Error::input_io(path, &e))?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        Self::from_text(text, &stem, path)
    }

    /// Scenario text named `name` when it has no `name` key, reported as coming from `path`
    /// (65 when malformed).
    pub fn from_text(text: String, name: &str, path: &Path) -> Result<Self> {
        let scenario = Scenario::from_toml(&text, name)
            .map_err(|e| Error::data(format!("{}: {}", path.display(), e.0)))?;
        Ok(Self {
            scenario,
            text,
            path: path.to_owned(),
        })
    }
}

/// `LOG.truth.json` beside `LOG.mcap`.
pub fn default_truth_path(log: &Path) -> PathBuf {
    log.with_extension("truth.json")
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Simulates `source` in `format`, handing every sample to `observer`, and writes the log and
/// its truth JSON to `files` exactly as `accalign simulate` does (temporary files renamed on
/// success); without `files`, nothing is written. Returns the truth report. Neither prints
/// nor installs the Ctrl-C handler. Errors: the scenario cannot be flown (65, naming its
/// source), an output exists or cannot be written (73), the two outputs are one file or
/// overwrite the scenario (2), Ctrl-C (130).
pub fn run(
    source: &Source,
    format: Format,
    files: Option<&Files>,
    progress: bool,
    observer: &mut dyn Observer,
) -> Result<TruthReport> {
    let in_scenario = |e: &str| Error::data(format!("{}: {e}", source.path.display()));
    let scenario = &source.scenario;
    let trajectory = Trajectory::new(scenario).map_err(|e| in_scenario(&e.0))?;
    let n = trajectory.sample_count(scenario.rates.imu_hz);
    let progress = Progress::new(progress, Some(n), "simulate");
    let mut flown = |out: &Files| -> Result<TruthReport> {
        if out.truth == out.log {
            return Err(Error::usage("--truth must differ from --output"));
        }
        refuse_input(&out.log, &source.path)?;
        refuse_input(&out.truth, &source.path)?;
        let log_out = AtomicOutput::create(&out.log, out.force)?;
        let truth_out = AtomicOutput::create(&out.truth, out.force)?;
        let names = RunNames {
            scenario_file: &file_name(&source.path),
            scenario_text: &source.text,
            mcap_file: &file_name(&out.log),
            truth_file: &file_name(&out.truth),
        };
        let result = simulate_observed(
            scenario,
            &trajectory,
            format,
            &names,
            log_out.writer()?,
            &progress,
            observer,
        );
        let (_, report) = result.map_err(|e| scenario_or(e, &in_scenario, Some(&out.log)))?;
        write_truth(&report, &truth_out)?;
        log_out.commit(out.force)?;
        truth_out.commit(out.force)?;
        Ok(report)
    };
    let report = match files {
        Some(out) => flown(out),
        None => {
            let names = RunNames {
                scenario_file: &file_name(&source.path),
                scenario_text: &source.text,
                mcap_file: "",
                truth_file: "",
            };
            let sink = NoFile::default();
            simulate_observed(
                scenario,
                &trajectory,
                format,
                &names,
                sink,
                &progress,
                observer,
            )
            .map(|(_, report)| report)
            .map_err(|e| scenario_or(e, &in_scenario, None))
        }
    };
    progress.finish();
    report
}

/// A data error of the run as one of the scenario, any other error as one of `output`.
fn scenario_or(e: Error, in_scenario: &dyn Fn(&str) -> Error, output: Option<&Path>) -> Error {
    match output {
        _ if e.exit_code() == 65 => in_scenario(e.message()),
        Some(path) => e.context(path.display()),
        None => e,
    }
}

/// The truth report as pretty JSON into `out`'s temporary file.
fn write_truth(report: &TruthReport, out: &AtomicOutput) -> Result<()> {
    let mut json = serde_json::to_string_pretty(report)
        .map_err(|e| Error::internal(format!("serialising the truth report: {e}")))?;
    json.push('\n');
    out.file()
        .write_all(json.as_bytes())
        .map_err(|e| Error::cant_create(format!("{}: {e}", out.target().display())))
}

/// A seekable writer that keeps nothing: the MCAP of a run without output files.
#[derive(Default)]
struct NoFile {
    pos: u64,
    len: u64,
}

impl Write for NoFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.pos += buf.len() as u64;
        self.len = self.len.max(self.pos);
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl Seek for NoFile {
    fn seek(&mut self, to: SeekFrom) -> io::Result<u64> {
        let target = match to {
            SeekFrom::Start(p) => Some(p),
            SeekFrom::End(d) => self.len.checked_add_signed(d),
            SeekFrom::Current(d) => self.pos.checked_add_signed(d),
        };
        self.pos = target
            .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "seek before the start"))?;
        Ok(self.pos)
    }
}

/// Simulates `scenario` (planned as `traj`) into the MCAP sink `out`, returning the sink and the
/// truth report.
/// Errors: a trajectory reaching the poles (exit 65), a write failure (exit 73), Ctrl-C
/// (exit 130).
pub fn simulate<W: Write + Seek + Send + 'static>(
    scenario: &Scenario,
    traj: &Trajectory,
    format: Format,
    names: &RunNames<'_>,
    out: W,
    progress: &Progress,
) -> Result<(W, TruthReport)> {
    simulate_observed(scenario, traj, format, names, out, progress, &mut ())
}

/// [`simulate`], also handing every sample to `observer`.
pub fn simulate_observed<W: Write + Seek + Send + 'static>(
    scenario: &Scenario,
    traj: &Trajectory,
    format: Format,
    names: &RunNames<'_>,
    out: W,
    progress: &Progress,
    observer: &mut dyn Observer,
) -> Result<(W, TruthReport)> {
    let rates = scenario.rates;
    let mut imu = ImuModel::new(
        &scenario.accelerometer,
        &scenario.gyroscope,
        &scenario.installation.lever_arm_m,
        scenario.seed,
        rates.imu_hz,
    );
    let mut gnss = GnssModel::new(&scenario.gnss, scenario.seed);
    let info = LogInfo {
        scenario_name: &scenario.name,
        scenario_file: names.scenario_file,
        scenario_text: names.scenario_text,
        seed: scenario.seed,
        truth_file: names.truth_file,
        start_time_ns: scenario.start_time_ns,
        accel_sigma_mps2: imu.accel_sigma_mps2(),
        gyro_sigma_radps: imu.gyro_sigma_radps(),
        gnss: scenario.gnss,
        tf_static: scenario.mounting_tf_static,
        gravimeter_topic: scenario.gravimeter.as_ref().map(|g| g.topic.as_str()),
    };
    let mut gravimeter = scenario
        .gravimeter
        .as_ref()
        .map(|g| (g.every, GravimeterModel::new(g, scenario.seed)));
    let mut log = LogWriter::new(out, format, &info)?;
    let mut prop = traj.propagator(rates.imu_hz, rates.substeps);
    let mut stats = TrajectoryStats::default();
    let n = traj.sample_count(rates.imu_hz);
    let dt_s = 1.0 / rates.imu_hz;
    let period_ns = 1e9 / rates.imu_hz;
    let offset_ns = (scenario.installation.time_offset_s * 1e9).round() as i64;
    let (mut first, mut last, mut bias) = (None, None, scenario.accelerometer.errors.bias_mps2);
    let mut previous: Option<TruthSample> = None;
    let mounting = scenario.mounting.rotation();
    for k in 0..n {
        if k.is_multiple_of(INTERRUPT_POLL) {
            crate::interrupt::check()?;
        }
        let truth = prop.sample(k).map_err(|e| Error::data(e.to_string()))?;
        // Stamps on the exact grid k / imu_hz, rounded to the nanosecond.
        let t_ns = scenario.start_time_ns + (k as f64 * period_ns).round() as u64;
        // An integrating IMU records the interval ending at each sample (none at the first).
        let reading = match (&format, &previous) {
            (Format::JsonIncrements, Some(start)) => {
                let (lat, lon) = (truth.nav.lat_rad, truth.nav.lon_rad);
                let mid = traj.truth(k, truth.t_s - 0.5 * dt_s, lat, lon);
                Some(imu.measure_interval(start, &mid, &truth))
            }
            (Format::JsonIncrements, None) => None,
            _ => Some(imu.measure(&truth)),
        };
        previous = Some(truth);
        if let Some(reading) = &reading {
            log.imu(late_ns(t_ns, offset_ns), reading)?;
            observer.imu(t_ns, &truth, reading);
            bias = reading.bias_mps2;
            stats.push(&truth, reading, dt_s);
        }
        if k == 0 && scenario.mounting_tf_static {
            log.tf_static(t_ns, &mounting)?;
        }
        if k.is_multiple_of(u64::from(rates.attitude_every)) && format == Format::Ros2 {
            log.attitude(t_ns, &reference_attitude(&truth, &mounting, scenario))?;
            stats.attitude_messages += 1;
        }
        if let Some((every, g)) = &mut gravimeter {
            g.push(truth.t_s, -(truth.c_bn * truth.specific_force_mps2).z());
            if k.is_multiple_of(u64::from(*every)) {
                log.gravimeter(t_ns, g.read(truth.t_s))?;
                stats.gravimeter_readings += 1;
            }
        }
        if k.is_multiple_of(u64::from(rates.gnss_every)) {
            let fix = gnss.observe(&truth.nav);
            log.gnss(t_ns, &fix, &truth)?;
            observer.gnss(t_ns, &fix);
            stats.gnss_epochs += 1;
        }
        first.get_or_insert(truth);
        last = Some(truth);
        progress.update(k + 1);
    }
    let out = log.finish()?;
    let (Some(first), Some(last)) = (first, last) else {
        return Err(Error::internal("the simulation produced no sample"));
    };
    let inputs = ReportInputs {
        scenario,
        trajectory: traj,
        format,
        mcap_file: names.mcap_file.to_owned(),
        first_last: (first, last),
        sigmas: (imu.accel_sigma_mps2(), imu.gyro_sigma_radps()),
        final_bias_mps2: bias,
    };
    Ok((out, truth::report(inputs, stats)))
}

/// The IMU's stamp `t_ns` late by `offset_ns` (which may be negative).
fn late_ns(t_ns: u64, offset_ns: i64) -> u64 {
    t_ns.saturating_add_signed(offset_ns)
}

/// The reference attitude of the `ros2` log: the IMU's, or with `[mounting] tf_static` the
/// vehicle's, `C_v^n = C_imu^n (C_imu^v)ᵀ`.
fn reference_attitude(
    truth: &TruthSample,
    mounting: &Rotation<Body, Body>,
    scenario: &Scenario,
) -> Rotation<Body, Ned> {
    if scenario.mounting_tf_static {
        mounting.inverse().and_then(&truth.c_bn)
    } else {
        truth.c_bn
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_file_tracks_position_and_length_like_a_file() {
        let mut d = NoFile::default();
        d.write_all(&[0; 10]).unwrap();
        assert_eq!(d.seek(SeekFrom::Start(4)).unwrap(), 4);
        d.write_all(&[0; 2]).unwrap();
        assert_eq!(d.stream_position().unwrap(), 6);
        assert_eq!(d.seek(SeekFrom::End(0)).unwrap(), 10);
        assert_eq!(d.seek(SeekFrom::Current(-3)).unwrap(), 7);
        assert!(d.seek(SeekFrom::Current(-8)).is_err());
    }
}
