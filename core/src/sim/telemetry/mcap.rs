//! The MCAP recording's channel and schema, and reading its rows back.

use std::fs::File;
use std::path::Path;

use super::COLUMNS;
use super::sample::Row;

/// The MCAP channel's topic.
pub const MCAP_TOPIC: &str = "/tvc/telemetry";
/// The MCAP schema's name (a ROS 1 message definition of the 33 columns).
pub const MCAP_SCHEMA: &str = "tvc/Telemetry";

/// The ROS 1 message definition of a row: one `float64` per column, in order.
#[must_use]
pub fn mcap_schema_text() -> String {
    COLUMNS.iter().map(|c| format!("float64 {c}\n")).collect()
}

/// A row's simulated time as MCAP's nanoseconds (negative times, which a run never logs,
/// at zero).
#[must_use]
pub fn mcap_time(t_s: f64) -> u64 {
    (t_s.max(0.0) * 1e9).round() as u64
}

/// The rows of an MCAP recording made by [`Recorder`](super::Recorder), and whether it ends without its
/// summary (the program died while recording: every chunk before is whole and read).
///
/// # Errors
/// The file cannot be read, is not MCAP, or holds no [`MCAP_TOPIC`] channel of rows; a
/// message that is not a row is named by its sequence number.
pub fn read_mcap(path: &Path) -> Result<(Vec<Row>, bool), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(format!("{}: not an MCAP file (it does not start with MCAP's magic bytes)", path.display()));
    }
    let options = enumset::EnumSet::only(mcap::read::Options::IgnoreEndMagic);
    let stream = mcap::MessageStream::new_with_options(&bytes, options)
        .map_err(|e| format!("{}: not an MCAP file: {e}", path.display()))?;
    let mut rows = Vec::new();
    let mut cut_short = false;
    for m in stream {
        let m = match m {
            Ok(m) => m,
            // The end of a file cut short: what came before stands.
            Err(_) if !rows.is_empty() => {
                cut_short = true;
                break;
            }
            Err(e) => return Err(format!("{}: {e}", path.display())),
        };
        if m.channel.topic != MCAP_TOPIC {
            continue;
        }
        rows.push(row_of(&m.data).ok_or_else(|| {
            format!(
                "{}: message {} on {MCAP_TOPIC} holds {} bytes, not a row's 264",
                path.display(),
                m.sequence,
                m.data.len()
            )
        })?);
    }
    // A finished file ends with the magic its start has; one cut short by a kill does not.
    cut_short |= !bytes.ends_with(mcap::MAGIC);
    if rows.is_empty() && !cut_short {
        return Err(format!("{}: no rows on {MCAP_TOPIC}", path.display()));
    }
    Ok((rows, cut_short))
}

/// The rows of an MCAP recording logged from `from_s` to `to_s` (simulated seconds, both
/// included), read through the summary's chunk indexes: only the chunks that overlap the
/// window are read from the disk, so the middle of a ten-minute recording is as near as its
/// start. A file without a summary (cut short, or written before chunks) is read whole.
///
/// # Errors
/// As [`read_mcap`]; a chunk the summary points at that is not one.
pub fn read_mcap_window(path: &Path, from_s: f64, to_s: f64) -> Result<Vec<Row>, String> {
    use std::io::{Read, Seek, SeekFrom};
    let name = path.display();
    let mut file = File::open(path).map_err(|e| format!("{name}: {e}"))?;
    let size = file.metadata().map_err(|e| format!("{name}: {e}"))?.len();
    let mut magic = [0u8; 8];
    if file.read_exact(&mut magic).is_err() || magic != mcap::MAGIC {
        return Err(format!("{name}: not an MCAP file (it does not start with MCAP's magic bytes)"));
    }
    let mut reader = mcap::sans_io::SummaryReader::new_with_options(
        mcap::sans_io::SummaryReaderOptions::default().with_file_size(size),
    );
    while let Some(event) = reader.next_event() {
        match event {
            Ok(mcap::sans_io::SummaryReadEvent::ReadRequest(n)) => {
                let read = file.read(reader.insert(n)).map_err(|e| format!("{name}: {e}"))?;
                reader.notify_read(read);
            }
            Ok(mcap::sans_io::SummaryReadEvent::SeekRequest(to)) => {
                let at = file.seek(to).map_err(|e| format!("{name}: {e}"))?;
                reader.notify_seeked(at);
            }
            // No footer or summary: a recording cut short.
            Err(_) => break,
        }
    }
    let in_window = |t: f64| (from_s..=to_s).contains(&t);
    let Some(summary) = reader.finish().filter(|s| !s.chunk_indexes.is_empty()) else {
        return Ok(read_mcap(path)?.0.into_iter().filter(|r| in_window(r[0])).collect());
    };
    let ours: Vec<u16> = summary.channels.values().filter(|c| c.topic == MCAP_TOPIC).map(|c| c.id).collect();
    let (from_ns, to_ns) = (mcap_time(from_s), mcap_time(to_s.max(0.0)));
    let mut rows = Vec::new();
    let mut buf = Vec::new();
    for index in summary.chunk_indexes.iter().filter(|i| i.message_end_time >= from_ns && i.message_start_time <= to_ns)
    {
        let bad = || format!("{name}: the chunk at byte {} is not one the summary describes", index.chunk_start_offset);
        let length = usize::try_from(index.chunk_length).map_err(|_| bad())?;
        buf.resize(length, 0);
        file.seek(SeekFrom::Start(index.chunk_start_offset)).map_err(|e| format!("{name}: {e}"))?;
        file.read_exact(&mut buf).map_err(|_| bad())?;
        let Ok(mcap::records::Record::Chunk { header, data }) =
            buf.get(9..).map_or(Err(()), |body| mcap::parse_record(mcap::records::op::CHUNK, body).map_err(|_| ()))
        else {
            return Err(bad());
        };
        for record in mcap::read::ChunkReader::new(header, &data).map_err(|e| format!("{name}: {e}"))? {
            let record = record.map_err(|e| format!("{name}: {e}"))?;
            let mcap::records::Record::Message { header, data } = record else { continue };
            if !ours.contains(&header.channel_id) {
                continue;
            }
            rows.push(row_of(&data).ok_or_else(|| {
                format!(
                    "{name}: message {} on {MCAP_TOPIC} holds {} bytes, not a row's 264",
                    header.sequence,
                    data.len()
                )
            })?);
        }
    }
    rows.retain(|r| in_window(r[0]));
    Ok(rows)
}

/// A row from its message: 33 little-endian f64.
fn row_of(data: &[u8]) -> Option<Row> {
    if data.len() != 33 * 8 {
        return None;
    }
    let mut r = [0.0; 33];
    for (v, b) in r.iter_mut().zip(data.chunks_exact(8)) {
        *v = f64::from_le_bytes(b.try_into().ok()?);
    }
    Some(r)
}
