//! A run's record in a form that does not depend on the number of joints.

use std::io::Write;
use std::path::Path;

use crate::error::{Result, io_error};
use crate::metrics::Metrics;
use crate::sim::{Divergence, RunOutcome};

/// The control samples of a run, column by column (`x[j][k]`: joint `j`, sample `k`).
#[derive(Debug, Clone)]
pub struct Trace {
    /// Sample times `t_k` (s).
    pub t: Vec<f64>,
    /// Joint positions (rad).
    pub q: Vec<Vec<f64>>,
    /// Joint velocities (rad/s).
    pub qd: Vec<Vec<f64>>,
    /// Reference positions (rad).
    pub q_ref: Vec<Vec<f64>>,
    /// Commanded torques (N·m).
    pub tau: Vec<Vec<f64>>,
    /// Sliding variable (empty if the controller has none).
    pub surface: Vec<Vec<f64>>,
    /// Names of the adaptive estimates.
    pub estimate_names: Vec<&'static str>,
    /// Adaptive estimates (`estimates[i][k]`).
    pub estimates: Vec<Vec<f64>>,
    /// Metrics of the run.
    pub metrics: Metrics,
    /// Where the run diverged, if it did.
    pub divergence: Option<Divergence>,
}

impl Trace {
    /// Copies the samples of `outcome` and computes its metrics.
    pub fn from_outcome<const N: usize>(outcome: &RunOutcome<N>, estimate_names: &'static [&'static str]) -> Self {
        let s = &outcome.samples;
        let column = |f: &dyn Fn(&crate::sim::Sample<N>, usize) -> f64, width: usize| -> Vec<Vec<f64>> {
            (0..width).map(|j| s.iter().map(|x| f(x, j)).collect()).collect()
        };
        let has_surface = s.first().is_some_and(|x| x.surface.is_some());
        let n_est = s.first().map_or(0, |x| x.estimates.len());
        Self {
            t: s.iter().map(|x| x.t).collect(),
            q: column(&|x, j| x.state.q[j], N),
            qd: column(&|x, j| x.state.qd[j], N),
            q_ref: column(&|x, j| x.q_ref[j], N),
            tau: column(&|x, j| x.tau[j], N),
            surface: if has_surface {
                column(&|x, j| x.surface.map_or(f64::NAN, |v| v[j]), N)
            } else {
                Vec::new()
            },
            estimate_names: estimate_names.to_vec(),
            estimates: column(&|x, i| x.estimates[i], n_est),
            metrics: Metrics::of(outcome),
            divergence: outcome.divergence.clone(),
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.q.len()
    }

    /// Tracking error `e_j(t_k) = q − q_d` (rad) of joint `j`.
    pub fn error(&self, j: usize) -> Vec<f64> {
        self.q[j].iter().zip(&self.q_ref[j]).map(|(q, r)| q - r).collect()
    }

    /// `S` at the first sample.
    pub fn initial_surface(&self) -> Option<Vec<f64>> {
        self.surface.first()?;
        Some(self.surface.iter().map(|c| c[0]).collect())
    }

    /// The estimates after the first sample (their first jump).
    pub fn estimates_after_first_sample(&self) -> Option<Vec<f64>> {
        self.estimates.first()?.first()?;
        Some(self.estimates.iter().map(|c| c[0]).collect())
    }

    /// The largest joint acceleration over `t ≤ until` (rad/s²), estimated from the sampled
    /// velocities as `|q̇_{k+1} − q̇_k| / Ts`.
    pub fn peak_acceleration(&self, until: f64) -> Option<f64> {
        let n = self.t.iter().take_while(|&&t| t <= until).count();
        let mut peak: Option<f64> = None;
        for col in &self.qd {
            for k in 1..n.min(col.len()) {
                let a = (col[k] - col[k - 1]).abs() / (self.t[k] - self.t[k - 1]);
                peak = Some(peak.map_or(a, |p| p.max(a)));
            }
        }
        peak
    }

    /// Writes the trace as CSV, one row every `stride` samples (and the last one).
    ///
    /// # Errors
    /// An I/O failure, naming the file.
    pub fn write_csv(&self, path: &Path, stride: usize) -> Result<()> {
        let mut out = Vec::new();
        let n = self.dof();
        let mut header = vec!["t".to_owned()];
        for (name, count) in [("q", n), ("qd", n), ("q_ref", n), ("e", n), ("tau", n)] {
            header.extend((1..=count).map(|j| format!("{name}{j}")));
        }
        if !self.surface.is_empty() {
            header.extend((1..=n).map(|j| format!("S{j}")));
        }
        header.extend(self.estimate_names.iter().map(|s| (*s).to_owned()));
        let line = header.join(",");
        let _ = writeln!(out, "{line}");
        let errors: Vec<Vec<f64>> = (0..n).map(|j| self.error(j)).collect();
        let last = self.t.len().saturating_sub(1);
        for k in (0..self.t.len()).filter(|&k| k % stride.max(1) == 0 || k == last) {
            let mut row = vec![self.t[k]];
            for cols in [
                &self.q,
                &self.qd,
                &self.q_ref,
                &errors,
                &self.tau,
                &self.surface,
                &self.estimates,
            ] {
                row.extend(cols.iter().map(|c| c[k]));
            }
            let text: Vec<String> = row.iter().map(|v| format!("{v:.9e}")).collect();
            let _ = writeln!(out, "{}", text.join(","));
        }
        std::fs::write(path, out).map_err(io_error(path))
    }
}
