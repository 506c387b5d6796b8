//! `ftc regress`: a `metrics.json` against the committed reference numbers.

use std::path::PathBuf;

use bench_sims::regression::{check, reference_from};

/// Arguments of `ftc regress`.
#[derive(clap::Args)]
pub struct Args {
    /// The metrics written by `ftc reproduce`.
    #[arg(long, default_value = "target/reproduce/metrics.json")]
    metrics: PathBuf,
    /// The reference numbers.
    #[arg(long, default_value = "reference/regression.json")]
    reference: PathBuf,
    /// Write the reference from the metrics instead of checking (after an intended change).
    #[arg(long)]
    write: bool,
    /// Relative tolerance stored with `--write`.
    #[arg(long, default_value_t = 1e-6)]
    tolerance: f64,
}

fn read(path: &PathBuf) -> Result<serde_json::Value, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<(), String> {
    let metrics = read(&args.metrics)?;
    if args.write {
        let doc = reference_from(&metrics, args.tolerance);
        let text = serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?;
        std::fs::write(&args.reference, text).map_err(|e| format!("{}: {e}", args.reference.display()))?;
        println!("wrote {}", args.reference.display());
        return Ok(());
    }
    let differences = check(&metrics, &read(&args.reference)?);
    if differences.is_empty() {
        println!(
            "regression check passed: {} matches {}",
            args.metrics.display(),
            args.reference.display()
        );
        Ok(())
    } else {
        for d in &differences {
            println!("  {d}");
        }
        Err(format!(
            "{} values differ from {}",
            differences.len(),
            args.reference.display()
        ))
    }
}
