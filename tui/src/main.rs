//! `tvc`: the TVC simulator's command line.
//!
//! `tvc run SCENARIO.toml --csv OUT.csv` runs a scenario headless, as fast as possible (or
//! in pace with the wall clock with `--rate`), and prints a summary with the speed in
//! simulated seconds per wall second.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use tvc_core::Opening;
use tvc_core::Scheme;
use tvc_core::analysis::window::Window;
use tvc_core::pacing::{Pacer, Rate, WallClock};
use tvc_core::params::EMBEDDED;
use tvc_core::{ControllerKind, Engine, Halt, Params, Scenario};
use tvc_faces::clock::SystemClock;

#[derive(Debug, Parser)]
#[command(
    name = "tvc",
    version,
    about = "Titan IV SRMU thrust vector control simulator",
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(flatten)]
    open: tvc_faces::args::OpenArgs,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scenario headless as fast as possible and print a summary.
    Run {
        /// Scenario file (TOML).
        #[arg(required_unless_present = "all")]
        scenario: Option<PathBuf>,
        /// Run every scenario of this folder instead, in parallel, and print a table.
        #[arg(long, conflicts_with_all = ["scenario", "csv", "rate"])]
        all: Option<PathBuf>,
        /// Threads for `--all`, 1 to 256 (default: every core; never more than the files).
        #[arg(long, requires = "all", value_parser = clap::value_parser!(u16).range(1..=256))]
        jobs: Option<u16>,
        /// With `--all`: write each lesson's debrief (markdown and PNG charts) into this folder.
        #[arg(long, requires = "all")]
        debrief: Option<PathBuf>,
        /// Record telemetry to this file: CSV, or MCAP when it ends in `.mcap`.
        #[arg(long, visible_alias = "record", value_name = "FILE")]
        csv: Option<PathBuf>,
        /// Override the scenario's duration, s.
        #[arg(long)]
        duration: Option<f64>,
        /// Override the integration step, s.
        #[arg(long)]
        dt: Option<f64>,
        /// Override the integration scheme: rk4-foh (the default, at 200 µs), rk4 (the
        /// thesis' engine, at 50 µs or up to 100 µs), heun, heun-foh (docs/accuracy.md).
        #[arg(long)]
        scheme: Option<String>,
        /// Follow the wall clock at this rate (1 = real time, 0.1 = slow motion) instead of
        /// running as fast as possible.
        #[arg(long)]
        rate: Option<f64>,
        /// Print the metrics of this window per axis, `T0..T1` s (as 4..8): peak and RMS
        /// position error, peak rate, peak current, minimum supply pressure, time at the
        /// spool stops.
        #[arg(long, value_name = "T0..T1")]
        metrics: Option<tvc_core::analysis::window::Window>,
        /// How the summary and metrics are written: text, or json (for scripts; the
        /// summary goes to standard error).
        #[arg(long, value_enum, default_value = "text", requires = "metrics")]
        format: OutputFormat,
        /// Set a field of the scenario (`duration=12`, `events[1].amplitude=0.5`) or of its
        /// configuration (`params.supply.hpu.max_flow=300`) for this run; repeat for more.
        /// Checked as the file is: an error names the file, the field and the limit.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<tvc_core::Override>,
        /// Where a lesson's run is recorded, and whose it is.
        #[command(flatten)]
        records: RecordArgs,
    },
    /// Linear analysis, nonlinear frequency response and requirement checks, as markdown.
    Analyze {
        /// Configuration: an embedded name or a parameter file.
        #[arg(long, default_value = "flight")]
        config: String,
        /// Only this controller (ilcu, flcu, feedback_linearized); all three by default.
        #[arg(long)]
        controller: Option<String>,
        /// Write Bode plots, step responses and frequency responses (SVG) into this folder.
        #[arg(long)]
        plots: Option<PathBuf>,
        /// Write the analysed open loops as state-space models (JSON) to this file.
        #[arg(long)]
        export_linear: Option<PathBuf>,
        /// Instead: disperse the uncertain plant parameters over N samples (on every core) and
        /// print the margins', bandwidths' and step criteria's distributions; histograms and
        /// the closed-loop envelope go to --plots (default `dispersion-plots`).
        #[arg(long, value_name = "N")]
        dispersion: Option<usize>,
        /// Seed of the dispersion's samples (the same seed draws the same samples).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Ranges file of the dispersion (default: the embedded `assets/dispersion.toml`).
        #[arg(long)]
        ranges: Option<PathBuf>,
        /// Analyse with this servovalve on fewer torque motors, `AXIS=N` (tilt=1): the
        /// degraded system beside the healthy one.
        #[arg(long, value_name = "AXIS=N", conflicts_with = "dispersion")]
        torque_motors: Option<String>,
        /// Analyse on this supply (hpu, ghu, ghu_accumulator) beside the configuration's own.
        #[arg(long, value_name = "KIND", conflicts_with = "dispersion")]
        supply: Option<String>,
        /// Analyse with this pump failed (a feeds tilt, b rock; the selector valve puts its
        /// actuator on the other) beside the healthy system.
        #[arg(long, value_name = "a|b", conflicts_with = "dispersion")]
        pump_failed: Option<String>,
        /// Set a field of the configuration for this analysis (`params.supply.hpu.max_flow=300`,
        /// `params.flexseal.stiffness=…`); repeat for more. Checked as the file is.
        #[arg(long = "set", value_name = "params.PATH=VALUE")]
        set: Vec<tvc_core::Override>,
    },
    /// Re-run a saved session headless: compared with a recording made while it ran
    /// (`--against`: prints "identical" or the first row and column that differ, exit status
    /// 1), or, for a saved lesson run, graded again: every attempt it kept, and the one the
    /// lesson grades (exit status 1 on a fail). First it says what the run is: "official,
    /// unchanged" (signed by a station), "edited: not an official grade" (exit status 3) or
    /// "practice: unsigned".
    Replay {
        /// The session saved with `save FILE.toml` (or by `tvc serve`).
        session: PathBuf,
        /// The CSV recorded during it.
        #[arg(long)]
        against: Option<PathBuf>,
        /// A station's public key file to trust (repeatable); without it, the
        /// `station.key.pub` kept beside the server's data above the run.
        #[arg(long, value_name = "FILE")]
        station_key: Vec<PathBuf>,
    },
    /// Check lessons before they ship: each graded with its model answer, a human-paced
    /// answer (docs/assumptions.md), no action and generic gaming strategies, and its
    /// trainee-visible texts read for a failure's schedule; exit status 1 when one grades
    /// wrongly or gives the schedule away.
    Lint {
        /// Lesson files (TOML).
        #[arg(required = true)]
        lessons: Vec<PathBuf>,
    },
    /// Serve live sessions to consoles over the network: one per trainee, paced at real
    /// time, recorded, graded and debriefed here; consoles attach with `--connect`.
    Serve(tvc_tui::serve::ServeArgs),
    /// The training records: runs, a trainee's history, a lesson's statistics, verify,
    /// export (CSV, xAPI, a learning record store), forget, a curriculum's standing.
    Records(tvc_tui::records::RecordsArgs),
    /// List the embedded configurations.
    Configs,
    /// Draw the console's screen at a simulated time, headless: text, ANSI or SVG; or check
    /// a folder of such snapshots against fresh renders.
    Render(tvc_tui::render::RenderArgs),
    /// Compare two recordings: the largest differences, a window's metrics side by side,
    /// the traces overlaid in a PNG.
    Compare(tvc_tui::compare::CompareArgs),
    /// Run a scenario over a grid (or a random design) of `--set` values, in parallel: each
    /// run's figures (the window metrics, time beyond ±0.23°, on the flow limit, each step's
    /// overshoot, rise and settling, the alarms) in one table, and a plot of chosen figures.
    Sweep(tvc_tui::sweep::SweepArgs),
    /// The fault analyzer: every malfunction (or a list) at every moment of a grid on a
    /// manoeuvre, each run beside its healthy twin, as an FMEA worksheet (markdown, CSV) and
    /// a heatmap; `--shard K/N` for a job array, `tvc campaign merge` to join the shards.
    Campaign(tvc_tui::campaign::CampaignArgs),
    /// Turn an MCAP recording into the CSV of telemetry.md, byte for byte what recording to
    /// CSV gives.
    Export {
        /// The MCAP recording (`tvc run --record RUN.mcap`, or `record RUN.mcap` in a console).
        recording: PathBuf,
        /// Write the CSV here (standard output without it).
        #[arg(long, value_name = "OUT.csv")]
        csv: Option<PathBuf>,
        /// Only the rows from this simulated time, s (read through the file's chunk
        /// indexes: the middle of a long recording without reading what comes before).
        #[arg(long, value_name = "S")]
        from: Option<f64>,
        /// Only the rows up to this simulated time, s.
        #[arg(long, value_name = "S")]
        to: Option<f64>,
    },
}

use tvc_tui::signals::StopSignal;
use tvc_tui::{analyze, console};

/// Open the terminal console: flight, FLCU, two HPUs unless a configuration or scenario says.
fn console(args: &tvc_faces::args::OpenArgs) -> ExitCode {
    let (quit_after, stats) = (args.quit_after, args.stats.as_deref());
    match args.attach() {
        Ok(Some(remote)) => {
            // The class view's records (h) read the store named, the station's shared one.
            let app = console::App::new(remote).with_records(args.records_target());
            return run_console(app, quit_after, stats);
        }
        Ok(None) => {}
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    }
    let mut session = match args.open("flight") {
        Ok((session, _)) => session,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if let Err(e) = args.keep_records(&mut session) {
        eprintln!("error: --records: {e}");
        return ExitCode::from(2);
    }
    match args.campaign() {
        Ok(None) => run_console(console::App::new(session), quit_after, stats),
        Ok(Some(view)) => match console::App::new(session).with_campaign(view) {
            Ok(app) => run_console(app, quit_after, stats),
            Err(e) => {
                eprintln!("error: --campaign: {e}");
                ExitCode::from(2)
            }
        },
        Err(e) => {
            eprintln!("error: --campaign: {e}");
            ExitCode::from(2)
        }
    }
}

/// `tvc export REC.mcap --csv OUT.csv [--from S] [--to S]`.
fn export(recording: &std::path::Path, csv: Option<&std::path::Path>, window: (Option<f64>, Option<f64>)) -> ExitCode {
    let read = match window {
        (None, None) => tvc_core::telemetry::read_mcap(recording),
        (from, to) => {
            let (from, to) = (from.unwrap_or(f64::NEG_INFINITY), to.unwrap_or(f64::INFINITY));
            if from.is_nan() || to.is_nan() || from > to {
                eprintln!("error: --from {from} --to {to}: the window's start comes before its end");
                return ExitCode::from(2);
            }
            tvc_core::telemetry::read_mcap_window(recording, from, to).map(|rows| (rows, false))
        }
    };
    let (rows, cut_short) = match read {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if cut_short {
        eprintln!(
            "{}: the recording ends without its summary (the program stopped while recording); {} whole rows read",
            recording.display(),
            rows.len()
        );
    }
    let written = match csv {
        Some(path) => std::fs::File::create(path).and_then(|f| {
            let mut w = std::io::BufWriter::new(f);
            tvc_core::telemetry::write_csv(&rows, &mut w)?;
            std::io::Write::flush(&mut w)
        }),
        None => tvc_core::telemetry::write_csv(&rows, &mut std::io::stdout().lock()),
    };
    match written {
        Ok(()) => {
            if let Some(path) = csv {
                eprintln!("{} rows to {}", rows.len(), path.display());
            }
            ExitCode::SUCCESS
        }
        // A reader that stops early (`| head`) is not an error of the export's.
        Err(e) if csv.is_none() && e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}: {e}", csv.map_or_else(|| "standard output".into(), |p| p.display().to_string()));
            ExitCode::from(1)
        }
    }
}

/// How `tvc run --metrics` and `tvc compare` write their figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum OutputFormat {
    /// A summary and markdown tables.
    Text,
    /// One JSON object, for scripts.
    Json,
}

/// Run a console on its seat until it quits; its exit status.
fn run_console<S: tvc_faces::Driven>(
    mut app: console::App<S>,
    quit_after: Option<f64>,
    stats: Option<&std::path::Path>,
) -> ExitCode {
    // Standard error may have gone with the terminal: nothing here may panic writing to it.
    let say = console::terminal::say_error;
    match console::terminal::run(&mut app, quit_after) {
        Ok(s) => {
            if let Some(path) = stats
                && let Err(e) = std::fs::write(path, format!("{s}\n"))
            {
                say(&format!("error: writing {}: {e}", path.display()));
            }
            match s.signal {
                Some(_) if s.terminal_lost => {
                    say("the terminal went away: a hang-up; recording and event log closed");
                    ExitCode::from(129)
                }
                Some(sig) => {
                    say(&format!("stopped by signal {sig}: terminal restored, recording closed"));
                    ExitCode::from(u8::try_from(128 + sig).unwrap_or(1))
                }
                None => ExitCode::SUCCESS,
            }
        }
        Err(e) => {
            say(&format!("error: {e:#}"));
            ExitCode::from(1)
        }
    }
}

/// The configuration `--config` names, with `--set params.…` overrides.
fn configured((config, set): &(String, Vec<tvc_core::Override>)) -> anyhow::Result<Params> {
    let Opening::Config { params, .. } = Opening::resolve_with(Some(config), None, config, set)? else {
        unreachable!("no scenario was named")
    };
    Ok(*params)
}

fn analyze_command(
    config: &(String, Vec<tvc_core::Override>),
    controller: Option<&str>,
    plots: Option<&std::path::Path>,
    export: Option<&std::path::Path>,
    faults: &analyze::Faults,
) -> anyhow::Result<()> {
    let params = configured(config)?;
    let only = match controller {
        None => None,
        Some(name) => match ControllerKind::from_name(name) {
            Some(k) if ControllerKind::LOOP_CLOSURE.contains(&k) => Some(k),
            _ => anyhow::bail!("--controller {name}: choose ilcu, flcu or feedback_linearized"),
        },
    };
    if !faults.is_healthy() {
        let healthy = analyze::analyze(&params, only)?;
        let degraded = analyze::analyze_degraded(&params, only, faults, &mut |_, _, _| {})?;
        print!("{}", analyze::degraded_markdown(&healthy, &degraded));
        if let Some(dir) = plots {
            for f in analyze::write_degraded_plots(&healthy, &degraded, dir)? {
                eprintln!("wrote {}", f.display());
            }
        }
        if let Some(file) = export {
            std::fs::write(file, analyze::export_linear(&degraded)?)?;
            eprintln!("wrote {}", file.display());
        }
        return Ok(());
    }
    let a = analyze::analyze(&params, only)?;
    print!("{}", analyze::markdown(&a));
    if let Some(dir) = plots {
        for f in analyze::write_plots(&a, dir)? {
            eprintln!("wrote {}", f.display());
        }
    }
    if let Some(file) = export {
        std::fs::write(file, analyze::export_linear(&a)?)?;
        eprintln!("wrote {}", file.display());
    }
    Ok(())
}

fn dispersion_command(
    config: &(String, Vec<tvc_core::Override>),
    controller: Option<&str>,
    plots: Option<&std::path::Path>,
    n: usize,
    seed: u64,
    ranges: Option<&std::path::Path>,
) -> anyhow::Result<()> {
    anyhow::ensure!((1..=100_000).contains(&n), "--dispersion {n}: between 1 and 100000 samples");
    let params = configured(config)?;
    let controllers: Vec<ControllerKind> = match controller {
        None => ControllerKind::LOOP_CLOSURE.to_vec(),
        Some(name) => match ControllerKind::from_name(name) {
            Some(k) if ControllerKind::LOOP_CLOSURE.contains(&k) => vec![k],
            _ => anyhow::bail!("--controller {name}: choose ilcu, flcu or feedback_linearized"),
        },
    };
    let ranges_file = ranges;
    let (ranges, ranges_name) = match ranges {
        Some(path) => (tvc_core::analysis::dispersion::Ranges::load(path)?, path.display().to_string()),
        None => (tvc_core::analysis::dispersion::Ranges::embedded(), "assets/dispersion.toml".to_string()),
    };
    let started = std::time::Instant::now();
    let plan = tvc_core::analysis::dispersion::Plan {
        nominal: &params,
        ranges: &ranges,
        samples: n,
        seed,
        controllers: &controllers,
    };
    let d = tvc_tui::dispersion::run(&plan, ranges_file)?;
    print!("{}", tvc_tui::dispersion::markdown(&d, &ranges_name));
    println!("\n{n} samples in {:.1} s on {} threads.", started.elapsed().as_secs_f64(), rayon::current_num_threads());
    let dir = plots.map_or_else(|| std::path::PathBuf::from("dispersion-plots"), std::path::Path::to_path_buf);
    for f in tvc_tui::dispersion::write_plots(&d, &dir)? {
        eprintln!("wrote {}", f.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let Some(command) = cli.command else {
        return console(&cli.open);
    };
    match command {
        Command::Run { all: Some(dir), jobs, debrief, .. } => run_all(&dir, jobs.map(usize::from), debrief.as_deref()),
        Command::Run {
            scenario: Some(scenario),
            csv,
            duration,
            dt,
            scheme,
            rate,
            metrics,
            format,
            set,
            records,
            ..
        } => run(&scenario, &set, csv, (duration, dt, scheme), rate, metrics.map(|w| (w, format)), &records),
        Command::Run { .. } => {
            eprintln!("error: tvc run needs a SCENARIO.toml or --all DIR");
            ExitCode::from(2)
        }
        Command::Analyze { config, controller, plots, dispersion: Some(n), seed, ranges, set, .. } => status(
            dispersion_command(&(config, set), controller.as_deref(), plots.as_deref(), n, seed, ranges.as_deref()),
            2,
        ),
        Command::Analyze {
            config, controller, plots, export_linear, torque_motors, supply, pump_failed, set, ..
        } => {
            let faults =
                match analyze::parse_faults(torque_motors.as_deref(), supply.as_deref(), pump_failed.as_deref()) {
                    Ok(f) => f,
                    Err(e) => {
                        eprintln!("error: {e}");
                        return ExitCode::from(2);
                    }
                };
            status(
                analyze_command(
                    &(config, set),
                    controller.as_deref(),
                    plots.as_deref(),
                    export_linear.as_deref(),
                    &faults,
                ),
                2,
            )
        }
        Command::Replay { session, against, station_key } => replay(&session, against, &station_key),
        Command::Records(a) => {
            let mut out = String::new();
            let done = tvc_tui::records::run(&a, &mut out);
            // A reader that stops early (`| head`) loses the rest, not the status.
            let _ = std::io::Write::write_all(&mut std::io::stdout(), out.as_bytes());
            status(done, 1)
        }
        Command::Serve(a) => match tvc_tui::serve::run(&a) {
            // A file of the run that failed outranks how it was stopped: the run is not whole.
            Ok(served) if !served.failures.is_empty() => {
                eprintln!("tvc serve: {} of this run's writes failed (each said above)", served.failures.len());
                ExitCode::from(4)
            }
            Ok(tvc_tui::serve::Served { signal: None, .. }) => ExitCode::SUCCESS,
            Ok(tvc_tui::serve::Served { signal: Some(sig), .. }) => {
                ExitCode::from(u8::try_from(128 + sig).unwrap_or(1))
            }
            Err(e) => {
                eprintln!("error: {e:#}");
                ExitCode::from(2)
            }
        },
        Command::Export { recording, csv, from, to } => export(&recording, csv.as_deref(), (from, to)),
        Command::Lint { lessons } => lint(&lessons),
        Command::Campaign(a) => status(tvc_tui::campaign::run(&a), 2),
        Command::Sweep(a) => status(tvc_tui::sweep::run(&a), 2),
        Command::Compare(a) => status(tvc_tui::compare::run(&a), 2),
        Command::Render(a) => match tvc_tui::render::run(&a) {
            Ok(true) => ExitCode::SUCCESS,
            Ok(false) => ExitCode::from(1),
            Err(e) => {
                eprintln!("error: {e:#}");
                ExitCode::from(2)
            }
        },
        Command::Configs => {
            for (name, _) in EMBEDDED {
                match Params::embedded(name) {
                    Ok(p) => println!("{name:12} {}", p.description),
                    Err(e) => println!("{name:12} INVALID: {e}"),
                }
            }
            ExitCode::SUCCESS
        }
    }
}

use tvc_tui::records::RecordArgs;

/// Success, or the error said (with its causes) and the exit status `failure`.
fn status(done: anyhow::Result<()>, failure: u8) -> ExitCode {
    match done {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(failure)
        }
    }
}

/// `tvc replay SESSION [--against RECORDING] [--station-key KEY…]`: whether the run is the
/// station's as signed, then its regrade or its comparison with a recording.
fn replay(session: &Path, against: Option<PathBuf>, station_key: &[PathBuf]) -> ExitCode {
    let scenario = match Scenario::load(session) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let mut trusted = Vec::new();
    for f in station_key {
        match std::fs::read_to_string(f).map_err(|e| e.to_string()).and_then(|t| tvc_net::signing::public_key(&t)) {
            Ok(k) => trusted.push(k),
            Err(e) => {
                eprintln!("error: --station-key {}: {e}", f.display());
                return ExitCode::from(2);
            }
        }
    }
    if station_key.is_empty() {
        trusted = tvc_net::signing::trusted_beside(session);
    }
    let standing = tvc_net::signing::standing(session, &trusted);
    println!("{}: {standing}", session.display());
    let code = match against {
        None => regrade(&scenario),
        Some(against) => match tvc_core::replay::compare(&scenario, &against) {
            Ok(c @ tvc_core::replay::Comparison::Identical { .. }) => {
                println!("{c}");
                ExitCode::SUCCESS
            }
            Ok(c) => {
                println!("{c}");
                ExitCode::from(1)
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
    };
    // An edited run is no grade, whatever it replays to.
    if matches!(standing, tvc_net::signing::Standing::Edited { .. }) { ExitCode::from(3) } else { code }
}

/// `tvc lint LESSON.toml…`: each lesson's runs and grades; exit 1 when one is wrong.
fn lint(files: &[PathBuf]) -> ExitCode {
    let mut worst = ExitCode::SUCCESS;
    for f in files {
        let scenario = match Scenario::load(f) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {e}");
                worst = ExitCode::from(2);
                continue;
            }
        };
        let Some(report) = tvc_core::lint::lint(&scenario) else {
            eprintln!("error: {}: not a lesson (it has no [lesson])", f.display());
            worst = ExitCode::from(2);
            continue;
        };
        println!("{}: {}", f.display(), report.table());
        if report.ok() {
            println!("{}: every run graded as it must\n", f.display());
        } else {
            println!("{}: NOT READY to ship\n", f.display());
            if worst == ExitCode::SUCCESS {
                worst = ExitCode::from(1);
            }
        }
    }
    worst
}

/// `tvc run --all DIR`: the table, the wall time and the cores used; exit 1 when a run failed.
fn run_all(dir: &std::path::Path, jobs: Option<usize>, debrief: Option<&std::path::Path>) -> ExitCode {
    let files = match tvc_tui::batch::scenario_files(dir) {
        Ok(f) if !f.is_empty() => f,
        Ok(_) => {
            eprintln!("error: {}: no scenario files (*.toml)", dir.display());
            return ExitCode::from(2);
        }
        Err(e) => {
            eprintln!("error: {}: {e}", dir.display());
            return ExitCode::from(2);
        }
    };
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    // As many threads as asked, but never more than there are files to run (what the
    // summary reports is what ran).
    let jobs = jobs.unwrap_or(cores).clamp(1, files.len());
    if let Some(d) = debrief
        && let Err(e) = std::fs::create_dir_all(d)
    {
        eprintln!("error: --debrief {}: {e}", d.display());
        return ExitCode::from(2);
    }
    let wall = Instant::now();
    let rows = tvc_tui::batch::run_all(&files, jobs, debrief);
    let elapsed = wall.elapsed().as_secs_f64();
    print!("{}", tvc_tui::batch::table(&rows));
    let simulated: f64 = rows.iter().flat_map(|r| r.run.iter().chain(&r.without_answer)).map(|r| r.simulated).sum();
    println!(
        "\n{} scenarios, {simulated:.1} s simulated in {elapsed:.2} s wall on {jobs} thread{} ({:.1}× real time)",
        rows.len(),
        if jobs == 1 { "" } else { "s" },
        simulated / elapsed.max(1e-9)
    );
    // A debrief asked for and not written is a failure of the run, said with its path
    // and cause, never a silent success.
    let unwritten: Vec<&String> =
        rows.iter().flat_map(|r| r.run.iter()).filter_map(|r| r.debrief.as_ref()?.as_ref().err()).collect();
    for e in &unwritten {
        eprintln!("error: debrief not written: {e}");
    }
    let unexpected = rows.iter().filter(|r| !r.as_expected()).count();
    if !unwritten.is_empty() {
        println!("{} debrief(s) not written", unwritten.len());
        ExitCode::from(1)
    } else if unexpected > 0 {
        println!("{unexpected} not as expected");
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// Run in pace with the wall clock at `rate`, in frames of 1/30 s; returns overruns and the
/// worst lag (s).
/// Simulated time between two looks at the stop signal in a free run, s (a few ms of wall).
const SIGNAL_SLICE: f64 = 0.5;

/// Simulated time the telemetry ring of a free `tvc run` holds, s: its slice many times over.
const RUN_RING: f64 = 8.0;

/// The rows of a `--metrics` window, taken from the engine's log as the run goes (the log
/// keeps the newest rows only).
struct Collect {
    window: Window,
    rows: Vec<[f64; 33]>,
    seen: u64,
}

impl Collect {
    fn new(window: Window) -> Self {
        Self { window, rows: Vec::new(), seen: 0 }
    }

    fn take(&mut self, engine: &Engine) {
        let ring = engine.telemetry();
        let w = self.window;
        self.rows.extend(ring.since(self.seen).filter(|s| s.t_s >= w.t0 && s.t_s <= w.t1).map(|s| s.values()));
        self.seen = ring.total();
    }
}

/// Run to `duration` as fast as possible, stopping early (with the signal's number) when a
/// signal arrives; slicing the run changes no step.
fn run_free(
    engine: &mut Engine,
    duration: f64,
    signal: &StopSignal,
    mut window: Option<&mut Collect>,
) -> Result<Option<i32>, Halt> {
    while engine.time() < duration - 0.5 * engine.dt() {
        if let Some(sig) = signal.received() {
            return Ok(Some(sig));
        }
        let r = engine.run_until((engine.time() + SIGNAL_SLICE).min(duration));
        if let Some(w) = window.as_deref_mut() {
            w.take(engine);
        }
        r?;
    }
    engine.run_until(duration)?;
    engine.log_final_sample();
    if let Some(w) = window {
        w.take(engine);
    }
    Ok(None)
}

fn run_paced(
    engine: &mut Engine,
    duration: f64,
    rate: f64,
    signal: &StopSignal,
    mut window: Option<&mut Collect>,
) -> Result<(u64, f64, Option<i32>), Halt> {
    let clock = SystemClock::default();
    let mut pacer = Pacer::new(Rate::Factor(rate));
    pacer.set_stop_time(Some(duration));
    let frame = 1.0 / 30.0;
    while engine.time() < duration - 0.5 * engine.dt() {
        if let Some(sig) = signal.received() {
            return Ok((pacer.overruns(), pacer.worst_lag(), Some(sig)));
        }
        let t0 = clock.now();
        let r = pacer.advance(engine, &clock, frame);
        if let Some(w) = window.as_deref_mut() {
            w.take(engine);
        }
        r?;
        engine.hand_over_recording(engine.time(), false);
        let spare = frame - (clock.now() - t0);
        if spare > 0.0 {
            std::thread::sleep(std::time::Duration::from_secs_f64(spare));
        }
    }
    engine.run_until(duration)?;
    engine.log_final_sample();
    if let Some(w) = window {
        w.take(engine);
    }
    Ok((pacer.overruns(), pacer.worst_lag(), None))
}

/// `tvc replay SAVED.toml` of a lesson run: the trainee's recorded actions graded again.
fn regrade(scenario: &Scenario) -> ExitCode {
    let Some(lesson) = &scenario.lesson else {
        eprintln!("error: {} is not a lesson run: compare it with a recording (--against FILE.csv)", scenario.name);
        return ExitCode::from(2);
    };
    let Some(r) = tvc_core::regrade::regrade(scenario) else { return ExitCode::from(2) };
    println!("lesson: {}: {}", lesson.title, r.headline());
    if let Some(h) = &r.halted {
        println!("  not graded: the run halted ({h})");
    }
    let many = r.attempts.len() > 1;
    for (i, a) in r.attempts.iter().enumerate() {
        if many {
            let graded = if i == r.graded { " — graded" } else { "" };
            let ended = if a.ended_by.is_empty() { String::new() } else { format!(", {}", a.ended_by) };
            let word = if a.passed { "passed" } else { "not passed" };
            println!("  attempt {} ({:.3}–{:.3} s{ended}): {word}{graded}", a.number, a.from, a.to);
        }
        let pad = if many { "    " } else { "  " };
        for c in &a.criteria {
            println!("{pad}{c}");
        }
        for f in &a.flags {
            println!("{pad}flagged: {f}");
        }
    }
    if r.passed { ExitCode::SUCCESS } else { ExitCode::from(1) }
}

/// Grade a lesson headless as a trainee's run of it (its operator events are the trainee's
/// actions) and print the grade, every criterion and every flag; returns the grade.
fn print_grade(
    title: &str,
    scenario: &Scenario,
    record: Option<tvc_tui::batch::RecordTo<'_>>,
) -> tvc_tui::batch::Grade {
    write_grade(title, scenario, record, &mut std::io::stdout())
}

/// [`print_grade`] to `out` (standard error when standard output holds JSON).
fn write_grade(
    title: &str,
    scenario: &Scenario,
    record: Option<tvc_tui::batch::RecordTo<'_>>,
    out: &mut dyn std::io::Write,
) -> tvc_tui::batch::Grade {
    let graded = tvc_tui::batch::run_scenario_recorded(scenario, None, record);
    let word = match graded.grade {
        tvc_tui::batch::Grade::Passed => "PASSED",
        tvc_tui::batch::Grade::Failed => "FAILED",
        tvc_tui::batch::Grade::Ungraded => "not graded",
    };
    // A closed output (a pipe whose reader left) loses these lines, not the status.
    let _ = writeln!(out, "lesson: {title}: {word}");
    for c in &graded.criteria {
        let _ = writeln!(out, "  {c}");
    }
    for f in &graded.flags {
        let _ = writeln!(out, "  flagged: {f}");
    }
    graded.grade
}

fn run(
    path: &std::path::Path,
    set: &[tvc_core::Override],
    csv: Option<PathBuf>,
    (duration, dt, scheme): (Option<f64>, Option<f64>, Option<String>),
    rate: Option<f64>,
    metrics: Option<(Window, OutputFormat)>,
    records: &RecordArgs,
) -> ExitCode {
    if let Some(r) = rate
        && !(r.is_finite() && (0.01..=100.0).contains(&r))
    {
        eprintln!("error: --rate {}: must lie in [0.01, 100]", tvc_core::diag::Num(r));
        return ExitCode::from(2);
    }
    let scenario = match prepared(path, set, (duration, dt, scheme)) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let mut engine = scenario.engine_keeping(run_ring(rate, scenario.log_interval));
    if let Some(csv) = &csv
        && let Err(e) = engine.start_recording(csv, std::sync::Arc::new(SystemClock::default()))
    {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    // Without the handlers a signal still ends the run; only the last 50 ms of rows are at
    // stake, so a failure to install them is not worth refusing the run for.
    let signal = StopSignal::register().unwrap_or_default();
    let wall = Instant::now();
    let mut pacing = None;
    let mut stopped_by = None;
    if let Some((w, _)) = metrics
        && let Err(e) = window_within(w, scenario.duration)
    {
        eprintln!("error: --metrics {w}: {e}");
        return ExitCode::from(2);
    }
    let mut window = metrics.map(|(w, _)| Collect::new(w));
    let result = match rate {
        None => run_free(&mut engine, scenario.duration, &signal, window.as_mut()).map(|s| stopped_by = s),
        Some(r) => run_paced(&mut engine, scenario.duration, r, &signal, window.as_mut()).map(|(o, l, s)| {
            pacing = Some((o, l));
            stopped_by = s;
        }),
    };
    // Every way out hands the recording's last rows to the operating system first.
    engine.hand_over_recording(engine.time(), true);
    if let Some(sig) = stopped_by {
        let rows = engine.recording().map_or(0, tvc_core::telemetry::Recorder::rows);
        eprintln!("stopped by signal {sig} at {:.4} s: recording closed ({rows} rows)", engine.time());
        return ExitCode::from(u8::try_from(128 + sig).unwrap_or(1));
    }
    let elapsed = wall.elapsed().as_secs_f64();
    // With --format json the summary goes to standard error and standard output holds the
    // JSON alone.
    let to_stderr = metrics.is_some_and(|(_, f)| f == OutputFormat::Json);
    summary(to_stderr, &scenario, &engine, result.is_ok(), pacing, elapsed);
    let risings = engine.alarms().history();
    if let (Some((_, format)), Some(window)) = (metrics, &window)
        && let Err(e) = print_metrics(format, window, &scenario, &engine)
    {
        eprintln!("error: --metrics: {e}");
        return ExitCode::from(2);
    }
    // A run that halted or lost its recording is not to be trusted: say so in the status.
    let untrustworthy: Vec<String> =
        risings.iter().filter(|r| r.kind.untrustworthy()).map(|r| r.kind.to_string()).collect();
    if let Err(h) = &result {
        eprintln!("ALARM: {h}");
    }
    if let Some(e) = engine.record_error() {
        eprintln!("ALARM: recording failed: {e}");
    }
    // A lesson is graded as a trainee's run of it would be (its model answer is the
    // trainee's actions here), and a fail is the run's status.
    let lesson_failed = match &scenario.lesson {
        None => false,
        Some(lesson) => match grade_run(&lesson.title, &scenario, records, path, csv.as_deref(), to_stderr) {
            Ok(grade) => grade == tvc_tui::batch::Grade::Failed,
            Err(e) => {
                eprintln!("error: --records: {e}");
                return ExitCode::from(2);
            }
        },
    };
    if result.is_err() || !untrustworthy.is_empty() {
        eprintln!("this run is not trustworthy: {}", untrustworthy.join(", "));
        ExitCode::from(1)
    } else if lesson_failed {
        eprintln!("the lesson failed");
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// The telemetry ring a run keeps. A free run takes its rows (a --metrics window) after every
/// slice, so its ring need hold only that much: RUN_RING of simulated time, not the
/// console's two minutes, is memory a 60 s run never has to touch (docs/performance.md). A
/// paced run, whose frame after a stall may catch up by more, keeps the console's ring.
fn run_ring(rate: Option<f64>, log_interval: f64) -> usize {
    match rate {
        None => ((RUN_RING / log_interval).ceil() as usize + 16).min(tvc_core::DEFAULT_RING),
        Some(_) => tvc_core::DEFAULT_RING,
    }
}

/// A --metrics window past the end is refused, not cut short under a label that says otherwise.
fn window_within(w: Window, duration: f64) -> Result<(), String> {
    if w.t1 > duration + 1e-9 {
        let end = tvc_core::diag::Num(duration);
        let from = tvc_core::diag::Num(if w.t0 < duration { w.t0 } else { 0.0 });
        return Err(format!("the scenario runs from 0 to {end} s; ask for a window within it (as {from}..{end})"));
    }
    Ok(())
}

/// `--metrics`: the window's figures, a table on standard output or a JSON document alone.
fn print_metrics(format: OutputFormat, window: &Collect, scenario: &Scenario, engine: &Engine) -> Result<(), String> {
    let m = tvc_core::analysis::window::metrics(&window.rows, window.window, scenario.params.servovalve.spool_limit)
        .map_err(|e| e.to_string())?;
    match format {
        OutputFormat::Text => println!("\nmetrics over {}, {} rows:\n\n{}", m.window, m.rows, m.table(None)),
        OutputFormat::Json => {
            let doc = serde_json::json!({
                "scenario": scenario.name,
                "config": scenario.params.name,
                "controller": engine.controller_kind().name(),
                "metrics": m,
            });
            println!("{doc}");
        }
    }
    Ok(())
}

/// A lesson's run graded as a trainee's would be (its model answer is the trainee's actions
/// here) and kept in the training records; its lines on standard error when standard output
/// holds JSON. The error is the records' store that could not be opened.
fn grade_run(
    title: &str,
    scenario: &Scenario,
    records: &RecordArgs,
    path: &Path,
    csv: Option<&Path>,
    to_stderr: bool,
) -> Result<tvc_tui::batch::Grade, String> {
    let writer = records.writer().map_err(|e| e.to_string())?;
    let trainee = records.trainee.as_deref().unwrap_or(tvc_records::UNNAMED);
    let record = Some(tvc_tui::batch::RecordTo { writer: &writer, file: path, trainee, recording: csv });
    let grade = if to_stderr {
        write_grade(title, scenario, record, &mut std::io::stderr())
    } else {
        print_grade(title, scenario, record)
    };
    writer.flush();
    for f in writer.take_failures() {
        eprintln!("error: {f}");
    }
    Ok(grade)
}

/// The scenario `tvc run` runs: the file (or embedded configuration) with its overrides, and
/// the timing the command line gives in place of its own.
fn prepared(
    path: &std::path::Path,
    set: &[tvc_core::Override],
    (duration, dt, scheme): (Option<f64>, Option<f64>, Option<String>),
) -> Result<Scenario, String> {
    let scenario = match Opening::resolve_with(None, Some(path), "flight", set).map_err(|e| e.to_string())? {
        Opening::Scenario(s) => *s,
        Opening::Config { .. } => unreachable!("a scenario was named"),
    };
    let scheme = match scheme.as_deref().map(|n| (n, Scheme::from_name(n))) {
        None => None,
        Some((_, Some(s))) => Some(s),
        Some((name, None)) => {
            let names: Vec<&str> = Scheme::ALL.iter().map(|s| s.name()).collect();
            return Err(format!("--scheme {name}: one of {}", names.join(", ")));
        }
    };
    if duration.is_none() && dt.is_none() && scheme.is_none() {
        return Ok(scenario);
    }
    scenario.with_timing(duration, dt, scheme).map_err(|e| format!("{}: {}", e.field, e.message))
}

/// What `tvc run` says of a run: the scenario, the steps, the peaks, the final angles, the
/// recording, the pacing, the speed and the alarms that rose (`to_stderr`: standard output
/// holds a JSON document alone).
fn summary(
    to_stderr: bool,
    scenario: &Scenario,
    engine: &tvc_core::Engine,
    whole: bool,
    pacing: Option<(u64, f64)>,
    elapsed: f64,
) {
    macro_rules! say {
        ($($a:tt)*) => {
            if to_stderr { eprintln!($($a)*) } else { println!($($a)*) }
        };
    }
    let stats = *engine.stats();
    let sample = engine.sample(engine.time());
    say!(
        "scenario: {} ({}; {}; {})",
        scenario.name,
        scenario.params.name,
        engine.controller_kind().name(),
        engine.supply().describe()
    );
    say!(
        "simulated: {:.4} s in {} steps of {} µs ({})",
        engine.time(),
        stats.steps,
        engine.dt() * 1e6,
        scenario.scheme
    );
    say!("peak rate: {:.3} deg/s", stats.peak_rate_dps);
    say!("peak pressure difference: {:.1} psi", stats.peak_dp_psi);
    say!("minimum supply pressure: {:.1} psi", stats.min_supply_psi);
    if whole {
        say!(
            "final angles: pitch {:.4}° yaw {:.4}° (tilt {:.4}° rock {:.4}°)",
            sample.pitch_deg,
            sample.yaw_deg,
            sample.tilt_deg,
            sample.rock_deg
        );
    } else {
        say!("final angles: none (the engine halted; figures above are up to the halt)");
    }
    if let Some(r) = engine.recording() {
        say!("recorded: {} rows to {}", r.rows(), r.path().display());
    }
    if let Some(e) = engine.record_error() {
        say!("ALARM: {e}");
    }
    if let Some((overruns, lag)) = pacing {
        say!("pacing: {overruns} overruns, worst lag {:.1} ms", lag * 1e3);
    }
    say!("speed: {:.1}× real time", engine.time() / elapsed.max(1e-9));
    let risings = engine.alarms().history();
    if !risings.is_empty() {
        say!("alarms that rose: {}", risings.len());
        for r in risings.iter().take(40) {
            say!("  {:>9.3} s  {}", r.raised, r.kind);
        }
        if risings.len() > 40 {
            say!("  … and {} more", risings.len() - 40);
        }
    }
}
