//! Fig. 4 of E5 in the paper's layout, over the [`LONG_STOP`] s runs (docs/figures.md):
//!
//! - `fig4_beta_grid`: rows ramp / 1 Hz / 0.1 Hz, columns no feedback / P / PID; each panel beta
//!   of both actuators with the foot angle alpha (and, without feedback, the torque generator from
//!   a small tilt: from exactly upright it never moves). Every trace runs to its end; a run that
//!   topples (|theta| = 30 deg ends it) ends in a cross. The 1 Hz row draws the trace pale and its
//!   envelope over the forcing periods dark.
//! - `fig4_1hz_zoom`: the 1 Hz runs at full resolution over the first and the last
//!   [`ZOOM`] s.
//! - `fig4_torque_stim`: per perturbation a row of the joint torque of both actuators and a row of
//!   the muscle pair's stimulations.

use super::{CaseResult, MODES, PERTURBATIONS, TILT_DEG};
use crate::outcome::LONG_STOP;
use crate::plot::{self, envelope, pale, thin, Layout, Plot, Style, Trace, COLORS};
use crate::stance::{Actuator, Calibration};
use anyhow::Result;
use plotters::style::RGBColor;
use std::path::Path;

/// Every EVERY-th sample of the 1 ms traces is drawn as a line (20 ms).
const EVERY: usize = 20;
/// Length of the windows of `fig4_1hz_zoom` (s): five periods of the 1 Hz forcing.
pub const ZOOM: f64 = 5.0;
/// The forcing period of the 1 Hz perturbation (s), the window of its envelope.
const PERIOD_1HZ: f64 = 1.0;
const BLACK: RGBColor = RGBColor(0, 0, 0);
const FLEXOR: RGBColor = COLORS[2];
const EXTENSOR: RGBColor = COLORS[3];
/// The torque generator started from the tilt [`TILT_DEG`].
const TILT: RGBColor = COLORS[4];

/// The caption of the three figures for the report (file names and how to read them).
pub fn caption() -> String {
    format!(
        "Figures: `fig4_beta_grid.png` / `.svg` (the paper's Fig. 4: rows ramp / 1 Hz / 0.1 Hz, columns no feedback / \
         P / PID; beta of the torque generator (blue) and the muscle pair (red) with the foot angle alpha (black, \
         dashed) over the {LONG_STOP} s runs, a cross where a run topples; the 1 Hz row pale with its envelope over \
         1 s; without feedback also the torque generator from a {TILT_DEG} deg tilt), `fig4_1hz_zoom` (the 1 Hz \
         runs over their first and last {ZOOM} s) and `fig4_torque_stim` (joint torque and stimulations)."
    )
}

fn name(a: Actuator) -> &'static str {
    match a {
        Actuator::Torque => "torque generator",
        Actuator::Muscles => "muscle pair",
    }
}

fn color(a: Actuator) -> RGBColor {
    match a {
        Actuator::Torque => COLORS[0],
        Actuator::Muscles => COLORS[1],
    }
}

fn mode_title(mode: &str) -> &'static str {
    match mode {
        "P" => "P controller",
        "PID" => "PID controller",
        _ => "no feedback",
    }
}

/// The samples (t, y scale) of a trace.
fn xy(t: &[f64], y: &[f64], scale: f64) -> Vec<(f64, f64)> {
    t.iter().zip(y).map(|(t, y)| (*t, y * scale)).collect()
}

/// How a run ended, for its legend entry: the topple time, or its largest |y| (deg) over the run.
fn outcome(toppled: Option<f64>, beta: &[(f64, f64)]) -> String {
    match toppled {
        Some(t) => format!("toppled at {t:.1} s"),
        None => {
            let peak = beta.iter().fold(0.0_f64, |m, p| m.max(p.1.abs()));
            format!("up at {LONG_STOP} s, peak {peak:.2} deg")
        }
    }
}

/// The traces of one curve: a line of every [`EVERY`]-th sample, or (`env`) the samples pale and
/// the envelope over [`PERIOD_1HZ`] dark; `dashed` for the foot angle.
fn curve(label: String, xy: &[(f64, f64)], color: RGBColor, env: bool, dashed: bool) -> Vec<Trace> {
    let style = if dashed {
        Style::Dashed(2)
    } else {
        Style::Solid(2)
    };
    if !env {
        return vec![Trace {
            label,
            xy: thin(xy, EVERY),
            color,
            style,
        }];
    }
    let (up, lo) = envelope(xy, PERIOD_1HZ);
    let mut out = Vec::new();
    if !dashed {
        out.push(Trace {
            label: String::new(),
            xy: thin(xy, EVERY / 4),
            color: pale(color, 0.65),
            style: Style::Solid(1),
        });
    }
    out.push(Trace {
        label,
        xy: up,
        color,
        style,
    });
    out.push(Trace {
        label: String::new(),
        xy: lo,
        color,
        style,
    });
    out
}

/// The cross at the end of a toppled run.
fn topple_mark(xy: &[(f64, f64)], color: RGBColor) -> Option<Trace> {
    xy.last().map(|&p| Trace {
        label: String::new(),
        xy: vec![p],
        color,
        style: Style::Crosses(9),
    })
}

fn key_topple() -> Trace {
    Trace {
        label: "x: toppled (|theta| = 30 deg)".into(),
        xy: Vec::new(),
        color: BLACK,
        style: Style::Crosses(7),
    }
}

fn find<'a>(
    results: &'a [CaseResult],
    a: Actuator,
    mode: &str,
    pert: &str,
) -> Option<&'a CaseResult> {
    results
        .iter()
        .find(|r| r.actuator == a && r.mode == mode && r.perturbation == pert)
}

const ACTUATORS: [Actuator; 2] = [Actuator::Torque, Actuator::Muscles];

/// One panel of `fig4_beta_grid`.
fn beta_panel(
    results: &[CaseResult],
    tilt: Option<&crate::stance::Trace>,
    mode: &str,
    pert: &str,
) -> Plot {
    let deg = 1.0_f64.to_degrees();
    let env = pert == "1 Hz";
    let (mut traces, mut marks) = (Vec::new(), Vec::new());
    let mut alpha = None;
    for a in ACTUATORS {
        let Some(r) = find(results, a, mode, pert) else {
            continue;
        };
        let l = &r.long;
        let b = xy(&l.t, &l.beta, deg);
        let label = if a == Actuator::Torque && mode == "none" {
            format!("{}: exactly upright, theta = 0", name(a))
        } else {
            format!("{}: {}", name(a), outcome(l.toppled_at, &b))
        };
        traces.extend(curve(label, &b, color(a), env, false));
        if l.toppled_at.is_some() {
            marks.extend(topple_mark(&b, color(a)));
        }
        if alpha.is_none() || l.t.len() > alpha.as_ref().map_or(0, Vec::len) {
            alpha = Some(xy(&l.t, &l.alpha, deg));
        }
    }
    if let Some(tr) = tilt {
        let b = xy(&tr.t, &tr.beta, deg);
        let label = format!(
            "torque, {TILT_DEG} deg tilt: {}",
            outcome(tr.toppled_at, &b)
        );
        traces.extend(curve(label, &b, TILT, env, false));
        if tr.toppled_at.is_some() {
            marks.extend(topple_mark(&b, TILT));
        }
    }
    if let Some(al) = alpha {
        traces.extend(curve("foot angle alpha".into(), &al, BLACK, env, true));
    }
    if !marks.is_empty() {
        traces.extend(marks);
        traces.push(key_topple());
    }
    Plot {
        title: format!("{pert}, {}", mode_title(mode)),
        x_label: "t [s]".into(),
        y_label: "beta, alpha [deg]".into(),
        traces,
        x_range: Some((0.0, LONG_STOP)),
        y_range: None,
    }
}

/// One panel of `fig4_1hz_zoom`: the window [t0, t0 + ZOOM] of the 1 Hz runs at 5 ms.
fn zoom_panel(results: &[CaseResult], mode: &str, t0: f64) -> Plot {
    let deg = 1.0_f64.to_degrees();
    let inside = |xy: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
        let w: Vec<_> = xy
            .into_iter()
            .filter(|p| p.0 >= t0 - 1e-9 && p.0 <= t0 + ZOOM + 1e-9)
            .collect();
        thin(&w, 5)
    };
    let (mut traces, mut marks) = (Vec::new(), Vec::new());
    let mut alpha = Vec::new();
    for a in ACTUATORS {
        let Some(r) = find(results, a, mode, "1 Hz") else {
            continue;
        };
        let l = &r.long;
        let all = xy(&l.t, &l.beta, deg);
        let b = inside(all.clone());
        let state = match l.toppled_at {
            Some(t) if t < t0 => format!("toppled at {t:.1} s, before"),
            Some(t) if t <= t0 + ZOOM => format!("toppled at {t:.1} s"),
            _ if a == Actuator::Torque && mode == "none" => "exactly upright, theta = 0".into(),
            _ => {
                let peak = b.iter().fold(0.0_f64, |m, p| m.max(p.1.abs()));
                format!("peak {peak:.2} deg here")
            }
        };
        if l.toppled_at.is_some_and(|t| t <= t0 + ZOOM && t >= t0) {
            marks.extend(topple_mark(&b, color(a)));
        }
        traces.push(Trace {
            label: format!("{}: {state}", name(a)),
            xy: b,
            color: color(a),
            style: Style::Solid(2),
        });
        let al = inside(xy(&l.t, &l.alpha, deg));
        if al.len() > alpha.len() {
            alpha = al;
        }
    }
    traces.push(Trace {
        label: "foot angle alpha".into(),
        xy: alpha,
        color: BLACK,
        style: Style::Dashed(2),
    });
    if !marks.is_empty() {
        traces.extend(marks);
        traces.push(key_topple());
    }
    Plot {
        title: format!("1 Hz, {}, t = {t0}-{} s", mode_title(mode), t0 + ZOOM),
        x_label: "t [s]".into(),
        y_label: "beta, alpha [deg]".into(),
        traces,
        x_range: Some((t0, t0 + ZOOM)),
        y_range: None,
    }
}

/// The torque and the stimulation panel of one perturbation and controller.
fn torque_stim_panels(results: &[CaseResult], mode: &str, pert: &str) -> [Plot; 2] {
    let env = pert == "1 Hz";
    let (mut torque, mut stim, mut marks) = (Vec::new(), Vec::new(), Vec::new());
    for a in ACTUATORS {
        let Some(r) = find(results, a, mode, pert) else {
            continue;
        };
        let l = &r.long;
        let tq = xy(&l.t, &l.torque, 1.0);
        let what = match a {
            Actuator::Torque => "torque generator tau",
            Actuator::Muscles => "muscles r (F_flex - F_ext)",
        };
        torque.extend(curve(what.into(), &tq, color(a), env, false));
        if l.toppled_at.is_some() {
            marks.extend(topple_mark(&tq, color(a)));
        }
        if a == Actuator::Muscles {
            for (label, u, c) in [
                ("u flexor", &l.u_flexor, FLEXOR),
                ("u extensor", &l.u_extensor, EXTENSOR),
            ] {
                let u = xy(&l.t, u, 1.0);
                stim.extend(curve(label.into(), &u, c, env, false));
                if l.toppled_at.is_some() {
                    stim.extend(topple_mark(&u, c));
                }
            }
        }
    }
    if !marks.is_empty() {
        torque.extend(marks);
        torque.push(key_topple());
    }
    if stim.iter().any(|t| t.style == Style::Crosses(9)) {
        stim.push(key_topple());
    }
    let title = format!("{pert}, {}", mode_title(mode));
    [
        Plot {
            title: format!("{title}: joint torque"),
            x_label: "t [s]".into(),
            y_label: "torque [N m]".into(),
            traces: torque,
            x_range: Some((0.0, LONG_STOP)),
            y_range: None,
        },
        Plot {
            title: format!("{title}: muscle stimulation"),
            x_label: "t [s]".into(),
            y_label: "u [1]".into(),
            traces: stim,
            x_range: Some((0.0, LONG_STOP)),
            y_range: None,
        },
    ]
}

/// The title lines shared by the three figures: the runs and the gains.
fn title(first: &str, cal: &Calibration) -> String {
    format!(
        "{first}\n\
         delay 0.1 s, {LONG_STOP} s runs, E5 calibration r = {} m, u0 = {}, stim_gain = {:.4}; \
         P: torque Kp 500 N m/rad, muscles Kp 1/rad x stim_gain; PID: torque Kp, Ki, Kd 500, 50, 500, \
         muscles 1, 0.3, 0.3 x stim_gain",
        cal.r_moment, cal.u0, cal.stim_gain
    )
}

/// Write `fig4_beta_grid`, `fig4_1hz_zoom` and `fig4_torque_stim` (PNG and SVG).
pub fn write(
    out: &Path,
    results: &[CaseResult],
    tilts: &[crate::stance::Trace],
    cal: &Calibration,
) -> Result<()> {
    let mut grid = Vec::new();
    let mut ts = Vec::new();
    for (pi, (_, pert)) in PERTURBATIONS.iter().enumerate() {
        let mut stim_row = Vec::new();
        for (_, mode, _) in MODES {
            let tilt = if mode == "none" { tilts.get(pi) } else { None };
            grid.push(beta_panel(results, tilt, mode, pert));
            let [tq, st] = torque_stim_panels(results, mode, pert);
            ts.push(tq);
            stim_row.push(st);
        }
        ts.extend(stim_row);
    }
    let layout = |rows, first: &str| Layout {
        title: title(first, cal),
        rows,
        cols: 3,
        panel: (1040, 500),
        legend_width: 340,
    };
    plot::write(
        out,
        "fig4_beta_grid",
        &Layout {
            title: format!(
                "{}\nrows: perturbation of the foot; columns: controller; a cross ends a run that toppled; \
                 1 Hz: pale the trace, dark its envelope over each 1 s period (zoom: fig4_1hz_zoom)",
                title(
                    "Fig. 4: pendulum angle beta of the torque generator (blue) and the muscle pair (red), foot angle alpha (black, dashed)",
                    cal
                )
            ),
            ..layout(3, "")
        },
        &grid,
    )?;
    let mut zoom: Vec<Plot> = MODES
        .iter()
        .map(|(_, m, _)| zoom_panel(results, m, 0.0))
        .collect();
    zoom.extend(
        MODES
            .iter()
            .map(|(_, m, _)| zoom_panel(results, m, LONG_STOP - ZOOM)),
    );
    plot::write(
        out,
        "fig4_1hz_zoom",
        &layout(
            2,
            &format!(
                "Fig. 4, 1 Hz row zoomed: beta of the torque generator (blue) and the muscle pair (red), \
                 foot angle alpha (black, dashed), the first and the last {ZOOM} s"
            ),
        ),
        &zoom,
    )?;
    plot::write(
        out,
        "fig4_torque_stim",
        &Layout {
            panel: (1040, 420),
            ..layout(
                6,
                "Fig. 4, actuation: joint torque of both actuators and the stimulations of the muscle pair \
                 (per perturbation a torque row and a stimulation row; a cross ends a toppled run)",
            )
        },
        &ts,
    )
}
