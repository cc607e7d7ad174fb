//! The linear stability of the loop of an experiment file, through FMI (`hill stability
//! <file>`): the continuous FMUs linearized by their directional derivatives at the file's start
//! ([`crate::master::monolithic::Monolithic::linearize`]), closed through the file's `delay_pid`
//! controller linearized as [`loops::feedback`] does it, and the rightmost roots as for the
//! in-process loops ([`Spectrum::of`]).
//!
//! What the file must be: every instance but one offers FMI 2.0 Model Exchange with directional
//! derivatives (here: muscle, contractile_element, pendulum); exactly one is a `delay_pid`, its
//! `measurement` fed from an output of the Model Exchange FMUs, and its outputs `tau`,
//! `u_flexor`, `u_extensor` (any of them) feeding their inputs. The start of each case must be
//! an equilibrium (every derivative within [`EQUILIBRIUM_TOL`] of 0), at which the controller's
//! error is zero: the upright of the E5 and E6 files, whose pendulum starts at theta = 0 and
//! whose muscles start at their static equilibrium. The controller's derivative is its backward
//! difference at the file's `step` ([`Derivative::BackwardDifference`]), as the FMU forms it.
//!
//! At the force-velocity kink of the muscle (v_CE = 0 at the upright, an event indicator of the
//! muscle FMU) the Jacobian is one-sided: the loop is linearized on every combination of sides
//! of the switching surfaces through the start ([`Side`]; for the muscle pair: both concentric,
//! both eccentric and the two mixes), and, as [`super::MuscleSpectra::verdict`] does it, the
//! worst combination decides.

use super::loops::{self, Measurement};
use super::{Derivative, Options, Spectrum};
use crate::master::monolithic::{self, Linearization, Monolithic, Side};
use crate::master::open::open_fmus;
use crate::master::{Loaded, Value};
use anyhow::{anyhow, bail, Result};
use hill_physics::delay_pid::{AntiWindup, ControllerMode, DelayPidParams};
use nalgebra::DVector;
use std::collections::BTreeMap;
use std::path::Path;

/// The largest |x'| (SI units per second) of a start that counts as an equilibrium.
pub const EQUILIBRIUM_TOL: f64 = 1e-8;

/// One case of the file, analysed.
#[derive(Debug, Clone)]
pub struct CaseLoop {
    /// The case's name (empty for a file without cases).
    pub case: String,
    /// The controller as the FMU holds it at the start.
    pub controller: DelayPidParams,
    /// The coupled Model Exchange FMUs at the start.
    pub linearization: Linearization,
    /// The closed loop's roots on each side combination of [`Linearization::sides`].
    pub spectra: Vec<Spectrum>,
}

impl CaseLoop {
    /// The side combination with the rightmost root (the first of equals), and its roots.
    pub fn worst(&self) -> (&Side, &Spectrum) {
        let mut w = 0;
        for (k, s) in self.spectra.iter().enumerate() {
            if s.abscissa() > self.spectra[w].abscissa() {
                w = k;
            }
        }
        (&self.linearization.sides[w], &self.spectra[w])
    }
}

/// Every case of the experiment file `loaded` (FMUs from `fmu_dir`), each with the start values
/// `set` applied after its own (`hill stability --set`), with `collocation` intervals.
pub fn analyse(
    loaded: Loaded,
    fmu_dir: &Path,
    collocation: usize,
    set: &BTreeMap<String, Value>,
) -> Result<Vec<CaseLoop>> {
    let opened = open_fmus(&loaded, fmu_dir)?;
    let ctrls: Vec<&String> = opened
        .names
        .iter()
        .zip(&opened.infos)
        .filter(|(_, i)| i.model_identifier == "delay_pid")
        .map(|(n, _)| n)
        .collect();
    let ctrl = match ctrls.as_slice() {
        [c] => (*c).clone(),
        _ => bail!(
            "{}: the analysis needs exactly one delay_pid instance (the controller), the file \
             has {}",
            loaded.path.display(),
            ctrls.len()
        ),
    };
    let step = loaded.exp.step;
    let points = loaded.exp.points();
    let mono = Monolithic::new(
        loaded,
        fmu_dir,
        monolithic::Options {
            sampled: vec![ctrl.clone()],
            ..monolithic::Options::default()
        },
    )?;
    let read: Vec<String> = [
        "controller",
        "Kp",
        "Ki",
        "Kd",
        "delay",
        "u0",
        "stim_gain",
        "tau_max",
        "anti_windup",
    ]
    .iter()
    .map(|v| format!("{ctrl}.{v}"))
    .collect();
    let opt = Options {
        collocation,
        ..Options::at_step(step)
    };
    let mut out = Vec::new();
    for (case, mut point) in points {
        point.extend(set.iter().map(|(k, v)| (k.clone(), v.clone())));
        let lin = mono
            .linearize(&point, &read)
            .map_err(|e| anyhow!("case \"{case}\": {e:#}"))?;
        let at = |v: &str| lin.values[&format!("{ctrl}.{v}")];
        let controller = DelayPidParams {
            controller: ControllerMode::from_code(at("controller") as i32)
                .map_err(|e| anyhow!(e))?,
            kp: at("Kp"),
            ki: at("Ki"),
            kd: at("Kd"),
            delay: at("delay"),
            u0: at("u0"),
            stim_gain: at("stim_gain"),
            tau_max: at("tau_max"),
            anti_windup: AntiWindup::from_code(at("anti_windup") as i32).map_err(|e| anyhow!(e))?,
            ..DelayPidParams::default()
        };
        let spectra = equilibrium(&lin)
            .and_then(|()| {
                lin.sides
                    .iter()
                    .map(|side| {
                        closed_loop(side, &ctrl, &controller, step)
                            .and_then(|dde| Spectrum::of(&dde, &opt))
                    })
                    .collect::<Result<Vec<_>>>()
            })
            .map_err(|e| anyhow!("case \"{case}\": {e:#}"))?;
        out.push(CaseLoop {
            case,
            controller,
            linearization: lin,
            spectra,
        });
    }
    Ok(out)
}

/// d(output) / d(control) of the controller outputs at control = 0 (D7): tau = clamp(control,
/// +-tau_max) has slope 1, u_flexor = clip(u0 + stim_gain control, 0, 1) slope stim_gain and
/// u_extensor slope -stim_gain while 0 < u0 < 1 (else the clip holds them: slope 0).
pub fn output_slope(c: &DelayPidParams, output: &str) -> Option<f64> {
    let inside = c.u0 > 0.0 && c.u0 < 1.0;
    match output {
        "tau" => Some(if c.tau_max > 0.0 { 1.0 } else { 0.0 }),
        "u_flexor" => Some(if inside { c.stim_gain } else { 0.0 }),
        "u_extensor" => Some(if inside { -c.stim_gain } else { 0.0 }),
        _ => None,
    }
}

/// Fails, naming the largest derivative, unless the start of `lin` is an equilibrium.
pub fn equilibrium(lin: &Linearization) -> Result<()> {
    if let Some((k, f)) = lin
        .f
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
    {
        if f.abs() > EQUILIBRIUM_TOL {
            bail!(
                "the start is not an equilibrium: der({}) = {f:e} at t = {} (the analysis \
                 linearizes at the start: begin at an equilibrium, e.g. the upright, and set \
                 off a forcing that moves from the start: --set pendulum.perturbation=0 for \
                 the E5 and E6 files)",
                lin.states[k],
                lin.t
            );
        }
    }
    Ok(())
}

/// The loop of one side of a linearization closed through the controller instance `ctrl` with
/// parameters `c`, whose derivative is the backward difference over `step`.
pub fn closed_loop(
    lin: &Side,
    ctrl: &str,
    c: &DelayPidParams,
    step: f64,
) -> Result<super::LinearDde> {
    let n = lin.a.nrows();
    let mut input = DVector::<f64>::zeros(n);
    for p in &lin.inputs {
        let out = p
            .from
            .strip_prefix(&format!("{ctrl}."))
            .ok_or_else(|| anyhow!("{} -> {}: only the controller may be sampled", p.from, p.to))?;
        let slope = output_slope(c, out).ok_or_else(|| {
            anyhow!(
                "{} -> {}: the analysis linearizes the controller outputs tau, u_flexor and \
                 u_extensor, not {out}",
                p.from,
                p.to
            )
        })?;
        input += &p.gain * slope;
    }
    let measurement = format!("{ctrl}.measurement");
    let mut value = None;
    for p in &lin.outputs {
        if p.to != measurement {
            bail!(
                "{} -> {}: the analysis closes the loop through {measurement} only",
                p.from,
                p.to
            );
        }
        value = Some(p.gain.clone());
    }
    let value = value.ok_or_else(|| {
        anyhow!("nothing of the Model Exchange FMUs is connected to {measurement}")
    })?;
    let fb = loops::feedback(c, Derivative::BackwardDifference { step })?;
    loops::close(
        lin.a.clone(),
        input,
        &Measurement { value, rate: None },
        &fb,
        c.delay,
    )
}

/// The cases as a Markdown table: the controller, the rightmost root and its verdict, the
/// largest |x'| at the start, and the next roots.
pub fn table(title: &str, cases: &[CaseLoop]) -> String {
    let mut md = format!(
        "Rightmost characteristic roots (1/s) of {title} linearized at its start through the \
         FMUs' directional derivatives (the states: {}); on a switching surface (an event \
         indicator zero at the start) the worst side combination, given as the indicators' signs \
         there.\n\n| case | controller | rightmost root | verdict | side | max abs(x') at start | \
         next roots |\n|---|---|---|---|---|---|---|\n",
        cases
            .first()
            .map(|c| c.linearization.states.join(", "))
            .unwrap_or_default()
    );
    for c in cases {
        let k = &c.controller;
        let ctrl = match k.controller {
            ControllerMode::None => "none".to_string(),
            ControllerMode::P => format!("P {}", k.kp),
            ControllerMode::Pid => format!("PID {} / {} / {}", k.kp, k.ki, k.kd),
        };
        let (side, s) = c.worst();
        let next: Vec<String> = s
            .roots
            .iter()
            .skip(1)
            .filter(|r| r.im >= 0.0)
            .take(2)
            .map(|r| super::report::format_root(*r))
            .collect();
        let f = c
            .linearization
            .f
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        let signs: Vec<String> = side
            .signs
            .iter()
            .map(|(n, v)| format!("{n} {}", if *v < 0.0 { "< 0" } else { "> 0" }))
            .collect();
        md.push_str(&format!(
            "| {} | {ctrl}, delay {} s | {} | {} | {} | {f:.1e} | {} |\n",
            c.case.replace('|', "\\|"),
            k.delay,
            super::report::format_root(s.rightmost()),
            s.verdict().name(),
            if signs.is_empty() {
                "-".to_string()
            } else {
                signs.join(", ")
            },
            next.join("; ")
        ));
    }
    md
}
