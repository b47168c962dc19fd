//! Files written atomically: to a temporary name beside the target, renamed over it only on
//! success (conventions §5.7); and the refusal to write onto an input.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// A file written to a temporary name in its target's folder and renamed over the target only
/// by [`AtomicOutput::commit`]; dropped uncommitted, the temporary file is removed.
pub struct AtomicOutput {
    temp: tempfile::NamedTempFile,
    target: PathBuf,
}

impl AtomicOutput {
    /// Fails with exit 73 if `target` exists and `force` is false, or if no temporary file can
    /// be created beside it.
    pub fn create(target: &Path, force: bool) -> Result<Self> {
        if !force && target.exists() {
            return Err(Error::cant_create(format!(
                "{}: exists (use --force to overwrite)",
                target.display()
            )));
        }
        let dir = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let prefix = format!(".{name}.");
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".tmp");
        // tempfile creates 0600 files; an output log is an ordinary, readable file.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o644));
        }
        let temp = builder.tempfile_in(dir).map_err(|e| {
            Error::cant_create(format!(
                "{}: cannot create a temporary file in {}: {e}",
                target.display(),
                dir.display()
            ))
        })?;
        Ok(Self {
            temp,
            target: target.to_owned(),
        })
    }

    /// The temporary file, to write into.
    pub fn file(&self) -> &File {
        self.temp.as_file()
    }

    /// A second, buffered handle on the temporary file (1 MiB buffer), owned: for a writer
    /// on another thread. Exit 73 when the handle cannot be had.
    pub fn writer(&self) -> Result<BufWriter<File>> {
        let file = self
            .temp
            .as_file()
            .try_clone()
            .map_err(|e| Error::cant_create(format!("{}: {e}", self.target.display())))?;
        Ok(BufWriter::with_capacity(1 << 20, file))
    }

    /// The final path.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Flushes to disk and renames over the target (replacing it only when `force`).
    pub fn commit(self, force: bool) -> Result<()> {
        let fail = |e: &dyn std::fmt::Display| {
            Error::cant_create(format!("{}: {e}", self.target.display()))
        };
        self.temp.as_file().sync_all().map_err(|e| fail(&e))?;
        let target = self.target.clone();
        let done = if force {
            self.temp.persist(&target)
        } else {
            self.temp.persist_noclobber(&target)
        };
        done.map(|_| ())
            .map_err(|e| Error::cant_create(format!("{}: {}", target.display(), e.error)))
    }
}

/// Refuses an output path that names the input file itself (exit 2, the usage error of
/// conventions §6): every command reads its input while it writes.
pub fn refuse_input(output: &Path, input: &Path) -> Result<()> {
    let same = match (output.canonicalize(), input.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same {
        return Err(Error::usage(format!(
            "{}: the output would overwrite the input",
            output.display()
        )));
    }
    Ok(())
}
