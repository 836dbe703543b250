//! `tvc analyze`: margins, bandwidths and requirement checks as markdown tables; Bode plots,
//! step responses and the nonlinear frequency response as SVG; the analysed loops as JSON.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use serde::Serialize;
pub use tvc_core::analysis::report::{Analysis, ControllerResult, SINE_AMPLITUDES, STEPS, analyze};
use tvc_core::linear::frequency::{self, BodePoint, log_grid};

use crate::plots;

fn hz(v: f64) -> String {
    if v.is_finite() { format!("{v:.2}") } else { "—".into() }
}

/// The analysis as markdown.
#[must_use]
pub fn markdown(a: &Analysis) -> String {
    let mut s = String::new();
    let p = &a.params;
    let _ = writeln!(s, "# TVC analysis: {}\n\n{}\n", p.name, p.description);
    let _ = writeln!(
        s,
        "Linear model: Eqs 3.20-3.26 with Kfdg = {:.0} in·lbf/deg; requirement and sine runs on the nonlinear engine with external torques other than the flexseal off (Sec 3.8).\n",
        p.lcu.kfdg
    );
    if !a.loops.is_empty() {
        let _ = writeln!(s, "## Loop margins (smallest over all crossovers)\n");
        let _ = writeln!(
            s,
            "| loop | gain | GM (dB) | at (Hz) | PM (deg) | at (Hz) | target GM / PM | against the target | gain crossovers (Hz: PM) | phase crossovers (Hz: GM) |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
        for (l, m) in &a.loops {
            let gcs: Vec<String> = m.gain_crossovers.iter().map(|c| format!("{:.2}: {:.1}°", c.hz, c.margin)).collect();
            let pcs: Vec<String> =
                m.phase_crossovers.iter().map(|c| format!("{:.2}: {:.1} dB", c.hz, c.margin)).collect();
            let _ = writeln!(
                s,
                "| {} | {:.4} {} | {:.2} | {} | {:.1} | {} | {:.0} dB / {:.0}° | {} | {} | {} |",
                l.name,
                l.gain.0,
                l.gain.1,
                m.gain_margin_db,
                hz(m.phase_crossover_hz),
                m.phase_margin_deg,
                hz(m.gain_crossover_hz),
                l.target.0,
                l.target.1,
                against_target(m.gain_margin_db - l.target.0, m.phase_margin_deg - l.target.1),
                gcs.join(", "),
                pcs.join(", ")
            );
        }
        s.push('\n');
    }
    let _ = writeln!(s, "## Closed-loop bandwidth (−3 dB)\n");
    let _ = writeln!(
        s,
        "| controller | linear (Hz) | linear stable | nonlinear 0.25° (Hz) | nonlinear 0.5° (Hz) | linear − nonlinear 0.25° (Hz) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for c in &a.controllers {
        let (lin, stable) = c
            .linear
            .as_ref()
            .map_or((f64::NAN, "—".to_string()), |(_, bw, st)| (*bw, if *st { "yes".into() } else { "NO".into() }));
        let nl: Vec<f64> = c.nonlinear.iter().map(|(_, bw, _)| *bw).collect();
        let diff = lin - nl.first().copied().unwrap_or(f64::NAN);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            c.kind.name(),
            hz(lin),
            stable,
            hz(nl.first().copied().unwrap_or(f64::NAN)),
            hz(nl.get(1).copied().unwrap_or(f64::NAN)),
            hz(diff)
        );
    }
    s.push('\n');
    let _ = writeln!(s, "## Requirements (Sec 2.8) on rock steps\n");
    for c in &a.controllers {
        let _ = writeln!(s, "### {}\n", c.kind.name());
        let _ = writeln!(s, "| step | criterion | measured | bound | result |");
        let _ = writeln!(s, "|---|---|---|---|---|");
        for (r, crits) in &c.steps {
            for k in crits {
                let measured = k.measured.map_or("never".to_string(), |v| format!("{v:.3} {}", k.unit));
                let result = if !k.applies {
                    "n/a"
                } else if k.pass {
                    "pass"
                } else {
                    "FAIL"
                };
                let _ = writeln!(s, "| {:.1}° | {} | {} | {} | {} |", r.command, k.name, measured, k.bound, result);
            }
        }
        s.push('\n');
    }
    s
}

/// A loop as exported: `{name, A, B, C, D, input, output}`, matrices as rows.
#[derive(Debug, Serialize, serde::Deserialize, PartialEq)]
#[allow(non_snake_case)] // the matrix names of state-space models
pub struct ExportedLoop {
    /// Loop name.
    pub name: String,
    /// A, rows.
    pub A: Vec<Vec<f64>>,
    /// B, rows.
    pub B: Vec<Vec<f64>>,
    /// C, rows.
    pub C: Vec<Vec<f64>>,
    /// D, rows.
    pub D: Vec<Vec<f64>>,
    /// Input.
    pub input: String,
    /// Output.
    pub output: String,
}

fn rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows()).map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect()).collect()
}

/// The analysed open loops as JSON state-space models.
///
/// # Errors
/// Serialization fails (it does not for finite matrices).
pub fn export_linear(a: &Analysis) -> Result<String> {
    let v: Vec<ExportedLoop> = a
        .loops
        .iter()
        .map(|(l, _)| ExportedLoop {
            name: l.name.to_string(),
            A: rows(&l.open_loop.a),
            B: rows(&l.open_loop.b),
            C: rows(&l.open_loop.c),
            D: rows(&l.open_loop.d),
            input: l.input.to_string(),
            output: l.output.to_string(),
        })
        .collect();
    Ok(serde_json::to_string_pretty(&v)?)
}

/// Write the plots into `dir`: a Bode plot per loop, step responses and the nonlinear
/// frequency response per controller. Returns the files written.
///
/// # Errors
/// The folder or a file cannot be written.
pub fn write_plots(a: &Analysis, dir: &Path) -> Result<Vec<std::path::PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut out = Vec::new();
    let grid = log_grid(0.1, 1000.0, 800);
    for (l, m) in &a.loops {
        let pts: Vec<BodePoint> = frequency::bode(&l.open_loop, &grid);
        let file = dir.join(format!("bode-{}.svg", slug(l.name)));
        plots::bode(
            &file,
            &format!("{} ({}: GM {:.2} dB, PM {:.1}°)", l.name, a.params.name, m.gain_margin_db, m.phase_margin_deg),
            &pts,
        )?;
        out.push(file);
    }
    // Flexseal: Dahl against the older variable-damping model on Fig 2-10's sine.
    let dahl = tvc_core::model::plant::Plant::new(&a.params).parts.flexseal;
    let older = tvc_core::model::flexseal::Flexseal { model: tvc_core::params::FlexsealModel::VariableDamping, ..dahl };
    let dahl = tvc_core::model::flexseal::Flexseal { model: tvc_core::params::FlexsealModel::Dahl, ..dahl };
    let file = dir.join("flexseal-6.14deg-1.64hz.svg");
    let loops = [
        ("Dahl (Eq 2.2)".to_string(), dahl.sine_loop(6.14, 1.64, 2, 1000)),
        ("variable damping (Eq 2.6)".to_string(), older.sine_loop(6.14, 1.64, 2, 1000)),
    ];
    plots::flexseal_loops(&file, &format!("flexseal torque, 6.14° at 1.64 Hz ({})", a.params.name), &loops)?;
    out.push(file);
    for c in &a.controllers {
        let file = dir.join(format!("steps-{}.svg", c.kind.name()));
        let series: Vec<(String, Vec<(f64, f64)>)> = c
            .steps
            .iter()
            .map(|(r, _)| {
                (format!("{:.1}° step", r.command), r.t.iter().zip(&r.y).map(|(t, y)| (*t, y / r.command)).collect())
            })
            .collect();
        plots::steps(
            &file,
            &format!("{}: normalized rock step responses ({})", c.kind.name(), a.params.name),
            &series,
        )?;
        out.push(file);
        let file = dir.join(format!("frequency-response-{}.svg", c.kind.name()));
        let mut curves: Vec<(String, Vec<(f64, f64)>)> = c
            .nonlinear
            .iter()
            .map(|(amp, _, pts)| {
                (format!("nonlinear, {amp}°"), pts.iter().map(|(f, g, _)| (*f, 20.0 * g.log10())).collect())
            })
            .collect();
        if let Some((cl, _, _)) = &c.linear {
            let g = log_grid(1.0, 40.0, 200);
            curves.push(("linear".into(), g.iter().map(|f| (*f, 20.0 * cl.at_hz(*f).norm().log10())).collect()));
        }
        plots::frequency_response(
            &file,
            &format!("{}: closed-loop response θ/θcmd ({})", c.kind.name(), a.params.name),
            &curves,
        )?;
        out.push(file);
    }
    Ok(out)
}

fn slug(name: &str) -> String {
    name.to_lowercase().split_whitespace().collect::<Vec<_>>().join("-")
}

/// Tolerance on a tuned margin against the thesis' target: the loops are tuned to the
/// target, so within this they meet it (docs/controllers.md).
pub const MARGIN_TOLERANCE: (f64, f64) = (0.5, 3.0);

/// "PASS (−0.03 dB, +1.2°)" or "FAIL (…)": achieved minus target, within [`MARGIN_TOLERANCE`].
fn against_target(d_gm: f64, d_pm: f64) -> String {
    let pass = d_gm >= -MARGIN_TOLERANCE.0 && d_pm >= -MARGIN_TOLERANCE.1;
    format!("{} ({d_gm:+.2} dB, {d_pm:+.1}°)", if pass { "PASS" } else { "FAIL" })
}
