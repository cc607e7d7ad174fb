//! The strict (stability) judgement of each E5 loop (docs/experiments.md): the linear verdict and
//! the simulated status side by side, and the table of the 18 loops. The claims themselves are
//! decided in one place, [`super::super::claims`] (strict: [`super::super::claims::better_strict`]).
//!
//! A loop (actuator, controller) with one perturbation is **stable** when both
//! - its linearization at the upright is asymptotically stable: the rightmost characteristic root
//!   has a negative real part ([`crate::stability`]; for the muscle pair on every branch
//!   combination of the force-velocity kink, the worst root decides), and
//! - the simulated run of [`crate::outcome::LONG_STOP`] s stands (`upright` or `swaying`,
//!   [`crate::outcome::classify`]).

use super::STEP;
use crate::outcome::{classify_times, Measures as Classified, Status, LONG_STOP};
use crate::output::Csv;
use crate::stability::report::format_root;
use crate::stability::{self, Options, C64};
use crate::stance::{paper_controller, Actuator, Calibration};
use anyhow::Result;
use hill_physics::delay_pid::{ControllerMode, DelayPidParams};
use hill_physics::muscle::MuscleParams;
use hill_physics::pendulum::{PendulumParams, Perturbation};
use std::fmt::Write;

/// The linear verdict of one loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linear {
    /// The rightmost root (for the muscles: of the worst branch combination).
    pub root: C64,
    /// Its real part (1/s).
    pub abscissa: f64,
    /// For the muscles: the name of the worst branch combination ("-" for the torque generator).
    pub branch: &'static str,
}

impl Linear {
    pub fn stable(&self) -> bool {
        stability::Verdict::of(self.abscissa) == stability::Verdict::Stable
    }
}

/// The pendulum of the calibration (moment arm and l_MTC0; the rest the defaults).
pub fn pendulum_of(cal: &Calibration) -> PendulumParams {
    PendulumParams {
        r_moment: cal.r_moment,
        l_mtc0: cal.l_mtc0,
        ..PendulumParams::default()
    }
}

/// The linear verdict of the loop with the controller `c` (its delay, gains, u0, stim_gain).
pub fn linear_of(actuator: Actuator, cal: &Calibration, c: &DelayPidParams) -> Result<Linear> {
    linear_with(actuator, cal, c, &MuscleParams::default())
}

/// [`linear_of`] with the muscle parameters `mp`.
pub fn linear_with(
    actuator: Actuator,
    cal: &Calibration,
    c: &DelayPidParams,
    mp: &MuscleParams,
) -> Result<Linear> {
    let pend = pendulum_of(cal);
    let opt = Options::at_step(STEP);
    Ok(match actuator {
        Actuator::Torque => {
            let s = stability::torque_loop(&pend, c, &opt)?;
            Linear {
                root: s.rightmost(),
                abscissa: s.abscissa(),
                branch: "-",
            }
        }
        Actuator::Muscles => {
            let ms = stability::muscle_loop(&pend, mp, c, &opt)?;
            let (name, worst) = ms
                .branches()
                .into_iter()
                .fold(
                    None::<(&'static str, &stability::Spectrum)>,
                    |acc, (n, s)| match acc {
                        Some((_, w)) if w.abscissa() >= s.abscissa() => acc,
                        _ => Some((n, s)),
                    },
                )
                .unwrap_or(("concentric", &ms.concentric));
            Linear {
                root: worst.rightmost(),
                abscissa: worst.abscissa(),
                branch: name,
            }
        }
    })
}

/// The linear verdict at the paper's gains (Fig. 4 caption) for `mode`, delay `delay`.
pub fn linear(
    actuator: Actuator,
    mode: ControllerMode,
    cal: &Calibration,
    delay: f64,
) -> Result<Linear> {
    linear_of(actuator, cal, &paper_controller(actuator, mode, delay, cal))
}

/// One loop with one perturbation: its linear verdict and its simulated status (None: not
/// simulated, as for a linearly unstable loop of the calibration grid, which is not stable
/// whatever the simulation gives).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Judged {
    pub linear: Linear,
    pub sim: Option<Classified>,
}

impl Judged {
    /// Linearly stable and simulated standing, `upright` or `swaying` (module doc).
    pub fn stable(&self) -> bool {
        self.linear.stable() && self.sim.is_some_and(|s| s.status.stands())
    }

    /// "stable", or what fails: "linearly unstable", "toppled at 12.3 s", "growing" (both if both).
    pub fn verdict(&self) -> String {
        if self.stable() {
            return "stable".into();
        }
        let mut why = Vec::new();
        if !self.linear.stable() {
            why.push("linearly unstable".to_string());
        }
        match self.sim.map(|s| (s.status, s.toppled_at)) {
            Some((Status::Toppled, Some(t))) => why.push(format!("toppled at {t:.1} s")),
            Some((s, _)) if s.stands() => why.push(format!("{} in simulation", s.as_str())),
            Some((s, _)) => why.push(s.as_str().into()),
            None => why.push("not simulated".into()),
        }
        why.join(", ")
    }

    /// Peak |beta| of the simulated run (rad; infinity when not simulated).
    pub fn peak(&self) -> f64 {
        self.sim.map_or(f64::INFINITY, |s| s.peak)
    }
}

/// The criterion in words, for the report.
pub const CRITERION: &str = "a loop is stable when its linearization at the upright has its \
rightmost root in Re s < 0 (muscles: on every branch combination of the force-velocity kink) and \
its simulated 60 s run stands, `upright` or `swaying` (`src/outcome.rs`: it did not topple, and the \
peak of the non-repeating residual beta(t) - beta(t - T) does not grow by more than 5 % from the \
window before the last 10 s to the last 10 s); a stable loop is better than an unstable one, and \
of two stable loops the one with the smaller peak |beta| is better; a toppled or growing loop is \
never better";

/// One judged case of E5.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    pub actuator: Actuator,
    pub mode: &'static str,
    pub perturbation: &'static str,
    pub judged: Judged,
}

/// The judged cases of one study.
#[derive(Debug, Clone, PartialEq)]
pub struct Decided {
    pub cases: Vec<Case>,
}

impl Decided {
    pub fn get(&self, a: Actuator, mode: &str, p: &str) -> Option<&Case> {
        self.cases
            .iter()
            .find(|c| c.actuator == a && c.mode == mode && c.perturbation == p)
    }
}

/// The perturbation of a name of [`super::PERTURBATIONS`].
pub fn perturbation(name: &str) -> Perturbation {
    super::PERTURBATIONS
        .iter()
        .find(|(_, n)| *n == name)
        .map_or(Perturbation::Ramp, |(p, _)| *p)
}

/// The mode of a name of [`super::MODES`].
pub fn mode(name: &str) -> ControllerMode {
    super::MODES
        .iter()
        .find(|(_, n, _)| *n == name)
        .map_or(ControllerMode::None, |(m, _, _)| *m)
}

/// Judge simulated runs `(actuator, mode, perturbation, run)` at the calibration `cal` with the
/// controller delay `delay`: the linear verdict of each (actuator, mode) once, the status of each
/// run ([`classify`]); `None` runs are not simulated.
pub fn decide(
    cal: &Calibration,
    delay: f64,
    runs: &[(Actuator, &'static str, &'static str, Option<Classified>)],
) -> Result<Decided> {
    decide_with(cal, delay, runs, Vec::new())
}

/// [`decide`] with the linear verdicts `known` of some (actuator, mode) already computed (at the
/// same calibration and delay).
pub fn decide_with(
    cal: &Calibration,
    delay: f64,
    runs: &[(Actuator, &'static str, &'static str, Option<Classified>)],
    known: Vec<(Actuator, &str, Linear)>,
) -> Result<Decided> {
    let mut lin = known;
    let mut cases = Vec::new();
    for &(a, m, p, sim) in runs {
        let l = match lin.iter().find(|x| x.0 == a && x.1 == m) {
            Some(x) => x.2,
            None => {
                let l = linear(a, mode(m), cal, delay)?;
                lin.push((a, m, l));
                l
            }
        };
        cases.push(Case {
            actuator: a,
            mode: m,
            perturbation: p,
            judged: Judged { linear: l, sim },
        });
    }
    Ok(Decided { cases })
}

/// The status of a long co-simulation ([`crate::outcome`]).
pub fn classify_long(long: &super::Long, p: &str) -> Classified {
    classify_times(&long.t, &long.beta, long.toppled_at, perturbation(p))
}

fn deg(x: f64) -> String {
    if x.is_finite() {
        format!("{:.3}", x.to_degrees())
    } else {
        "-".into()
    }
}

/// The table of the judged cases (Markdown) and its CSV.
pub fn table(d: &Decided) -> (String, Csv) {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "| actuator | controller | perturbation | rightmost root [1/s] (branch) | simulated {LONG_STOP} s | residual peak 10-20 s / last 10 s [deg] | envelope rate [1/s] | peak abs beta [deg] | verdict |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    let mut csv = Csv::new(&[
        "actuator",
        "controller",
        "perturbation",
        "rightmost_re",
        "rightmost_im",
        "branch",
        "linear_stable",
        "status",
        "toppled_at_s",
        "residual_early_deg",
        "residual_late_deg",
        "envelope_rate_per_s",
        "peak_abs_beta_deg",
        "stable",
    ]);
    for c in &d.cases {
        let (j, l) = (&c.judged, &c.judged.linear);
        let sim = j.sim;
        let status = sim.map_or("not simulated".to_string(), |s| match s.toppled_at {
            Some(t) => format!("toppled at {t:.2} s"),
            None => s.status.as_str().to_string(),
        });
        let f = |g: fn(&Classified) -> f64| sim.map_or(f64::NAN, |s| g(&s));
        let _ = writeln!(
            md,
            "| {:?} | {} | {} | {} ({}) | {} | {} / {} | {} | {} | {} |",
            c.actuator,
            c.mode,
            c.perturbation,
            format_root(l.root),
            l.branch,
            status,
            deg(f(|s| s.early)),
            deg(f(|s| s.late)),
            if f(|s| s.rate).is_finite() {
                format!("{:+.4}", f(|s| s.rate))
            } else {
                "-".into()
            },
            deg(j.peak()),
            j.verdict()
        );
        csv.row(&[
            format!("{:?}", c.actuator),
            c.mode.into(),
            c.perturbation.into(),
            format!("{:.6}", l.root.re),
            format!("{:.6}", l.root.im.abs()),
            l.branch.into(),
            l.stable().to_string(),
            sim.map_or("not_simulated", |s| s.status.as_str()).into(),
            sim.and_then(|s| s.toppled_at)
                .map_or(String::new(), |t| format!("{t:.3}")),
            format!("{:.6e}", f(|s| s.early).to_degrees()),
            format!("{:.6e}", f(|s| s.late).to_degrees()),
            format!("{:.6}", f(|s| s.rate)),
            format!("{:.6}", j.peak().to_degrees()),
            j.stable().to_string(),
        ]);
    }
    (md, csv)
}

/// The numbers behind claim `n` (3, 4 or 5) in one line.
pub fn numbers(d: &Decided, n: usize) -> String {
    let line = |a: Actuator, m: &str| -> String {
        let per: Vec<String> = super::PERTURBATIONS
            .iter()
            .filter_map(|(_, p)| d.get(a, m, p).map(|c| (p, c)))
            .map(|(p, c)| {
                let j = &c.judged;
                if j.stable() {
                    format!("{p} stable, peak {} deg", deg(j.peak()))
                } else {
                    format!("{p} {}", j.verdict())
                }
            })
            .collect();
        let root = d
            .get(a, m, "ramp")
            .map_or(String::new(), |c| format_root(c.judged.linear.root));
        format!("{a:?} {m}: root {root}; {}", per.join("; "))
    };
    match n {
        3 => line(Actuator::Muscles, "none"),
        4 => format!(
            "{} / {}",
            line(Actuator::Muscles, "P"),
            line(Actuator::Torque, "P")
        ),
        _ => format!(
            "{} / {}",
            line(Actuator::Torque, "PID"),
            line(Actuator::Muscles, "PID")
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn judged(abscissa: f64, status: Status, peak: f64) -> Judged {
        Judged {
            linear: Linear {
                root: C64::new(abscissa, 0.0),
                abscissa,
                branch: "-",
            },
            sim: Some(Classified {
                status,
                early: 1.0,
                late: 0.5,
                rate: -0.01,
                toppled_at: (status == Status::Toppled).then_some(5.0),
                peak,
                ..Classified::new(status)
            }),
        }
    }

    #[test]
    fn a_loop_is_stable_only_when_linearly_stable_and_standing() {
        assert!(judged(-0.1, Status::Upright, 0.2).stable());
        assert!(judged(-0.1, Status::Swaying, 0.2).stable());
        assert!(!judged(-0.1, Status::Growing, 0.01).stable());
        assert!(!judged(-0.1, Status::Toppled, 0.5).stable());
        // Upright in simulation but linearly unstable (e.g. exactly upright): not stable.
        assert!(!judged(3.2, Status::Upright, 0.0).stable());
    }
}
