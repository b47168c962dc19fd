//! Counters kept while streaming: messages per channel, and for role channels the timing of the
//! sample stamps (out-of-order, duplicate, gap events) and rejections by reason.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::msg::Decoded;

/// How many first sample intervals set a channel's nominal period (their median).
const PERIOD_LEARNING_SAMPLES: usize = 16;

/// Timing of one channel's sample stamps (header stamps, else log times).
#[derive(Clone, Debug, Default, Serialize)]
pub struct TimingStats {
    /// Samples whose stamp is earlier than the previous sample's.
    pub out_of_order: u64,
    /// Samples with the same stamp as the previous one.
    pub duplicate_stamps: u64,
    /// Intervals longer than `gap_factor` × the nominal period.
    pub gaps: u64,
    /// Longest interval between consecutive samples (ns).
    pub longest_interval_ns: u64,
    /// Median of the first sample intervals (ns), once learned.
    pub nominal_period_ns: Option<u64>,
    /// First sample stamp (ns).
    pub first_stamp_ns: Option<u64>,
    /// Last sample stamp (ns).
    pub last_stamp_ns: Option<u64>,
    #[serde(skip)]
    learning: Vec<u64>,
}

impl TimingStats {
    /// Records a sample stamp; `gap_factor` is the multiple of the nominal period that counts
    /// as a gap.
    pub fn observe(&mut self, t_ns: u64, gap_factor: f64) {
        self.first_stamp_ns.get_or_insert(t_ns);
        if let Some(last) = self.last_stamp_ns {
            match t_ns.cmp(&last) {
                std::cmp::Ordering::Less => self.out_of_order += 1,
                std::cmp::Ordering::Equal => self.duplicate_stamps += 1,
                std::cmp::Ordering::Greater => self.interval(t_ns - last, gap_factor),
            }
        }
        self.last_stamp_ns = Some(t_ns);
    }

    fn interval(&mut self, dt: u64, gap_factor: f64) {
        self.longest_interval_ns = self.longest_interval_ns.max(dt);
        match self.nominal_period_ns {
            Some(p) if dt as f64 > gap_factor * p as f64 => self.gaps += 1,
            Some(_) => {}
            None => {
                self.learning.push(dt);
                if self.learning.len() == PERIOD_LEARNING_SAMPLES {
                    self.learning.sort_unstable();
                    self.nominal_period_ns = Some(self.learning[PERIOD_LEARNING_SAMPLES / 2]);
                    self.learning = Vec::new();
                }
            }
        }
    }
}

/// Counters of one channel.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ChannelStats {
    /// Messages read.
    pub messages: u64,
    /// First log time (ns).
    pub first_log_time_ns: Option<u64>,
    /// Last log time (ns).
    pub last_log_time_ns: Option<u64>,
    /// Stamp timing, for channels that serve a role.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timing: Option<TimingStats>,
    /// Rejected samples by reason (`no_fix`, `non_finite`, …).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub rejected: BTreeMap<&'static str, u64>,
}

impl ChannelStats {
    /// Message rate (Hz) from the log-time span, if at least two messages were read.
    pub fn rate_hz(&self) -> Option<f64> {
        let (a, b) = (self.first_log_time_ns?, self.last_log_time_ns?);
        (self.messages >= 2 && b > a).then(|| (self.messages - 1) as f64 / ((b - a) as f64 * 1e-9))
    }
}

/// Counters of a stream.
#[derive(Clone, Debug, Default, Serialize)]
pub struct StreamStats {
    /// Per channel id.
    pub channels: BTreeMap<u16, ChannelStats>,
    /// Linear reading: messages that arrived after the reorder window had released later ones.
    pub late_beyond_window: u64,
    /// The file ended in the middle of a record; what came before was read.
    pub truncated: bool,
}

impl StreamStats {
    /// Records a message; returns its 1-based index within its channel.
    pub fn on_message(&mut self, channel_id: u16, log_time_ns: u64) -> u64 {
        let c = self.channels.entry(channel_id).or_default();
        c.messages += 1;
        c.first_log_time_ns = Some(
            c.first_log_time_ns
                .map_or(log_time_ns, |t| t.min(log_time_ns)),
        );
        c.last_log_time_ns = Some(
            c.last_log_time_ns
                .map_or(log_time_ns, |t| t.max(log_time_ns)),
        );
        c.messages
    }

    /// Records the samples and rejections of a decoded role message.
    pub fn on_decoded(&mut self, channel_id: u16, decoded: &Decoded, gap_factor: f64) {
        let c = self.channels.entry(channel_id).or_default();
        for (_, rejection) in decoded.rejections() {
            *c.rejected.entry(rejection.key()).or_default() += 1;
        }
        let timing = c.timing.get_or_insert_with(TimingStats::default);
        if let Some(t) = decoded.sample_time_ns() {
            timing.observe(t, gap_factor);
        }
    }

    /// Total messages read.
    pub fn total_messages(&self) -> u64 {
        self.channels.values().map(|c| c.messages).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timing_counts_events() {
        let mut t = TimingStats::default();
        let mut now = 0;
        for _ in 0..20 {
            now += 10;
            t.observe(now, 5.0);
        }
        t.observe(now, 5.0); // duplicate
        t.observe(now - 5, 5.0); // out of order
        t.observe(now + 100, 5.0); // gap of 105 > 50
        assert_eq!((t.duplicate_stamps, t.out_of_order, t.gaps), (1, 1, 1));
        assert_eq!(t.nominal_period_ns, Some(10));
    }
}
