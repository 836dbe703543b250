//! `tvc compare A.csv B.csv`: two recordings side by side: the largest difference of each
//! chosen signal over the time they share, the metrics of a window for each with B − A,
//! and the traces overlaid in a PNG (A solid, B dashed).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::Serialize;
use tvc_core::Params;
use tvc_core::analysis::signals::{self, Row, Signal};
use tvc_core::analysis::window::{self, Metrics, Window};

/// What `tvc compare` was asked.
#[derive(Debug, Clone, clap::Args)]
pub struct CompareArgs {
    /// The first recording (CSV of telemetry.md's columns, or MCAP): drawn solid.
    #[arg(required_unless_present = "list")]
    pub a: Option<PathBuf>,
    /// The second recording: drawn dashed over the first.
    #[arg(required_unless_present = "list")]
    pub b: Option<PathBuf>,
    /// Name every signal `--signals` takes, with its unit and meaning, and stop.
    #[arg(long)]
    pub list: bool,
    /// The signals compared and drawn, by name (`tvc compare --list` names them all).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "pitch_deg,yaw_deg,pitch_error_deg,yaw_error_deg,tilt_ic_ma,rock_ic_ma"
    )]
    pub signals: Vec<String>,
    /// The metrics of this window for each run, and B − A, `T0..T1` s.
    #[arg(long, value_name = "T0..T1")]
    pub metrics: Option<Window>,
    /// Draw the signals of both runs overlaid into this PNG.
    #[arg(long, value_name = "OUT.png")]
    pub plot: Option<PathBuf>,
    /// The configuration the runs used (for the spool stops and the flexseal spring).
    #[arg(long, default_value = "flight")]
    pub config: String,
    /// Write JSON instead of markdown.
    #[arg(long)]
    pub json: bool,
}

/// The largest difference of one signal between the runs.
#[derive(Debug, Clone, Serialize)]
pub struct Difference {
    /// The signal.
    pub signal: String,
    /// Its unit.
    pub unit: &'static str,
    /// Largest |B − A| at A's sample times inside both runs (B interpolated).
    pub max_abs: f64,
    /// When it is, s.
    pub at: f64,
    /// RMS of B − A there.
    pub rms: f64,
}

/// The comparison.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// Rows of A and of B.
    pub rows: [usize; 2],
    /// The time both cover, s.
    pub common: [f64; 2],
    /// Per signal.
    pub differences: Vec<Difference>,
    /// A's and B's metrics over the window, when asked.
    pub metrics: Option<[Metrics; 2]>,
}

fn resolve(names: &[String]) -> Result<Vec<&'static Signal>> {
    names
        .iter()
        .map(|n| {
            signals::find(n.trim()).ok_or_else(|| {
                let close: Vec<String> = signals::search(n.trim().split('_').next().unwrap_or(""))
                    .into_iter()
                    .take(8)
                    .map(|s| s.name.clone())
                    .collect();
                anyhow::anyhow!(
                    "--signals: no signal `{n}`{}",
                    if close.is_empty() { String::new() } else { format!(" (like: {})", close.join(", ")) }
                )
            })
        })
        .collect()
}

/// Compare two runs' rows.
///
/// # Errors
/// A signal is unknown, the runs share no time, or the window holds no row of one.
pub fn compare(a: &[Row], b: &[Row], names: &[String], window: Option<Window>, params: &Params) -> Result<Comparison> {
    let chosen = resolve(names)?;
    let span = |r: &[Row]| (r.first().map_or(f64::NAN, |x| x[0]), r.last().map_or(f64::NAN, |x| x[0]));
    let ((a0, a1), (b0, b1)) = (span(a), span(b));
    let common = [a0.max(b0), a1.min(b1)];
    if common[1].partial_cmp(&common[0]).is_none_or(std::cmp::Ordering::is_lt) {
        bail!("the runs share no time: A covers {a0}..{a1} s, B {b0}..{b1} s");
    }
    let differences = chosen
        .iter()
        .map(|s| {
            let (ta, tb) = (s.trace(a, params), s.trace(b, params));
            let (mut max_abs, mut at, mut sq, mut n) = (0.0f64, common[0], 0.0, 0usize);
            for p in ta.iter().filter(|p| p[0] >= common[0] && p[0] <= common[1]) {
                if let Some(v) = window::value_at(&tb, p[0]) {
                    let d = v - p[1];
                    if d.abs() > max_abs {
                        (max_abs, at) = (d.abs(), p[0]);
                    }
                    sq += d * d;
                    n += 1;
                }
            }
            Difference {
                signal: s.name.clone(),
                unit: s.unit,
                max_abs,
                at,
                rms: if n == 0 { 0.0 } else { (sq / n as f64).sqrt() },
            }
        })
        .collect();
    let limit = params.servovalve.spool_limit;
    let metrics = match window {
        Some(w) => Some([
            window::metrics(a, w, limit).map_err(|e| anyhow::anyhow!("A: {e}"))?,
            window::metrics(b, w, limit).map_err(|e| anyhow::anyhow!("B: {e}"))?,
        ]),
        None => None,
    };
    Ok(Comparison { rows: [a.len(), b.len()], common, differences, metrics })
}

impl Comparison {
    /// As markdown.
    #[must_use]
    pub fn markdown(&self, a: &Path, b: &Path) -> String {
        let mut out = format!(
            "A: {} ({} rows)\nB: {} ({} rows)\ncompared over {}..{} s\n\n| signal | max abs(B − A) | at (s) | RMS(B − A) |\n|---|---:|---:|---:|\n",
            a.display(),
            self.rows[0],
            b.display(),
            self.rows[1],
            tvc_core::diag::Num(self.common[0]),
            tvc_core::diag::Num(self.common[1]),
        );
        for d in &self.differences {
            out.push_str(&format!("| {} ({}) | {:.5} | {:.3} | {:.5} |\n", d.signal, d.unit, d.max_abs, d.at, d.rms));
        }
        if let Some([ma, mb]) = &self.metrics {
            out.push_str(&format!(
                "\nmetrics over {} (A: {} rows, B: {} rows)\n\n{}",
                ma.window,
                ma.rows,
                mb.rows,
                ma.table(Some(mb))
            ));
        }
        out
    }
}

/// `tvc compare`: read, compare, print, draw.
///
/// # Errors
/// A recording cannot be read (file, line and field named), a signal is unknown, or the
/// picture cannot be written.
pub fn run(args: &CompareArgs) -> Result<()> {
    if args.list {
        for s in signals::search("") {
            println!("{:<24} {:<8} {}", s.name, s.unit, s.description);
        }
        return Ok(());
    }
    let (Some(path_a), Some(path_b)) = (&args.a, &args.b) else { bail!("tvc compare A B: two recordings") };
    let params = match tvc_core::Opening::resolve(Some(&args.config), None, "flight") {
        Ok(tvc_core::Opening::Config { params, .. }) => *params,
        Ok(tvc_core::Opening::Scenario(s)) => s.params,
        Err(e) => bail!("--config: {e}"),
    };
    let a = tvc_core::replay::read_rows(path_a).map_err(anyhow::Error::msg)?;
    let b = tvc_core::replay::read_rows(path_b).map_err(anyhow::Error::msg)?;
    if a.is_empty() || b.is_empty() {
        bail!("{}: no rows", if a.is_empty() { path_a.display() } else { path_b.display() });
    }
    let c = compare(&a, &b, &args.signals, args.metrics, &params)?;
    if args.json {
        println!("{}", serde_json::to_string(&c)?);
    } else {
        print!("{}", c.markdown(path_a, path_b));
    }
    if let Some(out) = &args.plot {
        let chosen = resolve(&args.signals)?;
        let name = |p: &Path| p.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        let strips: Vec<tvc_faces::overlay::Strip> = chosen
            .iter()
            .map(|s| tvc_faces::overlay::Strip {
                title: s.label(),
                series: [(&a, path_a, 0), (&b, path_b, 1)]
                    .into_iter()
                    .map(|(rows, path, run)| tvc_faces::overlay::Series {
                        label: format!("{} {}", ["A", "B"][run], name(path)),
                        points: s.trace(rows, &params),
                        run,
                    })
                    .collect(),
            })
            .collect();
        let (t0, t1) = args.metrics.map_or((c.common[0], c.common[1]), |w| (w.t0, w.t1));
        let title = format!("{} (A, solid) against {} (B, dashed)", name(path_a), name(path_b));
        tvc_faces::overlay::write_png(out, &title, &strips, t0, t1).with_context(|| format!("{}", out.display()))?;
        eprintln!("overlay: {}", out.display());
    }
    Ok(())
}
