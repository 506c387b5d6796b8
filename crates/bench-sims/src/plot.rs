//! SVG figures: stacked panels of line series, drawn with `plotters`.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{Result, SimError};

/// One line of a panel.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates (non-finite points are skipped).
    pub y: Vec<f64>,
    /// Dashed line (for references).
    pub dashed: bool,
    /// Draw a marker at every point.
    pub markers: bool,
    /// Whether the series sets the y-range. A series that does not is cut where it first
    /// leaves the range (its legend should say so).
    pub fit: bool,
}

impl Series {
    /// A solid line that sets the y-range.
    pub fn line(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            dashed: false,
            markers: false,
            fit: true,
        }
    }
}

/// One panel: a y-axis and its series.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Axis label, with units.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Logarithmic y-axis.
    pub log_y: bool,
}

/// A figure: panels stacked vertically over a shared x-axis label.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Title above the first panel.
    pub title: String,
    /// x-axis label, with units.
    pub x_label: String,
    /// Logarithmic x-axis.
    pub log_x: bool,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
}

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(0, 0, 0),
];

/// Keeps at most about `2 × buckets` points, the minimum and maximum of each bucket in
/// time order, so that peaks and chattering survive.
fn decimate(x: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = x
        .iter()
        .copied()
        .zip(y.iter().copied())
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect();
    if pts.len() <= 2 * buckets {
        return pts;
    }
    let size = pts.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 1);
    for chunk in pts.chunks(size) {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = i;
            }
            if p.1 > chunk[hi].1 {
                hi = i;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    out
}

fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (1e-3, 1.0) } else { (-1.0, 1.0) };
    }
    if log {
        return (lo / 1.5, hi * 1.5);
    }
    let span = hi - lo;
    let pad = if span > 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        0.05 * span
    } else {
        0.5 * lo.abs().max(1e-9)
    };
    (lo - pad, hi + pad)
}

fn plot_err(path: &Path) -> impl Fn(String) -> SimError + '_ {
    move |message| SimError::Plot {
        path: path.display().to_string(),
        message,
    }
}

impl Figure {
    /// Writes the figure to `path` as SVG.
    ///
    /// # Errors
    /// [`SimError::Plot`] if drawing fails.
    pub fn write_svg(&self, path: &Path) -> Result<()> {
        let err = plot_err(path);
        let height = 70 + 260 * self.panels.len() as u32;
        let root = SVGBackend::new(path, (960, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let (top, body) = root.split_vertically(40);
        top.titled(&self.title, ("sans-serif", 18))
            .map_err(|e| err(e.to_string()))?;
        let rows = body.split_evenly((self.panels.len(), 1));
        let x_all = self
            .panels
            .iter()
            .flat_map(|p| p.series.iter().flat_map(|s| s.x.iter().copied()));
        let (x0, x1) = range(x_all, self.log_x);
        let (x0, x1) = if self.log_x {
            (x0, x1)
        } else {
            (x0.max(self.min_x()), x1.min(self.max_x()))
        };
        for (i, (panel, area)) in self.panels.iter().zip(rows.iter()).enumerate() {
            let last = i + 1 == self.panels.len();
            draw_panel(panel, area, (x0, x1), self.log_x, last.then_some(self.x_label.as_str())).map_err(&err)?;
        }
        root.present().map_err(|e| err(e.to_string()))
    }

    fn min_x(&self) -> f64 {
        self.panels
            .iter()
            .flat_map(|p| p.series.iter().flat_map(|s| s.x.first().copied()))
            .fold(f64::INFINITY, f64::min)
    }

    fn max_x(&self) -> f64 {
        self.panels
            .iter()
            .flat_map(|p| p.series.iter().flat_map(|s| s.x.last().copied()))
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

fn draw_panel(
    panel: &Panel,
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    (x0, x1): (f64, f64),
    log_x: bool,
    x_label: Option<&str>,
) -> core::result::Result<(), String> {
    let fitted = panel.series.iter().filter(|s| s.fit).flat_map(|s| s.y.iter().copied());
    let (y0, y1) = range(fitted, panel.log_y);
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(8)
        .x_label_area_size(if x_label.is_some() { 40 } else { 22 })
        .y_label_area_size(80);
    // The four axis combinations have different coordinate types.
    macro_rules! draw {
        ($xr:expr, $yr:expr) => {{
            let mut chart = builder.build_cartesian_2d($xr, $yr).map_err(|e| e.to_string())?;
            let (x_span, y_span) = (x1 - x0, y1 - y0);
            let x_fmt = |v: &f64| format_tick(*v, x_span);
            let y_fmt = |v: &f64| format_tick(*v, y_span);
            let mut mesh = chart.configure_mesh();
            mesh.y_desc(panel.y_label.as_str())
                .x_labels(if log_x { 4 } else { 10 })
                .y_labels(if panel.log_y { 4 } else { 8 })
                .light_line_style(RGBColor(238, 238, 238))
                .y_label_formatter(&y_fmt)
                .x_label_formatter(&x_fmt);
            if let Some(xl) = x_label {
                mesh.x_desc(xl);
            }
            mesh.draw().map_err(|e| e.to_string())?;
            for (k, s) in panel.series.iter().enumerate() {
                let color = COLORS[k % COLORS.len()];
                let mut pts = decimate(&s.x, &s.y, 2000);
                if !s.fit {
                    if let Some(cut) = pts.iter().position(|p| p.1 < y0 || p.1 > y1) {
                        pts.truncate(cut);
                    }
                }
                let style = ShapeStyle {
                    color: color.to_rgba(),
                    filled: false,
                    stroke_width: 2,
                };
                let legend = move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 20, y)], style);
                if s.dashed {
                    chart
                        .draw_series(DashedLineSeries::new(pts.clone(), 6, 4, style))
                        .map_err(|e| e.to_string())?
                        .label(s.label.as_str())
                        .legend(legend);
                } else {
                    chart
                        .draw_series(LineSeries::new(pts.clone(), style))
                        .map_err(|e| e.to_string())?
                        .label(s.label.as_str())
                        .legend(legend);
                }
                if s.markers {
                    chart
                        .draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))
                        .map_err(|e| e.to_string())?;
                }
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.3))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| e.to_string())?;
        }};
    }
    match (log_x, panel.log_y) {
        (false, false) => draw!(x0..x1, y0..y1),
        (true, false) => draw!((x0..x1).log_scale(), y0..y1),
        (false, true) => draw!(x0..x1, (y0..y1).log_scale()),
        (true, true) => draw!((x0..x1).log_scale(), (y0..y1).log_scale()),
    }
    Ok(())
}

/// Tick labels: "0" for values that are zero at the scale of the axis span, plain for
/// moderate magnitudes, scientific otherwise.
fn format_tick(v: f64, span: f64) -> String {
    let a = v.abs();
    if a <= 1e-9 * span.abs() || a < 1e-300 {
        "0".into()
    } else if (1e-2..1e4).contains(&a) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        format!("{v:.1e}")
    }
}
