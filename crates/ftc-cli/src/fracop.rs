//! `ftc fracop`: a streaming fractional operator over samples read from stdin.

use std::io::{BufRead, Write};

use fracal::{Backend, Method, Operation, OperatorSpec, StreamingOperator};

use ftc_scenario::keypath::quoted;

use crate::Outcome;

/// Longest input line read (bytes): a number is a few dozen.
const MAX_LINE: usize = 4096;

/// The next line of `input` (without its newline) read into `bytes`, at most [`MAX_LINE`]
/// bytes of it held: `None` at the end of the input.
fn next_line<'a>(input: &mut impl BufRead, bytes: &'a mut Vec<u8>) -> Result<Option<&'a str>, String> {
    bytes.clear();
    let n = std::io::Read::take(&mut *input, MAX_LINE as u64 + 1)
        .read_until(b'\n', bytes)
        .map_err(|e| format!("reading stdin: {e}"))?;
    if n == 0 {
        return Ok(None);
    }
    if bytes.last() == Some(&b'\n') {
        bytes.pop();
    } else if bytes.len() > MAX_LINE {
        let head = String::from_utf8_lossy(&bytes[..64]);
        return Err(format!("`{head}…` is longer than {MAX_LINE} bytes: not a number"));
    }
    std::str::from_utf8(bytes)
        .map(Some)
        .map_err(|_| format!("`{}` is not UTF-8 text", quoted(&String::from_utf8_lossy(bytes))))
}

/// Arguments of `ftc fracop`.
#[derive(clap::Args)]
pub struct Args {
    /// `integral` (D^-α), `derivative` (Riemann–Liouville D^α) or `caputo` (Caputo D^α).
    #[arg(long, value_parser = ["integral", "derivative", "caputo"])]
    op: String,
    /// Order α > 0.
    #[arg(long)]
    alpha: f64,
    /// Sampling period h > 0 (s); sample k is f(k h).
    #[arg(long)]
    h: f64,
    /// Discretisation: `gl` (Grünwald–Letnikov), `rectangle`, `trapezoid` (L1 for
    /// derivatives) or `quadratic` (third order; L1-2-type for derivatives).
    #[arg(long, default_value = "gl", value_parser = ["gl", "rectangle", "trapezoid", "quadratic"])]
    method: String,
    /// History: `full`, `soe` (sum of exponentials), `short` (short memory) or `oustaloup`.
    #[arg(long, default_value = "full", value_parser = ["full", "soe", "short", "oustaloup"])]
    backend: String,
    /// SOE: relative tolerance on the weights.
    #[arg(long, default_value_t = 1e-12)]
    tolerance: f64,
    /// SOE and short memory: samples summed exactly.
    #[arg(long, default_value_t = 64)]
    window: usize,
    /// Oustaloup: lower band edge (rad/s).
    #[arg(long, default_value_t = 1e-2)]
    low: f64,
    /// Oustaloup: upper band edge (rad/s); default a tenth of the Nyquist frequency.
    #[arg(long)]
    high: Option<f64>,
    /// Oustaloup: order N (2N + 1 sections).
    #[arg(long, default_value_t = 5)]
    order: usize,
    /// Full history: samples it holds (the stream stops with an error after that many).
    #[arg(long, default_value_t = 1_000_000)]
    capacity: usize,
}

impl Args {
    fn spec(&self) -> OperatorSpec {
        let operation = match self.op.as_str() {
            "integral" => Operation::Integral(self.alpha),
            "caputo" => Operation::CaputoDerivative(self.alpha),
            _ => Operation::Derivative(self.alpha),
        };
        let method = match self.method.as_str() {
            "rectangle" => Method::Rectangle,
            "trapezoid" => Method::Trapezoid,
            "quadratic" => Method::Quadratic,
            _ => Method::GrunwaldLetnikov,
        };
        let backend = match self.backend.as_str() {
            "soe" => Backend::Soe { tolerance: self.tolerance, window: self.window, horizon: Backend::SOE_HORIZON },
            "short" => Backend::ShortMemory { window: self.window },
            "oustaloup" => Backend::Oustaloup {
                low: self.low,
                high: self.high.unwrap_or(0.1 * std::f64::consts::PI / self.h),
                order: self.order,
            },
            _ => Backend::full(self.capacity),
        };
        OperatorSpec::new(operation, self.h, 1).with_method(method).with_backend(backend)
    }
}

/// Runs the subcommand: reads f(t_k), one per line, and writes the operator at t_k before
/// reading the next line (so it works in a pipe fed as it goes).
pub fn run(args: &Args) -> Outcome {
    let mut op = args.spec().build().map_err(|e| e.to_string())?;
    let stdin = std::io::stdin();
    let mut out = std::io::stdout().lock();
    let mut y = [0.0];
    let mut input = stdin.lock();
    let mut bytes = Vec::new();
    for i in 1.. {
        let Some(line) = next_line(&mut input, &mut bytes).map_err(|e| format!("line {i}: {e}"))? else { break };
        let text = line.trim();
        if text.is_empty() {
            continue;
        }
        let x: f64 = text.parse().map_err(|_| format!("line {i}: `{}` is not a number", quoted(text)))?;
        op.step(&[x], &mut y).map_err(|e| format!("line {i}: {e}"))?;
        writeln!(out, "{:?}", y[0])?;
        out.flush()?;
    }
    Ok(())
}
