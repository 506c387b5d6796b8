//! `ftc fracop`: a streaming fractional operator over samples read from stdin.

use std::io::{BufRead, Write};

use fracal::{Operation, OperatorSpec};

/// Arguments of `ftc fracop`.
#[derive(clap::Args)]
pub struct Args {
    /// `integral` (D^-α) or `derivative` (D^α).
    #[arg(long, value_parser = ["integral", "derivative"])]
    op: String,
    /// Order α > 0.
    #[arg(long)]
    alpha: f64,
    /// Sampling period h > 0 (s); sample k is f(k h).
    #[arg(long)]
    h: f64,
}

/// Runs the subcommand: reads f(t_k), one per line, writes the operator at each t_k.
pub fn run(args: &Args) -> Result<(), String> {
    let stdin = std::io::stdin();
    let mut samples = Vec::new();
    for (i, line) in stdin.lock().lines().enumerate() {
        let line = line.map_err(|e| format!("reading stdin: {e}"))?;
        let text = line.trim();
        let v: f64 = text
            .parse()
            .map_err(|_| format!("line {}: `{text}` is not a number", i + 1))?;
        samples.push(v);
    }
    if samples.is_empty() {
        return Ok(());
    }
    let operation = if args.op == "integral" {
        Operation::Integral(args.alpha)
    } else {
        Operation::Derivative(args.alpha)
    };
    let mut op = OperatorSpec::new(operation, args.h, 1, samples.len())
        .build()
        .map_err(|e| e.to_string())?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut y = [0.0];
    for (k, &x) in samples.iter().enumerate() {
        op.step(&[x], &mut y)
            .map_err(|e| format!("line {}: {e}", k + 1))?;
        writeln!(out, "{}", y[0]).map_err(|e| format!("writing stdout: {e}"))?;
    }
    out.flush().map_err(|e| format!("writing stdout: {e}"))
}
