//! The claims over the calibrations the paper leaves open (E5): moment arm r x intrinsic stiffness
//! K (the co-contraction u0 that gives it, [`crate::stance::calibrate_stiffness`]), each with both
//! gain mappings, equal static loop gains (stim_gain = 500 / G, (S4)) and the paper's literal
//! muscle gains (stim_gain = 1: P 1, PID 1 / 0.3 / 0.3 as stimulation per rad).
//!
//! Per calibration and mapping the muscle side of the study ([`MuscleSide`]): the nine muscle loops
//! run in-process (the FMUs' coupling, [`crate::stance::in_process`]) for
//! [`super::super::claims::LONG_HORIZON`] s, their linear verdicts, and the delay part of claim 4 (the
//! critical delay of the paper's muscle P gains and the share of stable P gains at 0.1 s). The
//! torque generator does not depend on the calibration: its side ([`TorqueSide`]) is E5's. The
//! claims are decided by [`super::super::claims::decide`].
//!
//! Admissible are the calibrations where the muscles alone are stiffer than gravity (K > m g h:
//! what claim 3 presupposes) with a co-contraction u0 <= [`U0_ADMISSIBLE`]; the measured human
//! stiffnesses below gravity ([`crate::stance::K_MEASURED`]) are shown apart.

use super::super::claims::{self, Delay, Run, Study, Verdicts};
use super::verdict::{linear_with, pendulum_of, Linear};
use super::{MODES, PERTURBATIONS, STEP};
use crate::outcome::{classify_times, Measures};
use crate::output::Csv;
use crate::stability::delay::{controller, critical_delay, is_stable, Plant};
use crate::stance::{self, paper_controller, Actuator, Calibration};
use anyhow::{anyhow, Result};
use hill_physics::delay_pid::ControllerMode;
use hill_physics::muscle::MuscleParams;
use hill_physics::pendulum::{PendulumParams, Perturbation};
use std::fmt::Write;

/// The moment arms of the family (m).
pub const R_FAMILY: [f64; 7] = [0.03, 0.04, 0.05, 0.06, 0.08, 0.10, 0.12];
/// The intrinsic stiffnesses of the family (m g h): the two measured ones, then above gravity.
pub const K_LEVELS: [f64; 6] = [0.64, 0.91, 1.1, 1.25, 1.5, 2.0];
/// The largest admissible co-contraction.
pub const U0_ADMISSIBLE: f64 = 0.5;
/// The paper's feedback delay (s).
pub const DELAY: f64 = 0.1;

/// Whether the simulated status counts as "stood": the pendulum stands at the end of the run,
/// `upright` or `swaying` ([`crate::outcome::Status::stands`]).
pub fn stood(c: &Measures) -> bool {
    c.status.stands()
}

/// The verdicts' view of a run (`t`, `beta`, topple) with its status and linear verdict.
pub fn run_of(
    t: &[f64],
    beta: &[f64],
    toppled_at: Option<f64>,
    p: Perturbation,
    linear_stable: bool,
) -> (Run, Measures) {
    let c = classify_times(t, beta, toppled_at, p);
    (
        Run::from_trace(t, beta, toppled_at, stood(&c), linear_stable),
        c,
    )
}

/// The torque side of every study: E5's runs (per perturbation) and delay numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueSide {
    pub p: Vec<Run>,
    pub pid: Vec<Run>,
    pub p_critical: Option<f64>,
    pub p_share: f64,
}

/// The muscle side of one study.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleSide {
    pub none: Vec<Run>,
    pub p: Vec<Run>,
    pub pid: Vec<Run>,
    /// Linear verdicts of none / P / PID at the paper's gains and delay.
    pub linear: [Linear; 3],
    pub p_critical: Option<f64>,
    pub pid_critical: Option<f64>,
    pub p_share: f64,
}

impl MuscleSide {
    pub fn study(&self, t: &TorqueSide) -> Study {
        Study {
            muscles_none: self.none.clone(),
            muscles_p: self.p.clone(),
            torque_p: t.p.clone(),
            muscles_pid: self.pid.clone(),
            torque_pid: t.pid.clone(),
        }
    }

    pub fn delay(&self, t: &TorqueSide) -> Delay {
        Delay {
            muscles_critical: self.p_critical,
            torque_critical: t.p_critical,
            muscles_share: self.p_share,
            torque_share: t.p_share,
            delay: DELAY,
        }
    }
}

/// The muscle P gains of the delay part's share (the E6 range 0 ... 4 /rad, every 0.2).
pub fn p_gains() -> Vec<f64> {
    (0..=20).map(|k| 0.2 * k as f64).collect()
}

/// The delays of the critical-delay search (s): [`super::delay::delays`].
fn delays() -> Vec<f64> {
    super::delay::delays()
}

/// The muscle sides of the calibrations `jobs` (calibration, muscle parameters, whether the
/// critical delay of the PID gains is wanted), on all cores. Runs without feedback that differ
/// only in stim_gain are run once (the output is 0, so the stimulation stays at u0).
pub fn muscle_sides(jobs: &[(Calibration, MuscleParams, bool)]) -> Result<Vec<MuscleSide>> {
    let opt = super::delay::options();
    // Linear verdicts and delay parts, one job per (member, what).
    let lin_jobs: Vec<(usize, usize)> = (0..jobs.len())
        .flat_map(|j| (0..MODES.len() + 1).map(move |m| (j, m)))
        .collect();
    enum Lin {
        Mode(Linear),
        Delay(Option<f64>, Option<f64>, f64),
    }
    let lins = crate::par::map(&lin_jobs, |&(j, m)| -> Result<Lin> {
        let (cal, mp, want_pid) = &jobs[j];
        if m < MODES.len() {
            let c = paper_controller(Actuator::Muscles, MODES[m].0, DELAY, cal);
            return Ok(Lin::Mode(linear_with(Actuator::Muscles, cal, &c, mp)?));
        }
        let pend = pendulum_of(cal);
        let plant = Plant::Muscles(&pend, mp);
        let crit = |mode| {
            critical_delay(&delays(), |d| {
                is_stable(
                    plant,
                    &paper_controller(Actuator::Muscles, mode, d, cal),
                    &opt,
                )
            })
        };
        let p_crit = crit(ControllerMode::P)?;
        let pid_crit = if *want_pid {
            crit(ControllerMode::Pid)?
        } else {
            None
        };
        let base = paper_controller(Actuator::Muscles, ControllerMode::P, DELAY, cal);
        let gains = p_gains();
        let mut stable = 0;
        for &kp in &gains {
            let c = controller(&base, ControllerMode::P, DELAY, kp, 0.0);
            stable += usize::from(is_stable(plant, &c, &opt)?);
        }
        Ok(Lin::Delay(
            p_crit,
            pid_crit,
            stable as f64 / gains.len() as f64,
        ))
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?;
    // Simulations: (member, mode, perturbation); none shared between members alike but stim_gain.
    let key = |j: usize, m: usize| -> (u64, u64, u64, bool) {
        let (c, _, _) = &jobs[j];
        let sg = if m == 0 { 0 } else { c.stim_gain.to_bits() };
        (c.r_moment.to_bits(), c.u0.to_bits(), sg, m == 0)
    };
    let mut sim_jobs = Vec::new();
    for j in 0..jobs.len() {
        for m in 0..MODES.len() {
            for p in 0..PERTURBATIONS.len() {
                sim_jobs.push((j, m, p));
            }
        }
    }
    let first: Vec<usize> = sim_jobs
        .iter()
        .map(|&(j, m, p)| {
            sim_jobs
                .iter()
                .position(|&(j2, m2, p2)| {
                    m2 == m && p2 == p && key(j2, m2) == key(j, m) && jobs[j2].1 == jobs[j].1
                })
                .unwrap_or(0)
        })
        .collect();
    let uniq: Vec<usize> = (0..sim_jobs.len()).filter(|&k| first[k] == k).collect();
    let traces = crate::par::map(&uniq, |&k| {
        let (j, m, p) = sim_jobs[k];
        let (cal, mp, _) = &jobs[j];
        let mut s = stance::e5_setup(Actuator::Muscles, MODES[m].0, PERTURBATIONS[p].0, cal);
        s.muscle = *mp;
        stance::in_process(&s, claims::LONG_HORIZON, STEP, true)
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?;
    let mut out = Vec::new();
    for j in 0..jobs.len() {
        let mode_lin = |m: usize| match lins.get(j * (MODES.len() + 1) + m) {
            Some(Lin::Mode(l)) => Ok(*l),
            _ => Err(anyhow!("calibration study: a linear verdict is missing")),
        };
        let linear = [mode_lin(0)?, mode_lin(1)?, mode_lin(2)?];
        let Some(Lin::Delay(p_critical, pid_critical, p_share)) =
            lins.get(j * (MODES.len() + 1) + MODES.len())
        else {
            return Err(anyhow!("calibration study: a delay part is missing"));
        };
        let runs = |m: usize| -> Result<Vec<Run>> {
            (0..PERTURBATIONS.len())
                .map(|p| {
                    let k = sim_jobs
                        .iter()
                        .position(|&x| x == (j, m, p))
                        .ok_or_else(|| anyhow!("calibration study: a run is missing"))?;
                    let u = uniq
                        .iter()
                        .position(|&u| u == first[k])
                        .ok_or_else(|| anyhow!("calibration study: a run is missing"))?;
                    let tr = &traces[u];
                    let pert = PERTURBATIONS[p].0;
                    Ok(run_of(&tr.t, &tr.beta, tr.toppled_at, pert, linear[m].stable()).0)
                })
                .collect()
        };
        out.push(MuscleSide {
            none: runs(0)?,
            p: runs(1)?,
            pid: runs(2)?,
            linear,
            p_critical: *p_critical,
            pid_critical: *pid_critical,
            p_share: *p_share,
        });
    }
    Ok(out)
}

/// One member of the family with its verdicts.
#[derive(Debug, Clone)]
pub struct Member {
    pub cal: Calibration,
    /// The stiffness level K / m g h it was calibrated to.
    pub k_rel: f64,
    pub literal: bool,
    pub side: MuscleSide,
    pub verdicts: Verdicts,
}

impl Member {
    /// Stiffer than gravity with an admissible co-contraction.
    pub fn admissible(&self) -> bool {
        self.k_rel > 1.0 && self.cal.u0 <= U0_ADMISSIBLE
    }
    /// At one of the measured human stiffnesses.
    pub fn measured(&self) -> bool {
        self.k_rel < 1.0
    }
}

/// A level of the family that no calibration has: (r, K / m g h) and, when the least u0 of
/// [`stance::U0_RANGE`] already makes the pair stiffer than K, that stiffness (m g h); `None` when
/// no u0 reaches K.
pub type Unreachable = (f64, f64, Option<f64>);

/// The planned members: calibration, K / m g h, literal gains.
pub type Planned = Vec<(Calibration, f64, bool)>;

/// Relative tolerance of a calibration's stiffness against its level.
const K_TOLERANCE: f64 = 1e-6;

/// The family of calibrations ([`R_FAMILY`] x [`K_LEVELS`], both mappings) with the levels no
/// calibration has: not reached by any u0, or exceeded already at the least u0 (then the level
/// is not what the calibration gives, and it would repeat the calibration of a stiffer level).
pub fn family() -> Result<(Planned, Vec<Unreachable>)> {
    let (mp, pend) = (MuscleParams::default(), PendulumParams::default());
    let mut cals = Vec::new();
    let mut unreachable = Vec::new();
    for &r in &R_FAMILY {
        for &k in &K_LEVELS {
            match stance::calibrate_stiffness(&mp, &pend, r, k) {
                Ok(c) => {
                    let k_got = c.stiffness / c.gravity_stiffness;
                    if (k_got - k).abs() > K_TOLERANCE * k {
                        unreachable.push((r, k, Some(k_got)));
                        continue;
                    }
                    cals.push((c, k, false));
                    cals.push((
                        Calibration {
                            stim_gain: 1.0,
                            ..c
                        },
                        k,
                        true,
                    ));
                }
                Err(_) => unreachable.push((r, k, None)),
            }
        }
    }
    Ok((cals, unreachable))
}

/// Decide the claims over the family against the torque side `t`.
pub fn run(t: &TorqueSide) -> Result<(Vec<Member>, Vec<Unreachable>)> {
    let (cals, unreachable) = family()?;
    let jobs: Vec<_> = cals
        .iter()
        .map(|(c, _, _)| (*c, MuscleParams::default(), false))
        .collect();
    let sides = muscle_sides(&jobs)?;
    let members = cals
        .into_iter()
        .zip(sides)
        .map(|((cal, k_rel, literal), side)| {
            let verdicts = claims::decide(&side.study(t), Some(&side.delay(t)), None);
            Member {
                cal,
                k_rel,
                literal,
                side,
                verdicts,
            }
        })
        .collect();
    Ok((members, unreachable))
}

/// "holds in n of m" for the paper and the strict sense of `f` over `members`.
pub fn shares(members: &[&Member], f: impl Fn(&Verdicts) -> Option<claims::Verdict>) -> String {
    let v: Vec<claims::Verdict> = members.iter().filter_map(|m| f(&m.verdicts)).collect();
    format!(
        "{} / {} of {}",
        v.iter().filter(|x| x.paper).count(),
        v.iter().filter(|x| x.strict).count(),
        v.len()
    )
}

fn yn(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

fn crit(x: Option<f64>) -> String {
    x.map_or("none".into(), |d| format!("{d:.4}"))
}

/// The table (Markdown) and the CSV of the family.
pub fn table(members: &[Member]) -> (String, Csv) {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "| r [m] | K / m g h | x0 | u0 | mapping | adm. | P root | PID root | P crit. delay [s] | 3 | 4 | 4 delay | 5 at the gains |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut csv = Csv::new(&[
        "r_moment_m",
        "stiffness_over_mgh",
        "x0",
        "u0",
        "l_MTC0_m",
        "stim_gain",
        "literal_gains",
        "admissible",
        "muscle_none_rightmost_re",
        "muscle_p_rightmost_re",
        "muscle_pid_rightmost_re",
        "muscle_p_critical_delay_s",
        "muscle_p_stable_share_at_0.1s",
        "claim3_paper",
        "claim3_strict",
        "claim4_paper",
        "claim4_strict",
        "claim4_fig_horizon",
        "claim4_long_horizon",
        "claim4_delay_paper",
        "claim4_delay_strict",
        "claim5_paper_at_the_gains",
        "claim5_strict",
    ]);
    let pv = |v: claims::Verdict| format!("{} / {}", yn(v.paper), yn(v.strict));
    for m in members {
        let v = &m.verdicts;
        let d = v.c4_delay.unwrap_or(claims::Verdict {
            paper: false,
            strict: false,
        });
        let root = |k: usize| crate::stability::report::format_root(m.side.linear[k].root);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.4} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            m.cal.r_moment,
            m.k_rel,
            m.cal.x0,
            m.cal.u0,
            if m.literal { "literal" } else { "equal" },
            yn(m.admissible()),
            root(1),
            root(2),
            crit(m.side.p_critical),
            pv(v.c3),
            pv(v.c4),
            pv(d),
            pv(v.c5)
        );
        csv.row(&[
            m.cal.r_moment.to_string(),
            m.k_rel.to_string(),
            m.cal.x0.to_string(),
            format!("{:.6}", m.cal.u0),
            format!("{:.6}", m.cal.l_mtc0),
            format!("{:.6}", m.cal.stim_gain),
            m.literal.to_string(),
            m.admissible().to_string(),
            format!("{:.6}", m.side.linear[0].abscissa),
            format!("{:.6}", m.side.linear[1].abscissa),
            format!("{:.6}", m.side.linear[2].abscissa),
            crit(m.side.p_critical),
            format!("{:.4}", m.side.p_share),
            v.c3.paper.to_string(),
            v.c3.strict.to_string(),
            v.c4.paper.to_string(),
            v.c4.strict.to_string(),
            v.c4_fig.to_string(),
            v.c4_long.to_string(),
            d.paper.to_string(),
            d.strict.to_string(),
            v.c5.paper.to_string(),
            v.c5.strict.to_string(),
        ]);
    }
    (md, csv)
}
