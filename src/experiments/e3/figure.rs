//! Fig. 3a of E3 for reading (`e3_fig3a`): the rig's quick releases, drawn with
//! [`crate::plot`] (legends beside the panels).

use super::{E3, N_FORCES, N_REPS, RAT_A, RAT_B, RAT_F_MAX, T_EVAL, T_QR};
use crate::experiments::figures::{hyperbola, BLACK, GREY};
use crate::plot::{self, sequential, Layout, Plot, Style, Trace};
use anyhow::Result;
use hill_physics::ce::hill_velocity;
use plotters::style::RGBColor;
use std::path::Path;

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
            T_QR,
            T_EVAL
        ),
        rows: 1,
        cols: 2,
        panel: (1250, 780),
        legend_width: 470,
    };
    plot::write(out, "e3_fig3a", &layout, &plots)
}
