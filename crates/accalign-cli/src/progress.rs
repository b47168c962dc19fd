//! Progress bar on stderr (indicatif). Hidden when disabled, and automatically by indicatif when
//! stderr is not a terminal (or `TERM` is unset/`dumb`). Updated every 4096 messages: a
//! per-message update is measurable at millions of messages per second.

use indicatif::{ProgressBar, ProgressStyle};

const UPDATE_EVERY: u64 = 4096;

/// A message counter drawn as a bar.
pub struct Progress {
    bar: ProgressBar,
}

impl Progress {
    /// A bar for `total` messages (a spinner when unknown), or a hidden one when `enabled` is
    /// false.
    pub fn new(enabled: bool, total: Option<u64>, what: &str) -> Self {
        if !enabled {
            return Self {
                bar: ProgressBar::hidden(),
            };
        }
        let bar = match total {
            Some(n) => ProgressBar::new(n),
            None => ProgressBar::new_spinner(),
        };
        let template = "{msg} [{bar:40}] {pos}/{len} messages ({eta})";
        if let Ok(style) = ProgressStyle::with_template(template) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(what.to_owned());
        Self { bar }
    }

    /// Reports that `done` messages have been processed.
    pub fn update(&self, done: u64) {
        if done.is_multiple_of(UPDATE_EVERY) {
            self.bar.set_position(done);
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// The bar of a campaign: bytes of the logs done, the logs in progress, the throughput.
pub struct CampaignProgress {
    bar: ProgressBar,
}

impl CampaignProgress {
    /// A bar over `total_bytes` of logs, hidden unless `enabled`.
    pub fn new(enabled: bool, total_bytes: u64) -> Self {
        if !enabled {
            return Self {
                bar: ProgressBar::hidden(),
            };
        }
        let bar = ProgressBar::new(total_bytes);
        let template =
            "{msg} [{bar:30}] {binary_bytes}/{binary_total_bytes} ({binary_bytes_per_sec}, {eta})";
        if let Ok(style) = ProgressStyle::with_template(template) {
            bar.set_style(style.progress_chars("=> "));
        }
        Self { bar }
    }

    /// Log `index` of `count` (its file name `name`) is being replayed.
    pub fn start(&self, index: usize, count: usize, name: &str) {
        self.bar
            .set_message(format!("log {}/{count} {name}", index + 1));
    }

    /// A log of `bytes` is done.
    pub fn done(&self, bytes: u64) {
        self.bar.inc(bytes);
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
