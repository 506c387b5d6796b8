//! The `f32` streams (`OperatorSpec::build_in::<f32>`): the same operators as the `f64`
//! ones to single precision, exact against analytic values to the rounding of `f32`, and the
//! same contracts (undo, determinism, typed errors).

use fracal::{Backend, FracalError, FractionalStream, Method, Operation, OperatorSpec, StreamingOperator};

/// `f32` unit roundoff.
const EPS32: f64 = f32::EPSILON as f64 / 2.0;

/// Runs `spec` in both precisions on `f(t_k)`, `k < n`; returns the largest `|y32 − y64|`
/// and the largest `|y64|` over all samples and channels.
fn compare(spec: OperatorSpec, n: usize, f: impl Fn(f64, usize) -> f64) -> (f64, f64) {
    let mut op64 = spec.build().unwrap();
    let mut op32 = spec.build_in::<f32>().unwrap();
    let ch = spec.channels;
    let (mut x64, mut y64) = (vec![0.0f64; ch], vec![0.0f64; ch]);
    let (mut x32, mut y32) = (vec![0.0f32; ch], vec![0.0f32; ch]);
    let (mut gap, mut scale) = (0.0f64, 0.0f64);
    for k in 0..n {
        let t = k as f64 * spec.h;
        for c in 0..ch {
            x32[c] = f(t, c) as f32;
            x64[c] = f64::from(x32[c]); // the same samples: only the arithmetic differs
        }
        op64.step(&x64, &mut y64).unwrap();
        op32.step(&x32, &mut y32).unwrap();
        for c in 0..ch {
            gap = gap.max((f64::from(y32[c]) - y64[c]).abs());
            scale = scale.max(y64[c].abs());
        }
    }
    (gap, scale)
}

#[test]
fn single_precision_follows_double_precision_for_every_method_and_history() {
    let signal = |t: f64, c: usize| (1.0 + t).sin() + 0.3 * c as f64 * t;
    let cases = [
        (Operation::Derivative(0.1), Method::GrunwaldLetnikov),
        (Operation::Derivative(0.7), Method::GrunwaldLetnikov),
        (Operation::Integral(0.9), Method::GrunwaldLetnikov),
        (Operation::Integral(0.5), Method::Trapezoid),
        (Operation::CaputoDerivative(0.5), Method::Trapezoid),
        (Operation::Derivative(0.3), Method::Quadratic),
    ];
    let backends = [
        Backend::full(4000),
        Backend::ShortMemory { window: 256 },
        Backend::Soe { tolerance: 1e-10, window: 16, horizon: 1 << 12 },
        Backend::SOE_DEFAULT,
    ];
    for (operation, method) in cases {
        for backend in backends {
            let spec = OperatorSpec::new(operation, 1e-3, 3).with_method(method).with_backend(backend);
            let (gap, scale) = compare(spec, 4000, signal);
            // A few hundred roundings of f32 over 4 000 steps (the compensated SOE recursion
            // keeps the history's error from growing with the step count).
            assert!(gap <= 2e3 * EPS32 * scale, "{operation:?} {method:?} {backend:?}: {gap:e} on {scale:e}");
        }
    }
}

#[test]
fn single_precision_is_exact_to_its_rounding_on_analytic_cases() {
    let h = 1e-3;
    let n = 10_000;
    // I^0.5 1 = 2 sqrt(t/π): the rectangle rule is exact for a constant, and every term of the
    // sum is positive, so f32 keeps its relative precision over the whole history.
    let integral = OperatorSpec::new(Operation::Integral(0.5), h, 1).with_method(Method::Rectangle);
    // D^0.5 t = 2 sqrt(t/π): L1 is exact for a ramp, but its sum cancels (Σ|ω_m f_{n−m}| is
    // about 180 × the result at t = 10), so f32 loses two to three digits over 10⁴ samples.
    let derivative = OperatorSpec::new(Operation::Derivative(0.5), h, 1).with_method(Method::Trapezoid);
    let exact = |t: f64| 2.0 * (t / std::f64::consts::PI).sqrt();
    for backend in [Backend::full(n + 1), Backend::SOE_DEFAULT] {
        for (spec, input, tolerance) in
            [(integral, (|_| 1.0) as fn(f64) -> f64, 1e3 * EPS32), (derivative, |t| t, 4e4 * EPS32)]
        {
            let mut op = spec.with_backend(backend).build_in::<f32>().unwrap();
            let mut y = [0.0f32];
            let mut worst = 0.0f64;
            for k in 0..=n {
                let t = k as f64 * h;
                op.step(&[input(t) as f32], &mut y).unwrap();
                if k > 0 {
                    worst = worst.max((f64::from(y[0]) - exact(t)).abs() / exact(t));
                }
            }
            assert!(worst < tolerance, "{:?} {backend:?}: relative error {worst:e}", spec.operation);
        }
    }
}

#[test]
fn an_f32_step_is_undone_exactly_and_repeats_its_bits() {
    let spec = OperatorSpec::new(Operation::Integral(0.9), 1e-3, 2).with_backend(Backend::SOE_DEFAULT);
    let run = || {
        let mut op: FractionalStream<f32> = spec.build_in::<f32>().unwrap();
        let mut y = [0.0f32; 2];
        let mut bits = Vec::new();
        for k in 0..3000 {
            let x = (k as f32 * 1e-3).cos();
            op.step(&[x, -x], &mut y).unwrap();
            bits.extend(y.map(f32::to_bits));
        }
        (op, bits)
    };
    let (mut op, bits) = run();
    assert_eq!(bits, run().1, "the same inputs give the same bits");
    let mut before = vec![0.0f32; op.state_len()];
    op.read_state(&mut before);
    let mut y = [0.0f32; 2];
    op.step(&[0.25, 4.0], &mut y).unwrap();
    op.undo().unwrap();
    let mut after = vec![0.0f32; op.state_len()];
    op.read_state(&mut after);
    assert_eq!(
        before.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        after.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(op.len(), 3000);
}

#[test]
fn f32_errors_are_typed() {
    let spec = OperatorSpec::new(Operation::Derivative(0.5), 1e-3, 1);
    let oustaloup = spec.with_backend(Backend::Oustaloup { low: 1e-2, high: 1e3, order: 4 });
    assert!(matches!(oustaloup.build_in::<f32>(), Err(FracalError::Unsupported { .. })));
    let mut op = spec.build_in::<f32>().unwrap();
    let mut y = [0.0f32];
    match op.step(&[f32::NAN], &mut y) {
        Err(FracalError::NonFiniteInput { sample: 0, channel: 0, value }) => assert!(value.is_nan()),
        other => panic!("expected a non-finite input error, got {other:?}"),
    }
    assert!(op.is_empty());
    // An f32 overflow of a finite input is an error too, and the step is reverted.
    let mut big =
        OperatorSpec::new(Operation::Integral(0.5), 1e30, 1).with_backend(Backend::full(4)).build_in::<f32>().unwrap();
    assert!(matches!(big.step(&[f32::MAX], &mut y), Err(FracalError::NonFiniteOutput { .. })));
    assert!(big.is_empty());
}
