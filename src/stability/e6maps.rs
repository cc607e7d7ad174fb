//! The E6 gain maps with theory on them (docs/experiments.md, E6): the linear verdict of every
//! Kp x Kd cell of `experiments/e6_gains_<actuator>.json` (each plane: PD with Ki = 0, PID with
//! the paper's Ki) at the experiment's own start values (delay, u0, stim_gain, r_moment, l_MTC0),
//! the linear frequency response to the foot at the two sines ([`super::response`]), and
//! ([`super::e6agree`]) per map, plane and perturbation how many cells the simulation's stance
//! outcome ([`crate::outcome`]) and the linear chart agree on, and how the simulated steady sway of
//! the linearly stable cells compares with the frequency response's prediction.
//!
//! - Torque cells: the rightmost root of the torque loop. Muscle cells: the loop linearized on
//!   each side of the force-velocity kink ([`super::muscle_loop`]: both concentric, both
//!   eccentric, mixed); a cell is **linearly stable only if every branch combination is**
//!   (concentric and eccentric and mixed, the worst root decides). Marginal counts as not stable.
//!   The frequency response of a muscle cell is that of the mixed combination (under a sine one
//!   muscle shortens while the other lengthens).

use super::{loops, muscle_loop, response, torque_loop, Options, Verdict, C64};
use crate::master::{Loaded, Value};
use crate::output::{write_atomic, Csv};
use anyhow::{anyhow, Result};
use hill_physics::delay_pid::{AntiWindup, ControllerMode, DelayPidParams};
use hill_physics::muscle::{Branch, MuscleParams};
use hill_physics::pendulum::PendulumParams;
use std::path::Path;

/// The sine frequencies of (P2) (Hz), in the order of [`Cell::response`].
pub const SINES: [f64; 2] = [1.0, 0.1];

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
    /// beta / alpha of the linear loop at the sines of [`SINES`] (muscles: the mixed
    /// combination; NaN where the loop has a root on the imaginary axis there).
    pub response: [C64; 2],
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
        let m = MuscleParams::default();
        let dde = if self.muscles {
            loops::muscle_dde(
                &self.pendulum,
                &m,
                &c,
                opt.derivative,
                Branch::Concentric,
                Branch::Eccentric,
            )?
        } else {
            loops::torque_dde(&self.pendulum, &c, opt.derivative)?
        };
        let response = SINES.map(|f| {
            response::foot_response(&dde, &self.pendulum, std::f64::consts::TAU * f)
                .unwrap_or(C64::new(f64::NAN, f64::NAN))
        });
        if self.muscles {
            let s = muscle_loop(&self.pendulum, &m, &c, opt)?;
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
                response,
            })
        } else {
            Ok(Cell {
                ki,
                kp,
                kd,
                abscissa: torque_loop(&self.pendulum, &c, opt)?.abscissa(),
                branches: None,
                response,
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
        "gain_1Hz",
        "phase_1Hz_deg",
        "gain_0.1Hz",
        "phase_0.1Hz_deg",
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
            format!("{:.6e}", c.response[0].norm()),
            format!("{:.4}", c.response[0].arg().to_degrees()),
            format!("{:.6e}", c.response[1].norm()),
            format!("{:.4}", c.response[1].arg().to_degrees()),
        ]);
    }
    write_atomic(dir, &format!("e6_linear_{actuator}.csv"), &csv.into_bytes())?;
    Ok(())
}
