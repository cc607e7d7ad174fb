//! Figures for reading (Fig. 3a, the normalized Fig. 3b, the muscle FMU's characteristic curves):
//! PNG and SVG at a given size (at least 1200 px wide), each panel with its legend in a column
//! beside the plot area (never over the traces), solid / dashed / dotted lines and markers; also
//! Fig. 4 and the delay sweep. The older figures keep [`crate::plot::grid`] (their files stay
//! byte-identical).

use crate::plot::register_font;
use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// How a trace is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    Solid(u32),
    Dashed(u32),
    Dotted,
    /// Filled circles of this radius (px).
    Dots(u32),
    /// Crosses of this half size (px).
    Crosses(u32),
}

/// One trace of a panel.
#[derive(Debug, Clone)]
pub struct Trace {
    pub label: String,
    pub xy: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub style: Style,
}

/// One panel: title, axis labels with units, traces, optional fixed ranges.
#[derive(Debug, Clone, Default)]
pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub traces: Vec<Trace>,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
}

/// The layout of a figure.
#[derive(Debug, Clone)]
pub struct Layout {
    /// Figure title (parameters of the whole figure).
    pub title: String,
    pub rows: usize,
    pub cols: usize,
    /// Size of one panel including its legend column (px).
    pub panel: (u32, u32),
    /// Width of the legend column of each panel (px).
    pub legend_width: u32,
}

/// Ten well-separated colours (tab10).
pub const TAB10: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

fn range(p: &Plot) -> ((f64, f64), (f64, f64)) {
    let (x, y) = crate::plot::extent(p.traces.iter().map(|t| t.xy.as_slice()));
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
        (r.0 - 0.04 * d, r.1 + 0.04 * d)
    };
    (p.x_range.unwrap_or(pad(x)), p.y_range.unwrap_or(pad(y)))
}

fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("plot: {e}")
}

/// The glyph of a style at (x, y) in pixel coordinates of the legend area.
fn glyph<DB: DrawingBackend>(a: &DrawingArea<DB, Shift>, x: i32, y: i32, t: &Trace) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let c = t.color;
    match t.style {
        Style::Solid(w) => a
            .draw(&PathElement::new(
                vec![(x, y), (x + 28, y)],
                c.stroke_width(w),
            ))
            .map_err(err),
        Style::Dashed(w) => {
            for k in 0..3 {
                a.draw(&PathElement::new(
                    vec![(x + 11 * k, y), (x + 11 * k + 7, y)],
                    c.stroke_width(w),
                ))
                .map_err(err)?;
            }
            Ok(())
        }
        Style::Dotted => {
            for k in 0..5 {
                a.draw(&Circle::new((x + 2 + 6 * k, y), 1, c.filled()))
                    .map_err(err)?;
            }
            Ok(())
        }
        Style::Dots(r) => a
            .draw(&Circle::new((x + 14, y), r.max(2), c.filled()))
            .map_err(err),
        Style::Crosses(r) => a
            .draw(&Cross::new((x + 14, y), r.max(3) as i32, c.stroke_width(1)))
            .map_err(err),
    }
}

fn draw_plot<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Plot, legend: u32) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (w, _) = area.dim_in_pixel();
    let (plot_area, legend_area) = area.split_horizontally(w.saturating_sub(legend));
    let ((x0, x1), (y0, y1)) = range(p);
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(&p.title, ("sans-serif", 17))
        .margin(10)
        .x_label_area_size(44)
        .y_label_area_size(66)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(err)?;
    for t in &p.traces {
        let c = t.color;
        let pts =
            t.xy.iter()
                .copied()
                .filter(|(a, b)| a.is_finite() && b.is_finite());
        match t.style {
            Style::Solid(wd) => {
                chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(wd)))
                    .map_err(err)?;
            }
            Style::Dashed(wd) => {
                chart
                    .draw_series(DashedLineSeries::new(pts, 8, 5, c.stroke_width(wd)))
                    .map_err(err)?;
            }
            Style::Dotted => {
                chart
                    .draw_series(DottedLineSeries::new(pts, 0, 6, move |q| {
                        Circle::new(q, 1, c.filled())
                    }))
                    .map_err(err)?;
            }
            Style::Dots(r) => {
                chart
                    .draw_series(pts.map(|q| Circle::new(q, r, c.filled())))
                    .map_err(err)?;
            }
            Style::Crosses(r) => {
                chart
                    .draw_series(pts.map(|q| Cross::new(q, r as i32, c.stroke_width(1))))
                    .map_err(err)?;
            }
        }
    }
    // The legend column: one row per labelled trace, top-aligned with the plot area.
    let mut y = 48;
    for t in p.traces.iter().filter(|t| !t.label.is_empty()) {
        glyph(&legend_area, 6, y, t)?;
        legend_area
            .draw(&Text::new(
                t.label.clone(),
                (40, y - 7),
                ("sans-serif", 13).into_font(),
            ))
            .map_err(err)?;
        y += 22;
    }
    Ok(())
}

fn draw_all<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    l: &Layout,
    plots: &[Plot],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let root = if l.title.is_empty() {
        root
    } else {
        root.titled(&l.title, ("sans-serif", 20)).map_err(err)?
    };
    for (a, p) in root.split_evenly((l.rows, l.cols)).iter().zip(plots) {
        draw_plot(a, p, l.legend_width)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Write `<dir>/<stem>.png` and `<dir>/<stem>.svg` (temporary names, renamed when complete).
pub fn write(dir: &Path, stem: &str, l: &Layout, plots: &[Plot]) -> Result<()> {
    register_font()?;
    std::fs::create_dir_all(dir)?;
    let (w, h) = (
        l.panel.0 * l.cols as u32,
        l.panel.1 * l.rows as u32 + if l.title.is_empty() { 0 } else { 34 },
    );
    let png_tmp = dir.join(format!(".{stem}.partial.png"));
    draw_all(
        BitMapBackend::new(&png_tmp, (w, h)).into_drawing_area(),
        l,
        plots,
    )?;
    std::fs::rename(&png_tmp, dir.join(format!("{stem}.png")))?;
    let svg_tmp = dir.join(format!(".{stem}.partial.svg"));
    draw_all(
        SVGBackend::new(&svg_tmp, (w, h)).into_drawing_area(),
        l,
        plots,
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
