//! `ftc reproduce`: every experiment of the paper's Section 6, from the manifest.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use bench_sims::experiment;
use bench_sims::report::{check_output_dir, write_all};
use bench_sims::reproduce::{Progress, run_all};
use bench_sims::scenario::Override;

use crate::{Outcome, stdout};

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
}

/// The capacity of `--backend full`: enough for every shipped run and its refinements.
const FULL_CAPACITY: usize = 1 << 20;

/// Runs the subcommand.
pub fn run(args: &Args) -> Outcome {
    let start = Instant::now();
    check_output_dir(&args.out).map_err(|e| e.to_string())?;
    let mut overrides = Vec::new();
    if let Some(b) = &args.backend
        && b == "full"
    {
        overrides.push(Override::set(
            "controller.backend",
            serde_json::json!({"kind": "full", "capacity": FULL_CAPACITY}),
        ));
    }
    if let Some(m) = &args.model {
        match robodyn::catalog::model(m) {
            Ok(model) if model.dof() == 3 => overrides.push(Override::set("model.name", m.clone())),
            Ok(model) => {
                return Err(format!(
                    "--model {m}: the paper's experiments need 3 joints, it has {}",
                    model.dof()
                )
                .into());
            }
            Err(e) => return Err(format!("--model: {e}").into()),
        }
    }
    for s in &args.set {
        overrides.push(Override::parse(s).map_err(|e| format!("--set: {e}"))?);
    }
    let mut experiments = experiment::load(&args.manifest, &overrides).map_err(|e| e.to_string())?;
    if !args.only.is_empty() {
        let known: Vec<String> = experiments.iter().map(|e| e.id().to_owned()).collect();
        if let Some(bad) = args.only.iter().find(|id| !known.contains(id)) {
            return Err(format!("unknown experiment `{bad}` (known: {})", known.join(", ")).into());
        }
        experiments.retain(|e| args.only.iter().any(|id| id == e.id()));
    }
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from));
    let progress = |p: &Progress<'_>| {
        let result = match p.diverged_at {
            Some(t) => format!("diverged at {t:.4} s"),
            None => "ok".to_owned(),
        };
        eprintln!(
            "[{:>2}/{:>2}] {:<12} {:<20} {:<28} {:<22} {:>7.2} s",
            p.done, p.total, p.phase, p.experiment, p.label, result, p.seconds
        );
    };
    let records = run_all(experiments, threads, &progress).map_err(|e| e.to_string())?;
    let summary = write_all(&records, &args.out).map_err(|e| e.to_string())?;
    eprintln!(
        "{} runs ({} diverged, a result, not a failure); step halving: {}/{} passed; {} figures; {:.1} s",
        summary.runs,
        summary.diverged,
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
