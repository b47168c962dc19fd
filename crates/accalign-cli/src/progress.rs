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
