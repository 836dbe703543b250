//! `tvc analyze --dispersion N`: run the core's dispersion on every core with a progress bar,
//! print the distributions as markdown and plot histograms and closed-loop envelopes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use tvc_core::ControllerKind;
use tvc_core::analysis::dispersion::{self, ControllerOutcome, Dispersion, Plan, bode_grid, quantile};
use tvc_core::analysis::report::STEPS;

use crate::plots;

/// Run the plan with a progress bar on standard error while it runs.
///
/// # Errors
/// A sample leaves a parameter's sane range.
pub fn run(plan: &Plan, ranges_file: Option<&Path>) -> Result<Dispersion> {
    let bar = indicatif::ProgressBar::new(plan.samples as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} samples, {elapsed} (eta {eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(format!("dispersion of {} on {} threads", plan.nominal.name, rayon::current_num_threads()));
    let d = plan.run(&|| bar.inc(1)).map_err(|e| {
        bar.finish_and_clear();
        // Named in the ranges file, with its line, when the ranges came from one.
        match ranges_file.and_then(|f| Some((f, std::fs::read_to_string(f).ok()?))) {
            Some((f, text)) => anyhow::anyhow!("{}", e.in_file(f, &text)),
            None => anyhow::anyhow!("a sample is out of range: field `{}`: {}", e.field, e.message),
        }
    })?;
    bar.finish_and_clear();
    Ok(d)
}

/// The quantities whose distributions are reported: name, unit and how to read them.
type Quantity = (String, &'static str, Box<dyn Fn(&ControllerOutcome) -> Option<f64>>);

fn quantities(d: &Dispersion, kind: ControllerKind) -> Vec<Quantity> {
    let mut q: Vec<Quantity> = Vec::new();
    let loops: Vec<String> = d
        .nominal_outcome
        .iter()
        .find(|c| c.kind == kind)
        .map(|c| c.margins.iter().map(|m| m.0.clone()).collect())
        .unwrap_or_default();
    for name in loops {
        let (a, b) = (name.clone(), name.clone());
        q.push((format!("{name}: GM"), "dB", Box::new(move |c| c.margins.iter().find(|m| m.0 == a).map(|m| m.1))));
        q.push((format!("{name}: PM"), "deg", Box::new(move |c| c.margins.iter().find(|m| m.0 == b).map(|m| m.2))));
    }
    q.push(("linear closed-loop bandwidth".into(), "Hz", Box::new(|c| c.bandwidth.map(|b| b.0))));
    q
}

/// The report: what was dispersed, per controller the percentiles of every margin and the
/// bandwidth, and the pass rate of every Sec 2.8 criterion.
#[must_use]
pub fn markdown(d: &Dispersion, ranges_name: &str) -> String {
    let mut s = String::new();
    let n = d.samples.len();
    let _ = writeln!(s, "# Dispersion: {} ({n} samples, seed {})\n", d.nominal.name, d.seed);
    let _ = writeln!(
        s,
        "Plant parameters drawn uniformly from `{ranges_name}`; the controllers stay designed on the nominal \
         configuration. Margins and bandwidth on the linear model of each sample; steps on the nonlinear engine.\n"
    );
    let _ = writeln!(s, "| parameter | factor range | source |\n|---|---|---|");
    for r in &d.ranges.0 {
        let _ = writeln!(s, "| `{}` | {:.3}–{:.3} | {} |", r.field, r.low, r.high, r.source);
    }
    for kind in dispersion::CONTROLLERS.iter().filter(|k| d.nominal_outcome.iter().any(|c| c.kind == **k)) {
        let _ = writeln!(s, "\n## {}\n", kind.name());
        let _ = writeln!(s, "| quantity | nominal | min | 5 % | median | 95 % | max |\n|---|---|---|---|---|---|---|");
        let nominal = d.nominal_outcome.iter().find(|c| c.kind == *kind);
        for (name, unit, f) in quantities(d, *kind) {
            let v = d.values(*kind, &f);
            let nom = nominal.and_then(&f).map_or("—".into(), number);
            let q: Vec<String> = [0.0, 0.05, 0.5, 0.95, 1.0].iter().map(|&p| number(quantile(&v, p))).collect();
            let _ = writeln!(s, "| {name} ({unit}) | {nom} | {} |", q.join(" | "));
        }
        let stable = d.values(*kind, |c| c.bandwidth.map(|b| f64::from(u8::from(b.1))));
        if !stable.is_empty() {
            let fraction = stable.iter().sum::<f64>() / stable.len() as f64;
            let _ = writeln!(s, "\nLinear closed loop stable in {:.1} % of the samples.", 100.0 * fraction);
            if fraction < 1.0 {
                let _ = writeln!(
                    s,
                    "\n**Warning:** the linear closed loop is unstable in {:.1} % of the samples. Their step \
                     pass rates below come from short nonlinear steps, which saturation can keep bounded: an \
                     unstable sample that passes its steps is not a sound design.",
                    100.0 * (1.0 - fraction)
                );
            }
        }
        let heads: Vec<String> = STEPS.iter().map(|a| format!("{a}° step")).collect();
        let _ = writeln!(s, "\n| pass rate | {} |\n|---|{}", heads.join(" | "), "---|".repeat(STEPS.len()));
        let names: Vec<&str> = nominal
            .map(|c| c.steps.iter().flat_map(|(_, ch)| ch.iter().map(|(n, _)| *n)).collect())
            .unwrap_or_default();
        let mut seen = Vec::new();
        for name in names {
            if seen.contains(&name) {
                continue;
            }
            seen.push(name);
            let cells: Vec<String> = STEPS
                .iter()
                .map(|&a| d.pass_rate(*kind, a, name).map_or("n/a".into(), |r| format!("{:.1} %", 100.0 * r)))
                .collect();
            let _ = writeln!(s, "| {name} | {} |", cells.join(" | "));
        }
        let _ = writeln!(
            s,
            "\nEvery criterion of every step passed in {:.1} % of the samples.",
            100.0 * d.all_pass_rate(*kind)
        );
    }
    s
}

/// Two decimals, `∞` for a margin without a crossover.
fn number(x: f64) -> String {
    if x.is_infinite() { "∞".into() } else { format!("{x:.2}") }
}

fn slug(name: &str) -> String {
    name.to_lowercase()
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect::<String>()
        .split('-')
        .filter(|p| !p.is_empty())
        .collect::<Vec<_>>()
        .join("-")
}

/// Write a histogram per quantity (a panel per controller that has it) and the closed-loop
/// envelopes into `dir`. Returns the files written.
///
/// # Errors
/// The folder or a file cannot be written.
pub fn write_plots(d: &Dispersion, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut out = Vec::new();
    let bins = (2.0 * (d.samples.len() as f64).sqrt()).ceil().clamp(8.0, 40.0) as usize;
    for kind in dispersion::CONTROLLERS {
        let Some(nominal) = d.nominal_outcome.iter().find(|c| c.kind == kind) else { continue };
        let q = quantities(d, kind);
        let margins: Vec<(String, Vec<f64>, f64)> = q
            .iter()
            .filter(|(_, unit, _)| *unit != "Hz")
            .map(|(name, unit, f)| (format!("{name} ({unit})"), d.values(kind, f), f(nominal).unwrap_or(f64::NAN)))
            .collect();
        for (name, values, nom) in margins {
            let file = dir.join(format!("histogram-{}-{}.svg", kind.name(), slug(&name)));
            let unit = if name.ends_with("(dB)") { "margin (dB)" } else { "margin (deg)" };
            plots::histograms(
                &file,
                &format!("{}: {name}, {} samples", d.nominal.name, values.len()),
                unit,
                &[(name, values, nom)],
                bins,
            )?;
            out.push(file);
        }
    }
    let bw: Vec<(String, Vec<f64>, f64)> = dispersion::CONTROLLERS
        .iter()
        .filter_map(|&k| {
            let nominal = d.nominal_outcome.iter().find(|c| c.kind == k)?.bandwidth?.0;
            Some((k.name().to_string(), d.values(k, |c| c.bandwidth.map(|b| b.0)), nominal))
        })
        .collect();
    if !bw.is_empty() {
        let file = dir.join("histogram-bandwidth.svg");
        plots::histograms(
            &file,
            &format!("{}: linear closed-loop bandwidth", d.nominal.name),
            "bandwidth (Hz)",
            &bw,
            bins,
        )?;
        out.push(file);
    }
    let grid = bode_grid();
    let envelopes: Vec<plots::Envelope> = dispersion::CONTROLLERS
        .iter()
        .filter_map(|&k| {
            let nominal = d.nominal_outcome.iter().find(|c| c.kind == k)?.magnitude_db.clone();
            if nominal.is_empty() {
                return None;
            }
            let curves: Vec<&Vec<f64>> = d
                .outcomes
                .iter()
                .filter_map(|o| o.iter().find(|c| c.kind == k))
                .map(|c| &c.magnitude_db)
                .filter(|m| m.len() == grid.len())
                .collect();
            let low = (0..grid.len()).map(|i| curves.iter().map(|c| c[i]).fold(f64::INFINITY, f64::min)).collect();
            let high = (0..grid.len()).map(|i| curves.iter().map(|c| c[i]).fold(f64::NEG_INFINITY, f64::max)).collect();
            Some(plots::Envelope { name: k.name().to_string(), nominal, low, high })
        })
        .collect();
    let file = dir.join("bode-envelope.svg");
    plots::envelopes(
        &file,
        &format!("{}: closed-loop θ/θcmd, nominal and the band of {} samples", d.nominal.name, d.samples.len()),
        &grid,
        &envelopes,
    )?;
    out.push(file);
    Ok(out)
}
