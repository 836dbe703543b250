//! `tvc campaign`: the fault analyzer. Every malfunction (or a list) × when it strikes × a
//! manoeuvre × the controllers asked, each run beside its healthy twin, written as an FMEA
//! worksheet (markdown and CSV) and a heatmap (fault × time, coloured by severity). `--shard
//! K/N` runs every N-th case for a job array; `tvc campaign merge` joins the shards' CSVs
//! into the worksheet one run writes, byte for byte.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use tvc_core::analysis::campaign::{self, Plan};
use tvc_core::analysis::sweep::Swept;

/// What `tvc campaign` was asked.
#[derive(Debug, Clone, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct CampaignArgs {
    /// Join shards instead of running.
    #[command(subcommand)]
    pub merge: Option<Merge>,
    /// A campaign file (`scenario`, `times`, optionally `faults`, `pairs`, `controllers`), or
    /// a scenario: the manoeuvre, with the flags below.
    pub file: Option<PathBuf>,
    /// The faults, in the command language, comma-separated (`tm rock 1,pump a fail`), or
    /// `all` (every malfunction the engine knows).
    #[arg(long, default_value = "all")]
    pub faults: String,
    /// Also every pair of the faults, struck together.
    #[arg(long)]
    pub pairs: bool,
    /// When they strike: `T1,T2,…` or `A..B/N`, s.
    #[arg(long)]
    pub times: Option<String>,
    /// The controllers, comma-separated (default: the manoeuvre's).
    #[arg(long, value_delimiter = ',')]
    pub controllers: Vec<String>,
    /// Threads, 1 to 256 (default: every core); the worksheet is the same whatever.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=256))]
    pub jobs: Option<u16>,
    /// Run only every N-th case from the K-th, `K/N` (a job array's task).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Write `fmea.md`, `fmea.csv` and `heatmap.png` here (default: the markdown on
    /// standard output).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// `tvc campaign merge`.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum Merge {
    /// Join the shards' `fmea.csv` into the worksheet one run writes.
    Merge {
        /// The shards' CSV worksheets.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Where the joined `fmea.md`, `fmea.csv` and `heatmap.png` go.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
}

fn shard(s: &str) -> Result<(usize, usize)> {
    let (k, n) = s.split_once('/').context("--shard K/N, as 2/8")?;
    let (k, n): (usize, usize) = (k.trim().parse()?, n.trim().parse()?);
    if !(1..=n).contains(&k) {
        bail!("--shard {s}: K is 1 to N");
    }
    Ok((k, n))
}

/// The plan, and the path of its manoeuvre's scenario.
fn plan(a: &CampaignArgs, file: &Path) -> Result<(Plan, PathBuf)> {
    let text = std::fs::read_to_string(file).with_context(|| format!("{}", file.display()))?;
    // A campaign file names a scenario; a scenario file names a configuration.
    if text.lines().any(|l| l.trim_start().starts_with("scenario")) {
        return Ok(campaign::load_with_source(file)?);
    }
    let scenario = tvc_core::Scenario::load(file)?;
    let times = a.times.as_deref().context("--times T1,T2 or A..B/N: when the faults strike")?;
    let swept: Swept = format!("times={times}").parse().map_err(anyhow::Error::msg)?;
    let times: Vec<f64> = tvc_core::analysis::sweep::cases(&[swept], None)
        .map_err(anyhow::Error::msg)?
        .into_iter()
        .map(|c| c[0].1.parse::<f64>().with_context(|| format!("--times: `{}` is not a time", c[0].1)))
        .collect::<Result<_>>()?;
    if let Some(t) = times.iter().find(|t| !(0.0..scenario.duration).contains(*t)) {
        bail!("--times: {t} s lies outside the manoeuvre's 0 to {} s", scenario.duration);
    }
    let faults = if a.faults == "all" {
        campaign::every_fault(a.pairs)
    } else {
        let one: Vec<_> = a
            .faults
            .split(',')
            .map(|w| campaign::parse_fault(w.trim()))
            .collect::<Result<_, _>>()
            .map_err(anyhow::Error::msg)?;
        campaign::with_pairs(&one, a.pairs)
    };
    let controllers = a
        .controllers
        .iter()
        .map(|c| campaign::parse_controller(c).map_err(|m| anyhow::anyhow!("--controllers {m}")))
        .collect::<Result<_>>()?;
    Ok((Plan { scenario, faults, times, controllers }, file.to_path_buf()))
}

/// Run the campaign, or merge shards.
///
/// # Errors
/// A file is wrong, the manoeuvre halts healthy, or the results cannot be written.
pub fn run(a: &CampaignArgs) -> Result<()> {
    if let Some(Merge::Merge { shards, out }) = &a.merge {
        let texts = shards
            .iter()
            .map(|p| {
                Ok((p.display().to_string(), std::fs::read_to_string(p).with_context(|| format!("{}", p.display()))?))
            })
            .collect::<Result<Vec<_>>>()?;
        let rows = campaign::merge(&texts).map_err(anyhow::Error::msg)?;
        // Each shard's folder holds the whole campaign's file: the first found goes along.
        let plan_file = shards.iter().filter_map(|p| p.parent()).map(|d| d.join("campaign.toml")).find(|p| p.is_file());
        let plan = plan_file.as_deref().map(std::fs::read_to_string).transpose()?;
        return write(&rows, out.as_deref(), "merged campaign", plan.as_deref());
    }
    let Some(file) = &a.file else {
        bail!("tvc campaign FILE.toml (a campaign or a scenario with --times), or tvc campaign merge SHARDS")
    };
    let (plan, source) = plan(a, file)?;
    let shard = a.shard.as_deref().map(shard).transpose()?;
    let total = plan.cases().len();
    let jobs = a.jobs.map_or_else(|| std::thread::available_parallelism().map_or(1, usize::from), usize::from);
    let count = shard.map_or(total, |(k, n)| (k - 1..total).step_by(n).count());
    let bar = indicatif::ProgressBar::new(count as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} runs, {elapsed} (eta {eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(format!("campaign of {} on {jobs} threads", plan.scenario.name));
    let rows = campaign::run(&plan, shard, jobs, &|| bar.inc(1)).map_err(anyhow::Error::msg)?;
    bar.finish_and_clear();
    let cells: Vec<Vec<String>> = rows.into_iter().map(|r| r.cells).collect();
    let source = std::fs::canonicalize(&source).unwrap_or(source);
    let plan_file = campaign::plan_toml(&source, &plan).map_err(anyhow::Error::msg)?;
    write(&cells, a.out.as_deref(), &plan.scenario.name, Some(&plan_file))
}

/// The worksheet as markdown (on standard output, or with the CSV, the heatmap and the
/// campaign file that runs it again in `out`: what a console opens, `tvc --campaign DIR`).
fn write(rows: &[Vec<String>], out: Option<&Path>, title: &str, plan: Option<&str>) -> Result<()> {
    let md = campaign::markdown(rows);
    let Some(dir) = out else {
        print!("{md}");
        return Ok(());
    };
    campaign::save(dir, rows, plan).with_context(|| format!("{}", dir.display()))?;
    std::fs::write(dir.join("fmea.md"), &md)?;
    // The heatmap: a row per controller and failure mode, a column per time.
    let map = campaign::heatmap(rows);
    tvc_faces::plot::heatmap_png(
        &dir.join("heatmap.png"),
        &format!("{title}: severity by fault and time"),
        &map.modes,
        &map.times,
        &map.severity,
    )?;
    eprintln!("wrote {}/fmea.md, fmea.csv and heatmap.png ({} runs)", dir.display(), rows.len());
    Ok(())
}
