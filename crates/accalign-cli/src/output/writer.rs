//! [`McapOutput`]: the one MCAP writer of the tool. The caller's thread encodes messages into
//! batches; a writer thread owns the [`mcap::Writer`] and does the compression and the file
//! writes, so the two overlap on two cores. The writer makes exactly the calls, in the same
//! order, that a single-threaded writer would, so the file is the same byte for byte.

use std::io::{Seek, Write};
use std::sync::mpsc::{self, Receiver, Sender, SyncSender};
use std::thread::JoinHandle;

use mcap::records::MessageHeader;
use serde::Serialize;

use super::channels::ChannelCopies;
use super::write_error;
use crate::error::{Error, Result};

/// Bytes of encoded messages per [`Batch`] handed to the writer thread (a few hundred
/// messages: one hand-off per batch, not per message).
const BATCH_BYTES: usize = 256 * 1024;

/// Batches queued for the writer thread at most. With the one being filled, the one being
/// written and the recycled ones, memory stays a few MiB whatever the log's length.
const BATCHES_QUEUED: usize = 4;

/// The channel a message goes to.
#[derive(Clone, Copy, Debug)]
pub enum Target {
    /// A channel added to the output before [`McapOutput::start`] (its id in the output).
    Output(u16),
    /// The copy of an input channel (its id in the input), added on first use; messages on a
    /// channel the input does not declare are dropped.
    Input(u16),
}

/// The sequence number a message is written with.
#[derive(Clone, Copy, Debug)]
pub enum Sequence {
    /// One more than the previous message written with `Next` (the first is 1), over all
    /// channels.
    Next,
    /// This number (the input's own, or one the caller counts per channel).
    Given(u32),
}

/// One message of a [`Batch`]: channel, sequence, log and publish times (ns) and the end of
/// its bytes in [`Batch::data`] (it starts where the previous one ends).
#[derive(Clone, Copy, Debug)]
struct Pending {
    target: Target,
    sequence: Sequence,
    log_ns: u64,
    publish_ns: u64,
    end: usize,
}

/// Encoded messages on their way to the writer thread, in output order.
#[derive(Debug)]
struct Batch {
    data: Vec<u8>,
    messages: Vec<Pending>,
}

impl Batch {
    /// An empty batch with room for [`BATCH_BYTES`] and a few hundred messages.
    fn with_capacity() -> Self {
        Self {
            data: Vec::with_capacity(BATCH_BYTES + 4096),
            messages: Vec::with_capacity(1024),
        }
    }

    /// Every message with its bytes.
    fn iter(&self) -> impl Iterator<Item = (&Pending, &[u8])> {
        let starts = std::iter::once(0).chain(self.messages.iter().map(|m| m.end));
        self.messages
            .iter()
            .zip(starts)
            .map(|(m, start)| (m, &self.data[start..m.end]))
    }
}

/// What the writer thread is told, in order.
enum Command {
    /// The input's channels, for the copies.
    Copies(ChannelCopies),
    /// Messages to write.
    Write(Batch),
}

/// The writing half of [`McapOutput`], on its own thread.
struct Writer<W: Write + Seek> {
    mcap: mcap::Writer<W>,
    copies: ChannelCopies,
    sequence: u32,
}

impl<W: Write + Seek> Writer<W> {
    /// Writes every command of `queue` until the output hangs up or a write fails, returning
    /// each written batch, emptied, on `recycle`; then finishes the file (also after a
    /// failure: the mcap writer must not be dropped unfinished) and hands back the sink. The
    /// first error wins.
    fn run(mut self, queue: &Receiver<Command>, recycle: &Sender<Batch>) -> Result<W> {
        let written = queue.iter().try_for_each(|command| match command {
            Command::Copies(copies) => {
                self.copies = copies;
                Ok(())
            }
            Command::Write(mut batch) => {
                self.write(&batch)?;
                batch.data.clear();
                batch.messages.clear();
                // The output may be gone already; then the batch is simply dropped.
                let _ = recycle.send(batch);
                Ok(())
            }
        });
        let finished = self.finish();
        written.and(finished)
    }

    fn write(&mut self, batch: &Batch) -> Result<()> {
        for (m, data) in batch.iter() {
            let channel = match m.target {
                Target::Output(id) => Some(id),
                Target::Input(id) => self.copies.output_channel(&mut self.mcap, id)?,
            };
            if let Some(id) = channel {
                self.put(id, m, data)?;
            }
        }
        Ok(())
    }

    /// Writes the summary and footer and flushes the file.
    fn finish(mut self) -> Result<W> {
        self.mcap.finish().map_err(write_error)?;
        let mut w = self.mcap.into_inner();
        w.flush()
            .map_err(|e| Error::cant_create(format!("writing the output MCAP: {e}")))?;
        Ok(w)
    }

    fn put(&mut self, channel_id: u16, m: &Pending, data: &[u8]) -> Result<()> {
        let sequence = match m.sequence {
            Sequence::Next => {
                self.sequence = self.sequence.wrapping_add(1);
                self.sequence
            }
            Sequence::Given(n) => n,
        };
        let header = MessageHeader {
            channel_id,
            sequence,
            log_time: m.log_ns,
            publish_time: m.publish_ns,
        };
        self.mcap
            .write_to_known_channel(&header, data)
            .map_err(write_error)
    }
}

/// An output MCAP being written by its own thread. Start it on an [`mcap::Writer`] whose
/// header, schemas, channels, metadata and attachments are written; then queue messages;
/// the file is complete only after [`McapOutput::finish`].
pub struct McapOutput<W> {
    batch: Batch,
    queue: Option<SyncSender<Command>>,
    recycled: Receiver<Batch>,
    writer: Option<JoinHandle<Result<W>>>,
}

impl<W: Write + Seek + Send + 'static> McapOutput<W> {
    /// Starts the writer thread on `mcap`.
    pub fn start(mcap: mcap::Writer<W>) -> Result<Self> {
        let writer = Writer {
            mcap,
            copies: ChannelCopies::default(),
            sequence: 0,
        };
        let (queue, commands) = mpsc::sync_channel(BATCHES_QUEUED);
        let (recycle, recycled) = mpsc::channel();
        let handle = std::thread::Builder::new()
            .name("accalign-mcap-writer".to_owned())
            .spawn(move || writer.run(&commands, &recycle))
            .map_err(|e| Error::internal(format!("starting the MCAP writer thread: {e}")))?;
        Ok(Self {
            batch: Batch::with_capacity(),
            queue: Some(queue),
            recycled,
            writer: Some(handle),
        })
    }

    /// The input channels that [`Target::Input`] messages copy.
    pub fn copy_channels(&mut self, copies: ChannelCopies) -> Result<()> {
        self.send_batch()?;
        self.send(Command::Copies(copies))
    }

    /// Queues one message.
    pub fn put(
        &mut self,
        target: Target,
        sequence: Sequence,
        (log_ns, publish_ns): (u64, u64),
        data: &[u8],
    ) -> Result<()> {
        self.batch.data.extend_from_slice(data);
        self.queued(target, sequence, log_ns, publish_ns)
    }

    /// Queues `value` as JSON, encoded straight into the batch.
    pub fn put_json<T: Serialize>(
        &mut self,
        target: Target,
        sequence: Sequence,
        (log_ns, publish_ns): (u64, u64),
        value: &T,
    ) -> Result<()> {
        let start = self.batch.data.len();
        if let Err(e) = serde_json::to_writer(&mut self.batch.data, value) {
            self.batch.data.truncate(start);
            return Err(Error::internal(format!("JSON encoding: {e}")));
        }
        self.queued(target, sequence, log_ns, publish_ns)
    }

    /// Writes what is left, the summary and the footer; hands back the sink, flushed.
    pub fn finish(mut self) -> Result<W> {
        let sent = self.send_batch();
        self.queue = None; // hang up: the writer finishes the file
        let finished = self.join_writer();
        sent.and(finished)
    }

    /// Ends a message whose bytes have just been appended to the batch; sends a full batch.
    fn queued(
        &mut self,
        target: Target,
        sequence: Sequence,
        log_ns: u64,
        publish_ns: u64,
    ) -> Result<()> {
        let end = self.batch.data.len();
        self.batch.messages.push(Pending {
            target,
            sequence,
            log_ns,
            publish_ns,
            end,
        });
        if self.batch.data.len() >= BATCH_BYTES {
            self.send_batch()?;
        }
        Ok(())
    }

    /// The writer thread's result, once it has ended.
    fn join_writer(&mut self) -> Result<W> {
        let handle = self
            .writer
            .take()
            .ok_or_else(|| Error::internal("the MCAP writer thread was already joined"))?;
        handle
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    }

    /// Hands the current batch to the writer thread (if it holds anything) and continues with
    /// a recycled one.
    fn send_batch(&mut self) -> Result<()> {
        if self.batch.messages.is_empty() {
            return Ok(());
        }
        let next = self
            .recycled
            .try_recv()
            .unwrap_or_else(|_| Batch::with_capacity());
        let batch = std::mem::replace(&mut self.batch, next);
        self.send(Command::Write(batch))
    }

    /// Queues `command` for the writer thread; a writer that has stopped (after a failed
    /// write) reports its error.
    fn send(&mut self, command: Command) -> Result<()> {
        if let Some(queue) = &self.queue
            && queue.send(command).is_ok()
        {
            return Ok(());
        }
        self.queue = None;
        self.join_writer()
            .and(Err(Error::internal("the MCAP writer thread stopped early")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// A file in memory that fails every write after `limit` bytes.
    #[derive(Debug)]
    struct FailingFile {
        inner: std::io::Cursor<Vec<u8>>,
        limit: u64,
    }

    impl Write for FailingFile {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if self.inner.position() + buf.len() as u64 > self.limit {
                return Err(std::io::Error::other("disk full"));
            }
            self.inner.write(buf)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl Seek for FailingFile {
        fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
            self.inner.seek(pos)
        }
    }

    const TOPIC: &str = "/numbered";

    /// An output on `w` with one channel: its id.
    fn start<W: Write + Seek + Send + 'static>(w: W) -> (McapOutput<W>, u16) {
        let mut mcap = mcap::WriteOptions::new().create(w).unwrap();
        let schema = mcap.add_schema("numbered", "", &[]).unwrap();
        let id = mcap
            .add_channel(schema, TOPIC, "bytes", &BTreeMap::new())
            .unwrap();
        (McapOutput::start(mcap).unwrap(), id)
    }

    /// Writes `n` messages of 1 KiB: message `i` holds `i` in its first 8 bytes, then
    /// pseudo-random (incompressible) bytes.
    fn write_numbered<W: Write + Seek + Send + 'static>(
        out: &mut McapOutput<W>,
        channel: u16,
        n: u64,
    ) -> Result<()> {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        (0..n).try_for_each(|i| {
            let mut data = i.to_le_bytes().to_vec();
            while data.len() < 1024 {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                data.extend_from_slice(&x.to_le_bytes());
            }
            out.put(Target::Output(channel), Sequence::Next, (i, i), &data)
        })
    }

    #[test]
    fn messages_of_many_batches_arrive_in_order() {
        let path = std::env::temp_dir().join(format!("accalign-out-{}.mcap", std::process::id()));
        let file = std::fs::File::create(&path).unwrap();
        let (mut out, channel) = start(std::io::BufWriter::new(file));
        let n = (BATCHES_QUEUED * 3 * BATCH_BYTES / 1024) as u64 + 7;
        write_numbered(&mut out, channel, n).unwrap();
        out.finish().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        let mut seen = 0u64;
        for (i, m) in mcap::MessageStream::new(&bytes).unwrap().enumerate() {
            let m = m.unwrap();
            assert_eq!(m.channel.topic, TOPIC);
            let number = u64::from_le_bytes(m.data[..8].try_into().unwrap());
            assert_eq!(
                (number, m.log_time, m.sequence),
                (i as u64, i as u64, i as u32 + 1)
            );
            seen += 1;
        }
        assert_eq!(seen, n);
    }

    #[test]
    fn a_failing_file_is_reported_not_lost_in_the_writer_thread() {
        let file = FailingFile {
            inner: std::io::Cursor::new(Vec::new()),
            limit: 64 * 1024,
        };
        let (mut out, channel) = start(file);
        let written = write_numbered(&mut out, channel, 100_000).and_then(|()| out.finish());
        let e = written.unwrap_err();
        assert!(e.to_string().starts_with("writing the output MCAP"), "{e}");
        assert_eq!(e.exit_code(), 73);
    }
}
