//! The MCAP recording: opened by the `mcap` crate's own reader with its declared schema,
//! exported to CSV byte for byte as a CSV recording of the same run, on disk within the
//! hand-over time, and read whole up to the last batch when the program dies mid-run.

use std::path::{Path, PathBuf};

use tvc_core::telemetry::{self, COLUMNS, HAND_OVER_EVERY, MCAP_SCHEMA, MCAP_TOPIC};
use tvc_core::{Engine, Scenario};

struct Monotonic(std::time::Instant);

impl tvc_core::pacing::WallClock for Monotonic {
    fn now(&self) -> f64 {
        self.0.elapsed().as_secs_f64()
    }
}

fn clock() -> std::sync::Arc<Monotonic> {
    std::sync::Arc::new(Monotonic(std::time::Instant::now()))
}

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tvc-mcap-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    dir
}

fn scenario() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-torque-motors-lost.toml");
    Scenario::load(&path).expect("scenario")
}

fn record(s: &Scenario, path: &Path) -> Engine {
    let mut e = s.engine();
    e.start_recording(path, clock()).expect("record");
    e.run_until(s.duration).expect("runs");
    e.log_final_sample();
    e.hand_over_recording(e.time(), true);
    e
}

#[test]
fn the_mcap_crate_reads_the_recording_and_its_export_is_the_csv_byte_for_byte() {
    let dir = temp_dir("read");
    let s = scenario();
    let (mcap_path, csv_path) = (dir.join("run.mcap"), dir.join("run.csv"));
    let rows = record(&s, &mcap_path).recording().map(tvc_core::telemetry::Recorder::rows).expect("rows");
    drop(record(&s, &csv_path));
    // The engine and its recorder dropped: the file is finished, with its summary.
    let bytes = std::fs::read(&mcap_path).expect("mcap");
    let mut seen = 0u64;
    let csv = std::fs::read_to_string(&csv_path).expect("csv");
    let first: Vec<f64> = csv.lines().nth(1).expect("row").split(',').map(|v| v.parse().expect("number")).collect();
    for m in mcap::MessageStream::new(&bytes).expect("a whole MCAP file") {
        let m = m.expect("message");
        assert_eq!(m.channel.topic, MCAP_TOPIC);
        assert_eq!(m.channel.message_encoding, "ros1");
        let schema = m.channel.schema.as_ref().expect("a declared schema");
        assert_eq!((schema.name.as_str(), schema.encoding.as_str()), (MCAP_SCHEMA, "ros1msg"));
        let text = String::from_utf8(schema.data.to_vec()).expect("text");
        assert_eq!(text.lines().count(), COLUMNS.len());
        assert!(text.starts_with("float64 t_s\nfloat64 pitch_cmd_deg\n"), "{text}");
        if seen == 0 {
            let values: Vec<f64> =
                m.data.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().expect("8"))).collect();
            assert_eq!(values, first, "the first message is the first row");
            assert_eq!(m.log_time, telemetry::mcap_time(first[0]));
        }
        assert_eq!(u64::from(m.sequence), seen);
        seen += 1;
    }
    assert_eq!(seen, rows, "a message a row");
    let summary = mcap::Summary::read(&bytes).expect("summary").expect("the file has one");
    assert_eq!(summary.stats.expect("statistics").message_count, rows);
    // Exported, it is the CSV recording of the same run.
    let (read, cut_short) = telemetry::read_mcap(&mcap_path).expect("read");
    assert!(!cut_short);
    let mut out = Vec::new();
    telemetry::write_csv(&read, &mut out).expect("csv");
    assert!(out == csv.as_bytes(), "the export differs from the CSV recording");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_mcap_recording_is_on_disk_within_the_hand_over_time_and_whole_when_cut_short() {
    let dir = temp_dir("kill");
    let path = dir.join("live.mcap");
    let s = scenario();
    let mut e = s.engine();
    e.start_recording(&path, clock()).expect("record");
    e.run_until(1.0).expect("run");
    let made = e.recording().expect("recording").rows();
    // What the consoles do every frame: within the hand-over time every row made is in the
    // file, readable while the recorder is still open (as after a kill: no summary yet).
    let on_disk = || telemetry::read_mcap(&path).map_or(0, |(rows, _)| rows.len() as u64);
    let made_at = std::time::Instant::now();
    while on_disk() < made && made_at.elapsed() < 4 * HAND_OVER_EVERY {
        e.hand_over_recording(e.time(), false);
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    let took = made_at.elapsed();
    assert!(took <= HAND_OVER_EVERY, "the rows reached the file after {took:?}");
    let (rows, cut_short) = telemetry::read_mcap(&path).expect("read while recording");
    assert_eq!(rows.len() as u64, made);
    assert!(cut_short, "no summary until the recorder closes");
    // Every row read is whole and the run's own.
    let ring: Vec<[f64; 33]> = e.telemetry().iter().map(tvc_core::telemetry::Sample::values).collect();
    assert_eq!(rows, ring[ring.len() - rows.len()..]);
    // The program dies here: the recorder is never closed, and the file stays as it is.
    let recorder_left_open = e;
    std::mem::forget(recorder_left_open);
    let (after, cut_short) = telemetry::read_mcap(&path).expect("read after");
    assert!(cut_short && after == rows);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_file_that_is_not_mcap_is_refused_by_name() {
    let dir = temp_dir("bad");
    let path = dir.join("not.mcap");
    std::fs::write(&path, "t_s,pitch\n1,2\n").expect("write");
    let e = telemetry::read_mcap(&path).expect_err("refused");
    assert!(e.contains("not.mcap: not an MCAP file"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_recording_is_chunked_and_indexed_and_a_window_reads_only_its_chunks() {
    let dir = temp_dir("seek");
    let path = dir.join("run.mcap");
    let s = scenario();
    drop(record(&s, &path));
    let bytes = std::fs::read(&path).expect("mcap");
    let summary = mcap::Summary::read(&bytes).expect("summary").expect("the file has one");
    let (all, _) = telemetry::read_mcap(&path).expect("read");
    // A chunk a batch (at most BATCH rows), each indexed by time with its message index,
    // together every row in order.
    let chunks = &summary.chunk_indexes;
    assert!(chunks.len() >= all.len().div_ceil(telemetry::BATCH), "{} chunks of {} rows", chunks.len(), all.len());
    let mut at = 0;
    for c in chunks {
        assert_eq!(c.compression, "", "uncompressed");
        assert_eq!(c.message_start_time, telemetry::mcap_time(all[at][0]));
        let index = summary.read_message_indexes(&bytes, c).unwrap_or_else(|e| panic!("{e}: {c:?}"));
        let entries = index.values().next().expect("one channel");
        assert!((1..=telemetry::BATCH).contains(&entries.len()));
        at += entries.len();
        assert_eq!(c.message_end_time, telemetry::mcap_time(all[at - 1][0]));
    }
    assert_eq!(at, all.len());
    // The footer points at the summary and its offsets, and carries the summary's CRC (of the
    // summary through the footer's second field).
    let footer = mcap::read::footer(&bytes).expect("a footer");
    let (start, offsets) = (footer.summary_start as usize, footer.summary_offset_start as usize);
    assert!(start < offsets && offsets < bytes.len());
    assert_eq!(footer.summary_crc, crc32fast::hash(&bytes[start..bytes.len() - 12]));
    let groups: Vec<u8> = mcap::read::LinearReader::sans_magic(&bytes[offsets..bytes.len() - 8])
        .filter_map(|r| match r.expect("a record") {
            mcap::records::Record::SummaryOffset(o) => Some(o.group_opcode),
            _ => None,
        })
        .collect();
    assert_eq!(groups, [0x03, 0x04, 0x0B, 0x08], "schema, channel, statistics, chunk index groups");
    let stats = summary.stats.as_ref().expect("statistics");
    assert_eq!((stats.message_count, stats.chunk_count as usize), (all.len() as u64, chunks.len()));
    // A window in the middle: the rows of those times, read through the indexes.
    let (from, to) = (s.duration * 0.45, s.duration * 0.55);
    let window = telemetry::read_mcap_window(&path, from, to).expect("window");
    let expected: Vec<_> = all.iter().filter(|r| (from..=to).contains(&r[0])).copied().collect();
    assert!(!expected.is_empty());
    assert_eq!(window, expected);
    // Every row, and none before the start.
    assert_eq!(telemetry::read_mcap_window(&path, 0.0, s.duration).expect("all"), all);
    assert!(telemetry::read_mcap_window(&path, -2.0, -1.0).expect("none").is_empty());
    // A file cut short (no summary) is read whole for the same window.
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).expect("cut");
    let (whole, short) = telemetry::read_mcap(&cut).expect("cut read");
    assert!(short);
    let from_cut = telemetry::read_mcap_window(&cut, 0.0, s.duration).expect("cut window");
    assert_eq!(from_cut, whole);
    let _ = std::fs::remove_dir_all(&dir);
}
