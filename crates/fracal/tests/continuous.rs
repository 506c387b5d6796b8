//! The continuous-time representations against closed forms: step and ramp responses of the
//! diffusive modes (their states are known exactly for `u = 1` and `u = t`) and frequency
//! responses against `(iω)^{±α}`.

use fracal::{ContinuousOperator, FracalError, Operation, Representation, gamma};

const TAU: f64 = 1e-6;
const TOL: f64 = 1e-9;

fn diffusive(op: Operation) -> ContinuousOperator {
    ContinuousOperator::new(op, Representation::Diffusive { tolerance: TOL, resolution: TAU, horizon: 1e3 }).unwrap()
}

fn rates(op: &ContinuousOperator) -> Vec<f64> {
    let mut r = vec![0.0; op.states()];
    op.decay_rates(&mut r).unwrap();
    r
}

/// States driven by `u = 1` from rest: `z = (1 − e^{−ωt})/ω` (`t` for ω = 0); also the
/// derivative's states `y` (driven by `u̇`) for `u = t`.
fn step_states(rates: &[f64], t: f64) -> Vec<f64> {
    rates.iter().map(|&w| if w == 0.0 { t } else { -(-w * t).exp_m1() / w }).collect()
}

/// States driven by `u = t` from rest: `z = (ωt − 1 + e^{−ωt})/ω²` (`t²/2` for ω = 0).
fn ramp_states(rates: &[f64], t: f64) -> Vec<f64> {
    rates
        .iter()
        .map(|&w| {
            let x = w * t;
            if x < 1e-3 { t * t / 2.0 * (1.0 - x / 3.0 + x * x / 12.0) } else { (x + (-x).exp_m1()) / (w * w) }
        })
        .collect()
}

fn times() -> impl Iterator<Item = f64> {
    (0..=70).map(|i| 10f64.powf(-5.0 + 8.0 * f64::from(i) / 70.0))
}

#[test]
fn integral_step_and_ramp_meet_the_stated_bound() {
    for beta in [0.1, 0.5, 0.9] {
        let op = diffusive(Operation::Integral(beta));
        assert!(op.states() <= 100, "{} states", op.states());
        assert!(!op.needs_rate());
        let r = rates(&op);
        for t in times() {
            // u = 1: exact t^β/Γ(1+β); L = 0, so the error is the fit's.
            let exact = t.powf(beta) / gamma(1.0 + beta);
            let got = op.output(&step_states(&r, t), 1.0, 0.0).unwrap();
            assert!((got - exact).abs() <= 2.0 * TOL * exact, "β {beta} t {t}: {got} vs {exact}");
            // u = t: exact t^{1+β}/Γ(2+β); bound ε I^β|u| + 2 L τ^{1+β}/Γ(1+β), L = 1.
            let exact = t.powf(1.0 + beta) / gamma(2.0 + beta);
            let got = op.output(&ramp_states(&r, t), t, 1.0).unwrap();
            let bound = 2.0 * TOL * exact + 2.0 * TAU.powf(1.0 + beta) / gamma(1.0 + beta);
            assert!((got - exact).abs() <= bound, "β {beta} t {t}: {got} vs {exact}");
        }
    }
}

#[test]
fn rl_derivative_of_constant_and_ramp() {
    for alpha in [0.1, 0.5, 0.9] {
        let op = diffusive(Operation::Derivative(alpha));
        assert!(op.needs_rate());
        let r = rates(&op);
        for t in times().filter(|&t| t >= 10.0 * TAU) {
            // D^α 1 = t^{−α}/Γ(1−α): the kernel of I^{1−α}, resolved from τ on.
            let decayed: Vec<f64> = r.iter().map(|&w| (-w * t).exp()).collect();
            let mut y0 = vec![0.0; r.len()];
            op.initial_states(1.0, &mut y0).unwrap();
            assert!(y0.iter().all(|&y| (y - 1.0).abs() < 1e-15), "RL: y(0) = u(0)");
            let exact = t.powf(-alpha) / gamma(1.0 - alpha);
            let got = op.output(&decayed, 1.0, 0.0).unwrap();
            assert!((got - exact).abs() <= 2.0 * TOL * exact, "α {alpha} t {t}: {got} vs {exact}");
            // D^α t = t^{1−α}/Γ(2−α) = I^{1−α} 1, with the near part from u̇ = 1.
            let exact = t.powf(1.0 - alpha) / gamma(2.0 - alpha);
            let got = op.output(&step_states(&r, t), t, 1.0).unwrap();
            assert!((got - exact).abs() <= 2.0 * TOL * exact, "α {alpha} t {t}: {got} vs {exact}");
        }
    }
}

fn cpow_i(omega: f64, g: f64) -> (f64, f64) {
    // (iω)^g = ω^g e^{i g π/2}
    let m = omega.powf(g);
    let ph = g * core::f64::consts::FRAC_PI_2;
    (m * ph.cos(), m * ph.sin())
}

fn rel((a, b): (f64, f64), (c, d): (f64, f64)) -> f64 {
    ((a - c).hypot(b - d)) / c.hypot(d)
}

#[test]
fn frequency_responses_match_the_fractional_power() {
    for alpha in [0.2, 0.5, 0.8] {
        let integral = diffusive(Operation::Integral(alpha));
        let derivative = diffusive(Operation::Derivative(alpha));
        let oustaloup = ContinuousOperator::new(
            Operation::Derivative(alpha),
            Representation::Oustaloup { low: 1e-2, high: 1e4, order: 6 },
        )
        .unwrap();
        for k in 0..=40 {
            let omega = 10f64.powf(-1.0 + 5.0 * f64::from(k) / 40.0);
            // The fit's tolerance, and the near part (a point mass for the kernel on
            // [0, τ)), whose error grows like (ωτ)^{1+β}.
            let near = |beta: f64| 2.0 * (omega * TAU).powf(1.0 + beta);
            let e = rel(integral.frequency_response(omega), cpow_i(omega, -alpha));
            assert!(e < 1e-8 + near(alpha), "I^{alpha} at ω = {omega}: {e:e}");
            let e = rel(derivative.frequency_response(omega), cpow_i(omega, alpha));
            assert!(e < 1e-8 + near(1.0 - alpha), "D^{alpha} at ω = {omega}: {e:e}");
            // Oustaloup: inside the band, two decades from its edges.
            if (1.0..=1e2).contains(&omega) {
                let e = rel(oustaloup.frequency_response(omega), cpow_i(omega, alpha));
                assert!(e < 2e-2, "Oustaloup D^{alpha} at ω = {omega}: {e:e}");
            }
        }
    }
}

/// The Oustaloup cascade's states reproduce its transfer function: at a sinusoidal steady
/// state, the output from `derivative`/`output` equals `H(iω)` applied to the input.
#[test]
fn oustaloup_cascade_realises_its_transfer_function() {
    let op = ContinuousOperator::new(
        Operation::Integral(0.5),
        Representation::Oustaloup { low: 0.1, high: 100.0, order: 3 },
    )
    .unwrap();
    // Steady state for u = e^{iωt}: each state is a complex phasor X with
    // iω X = −p X + V; solve section by section with `derivative` on re/im parts.
    let omega = 3.0;
    let n = op.states();
    let mut poles = vec![0.0; n];
    op.decay_rates(&mut poles).unwrap();
    // Phasors by forward substitution through `derivative`'s structure: probe with unit
    // vectors to read the lower-triangular system ẇ = A w + b u.
    let mut a = vec![vec![0.0; n]; n];
    let mut b = vec![0.0; n];
    let mut dw = vec![0.0; n];
    op.derivative(&vec![0.0; n], 1.0, 0.0, &mut dw).unwrap();
    b.copy_from_slice(&dw);
    for j in 0..n {
        let mut w = vec![0.0; n];
        w[j] = 1.0;
        op.derivative(&w, 0.0, 0.0, &mut dw).unwrap();
        for i in 0..n {
            a[i][j] = dw[i];
        }
    }
    // (iω I − A) X = b, lower triangular.
    let mut x = vec![(0.0f64, 0.0f64); n];
    for i in 0..n {
        let mut rhs = (b[i], 0.0);
        for (j, xj) in x.iter().enumerate().take(i) {
            rhs = (rhs.0 + a[i][j] * xj.0, rhs.1 + a[i][j] * xj.1);
        }
        let (dr, di) = (-a[i][i], omega);
        let d = dr * dr + di * di;
        x[i] = ((rhs.0 * dr + rhs.1 * di) / d, (rhs.1 * dr - rhs.0 * di) / d);
    }
    let re: Vec<f64> = x.iter().map(|v| v.0).collect();
    let im: Vec<f64> = x.iter().map(|v| v.1).collect();
    // The output is linear in (w, u): real part with u = 1, imaginary part with u = 0.
    let y = (op.output(&re, 1.0, 0.0).unwrap(), op.output(&im, 0.0, 0.0).unwrap());
    assert!(rel(y, op.frequency_response(omega)) < 1e-12);
}

#[test]
fn invalid_parameters_are_typed_errors() {
    let bad = |op, r| {
        matches!(
            ContinuousOperator::new(op, r),
            Err(FracalError::InvalidParameter { .. }) | Err(FracalError::InvalidSize { .. })
        )
    };
    let d = |tolerance, resolution, horizon| Representation::Diffusive { tolerance, resolution, horizon };
    assert!(bad(Operation::Integral(1.5), Representation::DIFFUSIVE_DEFAULT));
    assert!(bad(Operation::Integral(0.5), d(0.0, 1e-6, 1.0)));
    assert!(bad(Operation::Integral(0.5), d(1e-9, -1.0, 1.0)));
    assert!(bad(Operation::Integral(0.5), d(1e-9, 1e-6, 1e-7)));
    assert!(bad(Operation::Integral(0.5), d(1e-9, 1e-6, f64::INFINITY)));
    let o = |low, high, order| Representation::Oustaloup { low, high, order };
    assert!(bad(Operation::Integral(0.5), o(10.0, 1.0, 3)));
    assert!(bad(Operation::Integral(0.5), o(1.0, 10.0, 0)));
    assert!(bad(Operation::Integral(0.5), o(f64::NAN, 10.0, 3)));
}

/// The default representation (1e-9, 1 µs, 10⁶ s) stays small: twelve decades of time.
#[test]
fn default_representation_size() {
    for op in [Operation::Integral(0.1), Operation::Integral(0.9), Operation::Derivative(0.5)] {
        let c = ContinuousOperator::new(op, Representation::DIFFUSIVE_DEFAULT).unwrap();
        assert!((20..=110).contains(&c.states()), "{op:?}: {} states", c.states());
    }
}

/// Caputo by Oustaloup is the filter on `u − u(0)`: a constant input gives a zero output
/// and no state motion.
#[test]
fn oustaloup_caputo_ignores_the_initial_value() {
    let op = ContinuousOperator::new(
        Operation::CaputoDerivative(0.5),
        Representation::Oustaloup { low: 0.1, high: 100.0, order: 3 },
    )
    .unwrap();
    let mut w = vec![0.0; op.states()];
    op.initial_states(2.5, &mut w).unwrap();
    let mut dw = vec![1.0; op.states()];
    op.derivative(&w, 2.5, 0.0, &mut dw).unwrap();
    assert!(dw.iter().all(|&d| d.abs() < 1e-15));
    assert!(op.output(&w, 2.5, 0.0).unwrap().abs() < 1e-15);
}
