//! `tvc`: the TVC simulator's command line.
//!
//! `tvc run SCENARIO.toml --csv OUT.csv` runs a scenario headless, as fast as possible, and
//! prints a summary with the speed in simulated seconds per wall second.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use tvc_core::params::EMBEDDED;
use tvc_core::{Halt, Params, Scenario};

#[derive(Debug, Parser)]
#[command(
    name = "tvc",
    version,
    about = "Titan IV SRMU thrust vector control simulator",
    arg_required_else_help = true
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scenario headless as fast as possible and print a summary.
    Run {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Record telemetry to this CSV file.
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Override the scenario's duration, s.
        #[arg(long)]
        duration: Option<f64>,
        /// Override the integration step, s.
        #[arg(long)]
        dt: Option<f64>,
    },
    /// List the embedded configurations.
    Configs,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scenario,
            csv,
            duration,
            dt,
        } => run(&scenario, csv, duration, dt),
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

fn run(
    path: &std::path::Path,
    csv: Option<PathBuf>,
    duration: Option<f64>,
    dt: Option<f64>,
) -> ExitCode {
    let mut scenario = match Scenario::load(path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if let Some(d) = duration {
        if !(d.is_finite() && d > 0.0) {
            eprintln!("error: --duration {d}: must be a positive number of seconds");
            return ExitCode::from(2);
        }
        scenario.duration = d;
    }
    if let Some(h) = dt {
        if !(h.is_finite() && (1e-7..=1e-2).contains(&h)) {
            eprintln!("error: --dt {h}: must lie in [1e-7, 1e-2] s");
            return ExitCode::from(2);
        }
        scenario.dt = h;
        scenario.log_interval = scenario.log_interval.max(h);
    }
    let mut engine = scenario.engine();
    if let Some(csv) = &csv
        && let Err(e) = engine.start_recording(csv)
    {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    let wall = Instant::now();
    let result = engine.run_until(scenario.duration);
    let elapsed = wall.elapsed().as_secs_f64();
    let stats = *engine.stats();
    let sample = engine.sample(engine.time());
    println!(
        "scenario: {} ({}; {}; {})",
        scenario.name,
        scenario.params.name,
        engine.controller_kind().name(),
        engine.supply().describe()
    );
    println!(
        "simulated: {:.4} s in {} steps of {} µs",
        engine.time(),
        stats.steps,
        engine.dt() * 1e6
    );
    println!("peak rate: {:.3} deg/s", stats.peak_rate_dps);
    println!("peak pressure difference: {:.1} psi", stats.peak_dp_psi);
    println!("minimum supply pressure: {:.1} psi", stats.min_supply_psi);
    println!(
        "final angles: pitch {:.4}° yaw {:.4}° (tilt {:.4}° rock {:.4}°)",
        sample.pitch_deg, sample.yaw_deg, sample.tilt_deg, sample.rock_deg
    );
    if let Some(r) = engine.recording() {
        println!("recorded: {} rows to {}", r.rows(), r.path().display());
    }
    if let Some(e) = engine.record_error() {
        println!("ALARM: {e}");
    }
    println!("speed: {:.1}× real time", engine.time() / elapsed.max(1e-9));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Halt::Diverged { .. }) => {
            if let Err(h) = result {
                eprintln!("ALARM: {h}");
            }
            ExitCode::from(1)
        }
    }
}
