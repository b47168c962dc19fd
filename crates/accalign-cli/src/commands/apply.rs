//! `accalign apply CAL.json IN.mcap -o OUT.mcap`: applies a calibration
//! `f_true = (I + E)^-1 (f_raw − b)` to the linear acceleration of the IMU channel and copies
//! every other channel unchanged (see [`APPLY_ABOUT`]).
//!
//! Exit codes (conventions §6): 65 malformed calibration file (not JSON, wrong schema or axes,
//! non-finite values, singular I + E) or malformed MCAP; 66 unreadable input; 3 no or several
//! IMU channels (name one with `--imu-topic`); 2 output equals the input; 73 output exists
//! (without `--force`) or cannot be written; 130 interrupted (no output left).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use accalign_core::frames::{Body, Vector};
use accalign_core::sensor::TriadCorrection;
use clap::Args;
use mcap::{Compression, WriteOptions};
use serde::Serialize;

use super::Context;
use crate::calibration::file::{AppliedModel, MODEL_TEXT};
use crate::cli::Format;
use crate::error::{Error, Result, write_stdout};
use crate::input::{Input, InputOptions, LogInfo, RoleOverrides, Roles, Scope};
use crate::msg::MessageKind;
use crate::msg::json::{Axes, JsonImu, JsonMessage};
use crate::msg::ros::{Imu, RosMessage, Vector3};
use crate::output::channels::metadata;
use crate::output::{
    AtomicOutput, ChannelCopies, McapOutput, Sequence, Target, refuse_input, write_error,
};
use crate::progress::Progress;

/// Long help of `accalign apply`.
pub const APPLY_ABOUT: &str = "\
Apply a calibration written by `accalign calibrate -o CAL.json` to the IMU channel of an MCAP \
log: every IMU message's linear acceleration f_raw becomes f_true = (I + E)^-1 (f_raw − b) \
(conventions §3; the model is in body FRD and is converted to and from the message's own axes, \
FLU for ROS). Angular velocity, orientation, covariances and stamps are kept. Every other \
channel is copied unchanged, with its schema, log and publish times; IMU messages that cannot \
be decoded as a sample (non-finite values) are copied uncorrected and counted. The output \
(zstd chunks, with summary and index, a metadata record 'accalign.apply') is written to a \
temporary file and renamed on success; the input is never modified (an output path naming the \
input is refused); an existing output is kept unless --force.";

/// Arguments of `accalign apply`.
#[derive(Args, Debug)]
pub struct ApplyArgs {
    /// The calibration file (schema accalign.Calibration; only "axes": "FRD", "bias_mps2"
    /// (m/s²) and "error_matrix" (row-major 3×3) are needed).
    #[arg(value_name = "CAL.json")]
    pub calibration: PathBuf,
    /// The MCAP log to correct (never modified).
    #[arg(value_name = "IN.mcap")]
    pub input: PathBuf,
    /// The corrected MCAP log to write.
    #[arg(short, long, value_name = "OUT.mcap")]
    pub output: PathBuf,
    /// Topic of the IMU channel; needed when the log has several.
    #[arg(long, value_name = "TOPIC")]
    pub imu_topic: Option<String>,
    /// Replace an existing output file.
    #[arg(long)]
    pub force: bool,
    /// Summary format on stdout.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// What `apply` did.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ApplySummary {
    /// Output file.
    pub output: String,
    /// IMU topic corrected.
    pub imu_topic: String,
    /// Messages written (all channels).
    pub messages: u64,
    /// IMU messages corrected.
    pub imu_corrected: u64,
    /// IMU messages copied uncorrected (not decodable as a sample).
    pub imu_uncorrected: u64,
}

/// Runs `accalign apply`.
pub fn run(ctx: &Context, args: &ApplyArgs) -> Result<()> {
    crate::interrupt::install();
    let model = AppliedModel::read(&args.calibration)?;
    let correction = model.correction()?;
    let input = Input::open(&args.input, InputOptions::default())?;
    let overrides = RoleOverrides {
        imu_topic: args.imu_topic.clone(),
        ..RoleOverrides::default()
    };
    let roles = Roles::detect(input.info(), &overrides)?;
    refuse_input(&args.output, &args.input)?;
    let out = AtomicOutput::create(&args.output, args.force)?;
    let mut mcap = start_file(out.writer()?, input.info(), &args.calibration)?;
    mcap.copy_channels(ChannelCopies::of(input.info()))?;
    let mut summary = ApplySummary {
        output: args.output.display().to_string(),
        imu_topic: roles.imu.topic.clone(),
        ..ApplySummary::default()
    };
    let progress = Progress::new(ctx.progress, input.info().message_count, "apply");
    let mut stream = input.stream(&roles, Scope::AllChannels)?;
    while let Some(item) = stream.next() {
        let item = item?;
        let msg = &item.message;
        let corrected = match (&item.decoded.imu, msg.channel_id == roles.imu.channel_id) {
            (Some(Ok(imu)), true) => Some(corrected_data(
                roles.imu.kind,
                &msg.data,
                &imu.specific_force_mps2,
                &correction,
            )?),
            _ => None,
        };
        summary.imu_corrected += u64::from(corrected.is_some());
        summary.imu_uncorrected +=
            u64::from(corrected.is_none() && msg.channel_id == roles.imu.channel_id);
        mcap.put(
            Target::Input(msg.channel_id),
            Sequence::Given(msg.sequence),
            (msg.log_time_ns, msg.publish_time_ns),
            corrected.as_deref().unwrap_or(&msg.data),
        )?;
        summary.messages += 1;
        progress.update(stream.position());
        if summary.messages.is_multiple_of(4096) {
            crate::interrupt::check()?;
        }
    }
    progress.finish();
    mcap.finish()?;
    out.commit(args.force)?;
    print_summary(&summary, args.format)
}

/// The message with its linear acceleration corrected, in the message's own axes.
fn corrected_data(
    kind: MessageKind,
    raw: &[u8],
    f_frd: &Vector<Body>,
    correction: &TriadCorrection,
) -> Result<Vec<u8>> {
    let f = correction.apply(f_frd);
    let encoded = match kind {
        MessageKind::RosImu => {
            let mut m = Imu::decode(raw).map_err(|e| Error::data(e.to_string()))?;
            m.linear_acceleration = Vector3::from_core(&f.to_flu());
            m.encode()
        }
        MessageKind::JsonImu => {
            let mut m = JsonImu::decode(raw).map_err(|e| Error::data(e.to_string()))?;
            let in_axes = |v: Vector<Body>| match m.axes {
                Axes::Flu => Vector3::from_core(&v.to_flu()),
                Axes::Frd => Vector3::from_core(&v),
            };
            // An integrating IMU's message: its velocity increment is the corrected mean
            // specific force over the interval.
            match (m.delta_v, m.interval_s) {
                (Some(_), Some(dt)) => m.delta_v = Some(in_axes(f * dt)),
                _ => m.linear_acceleration = Some(in_axes(f)),
            }
            m.encode()
        }
        other => return Err(Error::internal(format!("{other} is not an IMU type"))),
    };
    encoded.map_err(|e| Error::internal(format!("encoding the corrected IMU message: {e}")))
}

/// Starts the output on `w`: header and the metadata record `accalign.apply`, then the writer
/// thread; the channels are copied from the input as their messages come.
fn start_file(
    w: BufWriter<File>,
    info: &LogInfo,
    calibration: &Path,
) -> Result<McapOutput<BufWriter<File>>> {
    let mut mcap = WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .library(format!("accalign {}", env!("CARGO_PKG_VERSION")))
        .create(w)
        .map_err(write_error)?;
    let entries = BTreeMap::from([
        (
            "accalign_version".to_owned(),
            env!("CARGO_PKG_VERSION").to_owned(),
        ),
        ("calibration".to_owned(), calibration.display().to_string()),
        ("input".to_owned(), info.path.display().to_string()),
        ("model".to_owned(), MODEL_TEXT.to_owned()),
    ]);
    metadata(&mut mcap, "accalign.apply", entries)?;
    McapOutput::start(mcap)
}

fn print_summary(s: &ApplySummary, format: Format) -> Result<()> {
    let text = match format {
        Format::Text => format!(
            "wrote {}: {} messages; {} IMU messages on {} corrected, {} copied uncorrected\n",
            s.output, s.messages, s.imu_corrected, s.imu_topic, s.imu_uncorrected
        ),
        Format::Json => {
            serde_json::to_string_pretty(s)
                .map_err(|e| Error::internal(format!("serialising the summary: {e}")))?
                + "\n"
        }
    };
    write_stdout(&text)
}
