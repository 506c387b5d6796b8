//! Where a controller step's time goes: the parts FONFTSM-FTC's step calls, each timed alone
//! (the mean of `REPS` calls on varying arguments), so that the budget is measured, not guessed.
//! A step calls: the nominal model's M(q) and C(q, q̇) q̇ + g(q) once each, three fractional
//! operators of three channels (the surface's and the two integrals of eqs. (19)–(20)), and a
//! few powers per joint (|e|^r, sig(S)^μ, |e|^{φ−1}).

use core::hint::black_box;

use fracal::{Operation, OperatorSpec, StreamingOperator};
use robodyn::models::Puma560AkbExplicit;
use robodyn::{Manipulator, Vector};

use crate::run::Clock;

/// Calls timed per part.
const REPS: u32 = 64;

/// The mean ticks of `f` over `REPS` calls (argument `i` = 0, 1, …).
fn mean(clock: &mut impl Clock, mut f: impl FnMut(u32)) -> f64 {
    let start = clock.now();
    for i in 0..REPS {
        f(black_box(i));
    }
    let end = clock.now();
    f64::from(clock.elapsed(start, end)) / f64::from(REPS)
}

/// `(name, mean ticks per call)` of each part, for the history `backend`.
pub fn parts(clock: &mut impl Clock, backend: fracal::Backend) -> [(&'static str, f64); 9] {
    let arm = Puma560AkbExplicit::new();
    let q = |i: u32| Vector::<3>::new(0.1 + 1e-3 * f64::from(i), -0.2, 0.3);
    let mut sink = 0.0;
    let pow = mean(clock, |i| sink += num_traits::Float::powf(black_box(0.3 + 1e-3 * f64::from(i)), black_box(1.05)));
    let sin = mean(clock, |i| sink += num_traits::Float::sin(black_box(0.3 + 1e-3 * f64::from(i))));
    let mul = mean(clock, |i| sink += black_box(0.3 + f64::from(i)) * black_box(1.000_1) + black_box(0.5));
    let mut sink32 = 0.0f32;
    let i32f = |i: u32| i as f32;
    let pow32 = mean(clock, |i| sink32 += num_traits::Float::powf(black_box(0.3 + 1e-3 * i32f(i)), black_box(1.05f32)));
    let mul32 = mean(clock, |i| sink32 += black_box(0.3 + i32f(i)) * black_box(1.000_1f32) + black_box(0.5f32));
    let mass = mean(clock, |i| sink += arm.mass_matrix(&q(i))[(0, 0)]);
    let h = mean(clock, |i| sink += arm.nonlinear_effects(&q(i), &Vector::<3>::new(0.1, 0.2, 0.3))[1]);
    let operator = match OperatorSpec::new(Operation::Integral(0.9), 1e-3, 3).with_backend(backend).build() {
        Ok(mut op) => {
            let mut y = [0.0; 3];
            mean(clock, |i| {
                let x = 1e-3 * f64::from(i);
                if op.step(&[x, -x, 0.5 * x], &mut y).is_ok() {
                    sink += y[0];
                }
            })
        }
        Err(_) => f64::NAN,
    };
    let operator32 = match OperatorSpec::new(Operation::Integral(0.9), 1e-3, 3).with_backend(backend).build_in::<f32>()
    {
        Ok(mut op) => {
            let mut y = [0.0f32; 3];
            mean(clock, |i| {
                let x = 1e-3 * i32f(i);
                if op.step(&[x, -x, 0.5 * x], &mut y).is_ok() {
                    sink32 += y[0];
                }
            })
        }
        Err(_) => f64::NAN,
    };
    black_box(sink);
    black_box(sink32);
    [
        ("one f64 multiply-add (mul + add)", mul),
        ("one f64 pow (libm)", pow),
        ("one f64 sin (libm)", sin),
        ("M(q), closed-form PUMA", mass),
        ("C(q, q̇) q̇ + g(q), closed-form PUMA", h),
        ("a fractional operator step, 3 channels (this history)", operator),
        ("one f32 multiply-add (mul + add)", mul32),
        ("one f32 pow (libm)", pow32),
        ("a fractional operator step in f32, 3 channels (this history)", operator32),
    ]
}
