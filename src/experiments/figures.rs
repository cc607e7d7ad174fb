//! Figures of E3 and E4 for reading: Fig. 3a (`e3_fig3a`) of the rig's quick releases, and the
//! normalized overlay of Fig. 3b (`fig3b_normalized`) of the six Table 1 muscles, in the colours
//! of `fig3b_fv_six_muscles`. Both are drawn with [`crate::plot`] (legends beside the panels).

use super::e1::TABLE1;
use super::e3::{E3, N_FORCES, N_REPS, RAT_A, RAT_B, RAT_F_MAX};
use crate::plot::{self, sequential, Layout, Plot, Style, Trace, COLORS};
use anyhow::Result;
use hill_physics::ce::hill_velocity;
use plotters::style::RGBColor;
use std::path::Path;

const BLACK: RGBColor = RGBColor(0, 0, 0);
const GREY: RGBColor = RGBColor(110, 110, 110);
/// Right end of the l_CE,opt/s axis of the normalized Fig. 3b (the published R_PDE of the piglet
/// gives v_max = 303 l_opt/s).
const LOPT_MAX: f64 = 20.0;

/// The hyperbola (A.5) as (shortening velocity -v, F) for F from 0 to F0 (`n` + 1 points).
fn hyperbola(a: f64, b: f64, f0: f64, n: usize) -> Vec<(f64, f64)> {
    (0..=n)
        .map(|k| f0 * k as f64 / n as f64)
        .map(|f| (-hill_velocity(f, f0, a, b), f))
        .collect()
}

/// Fig. 3a: left, F_CE over the shortening velocity, the 190 trials coloured by their load
/// F_ext (the 10 seeded repetitions of a load share its colour; one legend, on the left), the
/// least-squares hyperbola, the theory (A.6) of the controller's law and the rat gastrocnemius of
/// Table 1 (the same law here: dashed over dotted); right, the velocity residuals from the theory,
/// where fit and theory part.
pub fn fig3a(out: &Path, e: &E3) -> Result<()> {
    let (ta, tb, tf0) = e.theory;
    let f = &e.fit;
    let mut left = Vec::new();
    let mut right = Vec::new();
    let colors = sequential(N_FORCES);
    for (i, &color) in colors.iter().enumerate() {
        let pts: Vec<_> = e.points.iter().filter(|p| p.i == i).collect();
        let Some(load) = pts.first().map(|p| p.f_ext) else {
            continue;
        };
        left.push(Trace {
            label: format!("F_ext {load:.2} N ({} % F_max)", 5 * i),
            xy: pts.iter().map(|p| (-p.v_ce, p.f_ce)).collect(),
            color,
            style: Style::Dots(3),
        });
        right.push(Trace {
            label: String::new(),
            xy: pts
                .iter()
                .map(|p| (p.f_ce, 1e3 * (p.v_ce - hill_velocity(p.f_ce, tf0, ta, tb))))
                .collect(),
            color,
            style: Style::Dots(3),
        });
    }
    right.push(Trace {
        label: format!("{N_REPS} trials per load, coloured by F_ext as on the left"),
        xy: Vec::new(),
        color: colors[N_FORCES / 2],
        style: Style::Dots(3),
    });
    let fit_label = format!(
        "fit: A {:.3} N, B {:.4} m/s, F0 {:.2} N, R^2 {:.4}",
        f.a, f.b, f.f0, f.r2
    );
    let theory_label = format!("theory (A.6): A {ta:.3} N, B {tb:.4} m/s, F0 {tf0:.2} N");
    left.push(Trace {
        label: fit_label.clone(),
        xy: hyperbola(f.a, f.b, f.f0, 300),
        color: RGBColor(214, 39, 40),
        style: Style::Solid(3),
    });
    left.push(Trace {
        label: theory_label.clone(),
        xy: hyperbola(ta, tb, tf0, 300),
        color: BLACK,
        style: Style::Dashed(2),
    });
    left.push(Trace {
        label: format!("rat gastrocnemius (Table 1): A {RAT_A} N, B {RAT_B} m/s"),
        xy: hyperbola(RAT_A, RAT_B, RAT_F_MAX, 300),
        color: GREY,
        style: Style::Dotted,
    });
    let fmax = tf0.max(f.f0);
    right.push(Trace {
        label: "fit - theory".into(),
        xy: (0..=300)
            .map(|k| fmax * k as f64 / 300.0)
            .map(|fc| {
                (
                    fc,
                    1e3 * (hill_velocity(fc, f.f0, f.a, f.b) - hill_velocity(fc, tf0, ta, tb)),
                )
            })
            .collect(),
        color: RGBColor(214, 39, 40),
        style: Style::Solid(3),
    });
    right.push(Trace {
        label: "theory (A.6): 0".into(),
        xy: vec![(0.0, 0.0), (fmax, 0.0)],
        color: BLACK,
        style: Style::Dashed(2),
    });
    let plots = [
        Plot {
            title: format!(
                "F_CE over shortening velocity, {} forces x {N_REPS} trials",
                N_FORCES
            ),
            x_label: "shortening velocity -v_CE [m/s]".into(),
            y_label: "F_CE [N]".into(),
            traces: left,
            ..Plot::default()
        },
        Plot {
            title: "velocity residual from the theory hyperbola".into(),
            x_label: "F_CE [N]".into(),
            y_label: "v_CE - v_theory(F_CE) [mm/s]".into(),
            traces: right,
            ..Plot::default()
        },
    ];
    let layout = Layout {
        title: format!(
            "E3 (Fig. 3a): quick releases on the motor-disc rig, activation 1, release at {} s, read at {} s",
            super::e3::T_QR,
            super::e3::T_EVAL
        ),
        rows: 1,
        cols: 2,
        panel: (1250, 780),
        legend_width: 470,
    };
    plot::write(out, "e3_fig3a", &layout, &plots)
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
