//! Ctrl-C (SIGINT/SIGTERM): long commands poll [`check`] and stop with exit 130, so their
//! temporary output is removed and the target path is left untouched.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::{Error, ExitClass, Result};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);
static INSTALLED: OnceLock<bool> = OnceLock::new();

/// Installs the handler once (later calls do nothing). Failing to install it is not an error:
/// the default action (terminate) then applies.
pub fn install() {
    INSTALLED
        .get_or_init(|| ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst)).is_ok());
}

/// Asks the running command to stop as Ctrl-C does (the Python package calls this when the
/// interpreter receives SIGINT while a replay or simulation runs without the GIL).
pub fn request() {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// Forgets a [`request`] (after the interrupted command has returned), so that the next one
/// runs.
pub fn clear() {
    INTERRUPTED.store(false, Ordering::SeqCst);
}

/// `Err` (exit 130) once an interrupt has been received.
pub fn check() -> Result<()> {
    if INTERRUPTED.load(Ordering::Relaxed) {
        return Err(Error::new(ExitClass::Interrupted, "interrupted"));
    }
    Ok(())
}
