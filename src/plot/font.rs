//! The font of every figure: DejaVu Sans of Debian's fonts-dejavu-core (installed by
//! scripts/setup.sh), registered once for plotters' ab_glyph text; and the text sizes.

use anyhow::{anyhow, Result};
use plotters::style::FontStyle;
use std::sync::OnceLock;

const FONT_PATHS: [&str; 2] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
];

/// The smallest text (px, the font's em size): 10 pt at 100 % zoom is 10/72 in, on a screen of
/// 96 px/in (the CSS and SVG pixel) 13.3 px; the PNGs are drawn at 1 image px per screen px, so
/// every text is at least 14 px.
pub const MIN_TEXT: u32 = 14;
/// Tick labels and legend entries.
pub const TEXT: u32 = MIN_TEXT;
/// Axis descriptions.
pub const AXIS: u32 = 16;
/// Panel titles.
pub const CAPTION: u32 = 17;
/// Lines of the figure title.
pub const TITLE: u32 = 20;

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
