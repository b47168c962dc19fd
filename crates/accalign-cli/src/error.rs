//! The tool's error type: a one-line message plus the exit-code class of conventions §6.
//!
//! Every failure that reaches `main` is an [`Error`]; `main` prints `error: {message}` once and
//! exits with [`Error::exit_code`]. Messages name the file, the channel and the record where they
//! are known (the layers add them with [`Error::context`] on the way up).

use std::fmt;
use std::io;
use std::path::Path;

/// The exit-code classes of conventions §6. `0` (success) is not an error and has no variant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ExitClass {
    /// 1: an internal error (a bug, or a condition the tool did not foresee).
    Internal,
    /// 2: the command line is wrong (clap reports most of these itself).
    Usage,
    /// 3: a needed channel is missing or ambiguous.
    Channel,
    /// 65: the input data is malformed (corrupt MCAP, undecodable message, non-finite values).
    DataError,
    /// 66: an input file is missing or unreadable.
    NoInput,
    /// 73: an output cannot be created or written.
    CantCreate,
    /// 130: interrupted by the user (SIGINT).
    Interrupted,
}

impl ExitClass {
    /// The process exit code of this class.
    pub const fn code(self) -> u8 {
        match self {
            ExitClass::Internal => 1,
            ExitClass::Usage => 2,
            ExitClass::Channel => 3,
            ExitClass::DataError => 65,
            ExitClass::NoInput => 66,
            ExitClass::CantCreate => 73,
            ExitClass::Interrupted => 130,
        }
    }

    /// The class of exit code `code`, if it is one of conventions §6.
    pub fn from_code(code: u8) -> Option<Self> {
        [
            ExitClass::Internal,
            ExitClass::Usage,
            ExitClass::Channel,
            ExitClass::DataError,
            ExitClass::NoInput,
            ExitClass::CantCreate,
            ExitClass::Interrupted,
        ]
        .into_iter()
        .find(|c| c.code() == code)
    }
}

/// A failure of a command: what went wrong (one line) and which exit code it deserves.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Error {
    class: ExitClass,
    message: String,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}

/// Result of the tool's fallible operations.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An error of class `class`; newlines in `message` are replaced so that it stays one line.
    pub fn new(class: ExitClass, message: impl Into<String>) -> Self {
        let message: String = message.into();
        let message = if message.contains('\n') {
            message.replace('\n', " ")
        } else {
            message
        };
        Self { class, message }
    }

    /// Exit 1: internal error.
    pub fn internal(message: impl Into<String>) -> Self {
        Self::new(ExitClass::Internal, message)
    }

    /// Exit 2: usage error.
    pub fn usage(message: impl Into<String>) -> Self {
        Self::new(ExitClass::Usage, message)
    }

    /// Exit 3: a needed channel is missing or ambiguous.
    pub fn channel(message: impl Into<String>) -> Self {
        Self::new(ExitClass::Channel, message)
    }

    /// Exit 65: malformed input data.
    pub fn data(message: impl Into<String>) -> Self {
        Self::new(ExitClass::DataError, message)
    }

    /// Exit 66: input missing or unreadable.
    pub fn no_input(message: impl Into<String>) -> Self {
        Self::new(ExitClass::NoInput, message)
    }

    /// Exit 73: output cannot be created.
    pub fn cant_create(message: impl Into<String>) -> Self {
        Self::new(ExitClass::CantCreate, message)
    }

    /// The exit-code class.
    pub fn class(&self) -> ExitClass {
        self.class
    }

    /// The process exit code (conventions §6).
    pub fn exit_code(&self) -> u8 {
        self.class.code()
    }

    /// The message without the `error: ` prefix.
    pub fn message(&self) -> &str {
        &self.message
    }

    /// Prefixes the message with `context: ` (e.g. the file name), keeping the class.
    pub fn context(self, context: impl fmt::Display) -> Self {
        Self {
            class: self.class,
            message: format!("{context}: {}", self.message),
        }
    }

    /// An error opening or reading the input file `path`: exit 66.
    pub fn input_io(path: &Path, err: &io::Error) -> Self {
        Self::no_input(format!("{}: {}", path.display(), err))
    }
}

/// Adds a context prefix to the error of a `Result` (see [`Error::context`]).
pub trait ResultExt<T> {
    /// Prefixes the error message with the lazily built `context`.
    fn with_context<C: fmt::Display>(self, context: impl FnOnce() -> C) -> Result<T>;
}

impl<T> ResultExt<T> for Result<T> {
    fn with_context<C: fmt::Display>(self, context: impl FnOnce() -> C) -> Result<T> {
        self.map_err(|e| e.context(context()))
    }
}

/// True when writing failed only because the reader of a pipe went away (`accalign … | head`):
/// that is success, not an error (conventions §6, ripgrep's convention).
pub fn is_broken_pipe(err: &io::Error) -> bool {
    err.kind() == io::ErrorKind::BrokenPipe
}

/// Writes `text` to standard output; a broken pipe counts as success, any other failure is
/// exit 73.
pub fn write_stdout(text: &str) -> Result<()> {
    use io::Write;
    let mut out = io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if is_broken_pipe(&e) => Ok(()),
        Err(e) => Err(Error::cant_create(format!(
            "writing to standard output: {e}"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_follow_contract() {
        let all = [
            (ExitClass::Internal, 1),
            (ExitClass::Usage, 2),
            (ExitClass::Channel, 3),
            (ExitClass::DataError, 65),
            (ExitClass::NoInput, 66),
            (ExitClass::CantCreate, 73),
            (ExitClass::Interrupted, 130),
        ];
        for (class, code) in all {
            assert_eq!(class.code(), code);
        }
    }

    #[test]
    fn message_stays_one_line_and_context_prefixes() {
        let e = Error::data("bad\nbytes").context("x.mcap");
        assert_eq!(e.message(), "x.mcap: bad bytes");
        assert_eq!(e.exit_code(), 65);
    }
}
