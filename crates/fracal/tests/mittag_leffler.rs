//! Our Mittag-Leffler function against closed forms, the power series where it is exact
//! enough, its own recurrence in β, the `mittagleffler` crate (an independent implementation
//! of Garrappa's algorithm), and at the edges: z = 0, |z| < 1e-8, extreme parameters, errors.

use fracal::{FracalError, mittag_leffler, mittag_leffler_real};
use num_complex::Complex64;

const TOL: f64 = 1e-14;

fn ring(r: f64, n: u32) -> impl Iterator<Item = Complex64> {
    (0..n).map(move |k| {
        Complex64::from_polar(r, -std::f64::consts::PI + f64::from(k) * 2.0 * std::f64::consts::PI / f64::from(n))
    })
}

fn err(a: Complex64, b: Complex64) -> f64 {
    (a - b).norm() / (1.0 + b.norm())
}

/// The power series in the test itself, where its cancellation is harmless.
fn series_ref(alpha: f64, beta: f64, z: Complex64) -> Option<Complex64> {
    let rg = |x: f64| {
        if x <= 0.0 && x.fract().abs() <= 0.0 { 0.0 } else { 1.0 / fracal::gamma(x) }
    };
    let mut sum = Complex64::new(0.0, 0.0);
    let mut biggest = 0.0f64;
    let mut p = Complex64::new(1.0, 0.0);
    for k in 0..3000 {
        let t = p * rg(alpha * f64::from(k) + beta);
        biggest = biggest.max(t.norm());
        sum += t;
        if p.norm() < 1e-20 * (1.0 + sum.norm()) && k > 10 {
            break;
        }
        p *= z;
    }
    (biggest * 1e-16 < 1e-16 * (1.0 + sum.norm()) * 10.0).then_some(sum)
}

const ALPHAS: [f64; 10] = [0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0, 1.3, 1.7, 2.0];
const BETAS: [f64; 9] = [-0.5, 0.0, 0.3, 0.7, 1.0, 1.5, 2.5, 3.5, 5.0];

/// Against the power series on rings 0.5 < |z| ≤ 3 (where the contour and the asymptotic
/// branches are used), wherever the series has no cancellation.
#[test]
fn agrees_with_the_series() {
    let mut checked = 0;
    for alpha in ALPHAS {
        for beta in BETAS {
            for r in [0.51, 0.7, 1.0, 1.5, 2.0, 3.0] {
                for z in ring(r, 16) {
                    let Some(s) = series_ref(alpha, beta, z) else { continue };
                    checked += 1;
                    let o = mittag_leffler(alpha, beta, z).unwrap();
                    assert!(err(o, s) < TOL, "α {alpha} β {beta} z {z}: {o} vs {s} ({:e})", err(o, s));
                }
            }
        }
    }
    assert!(checked > 3000, "{checked}");
}

/// `E_{α,β}(z) = 1/Γ(β) + z E_{α,α+β}(z)` for every α, every β with β + α in range, and
/// |z| from 0.3 to 1000.
#[test]
fn recurrence_in_beta() {
    for alpha in ALPHAS {
        for beta in BETAS.into_iter().filter(|b| b + alpha <= 5.0) {
            for r in [0.3, 0.7, 2.0, 5.0, 10.0, 20.0, 80.0, 300.0, 1000.0] {
                for z in ring(r, 16) {
                    let (Ok(a), Ok(b)) = (mittag_leffler(alpha, beta, z), mittag_leffler(alpha, alpha + beta, z))
                    else {
                        continue; // overflow, a typed error
                    };
                    let g = if beta <= 0.0 && beta.fract().abs() <= 0.0 { 0.0 } else { 1.0 / fracal::gamma(beta) };
                    let zb = z * b;
                    // Each value within TOL (1 + |E|): the residual within that of a plus |z| times that of b.
                    let res = (a - g - zb).norm() / ((1.0 + a.norm()) + z.norm() * (1.0 + b.norm()));
                    assert!(res < TOL, "α {alpha} β {beta} z {z}: residual {res:e}");
                }
            }
        }
    }
}

/// Closed forms: E_{1,1} = e^z, E_{1,2} = (e^z − 1)/z, E_{2,1} = cosh √z, E_{2,2} = sinh √z / √z.
#[test]
fn closed_forms() {
    for r in [0.6, 1.0, 3.0, 10.0, 50.0, 300.0, 700.0] {
        for z in ring(r, 24) {
            let sq = z.sqrt();
            let cases = [
                (1.0, 1.0, z.exp()),
                (1.0, 2.0, (z.exp() - 1.0) / z),
                (2.0, 1.0, sq.cosh()),
                (2.0, 2.0, sq.sinh() / sq),
            ];
            for (alpha, beta, want) in cases {
                if !(want.re.is_finite() && want.im.is_finite()) || want.norm() > 1e300 {
                    continue;
                }
                let got = mittag_leffler(alpha, beta, z).unwrap();
                // e^z itself is only good to |z| ulp in its argument.
                let tol = TOL.max(3e-16 * r);
                assert!(err(got, want) < tol, "α {alpha} β {beta} z {z}: {got} vs {want}");
            }
        }
    }
}

/// The previous implementation agrees to 1e-12 where it is accurate (β ≤ 2); for large β it
/// is not (at α = 0.3, β = 10, z = 50 e^{−iπ/4} it is 4.5e-7 from the asymptotic expansion,
/// which ours matches), and near the negative axis it is off by up to 3e-13 (α = 0.5,
/// β = −1/2, z = −10, where ours satisfies the recurrence in β to 1e-14).
#[test]
fn agrees_with_the_mittagleffler_crate() {
    use mittagleffler::MittagLeffler;
    for alpha in ALPHAS {
        for beta in [-0.5, 0.0, 0.5, 1.0, 2.0] {
            for r in [0.6, 1.0, 3.0, 10.0, 50.0] {
                for z in ring(r, 8) {
                    let Some(t) = z.mittag_leffler(alpha, beta) else {
                        continue;
                    };
                    if !(t.re.is_finite() && t.im.is_finite()) || t.norm() > 1e250 {
                        continue;
                    }
                    let o = mittag_leffler(alpha, beta, z).unwrap();
                    assert!(err(o, t) < 1e-12, "α {alpha} β {beta} z {z}: {o} vs {t}");
                }
            }
        }
    }
}

/// z = 0 is 1/Γ(β) (E_{1,2}(0) = 1, which the previous crate could not evaluate), and tiny z
/// keeps every digit.
#[test]
fn at_and_near_zero() {
    assert!((mittag_leffler_real(1.0, 2.0, 0.0).unwrap() - 1.0).abs() < 1e-16);
    assert!(mittag_leffler_real(0.5, 0.0, 0.0).unwrap().abs() < 1e-300);
    for x in [1e-10, -1e-10, 1e-300, 3e-9] {
        // E_{1,2}(x) = (e^x − 1)/x = 1 + x/2 + x²/6 + …
        let want = 1.0 + x / 2.0 + x * x / 6.0;
        let got = mittag_leffler_real(1.0, 2.0, x).unwrap();
        assert!((got - want).abs() < 2e-16, "{x}: {got} vs {want}");
    }
    let z = Complex64::new(1e-9, -2e-9);
    let got = mittag_leffler(0.7, 1.0, z).unwrap();
    let want = 1.0 + z / fracal::gamma(1.7) + z * z / fracal::gamma(2.4);
    assert!(err(got, want) < 1e-16);
}

/// Parameters at the edges of the range finish (the cost is bounded by construction: at most
/// 400 series terms, 200 asymptotic terms, 401 contour nodes) and give finite values or a
/// typed error.
#[test]
fn extreme_parameters_are_bounded_and_typed() {
    for alpha in [1e-9, 1e-3, 2.0] {
        for beta in [-0.5, 5.0] {
            for z in [
                Complex64::new(0.99, 0.0),
                Complex64::new(-1e6, 1.0),
                Complex64::new(1e3, 1e3),
                Complex64::new(0.0, 700.0),
            ] {
                match mittag_leffler(alpha, beta, z) {
                    Ok(v) => assert!(v.re.is_finite() && v.im.is_finite()),
                    Err(FracalError::NotComputable { .. }) => {}
                    Err(e) => panic!("α {alpha} β {beta} z {z}: {e}"),
                }
            }
        }
    }
    let bad =
        |a: f64, b: f64, z: Complex64| matches!(mittag_leffler(a, b, z), Err(FracalError::InvalidParameter { .. }));
    let one = Complex64::new(1.0, 0.0);
    assert!(bad(0.0, 1.0, one));
    assert!(bad(2.5, 1.0, one));
    assert!(bad(1e9, 1.0, one));
    assert!(bad(0.5, 1e9, one));
    assert!(bad(0.5, -1.0, one));
    assert!(bad(0.5, f64::NAN, one));
    assert!(bad(0.5, 1.0, Complex64::new(f64::NAN, 0.0)));
    assert!(bad(0.5, 1.0, Complex64::new(0.0, f64::INFINITY)));
    // e^{z^{1/α}} beyond the f64 range is an error, not an infinity.
    assert!(matches!(mittag_leffler(0.5, 1.0, Complex64::new(1e3, 0.0)), Err(FracalError::NotComputable { .. })));
}
