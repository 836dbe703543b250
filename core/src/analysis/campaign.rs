//! `tvc campaign`: every fault (or a list) struck at every moment of a grid, on a manoeuvre,
//! for each controller asked; each run beside its healthy twin, as an FMEA worksheet. A case
//! is the manoeuvre's scenario with one fault event (or two, for pairs) added at its time,
//! run headless as `tvc run` runs it and measured as a sweep measures a run
//! ([`crate::analysis::sweep::figures`]).
//!
//! The severity rule (docs/assumptions.md), on the run after the fault against its twin:
//!
//! - **4 loss of control**: the engine halted, or the fault added more than half the time
//!   left after it with the position error beyond ±0.23°;
//! - **3 major**: it added more than 10 ms beyond ±0.23°, or took a supply below its alarm
//!   pressure that the twin's stayed above;
//! - **2 minor**: the peak error after the fault grew by more than 0.02° or a fifth over the
//!   twin's;
//! - **1 none**: no effect beyond those.
//!
//! Every figure is of the run from the fault on, the twin's of the same stretch.

use std::path::Path;

use serde::Serialize;

use crate::analysis::sweep::{self, Figures};
use crate::kinds::ControllerKind;
use crate::operation::command::{Command, Fault, malfunctions};
use crate::operation::scenario::Scenario;

/// Time beyond the band a fault must add to count, s (ten logging intervals).
pub const MEASURABLE_S: f64 = 0.01;

/// The worksheet's columns, in order (the CSV's header).
pub const COLUMNS: [&str; 11] = [
    "case",
    "controller",
    "failure mode",
    "when (s)",
    "local effect",
    "system effect",
    "detection",
    "detected after (s)",
    "severity",
    "peak error (deg)",
    "beyond ±0.23° (s)",
];

/// What a campaign runs.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The manoeuvre.
    pub scenario: Scenario,
    /// The faults, each one or two struck together (in the command language's words).
    pub faults: Vec<Vec<Fault>>,
    /// When they strike, s.
    pub times: Vec<f64>,
    /// The controllers (the scenario's own when empty).
    pub controllers: Vec<ControllerKind>,
}

/// Every malfunction the engine knows, each alone, or also every pair when `pairs`.
#[must_use]
pub fn every_fault(pairs: bool) -> Vec<Vec<Fault>> {
    with_pairs(&malfunctions().into_iter().map(|(_, f)| f).collect::<Vec<_>>(), pairs)
}

/// Each fault alone, then (when `pairs`) every pair of them struck together.
#[must_use]
pub fn with_pairs(faults: &[Fault], pairs: bool) -> Vec<Vec<Fault>> {
    let mut out: Vec<Vec<Fault>> = faults.iter().map(|f| vec![*f]).collect();
    if pairs {
        for (i, a) in faults.iter().enumerate() {
            for b in &faults[i + 1..] {
                out.push(vec![*a, *b]);
            }
        }
    }
    out
}

/// A controller a campaign may run (any but open loop), by name.
///
/// # Errors
/// Not one of them.
pub fn parse_controller(name: &str) -> Result<ControllerKind, String> {
    ControllerKind::from_name(name)
        .filter(|k| *k != ControllerKind::OpenLoop)
        .ok_or_else(|| format!("`{name}`: proportional, ilcu, flcu or feedback_linearized"))
}

/// A fault as the command language writes it (`tm rock 1`, `pump a fail`).
///
/// # Errors
/// The words are not a fault.
pub fn parse_fault(words: &str) -> Result<Fault, String> {
    match words.parse::<Command>() {
        Ok(Command::Fault(f)) => Ok(f),
        Ok(other) => Err(format!("`{words}`: {other} is not a fault (as tm rock 1, pump a fail)")),
        Err(e) => Err(format!("`{words}`: {e}")),
    }
}

/// One case: which controller, which faults, when.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseSpec {
    /// Its number in the whole campaign (the order shards are merged in).
    pub index: usize,
    /// The controller.
    pub controller: ControllerKind,
    /// The faults, in words.
    pub faults: Vec<String>,
    /// When they strike, s.
    pub t: f64,
}

impl Plan {
    /// The cases, in order: controller, then fault, then time.
    #[must_use]
    pub fn cases(&self) -> Vec<(CaseSpec, Vec<Fault>)> {
        let controllers =
            if self.controllers.is_empty() { vec![self.scenario.controller] } else { self.controllers.clone() };
        let mut out = Vec::new();
        for c in &controllers {
            for f in &self.faults {
                for t in &self.times {
                    let spec = CaseSpec {
                        index: out.len(),
                        controller: *c,
                        faults: f.iter().map(ToString::to_string).collect(),
                        t: *t,
                    };
                    out.push((spec, f.clone()));
                }
            }
        }
        out
    }

    /// The manoeuvre for `controller`, with `faults` at `t` (none: the healthy twin).
    ///
    /// # Errors
    /// A time outside the run.
    pub fn scenario_for(&self, controller: ControllerKind, faults: &[Fault], t: f64) -> Result<Scenario, String> {
        let mut s = self.scenario.clone();
        s.controller = controller;
        if !(0.0..s.duration).contains(&t) {
            return Err(format!("a fault at {t} s: the manoeuvre runs from 0 to {} s", s.duration));
        }
        for f in faults {
            s.events.push((t, crate::sim::event::Event::Instructor(Box::new(f.event()))));
        }
        // Stable: a fault comes after the manoeuvre's own events of the same time.
        s.events.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(s)
    }
}

/// A case's row of the worksheet, and its severity (1 to 4).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// The case.
    pub spec: CaseSpec,
    /// The worksheet's cells, [`COLUMNS`] in order.
    pub cells: Vec<String>,
    /// 1 none, 2 minor, 3 major, 4 loss of control.
    pub severity: u8,
}

/// The words of a severity.
#[must_use]
pub fn severity_word(s: u8) -> &'static str {
    match s {
        4 => "4 loss of control",
        3 => "3 major",
        2 => "2 minor",
        _ => "1 none",
    }
}

fn peak(f: &Figures) -> f64 {
    f.axes.iter().map(|a| a.peak_error_deg).fold(0.0, f64::max)
}

fn beyond(f: &Figures) -> f64 {
    f.beyond_limit_s.iter().copied().fold(0.0, f64::max)
}

fn lowest_supply(f: &Figures) -> f64 {
    f.axes.iter().map(|a| a.min_supply_psi).fold(f64::INFINITY, f64::min)
}

/// Measure one case against its twin (the healthy run of the same controller).
#[must_use]
pub fn judge(plan: &Plan, spec: &CaseSpec, faulted: &Result<Figures, String>, twin: &Figures) -> Row {
    let duration = plan.scenario.duration;
    let alarm_psi = plan.scenario.params.supply.alarm_pressure;
    let (severity, local, system, detection, latency, pk, bd) = match faulted {
        Err(why) => (
            4,
            "—".to_string(),
            format!("the run stopped: {why}"),
            "the halt".to_string(),
            String::new(),
            "—".into(),
            "—".into(),
        ),
        Ok(f) => {
            let (p, p0) = (peak(f), peak(twin));
            let (b, b0) = (beyond(f), beyond(twin));
            let low = lowest_supply(f);
            let left = (duration - spec.t).max(plan.scenario.log_interval);
            let low0 = lowest_supply(twin);
            let severity = if b - b0 > 0.5 * left {
                4
            } else if b - b0 > MEASURABLE_S || (low < alarm_psi && low0 >= alarm_psi) {
                3
            } else if p - p0 > 0.02_f64.max(0.2 * p0) {
                2
            } else {
                1
            };
            // The first alarm after the fault that the twin never raised.
            let twin_kinds: Vec<&str> = twin.alarms.iter().map(|(_, a)| a.as_str()).collect();
            let detected = f.alarms.iter().find(|(t, a)| *t >= spec.t - 1e-9 && !twin_kinds.contains(&a.as_str()));
            let (detection, latency) = match detected {
                Some((t, a)) => (a.clone(), format!("{:.3}", t - spec.t)),
                None => ("undetected".to_string(), String::new()),
            };
            let worst_axis = if f.axes[0].peak_error_deg >= f.axes[1].peak_error_deg { 0 } else { 1 };
            let a = &f.axes[worst_axis];
            let local = format!(
                "{} peak error {:.3}° ({}), spool on stops {:.3} s",
                a.axis,
                a.peak_error_deg,
                crate::diag::Delta(a.peak_error_deg - twin.axes[worst_axis].peak_error_deg, 3),
                a.at_spool_stops_s
            );
            let system = format!(
                "beyond ±0.23° {:.3} s ({}), lowest supply {:.0} psi, on the flow limit {:.3} s",
                b,
                crate::diag::Delta(b - b0, 3),
                low,
                f.on_flow_limit_s
            );
            (severity, local, system, detection, latency, format!("{p:.4}"), format!("{b:.4}"))
        }
    };
    let cells = vec![
        spec.index.to_string(),
        spec.controller.name().to_string(),
        spec.faults.join(" + "),
        crate::diag::Num(spec.t).to_string(),
        local,
        system,
        detection,
        latency,
        severity_word(severity).to_string(),
        pk,
        bd,
    ];
    Row { spec: spec.clone(), cells, severity }
}

/// Run the cases `shard` names (`(k, n)`: every n-th from the k-th, 1-based; `None`: all) on
/// `jobs` threads; the twins first, one per controller.
///
/// # Errors
/// A twin does not run (the manoeuvre itself halts), or the thread pool cannot be made.
pub fn run(
    plan: &Plan,
    shard: Option<(usize, usize)>,
    jobs: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Row>, String> {
    use rayon::prelude::*;
    let cases: Vec<(CaseSpec, Vec<Fault>)> =
        plan.cases().into_iter().filter(|(c, _)| shard.is_none_or(|(k, n)| c.index % n == k - 1)).collect();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs.max(1)).build().map_err(|e| e.to_string())?;
    pool.install(|| {
        // The twins: the healthy run of each controller, measured from each time a fault
        // strikes (the same stretch the faulted run is measured over).
        let mut keys: Vec<(ControllerKind, u64)> = cases.iter().map(|(c, _)| (c.controller, c.t.to_bits())).collect();
        keys.sort_by_key(|(c, t)| (c.name(), *t));
        keys.dedup();
        let twins: Vec<((ControllerKind, u64), Figures)> = keys
            .par_iter()
            .map(|&(c, t)| {
                let s = plan.scenario_for(c, &[], 0.0)?;
                let f = sweep::figures_from(&s, f64::from_bits(t))
                    .map_err(|e| format!("the healthy {} run: {e}", c.name()))?;
                Ok(((c, t), f))
            })
            .collect::<Result<_, String>>()?;
        Ok(cases
            .par_iter()
            .map(|(spec, faults)| {
                let key = (spec.controller, spec.t.to_bits());
                let twin = &twins.iter().find(|(k, _)| *k == key).unwrap_or_else(|| unreachable!("a twin each")).1;
                let faulted =
                    plan.scenario_for(spec.controller, faults, spec.t).and_then(|s| sweep::figures_from(&s, spec.t));
                let row = judge(plan, spec, &faulted, twin);
                progress();
                row
            })
            .collect())
    })
}

/// The worksheet as CSV.
///
/// # Errors
/// Never in practice (it writes to memory).
pub fn csv(rows: &[Vec<String>]) -> Result<String, String> {
    sweep::csv_table(&COLUMNS, rows)
}

/// The worksheet as markdown.
#[must_use]
pub fn markdown(rows: &[Vec<String>]) -> String {
    sweep::markdown_table(&COLUMNS, rows)
}

/// Join shards' worksheets (CSV texts) into the worksheet one run would write: every case
/// once, in order.
///
/// # Errors
/// A shard is not a worksheet, a case is in two shards, or cases are missing.
pub fn merge(shards: &[(String, String)]) -> Result<Vec<Vec<String>>, String> {
    let mut rows: Vec<(usize, Vec<String>)> = Vec::new();
    for (name, text) in shards {
        let mut r = ::csv::Reader::from_reader(text.as_bytes());
        let header: Vec<String> = r.headers().map_err(|e| format!("{name}: {e}"))?.iter().map(str::to_string).collect();
        if header != COLUMNS {
            return Err(format!("{name}: not a campaign worksheet (its header is not the worksheet's)"));
        }
        for (line, rec) in r.records().enumerate() {
            let rec = rec.map_err(|e| format!("{name}: line {}: {e}", line + 2))?;
            let index: usize = rec[0].parse().map_err(|_| format!("{name}: line {}: case `{}`", line + 2, &rec[0]))?;
            rows.push((index, rec.iter().map(str::to_string).collect()));
        }
    }
    rows.sort_by_key(|(i, _)| *i);
    for (k, (i, _)) in rows.iter().enumerate() {
        if *i != k {
            return Err(if *i < k {
                format!("case {i} is in two shards")
            } else {
                format!("case {k} is in no shard (have you every shard, 1 to N?)")
            });
        }
    }
    Ok(rows.into_iter().map(|(_, r)| r).collect())
}

/// The campaign file that runs `plan` again, its manoeuvre at `scenario` (written beside
/// the worksheet, so that a console opening the result can run any case and its twin).
///
/// # Errors
/// The plan's faults cannot be written as singles and their pairs.
pub fn plan_toml(scenario: &Path, plan: &Plan) -> Result<String, String> {
    let singles: Vec<Fault> = plan.faults.iter().filter(|f| f.len() == 1).map(|f| f[0]).collect();
    let pairs = plan.faults.iter().any(|f| f.len() == 2);
    if with_pairs(&singles, pairs) != plan.faults {
        return Err("the faults are not a list and (optionally) all its pairs".into());
    }
    let words: Vec<String> = singles.iter().map(ToString::to_string).collect();
    let controllers: Vec<&str> = plan.controllers.iter().map(|c| c.name()).collect();
    #[derive(Serialize)]
    struct Written<'a> {
        scenario: String,
        faults: &'a [String],
        pairs: bool,
        times: &'a [f64],
        controllers: &'a [&'a str],
    }
    let w = Written {
        scenario: scenario.display().to_string(),
        faults: &words,
        pairs,
        times: &plan.times,
        controllers: &controllers,
    };
    toml::to_string(&w).map_err(|e| e.to_string())
}

/// Write a campaign's result into `dir` as [`Worksheet::open`] reads it: `fmea.csv`, and
/// `campaign.toml` (the campaign file that runs it again, [`plan_toml`]) when given.
///
/// # Errors
/// The folder or a file cannot be written.
pub fn save(dir: &Path, rows: &[Vec<String>], plan: Option<&str>) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    std::fs::write(dir.join("fmea.csv"), csv(rows).map_err(std::io::Error::other)?)?;
    if let Some(text) = plan {
        std::fs::write(dir.join("campaign.toml"), text)?;
    }
    Ok(())
}

/// A campaign's result as `tvc campaign --out DIR` writes it: the plan and the worksheet.
#[derive(Debug, Clone)]
pub struct Worksheet {
    /// What ran.
    pub plan: Plan,
    /// The worksheet's rows, [`COLUMNS`] in order, in case order.
    pub rows: Vec<Vec<String>>,
}

/// The column of the worksheet named.
#[must_use]
pub fn column(name: &str) -> usize {
    COLUMNS.iter().position(|c| *c == name).unwrap_or_else(|| unreachable!("no column {name}"))
}

impl Worksheet {
    /// Open `DIR/campaign.toml` and `DIR/fmea.csv`.
    ///
    /// # Errors
    /// Either is missing or wrong (the file named).
    pub fn open(dir: &Path) -> Result<Self, String> {
        let plan = load(&dir.join("campaign.toml")).map_err(|e| e.to_string())?;
        let csv_path = dir.join("fmea.csv");
        let text = std::fs::read_to_string(&csv_path).map_err(|e| format!("{}: {e}", csv_path.display()))?;
        let rows = merge(&[(csv_path.display().to_string(), text)])?;
        if rows.len() != plan.cases().len() {
            return Err(format!(
                "{}: {} rows, but {} plans {} cases (a shard? merge them first)",
                csv_path.display(),
                rows.len(),
                dir.join("campaign.toml").display(),
                plan.cases().len()
            ));
        }
        Ok(Self { plan, rows })
    }

    /// Row `k`'s case: its controller, faults and time, read back from its cells.
    ///
    /// # Errors
    /// A cell is not what the worksheet writes.
    pub fn case(&self, k: usize) -> Result<(ControllerKind, Vec<Fault>, f64), String> {
        let r = self.rows.get(k).ok_or_else(|| format!("no case {k}"))?;
        let controller = parse_controller(&r[column("controller")])?;
        let faults = r[column("failure mode")].split(" + ").map(parse_fault).collect::<Result<_, _>>()?;
        let t: f64 = r[column("when (s)")]
            .parse()
            .map_err(|_| format!("case {k}: `{}` is not a time", r[column("when (s)")]))?;
        Ok((controller, faults, t))
    }

    /// Row `k`'s run and its healthy twin, as scenarios.
    ///
    /// # Errors
    /// As [`Worksheet::case`] and [`Plan::scenario_for`].
    pub fn scenarios(&self, k: usize) -> Result<(Scenario, Scenario), String> {
        let (controller, faults, t) = self.case(k)?;
        Ok((self.plan.scenario_for(controller, &faults, t)?, self.plan.scenario_for(controller, &[], 0.0)?))
    }

    /// Row `k`'s severity, 1 to 4 (0 when the cell is not one).
    #[must_use]
    pub fn severity(&self, k: usize) -> u8 {
        severity_of(&self.rows[k])
    }

    /// The rows in the order of column `col`, descending when asked: numbers as numbers,
    /// words as words, ties in case order.
    #[must_use]
    pub fn order(&self, col: usize, descending: bool) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.rows.len()).collect();
        let key = |k: usize| {
            let cell = &self.rows[k][col];
            let number = cell.split_whitespace().next().and_then(|w| w.parse::<f64>().ok());
            (number, cell.clone())
        };
        order.sort_by(|&a, &b| {
            let (ka, kb) = (key(a), key(b));
            let o = match (ka.0, kb.0) {
                (Some(x), Some(y)) => x.total_cmp(&y),
                (Some(_), None) => std::cmp::Ordering::Less,
                (None, Some(_)) => std::cmp::Ordering::Greater,
                (None, None) => ka.1.cmp(&kb.1),
            };
            if descending { o.reverse() } else { o }
        });
        order
    }
}

/// A row's severity from its cell, 1 to 4 (0 when it is not one).
#[must_use]
pub fn severity_of(cells: &[String]) -> u8 {
    cells.get(column("severity")).and_then(|c| c.chars().next()).and_then(|c| c.to_digit(10)).map_or(0, |d| d as u8)
}

/// A worksheet's heatmap: a row per controller and failure mode, a column per time.
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// The rows' labels, `flcu: tm rock 1`.
    pub modes: Vec<String>,
    /// The columns' labels, the times as the worksheet writes them.
    pub times: Vec<String>,
    /// Each cell's severity, 1 to 4 (0 where no case is).
    pub severity: Vec<Vec<u8>>,
    /// Each cell's row of the worksheet.
    pub cases: Vec<Vec<Option<usize>>>,
}

/// The heatmap of a worksheet.
#[must_use]
pub fn heatmap(rows: &[Vec<String>]) -> Heatmap {
    let (ctl, mode, when) = (column("controller"), column("failure mode"), column("when (s)"));
    let mut modes: Vec<String> = Vec::new();
    let mut times: Vec<String> = Vec::new();
    for r in rows {
        let m = format!("{}: {}", r[ctl], r[mode]);
        if !modes.contains(&m) {
            modes.push(m);
        }
        if !times.contains(&r[when]) {
            times.push(r[when].clone());
        }
    }
    let mut grid = vec![vec![0u8; times.len()]; modes.len()];
    let mut cases = vec![vec![None; times.len()]; modes.len()];
    for (k, r) in rows.iter().enumerate() {
        let m = format!("{}: {}", r[ctl], r[mode]);
        let (Some(i), Some(j)) = (modes.iter().position(|x| *x == m), times.iter().position(|t| *t == r[when])) else {
            continue;
        };
        grid[i][j] = severity_of(r);
        cases[i][j] = Some(k);
    }
    Heatmap { modes, times, severity: grid, cases }
}

/// A campaign file: what runs, relative paths from the file's folder.
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlan {
    scenario: String,
    #[serde(default)]
    faults: Option<Vec<String>>,
    #[serde(default)]
    pairs: bool,
    times: Vec<f64>,
    #[serde(default)]
    controllers: Vec<String>,
}

/// Load a campaign file (`scenario`, `times`, and optionally `faults` in the command
/// language, `pairs`, `controllers`).
///
/// # Errors
/// The file or the scenario it names is wrong (file, line, field).
pub fn load(path: &Path) -> Result<Plan, crate::diag::FileError> {
    load_with_source(path).map(|(plan, _)| plan)
}

/// [`load`], and the path of the manoeuvre's scenario it names.
///
/// # Errors
/// As [`load`].
pub fn load_with_source(path: &Path) -> Result<(Plan, std::path::PathBuf), crate::diag::FileError> {
    from_toml_str(path, &crate::diag::read_file(path)?)
}

/// A campaign file's text, as [`load_with_source`] reads it from `path` (which names it in
/// errors, and whose folder a relative scenario is found from).
///
/// # Errors
/// As [`load`].
pub fn from_toml_str(path: &Path, text: &str) -> Result<(Plan, std::path::PathBuf), crate::diag::FileError> {
    let text = text.to_string();
    let raw: RawPlan = crate::diag::from_toml(path, &text)?;
    let field = |field: &str, message: String| crate::diag::FieldError::new(field, message).in_file(path, &text);
    let source = path.parent().unwrap_or(Path::new(".")).join(&raw.scenario);
    let scenario = Scenario::load(&source)?;
    let faults = match raw.faults {
        None => every_fault(raw.pairs),
        Some(words) => {
            let one: Vec<Fault> = words
                .iter()
                .enumerate()
                .map(|(i, w)| parse_fault(w).map_err(|m| field(&format!("faults[{i}]"), m)))
                .collect::<Result<_, _>>()?;
            with_pairs(&one, raw.pairs)
        }
    };
    for (i, t) in raw.times.iter().enumerate() {
        if !(t.is_finite() && *t >= 0.0 && *t < scenario.duration) {
            return Err(field(
                &format!("times[{i}]"),
                format!("{t} s: within the manoeuvre, 0 to {} s", scenario.duration),
            ));
        }
    }
    let controllers = raw
        .controllers
        .iter()
        .enumerate()
        .map(|(i, c)| parse_controller(c).map_err(|m| field(&format!("controllers[{i}]"), m)))
        .collect::<Result<_, _>>()?;
    Ok((Plan { scenario, faults, times: raw.times, controllers }, source))
}
