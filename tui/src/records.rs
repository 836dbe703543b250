//! `tvc records`: the training records read as a training officer asks of them (the runs,
//! one run's debrief, a trainee's history and trends, a lesson's statistics), checked
//! (`verify`), exported (CSV, xAPI, a learning record store), forgotten, and weighed
//! against a curriculum (`qualify`, `override`).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context as _, Result, bail};
use tvc_records::curriculum::{Curriculum, LessonStanding, QualStanding};
use tvc_records::{Filter, RunRecord, Store};

/// Where a run is recorded, and whose it is (`tvc run`).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct RecordArgs {
    /// The training records: a SQLite file or a `postgres://` URL (default: the per-user
    /// data folder's `tvc/records.sqlite`).
    #[arg(long, env = "TVC_RECORDS", value_name = "FILE|URL")]
    pub records: Option<String>,
    /// The trainee the lesson's run is recorded for.
    #[arg(long)]
    pub trainee: Option<String>,
}

impl RecordArgs {
    /// The store's target.
    #[must_use]
    pub fn target(&self) -> String {
        self.records.clone().unwrap_or_else(|| tvc_records::default_store().display().to_string())
    }

    /// The store's writer.
    ///
    /// # Errors
    /// The store cannot be opened.
    pub fn writer(&self) -> Result<tvc_records::Writer, tvc_records::StoreError> {
        tvc_records::Writer::open(&self.target())
    }
}

/// `tvc records …`.
#[derive(Debug, Clone, clap::Args)]
pub struct RecordsArgs {
    /// The training records: a SQLite file or a `postgres://` URL (default: the per-user
    /// data folder's `tvc/records.sqlite`).
    #[arg(long, global = true, env = "TVC_RECORDS", value_name = "FILE|URL")]
    pub records: Option<String>,
    /// What to do.
    #[command(subcommand)]
    pub what: RecordsCommand,
}

/// What `tvc records` does.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum RecordsCommand {
    /// The runs, newest first.
    List {
        /// One trainee's.
        #[arg(long)]
        trainee: Option<String>,
        /// One lesson's (its title).
        #[arg(long)]
        lesson: Option<String>,
        /// Started on or after this date (2026-12-01) or time (RFC 3339).
        #[arg(long)]
        since: Option<String>,
    },
    /// One run's debrief, from its record.
    Show {
        /// The run's id (or the start of it).
        run: String,
    },
    /// A trainee's history, lesson by lesson, with the trends of reaction times and peak errors.
    Trainee {
        /// The trainee.
        name: String,
    },
    /// A lesson's pass rate, the criteria that fail most, the reaction times.
    Lesson {
        /// The lesson's title.
        title: String,
    },
    /// Check every record: its signature, and each file it names against its digest.
    Verify,
    /// Every run as CSV, or as xAPI statements (to a file, standard output, or a store).
    Export {
        /// One row per run.
        #[arg(long, conflicts_with = "xapi", required_unless_present = "xapi")]
        csv: bool,
        /// xAPI 1.0.3 statements, a JSON array.
        #[arg(long)]
        xapi: bool,
        /// Write to this file instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Send the statements to the learning record store at this URL (its xAPI
        /// endpoint: the statements go to URL/statements).
        #[arg(long, requires = "xapi")]
        lrs: Option<String>,
        /// The store's basic-auth user.
        #[arg(long, env = "TVC_LRS_USER", requires = "lrs")]
        lrs_user: Option<String>,
        /// The store's basic-auth password.
        #[arg(long, env = "TVC_LRS_PASSWORD", hide_env_values = true, requires = "lrs")]
        lrs_password: Option<String>,
        /// The home page of the trainees' accounts (an xAPI agent's `account.homePage`).
        #[arg(long, default_value = "https://tvc-console.example.invalid")]
        homepage: String,
        /// One trainee's runs only.
        #[arg(long)]
        trainee: Option<String>,
    },
    /// Remove a trainee's records and the files they name.
    Forget {
        /// The trainee.
        name: String,
        /// Yes: remove them (nothing is removed without it).
        #[arg(long)]
        yes: bool,
    },
    /// Each trainee's standing against a curriculum: lessons passed and open, qualifications.
    Qualify {
        /// The curriculum file.
        #[arg(long)]
        curriculum: PathBuf,
        /// One trainee's standing.
        #[arg(long)]
        trainee: Option<String>,
    },
    /// Let a trainee take a lesson before its prerequisites are passed (logged).
    Override {
        /// The trainee.
        trainee: String,
        /// The lesson's title.
        lesson: String,
        /// The instructor who allows it.
        #[arg(long)]
        by: String,
        /// Why.
        #[arg(long)]
        reason: String,
    },
}

/// Run `tvc records …`; the text to print. A `verify` that finds a problem is an error
/// after its report.
///
/// # Errors
/// The store cannot be opened or read, a run is not there, a file cannot be written, or a
/// record does not verify.
pub fn run(a: &RecordsArgs, out: &mut String) -> Result<()> {
    let target = a.records.clone().unwrap_or_else(|| tvc_records::default_store().display().to_string());
    let store = Store::open(&target)?;
    match &a.what {
        RecordsCommand::List { trainee, lesson, since } => {
            let filter = Filter { trainee: trainee.clone(), lesson: lesson.clone(), since: since.clone() };
            list_table(&store, &filter, out)?;
        }
        RecordsCommand::Show { run } => show(&store.load(run)?, out),
        RecordsCommand::Trainee { name } => trainee_table(&store, name, out)?,
        RecordsCommand::Lesson { title } => lesson_table(&store, title, out)?,
        RecordsCommand::Verify => {
            let problems = verify(&store, out)?;
            if problems > 0 {
                bail!("{problems} record(s) do not verify");
            }
        }
        RecordsCommand::Export { csv, out: file, lrs, lrs_user, lrs_password, homepage, trainee, .. } => {
            let filter = Filter { trainee: trainee.clone(), ..Filter::default() };
            let mut runs: Vec<RunRecord> =
                store.list(&filter)?.iter().map(|s| store.load(&s.id)).collect::<Result<_, _>>()?;
            runs.reverse();
            let text = if *csv {
                export_csv(&runs)?
            } else {
                let statements: Vec<serde_json::Value> =
                    runs.iter().flat_map(|r| tvc_records::xapi::statements(r, homepage)).collect();
                if let Some(url) = lrs {
                    let auth = lrs_user.as_deref().map(|u| (u, lrs_password.as_deref().unwrap_or("")));
                    let status = tvc_records::xapi::send(url, auth, &statements).map_err(anyhow::Error::msg)?;
                    let _ = writeln!(
                        out,
                        "{} statements of {} runs sent to {url} ({status})",
                        statements.len(),
                        runs.len()
                    );
                }
                serde_json::to_string_pretty(&statements)? + "\n"
            };
            match file {
                Some(path) => {
                    std::fs::write(path, &text).with_context(|| format!("{}", path.display()))?;
                    let _ = writeln!(out, "{} runs written to {}", runs.len(), path.display());
                }
                None if lrs.is_some() => {}
                None => out.push_str(&text),
            }
        }
        RecordsCommand::Forget { name, yes } => {
            if !yes {
                let n = store.list(&Filter { trainee: Some(name.clone()), ..Filter::default() })?.len();
                bail!(
                    "{name} has {n} run(s) in {}: `tvc records forget {name} --yes` removes them and their files",
                    store.name()
                );
            }
            let (runs, files) = store.forget(name)?;
            let mut removed = 0;
            for f in &files {
                match std::fs::remove_file(f) {
                    Ok(()) => removed += 1,
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                    Err(e) => {
                        let _ = writeln!(out, "not removed: {}: {e}", f.display());
                    }
                }
            }
            let _ = writeln!(out, "{name}: {runs} run(s) forgotten, {removed} of {} file(s) removed", files.len());
        }
        RecordsCommand::Qualify { curriculum, trainee } => {
            let course = Curriculum::load(curriculum)?;
            qualify_table(&store, &course, trainee.as_deref(), out)?;
        }
        RecordsCommand::Override { trainee, lesson, by, reason } => {
            let o = tvc_records::Override {
                trainee: trainee.clone(),
                lesson: lesson.clone(),
                instructor: by.clone(),
                reason: reason.clone(),
                at: tvc_records::now(),
            };
            store.add_override(&o)?;
            let _ = writeln!(
                out,
                "{trainee} may take {lesson:?} before its prerequisites: allowed by {by} ({reason}), logged"
            );
        }
    }
    Ok(())
}

fn grade_of(passed: Option<bool>, status: tvc_records::Status, kind: tvc_records::Kind) -> &'static str {
    match (kind, status, passed) {
        (tvc_records::Kind::Demonstration, ..) => "demonstration",
        (_, tvc_records::Status::Unfinished, _) => "unfinished",
        (_, _, Some(true)) => "PASSED",
        (_, _, Some(false)) => "FAILED",
        _ => "not graded",
    }
}

/// The runs as a table, newest first.
///
/// # Errors
/// The store cannot be read.
pub fn list_table(store: &Store, filter: &Filter, out: &mut String) -> Result<()> {
    let runs = store.list(filter)?;
    let _ =
        writeln!(out, "| run | trainee | lesson | started (UTC) | route | grade | official | attempts | simulated |");
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|");
    for r in &runs {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.1} s |",
            r.id,
            r.trainee,
            r.lesson,
            r.started,
            r.route.name(),
            grade_of(r.passed, r.status, r.kind),
            if r.official { "yes" } else { "practice" },
            r.attempts,
            r.sim_s
        );
    }
    let _ = writeln!(out, "\n{} run(s) in {}", runs.len(), store.name());
    Ok(())
}

fn num(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "—".into(), |v| format!("{v:.digits$}"))
}

/// One run's debrief, from its record alone.
pub fn show(r: &RunRecord, out: &mut String) {
    let _ = writeln!(out, "# {}: {}\n", r.lesson, r.grade_word());
    let _ = writeln!(out, "- run {} · trainee **{}** · started {} · {}", r.id, r.trainee, r.started, r.route.name());
    let _ = writeln!(
        out,
        "- {} · graded attempt {} of {} · simulated {:.3} s in {:.1} s of wall time",
        if r.official { "official (signed by the station)" } else { "practice (unsigned)" },
        r.graded_attempt,
        r.attempts.len(),
        r.sim_s,
        r.wall_s
    );
    let _ = writeln!(out, "- lesson file SHA-256 {}", if r.lesson_hash.is_empty() { "—" } else { &r.lesson_hash });
    for a in &r.attempts {
        let graded = if a.graded { ", graded" } else { "" };
        let ended = if a.ended_by.is_empty() { String::new() } else { format!(", {}", a.ended_by) };
        let _ = writeln!(
            out,
            "\n## Attempt {} ({:.2}–{:.2} s{ended}{graded}): {}\n",
            a.number,
            a.from_s,
            a.to_s,
            match a.passed {
                Some(true) => "passed",
                Some(false) => "failed",
                None => "open",
            }
        );
        let _ = writeln!(out, "| criterion | result | measured | figure | bound |\n|---|---|---|---|---|");
        for c in &a.criteria {
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} {} | {} {} |",
                c.goal,
                c.verdict,
                c.measured,
                num(c.figure, 3),
                c.unit,
                num(c.tolerance, 3),
                c.unit
            );
        }
        if !a.cues.is_empty() {
            let _ = writeln!(out, "\n| cue of | at (s) | reaction (s) |\n|---|---|---|");
            for q in &a.cues {
                let _ = writeln!(
                    out,
                    "| {} | {:.2} | {} |",
                    q.criterion,
                    q.at_s,
                    q.reaction_s.map_or("not in time".into(), |t| format!("{t:.2}"))
                );
            }
        }
        for f in &a.flags {
            let n = if f.count > 1 { format!(" (×{})", f.count) } else { String::new() };
            let _ = writeln!(
                out,
                "- flagged at {:.2} s: {}{n}{}",
                f.t_s,
                f.what,
                if f.fails { " — fails the lesson" } else { "" }
            );
        }
        let _ = writeln!(out, "\npeak position error: {} deg", num(a.peak_error_deg, 3));
    }
    if !r.files.is_empty() {
        let _ = writeln!(out, "\n## Files\n");
        for f in &r.files {
            let _ = writeln!(out, "- {}: {}", f.role, f.path);
        }
    }
}

/// A row of figures as a sparkline, oldest first (higher is taller).
#[must_use]
pub fn sparkline(values: &[f64]) -> String {
    const BARS: [char; 8] = ['▁', '▂', '▃', '▄', '▅', '▆', '▇', '█'];
    let (lo, hi) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    values
        .iter()
        .map(|v| {
            let k = if hi > lo { ((v - lo) / (hi - lo) * 7.0).round() } else { 3.0 };
            BARS[(k as usize).min(7)]
        })
        .collect()
}

/// One trainee's history and trends, lesson by lesson, oldest run first.
///
/// # Errors
/// The store cannot be read.
pub fn trainee_table(store: &Store, name: &str, out: &mut String) -> Result<()> {
    let mut runs: Vec<RunRecord> = store
        .list(&Filter { trainee: Some(name.to_string()), ..Filter::default() })?
        .iter()
        .map(|s| store.load(&s.id))
        .collect::<Result<_, _>>()?;
    runs.reverse();
    if runs.is_empty() {
        let _ = writeln!(out, "{name}: no runs in {}", store.name());
        return Ok(());
    }
    let mut lessons: Vec<&str> = runs.iter().map(|r| r.lesson.as_str()).collect();
    lessons.dedup();
    lessons.sort_unstable();
    lessons.dedup();
    let _ = writeln!(out, "# {name}: {} run(s)\n", runs.len());
    for lesson in lessons {
        let of: Vec<&RunRecord> = runs.iter().filter(|r| r.lesson == lesson).collect();
        let passed = of.iter().filter(|r| r.passed == Some(true)).count();
        let _ = writeln!(out, "## {lesson}: {passed} of {} passed\n", of.len());
        let _ = writeln!(
            out,
            "| started (UTC) | grade | attempts | reaction times (s) | peak error (deg) |\n|---|---|---|---|---|"
        );
        let (mut slowest, mut peaks) = (Vec::new(), Vec::new());
        for r in &of {
            let a = r.graded();
            let reactions: Vec<f64> =
                a.map(|a| a.cues.iter().filter_map(|c| c.reaction_s).collect()).unwrap_or_default();
            let words: Vec<String> = reactions.iter().map(|t| format!("{t:.2}")).collect();
            if let Some(m) = reactions.iter().copied().reduce(f64::max) {
                slowest.push(m);
            }
            let peak = a.and_then(|a| a.peak_error_deg);
            peaks.extend(peak);
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} |",
                r.started,
                r.grade_word(),
                r.attempts.len(),
                if words.is_empty() { "—".into() } else { words.join(", ") },
                num(peak, 3)
            );
        }
        let _ = writeln!(out);
        if slowest.len() > 1 {
            let _ = writeln!(out, "slowest reaction per run: {}  {}", sparkline(&slowest), trend(&slowest, "s"));
        }
        if peaks.len() > 1 {
            let _ = writeln!(out, "peak error per run:       {}  {}", sparkline(&peaks), trend(&peaks, "deg"));
        }
        if slowest.len() > 1 || peaks.len() > 1 {
            let _ = writeln!(out);
        }
    }
    Ok(())
}

/// `first → last (better/worse)` over a series where smaller is better.
fn trend(values: &[f64], unit: &str) -> String {
    let (Some(first), Some(last)) = (values.first(), values.last()) else { return String::new() };
    let word = if last < first {
        "better"
    } else if last > first {
        "worse"
    } else {
        "the same"
    };
    format!("{first:.2} → {last:.2} {unit} over {} runs ({word})", values.len())
}

/// The value below which a fraction `q` of sorted `v` lies.
fn quantile(v: &[f64], q: f64) -> Option<f64> {
    let last = v.len().checked_sub(1)?;
    let k = ((last as f64) * q).round() as usize;
    v.get(k.min(last)).copied()
}

/// A lesson's statistics: pass rate, the criteria that fail most, the reaction times.
///
/// # Errors
/// The store cannot be read.
pub fn lesson_table(store: &Store, title: &str, out: &mut String) -> Result<()> {
    let s = store.lesson_stats(title)?;
    let rate = if s.graded == 0 { 0.0 } else { 100.0 * s.passed as f64 / s.graded as f64 };
    let _ = writeln!(out, "# {title}\n");
    let _ = writeln!(
        out,
        "{} run(s) recorded, {} graded and finished: {} passed ({rate:.0} %)\n",
        s.runs, s.graded, s.passed
    );
    let _ =
        writeln!(out, "## Criteria that fail most\n\n| criterion | failed | judged | fail rate |\n|---|---|---|---|");
    for (goal, failed, judged) in &s.failing {
        let pct = if *judged == 0 { 0.0 } else { 100.0 * *failed as f64 / *judged as f64 };
        let _ = writeln!(out, "| {goal} | {failed} | {judged} | {pct:.0} % |");
    }
    let _ = writeln!(out, "\n## Reaction times\n");
    if s.reactions.is_empty() {
        let _ = writeln!(out, "No response criterion was cued.");
    }
    for (criterion, r, unanswered) in &s.reactions {
        let _ = writeln!(out, "### {criterion}\n");
        if r.is_empty() {
            let _ = writeln!(out, "No cue answered in time ({unanswered} not).\n");
            continue;
        }
        let _ = writeln!(
            out,
            "{} answered, {unanswered} not in time: fastest {} s, median {} s, 90th percentile {} s, slowest {} s\n",
            r.len(),
            num(r.first().copied(), 2),
            num(quantile(r, 0.5), 2),
            num(quantile(r, 0.9), 2),
            num(r.last().copied(), 2)
        );
        histogram(r, out);
        let _ = writeln!(out);
    }
    Ok(())
}

/// Sorted times in eight bins as bars.
fn histogram(r: &[f64], out: &mut String) {
    let (lo, hi) = (r[0], r[r.len() - 1]);
    let bins = 8usize;
    let width = ((hi - lo) / bins as f64).max(0.01);
    let mut counts = vec![0usize; bins];
    for t in r {
        counts[(((t - lo) / width) as usize).min(bins - 1)] += 1;
    }
    let most = counts.iter().copied().max().unwrap_or(1).max(1);
    for (k, n) in counts.iter().enumerate() {
        let from = lo + k as f64 * width;
        let bar = "█".repeat((40 * n).div_ceil(most));
        let _ = writeln!(out, "{:6.2}–{:<6.2} s {bar} {n}", from, from + width);
    }
}

/// Check every record: an official run's signature over its digest, each file it names
/// against its digest, and a saved run's own signature file. Returns how many failed.
///
/// # Errors
/// The store cannot be read.
pub fn verify(store: &Store, out: &mut String) -> Result<usize> {
    let mut problems = 0;
    let runs = store.list(&Filter::default())?;
    for s in &runs {
        let r = store.load(&s.id)?;
        let mut wrong = Vec::new();
        match (&r.signature, r.official) {
            (Some(sig), _) if !tvc_net::signing::verify_record(&sig.key, &r.digest(), &sig.signature) => {
                wrong.push("the record was edited: its signature does not match it".to_string());
            }
            (None, true) => wrong.push("marked official but not signed".into()),
            _ => {}
        }
        for f in &r.files {
            let path = std::path::Path::new(&f.path);
            match (&f.sha256, tvc_records::sha256_file(path)) {
                (Some(want), Ok(got)) if *want != got => {
                    wrong.push(format!("{} {}: edited since it was recorded", f.role, f.path))
                }
                (Some(_), Err(_)) => wrong.push(format!("{} {}: missing", f.role, f.path)),
                _ => {}
            }
            if f.role == "saved" && path.exists() {
                let trusted = tvc_net::signing::trusted_beside(path);
                if let tvc_net::signing::Standing::Edited { why } = tvc_net::signing::standing(path, &trusted) {
                    wrong.push(format!("saved run {}: {why}", f.path));
                }
            }
        }
        let what = if r.official { "official" } else { "practice" };
        if wrong.is_empty() {
            let _ = writeln!(out, "ok      {} ({what}, {} files)", r.id, r.files.len());
        } else {
            problems += 1;
            let _ = writeln!(out, "FAILED  {} ({what}): {}", r.id, wrong.join("; "));
        }
    }
    let _ = writeln!(out, "\n{} of {} record(s) verify", runs.len() - problems, runs.len());
    Ok(problems)
}

/// One row per run: who, what, when, the grade and its key figures.
///
/// # Errors
/// A row cannot be written.
pub fn export_csv(runs: &[RunRecord]) -> Result<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "run",
        "trainee",
        "lesson",
        "lesson_sha256",
        "route",
        "kind",
        "started",
        "status",
        "grade",
        "official",
        "wall_s",
        "sim_s",
        "attempts",
        "graded_attempt",
        "criteria_met",
        "criteria",
        "slowest_reaction_s",
        "peak_error_deg",
    ])?;
    for r in runs {
        let a = r.graded();
        let met = a.map_or(0, |a| a.criteria.iter().filter(|c| c.verdict == "PASS" || c.verdict == "n/a").count());
        let slowest = a.and_then(|a| a.cues.iter().filter_map(|c| c.reaction_s).reduce(f64::max));
        w.write_record([
            r.id.clone(),
            r.trainee.clone(),
            r.lesson.clone(),
            r.lesson_hash.clone(),
            r.route.name().into(),
            r.kind.name().into(),
            r.started.clone(),
            r.status.name().into(),
            r.grade_word().into(),
            r.official.to_string(),
            format!("{:.3}", r.wall_s),
            format!("{:.3}", r.sim_s),
            r.attempts.len().to_string(),
            r.graded_attempt.to_string(),
            met.to_string(),
            a.map_or(0, |a| a.criteria.len()).to_string(),
            slowest.map_or(String::new(), |t| format!("{t:.3}")),
            a.and_then(|a| a.peak_error_deg).map_or(String::new(), |p| format!("{p:.4}")),
        ])?;
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

/// Each trainee's standing against `course`.
///
/// # Errors
/// The store cannot be read.
pub fn qualify_table(store: &Store, course: &Curriculum, trainee: Option<&str>, out: &mut String) -> Result<()> {
    let trainees = match trainee {
        Some(t) => vec![t.to_string()],
        None => store.trainees()?,
    };
    let outcomes = store.outcomes(None)?;
    let overrides = store.overrides(None)?;
    let now = tvc_records::now();
    let _ = writeln!(out, "# {}\n", course.title);
    let mut head = "| trainee | next lesson |".to_string();
    let mut rule = "|---|---|".to_string();
    for q in &course.qualifications {
        let _ = write!(head, " {} |", q.name);
        rule.push_str("---|");
    }
    let _ = writeln!(out, "{head}\n{rule}");
    for t in &trainees {
        let next = course.next_for(t, &outcomes, &overrides).map_or("— (all passed)".to_string(), |l| l.id.clone());
        let mut row = format!("| {t} | {next} |");
        for s in course.qualifications_for(t, &outcomes, &now) {
            let cell = match s {
                QualStanding::Qualified(Some(until)) => format!("qualified until {}", &until[..10.min(until.len())]),
                QualStanding::Qualified(None) => "qualified".into(),
                QualStanding::Expired(ids) => format!("expired: {}", ids.join(", ")),
                QualStanding::NotMet(ids) => format!("needs {}", ids.join(", ")),
            };
            let _ = write!(row, " {cell} |");
        }
        let _ = writeln!(out, "{row}");
    }
    for t in &trainees {
        let _ = writeln!(out, "\n## {t}\n");
        for (l, s) in course.lessons.iter().zip(course.lessons_for(t, &outcomes, &overrides)) {
            let word = match s {
                LessonStanding::Passed(at) => format!("passed {}", &at[..10.min(at.len())]),
                LessonStanding::Open => {
                    let o = overrides.iter().find(|o| &o.trainee == t && o.lesson == l.title);
                    o.map_or("open".into(), |o| format!("open (overridden by {}: {})", o.instructor, o.reason))
                }
                LessonStanding::Locked(ids) => format!("locked: needs {}", ids.join(", ")),
            };
            let _ = writeln!(out, "- {} ({}): {word}", l.id, l.title);
        }
    }
    Ok(())
}
