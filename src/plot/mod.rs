//! The one plotting module of every figure the master draws (PNG and SVG with plotters):
//! a figure is a [`Layout`] of [`Plot`] panels in a grid, each panel with its legend in a column
//! beside the plot area (never over the traces), solid / dashed / dotted lines and markers.
//! Text is at least [`font::MIN_TEXT`] px (10 pt at 100 % zoom, docs/figures.md).
//!
//! - [`font`]: the font and the text sizes;
//! - [`draw`]: drawing a panel and a figure;
//! - here: the figure's description, [`write`], and data helpers ([`extent`], [`envelope`],
//!   [`thin`]).
//!
//! The E6 maps are drawn by scripts/e6.py with matplotlib (their data come from the Python
//! sweep), to the same text rule.

pub mod draw;
pub mod font;

use anyhow::Result;
use plotters::prelude::*;
use std::path::Path;

pub(crate) use font::register_font;

/// How a trace is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    Solid(u32),
    Dashed(u32),
    Dotted,
    /// Filled circles of this radius (px).
    Dots(u32),
    /// Crosses of this half size (px); a stroke of a third of it (at least 1 px).
    Crosses(u32),
    /// Open circles of this radius (px): censored or clipped values.
    Rings(u32),
}

/// One trace of a panel; an empty label keeps it out of the legend.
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
    /// Figure title (parameters of the whole figure); one line per `\n`.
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

/// The colours of the actuators and muscles (blue, red, green, orange, purple, grey): index 0 the
/// torque generator, 1 the muscle pair; the six Table 1 muscles take 0-5 in their order.
pub const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(90, 90, 90),
];

/// `c` mixed with white: `share` 0 is `c`, 1 white.
pub fn pale(c: RGBColor, share: f64) -> RGBColor {
    let m = |v: u8| (f64::from(v) + share.clamp(0.0, 1.0) * (255.0 - f64::from(v))).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

/// Viridis at 0, 1/8, ..., 1 (matplotlib's table), for [`sequential`].
const VIRIDIS: [(f64, f64, f64); 9] = [
    (68.0, 1.0, 84.0),
    (71.0, 44.0, 122.0),
    (59.0, 81.0, 139.0),
    (44.0, 113.0, 142.0),
    (33.0, 144.0, 141.0),
    (39.0, 173.0, 129.0),
    (92.0, 200.0, 99.0),
    (170.0, 220.0, 50.0),
    (253.0, 231.0, 37.0),
];

/// The `n` colours of a sequential scale (viridis from dark blue to yellow-green, its last tenth
/// left out: too light on white) for an ordered quantity.
pub fn sequential(n: usize) -> Vec<RGBColor> {
    (0..n)
        .map(|k| {
            let v = if n > 1 {
                0.9 * k as f64 / (n - 1) as f64
            } else {
                0.0
            };
            let x = 8.0 * v;
            let i = (x.floor() as usize).min(7);
            let f = x - i as f64;
            let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
            let m = |p: f64, q: f64| (p + f * (q - p)).round() as u8;
            RGBColor(m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
        })
        .collect()
}

/// The smallest and largest finite x and y over the points of `lines` ((+inf, -inf) when none).
pub fn extent<'a>(lines: impl IntoIterator<Item = &'a [(f64, f64)]>) -> ((f64, f64), (f64, f64)) {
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

/// The (x, y) points of a trace.
pub type Points = Vec<(f64, f64)>;

/// Every `every`-th point of `xy`, and always the last one (a trace keeps its end).
pub fn thin(xy: &[(f64, f64)], every: usize) -> Vec<(f64, f64)> {
    let every = every.max(1);
    let mut out: Vec<_> = xy.iter().copied().step_by(every).collect();
    if let Some(&last) = xy.last() {
        if xy.len() % every != 1 && every > 1 {
            out.push(last);
        }
    }
    out
}

/// The upper and lower envelope of `xy` (x ascending) over consecutive windows of length
/// `window` in x starting at the first x: per window its largest and smallest y at the window's
/// middle (the last window at the middle of its points, left out when it spans less than half a
/// window). For a trace forced at period
/// `window` the envelope shows the sway's amplitude over the run.
pub fn envelope(xy: &[(f64, f64)], window: f64) -> (Points, Points) {
    let (mut up, mut lo) = (Vec::new(), Vec::new());
    let Some(&(x0, _)) = xy.first() else {
        return (up, lo);
    };
    let mut k = 0;
    while k < xy.len() {
        let n = ((xy[k].0 - x0) / window).floor();
        let end = xy[k..]
            .iter()
            .position(|p| ((p.0 - x0) / window).floor() > n)
            .map_or(xy.len(), |e| k + e);
        let w = &xy[k..end];
        let (hi, low) = w.iter().fold((f64::NEG_INFINITY, f64::INFINITY), |a, p| {
            (a.0.max(p.1), a.1.min(p.1))
        });
        let last = end == xy.len();
        let span = w[w.len() - 1].0 - w[0].0;
        k = end;
        if last && span < 0.5 * window - 1e-9 {
            // A last window shorter than half a window (e.g. the run's final sample alone).
            break;
        }
        let mid = if last {
            0.5 * (w[0].0 + w[w.len() - 1].0)
        } else {
            x0 + (n + 0.5) * window
        };
        up.push((mid, hi));
        lo.push((mid, low));
    }
    (up, lo)
}

/// Write `<dir>/<stem>.png` and `<dir>/<stem>.svg` (temporary names, renamed when complete).
pub fn write(dir: &Path, stem: &str, l: &Layout, plots: &[Plot]) -> Result<()> {
    register_font()?;
    std::fs::create_dir_all(dir)?;
    let (w, h) = (
        l.panel.0 * l.cols as u32,
        l.panel.1 * l.rows as u32 + draw::title_height(&l.title),
    );
    let png_tmp = dir.join(format!(".{stem}.partial.png"));
    draw::figure(
        BitMapBackend::new(&png_tmp, (w, h)).into_drawing_area(),
        l,
        plots,
    )?;
    std::fs::rename(&png_tmp, dir.join(format!("{stem}.png")))?;
    let svg_tmp = dir.join(format!(".{stem}.partial.svg"));
    draw::figure(
        SVGBackend::new(&svg_tmp, (w, h)).into_drawing_area(),
        l,
        plots,
    )?;
    std::fs::rename(&svg_tmp, dir.join(format!("{stem}.svg")))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn envelope_of_a_sine_is_its_amplitude() {
        // 2 sin(2 pi t) sampled at 1 ms for 5.5 s: each full 1-s window holds the peaks +-2 (at
        // t = n + 0.25 and n + 0.75); the half window 5-5.5 s holds +2 at 5.25 and 0 at its ends;
        // a run to 5.0 s ends with a window of one sample, left out.
        let xy: Vec<_> = (0..=5500)
            .map(|k| {
                let t = k as f64 * 1e-3;
                (t, 2.0 * (2.0 * std::f64::consts::PI * t).sin())
            })
            .collect();
        let (up, lo) = envelope(&xy, 1.0);
        assert_eq!(up.len(), 6);
        for (k, (u, l)) in up.iter().zip(&lo).take(5).enumerate() {
            assert!((u.0 - (k as f64 + 0.5)).abs() < 1e-12, "{u:?}");
            assert!(
                (u.1 - 2.0).abs() < 1e-9 && (l.1 + 2.0).abs() < 1e-9,
                "{u:?} {l:?}"
            );
        }
        assert!((up[5].0 - 5.25).abs() < 1e-12 && (up[5].1 - 2.0).abs() < 1e-9);
        assert!(lo[5].1.abs() < 1e-9, "{:?}", lo[5]);
        assert_eq!(envelope(&xy[..=5000], 1.0).0.len(), 5);
    }

    #[test]
    fn thin_keeps_the_last_point() {
        let xy: Vec<_> = (0..10).map(|k| (k as f64, 0.0)).collect();
        let x: Vec<_> = thin(&xy, 4).iter().map(|p| p.0).collect();
        assert_eq!(x, [0.0, 4.0, 8.0, 9.0]);
        let x: Vec<_> = thin(&xy[..9], 4).iter().map(|p| p.0).collect();
        assert_eq!(x, [0.0, 4.0, 8.0]);
    }

    #[test]
    fn sequential_runs_from_viridis_start_to_its_nine_tenths() {
        let c = sequential(3);
        assert_eq!(c[0], RGBColor(68, 1, 84));
        // 0.45 of the scale: 3.6 / 8 between (44, 113, 142) and (33, 144, 141).
        assert_eq!(c[1], RGBColor(37, 132, 141));
        // 0.9: 7.2 / 8 between (170, 220, 50) and (253, 231, 37).
        assert_eq!(c[2], RGBColor(187, 222, 47));
    }

    #[test]
    fn pale_mixes_with_white() {
        assert_eq!(pale(RGBColor(0, 100, 255), 0.5), RGBColor(128, 178, 255));
        assert_eq!(pale(RGBColor(10, 20, 30), 0.0), RGBColor(10, 20, 30));
    }
}
