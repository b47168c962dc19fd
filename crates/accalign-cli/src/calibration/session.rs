//! One pass over a calibration session: the IMU samples of an MCAP channel, a PSINS file or a
//! CSV file go through the static-interval detector ([`crate::statics`]); the place comes from
//! the PSINS header or the mean of the MCAP fix channel.

use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

use accalign_core::frames::{Body, Vector};

use crate::error::{Error, Result};
use crate::input::{Input, InputOptions, RoleOverrides, Roles, Scope};
use crate::msg::json::Axes;
use crate::msg::sample::{GeoPosition, ImuSample, Velocity};
use crate::progress::Progress;
use crate::readers::csv::{CsvOptions, CsvReader};
use crate::readers::psins::PsinsReader;
use crate::readers::{ImuRecord, SensorAxes};
use crate::statics::{StaticConfig, StaticDetector, StaticReport};

/// The file format of a session.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum InputFormat {
    /// From the file name (`.mcap`, `.csv`, `.imu`), else from its first bytes.
    #[default]
    Auto,
    /// An MCAP log with an IMU channel (sensor_msgs/msg/Imu or accalign.Imu).
    Mcap,
    /// The PSINS quantized increment text format.
    Psins,
    /// CSV `t,ax,ay,az[,gx,gy,gz]`.
    Csv,
}

/// How to read a session.
#[derive(Clone, Debug, Default)]
pub struct SessionOptions {
    /// File format.
    pub format: InputFormat,
    /// CSV settings.
    pub csv: CsvOptions,
    /// MCAP topic overrides.
    pub overrides: RoleOverrides,
    /// Static detector settings.
    pub statics: StaticConfig,
    /// Draw a progress bar.
    pub progress: bool,
}

/// Where the place of the session came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Place {
    /// The position.
    pub position: GeoPosition,
    /// A description of its source.
    pub source: String,
}

/// What a pass over a session found.
#[derive(Clone, Debug)]
pub struct Session {
    /// The input file.
    pub path: PathBuf,
    /// Its format (resolved).
    pub format: InputFormat,
    /// Axes of the input's vectors (results are also given in these).
    pub sensor_axes: SensorAxes,
    /// IMU topic (MCAP only).
    pub imu_topic: Option<String>,
    /// The place, if the input gives one.
    pub place: Option<Place>,
    /// IMU samples used.
    pub imu_samples: u64,
    /// IMU samples skipped (rejected by the decoder: non-finite values).
    pub skipped_samples: u64,
    /// Static intervals and the detector's noise floor and thresholds.
    pub statics: StaticReport,
}

/// Reads the session at `path` (exit 66 unreadable, 65 malformed, 3 no IMU channel).
pub fn read_session(path: &Path, opts: &SessionOptions) -> Result<Session> {
    let format = resolve_format(path, opts.format)?;
    let mut detector = StaticDetector::new(opts.statics.clone());
    let mut session = Session {
        path: path.to_owned(),
        format,
        sensor_axes: SensorAxes::Frd,
        imu_topic: None,
        place: None,
        imu_samples: 0,
        skipped_samples: 0,
        // Replaced by the detector's report after the pass.
        statics: StaticDetector::new(opts.statics.clone()).finish(),
    };
    match format {
        InputFormat::Mcap => read_mcap(path, opts, &mut session, &mut detector)?,
        InputFormat::Psins => {
            let reader = PsinsReader::open(path)?;
            session.sensor_axes = reader.axes();
            session.place = Some(Place {
                position: reader.header().position,
                source: "the PSINS header (line 2)".into(),
            });
            feed(reader, &mut session, &mut detector)?;
        }
        InputFormat::Csv | InputFormat::Auto => {
            session.sensor_axes = opts.csv.axes;
            feed(
                CsvReader::open(path, opts.csv)?,
                &mut session,
                &mut detector,
            )?;
        }
    }
    session.statics = detector.finish();
    if session.imu_samples == 0 {
        return Err(Error::data(format!("{}: no IMU samples", path.display())));
    }
    Ok(session)
}

/// How often (samples) a pass looks for Ctrl-C.
const INTERRUPT_POLL: u64 = 4096;

fn feed(
    records: impl Iterator<Item = Result<ImuRecord>>,
    session: &mut Session,
    detector: &mut StaticDetector,
) -> Result<()> {
    for r in records {
        let r = r?;
        detector.push(r.t_ns, &r.f_mps2, &r.omega_radps);
        session.imu_samples += 1;
        if session.imu_samples.is_multiple_of(INTERRUPT_POLL) {
            crate::interrupt::check()?;
        }
    }
    Ok(())
}

/// Mean of the fixes (latitude, longitude, height; a static session does not move).
#[derive(Default)]
struct FixMean {
    n: u64,
    sum: [f64; 3],
}

impl FixMean {
    fn push(&mut self, p: &GeoPosition) {
        self.n += 1;
        for (s, v) in self.sum.iter_mut().zip([p.lat_rad, p.lon_rad, p.h_m]) {
            *s += v;
        }
    }

    fn place(&self, topic: &str) -> Option<Place> {
        (self.n > 0).then(|| {
            let [lat, lon, h] = self.sum.map(|s| s / self.n as f64);
            Place {
                position: GeoPosition {
                    lat_rad: lat,
                    lon_rad: lon,
                    h_m: h,
                },
                source: format!("the mean of {} fixes of channel '{topic}'", self.n),
            }
        })
    }
}

fn read_mcap(
    path: &Path,
    opts: &SessionOptions,
    session: &mut Session,
    detector: &mut StaticDetector,
) -> Result<()> {
    let input = Input::open(path, InputOptions::default())?;
    let roles = Roles::detect(input.info(), &opts.overrides)?;
    session.imu_topic = Some(roles.imu.topic.clone());
    let progress = Progress::new(opts.progress, input.info().message_count, "calibrate");
    let mut fixes = FixMean::default();
    let mut stream = input.stream(&roles, Scope::RoleChannels)?;
    while let Some(item) = stream.next() {
        let d = item?.decoded;
        match d.imu {
            Some(Ok(imu)) => on_imu(&imu, session, detector)?,
            Some(Err(_)) => session.skipped_samples += 1,
            None => {}
        }
        if let Some(Ok(p)) = &d.position {
            fixes.push(&p.position);
        }
        if let Some(Ok(v)) = &d.velocity {
            detector.push_speed(match &v.velocity {
                Velocity::Ned(v) => v.norm(),
                Velocity::Body(v) => v.norm(),
            });
        }
        progress.update(stream.position());
    }
    progress.finish();
    let topic = roles
        .position
        .as_ref()
        .map(|c| c.topic.as_str())
        .unwrap_or("");
    session.place = fixes.place(topic);
    Ok(())
}

fn on_imu(imu: &ImuSample, session: &mut Session, detector: &mut StaticDetector) -> Result<()> {
    if session.imu_samples == 0 {
        session.sensor_axes = match imu.sensor_axes {
            Axes::Flu => SensorAxes::Flu,
            Axes::Frd => SensorAxes::Frd,
        };
    }
    let f: &Vector<Body> = &imu.specific_force_mps2;
    detector.push(imu.time.time_ns, f, &imu.angular_rate_radps);
    session.imu_samples += 1;
    if session.imu_samples.is_multiple_of(INTERRUPT_POLL) {
        crate::interrupt::check()?;
    }
    Ok(())
}

/// The format of `path`: the requested one, else by extension, else by the first bytes
/// (MCAP magic, `%` for PSINS, anything else CSV).
fn resolve_format(path: &Path, requested: InputFormat) -> Result<InputFormat> {
    if requested != InputFormat::Auto {
        return Ok(requested);
    }
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "mcap" => return Ok(InputFormat::Mcap),
        "csv" => return Ok(InputFormat::Csv),
        "imu" => return Ok(InputFormat::Psins),
        _ => {}
    }
    let mut head = [0u8; 8];
    let n = File::open(path)
        .and_then(|mut f| f.read(&mut head))
        .map_err(|e| Error::input_io(path, &e))?;
    Ok(if head[..n].starts_with(b"\x89MCAP") {
        InputFormat::Mcap
    } else if head[..n].starts_with(b"%") {
        InputFormat::Psins
    } else {
        InputFormat::Csv
    })
}
