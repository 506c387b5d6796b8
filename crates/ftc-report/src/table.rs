//! Markdown pieces written many times: a table row from its cells, an experiment's heading.

use std::fmt::{Display, Write};

/// Appends the row `| a | b | … |` and a newline to `out`.
pub(crate) fn row(out: &mut String, cells: &[&dyn Display]) {
    for c in cells {
        let _ = write!(out, "| {c} ");
    }
    out.push_str("|\n");
}

/// Appends a table's header: the column names, written `"a | b | c"`, and the separator row.
pub(crate) fn header(out: &mut String, columns: &str) {
    let _ = writeln!(out, "| {columns} |\n|{}", "---|".repeat(columns.split(" | ").count()));
}

/// Appends an experiment's heading, `{prefix}`id`: title`, and the line saying what of the
/// paper it reproduces.
pub(crate) fn heading(out: &mut String, prefix: &str, experiment: &ftc_studies::experiment::Experiment) {
    let _ = writeln!(
        out,
        "{prefix}`{}`: {}\n\nReproduces: {}.\n",
        experiment.id(),
        experiment.spec.title,
        experiment.spec.paper
    );
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_row_has_a_bar_between_and_around_its_cells() {
        let mut out = String::new();
        super::row(&mut out, &[&"a", &1.5, &format!("{:.1e}", 1234.0)]);
        assert_eq!(out, "| a | 1.5 | 1.2e3 |\n");
    }

    #[test]
    fn a_header_has_a_separator_cell_per_column() {
        let mut out = String::new();
        super::header(&mut out, "run | max\\|e\\| (rad) | τ");
        assert_eq!(out, "| run | max\\|e\\| (rad) | τ |\n|---|---|---|\n");
    }
}
