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
    /// Read the tokens from this TOML file (instructor, observer, [trainees]) instead of
    /// printing fresh ones.
    #[arg(long)]
    pub tokens: Option<PathBuf>,
    /// Where the recordings and saved sessions go, a folder per trainee.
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
    /// The station's signing key (64 hex digits; made there once if missing): each saved
    /// run is signed with it, so that `tvc replay` tells an official grade from an edited
    /// file. Default: `station.key` in the record folder, its public half beside it.
    #[arg(long, value_name = "FILE")]
    pub signing_key: Option<PathBuf>,
}

/// Open each trainee's session.
///
/// # Errors
/// A file cannot be opened, the lessons and trainees do not pair, or a name repeats.
pub fn sessions(a: &ServeArgs) -> Result<Vec<(String, Session)>> {
    let trainees = if a.trainees.is_empty() { vec!["trainee".to_string()] } else { a.trainees.clone() };
    for (i, t) in trainees.iter().enumerate() {
        if t.is_empty() || t.len() > 64 || !t.chars().all(|c| c.is_alphanumeric() || "-_.".contains(c)) {
            bail!("--trainee {t:?}: a name is 1 to 64 letters, digits, '-', '_' or '.'");
        }
        if trainees[..i].contains(t) {
            bail!("--trainee {t}: named twice");
        }
    }
    let lesson_for = |i: usize| -> Result<Option<&Path>> {
        Ok(match a.lessons.len() {
            0 => a.scenario.as_deref(),
            1 => Some(a.lessons[0].as_path()),
            n if n == trainees.len() => Some(a.lessons[i].as_path()),
            n => bail!("{n} --lesson for {} --trainee: give one lesson for all, or one each", trainees.len()),
        })
    };
    let mut out = Vec::new();
    for (i, name) in trainees.iter().enumerate() {
        let mut opening = Opening::resolve(a.config.as_deref(), lesson_for(i)?, "flight")?;
        if opening.is_randomised() {
            opening = opening.with_seed(a.seed.unwrap_or_else(clock_seed).wrapping_add(i as u64));
        }
        let mut s = opening.session(false);
        tvc_faces::install(&mut s);
        let dir = a.record_dir.join(name);
        std::fs::create_dir_all(&dir).with_context(|| format!("{}", dir.display()))?;
        s.set_record_dir(&dir);
        if let Some(d) = &a.debrief_dir {
            s.set_debrief_dir(d);
        }
        s.execute(Command::Record(None)).map_err(|e| anyhow::anyhow!("{name}: recording: {e}"))?;
        out.push((name.clone(), s));
    }
    Ok(out)
}

fn clock_seed() -> u64 {
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    u64::try_from(now.as_nanos() % u128::from(u64::MAX)).unwrap_or(0)
}

/// Serve until a signal or the time is up; then close every session. Returns the signal.
///
/// # Errors
/// The sessions cannot open, the tokens cannot be had, or the address cannot be bound.
pub fn run(a: &ServeArgs) -> Result<Option<i32>> {
    let signal = StopSignal::register()?;
    // The certificate first: a bad one is refused before anything is opened or recorded.
    let tls = match a.tls.as_deref() {
        Some([cert, key]) => Some(tvc_net::tls::server_config(cert, key).map_err(anyhow::Error::msg)?),
        _ => None,
    };
    let key_file = a.signing_key.clone().unwrap_or_else(|| a.record_dir.join("station.key"));
    let key = tvc_net::signing::StationKey::load_or_create(&key_file).map_err(anyhow::Error::msg)?;
    let sessions = sessions(a)?;
    let names: Vec<String> = sessions.iter().map(|(n, _)| n.clone()).collect();
    let tokens = match &a.tokens {
        Some(f) => Tokens::from_file(f, &names).map_err(anyhow::Error::msg)?,
        None => Tokens::generate(&names).map_err(anyhow::Error::msg)?,
    };
    let mut config = ServeConfig::new(tokens.clone());
    config.listen = a.listen;
    config.tls = tls;
    let scheme = if config.tls.is_some() { "wss" } else { "ws" };
    let server = tvc_net::serve(sessions, Arc::new(tvc_faces::clock::SystemClock::default()), config)
        .map_err(anyhow::Error::msg)?;
    println!("tvc serve: {} session(s) on {scheme}://{}", names.len(), server.addr);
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
    let sig = loop {
        if let Some(s) = signal.received() {
            break Some(s);
        }
        if a.quit_after.is_some_and(|q| start.elapsed().as_secs_f64() >= q) {
            break None;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    for host in server.shutdown() {
        host.with(|h| close(&host.trainee, &mut h.session, &a.record_dir, &key));
    }
    Ok(sig)
}

/// A line on standard output that cannot fail the shutdown (a closed pipe, a gone terminal).
fn say(line: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stdout(), "{line}");
}

/// Finish a served session: the recording closed, the session saved (as the station sees
/// it: the schedule, the seed, every attempt), the debrief written over the whole run, and
/// the run signed with the station's key.
fn close(trainee: &str, s: &mut Session, dir: &Path, key: &tvc_net::signing::StationKey) {
    let recording = s.engine().recording().map(|r| r.path().to_path_buf());
    if recording.is_some()
        && let Err(e) = s.execute(Command::StopRecording)
    {
        eprintln!("{trainee}: the recording was not closed: {e}");
    }
    let saved = dir.join(trainee).join(format!("{trainee}-session.toml"));
    let text = s.saved_scenario(&saved, true);
    match std::fs::write(&saved, text) {
        Ok(()) => say(&format!("{trainee}: session saved to {}", saved.display())),
        Err(e) => eprintln!("{trainee}: {}: {e}", saved.display()),
    }
    if s.lesson().is_some() {
        // The station's debrief, over the whole run, whatever a console asked for before.
        match s.write_debrief() {
            Ok(p) => say(&format!("{trainee}: debrief {}", p.display())),
            Err(e) => eprintln!("{trainee}: debrief not written: {e}"),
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
    match key.sign_run(&saved, &files) {
        Ok(p) => say(&format!("{trainee}: signed {} ({} files)", p.display(), files.len() + 1)),
        Err(e) => eprintln!("{trainee}: the run was not signed: {e}"),
    }
}
