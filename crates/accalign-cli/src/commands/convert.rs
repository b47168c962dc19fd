//! `accalign convert psins IMU.txt AVP.txt -o LOG.mcap`: a PSINS increment file and the
//! master INS's `avp` file joined into one MCAP log that `accalign replay` reads (see
//! [`CONVERT_ABOUT`]).
//!
//! Exit codes (conventions §6): 65 a malformed line (named by file and line) or times that do
//! not increase; 66 an unreadable input; 2 an output naming an input; 73 an existing output
//! (without `--force`) or one that cannot be written; 130 interrupted (no output left).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::iter::Peekable;
use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use mcap::{Compression, WriteOptions};
use serde::Serialize;

use super::Context;
use crate::cli::Format;
use crate::error::{Error, Result, write_stdout};
use crate::msg::json::{Axes, JsonImu, JsonMessage, JsonTime, NavState, Ned3};
use crate::msg::ros::{Quaternion, Vector3};
use crate::output::channels::{json_channel, metadata};
use crate::output::{AtomicOutput, McapOutput, Sequence, Target, refuse_input, write_error};
use crate::progress::Progress;
use crate::readers::ImuRecord;
use crate::readers::psins::{AngleUnit, AvpReader, AvpRecord, PsinsReader};

/// Long help of `accalign convert`.
pub const CONVERT_ABOUT: &str = "\
Convert the text files of another toolbox into an MCAP log that `accalign replay` reads.

`accalign convert psins IMU.txt AVP.txt -o LOG.mcap` joins a PSINS increment file (the format \
`calibrate` reads: three header lines, then integer angle and velocity increments per line, \
body axes right-forward-up) and the master INS's solution in PSINS `avp` text form (ten numbers \
per line: pitch roll yaw vE vN vU lat lon h t; PSINS Euler angles, navigation frame ENU, yaw \
positive from north towards west; angles in degrees unless --avp-angles rad). The log has \
/imu/data (accalign.Imu with delta_v, delta_theta and interval_s in body FRD, stamped at the end \
of each interval) and /nav (accalign.NavState: position, NED velocity, attitude), both on the \
files' own clock (seconds as given, as nanoseconds). The output is written to a temporary file \
and renamed on success; an existing output is kept unless --force.

Example, a laser-gyro IMU beside a master INS:
  accalign convert psins imu.txt avp.txt -o drive.mcap
  accalign replay drive.mcap -o drive-out/";

/// Arguments of `accalign convert`.
#[derive(Args, Debug)]
pub struct ConvertArgs {
    /// The input format.
    #[command(subcommand)]
    pub from: ConvertFrom,
}

/// The formats `convert` reads.
#[derive(Subcommand, Debug)]
pub enum ConvertFrom {
    /// A PSINS increment file and a PSINS avp file of the reference.
    Psins(PsinsArgs),
}

/// Arguments of `accalign convert psins`.
#[derive(Args, Debug)]
pub struct PsinsArgs {
    /// The PSINS increment file of the IMU (as `calibrate --input-format psins` reads).
    #[arg(value_name = "IMU.txt")]
    pub imu: PathBuf,
    /// The reference solution, one line per epoch: pitch roll yaw vE vN vU lat lon h t.
    #[arg(value_name = "AVP.txt")]
    pub avp: PathBuf,
    /// The MCAP log to write.
    #[arg(short, long, value_name = "LOG.mcap")]
    pub output: PathBuf,
    /// Unit of the avp file's attitude, latitude and longitude.
    #[arg(long, value_enum, default_value_t = AngleUnit::Deg)]
    pub avp_angles: AngleUnit,
    /// Replace an existing output file.
    #[arg(long)]
    pub force: bool,
    /// Summary format on stdout.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// IMU topic of the converted log.
pub const IMU_TOPIC: &str = "/imu/data";
/// Reference topic of the converted log.
pub const NAV_TOPIC: &str = "/nav";

/// What `convert` wrote.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ConvertSummary {
    /// Output file.
    pub output: String,
    /// IMU messages written (one per increment line).
    pub imu_messages: u64,
    /// Reference messages written (one per avp line).
    pub nav_messages: u64,
    /// Sampling interval of the IMU (s).
    pub imu_interval_s: f64,
}

/// Runs `accalign convert`.
pub fn run(ctx: &Context, args: &ConvertArgs) -> Result<()> {
    match &args.from {
        ConvertFrom::Psins(psins) => convert_psins(ctx, psins),
    }
}

fn convert_psins(ctx: &Context, args: &PsinsArgs) -> Result<()> {
    crate::interrupt::install();
    let imu = PsinsReader::open(&args.imu)?;
    let interval_s = imu.header().interval_s;
    let avp = AvpReader::open(&args.avp, args.avp_angles)?;
    refuse_input(&args.output, &args.imu)?;
    refuse_input(&args.output, &args.avp)?;
    let out = AtomicOutput::create(&args.output, args.force)?;
    let mut log = PsinsLog::start(out.writer()?, args)?;
    let progress = Progress::new(ctx.progress, None, "convert");
    let mut merged = Merge {
        imu: imu.peekable(),
        avp: avp.peekable(),
    };
    while let Some(next) = merged.next_in_time()? {
        match next {
            Next::Imu(r) => log.imu(&r, interval_s)?,
            Next::Avp(r) => log.nav(&r)?,
        }
        let written = log.summary.imu_messages + log.summary.nav_messages;
        progress.update(written);
        if written.is_multiple_of(4096) {
            crate::interrupt::check()?;
        }
    }
    progress.finish();
    let mut summary = log.finish()?;
    if summary.imu_messages == 0 || summary.nav_messages == 0 {
        let empty = if summary.imu_messages == 0 {
            &args.imu
        } else {
            &args.avp
        };
        return Err(Error::data(format!(
            "{}: no samples after the header",
            empty.display()
        )));
    }
    out.commit(args.force)?;
    summary.output = args.output.display().to_string();
    summary.imu_interval_s = interval_s;
    print_summary(&summary, args.format)
}

/// The next record of either file.
enum Next {
    Imu(ImuRecord),
    Avp(AvpRecord),
}

/// The two files read side by side, the earlier record first (the IMU on a tie).
struct Merge {
    imu: Peekable<PsinsReader>,
    avp: Peekable<AvpReader>,
}

impl Merge {
    fn next_in_time(&mut self) -> Result<Option<Next>> {
        let imu_t = peek_time(&mut self.imu, |r| r.t_ns)?;
        let avp_t = peek_time(&mut self.avp, |r| r.t_ns)?;
        let next = match (imu_t, avp_t) {
            (Some(i), Some(a)) if i <= a => self.imu.next().map(|r| r.map(Next::Imu)),
            (Some(_), None) => self.imu.next().map(|r| r.map(Next::Imu)),
            _ => self.avp.next().map(|r| r.map(Next::Avp)),
        };
        next.transpose()
    }
}

/// The time of the next record, or its error.
fn peek_time<R>(
    records: &mut Peekable<impl Iterator<Item = Result<R>>>,
    time: fn(&R) -> u64,
) -> Result<Option<u64>> {
    if let Some(Err(e)) = records.next_if(Result::is_err) {
        return Err(e);
    }
    Ok(records.peek().and_then(|r| r.as_ref().ok()).map(time))
}

/// The output log being written.
struct PsinsLog {
    out: McapOutput<BufWriter<File>>,
    imu_channel: u16,
    nav_channel: u16,
    summary: ConvertSummary,
}

impl PsinsLog {
    fn start(w: BufWriter<File>, args: &PsinsArgs) -> Result<Self> {
        let mut mcap = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .library(format!("accalign {}", env!("CARGO_PKG_VERSION")))
            .create(w)
            .map_err(write_error)?;
        let name = |p: &Path| p.display().to_string();
        let entries = BTreeMap::from([
            (
                "accalign_version".to_owned(),
                env!("CARGO_PKG_VERSION").to_owned(),
            ),
            ("imu".to_owned(), name(&args.imu)),
            ("avp".to_owned(), name(&args.avp)),
            (
                "avp_angles".to_owned(),
                format!("{:?}", args.avp_angles).to_lowercase(),
            ),
        ]);
        metadata(&mut mcap, "accalign.convert", entries)?;
        let imu_channel = json_channel(&mut mcap, JsonImu::SCHEMA, IMU_TOPIC)?;
        let nav_channel = json_channel(&mut mcap, NavState::SCHEMA, NAV_TOPIC)?;
        Ok(Self {
            out: McapOutput::start(mcap)?,
            imu_channel,
            nav_channel,
            summary: ConvertSummary::default(),
        })
    }

    /// One increment, stamped at the end of its interval.
    fn imu(&mut self, r: &ImuRecord, interval_s: f64) -> Result<()> {
        let message = JsonImu {
            timestamp: Some(JsonTime::from_ns(r.t_ns)),
            frame_id: "imu".to_owned(),
            axes: Axes::Frd,
            delta_v: Some(Vector3::from_core(&(r.f_mps2 * interval_s))),
            delta_theta: Some(Vector3::from_core(&(r.omega_radps * interval_s))),
            interval_s: Some(interval_s),
            ..JsonImu::default()
        };
        self.summary.imu_messages += 1;
        let sequence = Sequence::Given(sequence_number(self.summary.imu_messages));
        let channel = Target::Output(self.imu_channel);
        self.out
            .put_json(channel, sequence, (r.t_ns, r.t_ns), &message)
    }

    /// One reference epoch.
    fn nav(&mut self, r: &AvpRecord) -> Result<()> {
        let [w, x, y, z] = r.c_bn.quaternion_wxyz();
        let message = NavState {
            timestamp: Some(JsonTime::from_ns(r.t_ns)),
            frame_id: "imu".to_owned(),
            latitude: r.position.lat_rad.to_degrees(),
            longitude: r.position.lon_rad.to_degrees(),
            height: r.position.h_m,
            velocity_ned: Some(Ned3::from_core(&r.v_ned_mps)),
            acceleration_ned: None,
            attitude: Some(Quaternion { x, y, z, w }),
        };
        self.summary.nav_messages += 1;
        let sequence = Sequence::Given(sequence_number(self.summary.nav_messages));
        let channel = Target::Output(self.nav_channel);
        self.out
            .put_json(channel, sequence, (r.t_ns, r.t_ns), &message)
    }

    fn finish(self) -> Result<ConvertSummary> {
        self.out.finish()?;
        Ok(self.summary)
    }
}

/// The MCAP sequence number of the `count`-th message of a channel (wrapping at 2³²).
fn sequence_number(count: u64) -> u32 {
    (count & u64::from(u32::MAX)) as u32
}

fn print_summary(s: &ConvertSummary, format: Format) -> Result<()> {
    let text = match format {
        Format::Text => format!(
            "wrote {}: {} IMU messages ({} ms increments) on {IMU_TOPIC}, {} reference messages on {NAV_TOPIC}\n",
            s.output,
            s.imu_messages,
            s.imu_interval_s * 1e3,
            s.nav_messages
        ),
        Format::Json => {
            serde_json::to_string_pretty(s)
                .map_err(|e| Error::internal(format!("serialising the summary: {e}")))?
                + "\n"
        }
    };
    write_stdout(&text)
}
