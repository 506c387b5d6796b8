//! Algebraic properties of the streaming operators, and the backends against each other.

mod common;

use approx::assert_relative_eq;
use common::run;
use fracal::{Backend, FracalError, Method, Operation, OperatorSpec, StreamingOperator, gamma};
use proptest::prelude::*;

fn spec(op: Operation, method: Method, h: f64, channels: usize, n: usize) -> OperatorSpec {
    OperatorSpec::new(op, h, channels).with_backend(Backend::full(n)).with_method(method)
}

fn signal_strategy() -> impl Strategy<Value = Vec<Vec<f64>>> {
    (1usize..4, 2usize..200).prop_flat_map(|(c, n)| prop::collection::vec(prop::collection::vec(-10.0f64..10.0, c), n))
}

fn method_strategy() -> impl Strategy<Value = Method> {
    prop_oneof![
        Just(Method::GrunwaldLetnikov),
        Just(Method::Rectangle),
        Just(Method::Trapezoid),
        Just(Method::Quadratic)
    ]
}

/// A supported operation for `method` from a choice index and an order in (0, 1).
fn operation_for(method: Method, choice: u8, alpha: f64) -> Operation {
    match (method, choice % 3) {
        (Method::Rectangle, _) | (_, 0) => Operation::Integral(alpha),
        (_, 1) => Operation::Derivative(alpha),
        _ => Operation::CaputoDerivative(alpha),
    }
}

proptest! {
    /// D(a f + b g) = a D f + b D g, every method.
    #[test]
    fn linearity(
        f in signal_strategy(),
        a in -3.0f64..3.0,
        b in -3.0f64..3.0,
        alpha in 0.05f64..0.95,
        method in method_strategy(),
        choice in any::<u8>(),
        h in 1e-4f64..1e-1,
    ) {
        let op = operation_for(method, choice, alpha);
        // Caputo of a combination subtracts the combination's own f(0): still linear.
        let g: Vec<Vec<f64>> = f.iter().map(|x| x.iter().map(|v| v.sin() * 2.0).collect()).collect();
        let combo: Vec<Vec<f64>> = f.iter().zip(&g).map(|(x, y)| x.iter().zip(y).map(|(u, v)| a * u + b * v).collect()).collect();
        let s = spec(op, method, h, f[0].len(), f.len());
        let (lhs, rf, rg) = (run(s, &combo), run(s, &f), run(s, &g));
        for k in 0..f.len() {
            for c in 0..f[0].len() {
                let rhs = a * rf[k][c] + b * rg[k][c];
                let scale = (a * rf[k][c]).abs() + (b * rg[k][c]).abs() + 1e-300;
                prop_assert!((lhs[k][c] - rhs).abs() <= 1e-10 * scale.max(lhs[k][c].abs()), "k {k} c {c}: {} vs {rhs}", lhs[k][c]);
            }
        }
    }

    /// The semigroup law of the discrete GL operators, exact for GL weights
    /// ((1−z)^a (1−z)^b = (1−z)^(a+b)): I^a I^b f = I^(a+b) f, and D^a I^a f = f.
    #[test]
    fn gl_semigroup(f in signal_strategy(), a in 0.05f64..1.5, b in 0.05f64..1.5, h in 1e-3f64..1e-1) {
        let (c, n) = (f[0].len(), f.len());
        let gl = |op| spec(op, Method::GrunwaldLetnikov, h, c, n);
        let ab = run(gl(Operation::Integral(b)), &run(gl(Operation::Integral(a)), &f));
        let direct = run(gl(Operation::Integral(a + b)), &f);
        let back = run(gl(Operation::Derivative(a)), &run(gl(Operation::Integral(a)), &f));
        for k in 0..n {
            for ch in 0..c {
                prop_assert!((ab[k][ch] - direct[k][ch]).abs() < 1e-9 * (1.0 + direct[k][ch].abs()));
                prop_assert!((back[k][ch] - f[k][ch]).abs() < 1e-8 * (1.0 + f[k][ch].abs()));
            }
        }
    }

    /// Product rules against the closed form `I^α t^β = Γ(β+1)/Γ(β+1+α) t^(β+α)` and
    /// `ᶜD^α t^β = Γ(β+1)/Γ(β+1−α) t^(β−α)`, for random β and α.
    #[test]
    fn power_laws_against_closed_form(beta in 0.0f64..3.0, alpha in 0.1f64..0.9, derivative in any::<bool>()) {
        let (t, n) = (2.0, 2000usize);
        let h = t / n as f64;
        let signal: Vec<Vec<f64>> = (0..=n).map(|k| vec![(k as f64 * h).powf(beta)]).collect();
        let (op, exact) = if derivative {
            (Operation::CaputoDerivative(alpha), if beta == 0.0 { 0.0 } else { gamma(beta + 1.0) / gamma(beta + 1.0 - alpha) * t.powf(beta - alpha) })
        } else {
            (Operation::Integral(alpha), gamma(beta + 1.0) / gamma(beta + 1.0 + alpha) * t.powf(beta + alpha))
        };
        let got = run(spec(op, Method::Quadratic, h, 1, n + 1), &signal)[n][0];
        // Order min(3 − α, 1 + β) at h = 1e-3 (the t^β singularity at 0 limits it to 1 + β),
        // with an error constant below 0.5.
        let tol = 0.5 * h.powf((1.0 + beta).min(2.0)) * exact.abs().max(1.0) + 1e-12;
        prop_assert!((got - exact).abs() < tol.max(1e-6 * exact.abs()), "β {beta} α {alpha}: {got} vs {exact}");
    }

    /// The SOE history equals the full history to 1e-12 over random signals, every method,
    /// relative to the magnitude of the sum, `h^±α Σ_m |ω_m| |f_{n−m}|` (a random signal's
    /// output can cancel to nothing; the terms that make it cannot).
    #[test]
    fn soe_equals_full(
        alpha in 0.05f64..0.95,
        method in method_strategy(),
        choice in any::<u8>(),
        seed in any::<u64>(),
    ) {
        let op = operation_for(method, choice, alpha);
        let (n, h) = (6000, 1e-3);
        let mut state = seed | 1;
        let mut rand = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let signal: Vec<Vec<f64>> = (0..n).map(|_| vec![0.5 + rand(), rand() - 0.5]).collect();
        let s = spec(op, method, h, 2, n);
        let full = run(s, &signal);
        let soe = run(s.with_backend(Backend::SOE_DEFAULT), &signal);
        let fracal::Operator::Stream(stream) = s.build().unwrap() else { panic!("a stream") };
        let scale = h.powf(-op.signed_order());
        let mut mass = 0.0; // Σ_{m ≤ k} |ω_m|
        for k in 0..n {
            mass += stream.weights()[k].abs();
            for c in 0..2 {
                let bound = 1e-12 * (scale * mass * 1.5 + full[k][c].abs()) + 1e-300;
                prop_assert!((full[k][c] - soe[k][c]).abs() <= bound, "k {k} c {c}: {} vs {}", full[k][c], soe[k][c]);
            }
        }
    }
}

/// A long positive signal: pointwise relative agreement of SOE and full at 1e5 samples.
#[test]
fn soe_equals_full_pointwise_over_1e5_samples() {
    let n = 100_000;
    let signal: Vec<Vec<f64>> =
        (0..n).map(|k| vec![1.5 + (k as f64 * 1e-3).sin() + 0.3 * ((k * 7919) % 1000) as f64 / 1000.0]).collect();
    for (op, method) in
        [(Operation::Integral(0.3), Method::GrunwaldLetnikov), (Operation::Integral(0.7), Method::Quadratic)]
    {
        let s = spec(op, method, 1e-3, 1, n);
        let full = run(s, &signal);
        let soe = run(s.with_backend(Backend::SOE_DEFAULT), &signal);
        for k in 0..n {
            assert_relative_eq!(full[k][0], soe[k][0], max_relative = 1e-12);
        }
    }
}

/// Short memory: the discarded tail of an integral is bounded by `M (t^α − (L h)^α)/Γ(1+α)`.
#[test]
fn short_memory_error_within_its_bound() {
    let (n, window, h, alpha) = (5000, 500, 1e-3, 0.4);
    let signal: Vec<Vec<f64>> = (0..n).map(|k| vec![(k as f64 * 7e-3).cos()]).collect();
    let s = spec(Operation::Integral(alpha), Method::GrunwaldLetnikov, h, 1, n);
    let full = run(s, &signal);
    let short = run(s.with_backend(Backend::ShortMemory { window }), &signal);
    // Σ_{m=0}^{n} w_m = Γ(n + 1 + α)/(Γ(1 + α) Γ(n + 1)) for the GL integral weights.
    let partial = |n: usize| {
        (fracal::ln_gamma(n as f64 + 1.0 + alpha) - fracal::ln_gamma(n as f64 + 1.0)).exp() / gamma(1.0 + alpha)
    };
    for k in 0..n {
        let bound = if k < window { 1e-12 } else { h.powf(alpha) * (partial(k) - partial(window - 1)) * (1.0 + 1e-9) };
        assert!((full[k][0] - short[k][0]).abs() <= bound, "k {k}");
        if k < window {
            assert_relative_eq!(full[k][0], short[k][0], max_relative = 1e-13);
        }
    }
    assert!((full[n - 1][0] - short[n - 1][0]).abs() > 1e-3, "the short memory does lose the tail");
}

/// An integral followed by the derivative of the same order returns the signal: exactly
/// for GL (see `gl_semigroup`), to the discretisation error for product rules.
#[test]
fn integral_then_derivative_returns_the_signal() {
    let (n, h) = (4000, 1e-3);
    let f: Vec<Vec<f64>> = (0..n).map(|k| vec![(k as f64 * h).sin() + 0.5 * (k as f64 * h)]).collect();
    for alpha in [0.2, 0.5, 0.8] {
        let integral = run(spec(Operation::Integral(alpha), Method::Quadratic, h, 1, n), &f);
        let back = run(spec(Operation::Derivative(alpha), Method::Quadratic, h, 1, n), &integral);
        for k in 10..n {
            assert!((back[k][0] - f[k][0]).abs() < 1e-5, "α {alpha} k {k}: {} vs {}", back[k][0], f[k][0]);
        }
    }
}

/// Oustaloup's filter follows `(iω)^γ` inside its band and not outside.
#[test]
fn oustaloup_frequency_response() {
    for (op, gamma_) in [(Operation::Derivative(0.5), 0.5), (Operation::Integral(0.3), -0.3)] {
        let backend = Backend::Oustaloup { low: 1e-2, high: 1e2, order: 6 };
        let fracal::Operator::Oustaloup(filter) = OperatorSpec::new(op, 1e-4, 1).with_backend(backend).build().unwrap()
        else {
            panic!("an Oustaloup filter")
        };
        // Accurate around the band's geometric centre; the error grows towards the edges.
        for omega in [0.3, 1.0, 3.0] {
            let (re, im) = filter.response(omega);
            let mag = (re * re + im * im).sqrt();
            let phase = im.atan2(re);
            assert_relative_eq!(mag, omega.powf(gamma_), max_relative = 2e-2);
            assert!((phase - gamma_ * std::f64::consts::FRAC_PI_2).abs() < 2e-2, "ω {omega}: phase {phase}");
        }
        let (re, im) = filter.response(1e4);
        assert!(((re * re + im * im).sqrt() - 1e4f64.powf(gamma_)).abs() > 0.1 * 1e4f64.powf(gamma_), "band-limited");
    }
}

/// In the time domain the filter tracks the exact RL derivative of a sinusoid in its band.
#[test]
fn oustaloup_time_domain_in_band() {
    let (h, n) = (1e-3, 20_000);
    let f: Vec<Vec<f64>> = (0..n).map(|k| vec![(k as f64 * h).sin()]).collect();
    let exact = run(spec(Operation::Derivative(0.5), Method::Quadratic, h, 1, n), &f);
    let backend = Backend::Oustaloup { low: 1e-3, high: 1e3, order: 8 };
    let filt = run(OperatorSpec::new(Operation::Derivative(0.5), h, 1).with_backend(backend), &f);
    for k in (n / 2..n).step_by(97) {
        assert!((exact[k][0] - filt[k][0]).abs() < 2e-2, "k {k}: {} vs {}", exact[k][0], filt[k][0]);
    }
}

#[test]
fn errors_are_typed() {
    // Each spec, and the parameter its error names (`unsupported` for a combination).
    let full = |op| OperatorSpec::new(op, 1e-3, 1).with_backend(Backend::full(10));
    let cases = [
        (full(Operation::Derivative(-0.5)), "alpha"),
        (OperatorSpec::new(Operation::Integral(0.5), f64::NAN, 1).with_backend(Backend::full(10)), "h"),
        (OperatorSpec::new(Operation::Integral(0.5), 1e-3, 0).with_backend(Backend::full(10)), "channels"),
        (full(Operation::Derivative(0.5)).with_method(Method::Rectangle), "unsupported"),
        (full(Operation::CaputoDerivative(1.5)).with_method(Method::Trapezoid), "unsupported"),
        (full(Operation::Integral(1.5)).with_backend(Backend::SOE_DEFAULT), "unsupported"),
        (
            full(Operation::Integral(0.5)).with_backend(Backend::Soe { tolerance: 1e-20, window: 64, horizon: 100 }),
            "tolerance",
        ),
        (full(Operation::Integral(0.5)).with_backend(Backend::Oustaloup { low: 1.0, high: 1e5, order: 4 }), "high"),
    ];
    for (spec, expected) in cases {
        let named = match spec.build() {
            Err(FracalError::InvalidParameter { name, .. } | FracalError::InvalidSize { name, .. }) => name,
            Err(FracalError::Unsupported { .. }) => "unsupported",
            other => panic!("{spec:?}: {other:?}"),
        };
        assert_eq!(named, expected, "{spec:?}");
    }

    let mut op = OperatorSpec::new(Operation::Integral(0.5), 1e-3, 2).with_backend(Backend::full(2)).build().unwrap();
    let mut y = [0.0; 2];
    assert_eq!(op.step(&[1.0], &mut y), Err(FracalError::ChannelMismatch { expected: 2, got: 1 }));
    assert!(matches!(
        op.step(&[1.0, f64::INFINITY], &mut y),
        Err(FracalError::NonFiniteInput { sample: 0, channel: 1, .. })
    ));
    assert_eq!(op.len(), 0, "a rejected sample leaves the state unchanged");
    op.step(&[1.0, 2.0], &mut y).unwrap();
    op.step(&[1.0, 2.0], &mut y).unwrap();
    assert_eq!(op.step(&[1.0, 2.0], &mut y), Err(FracalError::HistoryFull { capacity: 2 }));
    op.reset();
    assert!(op.is_empty());
    op.step(&[3.0, 4.0], &mut y).unwrap();
    // First sample of the GL integral: h^α f(0).
    assert_relative_eq!(y[1], 1e-3f64.powf(0.5) * 4.0, max_relative = 1e-15);
}

/// A step with the SOE backend costs the same whatever the history length: the number of
/// modes is fixed at construction and small. At 1e-12 over 10⁷ samples the graded
/// quadrature needs at most 80 modes for every order and rule (the uniform grid it replaced
/// needed 96–117); over the default horizon of 2³⁰ a few more.
#[test]
fn soe_mode_count_is_small_and_fixed() {
    let mut ops = Vec::new();
    for alpha in [0.1, 0.3, 0.5, 0.7, 0.9] {
        ops.push((Operation::Integral(alpha), Method::GrunwaldLetnikov));
        ops.push((Operation::Derivative(alpha), Method::GrunwaldLetnikov));
        ops.push((Operation::Integral(alpha), Method::Quadratic));
        ops.push((Operation::CaputoDerivative(alpha), Method::Trapezoid));
    }
    for (op, method) in ops {
        for (horizon, most) in [(10_000_000, 80), (Backend::SOE_HORIZON, 100)] {
            let backend = Backend::Soe { tolerance: 1e-12, window: 64, horizon };
            let fracal::Operator::Stream(s) =
                OperatorSpec::new(op, 1e-3, 1).with_method(method).with_backend(backend).build().unwrap()
            else {
                panic!("a stream")
            };
            assert!(s.modes() > 10 && s.modes() <= most, "{op:?} {method:?} horizon {horizon}: {} modes", s.modes());
            assert!(s.bytes_per_channel() < 8192);
        }
    }
}

/// The SOE history against the exact weights: the impulse response of a Grünwald–Letnikov
/// stream is `h^−ν ω_n`, so feeding `1, 0, 0, …` for 10⁷ steps reads the weights the modes
/// actually apply (recursion and rounding included) at every lag up to the horizon.
#[test]
fn soe_impulse_response_is_the_exact_weights_to_1e7_lags() {
    let horizon = 10_000_000usize;
    for (op, nu) in [
        (Operation::Derivative(0.1), 0.1),
        (Operation::Derivative(0.6), 0.6),
        (Operation::Integral(0.5), -0.5),
        (Operation::Integral(0.9), -0.9),
    ] {
        let h = 1.0; // scale 1: the output is the weight itself
        let mut s = OperatorSpec::new(op, h, 1)
            .with_backend(Backend::Soe { tolerance: 1e-12, window: 64, horizon: horizon as u64 })
            .build()
            .unwrap();
        let mut y = [0.0];
        let mut worst = 0.0f64;
        let mut next_check = 64usize;
        for n in 0..=horizon {
            s.step(&[if n == 0 { 1.0 } else { 0.0 }], &mut y).unwrap();
            if n == next_check || n == horizon {
                let exact = fracal::gl_weight(nu, n).unwrap();
                worst = worst.max(((y[0] - exact) / exact).abs());
                next_check = (next_check as f64 * 1.07).ceil() as usize;
            }
        }
        // The fit's tolerance plus the rounding of 10⁷ recursion steps (compensated: without
        // it the integral of order 0.9 drifts to 2.9e-11 by lag 10⁷).
        assert!(worst < 1.5e-12, "{op:?}: worst relative weight error {worst:e}");
    }
}

fn backend_strategy() -> impl Strategy<Value = u8> {
    0u8..4
}

/// The backend of choice `b` for a run of `n` samples (windows short enough that the SOE
/// modes and the short-memory ring wrap within the run).
fn backend_for(b: u8, n: usize) -> Backend {
    match b {
        0 => Backend::full(n),
        1 => Backend::ShortMemory { window: 7 },
        2 => Backend::Soe { tolerance: 1e-10, window: 16, horizon: 1 << 20 },
        _ => Backend::Oustaloup { low: 0.1, high: 100.0, order: 3 },
    }
}

proptest! {
    /// A step followed by its undo leaves the operator exactly as it was: stepping a signal
    /// with a spurious sample stepped and undone before each real one gives the same bits as
    /// stepping the signal alone, for every method and backend.
    #[test]
    fn undo_restores_the_state_exactly(
        f in signal_strategy(),
        alpha in 0.05f64..0.95,
        method in method_strategy(),
        choice in any::<u8>(),
        b in backend_strategy(),
        spurious in -1e3f64..1e3,
    ) {
        let op = operation_for(method, choice, alpha);
        let n = f.len() + 1;
        let spec = OperatorSpec::new(op, 1e-3, f[0].len()).with_method(method).with_backend(backend_for(b, n));
        let (mut plain, mut undone) = (spec.build().unwrap(), spec.build().unwrap());
        let (mut y, mut z, mut junk) = (vec![0.0; f[0].len()], vec![0.0; f[0].len()], vec![0.0; f[0].len()]);
        for x in &f {
            let fake: Vec<f64> = x.iter().map(|v| v * spurious + 1.0).collect();
            undone.step(&fake, &mut junk).unwrap();
            undone.undo().unwrap();
            prop_assert_eq!(undone.undo(), Err(FracalError::NothingToUndo));
            plain.step(x, &mut y).unwrap();
            undone.step(x, &mut z).unwrap();
            prop_assert_eq!(plain.len(), undone.len());
            for (p, u) in y.iter().zip(&z) {
                prop_assert_eq!(p.to_bits(), u.to_bits());
            }
        }
    }
}

#[test]
fn undo_needs_a_step() {
    let mut op = OperatorSpec::new(Operation::Integral(0.5), 1e-3, 1).build().unwrap();
    assert_eq!(op.undo(), Err(FracalError::NothingToUndo));
    let mut y = [0.0];
    op.step(&[1.0], &mut y).unwrap();
    op.reset();
    assert_eq!(op.undo(), Err(FracalError::NothingToUndo), "a reset forgets the step");
}

/// Every size is checked before anything is allocated: a request for terabytes is a typed
/// error, not an abort.
#[test]
fn sizes_are_checked_before_allocating() {
    let build =
        |backend, channels| OperatorSpec::new(Operation::Integral(0.5), 1e-3, channels).with_backend(backend).build();
    let size_error = |r: fracal::Result<fracal::Operator>, want: &str| match r {
        Err(FracalError::InvalidSize { name, .. }) => assert_eq!(name, want),
        other => panic!("{want}: {other:?}"),
    };
    size_error(build(Backend::full(1 << 40), 1), "capacity");
    size_error(build(Backend::full(1 << 20), 1 << 10), "capacity");
    size_error(build(Backend::full(usize::MAX), 3), "capacity");
    size_error(build(Backend::full(0), 1), "capacity");
    size_error(build(Backend::ShortMemory { window: usize::MAX }, 2), "window");
    for window in [8, 1 << 20] {
        let soe = Backend::Soe { tolerance: 1e-12, window, horizon: 1 << 30 };
        size_error(build(soe, 1), "window");
    }
    for horizon in [10, u64::MAX] {
        let soe = Backend::Soe { tolerance: 1e-12, window: 64, horizon };
        size_error(build(soe, 1), "horizon");
    }
    let oustaloup = |order| Backend::Oustaloup { low: 1.0, high: 10.0, order };
    size_error(build(oustaloup(1 << 30), 1), "order");
    size_error(build(oustaloup(2), usize::MAX), "channels");
    assert!(build(oustaloup(64), 1).is_ok());
}

/// The SOE and short-memory histories accept any number of samples; the full history stops
/// at its capacity.
#[test]
fn only_the_full_history_has_a_capacity() {
    assert_eq!(Backend::full(5).capacity(), Some(5));
    assert_eq!(Backend::SOE_DEFAULT.capacity(), None);
    assert_eq!(Backend::ShortMemory { window: 3 }.capacity(), None);
    let mut op = OperatorSpec::new(Operation::Integral(0.5), 1e-3, 1)
        .with_backend(Backend::Soe { tolerance: 1e-8, window: 16, horizon: 64 })
        .build()
        .unwrap();
    let mut y = [0.0];
    for _ in 0..10_000 {
        op.step(&[1.0], &mut y).unwrap();
    }
    // Past its accuracy horizon the SOE keeps running, close to the exact value
    // t^α/Γ(1+α) of the unit step (GL is first order: 1e-3 relative at this h).
    let exact = 10f64.powf(0.5) / gamma(1.5);
    assert!((y[0] - exact).abs() < 2e-3 * exact, "{} vs {exact}", y[0]);
}

/// The state vector is the whole memory: a stream stepped on zeros to the same sample count
/// and given another stream's state continues exactly as that stream does.
#[test]
fn state_vector_round_trip() {
    let backends = [
        Backend::full(400),
        Backend::ShortMemory { window: 50 },
        Backend::Soe { tolerance: 1e-12, window: 16, horizon: 10_000 },
        Backend::Oustaloup { low: 1.0, high: 100.0, order: 3 },
    ];
    for backend in backends {
        for (op, method) in [
            (Operation::Derivative(0.4), Method::GrunwaldLetnikov),
            (Operation::CaputoDerivative(0.4), Method::GrunwaldLetnikov),
            (Operation::Integral(0.7), Method::Trapezoid),
        ] {
            let spec = OperatorSpec::new(op, 1e-2, 2).with_method(method).with_backend(backend);
            let (mut a, mut b) = (spec.build().unwrap(), spec.build().unwrap());
            let f = |k: usize| [(0.1 * k as f64).sin() + 0.5, (0.03 * k as f64).cos()];
            let (mut ya, mut yb) = ([0.0; 2], [0.0; 2]);
            for k in 0..137 {
                a.step(&f(k), &mut ya).unwrap();
                b.step(&[0.0, 0.0], &mut yb).unwrap();
            }
            let mut x = vec![0.0; a.state_len()];
            a.read_state(&mut x);
            b.write_state(&x).unwrap();
            let mut back = vec![0.0; b.state_len()];
            b.read_state(&mut back);
            assert_eq!(x.len(), back.len());
            assert!(x.iter().zip(&back).all(|(p, q)| (p - q).abs() <= 1e-15 * p.abs().max(1.0)));
            for k in 137..300 {
                a.step(&f(k), &mut ya).unwrap();
                b.step(&f(k), &mut yb).unwrap();
                for c in 0..2 {
                    assert!(
                        (ya[c] - yb[c]).abs() <= 1e-12 * ya[c].abs().max(1.0),
                        "{backend:?} {op:?} {method:?} k {k}: {} vs {}",
                        ya[c],
                        yb[c]
                    );
                }
            }
            assert!(b.write_state(&x[1..]).is_err());
        }
    }
}

/// Integer orders: the weights vanish beyond the order, in O(1) whatever the lag, and below it
/// they are the signed binomial coefficients.
#[test]
fn gl_weights_of_integer_orders_are_binomials_in_constant_time() {
    assert!(fracal::gl_weight(2.0, usize::MAX).unwrap().abs() < 1e-300);
    assert!(fracal::gl_weight(2.0, 1 << 60).unwrap().abs() < 1e-300);
    for (nu, k) in [(100.0f64, 70usize), (80.0, 64), (200.0, 150)] {
        let mut w = 1.0;
        for j in 1..=k {
            w *= 1.0 - (nu + 1.0) / j as f64;
        }
        let got = fracal::gl_weight(nu, k).unwrap();
        assert!((got - w).abs() <= 1e-12 * w.abs(), "ν {nu} k {k}: {got} vs {w}");
    }
}
