//! `fracal` against the 50-digit values of `tests/data/fractional_truth.json` (and the extra
//! mpmath table `tests/data/special.json`).

mod common;

use common::{last_value, reference};
use fracal::{
    Backend, CaputoFde, Corrector, Method, Operation, gamma, gl_weight, gl_weights, ln_gamma, mittag_leffler,
};
use num_complex::Complex64;

/// The test signals of the reference table, by name.
fn signal(name: &str) -> fn(f64) -> f64 {
    match name {
        "t^0" => |_| 1.0,
        "t^1" => |t| t,
        "t^2" => |t| t * t,
        "t^0.5" => f64::sqrt,
        "exp(-t)" => |t| (-t).exp(),
        "sin(t)" => f64::sin,
        "sin(pi*t/5)" => |t| (std::f64::consts::PI * t / 5.0).sin(),
        other => panic!("unknown reference signal {other}"),
    }
}

fn operation(case: &serde_json::Value) -> Operation {
    let alpha = case["alpha"].as_f64().unwrap();
    match case["op"].as_str().unwrap() {
        "rl_integral" => Operation::Integral(alpha),
        "rl_derivative" => Operation::Derivative(alpha),
        "caputo_derivative" => Operation::CaputoDerivative(alpha),
        other => panic!("unknown op {other}"),
    }
}

/// What the theory says a method does on a signal: `Exact` (reproduces the polynomial) or
/// the order of convergence at fixed `t > 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Expect {
    Exact,
    Order(f64),
}

fn expectation(method: Method, op: Operation, f: &str) -> Expect {
    let alpha = op.alpha();
    let derivative = !matches!(op, Operation::Integral(_));
    let beta: Option<f64> = f.strip_prefix("t^").map(|b| b.parse().unwrap());
    // (order for smooth signals, highest polynomial degree reproduced exactly)
    let (smooth, degree) = match (method, derivative) {
        (Method::GrunwaldLetnikov, _) => (1.0, -1),
        (Method::Rectangle, _) => (1.0, 0),
        (Method::Trapezoid, false) => (2.0, 1),
        (Method::Trapezoid, true) => (2.0 - alpha, 1),
        (Method::Quadratic, false) => (3.0, 2),
        (Method::Quadratic, true) => (3.0 - alpha, 2),
        _ => unreachable!(),
    };
    match beta {
        Some(b) if b.fract().abs() < 1e-12 && b as i32 <= degree => Expect::Exact,
        // Caputo derivative of a constant is exactly zero for every method.
        Some(b) if b == 0.0 && matches!(op, Operation::CaputoDerivative(_)) => Expect::Exact,
        Some(b) if method == Method::GrunwaldLetnikov => {
            // The O(h) term (ν/2) h D^(ν+1) f vanishes when β − ν is a non-positive integer.
            let d = b - op.signed_order();
            if d <= 1e-12 && (d - d.round()).abs() < 1e-12 { Expect::Order(1.0 + b) } else { Expect::Order(1.0) }
        }
        Some(b) if b.fract().abs() > 1e-12 => Expect::Order(smooth.min(1.0 + b)),
        _ => Expect::Order(smooth),
    }
}

/// The L1 scheme's `h^(2−α)` error term is proportional to `f''(t)`; where that vanishes
/// (sin(πt/5) at t = 5) the next term, `h²`, leads.
fn adjust_for_vanishing_curvature(method: Method, op: Operation, f: &str, t: f64, e: Expect) -> Expect {
    let derivative = !matches!(op, Operation::Integral(_));
    match e {
        Expect::Order(_)
            if method == Method::Trapezoid
                && derivative
                && f == "sin(pi*t/5)"
                && (t / 5.0 - (t / 5.0).round()).abs() < 1e-12 =>
        {
            Expect::Order(2.0)
        }
        other => other,
    }
}

fn supported(method: Method, op: Operation) -> bool {
    match method {
        Method::Rectangle => matches!(op, Operation::Integral(_)),
        _ => true,
    }
}

/// Every RL integral, RL derivative and Caputo derivative of the table, by every method that
/// supports it, converges to its 50-digit value with the order theory gives (within 0.1), or
/// reproduces it exactly where the method is exact.
#[test]
fn every_method_converges_at_its_theoretical_order() {
    let truth = reference("fractional_truth.json");
    let mut checked = 0;
    for method in [Method::GrunwaldLetnikov, Method::Rectangle, Method::Trapezoid, Method::Quadratic] {
        for case in truth["fractional_ops"].as_array().unwrap() {
            let op = operation(case);
            if !supported(method, op) {
                continue;
            }
            let name = case["f"].as_str().unwrap();
            let (t, exact) = (case["t"].as_f64().unwrap(), case["value_f64"].as_f64().unwrap());
            let f = signal(name);
            let value = |n| last_value(op, method, Backend::full(n + 1), &f, t, n);
            match adjust_for_vanishing_curvature(method, op, name, t, expectation(method, op, name)) {
                Expect::Exact => {
                    let err = (value(200) - exact).abs();
                    assert!(
                        err < 1e-12 * exact.abs().max(1.0),
                        "{method:?} {op:?} {name} t={t}: error {err:e}, expected exact"
                    );
                }
                Expect::Order(theory) => {
                    let e: Vec<f64> = [800usize, 1600, 3200].iter().map(|&n| (value(n) - exact).abs()).collect();
                    let observed = (e[1] / e[2]).log2();
                    assert!(
                        (observed - theory).abs() < 0.1,
                        "{method:?} {op:?} of {name}, t = {t}: observed order {observed:.3}, theory {theory:.3}, errors {e:?}"
                    );
                }
            }
            checked += 1;
        }
    }
    assert!(checked >= 84 + 28 + 84 + 84, "checked {checked}");
}

/// The third-order product rule reaches 1e-8 at 1 kHz on a smooth signal.
#[test]
fn quadratic_rule_reaches_1e_8_at_1_khz() {
    let truth = reference("fractional_truth.json");
    for case in truth["fractional_ops"].as_array().unwrap() {
        if case["op"] != "rl_integral" || case["f"] == "t^0.5" {
            continue;
        }
        let t = case["t"].as_f64().unwrap();
        let n = (t * 1000.0).round() as usize;
        let got = last_value(
            operation(case),
            Method::Quadratic,
            Backend::full(n + 1),
            &signal(case["f"].as_str().unwrap()),
            t,
            n,
        );
        let exact = case["value_f64"].as_f64().unwrap();
        assert!((got - exact).abs() < 1e-8 * exact.abs().max(1.0), "{case}: {got} vs {exact}");
    }
}

#[test]
fn gl_weights_match_reference() {
    for (file, tol) in [("fractional_truth.json", 1e-13), ("special.json", 1e-13)] {
        let truth = reference(file);
        let cases = truth["gl_weights"].as_array().unwrap();
        assert!(!cases.is_empty());
        for case in cases {
            let order = case["order"].as_f64().unwrap();
            let k = case["k"].as_u64().unwrap() as usize;
            let exact = case["w_f64"].as_f64().unwrap();
            let single = gl_weight(order, k).unwrap();
            let rel = ((single - exact) / exact).abs();
            assert!(rel < tol, "{file}: order {order} k {k}: {single} vs {exact} (rel {rel:e})");
            if k <= 100_000 {
                let mut w = vec![0.0; k + 1];
                gl_weights(order, &mut w).unwrap();
                assert!(((w[k] - exact) / exact).abs() < tol, "{file}: gl_weights order {order} k {k}");
            }
        }
    }
}

#[test]
fn gamma_and_ln_gamma_to_1e_15() {
    for file in ["fractional_truth.json", "special.json"] {
        let truth = reference(file);
        for case in truth["gamma"].as_array().unwrap() {
            let x = case["x"].as_f64().unwrap();
            let g = case["gamma_f64"].as_f64().unwrap();
            let lg = case["ln_abs_gamma_f64"].as_f64().unwrap();
            let rel = ((gamma(x) - g) / g).abs();
            assert!(
                rel <= 1e-15 * if x > 20.0 { 2.0 } else { 1.0 },
                "{file}: Γ({x}) = {} vs {g}, rel {rel:e}",
                gamma(x)
            );
            let err = (ln_gamma(x) - lg).abs() / lg.abs().max(1e-300);
            assert!(
                err <= 1e-15 || (ln_gamma(x) - lg).abs() < 1e-16,
                "{file}: lnΓ({x}) = {} vs {lg}, rel {err:e}",
                ln_gamma(x)
            );
        }
    }
}

#[test]
fn mittag_leffler_to_1e_14() {
    let truth = reference("fractional_truth.json");
    for case in truth["mittag_leffler"].as_array().unwrap() {
        let (a, b) = (case["alpha"].as_f64().unwrap(), case["beta"].as_f64().unwrap());
        let z = Complex64::new(case["z_re"].as_f64().unwrap(), case["z_im"].as_f64().unwrap());
        let e = Complex64::new(case["value_re_f64"].as_f64().unwrap(), case["value_im_f64"].as_f64().unwrap());
        let got = mittag_leffler(a, b, z).unwrap();
        let err = (got - e).norm() / (1.0 + e.norm());
        assert!(err <= 1e-14, "E_{{{a},{b}}}({z}) = {got} vs {e}: {err:e}");
    }
}

/// The relaxation `ᶜD^α y = −λ y`: the reference values through Mittag-Leffler, and the
/// predictor–corrector converging to them at order 1 + α (the solution behaves like
/// `1 − λ t^α/Γ(1+α)` near 0, which caps the order below min(2, 1 + α) only when α > 1).
/// PECE where `λ h^α` is small enough to be stable; Newton (implicit trapezoid) everywhere.
#[test]
fn fractional_relaxation() {
    let truth = reference("fractional_truth.json");
    for case in truth["relaxation"].as_array().unwrap() {
        let (a, lambda, t) =
            (case["alpha"].as_f64().unwrap(), case["lambda"].as_f64().unwrap(), case["t"].as_f64().unwrap());
        let y = case["y_f64"].as_f64().unwrap();
        let ml = fracal::mittag_leffler_real(a, 1.0, -lambda * t.powf(a)).unwrap();
        assert!((ml - y).abs() <= 1e-14 * (1.0 + y.abs()), "E_{a}(−λ t^α) = {ml} vs {y}");
        let solve = |n: usize, corrector| {
            let rhs = move |_: f64, y: &[f64], dy: &mut [f64]| dy[0] = -lambda * y[0];
            let mut fde = CaputoFde::new(a, t / n as f64, &[1.0], Backend::full(n + 1), rhs)
                .unwrap()
                .with_corrector(corrector)
                .unwrap();
            for _ in 0..n {
                fde.step().unwrap();
            }
            fde.y()[0]
        };
        let newton = Corrector::Newton { tolerance: 1e-14, max_iterations: 20 };
        let mut methods = vec![newton];
        if lambda * (t / 400.0).powf(a) < 0.5 {
            methods.push(Corrector::Pece);
        }
        for corrector in methods {
            let e: Vec<f64> = [400usize, 800, 1600].iter().map(|&n| (solve(n, corrector) - y).abs()).collect();
            let observed = (e[1] / e[2]).log2();
            let theory = (1.0 + a).min(2.0);
            assert!(
                (observed - theory).abs() < 0.1 || (observed > theory && e[2] < 1e-9),
                "{corrector:?} α {a} λ {lambda} t {t}: observed order {observed:.3}, theory {theory} ({e:?})"
            );
            assert!(e[2] < 2e-3 * y.abs().max(0.1), "{corrector:?} α {a} λ {lambda} t {t}: error {e:?}");
        }
    }
}
