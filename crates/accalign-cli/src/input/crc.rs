//! The chunk CRC check: an MCAP chunk stores the CRC-32 of its uncompressed records
//! (`uncompressed_crc`, zero when the writer did not compute it). A mismatch means the chunk was
//! damaged after it was written, and its messages cannot be trusted: exit 65, naming the chunk.
//!
//! mcap 0.26's indexed reader decompresses chunks itself and never sees the chunk header, so
//! its zstd decoder is replaced by [`HashingZstd`], which hashes what it writes; lz4 chunks are
//! decompressed a second time for the check (ROS 2 recorders write zstd or uncompressed
//! chunks).

use std::sync::{Arc, Mutex, PoisonError};

use crc32fast::Hasher;
use mcap::McapError;
use mcap::sans_io::decompressor::{DecompressResult, Decompressor};
use zstd::stream::raw::{Decoder, Operation};

/// `Err(BadChunkCrc)` when `saved` is set and differs from `calculated`.
pub(crate) fn check(saved: u32, calculated: u32) -> Result<(), McapError> {
    if saved == 0 || saved == calculated {
        Ok(())
    } else {
        Err(McapError::BadChunkCrc { saved, calculated })
    }
}

/// The running CRC of the chunk being decompressed, shared with the reader that checks it.
#[derive(Clone, Default)]
pub(crate) struct ChunkHash(Arc<Mutex<Hasher>>);

impl ChunkHash {
    fn update(&self, bytes: &[u8]) {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .update(bytes);
    }

    /// The CRC of everything hashed since the last call, and a fresh start.
    pub(crate) fn take(&self) -> u32 {
        std::mem::take(&mut *self.0.lock().unwrap_or_else(PoisonError::into_inner)).finalize()
    }
}

/// mcap's `"zstd"` chunk decompressor, hashing its output into a [`ChunkHash`].
pub(crate) struct HashingZstd {
    decoder: Option<Decoder<'static>>,
    hash: ChunkHash,
}

impl HashingZstd {
    /// A decompressor feeding `hash`.
    pub(crate) fn new(hash: ChunkHash) -> Self {
        Self {
            decoder: None,
            hash,
        }
    }
}

fn zstd_error(e: std::io::Error) -> McapError {
    McapError::DecompressionError(e.to_string())
}

impl Decompressor for HashingZstd {
    fn next_read_size(&self) -> usize {
        0
    }

    fn decompress(&mut self, src: &[u8], dst: &mut [u8]) -> Result<DecompressResult, McapError> {
        let decoder = match &mut self.decoder {
            Some(d) => d,
            empty => empty.insert(Decoder::new().map_err(zstd_error)?),
        };
        let status = decoder.run_on_buffers(src, dst).map_err(zstd_error)?;
        self.hash.update(&dst[..status.bytes_written]);
        Ok(DecompressResult {
            consumed: status.bytes_read,
            wrote: status.bytes_written,
        })
    }

    fn reset(&mut self) -> Result<(), McapError> {
        match &mut self.decoder {
            Some(d) => d.reinit().map_err(zstd_error),
            None => Ok(()),
        }
    }

    fn name(&self) -> &'static str {
        "zstd"
    }
}
