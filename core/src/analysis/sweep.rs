//! `tvc sweep`: one scenario run over a grid (or a seeded random design) of `--set`
//! overrides, each run's figures in one table. A case is the scenario loaded with its
//! overrides through the file's own checks, run headless to its end exactly as `tvc run`
//! runs it; the cases are independent, so they run on every core and the table is the same
//! whatever the number of threads.

use std::path::Path;

use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::analysis::signals::Row;
use crate::analysis::window::{self, Window};
use crate::diag::overrides::Override;
use crate::operation::scenario::Scenario;
use crate::sim::alarms::POSITION_ERROR_LIMIT;
use crate::sim::event::{Channel, Event};
use crate::sim::telemetry::column;
use crate::sim::waveform::Shape;

/// What one swept field takes: `A..B/N` (N values from A to B, both included) or `V1,V2,…`.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// Evenly spaced numbers, both ends included.
    Range {
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// How many.
        count: usize,
    },
    /// The values as written (each a TOML value or a bare word).
    List(Vec<String>),
}

/// One swept field: `PATH=A..B/N` or `PATH=V1,V2`.
#[derive(Debug, Clone, PartialEq)]
pub struct Swept {
    /// The field, as `--set` names it.
    pub path: String,
    /// Its values.
    pub values: Values,
}

/// The most runs one sweep makes.
pub const MAX_CASES: usize = 100_000;

impl std::str::FromStr for Swept {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (path, values) = s.split_once('=').ok_or_else(|| format!("`{s}`: PATH=A..B/N or PATH=V1,V2"))?;
        // The path is checked as an override's.
        format!("{path}=0").parse::<Override>()?;
        let values = if let Some((range, count)) = values.split_once('/') {
            let (a, b) = range.split_once("..").ok_or_else(|| format!("`{s}`: a range is A..B/N, as 0.1..1/10"))?;
            let num = |v: &str| v.trim().parse::<f64>().ok().filter(|x| x.is_finite());
            let (Some(from), Some(to)) = (num(a), num(b)) else {
                return Err(format!("`{s}`: a range's ends are numbers"));
            };
            let count: usize = count.trim().parse().map_err(|_| format!("`{s}`: N is a whole number of values"))?;
            if !(2..=MAX_CASES).contains(&count) {
                return Err(format!("`{s}`: N is 2 to {MAX_CASES} values"));
            }
            Values::Range { from, to, count }
        } else {
            let list: Vec<String> = values.split(',').map(|v| v.trim().to_string()).collect();
            if list.iter().any(String::is_empty) {
                return Err(format!("`{s}`: an empty value in the list"));
            }
            Values::List(list)
        };
        Ok(Self { path: path.trim().to_string(), values })
    }
}

impl Swept {
    fn len(&self) -> usize {
        match &self.values {
            Values::Range { count, .. } => *count,
            Values::List(v) => v.len(),
        }
    }

    /// The `k`-th value, as text an override reads.
    fn value(&self, k: usize) -> String {
        match &self.values {
            Values::Range { from, to, count } => {
                // Twelve significant digits: 0.1..1/10 gives 0.3, not 0.30000000000000004.
                let x = from + (to - from) * k as f64 / (*count - 1) as f64;
                let x: f64 = format!("{x:.11e}").parse().unwrap_or(x);
                crate::diag::Num(x).to_string()
            }
            Values::List(v) => v[k].clone(),
        }
    }

    /// A value drawn at random: uniform between a range's ends, or one of a list's.
    fn draw(&self, rng: &mut impl Rng) -> String {
        match &self.values {
            Values::Range { from, to, .. } => crate::diag::Num(from + (to - from) * rng.r#gen::<f64>()).to_string(),
            Values::List(v) => v[rng.gen_range(0..v.len())].clone(),
        }
    }
}

/// The cases of a sweep, each the `(field, value)` pairs it sets: the whole grid (the last
/// field varying fastest), or `random` cases drawn with `seed` (ChaCha: the same on every
/// machine).
///
/// # Errors
/// More than [`MAX_CASES`] cases.
pub fn cases(swept: &[Swept], random: Option<(usize, u64)>) -> Result<Vec<Vec<(String, String)>>, String> {
    if let Some((n, seed)) = random {
        if !(1..=MAX_CASES).contains(&n) {
            return Err(format!("--random {n}: 1 to {MAX_CASES} cases"));
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        return Ok((0..n).map(|_| swept.iter().map(|s| (s.path.clone(), s.draw(&mut rng))).collect()).collect());
    }
    let total = swept.iter().try_fold(1usize, |n, s| n.checked_mul(s.len()).filter(|n| *n <= MAX_CASES));
    let Some(total) = total else { return Err(format!("more than {MAX_CASES} cases in the grid")) };
    Ok((0..total)
        .map(|mut i| {
            let mut case = vec![(String::new(), String::new()); swept.len()];
            for (k, s) in swept.iter().enumerate().rev() {
                case[k] = (s.path.clone(), s.value(i % s.len()));
                i /= s.len();
            }
            case
        })
        .collect())
}

/// One step of the scenario and how the nozzle answered it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepFigures {
    /// The channel stepped (pitch, yaw, tilt, rock).
    pub channel: String,
    /// When, s.
    pub t: f64,
    /// By how much, deg.
    pub amplitude: f64,
    /// Overshoot beyond the final value, % of the step.
    pub overshoot_pct: f64,
    /// 10 to 90 % rise, s (`NaN` when it never reached 90 %).
    pub rise_s: f64,
    /// Last entry into ±2 % of the step about the final value, s after the step.
    pub settling_s: f64,
}

/// One run's figures, over the whole run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Figures {
    /// Per actuator: the figures of `tvc run --metrics` over the whole run.
    pub axes: Vec<window::AxisMetrics>,
    /// Per actuator, time the position error stood beyond the ±0.23° alarm, s.
    pub beyond_limit_s: [f64; 2],
    /// Time an actuator's supply stood below its unit's regulated pressure (the pump past
    /// its flow knee: on its flow limit), s.
    pub on_flow_limit_s: f64,
    /// The scenario's steps.
    pub steps: Vec<StepFigures>,
    /// Every alarm that rose, in order, with its time.
    pub alarms: Vec<(f64, String)>,
}

/// A case and what it gave.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// The fields set and their values.
    pub set: Vec<(String, String)>,
    /// The figures, or why the case did not run (a rule an override broke, a halt).
    pub outcome: Result<Figures, String>,
}

/// Run one case: the scenario at `path` with `set`, to its end.
#[must_use]
pub fn run_case(path: &Path, set: &[(String, String)]) -> Case {
    let outcome = (|| {
        let overrides: Vec<Override> =
            set.iter().map(|(p, v)| format!("{p}={v}").parse::<Override>()).collect::<Result<_, _>>()?;
        let scenario = Scenario::load_with(path, &overrides).map_err(|e| e.to_string())?;
        figures(&scenario)
    })();
    Case { set: set.to_vec(), outcome }
}

/// Run a scenario headless to its end, as `tvc run` does, and measure it.
///
/// # Errors
/// The engine halted (the message says which state diverged).
pub fn figures(s: &Scenario) -> Result<Figures, String> {
    figures_from(s, 0.0)
}

/// [`figures`] measured from `from` s to the end (a campaign's: from the fault on); the
/// alarms and steps are the whole run's.
///
/// # Errors
/// The engine halted (the message says which state diverged).
pub fn figures_from(s: &Scenario, from: f64) -> Result<Figures, String> {
    let mut engine = s.engine();
    let mut rows: Vec<Row> = Vec::with_capacity((s.duration / s.log_interval) as usize + 2);
    let mut seen = 0;
    loop {
        let until = (engine.time() + 1.0).min(s.duration);
        engine.run_until(until).map_err(|h| format!("the engine halted: {h}"))?;
        let done = engine.time() >= s.duration - 0.5 * engine.dt();
        if done {
            engine.log_final_sample();
        }
        let ring = engine.telemetry();
        rows.extend(ring.since(seen).map(crate::sim::telemetry::Sample::values));
        seen = ring.total();
        if done {
            break;
        }
    }
    let spool_limit = s.params.servovalve.spool_limit;
    let window = Window { t0: from, t1: s.duration };
    let m = window::metrics(&rows, window, spool_limit)?;
    let all = rows;
    let rows: Vec<Row> = all.iter().filter(|r| r[0] >= from).copied().collect();
    let interval = s.log_interval;
    let col = |name: &str| column(name).unwrap_or_else(|| unreachable!("{name}"));
    let beyond = ["tilt", "rock"].map(|axis| {
        let (cmd, deg) = (col(&format!("{axis}_cmd_deg")), col(&format!("{axis}_deg")));
        rows.iter().filter(|r| (r[cmd] - r[deg]).abs() > POSITION_ERROR_LIMIT).count() as f64 * interval
    });
    let line = engine.supply().unit_line(&s.params.supply);
    let (ps_tilt, ps_rock) = (col("tilt_ps_psi"), col("rock_ps_psi"));
    let on_flow_limit_s =
        rows.iter().filter(|r| r[ps_tilt].min(r[ps_rock]) < line.pressure - 1.0).count() as f64 * interval;
    let alarms = engine.alarms().history().iter().map(|a| (a.raised, a.kind.to_string())).collect();
    Ok(Figures { axes: m.axes, beyond_limit_s: beyond, on_flow_limit_s, steps: steps(s, &all), alarms })
}

/// Each step command of the scenario, measured on the angle it commands up to the next
/// command of that channel (or the end).
fn steps(s: &Scenario, rows: &[Row]) -> Vec<StepFigures> {
    let commands: Vec<(f64, Channel, f64, f64)> = s
        .events
        .iter()
        .filter_map(|(t, e)| match e.inner() {
            Event::Command { channel, waveform } => Some((*t, *channel, waveform.amplitude, waveform.start)),
            _ => None,
        })
        .collect();
    let mut out = Vec::new();
    for (i, (t, channel, amplitude, start)) in commands.iter().enumerate() {
        let is_step = s.events.iter().any(|(te, e)| {
            te == t && matches!(e.inner(), Event::Command { channel: c, waveform } if c == channel && waveform.shape == Shape::Step)
        });
        let angle = match channel {
            Channel::Pitch => "pitch_deg",
            Channel::Yaw => "yaw_deg",
            Channel::Tilt => "tilt_deg",
            Channel::Rock => "rock_deg",
            _ => continue,
        };
        if !is_step || *amplitude == 0.0 {
            continue;
        }
        let at = t.max(*start);
        let end = commands[i + 1..].iter().find(|c| c.1 == *channel).map_or(s.duration, |c| c.0);
        let k = column(angle).unwrap_or_else(|| unreachable!("{angle}"));
        let span: Vec<(f64, f64)> =
            rows.iter().filter(|r| r[0] >= at && r[0] <= end).map(|r| (r[0] - at, r[k])).collect();
        let Some(&(_, y0)) = span.first() else { continue };
        let tail: Vec<f64> = span.iter().filter(|(t, _)| *t >= (end - at) - 0.05).map(|(_, y)| *y).collect();
        let last = tail.iter().sum::<f64>() / tail.len().max(1) as f64;
        let sign = amplitude.signum();
        let rel = |y: f64| sign * (y - y0) / amplitude.abs();
        let time_to = |f: f64| span.iter().find(|(_, y)| rel(*y) >= f).map(|(t, _)| *t);
        let rise_s = match (time_to(0.1), time_to(0.9)) {
            (Some(a), Some(b)) => b - a,
            _ => f64::NAN,
        };
        let peak = span.iter().map(|(_, y)| rel(*y)).fold(f64::NEG_INFINITY, f64::max);
        let overshoot_pct = 100.0 * (peak - rel(last)).max(0.0);
        let band = 0.02 * amplitude.abs();
        let settling_s = span.iter().rev().find(|(_, y)| (y - last).abs() > band).map_or(0.0, |(t, _)| *t);
        out.push(StepFigures {
            channel: channel.name().to_string(),
            t: at,
            amplitude: *amplitude,
            overshoot_pct,
            rise_s,
            settling_s,
        });
    }
    out
}

/// The table's columns after the fields swept: a name with its unit, and how a case gives it.
type Column = (String, Box<dyn Fn(&Figures) -> String + Sync>);

fn num(x: f64) -> String {
    if x.is_nan() { "—".into() } else { format!("{x:.4}") }
}

/// The figures' columns, the steps' from the first case that ran.
fn columns(cases: &[Case]) -> Vec<Column> {
    let mut cols: Vec<Column> = Vec::new();
    for (k, axis) in ["tilt", "rock"].into_iter().enumerate() {
        cols.push((format!("{axis} peak error (deg)"), Box::new(move |f: &Figures| num(f.axes[k].peak_error_deg))));
        cols.push((format!("{axis} RMS error (deg)"), Box::new(move |f: &Figures| num(f.axes[k].rms_error_deg))));
        cols.push((format!("{axis} beyond ±0.23° (s)"), Box::new(move |f: &Figures| num(f.beyond_limit_s[k]))));
        cols.push((format!("{axis} peak current (mA)"), Box::new(move |f: &Figures| num(f.axes[k].peak_current_ma))));
        cols.push((format!("{axis} lowest supply (psi)"), Box::new(move |f: &Figures| num(f.axes[k].min_supply_psi))));
        cols.push((format!("{axis} spool on stops (s)"), Box::new(move |f: &Figures| num(f.axes[k].at_spool_stops_s))));
    }
    cols.push(("on the flow limit (s)".into(), Box::new(|f: &Figures| num(f.on_flow_limit_s))));
    let steps = cases.iter().find_map(|c| c.outcome.as_ref().ok()).map_or(0, |f| f.steps.len());
    for i in 0..steps {
        let step = move |f: &Figures, g: fn(&StepFigures) -> f64| f.steps.get(i).map_or("—".into(), |s| num(g(s)));
        let label = cases
            .iter()
            .find_map(|c| c.outcome.as_ref().ok().and_then(|f| f.steps.get(i)))
            .map_or(format!("step {}", i + 1), |s| format!("step {} ({} {:+})", i + 1, s.channel, s.amplitude));
        cols.push((format!("{label} overshoot (%)"), Box::new(move |f: &Figures| step(f, |s| s.overshoot_pct))));
        cols.push((format!("{label} rise 10–90 % (s)"), Box::new(move |f: &Figures| step(f, |s| s.rise_s))));
        cols.push((format!("{label} settling ±2 % (s)"), Box::new(move |f: &Figures| step(f, |s| s.settling_s))));
    }
    cols.push((
        "alarms".into(),
        Box::new(|f: &Figures| {
            if f.alarms.is_empty() {
                "none".into()
            } else {
                f.alarms.iter().map(|(t, a)| format!("{a} at {t:.3} s")).collect::<Vec<_>>().join("; ")
            }
        }),
    ));
    cols
}

/// The table as header and rows of text: the fields swept, then the figures (a case that
/// did not run has its reason in the first figure's place).
#[must_use]
pub fn table(cases: &[Case]) -> (Vec<String>, Vec<Vec<String>>) {
    let cols = columns(cases);
    let mut header: Vec<String> =
        cases.first().map_or_else(Vec::new, |c| c.set.iter().map(|(p, _)| p.clone()).collect());
    header.extend(cols.iter().map(|(n, _)| n.clone()));
    let rows = cases
        .iter()
        .map(|c| {
            let mut row: Vec<String> = c.set.iter().map(|(_, v)| v.clone()).collect();
            match &c.outcome {
                Ok(f) => row.extend(cols.iter().map(|(_, g)| g(f))),
                Err(why) => {
                    row.push(format!("not run: {why}"));
                    row.extend(std::iter::repeat_n(String::new(), cols.len() - 1));
                }
            }
            row
        })
        .collect();
    (header, rows)
}

/// The table as markdown.
#[must_use]
pub fn markdown(cases: &[Case]) -> String {
    let (header, rows) = table(cases);
    markdown_table(&header, &rows)
}

/// The table as CSV.
///
/// # Errors
/// Never in practice (it writes to memory).
pub fn csv(cases: &[Case]) -> Result<String, String> {
    let (header, rows) = table(cases);
    csv_table(&header, &rows)
}

/// A header and rows of text as a markdown table (a `|` in a cell escaped).
#[must_use]
pub fn markdown_table<H: AsRef<str>>(header: &[H], rows: &[Vec<String>]) -> String {
    let header: Vec<&str> = header.iter().map(AsRef::as_ref).collect();
    let mut out = format!("| {} |\n|{}|\n", header.join(" | "), vec!["---"; header.len()].join("|"));
    for r in rows {
        out.push_str(&format!("| {} |\n", r.iter().map(|c| c.replace('|', "\\|")).collect::<Vec<_>>().join(" | ")));
    }
    out
}

/// A header and rows of text as CSV.
///
/// # Errors
/// Never in practice (it writes to memory).
pub fn csv_table<H: AsRef<str>>(header: &[H], rows: &[Vec<String>]) -> Result<String, String> {
    let mut w = ::csv::Writer::from_writer(Vec::new());
    w.write_record(header.iter().map(AsRef::as_ref)).map_err(|e| e.to_string())?;
    for r in rows {
        w.write_record(r).map_err(|e| e.to_string())?;
    }
    String::from_utf8(w.into_inner().map_err(|e| e.to_string())?).map_err(|e| e.to_string())
}

/// A plotted line: its label and its (x, y) points.
pub type Line = (String, Vec<(f64, f64)>);

/// A figure against the swept field `x_field`, for each case that ran: one line per value
/// of the other fields swept (labelled with them), its points in the cases' order.
#[must_use]
pub fn series(cases: &[Case], x_field: &str, figure: &str) -> Option<Vec<Line>> {
    let (header, rows) = table(cases);
    let xi = header.iter().position(|h| h == x_field)?;
    let yi = header.iter().position(|h| h == figure)?;
    let fields = cases.first().map_or(0, |c| c.set.len());
    let mut lines: Vec<Line> = Vec::new();
    for r in &rows {
        let (Ok(x), Ok(y)) = (r[xi].parse::<f64>(), r[yi].parse::<f64>()) else { continue };
        let others: Vec<String> = (0..fields).filter(|k| *k != xi).map(|k| format!("{}={}", header[k], r[k])).collect();
        let label = if others.is_empty() { figure.to_string() } else { format!("{figure}, {}", others.join(", ")) };
        match lines.iter_mut().find(|(l, _)| *l == label) {
            Some((_, points)) => points.push((x, y)),
            None => lines.push((label, vec![(x, y)])),
        }
    }
    Some(lines)
}

/// Run every case on `jobs` threads, in the cases' order; `progress` is told each one done.
///
/// # Errors
/// The thread pool cannot be made.
pub fn run_all(
    path: &Path,
    cases: &[Vec<(String, String)>],
    jobs: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Case>, String> {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs.max(1)).build().map_err(|e| e.to_string())?;
    Ok(pool.install(|| {
        cases
            .par_iter()
            .map(|set| {
                let c = run_case(path, set);
                progress();
                c
            })
            .collect()
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grid_and_a_random_design() {
        let a: Swept = "events[0].amplitude=0.1..0.5/5".parse().expect("range");
        let b: Swept = "controller=ilcu,flcu".parse().expect("list");
        let grid = cases(&[a.clone(), b.clone()], None).expect("cases");
        assert_eq!(grid.len(), 10);
        assert_eq!(grid[0], vec![("events[0].amplitude".into(), "0.1".into()), ("controller".into(), "ilcu".into())]);
        assert_eq!(grid[3][0].1, "0.2");
        assert_eq!(grid[9][0].1, "0.5");
        let r1 = cases(&[a.clone(), b.clone()], Some((4, 7))).expect("random");
        assert_eq!(r1, cases(&[a, b], Some((4, 7))).expect("again"), "the same seed, the same design");
        for bad in ["x", "events[0].amplitude=0.1..0.5/1", "a=1..b/3", "a=1,,2"] {
            assert!(bad.parse::<Swept>().is_err(), "{bad}");
        }
    }
}
