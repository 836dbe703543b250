//! The console in a real terminal: raw mode, alternate screen, mouse, bracketed paste; a
//! frame loop at 30 frames per second that steps the session's pacer between draws and reads
//! every pending input event each frame. The terminal is restored, and a recording in
//! progress closed, on every way out: quit, Ctrl-C (a key in raw mode), a panic, SIGTERM,
//! SIGHUP or SIGINT, and the terminal going away, in every state (running, frozen, at a
//! lesson's end).
//!
//! Input is read on a thread of its own and handed over a channel: crossterm's reader spins
//! without returning once its terminal is gone (a read that keeps failing), so the frame
//! loop never waits inside it, and always gets back to the stop signal and to a draw that
//! fails when the terminal has gone.

use std::io::{IsTerminal as _, stdout};
use std::sync::mpsc::{Receiver, RecvTimeoutError, sync_channel};
use std::time::Duration;

use anyhow::{Result, bail};
use crossterm::event::{
    self, DisableBracketedPaste, DisableMouseCapture, EnableBracketedPaste, EnableMouseCapture, Event,
};
use tvc_core::pacing::WallClock;

use tvc_faces::Driven;

use super::App;
use crate::signals::StopSignal;

/// Frames per second the loop aims at (a little above 30 so that scheduling jitter keeps it
/// at 30 or more).
pub const FRAME_RATE: f64 = 32.0;

/// What a console run measured.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunStats {
    /// Frames drawn.
    pub frames: u64,
    /// Wall time, s.
    pub wall: f64,
    /// Simulated time advanced, s.
    pub simulated: f64,
    /// Largest lag of simulated time behind its target, s.
    pub worst_lag: f64,
    /// Pacer overruns.
    pub overruns: u64,
    /// CPU time used by the process, s (user + system).
    pub cpu: f64,
    /// The signal that ended the run, if one did (a hang-up when the terminal went away).
    pub signal: Option<i32>,
    /// The terminal went away (closed, its tmux session killed).
    pub terminal_lost: bool,
}

impl std::fmt::Display for RunStats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "frames {} in {:.1} s ({:.1} fps); simulated {:.2} s ({:.3}× real time); worst lag {:.1} ms; overruns {}; cpu {:.2} s ({:.1} % of one core)",
            self.frames,
            self.wall,
            self.frames as f64 / self.wall.max(1e-9),
            self.simulated,
            self.simulated / self.wall.max(1e-9),
            self.worst_lag * 1e3,
            self.overruns,
            self.cpu,
            100.0 * self.cpu / self.wall.max(1e-9)
        )
    }
}

/// Run the console until the operator quits (or `max_wall` seconds pass).
///
/// # Errors
/// The terminal cannot be set up or drawn to.
pub fn run<S: Driven>(app: &mut App<S>, max_wall: Option<f64>) -> Result<RunStats> {
    if !std::io::stdin().is_terminal() || !stdout().is_terminal() {
        bail!("the console needs a terminal; to run a scenario without one, use `tvc run SCENARIO.toml`");
    }
    // The signal that asks us to stop: checked every frame.
    let signal = StopSignal::register()?;
    let mut terminal = ratatui::init();
    crossterm::execute!(stdout(), EnableMouseCapture, EnableBracketedPaste)?;
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let _ = crossterm::execute!(stdout(), DisableMouseCapture, DisableBracketedPaste);
        previous(info);
    }));
    let result = frame_loop(&mut terminal, app, max_wall, &signal);
    if result.as_ref().is_ok_and(|s| s.terminal_lost) {
        // Its drop would show the cursor on a terminal that is gone and report the failure
        // on a standard error gone with it (a panic): there is nothing left to restore.
        std::mem::forget(terminal);
    }
    // The recording and its event log first: whatever the terminal does next (it may be
    // gone, and writing to it fail), what was recorded is kept.
    let closed = app.session.close();
    let _ = crossterm::execute!(stdout(), DisableMouseCapture, DisableBracketedPaste);
    let _ = ratatui::try_restore();
    if let Err(e) = closed {
        say_error(&format!("error: the recording was not closed: {e}"));
    }
    result
}

/// A line on standard error that cannot panic: when the terminal has gone, so has the
/// console's standard error, and `eprintln!` would abort the way out.
pub fn say_error(line: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// The signal a lost terminal counts as: a hang-up (exit status 129).
pub const HANGUP: i32 = 1;

/// The terminal's input events, read on their own thread (see the module's doc); the
/// channel closes after a read fails.
fn input_thread() -> Result<Receiver<std::io::Result<Event>>> {
    let (tx, rx) = sync_channel(4096);
    std::thread::Builder::new().name("tvc-input".into()).spawn(move || {
        loop {
            let next = event::read();
            let failed = next.is_err();
            if tx.send(next).is_err() || failed {
                break;
            }
        }
    })?;
    Ok(rx)
}

fn frame_loop<S: Driven>(
    terminal: &mut ratatui::DefaultTerminal,
    app: &mut App<S>,
    max_wall: Option<f64>,
    signal: &StopSignal,
) -> Result<RunStats> {
    let clock = tvc_faces::clock::SystemClock::default();
    let input = input_thread()?;
    let cpu0 = tvc_core::pacing::process_cpu_seconds();
    let sim0 = app.session.time();
    let frame = 1.0 / FRAME_RATE;
    let mut stats = RunStats::default();
    let (mut fps_frames, mut fps_since) = (0u32, clock.now());
    while !app.quit {
        let start = clock.now();
        if max_wall.is_some_and(|m| start >= m) {
            break;
        }
        if let Some(sig) = signal.received() {
            stats.signal = Some(sig);
            break;
        }
        let report = app.session.advance(&clock, 0.6 * frame);
        app.follow_replies();
        stats.worst_lag = stats.worst_lag.max(report.lag);
        // A draw that fails is a terminal gone: a hang-up.
        if terminal.draw(|f| app.draw(f)).is_err() {
            stats.signal = Some(HANGUP);
            stats.terminal_lost = true;
            break;
        }
        stats.frames += 1;
        fps_frames += 1;
        if clock.now() - fps_since >= 1.0 {
            app.fps = f64::from(fps_frames) / (clock.now() - fps_since);
            (fps_frames, fps_since) = (0, clock.now());
        }
        // Input until the next frame is due, then whatever is still pending (a long typed
        // burst is taken whole, not a frame's worth at a time).
        let mut taken = 0usize;
        loop {
            let left = (frame - (clock.now() - start)).max(0.0);
            if taken >= 100_000 {
                break;
            }
            let next = match input.recv_timeout(Duration::from_secs_f64(left)) {
                Ok(Ok(next)) => next,
                Err(RecvTimeoutError::Timeout) => break,
                // The terminal's input failed or has gone: a hang-up.
                Ok(Err(_)) | Err(RecvTimeoutError::Disconnected) => {
                    stats.signal = Some(HANGUP);
                    stats.terminal_lost = true;
                    app.quit = true;
                    break;
                }
            };
            taken += 1;
            match next {
                Event::Key(k) if k.kind == event::KeyEventKind::Press => app.on_key(k),
                Event::Paste(text) => app.on_paste(&text),
                Event::Mouse(m) => {
                    if let Some(a) = app.mouse_action(m) {
                        app.apply(a);
                    }
                }
                _ => {}
            }
            if app.quit {
                break;
            }
        }
    }
    stats.wall = clock.now();
    stats.simulated = app.session.time() - sim0;
    stats.overruns = app.session.overruns();
    stats.cpu = tvc_core::pacing::process_cpu_seconds() - cpu0;
    Ok(stats)
}
