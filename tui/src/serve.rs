//! `tvc serve`: a class's sessions on one server, until a signal or `--quit-after`.
//!
//! Each trainee's session opens as the console would open it (a scenario, a lesson or a
//! configuration), records from its start into the record folder, and on the way out is
//! closed: the recording finished, the session saved (`TRAINEE-session.toml`, every remote
//! command in it with its author and simulated time: `tvc replay` re-runs it) and, for a
//! lesson, the debrief written. The tokens are printed once at start.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use tvc_core::{Command, Opening, Session};
use tvc_net::{ServeConfig, Tokens};

use crate::signals::StopSignal;

/// What `tvc serve` was asked.
#[derive(Debug, Clone, clap::Args)]
pub struct ServeArgs {
    /// The scenario or lesson every trainee runs (unless --lesson names one each).
    pub scenario: Option<PathBuf>,
    /// The configuration, when no scenario is named.
    #[arg(long)]
    pub config: Option<String>,
    /// A lesson: one for every trainee, or one per --trainee in their order.
    #[arg(long = "lesson")]
    pub lessons: Vec<PathBuf>,
    /// A trainee's name; repeat for a class (one session each).
    #[arg(long = "trainee")]
    pub trainees: Vec<String>,
    /// Where to listen: loopback unless told otherwise.
    #[arg(long, default_value = "127.0.0.1:7878")]
    pub listen: SocketAddr,
    /// Read the tokens from this TOML file (instructor, observer, `[trainees]`) instead of
    /// printing fresh ones.
    #[arg(long)]
    pub tokens: Option<PathBuf>,
    /// Where the recordings and saved sessions go: a folder per run (its UTC start time),
    /// in it a folder per trainee; the station's key beside them.
    #[arg(long, default_value = "served")]
    pub record_dir: PathBuf,
    /// Where the debriefs go.
    #[arg(long)]
    pub debrief_dir: Option<PathBuf>,
    /// Stop after this many wall seconds.
    #[arg(long)]
    pub quit_after: Option<f64>,
    /// The seed of randomised failure times.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Serve over TLS (wss://) with this certificate chain and private key (PEM), for use
    /// beyond one machine; consoles attach with `--connect wss://HOST:PORT`.
    #[arg(long, num_args = 2, value_names = ["CERT", "KEY"])]
    pub tls: Option<Vec<PathBuf>>,
    /// A browser origin (`https://host:port`) whose pages may attach over WebSocket;
    /// repeat for more. A WebSocket upgrade carrying any other `Origin` is refused (the
    /// consoles send none).
    #[arg(long = "allow-origin", value_name = "ORIGIN")]
    pub allow_origins: Vec<String>,
    /// The station's signing key (64 hex digits; made there once if missing): each saved
    /// run is signed with it, so that `tvc replay` tells an official grade from an edited
    /// file. Default: `station.key` in the record folder, its public half beside it.
    #[arg(long, value_name = "FILE")]
    pub signing_key: Option<PathBuf>,
    /// The training records every served lesson run is kept in (signed by the station: an
    /// official grade): a SQLite file or a `postgres://` URL (default: the per-user data
    /// folder's `tvc/records.sqlite`).
    #[arg(long, env = "TVC_RECORDS", value_name = "FILE|URL")]
    pub records: Option<String>,
    /// A curriculum: each trainee without a --lesson is handed their next lesson in it (the
    /// first not passed whose prerequisites are), and the class view shows their standing.
    #[arg(long, value_name = "FILE")]
    pub curriculum: Option<PathBuf>,
}

/// A trainee's session on the station, with the lesson file it was opened on.
pub struct Opened {
    /// The trainee.
    pub trainee: String,
    /// The session.
    pub session: Session,
    /// The lesson or scenario file, if one.
    pub file: Option<PathBuf>,
}

/// The curriculum and the records a station plans its class with.
pub struct Plan<'a> {
    /// The curriculum.
    pub course: &'a tvc_records::curriculum::Curriculum,
    /// The records.
    pub store: &'a tvc_records::Store,
}

impl Plan<'_> {
    /// `trainee`'s standing, in a line for the class view.
    ///
    /// # Errors
    /// The records cannot be read.
    pub fn progress(&self, trainee: &str) -> Result<String> {
        let outcomes = self.store.outcomes(Some(trainee))?;
        let overrides = self.store.overrides(Some(trainee))?;
        let standing = self.course.lessons_for(trainee, &outcomes, &overrides);
        let passed =
            standing.iter().filter(|s| matches!(s, tvc_records::curriculum::LessonStanding::Passed(_))).count();
        let qualified: Vec<&str> = self
            .course
            .qualifications
            .iter()
            .zip(self.course.qualifications_for(trainee, &outcomes, &tvc_records::now()))
            .filter(|(_, s)| matches!(s, tvc_records::curriculum::QualStanding::Qualified(_)))
            .map(|(q, _)| q.name.as_str())
            .collect();
        let q = if qualified.is_empty() { String::new() } else { format!(" · qualified: {}", qualified.join(", ")) };
        Ok(format!("{passed} of {} passed{q}", standing.len()))
    }
}

/// A folder of this run's own under the record folder, named by the UTC time it starts
/// (`20261224T094100Z`, then `…Z-2`, `…Z-3` for runs started the same second): created
/// new, never one that exists, so no run's files ever replace another's.
///
/// # Errors
/// The record folder cannot be made or written.
pub fn new_run_folder(record_dir: &Path) -> Result<PathBuf> {
    std::fs::create_dir_all(record_dir).with_context(|| format!("--record-dir {}", record_dir.display()))?;
    let stamp = tvc_faces::debrief::stamp();
    for k in 1..1000 {
        let dir = record_dir.join(if k == 1 { stamp.clone() } else { format!("{stamp}-{k}") });
        match std::fs::create_dir(&dir) {
            Ok(()) => return Ok(dir),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => return Err(e).with_context(|| format!("{}", dir.display())),
        }
    }
    bail!("{}: a thousand runs started in the same second", record_dir.display())
}

/// Open each trainee's session, recording into `run_dir/TRAINEE/`; with a curriculum, a
/// trainee without a lesson named gets their next one, and an unmet prerequisite is said
/// on the briefing.
///
/// # Errors
/// A file cannot be opened, the lessons and trainees do not pair, a name repeats, or a
/// trainee has no lesson left in the curriculum.
pub fn sessions(a: &ServeArgs, run_dir: &Path, plan: Option<&Plan<'_>>) -> Result<Vec<Opened>> {
    let trainees = if a.trainees.is_empty() { vec!["trainee".to_string()] } else { a.trainees.clone() };
    for (i, t) in trainees.iter().enumerate() {
        if t.is_empty() || t.len() > 64 || !t.chars().all(|c| c.is_alphanumeric() || "-_.".contains(c)) {
            bail!("--trainee {t:?}: a name is 1 to 64 letters, digits, '-', '_' or '.'");
        }
        if trainees[..i].contains(t) {
            bail!("--trainee {t}: named twice");
        }
    }
    let lesson_for = |i: usize, trainee: &str| -> Result<Option<PathBuf>> {
        Ok(match (a.lessons.len(), plan) {
            (0, Some(p)) if a.scenario.is_none() && a.config.is_none() => {
                let outcomes = p.store.outcomes(Some(trainee))?;
                let overrides = p.store.overrides(Some(trainee))?;
                match p.course.next_for(trainee, &outcomes, &overrides) {
                    Some(l) => Some(l.file.clone()),
                    None => bail!("--trainee {trainee}: every lesson of {:?} is passed or locked", p.course.title),
                }
            }
            (0, _) => a.scenario.clone(),
            (1, _) => Some(a.lessons[0].clone()),
            (n, _) if n == trainees.len() => Some(a.lessons[i].clone()),
            (n, _) => bail!("{n} --lesson for {} --trainee: give one lesson for all, or one each", trainees.len()),
        })
    };
    let mut out = Vec::new();
    for (i, name) in trainees.iter().enumerate() {
        let file = lesson_for(i, name)?;
        let mut opening = Opening::resolve(a.config.as_deref(), file.as_deref(), "flight")?;
        if opening.is_randomised() {
            opening = opening.with_seed(a.seed.unwrap_or_else(clock_seed).wrapping_add(i as u64));
        }
        let mut s = opening.session(false);
        tvc_faces::install(&mut s);
        let dir = run_dir.join(name);
        std::fs::create_dir_all(&dir).with_context(|| format!("{}", dir.display()))?;
        s.set_record_dir(&dir);
        if let Some(d) = &a.debrief_dir {
            s.set_debrief_dir(d);
        }
        s.execute(Command::Record(None)).map_err(|e| anyhow::anyhow!("{name}: recording: {e}"))?;
        // The saved session kept on disk as the run goes: a station killed outright leaves
        // its runs to replay up to their last second.
        s.set_checkpoint(&saved_path(&dir, name), true);
        s.set_trainee(name);
        if let Some(p) = plan {
            tvc_faces::args::prerequisites(&mut s, p.course, p.store, false)?;
        }
        out.push(Opened { trainee: name.clone(), session: s, file });
    }
    Ok(out)
}

/// Where a trainee's saved session goes in the run's folder.
fn saved_path(trainee_dir: &Path, trainee: &str) -> PathBuf {
    trainee_dir.join(format!("{trainee}-session.toml"))
}

/// How a station's run ended: the signal that stopped it, if one did, and every write that
/// failed on the way (each was said at the moment; any makes the exit status 4).
#[derive(Debug, Default)]
pub struct Served {
    /// The signal.
    pub signal: Option<i32>,
    /// The writes that failed, `trainee: what`.
    pub failures: Vec<String>,
}

fn clock_seed() -> u64 {
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    u64::try_from(now.as_nanos() % u128::from(u64::MAX)).unwrap_or(0)
}

/// Serve until a signal or the time is up; then close every session. Every file that fails
/// to be written (a recording cut by a full disk, an events log, a saved session, a debrief,
/// a signature) is said on standard error when it fails, and kept for the exit status.
///
/// # Errors
/// The sessions cannot open, the tokens cannot be had, or the address cannot be bound.
pub fn run(a: &ServeArgs) -> Result<Served> {
    let signal = StopSignal::register()?;
    // The certificate first: a bad one is refused before anything is opened or recorded.
    let tls = match a.tls.as_deref() {
        Some([cert, key]) => Some(tvc_net::tls::server_config(cert, key).map_err(anyhow::Error::msg)?),
        _ => None,
    };
    let key_file = a.signing_key.clone().unwrap_or_else(|| a.record_dir.join("station.key"));
    let key = tvc_net::signing::StationKey::load_or_create(&key_file).map_err(anyhow::Error::msg)?;
    let target = a.records.clone().unwrap_or_else(|| tvc_records::default_store().display().to_string());
    let store = tvc_records::Store::open(&target)?;
    let course = a.curriculum.as_deref().map(tvc_records::curriculum::Curriculum::load).transpose()?;
    let plan = course.as_ref().map(|course| Plan { course, store: &store });
    let run_dir = new_run_folder(&a.record_dir)?;
    let opened = sessions(a, &run_dir, plan.as_ref())?;
    let names: Vec<String> = opened.iter().map(|o| o.trainee.clone()).collect();
    let progress: Vec<String> =
        names.iter().map(|n| plan.as_ref().map_or(Ok(String::new()), |p| p.progress(n))).collect::<Result<_>>()?;
    // Each lesson run in the records from its start (unfinished until the station closes
    // it, signed), written by the store's own thread, never the network's.
    let writer = tvc_records::Writer::start(tvc_records::Store::open(&target)?);
    let mut journals: Vec<Option<tvc_records::Journal>> = Vec::new();
    let mut sessions = Vec::new();
    for o in opened {
        let mut j =
            tvc_records::Journal::new(writer.clone(), tvc_records::Route::Served, &o.session, o.file.as_deref());
        if let Some(j) = &mut j {
            j.watch(&o.session);
        }
        journals.push(j);
        sessions.push((o.trainee, o.session));
    }
    let tokens = match &a.tokens {
        Some(f) => Tokens::from_file(f, &names).map_err(anyhow::Error::msg)?,
        None => Tokens::generate(&names).map_err(anyhow::Error::msg)?,
    };
    let mut config = ServeConfig::new(tokens.clone());
    config.listen = a.listen;
    config.tls = tls;
    config.allowed_origins.clone_from(&a.allow_origins);
    let scheme = if config.tls.is_some() { "wss" } else { "ws" };
    let server = tvc_net::serve(sessions, Arc::new(tvc_faces::clock::SystemClock::default()), config)
        .map_err(anyhow::Error::msg)?;
    for (host, p) in server.hosts().iter().zip(progress) {
        if !p.is_empty() {
            let lesson = host.with(|h| h.session.lesson().map(|l| l.title.clone())).unwrap_or_default();
            println!("{}: {lesson} · curriculum: {p}", host.trainee);
        }
        host.set_progress(p);
    }
    println!("tvc serve: {} session(s) on {scheme}://{}", names.len(), server.addr);
    println!("training records: {}", writer.name());
    println!("this run's files: {}", run_dir.display());
    println!(
        "saved runs are signed by station key {} ({})",
        key.fingerprint(),
        tvc_net::signing::public_path(&key_file).display()
    );
    if !server.addr.ip().is_loopback() && scheme == "ws" {
        println!("listening beyond this machine without TLS: stay on a trusted network");
    }
    if a.tokens.is_none() {
        println!("tokens (shown once; the seat comes from the token):");
        for (seat, token) in tokens.listing() {
            println!("  {seat:20} {token}");
        }
        match &a.tls {
            Some(files) => println!(
                "attach: tvc --connect wss://{} --tls-ca {} --token TOKEN   (or TVC_TOKEN=TOKEN tvc --connect …)",
                server.addr,
                files[0].display()
            ),
            None => {
                println!("attach: tvc --connect {} --token TOKEN   (or TVC_TOKEN=TOKEN tvc --connect …)", server.addr)
            }
        }
    }
    use std::io::Write as _;
    let _ = std::io::stdout().flush();
    let start = Instant::now();
    let mut failures = Vec::new();
    let sig = loop {
        if let Some(s) = signal.received() {
            break Some(s);
        }
        if a.quit_after.is_some_and(|q| start.elapsed().as_secs_f64() >= q) {
            break None;
        }
        for host in server.hosts() {
            for f in host.with(|h| h.session.take_file_failures()) {
                failed(&mut failures, &host.trainee, f);
            }
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    for (host, journal) in server.shutdown().iter().zip(&mut journals) {
        for f in host.with(|h| close(&host.trainee, &mut h.session, &run_dir, &key, journal.as_mut())) {
            failed(&mut failures, &host.trainee, f);
        }
    }
    writer.flush();
    for f in writer.take_failures() {
        failed(&mut failures, "records", f);
    }
    Ok(Served { signal: sig, failures })
}

/// A write that failed, said now on standard error and kept for the exit status.
fn failed(failures: &mut Vec<String>, trainee: &str, what: String) {
    let line = format!("{trainee}: {what}");
    eprintln!("{line}");
    failures.push(line);
}

/// A line on standard output that cannot fail the shutdown (a closed pipe, a gone terminal).
fn say(line: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stdout(), "{line}");
}

/// Finish a served session: the recording closed, the session saved (as the station sees
/// it: the schedule, the seed, every attempt), the debrief written over the whole run, and
/// the run signed with the station's key. Returns the writes that failed.
fn close(
    trainee: &str,
    s: &mut Session,
    dir: &Path,
    key: &tvc_net::signing::StationKey,
    journal: Option<&mut tvc_records::Journal>,
) -> Vec<String> {
    let recording = s.last_recording().map(Path::to_path_buf);
    if s.engine().recording().is_some()
        && let Err(e) = s.execute(Command::StopRecording)
    {
        s.note_file_failure(format!("the recording was not closed: {e}"));
    }
    let saved = saved_path(&dir.join(trainee), trainee);
    match s.write_saved(&saved, true) {
        Ok(()) => say(&format!("{trainee}: session saved to {}", saved.display())),
        Err(e) => s.note_file_failure(format!("saved session {} not written: {e}", saved.display())),
    }
    if s.lesson().is_some() {
        // The station's debrief, over the whole run, whatever a console asked for before.
        match s.write_debrief() {
            Ok(p) => say(&format!("{trainee}: debrief {}", p.display())),
            Err(e) => s.note_file_failure(format!("debrief not written: {e}")),
        }
    }
    let mut files: Vec<std::path::PathBuf> = Vec::new();
    if let Some(r) = &recording {
        files.push(r.clone());
        let log = tvc_core::log::events_path(r);
        if log.exists() {
            files.push(log);
        }
    }
    let signature = match key.sign_run(&saved, &files) {
        Ok(p) => {
            say(&format!("{trainee}: signed {} ({} files)", p.display(), files.len() + 1));
            Some(p)
        }
        Err(e) => {
            s.note_file_failure(format!("the run was not signed: {e}"));
            None
        }
    };
    // The record last, naming every file with its digest, signed by the same key.
    if let Some(j) = journal {
        j.add_file("saved", saved.clone());
        if let Some(p) = &signature {
            j.add_file("signature", p.clone());
        }
        let sign = |digest: &[u8; 32]| {
            let (key, signature) = key.sign_record(digest);
            tvc_records::RecordSignature { key, signature }
        };
        j.finish(s, signature.is_some().then_some(&sign as &tvc_records::Signer<'_>));
        say(&format!("{trainee}: recorded as run {}", j.id()));
    }
    s.take_file_failures()
}
