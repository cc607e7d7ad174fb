//! Drawing a [`Layout`] of [`Plot`]s on a plotters backend: the title lines, then the panels
//! in a grid, each with its legend column on the right (one row per labelled trace).

use super::font::{AXIS, CAPTION, TEXT, TITLE};
use super::{extent, Layout, Plot, Style, Trace};
use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Height of one title line (px).
const TITLE_LINE: u32 = TITLE + 10;
/// Height of one legend row (px).
const LEGEND_ROW: i32 = TEXT as i32 + 9;

/// Height of the title block of `title` (px): one line per `\n`, none for an empty title.
pub fn title_height(title: &str) -> u32 {
    if title.is_empty() {
        0
    } else {
        TITLE_LINE * title.lines().count() as u32 + 8
    }
}

fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("plot: {e}")
}

fn range(p: &Plot) -> ((f64, f64), (f64, f64)) {
    let (x, y) = extent(p.traces.iter().map(|t| t.xy.as_slice()));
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
            .draw(&Circle::new((x + 14, y), r.clamp(2, 7), c.filled()))
            .map_err(err),
        Style::Crosses(r) => {
            let r = r.clamp(3, 8);
            a.draw(&Cross::new(
                (x + 14, y),
                r as i32,
                c.stroke_width((r / 3).max(1)),
            ))
            .map_err(err)
        }
        Style::Rings(r) => a
            .draw(&Circle::new((x + 14, y), r.clamp(3, 7), c.stroke_width(2)))
            .map_err(err),
    }
}

fn traces<DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    t: &Trace,
) -> Result<()>
where
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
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
            let s = c.stroke_width((r / 3).max(1));
            chart
                .draw_series(pts.map(|q| Cross::new(q, r as i32, s)))
                .map_err(err)?;
        }
        Style::Rings(r) => {
            chart
                .draw_series(pts.map(|q| Circle::new(q, r, c.stroke_width(2))))
                .map_err(err)?;
        }
    }
    Ok(())
}

/// One panel: the plot area and, on its right, `legend` px of legend column.
fn panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Plot, legend: u32) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (w, _) = area.dim_in_pixel();
    let (plot_area, legend_area) = area.split_horizontally(w.saturating_sub(legend));
    let ((x0, x1), (y0, y1)) = range(p);
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(&p.title, ("sans-serif", CAPTION))
        .margin(10)
        .x_label_area_size(50)
        .y_label_area_size(76)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style(("sans-serif", TEXT))
        .axis_desc_style(("sans-serif", AXIS))
        .draw()
        .map_err(err)?;
    for t in &p.traces {
        traces(&mut chart, t)?;
    }
    // The legend column: one row per labelled trace, top-aligned with the plot area.
    let mut y = CAPTION as i32 + 30;
    for t in p.traces.iter().filter(|t| !t.label.is_empty()) {
        glyph(&legend_area, 6, y, t)?;
        legend_area
            .draw(&Text::new(
                t.label.clone(),
                (40, y - TEXT as i32 / 2 - 1),
                ("sans-serif", TEXT).into_font(),
            ))
            .map_err(err)?;
        y += LEGEND_ROW;
    }
    Ok(())
}

/// The whole figure: white ground, the title lines centred, the panels row by row.
pub fn figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    l: &Layout,
    plots: &[Plot],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let (w, _) = root.dim_in_pixel();
    let (head, body) = root.split_vertically(title_height(&l.title));
    for (k, line) in l.title.lines().enumerate() {
        let style = TextStyle::from(("sans-serif", TITLE).into_font()).pos(
            plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ),
        );
        head.draw(&Text::new(
            line.to_string(),
            ((w / 2) as i32, 6 + (TITLE_LINE as i32) * k as i32),
            style,
        ))
        .map_err(err)?;
    }
    for (a, p) in body.split_evenly((l.rows, l.cols)).iter().zip(plots) {
        panel(a, p, l.legend_width)?;
    }
    root.present().map_err(err)?;
    Ok(())
}
