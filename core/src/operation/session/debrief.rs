//! The end of a scenario and the lesson's debrief: frozen with the grade, the debrief
//! written by the writer a face installed (the core draws nothing).

use std::path::{Path, PathBuf};

use crate::operation::session::Session;

/// A debrief taken from a session, to be drawn and written: the markdown's path, or why not.
pub type DebriefJob = Box<dyn FnOnce() -> std::io::Result<PathBuf> + Send>;

/// Writes a session's debrief (its page and charts) into `dir` under names that start with
/// `stem`, and returns the page's path. The core draws nothing: a face installs one (the
/// `tvc-faces` crate's), and without one a lesson's end says that no debrief was written.
pub trait DebriefWriter: Send + Sync {
    /// Write the debrief of `session`.
    ///
    /// # Errors
    /// A file cannot be written.
    fn write(&self, session: &Session, dir: &Path, stem: &str) -> std::io::Result<PathBuf>;

    /// The debrief of `session` as it stands, drawn and written when the job runs (a
    /// server runs it after letting go of the session's lock). By default it is written
    /// now and the job only answers.
    fn prepare(&self, session: &Session, dir: &Path, stem: &str) -> DebriefJob {
        let written = self.write(session, dir, stem);
        Box::new(move || written)
    }

    /// Where a debrief goes when the session recorded nothing (never the current folder).
    fn default_dir(&self) -> PathBuf;

    /// The date and time a debrief in the debrief folder is named with, so that each run's
    /// is its own (the face reads the clock; the core reads none). Empty: no stamp.
    fn stamp(&self) -> String {
        String::new()
    }
}

impl Session {
    /// At the scenario's end: freeze and say so, once (resuming runs on past it).
    pub(super) fn check_scenario_end(&mut self) {
        let t = self.engine.time();
        let Some(info) = &mut self.scenario else { return };
        if info.ended || t < info.duration - 0.5 * self.engine.dt() {
            return;
        }
        info.ended = true;
        let m = format!(
            "end of scenario {} at {:.3} s: frozen (resume runs on, reset starts again)",
            info.name, info.duration
        );
        let lesson = info.lesson.is_some();
        self.pacer.set_stop_time(None);
        self.pacer.set_paused(true);
        self.engine.note(&m);
        self.say(m);
        if let Some(g) = &mut self.grader {
            g.finish(t);
            let m = self.grade_line().unwrap_or_else(|| "lesson not graded".into());
            self.engine.note(&m);
            self.say(m);
        }
        if lesson && self.debriefs.auto && self.debriefs.deferred {
            // Taken now, drawn by whoever runs the job (a server, outside the lock).
            match self.prepare_debrief() {
                Ok(job) => self.debriefs.job = Some(job),
                Err(e) => self.say(format!("debrief not written: {e}")),
            }
        } else if lesson && self.debriefs.auto {
            match self.write_debrief() {
                Ok(path) => self.say(format!("debrief written to {}", path.display())),
                Err(e) => self.say(format!("debrief not written: {e}")),
            }
        }
    }

    /// Whether the end of a lesson writes its debrief (on by default; a headless run without
    /// a recording turns it off).
    pub fn set_auto_debrief(&mut self, on: bool) {
        self.debriefs.auto = on;
    }

    /// Whether the debrief at a lesson's end is left as a job ([`Session::take_debrief_job`])
    /// for the caller to run outside whatever lock holds the session (a server's), instead
    /// of being drawn in the tick that ends the lesson.
    pub fn set_defer_debrief(&mut self, on: bool) {
        self.debriefs.deferred = on;
    }

    /// The debrief job the lesson's end left, if any.
    pub fn take_debrief_job(&mut self) -> Option<DebriefJob> {
        self.debriefs.job.take()
    }

    /// Install what writes the debrief (a face's: the core draws nothing).
    pub fn set_debrief_writer(&mut self, writer: std::sync::Arc<dyn DebriefWriter>) {
        self.debriefs.writer = Some(writer);
    }

    /// Where a debrief goes when nothing was recorded (else the writer's default folder).
    pub fn set_debrief_dir(&mut self, dir: &Path) {
        self.debriefs.dir = Some(dir.to_path_buf());
    }

    /// Write the debrief beside the recording (the one running, or the last one made), or in
    /// the debrief folder when nothing was recorded.
    ///
    /// # Errors
    /// No writer is installed, or a file cannot be written.
    pub fn write_debrief(&mut self) -> std::io::Result<PathBuf> {
        let written = self.prepare_debrief()?();
        if written.is_err() {
            self.debriefs.written = None;
        }
        written
    }

    /// [`Session::write_debrief`] as a job: its name chosen and its content taken now, the
    /// drawing and the files left to the job.
    ///
    /// # Errors
    /// No writer is installed.
    pub fn prepare_debrief(&mut self) -> std::io::Result<DebriefJob> {
        let Some(writer) = self.debriefs.writer.clone() else {
            return Err(std::io::Error::other("no debrief writer in this face"));
        };
        let recording =
            self.engine.recording().map(|r| r.path().to_path_buf()).or_else(|| self.recordings.last.clone());
        // A debrief this run wrote before is written again where it is (the end's, then
        // the station's at shutdown, over the whole run).
        let own = self.debriefs.written.as_ref().and_then(|p| {
            let name = p.file_name()?.to_str()?.strip_suffix("-debrief.md")?.to_string();
            Some((p.parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf), name))
        });
        let (dir, stem) = match (&recording, own) {
            (_, Some(own)) => own,
            (recording, None) => match recording {
                Some(p) => (
                    p.parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf),
                    p.file_stem().map_or_else(|| "session".into(), |s| s.to_string_lossy().into_owned()),
                ),
                None => {
                    let name = self.scenario.as_ref().map_or("session", |i| i.name.as_str());
                    let slug: String = name
                        .chars()
                        .map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' })
                        .collect();
                    let dir = self.debriefs.dir.clone().unwrap_or_else(|| writer.default_dir());
                    let mut stem = format!("tvc-{}", slug.trim_matches('-'));
                    for part in [self.trainee.clone().unwrap_or_default(), writer.stamp()] {
                        let part: String =
                            part.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '-' }).collect();
                        if !part.trim_matches('-').is_empty() {
                            stem = format!("{stem}-{}", part.trim_matches('-'));
                        }
                    }
                    (dir, stem)
                }
            },
        };
        // Names never collide: a debrief this session wrote before is written again over the
        // whole run; another run's (two ending in the same second) is never overwritten.
        let mine = |s: &str| self.debriefs.written.as_ref().is_some_and(|p| p.ends_with(format!("{s}-debrief.md")));
        let mut stem = stem;
        let base = stem.clone();
        let mut n = 1;
        while !mine(&stem) && dir.join(format!("{stem}-debrief.md")).exists() {
            n += 1;
            stem = format!("{base}-{n}");
        }
        self.debriefs.written = Some(dir.join(format!("{stem}-debrief.md")));
        Ok(writer.prepare(self, &dir, &stem))
    }

    /// Once the lesson is judged: whether it passed, and the line a console shows
    /// (`lesson PASSED · debrief PATH`).
    #[must_use]
    pub fn lesson_outcome(&self) -> Option<(bool, String)> {
        self.grader.as_ref().filter(|g| g.finished())?;
        let (passed, _) = self.graded_attempt()?;
        let debrief = self.debriefs.written.as_ref().map_or(String::new(), |p| format!(" · debrief {}", p.display()));
        Some((passed, format!("{}{debrief}", self.grade_line()?)))
    }

    /// `lesson PASSED (attempt 1 of 2 graded: …)`: the grade by the lesson's attempt rule;
    /// a demonstration's says that it grades no one.
    fn grade_line(&self) -> Option<String> {
        let (passed, which) = self.graded_attempt()?;
        let word = if passed { "PASSED" } else { "FAILED" };
        if self.demonstration {
            return Some(format!("demonstration of the model answer: {word}{which}, grades no one"));
        }
        Some(format!("lesson {word}{which}"))
    }

    /// The grade by the lesson's rule on attempts: whether the graded attempt passed, and
    /// which it was in words (empty when the run was never rewound). `None` while the
    /// present attempt is open and is the one graded.
    #[must_use]
    pub fn graded_attempt(&self) -> Option<(bool, String)> {
        let g = self.grader.as_ref()?;
        let n = self.attempts.len() + 1;
        match (g.rules().graded, self.attempts.first()) {
            (crate::operation::grading::GradedAttempt::First, Some(first)) => {
                Some((first.passed, format!(" (attempt 1 of {n} graded: the lesson grades the first)")))
            }
            (_, None) => Some((g.passed()?, String::new())),
            (crate::operation::grading::GradedAttempt::Last, Some(_)) => {
                Some((g.passed()?, format!(" (attempt {n} of {n} graded: the lesson grades the last)")))
            }
        }
    }

    /// The debrief written at the end of the lesson, if one was.
    #[must_use]
    pub fn debrief(&self) -> Option<&Path> {
        self.debriefs.written.as_deref()
    }
}
