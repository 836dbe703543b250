//! What a graded run leaves in the records: who ran which lesson (its title and its file's
//! hash), when and for how long, every attempt with each criterion's verdict, figure and
//! bound, each cue's reaction time and every flagged action, the grade, whether it is
//! official, and where its files are with their digests.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use tvc_core::Session;
use tvc_core::grading::Grader;

/// How the run was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Route {
    /// A trainee's own terminal or desktop console.
    Console,
    /// `tvc run` of a lesson, headless.
    Run,
    /// A session served by `tvc serve`.
    Served,
}

/// What the run counts as.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// A trainee's run, graded.
    Graded,
    /// The lesson's model answer played (`--answer`): recorded, never a grade.
    Demonstration,
}

/// Where the run stands in the records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Begun and not finished: the lesson has not ended (or the program died first).
    Unfinished,
    /// The lesson ended and was graded.
    Finished,
}

macro_rules! names {
    ($t:ty { $($v:ident => $n:literal),+ $(,)? }) => {
        impl $t {
            /// Its name in the store and on screen.
            #[must_use]
            pub fn name(self) -> &'static str {
                match self { $(Self::$v => $n),+ }
            }

            /// From its name in the store.
            #[must_use]
            pub fn from_name(name: &str) -> Option<Self> {
                match name { $($n => Some(Self::$v),)+ _ => None }
            }
        }
    };
}
names!(Route { Console => "console", Run => "run", Served => "served" });
names!(Kind { Graded => "graded", Demonstration => "demonstration" });
names!(Status { Unfinished => "unfinished", Finished => "finished" });

/// One criterion as it was judged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriterionRecord {
    /// What is asked, in words.
    pub goal: String,
    /// `PASS`, `FAIL`, `n/a`, `waiting`, `watching`.
    pub verdict: String,
    /// The figure in words, as the debrief shows it.
    pub measured: String,
    /// The figure as a number, when there is one.
    pub figure: Option<f64>,
    /// The bound it is judged against.
    pub tolerance: Option<f64>,
    /// Their unit (`s`, `deg`, `steps`), empty without a figure.
    pub unit: String,
}

/// One cue of a response criterion and how long the trainee took to answer it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CueRecord {
    /// The criterion's goal the cue belongs to.
    pub criterion: String,
    /// When the cue came, simulated s.
    pub at_s: f64,
    /// How long the answer took, s (`None`: not answered in time).
    pub reaction_s: Option<f64>,
}

/// A flagged action.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlagRecord {
    /// When it first happened, simulated s.
    pub t_s: f64,
    /// What, in words.
    pub what: String,
    /// How many times.
    pub count: u32,
    /// Whether it fails the lesson.
    pub fails: bool,
}

/// One attempt at the lesson: a rewind, restore or reset cuts one short; the last runs to
/// the end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AttemptRecord {
    /// 1 for the first.
    pub number: u32,
    /// Simulated time it started and ended at, s.
    pub from_s: f64,
    /// Simulated time it ended at, s.
    pub to_s: f64,
    /// What ended it (empty for the last).
    pub ended_by: String,
    /// Whether it passed (`None`: still open when the record was taken).
    pub passed: Option<bool>,
    /// Whether it is the attempt the lesson's rule grades.
    pub graded: bool,
    /// The largest position error in it, deg (where its chart history was kept).
    pub peak_error_deg: Option<f64>,
    /// Its criteria.
    pub criteria: Vec<CriterionRecord>,
    /// Its cues with their reaction times.
    pub cues: Vec<CueRecord>,
    /// Its flagged actions.
    pub flags: Vec<FlagRecord>,
}

/// A file the run wrote, with its SHA-256 when the record was taken.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileRecord {
    /// What it is: `saved`, `recording`, `events`, `debrief`, `signature`, a chart.
    pub role: String,
    /// Where.
    pub path: String,
    /// Its digest in hex (`None`: it did not exist when the record was taken).
    pub sha256: Option<String>,
}

/// An official run's record signed by the station's key: the Ed25519 signature of
/// [`RunRecord::digest`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RecordSignature {
    /// The station's public key, 64 hex digits.
    pub key: String,
    /// The signature, 128 hex digits.
    pub signature: String,
}

/// A graded run as the records keep it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Its id: the UTC start, the trainee and a random tail (`20261224T094100Z-ada-3f9c01d2`).
    pub id: String,
    /// Who ran it.
    pub trainee: String,
    /// The lesson's title.
    pub lesson: String,
    /// The SHA-256 of the lesson's file, hex.
    pub lesson_hash: String,
    /// How it was made.
    pub route: Route,
    /// Graded or a demonstration.
    pub kind: Kind,
    /// When it started, RFC 3339 UTC.
    pub started: String,
    /// Unfinished or finished.
    pub status: Status,
    /// Wall-clock length, s.
    pub wall_s: f64,
    /// Simulated length, s.
    pub sim_s: f64,
    /// The grade: passed, failed, or none yet.
    pub passed: Option<bool>,
    /// The attempt the lesson's rule grades (1 for the first).
    pub graded_attempt: u32,
    /// Signed by a station (a served run): an official grade; else practice.
    pub official: bool,
    /// Every attempt, first to last.
    pub attempts: Vec<AttemptRecord>,
    /// Its files.
    pub files: Vec<FileRecord>,
    /// The station's signature of the record, for an official run.
    pub signature: Option<RecordSignature>,
}

/// The name a run is recorded under when no trainee was named.
pub const UNNAMED: &str = "unnamed";

/// What a run's record is opened with, before anything is graded.
#[derive(Debug, Clone)]
pub struct RunHead {
    /// The record's id.
    pub id: String,
    /// How the run is made.
    pub route: Route,
    /// When it started, RFC 3339 UTC.
    pub started: String,
    /// The lesson's file, hashed into the record.
    pub lesson_hash: String,
}

impl RunHead {
    /// A head for a run of `lesson_file` starting now.
    #[must_use]
    pub fn new(route: Route, trainee: &str, lesson_file: Option<&Path>) -> Self {
        let now = time::OffsetDateTime::now_utc();
        let started = now
            .format(time::macros::format_description!("[year]-[month]-[day]T[hour]:[minute]:[second]Z"))
            .unwrap_or_default();
        let compact = now
            .format(time::macros::format_description!("[year][month][day]T[hour][minute][second]Z"))
            .unwrap_or_default();
        let lesson_hash = lesson_file.and_then(|p| sha256_file(p).ok()).unwrap_or_default();
        Self { id: new_id(&compact, trainee), route, started, lesson_hash }
    }
}

/// A fresh id: the start, the trainee, and 8 hex digits that no two runs share.
fn new_id(compact: &str, trainee: &str) -> String {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let mut h = Sha256::new();
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default().as_nanos();
    h.update(nanos.to_le_bytes());
    h.update(std::process::id().to_le_bytes());
    h.update(COUNTER.fetch_add(1, Ordering::Relaxed).to_le_bytes());
    h.update(trainee.as_bytes());
    let tail = hex(&h.finalize()[..4]);
    let who: String = trainee.chars().map(|c| if c.is_alphanumeric() || "-_.".contains(c) { c } else { '-' }).collect();
    format!("{compact}-{who}-{tail}")
}

/// Bytes in lower-case hex.
#[must_use]
pub fn hex(bytes: &[u8]) -> String {
    use std::fmt::Write as _;
    bytes.iter().fold(String::with_capacity(2 * bytes.len()), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

/// The SHA-256 of a file, hex.
///
/// # Errors
/// The file cannot be read.
pub fn sha256_file(path: &Path) -> std::io::Result<String> {
    let mut f = std::fs::File::open(path)?;
    let mut h = Sha256::new();
    std::io::copy(&mut f, &mut h)?;
    Ok(hex(&h.finalize()))
}

impl RunRecord {
    /// The record of `session` as it stands: its attempts and grade so far, `files` (with
    /// the recording, its event log and the debrief the session knows of) digested now.
    /// `None` when the session is not a lesson.
    #[must_use]
    pub fn of(
        session: &Session,
        head: &RunHead,
        wall_s: f64,
        status: Status,
        files: &[(&str, PathBuf)],
    ) -> Option<Self> {
        let lesson = session.lesson()?;
        let graded_rule_last =
            session.grader().is_some_and(|g| g.rules().graded == tvc_core::grading::GradedAttempt::Last);
        let cut = session.attempts();
        let n = u32::try_from(cut.len()).unwrap_or(u32::MAX).saturating_add(1);
        let graded_attempt = if graded_rule_last || cut.is_empty() { n } else { 1 };
        let mut attempts: Vec<AttemptRecord> = cut
            .iter()
            .map(|a| {
                let mut r = attempt(a.grader.as_ref(), a.number, a.from, a.to, a.number == graded_attempt);
                r.ended_by.clone_from(&a.ended_by);
                r.passed = Some(a.passed);
                r.peak_error_deg = a.history.as_ref().and_then(|h| h.peak_position_error());
                r
            })
            .collect();
        let from = cut.last().map_or(0.0, |a| a.resumed_from);
        let mut last = attempt(session.grader(), n, from, session.engine().time(), n == graded_attempt);
        last.peak_error_deg = session.history().peak_position_error();
        attempts.push(last);
        let mut named: Vec<(String, PathBuf)> = files.iter().map(|(r, p)| ((*r).to_string(), p.clone())).collect();
        if let Some(r) = session
            .engine()
            .recording()
            .map(|r| r.path().to_path_buf())
            .or_else(|| session.last_recording().map(Path::to_path_buf))
        {
            let events = tvc_core::log::events_path(&r);
            named.push(("recording".into(), r));
            if events.exists() {
                named.push(("events".into(), events));
            }
        }
        if let Some(d) = session.debrief().filter(|_| status == Status::Finished) {
            if let Some(stem) = d.to_str().and_then(|s| s.strip_suffix("-debrief.md")) {
                for chart in ["angles", "hydraulics"] {
                    named.push((format!("{chart} chart"), PathBuf::from(format!("{stem}-{chart}.png"))));
                }
            }
            named.push(("debrief".into(), d.to_path_buf()));
        }
        let files = named
            .into_iter()
            .map(|(role, p)| FileRecord { role, sha256: sha256_file(&p).ok(), path: p.display().to_string() })
            .collect();
        Some(Self {
            id: head.id.clone(),
            trainee: session.trainee().unwrap_or(UNNAMED).to_string(),
            lesson: lesson.title.clone(),
            lesson_hash: head.lesson_hash.clone(),
            route: head.route,
            kind: if session.is_demonstration() { Kind::Demonstration } else { Kind::Graded },
            started: head.started.clone(),
            status,
            wall_s,
            sim_s: session.engine().time(),
            passed: if status == Status::Finished { session.graded_attempt().map(|(p, _)| p) } else { None },
            graded_attempt,
            official: false,
            attempts,
            files,
            signature: None,
        })
    }

    /// The SHA-256 of the record as it would be written, its signature left out: what the
    /// station signs, and what `tvc records verify` recomputes from the store.
    #[must_use]
    pub fn digest(&self) -> [u8; 32] {
        let mut unsigned = self.clone();
        unsigned.signature = None;
        let bytes = serde_json::to_vec(&unsigned).unwrap_or_default();
        Sha256::digest(&bytes).into()
    }

    /// The graded attempt.
    #[must_use]
    pub fn graded(&self) -> Option<&AttemptRecord> {
        self.attempts.iter().find(|a| a.graded).or(self.attempts.last())
    }

    /// The grade in a word: PASSED, FAILED, unfinished, or a demonstration's.
    #[must_use]
    pub fn grade_word(&self) -> &'static str {
        match (self.kind, self.status, self.passed) {
            (Kind::Demonstration, ..) => "demonstration",
            (_, Status::Unfinished, _) => "unfinished",
            (_, _, Some(true)) => "PASSED",
            (_, _, Some(false)) => "FAILED",
            (_, _, None) => "not graded",
        }
    }
}

/// One attempt's criteria, cues and flags from its grader.
fn attempt(grader: Option<&Grader>, number: u32, from_s: f64, to_s: f64, graded: bool) -> AttemptRecord {
    let mut r = AttemptRecord {
        number,
        from_s,
        to_s,
        ended_by: String::new(),
        passed: grader.and_then(Grader::passed),
        graded,
        peak_error_deg: None,
        criteria: Vec::new(),
        cues: Vec::new(),
        flags: Vec::new(),
    };
    let Some(g) = grader else { return r };
    for c in g.criteria() {
        let goal = c.goal.to_string();
        let figure = c.figure();
        r.cues.extend(c.cues().iter().map(|&(at_s, reaction_s)| CueRecord {
            criterion: goal.clone(),
            at_s,
            reaction_s,
        }));
        r.criteria.push(CriterionRecord {
            goal,
            verdict: c.verdict.name().to_string(),
            measured: c.measured.clone(),
            figure: figure.map(|f| f.value),
            tolerance: figure.map(|f| f.tolerance),
            unit: figure.map_or("", |f| f.unit).to_string(),
        });
    }
    r.flags = g
        .flags()
        .iter()
        .map(|f| FlagRecord { t_s: f.t, what: f.what.clone(), count: f.count, fails: f.fails })
        .collect();
    r
}
