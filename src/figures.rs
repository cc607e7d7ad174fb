//! Figures with the legend beside each panel (never over the traces), at a given panel size, in
//! PNG and SVG (plotters; the font of [`crate::plot`]). Used by Fig. 4 and the delay sweep.

use crate::plot::register_font;
use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// A line of a panel.
#[derive(Debug, Clone)]
pub struct Line {
    pub label: String,
    pub xy: Vec<(f64, f64)>,
    pub color: RGBColor,
    /// Drawn thin (a reference such as the foot angle).
    pub thin: bool,
}

/// A panel: title, axis labels (with units), lines; `x` and `y` fix the ranges.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub lines: Vec<Line>,
    pub x: Option<(f64, f64)>,
    pub y: Option<(f64, f64)>,
}

/// The layout: panel size and legend width in pixels, the figure's title.
#[derive(Debug, Clone)]
pub struct Layout {
    pub rows: usize,
    pub cols: usize,
    pub panel: (u32, u32),
    pub legend: u32,
    pub title: String,
}

fn range(p: &Panel) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for l in &p.lines {
        for &(a, b) in &l.xy {
            if a.is_finite() && b.is_finite() {
                x = (x.0.min(a), x.1.max(a));
                y = (y.0.min(b), y.1.max(b));
            }
        }
    }
    let pad = |r: (f64, f64)| {
        if !r.0.is_finite() {
            return (0.0, 1.0);
        }
        let (d, mid) = ((r.1 - r.0).abs(), 0.5 * (r.0 + r.1));
        if d <= 1e-6 * (1.0 + mid.abs()) {
            // A constant: a range of +-10 % around it (+-0.1 around 0).
            let w = (0.1 * mid.abs()).max(0.1);
            return (mid - w, mid + w);
        }
        (r.0 - 0.05 * d, r.1 + 0.05 * d)
    };
    let x = if x.0.is_finite() { x } else { (0.0, 1.0) };
    (p.x.unwrap_or(x), p.y.unwrap_or_else(|| pad(y)))
}

fn err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!("plot: {e}")
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    legend: u32,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (w, _) = area.dim_in_pixel();
    let (plot_area, legend_area) = area.split_horizontally(w.saturating_sub(legend));
    let ((x0, x1), (y0, y1)) = range(p);
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(&p.title, ("sans-serif", 15))
        .margin(6)
        .x_label_area_size(34)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(err)?;
    for l in &p.lines {
        let width = if l.thin { 1 } else { 2 };
        let inside =
            l.xy.iter()
                .copied()
                .filter(|&(a, b)| a.is_finite() && b.is_finite());
        chart
            .draw_series(LineSeries::new(inside, l.color.stroke_width(width)))
            .map_err(err)?;
    }
    // The legend beside the plot: a short line and the label per series.
    let mut y = 40;
    for l in p.lines.iter().filter(|l| !l.label.is_empty()) {
        let width = if l.thin { 1 } else { 3 };
        legend_area
            .draw(&PathElement::new(
                vec![(4, y), (26, y)],
                l.color.stroke_width(width),
            ))
            .map_err(err)?;
        legend_area
            .draw(&Text::new(
                l.label.clone(),
                (32, y - 7),
                ("sans-serif", 13).into_font(),
            ))
            .map_err(err)?;
        y += 20;
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    layout: &Layout,
    panels: &[Panel],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let root = root
        .titled(&layout.title, ("sans-serif", 20))
        .map_err(err)?;
    let areas = root.split_evenly((layout.rows, layout.cols));
    for (a, p) in areas.iter().zip(panels) {
        draw_panel(a, p, layout.legend)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Write `<dir>/<stem>.png` and `.svg` (temporary names renamed when complete).
pub fn write(dir: &Path, stem: &str, layout: &Layout, panels: &[Panel]) -> Result<()> {
    register_font()?;
    std::fs::create_dir_all(dir)?;
    let w = layout.cols as u32 * (layout.panel.0 + layout.legend);
    let h = layout.rows as u32 * layout.panel.1 + 36;
    let png_tmp = dir.join(format!(".{stem}.partial.png"));
    draw(
        BitMapBackend::new(&png_tmp, (w, h)).into_drawing_area(),
        layout,
        panels,
    )?;
    std::fs::rename(&png_tmp, dir.join(format!("{stem}.png")))?;
    let svg_tmp = dir.join(format!(".{stem}.partial.svg"));
    draw(
        SVGBackend::new(&svg_tmp, (w, h)).into_drawing_area(),
        layout,
        panels,
    )?;
    std::fs::rename(&svg_tmp, dir.join(format!("{stem}.svg")))?;
    Ok(())
}

/// `xy` cut where |y| first exceeds `limit` (that point moved onto the limit): a trace that
/// leaves the panel ends at its edge instead of stretching the axis.
pub fn clip(xy: Vec<(f64, f64)>, limit: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(xy.len());
    for (x, y) in xy {
        if y.abs() > limit {
            out.push((x, limit.copysign(y)));
            break;
        }
        out.push((x, y));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip_ends_a_trace_at_the_limit() {
        let c = clip(vec![(0.0, 1.0), (1.0, 5.0), (2.0, -30.0), (3.0, 0.0)], 10.0);
        assert_eq!(c, vec![(0.0, 1.0), (1.0, 5.0), (2.0, -10.0)]);
    }
}
