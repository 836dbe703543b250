//! Campaigns and sweeps, case by case, so that Python can hand the cases to any
//! `concurrent.futures.Executor` (a process pool, a Dask or Ray cluster) and join what comes
//! back into the table `tvc campaign` or `tvc sweep` prints. A case travels as plain data:
//! the campaign file's text and the case's number; a sweep's case and its figures (postcard
//! bytes, which keep every f64 as it is, NaN included). The local path runs on rayon, as the
//! commands do; either way the table is the same.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use pyo3::prelude::*;
use pyo3::types::PyBytes;
use tvc_core::analysis::campaign::{self, Plan};
use tvc_core::analysis::sweep::{self, Case, Figures};

use crate::convert::{argument_error, config_error, tvc_error};

/// A campaign file's text, its folder (for a relative scenario) standing for where it is.
fn plan(text: &str, base: &str) -> PyResult<Plan> {
    let path = Path::new(base).join("campaign.toml");
    campaign::from_toml_str(&path, text).map(|(p, _)| p).map_err(config_error)
}

fn jobs(jobs: Option<usize>) -> usize {
    jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from)).max(1)
}

/// The worksheet's columns.
#[pyfunction]
pub(crate) fn campaign_columns() -> Vec<&'static str> {
    campaign::COLUMNS.to_vec()
}

/// How many cases the campaign file's text plans.
#[pyfunction]
pub(crate) fn campaign_size(text: &str, base: &str) -> PyResult<usize> {
    Ok(plan(text, base)?.cases().len())
}

/// The whole campaign on this machine's cores: the worksheet's rows, in case order.
#[pyfunction]
#[pyo3(signature = (text, base, jobs=None))]
pub(crate) fn campaign_run(py: Python<'_>, text: &str, base: &str, jobs: Option<usize>) -> PyResult<Vec<Vec<String>>> {
    let plan = plan(text, base)?;
    let n = self::jobs(jobs);
    let rows = py.detach(|| campaign::run(&plan, None, n, &|| ())).map_err(tvc_error)?;
    Ok(rows.into_iter().map(|r| r.cells).collect())
}

/// The healthy twins a process has run, by campaign text, controller and time: each is run
/// once however many of its cases the process is handed.
type Twins = Mutex<HashMap<(String, String, &'static str, u64), Figures>>;

fn twins() -> &'static Twins {
    static TWINS: OnceLock<Twins> = OnceLock::new();
    TWINS.get_or_init(|| Mutex::new(HashMap::new()))
}

/// Case `index` of the campaign: its worksheet row, judged against its healthy twin as
/// `tvc campaign` judges it (what an executor's worker runs).
#[pyfunction]
pub(crate) fn campaign_case(py: Python<'_>, text: &str, base: &str, index: usize) -> PyResult<Vec<String>> {
    let plan = plan(text, base)?;
    let cases = plan.cases();
    let (spec, faults) = cases
        .get(index)
        .ok_or_else(|| argument_error("index", format!("{index}: the campaign has {} cases", cases.len())))?;
    let key = (text.to_string(), base.to_string(), spec.controller.name(), spec.t.to_bits());
    let known = twins().lock().ok().and_then(|t| t.get(&key).cloned());
    let row = py.detach(|| -> Result<campaign::Row, String> {
        let twin = match known {
            Some(f) => f,
            None => {
                let s = plan.scenario_for(spec.controller, &[], 0.0)?;
                let f = sweep::figures_from(&s, spec.t)
                    .map_err(|e| format!("the healthy {} run: {e}", spec.controller.name()))?;
                if let Ok(mut t) = twins().lock() {
                    t.insert(key, f.clone());
                }
                f
            }
        };
        let faulted = plan.scenario_for(spec.controller, faults, spec.t).and_then(|s| sweep::figures_from(&s, spec.t));
        Ok(campaign::judge(&plan, spec, &faulted, &twin))
    });
    Ok(row.map_err(tvc_error)?.cells)
}

/// A sweep's cases: each a list of (field, value), the grid of `set` (`PATH=A..B/N`,
/// `PATH=V1,V2`) or a seeded random design of `random` cases.
#[pyfunction]
#[pyo3(signature = (set, random=None, seed=0))]
pub(crate) fn sweep_cases(set: Vec<String>, random: Option<usize>, seed: u64) -> PyResult<Vec<Vec<(String, String)>>> {
    let swept: Vec<sweep::Swept> =
        set.iter().map(|s| s.parse().map_err(|e: String| argument_error("set", e))).collect::<PyResult<_>>()?;
    sweep::cases(&swept, random.map(|n| (n, seed))).map_err(|e| argument_error("set", e))
}

/// One case of a sweep of the scenario at `path`: what it gave, as bytes to hand back to
/// [`sweep_table`] (what an executor's worker runs).
#[pyfunction]
pub(crate) fn sweep_case<'py>(
    py: Python<'py>,
    path: PathBuf,
    set: Vec<(String, String)>,
) -> PyResult<Bound<'py, PyBytes>> {
    let case = py.detach(|| sweep::run_case(&path, &set));
    let bytes = postcard::to_stdvec(&case).map_err(|e| tvc_error(format!("a sweep case: {e}")))?;
    Ok(PyBytes::new(py, &bytes))
}

/// The sweep's table from its cases' bytes, in the order given: header and rows, as
/// `tvc sweep` prints them.
#[pyfunction]
pub(crate) fn sweep_table(cases: Vec<Vec<u8>>) -> PyResult<(Vec<String>, Vec<Vec<String>>)> {
    let cases: Vec<Case> = cases
        .iter()
        .enumerate()
        .map(|(k, b)| {
            postcard::from_bytes(b)
                .map_err(|e| argument_error("cases", format!("case {k} is not a sweep case's bytes: {e}")))
        })
        .collect::<PyResult<_>>()?;
    Ok(sweep::table(&cases))
}

/// The whole sweep on this machine's cores: header and rows.
#[pyfunction]
#[pyo3(signature = (path, cases, jobs=None))]
pub(crate) fn sweep_run(
    py: Python<'_>,
    path: PathBuf,
    cases: Vec<Vec<(String, String)>>,
    jobs: Option<usize>,
) -> PyResult<(Vec<String>, Vec<Vec<String>>)> {
    let n = self::jobs(jobs);
    let done = py.detach(|| sweep::run_all(&path, &cases, n, &|| ())).map_err(tvc_error)?;
    Ok(sweep::table(&done))
}
