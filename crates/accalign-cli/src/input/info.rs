//! What a log contains before any message is decoded: channels, schemas, counts, time span,
//! and how it will be read (indexed, or linearly when the summary is missing).

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

use crate::msg::MessageKind;

/// How the messages of a file are read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Access {
    /// Through the summary's chunk indexes, in log-time order, one chunk in memory at a time.
    Indexed,
    /// Front to back with a bounded reorder window, because of the given reason.
    Linear(LinearReason),
}

/// Why a file is read linearly.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LinearReason {
    /// The footer says there is no summary section (a streaming writer, a crashed recorder).
    NoSummary,
    /// The summary could not be read (truncated file, bad footer); the message is the cause.
    SummaryUnreadable(String),
    /// The summary has no chunk indexes but the file holds messages (an unchunked writer).
    NotChunked,
}

impl Access {
    /// A short description for reports.
    pub fn describe(&self) -> String {
        match self {
            Access::Indexed => "indexed (summary and chunk indexes present)".into(),
            Access::Linear(LinearReason::NoSummary) => "linear scan (no summary section)".into(),
            Access::Linear(LinearReason::SummaryUnreadable(why)) => {
                format!("linear scan (summary unreadable: {why})")
            }
            Access::Linear(LinearReason::NotChunked) => "linear scan (no chunk indexes)".into(),
        }
    }
}

/// One channel of the log.
#[derive(Clone, Debug)]
pub struct ChannelInfo {
    /// MCAP channel id.
    pub id: u16,
    /// Topic name.
    pub topic: String,
    /// Schema name (empty for a schemaless channel).
    pub schema_name: String,
    /// Schema encoding (`ros2msg`, `jsonschema`, …; empty when schemaless).
    pub schema_encoding: String,
    /// Message encoding (`cdr`, `json`, …).
    pub message_encoding: String,
    /// The decodable kind, or why the channel cannot be decoded.
    pub kind: Result<MessageKind, String>,
    /// Message count from the summary statistics or the scan, if known.
    pub message_count: Option<u64>,
    /// The MCAP channel record with its schema, to copy the channel into an output file.
    pub mcap: Arc<mcap::Channel<'static>>,
}

impl ChannelInfo {
    /// Describes an MCAP channel record.
    pub fn from_mcap(channel: &Arc<mcap::Channel<'static>>, message_count: Option<u64>) -> Self {
        let (schema_name, schema_encoding) = match &channel.schema {
            Some(s) => (s.name.clone(), s.encoding.clone()),
            None => (String::new(), String::new()),
        };
        let kind =
            MessageKind::from_channel(&schema_name, &schema_encoding, &channel.message_encoding);
        Self {
            id: channel.id,
            topic: channel.topic.clone(),
            schema_name,
            schema_encoding,
            message_encoding: channel.message_encoding.clone(),
            kind,
            message_count,
            mcap: Arc::clone(channel),
        }
    }

    /// `'topic' (schema)` for messages.
    pub fn label(&self) -> String {
        let schema = if self.schema_name.is_empty() {
            "no schema"
        } else {
            &self.schema_name
        };
        format!("'{}' ({schema})", self.topic)
    }
}

/// The log's table of contents.
#[derive(Clone, Debug)]
pub struct LogInfo {
    /// Path of the file.
    pub path: PathBuf,
    /// File size (bytes).
    pub file_len: u64,
    /// How the messages are read.
    pub access: Access,
    /// Channels by id.
    pub channels: BTreeMap<u16, ChannelInfo>,
    /// Total message count, if known.
    pub message_count: Option<u64>,
    /// Earliest message log time (ns), if known.
    pub start_ns: Option<u64>,
    /// Latest message log time (ns), if known.
    pub end_ns: Option<u64>,
    /// The linear scan stopped at a record cut off by the end of the file.
    pub truncated: bool,
}

impl LogInfo {
    /// Table of contents from a summary section.
    pub fn from_summary(
        path: PathBuf,
        file_len: u64,
        access: Access,
        summary: &mcap::Summary,
    ) -> Self {
        let counts = summary.stats.as_ref().map(|s| &s.channel_message_counts);
        let channels = summary
            .channels
            .iter()
            .map(|(id, ch)| {
                let count = counts.map(|c| c.get(id).copied().unwrap_or(0));
                (*id, ChannelInfo::from_mcap(ch, count))
            })
            .collect();
        let stats = summary.stats.as_ref();
        let has_messages = stats.is_some_and(|s| s.message_count > 0);
        Self {
            path,
            file_len,
            access,
            channels,
            message_count: stats.map(|s| s.message_count),
            start_ns: stats.filter(|_| has_messages).map(|s| s.message_start_time),
            end_ns: stats.filter(|_| has_messages).map(|s| s.message_end_time),
            truncated: false,
        }
    }

    /// Duration between the first and last log time (s), if known.
    pub fn duration_s(&self) -> Option<f64> {
        match (self.start_ns, self.end_ns) {
            (Some(a), Some(b)) => Some(b.saturating_sub(a) as f64 * 1e-9),
            _ => None,
        }
    }

    /// Channels on `topic` (an MCAP file may hold several with different schemas).
    pub fn channels_on<'a>(&'a self, topic: &'a str) -> impl Iterator<Item = &'a ChannelInfo> + 'a {
        self.channels.values().filter(move |c| c.topic == topic)
    }

    /// Comma-separated topic list, for error messages.
    pub fn topic_list(&self) -> String {
        let topics: Vec<&str> = self.channels.values().map(|c| c.topic.as_str()).collect();
        if topics.is_empty() {
            "none".into()
        } else {
            topics.join(", ")
        }
    }
}
