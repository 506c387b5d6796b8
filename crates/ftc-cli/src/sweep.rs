//! `ftc sweep`: a campaign (a grid, Monte Carlo draws, one slice of either) in parallel, with
//! a progress bar; `ftc merge`: slices into the whole.

use std::io::Write;
use std::path::PathBuf;

use ftc_report::campaign as summary;
use ftc_runner::Shard;
use ftc_scenario::campaign::{Axis, Campaign};

use crate::progress::Display;
use crate::{CacheArgs, Outcome, stdout};

/// Arguments of `ftc sweep`.
#[derive(clap::Args)]
pub struct Args {
    /// The campaign file: a scenario file, with a `[sweep]` table or not (docs/campaigns.md).
    file: PathBuf,
    /// A grid axis, KEY=V1,V2,… (TOML values) or KEY=START:STOP:COUNT (`log:` before START
    /// for geometric spacing), after the file's axes.
    #[arg(long = "vary", value_name = "KEY=LIST|RANGE")]
    vary: Vec<String>,
    /// Monte Carlo cases per grid cell (with the file's draws; replaces the file's count).
    #[arg(long = "monte-carlo", value_name = "N", requires = "seed")]
    monte_carlo: Option<u64>,
    /// The seed of the Monte Carlo draws (replaces the file's).
    #[arg(long, value_name = "S", requires = "monte_carlo")]
    seed: Option<u64>,
    /// Changes to the base scenario, as KEY=VALUE (as `ftc run --set`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Run only the slice K of N (0-based: runs i with i mod N = K), e.g. `--shard
    /// $SLURM_ARRAY_TASK_ID/8`; join the slices with `ftc merge`.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Worker threads (default: the machine's cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Write `campaign.json`, `results.jsonl`, `summary.{csv,md}` and `figures/` here; runs
    /// already in its `results.jsonl` are not recomputed (resume).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the number of runs and exit.
    #[arg(long)]
    count: bool,
    #[command(flatten)]
    cache: CacheArgs,
}

/// Arguments of `ftc merge`.
#[derive(clap::Args)]
pub struct MergeArgs {
    /// The slices' output directories.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Where the whole campaign's results and summary go.
    #[arg(long)]
    out: PathBuf,
}

/// Runs `ftc sweep`.
pub fn run(args: &Args) -> Outcome {
    let overrides = crate::parse_overrides(&args.set)?;
    let axes = args.vary.iter().map(|v| Axis::parse(v)).collect::<Result<Vec<_>, _>>().map_err(|e| e.to_string())?;
    let mc = args.monte_carlo.zip(args.seed);
    let campaign = Campaign::read(&args.file, &overrides, &axes, mc).map_err(|e| e.to_string())?;
    let shard = match &args.shard {
        Some(s) => Shard::parse(s).map_err(|e| e.to_string())?,
        None => Shard::WHOLE,
    };
    let total = campaign.runs();
    let mut out = stdout();
    if args.count {
        writeln!(out, "{total}")?;
        out.flush()?;
        return Ok(());
    }
    let display = Display::new();
    let show = |p: &ftc_runner::Progress<'_>| display.show(p);
    let runner = args.cache.runner(args.threads, &show)?;
    let outcome =
        ftc_runner::campaign::run(runner, &campaign, args.out.as_deref(), shard).map_err(|e| e.to_string())?;
    display.finish();
    for w in &outcome.warnings {
        eprintln!("ftc: warning: {w}");
    }
    if let Some(dir) = &args.out {
        summary::write(dir, &campaign, &outcome.results).map_err(|e| e.to_string())?;
    }
    eprintln!(
        "ftc: campaign {}: {} runs of slice {}/{} ({} computed, {} reused), {} in all",
        campaign.id(),
        outcome.results.len(),
        shard.index,
        shard.count,
        outcome.computed,
        outcome.reused,
        total
    );
    let groups = summary::groups(&campaign, &outcome.results);
    write!(out, "{}", summary::markdown(&campaign, &groups))?;
    out.flush()?;
    Ok(())
}

/// Runs `ftc merge`.
pub fn merge(args: &MergeArgs) -> Outcome {
    let (manifest, results) = ftc_runner::campaign::merge(&args.dirs, &args.out).map_err(|e| e.to_string())?;
    summary::write(&args.out, &manifest.campaign, &results).map_err(|e| e.to_string())?;
    eprintln!("ftc: merged {} runs of campaign {} into {}", results.len(), manifest.id, args.out.display());
    let groups = summary::groups(&manifest.campaign, &results);
    let mut out = stdout();
    write!(out, "{}", summary::markdown(&manifest.campaign, &groups))?;
    out.flush()?;
    Ok(())
}
