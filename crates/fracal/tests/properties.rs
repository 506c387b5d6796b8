//! Algebraic properties of the streaming Grünwald–Letnikov operator.

use approx::assert_relative_eq;
use fracal::{FracalError, GrunwaldLetnikov, Operation, StreamingOperator};
use proptest::prelude::*;

fn run(op: Operation, h: f64, signal: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let channels = signal[0].len();
    let mut gl = GrunwaldLetnikov::new(op, h, channels, signal.len()).unwrap();
    signal
        .iter()
        .map(|x| {
            let mut y = vec![0.0; channels];
            gl.step(x, &mut y).unwrap();
            y
        })
        .collect()
}

fn signal_strategy() -> impl Strategy<Value = Vec<Vec<f64>>> {
    (1usize..4, 2usize..200)
        .prop_flat_map(|(c, n)| prop::collection::vec(prop::collection::vec(-10.0f64..10.0, c), n))
}

proptest! {
    /// D^ν(a f + b g) = a D^ν f + b D^ν g.
    #[test]
    fn linearity(
        f in signal_strategy(),
        a in -3.0f64..3.0,
        b in -3.0f64..3.0,
        alpha in 0.05f64..1.95,
        derivative in any::<bool>(),
        h in 1e-4f64..1e-1,
    ) {
        let g: Vec<Vec<f64>> = f.iter().map(|x| x.iter().map(|v| v.sin() * 2.0).collect()).collect();
        let op = if derivative { Operation::Derivative(alpha) } else { Operation::Integral(alpha) };
        let combo: Vec<Vec<f64>> = f.iter().zip(&g)
            .map(|(x, y)| x.iter().zip(y).map(|(u, v)| a * u + b * v).collect()).collect();
        let lhs = run(op, h, &combo);
        let (rf, rg) = (run(op, h, &f), run(op, h, &g));
        for k in 0..f.len() {
            for c in 0..f[0].len() {
                let rhs = a * rf[k][c] + b * rg[k][c];
                let scale = (a * rf[k][c]).abs() + (b * rg[k][c]).abs() + 1e-300;
                prop_assert!((lhs[k][c] - rhs).abs() <= 1e-11 * scale.max(lhs[k][c].abs()),
                    "k {k} c {c}: {} vs {rhs}", lhs[k][c]);
            }
        }
    }

    /// Semigroup law of the discrete operators, which holds exactly for GL weights
    /// ((1-z)^a (1-z)^b = (1-z)^(a+b)): I^a I^b f = I^(a+b) f, and D^a I^a f = f.
    #[test]
    fn semigroup(f in signal_strategy(), a in 0.05f64..1.5, b in 0.05f64..1.5, h in 1e-3f64..1e-1) {
        let ab = run(Operation::Integral(b), h, &run(Operation::Integral(a), h, &f));
        let direct = run(Operation::Integral(a + b), h, &f);
        let back = run(Operation::Derivative(a), h, &run(Operation::Integral(a), h, &f));
        for k in 0..f.len() {
            for c in 0..f[0].len() {
                let tol = 1e-9 * (1.0 + direct[k][c].abs());
                prop_assert!((ab[k][c] - direct[k][c]).abs() < tol, "{} vs {}", ab[k][c], direct[k][c]);
                prop_assert!((back[k][c] - f[k][c]).abs() < 1e-8 * (1.0 + f[k][c].abs()));
            }
        }
    }
}

/// D^α 1 = t^-α / Γ(1-α) and I^α 1 = t^α / Γ(1+α) (values for α = 1/2 in closed form).
#[test]
fn constant_signal_closed_form() {
    let h = 1e-4;
    let n = 10_000;
    let ones = vec![vec![1.0]; n + 1];
    let d = run(Operation::Derivative(0.5), h, &ones);
    let i = run(Operation::Integral(0.5), h, &ones);
    let pi = std::f64::consts::PI;
    let t = n as f64 * h;
    assert_relative_eq!(d[n][0], 1.0 / (pi * t).sqrt(), max_relative = 1e-4);
    assert_relative_eq!(i[n][0], 2.0 * (t / pi).sqrt(), max_relative = 1e-4);
}

#[test]
fn errors_are_typed() {
    assert!(matches!(
        GrunwaldLetnikov::new(Operation::Derivative(-0.5), 1e-3, 1, 10),
        Err(FracalError::InvalidParameter { name: "alpha", .. })
    ));
    assert!(matches!(
        GrunwaldLetnikov::new(Operation::Integral(0.5), f64::NAN, 1, 10),
        Err(FracalError::InvalidParameter { name: "h", .. })
    ));
    assert!(matches!(
        GrunwaldLetnikov::new(Operation::Integral(0.5), 1e-3, 0, 10),
        Err(FracalError::InvalidSize {
            name: "channels",
            ..
        })
    ));
    let mut gl = GrunwaldLetnikov::new(Operation::Integral(0.5), 1e-3, 2, 2).unwrap();
    let mut y = [0.0; 2];
    assert_eq!(
        gl.step(&[1.0], &mut y),
        Err(FracalError::ChannelMismatch {
            expected: 2,
            got: 1
        })
    );
    assert!(matches!(
        gl.step(&[1.0, f64::INFINITY], &mut y),
        Err(FracalError::NonFiniteInput {
            sample: 0,
            channel: 1,
            ..
        })
    ));
    assert_eq!(gl.len(), 0, "a rejected sample leaves the state unchanged");
    gl.step(&[1.0, 2.0], &mut y).unwrap();
    gl.step(&[1.0, 2.0], &mut y).unwrap();
    assert_eq!(
        gl.step(&[1.0, 2.0], &mut y),
        Err(FracalError::HistoryFull { capacity: 2 })
    );
    gl.reset();
    assert!(gl.is_empty());
    gl.step(&[3.0, 4.0], &mut y).unwrap();
    // First sample: D^-α f(0) = h^α f(0).
    assert_relative_eq!(y[1], 1e-3f64.powf(0.5) * 4.0, max_relative = 1e-15);
}
