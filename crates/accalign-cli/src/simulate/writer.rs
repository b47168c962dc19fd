//! The simulated log as MCAP (zstd chunks, summary and indexes), written by [`crate::output`].
//!
//! | format | topic | schema | content |
//! | --- | --- | --- | --- |
//! | `ros2` | [`IMU_TOPIC`] | `sensor_msgs/msg/Imu` (cdr) | specific force and angular rate in body **FLU** (REP-103); orientation unset (`orientation_covariance[0] = -1`); covariances = per-sample noise variances |
//! | `ros2` | [`FIX_TOPIC`] | `sensor_msgs/msg/NavSatFix` (cdr) | latitude/longitude (deg), altitude above the WGS-84 ellipsoid (m), status FIX, diagonal ENU covariance |
//! | `ros2` | [`VELOCITY_TOPIC`] | `geometry_msgs/msg/TwistStamped` (cdr) | velocity relative to the Earth, **ENU** (m/s); angular part zero |
//! | `ros2` | [`ATTITUDE_TOPIC`] | `geometry_msgs/msg/QuaternionStamped` (cdr) | true attitude of the IMU body FLU in world ENU (of the vehicle, `base_link`, with `[mounting] tf_static`) |
//! | `ros2` | [`TF_STATIC_TOPIC`] | `tf2_msgs/msg/TFMessage` (cdr) | with `[mounting] tf_static`: one message at the first sample, `base_link → imu_link` with the mounting |
//! | `json` | [`IMU_TOPIC`] | `accalign.Imu` (json) | as the ROS IMU, `axes = "FLU"`, no orientation |
//! | both | `[gravimeter] topic` (`/gravimeter`) | `std_msgs/msg/Float64` (cdr) / `accalign.Gravimeter` (json) | with `[gravimeter]`: the scalar gravimeter's reading in its `units` |
//! | `json` | [`NAV_TOPIC`] | `accalign.NavState` (json) | GNSS position and NED velocity (with noise), true `dv^n/dt` and true attitude `q_nb` (IMU body FRD → NED) |
//!
//! Every file also has a metadata record `accalign.simulate` (scenario name, seed, format,
//! version, truth file) and the scenario text as an attachment. Message log time = publish time
//! = header stamp. Output is deterministic: single-threaded zstd, no wall-clock times.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::io::{Seek, Write};

use accalign_core::frames::{Body, Enu, Flu, Ned, Rotation, Vector, enu_to_ned, flu_to_frd};
use accalign_core::names::Named;
use mcap::{Attachment, Compression, WriteOptions};

use crate::error::{Error, Result};
use crate::msg::EncodeError;
use crate::msg::json::{
    Axes, JsonGravimeter, JsonImu, JsonMessage, JsonTime, NavState as JsonNavState, Ned3,
};
use crate::msg::ros::{
    Float64, Header, Imu, NavSatFix, NavSatStatus, Quaternion, QuaternionStamped, RosMessage,
    TfMessage, Time, Transform, TransformStamped, Twist, TwistStamped, Vector3,
};
use crate::output::channels::{json_channel, metadata, ros_channel};
use crate::output::{McapOutput, Sequence, Target, write_error};
use crate::replay::mounting::to_ros;

use super::scenario::GnssNoise;
use super::sensor::{GnssReading, ImuReading};
use super::trajectory::TruthSample;

/// IMU topic (both formats).
pub const IMU_TOPIC: &str = "/imu/data";
/// GNSS fix topic (`ros2`).
pub const FIX_TOPIC: &str = "/gnss/fix";
/// GNSS velocity topic (`ros2`).
pub const VELOCITY_TOPIC: &str = "/gnss/velocity";
/// Reference attitude topic (`ros2`).
pub const ATTITUDE_TOPIC: &str = "/reference/attitude";
/// Transform topic of the mounting (`ros2`, `[mounting] tf_static`).
pub const TF_STATIC_TOPIC: &str = "/tf_static";
/// The body frame of the reference attitude, parent of [`IMU_FRAME_ID`] in `/tf_static`.
pub const BODY_FRAME_ID: &str = "base_link";
/// Navigation-state topic (`json`).
pub const NAV_TOPIC: &str = "/nav";
/// `header.frame_id` of the IMU messages.
pub const IMU_FRAME_ID: &str = "imu_link";
/// `header.frame_id` of the NavSatFix messages (the antenna is at the IMU: no lever arm).
pub const GNSS_FRAME_ID: &str = "gnss_antenna";
/// `header.frame_id` of the ENU world frame (velocity, attitude).
pub const WORLD_FRAME_ID: &str = "enu";
/// Name of the metadata record.
pub const METADATA_NAME: &str = "accalign.simulate";

/// The message format of the log.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Format {
    /// ROS 2 messages (CDR, ros2msg schemas), profile `ros2`.
    #[default]
    Ros2,
    /// The project's JSON schemas `accalign.Imu` and `accalign.NavState`.
    Json,
    /// The same with `accalign.Imu` carrying velocity and angle increments (`delta_v`,
    /// `delta_theta`, `interval_s`) instead of rates, as an integrating IMU records them.
    JsonIncrements,
}

accalign_core::named!(
    Format,
    "log format",
    [
        (Ros2, "ros2"),
        (Json, "json"),
        (JsonIncrements, "json-increments")
    ]
);

/// What the log's metadata record and attachment say about its origin.
#[derive(Clone, Debug)]
pub struct LogInfo<'a> {
    /// Scenario name.
    pub scenario_name: &'a str,
    /// Scenario file name (the attachment's name).
    pub scenario_file: &'a str,
    /// Scenario text (attached verbatim).
    pub scenario_text: &'a str,
    /// Seed used.
    pub seed: u64,
    /// File name of the truth JSON beside the log.
    pub truth_file: &'a str,
    /// Stamp of the first sample (ns since the Unix epoch).
    pub start_time_ns: u64,
    /// Per-sample accelerometer noise σ (m/s²), for the IMU covariance.
    pub accel_sigma_mps2: f64,
    /// Per-sample gyroscope noise σ (rad/s), for the IMU covariance.
    pub gyro_sigma_radps: f64,
    /// GNSS noise, for the NavSatFix covariance.
    pub gnss: GnssNoise,
    /// Write the mounting as `/tf_static` (`ros2` only).
    pub tf_static: bool,
    /// Topic of the scalar gravimeter, when the scenario has one.
    pub gravimeter_topic: Option<&'a str>,
}

#[derive(Clone, Copy, Debug, Default)]
struct Channels {
    imu: u16,
    fix: u16,
    velocity: u16,
    attitude: u16,
    nav: u16,
    tf: u16,
    gravimeter: u16,
}

fn encode_error(e: EncodeError) -> Error {
    Error::internal(format!("encoding a message: {e}"))
}

fn diag3(a: f64, b: f64, c: f64) -> [f64; 9] {
    [a, 0.0, 0.0, 0.0, b, 0.0, 0.0, 0.0, c]
}

fn ros_vector<F: accalign_core::Frame>(v: &Vector<F>) -> Vector3 {
    Vector3::from_core(v)
}

fn quaternion([w, x, y, z]: [f64; 4]) -> Quaternion {
    Quaternion { x, y, z, w }
}

/// `C_flu^enu` of an IMU attitude `C_b^n`: body FLU in world ENU (REP-103).
pub fn ros_orientation(c_bn: &Rotation<Body, Ned>) -> Rotation<Flu, Enu> {
    flu_to_frd()
        .and_then(c_bn)
        .and_then(&enu_to_ned().inverse())
}

/// A streaming MCAP writer of simulated messages.
pub struct LogWriter<W> {
    out: McapOutput<W>,
    format: Format,
    ch: Channels,
    sequence: Vec<u32>,
    imu: Imu,
    json_imu: JsonImu,
    fix_covariance: [f64; 9],
    fix_covariance_type: u8,
}

impl<W: Write + Seek + Send + 'static> LogWriter<W> {
    /// Starts the file: header, schemas, channels, metadata and the scenario attachment.
    pub fn new(w: W, format: Format, info: &LogInfo<'_>) -> Result<Self> {
        let profile = if format == Format::Ros2 { "ros2" } else { "" };
        let mut mcap = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .compression_threads(0)
            .profile(profile)
            .library(format!("accalign {}", env!("CARGO_PKG_VERSION")))
            .create(w)
            .map_err(write_error)?;
        write_provenance(&mut mcap, format, info)?;
        let mut ch = match format {
            Format::Ros2 => ros_channels(&mut mcap, info.tf_static)?,
            Format::Json | Format::JsonIncrements => json_channels(&mut mcap)?,
        };
        if let Some(topic) = info.gravimeter_topic {
            ch.gravimeter = match format {
                Format::Ros2 => ros_channel::<Float64, W>(&mut mcap, topic)?,
                Format::Json | Format::JsonIncrements => {
                    json_channel(&mut mcap, JsonGravimeter::SCHEMA, topic)?
                }
            };
        }
        let (sa, sg) = (info.accel_sigma_mps2.powi(2), info.gyro_sigma_radps.powi(2));
        let mut orientation_covariance = [0.0; 9];
        orientation_covariance[0] = -1.0;
        let imu = Imu {
            header: Header {
                stamp: Time::default(),
                frame_id: IMU_FRAME_ID.to_owned(),
            },
            orientation_covariance,
            angular_velocity_covariance: diag3(sg, sg, sg),
            linear_acceleration_covariance: diag3(sa, sa, sa),
            ..Imu::default()
        };
        let json_imu = JsonImu {
            frame_id: IMU_FRAME_ID.to_owned(),
            axes: Axes::Flu,
            angular_velocity_covariance: Some(diag3(sg, sg, sg)),
            linear_acceleration_covariance: Some(diag3(sa, sa, sa)),
            ..JsonImu::default()
        };
        let (h2, v2) = (
            info.gnss.horizontal_sigma_m.powi(2),
            info.gnss.vertical_sigma_m.powi(2),
        );
        Ok(Self {
            out: McapOutput::start(mcap)?,
            format,
            ch,
            sequence: vec![0; 8],
            imu,
            json_imu,
            fix_covariance: diag3(h2, h2, v2),
            // DIAGONAL_KNOWN when there is noise, else UNKNOWN.
            fix_covariance_type: if h2 + v2 > 0.0 { 2 } else { 0 },
        })
    }

    fn put(&mut self, channel_id: u16, t_ns: u64, data: &[u8]) -> Result<()> {
        let slot = usize::from(channel_id);
        if slot >= self.sequence.len() {
            self.sequence.resize(slot + 1, 0);
        }
        let sequence = self.sequence[slot];
        self.sequence[slot] = sequence.wrapping_add(1);
        self.out.put(
            Target::Output(channel_id),
            Sequence::Given(sequence),
            (t_ns, t_ns),
            data,
        )
    }

    /// One IMU message at `t_ns` (ns since the epoch), vectors converted FRD → FLU.
    pub fn imu(&mut self, t_ns: u64, r: &ImuReading) -> Result<()> {
        let f = ros_vector(&r.specific_force_mps2.to_flu());
        let w = ros_vector(&r.angular_rate_radps.to_flu());
        let data = match self.format {
            Format::Ros2 => {
                self.imu.header.stamp = Time::from_ns(t_ns);
                self.imu.linear_acceleration = f;
                self.imu.angular_velocity = w;
                self.imu.encode()
            }
            Format::Json => {
                self.json_imu.timestamp = Some(JsonTime::from_ns(t_ns));
                self.json_imu.linear_acceleration = Some(f);
                self.json_imu.angular_velocity = Some(w);
                self.json_imu.encode()
            }
            Format::JsonIncrements => {
                let dt = r.interval_s;
                self.json_imu.timestamp = Some(JsonTime::from_ns(t_ns));
                self.json_imu.delta_v = Some(ros_vector(&(r.specific_force_mps2 * dt).to_flu()));
                self.json_imu.delta_theta = Some(ros_vector(&(r.angular_rate_radps * dt).to_flu()));
                self.json_imu.interval_s = Some(dt);
                self.json_imu.encode()
            }
        }
        .map_err(encode_error)?;
        self.put(self.ch.imu, t_ns, &data)
    }

    /// The mounting `C_imu^body` (FRD) as a `/tf_static` transform `base_link → imu_link`
    /// (rotation in FLU, REP-103); nothing in the `json` formats.
    pub fn tf_static(&mut self, t_ns: u64, mounting: &Rotation<Body, Body>) -> Result<()> {
        if self.format != Format::Ros2 {
            return Ok(());
        }
        let msg = TfMessage {
            transforms: vec![TransformStamped {
                header: Header {
                    stamp: Time::from_ns(t_ns),
                    frame_id: BODY_FRAME_ID.to_owned(),
                },
                child_frame_id: IMU_FRAME_ID.to_owned(),
                transform: Transform {
                    rotation: quaternion(to_ros(mounting).quaternion_wxyz()),
                    ..Transform::default()
                },
            }],
        };
        let data = msg.encode().map_err(encode_error)?;
        self.put(self.ch.tf, t_ns, &data)
    }

    /// The reference attitude (body FLU in ENU) at `t_ns`; nothing in the `json` format, whose
    /// attitude rides in the NavState messages.
    pub fn attitude(&mut self, t_ns: u64, c_bn: &Rotation<Body, Ned>) -> Result<()> {
        if self.format != Format::Ros2 {
            return Ok(());
        }
        let msg = QuaternionStamped {
            header: Header {
                stamp: Time::from_ns(t_ns),
                frame_id: WORLD_FRAME_ID.to_owned(),
            },
            quaternion: quaternion(ros_orientation(c_bn).quaternion_wxyz()),
        };
        let data = msg.encode().map_err(encode_error)?;
        self.put(self.ch.attitude, t_ns, &data)
    }

    /// One GNSS epoch at `t_ns`: NavSatFix + TwistStamped (`ros2`) or one NavState (`json`,
    /// with the true `dv^n/dt` and attitude of `truth`).
    pub fn gnss(&mut self, t_ns: u64, g: &GnssReading, truth: &TruthSample) -> Result<()> {
        match self.format {
            Format::Ros2 => self.ros_gnss(t_ns, g),
            Format::Json | Format::JsonIncrements => self.json_nav(t_ns, g, truth),
        }
    }

    fn ros_gnss(&mut self, t_ns: u64, g: &GnssReading) -> Result<()> {
        let stamp = Time::from_ns(t_ns);
        let fix = NavSatFix {
            header: Header {
                stamp,
                frame_id: GNSS_FRAME_ID.to_owned(),
            },
            status: NavSatStatus {
                status: 0,
                service: 1,
            },
            latitude: g.lat_rad.to_degrees(),
            longitude: g.lon_rad.to_degrees(),
            altitude: g.h_m,
            position_covariance: self.fix_covariance,
            position_covariance_type: self.fix_covariance_type,
        };
        let data = fix.encode().map_err(encode_error)?;
        self.put(self.ch.fix, t_ns, &data)?;
        let twist = TwistStamped {
            header: Header {
                stamp,
                frame_id: WORLD_FRAME_ID.to_owned(),
            },
            twist: Twist {
                linear: ros_vector(&g.v_ned_mps.to_enu()),
                angular: Vector3::default(),
            },
        };
        let data = twist.encode().map_err(encode_error)?;
        self.put(self.ch.velocity, t_ns, &data)
    }

    fn json_nav(&mut self, t_ns: u64, g: &GnssReading, truth: &TruthSample) -> Result<()> {
        let msg = JsonNavState {
            timestamp: Some(JsonTime::from_ns(t_ns)),
            frame_id: IMU_FRAME_ID.to_owned(),
            latitude: g.lat_rad.to_degrees(),
            longitude: g.lon_rad.to_degrees(),
            height: g.h_m,
            velocity_ned: Some(Ned3::from_core(&g.v_ned_mps)),
            acceleration_ned: Some(Ned3::from_core(&truth.nav.a_ned_mps2)),
            attitude: Some(quaternion(truth.c_bn.quaternion_wxyz())),
        };
        let data = msg.encode().map_err(encode_error)?;
        self.put(self.ch.nav, t_ns, &data)
    }

    /// One gravimeter reading at `t_ns`, in the unit of its topic: `std_msgs/msg/Float64`
    /// (`ros2`, no header: the log time is the stamp) or `accalign.Gravimeter` (`json`).
    pub fn gravimeter(&mut self, t_ns: u64, value: f64) -> Result<()> {
        let data = match self.format {
            Format::Ros2 => Float64 { data: value }.encode(),
            Format::Json | Format::JsonIncrements => JsonGravimeter {
                timestamp: Some(JsonTime::from_ns(t_ns)),
                value,
            }
            .encode(),
        }
        .map_err(encode_error)?;
        self.put(self.ch.gravimeter, t_ns, &data)
    }

    /// Writes the summary and footer and hands back the sink, flushed.
    pub fn finish(self) -> Result<W> {
        self.out.finish()
    }
}

fn write_provenance<W: Write + Seek>(
    mcap: &mut mcap::Writer<W>,
    format: Format,
    info: &LogInfo<'_>,
) -> Result<()> {
    let entries = BTreeMap::from([
        (
            "accalign_version".to_owned(),
            env!("CARGO_PKG_VERSION").to_owned(),
        ),
        ("format".to_owned(), format.name().to_owned()),
        ("scenario".to_owned(), info.scenario_name.to_owned()),
        ("scenario_file".to_owned(), info.scenario_file.to_owned()),
        ("seed".to_owned(), info.seed.to_string()),
        ("truth_file".to_owned(), info.truth_file.to_owned()),
    ]);
    metadata(mcap, METADATA_NAME, entries)?;
    mcap.attach(&Attachment {
        log_time: info.start_time_ns,
        create_time: info.start_time_ns,
        name: info.scenario_file.to_owned(),
        media_type: "application/toml".to_owned(),
        data: Cow::Borrowed(info.scenario_text.as_bytes()),
    })
    .map_err(write_error)
}

fn ros_channels<W: Write + Seek>(mcap: &mut mcap::Writer<W>, tf_static: bool) -> Result<Channels> {
    Ok(Channels {
        imu: ros_channel::<Imu, W>(mcap, IMU_TOPIC)?,
        fix: ros_channel::<NavSatFix, W>(mcap, FIX_TOPIC)?,
        velocity: ros_channel::<TwistStamped, W>(mcap, VELOCITY_TOPIC)?,
        attitude: ros_channel::<QuaternionStamped, W>(mcap, ATTITUDE_TOPIC)?,
        nav: 0,
        gravimeter: 0,
        tf: if tf_static {
            ros_channel::<TfMessage, W>(mcap, TF_STATIC_TOPIC)?
        } else {
            0
        },
    })
}

fn json_channels<W: Write + Seek>(mcap: &mut mcap::Writer<W>) -> Result<Channels> {
    Ok(Channels {
        imu: json_channel(mcap, JsonImu::SCHEMA, IMU_TOPIC)?,
        nav: json_channel(mcap, JsonNavState::SCHEMA, NAV_TOPIC)?,
        ..Channels::default()
    })
}
