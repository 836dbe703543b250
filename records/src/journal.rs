//! A lesson run's record over its life, written off the caller's thread: begun (unfinished)
//! when the lesson opens, written again whenever an attempt ends, finished when the lesson
//! is graded. A program killed in between leaves the run in the store as unfinished, and the
//! store consistent: each write is one transaction.

use std::path::PathBuf;
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use tvc_core::Session;

use crate::record::{RecordSignature, Route, RunHead, RunRecord, Status};
use crate::store::{Store, StoreError};

/// What signs an official run's record: its digest in, the station's signature out.
pub type Signer<'a> = dyn Fn(&[u8; 32]) -> RecordSignature + 'a;

enum Job {
    Save(Box<RunRecord>),
    Flush(mpsc::Sender<()>),
}

/// The store's own thread: records sent to it are written in order, one transaction each,
/// so that no console frame, headless step or network task waits on a disk.
#[derive(Clone)]
pub struct Writer {
    tx: mpsc::Sender<Job>,
    failures: Arc<Mutex<Vec<String>>>,
    name: String,
}

impl std::fmt::Debug for Writer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Writer({})", self.name)
    }
}

impl Writer {
    /// Open the store at `target` (here, so that a bad one is said at once) and start its
    /// thread.
    ///
    /// # Errors
    /// The store cannot be opened.
    pub fn open(target: &str) -> Result<Self, StoreError> {
        let store = Store::open(target)?;
        Ok(Self::start(store))
    }

    /// Start the thread that writes into `store`.
    #[must_use]
    pub fn start(store: Store) -> Self {
        let (tx, rx) = mpsc::channel::<Job>();
        let failures = Arc::new(Mutex::new(Vec::new()));
        let name = store.name().to_string();
        let seen = Arc::clone(&failures);
        std::thread::Builder::new()
            .name("tvc-records".into())
            .spawn(move || {
                for job in rx {
                    match job {
                        Job::Save(r) => {
                            if let Err(e) = store.save(&r) {
                                seen.lock().unwrap_or_else(std::sync::PoisonError::into_inner).push(e.to_string());
                            }
                        }
                        Job::Flush(done) => {
                            let _ = done.send(());
                        }
                    }
                }
            })
            .map_or_else(
                |e| failures.lock().unwrap_or_else(std::sync::PoisonError::into_inner).push(e.to_string()),
                drop,
            );
        Self { tx, failures, name }
    }

    /// The store's name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Write `record` on the store's thread.
    pub fn send(&self, record: RunRecord) {
        if self.tx.send(Job::Save(Box::new(record))).is_err() {
            self.fail(format!("records {}: the writer is gone", self.name));
        }
    }

    fn fail(&self, what: String) {
        self.failures.lock().unwrap_or_else(std::sync::PoisonError::into_inner).push(what);
    }

    /// Wait until everything sent so far is written.
    pub fn flush(&self) {
        let (done, wait) = mpsc::channel();
        if self.tx.send(Job::Flush(done)).is_ok() {
            let _ = wait.recv();
        }
    }

    /// The writes that failed since the last call, in words.
    #[must_use]
    pub fn take_failures(&self) -> Vec<String> {
        std::mem::take(&mut *self.failures.lock().unwrap_or_else(std::sync::PoisonError::into_inner))
    }
}

/// One lesson run's record, kept up to date as the session goes.
#[derive(Debug)]
pub struct Journal {
    writer: Writer,
    head: RunHead,
    opened: Instant,
    /// What was last written: (attempts cut, graded), so that each change is written once.
    written: Option<(usize, bool)>,
    files: Vec<(String, PathBuf)>,
}

impl Journal {
    /// A journal for `session`'s lesson (`None` when it is not one), from its file.
    #[must_use]
    pub fn new(writer: Writer, route: Route, session: &Session, lesson_file: Option<&std::path::Path>) -> Option<Self> {
        session.lesson()?;
        let head = RunHead::new(route, session.trainee().unwrap_or(crate::record::UNNAMED), lesson_file);
        Some(Self { writer, head, opened: Instant::now(), written: None, files: Vec::new() })
    }

    /// The run's id in the store.
    #[must_use]
    pub fn id(&self) -> &str {
        &self.head.id
    }

    /// A file of the run's beyond those the session knows (the saved run, its signature).
    pub fn add_file(&mut self, role: &str, path: PathBuf) {
        self.files.retain(|(r, _)| r != role);
        self.files.push((role.to_string(), path));
    }

    /// Look at the session (each frame, or each slice of a headless run): the run begun
    /// once, written again when an attempt ends, finished when the lesson is graded and its
    /// debrief written.
    pub fn watch(&mut self, session: &Session) {
        // Graded: the grader has judged the lesson (what `lesson_outcome` waits for, without
        // formatting its line on every tick).
        let graded = session.grader().is_some_and(tvc_core::Grader::finished);
        let key = (session.attempts().len(), graded);
        if self.written == Some(key) {
            return;
        }
        self.written = Some(key);
        let status = if graded { Status::Finished } else { Status::Unfinished };
        if graded && self.head.route == Route::Console {
            self.save_beside_debrief(session);
        }
        self.write(session, status, None);
    }

    /// A console's graded run saved beside its debrief (`STEM-session.toml`, as the
    /// console's board sees it), so that the records can open it in review.
    fn save_beside_debrief(&mut self, session: &Session) {
        let stem = session.debrief().and_then(|d| d.to_str()?.strip_suffix("-debrief.md").map(str::to_string));
        let Some(stem) = stem else { return };
        let path = PathBuf::from(format!("{stem}-session.toml"));
        match session.write_saved(&path, session.sees_schedule()) {
            Ok(()) => self.add_file("saved", path),
            Err(e) => self.writer.fail(format!("{}: the run was not saved for review: {e}", path.display())),
        }
    }

    /// Finish the run now, whatever the lesson's state (the station's close, after the
    /// saved run and its signature are written), signed with `sign` when given.
    pub fn finish(&mut self, session: &Session, sign: Option<&Signer<'_>>) {
        self.written = Some((session.attempts().len(), true));
        let status = if session.grader().is_some_and(tvc_core::Grader::finished) {
            Status::Finished
        } else {
            Status::Unfinished
        };
        self.write(session, status, sign);
    }

    fn write(&self, session: &Session, status: Status, sign: Option<&Signer<'_>>) {
        let files: Vec<(&str, PathBuf)> = self.files.iter().map(|(r, p)| (r.as_str(), p.clone())).collect();
        let Some(mut record) = RunRecord::of(session, &self.head, self.opened.elapsed().as_secs_f64(), status, &files)
        else {
            return;
        };
        if let Some(sign) = sign {
            record.official = true;
            record.signature = Some(sign(&record.digest()));
        }
        self.writer.send(record);
    }

    /// The writer it sends to.
    #[must_use]
    pub fn writer(&self) -> &Writer {
        &self.writer
    }
}

/// A console's session keeps its journal up to date after every tick.
impl tvc_core::RunWatcher for Journal {
    fn watch(&mut self, session: &Session) {
        Journal::watch(self, session);
    }
}

/// What was sent is written before the journal goes (the console's way out).
impl Drop for Journal {
    fn drop(&mut self) {
        self.writer.flush();
        for f in self.writer.take_failures() {
            eprintln!("{f}");
        }
    }
}
