//! `tvc.analyze` and `tvc.dispersion`: the linear analysis and the requirement checks of
//! `tvc analyze`, as dictionaries of numbers and NumPy arrays.

use std::sync::atomic::Ordering;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use tvc_core::analysis::{dispersion as spread, report};
use tvc_core::linear::frequency::{self, log_grid};
use tvc_core::{ControllerKind, Params};

use crate::convert::{argument_error, config_error, controller, extract, params_from};

/// The Bode plots' grid, as `tvc analyze --plots` draws them: 0.1–1000 Hz, 800 points.
const BODE: (f64, f64, usize) = (0.1, 1000.0, 800);

fn array<'py>(py: Python<'py>, v: impl IntoIterator<Item = f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_iter(py, v)
}

/// A loop the analysis reports.
struct LoopRow<'a> {
    name: String,
    input: &'static str,
    output: &'static str,
    /// The thesis' targets (gain margin dB, phase margin deg), where it sets them.
    target: Option<(f64, f64)>,
    open_loop: std::borrow::Cow<'a, tvc_core::linear::StateSpace>,
    margins: frequency::Margins,
}

/// The analysis of `tvc analyze`: every loop's margins with its Bode data, and per
/// controller the linear bandwidth, the nonlinear bandwidths with their sine points and the
/// Section 2.8 steps with their criteria. Runs without the interpreter lock.
#[pyfunction]
#[pyo3(signature = (config=None, controller=None))]
pub(crate) fn analyze<'py>(
    py: Python<'py>,
    config: Option<&Bound<'py, PyAny>>,
    controller: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let (params, _) = params_from(config)?;
    let only = controller.map(|n| crate::convert::controller(n, &ControllerKind::LOOP_CLOSURE)).transpose()?;
    // Touch NumPy's API before the work: a Ctrl-C pending when it is first reached would
    // fail its import inside rust-numpy.
    let _ = PyArray1::<f64>::zeros(py, 0, false);
    let faults = report::Faults::default();
    let a = crate::interruptible(py, |cancel| {
        report::analyze_unless(&params, only, &faults, &mut |_, _, _| {}, &|| cancel.load(Ordering::Relaxed))
    })?
    .map_err(|e| crate::EngineHalted::new_err(format!("{}: {}", e.what, e.halt)))?
    .ok_or_else(|| pyo3::exceptions::PyKeyboardInterrupt::new_err("analyze interrupted"))?;
    py.check_signals()?;
    let out = PyDict::new(py);
    out.set_item("config", &a.params.name)?;
    let grid = log_grid(BODE.0, BODE.1, BODE.2);
    let loops = PyList::empty(py);
    for l in &loop_rows(&a, &params, only) {
        loops.append(loop_dict(py, l, &grid)?)?;
    }
    out.set_item("loops", loops)?;
    let controllers = PyDict::new(py);
    for c in &a.controllers {
        controllers.set_item(c.kind.name(), controller_dict(py, c)?)?;
    }
    out.set_item("controllers", controllers)?;
    Ok(out)
}

/// The loop closure units' loops as `tvc analyze` breaks them, and the feedback-linearized
/// controller's at the current as the dispersion does: the same loops from both.
fn loop_rows<'a>(a: &'a report::Analysis, params: &Params, only: Option<ControllerKind>) -> Vec<LoopRow<'a>> {
    let mut loops_of: Vec<LoopRow<'_>> = a
        .loops
        .iter()
        .map(|(l, m)| LoopRow {
            name: l.name.to_string(),
            input: l.input,
            output: l.output,
            target: Some(l.target),
            open_loop: std::borrow::Cow::Borrowed(&l.open_loop),
            margins: m.clone(),
        })
        .collect();
    if only.is_none_or(|k| k == ControllerKind::FeedbackLinearized) {
        for (name, open_loop) in spread::linear_loops(params, params, ControllerKind::FeedbackLinearized).0 {
            let margins = frequency::margins(&open_loop, 0.01, 2000.0);
            loops_of.push(LoopRow {
                name,
                input: "valve current, mA",
                output: "the state feedback's current (observer, design model, gains), mA",
                target: None,
                open_loop: std::borrow::Cow::Owned(open_loop),
                margins,
            });
        }
    }
    loops_of
}

/// A loop's margins, targets and Bode data over `grid`.
fn loop_dict<'py>(py: Python<'py>, l: &LoopRow<'_>, grid: &[f64]) -> PyResult<Bound<'py, PyDict>> {
    let m = &l.margins;
    let d = PyDict::new(py);
    d.set_item("name", &l.name)?;
    d.set_item("input", l.input)?;
    d.set_item("output", l.output)?;
    d.set_item("gain_margin_db", m.gain_margin_db)?;
    d.set_item("phase_crossover_hz", m.phase_crossover_hz)?;
    d.set_item("phase_margin_deg", m.phase_margin_deg)?;
    d.set_item("gain_crossover_hz", m.gain_crossover_hz)?;
    d.set_item("target_gain_margin_db", l.target.map(|t| t.0))?;
    d.set_item("target_phase_margin_deg", l.target.map(|t| t.1))?;
    let pts = frequency::bode(&l.open_loop, grid);
    let bode = PyDict::new(py);
    bode.set_item("hz", array(py, pts.iter().map(|p| p.hz)))?;
    bode.set_item("db", array(py, pts.iter().map(|p| p.db)))?;
    bode.set_item("deg", array(py, pts.iter().map(|p| p.deg)))?;
    d.set_item("bode", bode)?;
    Ok(d)
}

/// A controller's linear bandwidth, its nonlinear sines and its steps with their criteria.
fn controller_dict<'py>(py: Python<'py>, c: &report::ControllerResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    if let Some((_, bw, stable)) = &c.linear {
        d.set_item("linear_bandwidth_hz", *bw)?;
        d.set_item("linear_stable", *stable)?;
    } else {
        d.set_item("linear_bandwidth_hz", py.None())?;
        d.set_item("linear_stable", py.None())?;
    }
    let sines = PyList::empty(py);
    for (amplitude, bw, points) in &c.nonlinear {
        let s = PyDict::new(py);
        s.set_item("amplitude_deg", *amplitude)?;
        s.set_item("bandwidth_hz", *bw)?;
        s.set_item("hz", array(py, points.iter().map(|p| p.0)))?;
        s.set_item("gain", array(py, points.iter().map(|p| p.1)))?;
        s.set_item("phase_deg", array(py, points.iter().map(|p| p.2)))?;
        sines.append(s)?;
    }
    d.set_item("nonlinear", sines)?;
    let steps = PyList::empty(py);
    for (response, criteria) in &c.steps {
        let s = PyDict::new(py);
        s.set_item("command_deg", response.command)?;
        s.set_item("t", array(py, response.t.iter().copied()))?;
        s.set_item("y", array(py, response.y.iter().copied()))?;
        let list = PyList::empty(py);
        for k in criteria.iter().filter(|k| k.applies) {
            let cd = PyDict::new(py);
            cd.set_item("name", k.name)?;
            cd.set_item("measured", k.measured)?;
            cd.set_item("bound", &k.bound)?;
            cd.set_item("unit", k.unit)?;
            cd.set_item("passed", k.pass)?;
            list.append(cd)?;
        }
        s.set_item("criteria", list)?;
        steps.append(s)?;
    }
    d.set_item("steps", steps)?;
    Ok(d)
}

/// A dispersion as `tvc analyze --dispersion`: `plan` is a dict with ``samples`` and
/// optionally ``config`` (default flight), ``seed`` (1), ``controllers`` (all three) and
/// ``ranges`` (a ranges file; default the embedded one). Returns, per controller, each
/// quantity per sample as arrays, and the factors drawn. Runs on every core, without the
/// interpreter lock; Ctrl-C stops it once the samples under way are done.
#[pyfunction]
pub(crate) fn dispersion<'py>(py: Python<'py>, plan: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyDict>> {
    const KEYS: [&str; 5] = ["samples", "config", "seed", "controllers", "ranges"];
    for k in plan.keys() {
        let k: String = extract(&k, "plan", "a dict keyed by str")?;
        if !KEYS.contains(&k.as_str()) {
            return Err(argument_error("plan", format!("unknown key `{k}` (known: {})", KEYS.join(", "))));
        }
    }
    let samples: usize = match plan.get_item("samples")? {
        None => return Err(argument_error("plan", "`samples` is required")),
        Some(n) => extract(&n, "plan[\"samples\"]", "a whole number")?,
    };
    if !(1..=100_000).contains(&samples) {
        return Err(argument_error("plan[\"samples\"]", format!("{samples}: 1 to 100000")));
    }
    let (nominal, _) = params_from(plan.get_item("config")?.as_ref())?;
    let seed: u64 = plan.get_item("seed")?.map_or(Ok(1), |s| extract(&s, "plan[\"seed\"]", "a whole number ≥ 0"))?;
    let controllers: Vec<ControllerKind> = match plan.get_item("controllers")? {
        None => spread::CONTROLLERS.to_vec(),
        Some(list) => {
            let names: Vec<String> = extract(&list, "plan[\"controllers\"]", "a list of controller names")?;
            names.iter().map(|n| controller(n, &ControllerKind::LOOP_CLOSURE)).collect::<PyResult<_>>()?
        }
    };
    let ranges = match plan.get_item("ranges")? {
        None => spread::Ranges::embedded(),
        Some(p) => {
            let path: std::path::PathBuf = extract(&p, "plan[\"ranges\"]", "a ranges file's path")?;
            spread::Ranges::load(&path).map_err(config_error)?
        }
    };
    let _ = PyArray1::<f64>::zeros(py, 0, false);
    let plan = spread::Plan { nominal: &nominal, ranges: &ranges, samples, seed, controllers: &controllers };
    let d = crate::interruptible(py, |cancel| plan.run_unless(&|| {}, &|| cancel.load(Ordering::Relaxed)))?
        .map_err(|e| {
            crate::ConfigError::new_err(format!("a sample is out of range: field `{}`: {}", e.field, e.message))
        })?
        .ok_or_else(|| pyo3::exceptions::PyKeyboardInterrupt::new_err("dispersion interrupted"))?;
    let out = PyDict::new(py);
    out.set_item("config", &d.nominal.name)?;
    out.set_item("seed", d.seed)?;
    let fields: Vec<&str> = d.ranges.0.iter().map(|r| r.field.as_str()).collect();
    out.set_item("parameters", fields.clone())?;
    let factors = PyDict::new(py);
    for (i, f) in fields.iter().enumerate() {
        factors.set_item(*f, array(py, d.samples.iter().map(|s| s.factors[i])))?;
    }
    out.set_item("factors", factors)?;
    let per = PyDict::new(py);
    for kind in &controllers {
        let c = PyDict::new(py);
        let of = |f: &dyn Fn(&spread::ControllerOutcome) -> Option<f64>| array(py, d.values(*kind, f));
        let loops: Vec<String> = d
            .nominal_outcome
            .iter()
            .find(|o| o.kind == *kind)
            .map(|o| o.margins.iter().map(|m| m.0.clone()).collect())
            .unwrap_or_default();
        let spreads = PyDict::new(py);
        for name in loops {
            let l = PyDict::new(py);
            l.set_item("gain_margin_db", of(&|o| o.margins.iter().find(|m| m.0 == name).map(|m| m.1)))?;
            l.set_item("phase_margin_deg", of(&|o| o.margins.iter().find(|m| m.0 == name).map(|m| m.2)))?;
            spreads.set_item(name, l)?;
        }
        c.set_item("loops", spreads)?;
        c.set_item("linear_bandwidth_hz", of(&|o| o.bandwidth.map(|b| b.0)))?;
        c.set_item("all_criteria_pass_rate", d.all_pass_rate(*kind))?;
        let rates = PyDict::new(py);
        for &step in &report::STEPS {
            let names: Vec<&str> = d
                .nominal_outcome
                .iter()
                .find(|o| o.kind == *kind)
                .and_then(|o| o.steps.iter().find(|s| s.0 == step))
                .map(|s| s.1.iter().map(|c| c.0).collect())
                .unwrap_or_default();
            let r = PyDict::new(py);
            for n in names {
                r.set_item(n, d.pass_rate(*kind, step, n))?;
            }
            rates.set_item(step, r)?;
        }
        c.set_item("pass_rates", rates)?;
        per.set_item(kind.name(), c)?;
    }
    out.set_item("controllers", per)?;
    Ok(out)
}
