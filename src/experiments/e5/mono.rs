//! E5 against the monolithic FMU integration ([`crate::master::monolithic`]): the same experiment
//! files, the pendulum and the muscles integrated through their FMI 2.0 Model Exchange
//! interface as one ODE (Dormand-Prince 5(4), rtol 1e-10), the `delay_pid` controller stepped as
//! co-simulation at the 1 ms output points exactly as the co-simulation steps it (first in the
//! Gauss-Seidel order, its outputs moving linearly over each step as the FMUs' `interpolate_u` /
//! `interpolate_inputs` make them). The co-simulation's difference to it is the coupling error
//! among the continuous FMUs alone; [`crate::stance::reference`] (in-process, continuous PID,
//! exact delay) also counts the controller's sampling.

use super::{experiment_path, CaseResult, STOP};
use crate::master::monolithic::{Monolithic, Options};
use crate::master::Loaded;
use crate::stance::{Actuator, Trace};
use anyhow::{anyhow, Result};
use std::fmt::Write;
use std::path::Path;

/// The instance of the E5 files that is stepped as co-simulation (no Model Exchange).
pub const SAMPLED: &str = "ctrl";

/// The monolithic runs of the 18 cases, in the order of [`super::simulate`] (torque, then
/// muscles; per file its cases), to [`STOP`], on all cores.
pub fn simulate(root: &Path, fmu_dir: &Path) -> Result<Vec<Trace>> {
    const ACTUATORS: [Actuator; 2] = [Actuator::Torque, Actuator::Muscles];
    let monos = ACTUATORS
        .iter()
        .map(|&a| {
            let mut loaded = Loaded::from_file(&experiment_path(root, a))?;
            loaded.exp.stop = STOP;
            let opts = Options {
                sampled: vec![SAMPLED.to_string()],
                ..Options::default()
            };
            Monolithic::new(loaded, fmu_dir, opts)
        })
        .collect::<Result<Vec<_>>>()?;
    let mut jobs = Vec::new();
    // Muscles first (the longer runs).
    for a in [1, 0] {
        jobs.extend((0..monos[a].loaded.exp.points().len()).map(|k| (a, k)));
    }
    let points: Vec<_> = monos.iter().map(|m| m.loaded.exp.points()).collect();
    let runs = crate::par::map(&jobs, |&(a, k)| -> Result<Trace> {
        let r = monos[a].run(&points[a][k].1)?;
        Ok(Trace {
            t: r.times.clone(),
            beta: r
                .column("pendulum.beta")
                .ok_or_else(|| anyhow!("pendulum.beta not recorded"))?,
            toppled_at: r.ended_early.as_ref().map(|(t, _)| *t),
        })
    });
    let mut by_job = std::collections::BTreeMap::new();
    for (job, r) in jobs.iter().zip(runs) {
        by_job.insert(*job, r?);
    }
    // (actuator, case) order: torque first, as the co-simulation results.
    Ok(by_job.into_values().collect())
}

/// max |beta_cosim - beta_monolithic| over the output points both runs reached (rad): the
/// co-simulation's coupling error against the FMUs themselves.
pub fn coupling_error(cosim: &Trace, mono: &Trace) -> f64 {
    cosim
        .t
        .iter()
        .zip(&cosim.beta)
        .zip(mono.t.iter().zip(&mono.beta))
        .filter(|((ta, _), (tb, _))| (*ta - *tb).abs() < 1e-9)
        .map(|((_, a), (_, b))| (a - b).abs())
        .fold(0.0, f64::max)
}

/// The report's section on the two references of the coupling error, with the worst cases.
pub fn section(results: &[CaseResult], monos: &[Trace]) -> String {
    let mut worst_ref: (f64, String) = (0.0, String::new());
    let mut worst_mono: (f64, String) = (0.0, String::new());
    let mut worst_torque = 0.0f64;
    for (r, m) in results.iter().zip(monos) {
        let name = format!("{:?} {} {}", r.actuator, r.mode, r.perturbation);
        let pr = 100.0 * r.coupling_error() / r.reference.peak_abs().max(1e-300);
        let pm = 100.0 * coupling_error(&r.cosim, m) / m.peak_abs().max(1e-300);
        if pr > worst_ref.0 {
            worst_ref = (pr, name.clone());
        }
        if pm > worst_mono.0 {
            worst_mono = (pm, name);
        }
        if r.actuator == Actuator::Torque {
            worst_torque = worst_torque.max(coupling_error(&r.cosim, m).to_degrees());
        }
    }
    let mut md = String::new();
    let _ = writeln!(md, "## E5: the coupling error against two references\n");
    let _ = writeln!(
        md,
        "The E5 table gives the co-simulation's coupling error against two references:\n\n\
         - `coupling error` against `stance::reference` (`src/stance.rs`): the same equations \
         in-process as one ODE with fixed 0.25 ms Dormand-Prince steps, the PID continuous and its \
         0.1 s delay exact (the delayed beta Hermite-interpolated from the reference's own \
         trajectory). It counts the coupling of the continuous models AND the controller's \
         sampling at the 1 ms communication points (the delay_pid FMU samples beta there).\n\
         - `vs monolithic FMUs` (`src/master/monolithic/`, `hill run <file> --monolithic \
         --sampled ctrl`): the FMUs themselves, the pendulum and the muscles through their FMI 2.0 \
         Model Exchange interface as one ODE (Dormand-Prince 5(4), rtol 1e-10, state and time \
         events), the delay_pid FMU stepped as co-simulation at the same 1 ms points as in the \
         co-simulation (first in the Gauss-Seidel order, its outputs moving linearly over each \
         step as `interpolate_u` / `interpolate_inputs` make them in the co-simulation). It \
         counts only the coupling among the continuous FMUs (muscles and pendulum) and the \
         solvers' tolerances: the controller is sampled, not delayed exactly, in both runs.\n"
    );
    let _ = writeln!(
        md,
        "Largest against `stance::reference`: {:.3} % of the peak ({}); against the monolithic \
         FMU integration: {:.2e} % of the peak ({}). The torque generator's cases have no \
         coupling between continuous FMUs (the pendulum is the only one): there the two runs \
         differ by at most {:.1e} deg (the solvers' tolerances), so their whole difference to \
         `stance::reference` is the controller's sampling.\n",
        worst_ref.0, worst_ref.1, worst_mono.0, worst_mono.1, worst_torque
    );
    md
}
