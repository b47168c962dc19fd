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
use crate::error::{Error, Result};

/// Describes an MCAP-layer failure on `path`: I/O trouble is exit 66, anything else 65.
pub fn mcap_error(path: &Path, err: McapError) -> Error {
    match err {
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

fn read_retrying(source: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    loop {
        match source.read(buf) {
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            other => return other,
        }
    }
}

/// Indexed reading in log-time order.
pub struct IndexedSource {
    path: PathBuf,
    file: File,
    file_len: u64,
    reader: IndexedReader,
    chunk: Vec<u8>,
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
        let reader =
            IndexedReader::new_with_options(summary, options).map_err(|e| mcap_error(path, e))?;
        Ok(Self {
            path: path.to_owned(),
            file,
            file_len,
            reader,
            chunk: Vec::new(),
        })
    }

    fn load_chunk(&mut self, offset: u64, length: usize) -> Result<()> {
        let fits = u64::try_from(length)
            .ok()
            .and_then(|l| offset.checked_add(l))
            .is_some_and(|end| end <= self.file_len);
        if !fits {
            return Err(Error::data(format!(
                "{}: corrupt MCAP: chunk index points past the end of the file (offset {offset}, {length} bytes, file {} bytes)",
                self.path.display(),
                self.file_len
            )));
        }
        self.chunk.resize(length, 0);
        let read = self
            .file
            .seek(SeekFrom::Start(offset))
            .and_then(|_| self.file.read_exact(&mut self.chunk));
        read.map_err(|e| Error::input_io(&self.path, &e))?;
        self.reader
            .insert_chunk_record_data(offset, &self.chunk)
            .map_err(|e| mcap_error(&self.path, e))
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
        let records = match decompress_chunk(header, data, &mut buf, self.record_limit) {
            Ok(()) => {
                let body: &[u8] = if header.compression.is_empty() {
                    data
                } else {
                    &buf
                };
                walk_records(body, |opcode, rec| match opcode {
                    op::CHUNK => Err(McapError::UnexpectedEoc),
                    _ => self.on_record(mcap::parse_record(opcode, rec)?),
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
        match mcap::parse_record(opcode, data)? {
            Record::Chunk { header, data } => self.on_chunk(&header, &data),
            record => self.on_record(record),
        }
    }
}

/// Decompresses a chunk into `out` (left empty for an uncompressed chunk, which is read in
/// place). The declared uncompressed size must be at most `limit` and must match.
fn decompress_chunk(
    header: &ChunkHeader,
    data: &[u8],
    out: &mut Vec<u8>,
    limit: usize,
) -> std::result::Result<(), McapError> {
    let size = usize::try_from(header.uncompressed_size)
        .ok()
        .filter(|s| *s <= limit)
        .ok_or(McapError::ChunkTooLarge(header.uncompressed_size))?;
    out.clear();
    let produced = match header.compression.as_str() {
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
