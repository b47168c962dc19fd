//! The two ways of pulling raw messages out of a file, with constant memory in the log length:
//! indexed (summary chunk indexes, log-time order, each requested chunk read with a seek into
//! one reused buffer) and linear (the sans-io `LinearReader` over a `BufReader<File>`).

use std::collections::VecDeque;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mcap::McapError;
use mcap::read::ChannelAccumulator;
use mcap::records::{ChunkHeader, Record, op};
use mcap::sans_io::indexed_reader::ReadOrder;
use mcap::sans_io::{
    IndexedReadEvent, IndexedReader, IndexedReaderOptions, LinearReadEvent, LinearReader,
    LinearReaderOptions, SummaryReadEvent, SummaryReader, SummaryReaderOptions,
};

use super::LogMessage;
use super::crc::{self, ChunkHash, HashingZstd};
use super::lengths;
use crate::error::{Error, Result};

/// Describes an MCAP-layer failure on `path`: I/O trouble is exit 66, anything else 65.
pub fn mcap_error(path: &Path, err: McapError) -> Error {
    match err {
        McapError::Io(e) if e.kind() == std::io::ErrorKind::InvalidData => {
            Error::data(format!("{}: corrupt MCAP: {e}", path.display()))
        }
        McapError::Io(e) => Error::input_io(path, &e),
        McapError::BadMagic => Error::data(format!(
            "{}: not an MCAP file (bad magic bytes)",
            path.display()
        )),
        other => Error::data(format!("{}: corrupt MCAP: {other}", path.display())),
    }
}

/// Reads the summary section; `Ok(None)` when the footer says there is none.
pub fn read_summary(
    file: &mut File,
    file_len: u64,
    record_limit: usize,
) -> std::result::Result<Option<mcap::Summary>, McapError> {
    check_summary_lengths(file, file_len, record_limit)?;
    let options = SummaryReaderOptions::default()
        .with_file_size(file_len)
        .with_record_length_limit(record_limit);
    let mut reader = SummaryReader::new_with_options(options);
    while let Some(event) = reader.next_event() {
        match event? {
            SummaryReadEvent::ReadRequest(n) => {
                let read = read_retrying(file, reader.insert(n))?;
                reader.notify_read(read);
            }
            SummaryReadEvent::SeekRequest(to) => {
                let pos = file.seek(to)?;
                reader.notify_seeked(pos);
            }
        }
    }
    Ok(reader.finish())
}

/// Footer record (opcode, length, summary start, summary offset start, CRC) and end magic.
const FOOTER_AND_MAGIC: u64 = 1 + 8 + 8 + 8 + 4 + 8;

/// Walks the summary section that the footer points to, checking each record's length and
/// the lengths inside it ([`lengths::check`]) before mcap's summary reader parses it. A file
/// without a readable footer or summary is left to that reader to report.
fn check_summary_lengths(
    file: &mut File,
    file_len: u64,
    record_limit: usize,
) -> std::result::Result<(), McapError> {
    let Some(footer_at) = file_len.checked_sub(FOOTER_AND_MAGIC) else {
        return Ok(());
    };
    let mut footer = [0u8; 17];
    file.seek(SeekFrom::Start(footer_at))?;
    file.read_exact(&mut footer)?;
    let summary_start = u64::from_le_bytes(footer[9..17].try_into().unwrap_or_default());
    let size = footer_at.saturating_sub(summary_start);
    if footer[0] != op::FOOTER || summary_start == 0 || size as usize > record_limit {
        return Ok(());
    }
    let mut summary = vec![0u8; size as usize];
    file.seek(SeekFrom::Start(summary_start))?;
    file.read_exact(&mut summary)?;
    walk_records(&summary, lengths::check).map_err(|e| match e {
        McapError::UnexpectedEoc => McapError::Io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "the summary section ends in the middle of a record",
        )),
        other => other,
    })
}

fn read_retrying(source: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    loop {
        match source.read(buf) {
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            other => return other,
        }
    }
}

/// Where a chunk's compressed data starts, where its record starts, how it is compressed.
struct ChunkPlace {
    data_offset: u64,
    record_offset: u64,
    compression: String,
    uncompressed_size: u64,
}

/// Offset of `uncompressed_crc` in a chunk record: opcode, length, start and end time,
/// uncompressed size.
const CHUNK_CRC_AT: usize = 1 + 8 + 8 + 8 + 8;

/// Indexed reading in log-time order, every chunk's CRC checked.
pub struct IndexedSource {
    path: PathBuf,
    file: File,
    file_len: u64,
    reader: IndexedReader,
    chunks: Vec<ChunkPlace>,
    hash: ChunkHash,
    chunk: Vec<u8>,
    scratch: Vec<u8>,
}

impl IndexedSource {
    /// Reader over `summary`, restricted to `topics` when given.
    pub fn new(
        path: &Path,
        summary: &mcap::Summary,
        topics: Option<Vec<String>>,
        record_limit: usize,
    ) -> Result<Self> {
        let file = File::open(path).map_err(|e| Error::input_io(path, &e))?;
        let file_len = file
            .metadata()
            .map_err(|e| Error::input_io(path, &e))?
            .len();
        let mut options = IndexedReaderOptions::new()
            .with_order(ReadOrder::LogTime)
            .with_record_length_limit(record_limit);
        if let Some(topics) = topics {
            options = options.include_topics(topics);
        }
        let mut reader =
            IndexedReader::new_with_options(summary, options).map_err(|e| mcap_error(path, e))?;
        let hash = ChunkHash::default();
        reader
            .add_decompressor(HashingZstd::new(hash.clone()))
            .map_err(|e| mcap_error(path, e))?;
        let mut chunks = summary
            .chunk_indexes
            .iter()
            .map(|c| {
                Ok(ChunkPlace {
                    data_offset: c.compressed_data_offset()?,
                    record_offset: c.chunk_start_offset,
                    compression: c.compression.clone(),
                    uncompressed_size: c.uncompressed_size,
                })
            })
            .collect::<std::result::Result<Vec<_>, McapError>>()
            .map_err(|e| mcap_error(path, e))?;
        chunks.sort_by_key(|c| c.data_offset);
        Ok(Self {
            path: path.to_owned(),
            file,
            file_len,
            reader,
            chunks,
            hash,
            chunk: Vec::new(),
            scratch: Vec::new(),
        })
    }

    fn corrupt(&self, what: &str) -> Error {
        Error::data(format!("{}: corrupt MCAP: {what}", self.path.display()))
    }

    /// Reads the chunk whose data starts at `offset` (`length` bytes) with its record header,
    /// hands the data to the reader and checks the chunk's CRC.
    fn load_chunk(&mut self, offset: u64, length: usize) -> Result<()> {
        let i = self
            .chunks
            .binary_search_by_key(&offset, |c| c.data_offset)
            .map_err(|_| self.corrupt(&format!("no chunk index for data at byte {offset}")))?;
        let start = self.chunks[i].record_offset;
        let header = usize::try_from(offset - start).unwrap_or(usize::MAX);
        let fits = u64::try_from(length)
            .ok()
            .and_then(|l| offset.checked_add(l))
            .is_some_and(|end| end <= self.file_len);
        if !fits || header < CHUNK_CRC_AT + 4 {
            return Err(self.corrupt(&format!(
                "chunk index points past the end of the file (offset {offset}, {length} bytes, file {} bytes)",
                self.file_len
            )));
        }
        self.chunk.resize(header + length, 0);
        let read = self
            .file
            .seek(SeekFrom::Start(start))
            .and_then(|_| self.file.read_exact(&mut self.chunk));
        read.map_err(|e| Error::input_io(&self.path, &e))?;
        let saved = u32::from_le_bytes(
            self.chunk[CHUNK_CRC_AT..CHUNK_CRC_AT + 4]
                .try_into()
                .unwrap_or_default(),
        );
        self.hash.take();
        self.reader
            .insert_chunk_record_data(offset, &self.chunk[header..])
            .map_err(|e| mcap_error(&self.path, e))?;
        let calculated = self.calculated_crc(i, header)?;
        crc::check(saved, calculated)
            .map_err(|e| self.corrupt(&format!("chunk at byte {start}: {e}")))
    }

    /// The CRC of chunk `i`'s uncompressed data (its data at `header` in the buffer).
    fn calculated_crc(&mut self, i: usize, header: usize) -> Result<u32> {
        let place = &self.chunks[i];
        let data = &self.chunk[header..];
        Ok(match place.compression.as_str() {
            "" => crc32fast::hash(data),
            "zstd" => self.hash.take(),
            compression => {
                decompress_chunk(
                    compression,
                    place.uncompressed_size,
                    data,
                    &mut self.scratch,
                    usize::MAX,
                )
                .map_err(|e| mcap_error(&self.path, e))?;
                crc32fast::hash(&self.scratch)
            }
        })
    }

    /// The next message, `None` at the end.
    pub fn next_message(&mut self) -> Option<Result<LogMessage>> {
        loop {
            let request = match self.reader.next_event()? {
                Err(e) => return Some(Err(mcap_error(&self.path, e))),
                Ok(IndexedReadEvent::Message { header, data }) => {
                    return Some(Ok(LogMessage {
                        channel_id: header.channel_id,
                        sequence: header.sequence,
                        log_time_ns: header.log_time,
                        publish_time_ns: header.publish_time,
                        data: data.to_vec(),
                    }));
                }
                Ok(IndexedReadEvent::ReadChunkRequest { offset, length }) => (offset, length),
            };
            if let Err(e) = self.load_chunk(request.0, request.1) {
                return Some(Err(e));
            }
        }
    }
}

/// Linear reading front to back; a record cut off by the end of the file ends the stream and
/// sets [`LinearSource::truncated`].
///
/// Built on the sans-io `LinearReader` with `emit_chunks`: it yields the top-level records and
/// each chunk whole; the chunk is decompressed here into one reused buffer (its declared size
/// checked against the record limit first) and its records walked with every length checked.
/// mcap 0.26's own chunk unpacking is not used on this path: for uncompressed chunks it
/// underflows on a record longer than its chunk, and `read::ChunkReader` has no length limit
/// (a corrupt record length inside a chunk asks for an allocation of any size).
pub struct LinearSource {
    path: PathBuf,
    file: BufReader<File>,
    reader: LinearReader,
    links: Links,
    truncated: bool,
    done: bool,
}

/// Channel bookkeeping, the messages of the chunk being unpacked, the chunk buffer.
struct Links {
    channels: ChannelAccumulator<'static>,
    pending: VecDeque<(LogMessage, Arc<mcap::Channel<'static>>)>,
    past_data_end: bool,
    chunk: Vec<u8>,
    record_limit: usize,
}

impl Links {
    fn new(record_limit: usize) -> Self {
        Self {
            channels: ChannelAccumulator::default(),
            pending: VecDeque::new(),
            past_data_end: false,
            chunk: Vec::new(),
            record_limit,
        }
    }

    /// A schema, channel or message record (chunks are not nested).
    fn on_record(&mut self, record: Record<'_>) -> std::result::Result<(), McapError> {
        match record {
            Record::Schema { header, data } => self.channels.add_schema_from_slice(header, &data),
            Record::Channel(channel) => self.channels.add_channel(channel),
            Record::Message { header, data } => {
                let channel =
                    self.channels
                        .get(header.channel_id)
                        .ok_or(McapError::UnknownChannel(
                            header.sequence,
                            header.channel_id,
                        ))?;
                let msg = LogMessage {
                    channel_id: header.channel_id,
                    sequence: header.sequence,
                    log_time_ns: header.log_time,
                    publish_time_ns: header.publish_time,
                    data: data.into_owned(),
                };
                self.pending.push_back((msg, channel));
                Ok(())
            }
            _ => Ok(()),
        }
    }

    fn on_chunk(
        &mut self,
        header: &ChunkHeader,
        data: &[u8],
    ) -> std::result::Result<(), McapError> {
        let mut buf = std::mem::take(&mut self.chunk);
        let decompressed = decompress_chunk(
            &header.compression,
            header.uncompressed_size,
            data,
            &mut buf,
            self.record_limit,
        );
        let records = match decompressed {
            Ok(()) => {
                let body: &[u8] = if header.compression.is_empty() {
                    data
                } else {
                    &buf
                };
                crc::check(header.uncompressed_crc, crc32fast::hash(body))?;
                walk_records(body, |opcode, rec| match opcode {
                    op::CHUNK => Err(McapError::UnexpectedEoc),
                    _ => self.on_record(lengths::parse(opcode, rec)?),
                })
            }
            Err(e) => Err(e),
        };
        self.chunk = buf;
        records
    }

    fn on_top_level(&mut self, opcode: u8, data: &[u8]) -> std::result::Result<(), McapError> {
        if opcode == op::DATA_END {
            self.past_data_end = true; // the summary repeats schemas and channels: skip it
        }
        if self.past_data_end {
            return Ok(());
        }
        match lengths::parse(opcode, data)? {
            Record::Chunk { header, data } => self.on_chunk(&header, &data),
            record => self.on_record(record),
        }
    }
}

/// Decompresses a chunk into `out` (left empty for an uncompressed chunk, which is read in
/// place). The declared uncompressed size must be at most `limit` and must match.
fn decompress_chunk(
    compression: &str,
    uncompressed_size: u64,
    data: &[u8],
    out: &mut Vec<u8>,
    limit: usize,
) -> std::result::Result<(), McapError> {
    let size = usize::try_from(uncompressed_size)
        .ok()
        .filter(|s| *s <= limit)
        .ok_or(McapError::ChunkTooLarge(uncompressed_size))?;
    out.clear();
    let produced = match compression {
        "" => data.len(),
        "zstd" => {
            out.reserve(size);
            zstd::bulk::Decompressor::new()
                .and_then(|mut d| d.decompress_to_buffer(data, out))
                .map_err(|e| McapError::DecompressionError(e.to_string()))?
        }
        "lz4" => {
            let decoder = lz4::Decoder::new(data)
                .map_err(|e| McapError::DecompressionError(e.to_string()))?;
            let limit = u64::try_from(size).unwrap_or(u64::MAX).saturating_add(1);
            decoder
                .take(limit)
                .read_to_end(out)
                .map_err(|e| McapError::DecompressionError(e.to_string()))?
        }
        other => return Err(McapError::UnsupportedCompression(other.to_owned())),
    };
    if produced != size {
        return Err(McapError::DecompressionError(format!(
            "chunk declares {size} uncompressed bytes, holds {produced}"
        )));
    }
    Ok(())
}

/// Calls `f(opcode, body)` for each record of an uncompressed chunk, checking every length.
fn walk_records(
    mut buf: &[u8],
    mut f: impl FnMut(u8, &[u8]) -> std::result::Result<(), McapError>,
) -> std::result::Result<(), McapError> {
    while !buf.is_empty() {
        let Some((&[opcode], rest)) = buf.split_first_chunk::<1>() else {
            return Err(McapError::UnexpectedEoc);
        };
        let Some((len, rest)) = rest.split_first_chunk::<8>() else {
            return Err(McapError::UnexpectedEoc);
        };
        let len =
            usize::try_from(u64::from_le_bytes(*len)).map_err(|_| McapError::UnexpectedEoc)?;
        if rest.len() < len {
            return Err(McapError::UnexpectedEoc);
        }
        let (body, rest) = rest.split_at(len);
        f(opcode, body)?;
        buf = rest;
    }
    Ok(())
}

impl LinearSource {
    /// Opens `path` for a linear pass.
    pub fn new(path: &Path, record_limit: usize) -> Result<Self> {
        let file = File::open(path).map_err(|e| Error::input_io(path, &e))?;
        let options = LinearReaderOptions::default()
            .with_record_length_limit(record_limit)
            .with_emit_chunks(true);
        Ok(Self {
            path: path.to_owned(),
            file: BufReader::with_capacity(1 << 16, file),
            reader: LinearReader::new_with_options(options),
            links: Links::new(record_limit),
            truncated: false,
            done: false,
        })
    }

    /// True once the pass ended at a record cut off by the end of the file.
    pub fn truncated(&self) -> bool {
        self.truncated
    }

    fn fail(
        &mut self,
        err: McapError,
    ) -> Option<Result<(LogMessage, Arc<mcap::Channel<'static>>)>> {
        self.done = true;
        if matches!(err, McapError::UnexpectedEof) {
            self.truncated = true;
            return None;
        }
        Some(Err(mcap_error(&self.path, err)))
    }

    /// The next message in file order (with its channel record), `None` at the end.
    pub fn next_message(&mut self) -> Option<Result<(LogMessage, Arc<mcap::Channel<'static>>)>> {
        loop {
            if let Some(m) = self.links.pending.pop_front() {
                return Some(Ok(m));
            }
            if self.done {
                return None;
            }
            let outcome = match self.reader.next_event() {
                None => {
                    self.done = true;
                    return None;
                }
                Some(Err(e)) => Err(e),
                Some(Ok(LinearReadEvent::ReadRequest(n))) => {
                    match read_retrying(&mut self.file, self.reader.insert(n)) {
                        Ok(read) => {
                            self.reader.notify_read(read);
                            Ok(())
                        }
                        Err(e) => Err(McapError::Io(e)),
                    }
                }
                Some(Ok(LinearReadEvent::Record { opcode, data })) => {
                    self.links.on_top_level(opcode, data)
                }
            };
            if let Err(e) = outcome {
                return self.fail(e);
            }
        }
    }
}
