//! The E6 gain maps with theory on them (docs/experiments.md, E6): the linear verdict of every
//! Kp x Kd cell of `experiments/e6_gains_<actuator>.json` (each plane: PD with Ki = 0, PID with
//! the paper's Ki) at the experiment's own start values (delay, u0, stim_gain, r_moment, l_MTC0),
//! and, per map, plane and perturbation, how many cells the simulation (`settled` or not,
//! [`crate::sweep::status`]) and the linear chart (stable or not) agree on.
//!
//! - Torque cells: the rightmost root of the torque loop. Muscle cells: the loop linearized on
//!   each side of the force-velocity kink ([`super::muscle_loop`]: both concentric, both
//!   eccentric, mixed); a cell is **linearly stable only if every branch combination is**
//!   (concentric and eccentric and mixed, the worst root decides). Marginal counts as not stable.
//! - Where they differ, each cell gets one reason, tried in this order:
//!   1. `finite horizon`: |Re s| < [`HORIZON_FACTOR`] / T (T the run's length; 0.25 1/s for
//!      20 s): the mode changes by less than e^5 (about 150) over the run, so a mode that the
//!      start excites much less than the decaying transient stays hidden for the 20 s (spot
//!      check: the torque PD loop at Kp 500, Kd 725, Re s = 0.107 1/s, settles by the drift test
//!      at 20 s and topples at 44 s of a 60 s run), and a slow decay under the 0.1 Hz
//!      forcing is not yet visible with the 10 s lag.
//!   2. `not excited` (linear unstable, simulated settled, a late drift at the floor of
//!      [`crate::sweep::status::FLOOR`]): the run stays on its forced trajectory; the perturbation (a foot rotation) does not act on the unstable
//!      mode, e.g. the torque loop without gains, which stays at theta = 0 for ever.
//!   3. `kink` (muscles, linear unstable, simulated settled, some branch combination stable):
//!      the nonlinear loop switches between the branches; the worst-branch verdict is
//!      conservative.
//!   4. `entrained` (linear unstable, simulated settled under the 1 Hz or 0.1 Hz sine, peak
//!      |beta| above [`ENTRAINED_PEAK`]): the upright is unstable, and the large nonlinear
//!      (stimulation-clipped) oscillation locks to the forcing period, a periodic response the
//!      drift test counts as settled (the perturbation's forcing).
//!   5. `nonlinearity` otherwise: the 1 deg perturbation drives the loop beyond its linear range
//!      (stimulation clipped at 0 once |control| exceeds u0 / stim_gain, sin theta, the topple
//!      angle), a linearly stable loop grows to a limit cycle or topples, or a linearly unstable
//!      one settles on a forced response.

use super::{muscle_loop, torque_loop, Options, Verdict};
use crate::master::{Loaded, Value};
use crate::output::{write_atomic, Csv};
use crate::sweep::{self, Status};
use anyhow::{anyhow, Context, Result};
use hill_physics::delay_pid::{AntiWindup, ControllerMode, DelayPidParams};
use hill_physics::muscle::MuscleParams;
use hill_physics::pendulum::PendulumParams;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

/// Peak |beta| (rad, 5 deg) above which a settled run of a linearly unstable loop under a sine
/// perturbation counts as `entrained` (module doc).
pub const ENTRAINED_PEAK: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// |Re s| T below which a difference counts as `finite horizon` (module doc).
pub const HORIZON_FACTOR: f64 = 5.0;

/// The two E6 gain maps: (actuator, experiment file stem).
pub const MAPS: [(&str, &str); 2] = [
    ("torque", "e6_gains_torque"),
    ("muscles", "e6_gains_muscles"),
];

/// The loop of one E6 gain map at its experiment's start values.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    pub muscles: bool,
    pub pendulum: PendulumParams,
    /// The controller without gains (delay, u0, stim_gain, anti-windup of the file).
    pub base: DelayPidParams,
    /// (plane name, Ki): "PD" with 0 and "PID" with the paper's Ki, from the file's cases.
    pub planes: Vec<(String, f64)>,
    pub kp: Vec<f64>,
    pub kd: Vec<f64>,
}

/// The linear verdict of one cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    pub ki: f64,
    pub kp: f64,
    pub kd: f64,
    /// The rightmost real part (1/s); for the muscles the worst of the branch combinations.
    pub abscissa: f64,
    /// Muscles: the abscissae of the concentric, eccentric and mixed combinations.
    pub branches: Option<[f64; 3]>,
}

impl Cell {
    pub fn stable(&self) -> bool {
        Verdict::of(self.abscissa) == Verdict::Stable
    }
}

/// The pendulum (r_moment, l_MTC0) and the controller without gains (delay, u0, stim_gain,
/// anti-windup; PID mode) of an E6 experiment's start values (`path` names it in errors).
pub fn base_of(
    path: &Path,
    e: &crate::master::experiment::Experiment,
) -> Result<(PendulumParams, DelayPidParams)> {
    let sv = |k: &str| -> Result<f64> {
        number(e.start_values.get(k))
            .ok_or_else(|| anyhow!("{}: no start value {k}", path.display()))
    };
    let pendulum = PendulumParams {
        r_moment: sv("pendulum.r_moment")?,
        l_mtc0: sv("pendulum.l_MTC0")?,
        ..PendulumParams::default()
    };
    let base = DelayPidParams {
        delay: sv("ctrl.delay")?,
        controller: ControllerMode::Pid,
        kp: 0.0,
        ki: 0.0,
        kd: 0.0,
        u0: sv("ctrl.u0")?,
        stim_gain: sv("ctrl.stim_gain")?,
        anti_windup: match sv("ctrl.anti_windup")? as i64 {
            0 => AntiWindup::Off,
            2 => AntiWindup::Torque,
            _ => AntiWindup::Stimulation,
        },
        ..DelayPidParams::default()
    };
    Ok((pendulum, base))
}

/// The number of a JSON value, if it is one.
pub fn number(v: Option<&Value>) -> Option<f64> {
    match v {
        Some(Value::Number(x)) => Some(*x),
        _ => None,
    }
}

/// The values of the swept variable `k` of an experiment (`path` names it in errors).
pub fn sweep_of(
    path: &Path,
    e: &crate::master::experiment::Experiment,
    k: &str,
) -> Result<Vec<f64>> {
    e.sweep
        .get(k)
        .ok_or_else(|| anyhow!("{}: no sweep of {k}", path.display()))?
        .iter()
        .map(|v| number(Some(v)).ok_or_else(|| anyhow!("{k}: not a number")))
        .collect()
}

impl Setup {
    /// Read an E6 gain-map experiment file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let l = Loaded::from_file(path)?;
        let e = &l.exp;
        let (pendulum, base) = base_of(path, e)?;
        let mut planes: Vec<(String, f64)> = Vec::new();
        for c in &e.cases {
            let name = c.name.split(" | ").next().unwrap_or_default().to_string();
            let ki = number(c.set.get("ctrl.Ki")).unwrap_or(0.0);
            if !planes.iter().any(|(n, _)| *n == name) {
                planes.push((name, ki));
            }
        }
        let grid = |k: &str| sweep_of(path, e, k);
        Ok(Self {
            muscles: e.fmus.contains_key("flexor"),
            pendulum,
            base,
            planes,
            kp: grid("ctrl.Kp")?,
            kd: grid("ctrl.Kd")?,
        })
    }

    /// The linear verdict of every cell, plane by plane, Kp outer, Kd inner (on [`crate::par`]).
    pub fn cells(&self, opt: &Options) -> Result<Vec<Cell>> {
        let mut todo = Vec::new();
        for &(_, ki) in &self.planes {
            for &kp in &self.kp {
                for &kd in &self.kd {
                    todo.push((ki, kp, kd));
                }
            }
        }
        crate::par::map(&todo, |&(ki, kp, kd)| self.cell(ki, kp, kd, opt))
            .into_iter()
            .collect()
    }

    /// The linear verdict at one gain triple.
    pub fn cell(&self, ki: f64, kp: f64, kd: f64, opt: &Options) -> Result<Cell> {
        let c = DelayPidParams {
            kp,
            ki,
            kd,
            ..self.base
        };
        if self.muscles {
            let s = muscle_loop(&self.pendulum, &MuscleParams::default(), &c, opt)?;
            Ok(Cell {
                ki,
                kp,
                kd,
                abscissa: s.abscissa(),
                branches: Some([
                    s.concentric.abscissa(),
                    s.eccentric.abscissa(),
                    s.mixed.abscissa(),
                ]),
            })
        } else {
            Ok(Cell {
                ki,
                kp,
                kd,
                abscissa: torque_loop(&self.pendulum, &c, opt)?.abscissa(),
                branches: None,
            })
        }
    }
}

/// Write `e6_linear_<actuator>.csv` (one line per cell) into `dir`.
pub fn write_linear(dir: &Path, actuator: &str, s: &Setup, cells: &[Cell]) -> Result<()> {
    let mut csv = Csv::new(&[
        "plane",
        "Ki",
        "Kp",
        "Kd",
        "abscissa_per_s",
        "verdict",
        "abscissa_concentric",
        "abscissa_eccentric",
        "abscissa_mixed",
    ]);
    for c in cells {
        let plane = s
            .planes
            .iter()
            .find(|p| p.1 == c.ki)
            .map_or("", |p| p.0.as_str());
        let b = |k: usize| {
            c.branches
                .map_or(String::new(), |b| format!("{:.6e}", b[k]))
        };
        csv.row(&[
            plane.to_string(),
            format!("{}", c.ki),
            format!("{}", c.kp),
            format!("{}", c.kd),
            format!("{:.6e}", c.abscissa),
            Verdict::of(c.abscissa).name().to_string(),
            b(0),
            b(1),
            b(2),
        ]);
    }
    write_atomic(dir, &format!("e6_linear_{actuator}.csv"), &csv.into_bytes())?;
    Ok(())
}

/// The counts of one map, plane and perturbation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Agreement {
    pub cells: usize,
    pub stable_settled: usize,
    pub unstable_growing: usize,
    pub unstable_toppled: usize,
    pub stable_growing: usize,
    pub stable_toppled: usize,
    pub unstable_settled: usize,
    pub failed: usize,
    /// Disagreements by reason (module doc).
    pub reasons: BTreeMap<&'static str, usize>,
}

impl Agreement {
    pub fn agree(&self) -> usize {
        self.stable_settled + self.unstable_growing + self.unstable_toppled
    }
}

/// How a simulated cell ended, for [`reason`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run {
    pub status: Status,
    /// The smaller late drift of the two lags (rad).
    pub drift_late: f64,
    pub peak: f64,
    /// Under a sine perturbation (1 Hz or 0.1 Hz).
    pub sine: bool,
}

/// The reason of a disagreement (module doc).
pub fn reason(c: &Cell, run: &Run, horizon: f64) -> &'static str {
    let Run {
        status,
        drift_late,
        peak,
        sine,
    } = *run;
    if c.abscissa.abs() * horizon < HORIZON_FACTOR {
        "finite horizon"
    } else if status == Status::Settled && !c.stable() && drift_late <= sweep::status::FLOOR {
        "not excited"
    } else if status == Status::Settled
        && c.branches
            .is_some_and(|b| b.iter().any(|&x| Verdict::of(x) == Verdict::Stable))
    {
        "kink"
    } else if status == Status::Settled && !c.stable() && sine && peak > ENTRAINED_PEAK {
        "entrained"
    } else {
        "nonlinearity"
    }
}

/// Compare the simulated map `sim_csv` (written by `hill sweep`) with the linear cells.
/// Returns (plane, perturbation) -> counts.
pub fn agreement(
    s: &Setup,
    cells: &[Cell],
    sim_csv: &Path,
    horizon: f64,
) -> Result<BTreeMap<(String, String), Agreement>> {
    let key = |ki: f64, kp: f64, kd: f64| (ki.to_bits(), kp.to_bits(), kd.to_bits());
    let lin: BTreeMap<_, &Cell> = cells.iter().map(|c| (key(c.ki, c.kp, c.kd), c)).collect();
    let (head, rows) = sweep::read_results(sim_csv)?;
    let col = |n: &str| {
        head.iter()
            .position(|h| h == n)
            .ok_or_else(|| anyhow!("{}: no column {n}", sim_csv.display()))
    };
    let (c_case, c_kp, c_kd, c_st, c_dl, c_pk) = (
        col("case")?,
        col("ctrl.Kp")?,
        col("ctrl.Kd")?,
        col("status")?,
        col("drift_1s_late")?,
        col("peak_abs_pendulum.beta")?,
    );
    let mut out: BTreeMap<(String, String), Agreement> = BTreeMap::new();
    for cells_row in rows.values() {
        let get = |j: usize| cells_row.get(j).map(String::as_str).unwrap_or_default();
        let (plane, pert) = get(c_case)
            .split_once(" | ")
            .ok_or_else(|| anyhow!("case {} is not \"plane | perturbation\"", get(c_case)))?;
        let ki = s
            .planes
            .iter()
            .find(|p| p.0 == plane)
            .map(|p| p.1)
            .ok_or_else(|| anyhow!("no plane {plane}"))?;
        let num = |j: usize| get(j).parse::<f64>().with_context(|| get(j).to_string());
        let (kp, kd) = (num(c_kp)?, num(c_kd)?);
        let c = lin
            .get(&key(ki, kp, kd))
            .ok_or_else(|| anyhow!("no linear cell at Ki {ki}, Kp {kp}, Kd {kd}"))?;
        let status =
            Status::parse(get(c_st)).ok_or_else(|| anyhow!("status {} (old file?)", get(c_st)))?;
        let a = out
            .entry((plane.to_string(), pert.to_string()))
            .or_default();
        a.cells += 1;
        let mut disagree = true;
        match (c.stable(), status) {
            (_, Status::Failed) => {
                a.failed += 1;
                disagree = false;
            }
            (true, Status::Settled) => {
                a.stable_settled += 1;
                disagree = false;
            }
            (false, Status::Growing) => {
                a.unstable_growing += 1;
                disagree = false;
            }
            (false, Status::Toppled) => {
                a.unstable_toppled += 1;
                disagree = false;
            }
            (true, Status::Growing) => a.stable_growing += 1,
            (true, Status::Toppled) => a.stable_toppled += 1,
            (false, Status::Settled) => a.unstable_settled += 1,
        }
        if disagree {
            // Either lag's late drift at the floor: the run never left its forced trajectory.
            let run = Run {
                status,
                drift_late: num(c_dl)
                    .unwrap_or(f64::NAN)
                    .min(num(c_dl + 2).unwrap_or(f64::NAN)),
                peak: num(c_pk).unwrap_or(f64::NAN),
                sine: pert.contains("Hz"),
            };
            *a.reasons.entry(reason(c, &run, horizon)).or_default() += 1;
        }
    }
    Ok(out)
}

const REASONS: [&str; 5] = [
    "finite horizon",
    "not excited",
    "kink",
    "entrained",
    "nonlinearity",
];

/// Compute the linear maps of both E6 gain maps (from `root/experiments`), compare them with the
/// simulated maps in `dir` (`e6_gains_<actuator>.csv`, where present), and write
/// `e6_linear_<actuator>.csv`, `e6_agreement.csv` and `e6_agreement.md` into `dir`. Returns the
/// Markdown.
pub fn run(root: &Path, dir: &Path, opt: &Options) -> Result<String> {
    let mut csv = Csv::new(&[
        "map",
        "plane",
        "perturbation",
        "cells",
        "agree",
        "stable_settled",
        "unstable_growing",
        "unstable_toppled",
        "stable_growing",
        "stable_toppled",
        "unstable_settled",
        "failed",
        "finite_horizon",
        "not_excited",
        "kink",
        "entrained",
        "nonlinearity",
    ]);
    let mut md = String::new();
    writeln!(
        md,
        "## E6: simulated maps against the linear stability chart\n\n\
         Per cell of the Kp x Kd gain maps: the simulation's status (settled: the drift \
         |beta(t) - beta(t - L)|, L the forcing period 1 s or 10 s, decays from the window 10-15 s to 15-20 s; otherwise growing, \
         or toppled) against the linear verdict at the upright (rightmost characteristic root; \
         muscles: stable only if the concentric, the eccentric and the mixed branch combination \
         of the force-velocity kink all are). Agree = stable and settled, or unstable and \
         growing / toppled. Reasons of the differences (src/stability/e6maps.rs): finite horizon \
         (|Re s| < 5 / 20 s), not excited (the run never leaves its forced trajectory), kink (some \
         branch stable, the loop settles), entrained (upright unstable, a large clipped oscillation \
         locked to the sine perturbation's period reads as settled), nonlinearity (clipping, \
         amplitude, topple angle).\n"
    )?;
    writeln!(md, "| map | plane | perturbation | agree / cells | stable: settled / growing / toppled | unstable: settled / growing / toppled | reasons of the differences |")?;
    writeln!(md, "|---|---|---|---|---|---|---|")?;
    for (act, stem) in MAPS {
        let s = Setup::from_file(&root.join(format!("experiments/{stem}.json")))?;
        let cells = s.cells(opt)?;
        write_linear(dir, act, &s, &cells)?;
        let sim = dir.join(format!("{stem}.csv"));
        if !sim.exists() {
            writeln!(
                md,
                "| {act} | - | - | no simulated map ({stem}.csv) | | | |"
            )?;
            continue;
        }
        let horizon = Loaded::from_file(&root.join(format!("experiments/{stem}.json")))
            .map(|l| l.exp.stop - l.exp.start)?;
        for ((plane, pert), a) in agreement(&s, &cells, &sim, horizon)? {
            let why: Vec<String> = REASONS
                .iter()
                .filter_map(|r| a.reasons.get(r).map(|n| format!("{r} {n}")))
                .collect();
            writeln!(
                md,
                "| {act} | {plane} | {pert} | {} / {} | {} / {} / {} | {} / {} / {} | {} |",
                a.agree(),
                a.cells,
                a.stable_settled,
                a.stable_growing,
                a.stable_toppled,
                a.unstable_settled,
                a.unstable_growing,
                a.unstable_toppled,
                if why.is_empty() {
                    "-".to_string()
                } else {
                    why.join(", ")
                }
            )?;
            let r = |k: &str| a.reasons.get(k).copied().unwrap_or(0).to_string();
            csv.row(&[
                act.to_string(),
                plane.clone(),
                pert.clone(),
                a.cells.to_string(),
                a.agree().to_string(),
                a.stable_settled.to_string(),
                a.unstable_growing.to_string(),
                a.unstable_toppled.to_string(),
                a.stable_growing.to_string(),
                a.stable_toppled.to_string(),
                a.unstable_settled.to_string(),
                a.failed.to_string(),
                r("finite horizon"),
                r("not excited"),
                r("kink"),
                r("entrained"),
                r("nonlinearity"),
            ]);
        }
    }
    write_atomic(dir, "e6_agreement.csv", &csv.into_bytes())?;
    write_atomic(dir, "e6_agreement.md", md.as_bytes())?;
    Ok(md)
}

/// The report's E6 section: `out/e6/e6_agreement.md` when E6 was run into `out` (`hill
/// e6-theory`), else nothing (then the report does not change).
pub fn report_section(out: &Path) -> Option<String> {
    std::fs::read_to_string(out.join("e6").join("e6_agreement.md")).ok()
}
