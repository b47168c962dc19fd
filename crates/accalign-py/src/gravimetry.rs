//! `gravity`: the command-line tool's gravity profile (`accalign gravity`, theory §15) run
//! from Python: the profile of each log as NumPy arrays with its summary, and with several logs
//! the crossovers of their lines. Options are checked by the same parsers as the CLI's flags.

use std::path::PathBuf;

use accalign_cli::gravity::filter::Filter;
use accalign_cli::gravity::profile::Columns;
use accalign_cli::gravity::ties::TieSpec;
use accalign_cli::gravity::{self, GravityOptions, output};
use accalign_cli::input::RoleOverrides;
use accalign_cli::replay::{ReplayOptions, fixed_position};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::named;
use crate::io::{invalid, rows, run_interruptible, vec1};

/// A tie from Python: the log it belongs to (file name or stem; none: every log), start and
/// end (s from the log's first message), the station's gravity (mGal).
type PyTie = (Option<String>, f64, f64, f64);

/// Each log's profile arrays with its summary JSON, and the network JSON.
type Profiles<'py> = (Vec<(Bound<'py, PyDict>, String)>, Option<String>);

fn profile_arrays<'py>(py: Python<'py>, c: Columns) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", vec1(py, c.t_s))?;
    d.set_item("latitude_deg", vec1(py, c.lat_deg))?;
    d.set_item("longitude_deg", vec1(py, c.lon_deg))?;
    d.set_item("height_m", vec1(py, c.h_m))?;
    d.set_item("distance_km", vec1(py, c.distance_km))?;
    d.set_item("velocity_ne_mps", rows(py, c.v_ne_mps)?)?;
    d.set_item("f_up_mgal", vec1(py, c.f_up_mgal))?;
    d.set_item("d_mgal", vec1(py, c.d_mgal))?;
    d.set_item("hddot_mgal", vec1(py, c.hddot_mgal))?;
    d.set_item("eotvos_mgal", vec1(py, c.eotvos_mgal))?;
    d.set_item("normal_gravity_mgal", vec1(py, c.gamma_mgal))?;
    d.set_item("disturbance_mgal", vec1(py, c.disturbance_mgal))?;
    d.set_item("disturbance_raw_mgal", vec1(py, c.disturbance_raw_mgal))?;
    d.set_item("sigma_mgal", vec1(py, c.sigma_mgal))?;
    d.set_item("edge", PyArray1::from_vec(py, c.edge))?;
    d.set_item("gap", PyArray1::from_vec(py, c.gap))?;
    Ok(d)
}

/// The profiles of `paths` (each `(arrays, summary JSON)`) and, with `crossovers`, the
/// network of their lines as JSON. `ties` are `(log, start_s, end_s, gravity_mgal)`, `log` the
/// file name or stem of the log they belong to, or none for every log.
#[pyfunction]
#[pyo3(signature = (
    paths, crossovers=false, filter="gaussian:60s", rate_hz=1.0, lag_s=None, max_lag_s=2.0,
    gravimeter_topic=None, gravimeter_units="mgal", lever_arm_m=None, ties=None,
    max_drift_mgal_per_h=10.0, nav_sigma_mps=None, position=None, imu_topic=None,
    fix_topic=None, velocity_topic=None, attitude_topic=None
))]
#[allow(clippy::too_many_arguments)]
pub fn gravity_profiles<'py>(
    py: Python<'py>,
    paths: Vec<PathBuf>,
    crossovers: bool,
    filter: &str,
    rate_hz: f64,
    lag_s: Option<f64>,
    max_lag_s: f64,
    gravimeter_topic: Option<String>,
    gravimeter_units: &str,
    lever_arm_m: Option<(f64, f64, f64)>,
    ties: Option<Vec<PyTie>>,
    max_drift_mgal_per_h: f64,
    nav_sigma_mps: Option<f64>,
    position: Option<(f64, f64, f64)>,
    imu_topic: Option<String>,
    fix_topic: Option<String>,
    velocity_topic: Option<String>,
    attitude_topic: Option<String>,
) -> PyResult<Profiles<'py>> {
    let filter: Filter = filter.parse().map_err(|e| invalid("filter", e))?;
    let check = |arg: &str, ok: bool, want: &str| {
        if ok {
            Ok(())
        } else {
            Err(invalid(arg, want.to_owned()))
        }
    };
    check(
        "rate_hz",
        rate_hz.is_finite() && rate_hz > 0.0 && rate_hz <= 100.0,
        "expected a rate in (0, 100] Hz",
    )?;
    check(
        "max_lag_s",
        (0.0..=60.0).contains(&max_lag_s),
        "expected seconds in [0, 60]",
    )?;
    check(
        "lag_s",
        lag_s.is_none_or(|l| l.is_finite() && l.abs() <= 60.0),
        "expected seconds within ±60",
    )?;
    check(
        "max_drift_mgal_per_h",
        max_drift_mgal_per_h.is_finite() && max_drift_mgal_per_h > 0.0,
        "expected a positive number",
    )?;
    check(
        "nav_sigma_mps",
        nav_sigma_mps.is_none_or(|s| s.is_finite() && s > 0.0),
        "expected a positive number",
    )?;
    let lever = lever_arm_m.map_or([0.0; 3], |(x, y, z)| [x, y, z]);
    check(
        "lever_arm_m",
        lever.iter().all(|c| c.is_finite() && c.abs() <= 100.0),
        "expected three finite lengths within ±100 m",
    )?;
    let ties = ties
        .unwrap_or_default()
        .into_iter()
        .map(|(log, s, e, g)| {
            let prefix = log.map(|l| format!("{l}=")).unwrap_or_default();
            format!("{prefix}{s},{e},{g}")
                .parse::<TieSpec>()
                .map_err(|e| invalid("ties", e))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let position = position
        .map(|(lat, lon, h)| fixed_position(lat, lon, h))
        .transpose()
        .map_err(|e| invalid("position", e))?;
    let units = named("gravimeter_units", gravimeter_units)?;
    let options = |path: PathBuf| {
        let mut r = ReplayOptions::new(path);
        r.progress = false;
        r.position = position;
        r.overrides = RoleOverrides {
            imu_topic: imu_topic.clone(),
            fix_topic: fix_topic.clone(),
            velocity_topic: velocity_topic.clone(),
            attitude_topic: attitude_topic.clone(),
        };
        GravityOptions {
            gravimeter_topic: gravimeter_topic.clone(),
            gravimeter_units: units,
            filter,
            rate_hz,
            lag_s,
            max_lag_s,
            lever_arm_m: lever,
            ties: ties.clone(),
            max_drift_mgal_per_h,
            nav_sigma_mps,
            ..GravityOptions::new(r)
        }
    };
    let jobs: Vec<GravityOptions> = paths.into_iter().map(options).collect();
    let ties_all = ties.clone();
    let (profiles, network) = run_interruptible(py, move || {
        let (profiles, network) = if crossovers {
            let (profiles, net) = gravity::crossovers(&jobs)?;
            let json = serde_json::to_string(&net)
                .map_err(|e| accalign_cli::Error::internal(format!("network JSON: {e}")))?;
            (profiles, Some(json))
        } else {
            let paths: Vec<&std::path::Path> =
                jobs.iter().map(|j| j.replay.input.as_path()).collect();
            gravity::check_tie_logs(&ties_all, &paths)?;
            (
                jobs.iter()
                    .map(gravity::run)
                    .collect::<accalign_cli::Result<Vec<_>>>()?,
                None,
            )
        };
        let profiles = profiles
            .into_iter()
            .map(|g| {
                let summary = serde_json::to_string(&output::summary(&g))
                    .map_err(|e| accalign_cli::Error::internal(format!("summary JSON: {e}")))?;
                Ok((g.profile, summary))
            })
            .collect::<accalign_cli::Result<Vec<_>>>()?;
        Ok((profiles, network))
    })?;
    let out = profiles
        .into_iter()
        .map(|(p, s)| Ok((profile_arrays(py, p)?, s)))
        .collect::<PyResult<Vec<_>>>()?;
    Ok((out, network))
}
