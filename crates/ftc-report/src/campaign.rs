//! A campaign's summary: per grid cell and controller, the failure rate and the distribution
//! of each scalar metric (mean, standard deviation, quantiles), as CSV and Markdown, and the
//! empirical distribution functions as figures.

use crate::table::row;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use ftc_engine::metrics::{MetricId, Reduction, Scalar};
use ftc_scenario::campaign::Campaign;
use ftc_scenario::result::RunResult;

use crate::error::{Result, io_error};
use crate::plot::{Figure, Panel, Series};

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// The summary's numbers of a run.
pub const STATISTICS: [Scalar; 5] = [
    Scalar::new(MetricId::Rmse, Reduction::Mean),
    Scalar::new(MetricId::MaxAbsErrorAfter2s, Reduction::Max),
    Scalar::new(MetricId::MaxAbsErrorAfterFault, Reduction::Max),
    Scalar::new(MetricId::PeakTorque, Reduction::Max),
    Scalar::new(MetricId::ControlTv, Reduction::MaxPerSecond),
];

/// The distribution of one metric over a group's bounded runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Stats {
    /// Values (bounded runs with the metric).
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (0 for one value).
    pub std: f64,
    /// Minimum, 5 %, 25 %, 50 %, 75 %, 95 % quantiles and maximum (linear interpolation
    /// between order statistics, Hyndman & Fan type 7).
    pub quantiles: [f64; 7],
}

/// The quantile levels of [`Stats::quantiles`].
pub const LEVELS: [f64; 7] = [0.0, 0.05, 0.25, 0.5, 0.75, 0.95, 1.0];

impl Stats {
    /// The statistics of `values`, `None` if empty.
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let m = mean(&v);
        let std = if n > 1 { (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt() } else { 0.0 };
        let q = |p: f64| {
            let h = p * (n - 1) as f64;
            let (lo, frac) = (h.floor() as usize, h - h.floor());
            let hi = (lo + 1).min(n - 1);
            v[lo] + frac * (v[hi] - v[lo])
        };
        Some(Self { n, mean: m, std, quantiles: LEVELS.map(q) })
    }
}

/// The runs of one grid cell and controller.
#[derive(Debug, Clone)]
pub struct Group {
    /// The cell's index (`None` for a controller's runs over every cell).
    pub cell: Option<u64>,
    /// The cell's name (`key = value, …`, or `all cells`).
    pub label: String,
    /// The controller: the label of the campaign's `controller` axis, or the law.
    pub controller: String,
    /// Runs in the group.
    pub runs: usize,
    /// Runs that diverged.
    pub failures: usize,
    /// Each metric's values over the bounded runs, in index order.
    pub values: Vec<Vec<f64>>,
}

impl Group {
    /// Diverged runs / runs.
    pub fn failure_rate(&self) -> f64 {
        self.failures as f64 / self.runs.max(1) as f64
    }
}

/// The controller of run `r` as tables name it: the label of its `controller` grid axis if
/// the campaign varies the whole controller table, else its law.
fn controller_name(campaign: &Campaign, r: &RunResult) -> String {
    let axis = campaign.spec.vary.iter().position(|a| a.key.as_deref() == Some("controller"));
    if let (Some(a), Some(p)) = (axis, &r.point)
        && let Ok(d) = campaign.cell_digits(p.cell)
        && let Ok(label) = campaign.axis_label(a, d[a])
    {
        return label;
    }
    r.scenario.controller.law().to_owned()
}

/// The groups of a campaign's results: one per grid cell, and, when a controller spans more
/// than one cell, one per controller over all its cells ("all cells").
pub fn groups(campaign: &Campaign, results: &[RunResult]) -> Vec<Group> {
    let mut by_key: BTreeMap<(Option<u64>, String), Group> = BTreeMap::new();
    for r in results {
        let cell = r.point.as_ref().map_or(0, |p| p.cell);
        let controller = controller_name(campaign, r);
        for key in [Some(cell), None] {
            let g = by_key.entry((key, controller.clone())).or_insert_with(|| Group {
                cell: key,
                label: match key {
                    Some(c) => campaign.cell_label(c).unwrap_or_else(|_| format!("cell {c}")),
                    None => "all cells".to_owned(),
                },
                controller: controller.clone(),
                runs: 0,
                failures: 0,
                values: vec![Vec::new(); STATISTICS.len()],
            });
            g.runs += 1;
            if r.metrics.diverged {
                g.failures += 1;
            } else {
                for (slot, m) in g.values.iter_mut().zip(STATISTICS.iter()) {
                    if let Some(v) = m.of(&r.metrics).filter(|v| v.is_finite()) {
                        slot.push(v);
                    }
                }
            }
        }
    }
    // An "all cells" row only for a controller of more than one cell.
    let cells_of = |name: &str, by_key: &BTreeMap<(Option<u64>, String), Group>| {
        by_key.keys().filter(|(c, n)| c.is_some() && n == name).count()
    };
    let keep: Vec<bool> = by_key.iter().map(|((c, n), _)| c.is_some() || cells_of(n, &by_key) > 1).collect();
    let mut out: Vec<Group> = by_key.into_values().zip(keep).filter_map(|(g, k)| k.then_some(g)).collect();
    // Cells in order, each controller's "all cells" row after them.
    out.sort_by_key(|g| (g.cell.is_none(), g.cell, g.controller.clone()));
    out
}

/// The summary as CSV: one row per group and metric.
pub fn csv(groups: &[Group]) -> String {
    let mut s = String::from(
        "cell,label,controller,metric,runs,failures,failure_rate,n,mean,std,min,q05,q25,median,q75,q95,max\n",
    );
    let quote = |t: &str| format!("\"{}\"", t.replace('"', "\"\""));
    for g in groups {
        for (m, values) in STATISTICS.iter().zip(&g.values) {
            let cell = g.cell.map_or("all".to_owned(), |c| c.to_string());
            let _ = write!(
                s,
                "{cell},{},{},{},{},{},{}",
                quote(&g.label),
                quote(&g.controller),
                m.name(),
                g.runs,
                g.failures,
                g.failure_rate()
            );
            match Stats::of(values) {
                Some(st) => {
                    let _ = write!(s, ",{},{},{}", st.n, st.mean, st.std);
                    for q in st.quantiles {
                        let _ = write!(s, ",{q}");
                    }
                }
                None => s.push_str(",0,,,,,,,,,"),
            }
            s.push('\n');
        }
    }
    s
}

fn sci(x: f64) -> String {
    format!("{x:.3e}")
}

/// Grid cells above which the Markdown summary shows only the per-controller rows.
pub const MAX_MARKDOWN_CELLS: usize = 60;

/// The summary as Markdown: runs and failures, then one table per metric.
pub fn markdown(campaign: &Campaign, groups: &[Group]) -> String {
    // A large grid: its per-cell rows only in summary.csv, the controllers' rows here.
    let cell_rows = groups.iter().filter(|g| g.cell.is_some()).count();
    let summarised: Vec<Group>;
    let groups = if cell_rows > MAX_MARKDOWN_CELLS && groups.iter().any(|g| g.cell.is_none()) {
        summarised = groups.iter().filter(|g| g.cell.is_none()).cloned().collect();
        &summarised[..]
    } else {
        groups
    };
    let mut s = String::new();
    let name = campaign.spec.name.as_deref().unwrap_or("campaign");
    let runs = campaign.runs();
    let _ = writeln!(
        s,
        "## {name}\n\nCampaign `{}`: {} grid cell(s) × {} case(s) = {runs} runs{}.\n",
        campaign.id(),
        campaign.cells(),
        campaign.cases(),
        campaign.spec.monte_carlo.as_ref().map_or(String::new(), |m| format!(", seed {}", m.seed)),
    );
    if cell_rows > MAX_MARKDOWN_CELLS {
        let _ = writeln!(
            s,
            "{cell_rows} cells: the tables show each controller over all its cells; summary.csv has every cell.\n"
        );
    }
    s.push_str("| cell | controller | runs | diverged | failure rate |\n|---|---|---|---|---|\n");
    for g in groups {
        row(&mut s, &[&g.label, &g.controller, &g.runs, &g.failures, &format!("{:.1} %", 100.0 * g.failure_rate())]);
    }
    for (i, m) in STATISTICS.iter().enumerate() {
        if groups.iter().all(|g| g.values[i].is_empty()) {
            continue;
        }
        let _ = writeln!(
            s,
            "\n**{}** — {} (bounded runs)\n\n| cell | controller | n | mean | std | 5 % | median | 95 % | max |\n|---|---|---|---|---|---|---|---|---|",
            m.name(),
            m.description()
        );
        for g in groups {
            if let Some(st) = Stats::of(&g.values[i]) {
                let q = st.quantiles;
                row(
                    &mut s,
                    &[
                        &g.label,
                        &g.controller,
                        &st.n,
                        &sci(st.mean),
                        &sci(st.std),
                        &sci(q[1]),
                        &sci(q[3]),
                        &sci(q[5]),
                        &sci(q[6]),
                    ],
                );
            }
        }
    }
    s
}

/// Whether run `r` recovered from its faults: bounded, and every joint within
/// [`RECOVERY_BAND`](ftc_engine::metrics::RECOVERY_BAND) from some time after the first onset to
/// the end; with the time that took (s, the worst joint). `None` for a run without faults.
pub fn recovery(r: &RunResult) -> Option<(bool, Option<f64>)> {
    let m = &r.metrics;
    if r.scenario.faults.is_empty() {
        return None;
    }
    if m.diverged {
        return Some((false, None));
    }
    // A run that ended before the onset has no recovery time: not recovered.
    let Some(times) = m.recovery_time.as_ref() else {
        return Some((false, None));
    };
    let worst = times.iter().try_fold(0.0f64, |w, t| t.map(|t| w.max(t)));
    Some((worst.is_some(), worst))
}

/// The survival table of a campaign with faults and at least two grid axes: a row per value
/// of the second axis (a fault kind, say), a column per value of the first (a controller),
/// each cell over every other axis and case: runs bounded through the run, runs recovered
/// (see [`recovery`]) and the median time to recover. `None` without faults or with fewer
/// than two axes.
pub fn survival(campaign: &Campaign, results: &[RunResult]) -> Option<String> {
    let axes = &campaign.spec.vary;
    if axes.len() < 2 || results.iter().all(|r| recovery(r).is_none()) {
        return None;
    }
    let label = |a: usize, d: u64| campaign.axis_label(a, d).unwrap_or_else(|_| format!("value {d}"));
    /// Runs, bounded runs, recovered runs, recovery times.
    type Tally = (usize, usize, usize, Vec<f64>);
    let mut cells: BTreeMap<(u64, u64), Tally> = BTreeMap::new();
    for r in results {
        let Some(p) = &r.point else { continue };
        let Ok(d) = campaign.cell_digits(p.cell) else { continue };
        let c = cells.entry((d[1], d[0])).or_default();
        c.0 += 1;
        c.1 += usize::from(!r.metrics.diverged);
        if let Some((true, t)) = recovery(r) {
            c.2 += 1;
            c.3.extend(t);
        }
    }
    let mut s = format!("| {} (rows), {} (columns) |", axes[1].name(), axes[0].name());
    for c in 0..axes[0].len() {
        let _ = write!(s, " {} |", label(0, c));
    }
    s.push_str("\n|---|");
    s.push_str(&"---|".repeat(axes[0].len() as usize));
    s.push('\n');
    for row in 0..axes[1].len() {
        let _ = write!(s, "| {} |", label(1, row));
        for col in 0..axes[0].len() {
            match cells.get(&(row, col)) {
                Some((n, bounded, recovered, times)) => {
                    let median = Stats::of(times).map_or("—".to_owned(), |st| format!("{:.2} s", st.quantiles[3]));
                    let _ = write!(s, " {bounded}/{n} · {recovered}/{n} · {median} |");
                }
                None => s.push_str(" — |"),
            }
        }
        s.push('\n');
    }
    Some(s)
}

/// The adaptive estimates at the end of the runs (mean over each group's bounded runs), for
/// campaigns of adaptive controllers; `None` if no run has estimates.
pub fn estimates(groups: &[Group], results: &[RunResult]) -> Option<String> {
    let names = results.iter().find(|r| !r.estimate_names.is_empty())?.estimate_names.clone();
    let mut s = format!(
        "\n**Adaptive estimates at the end of the run** (mean over bounded runs)\n\n| cell | controller | {} |\n|---|---|{}\n",
        names.join(" | "),
        "---|".repeat(names.len())
    );
    let cells = groups.iter().filter(|g| g.cell.is_some()).count();
    if cells > MAX_MARKDOWN_CELLS {
        return None;
    }
    for g in groups.iter().filter(|g| g.cell.is_some()) {
        let finals: Vec<&Vec<f64>> = results
            .iter()
            .filter(|r| {
                !r.metrics.diverged
                    && r.point.as_ref().map(|p| p.cell) == g.cell
                    && r.metrics.final_estimates.len() == names.len()
            })
            .map(|r| &r.metrics.final_estimates)
            .collect();
        if finals.is_empty() {
            continue;
        }
        let _ = write!(s, "| {} | {} |", g.label, g.controller);
        for k in 0..names.len() {
            let v: Vec<f64> = finals.iter().map(|f| f[k]).collect();
            let _ = write!(s, " {} |", sci(mean(&v)));
        }
        s.push('\n');
    }
    Some(s)
}

/// The empirical distribution function of each metric, one line per group (the groups of
/// single cells; log x when every value is positive).
pub fn figures(campaign: &Campaign, groups: &[Group]) -> Vec<(String, Figure)> {
    let name = campaign.spec.name.as_deref().unwrap_or("campaign");
    STATISTICS
        .iter()
        .enumerate()
        .filter(|(i, _)| groups.iter().any(|g| g.cell.is_some() && !g.values[*i].is_empty()))
        .map(|(i, m)| {
            let mut log = true;
            let series = groups
                .iter()
                .filter(|g| g.cell.is_some() && !g.values[i].is_empty())
                .map(|g| {
                    let mut v = g.values[i].clone();
                    v.sort_by(f64::total_cmp);
                    log &= v[0] > 0.0;
                    let n = v.len() as f64;
                    let y = (1..=v.len()).map(|k| k as f64 / n).collect();
                    let mut s = Series::line(format!("{} · {}", g.label, g.controller), v, y);
                    s.markers = g.values[i].len() <= 30;
                    s
                })
                .collect();
            (
                m.name(),
                Figure {
                    title: format!("{name}: distribution of {}", m.description()),
                    x_label: m.description(),
                    log_x: log,
                    panels: vec![Panel { y_label: "fraction of bounded runs ≤ x".into(), series, log_y: false }],
                },
            )
        })
        .collect()
}

/// Writes `summary.csv`, `summary.md` and `figures/<metric>.svg` into `dir`.
///
/// # Errors
/// I/O or plotting failures.
pub fn write(dir: &Path, campaign: &Campaign, results: &[RunResult]) -> Result<()> {
    let groups = groups(campaign, results);
    let p = dir.join("summary.csv");
    std::fs::write(&p, csv(&groups)).map_err(io_error(&p))?;
    let p = dir.join("summary.md");
    let mut md = markdown(campaign, &groups);
    if let Some(table) = survival(campaign, results) {
        let _ = write!(
            md,
            "\n**Survival** (cells: bounded / runs · recovered to |e| ≤ {} mrad on every joint / runs · median time to recover after the onset)\n\n{table}",
            ftc_engine::metrics::RECOVERY_BAND * 1e3
        );
    }
    if let Some(table) = estimates(&groups, results) {
        md.push_str(&table);
    }
    std::fs::write(&p, md).map_err(io_error(&p))?;
    let figs = dir.join("figures");
    std::fs::create_dir_all(&figs).map_err(io_error(&figs))?;
    for (name, f) in figures(campaign, &groups) {
        f.write_svg(&figs.join(format!("{name}.svg")))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_order_statistics() {
        let s = Stats::of(&[4.0, 1.0, 3.0, 2.0, 5.0]).unwrap();
        assert_eq!(s.n, 5);
        assert!((s.mean - 3.0).abs() < 1e-15);
        assert!((s.std - 2.5f64.sqrt()).abs() < 1e-15);
        let want = [1.0, 1.2, 2.0, 3.0, 4.0, 4.8, 5.0];
        for (q, w) in s.quantiles.iter().zip(want) {
            assert!((q - w).abs() < 1e-12, "{:?}", s.quantiles);
        }
        assert!(Stats::of(&[]).is_none());
        let one = Stats::of(&[2.5]).unwrap();
        assert!(one.std.abs() < 1e-300 && one.quantiles.iter().all(|&q| (q - 2.5).abs() < 1e-15));
    }
}
