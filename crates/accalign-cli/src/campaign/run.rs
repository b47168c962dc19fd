//! A campaign's replays on `jobs` threads: each log replayed as `accalign replay` replays it
//! (its output and its summary JSON written atomically), a failing log recorded with its exit
//! class while the others go on, the records in the plan's order whatever finished first.

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::plan::{Planned, summary_path};
use super::record::LogRecord;
use crate::error::{Error, Result};
use crate::output::AtomicOutput;
use crate::progress::CampaignProgress;
use crate::replay::summary::Summary;
use crate::replay::{ReplayOptions, run_to_temporary};

/// Replays every log of `plan` with the options of `template` (its input and progress
/// replaced), on at most `jobs` threads; `force` replaces existing outputs. After a Ctrl-C the
/// logs not started are recorded as interrupted (exit 130).
pub fn run(
    template: &ReplayOptions,
    plan: &[Planned],
    jobs: usize,
    force: bool,
    progress: &CampaignProgress,
) -> Vec<LogRecord> {
    let next = AtomicUsize::new(0);
    let records: Mutex<Vec<Option<LogRecord>>> = Mutex::new(vec![None; plan.len()]);
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, plan.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(p) = plan.get(i) else { break };
                    progress.start(i, plan.len(), &file_name(&p.log));
                    let record = replay_one(template, p, force);
                    progress.done(file_size(&p.log));
                    if let Ok(mut r) = records.lock() {
                        r[i] = Some(record);
                    }
                }
            });
        }
    });
    progress.finish();
    records
        .into_inner()
        .unwrap_or_default()
        .into_iter()
        .zip(plan)
        .map(|(r, p)| {
            r.unwrap_or_else(|| {
                let lost = Error::internal("the replay's thread stopped without a result");
                LogRecord::failed(&p.log.display().to_string(), None, &lost)
            })
        })
        .collect()
}

/// One log of the campaign: its record, the output and summary written when it succeeds.
pub fn replay_one(template: &ReplayOptions, p: &Planned, force: bool) -> LogRecord {
    let path = p.log.display().to_string();
    if let Some(e) = &p.refused {
        return LogRecord::failed(&path, None, e);
    }
    let mut opts = template.clone();
    opts.input.clone_from(&p.log);
    opts.progress = false;
    let record =
        match crate::interrupt::check().and_then(|()| replay_to_files(&opts, &p.output, force)) {
            Ok(s) => LogRecord::from_summary(&path, Some(p.output.display().to_string()), &s),
            Err(e) => LogRecord::failed(&path, None, &e),
        };
    record.with_metadata_of(&p.log)
}

/// The replay of `opts` into `target` and its summary beside it (`NAME.accalign.json`), both
/// renamed into place only when both are complete.
fn replay_to_files(opts: &ReplayOptions, target: &Path, force: bool) -> Result<Summary> {
    let (out, summary) = run_to_temporary(opts, target, force, None)?;
    let file = AtomicOutput::create(&summary_path(target), force)?;
    serde_json::to_writer_pretty(file.file(), &summary)
        .map_err(|e| Error::cant_create(format!("{}: {e}", file.target().display())))?;
    out.commit(force)?;
    file.commit(force)?;
    Ok(summary)
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn file_size(p: &Path) -> u64 {
    std::fs::metadata(p).map(|m| m.len()).unwrap_or(0)
}
