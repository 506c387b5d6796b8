//! `ftc reproduce`: every experiment of the paper's Section 6, from the manifest, on the
//! executor (cached: a second run of the same build reads every result back).

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use ftc_scenario::keypath::Override;
use ftc_studies::experiment::{self, Experiment, Gains};

use crate::progress::Display;
use crate::{CacheArgs, Outcome, check_output_dir, stdout};

/// Arguments of `ftc reproduce`.
#[derive(clap::Args)]
pub struct Args {
    /// The experiments: a manifest of scenario files.
    #[arg(long, default_value = "scenarios/paper/reproduce.toml")]
    manifest: PathBuf,
    /// Output directory (checked before any run).
    #[arg(long, default_value = "target/reproduce")]
    out: PathBuf,
    /// Worker threads (default: the available cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Only these experiments (comma-separated ids).
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// History of the controller's fractional operators, in every experiment that does not
    /// fix it: `soe` (as the scenario files say: sum of exponentials, constant cost) or
    /// `full` (the exact direct sum, capacity 2^20 samples).
    #[arg(long, value_parser = ["soe", "full"])]
    backend: Option<String>,
    /// Plant and nominal model of every experiment that does not fix it (a 3-joint model of
    /// `ftc dynamics --list`, e.g. the link-table arm `puma560-akb-mdh-3dof-wrist-locked`).
    #[arg(long)]
    model: Option<String>,
    /// Any other change to every run, as KEY=VALUE (a scenario key path and a TOML value),
    /// e.g. `--set simulation.integrator.substeps=20`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    #[command(flatten)]
    cache: CacheArgs,
}

/// The capacity of `--backend full`: enough for every shipped run and its refinements.
const FULL_CAPACITY: i64 = 1 << 20;

/// The global overrides of `--backend`, `--model` and `--set`.
pub(crate) fn overrides(backend: Option<&str>, model: Option<&str>, set: &[String]) -> Result<Vec<Override>, String> {
    let mut overrides = Vec::new();
    if backend == Some("full") {
        let mut t = ftc_scenario::toml::Table::new();
        t.insert("kind".into(), "full".into());
        t.insert("capacity".into(), FULL_CAPACITY.into());
        overrides.push(Override::set("controller.backend", ftc_scenario::toml::Value::Table(t)));
    }
    if let Some(m) = model {
        match robodyn::catalog::model(m) {
            Ok(model) if model.dof() == 3 => overrides.push(Override::set("model.name", m.to_owned())),
            Ok(model) => {
                return Err(format!("--model {m}: the paper's experiments need 3 joints, it has {}", model.dof()));
            }
            Err(e) => return Err(format!("--model: {e}")),
        }
    }
    overrides.extend(crate::parse_overrides(set)?);
    Ok(overrides)
}

/// The experiments of `manifest` selected by `only` (all if empty).
pub(crate) fn selected(mut experiments: Vec<Experiment>, only: &[String]) -> Result<Vec<Experiment>, String> {
    if !only.is_empty() {
        let known: Vec<String> = experiments.iter().map(|e| e.id().to_owned()).collect();
        if let Some(bad) = only.iter().find(|id| !known.contains(id)) {
            return Err(format!("unknown experiment `{bad}` (known: {})", known.join(", ")));
        }
        experiments.retain(|e| only.iter().any(|id| id == e.id()));
    }
    Ok(experiments)
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Outcome {
    let start = Instant::now();
    check_output_dir(&args.out)?;
    let overrides = overrides(args.backend.as_deref(), args.model.as_deref(), &args.set)?;
    let experiments = experiment::load(&args.manifest, &overrides, Gains::Committed).map_err(|e| e.to_string())?;
    let experiments = selected(experiments, &args.only)?;
    let display = Display::new();
    let show = |p: &ftc_runner::Progress<'_>| display.show(p);
    let runner = args.cache.runner(args.threads, &show)?;
    let records = ftc_studies::reproduce::run_all(experiments, &runner).map_err(|e| e.to_string())?;
    display.finish();
    let summary = ftc_report::reproduce::write_all(&records, &args.out).map_err(|e| e.to_string())?;
    let stats = runner.stats();
    eprintln!(
        "ftc: {} runs ({} diverged, a result, not a failure); {} computed, {} read from the cache; step halving: {}/{} passed; {} figures; {:.1} s",
        summary.runs,
        summary.diverged,
        stats.computed,
        stats.cached,
        summary.halving.1,
        summary.halving.0,
        summary.figures,
        start.elapsed().as_secs_f64()
    );
    let mut out = stdout();
    writeln!(out, "{}", args.out.join("report.md").display())?;
    out.flush()?;
    Ok(())
}
