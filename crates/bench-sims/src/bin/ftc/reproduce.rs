//! `ftc reproduce`: every experiment of the paper's Section 6.

use std::path::PathBuf;
use std::time::Instant;

use bench_sims::experiments::section6;
use bench_sims::reproduce::{Progress, run_all, write_outputs};

/// Arguments of `ftc reproduce`.
#[derive(clap::Args)]
pub struct Args {
    /// Output directory.
    #[arg(long, default_value = "target/reproduce")]
    out: PathBuf,
    /// Worker threads (default: the available cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Only these experiments (comma-separated ids).
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// History of the controller's fractional operators: `soe` (sum of exponentials,
    /// ε = 1e-12, constant cost per step) or `full` (exact direct sum).
    #[arg(long, default_value = "soe", value_parser = ["soe", "full"])]
    backend: String,
    /// Plant and nominal model of the paper's experiments (a 3-joint model of `ftc dynamics
    /// --list`, e.g. the link-table arm `puma560-akb-mdh-3dof-wrist-locked`).
    #[arg(long, default_value = "puma560-akb-explicit")]
    model: String,
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<(), String> {
    let start = Instant::now();
    let backend = if args.backend == "full" {
        fracal::Backend::Full
    } else {
        fracal::Backend::SOE_DEFAULT
    };
    match robodyn::catalog::model(&args.model) {
        Ok(m) if m.dof() == 3 => {}
        Ok(m) => {
            return Err(format!(
                "--model {}: the paper's experiments need 3 joints, it has {}",
                args.model,
                m.dof()
            ));
        }
        Err(e) => return Err(e.to_string()),
    }
    let mut experiments = section6(backend, &args.model);
    if !args.only.is_empty() {
        let known: Vec<&str> = experiments.iter().map(|e| e.id).collect();
        if let Some(bad) = args.only.iter().find(|id| !known.contains(&id.as_str())) {
            return Err(format!("unknown experiment `{bad}` (known: {})", known.join(", ")));
        }
        experiments.retain(|e| args.only.iter().any(|id| id == e.id));
    }
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, usize::from));
    let progress = |p: &Progress<'_>| {
        let result = match p.diverged_at {
            Some(t) => format!("diverged at {t:.4} s"),
            None => "ok".to_owned(),
        };
        println!(
            "[{:>2}/{:>2}] {:<12} {:<20} {:<28} {:<22} {:>7.2} s",
            p.done,
            p.total,
            p.phase,
            p.experiment,
            p.label,
            result,
            p.elapsed.as_secs_f64()
        );
    };
    let records = run_all(experiments, threads, &progress).map_err(|e| e.to_string())?;
    let summary = write_outputs(&records, &args.out).map_err(|e| e.to_string())?;
    println!(
        "{} runs ({} diverged, a result, not a failure); step halving: {}/{} passed; {} figures; {:.1} s",
        summary.runs,
        summary.diverged,
        summary.halving.1,
        summary.halving.0,
        summary.figures,
        start.elapsed().as_secs_f64()
    );
    println!("wrote {}", args.out.join("report.md").display());
    Ok(())
}
