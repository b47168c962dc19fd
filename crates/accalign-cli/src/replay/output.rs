//! The output MCAP of `accalign replay` (contract §5): zstd chunks with summary and index,
//! the compensated channels and, unless disabled, the input channels copied unchanged.
//!
//! | topic | schema | content |
//! | --- | --- | --- |
//! | [`IMU_COMPENSATED`] | `sensor_msgs/msg/Imu` (cdr) | `f_comp` in the input's body axes; angular velocity and orientation passed through |
//! | [`MOTION_ACCEL`] | `geometry_msgs/msg/Vector3Stamped` (cdr) | `a_rel^b` in the input's body axes |
//! | [`D_TERMS`] | `accalign.DTerms` (json) | D1, D2, D, Eötvös, normal gravity, navigation inputs |
//! | [`VERTICAL`] | `accalign.Vertical` (json) | apparent-vertical angle, components, Γ |
//! | [`ALIGNMENT`] | `accalign.Alignment` (json) | running estimate with 1-sigma and observability |

use std::collections::{BTreeMap, HashMap};
use std::io::{Seek, Write};
use std::sync::Arc;

use accalign_core::frames::{Body, Vector};
use mcap::records::MessageHeader;
use mcap::{Compression, WriteOptions};
use serde::Serialize;

use super::engine::{SampleOut, Sink};
use super::nav::TimeNs;
use super::records::{AlignmentRecord, DTermsRecord, VerticalRecord};
use crate::error::{Error, Result};
use crate::input::{LogInfo, LogMessage};
use crate::msg::json::Axes;
use crate::msg::ros::{Header, Imu, Quaternion, RosMessage, Time, Vector3, Vector3Stamped};
use crate::msg::sample::ImuSample;
use crate::schemas::{self, JsonSchemaDoc};

/// Topic of the compensated IMU.
pub const IMU_COMPENSATED: &str = "/accalign/imu_compensated";
/// Topic of the motion acceleration.
pub const MOTION_ACCEL: &str = "/accalign/motion_accel";
/// Topic of the D terms.
pub const D_TERMS: &str = "/accalign/d_terms";
/// Topic of the apparent vertical.
pub const VERTICAL: &str = "/accalign/vertical";
/// Topic of the running alignment estimate.
pub const ALIGNMENT: &str = "/accalign/alignment";

/// Writes the replay's output MCAP.
pub struct McapSink<W: Write + Seek> {
    mcap: mcap::Writer<W>,
    imu: u16,
    motion: u16,
    d_terms: u16,
    vertical: u16,
    alignment: u16,
    inputs: HashMap<u16, Arc<mcap::Channel<'static>>>,
    copied: HashMap<u16, u16>,
    sequence: u32,
}

fn write_error(e: mcap::McapError) -> Error {
    Error::cant_create(format!("writing the output MCAP: {e}"))
}

impl<W: Write + Seek> McapSink<W> {
    /// Starts the file: header and the five output channels.
    pub fn new(w: W) -> Result<Self> {
        let mut mcap = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .profile("ros2")
            .library(format!("accalign {}", env!("CARGO_PKG_VERSION")))
            .create(w)
            .map_err(write_error)?;
        let qos = BTreeMap::from([("offered_qos_profiles".to_owned(), String::new())]);
        let mut ros = |name: &str, text: &str, topic: &str| -> Result<u16> {
            let schema = mcap
                .add_schema(name, "ros2msg", text.as_bytes())
                .map_err(write_error)?;
            mcap.add_channel(schema, topic, "cdr", &qos)
                .map_err(write_error)
        };
        let imu = ros(Imu::TYPE_NAME, Imu::SCHEMA_TEXT, IMU_COMPENSATED)?;
        let motion = ros(
            Vector3Stamped::TYPE_NAME,
            Vector3Stamped::SCHEMA_TEXT,
            MOTION_ACCEL,
        )?;
        let mut json = |doc: JsonSchemaDoc, topic: &str| -> Result<u16> {
            let schema = mcap
                .add_schema(doc.name, schemas::SCHEMA_ENCODING, doc.text.as_bytes())
                .map_err(write_error)?;
            mcap.add_channel(schema, topic, schemas::MESSAGE_ENCODING, &BTreeMap::new())
                .map_err(write_error)
        };
        let d_terms = json(schemas::ACCALIGN_D_TERMS, D_TERMS)?;
        let vertical = json(schemas::ACCALIGN_VERTICAL, VERTICAL)?;
        let alignment = json(schemas::ACCALIGN_ALIGNMENT, ALIGNMENT)?;
        Ok(Self {
            mcap,
            imu,
            motion,
            d_terms,
            vertical,
            alignment,
            inputs: HashMap::new(),
            copied: HashMap::new(),
            sequence: 0,
        })
    }

    /// Writes the summary and footer; the file is complete only after this.
    pub fn finish(mut self) -> Result<()> {
        self.mcap.finish().map_err(write_error)?;
        self.mcap
            .into_inner()
            .flush()
            .map_err(|e| Error::cant_create(format!("writing the output MCAP: {e}")))
    }

    fn put(&mut self, channel_id: u16, log_ns: u64, publish_ns: u64, data: &[u8]) -> Result<()> {
        self.sequence = self.sequence.wrapping_add(1);
        let header = MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: log_ns,
            publish_time: publish_ns,
        };
        self.mcap
            .write_to_known_channel(&header, data)
            .map_err(write_error)
    }

    fn put_json<T: Serialize>(
        &mut self,
        channel_id: u16,
        log_ns: u64,
        publish_ns: u64,
        value: &T,
    ) -> Result<()> {
        let data = serde_json::to_vec(value)
            .map_err(|e| Error::internal(format!("JSON encoding: {e}")))?;
        self.put(channel_id, log_ns, publish_ns, &data)
    }

    fn output_channel(&mut self, input_id: u16) -> Result<Option<u16>> {
        if let Some(&id) = self.copied.get(&input_id) {
            return Ok(Some(id));
        }
        let Some(channel) = self.inputs.get(&input_id).cloned() else {
            return Ok(None);
        };
        let schema_id = match &channel.schema {
            Some(sc) => self
                .mcap
                .add_schema(&sc.name, &sc.encoding, &sc.data)
                .map_err(write_error)?,
            None => 0,
        };
        let id = self
            .mcap
            .add_channel(
                schema_id,
                &channel.topic,
                &channel.message_encoding,
                &channel.metadata,
            )
            .map_err(write_error)?;
        self.copied.insert(input_id, id);
        Ok(Some(id))
    }
}

/// A body vector in the axes of the input messages.
fn in_axes(v: &Vector<Body>, axes: Axes) -> Vector3 {
    match axes {
        Axes::Frd => Vector3::from_core(v),
        Axes::Flu => Vector3::from_core(&v.to_flu()),
    }
}

/// The compensated `sensor_msgs/msg/Imu`: the input message itself when it is one (only the
/// linear acceleration replaced), else one built from the decoded sample.
fn compensated_imu(raw: &LogMessage, imu: &ImuSample, f: Vector3) -> Imu {
    let mut msg = Imu::decode(&raw.data).unwrap_or_else(|_| Imu {
        header: Header {
            stamp: Time::from_ns(imu.time.time_ns),
            frame_id: imu.frame_id.clone(),
        },
        angular_velocity: in_axes(&imu.angular_rate_radps, imu.sensor_axes),
        orientation: Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        },
        orientation_covariance: [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ..Imu::default()
    });
    msg.linear_acceleration = f;
    msg
}

impl<W: Write + Seek> Sink for McapSink<W> {
    fn begin(&mut self, info: &LogInfo) -> Result<()> {
        self.inputs = info
            .channels
            .iter()
            .map(|(&id, c)| (id, Arc::clone(&c.mcap)))
            .collect();
        Ok(())
    }

    fn copy(&mut self, msg: &LogMessage) -> Result<()> {
        match self.output_channel(msg.channel_id)? {
            Some(id) => self.put(id, msg.log_time_ns, msg.publish_time_ns, &msg.data),
            None => Ok(()),
        }
    }

    fn sample(&mut self, s: &SampleOut<'_>) -> Result<()> {
        let (log, publish) = (s.raw.log_time_ns, s.raw.publish_time_ns);
        let axes = s.imu.sensor_axes;
        let imu = compensated_imu(s.raw, s.imu, in_axes(&s.out.f_comp_mps2, axes));
        let data = imu.encode().map_err(|e| Error::internal(e.to_string()))?;
        self.put(self.imu, log, publish, &data)?;
        let motion = Vector3Stamped {
            header: imu.header.clone(),
            vector: in_axes(&s.out.motion_accel_mps2, axes),
        };
        let data = motion
            .encode()
            .map_err(|e| Error::internal(e.to_string()))?;
        self.put(self.motion, log, publish, &data)?;
        let d = DTermsRecord::new(s.t_ns, &s.out, &s.state, s.velocity_source);
        self.put_json(self.d_terms, log, publish, &d)?;
        let v = VerticalRecord::new(s.t_ns, &s.out, s.epsilon_rad, s.f_h_mps2);
        self.put_json(self.vertical, log, publish, &v)
    }

    fn alignment(&mut self, t_ns: TimeNs, rec: &AlignmentRecord) -> Result<()> {
        self.put_json(self.alignment, t_ns, t_ns, rec)
    }
}
