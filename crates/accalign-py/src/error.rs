//! The one place where errors become Python exceptions.
//!
//! * Errors of `accalign-core`, and inputs the bindings reject, are a `ValueError` whose
//!   message names the argument (and, in vectorised calls, the sample) it is about
//!   ([`CoreError`]).
//! * Errors of the command-line tool's replay and simulator (`accalign-cli`) follow its exit
//!   classes (conventions §6) in [`cli_error`]: 66 `FileNotFoundError`, 65 and 2 `ValueError`, 3
//!   [`ChannelError`] (a `ValueError`), 73 `OSError` (`FileExistsError` for an existing output
//!   without `force`), 130 `KeyboardInterrupt`, 1 `RuntimeError`. The message is the CLI's
//!   `error: …` line without the prefix.

use accalign_cli::ExitClass;
use accalign_core::budget::allocation::AllocationError;
use accalign_core::budget::triad::TriadError;
use accalign_core::calibration::CalibrationError;
use accalign_core::sensor::{InvalidInput, SensorError};
use accalign_core::solve::SolveError;
use accalign_core::vertical::VerticalError;
use pyo3::PyErr;
use pyo3::exceptions::{
    PyFileExistsError, PyFileNotFoundError, PyKeyboardInterrupt, PyOSError, PyRuntimeError,
    PyValueError,
};

pyo3::create_exception!(
    accalign,
    ChannelError,
    PyValueError,
    "A channel the replay needs (IMU, position, ...) is missing from the log or ambiguous \
     (exit code 3 of the command-line tool); name it with the *_topic arguments."
);

/// How the tool refuses to replace an existing output (`AtomicOutput::create`), and the Python
/// spelling of its advice.
const EXISTS_CLI: &str = ": exists (use --force to overwrite)";
const EXISTS_PY: &str = ": exists (pass force=True to overwrite)";

/// An error of the command-line tool's library as the Python exception of its exit class (an
/// existing output that is not to be replaced: `FileExistsError`, an `OSError`).
pub fn cli_error(e: accalign_cli::Error) -> PyErr {
    let message = e.message().to_owned();
    match e.class() {
        ExitClass::NoInput => PyFileNotFoundError::new_err(message),
        ExitClass::DataError | ExitClass::Usage => PyValueError::new_err(message),
        ExitClass::Channel => ChannelError::new_err(message),
        ExitClass::CantCreate => match message.strip_suffix(EXISTS_CLI) {
            Some(path) => PyFileExistsError::new_err(format!("{path}{EXISTS_PY}")),
            None => PyOSError::new_err(message),
        },
        ExitClass::Interrupted => PyKeyboardInterrupt::new_err(message),
        _ => PyRuntimeError::new_err(message),
    }
}

/// An error of the core, or a rejected input, as the text of a Python `ValueError`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CoreError(pub String);

impl CoreError {
    /// An input named `arg` that fails `requirement`, e.g. `("zeta", "must be finite")`.
    pub fn invalid(arg: &str, requirement: impl core::fmt::Display) -> Self {
        Self(format!("{arg} {requirement}"))
    }

    /// The same error, located at sample `row` (0-based, in the flattened broadcast shape) of
    /// a vectorised call.
    pub fn at_row(self, row: usize) -> Self {
        Self(format!("sample {row}: {}", self.0))
    }
}

impl core::fmt::Display for CoreError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.0)
    }
}

macro_rules! from_core_errors {
    ($($t:ty),* $(,)?) => {$(
        impl From<$t> for CoreError {
            fn from(e: $t) -> Self {
                Self(e.to_string())
            }
        }
    )*};
}

from_core_errors!(
    InvalidInput,
    SensorError,
    CalibrationError,
    VerticalError,
    TriadError,
    AllocationError,
    SolveError,
);

impl From<CoreError> for PyErr {
    fn from(e: CoreError) -> Self {
        PyValueError::new_err(e.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use accalign_core::calibration::two_position;

    #[test]
    fn core_errors_keep_the_argument_name_and_gain_the_row() {
        let e: CoreError = two_position(9.8, -9.8, 0.0).unwrap_err().into();
        assert!(e.0.contains("g_mps2"), "{e}");
        let e = e.at_row(7);
        assert!(e.0.starts_with("sample 7: "), "{e}");
    }

    #[test]
    fn invalid_names_the_argument() {
        let e = CoreError::invalid("zeta", "must be finite, got NaN");
        assert_eq!(e.to_string(), "zeta must be finite, got NaN");
    }
}
