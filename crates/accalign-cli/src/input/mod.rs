//! MCAP input: open a log, detect the channel of each role, and stream its messages in time
//! order with their decoded, frame-typed samples.
//!
//! ```no_run
//! use accalign_cli::input::{Input, InputOptions, RoleOverrides, Roles, Scope};
//! # fn main() -> accalign_cli::Result<()> {
//! let input = Input::open("log.mcap".as_ref(), InputOptions::default())?;
//! let roles = Roles::detect(input.info(), &RoleOverrides::default())?;
//! for item in input.stream(&roles, Scope::RoleChannels)? {
//!     let item = item?;
//!     if let Some(Ok(imu)) = &item.decoded.imu {
//!         let _f_frd = imu.specific_force_mps2; // m/s², body FRD
//!     }
//! }
//! # Ok(()) }
//! ```
//!
//! Memory stays constant in the log length: with a summary, chunks are read one at a time by
//! seek + read into one reused buffer (`IndexedReader`, log-time order); without one (a crashed
//! recorder), the file is read front to back through a bounded reorder window, after a first
//! linear pass that lists the channels. A file cut off in the middle of a record is read up to
//! the cut: [`LogInfo::truncated`] and [`StreamStats::truncated`] say so.

mod crc;
mod info;
mod lengths;
mod reader;
mod reorder;
mod roles;
mod stats;
mod stream;
pub mod tf;

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fs::File;
use std::path::Path;

pub use info::{Access, ChannelInfo, LinearReason, LogInfo};
pub use reorder::ReorderWindow;
pub use roles::{ChoiceSource, RoleChoice, RoleOverrides, Roles};
pub use stats::{ChannelStats, StreamStats, TimingStats};
pub use stream::Stream;

use crate::error::{Error, Result};
use crate::msg::Decoded;
use reader::{IndexedSource, LinearSource, read_summary};
use stream::{ChannelDecoder, Source};

/// One raw message as stored in the file (enough to copy it into another MCAP).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogMessage {
    /// MCAP channel id (see [`LogInfo::channels`]).
    pub channel_id: u16,
    /// Sequence number given by the writer.
    pub sequence: u32,
    /// Log time (ns): when the recorder received the message.
    pub log_time_ns: u64,
    /// Publish time (ns): when the publisher sent it.
    pub publish_time_ns: u64,
    /// The serialized message.
    pub data: Vec<u8>,
}

/// A message with the samples of the roles its channel serves (empty for other channels).
#[derive(Clone, Debug, PartialEq)]
pub struct StreamItem {
    /// The raw message.
    pub message: LogMessage,
    /// Its samples in the core's frames.
    pub decoded: Decoded,
}

/// Which channels a stream reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// Only the channels that serve a role.
    RoleChannels,
    /// Every channel (to copy the input, or to count everything).
    AllChannels,
}

/// Reading options.
#[derive(Clone, Debug, PartialEq)]
pub struct InputOptions {
    /// Linear reading: how far back in log time (ns) a message may arrive and still be put in
    /// order. Default 1 s.
    pub reorder_window_ns: u64,
    /// Linear reading: most messages held for reordering. Default 100 000.
    pub reorder_max_messages: usize,
    /// Largest record or chunk (compressed or not, bytes) accepted, so that a corrupt length
    /// field cannot ask for a huge allocation. Default 512 MiB.
    pub max_record_bytes: usize,
    /// A sample interval longer than this multiple of the channel's nominal period (the median
    /// of its first 16 intervals) counts as a gap. Default 5.
    pub gap_factor: f64,
}

impl Default for InputOptions {
    fn default() -> Self {
        Self {
            reorder_window_ns: 1_000_000_000,
            reorder_max_messages: 100_000,
            max_record_bytes: 512 << 20,
            gap_factor: 5.0,
        }
    }
}

/// An opened MCAP log.
pub struct Input {
    info: LogInfo,
    summary: Option<mcap::Summary>,
    options: InputOptions,
}

impl Input {
    /// Opens `path`: reads the summary, or lists the channels with a linear pass when there is
    /// none. Exit 66 if the file cannot be opened, 65 if it is not a readable MCAP.
    pub fn open(path: &Path, options: InputOptions) -> Result<Self> {
        let mut file = File::open(path).map_err(|e| Error::input_io(path, &e))?;
        let meta = file.metadata().map_err(|e| Error::input_io(path, &e))?;
        if meta.is_dir() {
            return Err(Error::no_input(format!(
                "{}: is a directory",
                path.display()
            )));
        }
        let access = match read_summary(&mut file, meta.len(), options.max_record_bytes) {
            Ok(Some(summary)) => {
                let has_messages = summary.stats.as_ref().is_none_or(|s| s.message_count > 0);
                if summary.chunk_indexes.is_empty() && has_messages {
                    Access::Linear(LinearReason::NotChunked)
                } else {
                    let info = LogInfo::from_summary(
                        path.to_owned(),
                        meta.len(),
                        Access::Indexed,
                        &summary,
                    );
                    return Ok(Self {
                        info,
                        summary: Some(summary),
                        options,
                    });
                }
            }
            Ok(None) => Access::Linear(LinearReason::NoSummary),
            Err(mcap::McapError::BadMagic) => Access::Linear(LinearReason::SummaryUnreadable(
                "no end magic: the file is truncated or still being written".into(),
            )),
            Err(mcap::McapError::Io(e)) => {
                Access::Linear(LinearReason::SummaryUnreadable(e.to_string()))
            }
            Err(e) => Access::Linear(LinearReason::SummaryUnreadable(e.to_string())),
        };
        let info = scan(path, meta.len(), access, options.max_record_bytes)?;
        Ok(Self {
            info,
            summary: None,
            options,
        })
    }

    /// The table of contents.
    pub fn info(&self) -> &LogInfo {
        &self.info
    }

    /// The log's metadata records as `NAME.KEY` → value (e.g. `accalign.simulate.scenario`),
    /// read through the summary's metadata index; empty for a log without a summary. Exit 65
    /// for a record that is not readable.
    pub fn metadata(&self) -> Result<BTreeMap<String, String>> {
        let path = &self.info.path;
        let mut out = BTreeMap::new();
        let Some(summary) = &self.summary else {
            return Ok(out);
        };
        let mut file = File::open(path).map_err(|e| Error::input_io(path, &e))?;
        for index in &summary.metadata_indexes {
            let bad = |what: String| {
                Error::data(format!(
                    "{}: metadata {}: {what}",
                    path.display(),
                    index.name
                ))
            };
            let len = usize::try_from(index.length)
                .ok()
                .filter(|&n| n <= self.options.max_record_bytes)
                .ok_or_else(|| bad(format!("a record of {} bytes", index.length)))?;
            let mut buf = vec![0u8; len];
            std::io::Seek::seek(&mut file, std::io::SeekFrom::Start(index.offset))
                .and_then(|_| std::io::Read::read_exact(&mut file, &mut buf))
                .map_err(|e| bad(e.to_string()))?;
            let at = mcap::records::MetadataIndex {
                offset: 0,
                length: index.length,
                name: index.name.clone(),
            };
            let record = mcap::read::metadata(&buf, &at).map_err(|e| bad(e.to_string()))?;
            for (key, value) in record.metadata {
                out.insert(format!("{}.{key}", record.name), value);
            }
        }
        Ok(out)
    }

    /// A stream over the channels of `scope`, decoding the role channels of `roles`.
    pub fn stream(&self, roles: &Roles, scope: Scope) -> Result<Stream> {
        let decoders: HashMap<u16, ChannelDecoder> = roles
            .channel_ids()
            .into_iter()
            .filter_map(|id| {
                let channel = self.info.channels.get(&id)?;
                let kind = *channel.kind.as_ref().ok()?;
                Some((
                    id,
                    ChannelDecoder {
                        kind,
                        roles: roles.roles_of(id),
                        label: channel.label(),
                    },
                ))
            })
            .collect();
        let only = (scope == Scope::RoleChannels).then(|| roles.channel_ids());
        self.open_stream(decoders, only)
    }

    /// A stream of the raw messages of the channels `ids` only (nothing decoded).
    pub fn channel_stream(&self, ids: BTreeSet<u16>) -> Result<Stream> {
        self.open_stream(HashMap::new(), Some(ids))
    }

    fn open_stream(
        &self,
        decoders: HashMap<u16, ChannelDecoder>,
        only: Option<BTreeSet<u16>>,
    ) -> Result<Stream> {
        let path = &self.info.path;
        let source = match &self.summary {
            Some(summary) => {
                let topics = only.as_ref().map(|ids| {
                    ids.iter()
                        .filter_map(|id| self.info.channels.get(id))
                        .map(|c| c.topic.clone())
                        .collect()
                });
                Source::Indexed(Box::new(IndexedSource::new(
                    path,
                    summary,
                    topics,
                    self.options.max_record_bytes,
                )?))
            }
            None => Source::Linear {
                source: Box::new(LinearSource::new(path, self.options.max_record_bytes)?),
                window: ReorderWindow::new(
                    self.options.reorder_window_ns,
                    self.options.reorder_max_messages,
                ),
                eof: false,
            },
        };
        Ok(Stream {
            path: path.clone(),
            source,
            decoders,
            only,
            stats: StreamStats::default(),
            gap_factor: self.options.gap_factor,
            done: false,
        })
    }
}

/// First linear pass of a file without a usable summary: channels, counts, time span.
fn scan(path: &Path, file_len: u64, access: Access, record_limit: usize) -> Result<LogInfo> {
    let mut source = LinearSource::new(path, record_limit)?;
    let mut channels: BTreeMap<u16, ChannelInfo> = BTreeMap::new();
    let (mut count, mut start, mut end) = (0u64, None::<u64>, None::<u64>);
    while let Some(next) = source.next_message() {
        let (msg, channel) = next?;
        let entry = channels
            .entry(msg.channel_id)
            .or_insert_with(|| ChannelInfo::from_mcap(&channel, Some(0)));
        entry.message_count = entry.message_count.map(|c| c + 1);
        count += 1;
        start = Some(start.map_or(msg.log_time_ns, |s| s.min(msg.log_time_ns)));
        end = Some(end.map_or(msg.log_time_ns, |e| e.max(msg.log_time_ns)));
    }
    let truncated = source.truncated();
    if truncated && count == 0 {
        return Err(Error::data(format!(
            "{}: corrupt MCAP: the file ends before the first message (truncated?)",
            path.display()
        )));
    }
    Ok(LogInfo {
        path: path.to_owned(),
        file_len,
        access,
        channels,
        message_count: Some(count),
        start_ns: start,
        end_ns: end,
        truncated,
    })
}
