//! `tvc run --all DIR`: every scenario of a folder, headless, in parallel on the machine's
//! cores, as a table of grades and key figures. Runs are independent sessions, so they scale
//! with the cores; each is as repeatable as a single run.
//!
//! A lesson is run twice: with its model answer (the events marked `by = "operator"`), which
//! must pass, and without it, which must fail whenever the lesson asks the trainee to act.
//! That second run is what keeps the grading honest: a criterion that passes whatever the
//! trainee does would show up here.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use tvc_core::Scenario;
use tvc_core::Session;

/// A run's grade.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Grade {
    /// Not a lesson (or no criteria).
    Ungraded,
    /// Every criterion met (passed, or optional and never applicable) and nothing flagged
    /// that fails.
    Passed,
    /// A criterion failed, or a flag that fails was raised.
    Failed,
}

impl Grade {
    fn word(self) -> &'static str {
        match self {
            Grade::Ungraded => "—",
            Grade::Passed => "pass",
            Grade::Failed => "fail",
        }
    }
}

/// One run of a scenario.
#[derive(Debug, Clone)]
pub struct Run {
    /// Simulated time, s.
    pub simulated: f64,
    /// Grade.
    pub grade: Grade,
    /// The criteria that failed, in words.
    pub failed: Vec<String>,
    /// Every criterion as it was judged, in words (`[PASS] …: …`).
    pub criteria: Vec<String>,
    /// The flagged actions, in words.
    pub flags: Vec<String>,
    /// Largest |commanded − measured| tilt/rock angle, deg (closed loop; 0 in open loop).
    pub peak_error_deg: f64,
    /// Largest nozzle rate, deg/s.
    pub peak_rate_dps: f64,
    /// Lowest supply pressure, psi.
    pub min_supply_psi: f64,
    /// The debrief written, if one was asked for: its path, or why it was not written.
    pub debrief: Option<Result<PathBuf, String>>,
    /// `Err` when the engine halted.
    pub outcome: Result<(), String>,
}

/// One scenario's outcome.
#[derive(Debug, Clone)]
pub struct BatchRow {
    /// The file.
    pub file: PathBuf,
    /// The lesson's title, or the scenario's name (the file name when it did not load).
    pub name: String,
    /// The run as written (with the model answer).
    pub run: Option<Run>,
    /// The run without the operator's events, for a lesson that has a model answer.
    pub without_answer: Option<Run>,
    /// Whether the lesson asks the trainee to act (so the run without the answer must fail).
    pub asks_for_action: bool,
    /// The lesson's lint (`tvc lint`): a human-paced answer, the gaming strategies.
    pub lint: Option<tvc_core::lint::Report>,
    /// Wall time of both runs, s.
    pub wall: f64,
    /// `Err` when the file did not load.
    pub load: Result<(), String>,
}

impl BatchRow {
    /// Whether the outcome is what the scenario expects: it loads and runs without a halt; a
    /// lesson passes with its answer and, if it asks for an action, fails without it.
    #[must_use]
    pub fn as_expected(&self) -> bool {
        let Some(run) = &self.run else { return false };
        if self.load.is_err() || run.outcome.is_err() || run.grade == Grade::Failed {
            return false;
        }
        if self.lint.as_ref().is_some_and(|l| !l.ok()) {
            return false;
        }
        match &self.without_answer {
            Some(w) if self.asks_for_action => w.grade == Grade::Failed,
            Some(w) => w.grade != Grade::Failed && w.outcome.is_ok(),
            None => !self.asks_for_action || run.grade == Grade::Ungraded,
        }
    }
}

/// The scenario files of a folder, sorted by name.
///
/// # Errors
/// The folder cannot be read.
pub fn scenario_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    Ok(files)
}

/// Where `tvc run` of a lesson records it: the store's writer, the lesson's file, the trainee.
#[derive(Debug, Clone, Copy)]
pub struct RecordTo<'a> {
    /// The store's writer.
    pub writer: &'a tvc_records::Writer,
    /// The lesson's file (hashed into the record).
    pub file: &'a Path,
    /// Whose run it is.
    pub trainee: &'a str,
    /// The telemetry `tvc run --csv` recorded of it, if any.
    pub recording: Option<&'a Path>,
}

/// Run one scenario headless to its end; with a debrief in `debrief` (named after `stem`).
#[must_use]
pub fn run_scenario(scenario: &Scenario, debrief: Option<(&Path, &str)>) -> Run {
    run_scenario_recorded(scenario, debrief, None)
}

/// [`run_scenario`], a lesson's run kept in the training records when `record` says where.
#[must_use]
pub fn run_scenario_recorded(scenario: &Scenario, debrief: Option<(&Path, &str)>, record: Option<RecordTo<'_>>) -> Run {
    let mut session = Session::from_scenario(scenario);
    session.set_auto_debrief(false);
    if let Some(r) = record {
        session.set_trainee(r.trainee);
        if let Some(mut j) =
            tvc_records::Journal::new(r.writer.clone(), tvc_records::Route::Run, &session, Some(r.file))
        {
            // The file it ran is what a review replays.
            j.add_file("scenario", r.file.to_path_buf());
            if let Some(csv) = r.recording {
                j.add_file("recording", csv.to_path_buf());
            }
            session.set_run_watcher(Box::new(j));
        }
    }
    let outcome = session.run_headless(scenario.duration).map_err(|h| format!("halted: {h}"));
    let engine = session.engine();
    let closed_loop = engine.initial_controller() != tvc_core::ControllerKind::OpenLoop;
    let peak_error_deg =
        if closed_loop { tvc_faces::debrief::peak_error(session.history()).unwrap_or(0.0) } else { 0.0 };
    let (grade, failed, criteria, flags) = match session.grader() {
        None => (Grade::Ungraded, Vec::new(), Vec::new(), Vec::new()),
        Some(g) => {
            let failed: Vec<String> = g
                .criteria()
                .iter()
                .filter(|c| c.verdict == tvc_core::Verdict::Failed)
                .map(|c| format!("{}: {}", c.goal, c.measured))
                .chain(g.flags().iter().filter(|f| f.fails).map(|f| format!("flagged: {}", f.summary())))
                .collect();
            let criteria = g.criteria().iter().map(tvc_core::grading::Graded::summary).collect();
            let flags = g.flags().iter().map(tvc_core::grading::Flag::summary).collect();
            let grade = match session.graded_attempt() {
                Some((true, _)) => Grade::Passed,
                Some((false, _)) => Grade::Failed,
                None => Grade::Ungraded,
            };
            (grade, failed, criteria, flags)
        }
    };
    let stats = *engine.stats();
    let debrief = debrief.map(|(dir, stem)| tvc_faces::debrief::write(&session, dir, stem).map_err(|e| e.to_string()));
    Run {
        simulated: engine.time(),
        grade,
        failed,
        criteria,
        flags,
        peak_error_deg,
        peak_rate_dps: stats.peak_rate_dps,
        min_supply_psi: stats.min_supply_psi,
        debrief,
        outcome,
    }
}

fn run_one(file: &Path, debrief: Option<&Path>) -> BatchRow {
    let wall = Instant::now();
    let stem = file.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let scenario = match Scenario::load(file) {
        Ok(s) => s,
        Err(e) => {
            return BatchRow {
                file: file.to_path_buf(),
                name: stem,
                run: None,
                without_answer: None,
                asks_for_action: false,
                lint: None,
                wall: wall.elapsed().as_secs_f64(),
                load: Err(e.to_string()),
            };
        }
    };
    let asks_for_action = scenario.lesson.as_ref().is_some_and(tvc_core::Lesson::asks_for_action);
    let run = run_scenario(&scenario, debrief.map(|d| (d, stem.as_str())));
    let without_answer =
        (scenario.lesson.is_some() && (scenario.has_operator_events() || asks_for_action)).then(|| {
            let stem = format!("{stem}-without-answer");
            run_scenario(&scenario.without_operator(), debrief.map(|d| (d, stem.as_str())))
        });
    let lint = tvc_core::lint::lint(&scenario);
    BatchRow {
        file: file.to_path_buf(),
        name: scenario.lesson.as_ref().map_or(scenario.name.clone(), |l| l.title.clone()),
        run: Some(run),
        without_answer,
        asks_for_action,
        lint,
        wall: wall.elapsed().as_secs_f64(),
        load: Ok(()),
    }
}

/// Run `files` on `jobs` threads, writing debriefs into `debrief` if given; rows in the
/// files' order.
#[must_use]
pub fn run_all(files: &[PathBuf], jobs: usize, debrief: Option<&Path>) -> Vec<BatchRow> {
    let next = AtomicUsize::new(0);
    let rows: Mutex<Vec<Option<BatchRow>>> = Mutex::new(vec![None; files.len()]);
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, files.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(file) = files.get(i) else { break };
                    let row = run_one(file, debrief);
                    if let Ok(mut r) = rows.lock() {
                        r[i] = Some(row);
                    }
                }
            });
        }
    });
    rows.into_inner().unwrap_or_default().into_iter().flatten().collect()
}

/// The rows as a markdown table, with the failures listed under it.
#[must_use]
pub fn table(rows: &[BatchRow]) -> String {
    use std::fmt::Write as _;
    let mut s = String::from(
        "| lesson / scenario | simulated (s) | grade | without answer | lint | peak error (deg) | peak slew rate (deg/s) | min supply (psi) | wall (s) | outcome |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut notes = Vec::new();
    for r in rows {
        let Some(run) = &r.run else {
            let why = r.load.as_ref().err().cloned().unwrap_or_default();
            let _ = writeln!(s, "| {} | — | — | — | — | — | — | — | {:.2} | FAILED to load |", r.name, r.wall);
            notes.push(format!("{}: {why}", r.file.display()));
            continue;
        };
        let without = r.without_answer.as_ref().map_or("—", |w| w.grade.word());
        let lint = match &r.lint {
            None => "—".to_string(),
            Some(l) if l.ok() => format!("{} runs ok", l.runs.len()),
            Some(l) => {
                format!("{} of {} runs wrong", l.runs.iter().filter(|r| r.wrong.is_some()).count(), l.runs.len())
            }
        };
        let outcome = match (&run.outcome, r.as_expected()) {
            (Err(e), _) => format!("FAILED: {e}"),
            (Ok(()), true) => "as expected".to_string(),
            (Ok(()), false) => "NOT AS EXPECTED".to_string(),
        };
        let _ = writeln!(
            s,
            "| {} | {:.3} | {} | {without} | {lint} | {:.3} | {:.2} | {:.0} | {:.2} | {outcome} |",
            r.name,
            run.simulated,
            run.grade.word(),
            run.peak_error_deg,
            run.peak_rate_dps,
            run.min_supply_psi,
            r.wall
        );
        if !r.as_expected() {
            for f in &run.failed {
                notes.push(format!("{} (with its answer): {f}", r.name));
            }
            if let Some(w) = &r.without_answer
                && r.asks_for_action
                && w.grade != Grade::Failed
            {
                notes.push(format!("{}: passed without the operator's actions", r.name));
            }
            if let Some(l) = &r.lint {
                for run in &l.runs {
                    if let Some(w) = &run.wrong {
                        notes.push(format!("{} (lint, {}): graded wrongly: {w}", r.name, run.name));
                    }
                }
                for leak in &l.leaks {
                    notes.push(format!("{} (lint): {leak}", r.name));
                }
            }
        }
    }
    if !notes.is_empty() {
        s.push('\n');
        for n in notes {
            let _ = writeln!(s, "- {n}");
        }
    }
    s
}
