//! A bounded reorder window for linear reading: messages are held until the newest log time
//! seen is `window_ns` past them (or the window holds `max_len` messages), then released in
//! log-time order. A message older than one already released is released at once and counted
//! as late. Memory: at most `max_len` messages.

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

use super::LogMessage;

struct Entry {
    key: (u64, u64),
    msg: LogMessage,
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.key == other.key
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        self.key.cmp(&other.key)
    }
}

/// Releases messages in log-time order within a bounded window.
pub struct ReorderWindow {
    heap: BinaryHeap<Reverse<Entry>>,
    window_ns: u64,
    max_len: usize,
    newest_ns: u64,
    last_out_ns: Option<u64>,
    arrivals: u64,
    late: u64,
}

impl ReorderWindow {
    /// A window of `window_ns` nanoseconds of log time holding at most `max_len ≥ 1` messages.
    pub fn new(window_ns: u64, max_len: usize) -> Self {
        Self {
            heap: BinaryHeap::new(),
            window_ns,
            max_len: max_len.max(1),
            newest_ns: 0,
            last_out_ns: None,
            arrivals: 0,
            late: 0,
        }
    }

    /// Adds a message (ties keep arrival order).
    pub fn push(&mut self, msg: LogMessage) {
        if self.last_out_ns.is_some_and(|t| msg.log_time_ns < t) {
            self.late += 1;
        }
        self.newest_ns = self.newest_ns.max(msg.log_time_ns);
        self.arrivals += 1;
        self.heap.push(Reverse(Entry {
            key: (msg.log_time_ns, self.arrivals),
            msg,
        }));
    }

    /// The next message whose window has passed, if any.
    pub fn pop_ready(&mut self) -> Option<LogMessage> {
        let oldest = self.heap.peek()?.0.key.0;
        let ready = self.heap.len() > self.max_len
            || oldest.saturating_add(self.window_ns) <= self.newest_ns
            || self.last_out_ns.is_some_and(|t| oldest < t);
        if ready { self.pop_any() } else { None }
    }

    /// The oldest held message regardless of the window (to drain at the end of the file).
    pub fn pop_any(&mut self) -> Option<LogMessage> {
        let Reverse(entry) = self.heap.pop()?;
        let t = entry.msg.log_time_ns;
        self.last_out_ns = Some(self.last_out_ns.map_or(t, |l| l.max(t)));
        Some(entry.msg)
    }

    /// Messages that arrived after a later one had already been released.
    pub fn late(&self) -> u64 {
        self.late
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn msg(t: u64) -> LogMessage {
        LogMessage {
            channel_id: 1,
            sequence: 0,
            log_time_ns: t,
            publish_time_ns: t,
            data: Vec::new(),
        }
    }

    #[test]
    fn sorts_within_window_and_counts_late() {
        let mut w = ReorderWindow::new(10, 100);
        let mut out = Vec::new();
        for t in [5, 3, 8, 20, 1, 30, 25] {
            w.push(msg(t));
            while let Some(m) = w.pop_ready() {
                out.push(m.log_time_ns);
            }
        }
        while let Some(m) = w.pop_any() {
            out.push(m.log_time_ns);
        }
        assert_eq!(out, vec![3, 5, 8, 1, 20, 25, 30]);
        assert_eq!(w.late(), 1);
    }
}
