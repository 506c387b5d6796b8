//! `ftc run`: one scenario from a JSON file.

use std::path::PathBuf;

use bench_sims::scenario::Scenario;

/// Arguments of `ftc run`.
#[derive(clap::Args)]
pub struct Args {
    /// A scenario as JSON (see `--example`).
    #[arg(long, required_unless_present = "example")]
    scenario: Option<PathBuf>,
    /// Print an example scenario (the paper's α = 0.1 run started on the reference) and exit.
    #[arg(long)]
    example: bool,
    /// Also write the trace as CSV here.
    #[arg(long)]
    csv: Option<PathBuf>,
}

/// Runs the subcommand: prints the run's metrics as JSON.
pub fn run(args: &Args) -> Result<(), String> {
    if args.example {
        let s = Scenario::paper(0.1, vec![0.0; 3], 20.0);
        println!("{}", serde_json::to_string_pretty(&s).map_err(|e| e.to_string())?);
        return Ok(());
    }
    let path = args.scenario.as_ref().ok_or("--scenario is required")?;
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let scenario: Scenario = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let trace = scenario.run().map_err(|e| e.to_string())?;
    if let Some(csv) = &args.csv {
        trace.write_csv(csv, 1).map_err(|e| e.to_string())?;
    }
    let mut doc = serde_json::to_value(&trace.metrics).map_err(|e| e.to_string())?;
    if let Some(d) = &trace.divergence {
        doc["divergence"] = serde_json::json!({"t": d.t, "reason": d.reason, "q": d.q, "qd": d.qd});
    }
    println!("{}", serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?);
    Ok(())
}
