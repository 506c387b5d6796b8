//! Markdown tables: one row from its cells.

use std::fmt::{Display, Write};

/// Appends the row `| a | b | … |` and a newline to `out`.
pub(crate) fn row(out: &mut String, cells: &[&dyn Display]) {
    for c in cells {
        let _ = write!(out, "| {c} ");
    }
    out.push_str("|\n");
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_row_has_a_bar_between_and_around_its_cells() {
        let mut out = String::new();
        super::row(&mut out, &[&"a", &1.5, &format!("{:.1e}", 1234.0)]);
        assert_eq!(out, "| a | 1.5 | 1.2e3 |\n");
    }
}
