//! The feedback delay swept from 0 to 0.3 s (E5; the paper: the muscle "copes better with the
//! 0.1 s delay"), from the linear analysis ([`crate::stability::delay`]), with simulated spot
//! checks through the FMUs.
//!
//! Per actuator and controller: the fraction of stable gains in the E6 gain ranges
//! (`experiments/e6_gains_*.json`; coarse: P every 2nd Kp of the file, PID every 5th Kp x every
//! 5th Kd with the paper's Ki) at each delay of [`delays`], the largest grid delay with a stable
//! gain, and the critical delay of the paper's gains (bisected to 1e-5 s). Collocation N = 12
//! (against N = 24 the verdicts agree, `stability::delay` tests). Spot checks: the paper's gains
//! at half their critical delay and 0.05 s beyond it, ramp, [`LONG_STOP`] s through the FMUs.

use super::experiment_path;
use super::verdict::pendulum_of;
use super::STEP;
use crate::master::{Loaded, Prepared, Value};
use crate::outcome::{classify_times, Status, LONG_STOP};
use crate::output::{write_atomic, Csv};
use crate::plot::{self, Layout, Plot, Style, Trace, COLORS};
use crate::stability::delay::{controller, critical_delay, is_stable, Plant};
use crate::stability::Options;
use crate::stance::{paper_controller, Actuator, Calibration};
use anyhow::{anyhow, Result};
use hill_physics::delay_pid::ControllerMode;
use hill_physics::muscle::MuscleParams;
use hill_physics::pendulum::Perturbation;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

/// The delays of the sweep: 0, 0.025, ..., 0.3 s.
pub fn delays() -> Vec<f64> {
    (0..=12).map(|k| 0.025 * k as f64).collect()
}

/// [`delays`] in words.
pub const DELAYS: &str = "0, 0.025, ..., 0.3 s";

/// The collocation of the sweep.
pub fn options() -> Options {
    Options {
        collocation: 12,
        ..Options::at_step(STEP)
    }
}

const LOOPS: [(Actuator, ControllerMode, &str); 4] = [
    (Actuator::Torque, ControllerMode::P, "P"),
    (Actuator::Torque, ControllerMode::Pid, "PID"),
    (Actuator::Muscles, ControllerMode::P, "P"),
    (Actuator::Muscles, ControllerMode::Pid, "PID"),
];

/// Every `stride`-th value of the sweep variable `name` of an E6 gain file.
fn range(root: &Path, file: &str, name: &str, stride: usize) -> Result<Vec<f64>> {
    let loaded = Loaded::from_file(&root.join("experiments").join(file))?;
    let values = loaded
        .exp
        .sweep
        .get(name)
        .ok_or_else(|| anyhow!("{file} sweeps no {name}"))?;
    Ok(values
        .iter()
        .step_by(stride)
        .filter_map(|v| match v {
            Value::Number(x) => Some(*x),
            Value::Bool(_) => None,
        })
        .collect())
}

/// One job of the sweep's parallel map: a gain cell (loop, delay index, Kp, Kd) or the paper's
/// gains (loop, delay index).
#[derive(Debug, Clone, Copy)]
enum Job {
    Cell(usize, usize, f64, f64),
    Paper(usize, usize),
}

/// What a [`Job`] gives: the cell's verdict, or the paper's gains' rightmost real part.
#[derive(Debug, Clone, Copy)]
enum Done {
    Stable(bool),
    Paper(f64),
}

/// One row of the sweep.
#[derive(Debug, Clone, Copy)]
struct Row {
    loop_: usize,
    delay: f64,
    stable: usize,
    points: usize,
    /// Rightmost real part at the paper's gains (worst muscle branch).
    paper: f64,
}

/// What the claims take from the sweep: per loop of [`LOOPS`] (torque P, torque PID, muscle P,
/// muscle PID) the critical delay of the paper's gains and the share of stable gains at 0.1 s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    pub critical: [Option<f64>; 4],
    pub share_at_0_1: [f64; 4],
}

/// A critical delay at the sweep's last delay is censored: the loop is stable there, the
/// critical delay is at least that.
pub fn censored(x: Option<f64>) -> bool {
    x.is_some_and(|d| d >= delays().last().copied().unwrap_or(f64::INFINITY) - 1e-12)
}

/// A critical delay in words: "none" (stable at no delay of the sweep), ">= 0.3" (censored at
/// the sweep's edge) or the value.
pub fn critical_text(x: Option<f64>) -> String {
    match x {
        None => "none".into(),
        Some(d) if censored(x) => format!(">= {d:.3} (censored: the sweep's edge)"),
        Some(d) => format!("{d:.4}"),
    }
}

/// Run the sweep, write `e5_delay_sweep.csv`, `e5_delay_critical.csv` and `fig5_delay_sweep`;
/// returns the report's paragraph and the [`Summary`].
pub fn run(
    root: &Path,
    fmu_dir: &Path,
    out: &Path,
    cal: &Calibration,
) -> Result<(String, Summary)> {
    let pend = pendulum_of(cal);
    let m = MuscleParams::default();
    let opt = options();
    let kp = |a: Actuator, stride| match a {
        Actuator::Torque => range(root, "e6_gains_torque.json", "ctrl.Kp", stride),
        Actuator::Muscles => range(root, "e6_gains_muscles.json", "ctrl.Kp", stride),
    };
    let kd = |a: Actuator| match a {
        Actuator::Torque => range(root, "e6_gains_torque.json", "ctrl.Kd", 5),
        Actuator::Muscles => range(root, "e6_gains_muscles.json", "ctrl.Kd", 5),
    };
    let plant = |a: Actuator| match a {
        Actuator::Torque => Plant::Torque(&pend),
        Actuator::Muscles => Plant::Muscles(&pend, &m),
    };
    let ds = delays();
    let mut grids = Vec::new();
    for &(a, mode, _) in &LOOPS {
        grids.push(if mode == ControllerMode::P {
            (kp(a, 2)?, Vec::new())
        } else {
            (kp(a, 5)?, kd(a)?)
        });
    }
    // Every gain cell of every (loop, delay) and the paper's gains there in one parallel map (the
    // muscle loops first; no wait for the slowest cell of each delay), counted per (loop, delay)
    // as `stability::delay::stable_fraction` counts its cells.
    let mut jobs = Vec::new();
    for li in (0..LOOPS.len()).rev() {
        let (kps, kds) = &grids[li];
        for di in 0..ds.len() {
            jobs.push(Job::Paper(li, di));
            if LOOPS[li].1 == ControllerMode::P {
                jobs.extend(kps.iter().map(|&p| Job::Cell(li, di, p, 0.0)));
            } else {
                for &p in kps {
                    jobs.extend(kds.iter().map(|&d| Job::Cell(li, di, p, d)));
                }
            }
        }
    }
    let done = crate::par::map(&jobs, |job| -> Result<Done> {
        match *job {
            Job::Cell(li, di, p, d) => {
                let (a, mode, _) = LOOPS[li];
                let base = paper_controller(a, mode, 0.1, cal);
                let c = controller(&base, mode, ds[di], p, d);
                Ok(Done::Stable(is_stable(plant(a), &c, &opt)?))
            }
            Job::Paper(li, di) => {
                let (a, mode, _) = LOOPS[li];
                Ok(Done::Paper(
                    super::verdict::linear(a, mode, cal, ds[di])?.abscissa,
                ))
            }
        }
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?;
    let mut rows = Vec::new();
    for li in 0..LOOPS.len() {
        for (di, &d) in ds.iter().enumerate() {
            let mut row = Row {
                loop_: li,
                delay: d,
                stable: 0,
                points: 0,
                paper: f64::NAN,
            };
            for (job, r) in jobs.iter().zip(&done) {
                match (*job, *r) {
                    (Job::Cell(l, k, _, _), Done::Stable(s)) if (l, k) == (li, di) => {
                        row.points += 1;
                        row.stable += usize::from(s);
                    }
                    (Job::Paper(l, k), Done::Paper(x)) if (l, k) == (li, di) => row.paper = x,
                    _ => {}
                }
            }
            rows.push(row);
        }
    }
    let mut csv = Csv::new(&[
        "actuator",
        "controller",
        "delay_s",
        "stable_points",
        "points",
        "stable_fraction",
        "paper_gains_rightmost_re",
    ]);
    for r in &rows {
        let (a, _, name) = LOOPS[r.loop_];
        csv.row(&[
            format!("{a:?}"),
            name.into(),
            format!("{:.3}", r.delay),
            r.stable.to_string(),
            r.points.to_string(),
            format!("{:.4}", r.stable as f64 / r.points.max(1) as f64),
            format!("{:.6}", r.paper),
        ]);
    }
    write_atomic(out, "e5_delay_sweep.csv", &csv.into_bytes())?;
    // Critical delays (the four loops' bisections in parallel).
    let papers = crate::par::map(&LOOPS, |&(a, mode, _)| {
        critical_delay(&ds, |d| {
            is_stable(plant(a), &paper_controller(a, mode, d, cal), &opt)
        })
    });
    let mut crit = Vec::new();
    for (li, paper) in papers.into_iter().enumerate() {
        let any = rows
            .iter()
            .filter(|r| r.loop_ == li && r.stable > 0)
            .map(|r| r.delay)
            .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.max(d))));
        crit.push((any, paper?));
    }
    let mut ccsv = Csv::new(&[
        "actuator",
        "controller",
        "largest_grid_delay_with_a_stable_gain_s",
        "largest_grid_delay_censored",
        "paper_gains_critical_delay_s",
        "paper_gains_critical_delay_censored",
    ]);
    let fmt = |x: Option<f64>| x.map_or("none".to_string(), |d| format!("{d:.4}"));
    for (li, (any, paper)) in crit.iter().enumerate() {
        let (a, _, name) = LOOPS[li];
        ccsv.row(&[
            format!("{a:?}"),
            name.into(),
            fmt(*any),
            censored(*any).to_string(),
            fmt(*paper),
            censored(*paper).to_string(),
        ]);
    }
    write_atomic(out, "e5_delay_critical.csv", &ccsv.into_bytes())?;
    let spots = spot_checks(root, fmu_dir, cal, &crit)?;
    figure(out, &rows)?;
    // The paragraph.
    let frac = |li: usize, d: f64| {
        rows.iter()
            .find(|r| r.loop_ == li && (r.delay - d).abs() < 1e-9)
            .map_or(f64::NAN, |r| {
                100.0 * r.stable as f64 / r.points.max(1) as f64
            })
    };
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## The delay (E5): \"copes better with the 0.1 s delay\"\n\n\
         The loops of E5 linearized at the upright with the feedback delay swept over {DELAYS} \
         (`src/stability/delay.rs`, collocation N = {}): the share of stable gains in the E6 gain ranges (coarse grids: \
         P {} Kp values, Kd = 0; PID {} x {} Kp x Kd values with the paper's Ki; torque Kp 0-2000 N m/rad, Kd 0-1000 N m s/rad; \
         muscles Kp 0-4 /rad, Kd 0-2 s/rad through stim_gain {:.4}), the largest grid delay with a stable gain, and the critical \
         delay of the paper's gains. CSV: `e5_delay_sweep.csv`, `e5_delay_critical.csv`; figure `fig5_delay_sweep.png` / `.svg`.\n",
        opt.collocation,
        grids[0].0.len(),
        grids[1].0.len(),
        grids[1].1.len(),
        cal.stim_gain
    );
    let _ = writeln!(
        md,
        "| actuator | controller | stable gains at 0 / 0.1 / 0.2 / 0.3 s | largest grid delay with a stable gain [s] | critical delay of the paper's gains [s] |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|");
    for (li, (any, paper)) in crit.iter().enumerate() {
        let (a, _, name) = LOOPS[li];
        let _ = writeln!(
            md,
            "| {a:?} | {name} | {:.0} % / {:.0} % / {:.0} % / {:.0} % | {} | {} |",
            frac(li, 0.0),
            frac(li, 0.1),
            frac(li, 0.2),
            frac(li, 0.3),
            critical_text(*any),
            critical_text(*paper)
        );
    }
    let pick = |li: usize| crit[li].1.unwrap_or(0.0);
    let upto = |x: Option<f64>| {
        x.map_or(
            "stable at no delay of the sweep (at 0 s marginal, Re s = 0)".to_string(),
            |d| format!("stable up to {d:.3} s"),
        )
    };
    let _ = writeln!(
        md,
        "\nAt 0.1 s: with P the torque generator has no stable gain ({:.0} %; the delayed P loop J theta'' = m g h theta - Kp theta(t - tau) is unstable for every tau > 0), the muscle pair {:.0} % of its Kp range; with PID the torque generator {:.0} %, the muscle pair {:.0} % of the Kp x Kd range. The paper's gains stay stable up to {:.3} s (torque PID) and {:.3} s (muscle PID); the paper's P gains: torque {}, muscles {}. {}\n",
        frac(0, 0.1),
        frac(2, 0.1),
        frac(1, 0.1),
        frac(3, 0.1),
        pick(1),
        pick(3),
        upto(crit[0].1),
        upto(crit[2].1),
        verdict_sentence(frac(2, 0.1), frac(0, 0.1), frac(3, 0.1), frac(1, 0.1))
    );
    let _ = writeln!(
        md,
        "For the muscle pair Kp = 0 (no feedback) is stable at every delay (the muscles alone are stiffer than gravity at the \
         calibration), so its stable share at long delays is the low-gain end of the range; the torque generator has no such end \
         (Kp < m g h is unstable for any delay).\n"
    );
    md.push_str(&spots);
    let summary = Summary {
        critical: [crit[0].1, crit[1].1, crit[2].1, crit[3].1],
        share_at_0_1: [
            frac(0, 0.1) / 100.0,
            frac(1, 0.1) / 100.0,
            frac(2, 0.1) / 100.0,
            frac(3, 0.1) / 100.0,
        ],
    };
    Ok((md, summary))
}

fn verdict_sentence(mp: f64, tp: f64, mpid: f64, tpid: f64) -> String {
    let word = |m: f64, t: f64| {
        if m > t {
            "larger"
        } else if m < t {
            "smaller"
        } else {
            "the same"
        }
    };
    format!(
        "By the share of stable gains at 0.1 s the muscle pair copes better with the delay with P ({} share) and {} with PID ({} share).",
        word(mp, tp),
        if mpid > tpid { "also" } else { "not" },
        word(mpid, tpid)
    )
}

/// The simulated spot checks: the paper's gains of each loop at half its critical delay and
/// 0.05 s beyond it (within 0 ... 0.3 s), ramp, through the FMUs; a Markdown table.
fn spot_checks(
    root: &Path,
    fmu_dir: &Path,
    cal: &Calibration,
    crit: &[(Option<f64>, Option<f64>)],
) -> Result<String> {
    let mut jobs = Vec::new();
    for (li, &(_, paper)) in crit.iter().enumerate() {
        if let Some(dc) = paper {
            for d in [0.5 * dc, dc + 0.05] {
                if d > 0.0 && d <= 0.3 {
                    jobs.push((li, d));
                }
            }
        }
    }
    let preps = [Actuator::Torque, Actuator::Muscles]
        .iter()
        .map(|&a| {
            let mut loaded = Loaded::from_file(&experiment_path(root, a))?;
            loaded.exp.stop = LONG_STOP;
            Prepared::new(loaded, fmu_dir)
        })
        .collect::<Result<Vec<_>>>()?;
    let results = crate::par::map(&jobs, |&(li, d)| -> Result<(bool, Status, Option<f64>)> {
        let (a, mode, _) = LOOPS[li];
        let c = paper_controller(a, mode, d, cal);
        let code = match mode {
            ControllerMode::P => 1.0,
            _ => 2.0,
        };
        let mut set = BTreeMap::new();
        for (k, v) in [
            ("ctrl.controller", code),
            ("ctrl.Kp", c.kp),
            ("ctrl.Ki", c.ki),
            ("ctrl.Kd", c.kd),
            ("ctrl.delay", d),
            (
                "pendulum.perturbation",
                f64::from(Perturbation::Ramp.code()),
            ),
        ] {
            set.insert(k.to_string(), Value::Number(v));
        }
        let prep = &preps[usize::from(a == Actuator::Muscles)];
        let r = prep.run(&set)?;
        let beta = r
            .column("pendulum.beta")
            .ok_or_else(|| anyhow!("pendulum.beta not recorded"))?;
        let toppled = r.ended_early.as_ref().map(|(t, _)| *t);
        let s = classify_times(&r.times, &beta, toppled, Perturbation::Ramp);
        let lin = super::verdict::linear(a, mode, cal, d)?.stable();
        Ok((lin, s.status, s.toppled_at))
    });
    let mut md = String::new();
    let _ = writeln!(
        md,
        "Spot checks through the FMUs (paper's gains, ramp, {LONG_STOP} s, status as in E5; agreement \
         as in E6, `stability::e6agree::agrees`: a linearly unstable loop agrees unless it is \
         `upright`, a stable one unless it grows or topples):\n"
    );
    let _ = writeln!(
        md,
        "| actuator | controller | delay [s] | linear verdict | simulated | agree |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    let mut agree = 0;
    for (&(li, d), r) in jobs.iter().zip(results) {
        let (lin, status, toppled) = r?;
        let (a, _, name) = LOOPS[li];
        let same = crate::stability::e6agree::agrees(lin, status) == Some(true);
        agree += usize::from(same);
        let sim = toppled.map_or(status.as_str().to_string(), |t| {
            format!("toppled at {t:.2} s")
        });
        let _ = writeln!(
            md,
            "| {a:?} | {name} | {d:.4} | {} | {sim} | {} |",
            if lin { "stable" } else { "unstable" },
            if same { "yes" } else { "no" }
        );
    }
    let _ = writeln!(
        md,
        "\n{agree} of {} spot checks agree. A linearly unstable muscle loop whose run ends `upright` is the \
         force-velocity kink: the verdict takes the worst branch combination (both muscles concentric), while \
         the motion after the ramp runs mostly on the stable mixed branch (one muscle shortening, the other \
         lengthening); from a larger disturbance the same loop can grow (E5's status table gives the \
         runs of the paper's gains).\n",
        jobs.len()
    );
    Ok(md)
}

/// `fig5_delay_sweep`: the share of stable gains and the paper's gains' rightmost real part over
/// the delay.
fn figure(out: &Path, rows: &[Row]) -> Result<()> {
    let mut frac = Vec::new();
    let mut paper = Vec::new();
    for (li, &(a, _, name)) in LOOPS.iter().enumerate() {
        let of = |f: &dyn Fn(&Row) -> f64| -> Vec<(f64, f64)> {
            rows.iter()
                .filter(|r| r.loop_ == li)
                .map(|r| (r.delay, f(r)))
                .collect()
        };
        let label = format!("{a:?} {name}");
        frac.push(Trace {
            label: label.clone(),
            xy: of(&|r| 100.0 * r.stable as f64 / r.points.max(1) as f64),
            color: COLORS[li],
            style: Style::Solid(2),
        });
        paper.push(Trace {
            label,
            xy: of(&|r| r.paper.clamp(-2.0, 2.0)),
            color: COLORS[li],
            style: Style::Solid(2),
        });
    }
    let marker = |y0: f64, y1: f64| Trace {
        label: "delay 0.1 s (paper)".into(),
        xy: vec![(0.1, y0), (0.1, y1)],
        color: COLORS[5],
        style: Style::Solid(1),
    };
    frac.push(marker(0.0, 100.0));
    paper.push(marker(-2.0, 2.0));
    censored_marks(rows, &mut frac, &mut paper);
    paper.push(Trace {
        label: "Re s = 0".into(),
        xy: vec![(0.0, 0.0), (0.3, 0.0)],
        color: COLORS[5],
        style: Style::Solid(1),
    });
    let panels = [
        Plot {
            title: "stable share of the E6 gain range (rings: still stable at the sweep's edge)"
                .into(),
            x_label: "feedback delay [s]".into(),
            y_label: "stable gains [%]".into(),
            traces: frac,
            x_range: Some((0.0, 0.3)),
            y_range: Some((-2.0, 102.0)),
        },
        Plot {
            title: "paper's gains: rightmost root (rings: beyond +-2, drawn at the edge)".into(),
            x_label: "feedback delay [s]".into(),
            y_label: "Re s [1/s]".into(),
            traces: paper,
            x_range: Some((0.0, 0.3)),
            y_range: Some((-2.1, 2.1)),
        },
    ];
    let layout = Layout {
        rows: 1,
        cols: 2,
        panel: (800 + 420, 560),
        legend_width: 420,
        title: "Delay sweep: linear stability of the stance loops at the upright (E5 calibration)\n\
                a ring at 0.3 s: a stable gain remains at the sweep's last delay, so the largest stable delay is \
                at least 0.3 s (censored), not 0.3 s"
            .into(),
    };
    plot::write(out, "fig5_delay_sweep", &layout, &panels)
}

/// The censored values of `fig5_delay_sweep` as rings: the stable share at the last delay where
/// it is still above 0 (the largest stable delay lies beyond the sweep), and the paper's gains'
/// rightmost real parts outside the drawn +-2 1/s (at the edge).
fn censored_marks(rows: &[Row], frac: &mut Vec<Trace>, paper: &mut Vec<Trace>) {
    let last = rows
        .iter()
        .map(|r| r.delay)
        .fold(f64::NEG_INFINITY, f64::max);
    let d = (last * 1e3).round() / 1e3;
    let mut edge = Vec::new();
    let mut clipped = Vec::new();
    for (li, _) in LOOPS.iter().enumerate() {
        let of = rows.iter().filter(|r| r.loop_ == li);
        let e: Vec<_> = of
            .clone()
            .filter(|r| r.delay == last && r.stable > 0)
            .map(|r| (r.delay, 100.0 * r.stable as f64 / r.points.max(1) as f64))
            .collect();
        let c: Vec<_> = of
            .filter(|r| r.paper.abs() > 2.0)
            .map(|r| (r.delay, r.paper.clamp(-2.0, 2.0)))
            .collect();
        for (to, xy) in [(&mut edge, e), (&mut clipped, c)] {
            if !xy.is_empty() {
                to.push(Trace {
                    label: String::new(),
                    xy,
                    color: COLORS[li],
                    style: Style::Rings(7),
                });
            }
        }
    }
    for (to, rings, label) in [
        (
            frac,
            edge,
            format!("stable at {d} s: largest stable delay >= {d} s"),
        ),
        (paper, clipped, "|Re s| > 2 1/s, drawn at +-2".to_string()),
    ] {
        if !rings.is_empty() {
            to.extend(rings);
            to.push(Trace {
                label,
                xy: Vec::new(),
                color: COLORS[5],
                style: Style::Rings(7),
            });
        }
    }
}
