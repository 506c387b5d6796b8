//! `ftc tune`: every tuning of the manifest on the executor, its gains written to the
//! manifest's tuned-gains directory (committed; `ftc reproduce` reads them), or, with
//! `--check`, each committed best point run again against its recorded cost.

use std::io::Write;
use std::path::PathBuf;

use ftc_studies::experiment::{self, Gains};
use ftc_studies::tuned::TunedGains;

use crate::progress::Display;
use crate::{CacheArgs, Outcome, stdout};

/// Arguments of `ftc tune`.
#[derive(clap::Args)]
pub struct Args {
    /// The experiments: a manifest of scenario files.
    #[arg(long, default_value = "scenarios/paper/reproduce.toml")]
    manifest: PathBuf,
    /// Only the tuned runs of these experiments (comma-separated ids).
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Only the tuned runs with this label (repeatable; labels hold commas): the other
    /// committed files are left as they are.
    #[arg(long = "run")]
    runs: Vec<String>,
    /// Run each committed best point and compare its cost with the recorded one (one run per
    /// gains file) instead of tuning.
    #[arg(long)]
    check: bool,
    /// Worker threads (default: the available cores).
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    cache: CacheArgs,
}

/// Relative change of a best point's cost that `--check` accepts.
const CHECK_TOLERANCE: f64 = 1e-6;

/// Runs the subcommand.
pub fn run(args: &Args) -> Outcome {
    let gains = if args.check { Gains::Committed } else { Gains::Untuned };
    let experiments = experiment::load(&args.manifest, &[], gains).map_err(|e| e.to_string())?;
    let mut experiments = crate::reproduce::selected(experiments, &args.only)?;
    if !args.runs.is_empty() {
        let known: Vec<&str> = experiments.iter().flat_map(|e| &e.runs).map(|r| r.label.as_str()).collect();
        if let Some(missing) = args.runs.iter().find(|l| !known.contains(&l.as_str())) {
            return Err(format!("no run labelled `{missing}` in the selected experiments").into());
        }
        for r in experiments.iter_mut().flat_map(|e| &mut e.runs) {
            if !args.runs.contains(&r.label) && matches!(r.tuning, experiment::Tuning::Tune { .. }) {
                r.tuning = experiment::Tuning::AsGiven;
            }
        }
    }
    let display = Display::new();
    let show = |p: &ftc_runner::Progress<'_>| display.show(p);
    let runner = args.cache.runner(args.threads, &show)?;
    let mut out = stdout();
    if args.check {
        let moved = ftc_studies::tuning::check(&runner, &experiments, CHECK_TOLERANCE).map_err(|e| e.to_string())?;
        display.finish();
        if moved.is_empty() {
            writeln!(out, "tuned gains: every committed best point gives its recorded cost")?;
            out.flush()?;
            return Ok(());
        }
        for (run, want, got) in &moved {
            writeln!(out, "  {run}: cost {got:e} (recorded {want:e})")?;
        }
        out.flush()?;
        return Err(format!("{} committed best points no longer give their recorded cost", moved.len()).into());
    }
    let found = ftc_studies::tuning::tune_all(&runner, &experiments).map_err(|e| e.to_string())?;
    display.finish();
    let set = experiment::read_set(&args.manifest).map_err(|e| e.to_string())?;
    let dir = args.manifest.parent().unwrap_or(std::path::Path::new(".")).join(&set.tuned);
    for g in &found {
        let path = TunedGains::path(&dir, &g.experiment, &g.run);
        g.write(&path).map_err(|e| e.to_string())?;
        writeln!(
            out,
            "{}: cost {:.3e} (as given {:.3e}), {} evaluations, seeds' best {}",
            path.display(),
            g.cost,
            g.given_cost,
            g.evaluations,
            g.seed_spread().map_or("—".into(), |(lo, hi)| format!("{lo:.3e} – {hi:.3e}"))
        )?;
    }
    // The tuning table and the convergence figures of every tuned run of the manifest (those
    // not tuned by this invocation from their committed files).
    let committed = experiment::load(&args.manifest, &[], Gains::Committed).map_err(|e| e.to_string())?;
    let all: Vec<TunedGains> = committed
        .iter()
        .flat_map(|e| &e.runs)
        .filter(|r| matches!(r.tuning, experiment::Tuning::Tune { .. }))
        .filter_map(|r| r.tuning.gains().cloned())
        .collect();
    ftc_report::tuning::write(&dir, &all).map_err(|e| e.to_string())?;
    writeln!(
        out,
        "{}: the tuning table of {} tuned runs, with their convergence figures",
        dir.join("TUNING.md").display(),
        all.len()
    )?;
    out.flush()?;
    Ok(())
}
