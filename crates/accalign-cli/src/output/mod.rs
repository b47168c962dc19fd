//! Everything the tool writes goes through here (conventions §5): files written atomically
//! ([`AtomicOutput`], [`refuse_input`]), the schemas and channels of an output MCAP and the
//! copies of input channels ([`channels`]), and the one MCAP writer, which runs on its own
//! thread ([`McapOutput`]). `replay`, `apply` and `simulate` use them alike.

pub mod atomic;
pub mod channels;
pub mod writer;

pub use atomic::{AtomicOutput, refuse_input};
pub use channels::ChannelCopies;
pub use writer::{McapOutput, Sequence, Target};

use crate::error::Error;

/// An error of the mcap writer: the output cannot be written (exit 73).
pub fn write_error(e: mcap::McapError) -> Error {
    Error::cant_create(format!("writing the output MCAP: {e}"))
}
