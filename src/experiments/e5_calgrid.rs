//! The calibration stated and varied (E5): claims 3-5 by stability ([`super::e5_verdict`]) over a
//! grid of calibration choices (moment arm r x co-contraction u0, the CE at its optimum length
//! in the upright, x0 = 0), each with its own l_MTC0 and stim_gain (equal static loop gains,
//! [`crate::stance::calibrate`] step 4), and with the paper's literal muscle gains (stim_gain = 1:
//! the muscle gains P 1, PID 1 / 0.3 / 0.3 taken as stimulation per rad).
//!
//! The calibration admits only points with static joint stiffness K >= 1.25 m g h, where the
//! muscles alone hold the upright statically: that presupposes claim 3. The grid also has points
//! below it, so the table shows what claim 3 is without that presupposition.
//!
//! Per choice and mode the muscle loop's linear verdict is computed; only the linearly stable
//! loops are simulated (in-process, the FMUs' coupling, all three perturbations), as a linearly
//! unstable loop is not stable whatever its run gives; until decided: [`SHORT_STOP`] s, and
//! [`crate::outcome::LONG_STOP`] s when the short run is not clearly decided. The
//! torque generator does not depend on the calibration: its judged cases are E5's.

use super::e5::{Claims, MARGIN, MODES, PERTURBATIONS, STEP};
use super::e5_verdict::{self, Decided};
use crate::outcome::{classify_times, Measures as Classified, Status, LONG_STOP};
use crate::output::Csv;
use crate::stance::{self, Actuator, Calibration, Setup};
use anyhow::{anyhow, Result};
use hill_physics::delay_pid::ControllerMode;
use hill_physics::muscle::{statics, MuscleParams};
use hill_physics::pendulum::PendulumParams;
use std::fmt::Write;

/// The moment arms of the grid (m; below 0.05 m no u0 <= 0.5 reaches 1.25 m g h).
pub const R_CHOICES: [f64; 4] = [0.05, 0.06, 0.07, 0.08];
/// The co-contractions of the grid.
pub const U0_CHOICES: [f64; 4] = [0.03, 0.06, 0.12, 0.24];

/// The calibration at (r, u0) with the CE at its optimum in the upright (x0 = 0) and the
/// stim_gain of equal static loop gains.
pub fn calibration_at(r: f64, u0: f64) -> Result<Calibration> {
    let p = MuscleParams::default()
        .validate()
        .map_err(|e| anyhow!("{e}"))?;
    let pend = PendulumParams::default();
    let l_mtc0 = statics::l_mtc_for(&p, u0, p.l_ce_opt).map_err(|e| anyhow!("{e}"))?;
    let stiffness = statics::joint_stiffness(&p, u0, r, l_mtc0).map_err(|e| anyhow!("{e}"))?;
    let g = statics::stimulation_torque_gain(&p, u0, r, l_mtc0).map_err(|e| anyhow!("{e}"))?;
    Ok(Calibration {
        r_moment: r,
        u0,
        x0: 0.0,
        l_mtc0,
        stiffness,
        gravity_stiffness: pend.m * pend.g * pend.h_cog,
        torque_per_stimulation: g,
        stim_gain: 500.0 / g,
    })
}

/// The first, shorter run of a grid loop (s): decided when [`clear`].
pub const SHORT_STOP: f64 = 30.0;

/// A short run is decided when it toppled, or is at rest, or its residual halved from the early
/// to the late window.
fn clear(c: &Classified) -> bool {
    match c.status {
        Status::Toppled => true,
        Status::Upright | Status::Swaying => {
            c.late < 0.5 * c.early || c.early < crate::outcome::FLOOR
        }
        Status::Growing | Status::Failed => false,
    }
}

/// One calibration choice with its verdicts.
#[derive(Debug, Clone)]
pub struct Choice {
    pub cal: Calibration,
    /// Literal gains (stim_gain 1) instead of the equal static loop gains.
    pub literal: bool,
    pub decided: Decided,
}

impl Choice {
    pub fn admissible(&self) -> bool {
        self.cal.stiffness >= MARGIN * self.cal.gravity_stiffness
    }
}

/// Judge the muscle loops of the calibrations `cals` (flag: literal gains) against the torque
/// cases of E5 (`e5`), on all cores.
pub fn judge(cals: &[(Calibration, bool)], e5: &Decided) -> Result<Vec<Choice>> {
    let delay = 0.1;
    // Linear verdicts per (choice, mode).
    let lin_jobs: Vec<(usize, usize)> = (0..cals.len())
        .flat_map(|c| (0..MODES.len()).map(move |m| (c, m)))
        .collect();
    let lins = crate::par::map(&lin_jobs, |&(c, m)| {
        e5_verdict::linear(Actuator::Muscles, MODES[m].0, &cals[c].0, delay)
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?;
    // Simulations of the linearly stable loops.
    let mut sim_jobs = Vec::new();
    for (k, &(c, m)) in lin_jobs.iter().enumerate() {
        if lins[k].stable() {
            sim_jobs.extend((0..PERTURBATIONS.len()).map(|p| (c, m, p)));
        }
    }
    let setup = |&(c, m, p): &(usize, usize, usize)| {
        stance::e5_setup(
            Actuator::Muscles,
            MODES[m].0,
            PERTURBATIONS[p].0,
            &cals[c].0,
        )
    };
    // Each distinct run once: without feedback a choice and its literal-gains twin run the same.
    let keys: Vec<Setup> = sim_jobs.iter().map(|j| run_key(setup(j))).collect();
    let first: Vec<usize> = keys
        .iter()
        .map(|k| keys.iter().position(|x| x == k).unwrap_or(0))
        .collect();
    let uniq: Vec<usize> = (0..sim_jobs.len()).filter(|&k| first[k] == k).collect();
    let runs = crate::par::map(&uniq, |&k| {
        let (_, _, p) = sim_jobs[k];
        let s = setup(&sim_jobs[k]);
        let pert = PERTURBATIONS[p].0;
        // Until decided: SHORT_STOP s first; the long run when that is not clear.
        let tr = stance::in_process(&s, SHORT_STOP, STEP, true)?;
        let short = classify_times(&tr.t, &tr.beta, tr.toppled_at, pert);
        if clear(&short) {
            return Ok(short);
        }
        let tr = stance::in_process(&s, LONG_STOP, STEP, true)?;
        Ok(classify_times(&tr.t, &tr.beta, tr.toppled_at, pert))
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?;
    let sims: Vec<Classified> = first
        .iter()
        .map(|f| uniq.iter().position(|u| u == f).map(|i| runs[i]))
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| anyhow!("calibration grid: a run without its result"))?;
    let mut out = Vec::new();
    for (c, &(cal, literal)) in cals.iter().enumerate() {
        let mut runs = Vec::new();
        for (m, (_, mname, _)) in MODES.iter().enumerate() {
            for (p, (_, pname)) in PERTURBATIONS.iter().enumerate() {
                let sim = sim_jobs
                    .iter()
                    .position(|&j| j == (c, m, p))
                    .map(|k| sims[k]);
                runs.push((Actuator::Muscles, *mname, *pname, sim));
                if let Some(t) = e5.get(Actuator::Torque, mname, pname) {
                    runs.push((Actuator::Torque, *mname, *pname, t.judged.sim));
                }
            }
        }
        // The muscle loops' linear verdicts are those computed above.
        let known = MODES
            .iter()
            .enumerate()
            .filter_map(|(m, (_, mname, _))| {
                let k = lin_jobs.iter().position(|&j| j == (c, m))?;
                Some((Actuator::Muscles, *mname, lins[k]))
            })
            .collect();
        out.push(Choice {
            cal,
            literal,
            decided: e5_verdict::decide_with(&cal, delay, &runs, known)?,
        });
    }
    Ok(out)
}

/// The setup of a grid run as far as the run depends on it: without feedback the controller
/// output is 0, so its stimulation change stim_gain * 0 = 0 (`DelayPidParams::stimulation`) leaves
/// both stimulations at u0 and never saturates the anti-windup, whatever the (finite) stim_gain:
/// the run is the same for every stim_gain, which is set to 1 here.
fn run_key(s: Setup) -> Setup {
    let mut k = s;
    if k.controller.controller == ControllerMode::None && k.controller.stim_gain.is_finite() {
        k.controller.stim_gain = 1.0;
    }
    k
}

fn yes(b: bool) -> &'static str {
    if b {
        "holds"
    } else {
        "does not hold"
    }
}

/// The worst muscle root of a mode of a choice ("a +- bi").
fn root(c: &Choice, mode: &str) -> String {
    c.decided
        .get(Actuator::Muscles, mode, "ramp")
        .map_or("-".into(), |x| {
            crate::stability::report::format_root(x.judged.linear.root)
        })
}

/// Run the study at the E5 calibration `cal` and over the grid; the Markdown section and the CSV.
pub fn run(cal: &Calibration, e5: &Decided) -> Result<(String, Csv, Vec<Choice>)> {
    // The E5 calibration with the literal gains first, unless it is a point of the grid.
    let on_grid = cal.x0 == 0.0
        && R_CHOICES.iter().any(|&r| (r - cal.r_moment).abs() < 1e-12)
        && U0_CHOICES.iter().any(|&u| (u - cal.u0).abs() < 1e-12);
    let mut cals = Vec::new();
    if !on_grid {
        cals.push((
            Calibration {
                stim_gain: 1.0,
                ..*cal
            },
            true,
        ));
    }
    for &r in &R_CHOICES {
        for &u0 in &U0_CHOICES {
            let c = calibration_at(r, u0)?;
            cals.push((c, false));
            cals.push((
                Calibration {
                    stim_gain: 1.0,
                    ..c
                },
                true,
            ));
        }
    }
    let choices = judge(&cals, e5)?;
    let mut md = String::new();
    let mut csv = Csv::new(&[
        "r_moment_m",
        "u0",
        "x0",
        "l_MTC0_m",
        "stiffness_over_mgh",
        "admissible",
        "stim_gain",
        "literal_gains",
        "muscle_none_root",
        "muscle_p_root",
        "muscle_pid_root",
        "claim3",
        "claim4",
        "claim5",
    ]);
    let _ = writeln!(
        md,
        "| r [m] | u0 | K / m g h | admissible | stim_gain | muscles none root | P root | PID root | claim 3 | claim 4 | claim 5 |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|");
    for c in &choices {
        let k = c.cal.stiffness / c.cal.gravity_stiffness;
        let cl = c.decided.claims;
        let sg = if c.literal {
            "1 (literal)".to_string()
        } else {
            format!("{:.4}", c.cal.stim_gain)
        };
        let _ = writeln!(
            md,
            "| {} | {} | {k:.2} | {} | {sg} | {} | {} | {} | {} | {} | {} |",
            c.cal.r_moment,
            c.cal.u0,
            if c.admissible() { "yes" } else { "no" },
            root(c, "none"),
            root(c, "P"),
            root(c, "PID"),
            yes(cl.c3),
            yes(cl.c4),
            yes(cl.c5)
        );
        csv.row(&[
            c.cal.r_moment.to_string(),
            c.cal.u0.to_string(),
            c.cal.x0.to_string(),
            c.cal.l_mtc0.to_string(),
            format!("{k:.4}"),
            c.admissible().to_string(),
            c.cal.stim_gain.to_string(),
            c.literal.to_string(),
            root(c, "none"),
            root(c, "P"),
            root(c, "PID"),
            cl.c3.to_string(),
            cl.c4.to_string(),
            cl.c5.to_string(),
        ]);
    }
    Ok((md, csv, choices))
}

/// The choice at the E5 calibration's r and u0 with the literal gains.
pub fn literal_at<'a>(choices: &'a [Choice], cal: &Calibration) -> Option<&'a Choice> {
    choices.iter().find(|c| {
        c.literal
            && (c.cal.r_moment - cal.r_moment).abs() < 1e-12
            && (c.cal.u0 - cal.u0).abs() < 1e-12
    })
}

/// In how many of `choices` (filtered by `keep`) each claim holds: (n, claim 3, 4, 5).
pub fn count(choices: &[Choice], keep: impl Fn(&Choice) -> bool) -> (usize, usize, usize, usize) {
    let kept: Vec<&Claims> = choices
        .iter()
        .filter(|c| keep(c))
        .map(|c| &c.decided.claims)
        .collect();
    (
        kept.len(),
        kept.iter().filter(|c| c.c3).count(),
        kept.iter().filter(|c| c.c4).count(),
        kept.iter().filter(|c| c.c5).count(),
    )
}
