//! Figures of E4 for reading: the normalized overlay of Fig. 3b (`fig3b_normalized`) of the six
//! Table 1 muscles, in the colours of `fig3b_fv_six_muscles`, drawn with [`crate::plot`] (legends
//! beside the panels); and what Fig. 3a of E3 ([`super::e3::figure`]) shares with it: the
//! hyperbola's points and the reference colours.

use super::e1::TABLE1;
use crate::plot::{self, Layout, Plot, Style, Trace, COLORS};
use anyhow::Result;
use hill_physics::ce::hill_velocity;
use plotters::style::RGBColor;
use std::path::Path;

pub const BLACK: RGBColor = RGBColor(0, 0, 0);
pub const GREY: RGBColor = RGBColor(110, 110, 110);
/// Right end of the l_CE,opt/s axis of the normalized Fig. 3b (the published R_PDE of the piglet
/// gives v_max = 303 l_opt/s).
const LOPT_MAX: f64 = 20.0;

/// The hyperbola (A.5) as (shortening velocity -v, F) for F from 0 to F0 (`n` + 1 points).
pub fn hyperbola(a: f64, b: f64, f0: f64, n: usize) -> Vec<(f64, f64)> {
    (0..=n)
        .map(|k| f0 * k as f64 / n as f64)
        .map(|f| (-hill_velocity(f, f0, a, b), f))
        .collect()
}

/// The normalized Fig. 3b: the six Table 1 muscles' hyperbolas (A.5), F/F0 over the shortening
/// velocity in v / v_max (left) and in l_CE,opt/s (right); solid from (A.6) with the muscle's A
/// and B (the R_PDE, D_PDE,max of (A.6) reproduce them exactly), dashed from the published R_PDE
/// and (1 - kappa_v) D_PDE,max of Table 1 (A = R / (1 - R) F_max, B = F_max / ((1 - R) D)).
pub fn fig3b_normalized(out: &Path) -> Result<()> {
    let mut by_vmax = Vec::new();
    let mut by_lopt = Vec::new();
    for (k, m) in TABLE1.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        let r = m.r_pde_published;
        let published = (
            r / (1.0 - r) * m.f_max,
            m.f_max / ((1.0 - r) * m.d_published),
        );
        let v_max = |(a, b): (f64, f64)| b * m.f_max / a;
        let (own, publ) = (v_max((m.a, m.b)), v_max(published));
        for ((a, b), style) in [((m.a, m.b), Style::Solid(2)), (published, Style::Dashed(2))] {
            let solid = style == Style::Solid(2);
            let curve = hyperbola(a, b, m.f_max, 200);
            let vm = v_max((a, b));
            by_vmax.push(Trace {
                label: if solid {
                    m.name.to_string()
                } else {
                    String::new()
                },
                xy: curve.iter().map(|&(v, f)| (v / vm, f / m.f_max)).collect(),
                color,
                style,
            });
            by_lopt.push(Trace {
                label: if solid {
                    format!(
                        "{}: v_max {:.1} | {:.1} l_opt/s",
                        m.name,
                        own / m.l_ce_opt,
                        publ / m.l_ce_opt
                    )
                } else {
                    String::new()
                },
                xy: curve
                    .iter()
                    .map(|&(v, f)| (v / m.l_ce_opt, f / m.f_max))
                    .filter(|&(v, _)| v <= LOPT_MAX)
                    .collect(),
                color,
                style,
            });
        }
    }
    for (label, style) in [
        ("solid: A, B of Table 1 = (A.6)", Style::Solid(2)),
        ("dashed: published R_PDE, D_PDE", Style::Dashed(2)),
    ] {
        for to in [&mut by_vmax, &mut by_lopt] {
            to.push(Trace {
                label: label.to_string(),
                xy: Vec::new(),
                color: BLACK,
                style,
            });
        }
    }
    let plots = [
        Plot {
            title: "F / F_max over v / v_max (v_max = B F_max / A of each curve)".into(),
            x_label: "shortening velocity -v_CE / v_max [1]".into(),
            y_label: "F_CE / F_max [1]".into(),
            traces: by_vmax,
            x_range: Some((0.0, 1.02)),
            y_range: Some((0.0, 1.02)),
        },
        Plot {
            title: format!(
                "F / F_max over v in l_CE,opt/s (cut at {LOPT_MAX}; legend: v_max solid | dashed)"
            ),
            x_label: "shortening velocity -v_CE / l_CE,opt [1/s]".into(),
            y_label: "F_CE / F_max [1]".into(),
            traces: by_lopt,
            x_range: Some((0.0, LOPT_MAX)),
            y_range: Some((0.0, 1.02)),
        },
    ];
    let layout = Layout {
        title: "Fig. 3b normalized: six Table 1 muscles, Hill's hyperbola (A.5), kappa_v = 0\n\
                solid: A, B of Table 1 = (A.6); dashed: published R_PDE and (1 - kappa_v) D_PDE,max; colours as in fig3b_fv_six_muscles"
            .into(),
        rows: 1,
        cols: 2,
        panel: (1200, 720),
        legend_width: 400,
    };
    plot::write(out, "fig3b_normalized", &layout, &plots)
}
