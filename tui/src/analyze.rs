//! `tvc analyze`: margins, bandwidths and requirement checks as markdown tables; Bode plots,
//! step responses and the nonlinear frequency response as SVG; the analysed loops as JSON.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use serde::Serialize;
pub use tvc_core::analysis::report::{
    Analysis, ControllerResult, Faults, SINE_AMPLITUDES, STEPS, analyze, analyze_degraded,
};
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
    let (d_gm, d_pm) = (tvc_core::diag::Delta(d_gm, 2), tvc_core::diag::Delta(d_pm, 1));
    format!("{} ({d_gm} dB, {d_pm}°)", if pass { "PASS" } else { "FAIL" })
}

/// The faults `tvc analyze` was given: `--torque-motors AXIS=N`, `--supply KIND`,
/// `--pump-failed a|b`. The actuator analysed is the one whose torque motors are lost, else
/// the failed pump's, else rock (the thesis' stand).
///
/// # Errors
/// A value is not one of those (the message names the option).
pub fn parse_faults(torque_motors: Option<&str>, supply: Option<&str>, pump: Option<&str>) -> Result<Faults, String> {
    use tvc_core::Axis;
    let mut f = Faults::default();
    let axis = |name: &str| match name {
        "tilt" => Some(Axis::Tilt),
        "rock" => Some(Axis::Rock),
        _ => None,
    };
    let failed_pump = match pump {
        None => None,
        Some("a" | "A") => Some(Axis::Tilt),
        Some("b" | "B") => Some(Axis::Rock),
        Some(other) => return Err(format!("--pump-failed {other}: a (feeds tilt) or b (feeds rock)")),
    };
    f.failed_pump = failed_pump;
    if let Some(p) = failed_pump {
        f.axis = p;
    }
    if let Some(tm) = torque_motors {
        let (a, n) = tm.split_once('=').ok_or_else(|| format!("--torque-motors {tm}: AXIS=N, as tilt=1"))?;
        f.axis = axis(a).ok_or_else(|| format!("--torque-motors {tm}: the axis is tilt or rock"))?;
        let n: u8 = n
            .parse()
            .ok()
            .filter(|n| *n <= 2)
            .ok_or_else(|| format!("--torque-motors {tm}: 0, 1 or 2 working (3 is healthy)"))?;
        f.torque_motors = Some(n);
    }
    if let Some(k) = supply {
        f.supply = Some(
            tvc_core::SupplyKind::ALL
                .into_iter()
                .find(|s| s.name() == k)
                .ok_or_else(|| format!("--supply {k}: hpu, ghu or ghu_accumulator"))?,
        );
    }
    Ok(f)
}

fn delta(a: f64, b: f64, digits: usize) -> String {
    if a.is_finite() && b.is_finite() { tvc_core::diag::Delta(b - a, digits).to_string() } else { "—".into() }
}

fn num(v: f64, digits: usize) -> String {
    if v.is_finite() { format!("{v:.digits$}") } else { "—".into() }
}

/// The degraded system beside the healthy one: each loop's margins and crossovers, each
/// controller's bandwidths and step criteria, healthy, degraded and the change.
#[must_use]
pub fn degraded_markdown(healthy: &Analysis, degraded: &Analysis) -> String {
    let mut s = String::new();
    let p = &healthy.params;
    let _ = writeln!(
        s,
        "# TVC analysis: {} with {}
",
        p.name,
        degraded.faults.describe()
    );
    let _ = writeln!(
        s,
        "The plant degraded, the loop closure units as designed on the healthy configuration; the nonlinear runs \
         command and measure the {} actuator with the faults in force from the start.\n",
        degraded.faults.axis.name()
    );
    margins_section(&mut s, healthy, degraded);
    bandwidth_section(&mut s, healthy, degraded);
    supply_section(&mut s, healthy, degraded);
    let _ = writeln!(s, "\n## The degraded system in full\n");
    s.push_str(&markdown(degraded));
    s
}

/// Each loop's margins and crossovers, healthy against degraded.
fn margins_section(s: &mut String, healthy: &Analysis, degraded: &Analysis) {
    let _ = writeln!(s, "## Loop margins, healthy against degraded\n");
    let _ = writeln!(
        s,
        "| loop | GM healthy (dB) | GM degraded (dB) | Δ | PM healthy (deg) | PM degraded (deg) | Δ | gain crossover healthy → degraded (Hz) |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---|");
    for ((l, h), (_, d)) in healthy.loops.iter().zip(&degraded.loops) {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} → {} |",
            l.name,
            num(h.gain_margin_db, 2),
            num(d.gain_margin_db, 2),
            delta(h.gain_margin_db, d.gain_margin_db, 2),
            num(h.phase_margin_deg, 1),
            num(d.phase_margin_deg, 1),
            delta(h.phase_margin_deg, d.phase_margin_deg, 1),
            hz(h.gain_crossover_hz),
            hz(d.gain_crossover_hz),
        );
    }
}

/// Each controller's closed-loop bandwidths and step criteria, healthy against degraded.
fn bandwidth_section(s: &mut String, healthy: &Analysis, degraded: &Analysis) {
    let _ = writeln!(s, "\n## Closed-loop bandwidth (−3 dB, Hz), healthy against degraded\n");
    let _ = writeln!(s, "| controller | linear | nonlinear 0.25° | nonlinear 0.5° | step criteria passed |");
    let _ = writeln!(s, "|---|---|---|---|---|");
    for (h, d) in healthy.controllers.iter().zip(&degraded.controllers) {
        let lin = |c: &ControllerResult| c.linear.as_ref().map_or(f64::NAN, |(_, bw, _)| *bw);
        let nl = |c: &ControllerResult, k: usize| c.nonlinear.get(k).map_or(f64::NAN, |(_, bw, _)| *bw);
        let passed = |c: &ControllerResult| {
            let all: Vec<bool> = c.steps.iter().flat_map(|(_, cs)| cs.iter().map(|k| k.pass)).collect();
            format!("{}/{}", all.iter().filter(|p| **p).count(), all.len())
        };
        let pair = |a: f64, b: f64| format!("{} → {} ({})", hz(a), hz(b), delta(a, b, 2));
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} → {} |",
            h.kind.name(),
            if d.linear.is_none() && h.linear.is_some() {
                format!("{} → — (its design model's; see the nonlinear)", hz(lin(h)))
            } else {
                pair(lin(h), lin(d))
            },
            pair(nl(h, 0), nl(d, 0)),
            pair(nl(h, 1), nl(d, 1)),
            passed(h),
            passed(d),
        );
    }
}

/// The supply the degraded runs drew on, and each controller's lowest supply pressure.
fn supply_section(s: &mut String, healthy: &Analysis, degraded: &Analysis) {
    let p = &healthy.params;
    let _ = writeln!(s, "\n## The supply, healthy against degraded\n");
    let kind = degraded.faults.supply.unwrap_or(p.supply.kind);
    let unit = match kind {
        tvc_core::SupplyKind::Hpu => Some(("HPU", p.supply.hpu)),
        tvc_core::SupplyKind::Ghu => Some(("GHU", p.supply.ghu)),
        tvc_core::SupplyKind::GhuAccumulator => None,
    };
    match (unit, degraded.faults.failed_pump) {
        (Some((name, u)), Some(pump)) => {
            let (failed, left) = if pump == tvc_core::Axis::Tilt { ("A", "B") } else { ("B", "A") };
            let _ = writeln!(
                s,
                "Pump {failed} failed: {name} {left} alone feeds both actuators, so the degraded runs command both alike. \
                 Its flow limit: {:.0} psi up to {:.0} cis, then {:.2} psi/cis.\n",
                u.pressure, u.flow, u.droop
            );
        }
        (Some((name, u)), None) => {
            let _ = writeln!(
                s,
                "{name}: {:.0} psi up to {:.0} cis a unit, then {:.2} psi/cis.\n",
                u.pressure, u.flow, u.droop
            );
        }
        (None, _) => {
            let _ = writeln!(
                s,
                "The ground unit with accumulator: one source of {:.0} psi, unlimited flow.\n",
                p.supply.accumulator.pressure
            );
        }
    }
    let regulated = unit.map_or(p.supply.accumulator.pressure, |(_, u)| u.pressure);
    let _ = writeln!(
        s,
        "| controller | lowest supply healthy (psi) | degraded (psi) | droop below {regulated:.0} psi | in |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---|");
    for (h, d) in healthy.controllers.iter().zip(&degraded.controllers) {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            h.kind.name(),
            num(h.lowest_supply.0, 0),
            num(d.lowest_supply.0, 0),
            num((regulated - d.lowest_supply.0).max(0.0), 0),
            d.lowest_supply.1
        );
    }
}

/// Bode plots of each loop healthy and degraded on one picture, and the degraded system's
/// own plots. Returns the files written.
///
/// # Errors
/// The folder or a file cannot be written.
pub fn write_degraded_plots(healthy: &Analysis, degraded: &Analysis, dir: &Path) -> Result<Vec<std::path::PathBuf>> {
    let mut out = write_plots(degraded, dir)?;
    let grid = log_grid(0.1, 1000.0, 800);
    for ((l, h), (ld, d)) in healthy.loops.iter().zip(&degraded.loops) {
        let file = dir.join(format!("bode-{}-healthy-against-degraded.svg", slug(l.name)));
        let series = [
            (
                format!("healthy: GM {:.2} dB, PM {:.1}°", h.gain_margin_db, h.phase_margin_deg),
                frequency::bode(&l.open_loop, &grid),
            ),
            (
                format!("{}: GM {:.2} dB, PM {:.1}°", degraded.faults.describe(), d.gain_margin_db, d.phase_margin_deg),
                frequency::bode(&ld.open_loop, &grid),
            ),
        ];
        plots::bodes(&file, &format!("{} ({})", l.name, healthy.params.name), &series)?;
        out.push(file);
    }
    Ok(out)
}
