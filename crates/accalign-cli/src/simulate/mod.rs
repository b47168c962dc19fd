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
//! | [`profile`] | smooth C² time profiles with closed-form derivatives |
//! | [`trajectory`] | segment planning, RK4 position integration, true readings |
//! | [`sensor`] | accelerometer/gyro/GNSS error models (ChaCha8, fixed streams) |
//! | [`writer`] | MCAP output (ros2 / json) and atomic files |
//! | [`truth`] | the truth JSON |

pub mod profile;
pub mod scenario;
pub mod sensor;
pub mod trajectory;
pub mod truth;
pub mod writer;

use std::io::{Seek, Write};

use crate::error::{Error, Result};
use crate::progress::Progress;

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

/// Simulates `scenario` (planned as `traj`) into the MCAP sink `out`, returning the sink and the
/// truth report.
/// Errors: a trajectory reaching the poles (exit 65), a write failure (exit 73), Ctrl-C
/// (exit 130).
pub fn simulate<W: Write + Seek>(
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
pub fn simulate_observed<W: Write + Seek>(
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
    };
    let mut log = LogWriter::new(out, format, &info)?;
    let mut prop = traj.propagator(rates.imu_hz, rates.substeps);
    let mut stats = TrajectoryStats::default();
    let n = traj.sample_count(rates.imu_hz);
    let dt_s = 1.0 / rates.imu_hz;
    let period_ns = 1e9 / rates.imu_hz;
    let (mut first, mut last, mut bias) = (None, None, scenario.accelerometer.errors.bias_mps2);
    for k in 0..n {
        if k.is_multiple_of(INTERRUPT_POLL) {
            crate::interrupt::check()?;
        }
        let truth = prop.sample(k).map_err(|e| Error::data(e.to_string()))?;
        // Stamps on the exact grid k / imu_hz, rounded to the nanosecond.
        let t_ns = scenario.start_time_ns + (k as f64 * period_ns).round() as u64;
        let reading = imu.measure(&truth);
        log.imu(t_ns, &reading)?;
        observer.imu(t_ns, &truth, &reading);
        if k.is_multiple_of(u64::from(rates.attitude_every)) && format == Format::Ros2 {
            log.attitude(t_ns, &truth.c_bn)?;
            stats.attitude_messages += 1;
        }
        if k.is_multiple_of(u64::from(rates.gnss_every)) {
            let fix = gnss.observe(&truth.nav);
            log.gnss(t_ns, &fix, &truth)?;
            observer.gnss(t_ns, &fix);
            stats.gnss_epochs += 1;
        }
        stats.push(&truth, &reading, dt_s);
        first.get_or_insert(truth);
        last = Some(truth);
        bias = reading.bias_mps2;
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
