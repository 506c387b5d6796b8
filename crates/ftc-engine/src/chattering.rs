//! The chattering measure: the torque's content above a cutoff far above the reference and the
//! disturbances, after the transient.
//!
//! Control total variation `Σ |τ_k − τ_{k−1}|` grows with any fast torque, a smooth one that
//! cancels a fast disturbance as much as a switching one: on the two-link benchmark every run
//! has TV/T ≈ 66–70 N·m/s, the cost of cancelling `0.5 sin 200t` (0.5 · 200 · 2/π ≈ 64 N·m/s).
//! Chattering is the switching part: [`ChatteringFilter`] is a 4th-order Butterworth high-pass
//! at [`CHATTERING_CUTOFF`] (bilinear transform, cutoff prewarped), and the metric is the RMS of
//! its output over `t ≥ 2 s` (the filter starts at rest at `t = 0`; its own transient lasts a few
//! milliseconds). A sinusoid at the benchmark's 31.8 Hz is attenuated 500-fold; a torque
//! that switches sign every sample (at the Nyquist frequency) passes whole.

use core::f64::consts::PI;

/// Cutoff of the chattering measure (Hz): about five times the fastest disturbance of the
/// shipped scenarios (the two-link benchmark's 200 rad/s = 31.8 Hz; the references are below
/// 1 Hz). Defined for control periods below 3 ms (where 150 Hz < 0.45 f_s).
pub const CHATTERING_CUTOFF: f64 = 150.0;

/// The largest cutoff, as a fraction of the sampling frequency, for which the measure is
/// defined (above it the filter would pass everything a sampled torque can carry).
pub const MAX_CUTOFF_FRACTION: f64 = 0.45;

/// One second-order section, `a0 = 1`, in transposed direct form II.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Section {
    b: [f64; 3],
    a: [f64; 2],
}

impl Section {
    /// The high-pass section of quality `q` with prewarped `k = tan(π f_c T_s)`.
    fn high_pass(k: f64, q: f64) -> Self {
        let norm = 1.0 / (1.0 + k / q + k * k);
        Self { b: [norm, -2.0 * norm, norm], a: [2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm] }
    }

    fn step(&self, z: &mut [f64; 2], x: f64) -> f64 {
        let y = self.b[0] * x + z[0];
        z[0] = self.b[1] * x - self.a[0] * y + z[1];
        z[1] = self.b[2] * x - self.a[1] * y;
        y
    }
}

/// A 4th-order Butterworth high-pass for samples at period `ts`: two sections of quality
/// `1/(2 cos(π/8))` and `1/(2 cos(3π/8))`. Its state lives with the caller
/// ([`ChatteringFilter::step`]), so one filter serves every joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChatteringFilter {
    sections: [Section; 2],
}

/// The state of a [`ChatteringFilter`] for one signal (at rest: zeros).
pub type FilterState = [[f64; 2]; 2];

impl ChatteringFilter {
    /// The filter with cutoff `cutoff` (Hz) for samples at `ts` (s); `None` if the cutoff is
    /// not below [`MAX_CUTOFF_FRACTION`] of the sampling frequency (or either is not finite
    /// and positive).
    pub fn new(cutoff: f64, ts: f64) -> Option<Self> {
        let fraction = cutoff * ts;
        if !(fraction > 0.0 && fraction < MAX_CUTOFF_FRACTION && fraction.is_finite()) {
            return None;
        }
        let k = (PI * fraction).tan();
        let q = |m: f64| 1.0 / (2.0 * (m * PI / 8.0).cos());
        Some(Self { sections: [Section::high_pass(k, q(1.0)), Section::high_pass(k, q(3.0))] })
    }

    /// Filters the next sample `x` of the signal whose state is `state`.
    pub fn step(&self, state: &mut FilterState, x: f64) -> f64 {
        let y = self.sections[0].step(&mut state[0], x);
        self.sections[1].step(&mut state[1], y)
    }

    /// The magnitude of the analog prototype at frequency `f` (Hz) for cutoff `cutoff`, with
    /// the bilinear transform's frequency warping at period `ts`: what the filter's steady-state
    /// gain at `f` is, `r⁴ / sqrt(1 + r⁸)` with `r = tan(π f T_s) / tan(π f_c T_s)`.
    pub fn gain(cutoff: f64, ts: f64, f: f64) -> f64 {
        let r = (PI * f * ts).tan() / (PI * cutoff * ts).tan();
        r.powi(4) / (1.0 + r.powi(8)).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RMS of the filter's output over the second half of `n` samples of `signal`.
    fn rms(filter: &ChatteringFilter, n: usize, signal: impl Fn(usize) -> f64) -> f64 {
        let mut z = FilterState::default();
        let mut sum = 0.0;
        for k in 0..n {
            let y = filter.step(&mut z, signal(k));
            if k >= n / 2 {
                sum += y * y;
            }
        }
        (sum / (n - n / 2) as f64).sqrt()
    }

    #[test]
    fn the_steady_state_gain_is_the_warped_butterworth_magnitude() {
        let ts = 1e-3;
        let filter = ChatteringFilter::new(CHATTERING_CUTOFF, ts).unwrap();
        for f in [10.0, 31.83, 100.0, 150.0, 250.0, 400.0] {
            let w = 2.0 * PI * f;
            let got = rms(&filter, 40_000, |k| (w * k as f64 * ts).sin()) * 2f64.sqrt();
            let want = ChatteringFilter::gain(CHATTERING_CUTOFF, ts, f);
            assert!((got - want).abs() <= 1e-3 * want + 1e-9, "{f} Hz: gain {got} vs {want}");
        }
        // At the cutoff, −3 dB.
        assert!((ChatteringFilter::gain(CHATTERING_CUTOFF, ts, CHATTERING_CUTOFF) - 0.5f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn a_cutoff_the_sampling_cannot_carry_is_refused() {
        assert!(ChatteringFilter::new(150.0, 3e-3).is_none(), "0.45 of 333 Hz is 150 Hz");
        assert!(ChatteringFilter::new(150.0, 2.9e-3).is_some());
        assert!(ChatteringFilter::new(150.0, 0.0).is_none());
        assert!(ChatteringFilter::new(f64::NAN, 1e-3).is_none());
        assert!(ChatteringFilter::new(-1.0, 1e-3).is_none());
    }
}
