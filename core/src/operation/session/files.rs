//! A session's files as it runs: the events log beside a recording, appended and flushed
//! line by line, closed with a completion mark only when the recording was whole; the saved
//! session kept up to date on disk (a station's checkpoint); and every write that failed,
//! for the face to report at the moment. A process killed outright loses at most the last
//! moments, and what it left says it is unfinished.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::Session;
use crate::operation::log::{COMPLETE, events_path, tells_the_schedule};

/// How often the saved session is written again while it changes, s of wall time.
pub const CHECKPOINT_EVERY: f64 = 1.0;

/// The events log of the recording under way, appended as lines are logged.
pub(super) struct EventsFile {
    path: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
    /// Lines of the session's whole log written so far (dropped ones counted).
    written: usize,
    /// Whether the schedule's lines go in (the console that records may see them).
    schedule: bool,
}

/// The saved session, written again every [`CHECKPOINT_EVERY`] while it changes.
pub(super) struct Checkpoint {
    path: PathBuf,
    schedule: bool,
    /// Wall time of the last write, and the log's length and simulated time then.
    at: f64,
    seen: (usize, f64),
    /// The last failure said, so that a full disk is told once, not every second.
    failing: Option<String>,
}

/// The files a session writes as it goes.
#[derive(Default)]
pub(super) struct Files {
    pub(super) events: Option<EventsFile>,
    pub(super) checkpoint: Option<Checkpoint>,
    /// Writes that failed, not yet taken by the face.
    failures: Vec<String>,
    /// The recording's failure has been told.
    told_record_error: bool,
}

impl Session {
    /// Write failures since the last call (a recording stopped by a full disk, the events
    /// log, the saved session's checkpoint, a debrief): the face reports each at once and
    /// ends with a failing status.
    pub fn take_file_failures(&mut self) -> Vec<String> {
        std::mem::take(&mut self.files.failures)
    }

    /// A write of the face's own failed (a debrief drawn outside the session, say): kept
    /// with the session's for [`Session::take_file_failures`], and on the message line.
    pub fn note_file_failure(&mut self, what: impl Into<String>) {
        let what = what.into();
        self.say(format!("ALARM {what}"));
        self.files.failures.push(what);
    }

    /// Keep the saved session at `path` up to date as the session runs (written whole to a
    /// temporary file and renamed over it, at most every [`CHECKPOINT_EVERY`] of wall time,
    /// when something changed), as a console that sees the schedule (`schedule`) or not
    /// would save it.
    pub fn set_checkpoint(&mut self, path: &Path, schedule: bool) {
        self.files.checkpoint = Some(Checkpoint {
            path: path.to_path_buf(),
            schedule,
            at: f64::NEG_INFINITY,
            seen: (usize::MAX, f64::NAN),
            failing: None,
        });
    }

    /// Write the saved session now, whole, by a rename (never half a file).
    ///
    /// # Errors
    /// It cannot be written.
    pub fn write_saved(&self, path: &Path, schedule: bool) -> std::io::Result<()> {
        let tmp = path.with_extension("toml.partial");
        std::fs::write(&tmp, self.saved_scenario(path, schedule))?;
        std::fs::rename(&tmp, path)
    }

    /// The checkpoint, if one is due at wall time `now`.
    pub(super) fn checkpoint_if_due(&mut self, now: f64) {
        let Some(c) = &self.files.checkpoint else { return };
        let seen = (self.engine.log_dropped() + self.engine.event_log().len(), self.engine.time());
        if now - c.at < CHECKPOINT_EVERY || seen == c.seen {
            return;
        }
        let (path, schedule) = (c.path.clone(), c.schedule);
        let result = self.write_saved(&path, schedule);
        let c = self.files.checkpoint.as_mut().expect("checked above");
        c.at = now;
        match result {
            Ok(()) => {
                c.seen = seen;
                c.failing = None;
            }
            Err(e) => {
                let what = format!("saved session {} not written: {e}", path.display());
                if c.failing.as_ref() != Some(&what) {
                    c.failing = Some(what.clone());
                    self.note_file_failure(what);
                }
            }
        }
    }

    /// Open the events log beside a recording just started, with the lines so far.
    pub(super) fn open_events_log(&mut self, recording: &Path) {
        let path = events_path(recording);
        match std::fs::File::create(&path) {
            Ok(f) => {
                self.files.events = Some(EventsFile {
                    path,
                    out: std::io::BufWriter::new(f),
                    written: 0,
                    schedule: self.sees_schedule(),
                });
                self.append_events();
            }
            Err(e) => self.note_file_failure(format!("events log {} not written: {e}", path.display())),
        }
    }

    /// Append the lines logged since the last call, and flush them.
    pub(super) fn append_events(&mut self) {
        let Some(f) = &mut self.files.events else { return };
        let (log, dropped) = (self.engine.event_log(), self.engine.log_dropped());
        let mut result = Ok(());
        if f.written < dropped {
            result = writeln!(f.out, "({} lines not kept)", dropped - f.written);
            f.written = dropped;
        }
        for (t, text) in log.iter_from(f.written - dropped) {
            if result.is_err() {
                break;
            }
            if f.schedule || !tells_the_schedule(text) {
                result = writeln!(f.out, "{t:10.3}  {text}");
            }
        }
        f.written = dropped + log.len();
        if let Err(e) = result.and_then(|()| f.out.flush()) {
            let what = format!("events log {} stopped: {e}", f.path.display());
            self.files.events = None;
            self.note_file_failure(what);
        }
    }

    /// Close the events log: the lines still to come, then the completion mark if the
    /// recording was whole (`rows` of them). Returns its path.
    pub(super) fn close_events_log(&mut self, rows: Option<u64>) -> Option<PathBuf> {
        self.append_events();
        let mut f = self.files.events.take()?;
        let t = self.engine.time();
        let mark = match rows {
            Some(rows) => writeln!(f.out, "{t:10.3}  {COMPLETE}: {rows} rows"),
            None => Ok(()),
        };
        if let Err(e) = mark.and_then(|()| f.out.flush()) {
            self.note_file_failure(format!("events log {} not finished: {e}", f.path.display()));
        }
        Some(f.path)
    }

    /// The files' part of a tick or a command: a recording the engine stopped on a write
    /// failure told (its events log closed without the completion mark), the new log lines
    /// appended, the checkpoint written if due at wall time `now`.
    pub(super) fn keep_files(&mut self, now: Option<f64>) {
        match self.engine.record_error() {
            Some(e) if !self.files.told_record_error => {
                let what = format!("recording stopped: {e}");
                self.files.told_record_error = true;
                self.close_events_log(None);
                self.note_file_failure(what);
            }
            Some(_) => {}
            None => self.files.told_record_error = false,
        }
        self.append_events();
        if let Some(now) = now {
            self.checkpoint_if_due(now);
        }
    }
}
