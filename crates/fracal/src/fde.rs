//! A Caputo fractional ODE solver: the Adams–Bashforth–Moulton predictor–corrector.

use alloc::vec;
use alloc::vec::Vec;

use crate::error::{FracalError, Result, invalid_if, nonzero, positive};
use crate::operator::Operation;
use crate::spec::{Backend, Method, OperatorSpec};
use crate::stream::FractionalStream;

/// How the corrector equation `y = y0 + I_trap + w0 f(t, y)` is solved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Corrector {
    /// One evaluation at the predicted value (PECE): explicit, stable only while
    /// `λ h^α` is small for the problem's stiffest rate `λ`.
    Pece,
    /// Newton's method with a finite-difference Jacobian, started from the predictor: the
    /// implicit product-trapezoid method, for stiff problems.
    Newton {
        /// Stop when the update is below `tolerance · (1 + |y|)` (max norm).
        tolerance: f64,
        /// Give up after this many iterations.
        max_iterations: usize,
    },
}

/// Solves `ᶜD^α y = f(t, y)`, `y(0) = y0`, `0 < α < 1`, for a vector `y`, by the fractional
/// Adams–Bashforth–Moulton method (Diethelm, Ford & Freed, Nonlinear Dyn. 29, 2002): the
/// predictor is the product-rectangle rule and the corrector the product-trapezoid rule for
/// `y = y0 + I^α f(·, y)`, evaluated once (PECE, the default) or solved by Newton
/// ([`Corrector::Newton`], for stiff problems). The error is `O(h^{min(2, 1+α)})` for smooth
/// `f` and `y`; the history of `f` is kept by any backend of [`OperatorSpec`] (full, short
/// memory, SOE).
///
/// ```
/// use fracal::{Backend, CaputoFde};
/// // Relaxation ᶜD^0.5 y = −y, y(0) = 1: y = E_0.5(−t^0.5).
/// let backend = Backend::Full { capacity: 1001 };
/// let mut fde = CaputoFde::new(0.5, 1e-3, &[1.0], backend, |_, y: &[f64], dy: &mut [f64]| dy[0] = -y[0])?;
/// for _ in 0..1000 {
///     fde.step()?;
/// }
/// let exact = fracal::mittag_leffler_real(0.5, 1.0, -1.0)?;
/// assert!((fde.y()[0] - exact).abs() < 1e-4);
/// # Ok::<(), fracal::FracalError>(())
/// ```
pub struct CaputoFde<F> {
    h: f64,
    rhs: F,
    y0: Vec<f64>,
    y: Vec<f64>,
    f: Vec<f64>,
    predicted: Vec<f64>,
    /// `y(t_n)` kept while a step runs, to restore it when the step fails.
    y_prev: Vec<f64>,
    history: Vec<f64>,
    predictor: FractionalStream,
    corrector: FractionalStream,
    method: Corrector,
    /// Newton workspace: residual, trial point, f at the trial point, Jacobian (row-major).
    residual: Vec<f64>,
    trial: Vec<f64>,
    f_trial: Vec<f64>,
    jacobian: Vec<f64>,
    n: usize,
}

impl<F: FnMut(f64, &[f64], &mut [f64])> CaputoFde<F> {
    /// A solver of order `alpha` with step `h` from `y0`, keeping the history of `f` with
    /// `backend` (a full history of capacity `n + 1` allows `n` steps; the other backends
    /// have no limit). `rhs(t, y, out)` writes `f(t, y)` into `out`.
    ///
    /// # Errors
    /// `alpha` outside (0, 1), a bad step, an empty `y0`, or a backend error.
    pub fn new(alpha: f64, h: f64, y0: &[f64], backend: Backend, mut rhs: F) -> Result<Self> {
        positive("alpha", alpha)?;
        invalid_if(alpha >= 1.0, "alpha", alpha, "the solver needs 0 < alpha < 1")?;
        positive("h", h)?;
        let dim = nonzero("dimension", y0.len())?;
        let spec = OperatorSpec::new(Operation::Integral(alpha), h, dim).with_backend(backend);
        let mut predictor = FractionalStream::new(&spec.with_method(Method::Rectangle))?;
        let mut corrector = FractionalStream::new(&spec.with_method(Method::Trapezoid))?;
        let mut f = vec![0.0; dim];
        rhs(0.0, y0, &mut f);
        predictor.push(&f)?;
        corrector.push(&f)?;
        Ok(Self {
            h,
            rhs,
            y0: y0.to_vec(),
            y: y0.to_vec(),
            f,
            predicted: vec![0.0; dim],
            y_prev: vec![0.0; dim],
            history: vec![0.0; dim],
            predictor,
            corrector,
            method: Corrector::Pece,
            residual: vec![0.0; dim],
            trial: vec![0.0; dim],
            f_trial: vec![0.0; dim],
            jacobian: vec![0.0; dim * dim],
            n: 0,
        })
    }

    /// The same solver with another corrector.
    ///
    /// # Errors
    /// A Newton tolerance that is not finite and positive, or zero iterations.
    pub fn with_corrector(mut self, method: Corrector) -> Result<Self> {
        if let Corrector::Newton { tolerance, max_iterations } = method {
            positive("tolerance", tolerance)?;
            nonzero("max_iterations", max_iterations)?;
        }
        self.method = method;
        Ok(self)
    }

    /// Newton's method for `G(y) = y − base − w0 f(t, y) = 0`, starting at `self.y`.
    fn newton(&mut self, t: f64, w0: f64, tolerance: f64, max_iterations: usize) -> Result<()> {
        let dim = self.y.len();
        for _ in 0..max_iterations {
            (self.rhs)(t, &self.y, &mut self.f);
            for i in 0..dim {
                self.residual[i] = -(self.y[i] - self.history[i] - w0 * self.f[i]);
            }
            // J = I − w0 ∂f/∂y by forward differences.
            for j in 0..dim {
                self.trial.copy_from_slice(&self.y);
                let delta = 1e-7 * self.y[j].abs().max(1.0);
                self.trial[j] += delta;
                (self.rhs)(t, &self.trial, &mut self.f_trial);
                for i in 0..dim {
                    let d = (self.f_trial[i] - self.f[i]) / delta;
                    self.jacobian[i * dim + j] = f64::from(u8::from(i == j)) - w0 * d;
                }
            }
            solve_in_place(&mut self.jacobian, &mut self.residual, dim)?;
            let mut step = 0.0f64;
            let mut size = 0.0f64;
            for (y, d) in self.y.iter_mut().zip(&self.residual) {
                *y += d;
                step = step.max(d.abs());
                size = size.max(y.abs());
            }
            if !step.is_finite() {
                break;
            }
            if step <= tolerance * (1.0 + size) {
                return Ok(());
            }
        }
        Err(FracalError::NotComputable { what: "Newton corrector (no convergence)" })
    }

    /// Advances one step and returns `y(t_{n+1})`.
    ///
    /// # Errors
    /// A non-finite right-hand side, a non-finite solution
    /// ([`FracalError::NonFiniteOutput`]: the step overflowed) or a full history; the solver is
    /// then as it was before the call.
    pub fn step(&mut self) -> Result<&[f64]> {
        self.y_prev.copy_from_slice(&self.y);
        match self.try_step() {
            Ok(()) => Ok(&self.y),
            Err(e) => {
                self.y.copy_from_slice(&self.y_prev);
                Err(e)
            }
        }
    }

    /// One step; on error `y` may be changed (restored by [`step`](Self::step)), nothing else is.
    fn try_step(&mut self) -> Result<()> {
        let t = (self.n + 1) as f64 * self.h;
        // Predict: y^P = y0 + I_rect (no weight on the new point).
        self.predictor.predict(&mut self.history)?;
        for ((p, y0), hst) in self.predicted.iter_mut().zip(&self.y0).zip(&self.history) {
            *p = y0 + hst;
        }
        (self.rhs)(t, &self.predicted, &mut self.f);
        // Correct: y = y0 + I_trap(history) + w0 f(t, y).
        let w0 = self.corrector.predict(&mut self.history)?;
        match self.method {
            Corrector::Pece => {
                for (((y, y0), hst), f) in self.y.iter_mut().zip(&self.y0).zip(&self.history).zip(&self.f) {
                    *y = y0 + hst + w0 * f;
                }
            }
            Corrector::Newton { tolerance, max_iterations } => {
                for (h, y0) in self.history.iter_mut().zip(&self.y0) {
                    *h += y0; // the constant part of the equation
                }
                self.y.copy_from_slice(&self.predicted);
                self.newton(t, w0, tolerance, max_iterations)?;
            }
        }
        crate::error::check_output(&self.y, self.n + 1)?;
        (self.rhs)(t, &self.y, &mut self.f);
        if let Some(i) = self.f.iter().position(|v| !v.is_finite()) {
            return Err(FracalError::NonFiniteInput { sample: self.n + 1, channel: i, value: self.f[i] });
        }
        self.predictor.push(&self.f)?;
        self.corrector.push(&self.f)?;
        self.n += 1;
        Ok(())
    }

    /// The current solution `y(t_n)`.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// The current time `t_n = n h`.
    pub fn t(&self) -> f64 {
        self.n as f64 * self.h
    }
}

/// Solves `A x = b` in place (`b` becomes `x`) by Gaussian elimination with partial pivoting.
fn solve_in_place(a: &mut [f64], b: &mut [f64], n: usize) -> Result<()> {
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs())).unwrap_or(col);
        if a[pivot * n + col].abs() < 1e-300 || !a[pivot * n + col].is_finite() {
            return Err(FracalError::NotComputable { what: "Newton corrector (singular Jacobian)" });
        }
        if pivot != col {
            for k in 0..n {
                a.swap(col * n + k, pivot * n + k);
            }
            b.swap(col, pivot);
        }
        for row in col + 1..n {
            let factor = a[row * n + col] / a[col * n + col];
            for k in col..n {
                a[row * n + k] -= factor * a[col * n + k];
            }
            b[row] -= factor * b[col];
        }
    }
    for col in (0..n).rev() {
        let mut x = b[col];
        for k in col + 1..n {
            x -= a[col * n + k] * b[k];
        }
        b[col] = x / a[col * n + col];
    }
    Ok(())
}
