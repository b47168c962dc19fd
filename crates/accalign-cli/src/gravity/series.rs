//! What `accalign gravity` takes from a replay: per compensated IMU sample the navigation
//! state, the D terms and the IMU's own vertical channel; the readings of a scalar gravimeter
//! channel; the navigation velocities as logged (for their noise).

use accalign_core::frames::{Ned, Vector};

use crate::error::{Error, Result};
use crate::input::{ChannelInfo, LogInfo, LogMessage};
use crate::msg::json::{JsonGravimeter, JsonMessage};
use crate::msg::ros::{Float64, RosMessage};
use crate::replay::engine::{SampleOut, Sink};
use crate::replay::nav::{TimeNs, seconds_between};
use crate::replay::records::{AlignmentRecord, in_sensor_axes};
use crate::simulate::field::GravimeterUnits;

/// Schema of a CDR gravimeter channel (also spelled `std_msgs/Float64`).
pub const FLOAT64_SCHEMA: &str = "std_msgs/msg/Float64";
/// Schema of a JSON gravimeter channel.
pub const GRAVIMETER_SCHEMA: &str = "accalign.Gravimeter";

/// Per compensated IMU sample (times in s from the log's first message).
#[derive(Clone, Debug, Default)]
pub struct ImuSeries {
    /// Time (s from the log's first message).
    pub t_s: Vec<f64>,
    /// Latitude (rad).
    pub lat_rad: Vec<f64>,
    /// Longitude (rad).
    pub lon_rad: Vec<f64>,
    /// Height above the ellipsoid (m).
    pub h_m: Vec<f64>,
    /// North and east velocity (m/s).
    pub v_ne_mps: Vec<[f64; 2]>,
    /// The vertical D term, `D = ḧ − E` (m/s²).
    pub d_mps2: Vec<f64>,
    /// The Eötvös correction E (m/s²).
    pub eotvos_mps2: Vec<f64>,
    /// Normal gravity γ(φ, h) (m/s²).
    pub gamma_mps2: Vec<f64>,
    /// The IMU's upward specific force, `−(C_b^n f_meas)_D` (m/s²).
    pub f_up_imu_mps2: Vec<f64>,
    /// Height of the sensor above the navigation point, `−(C_b^n r)_D` for the lever arm r
    /// (m; r given in the IMU message axes).
    pub lever_up_m: Vec<f64>,
}

/// The readings of one scalar channel, in m/s².
#[derive(Clone, Debug, Default)]
pub struct Readings {
    /// Time (s from the log's first message).
    pub t_s: Vec<f64>,
    /// Value (m/s²).
    pub value_mps2: Vec<f64>,
}

impl Readings {
    /// Puts the readings in time order (a channel may hold them out of order).
    pub fn sort_by_time(&mut self) {
        let mut pairs: Vec<(f64, f64)> = self
            .t_s
            .iter()
            .copied()
            .zip(self.value_mps2.iter().copied())
            .collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        (self.t_s, self.value_mps2) = pairs.into_iter().unzip();
    }
}

/// The gravimeter channel of the log: `requested` (which must exist and have a gravimeter
/// schema), else the one channel with such a schema; none: the IMU's vertical. Errors (3): a
/// requested topic that is missing or of another schema, several candidates.
pub fn choose(info: &LogInfo, requested: Option<&str>, units: GravimeterUnits) -> Result<Source> {
    let is_gravimeter = |c: &ChannelInfo| {
        (matches!(c.schema_name.as_str(), FLOAT64_SCHEMA | "std_msgs/Float64")
            && c.message_encoding == "cdr")
            || (c.schema_name == GRAVIMETER_SCHEMA && c.message_encoding == "json")
    };
    let chosen: Option<&ChannelInfo> = match requested {
        Some(topic) => {
            let c = info
                .channels
                .values()
                .find(|c| c.topic == topic)
                .ok_or_else(|| {
                    Error::channel(format!(
                        "{}: --gravimeter-topic {topic}: no such channel",
                        info.path.display()
                    ))
                })?;
            if !is_gravimeter(c) {
                return Err(Error::channel(format!(
                    "{}: --gravimeter-topic {topic} has schema `{}` ({}): a gravimeter channel is {FLOAT64_SCHEMA} (cdr) or {GRAVIMETER_SCHEMA} (json)",
                    info.path.display(),
                    c.schema_name,
                    c.message_encoding
                )));
            }
            Some(c)
        }
        None => {
            let found: Vec<&ChannelInfo> = info
                .channels
                .values()
                .filter(|c| is_gravimeter(c))
                .collect();
            match found.as_slice() {
                [] => None,
                [one] => Some(*one),
                many => {
                    return Err(Error::channel(format!(
                        "{}: {} channels could be the gravimeter ({}): name one with --gravimeter-topic",
                        info.path.display(),
                        many.len(),
                        many.iter()
                            .map(|c| c.topic.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )));
                }
            }
        }
    };
    Ok(match chosen {
        None => Source::Imu,
        Some(c) => Source::Gravimeter {
            channel_id: c.id,
            json: c.message_encoding == "json",
            topic: c.topic.clone(),
            units,
        },
    })
}

/// Where the measurement comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// The IMU's vertical channel through the log's attitude.
    Imu,
    /// A scalar gravimeter channel.
    Gravimeter {
        /// Its MCAP channel id.
        channel_id: u16,
        /// JSON (`accalign.Gravimeter`), else CDR (`std_msgs/msg/Float64`).
        json: bool,
        /// Its topic.
        topic: String,
        /// Units of its values.
        units: GravimeterUnits,
    },
}

/// Collects the series of one replay.
#[derive(Debug)]
pub struct GravitySink {
    /// Per-IMU-sample series.
    pub imu: ImuSeries,
    /// The gravimeter's readings (empty for [`Source::Imu`]).
    pub gravimeter: Readings,
    /// Navigation velocities as logged, NED (s from the first message, m/s).
    pub nav_velocity: Vec<(f64, [f64; 3])>,
    /// Navigation positions as logged: latitude, longitude (rad), height (m).
    pub nav_position: Vec<(f64, [f64; 3])>,
    /// Messages of the gravimeter channel that did not decode or were not finite.
    pub rejected_readings: u64,
    /// The measurement.
    pub source: Source,
    lever_arm_m: [f64; 3],
    t0_ns: Option<u64>,
}

impl GravitySink {
    /// A sink for the measurement `source`, the sensor `lever_arm_m` from the navigation
    /// point in the IMU message axes (m).
    pub fn new(source: Source, lever_arm_m: [f64; 3]) -> Self {
        Self {
            imu: ImuSeries::default(),
            gravimeter: Readings::default(),
            nav_velocity: Vec::new(),
            nav_position: Vec::new(),
            rejected_readings: 0,
            source,
            lever_arm_m,
            t0_ns: None,
        }
    }

    fn seconds(&self, t_ns: TimeNs) -> f64 {
        let t0 = self.t0_ns.unwrap_or(t_ns);
        seconds_between(t_ns, t0)
    }

    /// The log's first message time (ns), after [`Sink::begin`].
    pub fn t0_ns(&self) -> u64 {
        self.t0_ns.unwrap_or(0)
    }

    fn reading(&mut self, msg: &LogMessage, json: bool, units: GravimeterUnits) {
        let decoded = if json {
            JsonGravimeter::decode(&msg.data).ok().map(|g| {
                (
                    g.timestamp
                        .and_then(|t| t.to_ns())
                        .unwrap_or(msg.log_time_ns),
                    g.value,
                )
            })
        } else {
            Float64::decode(&msg.data)
                .ok()
                .map(|g| (msg.log_time_ns, g.data))
        };
        match decoded {
            Some((t_ns, v)) if v.is_finite() => {
                let t = self.seconds(t_ns);
                self.gravimeter.t_s.push(t);
                self.gravimeter.value_mps2.push(v * units.to_mps2());
            }
            _ => self.rejected_readings += 1,
        }
    }
}

impl Sink for GravitySink {
    fn begin(&mut self, info: &LogInfo) -> Result<()> {
        self.t0_ns = info.start_ns;
        Ok(())
    }

    fn copy(&mut self, msg: &LogMessage) -> Result<()> {
        if let Source::Gravimeter {
            channel_id,
            json,
            units,
            ..
        } = self.source
            && msg.channel_id == channel_id
        {
            self.reading(msg, json, units);
        }
        Ok(())
    }

    fn sample(&mut self, s: &SampleOut<'_>) -> Result<()> {
        let t = self.seconds(s.t_ns);
        let c = &mut self.imu;
        let st = &s.state;
        c.t_s.push(t);
        c.lat_rad.push(st.lat_rad);
        c.lon_rad.push(st.lon_rad);
        c.h_m.push(st.h_m);
        c.v_ne_mps.push([st.v_ned_mps.north(), st.v_ned_mps.east()]);
        c.d_mps2.push(s.out.d_terms.d_mps2);
        c.eotvos_mps2.push(s.out.eotvos_mps2);
        c.gamma_mps2.push(s.out.normal_gravity_mps2);
        c.f_up_imu_mps2
            .push(-(s.c_bn * s.imu.specific_force_mps2).z());
        // Given in the IMU message axes; FLU ↔ FRD is its own inverse.
        let [x, y, z] = in_sensor_axes(self.lever_arm_m, s.imu.sensor_axes);
        c.lever_up_m.push(-(s.c_bn * Vector::new(x, y, z)).z());
        Ok(())
    }

    fn alignment(&mut self, _: TimeNs, _: &AlignmentRecord) -> Result<()> {
        Ok(())
    }

    fn nav_velocity(&mut self, t_ns: TimeNs, v_ned_mps: &Vector<Ned>) {
        let t = self.seconds(t_ns);
        self.nav_velocity.push((t, v_ned_mps.to_array()));
    }

    fn nav_position(&mut self, t_ns: TimeNs, lat_rad: f64, lon_rad: f64, h_m: f64) {
        let t = self.seconds(t_ns);
        self.nav_position.push((t, [lat_rad, lon_rad, h_m]));
    }
}
