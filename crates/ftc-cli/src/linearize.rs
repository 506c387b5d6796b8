//! `ftc linearize`: the sampled loop of one scenario linearised along its trajectory, as
//! JSON on stdout (the spectral radius of the one-sample map at each requested time).

use std::io::Write;
use std::path::PathBuf;

use ftc_scenario::document::read;

use crate::{Outcome, parse_list, stdout};

/// Arguments of `ftc linearize`.
#[derive(clap::Args)]
pub struct Args {
    /// The scenario file (TOML, or JSON for `.json`).
    scenario: PathBuf,
    /// Times (s), comma-separated, at which to linearise (the nearest samples).
    #[arg(long, value_name = "T1,T2,…", default_value = "0")]
    at: String,
    /// Changes to the scenario, as KEY=VALUE (a key path and a TOML value).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Outcome {
    let overrides = crate::parse_overrides(&args.set)?;
    let doc = read(&args.scenario, &overrides).map_err(|e| e.to_string())?;
    let mut times = parse_list("at", &args.at)?;
    times.sort_by(f64::total_cmp);
    let lin = ftc_studies::linearize::linearize(&doc.scenario, &times)
        .map_err(|e| doc.source.locate(e).to_string())?
        .map_err(|e| format!("linearisation failed: {e}"))?;
    let mut out = stdout();
    writeln!(out, "{}", serde_json::to_string_pretty(&lin).map_err(|e| e.to_string())?)?;
    out.flush()?;
    Ok(())
}
