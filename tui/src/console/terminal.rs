//! The console in a real terminal: raw mode, alternate screen, mouse; a frame loop at 30
//! frames per second that steps the session's pacer between draws. The terminal is restored
//! on quit, on Ctrl-C (a key in raw mode) and on a panic.

use std::io::stdout;
use std::time::{Duration, Instant};

use anyhow::Result;
use crossterm::event::{self, DisableMouseCapture, EnableMouseCapture, Event};
use tvc_core::sim::pacing::WallClock;

use super::App;

/// Frames per second the loop aims at (a little above 30 so that scheduling jitter keeps it
/// at 30 or more).
pub const FRAME_RATE: f64 = 32.0;

/// The wall clock handed to the core's pacer.
pub struct Monotonic(pub Instant);

impl WallClock for Monotonic {
    fn now(&self) -> f64 {
        self.0.elapsed().as_secs_f64()
    }
}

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
pub fn run(app: &mut App, max_wall: Option<f64>) -> Result<RunStats> {
    let mut terminal = ratatui::init();
    crossterm::execute!(stdout(), EnableMouseCapture)?;
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let _ = crossterm::execute!(stdout(), DisableMouseCapture);
        previous(info);
    }));
    let result = frame_loop(&mut terminal, app, max_wall);
    let _ = crossterm::execute!(stdout(), DisableMouseCapture);
    ratatui::restore();
    result
}

fn frame_loop(terminal: &mut ratatui::DefaultTerminal, app: &mut App, max_wall: Option<f64>) -> Result<RunStats> {
    let clock = Monotonic(Instant::now());
    let cpu0 = tvc_core::sim::pacing::process_cpu_seconds();
    let sim0 = app.session.engine().time();
    let frame = 1.0 / FRAME_RATE;
    let mut stats = RunStats::default();
    let (mut fps_frames, mut fps_since) = (0u32, clock.now());
    while !app.quit {
        let start = clock.now();
        if max_wall.is_some_and(|m| start >= m) {
            break;
        }
        let report = app.session.tick(&clock, 0.6 * frame);
        stats.worst_lag = stats.worst_lag.max(report.lag);
        terminal.draw(|f| app.draw(f))?;
        stats.frames += 1;
        fps_frames += 1;
        if clock.now() - fps_since >= 1.0 {
            app.fps = f64::from(fps_frames) / (clock.now() - fps_since);
            (fps_frames, fps_since) = (0, clock.now());
        }
        // Input until the next frame is due.
        loop {
            let left = frame - (clock.now() - start);
            if left <= 0.0 || !event::poll(Duration::from_secs_f64(left))? {
                break;
            }
            match event::read()? {
                Event::Key(k) if k.kind == event::KeyEventKind::Press => app.on_key(k),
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
    stats.simulated = app.session.engine().time() - sim0;
    stats.overruns = app.session.pacer().overruns();
    stats.cpu = tvc_core::sim::pacing::process_cpu_seconds() - cpu0;
    Ok(stats)
}
