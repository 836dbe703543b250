//! Record and replay: re-run a saved session headless and compare it, row by row and column
//! by column, with a recording made while it ran. The engine is bit-for-bit repeatable, so
//! the comparison is exact: a recorded value and a replayed one are equal or the runs differ.

use std::path::Path;

use crate::operation::scenario::Scenario;
use crate::sim::telemetry::COLUMNS;

/// How a replay compared with a recording.
#[derive(Debug, Clone, PartialEq)]
pub enum Comparison {
    /// Every recorded row was replayed exactly.
    Identical {
        /// Rows compared.
        rows: u64,
    },
    /// The first value that differs.
    Differs {
        /// Data row in the recording (1 is the first row after the header).
        row: u64,
        /// Line in the file.
        line: u64,
        /// Column name.
        column: &'static str,
        /// Recorded value.
        recorded: f64,
        /// Replayed value.
        replayed: f64,
        /// Time of the row, s.
        t: f64,
    },
    /// Every recorded row was replayed exactly, but the recording was never finished: its
    /// events log has no completion mark (a write failed, or the program died).
    Unfinished {
        /// Rows compared.
        rows: u64,
        /// The last recorded row's time, s.
        until: f64,
    },
    /// The recording goes on past the replay, or starts at a time the replay never logs.
    Unmatched {
        /// Data row.
        row: u64,
        /// What did not match.
        why: String,
    },
}

impl std::fmt::Display for Comparison {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Comparison::Identical { rows } => write!(f, "identical: {rows} rows, every column bit for bit"),
            Comparison::Differs { row, line, column, recorded, replayed, t } => write!(
                f,
                "differ at row {row} (line {line}, t = {t} s), column {column}: recorded {recorded}, replayed {replayed}"
            ),
            Comparison::Unfinished { rows, until } => write!(
                f,
                "unfinished: the recording's {rows} rows replay bit for bit, but it ends at t = {} s and was never \
                 closed (its events log has no completion mark: a write failed or the program died)",
                crate::diag::Num(*until)
            ),
            Comparison::Unmatched { row, why } => write!(f, "differ at row {row}: {why}"),
        }
    }
}

/// The rows of a telemetry recording, in [`COLUMNS`] order (for the workbench's metrics,
/// overlays and comparisons).
///
/// # Errors
/// The file cannot be read or is not a regular file, its header is not the telemetry
/// columns, a row is short, or a value is not a number; each names the file, the line and
/// the field.
pub fn read_recording(csv: &Path) -> Result<Vec<[f64; 33]>, String> {
    let mut reader = open_recording(csv)?;
    let mut rows = Vec::new();
    for (k, record) in reader.records().enumerate() {
        rows.push(parse_row(csv, (k + 2) as u64, record)?);
    }
    Ok(rows)
}

/// A recording of either kind, told by its first bytes: MCAP (`tvc run --record R.mcap`,
/// read up to its last whole chunk) or the CSV of telemetry.md.
///
/// # Errors
/// As [`read_recording`] or [`crate::telemetry::read_mcap`].
pub fn read_rows(path: &Path) -> Result<Vec<[f64; 33]>, String> {
    let mut magic = [0u8; 8];
    let is_mcap = std::fs::File::open(path)
        .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut magic))
        .is_ok_and(|()| magic == *crate::sim::mcap_file::MAGIC);
    if is_mcap { crate::sim::telemetry::read_mcap(path).map(|(rows, _)| rows) } else { read_recording(path) }
}

/// A recording opened for reading, its header checked: a regular file (a device or a pipe
/// would be read forever), lines bounded, the telemetry columns.
fn open_recording(csv: &Path) -> Result<csv::Reader<LineBounded<std::fs::File>>, String> {
    match std::fs::metadata(csv) {
        Ok(m) if m.is_file() => {}
        Ok(_) => return Err(format!("{}: not a regular file: a recording is a CSV file", csv.display())),
        Err(e) => return Err(format!("{}: {e}", csv.display())),
    }
    let file = std::fs::File::open(csv).map_err(|e| format!("{}: {e}", csv.display()))?;
    let mut reader = csv::ReaderBuilder::new().has_headers(true).from_reader(LineBounded::new(file, MAX_LINE_BYTES));
    let header = reader.headers().map_err(|e| format!("{}:1: {e}", csv.display()))?.clone();
    if header.iter().collect::<Vec<_>>() != COLUMNS {
        return Err(format!("{}:1: the header is not the telemetry columns of telemetry.md", csv.display()));
    }
    Ok(reader)
}

/// One record of a recording as its values, a bad field named with its line.
fn parse_row(csv: &Path, line: u64, record: Result<csv::StringRecord, csv::Error>) -> Result<[f64; 33], String> {
    let record = record.map_err(|e| format!("{}:{line}: {e}", csv.display()))?;
    let mut row = [0.0; 33];
    for (c, field) in record.iter().enumerate().take(33) {
        row[c] = field
            .parse()
            .map_err(|_| format!("{}:{line}: field `{}`: `{field}` is not a number", csv.display(), COLUMNS[c]))?;
    }
    Ok(row)
}

/// Replay `session` and compare it with the recording `csv`.
///
/// # Errors
/// The recording cannot be read, its header is not the telemetry columns, a value is not a
/// number, or the replay halted; each names the file and line.
pub fn compare(session: &Scenario, csv: &Path) -> Result<Comparison, String> {
    let mut reader = open_recording(csv)?;
    // A recording never closed whole (a failure, a crash) is compared as far as the session
    // saved with it goes, and said to be unfinished.
    let unfinished = crate::operation::log::recording_complete(csv) == Some(false);
    let mut engine = session.engine();
    let end = session.duration;
    let mut seen = 0u64;
    let mut pending: std::collections::VecDeque<[f64; 33]> = std::collections::VecDeque::new();
    let mut row = 0u64;
    let mut matched_start = false;
    let mut finished = false;
    let mut last_t = f64::NEG_INFINITY;
    for record in reader.records() {
        row += 1;
        let line = row + 1;
        let recorded = parse_row(csv, line, record)?;
        if recorded[0] < last_t {
            return Ok(Comparison::Unmatched {
                row,
                why: format!(
                    "the recording's time goes back from {} s to {} s (line {line}): it went on after a rewind or a \
                     restore, and a replay re-runs one run from its start",
                    crate::diag::Num(last_t),
                    crate::diag::Num(recorded[0])
                ),
            });
        }
        let prev_t = last_t;
        last_t = recorded[0];
        // Step the replay until it has logged a sample at or past this row's time.
        loop {
            if let Some(front) = pending.front() {
                if !matched_start && front[0] < recorded[0] {
                    pending.pop_front();
                    continue;
                }
                break;
            }
            // Every sample the replay logs is out (its end reached and the final one logged):
            // a row more is past its end.
            if finished {
                // A recording never closed outlives the saved session a station last
                // checkpointed (a second before it was killed): that is its end, not a
                // difference.
                if unfinished {
                    return Ok(Comparison::Unfinished { rows: row - 1, until: prev_t });
                }
                return Ok(Comparison::Unmatched {
                    row,
                    why: format!("the recording goes on past the replay's end at {} s", crate::diag::Num(end)),
                });
            }
            let until = (engine.time() + 0.1).min(end);
            engine.run_until(until).map_err(|h| format!("the replay halted: {h}"))?;
            if engine.time() >= end - 0.5 * engine.dt() {
                engine.log_final_sample();
                finished = true;
            }
            let ring = engine.telemetry();
            pending.extend(ring.since(seen).map(crate::sim::telemetry::Sample::values));
            seen = ring.total();
        }
        let replayed = pending.pop_front().unwrap_or_else(|| unreachable!("filled above"));
        // The replay's last row is its end's state logged at the end; the unfinished
        // recording's row of that time was logged by the step after, with that step's
        // commands and currents: the saved session ends before it.
        if unfinished && finished && pending.is_empty() && row > 1 {
            return Ok(Comparison::Unfinished { rows: row - 1, until: prev_t });
        }
        if !matched_start && replayed[0].to_bits() != recorded[0].to_bits() {
            return Ok(Comparison::Unmatched {
                row,
                why: format!("the recording starts at t = {} s, a time the replay never logs", recorded[0]),
            });
        }
        matched_start = true;
        if let Some(k) = (0..33).find(|&k| recorded[k].to_bits() != replayed[k].to_bits()) {
            return Ok(Comparison::Differs {
                row,
                line,
                column: COLUMNS[k],
                recorded: recorded[k],
                replayed: replayed[k],
                t: recorded[0],
            });
        }
    }
    if row == 0 {
        return Err(format!("{}: a header and no rows: nothing was recorded to compare", csv.display()));
    }
    if crate::operation::log::recording_complete(csv) == Some(false) {
        return Ok(Comparison::Unfinished { rows: row, until: last_t });
    }
    Ok(Comparison::Identical { rows: row })
}

/// The longest line a recording's reader takes, bytes: a row of 33 shortest round-trip
/// numbers is under 1 kB. A file without newlines is refused at this, not read whole.
pub const MAX_LINE_BYTES: usize = 64 * 1024;

/// A reader that fails once a line runs past `limit` bytes (the csv reader would otherwise
/// gather a newline-free file into one record, a gigabyte in memory).
struct LineBounded<R> {
    inner: R,
    limit: usize,
    run: usize,
}

impl<R> LineBounded<R> {
    fn new(inner: R, limit: usize) -> Self {
        Self { inner, limit, run: 0 }
    }
}

impl<R: std::io::Read> std::io::Read for LineBounded<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        for &b in &buf[..n] {
            self.run = if b == b'\n' { 0 } else { self.run + 1 };
            if self.run > self.limit {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!("a line longer than {} kB: not a recording", self.limit / 1024),
                ));
            }
        }
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::operation::session::Session;
    use crate::{ControllerKind, EngineConfig, Params};

    /// A wall clock that stands still: the recording goes out in batches and at `stop`.
    struct Still;

    impl crate::sim::clock::WallClock for Still {
        fn now(&self) -> f64 {
            0.0
        }
    }

    #[test]
    fn a_replay_is_identical_and_an_injected_difference_is_found() {
        let dir = std::env::temp_dir().join(format!("tvc-replay-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let (csv, saved) = (dir.join("run.csv"), dir.join("session.toml"));
        let p = Params::embedded("flight").expect("flight");
        let mut s = Session::new(EngineConfig::new(p).controller(ControllerKind::Flcu));
        s.set_wall_clock(std::sync::Arc::new(Still));
        s.engine_mut().run_until(0.05).expect("run");
        s.run_line("step pitch 1").expect("step");
        s.engine_mut().run_until(0.2).expect("run");
        s.run_line(&format!("record {}", csv.display())).expect("record");
        s.run_line("pump b fail").expect("fault");
        s.engine_mut().run_until(0.45).expect("run");
        s.run_line("stop").expect("stop");
        s.engine_mut().run_until(0.5).expect("run");
        s.run_line(&format!("save {}", saved.display())).expect("save");
        let scenario = Scenario::load(&saved).expect("saved session loads");
        let same = compare(&scenario, &csv).expect("compare");
        assert!(matches!(same, Comparison::Identical { rows } if rows > 200), "{same}");

        // Change one value in the middle of the recording.
        let text = std::fs::read_to_string(&csv).expect("csv");
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let mut fields: Vec<String> = lines[100].split(',').map(str::to_string).collect();
        fields[4] = format!("{}", fields[4].parse::<f64>().expect("yaw") + 1e-9);
        lines[100] = fields.join(",");
        std::fs::write(&csv, lines.join("\n") + "\n").expect("write");
        let differs = compare(&scenario, &csv).expect("compare");
        match differs {
            Comparison::Differs { row, line, column, .. } => assert_eq!((row, line, column), (100, 101, "yaw_deg")),
            other => panic!("expected a difference, got {other}"),
        }
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn a_recording_past_the_end_going_back_or_empty_is_told_not_hung() {
        let dir = std::env::temp_dir().join(format!("tvc-replay-end-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let (csv, saved) = (dir.join("run.csv"), dir.join("session.toml"));
        let p = Params::embedded("flight").expect("flight");
        let mut s = Session::new(EngineConfig::new(p).controller(ControllerKind::Flcu));
        s.set_wall_clock(std::sync::Arc::new(Still));
        s.run_line(&format!("record {}", csv.display())).expect("record");
        s.run_line("step pitch 1").expect("step");
        s.engine_mut().run_until(0.3).expect("run");
        s.run_line(&format!("save {}", saved.display())).expect("save");
        s.run_line("stop").expect("stop");
        let scenario = Scenario::load(&saved).expect("saved session loads");
        // The recording of the whole replay, to its final sample (as `tvc run --csv` writes
        // one; Rust's shortest round-trip digits read back bit for bit).
        let mut e = scenario.engine();
        e.run_until(scenario.duration).expect("run");
        e.log_final_sample();
        let mut text = COLUMNS.join(",") + "\n";
        for sample in e.telemetry().since(0) {
            let row: Vec<String> = sample.values().iter().map(|v| format!("{v}")).collect();
            text.push_str(&(row.join(",") + "\n"));
        }
        std::fs::write(&csv, &text).expect("write");
        let same = compare(&scenario, &csv).expect("compare");
        assert!(matches!(same, Comparison::Identical { .. }), "{same}");
        let lines: Vec<&str> = text.lines().collect();
        let write = |rows: &[&str]| std::fs::write(&csv, rows.join("\n") + "\n").expect("write");

        // The last row twice: one more than the replay logs.
        let mut twice = lines.clone();
        twice.push(lines[lines.len() - 1]);
        write(&twice);
        let past = compare(&scenario, &csv).expect("compare");
        assert!(past.to_string().contains("goes on past the replay's end"), "{past}");
        assert!(matches!(past, Comparison::Unmatched { row, .. } if row as usize == lines.len()), "{past}");

        // Time going back (a recording continued after a rewind).
        let mut back = lines.clone();
        back.push(lines[50]);
        write(&back);
        let r = compare(&scenario, &csv).expect("compare");
        assert!(r.to_string().contains("time goes back"), "{r}");

        // A header alone is not "identical: 0 rows".
        write(&lines[..1]);
        let e = compare(&scenario, &csv).expect_err("nothing to compare");
        assert!(e.contains("no rows"), "{e}");

        // A file with no newline is refused at the line bound, not read whole.
        let mut long = lines[0].to_string();
        long.push('\n');
        long.push_str(&"1".repeat(1 << 20));
        std::fs::write(&csv, long).expect("write");
        let e = compare(&scenario, &csv).expect_err("refused");
        assert!(e.contains("longer than 64 kB"), "{e}");
        let _ = std::fs::remove_dir_all(dir);
    }
}
