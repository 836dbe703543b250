//! `tvc-gui`: the desktop operator console.
//!
//! `tvc-gui` opens on the configuration used last (the embedded `flight` the first time);
//! `tvc-gui --config pqm1` on another embedded configuration or a parameter file;
//! `tvc-gui SCENARIO.toml` on a scenario; `tvc-gui --connect HOST:PORT` (with the token in
//! `TVC_TOKEN` or `--token`) on a session served by `tvc serve`;
//! `tvc-gui --render SCENARIO.toml --at T --out FILE.png` draws the window at simulated
//! time T on the CPU, with no display.

use std::process::ExitCode;

use clap::Parser;
use tvc_core::Session;
use tvc_faces::args::OpenArgs;
use tvc_faces::clock::SystemClock;
use tvc_gui::{ConsoleApp, Prefs};

#[derive(Debug, Parser)]
#[command(name = "tvc-gui", version, about = "Titan IV SRMU thrust vector control: desktop operator console")]
struct Cli {
    #[command(flatten)]
    open: OpenArgs,
    #[command(flatten)]
    render: tvc_gui::render::RenderArgs,
    /// Open on the workbench with this layout (a built-in one: tracking, flexseal
    /// hysteresis, eight charts, XY and spectrum; or one saved, or a layout file).
    #[arg(long, value_name = "LAYOUT")]
    workbench: Option<String>,
}

/// The layout `--workbench` names: a built-in or saved one by name, else a file.
fn layout_named(name: &str, saved: &[tvc_gui::workbench::Layout]) -> Result<tvc_gui::workbench::Layout, String> {
    let known =
        tvc_gui::workbench::built_in_layouts().into_iter().chain(saved.iter().cloned()).find(|l| l.name == name);
    match known {
        Some(l) => Ok(l),
        None if std::path::Path::new(name).is_file() => tvc_gui::workbench::import_layout(std::path::Path::new(name)),
        None => {
            let names: Vec<String> = tvc_gui::workbench::built_in_layouts().into_iter().map(|l| l.name).collect();
            Err(format!("--workbench {name}: no such layout or file (built in: {})", names.join("; ")))
        }
    }
}

/// The session the command line names, its lesson runs kept in the training records.
fn session_for(cli: &Cli, remembered: &str) -> Result<(Session, String), String> {
    let (mut session, name) = cli.open.open(remembered).map_err(|e| e.to_string())?;
    cli.open.keep_records(&mut session).map_err(|e| format!("--records: {e}"))?;
    Ok((session, name))
}

/// `--render`: the window at a simulated time as a PNG, no window opened.
fn render(cli: &Cli, scenario: &std::path::Path) -> ExitCode {
    let (Some(at), Some(out)) = (cli.render.at, &cli.render.out) else {
        eprintln!("error: --render needs --at T and --out FILE.png");
        return ExitCode::from(2);
    };
    if cli.open.connect.is_some() || cli.open.scenario.is_some() || cli.open.config.is_some() {
        eprintln!("error: --render opens its own scenario; it takes no --connect, --config or scenario");
        return ExitCode::from(2);
    }
    // `--workbench LAYOUT` draws that layout on the workbench tab (and opens on it).
    let layout = match cli.workbench.as_deref().map(|name| layout_named(name, &[])).transpose() {
        Ok(l) => l,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let tab = if layout.is_some() { tvc_gui::Tab::Workbench } else { cli.render.tab };
    let shot = tvc_gui::render::Shot {
        scenario,
        at,
        size: cli.render.size,
        tab,
        answer: cli.open.answer,
        seed: cli.open.seed.unwrap_or(1),
        set: &cli.open.set,
        layout,
    };
    match tvc_gui::render::run(&shot, out) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(scenario) = &cli.render.render {
        return render(&cli, scenario);
    }
    // Attach before a window opens, and fail on a refusal or a bad file with its message.
    let remote = match cli.open.attach() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    // What is named is read, and a lesson's records store opened, before the window opens.
    if remote.is_none() {
        let checked = cli.open.open("flight").map_err(|e| e.to_string()).and_then(|(s, _)| {
            if s.lesson().is_some() {
                tvc_records::Store::open(&cli.open.records_target()).map_err(|e| format!("--records: {e}"))?;
            }
            Ok(())
        });
        if let Err(e) = checked {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    }
    // A campaign's result is read before the window opens, and its bad file named.
    let campaign = match cli.open.campaign() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: --campaign: {e}");
            return ExitCode::from(2);
        }
    };
    // A layout file is read before the window opens; a saved layout's name is looked up in
    // the preferences the window opens with.
    if let Some(name) = &cli.workbench
        && (name.contains('/') || name.ends_with(".json"))
        && let Err(e) = layout_named(name, &[])
    {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Glow,
        viewport: egui::ViewportBuilder::default().with_title("TVC console").with_inner_size([1400.0, 900.0]),
        ..eframe::NativeOptions::default()
    };
    let stats = cli.open.stats.clone();
    let result = eframe::run_native(
        "tvc-gui",
        options,
        Box::new(move |cc| {
            tvc_gui::app::install_fonts(&cc.egui_ctx);
            let mut prefs: Prefs =
                cc.storage.and_then(|s| eframe::get_value(s, tvc_gui::console::PREFS_KEY)).unwrap_or_default();
            if let Some(remote) = remote {
                let mut app = ConsoleApp::new(remote, Box::new(SystemClock::default()), prefs);
                app.set_quit_after(cli.open.quit_after);
                app.set_stats_path(stats);
                return Ok(Box::new(app));
            }
            let (session, name) = session_for(&cli, &prefs.config).or_else(|_| session_for(&cli, "flight"))?;
            prefs.config = name;
            let saved = prefs.layouts.clone();
            let mut app = ConsoleApp::new(session, Box::new(SystemClock::default()), prefs);
            // The records tab reads the store this console writes its lesson runs to.
            match tvc_gui::records::RecordsView::open(&cli.open.records_target()) {
                Ok(view) => app = app.with_records(view),
                Err(e) => eprintln!("the records tab is off: {e}"),
            }
            app.set_quit_after(cli.open.quit_after);
            app.set_stats_path(stats);
            if let Some(name) = &cli.workbench {
                let layout = layout_named(name, &saved)?;
                app.set_tab(tvc_gui::Tab::Workbench);
                app.workbench_mut().load_layout(&layout);
            }
            if let Some(view) = campaign {
                app = app.with_campaign(view)?;
            }
            Ok(Box::new(app))
        }),
    );
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: the window could not be opened: {e}");
            ExitCode::from(1)
        }
    }
}
