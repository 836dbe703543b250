//! The words both consoles open with: `tvc [SCENARIO] [--config NAME] …` and
//! `tvc-gui [SCENARIO] [--config NAME] …` read them alike.

use std::path::PathBuf;

use tvc_core::Opening;
use tvc_core::diag::FileError;

/// What to open and how to run it.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct OpenArgs {
    /// Open on this configuration (an embedded name or a parameter file); flight by default.
    #[arg(long)]
    pub config: Option<String>,
    /// Open on this scenario file instead.
    pub scenario: Option<PathBuf>,
    /// Quit after this many wall seconds (for measurements).
    #[arg(long)]
    pub quit_after: Option<f64>,
    /// Write frame rate, lag and CPU figures to this file on exit.
    #[arg(long)]
    pub stats: Option<PathBuf>,
    /// Run a lesson with its model answer (the operator's actions it scripts), to show it.
    #[arg(long)]
    pub answer: bool,
    /// Open a lesson with the instructor's authority (faults, freeze, rate, rewind; the
    /// armed malfunctions and the instructor's notes in view); a lesson opens as the
    /// trainee's console otherwise.
    #[arg(long)]
    pub instructor: bool,
    /// The trainee's name, for the debrief.
    #[arg(long)]
    pub trainee: Option<String>,
    /// Where debriefs go (default: the per-user data folder, never the current one).
    #[arg(long)]
    pub debrief_dir: Option<PathBuf>,
    /// Open the saved run named (`save FILE.toml`) for review: replayed to its end, its
    /// timeline of marks to step through and seek in.
    #[arg(long, requires = "scenario")]
    pub review: bool,
    /// The seed a lesson's randomised failure times are drawn with (default: a new one each
    /// time, from the clock; the saved run keeps it).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Set a field of the scenario (`duration=120`, `events[1].amplitude=0.5`) or of the
    /// configuration (`params.supply.hpu.flow=300`); repeat for more. Checked as the file is;
    /// a saved run carries the configuration's. Not on a lesson: it is graded as written.
    #[arg(long = "set", value_name = "PATH=VALUE", conflicts_with = "review")]
    pub set: Vec<tvc_core::Override>,
    /// Open a campaign's result (`tvc campaign … --out DIR`): its worksheet to sort and
    /// select, each case opened as its run with its healthy twin beside it.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["config", "scenario", "review", "set", "answer"])]
    pub campaign: Option<PathBuf>,
    /// The training records: a SQLite file, or a `postgres://` URL (default: the per-user
    /// data folder's `tvc/records.sqlite`). A lesson run here is recorded there.
    #[arg(long, env = "TVC_RECORDS", value_name = "FILE|URL")]
    pub records: Option<String>,
    /// A curriculum: a lesson whose prerequisites the trainee has not passed says so on its
    /// briefing (an instructor's console overrides it, logged in the records).
    #[arg(long, value_name = "FILE")]
    pub curriculum: Option<PathBuf>,
    /// Attach to a session on a server (`tvc serve`) at HOST:PORT instead of opening one
    /// here; `wss://HOST:PORT` for a server started with `--tls`.
    #[arg(long, value_name = "HOST:PORT", conflicts_with_all = ["config", "scenario", "answer", "instructor", "review", "seed", "set", "campaign"])]
    pub connect: Option<String>,
    /// The token the server printed for this seat (instructor, trainee or observer).
    #[arg(long, env = "TVC_TOKEN", hide_env_values = true, requires = "connect")]
    pub token: Option<String>,
    /// The certificate (PEM) a `wss://` server is trusted by: its own self-signed one, or
    /// the CA that signed it. Without it, the system's roots.
    #[arg(long, value_name = "PEM", requires = "connect")]
    pub tls_ca: Option<PathBuf>,
}

impl OpenArgs {
    /// The session on the server named by `--connect`, attached with `--token`.
    ///
    /// # Errors
    /// No token was given, or the server cannot be reached or refused it.
    pub fn attach(&self) -> Result<Option<tvc_net::Remote>, String> {
        let Some(addr) = &self.connect else { return Ok(None) };
        let Some(token) = &self.token else {
            return Err(format!("--connect {addr}: give the token the server printed (--token, or TVC_TOKEN)"));
        };
        let options = tvc_net::Options { tls_ca: self.tls_ca.clone(), ..tvc_net::Options::default() };
        tvc_net::Remote::connect_with(addr, token, &options).map(Some)
    }
}

impl OpenArgs {
    /// The store `--records` names, or the per-user default.
    #[must_use]
    pub fn records_target(&self) -> String {
        self.records.clone().unwrap_or_else(|| tvc_records::default_store().display().to_string())
    }

    /// Keep the record of a lesson run on this console (nothing for a session that is not a
    /// lesson, or a review): begun in the store now, kept up to date after every tick by the
    /// session's watcher, and, with `--curriculum`, the lesson's unmet prerequisites said on
    /// its briefing.
    ///
    /// # Errors
    /// The store cannot be opened, or the curriculum cannot be read.
    pub fn keep_records(&self, session: &mut tvc_core::Session) -> Result<(), String> {
        if session.lesson().is_none() || self.review {
            return Ok(());
        }
        let target = self.records_target();
        let store = tvc_records::Store::open(&target).map_err(|e| e.to_string())?;
        if let Some(file) = &self.curriculum {
            let course = tvc_records::curriculum::Curriculum::load(file).map_err(|e| e.to_string())?;
            prerequisites(session, &course, &store, self.instructor).map_err(|e| e.to_string())?;
        }
        let writer = tvc_records::Writer::start(store);
        if let Some(j) =
            tvc_records::Journal::new(writer, tvc_records::Route::Console, session, self.scenario.as_deref())
        {
            session.set_run_watcher(Box::new(j));
        }
        Ok(())
    }
}

/// Say on a lesson's briefing which prerequisites of `course` its trainee has not passed;
/// on an instructor's console the lesson is let through, and the override logged.
///
/// # Errors
/// The store cannot be read or written.
pub fn prerequisites(
    session: &mut tvc_core::Session,
    course: &tvc_records::curriculum::Curriculum,
    store: &tvc_records::Store,
    instructor: bool,
) -> Result<(), tvc_records::StoreError> {
    let Some(title) = session.lesson().map(|l| l.title.clone()) else { return Ok(()) };
    let trainee = session.trainee().unwrap_or(tvc_records::UNNAMED).to_string();
    let outcomes = store.outcomes(Some(&trainee))?;
    let overrides = store.overrides(Some(&trainee))?;
    let unmet = course.unmet(&trainee, &title, &outcomes, &overrides);
    if unmet.is_empty() {
        return Ok(());
    }
    let names = unmet.join(", ");
    let line = if instructor {
        store.add_override(&tvc_records::Override {
            trainee: trainee.clone(),
            lesson: title.clone(),
            instructor: "instructor's console".into(),
            reason: format!("opened with --instructor before {names} was passed"),
            at: tvc_records::now(),
        })?;
        format!("prerequisite not met for {trainee}: {names}; overridden by the instructor (logged in the records)")
    } else {
        format!(
            "prerequisite not met for {trainee}: {names} (curriculum {}); an instructor may override it: tvc records override {trainee} \"{title}\" --by NAME --reason TEXT",
            course.title
        )
    };
    session.log_line(&line);
    session.tell(line);
    Ok(())
}

impl OpenArgs {
    /// The campaign `--campaign` names, opened.
    ///
    /// # Errors
    /// Its folder lacks the campaign file or the worksheet, or either is wrong.
    pub fn campaign(&self) -> Result<Option<crate::campaign::CampaignView>, String> {
        self.campaign.as_deref().map(crate::campaign::CampaignView::open).transpose()
    }

    /// The session they name, with what a face gives it ([`crate::install`]), and the
    /// configuration's name (`remembered` when none is named: the desktop's last one).
    ///
    /// # Errors
    /// A file named cannot be read or is invalid, or no configuration has that name.
    pub fn open(&self, remembered: &str) -> Result<(tvc_core::Session, String), FileError> {
        let mut opening =
            Opening::resolve_with(self.config.as_deref(), self.scenario.as_deref(), remembered, &self.set)?;
        if let (Opening::Scenario(s), Some(first)) = (&opening, self.set.first())
            && s.lesson.is_some()
        {
            return Err(FileError {
                file: self.scenario.clone().unwrap_or_default(),
                line: None,
                field: first.path().to_string(),
                message: format!(
                    "--set {first}: a lesson is graded as written; --set is for scenarios and configurations"
                ),
            });
        }
        if opening.is_randomised() {
            // A new draw each run unless one is asked for: a trainee cannot learn the times.
            let seed = self.seed.unwrap_or_else(|| {
                let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
                u64::try_from(now.as_nanos() % u128::from(u64::MAX)).unwrap_or(0)
            });
            opening = opening.with_seed(seed);
        }
        let mut session = match &opening {
            tvc_core::Opening::Scenario(s) if self.review => {
                tvc_core::Session::review(s).map_err(|h| tvc_core::diag::FileError {
                    file: self.scenario.clone().unwrap_or_default(),
                    line: None,
                    field: "events".into(),
                    message: format!("the run halted in review: {h}"),
                })?
            }
            _ => opening.session(self.answer),
        };
        // A lesson playing its own answer is a demonstration: it grades no one.
        session.set_demonstration(self.answer && session.lesson().is_some());
        crate::install(&mut session);
        if self.instructor {
            session.set_role(tvc_core::Role::Instructor);
        }
        if let Some(name) = &self.trainee {
            session.set_trainee(name);
        }
        if let Some(dir) = &self.debrief_dir {
            session.set_debrief_dir(dir);
        }
        Ok((session, opening.config_name()))
    }
}
