//! Telemetry: one sample per logging interval, a bounded ring for charts and a CSV recorder.
//!
//! The sample's fields are the CSV columns of `telemetry.md`, in order, so the header is the
//! struct itself. The recorder flushes each row as it is written: a recording survives the
//! program dying with everything logged up to that moment.

use std::collections::VecDeque;
use std::fs::File;
use std::path::{Path, PathBuf};

use serde::Serialize;

/// One logged instant, in the operator's units.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
#[allow(missing_docs)] // each field is a telemetry.md column, named with its unit
pub struct Sample {
    pub t_s: f64,
    pub pitch_cmd_deg: f64,
    pub yaw_cmd_deg: f64,
    pub pitch_deg: f64,
    pub yaw_deg: f64,
    pub tilt_cmd_deg: f64,
    pub rock_cmd_deg: f64,
    pub tilt_deg: f64,
    pub rock_deg: f64,
    pub tilt_rate_dps: f64,
    pub rock_rate_dps: f64,
    pub tilt_ic_ma: f64,
    pub rock_ic_ma: f64,
    pub tilt_xsv_in: f64,
    pub rock_xsv_in: f64,
    pub tilt_xp_in: f64,
    pub rock_xp_in: f64,
    pub tilt_p1_psi: f64,
    pub tilt_p2_psi: f64,
    pub rock_p1_psi: f64,
    pub rock_p2_psi: f64,
    pub tilt_dp_psi: f64,
    pub rock_dp_psi: f64,
    pub tilt_ps_psi: f64,
    pub rock_ps_psi: f64,
    pub tilt_qs_cis: f64,
    pub rock_qs_cis: f64,
    pub tilt_th_inlbf: f64,
    pub rock_th_inlbf: f64,
    // Added after the telemetry.md columns: what the loop closure unit sees after voting.
    pub tilt_meas_deg: f64,
    pub rock_meas_deg: f64,
    pub tilt_meas_dp_psi: f64,
    pub rock_meas_dp_psi: f64,
}

/// The column names, in CSV order: telemetry.md's 29, then the voted measurements.
pub const COLUMNS: [&str; 33] = [
    "t_s",
    "pitch_cmd_deg",
    "yaw_cmd_deg",
    "pitch_deg",
    "yaw_deg",
    "tilt_cmd_deg",
    "rock_cmd_deg",
    "tilt_deg",
    "rock_deg",
    "tilt_rate_dps",
    "rock_rate_dps",
    "tilt_ic_ma",
    "rock_ic_ma",
    "tilt_xsv_in",
    "rock_xsv_in",
    "tilt_xp_in",
    "rock_xp_in",
    "tilt_p1_psi",
    "tilt_p2_psi",
    "rock_p1_psi",
    "rock_p2_psi",
    "tilt_dp_psi",
    "rock_dp_psi",
    "tilt_ps_psi",
    "rock_ps_psi",
    "tilt_qs_cis",
    "rock_qs_cis",
    "tilt_th_inlbf",
    "rock_th_inlbf",
    "tilt_meas_deg",
    "rock_meas_deg",
    "tilt_meas_dp_psi",
    "rock_meas_dp_psi",
];

impl Sample {
    /// The sample as its CSV columns, in [`COLUMNS`] order: charts and conditions address a
    /// column by its index.
    #[must_use]
    pub fn values(&self) -> [f64; 33] {
        [
            self.t_s,
            self.pitch_cmd_deg,
            self.yaw_cmd_deg,
            self.pitch_deg,
            self.yaw_deg,
            self.tilt_cmd_deg,
            self.rock_cmd_deg,
            self.tilt_deg,
            self.rock_deg,
            self.tilt_rate_dps,
            self.rock_rate_dps,
            self.tilt_ic_ma,
            self.rock_ic_ma,
            self.tilt_xsv_in,
            self.rock_xsv_in,
            self.tilt_xp_in,
            self.rock_xp_in,
            self.tilt_p1_psi,
            self.tilt_p2_psi,
            self.rock_p1_psi,
            self.rock_p2_psi,
            self.tilt_dp_psi,
            self.rock_dp_psi,
            self.tilt_ps_psi,
            self.rock_ps_psi,
            self.tilt_qs_cis,
            self.rock_qs_cis,
            self.tilt_th_inlbf,
            self.rock_th_inlbf,
            self.tilt_meas_deg,
            self.rock_meas_deg,
            self.tilt_meas_dp_psi,
            self.rock_meas_dp_psi,
        ]
    }
}

/// The index of a column by its `telemetry.md` name.
#[must_use]
pub fn column(name: &str) -> Option<usize> {
    COLUMNS.iter().position(|c| *c == name)
}

/// The newest samples, at most `capacity` of them; the oldest fall off.
#[derive(Debug, Clone)]
pub struct Ring {
    samples: VecDeque<Sample>,
    capacity: usize,
    total: u64,
}

impl Ring {
    /// An empty ring holding up to `capacity` samples.
    #[must_use]
    pub fn new(capacity: usize) -> Self {
        Self { samples: VecDeque::new(), capacity: capacity.max(1), total: 0 }
    }

    /// Add a sample, dropping the oldest when full.
    pub fn push(&mut self, s: Sample) {
        if self.samples.len() == self.capacity {
            self.samples.pop_front();
        }
        self.samples.push_back(s);
        self.total += 1;
    }

    /// Samples held, oldest first.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &Sample> + ExactSizeIterator {
        self.samples.iter()
    }

    /// Samples with `t0 ≤ t_s ≤ t1`, oldest first, found by bisection (the ring is ordered).
    pub fn between(&self, t0: f64, t1: f64) -> impl Iterator<Item = &Sample> {
        let a = self.samples.partition_point(|s| s.t_s < t0);
        let b = self.samples.partition_point(|s| s.t_s <= t1);
        self.samples.range(a..b.max(a))
    }

    /// The newest sample.
    #[must_use]
    pub fn latest(&self) -> Option<&Sample> {
        self.samples.back()
    }

    /// Samples held.
    #[must_use]
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Samples ever pushed (held or fallen off).
    #[must_use]
    pub fn total(&self) -> u64 {
        self.total
    }

    /// Capacity.
    #[must_use]
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Forget everything.
    pub fn clear(&mut self) {
        self.samples.clear();
        self.total = 0;
    }

    /// The samples pushed after the first `seen` ever pushed (those still held), oldest first:
    /// what a reader that last saw [`Ring::total`] = `seen` has not read yet.
    pub fn since(&self, seen: u64) -> impl Iterator<Item = &Sample> {
        let new = usize::try_from(self.total.saturating_sub(seen)).unwrap_or(usize::MAX).min(self.samples.len());
        self.samples.range(self.samples.len() - new..)
    }

    /// Drop the samples after `t` (a restored snapshot goes on from there).
    pub fn truncate_after(&mut self, t: f64) {
        let keep = self.samples.partition_point(|s| s.t_s <= t);
        let dropped = self.samples.len() - keep;
        self.samples.truncate(keep);
        self.total -= dropped as u64;
    }
}

/// A CSV recording of telemetry, flushed row by row.
#[derive(Debug)]
pub struct Recorder {
    writer: csv::Writer<File>,
    path: PathBuf,
    rows: u64,
}

/// A recording failed.
#[derive(Debug, thiserror::Error)]
#[error("recording {path}: {source}")]
pub struct RecordError {
    /// The file.
    pub path: PathBuf,
    /// Why.
    #[source]
    pub source: csv::Error,
}

impl Recorder {
    /// Create (truncate) `path` and write the header.
    ///
    /// # Errors
    /// The file cannot be created or written.
    pub fn create(path: &Path) -> Result<Self, RecordError> {
        let err = |source| RecordError { path: path.to_path_buf(), source };
        let file = File::create(path).map_err(|e| err(e.into()))?;
        let mut writer = csv::WriterBuilder::new().has_headers(false).from_writer(file);
        writer.write_record(COLUMNS).map_err(err)?;
        writer.flush().map_err(|e| err(e.into()))?;
        Ok(Self { writer, path: path.to_path_buf(), rows: 0 })
    }

    /// Append one row and flush it to the file.
    ///
    /// # Errors
    /// The write fails (disk full, file gone).
    pub fn write(&mut self, s: &Sample) -> Result<(), RecordError> {
        let result = self.writer.serialize(s).and_then(|()| self.writer.flush().map_err(csv::Error::from));
        if let Err(source) = result {
            // A row cut by a full disk is taken off, so the file ends on a complete row.
            let _ = truncate_to_last_row(&self.path);
            return Err(RecordError { path: self.path.clone(), source });
        }
        self.rows += 1;
        Ok(())
    }

    /// The file being written.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Rows written so far.
    #[must_use]
    pub fn rows(&self) -> u64 {
        self.rows
    }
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

    #[test]
    fn a_half_written_row_is_cut_off() {
        let path = std::env::temp_dir().join(format!("tvc-cut-{}.csv", std::process::id()));
        std::fs::write(&path, "a,b\n1,2\n3,").expect("write");
        truncate_to_last_row(&path).expect("cut");
        assert_eq!(std::fs::read_to_string(&path).expect("read"), "a,b\n1,2\n");
        let _ = std::fs::remove_file(path);
    }

    #[test]
    fn ring_drops_oldest() {
        let mut r = Ring::new(3);
        for i in 0..5 {
            r.push(Sample { t_s: f64::from(i), ..Sample::default() });
        }
        let ts: Vec<f64> = r.iter().map(|s| s.t_s).collect();
        assert_eq!(ts, [2.0, 3.0, 4.0]);
        assert_eq!(r.total(), 5);
    }

    #[test]
    fn header_is_the_telemetry_spec() {
        // The serialized field names must equal COLUMNS, which must equal telemetry.md.
        let mut w = csv::Writer::from_writer(vec![]);
        w.serialize(Sample::default()).expect("serialize");
        let text = String::from_utf8(w.into_inner().expect("inner")).expect("utf8");
        let header = text.lines().next().expect("header");
        assert_eq!(header, COLUMNS.join(","));
    }
}
