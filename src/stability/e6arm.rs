//! The linear chart of the E6 arm map (`experiments/e6_arm_cocontraction.json`, docs/figures.md):
//! per controller of the file (no feedback, P and PID with the paper's muscle gains) and per
//! moment arm r x co-contraction u0, the rightmost root of the muscle loop linearized at the
//! upright ([`super::muscle_loop`], the worst of the force-velocity kink's branch combinations,
//! as the gain maps), with l_MTC0 and stim_gain fixed at the file's start values (the E5
//! calibration). Written to `e6_linear_arm.csv`; scripts/e6.py draws its zero contour on the map.

use super::e6maps::{base_of, number, sweep_of};
use super::{muscle_loop, Options, Verdict};
use crate::master::Loaded;
use crate::output::{write_atomic, Csv};
use anyhow::Result;
use hill_physics::delay_pid::{ControllerMode, DelayPidParams};
use hill_physics::muscle::MuscleParams;
use std::path::Path;

/// The experiment file of the arm map, relative to the repository root.
pub const FILE: &str = "experiments/e6_arm_cocontraction.json";

/// The controllers of the file's cases: (name, controller with its gains), in case order.
fn controllers(base: &DelayPidParams, l: &Loaded) -> Vec<(String, DelayPidParams)> {
    let mut out: Vec<(String, DelayPidParams)> = Vec::new();
    for c in &l.exp.cases {
        let name = c.name.split(" | ").next().unwrap_or_default().to_string();
        if out.iter().any(|(n, _)| *n == name) {
            continue;
        }
        let get = |k: &str| number(c.set.get(k)).unwrap_or(0.0);
        let controller = match get("ctrl.controller") as i64 {
            1 => ControllerMode::P,
            2 => ControllerMode::Pid,
            _ => ControllerMode::None,
        };
        out.push((
            name,
            DelayPidParams {
                controller,
                kp: get("ctrl.Kp"),
                ki: get("ctrl.Ki"),
                kd: get("ctrl.Kd"),
                ..*base
            },
        ));
    }
    out
}

/// Compute the chart and write `dir/e6_linear_arm.csv` (mode, r_moment, u0, abscissa_per_s,
/// verdict; an empty abscissa where the loop has no upright equilibrium to linearize at).
pub fn run(root: &Path, dir: &Path, opt: &Options) -> Result<()> {
    let path = root.join(FILE);
    let l = Loaded::from_file(&path)?;
    let (pendulum, base) = base_of(&path, &l.exp)?;
    let rs = sweep_of(&path, &l.exp, "pendulum.r_moment")?;
    let us = sweep_of(&path, &l.exp, "ctrl.u0")?;
    let mut todo = Vec::new();
    for (name, c) in controllers(&base, &l) {
        for &r in &rs {
            for &u0 in &us {
                todo.push((name.clone(), r, u0, DelayPidParams { u0, ..c }));
            }
        }
    }
    let m = MuscleParams::default();
    let roots = crate::par::map(&todo, |(_, r, _, c)| {
        let p = hill_physics::pendulum::PendulumParams {
            r_moment: *r,
            ..pendulum
        };
        muscle_loop(&p, &m, c, opt).ok().map(|s| s.abscissa())
    });
    let mut csv = Csv::new(&["mode", "r_moment", "u0", "abscissa_per_s", "verdict"]);
    for ((name, r, u0, _), a) in todo.iter().zip(roots) {
        csv.row(&[
            name.clone(),
            format!("{r}"),
            format!("{u0}"),
            a.map_or(String::new(), |a| format!("{a:.6e}")),
            a.map_or("no equilibrium", |a| Verdict::of(a).name())
                .to_string(),
        ]);
    }
    write_atomic(dir, "e6_linear_arm.csv", &csv.into_bytes())?;
    Ok(())
}
