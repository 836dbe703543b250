//! The recorder: rows handed to a writer thread that formats them and gives them to the
//! operating system, flushed as they go and on every way out.

use std::fs::File;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::thread::JoinHandle;
use std::time::Duration;

use crate::sim::clock::SharedClock;

use super::csv::RowFormatter;
use super::mcap::{MCAP_SCHEMA, MCAP_TOPIC, mcap_schema_text, mcap_time};
use super::sample::Row;
use super::{BATCH, COLUMNS, Sample};

/// Rows reach the operating system at most this long (wall time) after they are logged.
pub const HAND_OVER_EVERY: Duration = Duration::from_millis(50);
/// Rows go to the writer thread at least this often (wall time): the writer formats and
/// writes them as they come, well inside [`HAND_OVER_EVERY`].
pub const SEND_EVERY: Duration = Duration::from_millis(10);
/// Batches the writer may have queued before the engine waits for it (a writer slower than
/// the engine holds the engine back rather than memory growing without bound).
const QUEUE: usize = 64;
/// Rows between two looks at the wall clock (a row every 1 ms of simulated time comes every
/// few µs of wall time at full speed: the clock need not be read for each).
const CLOCK_EVERY: u64 = 16;

/// What the recorder sends its writer thread.
enum Message {
    /// Rows to format and write.
    Rows(Vec<Row>),
    /// Answer when everything before has been written.
    Sync(mpsc::SyncSender<()>),
}

/// A recording of telemetry: CSV, or MCAP for a path ending in `.mcap`.
///
/// Rows are formatted as csv's serializer formats them (`ryu`'s shortest round-trip form, a
/// comma between fields, `\n` after each row), byte for byte, by a writer thread: the
/// recorder collects the samples' values and sends them every [`SEND_EVERY`] (or [`BATCH`]
/// rows); [`Recorder::hand_over`] (a halt, a signal, the end) and drop wait until the writer
/// has written everything.
pub struct Recorder {
    path: PathBuf,
    batch: Vec<Row>,
    rows: u64,
    clock: SharedClock,
    last_sent: f64,
    writer: Option<(mpsc::SyncSender<Message>, JoinHandle<()>)>,
    /// The thread removing the file this recording replaced (see [`create_fresh`]).
    replaced: Option<JoinHandle<()>>,
    failed: Arc<AtomicBool>,
    failure: Arc<Mutex<Option<std::io::Error>>>,
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder").field("path", &self.path).field("rows", &self.rows).finish_non_exhaustive()
    }
}

/// A recording failed.
#[derive(Debug, thiserror::Error)]
#[error("recording {path}: {source}")]
pub struct RecordError {
    /// The file.
    pub path: PathBuf,
    /// Why.
    #[source]
    pub source: std::io::Error,
}

impl Recorder {
    /// Create (or replace) `path`, write the header, and start the writer thread. `clock`
    /// bounds how long a row waits before it goes to the writer ([`SEND_EVERY`]): the core
    /// reads no clock of its own.
    ///
    /// # Errors
    /// The file cannot be created or written, or the thread cannot be started.
    pub fn create(path: &Path, clock: SharedClock) -> Result<Self, RecordError> {
        let err = |source| RecordError { path: path.to_path_buf(), source };
        let (file, replaced) = create_fresh(path).map_err(err)?;
        let sink = if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("mcap")) {
            Sink::mcap(file).map_err(err)?
        } else {
            Sink::csv(file).map_err(err)?
        };
        let (failed, failure) = (Arc::new(AtomicBool::new(false)), Arc::new(Mutex::new(None)));
        let (tx, rx) = mpsc::sync_channel(QUEUE);
        let (f, e, p) = (Arc::clone(&failed), Arc::clone(&failure), path.to_path_buf());
        let thread = std::thread::Builder::new()
            .name("tvc-recorder".into())
            .spawn(move || write_rows(sink, &p, &rx, &f, &e))
            .map_err(err)?;
        Ok(Self {
            path: path.to_path_buf(),
            batch: Vec::with_capacity(BATCH),
            rows: 0,
            last_sent: clock.now(),
            clock,
            writer: Some((tx, thread)),
            replaced,
            failed,
            failure,
        })
    }

    /// Append one row; send the rows waiting to the writer when they are due.
    ///
    /// # Errors
    /// An earlier write failed (disk full, file gone): the file ends on the last whole row.
    pub fn write(&mut self, s: &Sample) -> Result<(), RecordError> {
        self.check()?;
        self.batch.push(s.values());
        self.rows += 1;
        if self.batch.len() >= BATCH || (self.rows % CLOCK_EVERY == 0 && self.since_sent() >= SEND_EVERY) {
            self.send();
        }
        Ok(())
    }

    /// Send the rows waiting if [`SEND_EVERY`] has passed since the last time: the consoles
    /// call it every frame, so a paused run's rows go out too.
    ///
    /// # Errors
    /// A write failed.
    pub fn hand_over_if_due(&mut self) -> Result<(), RecordError> {
        if !self.batch.is_empty() && self.since_sent() >= SEND_EVERY {
            self.send();
        }
        self.check()
    }

    /// Hand every row logged to the operating system, and return when it has them.
    ///
    /// # Errors
    /// A write failed; a row cut by a full disk is taken off, so the file ends on a
    /// complete row.
    pub fn hand_over(&mut self) -> Result<(), RecordError> {
        self.send();
        if let Some((tx, _)) = &self.writer {
            let (ack, done) = mpsc::sync_channel(1);
            if tx.send(Message::Sync(ack)).is_ok() {
                let _ = done.recv();
            }
        }
        self.check()
    }

    /// Wall time since the rows were last sent.
    fn since_sent(&self) -> Duration {
        Duration::from_secs_f64((self.clock.now() - self.last_sent).max(0.0))
    }

    /// The rows waiting, to the writer thread.
    fn send(&mut self) {
        self.last_sent = self.clock.now();
        if self.batch.is_empty() {
            return;
        }
        let rows = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH));
        if let Some((tx, _)) = &self.writer {
            let _ = tx.send(Message::Rows(rows));
        }
    }

    /// The writer's failure, if it failed.
    fn check(&self) -> Result<(), RecordError> {
        if !self.failed.load(Ordering::Acquire) {
            return Ok(());
        }
        let source = self
            .failure
            .lock()
            .map_or(None, |mut e| e.take())
            .unwrap_or_else(|| std::io::Error::other("an earlier write failed"));
        Err(RecordError { path: self.path.clone(), source })
    }

    /// The file being written.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Rows written so far (handed over or waiting).
    #[must_use]
    pub fn rows(&self) -> u64 {
        self.rows
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        self.send();
        if let Some((tx, thread)) = self.writer.take() {
            drop(tx);
            let _ = thread.join();
        }
        if let Some(thread) = self.replaced.take() {
            let _ = thread.join();
        }
    }
}

/// Where the writer thread puts the rows: a CSV file, or an MCAP file with a declared schema.
enum Sink {
    /// The telemetry.md layout.
    Csv { file: File, text: Box<RowFormatter>, out: Vec<u8> },
    /// MCAP (the format Foxglove and PlotJuggler open): one channel, [`MCAP_TOPIC`], whose
    /// messages are the row's 33 values as little-endian f64 in [`COLUMNS`] order, declared
    /// as the ROS 1 message [`MCAP_SCHEMA`] (`float64` fields, encoding `ros1`), logged at
    /// the row's simulated time. A batch is one chunk (uncompressed) with its message index,
    /// flushed to the operating system as it is written, so a file cut short by a kill holds
    /// every batch handed over, whole; the summary (the chunk indexes a viewer seeks on, the
    /// statistics) and footer are written when the recorder closes.
    Mcap { file: Box<crate::sim::mcap_file::McapFile>, out: Vec<u8> },
}

impl Sink {
    fn csv(mut file: File) -> std::io::Result<Self> {
        let mut header = COLUMNS.join(",");
        header.push('\n');
        file.write_all(header.as_bytes())?;
        Ok(Sink::Csv { file, text: Box::default(), out: Vec::with_capacity(BATCH * 400) })
    }

    fn mcap(file: File) -> std::io::Result<Self> {
        let schema = mcap_schema_text();
        let columns = COLUMNS.join(",");
        let declared = crate::sim::mcap_file::Declared {
            topic: MCAP_TOPIC,
            schema: (MCAP_SCHEMA, "ros1msg", schema.as_bytes()),
            message_encoding: "ros1",
            metadata: &[("columns", &columns)],
        };
        let library = concat!("tvc-core ", env!("CARGO_PKG_VERSION"));
        let file = crate::sim::mcap_file::McapFile::create(file, "tvc", library, &declared)?;
        Ok(Sink::Mcap { file: Box::new(file), out: Vec::with_capacity(BATCH * 33 * 8) })
    }

    /// Write a batch and hand it to the operating system.
    fn write(&mut self, rows: &[Row]) -> std::io::Result<()> {
        match self {
            Sink::Csv { file, text, out } => {
                out.clear();
                for r in rows {
                    text.row(r, out);
                }
                file.write_all(out)
            }
            Sink::Mcap { file, out } => {
                // The rows encoded once, little-endian, then framed as one chunk.
                out.clear();
                for r in rows {
                    for v in r {
                        out.extend_from_slice(&v.to_le_bytes());
                    }
                }
                file.write_chunk(rows.iter().zip(out.chunks_exact(33 * 8)).map(|(r, data)| (mcap_time(r[0]), data)))
            }
        }
    }

    /// Close the file: an MCAP file gets its summary and footer.
    fn finish(&mut self) -> std::io::Result<()> {
        match self {
            Sink::Csv { .. } => Ok(()),
            Sink::Mcap { file, .. } => file.finish(),
        }
    }

    /// Cut the file after its last whole row (CSV) or chunk (MCAP), after a failed write.
    fn cut(&self, path: &Path, good: u64) {
        match self {
            Sink::Csv { .. } => {
                let _ = truncate_to_last_row(path);
            }
            Sink::Mcap { .. } => {
                if let Ok(f) = std::fs::OpenOptions::new().write(true).open(path) {
                    let _ = f.set_len(good);
                }
            }
        }
    }
}

/// The writer thread: write each batch, until the recorder hangs up; after a failed write,
/// cut the file after its last whole row and drop what comes. An MCAP file is finished with
/// its summary when the recorder closes.
fn write_rows(
    mut sink: Sink,
    path: &Path,
    rx: &mpsc::Receiver<Message>,
    failed: &AtomicBool,
    failure: &Mutex<Option<std::io::Error>>,
) {
    let fail = |e: std::io::Error| {
        if let Ok(mut slot) = failure.lock() {
            *slot = Some(e);
        }
        failed.store(true, Ordering::Release);
    };
    // The length of the file after the last batch written whole (MCAP's cut).
    let mut good = std::fs::metadata(path).map_or(0, |m| m.len());
    for message in rx {
        match message {
            Message::Rows(rows) if !failed.load(Ordering::Relaxed) => match sink.write(&rows) {
                Ok(()) => {
                    if matches!(sink, Sink::Mcap { .. }) {
                        good = std::fs::metadata(path).map_or(good, |m| m.len());
                    }
                }
                Err(e) => {
                    sink.cut(path, good);
                    fail(e);
                }
            },
            Message::Rows(_) => {}
            Message::Sync(ack) => {
                let _ = ack.send(());
            }
        }
    }
    if !failed.load(Ordering::Relaxed)
        && let Err(e) = sink.finish()
    {
        fail(e);
    }
}

/// Files at least this long are replaced by [`create_fresh`] rather than truncated.
const REPLACE_FROM: u64 = 1 << 20;

/// `path` created empty, and the thread removing the file it replaced, if any.
///
/// Truncating a large file makes the filesystem free its blocks there and then (ext4 with
/// `discard` trims them; 0.2 s for 350 MB on the CI machine), and ext4 then flushes the new
/// content on close (`auto_da_alloc`): overwriting a recording cost a run at full speed 30 to
/// 45 % against 3 to 10 % for a new file. So a large regular file with no other link is moved
/// aside to a hidden name in the same directory, a new file is created in its place, and the
/// old one is removed by a thread of its own. Anything else (a device such as `/dev/null`, a
/// symbolic link, a hard-linked or small file) is truncated as `File::create` does. A
/// process killed in the instant between the move and the removal's start leaves the hidden
/// old file behind; once the removal has begun the kernel finishes it.
fn create_fresh(path: &Path) -> std::io::Result<(File, Option<JoinHandle<()>>)> {
    let aside = std::fs::symlink_metadata(path)
        .ok()
        .filter(|m| m.file_type().is_file() && m.len() >= REPLACE_FROM && single_link(m))
        .and_then(|_| {
            let name = path.file_name()?.to_string_lossy();
            let aside = path.with_file_name(format!(".{name}.replaced-{}", std::process::id()));
            std::fs::rename(path, &aside).ok().map(|()| aside)
        });
    let file = File::create(path).inspect_err(|_| {
        if let Some(aside) = &aside {
            let _ = std::fs::rename(aside, path);
        }
    })?;
    let remover = aside.and_then(|aside| {
        let remove = aside.clone();
        std::thread::Builder::new()
            .name("tvc-replaced".into())
            .spawn(move || {
                let _ = std::fs::remove_file(remove);
            })
            .map_err(|_| std::fs::remove_file(aside))
            .ok()
    });
    Ok((file, remover))
}

#[cfg(unix)]
fn single_link(m: &std::fs::Metadata) -> bool {
    std::os::unix::fs::MetadataExt::nlink(m) == 1
}

#[cfg(not(unix))]
fn single_link(_: &std::fs::Metadata) -> bool {
    false
}

/// Cut a file after its last newline (a row half written when the disk filled up).
fn truncate_to_last_row(path: &Path) -> std::io::Result<()> {
    use std::io::{Read as _, Seek as _, SeekFrom};
    let mut f = std::fs::OpenOptions::new().read(true).write(true).open(path)?;
    let len = f.metadata()?.len();
    let tail = len.min(64 * 1024);
    f.seek(SeekFrom::Start(len - tail))?;
    let mut buf = Vec::with_capacity(tail as usize);
    f.take(tail).read_to_end(&mut buf)?;
    let keep = buf.iter().rposition(|b| *b == b'\n').map_or(len - tail, |i| len - tail + i as u64 + 1);
    if keep < len {
        std::fs::OpenOptions::new().write(true).open(path)?.set_len(keep)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    struct Monotonic(Instant);

    impl crate::sim::clock::WallClock for Monotonic {
        fn now(&self) -> f64 {
            self.0.elapsed().as_secs_f64()
        }
    }

    fn test_clock() -> SharedClock {
        Arc::new(Monotonic(Instant::now()))
    }

    /// One row formatted from scratch (a formatter with no memory of rows before).
    fn format_row(values: &Row, out: &mut Vec<u8>) {
        RowFormatter::default().row(values, out);
    }

    /// What the recorder wrote before it formatted rows itself: csv's serializer.
    fn csv_row(s: &Sample) -> Vec<u8> {
        let mut w = csv::WriterBuilder::new().has_headers(false).from_writer(Vec::new());
        w.serialize(s).expect("serialize");
        w.into_inner().expect("flush")
    }

    proptest::proptest! {
        #[test]
        fn rows_are_byte_identical_to_csvs_serializer(values in proptest::collection::vec(proptest::num::f64::ANY, 33)) {
            let v = &values;
            let s = Sample {
                t_s: v[0], pitch_cmd_deg: v[1], yaw_cmd_deg: v[2], pitch_deg: v[3], yaw_deg: v[4],
                tilt_cmd_deg: v[5], rock_cmd_deg: v[6], tilt_deg: v[7], rock_deg: v[8], tilt_rate_dps: v[9],
                rock_rate_dps: v[10], tilt_ic_ma: v[11], rock_ic_ma: v[12], tilt_xsv_in: v[13], rock_xsv_in: v[14],
                tilt_xp_in: v[15], rock_xp_in: v[16], tilt_p1_psi: v[17], tilt_p2_psi: v[18], rock_p1_psi: v[19],
                rock_p2_psi: v[20], tilt_dp_psi: v[21], rock_dp_psi: v[22], tilt_ps_psi: v[23], rock_ps_psi: v[24],
                tilt_qs_cis: v[25], rock_qs_cis: v[26], tilt_th_inlbf: v[27], rock_th_inlbf: v[28],
                tilt_meas_deg: v[29], rock_meas_deg: v[30], tilt_meas_dp_psi: v[31], rock_meas_dp_psi: v[32],
            };
            let mut ours = Vec::new();
            format_row(&s.values(), &mut ours);
            proptest::prop_assert_eq!(ours, csv_row(&s));
        }

        #[test]
        fn a_column_unchanged_from_the_row_before_is_written_the_same(
            first in proptest::collection::vec(proptest::num::f64::ANY, 33),
            second in proptest::collection::vec(proptest::num::f64::ANY, 33),
            keep in proptest::collection::vec(proptest::bool::ANY, 33),
        ) {
            // Rows sharing some values (the formatter's memory) and the same rows each
            // formatted from scratch.
            let rows = [first.clone(), (0..33).map(|i| if keep[i] { first[i] } else { second[i] }).collect(), first];
            let mut memory = RowFormatter::default();
            for r in rows {
                let r: Row = r.try_into().expect("33 values");
                let (mut ours, mut fresh) = (Vec::new(), Vec::new());
                memory.row(&r, &mut ours);
                format_row(&r, &mut fresh);
                proptest::prop_assert_eq!(ours, fresh);
            }
        }
    }

    #[test]
    fn rows_wait_at_most_the_hand_over_time_and_all_go_out_on_drop() {
        let path = std::env::temp_dir().join(format!("tvc-handover-{}.csv", std::process::id()));
        let header = COLUMNS.join(",").len() as u64 + 1;
        let mut r = Recorder::create(&path, test_clock()).expect("create");
        let on_disk = || std::fs::metadata(&path).expect("file").len();
        assert_eq!(on_disk(), header, "the header is written at once");
        // A console calls hand_over_if_due every frame: the row must be in the file within
        // the bound of its writing.
        r.write(&Sample { t_s: 0.001, ..Sample::default() }).expect("row");
        let written = Instant::now();
        while on_disk() == header && written.elapsed() < 4 * HAND_OVER_EVERY {
            r.hand_over_if_due().expect("no failure");
            std::thread::sleep(Duration::from_millis(1));
        }
        let took = written.elapsed();
        assert!(on_disk() > header && took <= HAND_OVER_EVERY, "the row reached the file after {took:?}");
        // hand_over returns when the operating system has every row.
        r.write(&Sample { t_s: 0.002, ..Sample::default() }).expect("row");
        r.hand_over().expect("hand over");
        assert_eq!(std::fs::read_to_string(&path).expect("read").lines().count(), 3);
        for k in 0..1000 {
            r.write(&Sample { t_s: f64::from(k), ..Sample::default() }).expect("row");
        }
        drop(r);
        let text = std::fs::read_to_string(&path).expect("read");
        assert_eq!(text.lines().count(), 1 + 2 + 1000, "every row is in the file after the drop");
        let _ = std::fs::remove_file(path);
    }

    #[test]
    fn a_large_recording_is_replaced_and_the_old_one_removed() {
        let dir = std::env::temp_dir().join(format!("tvc-replace-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("run.csv");
        std::fs::write(&path, vec![b'x'; REPLACE_FROM as usize]).expect("old recording");
        let mut r = Recorder::create(&path, test_clock()).expect("create");
        r.write(&Sample::default()).expect("row");
        drop(r);
        let text = std::fs::read_to_string(&path).expect("read");
        assert_eq!(text.lines().count(), 2, "the header and the row, nothing of the old file");
        let left: Vec<_> = std::fs::read_dir(&dir).expect("list").map(|e| e.expect("entry").file_name()).collect();
        assert_eq!(left, [std::ffi::OsString::from("run.csv")], "the old file is removed");
        // A file with another name (a hard link) is truncated in place: both names see it.
        #[cfg(unix)]
        {
            let other = dir.join("other.csv");
            std::fs::write(&path, vec![b'x'; REPLACE_FROM as usize]).expect("old recording");
            std::fs::hard_link(&path, &other).expect("link");
            drop(Recorder::create(&path, test_clock()).expect("create"));
            assert_eq!(std::fs::read(&other).expect("read"), std::fs::read(&path).expect("read"));
        }
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn a_half_written_row_is_cut_off() {
        let path = std::env::temp_dir().join(format!("tvc-cut-{}.csv", std::process::id()));
        std::fs::write(&path, "a,b\n1,2\n3,").expect("write");
        truncate_to_last_row(&path).expect("cut");
        assert_eq!(std::fs::read_to_string(&path).expect("read"), "a,b\n1,2\n");
        let _ = std::fs::remove_file(path);
    }
}
