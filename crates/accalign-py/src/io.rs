//! `replay` and `simulate`: the command-line tool's replay engine and simulator (crate
//! `accalign-cli`) run from Python, returning NumPy arrays (conventions §5, §7).
//!
//! Both build the library's options ([`ReplayOptions`], [`Source`] and
//! [`Files`]) directly from keyword arguments and call the functions `accalign
//! replay` and `accalign simulate` call ([`run_to_file`], [`run_simulation`]), so the checks,
//! the output files (byte for byte) and the summaries are those of the CLI. The work runs on a worker
//! thread while the calling thread waits without the GIL and polls Python's signal handlers: a
//! Ctrl-C stops the run the way it stops the CLI (no output file is left) and raises
//! `KeyboardInterrupt`. The tool's interrupt flag is process-wide: a Ctrl-C stops every run in
//! progress, in any Python thread.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

use accalign_cli::campaign::run::replay_one;
use accalign_cli::campaign::{FuseOptions, GroupBy, LogRecord, Planned, plan, tabulate};
use accalign_cli::input::RoleOverrides;
use accalign_cli::replay::arrays::ArraySink;
use accalign_cli::replay::mounting::MountingSource;
use accalign_cli::replay::{
    NavOptions, ReplayOptions, default_output, fixed_position, mounting_from_degrees, run_to_file,
    seconds_ns,
};
use accalign_cli::simulate::sensor::{GnssReading, ImuReading};
use accalign_cli::simulate::trajectory::TruthSample;
use accalign_cli::simulate::{Files, Observer, Source, default_truth_path, run as run_simulation};
use accalign_cli::{Error, ExitClass, interrupt};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::named;
use crate::error::{CoreError, cli_error};

/// How often the waiting thread runs Python's signal handlers.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Stands for the file name of a scenario given as TOML text.
pub const SCENARIO_STRING: &str = "<string>";

/// Runs `job` on a worker thread while this thread waits with the GIL released, running
/// Python's signal handlers every [`SIGNAL_POLL`]. When one raises (Ctrl-C:
/// `KeyboardInterrupt`), the job is asked to stop through [`interrupt::request`] (its temporary
/// output is removed), waited for, and the handler's exception is returned. Errors of the job
/// become Python exceptions by [`cli_error`]; a panic of the job is resumed here (pyo3 turns it
/// into `PanicException`).
pub fn run_interruptible<T: Send>(
    py: Python<'_>,
    job: impl FnOnce() -> accalign_cli::Result<T> + Send,
) -> PyResult<T> {
    std::thread::scope(|scope| {
        let (tx, mut rx) = mpsc::channel();
        let worker = scope.spawn(move || {
            let _ = tx.send(job());
        });
        loop {
            let (back, received) = py.detach(move || {
                let r = rx.recv_timeout(SIGNAL_POLL);
                (rx, r)
            });
            rx = back;
            match received {
                Ok(result) => {
                    join(py, worker);
                    return result.map_err(cli_error);
                }
                Err(RecvTimeoutError::Disconnected) => {
                    join(py, worker);
                    return Err(cli_error(Error::internal(
                        "the worker stopped without a result",
                    )));
                }
                Err(RecvTimeoutError::Timeout) => {
                    if let Err(e) = py.check_signals() {
                        interrupt::request();
                        join(py, worker);
                        interrupt::clear();
                        return Err(e);
                    }
                }
            }
        }
    })
}

fn join(py: Python<'_>, worker: std::thread::ScopedJoinHandle<'_, ()>) {
    if let Err(panic) = py.detach(move || worker.join()) {
        std::panic::resume_unwind(panic);
    }
}

pub(crate) fn invalid(arg: &str, e: String) -> PyErr {
    CoreError(format!("{arg}: {e}")).into()
}

/// A positive, finite number, else a `ValueError` naming `arg`.
fn positive(arg: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(CoreError::invalid(
            arg,
            format_args!("must be a positive, finite number, got {v}"),
        )
        .into())
    }
}

pub(crate) fn vec1<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

pub(crate) fn rows<'py, const W: usize>(
    py: Python<'py>,
    v: Vec<[f64; W]>,
) -> PyResult<Bound<'py, PyAny>> {
    let n = v.len();
    let a = Array2::from_shape_vec((n, W), v.into_flattened())
        .map_err(|e| CoreError(format!("internal: {e}")))?;
    Ok(a.into_pyarray(py).into_any())
}

fn replay_arrays<'py>(py: Python<'py>, sink: ArraySink) -> PyResult<Bound<'py, PyDict>> {
    let c = sink.samples;
    let d = PyDict::new(py);
    d.set_item("t", vec1(py, c.t_s))?;
    d.set_item("f_meas_mps2", rows(py, c.f_meas_mps2)?)?;
    d.set_item("f_comp_mps2", rows(py, c.f_comp_mps2)?)?;
    d.set_item("motion_accel_mps2", rows(py, c.motion_accel_mps2)?)?;
    d.set_item("d_terms_mps2", rows(py, c.d_terms_mps2)?)?;
    d.set_item(
        "vertical_compensated_mps2",
        vec1(py, c.vertical_compensated_mps2),
    )?;
    d.set_item("eotvos_mps2", vec1(py, c.eotvos_mps2))?;
    d.set_item("normal_gravity_mps2", vec1(py, c.normal_gravity_mps2))?;
    d.set_item("theta_rad", vec1(py, c.theta_rad))?;
    d.set_item("theta_comp_rad", vec1(py, c.theta_compensated_rad))?;
    d.set_item("gamma_mps2", vec1(py, c.gamma_mps2))?;
    d.set_item("position", rows(py, c.position)?)?;
    d.set_item("velocity_ned_mps", rows(py, c.velocity_ned_mps)?)?;
    d.set_item("accel_ned_mps2", rows(py, c.accel_ned_mps2)?)?;
    let a = sink.alignment;
    let al = PyDict::new(py);
    al.set_item("t", vec1(py, a.t_s))?;
    al.set_item("bias_mps2", rows(py, a.bias_mps2)?)?;
    al.set_item("bias_sigma_mps2", rows(py, a.bias_sigma_mps2)?)?;
    al.set_item("misalignment_rad", rows(py, a.misalignment_rad)?)?;
    al.set_item(
        "misalignment_sigma_rad",
        rows(py, a.misalignment_sigma_rad)?,
    )?;
    al.set_item("gyro_bias_radps", rows(py, a.gyro_bias_radps)?)?;
    al.set_item("gyro_bias_sigma_radps", rows(py, a.gyro_bias_sigma_radps)?)?;
    let (tau, tau_sigma): (Vec<f64>, Vec<f64>) =
        a.time_offset_s.iter().map(|[t, s]| (*t, *s)).unzip();
    al.set_item("time_offset_s", vec1(py, tau))?;
    al.set_item("time_offset_sigma_s", vec1(py, tau_sigma))?;
    al.set_item("lever_arm_m", rows(py, a.lever_arm_m)?)?;
    al.set_item("lever_arm_sigma_m", rows(py, a.lever_arm_sigma_m)?)?;
    d.set_item("alignment", al)?;
    Ok(d)
}

/// Replays the MCAP log `path` as `accalign replay` does, with the options of
/// [`ReplayOptions`] given by keyword (the Python layer documents them; `position` and
/// `mounting_deg` in degrees as on the command line), and returns the arrays of the
/// [`accalign_cli::replay::arrays::ArraySink`] with the summary as JSON text. With `output`,
/// the output MCAP is written as the CLI writes it; without, only the role channels are read
/// (nothing is copied, so `counts.channels` lists those).
#[pyfunction]
#[pyo3(signature = (
    path, *, output=None, force=false, copy_input=true, position=None, imu_topic=None,
    fix_topic=None, velocity_topic=None, attitude_topic=None, platform="ned", window_s=2.0,
    gap_limit_s=1.0, max_bias=0.5, max_misalignment_deg=5.0, scale_factors=false,
    mounting_deg=None, alignment_period_s=1.0, gravity_model="closed_form", d_model="exact",
    gyros=true, max_time_offset_s=0.5, lever_arm_m=None, estimate_lever_arm=false,
    mounting_auto=false, record=false, refused=None
))]
#[allow(clippy::too_many_arguments)]
pub fn replay<'py>(
    py: Python<'py>,
    path: PathBuf,
    output: Option<PathBuf>,
    force: bool,
    copy_input: bool,
    position: Option<(f64, f64, f64)>,
    imu_topic: Option<String>,
    fix_topic: Option<String>,
    velocity_topic: Option<String>,
    attitude_topic: Option<String>,
    platform: &str,
    window_s: f64,
    gap_limit_s: f64,
    max_bias: f64,
    max_misalignment_deg: f64,
    scale_factors: bool,
    mounting_deg: Option<(f64, f64, f64)>,
    alignment_period_s: f64,
    gravity_model: &str,
    d_model: &str,
    gyros: bool,
    max_time_offset_s: f64,
    lever_arm_m: Option<(f64, f64, f64)>,
    estimate_lever_arm: bool,
    mounting_auto: bool,
    record: bool,
    refused: Option<String>,
) -> PyResult<(Option<Bound<'py, PyDict>>, String)> {
    let mut opts = ReplayOptions::new(path);
    opts.overrides = RoleOverrides {
        imu_topic,
        fix_topic,
        velocity_topic,
        attitude_topic,
    };
    opts.position = position
        .map(|(lat, lon, h)| fixed_position(lat, lon, h))
        .transpose()
        .map_err(|e| invalid("position", e))?;
    if let Some((r, p, y)) = mounting_deg {
        opts.mounting = mounting_from_degrees(r, p, y).map_err(|e| invalid("mounting_deg", e))?;
        opts.mounting_source = MountingSource::Flag;
    }
    if mounting_auto {
        opts.mounting_source = MountingSource::Auto;
    }
    opts.platform = named("platform", platform)?;
    opts.nav = NavOptions {
        half_window_ns: seconds_ns(positive("window_s", window_s)? / 2.0)
            .map_err(|e| invalid("window_s", e))?,
        gap_limit_ns: seconds_ns(gap_limit_s).map_err(|e| invalid("gap_limit_s", e))?,
    };
    opts.alignment_period_ns =
        seconds_ns(alignment_period_s).map_err(|e| invalid("alignment_period_s", e))?;
    opts.bounds.max_bias_mps2 = positive("max_bias", max_bias)?;
    opts.bounds.max_misalignment_rad =
        positive("max_misalignment_deg", max_misalignment_deg)?.to_radians();
    opts.states.scale_factor = scale_factors;
    opts.gravity_model = named("gravity_model", gravity_model)?;
    opts.d_model = named("d_model", d_model)?;
    opts.progress = false;
    opts.copy_input = copy_input && output.is_some();
    opts.gyros = gyros;
    if !(0.0..=10.0).contains(&max_time_offset_s) {
        return Err(invalid(
            "max_time_offset_s",
            format!("expected seconds in [0, 10], got {max_time_offset_s}"),
        ));
    }
    opts.max_time_offset_s = max_time_offset_s;
    if let Some((x, y, z)) = lever_arm_m {
        if ![x, y, z].iter().all(|c| c.is_finite() && c.abs() <= 100.0) {
            return Err(invalid(
                "lever_arm_m",
                format!("expected three finite lengths within ±100 m, got ({x}, {y}, {z})"),
            ));
        }
        opts.lever_arm_m = [x, y, z];
    }
    opts.estimate_lever_arm = estimate_lever_arm;
    if record {
        return campaign_record(py, opts, output, force, refused).map(|r| (None, r));
    }
    let (sink, summary) = run_interruptible(py, move || {
        let mut sink = ArraySink::default();
        let summary = match &output {
            Some(t) => run_to_file(&opts, t, force, Some(&mut sink))?,
            None => accalign_cli::replay::replay(&opts, &mut sink)?,
        };
        let json = serde_json::to_string(&summary)
            .map_err(|e| Error::internal(format!("serialising the summary: {e}")))?;
        Ok((sink, json))
    })?;
    Ok((Some(replay_arrays(py, sink)?), summary))
}

/// One log of a campaign ([`accalign_cli::campaign::run::replay_one`]): replayed into
/// `output` (default beside the log) with its summary, or refused with `refused` (exit 73);
/// the record as JSON, the log's failure inside it.
fn campaign_record(
    py: Python<'_>,
    opts: ReplayOptions,
    output: Option<PathBuf>,
    force: bool,
    refused: Option<String>,
) -> PyResult<String> {
    let planned = Planned {
        output: output.unwrap_or_else(|| default_output(&opts.input)),
        log: opts.input.clone(),
        refused: refused.map(Error::cant_create),
    };
    let record = run_interruptible(py, move || Ok(replay_one(&opts, &planned, force)))?;
    if record.exit_code == ExitClass::Interrupted.code() {
        return Err(pyo3::exceptions::PyKeyboardInterrupt::new_err(
            record.error.unwrap_or_default(),
        ));
    }
    serde_json::to_string(&record).map_err(|e| CoreError(format!("internal: {e}")).into())
}

/// The plan of a campaign ([`accalign_cli::campaign::plan`]): per log, sorted, its output and
/// why it is refused (another log's output), if it is.
#[pyfunction]
#[pyo3(signature = (paths, output_dir=None))]
pub fn campaign_plan(
    paths: Vec<PathBuf>,
    output_dir: Option<PathBuf>,
) -> Vec<(String, String, Option<String>)> {
    plan(&paths, output_dir.as_deref())
        .into_iter()
        .map(|p| {
            (
                p.log.display().to_string(),
                p.output.display().to_string(),
                p.refused.map(|e| e.message().to_owned()),
            )
        })
        .collect()
}

/// The table of a campaign's records (JSON texts, any order) as CSV and as the campaign's
/// JSON ([`accalign_cli::campaign::tabulate`]), fused per group when `fuse`.
#[pyfunction]
#[pyo3(signature = (records, fuse=false, per_log_bias=true, group_by="all"))]
pub fn campaign_table(
    records: Vec<String>,
    fuse: bool,
    per_log_bias: bool,
    group_by: &str,
) -> PyResult<(String, String)> {
    let group_by = GroupBy::parse(group_by).map_err(|e| invalid("group_by", e))?;
    let records = records
        .iter()
        .map(|r| serde_json::from_str::<LogRecord>(r))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| invalid("records", e.to_string()))?;
    let fuse = fuse.then_some(FuseOptions {
        per_log_bias,
        group_by,
    });
    let table = tabulate(records, fuse.as_ref());
    let csv = table.csv().map_err(cli_error)?;
    let json = serde_json::to_string(&table).map_err(|e| CoreError(format!("internal: {e}")))?;
    Ok((csv, json))
}

/// The simulated samples as columns (vectors in the IMU's body FRD axes or NED).
#[derive(Default)]
struct SimColumns {
    t_s: Vec<f64>,
    f_true: Vec<[f64; 3]>,
    f_meas: Vec<[f64; 3]>,
    omega_true: Vec<[f64; 3]>,
    omega_meas: Vec<[f64; 3]>,
    bias: Vec<[f64; 3]>,
    position: Vec<[f64; 3]>,
    velocity: Vec<[f64; 3]>,
    accel: Vec<[f64; 3]>,
    d_ned: Vec<[f64; 3]>,
    q_nb: Vec<[f64; 4]>,
    euler: Vec<[f64; 3]>,
    gnss_t_s: Vec<f64>,
    gnss_position: Vec<[f64; 3]>,
    gnss_velocity: Vec<[f64; 3]>,
}

impl Observer for SimColumns {
    fn imu(&mut self, t_ns: u64, truth: &TruthSample, reading: &ImuReading) {
        self.t_s.push(t_ns as f64 * 1e-9);
        self.f_true.push(truth.specific_force_mps2.to_array());
        self.f_meas.push(reading.specific_force_mps2.to_array());
        self.omega_true.push(truth.angular_rate_radps.to_array());
        self.omega_meas.push(reading.angular_rate_radps.to_array());
        self.bias.push(reading.bias_mps2.to_array());
        let nav = &truth.nav;
        self.position.push([nav.lat_rad, nav.lon_rad, nav.h_m]);
        self.velocity.push(nav.v_ned_mps.to_array());
        self.accel.push(nav.a_ned_mps2.to_array());
        self.d_ned.push(truth.d_ned_mps2.to_array());
        let [w, x, y, z] = truth.c_bn.quaternion_wxyz();
        self.q_nb.push([x, y, z, w]);
        self.euler.push(truth.vehicle_euler_rad);
    }

    fn gnss(&mut self, t_ns: u64, g: &GnssReading) {
        self.gnss_t_s.push(t_ns as f64 * 1e-9);
        self.gnss_position.push([g.lat_rad, g.lon_rad, g.h_m]);
        self.gnss_velocity.push(g.v_ned_mps.to_array());
    }
}

fn sim_arrays<'py>(py: Python<'py>, c: SimColumns) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", vec1(py, c.t_s))?;
    d.set_item("f_true_mps2", rows(py, c.f_true)?)?;
    d.set_item("f_meas_mps2", rows(py, c.f_meas)?)?;
    d.set_item("omega_true_radps", rows(py, c.omega_true)?)?;
    d.set_item("omega_meas_radps", rows(py, c.omega_meas)?)?;
    d.set_item("bias_mps2", rows(py, c.bias)?)?;
    d.set_item("position", rows(py, c.position)?)?;
    d.set_item("velocity_ned_mps", rows(py, c.velocity)?)?;
    d.set_item("accel_ned_mps2", rows(py, c.accel)?)?;
    d.set_item("d_ned_mps2", rows(py, c.d_ned)?)?;
    d.set_item("q_nb", rows(py, c.q_nb)?)?;
    d.set_item("vehicle_euler_rad", rows(py, c.euler)?)?;
    let g = PyDict::new(py);
    g.set_item("t", vec1(py, c.gnss_t_s))?;
    g.set_item("position", rows(py, c.gnss_position)?)?;
    g.set_item("velocity_ned_mps", rows(py, c.gnss_velocity)?)?;
    d.set_item("gnss", g)?;
    Ok(d)
}

/// Simulates a scenario as `accalign simulate` does: from the file `scenario_path`, or from
/// the TOML `scenario_text` (named [`SCENARIO_STRING`]); `seed` overrides the scenario's.
/// Returns the arrays of every sample and the truth report as JSON text. With `output`, the
/// MCAP and the truth JSON (`truth`, default beside it) are written as the CLI writes them.
#[pyfunction]
#[pyo3(signature = (
    *, scenario_path=None, scenario_text=None, output=None, truth=None, seed=None,
    format="ros2", force=false
))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    scenario_path: Option<PathBuf>,
    scenario_text: Option<String>,
    output: Option<PathBuf>,
    truth: Option<PathBuf>,
    seed: Option<u64>,
    format: &str,
    force: bool,
) -> PyResult<(Bound<'py, PyDict>, String)> {
    let format = named("format", format)?;
    let (columns, report) = run_interruptible(py, move || {
        let mut source = match (scenario_path, scenario_text) {
            (Some(path), None) => Source::from_file(&path)?,
            (None, Some(text)) => Source::from_text(text, "scenario", Path::new(SCENARIO_STRING))?,
            _ => {
                return Err(Error::usage(
                    "give exactly one of scenario_path and scenario_text",
                ));
            }
        };
        if let Some(seed) = seed {
            source.scenario.seed = seed;
        }
        let files = output.map(|log| Files {
            truth: truth.unwrap_or_else(|| default_truth_path(&log)),
            log,
            force,
        });
        let mut columns = SimColumns::default();
        let report = run_simulation(&source, format, files.as_ref(), false, &mut columns)?;
        let json = serde_json::to_string(&report)
            .map_err(|e| Error::internal(format!("serialising the truth report: {e}")))?;
        Ok((columns, json))
    })?;
    Ok((sim_arrays(py, columns)?, report))
}
