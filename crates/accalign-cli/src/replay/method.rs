//! Which estimate a replay makes, and why (`estimate.method`, theory §12.5): with the gyros
//! against the reference attitude when the log has angular rates and an attitude channel,
//! else from specific force alone. A pass over the rates before the replay finds whether the
//! gyros are alive and the coarse time offset of the IMU stamps (theory §12.3).

use accalign_core::alignment::StateSelection;
use accalign_core::transfer::{JOINT_STATES, LagPeak, TransferSelection};
use nalgebra::Vector3;

use super::ReplayOptions;
use super::records::in_sensor_axes;
use super::transfer::{CoarseOffset, TransferOptions};
use crate::error::{Error, Result};
use crate::input::{Input, Roles, Scope};
use crate::msg::json::Axes;

/// The shortest window of attitude matching (s): also the batch of the sandwich 1-sigma.
const MIN_WINDOW_S: f64 = 5.0;

/// The estimate a replay makes.
#[derive(Clone, Debug)]
pub enum Method {
    /// From specific force alone (theory §9); the reason in words.
    SpecificForce(String),
    /// Specific force and attitude matching with the gyros (theory §12).
    SpecificForceAttitude(TransferOptions),
}

/// The method with the warnings its choice gave.
#[derive(Clone, Debug)]
pub struct Choice {
    /// The method.
    pub method: Method,
    /// Why (for the summary's `estimate.method_reason`).
    pub reason: String,
    /// Warnings for the summary.
    pub warnings: Vec<String>,
}

impl Choice {
    pub(crate) fn specific_force(reason: &str, warnings: Vec<String>) -> Self {
        Self {
            method: Method::SpecificForce(reason.into()),
            reason: reason.into(),
            warnings,
        }
    }

    /// The summary's name of the method.
    pub fn name(&self) -> &'static str {
        match self.method {
            Method::SpecificForce(_) => "specific_force",
            Method::SpecificForceAttitude(_) => "specific_force+attitude",
        }
    }
}

/// Chooses the method for the log of `input` (reading its IMU and attitude channels once when
/// the gyros may be used).
pub fn choose(opts: &ReplayOptions, input: &Input, roles: &Roles) -> Result<Choice> {
    if !opts.gyros {
        return Ok(Choice::specific_force(
            "--no-gyros: specific force alone",
            vec![],
        ));
    }
    if roles.attitude.is_none() {
        return Ok(Choice::specific_force(
            "the log has no reference attitude channel: specific force alone",
            vec![],
        ));
    }
    let max_s = opts.max_time_offset_s;
    let Some(mut coarse) = CoarseOffset::new(max_s.max(0.01)) else {
        return Err(Error::internal(
            "the time-offset search range does not fit the correlator",
        ));
    };
    let mut axes = Axes::Frd;
    for item in input.stream(roles, Scope::RoleChannels)? {
        crate::interrupt::check()?;
        let d = item?.decoded;
        if let Some(Ok(imu)) = &d.imu {
            axes = imu.sensor_axes;
            coarse.imu(imu.time.time_ns, &imu.angular_rate_radps);
        }
        if let Some(Ok(a)) = &d.attitude {
            coarse.attitude(a.time.time_ns, &a.body_to_ned);
        }
    }
    let (alive, seen) = coarse.rates;
    if alive == 0 {
        let why =
            "the IMU's angular rates are all zero (no gyros in the messages): specific force alone";
        let warning = format!(
            "{seen} IMU messages carry no angular rate: the gyros are not used for attitude matching"
        );
        return Ok(Choice::specific_force(why, vec![warning]));
    }
    let mut warnings = Vec::new();
    let coarse_time_offset_s = if max_s > 0.0 {
        match coarse.result() {
            LagPeak::Found { lag_s, .. } => lag_s,
            LagPeak::AtEdge(lag) => {
                warnings.push(format!(
                    "the IMU's rates match the reference best at the edge of the search range ({:+.3} s): the time offset may lie beyond --max-time-offset {max_s} s; it is taken as 0",
                    lag
                ));
                0.0
            }
            LagPeak::NoPeak => {
                warnings.push("no time offset found by correlation (too little rotation): the IMU stamps are taken as they are".into());
                0.0
            }
        }
    } else {
        0.0
    };
    let r = in_sensor_axes(opts.lever_arm_m, axes);
    let window_s = (10.0 * opts.nav.half_window_ns as f64 * 1e-9).max(MIN_WINDOW_S);
    Ok(Choice {
        method: Method::SpecificForceAttitude(TransferOptions {
            selection: selection(&opts.states, opts),
            lever_arm_m: Vector3::new(r[0], r[1], r[2]),
            window_s,
            coarse_time_offset_s,
            limits: limits(opts),
        }),
        reason: "the IMU has angular rates and the log a reference attitude: specific force and attitude matching with the gyros".into(),
        warnings,
    })
}

/// The box of the final solve: the accelerometer states' bounds of the options, none on the
/// gyro bias, lever arm and time offset.
fn limits(opts: &ReplayOptions) -> [f64; JOINT_STATES] {
    let b = &opts.bounds;
    core::array::from_fn(|i| match i {
        0..3 => b.max_bias_mps2,
        3..6 => b.max_misalignment_rad,
        6..9 => b.max_scale_factor_error,
        _ => f64::INFINITY,
    })
}

fn selection(accel: &StateSelection, opts: &ReplayOptions) -> TransferSelection {
    TransferSelection {
        accel: *accel,
        gyro_bias: true,
        lever_arm: opts.estimate_lever_arm,
        time_offset: opts.max_time_offset_s > 0.0,
    }
}
