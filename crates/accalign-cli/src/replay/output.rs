//! The output MCAP of `accalign replay` (conventions §5): chunks (zstd, lz4 or none) with
//! summary and index, the channels chosen by [`OutputOptions`] and, unless disabled, the input
//! channels copied unchanged.
//!
//! | topic | schema | content |
//! | --- | --- | --- |
//! | [`IMU_COMPENSATED`] | `sensor_msgs/msg/Imu` (cdr) | `f_comp` in the input's body axes; angular velocity and orientation passed through |
//! | [`MOTION_ACCEL`] | `geometry_msgs/msg/Vector3Stamped` (cdr) | `a_rel^b` in the input's body axes |
//! | [`D_TERMS`] | `accalign_msgs/msg/DTerms` (cdr) or `accalign.DTerms` (json) | D1, D2, D, Eötvös, normal gravity, navigation inputs |
//! | [`VERTICAL`] | `accalign_msgs/msg/Vertical` (cdr) or `accalign.Vertical` (json) | apparent-vertical angle, components, Γ |
//! | [`ALIGNMENT`] | `accalign_msgs/msg/Alignment` (cdr) or `accalign.Alignment` (json) | running estimate with 1-sigma and observability |

use std::io::{Seek, Write};

use accalign_core::frames::{Body, Vector};
use mcap::{Compression, WriteOptions};
use serde::Serialize;

use super::engine::{SampleOut, Sink};
use super::nav::TimeNs;
use super::records::{AlignmentRecord, DTermsRecord, VerticalRecord};
use crate::error::{Error, Result};
use crate::input::{LogInfo, LogMessage};
use crate::msg::accalign::{Alignment, DTerms, Vertical};
use crate::msg::json::Axes;
use crate::msg::patch::{self, Compensation};
use crate::msg::ros::{Header, Imu, Quaternion, RosMessage, Time, Vector3, Vector3Stamped};
use crate::msg::sample::ImuSample;
use crate::output::channels::{json_channel, ros_channel};
use crate::output::{ChannelCopies, McapOutput, Sequence, Target, write_error};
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

/// zstd level of the output chunks. Level 1 compresses the replay's output (CDR and JSON
/// floats) as well as the default level 3 (the one-hour benchmark flight: 376 MB against
/// 384 MB) in about two thirds of the time; see BENCHMARKS.md.
const ZSTD_LEVEL: u32 = 1;

/// One of the replay's output channels (`--outputs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputChannel {
    /// [`IMU_COMPENSATED`].
    Imu,
    /// [`MOTION_ACCEL`].
    Motion,
    /// [`D_TERMS`].
    DTerms,
    /// [`VERTICAL`].
    Vertical,
    /// [`ALIGNMENT`].
    Alignment,
}

accalign_core::named!(
    OutputChannel,
    "output channel",
    [
        (Imu, "imu"),
        (Motion, "motion"),
        (DTerms, "d_terms"),
        (Vertical, "vertical"),
        (Alignment, "alignment")
    ]
);

/// The encoding of the record channels ([`D_TERMS`], [`VERTICAL`], [`ALIGNMENT`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RecordEncoding {
    /// CDR with the `accalign_msgs` `ros2msg` schemas: every viewer and the ROS 2 tools.
    #[default]
    Cdr,
    /// JSON with the JSON Schemas of `schemas/`, for scripts.
    Json,
}

accalign_core::named!(
    RecordEncoding,
    "output encoding",
    [(Cdr, "cdr"), (Json, "json")]
);

/// The compression of the output's chunks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OutputCompression {
    /// zstd, level 1.
    #[default]
    Zstd,
    /// LZ4: larger, faster to write and read.
    Lz4,
    /// None.
    None,
}

accalign_core::named!(
    OutputCompression,
    "compression",
    [(Zstd, "zstd"), (Lz4, "lz4"), (None, "none")]
);

/// What the output MCAP holds and how it is written (conventions §5).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputOptions {
    /// The channels written (`--outputs`, default all).
    pub channels: Vec<OutputChannel>,
    /// The encoding of the record channels.
    pub encoding: RecordEncoding,
    /// The chunk compression.
    pub compression: OutputCompression,
}

impl Default for OutputOptions {
    fn default() -> Self {
        Self {
            channels: <OutputChannel as accalign_core::names::Named>::ALL.to_vec(),
            encoding: RecordEncoding::Cdr,
            compression: OutputCompression::Zstd,
        }
    }
}

/// Writes the replay's output MCAP through [`McapOutput`]: the engine's thread encodes the
/// messages (CDR, JSON), the writer thread compresses and writes them.
///
/// Compression inside the writer stays on its thread (`compression_threads(0)`): mcap's zstd
/// workers only take over a whole chunk at its end and added locking and hand-off without
/// overlap on a 2-core machine (+20 % wall time in `benches/replay.rs`; with the writer
/// thread, 6.8–7.0 s against 5.8 s for the one-hour flight, see BENCHMARKS.md).
pub struct McapSink<W> {
    channels: OutputChannels,
    encoding: RecordEncoding,
    out: McapOutput<W>,
    /// Encoding buffers and messages reused for every sample (no allocation per message).
    buf: Vec<u8>,
    motion_buf: Vec<u8>,
    d_terms: DTerms,
    vertical: Vertical,
    alignment: Alignment,
    /// The gyro bias of the latest running estimate, in the input's axes (rad/s), removed from
    /// the compensated IMU's angular velocity; `None` without the gyros.
    gyro_bias: Option<[f64; 3]>,
}

/// The ids of the output channels written.
#[derive(Clone, Copy, Debug)]
struct OutputChannels {
    imu: Option<u16>,
    motion: Option<u16>,
    d_terms: Option<u16>,
    vertical: Option<u16>,
    alignment: Option<u16>,
}

fn compression(c: OutputCompression) -> Option<Compression> {
    match c {
        OutputCompression::Zstd => Some(Compression::Zstd),
        OutputCompression::Lz4 => Some(Compression::Lz4),
        OutputCompression::None => None,
    }
}

/// Adds the channel `which` on `topic` when `opts` asks for it: CDR of `M`, or the JSON schema
/// `json` when given and the records are JSON.
fn channel<M: RosMessage, W: Write + Seek>(
    mcap: &mut mcap::Writer<W>,
    opts: &OutputOptions,
    which: OutputChannel,
    topic: &str,
    json: Option<JsonSchemaDoc>,
) -> Result<Option<u16>> {
    if !opts.channels.contains(&which) {
        return Ok(None);
    }
    match (json, opts.encoding) {
        (Some(doc), RecordEncoding::Json) => json_channel(mcap, doc, topic).map(Some),
        _ => ros_channel::<M, W>(mcap, topic).map(Some),
    }
}

/// The mcap writer's options of the output: `compression` at level 1 for zstd, on the writer's
/// thread, mcap's default chunk size, profile `ros2`.
pub fn write_options(compression: OutputCompression) -> WriteOptions {
    WriteOptions::new()
        .compression(self::compression(compression))
        .compression_level(ZSTD_LEVEL)
        .compression_threads(0)
        .profile("ros2")
        .library(format!("accalign {}", env!("CARGO_PKG_VERSION")))
}

/// Starts the file on `w`: header and the output channels.
fn start_file<W: Write + Seek>(
    w: W,
    opts: &OutputOptions,
) -> Result<(mcap::Writer<W>, OutputChannels)> {
    let mut mcap = write_options(opts.compression)
        .create(w)
        .map_err(write_error)?;
    let m = &mut mcap;
    let channels = OutputChannels {
        imu: channel::<Imu, W>(m, opts, OutputChannel::Imu, IMU_COMPENSATED, None)?,
        motion: channel::<Vector3Stamped, W>(m, opts, OutputChannel::Motion, MOTION_ACCEL, None)?,
        d_terms: channel::<DTerms, W>(
            m,
            opts,
            OutputChannel::DTerms,
            D_TERMS,
            Some(schemas::ACCALIGN_D_TERMS),
        )?,
        vertical: channel::<Vertical, W>(
            m,
            opts,
            OutputChannel::Vertical,
            VERTICAL,
            Some(schemas::ACCALIGN_VERTICAL),
        )?,
        alignment: channel::<Alignment, W>(
            m,
            opts,
            OutputChannel::Alignment,
            ALIGNMENT,
            Some(schemas::ACCALIGN_ALIGNMENT),
        )?,
    };
    Ok((mcap, channels))
}

impl<W: Write + Seek + Send + 'static> McapSink<W> {
    /// Starts the file on `w` (header and the output channels of `opts`) and the writer
    /// thread.
    pub fn new(w: W, opts: &OutputOptions) -> Result<Self> {
        let (mcap, channels) = start_file(w, opts)?;
        Ok(Self {
            channels,
            encoding: opts.encoding,
            out: McapOutput::start(mcap)?,
            buf: Vec::with_capacity(1024),
            motion_buf: Vec::with_capacity(256),
            d_terms: DTerms::default(),
            vertical: Vertical::default(),
            alignment: Alignment::default(),
            gyro_bias: None,
        })
    }

    /// Writes what is left, the summary and the footer; the file is complete only after this.
    pub fn finish(self) -> Result<()> {
        self.out.finish().map(drop)
    }

    fn put(&mut self, channel: u16, times: (u64, u64), data: &[u8]) -> Result<()> {
        self.out
            .put(Target::Output(channel), Sequence::Next, times, data)
    }

    /// One record on `channel`: `json` as JSON, or `msg` (filled by the caller) as CDR.
    fn put_record<T: Serialize, M: RosMessage>(
        &mut self,
        channel: u16,
        times: (u64, u64),
        json: &T,
        msg: fn(&mut Self) -> &mut M,
    ) -> Result<()> {
        match self.encoding {
            RecordEncoding::Json => {
                self.out
                    .put_json(Target::Output(channel), Sequence::Next, times, json)
            }
            RecordEncoding::Cdr => {
                let mut buf = std::mem::take(&mut self.buf);
                let encoded = msg(self)
                    .encode_into(&mut buf)
                    .map_err(|e| Error::internal(e.to_string()));
                let written = encoded.and_then(|()| self.put(channel, times, &buf));
                self.buf = buf;
                written
            }
        }
    }

    /// The compensated IMU and the motion acceleration, each when it is written.
    fn imu_and_motion(&mut self, s: &SampleOut<'_>, times: (u64, u64)) -> Result<()> {
        let ch = self.channels;
        if ch.imu.is_none() && ch.motion.is_none() {
            return Ok(());
        }
        let axes = s.imu.sensor_axes;
        let (mut imu_buf, mut motion_buf) = (
            std::mem::take(&mut self.buf),
            std::mem::take(&mut self.motion_buf),
        );
        let rate = self.gyro_bias.map(|b| {
            let w = in_axes(&s.imu.angular_rate_radps, axes);
            Vector3 {
                x: w.x - b[0],
                y: w.y - b[1],
                z: w.z - b[2],
            }
        });
        let c = Compensation {
            f: in_axes(&s.out.f_comp_mps2, axes),
            rate,
            motion: in_axes(&s.out.motion_accel_mps2, axes),
        };
        let mut written = encode_sample(s.raw, s.imu, &c, &mut imu_buf, &mut motion_buf);
        if let Some(id) = ch.imu {
            written = written.and_then(|()| self.put(id, times, &imu_buf));
        }
        if let Some(id) = ch.motion {
            written = written.and_then(|()| self.put(id, times, &motion_buf));
        }
        (self.buf, self.motion_buf) = (imu_buf, motion_buf);
        written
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
/// linear acceleration, and the angular velocity when given, replaced), else one built from the
/// decoded sample.
fn compensated_imu(raw: &LogMessage, imu: &ImuSample, c: &Compensation) -> Imu {
    let mut msg = Imu::decode(&raw.data).unwrap_or_else(|_| fallback_imu(imu));
    msg.linear_acceleration = c.f;
    if let Some(rate) = c.rate {
        msg.angular_velocity = rate;
    }
    msg
}

/// An `Imu` message built from the decoded sample, for inputs that are not ROS `Imu`.
fn fallback_imu(imu: &ImuSample) -> Imu {
    Imu {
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
    }
}

/// The compensated IMU message and the motion acceleration (`Vector3Stamped` with the IMU's
/// header) encoded into `imu_out` and `motion_out`. A canonical ROS `Imu` input is copied and
/// patched in place (no decode, no allocation); anything else goes through the message types.
fn encode_sample(
    raw: &LogMessage,
    imu: &ImuSample,
    c: &Compensation,
    imu_out: &mut Vec<u8>,
    motion_out: &mut Vec<u8>,
) -> Result<()> {
    if patch::compensated_imu(&raw.data, c, imu_out, motion_out) {
        return Ok(());
    }
    let msg = compensated_imu(raw, imu, c);
    let err = |e: crate::msg::EncodeError| Error::internal(e.to_string());
    msg.encode_into(imu_out).map_err(err)?;
    Vector3Stamped {
        header: msg.header,
        vector: c.motion,
    }
    .encode_into(motion_out)
    .map_err(err)
}

impl<W: Write + Seek + Send + 'static> Sink for McapSink<W> {
    fn begin(&mut self, info: &LogInfo) -> Result<()> {
        self.out.copy_channels(ChannelCopies::of(info))
    }

    fn copy(&mut self, msg: &LogMessage) -> Result<()> {
        let times = (msg.log_time_ns, msg.publish_time_ns);
        self.out.put(
            Target::Input(msg.channel_id),
            Sequence::Next,
            times,
            &msg.data,
        )
    }

    fn sample(&mut self, s: &SampleOut<'_>) -> Result<()> {
        let times = (s.raw.log_time_ns, s.raw.publish_time_ns);
        self.imu_and_motion(s, times)?;
        let ch = self.channels;
        if let Some(id) = ch.d_terms {
            let d = DTermsRecord::new(s.t_ns, &s.out, &s.state, s.velocity_source);
            if self.encoding == RecordEncoding::Cdr {
                d.fill(&s.imu.frame_id, &mut self.d_terms);
            }
            self.put_record(id, times, &d, |sink| &mut sink.d_terms)?;
        }
        if let Some(id) = ch.vertical {
            let v = VerticalRecord::new(s.t_ns, &s.out, s.epsilon_rad, s.f_h_mps2);
            if self.encoding == RecordEncoding::Cdr {
                v.fill(&s.imu.frame_id, &mut self.vertical);
            }
            self.put_record(id, times, &v, |sink| &mut sink.vertical)?;
        }
        if ch.alignment.is_some() && self.alignment.header.frame_id != s.imu.frame_id {
            self.alignment.header.frame_id.clone_from(&s.imu.frame_id);
        }
        Ok(())
    }

    fn alignment(&mut self, t_ns: TimeNs, rec: &AlignmentRecord) -> Result<()> {
        self.gyro_bias = rec.gyro.as_ref().map(|g| g.gyro_bias_radps);
        let Some(id) = self.channels.alignment else {
            return Ok(());
        };
        if self.encoding == RecordEncoding::Cdr {
            rec.fill(&mut self.alignment);
        }
        self.put_record(id, (t_ns, t_ns), rec, |sink| &mut sink.alignment)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::cdr::{self, Endianness};
    use crate::msg::sample::imu_from_ros;

    fn imu_with_frame(frame_id: &str, k: f64) -> Imu {
        let v = |a: f64| Vector3 {
            x: a + 0.1 * k,
            y: -a * k,
            z: a / (1.0 + k),
        };
        Imu {
            header: Header {
                stamp: Time {
                    sec: 1_700_000_000 + k as i32,
                    nanosec: 5_000_000 * k as u32,
                },
                frame_id: frame_id.to_owned(),
            },
            orientation: Quaternion {
                x: 0.1,
                y: -0.2,
                z: 0.3 * k,
                w: 0.9,
            },
            orientation_covariance: [k; 9],
            angular_velocity: v(0.01),
            angular_velocity_covariance: [1e-6 * k; 9],
            linear_acceleration: v(9.8),
            linear_acceleration_covariance: [2e-6; 9],
        }
    }

    /// What the sink wrote before the in-place patch: decode, replace, encode.
    fn reference(raw: &LogMessage, imu: &ImuSample, c: &Compensation) -> (Vec<u8>, Vec<u8>) {
        let msg = compensated_imu(raw, imu, c);
        let motion = Vector3Stamped {
            header: msg.header.clone(),
            vector: c.motion,
        };
        (msg.encode().unwrap(), motion.encode().unwrap())
    }

    #[test]
    fn patched_imu_bytes_equal_decode_replace_encode() {
        let (f, m) = (
            Vector3 {
                x: 0.25,
                y: -1e-300,
                z: f64::NAN,
            },
            Vector3 {
                x: -0.0,
                y: 3.5,
                z: -9.75,
            },
        );
        for (k, frame) in [
            "",
            "a",
            "imu",
            "imu_lin",
            "imu_link",
            "imu_link9",
            "ünïcode_frame_ø",
        ]
        .iter()
        .enumerate()
        {
            let msg = imu_with_frame(frame, k as f64);
            for order in [Endianness::Little, Endianness::Big] {
                let raw = LogMessage {
                    channel_id: 1,
                    sequence: 0,
                    log_time_ns: 1,
                    publish_time_ns: 1,
                    data: cdr::encode(&msg, order).unwrap(),
                };
                let sample = imu_from_ros(&msg, 1).unwrap();
                assert_eq!(
                    patch::canonical_imu_layout(&raw.data).is_some(),
                    order == Endianness::Little
                );
                let rate = Vector3 {
                    x: 1e-3,
                    y: -2.5,
                    z: 0.0,
                };
                for rate in [None, Some(rate)] {
                    let c = Compensation { f, rate, motion: m };
                    let (mut a, mut b) = (Vec::new(), Vec::new());
                    encode_sample(&raw, &sample, &c, &mut a, &mut b).unwrap();
                    let (ra, rb) = reference(&raw, &sample, &c);
                    assert_eq!(a, ra, "imu, frame {frame:?}, {order:?}, {rate:?}");
                    assert_eq!(b, rb, "motion, frame {frame:?}, {order:?}");
                    let back = Imu::decode(&a).unwrap();
                    assert_eq!(back.angular_velocity, rate.unwrap_or(msg.angular_velocity));
                }
            }
        }
    }

    #[test]
    fn non_canonical_imu_goes_through_the_types() {
        let msg = imu_with_frame("imu_link", 1.0);
        let mut data = msg.encode().unwrap();
        data.extend_from_slice(&[0, 0, 0, 0]); // trailing padding: decodable, not canonical
        assert!(patch::canonical_imu_layout(&data).is_none());
        let raw = LogMessage {
            channel_id: 1,
            sequence: 0,
            log_time_ns: 1,
            publish_time_ns: 1,
            data,
        };
        let sample = imu_from_ros(&msg, 1).unwrap();
        let c = Compensation {
            f: Vector3::default(),
            rate: None,
            motion: Vector3::default(),
        };
        let (mut a, mut b) = (Vec::new(), Vec::new());
        encode_sample(&raw, &sample, &c, &mut a, &mut b).unwrap();
        assert_eq!((a, b), reference(&raw, &sample, &c));
        assert!(patch::canonical_imu_layout(&[0, 1, 0, 0, 1]).is_none());
    }
}
