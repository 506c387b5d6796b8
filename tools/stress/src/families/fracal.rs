//! fracal: special functions, GL weights, streaming operators of every backend, Oustaloup
//! filters, continuous-time representations, the Caputo FDE solver.

use fracal::{
    Backend, CaputoFde, Complex64, ContinuousOperator, Method, Operation, OperatorSpec, Oustaloup, Representation,
    StreamingOperator,
};
use rand::Rng;
use rand::rngs::StdRng;

use crate::hostile::{count, f64_in, floats, floats_around, len};
use crate::{Outcome, finite, rejected};

#[derive(Debug)]
pub enum Input {
    Gamma(f64),
    MittagLeffler { alpha: f64, beta: f64, z: (f64, f64) },
    GlWeight { order: f64, k: usize },
    GlWeights { order: f64, n: usize },
    Stream { spec: OperatorSpec, steps: Vec<Vec<f64>>, out_len: usize, undo: Vec<bool> },
    Oustaloup { op: Operation, h: f64, channels: usize, band: (f64, f64), order: usize, steps: Vec<Vec<f64>> },
    Continuous { op: Operation, representation: Representation, w_len: usize, u: f64, u_rate: f64 },
    Fde { alpha: f64, h: f64, y0: Vec<f64>, backend: Backend, rhs: Vec<f64>, steps: usize },
}

fn operation(rng: &mut StdRng) -> Operation {
    let a = f64_in(rng, 0.0, 1.99, 0.2);
    match rng.random_range(0..3) {
        0 => Operation::Derivative(a),
        1 => Operation::CaputoDerivative(a),
        _ => Operation::Integral(a),
    }
}

fn method(rng: &mut StdRng) -> Method {
    [Method::GrunwaldLetnikov, Method::Rectangle, Method::Trapezoid, Method::Quadratic][rng.random_range(0..4)]
}

pub fn backend(rng: &mut StdRng) -> Backend {
    match rng.random_range(0..4) {
        0 => Backend::Full { capacity: count(rng, 200) },
        1 => Backend::ShortMemory { window: count(rng, 32) },
        2 => Backend::Soe {
            tolerance: f64_in(rng, 1e-14, 1e-2, 0.2),
            window: count(rng, 64),
            horizon: count(rng, 1 << 20) as u64,
        },
        _ => Backend::Oustaloup {
            low: f64_in(rng, 1e-3, 1.0, 0.2),
            high: f64_in(rng, 10.0, 1e3, 0.2),
            order: count(rng, 4),
        },
    }
}

pub fn generate(rng: &mut StdRng) -> Input {
    match rng.random_range(0..10) {
        0 => Input::Gamma(f64_in(rng, -200.0, 200.0, 0.3)),
        1 => Input::MittagLeffler {
            alpha: f64_in(rng, 0.0, 2.0, 0.2),
            beta: f64_in(rng, -0.5, 5.0, 0.2),
            z: (f64_in(rng, -100.0, 100.0, 0.2), f64_in(rng, -100.0, 100.0, 0.2)),
        },
        2 => Input::GlWeight { order: f64_in(rng, -2.0, 2.0, 0.2), k: count(rng, 1000) },
        3 => Input::GlWeights { order: f64_in(rng, -2.0, 2.0, 0.2), n: rng.random_range(0..2000) },
        4..=6 => {
            let channels = count(rng, 3);
            let spec = OperatorSpec::new(operation(rng), f64_in(rng, 1e-4, 1e-1, 0.2), channels)
                .with_method(method(rng))
                .with_backend(backend(rng));
            let n = channels.min(6);
            let steps = (0..rng.random_range(0..30)).map(|_| floats_around(rng, n, -10.0, 10.0, 0.05)).collect();
            let undo = (0..30).map(|_| rng.random_bool(0.1)).collect();
            Input::Stream { spec, steps, out_len: len(rng, n), undo }
        }
        7 => {
            let channels = count(rng, 2);
            let n = channels.min(4);
            Input::Oustaloup {
                op: operation(rng),
                h: f64_in(rng, 1e-4, 1e-2, 0.2),
                channels,
                band: (f64_in(rng, 1e-3, 1.0, 0.2), f64_in(rng, 10.0, 1e3, 0.2)),
                order: count(rng, 4),
                steps: (0..rng.random_range(0..20)).map(|_| floats_around(rng, n, -10.0, 10.0, 0.05)).collect(),
            }
        }
        8 => Input::Continuous {
            op: operation(rng),
            representation: if rng.random::<bool>() {
                Representation::Diffusive {
                    tolerance: f64_in(rng, 1e-12, 1e-3, 0.2),
                    resolution: f64_in(rng, 1e-8, 1e-3, 0.2),
                    horizon: f64_in(rng, 1.0, 1e6, 0.2),
                }
            } else {
                Representation::Oustaloup {
                    low: f64_in(rng, 1e-3, 1.0, 0.2),
                    high: f64_in(rng, 10.0, 1e3, 0.2),
                    order: count(rng, 4),
                }
            },
            w_len: count(rng, 40).min(1000),
            u: f64_in(rng, -10.0, 10.0, 0.2),
            u_rate: f64_in(rng, -10.0, 10.0, 0.2),
        },
        _ => Input::Fde {
            alpha: f64_in(rng, 0.0, 1.0, 0.2),
            h: f64_in(rng, 1e-4, 1e-1, 0.2),
            y0: floats_around(rng, 2, -2.0, 2.0, 0.1),
            backend: backend(rng),
            rhs: floats(rng, 4, -10.0, 10.0, 0.1),
            steps: rng.random_range(0..20),
        },
    }
}

pub fn execute(input: &Input) -> Outcome {
    match input {
        Input::Gamma(x) => {
            // Documented: NaN at the poles and for NaN, ±inf on overflow; a finite x with a
            // finite Γ must not come back NaN.
            let (g, lg) = (fracal::gamma(*x), fracal::ln_gamma(*x));
            let pole = *x <= 0.0 && x.fract() == 0.0;
            if x.is_finite() && !pole && g.is_nan() {
                return Outcome::Violation(format!("gamma({x:e}) = NaN"));
            }
            if x.is_finite() && !pole && lg.is_nan() {
                return Outcome::Violation(format!("ln_gamma({x:e}) = NaN"));
            }
            Outcome::Accepted
        }
        Input::MittagLeffler { alpha, beta, z } => {
            match fracal::mittag_leffler(*alpha, *beta, Complex64::new(z.0, z.1)) {
                Ok(e) => finite("E_{α,β}(z)", &[e.re, e.im]),
                Err(e) => rejected("fracal", &e),
            }
        }
        Input::GlWeight { order, k } => match fracal::gl_weight(*order, *k) {
            Ok(w) => finite("gl_weight", &[w]),
            Err(e) => rejected("fracal", &e),
        },
        Input::GlWeights { order, n } => {
            let mut out = vec![0.0; *n];
            match fracal::gl_weights(*order, &mut out) {
                Ok(()) => finite("gl_weights", &out),
                Err(e) => rejected("fracal", &e),
            }
        }
        Input::Stream { spec, steps, out_len, undo } => {
            let mut op = match spec.build() {
                Ok(op) => op,
                Err(e) => return rejected("fracal", &e),
            };
            stepping(&mut op, steps, *out_len, undo)
        }
        Input::Oustaloup { op, h, channels, band, order, steps } => {
            let mut f = match Oustaloup::new(*op, *h, *channels, *band, *order) {
                Ok(f) => f,
                Err(e) => return rejected("fracal", &e),
            };
            let n = (*channels).min(4);
            stepping(&mut f, steps, n, &[])
        }
        Input::Continuous { op, representation, w_len, u, u_rate } => {
            let c = match ContinuousOperator::new(*op, *representation) {
                Ok(c) => c,
                Err(e) => return rejected("fracal", &e),
            };
            let mut w = vec![0.0; *w_len];
            let mut dw = vec![0.0; *w_len];
            let mut rates = vec![0.0; *w_len];
            // Each call checks its slices' lengths (they panicked before `cargo xtask stress`).
            if let Err(e) = c.initial_states(*u, &mut w) {
                return rejected("fracal", &e);
            }
            if let Err(e) = c.decay_rates(&mut rates) {
                return rejected("fracal", &e);
            }
            if let Err(e) = c.derivative(&w, *u, *u_rate, &mut dw) {
                return rejected("fracal", &e);
            }
            match c.output(&w, *u, *u_rate) {
                Ok(y) if u.is_finite() && u_rate.is_finite() => finite("continuous output", &[y]),
                Ok(_) => Outcome::Accepted,
                Err(e) => rejected("fracal", &e),
            }
        }
        Input::Fde { alpha, h, y0, backend, rhs, steps } => {
            let values = rhs.clone();
            let mut i = 0usize;
            let f = move |_t: f64, _y: &[f64], dy: &mut [f64]| {
                for d in dy.iter_mut() {
                    *d = values[i % values.len()];
                    i += 1;
                }
            };
            let mut fde = match CaputoFde::new(*alpha, *h, y0, *backend, f) {
                Ok(s) => s,
                Err(e) => return rejected("fracal", &e),
            };
            for _ in 0..*steps {
                match fde.step() {
                    Ok(y) => {
                        if let o @ Outcome::Violation(_) = finite("FDE solution", y) {
                            return o;
                        }
                    }
                    Err(e) => return rejected("fracal", &e),
                }
            }
            Outcome::Accepted
        }
    }
}

fn stepping(op: &mut dyn StreamingOperator, steps: &[Vec<f64>], out_len: usize, undo: &[bool]) -> Outcome {
    let mut out = vec![0.0; out_len];
    let mut last = Outcome::Accepted;
    for (i, x) in steps.iter().enumerate() {
        let before = (op.len(), snapshot(op));
        match op.step(x, &mut out) {
            Ok(()) => {
                if let o @ Outcome::Violation(_) = finite("operator output", &out) {
                    return o;
                }
                if undo.get(i).copied().unwrap_or(false) {
                    if let Err(e) = op.undo() {
                        return Outcome::Violation(format!("undo after a good step failed: {e}"));
                    }
                    if (op.len(), snapshot(op)) != before {
                        return Outcome::Violation("undo did not restore the state".into());
                    }
                }
            }
            Err(e) => {
                if (op.len(), snapshot(op)) != before {
                    return Outcome::Violation(format!("a failed step ({e}) changed the operator"));
                }
                last = rejected("fracal", &e);
            }
        }
    }
    last
}

/// The operator's state as bits (bounded: states beyond 4096 values are not compared).
fn snapshot(op: &dyn StreamingOperator) -> Vec<u64> {
    let n = op.state_len();
    if n > 4096 {
        return Vec::new();
    }
    let mut s = vec![0.0; n];
    op.read_state(&mut s);
    s.into_iter().map(f64::to_bits).collect()
}
