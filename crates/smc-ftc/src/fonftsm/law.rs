//! The control law (18)–(20) with the surface (14) and the adaptive laws (21)–(23).

use fracal::{Operation, Operator, OperatorSpec, StreamingOperator};
use robodyn::{Manipulator, Vector};

use super::adaptive::AdaptiveLaws;
use super::config::{FonftsmConfig, ReachingLaw, SurfaceDerivative};
use crate::controller::{Controller, SampleClock};
use crate::error::{Result, finite_entries};
use crate::reference::ReferenceSample;
use crate::sig::{abs_pow, sig_vec};

type Stream = Operator;

/// FONFTSM-FTC with a nominal model `model` of the arm.
///
/// Each sample `t_k = k Ts`, with `e = q − q_d`, `ė = q̇ − q̇_d`:
///
/// ```text
/// S      = D^α e + k1 sig(e)^φ + k2 sig(e)^r                                         (14)
/// τ_nom  = C q̇ + G + M q̈_d
///          − D^-α{ M [ K (S + sig(S)^μ) ∘ |S| + k1 φ |e|^(φ−1) ∘ ė + k2 r |e|^(r−1) ∘ ė ] } (19)
/// τ_f    = − D^-α{ M [ (β̂0 + β̂1 ‖q‖) + β̂χ (1 + ‖q‖) ] S }                                 (20)
/// τ      = τ_nom + τ_f                                                                  (18)
/// β̂0' = Γ0 ‖S‖²,  β̂1' = Γ1 ‖S‖² ‖q‖,  β̂χ' = Γχ (‖S‖² ‖q‖ + ‖S‖²)                  (21)–(23)
/// ```
///
/// `D^α` and `D^-α` are streaming fractional operators at the control period over all joints
/// (Grünwald–Letnikov with the full history by default; `config.method` and `config.backend`
/// choose others, e.g. the constant-cost SOE history); `D^-α` acts on the whole bracket,
/// `M(q(t))` included. The estimates are
/// integrated by explicit Euler. The readings of [`SurfaceDerivative`], [`ReachingLaw`] and
/// the [`AdaptiveModification`](super::AdaptiveModification) are options of the config.
pub struct FonftsmFtc<M, const N: usize> {
    config: FonftsmConfig<N>,
    model: M,
    name: String,
    clock: SampleClock,
    /// `D^α e` (or `D^α (e − e(0))`) of eq. (14).
    surface_derivative: Stream,
    /// `D^-α {…}` of eq. (19).
    nominal_integral: Stream,
    /// `D^-α {…}` of eq. (20).
    fault_integral: Stream,
    adaptive: AdaptiveLaws,
    e0: Vector<N>,
    surface: Vector<N>,
}

impl<M: Manipulator<N>, const N: usize> FonftsmFtc<M, N> {
    /// Builds the controller.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`](crate::ControlError::InvalidParameter) if the config
    /// violates the paper's conditions (see [`FonftsmConfig::validate`]).
    pub fn new(config: FonftsmConfig<N>, model: M) -> Result<Self> {
        config.validate()?;
        let cap = config.history_capacity();
        let stream = |op| {
            OperatorSpec::new(op, config.ts, N, cap)
                .with_method(config.method)
                .with_backend(config.backend)
                .build()
        };
        let name = format!(
            "FONFTSM-FTC (surface {:?}, reaching law {:?}, adaptation {:?}, fractional {:?}/{:?})",
            config.surface, config.reaching_law, config.adaptation, config.method, config.backend
        );
        Ok(Self {
            surface_derivative: stream(Operation::Derivative(config.alpha))?,
            nominal_integral: stream(Operation::Integral(config.alpha))?,
            fault_integral: stream(Operation::Integral(config.alpha))?,
            adaptive: AdaptiveLaws {
                gamma: config.gamma,
                modification: config.adaptation,
                estimates: config.beta_init,
            },
            clock: SampleClock::new(config.ts),
            e0: Vector::zeros(),
            surface: Vector::zeros(),
            name,
            config,
            model,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &FonftsmConfig<N> {
        &self.config
    }

    /// Sliding variable (14) from `e` and `D^α e`.
    fn sliding_variable(&self, e: &Vector<N>, d_alpha_e: &Vector<N>) -> Vector<N> {
        let c = &self.config;
        d_alpha_e + c.k1.component_mul(&sig_vec(e, c.phi)) + c.k2.component_mul(&sig_vec(e, c.r))
    }

    /// The bracket of eq. (19) before multiplication by M: reaching law plus the time
    /// derivative of the nonlinear surface terms, `k1 φ |e|^(φ−1) ∘ ė + k2 r |e|^(r−1) ∘ ė`.
    fn nominal_bracket(&self, s: &Vector<N>, e: &Vector<N>, ed: &Vector<N>) -> Vector<N> {
        let c = &self.config;
        let mut reach = c.k.component_mul(&(s + sig_vec(s, c.mu)));
        if c.reaching_law == ReachingLaw::Paper {
            reach.component_mul_assign(&s.abs());
        }
        let surface_rate =
            (c.k1 * c.phi).component_mul(&abs_pow(e, c.phi - 1.0)) + (c.k2 * c.r).component_mul(&abs_pow(e, c.r - 1.0));
        reach + surface_rate.component_mul(ed)
    }
}

impl<M: Manipulator<N>, const N: usize> Controller<N> for FonftsmFtc<M, N> {
    fn name(&self) -> &str {
        &self.name
    }

    fn sample_period(&self) -> f64 {
        self.config.ts
    }

    fn control(&mut self, t: f64, q: &Vector<N>, qd: &Vector<N>, r: &ReferenceSample<N>) -> Result<Vector<N>> {
        finite_entries("q", q, t)?;
        finite_entries("qd", qd, t)?;
        self.clock.tick(t)?;
        let e = q - r.q;
        let ed = qd - r.qd;
        if self.surface_derivative.is_empty() {
            self.e0 = e;
        }
        let frac_input = match self.config.surface {
            SurfaceDerivative::RiemannLiouville => e,
            SurfaceDerivative::Caputo => e - self.e0,
        };
        let mut d_alpha_e = Vector::<N>::zeros();
        self.surface_derivative
            .step(frac_input.as_slice(), d_alpha_e.as_mut_slice())?;
        let s = self.sliding_variable(&e, &d_alpha_e);

        let m = self.model.mass_matrix(q);
        let q_norm = q.norm();
        let [b0, b1, bx] = self.adaptive.estimates;
        let fault_gain = (b0 + b1 * q_norm) + bx * (1.0 + q_norm);

        let mut i_nom = Vector::<N>::zeros();
        let mut i_f = Vector::<N>::zeros();
        self.nominal_integral
            .step((m * self.nominal_bracket(&s, &e, &ed)).as_slice(), i_nom.as_mut_slice())?;
        self.fault_integral
            .step((m * s * fault_gain).as_slice(), i_f.as_mut_slice())?;

        let tau_nom = self.model.nonlinear_effects(q, qd) + m * r.qdd - i_nom;
        let tau = tau_nom - i_f;
        finite_entries("tau", &tau, t)?;

        self.adaptive.advance(self.clock.ts(), s.norm_squared(), q_norm);
        self.surface = s;
        Ok(tau)
    }

    fn reset(&mut self) {
        self.clock.reset();
        self.surface_derivative.reset();
        self.nominal_integral.reset();
        self.fault_integral.reset();
        self.adaptive.estimates = self.config.beta_init;
        self.surface = Vector::zeros();
        self.e0 = Vector::zeros();
    }

    fn surface(&self) -> Option<Vector<N>> {
        Some(self.surface)
    }

    fn adaptive_estimates(&self) -> &[f64] {
        &self.adaptive.estimates
    }

    fn estimate_names(&self) -> &'static [&'static str] {
        &["beta0", "beta1", "beta_chi"]
    }
}
