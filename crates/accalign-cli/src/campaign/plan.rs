//! Which logs a campaign replays and where each output goes: the logs sorted by path (the
//! order of the table and of the fusion's sums, whatever the number of jobs), the outputs
//! beside them or under one directory, and a refusal for a log whose output another log
//! already claims.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::replay::default_output;

/// A log of the campaign and its output, or why it gets none.
#[derive(Clone, Debug, PartialEq)]
pub struct Planned {
    /// The log.
    pub log: PathBuf,
    /// Its output MCAP.
    pub output: PathBuf,
    /// Why this log is not replayed (its output is another log's).
    pub refused: Option<Error>,
}

/// The `*.mcap` files under `dir`, recursively, except replay outputs (`*.accalign.mcap`);
/// exit 66 when `dir` cannot be read or holds none.
pub fn find_logs(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut logs = Vec::new();
    walk(dir, &mut logs)?;
    if logs.is_empty() {
        return Err(Error::no_input(format!(
            "{}: no *.mcap logs in this directory or below it",
            dir.display()
        )));
    }
    logs.sort();
    Ok(logs)
}

fn walk(dir: &Path, logs: &mut Vec<PathBuf>) -> Result<()> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::input_io(dir, &e))?;
    for entry in entries {
        let path = entry.map_err(|e| Error::input_io(dir, &e))?.path();
        if path.is_dir() {
            walk(&path, logs)?;
        } else if is_log(&path) {
            logs.push(path);
        }
    }
    Ok(())
}

fn is_log(path: &Path) -> bool {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy())
        .unwrap_or_default();
    name.ends_with(".mcap") && !name.ends_with(".accalign.mcap")
}

/// The plan for `logs` (sorted, each once): the output of each beside it, or in `output_dir`
/// with the same file name. A log whose output is the output of a log before it is refused
/// (exit 73), naming that log.
pub fn plan(logs: &[PathBuf], output_dir: Option<&Path>) -> Vec<Planned> {
    let mut logs = logs.to_vec();
    logs.sort();
    logs.dedup();
    let mut claimed: BTreeMap<PathBuf, PathBuf> = BTreeMap::new();
    logs.into_iter()
        .map(|log| {
            let beside = default_output(&log);
            let output = match (output_dir, beside.file_name()) {
                (Some(dir), Some(name)) => dir.join(name),
                _ => beside,
            };
            let refused = claimed.get(&output).map(|first| {
                Error::cant_create(format!(
                    "{}: the output {} is already that of {}",
                    log.display(),
                    output.display(),
                    first.display()
                ))
            });
            claimed.entry(output.clone()).or_insert_with(|| log.clone());
            Planned {
                log,
                output,
                refused,
            }
        })
        .collect()
}

/// The summary file of an output: `NAME.accalign.mcap` → `NAME.accalign.json`.
pub fn summary_path(output: &Path) -> PathBuf {
    output.with_extension("json")
}
