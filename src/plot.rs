//! Figures (PNG and SVG) with plotters. Text uses the DejaVu Sans font of Debian's
//! fonts-dejavu-core (installed by scripts/setup.sh), registered once for plotters' ab_glyph text.

use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

const FONT_PATHS: [&str; 2] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
];

pub(crate) fn register_font() -> Result<()> {
    static DONE: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        let bytes = FONT_PATHS
            .iter()
            .find_map(|p| std::fs::read(p).ok())
            .ok_or_else(|| {
                format!(
                    "no DejaVuSans.ttf found in {} (install Debian's fonts-dejavu-core)",
                    FONT_PATHS.join(" or ")
                )
            })?;
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
            .map_err(|_| "cannot register the font".to_string())
    })
    .clone()
    .map_err(|e| anyhow!(e))
}

/// A line or a point set of a panel.
#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub xy: Vec<(f64, f64)>,
    pub color: RGBColor,
    /// true: markers only; false: a line.
    pub points: bool,
}

#[derive(Debug, Clone, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

pub const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(90, 90, 90),
];

/// The smallest and largest finite x and y over the points of `lines` ((+inf, -inf) when none).
pub(crate) fn extent<'a>(
    lines: impl IntoIterator<Item = &'a [(f64, f64)]>,
) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for xy in lines {
        for &(a, b) in xy {
            if a.is_finite() && b.is_finite() {
                x = (x.0.min(a), x.1.max(a));
                y = (y.0.min(b), y.1.max(b));
            }
        }
    }
    (x, y)
}

fn bounds(p: &Panel) -> ((f64, f64), (f64, f64)) {
    let (x, y) = extent(p.series.iter().map(|s| s.xy.as_slice()));
    let pad = |r: (f64, f64)| {
        if !r.0.is_finite() {
            return (0.0, 1.0);
        }
        let d = (r.1 - r.0).abs().max(1e-12);
        (r.0 - 0.05 * d, r.1 + 0.05 * d)
    };
    (pad(x), pad(y))
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let ((x0, x1), (y0, y1)) = bounds(p);
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| anyhow!("plot: {e}"))?;
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| anyhow!("plot: {e}"))?;
    for s in &p.series {
        let color = s.color;
        if s.points {
            chart
                .draw_series(
                    s.xy.iter()
                        .map(|&(a, b)| Cross::new((a, b), 3, color.stroke_width(1))),
                )
                .map_err(|e| anyhow!("plot: {e}"))?
                .label(s.label.as_str())
                .legend(move |(x, y)| Cross::new((x + 8, y), 3, color.stroke_width(1)));
        } else {
            chart
                .draw_series(LineSeries::new(s.xy.iter().copied(), color.stroke_width(2)))
                .map_err(|e| anyhow!("plot: {e}"))?
                .label(s.label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
                });
        }
    }
    if p.series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 11))
            .draw()
            .map_err(|e| anyhow!("plot: {e}"))?;
    }
    Ok(())
}

fn draw_grid<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    rows: usize,
    cols: usize,
    panels: &[Panel],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow!("plot: {e}"))?;
    let areas = root.split_evenly((rows, cols));
    for (a, p) in areas.iter().zip(panels) {
        draw_panel(a, p)?;
    }
    root.present().map_err(|e| anyhow!("plot: {e}"))?;
    Ok(())
}

/// Write `<dir>/<stem>.png` and `<dir>/<stem>.svg` with the panels in a `rows x cols` grid.
/// Both are written to temporary names and renamed when complete.
pub fn grid(dir: &Path, stem: &str, rows: usize, cols: usize, panels: &[Panel]) -> Result<()> {
    register_font()?;
    std::fs::create_dir_all(dir)?;
    let (w, h) = (420 * cols as u32, 320 * rows as u32);
    let png_tmp = dir.join(format!(".{stem}.partial.png"));
    draw_grid(
        BitMapBackend::new(&png_tmp, (w, h)).into_drawing_area(),
        rows,
        cols,
        panels,
    )?;
    std::fs::rename(&png_tmp, dir.join(format!("{stem}.png")))?;
    let svg_tmp = dir.join(format!(".{stem}.partial.svg"));
    draw_grid(
        SVGBackend::new(&svg_tmp, (w, h)).into_drawing_area(),
        rows,
        cols,
        panels,
    )?;
    std::fs::rename(&svg_tmp, dir.join(format!("{stem}.svg")))?;
    Ok(())
}
