//! Per-joint performance metrics of a run, computed at the control samples.

use serde::Serialize;

use crate::sim::RunOutcome;

/// Start (s) of the "after the transient" window.
pub const SETTLED_FROM: f64 = 2.0;

/// Metrics of one run, one entry per joint where a vector (SI units: rad, s, N·m).
///
/// Sums are rectangle rules over the control samples `t_k = k Ts`: `IAE = Σ |e_k| Ts`,
/// `ITAE = Σ t_k |e_k| Ts`. Windowed metrics are `None` when the run did not reach the
/// window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// Root-mean-square tracking error over the whole run (rad).
    pub rmse: Vec<f64>,
    /// RMS error over `t ≥ 2 s` (rad).
    pub rmse_after_2s: Option<Vec<f64>>,
    /// `max |e|` over `t ≥ 2 s` (rad).
    pub max_abs_error_after_2s: Option<Vec<f64>>,
    /// Integral of absolute error (rad·s).
    pub iae: Vec<f64>,
    /// Integral of time-weighted absolute error (rad·s²).
    pub itae: Vec<f64>,
    /// `max |τ_k|` (N·m).
    pub peak_torque: Vec<f64>,
    /// Control total variation `Σ |τ_k − τ_{k−1}|` (N·m).
    pub control_tv: Vec<f64>,
    /// Adaptive estimates at the last sample (β̂0, β̂1, β̂χ for FONFTSM-FTC).
    pub final_estimates: Vec<f64>,
    /// `true` if the run stopped early.
    pub diverged: bool,
    /// Time of divergence (s).
    pub diverged_at: Option<f64>,
    /// Last sample time reached (s).
    pub t_end: f64,
}

impl Metrics {
    /// Computes the metrics of `run`.
    pub fn of<const N: usize>(run: &RunOutcome<N>) -> Self {
        let ts = run.settings.ts;
        let mut m = Metrics {
            rmse: vec![0.0; N],
            rmse_after_2s: None,
            max_abs_error_after_2s: None,
            iae: vec![0.0; N],
            itae: vec![0.0; N],
            peak_torque: vec![0.0; N],
            control_tv: vec![0.0; N],
            final_estimates: run.samples.last().map(|s| s.estimates.clone()).unwrap_or_default(),
            diverged: run.divergence.is_some(),
            diverged_at: run.divergence.as_ref().map(|d| d.t),
            t_end: run.samples.last().map_or(0.0, |s| s.t),
        };
        let mut settled_sq = vec![0.0; N];
        let mut settled_max = vec![0.0f64; N];
        let mut settled_count = 0usize;
        for (k, s) in run.samples.iter().enumerate() {
            let e = s.error();
            let settled = s.t >= SETTLED_FROM - 1e-9 * ts;
            settled_count += usize::from(settled);
            for j in 0..N {
                let a = e[j].abs();
                m.rmse[j] += a * a;
                m.iae[j] += a * ts;
                m.itae[j] += s.t * a * ts;
                m.peak_torque[j] = m.peak_torque[j].max(s.tau[j].abs());
                if k > 0 {
                    m.control_tv[j] += (s.tau[j] - run.samples[k - 1].tau[j]).abs();
                }
                if settled {
                    settled_sq[j] += a * a;
                    settled_max[j] = settled_max[j].max(a);
                }
            }
        }
        let count = run.samples.len().max(1) as f64;
        for v in &mut m.rmse {
            *v = (*v / count).sqrt();
        }
        if settled_count > 0 {
            let c = settled_count as f64;
            m.rmse_after_2s = Some(settled_sq.iter().map(|v| (v / c).sqrt()).collect());
            m.max_abs_error_after_2s = Some(settled_max);
        }
        m
    }

    /// The named per-joint metrics, for tables and comparisons (windowed ones only when
    /// present).
    pub fn named(&self) -> Vec<(&'static str, &[f64])> {
        let mut v: Vec<(&'static str, &[f64])> = vec![("rmse", &self.rmse)];
        if let Some(x) = &self.rmse_after_2s {
            v.push(("rmse_after_2s", x));
        }
        if let Some(x) = &self.max_abs_error_after_2s {
            v.push(("max_abs_error_after_2s", x));
        }
        v.extend([
            ("iae", self.iae.as_slice()),
            ("itae", self.itae.as_slice()),
            ("peak_torque", self.peak_torque.as_slice()),
            ("control_tv", self.control_tv.as_slice()),
        ]);
        v
    }
}
