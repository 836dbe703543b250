//! `tvc run --all DIR`: every scenario of a folder, headless, in parallel on the machine's
//! cores, as a table of key figures. Runs are independent engines, so they scale with the
//! cores; each is as repeatable as a single run.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use tvc_core::Scenario;

/// One scenario's outcome.
#[derive(Debug, Clone)]
pub struct BatchRow {
    /// The file.
    pub file: PathBuf,
    /// The scenario's name (the file name when it did not load).
    pub name: String,
    /// Simulated time, s.
    pub simulated: f64,
    /// Largest |commanded − measured| tilt/rock angle, deg (closed loop; 0 in open loop).
    pub peak_error_deg: f64,
    /// Largest nozzle rate, deg/s.
    pub peak_rate_dps: f64,
    /// Lowest supply pressure, psi.
    pub min_supply_psi: f64,
    /// Wall time of the run, s.
    pub wall: f64,
    /// `Err` when the file did not load or the engine halted.
    pub outcome: Result<(), String>,
}

/// The scenario files of a folder, sorted by name.
///
/// # Errors
/// The folder cannot be read.
pub fn scenario_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    Ok(files)
}

fn run_one(file: &Path) -> BatchRow {
    let wall = Instant::now();
    let name = file.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let failed = |name: String, why: String| BatchRow {
        file: file.to_path_buf(),
        name,
        simulated: 0.0,
        peak_error_deg: 0.0,
        peak_rate_dps: 0.0,
        min_supply_psi: f64::NAN,
        wall: wall.elapsed().as_secs_f64(),
        outcome: Err(why),
    };
    let scenario = match Scenario::load(file) {
        Ok(s) => s,
        Err(e) => return failed(name, e.to_string()),
    };
    let mut engine = scenario.engine();
    let (mut seen, mut peak_error) = (0u64, 0.0f64);
    let mut outcome = Ok(());
    while engine.time() < scenario.duration - 0.5 * engine.dt() {
        let until = (engine.time() + 1.0).min(scenario.duration);
        if let Err(h) = engine.run_until(until) {
            outcome = Err(format!("halted: {h}"));
            break;
        }
        let ring = engine.telemetry();
        if engine.controller_kind() != tvc_core::ControllerKind::OpenLoop {
            for s in ring.since(seen) {
                peak_error =
                    peak_error.max((s.tilt_cmd_deg - s.tilt_deg).abs()).max((s.rock_cmd_deg - s.rock_deg).abs());
            }
        }
        seen = ring.total();
    }
    let stats = *engine.stats();
    BatchRow {
        file: file.to_path_buf(),
        name: scenario.name,
        simulated: engine.time(),
        peak_error_deg: peak_error,
        peak_rate_dps: stats.peak_rate_dps,
        min_supply_psi: stats.min_supply_psi,
        wall: wall.elapsed().as_secs_f64(),
        outcome,
    }
}

/// Run `files` on `jobs` threads; rows in the files' order.
#[must_use]
pub fn run_all(files: &[PathBuf], jobs: usize) -> Vec<BatchRow> {
    let next = AtomicUsize::new(0);
    let rows: Mutex<Vec<Option<BatchRow>>> = Mutex::new(vec![None; files.len()]);
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, files.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(file) = files.get(i) else { break };
                    let row = run_one(file);
                    if let Ok(mut r) = rows.lock() {
                        r[i] = Some(row);
                    }
                }
            });
        }
    });
    rows.into_inner().unwrap_or_default().into_iter().flatten().collect()
}

/// The rows as a markdown table.
#[must_use]
pub fn table(rows: &[BatchRow]) -> String {
    use std::fmt::Write as _;
    let mut s = String::from(
        "| scenario | simulated (s) | peak error (deg) | peak rate (deg/s) | min supply (psi) | wall (s) | outcome |\n|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let outcome = match &r.outcome {
            Ok(()) => "ok".to_string(),
            Err(e) => format!("FAILED: {e}"),
        };
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.3} | {:.2} | {:.0} | {:.2} | {outcome} |",
            r.name, r.simulated, r.peak_error_deg, r.peak_rate_dps, r.min_supply_psi, r.wall
        );
    }
    s
}
