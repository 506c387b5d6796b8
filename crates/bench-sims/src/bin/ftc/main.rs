//! `ftc`: the command-line front end of the FONFTSM-FTC workspace.
//!
//! ```text
//! ftc dynamics --model NAME --q Q --qd QD --qdd QDD [--json]   model terms at one state
//! ftc dynamics --list                                          the model names
//! ftc fracop --op integral|derivative --alpha A --h H          fractional operator on stdin
//! ftc reproduce [--out DIR] [--threads N] [--only IDS]         the paper's §6 experiments
//! ftc bench [--json] [--filter S]                              micro-benchmarks
//! ftc regress [--metrics F] [--reference F] [--write]          regression check of a reproduce run
//! ftc run --scenario FILE.json [--csv F] | --example           one scenario from a file
//! ```
#![allow(clippy::print_stdout, clippy::print_stderr)]

mod bench;
mod dynamics;
mod fracop;
mod regress;
mod reproduce;
mod run;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Fault-tolerant control of robot manipulators: dynamics, fractional operators, experiments.
#[derive(Parser)]
#[command(name = "ftc", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// M, C, C·q̇, G and inverse-dynamics τ of a model at one state.
    Dynamics(dynamics::Args),
    /// A streaming fractional operator applied to samples read from stdin.
    Fracop(fracop::Args),
    /// Re-run every experiment of the paper's Section 6 and write figures, metrics and a report.
    Reproduce(reproduce::Args),
    /// Micro-benchmarks (ns per operation).
    Bench(bench::Args),
    /// Check a reproduce run's metrics against the committed reference numbers.
    Regress(regress::Args),
    /// Run one scenario from a JSON file and print its metrics.
    Run(run::Args),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                print!("{e}");
                return ExitCode::SUCCESS;
            }
            let text = e.to_string();
            let first = text.lines().next().unwrap_or("invalid arguments");
            eprintln!("ftc: {}", first.trim_start_matches("error: "));
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Dynamics(args) => dynamics::run(&args),
        Command::Fracop(args) => fracop::run(&args),
        Command::Reproduce(args) => reproduce::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Regress(args) => regress::run(&args),
        Command::Run(args) => run::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("ftc: {message}");
            ExitCode::FAILURE
        }
    }
}

/// Parses a comma-separated list of reals.
pub(crate) fn parse_list(what: &str, text: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .map(|s| {
            let s = s.trim();
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("--{what}: `{s}` is not a finite number"))
        })
        .collect()
}
