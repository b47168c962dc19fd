//! A replay written to an output MCAP file, exactly as `accalign replay` writes it: refused
//! over the input (exit 2) or over an existing file unless forced (exit 73), written to a
//! temporary file beside the target and renamed on success (conventions §5.7).

use std::path::{Path, PathBuf};

use super::engine::{SampleOut, Sink};
use super::nav::TimeNs;
use super::output::McapSink;
use super::records::AlignmentRecord;
use super::summary::Summary;
use super::{ReplayOptions, replay};
use crate::error::Result;
use crate::input::{LogInfo, LogMessage};
use crate::output::{AtomicOutput, refuse_input};

/// `dir/name.mcap` → `dir/name.accalign.mcap`, the output beside the log.
pub fn default_output(log: &Path) -> PathBuf {
    let stem = log
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "replay".into());
    log.with_file_name(format!("{stem}.accalign.mcap"))
}

/// Replays `opts` into the output MCAP `target` and renames it into place, also handing every
/// result to `also` (the Python package's [`super::arrays::ArraySink`]). Neither prints nor
/// installs the Ctrl-C handler.
pub fn run_to_file(
    opts: &ReplayOptions,
    target: &Path,
    force: bool,
    also: Option<&mut dyn Sink>,
) -> Result<Summary> {
    let (out, summary) = run_to_temporary(opts, target, force, also)?;
    out.commit(force)?;
    Ok(summary)
}

/// [`run_to_file`] up to the rename: the complete output in its temporary file, to be
/// committed by the caller (after writing what must appear with it, like a summary file).
pub fn run_to_temporary(
    opts: &ReplayOptions,
    target: &Path,
    force: bool,
    also: Option<&mut dyn Sink>,
) -> Result<(AtomicOutput, Summary)> {
    refuse_input(target, &opts.input)?;
    let out = AtomicOutput::create(target, force)?;
    let mut sink = Tee {
        mcap: McapSink::new(out.writer()?, &opts.output)?,
        also,
    };
    let result = replay(opts, &mut sink);
    // Finish even after a failure: the mcap writer must not be dropped unfinished.
    let finished = sink.mcap.finish();
    let summary = result?;
    finished?;
    Ok((out, summary))
}

/// The output MCAP and, optionally, another sink fed with the same results.
struct Tee<'a, M: Sink> {
    mcap: M,
    also: Option<&'a mut dyn Sink>,
}

impl<M: Sink> Sink for Tee<'_, M> {
    fn begin(&mut self, info: &LogInfo) -> Result<()> {
        self.mcap.begin(info)?;
        self.also.as_mut().map_or(Ok(()), |s| s.begin(info))
    }

    fn copy(&mut self, msg: &LogMessage) -> Result<()> {
        self.mcap.copy(msg)?;
        self.also.as_mut().map_or(Ok(()), |s| s.copy(msg))
    }

    fn sample(&mut self, s: &SampleOut<'_>) -> Result<()> {
        self.mcap.sample(s)?;
        self.also.as_mut().map_or(Ok(()), |a| a.sample(s))
    }

    fn alignment(&mut self, t_ns: TimeNs, rec: &AlignmentRecord) -> Result<()> {
        self.mcap.alignment(t_ns, rec)?;
        self.also
            .as_mut()
            .map_or(Ok(()), |s| s.alignment(t_ns, rec))
    }
}
