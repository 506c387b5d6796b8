//! Per-joint performance metrics of a run, accumulated sample by sample as the run goes
//! (memory does not depend on the horizon).

use robodyn::Vector;
use serde::{Deserialize, Serialize};

use crate::chattering::{CHATTERING_CUTOFF, ChatteringFilter, FilterState};
use crate::observer::{Observer, Outcome, Sample};

/// Start (s) of the "after the transient" window.
pub const SETTLED_FROM: f64 = 2.0;

/// Window (s) over which the early joint acceleration is measured.
pub const EARLY_WINDOW: f64 = 5e-3;

/// The band of the settling time (rad): `|e| ≤ 1 mrad`.
pub const SETTLING_BAND: f64 = 1e-3;

/// The band of the recovery time after a fault (rad): `|e| ≤ 1 mrad`, the settling band.
pub const RECOVERY_BAND: f64 = SETTLING_BAND;

/// Length (s) of the windows before and after a fault's onset that
/// [`Metrics::fault_response`] compares.
pub const FAULT_WINDOW: f64 = 5.0;

/// The pre-fault error (rad) below which a fault response is taken relative to this floor
/// instead (a run exactly on the reference before the fault).
pub const FAULT_RESPONSE_FLOOR: f64 = 1e-9;

/// Metrics of one run, one entry per joint where a vector (SI units: rad, s, N·m).
///
/// Sums are rectangle rules over the control samples `t_k = k Ts`: `IAE = Σ |e_k| Ts`,
/// `ITAE = Σ t_k |e_k| Ts`. Windowed metrics are `None` when the run did not reach the
/// window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Root-mean-square tracking error over the whole run (rad).
    pub rmse: Vec<f64>,
    /// RMS error over `t ≥ 2 s` (rad).
    pub rmse_after_2s: Option<Vec<f64>>,
    /// `max |e|` over `t ≥ 2 s` (rad).
    pub max_abs_error_after_2s: Option<Vec<f64>>,
    /// RMS error from the first fault onset on (rad), for runs with faults that reach it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rmse_after_fault: Option<Vec<f64>>,
    /// `max |e|` from the first fault onset on (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_abs_error_after_fault: Option<Vec<f64>>,
    /// Fault response, one entry per fault (in the scenario's order, not per joint): on the
    /// faulted joint `j`, `max |e_j|` over `[T_f, T_f + W]` divided by `max |e_j|` over
    /// `[T_f − W, T_f)` (at least [`FAULT_RESPONSE_FLOOR`]), `W =` [`FAULT_WINDOW`]: how much
    /// each fault raises the error of its own joint. `None` without faults or for a run that
    /// did not reach every onset.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fault_response: Option<Vec<f64>>,
    /// Settling time (s): from when on `|e_j| ≤` [`SETTLING_BAND`] to the end of the run;
    /// `None` for a joint outside the band at its last sample.
    #[serde(default)]
    pub settling_time: Vec<Option<f64>>,
    /// Recovery time (s): from the first fault onset to when on `|e_j| ≤`
    /// [`RECOVERY_BAND`] to the end of the run (0 if the error never left the band after
    /// the onset); `None` for a joint outside the band at its last sample. Only for runs
    /// with faults that reach the onset.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recovery_time: Option<Vec<Option<f64>>>,
    /// Integral of absolute error (rad·s).
    pub iae: Vec<f64>,
    /// Integral of time-weighted absolute error (rad·s²).
    pub itae: Vec<f64>,
    /// `max |τ_k|` (N·m).
    pub peak_torque: Vec<f64>,
    /// Control total variation `Σ |τ_k − τ_{k−1}|` (N·m).
    pub control_tv: Vec<f64>,
    /// Chattering (N·m): the RMS over `t ≥ 2 s` of τ high-passed at
    /// [`CHATTERING_CUTOFF`] (see
    /// [`chattering`](crate::chattering)); `None` for a run that did not reach 2 s or whose
    /// control period is too long for the cutoff.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chattering: Option<Vec<f64>>,
    /// Adaptive estimates at the last sample (β̂0, β̂1, β̂χ for FONFTSM-FTC).
    pub final_estimates: Vec<f64>,
    /// `|e|` at the last sample (rad): the error a run reached.
    #[serde(default)]
    pub final_abs_error: Vec<f64>,
    /// `true` if the run stopped early.
    pub diverged: bool,
    /// Time of divergence (s).
    pub diverged_at: Option<f64>,
    /// Last sample time reached (s).
    pub t_end: f64,
}

/// A metric of [`Metrics`]: one name for the accumulator, the reports, the summaries and the
/// regression check. Its [`name`](Self::name) is its field's key in `Metrics`' JSON.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[non_exhaustive]
pub enum MetricId {
    /// RMS tracking error over the whole run.
    #[serde(rename = "rmse")]
    Rmse,
    /// RMS error over `t ≥ 2 s`.
    #[serde(rename = "rmse_after_2s")]
    RmseAfter2s,
    /// `max |e|` over `t ≥ 2 s`.
    #[serde(rename = "max_abs_error_after_2s")]
    MaxAbsErrorAfter2s,
    /// RMS error from the first fault onset on.
    #[serde(rename = "rmse_after_fault")]
    RmseAfterFault,
    /// `max |e|` from the first fault onset on.
    #[serde(rename = "max_abs_error_after_fault")]
    MaxAbsErrorAfterFault,
    /// Per fault: the error of its joint after its onset relative to before.
    #[serde(rename = "fault_response")]
    FaultResponse,
    /// Integral of absolute error.
    #[serde(rename = "iae")]
    Iae,
    /// Integral of time-weighted absolute error.
    #[serde(rename = "itae")]
    Itae,
    /// Peak commanded torque.
    #[serde(rename = "peak_torque")]
    PeakTorque,
    /// Control total variation.
    #[serde(rename = "control_tv")]
    ControlTv,
    /// RMS of the high-passed torque after the transient.
    #[serde(rename = "chattering")]
    Chattering,
    /// `|e|` at the last sample.
    #[serde(rename = "final_abs_error")]
    FinalAbsError,
    /// The adaptive estimates at the last sample (not per joint).
    #[serde(rename = "final_estimates")]
    FinalEstimates,
}

impl MetricId {
    /// Every metric, in the order of [`Metrics`]' fields.
    pub const ALL: [MetricId; 13] = [
        MetricId::Rmse,
        MetricId::RmseAfter2s,
        MetricId::MaxAbsErrorAfter2s,
        MetricId::RmseAfterFault,
        MetricId::MaxAbsErrorAfterFault,
        MetricId::FaultResponse,
        MetricId::Iae,
        MetricId::Itae,
        MetricId::PeakTorque,
        MetricId::ControlTv,
        MetricId::Chattering,
        MetricId::FinalAbsError,
        MetricId::FinalEstimates,
    ];

    /// The per-joint error and effort metrics that tables and convergence checks compare:
    /// [`ALL`](Self::ALL) but the final values.
    pub const COMPARED: [MetricId; 11] = {
        let mut compared = [MetricId::Rmse; 11];
        let mut i = 0;
        while i < compared.len() {
            compared[i] = Self::ALL[i];
            i += 1;
        }
        compared
    };

    /// Its key (`rmse`, `max_abs_error_after_2s`, …).
    pub fn name(self) -> &'static str {
        match self {
            MetricId::Rmse => "rmse",
            MetricId::RmseAfter2s => "rmse_after_2s",
            MetricId::MaxAbsErrorAfter2s => "max_abs_error_after_2s",
            MetricId::RmseAfterFault => "rmse_after_fault",
            MetricId::MaxAbsErrorAfterFault => "max_abs_error_after_fault",
            MetricId::FaultResponse => "fault_response",
            MetricId::Iae => "iae",
            MetricId::Itae => "itae",
            MetricId::PeakTorque => "peak_torque",
            MetricId::ControlTv => "control_tv",
            MetricId::Chattering => "chattering",
            MetricId::FinalAbsError => "final_abs_error",
            MetricId::FinalEstimates => "final_estimates",
        }
    }

    /// The metric called `name`, if there is one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Its SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            MetricId::Iae => "rad·s",
            MetricId::Itae => "rad·s²",
            MetricId::PeakTorque | MetricId::ControlTv | MetricId::Chattering => "N·m",
            MetricId::FinalEstimates => "(the estimate's)",
            MetricId::FaultResponse => "1",
            _ => "rad",
        }
    }

    /// What it is, in a few words (a table header).
    pub fn doc(self) -> &'static str {
        match self {
            MetricId::Rmse => "RMSE",
            MetricId::RmseAfter2s => "RMSE t≥2 s",
            MetricId::MaxAbsErrorAfter2s => "max|e| t≥2 s",
            MetricId::RmseAfterFault => "RMSE after fault",
            MetricId::MaxAbsErrorAfterFault => "max|e| after fault",
            MetricId::FaultResponse => "fault response (faulted joint's max|e| 5 s after / 5 s before its onset)",
            MetricId::Iae => "IAE",
            MetricId::Itae => "ITAE",
            MetricId::PeakTorque => "peak |τ|",
            MetricId::ControlTv => "TV(τ)",
            MetricId::Chattering => "chattering (τ above 150 Hz, RMS t≥2 s)",
            MetricId::FinalAbsError => "|e| at the end",
            MetricId::FinalEstimates => "final estimates",
        }
    }
}

impl core::fmt::Display for MetricId {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// How a per-joint metric becomes one number for a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reduction {
    /// The mean over the joints.
    Mean,
    /// The worst joint (the largest value).
    Max,
    /// The worst joint, per second of the run (a total variation as a rate).
    MaxPerSecond,
}

/// One number of a run: a metric reduced over its joints (`rmse.mean`,
/// `control_tv.max_per_s`…).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Scalar {
    /// The metric.
    pub metric: MetricId,
    /// How its joints are reduced.
    pub reduction: Reduction,
}

impl Scalar {
    /// `metric` reduced by `reduction`.
    pub const fn new(metric: MetricId, reduction: Reduction) -> Self {
        Self { metric, reduction }
    }

    /// Its name: the metric's and the reduction's, `rmse.mean`.
    pub fn name(&self) -> String {
        let r = match self.reduction {
            Reduction::Mean => "mean",
            Reduction::Max => "max",
            Reduction::MaxPerSecond => "max_per_s",
        };
        format!("{}.{r}", self.metric.name())
    }

    /// What it is, with its unit.
    pub fn description(&self) -> String {
        let (how, unit) = match self.reduction {
            Reduction::Mean => ("mean over joints", self.metric.unit().to_owned()),
            Reduction::Max => ("worst joint", self.metric.unit().to_owned()),
            Reduction::MaxPerSecond => ("worst joint, per second", format!("{}/s", self.metric.unit())),
        };
        format!("{}, {how} ({unit})", self.metric.doc())
    }

    /// Its value for a run, `None` for a windowed metric the run did not reach.
    pub fn of(&self, m: &Metrics) -> Option<f64> {
        let v = m.get(self.metric)?;
        let max = v.iter().copied().reduce(f64::max);
        match self.reduction {
            Reduction::Mean => (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64),
            Reduction::Max => max,
            Reduction::MaxPerSecond => max.map(|x| x / m.t_end.max(f64::MIN_POSITIVE)),
        }
    }
}

impl Metrics {
    /// The values of `metric` (one per joint; the estimates for
    /// [`MetricId::FinalEstimates`]), `None` for a windowed metric the run did not reach.
    pub fn get(&self, metric: MetricId) -> Option<&[f64]> {
        Some(match metric {
            MetricId::Rmse => &self.rmse,
            MetricId::RmseAfter2s => self.rmse_after_2s.as_deref()?,
            MetricId::MaxAbsErrorAfter2s => self.max_abs_error_after_2s.as_deref()?,
            MetricId::RmseAfterFault => self.rmse_after_fault.as_deref()?,
            MetricId::MaxAbsErrorAfterFault => self.max_abs_error_after_fault.as_deref()?,
            MetricId::FaultResponse => self.fault_response.as_deref()?,
            MetricId::Iae => &self.iae,
            MetricId::Itae => &self.itae,
            MetricId::PeakTorque => &self.peak_torque,
            MetricId::ControlTv => &self.control_tv,
            MetricId::Chattering => self.chattering.as_deref()?,
            MetricId::FinalAbsError => &self.final_abs_error,
            MetricId::FinalEstimates => &self.final_estimates,
        })
    }

    /// The [compared](MetricId::COMPARED) metrics the run has, with their values.
    pub fn compared(&self) -> Vec<(MetricId, &[f64])> {
        MetricId::COMPARED.into_iter().filter_map(|m| self.get(m).map(|v| (m, v))).collect()
    }
}

/// What explains a run's first instants: the numbers behind a divergence.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// The sliding variable at the first sample, for controllers that have one.
    pub initial_surface: Option<Vec<f64>>,
    /// The adaptive estimates after the first sample (their first jump).
    pub estimates_after_first_sample: Option<Vec<f64>>,
    /// The largest joint acceleration over the first [`EARLY_WINDOW`] (rad/s²), from the
    /// sampled velocities as `|q̇_{k+1} − q̇_k| / Ts`.
    pub peak_acceleration_early: Option<f64>,
    /// Control samples taken.
    pub samples: u64,
}

/// The error of a fault's joint in the windows before and after its onset.
#[derive(Debug, Clone, Copy)]
struct FaultWindow {
    joint: usize,
    onset: f64,
    before: f64,
    after: f64,
    reached: bool,
}

/// Accumulates [`Metrics`] and [`Diagnostics`] from the samples of a run.
#[derive(Debug, Clone)]
pub struct MetricsAccumulator<const N: usize> {
    ts: f64,
    sum_sq: Vector<N>,
    iae: Vector<N>,
    itae: Vector<N>,
    peak_torque: Vector<N>,
    control_tv: Vector<N>,
    /// The chattering measure's high-pass (`None`: the period is too long for its cutoff),
    /// its state per joint and the sum of its squared output over `t ≥ 2 s`.
    chatter: Option<ChatteringFilter>,
    chatter_state: [FilterState; N],
    chatter_sq: Vector<N>,
    settled_sq: Vector<N>,
    settled_max: Vector<N>,
    settled_count: u64,
    fault_onset: Option<f64>,
    /// Per fault, its joint's windows around its onset ([`Metrics::fault_response`]).
    fault_windows: Vec<FaultWindow>,
    fault_sq: Vector<N>,
    fault_max: Vector<N>,
    fault_count: u64,
    /// Per joint, the time of the last sample outside the settling band.
    last_outside: [Option<f64>; N],
    last_inside: [bool; N],
    /// Per joint, after the fault onset, the last sample outside the recovery band.
    recovery_outside: [Option<f64>; N],
    recovery_inside: [bool; N],
    count: u64,
    last_tau: Option<Vector<N>>,
    last_error: Vector<N>,
    last_qd: Vector<N>,
    last_t: f64,
    final_estimates: Vec<f64>,
    initial_surface: Option<Vec<f64>>,
    estimates_after_first_sample: Option<Vec<f64>>,
    peak_acceleration: Option<f64>,
}

impl<const N: usize> MetricsAccumulator<N> {
    /// An empty accumulator for a run with control period `ts` (s) whose first fault (if
    /// any) starts at `fault_onset` (s).
    pub fn new(ts: f64, fault_onset: Option<f64>) -> Self {
        Self {
            ts,
            fault_onset,
            fault_windows: Vec::new(),
            fault_sq: Vector::zeros(),
            fault_max: Vector::zeros(),
            fault_count: 0,
            last_outside: [None; N],
            last_inside: [false; N],
            recovery_outside: [None; N],
            recovery_inside: [false; N],
            sum_sq: Vector::zeros(),
            iae: Vector::zeros(),
            itae: Vector::zeros(),
            peak_torque: Vector::zeros(),
            control_tv: Vector::zeros(),
            chatter: ChatteringFilter::new(CHATTERING_CUTOFF, ts),
            chatter_state: [FilterState::default(); N],
            chatter_sq: Vector::zeros(),
            settled_sq: Vector::zeros(),
            settled_max: Vector::zeros(),
            settled_count: 0,
            count: 0,
            last_tau: None,
            last_error: Vector::zeros(),
            last_qd: Vector::zeros(),
            last_t: 0.0,
            final_estimates: Vec::new(),
            initial_surface: None,
            estimates_after_first_sample: None,
            peak_acceleration: None,
        }
    }

    /// The same accumulator measuring the response to each fault `(joint, onset)` (s) of the
    /// run, in the scenario's order ([`Metrics::fault_response`]); a joint `≥ N` is ignored.
    pub fn with_fault_windows(mut self, faults: impl IntoIterator<Item = (usize, f64)>) -> Self {
        self.fault_windows = faults
            .into_iter()
            .filter(|&(joint, _)| joint < N)
            .map(|(joint, onset)| FaultWindow { joint, onset, before: 0.0, after: 0.0, reached: false })
            .collect();
        self
    }

    /// The metrics and diagnostics of the run that ended with `outcome`.
    pub fn finish(&self, outcome: &Outcome) -> (Metrics, Diagnostics) {
        let to_vec = |v: &Vector<N>| v.iter().copied().collect::<Vec<f64>>();
        let count = self.count.max(1) as f64;
        let settled = (self.settled_count > 0).then(|| {
            let c = self.settled_count as f64;
            (self.settled_sq.iter().map(|v| (v / c).sqrt()).collect(), to_vec(&self.settled_max))
        });
        let (rmse_after_2s, max_abs_error_after_2s) = match settled {
            Some((r, m)) => (Some(r), Some(m)),
            None => (None, None),
        };
        let faulted = self.fault_count > 0;
        let c = self.fault_count.max(1) as f64;
        let metrics = Metrics {
            rmse: self.sum_sq.iter().map(|v| (v / count).sqrt()).collect(),
            rmse_after_2s,
            max_abs_error_after_2s,
            rmse_after_fault: faulted.then(|| self.fault_sq.iter().map(|v| (v / c).sqrt()).collect()),
            max_abs_error_after_fault: faulted.then(|| to_vec(&self.fault_max)),
            fault_response: (!self.fault_windows.is_empty() && self.fault_windows.iter().all(|w| w.reached))
                .then(|| self.fault_windows.iter().map(|w| w.after / w.before.max(FAULT_RESPONSE_FLOOR)).collect()),
            settling_time: (0..N)
                .map(|j| match (self.count, self.last_inside[j]) {
                    (0, _) | (_, false) => None,
                    (_, true) => Some(self.last_outside[j].map_or(0.0, |t| t + self.ts)),
                })
                .collect(),
            recovery_time: match (faulted, self.fault_onset) {
                (true, Some(t0)) => Some(
                    (0..N)
                        .map(|j| {
                            self.recovery_inside[j]
                                .then(|| self.recovery_outside[j].map_or(0.0, |t| (t + self.ts - t0).max(0.0)))
                        })
                        .collect(),
                ),
                _ => None,
            },
            final_abs_error: self.last_error.iter().map(|e| e.abs()).collect(),
            iae: to_vec(&self.iae),
            itae: to_vec(&self.itae),
            peak_torque: to_vec(&self.peak_torque),
            control_tv: to_vec(&self.control_tv),
            chattering: (self.settled_count > 0 && self.chatter.is_some())
                .then(|| self.chatter_sq.iter().map(|v| (v / self.settled_count as f64).sqrt()).collect()),
            final_estimates: self.final_estimates.clone(),
            diverged: outcome.divergence.is_some(),
            diverged_at: outcome.divergence.as_ref().map(|d| d.t),
            t_end: if self.count > 0 { self.last_t } else { 0.0 },
        };
        let diagnostics = Diagnostics {
            initial_surface: self.initial_surface.clone(),
            estimates_after_first_sample: self.estimates_after_first_sample.clone(),
            peak_acceleration_early: self.peak_acceleration,
            samples: outcome.samples,
        };
        (metrics, diagnostics)
    }
}

impl<const N: usize> Observer<N> for MetricsAccumulator<N> {
    fn sample(&mut self, s: &Sample<'_, N>) {
        let ts = self.ts;
        let e = s.error();
        self.last_error = e;
        let settled = s.t >= SETTLED_FROM - 1e-9 * ts;
        self.settled_count += u64::from(settled);
        let faulted = self.fault_onset.is_some_and(|t0| s.t >= t0 - 1e-9 * ts);
        self.fault_count += u64::from(faulted);
        for w in &mut self.fault_windows {
            let a = e[w.joint].abs();
            let from_onset = s.t - (w.onset - 1e-9 * ts);
            if from_onset < 0.0 {
                if from_onset >= -FAULT_WINDOW {
                    w.before = w.before.max(a);
                }
            } else if from_onset <= FAULT_WINDOW {
                w.after = w.after.max(a);
                w.reached = true;
            }
        }
        for j in 0..N {
            let a = e[j].abs();
            self.sum_sq[j] += a * a;
            self.iae[j] += a * ts;
            self.itae[j] += s.t * a * ts;
            self.peak_torque[j] = self.peak_torque[j].max(s.tau[j].abs());
            if let Some(last) = &self.last_tau {
                self.control_tv[j] += (s.tau[j] - last[j]).abs();
            }
            let high = self.chatter.as_ref().map_or(0.0, |f| f.step(&mut self.chatter_state[j], s.tau[j]));
            if settled {
                self.chatter_sq[j] += high * high;
                self.settled_sq[j] += a * a;
                self.settled_max[j] = self.settled_max[j].max(a);
            }
            if faulted {
                self.fault_sq[j] += a * a;
                self.fault_max[j] = self.fault_max[j].max(a);
                self.recovery_inside[j] = a <= RECOVERY_BAND;
                if !self.recovery_inside[j] {
                    self.recovery_outside[j] = Some(s.t);
                }
            }
            self.last_inside[j] = a <= SETTLING_BAND;
            if !self.last_inside[j] {
                self.last_outside[j] = Some(s.t);
            }
        }
        if self.count == 0 {
            self.initial_surface = s.surface.map(|v| v.iter().copied().collect());
            self.estimates_after_first_sample = (!s.estimates.is_empty()).then(|| s.estimates.to_vec());
        } else if s.t <= EARLY_WINDOW {
            for j in 0..N {
                let a = (s.state.qd[j] - self.last_qd[j]).abs() / (s.t - self.last_t);
                self.peak_acceleration = Some(self.peak_acceleration.map_or(a, |p| p.max(a)));
            }
        }
        self.final_estimates.clear();
        self.final_estimates.extend_from_slice(s.estimates);
        self.last_tau = Some(*s.tau);
        self.last_qd = s.state.qd;
        self.last_t = s.t;
        self.count += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::State;
    use core::f64::consts::PI;

    /// The metrics of a run of `seconds` at 1 kHz whose torque on its one joint is `tau(k)`
    /// (the state and the reference on each other: no error).
    fn metrics_of(seconds: f64, tau: impl Fn(usize) -> f64) -> Metrics {
        let ts = 1e-3;
        let mut acc = MetricsAccumulator::<1>::new(ts, None);
        let state = State { q: Vector::<1>::zeros(), qd: Vector::<1>::zeros() };
        let q_ref = Vector::<1>::zeros();
        let n = (seconds / ts).round() as usize;
        for k in 0..=n {
            let tau = Vector::<1>::new(tau(k));
            let sample = Sample {
                k: k as u64,
                t: k as f64 * ts,
                state: &state,
                q_ref: &q_ref,
                tau: &tau,
                surface: None,
                estimates: &[],
            };
            acc.sample(&sample);
        }
        acc.finish(&Outcome { samples: n as u64 + 1, t_end: n as f64 * ts, divergence: None }).0
    }

    /// The fault response of a two-joint run at 1 kHz whose error is `e(t)` (per joint), with
    /// faults `(joint, onset)`, over `seconds`.
    fn response_of(seconds: f64, faults: &[(usize, f64)], e: impl Fn(f64) -> [f64; 2]) -> Option<Vec<f64>> {
        let ts = 1e-3;
        let mut acc = MetricsAccumulator::<2>::new(ts, faults.first().map(|f| f.1)).with_fault_windows(faults.to_vec());
        let q_ref = Vector::<2>::zeros();
        let n = (seconds / ts).round() as usize;
        for k in 0..=n {
            let t = k as f64 * ts;
            let state = State { q: Vector::<2>::from(e(t)), qd: Vector::<2>::zeros() };
            let tau = Vector::<2>::zeros();
            acc.sample(&Sample {
                k: k as u64,
                t,
                state: &state,
                q_ref: &q_ref,
                tau: &tau,
                surface: None,
                estimates: &[],
            });
        }
        acc.finish(&Outcome { samples: n as u64 + 1, t_end: n as f64 * ts, divergence: None }).0.fault_response
    }

    #[test]
    fn the_fault_response_compares_the_faulted_joint_after_and_before_its_onset() {
        // Joint 0: 1 mrad before 10 s, 4 mrad in [10, 12), 1 mrad after, and a 1 rad spike at 16 s
        // (outside the 5 s window). Joint 1: 2 mrad until 20 s, then 3 mrad; a 0.5 rad spike at 3 s
        // (before the window [15, 20)).
        let e = |t: f64| {
            let e0 = if (15.999..16.0005).contains(&t) {
                1.0
            } else if (10.0..12.0).contains(&t) {
                4e-3
            } else {
                1e-3
            };
            let e1 = if (2.9995..3.0005).contains(&t) {
                0.5
            } else if t >= 20.0 {
                3e-3
            } else {
                2e-3
            };
            [e0, e1]
        };
        let r = response_of(30.0, &[(0, 10.0), (1, 20.0)], e).unwrap();
        assert_eq!(r.len(), 2, "one entry per fault");
        assert!((r[0] - 4.0).abs() < 1e-12, "{r:?}");
        assert!((r[1] - 1.5).abs() < 1e-12, "{r:?}");
        // A run on the reference until the fault: relative to the floor.
        let r = response_of(12.0, &[(1, 10.0)], |t| [0.0, if t >= 10.0 { 1e-6 } else { 0.0 }]).unwrap();
        assert!((r[0] - 1e-6 / FAULT_RESPONSE_FLOOR).abs() < 1e-6, "{r:?}");
        // A run that ends before an onset has no response; without faults, none either.
        assert!(response_of(8.0, &[(0, 10.0)], |_| [1e-3, 1e-3]).is_none());
        assert!(response_of(8.0, &[], |_| [1e-3, 1e-3]).is_none());
    }

    #[test]
    fn a_smooth_torque_at_the_disturbance_frequency_does_not_chatter_and_a_switching_one_does() {
        // Cancelling the two-link benchmark's disturbance: 0.5 sin(200 t), TV/T = 200/π ≈ 63.7 N·m/s.
        let smooth = metrics_of(4.0, |k| 0.5 * (200.0 * k as f64 * 1e-3).sin());
        // A tenth of its amplitude, switching sign every sample: TV/T = 100 N·m/s.
        let switching = metrics_of(4.0, |k| if k % 2 == 0 { 0.05 } else { -0.05 });
        let tv_rate = |m: &Metrics| m.control_tv[0] / m.t_end;
        assert!((tv_rate(&smooth) - 200.0 / PI).abs() < 1.0, "{}", tv_rate(&smooth));
        assert!((tv_rate(&switching) - 100.0).abs() < 0.1, "{}", tv_rate(&switching));
        // TV cannot tell them apart (within a factor 2); the chattering measure can.
        let (c_smooth, c_switching) = (smooth.chattering.unwrap()[0], switching.chattering.unwrap()[0]);
        let expected_smooth = 0.5 / 2f64.sqrt() * ChatteringFilter::gain(CHATTERING_CUTOFF, 1e-3, 200.0 / (2.0 * PI));
        assert!((c_smooth - expected_smooth).abs() < 0.05 * expected_smooth, "{c_smooth} vs {expected_smooth}");
        assert!(c_smooth < 1e-3, "{c_smooth}");
        assert!((c_switching - 0.05).abs() < 1e-3, "{c_switching}");
        assert!(c_switching > 50.0 * c_smooth);
    }

    #[test]
    fn chattering_needs_the_settled_window_and_a_fast_enough_sampling() {
        assert_eq!(metrics_of(1.5, |k| k as f64).chattering, None);
        let mut slow = MetricsAccumulator::<1>::new(5e-3, None);
        let (state, q_ref, tau) =
            (State { q: Vector::<1>::zeros(), qd: Vector::<1>::zeros() }, Vector::<1>::zeros(), Vector::<1>::new(1.0));
        for k in 0..1000u64 {
            slow.sample(&Sample {
                k,
                t: k as f64 * 5e-3,
                state: &state,
                q_ref: &q_ref,
                tau: &tau,
                surface: None,
                estimates: &[],
            });
        }
        assert_eq!(slow.finish(&Outcome { samples: 1000, t_end: 999.0 * 5e-3, divergence: None }).0.chattering, None);
    }
}
