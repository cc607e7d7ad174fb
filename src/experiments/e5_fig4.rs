//! Fig. 4 of E5: columns ramp / 1 Hz / 0.1 Hz; per controller (none, P, PID) three rows: beta of
//! both actuators with the foot angle alpha, the joint torque of both actuators, and the
//! stimulations of the muscle pair, over the long runs; the torque generator without feedback
//! also from a small tilt (it never moves from exactly upright).

use super::e5::{CaseResult, MODES, PERTURBATIONS, TILT_DEG};
use crate::figure::{self, clip, Layout, Plot, Style};
use crate::outcome::LONG_STOP;
use crate::plot::COLORS;
use crate::stance::{Actuator, Calibration, Trace};
use anyhow::Result;
use plotters::style::RGBColor;
use std::path::Path;

/// beta beyond this (deg) leaves the panel (the pendulum topples at |theta| = 30 deg).
const BETA_LIMIT: f64 = 12.0;
/// Every EVERY-th sample of the 1 ms traces is plotted (20 ms: 50 points per 1 Hz period).
const EVERY: usize = 20;
const GREY: RGBColor = RGBColor(120, 120, 120);

fn gains(mode: &str, cal: &Calibration) -> String {
    match mode {
        "P" => format!(
            "torque Kp 500 N m/rad; muscles Kp 1/rad x stim_gain {:.3}",
            cal.stim_gain
        ),
        "PID" => format!(
            "torque Kp, Ki, Kd 500, 50, 500; muscles 1, 0.3, 0.3 x {:.3}",
            cal.stim_gain
        ),
        _ => format!("no feedback; muscles u0 = {}", cal.u0),
    }
}

fn toppled(t: Option<f64>) -> String {
    t.map_or(String::new(), |t| format!(" (toppled {t:.1} s)"))
}

/// The samples of `y` against `t` up to the index `end`.
fn xy(t: &[f64], y: &[f64], end: usize, scale: f64) -> Vec<(f64, f64)> {
    t.iter()
        .zip(y)
        .take(end)
        .step_by(EVERY)
        .map(|(t, y)| (*t, y * scale))
        .collect()
}

/// Index where |beta| first exceeds the panel's limit (the other rows end there too).
fn end_of(beta: &[f64]) -> usize {
    beta.iter()
        .position(|b| b.to_degrees().abs() > BETA_LIMIT)
        .map_or(beta.len(), |k| k + 1)
}

/// Write `fig4_beta_grid.png` / `.svg`.
pub fn write(out: &Path, results: &[CaseResult], tilts: &[Trace], cal: &Calibration) -> Result<()> {
    let deg = 1.0_f64.to_degrees();
    let mut panels = Vec::new();
    for (_, mname, _) in MODES {
        let mut rows: [Vec<Plot>; 3] = Default::default();
        for (pi, (_, pname)) in PERTURBATIONS.iter().enumerate() {
            let get = |a: Actuator| {
                results
                    .iter()
                    .find(|r| r.actuator == a && r.mode == mname && r.perturbation == *pname)
            };
            let mut beta = Vec::new();
            let mut torque = Vec::new();
            let mut stim = Vec::new();
            let mut alpha_done = false;
            for (i, a) in [Actuator::Torque, Actuator::Muscles]
                .into_iter()
                .enumerate()
            {
                let Some(r) = get(a) else { continue };
                let l = &r.long;
                let end = end_of(&l.beta);
                let upright = if a == Actuator::Torque && mname == "none" {
                    ", exactly upright"
                } else {
                    ""
                };
                beta.push(figure::Trace {
                    label: format!("{a:?}{upright}{}", toppled(l.toppled_at)),
                    xy: clip(xy(&l.t, &l.beta, l.t.len(), deg), BETA_LIMIT),
                    color: COLORS[i],
                    style: Style::Solid(2),
                });
                if !alpha_done {
                    beta.push(figure::Trace {
                        label: "foot angle alpha".into(),
                        xy: xy(&l.t, &l.alpha, l.t.len(), deg),
                        color: GREY,
                        style: Style::Solid(1),
                    });
                    alpha_done = true;
                }
                torque.push(figure::Trace {
                    label: match a {
                        Actuator::Torque => "torque generator tau".into(),
                        Actuator::Muscles => "muscles r (F_flex - F_ext)".into(),
                    },
                    xy: xy(&l.t, &l.torque, end, 1.0),
                    color: COLORS[i],
                    style: Style::Solid(2),
                });
                if a == Actuator::Muscles {
                    stim.push(figure::Trace {
                        label: "u flexor".into(),
                        xy: xy(&l.t, &l.u_flexor, end, 1.0),
                        color: COLORS[2],
                        style: Style::Solid(2),
                    });
                    stim.push(figure::Trace {
                        label: "u extensor".into(),
                        xy: xy(&l.t, &l.u_extensor, end, 1.0),
                        color: COLORS[3],
                        style: Style::Solid(2),
                    });
                }
            }
            if mname == "none" {
                if let Some(tr) = tilts.get(pi) {
                    beta.push(figure::Trace {
                        label: format!("Torque, {TILT_DEG} deg tilt{}", toppled(tr.toppled_at)),
                        xy: clip(xy(&tr.t, &tr.beta, tr.t.len(), deg), BETA_LIMIT),
                        color: COLORS[4],
                        style: Style::Solid(2),
                    });
                }
            }
            let title = |what: &str| format!("{mname} / {pname}: {what}");
            rows[0].push(Plot {
                title: title(&gains(mname, cal)),
                x_label: "t [s]".into(),
                y_label: "beta, alpha [deg]".into(),
                traces: beta,
                x_range: Some((0.0, LONG_STOP)),
                y_range: None,
            });
            rows[1].push(Plot {
                title: title("joint torque"),
                x_label: "t [s]".into(),
                y_label: "torque [N m]".into(),
                traces: torque,
                x_range: Some((0.0, LONG_STOP)),
                y_range: None,
            });
            rows[2].push(Plot {
                title: title("stimulation (muscle pair)"),
                x_label: "t [s]".into(),
                y_label: "u [1]".into(),
                traces: stim,
                x_range: Some((0.0, LONG_STOP)),
                y_range: None,
            });
        }
        for r in rows {
            panels.extend(r);
        }
    }
    let layout = Layout {
        rows: 9,
        cols: 3,
        panel: (560 + 270, 250),
        legend_width: 270,
        title: format!(
            "Fig. 4: stance with torque generator and muscle pair, delay 0.1 s, {LONG_STOP} s \
             (r = {} m, u0 = {}, stim_gain = {:.4}); beta beyond {BETA_LIMIT} deg leaves the panel",
            cal.r_moment, cal.u0, cal.stim_gain
        ),
    };
    figure::write(out, "fig4_beta_grid", &layout, &panels)
}
