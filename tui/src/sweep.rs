//! `tvc sweep SCENARIO --set PATH=A..B/N --set PATH=V1,V2`: the scenario run over the grid of
//! overrides (or `--random N` cases drawn with `--seed`), on every core with a progress bar,
//! each run's figures in one table (markdown, CSV or JSON) and, asked, a plot of figures
//! against a swept value. The table is the same whatever `--jobs`.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use tvc_core::analysis::sweep::{self, Swept};

/// How the table is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TableFormat {
    /// A markdown table.
    Markdown,
    /// CSV, a header and a row per case.
    Csv,
    /// JSON: each case's fields and figures (or why it did not run).
    Json,
}

/// What `tvc sweep` was asked.
#[derive(Debug, Clone, clap::Args)]
pub struct SweepArgs {
    /// The scenario every case runs.
    pub scenario: PathBuf,
    /// A field and its values: `PATH=A..B/N` (N values, both ends), `PATH=V1,V2,…`, or one
    /// value for every case; a scenario's field or its configuration's (`params.…`).
    #[arg(long = "set", value_name = "PATH=VALUES", required = true)]
    pub set: Vec<Swept>,
    /// Draw this many cases at random (uniform in each range, one of each list) instead of
    /// the grid.
    #[arg(long, value_name = "N")]
    pub random: Option<usize>,
    /// The random design's seed.
    #[arg(long, default_value_t = 1, requires = "random")]
    pub seed: u64,
    /// Threads, 1 to 256 (default: every core).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=256))]
    pub jobs: Option<u16>,
    /// How the table is written.
    #[arg(long, value_enum, default_value = "markdown")]
    pub format: TableFormat,
    /// Write the table to this file instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// A PNG of figures (columns of the table, as `tilt lowest supply (psi)`) against the
    /// first swept field; give the figure with --figure, once per line.
    #[arg(long, value_name = "FILE.png", requires = "figures")]
    pub plot: Option<PathBuf>,
    /// A figure the plot draws (a column's name); repeat for more.
    #[arg(long = "figure", value_name = "COLUMN")]
    pub figures: Vec<String>,
}

/// Run the sweep and write what was asked.
///
/// # Errors
/// The design is too large, the scenario or a figure's name is wrong, a file cannot be written.
pub fn run(a: &SweepArgs) -> Result<()> {
    // The scenario as written must load: a typo fails at once, not once per case.
    tvc_core::Scenario::load(&a.scenario)?;
    let cases = sweep::cases(&a.set, a.random.map(|n| (n, a.seed))).map_err(anyhow::Error::msg)?;
    let jobs = a.jobs.map_or_else(|| std::thread::available_parallelism().map_or(1, usize::from), usize::from);
    let bar = indicatif::ProgressBar::new(cases.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} runs, {elapsed} (eta {eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix("sweep");
    let ran = sweep::run_all(&a.scenario, &cases, jobs, &|| bar.inc(1)).map_err(anyhow::Error::msg)?;
    bar.finish_and_clear();
    let text = match a.format {
        TableFormat::Markdown => sweep::markdown(&ran),
        TableFormat::Csv => sweep::csv(&ran).map_err(anyhow::Error::msg)?,
        TableFormat::Json => serde_json::to_string_pretty(&ran)? + "\n",
    };
    match &a.out {
        Some(f) => {
            std::fs::write(f, &text).with_context(|| format!("{}", f.display()))?;
            eprintln!("wrote {} ({} runs)", f.display(), ran.len());
        }
        None => print!("{text}"),
    }
    let failed = ran.iter().filter(|c| c.outcome.is_err()).count();
    if failed > 0 {
        eprintln!("{failed} of {} runs did not run (the table says why)", ran.len());
    }
    if let Some(png) = &a.plot {
        let x = &a.set[0].path;
        let mut lines = Vec::new();
        for figure in &a.figures {
            let Some(points) = sweep::series(&ran, x, figure) else {
                let (header, _) = sweep::table(&ran);
                bail!("--figure {figure:?}: not a column; the columns are: {}", header.join(", "));
            };
            lines.extend(points);
        }
        let title = format!("{} over {x}", a.scenario.file_stem().map_or("sweep".into(), |s| s.to_string_lossy()));
        tvc_faces::plot::xy_png(png, &title, x, &lines)?;
        eprintln!("wrote {}", png.display());
    }
    Ok(())
}
