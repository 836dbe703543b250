//! The MCAP file a recording writes, a chunk per batch of rows, with each chunk's message
//! index and, when the recorder closes, a summary of chunk indexes that viewers (Foxglove,
//! PlotJuggler) seek on.
//!
//! Written here rather than through the `mcap` crate's writer because of what a row costs: the
//! crate writes each message record field by field through three writer layers, about 1,600
//! instructions a row chunked (13.6 % of the simulation's), where a message here is one
//! 31-byte header and the row's 264 bytes appended to the chunk's buffer
//! (docs/performance.md). The crate's reader checks every file this writes (the tests). The
//! records are those of the MCAP specification (<https://mcap.dev/spec>), version 0:
//!
//! `magic, Header, Schema, Channel, (Chunk, MessageIndex)*, DataEnd, [summary: Schema,
//! Channel, Statistics, ChunkIndex*], [SummaryOffset*], Footer, magic`
//!
//! Each chunk is written whole in one write and handed to the operating system, so a file cut
//! short by a kill holds every batch before, readable without the summary.

use std::fs::File;
use std::io::Write;

/// MCAP's magic bytes, at both ends of the file.
pub(crate) const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

mod op {
    pub(super) const HEADER: u8 = 0x01;
    pub(super) const FOOTER: u8 = 0x02;
    pub(super) const SCHEMA: u8 = 0x03;
    pub(super) const CHANNEL: u8 = 0x04;
    pub(super) const MESSAGE: u8 = 0x05;
    pub(super) const CHUNK: u8 = 0x06;
    pub(super) const MESSAGE_INDEX: u8 = 0x07;
    pub(super) const CHUNK_INDEX: u8 = 0x08;
    pub(super) const STATISTICS: u8 = 0x0B;
    pub(super) const SUMMARY_OFFSET: u8 = 0x0E;
    pub(super) const DATA_END: u8 = 0x0F;
}

/// The one schema's and the one channel's id.
const ID: u16 = 1;
/// A message record's bytes before its data: opcode, length, channel, sequence, two times.
const MESSAGE_HEAD: usize = 1 + 8 + 2 + 4 + 8 + 8;
/// A chunk record's bytes before its records: opcode, length, two times, the uncompressed
/// size and CRC, an empty compression string, the records' length.
const CHUNK_HEAD: usize = 1 + 8 + 8 + 8 + 8 + 4 + 4 + 8;

/// What the summary says of one chunk.
struct ChunkEntry {
    start_ns: u64,
    end_ns: u64,
    offset: u64,
    length: u64,
    index_offset: u64,
    index_length: u64,
    records: u64,
}

/// The channel a file carries: its topic, schema and metadata.
pub(crate) struct Declared<'a> {
    /// The topic (`/tvc/telemetry`).
    pub topic: &'a str,
    /// The schema's name, encoding and text.
    pub schema: (&'a str, &'a str, &'a [u8]),
    /// The messages' encoding.
    pub message_encoding: &'a str,
    /// The channel's metadata.
    pub metadata: &'a [(&'a str, &'a str)],
}

/// An MCAP file being written.
pub(crate) struct McapFile {
    file: File,
    /// Bytes written so far (the next record's offset).
    at: u64,
    /// The schema's and the channel's records, written again in the summary.
    schema: Vec<u8>,
    channel: Vec<u8>,
    chunks: Vec<ChunkEntry>,
    sequence: u32,
    messages: u64,
    /// The chunk being built, then its message index.
    buf: Vec<u8>,
    index: Vec<u8>,
}

fn put_str(out: &mut Vec<u8>, s: &str) {
    out.extend_from_slice(&(s.len() as u32).to_le_bytes());
    out.extend_from_slice(s.as_bytes());
}

/// A record: opcode, length, body.
fn record(out: &mut Vec<u8>, opcode: u8, body: &[u8]) {
    out.push(opcode);
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(body);
}

impl McapFile {
    /// Start the file: magic, header (profile, library), the schema and the channel.
    ///
    /// # Errors
    /// The write fails.
    pub(crate) fn create(
        mut file: File,
        profile: &str,
        library: &str,
        channel: &Declared<'_>,
    ) -> std::io::Result<Self> {
        let mut out = MAGIC.to_vec();
        let mut body = Vec::new();
        put_str(&mut body, profile);
        put_str(&mut body, library);
        record(&mut out, op::HEADER, &body);
        let (mut schema, mut channel_record) = (Vec::new(), Vec::new());
        body.clear();
        body.extend_from_slice(&ID.to_le_bytes());
        put_str(&mut body, channel.schema.0);
        put_str(&mut body, channel.schema.1);
        body.extend_from_slice(&(channel.schema.2.len() as u32).to_le_bytes());
        body.extend_from_slice(channel.schema.2);
        record(&mut schema, op::SCHEMA, &body);
        body.clear();
        body.extend_from_slice(&ID.to_le_bytes());
        body.extend_from_slice(&ID.to_le_bytes());
        put_str(&mut body, channel.topic);
        put_str(&mut body, channel.message_encoding);
        let mut map = Vec::new();
        for (k, v) in channel.metadata {
            put_str(&mut map, k);
            put_str(&mut map, v);
        }
        body.extend_from_slice(&(map.len() as u32).to_le_bytes());
        body.extend_from_slice(&map);
        record(&mut channel_record, op::CHANNEL, &body);
        out.extend_from_slice(&schema);
        out.extend_from_slice(&channel_record);
        file.write_all(&out)?;
        Ok(Self {
            file,
            at: out.len() as u64,
            schema,
            channel: channel_record,
            chunks: Vec::new(),
            sequence: 0,
            messages: 0,
            buf: Vec::new(),
            index: Vec::new(),
        })
    }

    /// Write one chunk of messages, each `(log time in ns, data)`, and its message index, in
    /// one write.
    ///
    /// # Errors
    /// The write fails (the caller cuts the file back to the last whole chunk).
    pub(crate) fn write_chunk<'a>(
        &mut self,
        messages: impl ExactSizeIterator<Item = (u64, &'a [u8])>,
    ) -> std::io::Result<()> {
        let n = messages.len();
        if n == 0 {
            return Ok(());
        }
        self.buf.clear();
        self.buf.resize(CHUNK_HEAD, 0);
        self.index.clear();
        self.index.push(op::MESSAGE_INDEX);
        self.index.extend_from_slice(&((2 + 4 + 16 * n) as u64).to_le_bytes());
        self.index.extend_from_slice(&ID.to_le_bytes());
        self.index.extend_from_slice(&((16 * n) as u32).to_le_bytes());
        let (mut start, mut end) = (u64::MAX, 0);
        for (time, data) in messages {
            let offset = (self.buf.len() - CHUNK_HEAD) as u64;
            self.index.extend_from_slice(&time.to_le_bytes());
            self.index.extend_from_slice(&offset.to_le_bytes());
            let mut head = [0u8; MESSAGE_HEAD];
            head[0] = op::MESSAGE;
            head[1..9].copy_from_slice(&((MESSAGE_HEAD - 9 + data.len()) as u64).to_le_bytes());
            head[9..11].copy_from_slice(&ID.to_le_bytes());
            head[11..15].copy_from_slice(&self.sequence.to_le_bytes());
            head[15..23].copy_from_slice(&time.to_le_bytes());
            head[23..31].copy_from_slice(&time.to_le_bytes());
            self.buf.extend_from_slice(&head);
            self.buf.extend_from_slice(data);
            self.sequence = self.sequence.wrapping_add(1);
            (start, end) = (start.min(time), end.max(time));
        }
        let records = (self.buf.len() - CHUNK_HEAD) as u64;
        let h = &mut self.buf[..CHUNK_HEAD];
        h[0] = op::CHUNK;
        h[1..9].copy_from_slice(&((CHUNK_HEAD - 9) as u64 + records).to_le_bytes());
        h[9..17].copy_from_slice(&start.to_le_bytes());
        h[17..25].copy_from_slice(&end.to_le_bytes());
        h[25..33].copy_from_slice(&records.to_le_bytes());
        // uncompressed CRC 0 (not computed) at 33..37, compression "" at 37..41.
        h[41..49].copy_from_slice(&records.to_le_bytes());
        let length = self.buf.len() as u64;
        self.buf.extend_from_slice(&self.index);
        self.file.write_all(&self.buf)?;
        self.chunks.push(ChunkEntry {
            start_ns: start,
            end_ns: end,
            offset: self.at,
            length,
            index_offset: self.at + length,
            index_length: self.index.len() as u64,
            records,
        });
        self.at += self.buf.len() as u64;
        self.messages += n as u64;
        Ok(())
    }

    /// End the file: data end, the summary (schema, channel, statistics, chunk indexes), its
    /// offsets, the footer with the summary's CRC, and the magic.
    ///
    /// # Errors
    /// The write fails.
    pub(crate) fn finish(&mut self) -> std::io::Result<()> {
        let mut out = Vec::new();
        record(&mut out, op::DATA_END, &0u32.to_le_bytes());
        let summary_start = self.at + out.len() as u64;
        // The summary, a group of records of one opcode after another, each group's place kept
        // for its summary offset.
        let mut summary = Vec::new();
        let mut groups: Vec<(u8, usize, usize)> = Vec::with_capacity(4);
        let mut group = |summary: &mut Vec<u8>, opcode: u8, records: &[u8]| {
            groups.push((opcode, summary.len(), records.len()));
            summary.extend_from_slice(records);
        };
        group(&mut summary, op::SCHEMA, &self.schema);
        group(&mut summary, op::CHANNEL, &self.channel);
        let (start, end) =
            (self.chunks.first().map_or(0, |c| c.start_ns), self.chunks.iter().map(|c| c.end_ns).max().unwrap_or(0));
        let mut stats = Vec::new();
        stats.extend_from_slice(&self.messages.to_le_bytes());
        stats.extend_from_slice(&1u16.to_le_bytes());
        stats.extend_from_slice(&1u32.to_le_bytes());
        stats.extend_from_slice(&0u32.to_le_bytes());
        stats.extend_from_slice(&0u32.to_le_bytes());
        stats.extend_from_slice(&(self.chunks.len() as u32).to_le_bytes());
        stats.extend_from_slice(&start.to_le_bytes());
        stats.extend_from_slice(&end.to_le_bytes());
        stats.extend_from_slice(&10u32.to_le_bytes());
        stats.extend_from_slice(&ID.to_le_bytes());
        stats.extend_from_slice(&self.messages.to_le_bytes());
        let mut records = Vec::new();
        record(&mut records, op::STATISTICS, &stats);
        group(&mut summary, op::STATISTICS, &records);
        records.clear();
        for c in &self.chunks {
            let mut b = Vec::with_capacity(80);
            b.extend_from_slice(&c.start_ns.to_le_bytes());
            b.extend_from_slice(&c.end_ns.to_le_bytes());
            b.extend_from_slice(&c.offset.to_le_bytes());
            b.extend_from_slice(&c.length.to_le_bytes());
            b.extend_from_slice(&10u32.to_le_bytes());
            b.extend_from_slice(&ID.to_le_bytes());
            b.extend_from_slice(&c.index_offset.to_le_bytes());
            b.extend_from_slice(&c.index_length.to_le_bytes());
            put_str(&mut b, "");
            b.extend_from_slice(&c.records.to_le_bytes());
            b.extend_from_slice(&c.records.to_le_bytes());
            record(&mut records, op::CHUNK_INDEX, &b);
        }
        if !records.is_empty() {
            group(&mut summary, op::CHUNK_INDEX, &records);
        }
        let summary_offset_start = summary_start + summary.len() as u64;
        for (opcode, from, len) in groups {
            let mut b = vec![opcode];
            b.extend_from_slice(&(summary_start + from as u64).to_le_bytes());
            b.extend_from_slice(&(len as u64).to_le_bytes());
            record(&mut summary, op::SUMMARY_OFFSET, &b);
        }
        summary.push(op::FOOTER);
        summary.extend_from_slice(&20u64.to_le_bytes());
        summary.extend_from_slice(&summary_start.to_le_bytes());
        summary.extend_from_slice(&summary_offset_start.to_le_bytes());
        // The CRC of the summary through the footer's summary_offset_start.
        let crc = crc32fast::hash(&summary);
        summary.extend_from_slice(&crc.to_le_bytes());
        summary.extend_from_slice(MAGIC);
        out.extend_from_slice(&summary);
        self.file.write_all(&out)?;
        self.at += out.len() as u64;
        self.file.flush()
    }
}
