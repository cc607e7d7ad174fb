//! Claim 5 in the paper's sense as a search of the PID gain plane (E5): "using the PID controller,
//! solutions were only found where the direct torque controller performed better".
//!
//! The plane: torque-equivalent Kp 0 ... 2000 N m/rad (step 250) x Kd 0 ... 1000 N m s/rad (step
//! 125), the E6 gain ranges at every 5th value; the torque generator with the paper's Ki = 50, the
//! muscle pair with Kp / 500, Kd / 500 (the equal static loop gains of the calibration: muscle gain
//! x 500 = torque-equivalent gain) and the paper's Ki = 0.3. Each cell runs in-process for
//! [`super::super::claims::LONG_HORIZON`] s under the three perturbations: the torque generator in every
//! cell, the muscle pair where the torque generator stands under all three (`upright` or
//! `swaying` at 60 s; a cell where the torque generator topples or grows cannot have both
//! standing, so the muscle-only cells are not counted).
//! [`super::super::claims::GainSearch`] counts the classes.

use super::super::claims::{Cell, GainSearch, Run};
use super::{PERTURBATIONS, STEP};
use crate::outcome::Status;
use crate::output::Csv;
use crate::stance::{self, Actuator, Calibration};
use anyhow::Result;
use hill_physics::delay_pid::ControllerMode;
use std::fmt::Write;

/// The torque-equivalent gains of the plane: (Kp values, Kd values).
pub fn plane() -> (Vec<f64>, Vec<f64>) {
    (
        (0..=8).map(|k| 250.0 * k as f64).collect(),
        (0..=8).map(|k| 125.0 * k as f64).collect(),
    )
}

/// One searched cell: its gains and runs.
#[derive(Debug, Clone)]
pub struct Searched {
    pub kp: f64,
    pub kd: f64,
    pub cell: Cell,
    /// The statuses of the runs of `cell` (torque, muscles; per perturbation).
    pub torque_status: Vec<Status>,
    pub muscles_status: Vec<Status>,
}

fn setup(a: Actuator, cal: &Calibration, kp: f64, kd: f64, p: usize) -> stance::Setup {
    let mut s = stance::e5_setup(a, ControllerMode::Pid, PERTURBATIONS[p].0, cal);
    let scale = match a {
        Actuator::Torque => 1.0,
        Actuator::Muscles => 1.0 / 500.0,
    };
    s.controller.kp = kp * scale;
    s.controller.kd = kd * scale;
    s
}

fn run(s: &stance::Setup, p: usize) -> Result<(Run, Status)> {
    let tr = stance::in_process(s, super::super::claims::LONG_HORIZON, STEP, true)?;
    // The search uses the status (stands or not) and the peak sway; the linear verdict is not
    // part of it.
    let (r, m) = super::calgrid::run_of(&tr.t, &tr.beta, tr.toppled_at, PERTURBATIONS[p].0, false);
    Ok((r, m.status))
}

/// Search the plane at the calibration `cal` (equal static loop gains).
pub fn search(cal: &Calibration) -> Result<(GainSearch, Vec<Searched>)> {
    let (kps, kds) = plane();
    let cells: Vec<(f64, f64)> = kps
        .iter()
        .flat_map(|&p| kds.iter().map(move |&d| (p, d)))
        .collect();
    let n = PERTURBATIONS.len();
    let jobs: Vec<(usize, usize)> = (0..cells.len())
        .flat_map(|c| (0..n).map(move |p| (c, p)))
        .collect();
    let torque = crate::par::map(&jobs, |&(c, p)| {
        let (kp, kd) = cells[c];
        run(&setup(Actuator::Torque, cal, kp, kd, p), p)
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?;
    let stands = |c: usize| (0..n).all(|p| torque[c * n + p].0.stood);
    let mjobs: Vec<(usize, usize)> = jobs.iter().copied().filter(|&(c, _)| stands(c)).collect();
    let muscles = crate::par::map(&mjobs, |&(c, p)| {
        let (kp, kd) = cells[c];
        run(&setup(Actuator::Muscles, cal, kp, kd, p), p)
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?;
    let mut out = Vec::new();
    for (c, &(kp, kd)) in cells.iter().enumerate() {
        let m: Vec<(Run, Status)> = mjobs
            .iter()
            .zip(&muscles)
            .filter(|((cc, _), _)| *cc == c)
            .map(|(_, r)| *r)
            .collect();
        let t = &torque[c * n..(c + 1) * n];
        out.push(Searched {
            kp,
            kd,
            cell: Cell {
                muscles: m.iter().map(|x| x.0).collect(),
                torque: t.iter().map(|x| x.0).collect(),
            },
            torque_status: t.iter().map(|x| x.1).collect(),
            muscles_status: m.iter().map(|x| x.1).collect(),
        });
    }
    let cells: Vec<Cell> = out.iter().map(|s| s.cell.clone()).collect();
    Ok((GainSearch::of(&cells), out))
}

/// The CSV of the searched cells and the report's paragraph.
pub fn write(g: &GainSearch, cells: &[Searched]) -> (String, Csv) {
    let mut csv = Csv::new(&[
        "kp_torque_equivalent",
        "kd_torque_equivalent",
        "perturbation",
        "torque_status",
        "torque_toppled_at_s",
        "torque_peak_abs_beta_60s_deg",
        "muscles_status",
        "muscles_toppled_at_s",
        "muscles_peak_abs_beta_60s_deg",
    ]);
    let top = |r: &Run| r.toppled_at.map_or(String::new(), |t| format!("{t:.3}"));
    for s in cells {
        for (p, (_, pname)) in PERTURBATIONS.iter().enumerate() {
            let t = &s.cell.torque[p];
            let m = s.cell.muscles.get(p);
            let ms = s.muscles_status.get(p);
            csv.row(&[
                s.kp.to_string(),
                s.kd.to_string(),
                (*pname).into(),
                s.torque_status[p].as_str().into(),
                top(t),
                format!("{:.6}", t.peak_long.to_degrees()),
                ms.map_or("not simulated".into(), |x| x.as_str().into()),
                m.map_or(String::new(), top),
                m.map_or(String::new(), |m| {
                    format!("{:.6}", m.peak_long.to_degrees())
                }),
            ]);
        }
    }
    let mut md = String::new();
    let (kps, kds) = plane();
    let _ = writeln!(
        md,
        "Claim 5, the gain plane searched (`src/experiments/e5/search.rs`, `e5_claim5_search.csv`): \
         PID with the paper's Ki (torque 50, muscles 0.3), torque-equivalent Kp {}-{} N m/rad x Kd \
         {}-{} N m s/rad ({} x {} cells; muscle gains = torque-equivalent / 500), 60 s in-process \
         under the three perturbations. \"Both stand\": both runs end `upright` or `swaying` (neither \
         toppled nor growing) under all three; \
         better: the smaller peak |beta| over 60 s under all three. Of {} cells both stand in {}: \
         the torque generator better in {}, the muscle pair better in {}, mixed in {}; only the \
         torque generator stands in {} (the cells where it topples are not run with the muscles).\n",
        kps[0],
        kps[kps.len() - 1],
        kds[0],
        kds[kds.len() - 1],
        kps.len(),
        kds.len(),
        g.cells,
        g.both_stand,
        g.torque_better,
        g.muscles_better,
        g.mixed,
        g.only_torque_stands
    );
    (md, csv)
}
