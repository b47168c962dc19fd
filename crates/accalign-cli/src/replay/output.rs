//! The output MCAP of `accalign replay` (conventions §5): zstd chunks with summary and index,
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
use std::sync::mpsc::{self, Receiver, Sender, SyncSender};
use std::thread::JoinHandle;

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

/// zstd level of the output chunks. Level 1 compresses the replay's output (CDR and JSON
/// floats) as well as the default level 3 (the one-hour benchmark flight: 376 MB against
/// 384 MB) in about two thirds of the time; see BENCHMARKS.md.
const ZSTD_LEVEL: u32 = 1;

/// Bytes of encoded messages per [`Batch`] handed to the writer thread (a few hundred
/// messages: one hand-off per batch, not per message).
const BATCH_BYTES: usize = 256 * 1024;

/// Batches queued for the writer thread at most. With the one being filled, the one being
/// written and the recycled ones, memory stays a few MiB whatever the log's length.
const BATCHES_QUEUED: usize = 4;

/// Writes the replay's output MCAP. The engine's thread encodes the messages (CDR, JSON) into
/// batches; a writer thread owns the [`mcap::Writer`] and does the zstd compression and the
/// file writes, so that the two overlap on two cores. The writer makes exactly the calls, in
/// the same order, that a single-threaded sink would, so the file is the same byte for byte.
///
/// Compression inside the writer stays on its thread (`compression_threads(0)`): mcap's zstd
/// workers only take over a whole chunk at its end and added locking and hand-off without
/// overlap on a 2-core machine (+20 % wall time in `benches/replay.rs`; with the writer
/// thread, 6.8–7.0 s against 5.8 s for the one-hour flight, see BENCHMARKS.md).
pub struct McapSink {
    channels: OutputChannels,
    batch: Batch,
    queue: Option<SyncSender<Command>>,
    recycled: Receiver<Batch>,
    writer: Option<JoinHandle<Result<()>>>,
    /// Encoding buffers reused for every sample (no allocation per message).
    buf: Vec<u8>,
    motion_buf: Vec<u8>,
}

/// The ids of the five output channels.
#[derive(Clone, Copy, Debug)]
struct OutputChannels {
    imu: u16,
    motion: u16,
    d_terms: u16,
    vertical: u16,
    alignment: u16,
}

/// The channel a message goes to.
#[derive(Clone, Copy, Debug)]
enum Target {
    /// An output channel (its id in the output).
    Output(u16),
    /// The copy of an input channel (its id in the input), registered on first use.
    Input(u16),
}

/// One message of a [`Batch`]: channel, log and publish times (ns) and the end of its bytes
/// in [`Batch::data`] (it starts where the previous one ends).
#[derive(Clone, Copy, Debug)]
struct Pending {
    target: Target,
    log_ns: u64,
    publish_ns: u64,
    end: usize,
}

/// Encoded messages on their way to the writer thread, in output order.
#[derive(Debug)]
struct Batch {
    data: Vec<u8>,
    messages: Vec<Pending>,
}

impl Batch {
    /// An empty batch with room for [`BATCH_BYTES`] and a few hundred messages.
    fn with_capacity() -> Self {
        Self {
            data: Vec::with_capacity(BATCH_BYTES + 4096),
            messages: Vec::with_capacity(1024),
        }
    }

    /// Ends a message whose bytes have just been appended to `data`.
    fn push(&mut self, target: Target, log_ns: u64, publish_ns: u64) {
        let end = self.data.len();
        self.messages.push(Pending {
            target,
            log_ns,
            publish_ns,
            end,
        });
    }

    /// Every message with its bytes.
    fn iter(&self) -> impl Iterator<Item = (&Pending, &[u8])> {
        let starts = std::iter::once(0).chain(self.messages.iter().map(|m| m.end));
        self.messages
            .iter()
            .zip(starts)
            .map(|(m, start)| (m, &self.data[start..m.end]))
    }
}

/// What the writer thread is told, in order.
enum Command {
    /// The input's channels, for the copies.
    Begin(HashMap<u16, Arc<mcap::Channel<'static>>>),
    /// Messages to write.
    Write(Batch),
}

fn write_error(e: mcap::McapError) -> Error {
    Error::cant_create(format!("writing the output MCAP: {e}"))
}

/// The writing half of [`McapSink`], on its own thread: the mcap writer, the input channels
/// and their copies in the output, the sequence numbers.
struct Writer<W: Write + Seek> {
    mcap: mcap::Writer<W>,
    inputs: HashMap<u16, Arc<mcap::Channel<'static>>>,
    copied: HashMap<u16, u16>,
    sequence: u32,
}

impl<W: Write + Seek> Writer<W> {
    /// Writes every command of `queue` until the sink hangs up or a write fails, returning
    /// each written batch, emptied, on `recycle`; then finishes the file (also after a
    /// failure: the mcap writer must not be dropped unfinished). The first error wins.
    fn run(mut self, queue: &Receiver<Command>, recycle: &Sender<Batch>) -> Result<()> {
        let written = queue.iter().try_for_each(|command| match command {
            Command::Begin(inputs) => {
                self.inputs = inputs;
                Ok(())
            }
            Command::Write(mut batch) => {
                self.write(&batch)?;
                batch.data.clear();
                batch.messages.clear();
                // The sink may be gone already; then the batch is simply dropped.
                let _ = recycle.send(batch);
                Ok(())
            }
        });
        let finished = self.finish();
        written.and(finished)
    }

    fn write(&mut self, batch: &Batch) -> Result<()> {
        for (m, data) in batch.iter() {
            let channel = match m.target {
                Target::Output(id) => Some(id),
                Target::Input(id) => self.output_channel(id)?,
            };
            if let Some(id) = channel {
                self.put(id, m.log_ns, m.publish_ns, data)?;
            }
        }
        Ok(())
    }

    /// Writes the summary and footer and flushes the file.
    fn finish(mut self) -> Result<()> {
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

    /// The output channel copying input channel `input_id`, added on its first message;
    /// `None` for a channel the input does not declare.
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

/// Starts the file on `w`: header and the five output channels.
fn start_file<W: Write + Seek>(w: W) -> Result<(mcap::Writer<W>, OutputChannels)> {
    let mut mcap = WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .compression_level(ZSTD_LEVEL)
        .compression_threads(0)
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
    let channels = OutputChannels {
        imu,
        motion,
        d_terms: json(schemas::ACCALIGN_D_TERMS, D_TERMS)?,
        vertical: json(schemas::ACCALIGN_VERTICAL, VERTICAL)?,
        alignment: json(schemas::ACCALIGN_ALIGNMENT, ALIGNMENT)?,
    };
    Ok((mcap, channels))
}

impl McapSink {
    /// Starts the file on `w` (header and the five output channels) and the writer thread.
    pub fn new<W: Write + Seek + Send + 'static>(w: W) -> Result<Self> {
        let (mcap, channels) = start_file(w)?;
        let writer = Writer {
            mcap,
            inputs: HashMap::new(),
            copied: HashMap::new(),
            sequence: 0,
        };
        let (queue, commands) = mpsc::sync_channel(BATCHES_QUEUED);
        let (recycle, recycled) = mpsc::channel();
        let handle = std::thread::Builder::new()
            .name("accalign-mcap-writer".to_owned())
            .spawn(move || writer.run(&commands, &recycle))
            .map_err(|e| Error::internal(format!("starting the MCAP writer thread: {e}")))?;
        Ok(Self {
            channels,
            batch: Batch::with_capacity(),
            queue: Some(queue),
            recycled,
            writer: Some(handle),
            buf: Vec::with_capacity(1024),
            motion_buf: Vec::with_capacity(256),
        })
    }

    /// Writes what is left, the summary and the footer; the file is complete only after this.
    pub fn finish(mut self) -> Result<()> {
        let sent = self.send_batch();
        self.queue = None; // hang up: the writer finishes the file
        let finished = self.join_writer();
        sent.and(finished)
    }

    /// The writer thread's result, once it has ended.
    fn join_writer(&mut self) -> Result<()> {
        let handle = self
            .writer
            .take()
            .ok_or_else(|| Error::internal("the MCAP writer thread was already joined"))?;
        handle
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    }

    /// Hands the current batch to the writer thread (if it holds anything) and continues with
    /// a recycled one. A writer that has stopped reports its error.
    fn send_batch(&mut self) -> Result<()> {
        if self.batch.messages.is_empty() {
            return Ok(());
        }
        let next = self
            .recycled
            .try_recv()
            .unwrap_or_else(|_| Batch::with_capacity());
        let batch = std::mem::replace(&mut self.batch, next);
        self.send(Command::Write(batch))
    }

    /// Queues `command` for the writer thread; a writer that has stopped (after a failed
    /// write) reports its error.
    fn send(&mut self, command: Command) -> Result<()> {
        if let Some(queue) = &self.queue
            && queue.send(command).is_ok()
        {
            return Ok(());
        }
        self.queue = None;
        self.join_writer()
            .and(Err(Error::internal("the MCAP writer thread stopped early")))
    }

    /// Ends a message whose bytes have just been appended to the batch; sends a full batch.
    fn queued(&mut self, target: Target, log_ns: u64, publish_ns: u64) -> Result<()> {
        self.batch.push(target, log_ns, publish_ns);
        if self.batch.data.len() >= BATCH_BYTES {
            self.send_batch()?;
        }
        Ok(())
    }

    fn put(&mut self, target: Target, log_ns: u64, publish_ns: u64, data: &[u8]) -> Result<()> {
        self.batch.data.extend_from_slice(data);
        self.queued(target, log_ns, publish_ns)
    }

    /// `value` as JSON, encoded straight into the batch.
    fn put_json<T: Serialize>(
        &mut self,
        channel_id: u16,
        log_ns: u64,
        publish_ns: u64,
        value: &T,
    ) -> Result<()> {
        let start = self.batch.data.len();
        if let Err(e) = serde_json::to_writer(&mut self.batch.data, value) {
            self.batch.data.truncate(start);
            return Err(Error::internal(format!("JSON encoding: {e}")));
        }
        self.queued(Target::Output(channel_id), log_ns, publish_ns)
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
    let mut msg = Imu::decode(&raw.data).unwrap_or_else(|_| fallback_imu(imu));
    msg.linear_acceleration = f;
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

/// Byte offsets in the CDR body of a canonical little-endian `sensor_msgs/msg/Imu`.
struct ImuLayout {
    /// End of the header (stamp and frame_id with its NUL).
    header_end: usize,
    /// Start of `linear_acceleration`.
    linear_acceleration: usize,
}

/// The layout of `data` if it is exactly what [`RosMessage::encode`] writes for an `Imu`
/// (`00 01 00 00`, a NUL-terminated UTF-8 frame_id, zero padding, no trailing bytes): then
/// patching `linear_acceleration` in place gives the same bytes as decode, replace, encode.
fn canonical_imu_layout(data: &[u8]) -> Option<ImuLayout> {
    let body = data.strip_prefix(&[0x00, 0x01, 0x00, 0x00])?;
    let len = u32::from_le_bytes(body.get(8..12)?.try_into().ok()?) as usize;
    let header_end = 12usize.checked_add(len)?;
    let (nul, text) = body.get(12..header_end)?.split_last()?;
    let padded = header_end.div_ceil(8) * 8;
    let canonical = *nul == 0
        && std::str::from_utf8(text).is_ok()
        && body.get(header_end..padded)?.iter().all(|&b| b == 0)
        // orientation 32, its covariance 72, angular velocity 24, its covariance 72, then the
        // linear acceleration 24 and its covariance 72.
        && body.len() == padded + 296;
    canonical.then_some(ImuLayout {
        header_end: 4 + header_end,
        linear_acceleration: 4 + padded + 200,
    })
}

fn put_vector3(out: &mut [u8], v: &Vector3) {
    for (chunk, x) in out.chunks_exact_mut(8).zip([v.x, v.y, v.z]) {
        chunk.copy_from_slice(&x.to_le_bytes());
    }
}

/// The compensated IMU message and the motion acceleration (`Vector3Stamped` with the IMU's
/// header) encoded into `imu_out` and `motion_out`. A canonical ROS `Imu` input is copied and
/// patched in place (no decode, no allocation); anything else goes through the message types.
fn encode_sample(
    raw: &LogMessage,
    imu: &ImuSample,
    f: Vector3,
    motion: Vector3,
    imu_out: &mut Vec<u8>,
    motion_out: &mut Vec<u8>,
) -> Result<()> {
    if let Some(layout) = canonical_imu_layout(&raw.data) {
        imu_out.clear();
        imu_out.extend_from_slice(&raw.data);
        let at = layout.linear_acceleration;
        put_vector3(&mut imu_out[at..at + 24], &f);
        motion_out.clear();
        motion_out.extend_from_slice(&raw.data[..layout.header_end]);
        let padded = 4 + (layout.header_end - 4).div_ceil(8) * 8;
        motion_out.resize(padded + 24, 0);
        put_vector3(&mut motion_out[padded..], &motion);
        return Ok(());
    }
    let msg = compensated_imu(raw, imu, f);
    let err = |e: crate::msg::EncodeError| Error::internal(e.to_string());
    msg.encode_into(imu_out).map_err(err)?;
    Vector3Stamped {
        header: msg.header,
        vector: motion,
    }
    .encode_into(motion_out)
    .map_err(err)
}

impl Sink for McapSink {
    fn begin(&mut self, info: &LogInfo) -> Result<()> {
        let inputs = info
            .channels
            .iter()
            .map(|(&id, c)| (id, Arc::clone(&c.mcap)))
            .collect();
        self.send(Command::Begin(inputs))
    }

    fn copy(&mut self, msg: &LogMessage) -> Result<()> {
        let target = Target::Input(msg.channel_id);
        self.put(target, msg.log_time_ns, msg.publish_time_ns, &msg.data)
    }

    fn sample(&mut self, s: &SampleOut<'_>) -> Result<()> {
        let (log, publish) = (s.raw.log_time_ns, s.raw.publish_time_ns);
        let axes = s.imu.sensor_axes;
        let (mut imu_buf, mut motion_buf) = (
            std::mem::take(&mut self.buf),
            std::mem::take(&mut self.motion_buf),
        );
        let ch = self.channels;
        let written = encode_sample(
            s.raw,
            s.imu,
            in_axes(&s.out.f_comp_mps2, axes),
            in_axes(&s.out.motion_accel_mps2, axes),
            &mut imu_buf,
            &mut motion_buf,
        )
        .and_then(|()| self.put(Target::Output(ch.imu), log, publish, &imu_buf))
        .and_then(|()| self.put(Target::Output(ch.motion), log, publish, &motion_buf));
        (self.buf, self.motion_buf) = (imu_buf, motion_buf);
        written?;
        let d = DTermsRecord::new(s.t_ns, &s.out, &s.state, s.velocity_source);
        self.put_json(ch.d_terms, log, publish, &d)?;
        let v = VerticalRecord::new(s.t_ns, &s.out, s.epsilon_rad, s.f_h_mps2);
        self.put_json(ch.vertical, log, publish, &v)
    }

    fn alignment(&mut self, t_ns: TimeNs, rec: &AlignmentRecord) -> Result<()> {
        self.put_json(self.channels.alignment, t_ns, t_ns, rec)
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
    fn reference(raw: &LogMessage, imu: &ImuSample, f: Vector3, m: Vector3) -> (Vec<u8>, Vec<u8>) {
        let msg = compensated_imu(raw, imu, f);
        let motion = Vector3Stamped {
            header: msg.header.clone(),
            vector: m,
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
                    canonical_imu_layout(&raw.data).is_some(),
                    order == Endianness::Little
                );
                let (mut a, mut b) = (Vec::new(), Vec::new());
                encode_sample(&raw, &sample, f, m, &mut a, &mut b).unwrap();
                let (ra, rb) = reference(&raw, &sample, f, m);
                assert_eq!(a, ra, "imu, frame {frame:?}, {order:?}");
                assert_eq!(b, rb, "motion, frame {frame:?}, {order:?}");
            }
        }
    }

    /// A file in memory that fails every write after `limit` bytes.
    struct FailingFile {
        inner: std::io::Cursor<Vec<u8>>,
        limit: u64,
    }

    impl Write for FailingFile {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if self.inner.position() + buf.len() as u64 > self.limit {
                return Err(std::io::Error::other("disk full"));
            }
            self.inner.write(buf)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl Seek for FailingFile {
        fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
            self.inner.seek(pos)
        }
    }

    /// Writes `n` messages of 1 KiB on the D-terms channel: message `i` holds `i` in its first
    /// 8 bytes, then pseudo-random (incompressible) bytes.
    fn write_numbered(sink: &mut McapSink, n: u64) -> Result<()> {
        let d_terms = Target::Output(sink.channels.d_terms);
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        (0..n).try_for_each(|i| {
            let mut data = i.to_le_bytes().to_vec();
            while data.len() < 1024 {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                data.extend_from_slice(&x.to_le_bytes());
            }
            sink.put(d_terms, i, i, &data)
        })
    }

    #[test]
    fn messages_of_many_batches_arrive_in_order() {
        let path = std::env::temp_dir().join(format!("accalign-sink-{}.mcap", std::process::id()));
        let file = std::fs::File::create(&path).unwrap();
        let mut sink = McapSink::new(std::io::BufWriter::new(file)).unwrap();
        let n = (BATCHES_QUEUED * 3 * BATCH_BYTES / 1024) as u64 + 7;
        write_numbered(&mut sink, n).unwrap();
        sink.finish().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        let mut seen = 0u64;
        for (i, m) in mcap::MessageStream::new(&bytes).unwrap().enumerate() {
            let m = m.unwrap();
            assert_eq!(m.channel.topic, D_TERMS);
            let number = u64::from_le_bytes(m.data[..8].try_into().unwrap());
            assert_eq!(
                (number, m.log_time, m.sequence),
                (i as u64, i as u64, i as u32 + 1)
            );
            seen += 1;
        }
        assert_eq!(seen, n);
    }

    #[test]
    fn a_failing_file_is_reported_not_lost_in_the_writer_thread() {
        let file = FailingFile {
            inner: std::io::Cursor::new(Vec::new()),
            limit: 64 * 1024,
        };
        let mut sink = McapSink::new(file).unwrap();
        let written = write_numbered(&mut sink, 100_000).and_then(|()| sink.finish());
        let e = written.unwrap_err();
        assert!(e.to_string().starts_with("writing the output MCAP"), "{e}");
        assert_eq!(e.exit_code(), 73);
    }

    #[test]
    fn non_canonical_imu_goes_through_the_types() {
        let msg = imu_with_frame("imu_link", 1.0);
        let mut data = msg.encode().unwrap();
        data.extend_from_slice(&[0, 0, 0, 0]); // trailing padding: decodable, not canonical
        assert!(canonical_imu_layout(&data).is_none());
        let raw = LogMessage {
            channel_id: 1,
            sequence: 0,
            log_time_ns: 1,
            publish_time_ns: 1,
            data,
        };
        let sample = imu_from_ros(&msg, 1).unwrap();
        let f = Vector3::default();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        encode_sample(&raw, &sample, f, f, &mut a, &mut b).unwrap();
        assert_eq!((a, b), reference(&raw, &sample, f, f));
        assert!(canonical_imu_layout(&[0, 1, 0, 0, 1]).is_none());
    }
}
