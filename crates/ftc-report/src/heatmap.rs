//! SVG heat maps: panels of labelled cells (the stability map), drawn with `plotters`.

use std::path::Path;

use plotters::prelude::*;

use crate::error::{ReportError, Result};

/// One cell: its fill and the text written in it.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Fill colour.
    pub color: RGBColor,
    /// Text (short: a divergence time, an error level).
    pub text: String,
}

/// One panel: a grid of cells, `cells[row][column]`.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatPanel {
    /// Panel title.
    pub title: String,
    /// Row labels, top to bottom.
    pub rows: Vec<String>,
    /// Column labels, left to right.
    pub columns: Vec<String>,
    /// The cells.
    pub cells: Vec<Vec<Cell>>,
}

/// A figure of heat-map panels side by side in a grid of `per_row` panels.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatMap {
    /// Title above the panels.
    pub title: String,
    /// Row axis name.
    pub row_axis: String,
    /// Column axis name.
    pub column_axis: String,
    /// Panels per row of the figure.
    pub per_row: usize,
    /// The panels.
    pub panels: Vec<HeatPanel>,
    /// A line under the panels explaining the colours.
    pub legend: String,
}

/// Colour of a fraction `x ∈ [0, 1]` between two colours.
pub fn blend(a: RGBColor, b: RGBColor, x: f64) -> RGBColor {
    let x = x.clamp(0.0, 1.0);
    let mix = |p: u8, q: u8| (f64::from(p) + (f64::from(q) - f64::from(p)) * x).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

impl HeatMap {
    /// Writes the figure as SVG.
    ///
    /// # Errors
    /// [`ReportError::Plot`] if drawing or writing fails.
    pub fn write_svg(&self, path: &Path) -> Result<()> {
        let plot_err = |message: String| ReportError::Plot { path: path.display().to_string(), message };
        let per_row = self.per_row.max(1);
        let rows_of_panels = self.panels.len().div_ceil(per_row).max(1);
        let (cell_w, cell_h) = (58i32, 22i32);
        let n_rows = self.panels.iter().map(|p| p.rows.len()).max().unwrap_or(1) as i32;
        let n_cols = self.panels.iter().map(|p| p.columns.len()).max().unwrap_or(1) as i32;
        let (left, top, gap) = (70i32, 46i32, 30i32);
        let panel_w = left + n_cols * cell_w + gap;
        let panel_h = top + n_rows * cell_h + 36;
        let width = (panel_w * per_row as i32 + 20) as u32;
        let height = (panel_h * rows_of_panels as i32 + 70) as u32;
        let root = SVGBackend::new(path, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(e.to_string()))?;
        let font = |size: i32| ("sans-serif", size).into_font();
        root.draw(&Text::new(self.title.clone(), (10, 8), font(16))).map_err(|e| plot_err(e.to_string()))?;
        for (p, panel) in self.panels.iter().enumerate() {
            let ox = 10 + (p % per_row) as i32 * panel_w;
            let oy = 30 + (p / per_row) as i32 * panel_h;
            let draw = |e: &dyn Fn() -> core::result::Result<(), String>| e();
            draw(&|| {
                root.draw(&Text::new(panel.title.clone(), (ox + left, oy), font(13))).map_err(|e| e.to_string())?;
                root.draw(&Text::new(format!("{} →", self.column_axis), (ox + left, oy + 16), font(11)))
                    .map_err(|e| e.to_string())?;
                for (c, label) in panel.columns.iter().enumerate() {
                    let x = ox + left + c as i32 * cell_w + 4;
                    root.draw(&Text::new(label.clone(), (x, oy + 30), font(11))).map_err(|e| e.to_string())?;
                }
                for (r, label) in panel.rows.iter().enumerate() {
                    let y = oy + top + r as i32 * cell_h + 5;
                    root.draw(&Text::new(format!("{} {label}", self.row_axis), (ox, y), font(11)))
                        .map_err(|e| e.to_string())?;
                }
                for (r, row) in panel.cells.iter().enumerate() {
                    for (c, cell) in row.iter().enumerate() {
                        let x0 = ox + left + c as i32 * cell_w;
                        let y0 = oy + top + r as i32 * cell_h;
                        root.draw(&Rectangle::new([(x0, y0), (x0 + cell_w - 2, y0 + cell_h - 2)], cell.color.filled()))
                            .map_err(|e| e.to_string())?;
                        root.draw(&Text::new(cell.text.clone(), (x0 + 3, y0 + 5), font(10)))
                            .map_err(|e| e.to_string())?;
                    }
                }
                Ok(())
            })
            .map_err(plot_err)?;
        }
        root.draw(&Text::new(self.legend.clone(), (10, height as i32 - 24), font(11)))
            .map_err(|e| plot_err(e.to_string()))?;
        root.present().map_err(|e| plot_err(e.to_string()))?;
        Ok(())
    }
}
