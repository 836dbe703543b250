//! Soak: `cargo run --release -p tvc-tui --example soak -- [HOURS]` runs the terminal
//! console's session for HOURS (8 by default) of simulated time as fast as it goes, with the
//! charts drawn once a simulated second into an off-screen terminal, a square-wave pitch
//! command raising and clearing alarms on every edge, a yaw sine, an operator acknowledging
//! every minute and the automatic rewind points kept. It prints the resident memory, the
//! chart history's memory and the log's length each simulated hour: memory must stay flat.

use ratatui::Terminal;
use ratatui::backend::TestBackend;
use tvc_core::Session;
use tvc_core::{ControllerKind, EngineConfig, Params};
use tvc_tui::console::App;

fn rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("VmRSS:")).map(str::to_string))
        .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse::<f64>().ok()))
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn main() {
    let hours: f64 = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(8.0);
    let p = Params::embedded("flight").expect("flight");
    let mut app = App::new(Session::new(EngineConfig::new(p).controller(ControllerKind::Flcu)));
    for line in ["square pitch 1 0.1", "sine yaw 0.5 0.2"] {
        app.session.run_line(line).expect("command");
    }
    let mut terminal = Terminal::new(TestBackend::new(140, 45)).expect("terminal");
    let wall = std::time::Instant::now();
    println!(
        "| simulated (h) | wall (s) | resident (MB) | chart history (MB) | event log (lines) | alarm risings kept |"
    );
    println!("|---|---|---|---|---|---|");
    let end = hours * 3600.0;
    let mut next_report = 0.0;
    while app.session.engine().time() < end - 1e-9 {
        let t = app.session.engine().time();
        if t >= next_report - 1e-9 {
            let e = app.session.engine();
            println!(
                "| {:.0} | {:.0} | {:.1} | {:.1} | {} | {} |",
                t / 3600.0,
                wall.elapsed().as_secs_f64(),
                rss_mb(),
                app.session.history().memory_used() as f64 / 1e6,
                e.event_log().len(),
                e.alarms().history().len()
            );
            next_report += 3600.0;
        }
        app.session.run_headless((t + 1.0).min(end)).expect("run");
        terminal.draw(|f| app.draw(f)).expect("draw");
        if (app.session.engine().time() % 60.0) < 1.0 - 1e-9 {
            app.session.run_line("ack").expect("ack");
        }
    }
    let e = app.session.engine();
    println!(
        "| {:.0} | {:.0} | {:.1} | {:.1} | {} | {} |",
        e.time() / 3600.0,
        wall.elapsed().as_secs_f64(),
        rss_mb(),
        app.session.history().memory_used() as f64 / 1e6,
        e.event_log().len(),
        e.alarms().history().len()
    );
    println!(
        "\n{:.0} s simulated in {:.0} s wall ({:.0}× real time), {} rewind points",
        e.time(),
        wall.elapsed().as_secs_f64(),
        e.time() / wall.elapsed().as_secs_f64(),
        app.session.rewind_points().count()
    );
}
