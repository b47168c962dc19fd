//! The time-ordered stream of messages with their decoded role samples.

use std::collections::{BTreeSet, HashMap};
use std::path::PathBuf;

use super::reader::{IndexedSource, LinearSource};
use super::reorder::ReorderWindow;
use super::stats::StreamStats;
use super::{LogMessage, StreamItem};
use crate::error::{Error, Result};
use crate::msg::{MessageKind, RoleSet};

/// Where the raw messages come from.
pub(super) enum Source {
    Indexed(Box<IndexedSource>),
    Linear {
        source: Box<LinearSource>,
        window: ReorderWindow,
        eof: bool,
    },
}

impl Source {
    fn next_message(&mut self) -> Option<Result<LogMessage>> {
        match self {
            Source::Indexed(s) => s.next_message(),
            Source::Linear {
                source,
                window,
                eof,
            } => loop {
                if let Some(m) = window.pop_ready() {
                    return Some(Ok(m));
                }
                if *eof {
                    return window.pop_any().map(Ok);
                }
                match source.next_message() {
                    Some(Ok((m, _channel))) => window.push(m),
                    Some(Err(e)) => return Some(Err(e)),
                    None => *eof = true,
                }
            },
        }
    }

    fn truncated(&self) -> bool {
        matches!(self, Source::Linear { source, .. } if source.truncated())
    }

    fn late(&self) -> u64 {
        match self {
            Source::Linear { window, .. } => window.late(),
            Source::Indexed(_) => 0,
        }
    }
}

/// How to decode one channel.
#[derive(Clone, Debug)]
pub(super) struct ChannelDecoder {
    pub kind: MessageKind,
    pub roles: RoleSet,
    pub label: String,
}

/// Messages in log-time order (exact when indexed; within the reorder window when linear), each
/// with the samples of the roles its channel serves. Yields `Err` once (exit 65 naming file,
/// channel and record) and then ends.
pub struct Stream {
    pub(super) path: PathBuf,
    pub(super) source: Source,
    pub(super) decoders: HashMap<u16, ChannelDecoder>,
    pub(super) only: Option<BTreeSet<u16>>,
    pub(super) stats: StreamStats,
    pub(super) gap_factor: f64,
    pub(super) done: bool,
}

impl Stream {
    /// Counters so far (complete once the iterator has returned `None`).
    pub fn stats(&self) -> &StreamStats {
        &self.stats
    }

    /// Messages yielded so far (for progress bars).
    pub fn position(&self) -> u64 {
        self.stats.total_messages()
    }

    fn decode(&mut self, message: LogMessage) -> Result<StreamItem> {
        let index = self
            .stats
            .on_message(message.channel_id, message.log_time_ns);
        let Some(dec) = self.decoders.get(&message.channel_id) else {
            return Ok(StreamItem {
                message,
                decoded: Default::default(),
            });
        };
        let decoded = dec
            .kind
            .decode(&message.data, message.log_time_ns, dec.roles)
            .map_err(|e| {
                Error::data(format!(
                    "{}: channel {}, message #{index} (log time {} ns): {e}",
                    self.path.display(),
                    dec.label,
                    message.log_time_ns
                ))
            })?;
        self.stats
            .on_decoded(message.channel_id, &decoded, self.gap_factor);
        Ok(StreamItem { message, decoded })
    }

    fn finish(&mut self) {
        self.done = true;
        self.stats.truncated = self.source.truncated();
        self.stats.late_beyond_window = self.source.late();
    }
}

impl Iterator for Stream {
    type Item = Result<StreamItem>;

    fn next(&mut self) -> Option<Self::Item> {
        while !self.done {
            let message = match self.source.next_message() {
                None => {
                    self.finish();
                    return None;
                }
                Some(Err(e)) => {
                    self.finish();
                    return Some(Err(e));
                }
                Some(Ok(m)) => m,
            };
            if self
                .only
                .as_ref()
                .is_some_and(|ids| !ids.contains(&message.channel_id))
            {
                continue;
            }
            let item = self.decode(message);
            if item.is_err() {
                self.finish();
            }
            return Some(item);
        }
        None
    }
}
