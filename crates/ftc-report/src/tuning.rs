//! What `cargo xtask tune` (`ftc tune`) shows of its searches: per tuned run a convergence
//! figure (best cost against evaluations, one line per seed, the gains as given dashed) and
//! the tuning table — the cost as given and tuned, the spread of the seeds' best costs, how
//! much the last half of the budget still improved, and the parameters whose best value sits
//! on a bound of its box. The same table and figures are in the reproduction's report.

use std::fmt::Write as _;
use std::path::Path;

use ftc_studies::tuned::{Bound, TunedGains, file_stem};

use crate::error::{Result, io_error};
use crate::plot::{Figure, Panel, Series};
use crate::table::row;

/// What an optimum on a bound of its box means, said under every tuning table.
pub const BOUNDS_NOTE: &str = "An optimum on a lower bound of a gain that scales a term (the reaching-law gain `k`, the \
surface gains `k1`, `k2`) means the search drives that term as low as the box allows, towards switching it off; in \
log space such a bound can move towards 0 without end, so it is reported rather than widened. An optimum on an upper \
bound (the adaptation rates `gamma`, `k` on the two-link benchmark, NFTSMC-FTC's `k1`) is a gain as high as the box \
allows. The boxes were widened once from those of the first tuning (lower bounds 10–1000× lower, upper bounds 10× \
higher, where its optima sat on a bound) and not again: one more full tuning of the manifest takes about 45 minutes \
on two cores.";

/// The relative improvement of a seed's best cost over the last half of its evaluations:
/// `(best at half the budget − best at the end) / best at the end`.
pub fn late_improvement(trace: &[f64]) -> Option<f64> {
    let end = *trace.last()?;
    let mid = trace[(trace.len() - 1) / 2];
    (end > 0.0).then(|| (mid - end) / end)
}

/// The convergence figure of one tuning: the best cost after each batch against the
/// evaluations made, per seed, on a log axis; the cost of the gains as given dashed.
pub fn convergence_figure(g: &TunedGains) -> Figure {
    let n = g.search.particles as f64;
    let mut series: Vec<Series> = g
        .seeds
        .iter()
        .map(|s| {
            let x = (1..=s.trace.len()).map(|i| i as f64 * n).collect();
            let chosen = if g.chosen_seed == Some(s.seed) { " (chosen)" } else { "" };
            Series::line(format!("seed {}: {:.3e}{chosen}", s.seed, s.cost), x, s.trace.clone())
        })
        .collect();
    let last = g.seeds.iter().map(|s| s.trace.len()).max().unwrap_or(1) as f64 * n;
    let mut given = Series::line(format!("gains as given: {:.3e}", g.given_cost), vec![n, last], vec![g.given_cost; 2]);
    given.dashed = true;
    series.push(given);
    Figure {
        title: format!("Tuning of {}/{} ({}): best cost against evaluations", g.experiment, g.run, g.tuning),
        x_label: "cost evaluations of one seed's search".into(),
        log_x: false,
        panels: vec![Panel { y_label: "best cost (rad, penalties included)".into(), series, log_y: true }],
    }
}

/// The file of a tuning's convergence figure, relative to a directory.
pub fn figure_file(g: &TunedGains) -> String {
    format!("{}/{}.svg", g.experiment, file_stem(&g.run))
}

fn bounds_cell(g: &TunedGains) -> String {
    let hits = g.at_bounds();
    if hits.is_empty() {
        return "none".into();
    }
    hits.iter()
        .map(|(path, b)| {
            let side = match b {
                Bound::Lower => "lower",
                Bound::Upper => "upper",
            };
            format!("**{} at its {side} bound**", path.trim_start_matches("controller."))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The tuning table of `gains` (Markdown), each row linking its convergence figure under
/// `figures` (a path prefix, e.g. `figures/tuning/`).
pub fn table(gains: &[&TunedGains], figures: &str) -> String {
    let mut out = String::new();
    out.push_str(
        "| tuned run | law | objective | seeds × evaluations | cost as given | cost tuned (seed) | seeds' best costs: lowest – highest \
         (spread) | last half's improvement (worst seed) | on a bound of its box | convergence |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    for g in gains {
        let (lo, hi) = g.seed_spread().unwrap_or((f64::NAN, f64::NAN));
        let late = g.seeds.iter().filter_map(|s| late_improvement(&s.trace)).reduce(f64::max);
        row(
            &mut out,
            &[
                &format!("{}/{}", g.experiment, g.run),
                &g.law,
                &g.objective.describe(),
                &format!("{} × {}", g.seeds.len(), g.search.budget()),
                &format!("{:.3e}", g.given_cost),
                &match g.chosen_seed {
                    Some(s) => format!("{:.3e} ({s})", g.cost),
                    None => format!("{:.3e} (the gains as given)", g.cost),
                },
                &format!("{lo:.3e} – {hi:.3e} ({:.1} %)", 100.0 * (hi / lo - 1.0)),
                &late.map_or("—".into(), |x| format!("{:.2} %", 100.0 * x)),
                &bounds_cell(g),
                &format!("[figure]({figures}{})", figure_file(g)),
            ],
        );
    }
    out
}

/// Writes the convergence figure of each of `gains` under `dir` (`<experiment>/<run>.svg`,
/// [`figure_file`]).
///
/// # Errors
/// An I/O or plotting failure, naming the path.
pub fn write_figures<'a>(dir: &Path, gains: impl IntoIterator<Item = &'a TunedGains>) -> Result<()> {
    for g in gains {
        let path = dir.join(figure_file(g));
        if let Some(d) = path.parent() {
            std::fs::create_dir_all(d).map_err(io_error(d))?;
        }
        convergence_figure(g).write_svg(&path)?;
    }
    Ok(())
}

/// Writes every tuning's convergence figure under `dir` (`<experiment>/<run>.svg`) and the
/// tuning table `dir/TUNING.md`.
///
/// # Errors
/// An I/O or plotting failure, naming the path.
pub fn write(dir: &Path, gains: &[TunedGains]) -> Result<()> {
    write_figures(dir, gains)?;
    let mut text = String::new();
    let _ = writeln!(
        text,
        "# Tuning table\n\nWritten by `cargo xtask tune` with the tuned-gains files beside it. Per tuned run: \
         the cost of the gains as given (a point of every seed's initial swarm), the best cost over the seeds \
         (and the seed that found it), the spread of the seeds' best costs, the relative improvement of each \
         seed's best over the last half of its evaluations (the worst seed; small means the search has \
         stopped improving), and the parameters whose best value lies within 1 % of a bound of its box.\n"
    );
    let refs: Vec<&TunedGains> = gains.iter().collect();
    text.push_str(&table(&refs, ""));
    let _ = writeln!(text, "\n{BOUNDS_NOTE}");
    let path = dir.join("TUNING.md");
    std::fs::write(&path, text).map_err(io_error(&path))
}

#[cfg(test)]
mod tests {
    use super::late_improvement;

    #[test]
    fn late_improvement_reads_half_the_trace() {
        assert!(late_improvement(&[]).is_none());
        // Five batches: the middle is index 2 (2.0), the end 1.0: a 100 % improvement.
        let x = late_improvement(&[4.0, 3.0, 2.0, 1.5, 1.0]).unwrap();
        assert!((x - 1.0).abs() < 1e-12);
        assert!(late_improvement(&[1.0, 1.0, 1.0]).unwrap().abs() < 1e-15);
    }
}
