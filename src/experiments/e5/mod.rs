//! E5, Fig. 4: the pendulum with the torque generator or the muscle pair, without feedback, with
//! the P and with the PID controller, for the three foot perturbations; feedback delay 0.1 s.
//!
//! The experiment files `experiments/e5_torque.json` and `experiments/e5_muscles.json` are generated
//! from the calibration ([`crate::stance::calibrate`]) by `hill calibrate`; a test fails when the
//! committed files differ from what the calibration gives. Each case is co-simulated with the FMUs
//! by the Rust master and compared with the monolithic reference of [`crate::stance::reference`]
//! and with the FMUs' own monolithic integration ([`mono`]).

pub mod calgrid;
pub mod delay;
pub mod fig4;
pub mod mono;
pub mod search;
pub mod sensitivity;
pub mod study;
pub mod verdict;

use crate::master::{Algorithm, Experiment, Loaded, Prepared, Value};
use crate::stance::{self, Actuator, Calibration, Trace};
use anyhow::{anyhow, Result};
use hill_physics::delay_pid::ControllerMode;
use hill_physics::muscle::MuscleParams;
use hill_physics::pendulum::{PendulumParams, Perturbation};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The calibration's intrinsic stiffness: static joint stiffness MARGIN m g h ([`stance::K_E5`]).
pub const MARGIN: f64 = stance::K_E5;
pub const STOP: f64 = 20.0;
pub const STEP: f64 = 1e-3;
/// Fixed Dormand-Prince step of the monolithic reference (s). It divides the delay and the ramp's
/// 1 s; against h / 2 the reference moves by at most 8.7e-7 deg over the 18 cases (2.2e-8 deg
/// in the 14 that stay upright; BENCHMARKS.md).
pub const REFERENCE_STEP: f64 = 2.5e-4;
/// The small initial tilt of the torque generator without feedback (deg).
pub const TILT_DEG: f64 = 1e-3;
pub const MODES: [(ControllerMode, &str, i32); 3] = [
    (ControllerMode::None, "none", 0),
    (ControllerMode::P, "P", 1),
    (ControllerMode::Pid, "PID", 2),
];
pub const PERTURBATIONS: [(Perturbation, &str); 3] = [
    (Perturbation::Ramp, "ramp"),
    (Perturbation::Sine1Hz, "1 Hz"),
    (Perturbation::Sine01Hz, "0.1 Hz"),
];

pub fn calibration() -> Result<Calibration> {
    stance::calibrate(&MuscleParams::default(), &PendulumParams::default(), MARGIN)
}

fn num(x: f64) -> Value {
    Value::Number(x)
}

fn refs(pairs: &[(&str, Value)]) -> BTreeMap<String, Value> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect()
}

/// The experiment file of one actuator, with the calibrated parameters.
pub fn experiment(actuator: Actuator, cal: &Calibration) -> Experiment {
    let muscles = actuator == Actuator::Muscles;
    let mut fmus = BTreeMap::new();
    fmus.insert("pendulum".to_string(), "pendulum".into());
    fmus.insert("ctrl".to_string(), "delay_pid".into());
    let mut connections = vec![crate::master::experiment::Connection {
        from: "pendulum.beta".into(),
        to: "ctrl.measurement".into(),
    }];
    let mut order = vec!["ctrl".to_string()];
    let mut start = refs(&[
        ("pendulum.r_moment", num(cal.r_moment)),
        ("pendulum.l_MTC0", num(cal.l_mtc0)),
        ("pendulum.interpolate_inputs", Value::Bool(true)),
        // Upright: the FMU's default theta_start (1 deg) is for its default experiment.
        ("pendulum.theta_start", num(0.0)),
        ("ctrl.delay", num(0.1)),
        ("ctrl.u0", num(cal.u0)),
        ("ctrl.stim_gain", num(cal.stim_gain)),
    ]);
    if muscles {
        for m in ["flexor", "extensor"] {
            fmus.insert(m.to_string(), "muscle".into());
            order.push(m.to_string());
            let c = |a: &str, b: &str| crate::master::experiment::Connection {
                from: a.to_string(),
                to: b.to_string(),
            };
            connections.push(c(&format!("ctrl.u_{m}"), &format!("{m}.u")));
            connections.push(c(&format!("pendulum.l_MTC_{m}"), &format!("{m}.l_MTC")));
            connections.push(c(&format!("pendulum.v_MTC_{m}"), &format!("{m}.v_MTC")));
            // The MTC acceleration: second-order hold of l_MTC inside the muscle's step (without
            // it the serial damper force lags by O(h); docs/models/muscle.md (M14), BENCHMARKS.md).
            connections.push(c(&format!("pendulum.a_MTC_{m}"), &format!("{m}.a_MTC")));
            connections.push(c(&format!("{m}.F_MTC"), &format!("pendulum.F_{m}")));
            start.insert(format!("{m}.interpolate_u"), Value::Bool(true));
            // In equilibrium with the controller's u0 at the start (not the FMU's resting default).
            start.insert(format!("{m}.gamma_start_is_u"), Value::Bool(true));
        }
        start.insert("ctrl.anti_windup".into(), num(1.0));
    } else {
        connections.push(crate::master::experiment::Connection {
            from: "ctrl.tau".into(),
            to: "pendulum.tau".into(),
        });
        start.insert("ctrl.anti_windup".into(), num(0.0));
    }
    order.push("pendulum".to_string());
    let (kp, ki, kd) = if muscles {
        (1.0, 0.3, 0.3)
    } else {
        (500.0, 50.0, 500.0)
    };
    let mut cases = Vec::new();
    for (_, mname, mcode) in MODES {
        for (pert, pname) in PERTURBATIONS {
            cases.push(crate::master::experiment::Case {
                name: format!("{mname} | {pname}"),
                set: refs(&[
                    ("ctrl.controller", num(f64::from(mcode))),
                    ("ctrl.Kp", num(kp)),
                    ("ctrl.Ki", num(ki)),
                    ("ctrl.Kd", num(kd)),
                    ("pendulum.perturbation", num(f64::from(pert.code()))),
                ]),
            });
        }
    }
    let (name, what) = if muscles {
        ("e5_muscles", "the antagonistic muscle pair")
    } else {
        ("e5_torque", "the direct torque generator")
    };
    let mut record = vec![
        "pendulum.beta".to_string(),
        "pendulum.theta".to_string(),
        "pendulum.alpha".to_string(),
    ];
    if muscles {
        record.extend(
            [
                "ctrl.u_flexor",
                "ctrl.u_extensor",
                "flexor.F_MTC",
                "extensor.F_MTC",
            ]
            .map(String::from),
        );
    } else {
        record.push("ctrl.tau".to_string());
    }
    Experiment {
        name: name.into(),
        description: format!(
            "Fig. 4 with {what}: no feedback / P / PID x ramp / 1 Hz / 0.1 Hz, feedback delay 0.1 s. Moment arm, l_MTC0, \
             co-contraction u0 and stim_gain from the calibration of `hill calibrate` (moment arm of the human Achilles tendon, \
             co-contraction for a static joint stiffness of {MARGIN} m g h; stim_gain equalises the static loop gains of both actuators)."
        ),
        fmus,
        order,
        start_values: start,
        connections,
        algorithm: Algorithm::GaussSeidel,
        start: 0.0,
        stop: STOP,
        step: STEP,
        record,
        events: vec![],
        cases,
        sweep: BTreeMap::new(),
        evaluate_at: None,
        variable_step: None,
    }
}

pub fn experiment_path(root: &Path, actuator: Actuator) -> PathBuf {
    root.join(match actuator {
        Actuator::Torque => "experiments/e5_torque.json",
        Actuator::Muscles => "experiments/e5_muscles.json",
    })
}

pub fn experiment_json(actuator: Actuator, cal: &Calibration) -> Result<String> {
    Ok(serde_json::to_string_pretty(&experiment(actuator, cal))? + "\n")
}

/// One case of the figure: both the co-simulation and the reference.
#[derive(Debug, Clone)]
pub struct CaseResult {
    pub actuator: Actuator,
    pub mode: &'static str,
    pub perturbation: &'static str,
    /// The first [`STOP`] s of the co-simulation (the 20 s window of the table and the traces).
    pub cosim: Trace,
    pub reference: Trace,
    /// The whole co-simulation of [`crate::outcome::LONG_STOP`] s.
    pub long: Long,
}

/// A long co-simulation with what Fig. 4 plots.
#[derive(Debug, Clone, Default)]
pub struct Long {
    pub t: Vec<f64>,
    pub beta: Vec<f64>,
    pub alpha: Vec<f64>,
    /// The joint torque of the actuator (N m): ctrl.tau, or r (F_flexor - F_extensor) (P4).
    pub torque: Vec<f64>,
    /// The stimulations of flexor and extensor (empty for the torque generator).
    pub u_flexor: Vec<f64>,
    pub u_extensor: Vec<f64>,
    pub toppled_at: Option<f64>,
}

impl Long {
    fn of(r: &crate::master::RunResult, actuator: Actuator, r_moment: f64) -> Result<Self> {
        let col = |n: &str| r.column(n).ok_or_else(|| anyhow!("{n} not recorded"));
        let (torque, u_flexor, u_extensor) = match actuator {
            Actuator::Torque => (col("ctrl.tau")?, Vec::new(), Vec::new()),
            Actuator::Muscles => {
                let (f, e) = (col("flexor.F_MTC")?, col("extensor.F_MTC")?);
                let tau = f.iter().zip(&e).map(|(f, e)| r_moment * (f - e)).collect();
                (tau, col("ctrl.u_flexor")?, col("ctrl.u_extensor")?)
            }
        };
        Ok(Self {
            t: r.times.clone(),
            beta: col("pendulum.beta")?,
            alpha: col("pendulum.alpha")?,
            torque,
            u_flexor,
            u_extensor,
            toppled_at: r.ended_early.as_ref().map(|(t, _)| *t),
        })
    }

    /// The first `stop` s as a [`Trace`] (the rows a run to `stop` records).
    fn window(&self, start: f64, stop: f64) -> Trace {
        let n = ((stop - start) / STEP - 1e-9).ceil().max(0.0) as usize + 1;
        let n = n.min(self.t.len());
        Trace {
            t: self.t[..n].to_vec(),
            beta: self.beta[..n].to_vec(),
            toppled_at: self.toppled_at.filter(|&t| t <= stop),
        }
    }
}

impl CaseResult {
    /// max |beta_cosim - beta_reference| over the common time span (rad).
    pub fn coupling_error(&self) -> f64 {
        let n = self.cosim.beta.len().min(self.reference.beta.len());
        (0..n)
            .map(|k| (self.cosim.beta[k] - self.reference.beta[k]).abs())
            .fold(0.0, f64::max)
    }
}

/// The co-simulation, or the reference.
enum Run {
    Cosim(Long),
    Reference(Trace),
}

/// Run all 18 cases (co-simulation through the FMUs, and the reference), on all cores: the 18
/// co-simulations share one [`Prepared`] per experiment file, each run with its own instances.
/// The co-simulations run to [`crate::outcome::LONG_STOP`] (the files' stop time raised in
/// memory; the first [`STOP`] s are the rows a run to STOP records), the references to STOP.
pub fn simulate(
    root: &Path,
    fmu_dir: &Path,
    cal: &Calibration,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Vec<CaseResult>> {
    const ACTUATORS: [Actuator; 2] = [Actuator::Torque, Actuator::Muscles];
    let preps = ACTUATORS
        .iter()
        .map(|&a| {
            let mut loaded = Loaded::from_file(&experiment_path(root, a))?;
            loaded.exp.stop = crate::outcome::LONG_STOP;
            Prepared::new(loaded, fmu_dir)
        })
        .collect::<Result<Vec<_>>>()?;
    let points: Vec<_> = preps.iter().map(Prepared::points).collect();
    // Largest first (muscle references, muscle co-simulations, then the torque runs).
    let mut jobs = Vec::new();
    for a in [1, 0] {
        for reference in [true, false] {
            jobs.extend((0..points[a].len()).map(|k| (a, k, reference)));
        }
    }
    let traces = crate::par::map(&jobs, |&(a, k, reference)| -> Result<Run> {
        let (mode, mname, _) = MODES[k / 3];
        let (pert, pname) = PERTURBATIONS[k % 3];
        if reference {
            // Sampled at the 1 ms communication points.
            let every = (STEP / REFERENCE_STEP).round() as usize;
            Ok(Run::Reference(stance::reference(
                &stance::e5_setup(ACTUATORS[a], mode, pert, cal),
                STOP,
                REFERENCE_STEP,
                every,
            )?))
        } else {
            let t = Long::of(&preps[a].run(&points[a][k].1)?, ACTUATORS[a], cal.r_moment)?;
            progress(&format!("{:?} {mname} {pname}", ACTUATORS[a]));
            Ok(Run::Cosim(t))
        }
    });
    let mut by_job: BTreeMap<(usize, usize, bool), Run> = BTreeMap::new();
    for (job, t) in jobs.iter().zip(traces) {
        by_job.insert(*job, t?);
    }
    let mut out = Vec::new();
    for (a, &actuator) in ACTUATORS.iter().enumerate() {
        for k in 0..points[a].len() {
            let (cosim, reference) = (by_job.remove(&(a, k, false)), by_job.remove(&(a, k, true)));
            let (Some(Run::Cosim(long)), Some(Run::Reference(reference))) = (cosim, reference)
            else {
                continue;
            };
            out.push(CaseResult {
                actuator,
                mode: MODES[k / 3].1,
                perturbation: PERTURBATIONS[k % 3].1,
                cosim: long.window(0.0, STOP),
                reference,
                long,
            });
        }
    }
    Ok(out)
}

/// The 20 s rule: actuator a did better than b when it stayed upright where b toppled, or both
/// stayed upright and its peak |beta| is smaller. Both toppled: neither did better (toppling
/// later is not better). The verdicts by stability are those of [`verdict`].
fn better(a: &Trace, b: &Trace) -> bool {
    match (a.toppled_at, b.toppled_at) {
        (None, Some(_)) => true,
        (None, None) => a.peak_abs() < b.peak_abs(),
        (Some(_), _) => false,
    }
}

/// The verdicts on claims 3 to 5 (docs/experiments.md, "The paper's five claims") from the 18 traces of one study.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Claims {
    /// 3: without feedback the muscle-driven pendulum does not topple (all perturbations).
    pub c3: bool,
    /// 4: with P the muscles do better than the torque generator for all three perturbations.
    pub c4: bool,
    /// 5: with PID the torque generator does better (all three perturbations).
    pub c5: bool,
}

pub fn claims(get: &dyn Fn(Actuator, &str, &str) -> Option<Trace>) -> Claims {
    let all = |f: &dyn Fn(&str) -> bool| PERTURBATIONS.iter().all(|(_, p)| f(p));
    let pair = |mode: &str, p: &str| {
        (
            get(Actuator::Muscles, mode, p),
            get(Actuator::Torque, mode, p),
        )
    };
    Claims {
        c3: all(&|p| get(Actuator::Muscles, "none", p).is_some_and(|t| t.toppled_at.is_none())),
        c4: all(&|p| matches!(pair("P", p), (Some(m), Some(t)) if better(&m, &t))),
        c5: all(&|p| matches!(pair("PID", p), (Some(m), Some(t)) if better(&t, &m))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The committed experiment files are what the calibration gives.
    #[test]
    fn experiment_files_are_current() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let cal = calibration().unwrap_or_else(|e| unreachable!("{e}"));
        for act in [Actuator::Torque, Actuator::Muscles] {
            let path = experiment_path(root, act);
            let committed = std::fs::read_to_string(&path).unwrap_or_default();
            let generated = experiment_json(act, &cal).unwrap_or_else(|e| unreachable!("{e}"));
            assert!(
                committed == generated,
                "{} is stale: run `cargo run --release -- calibrate`",
                path.display()
            );
        }
    }

    #[test]
    fn calibration_meets_its_criterion() {
        let cal = calibration().unwrap_or_else(|e| unreachable!("{e}"));
        // The rule: the anatomical moment arm, and the u0 of K = 1.25 m g h.
        assert_eq!(cal.r_moment, 0.05);
        assert!((cal.stiffness / cal.gravity_stiffness - 1.25).abs() < 1e-6);
        // K independently: the static torque of the pair (S2) by a wider central difference.
        let p = MuscleParams::default()
            .validate()
            .unwrap_or_else(|e| unreachable!("{e}"));
        let f = |l: f64| {
            hill_physics::muscle::statics::static_force(&p, cal.u0, l)
                .unwrap_or_else(|e| unreachable!("{e}"))
        };
        let tau = |b: f64| {
            cal.r_moment * (f(cal.l_mtc0 - cal.r_moment * b) - f(cal.l_mtc0 + cal.r_moment * b))
        };
        let k = -(tau(1e-3) - tau(-1e-3)) / 2e-3;
        let mgh = 50.0 * 9.81 * 0.95;
        assert!((k / (1.25 * mgh) - 1.0).abs() < 1e-3, "{k}");
        // The measured human stiffness is reachable by the same rule.
        let soft = stance::calibrate(&MuscleParams::default(), &PendulumParams::default(), 0.64)
            .unwrap_or_else(|e| unreachable!("{e}"));
        assert!((soft.stiffness / soft.gravity_stiffness - 0.64).abs() < 1e-6);
        // Independent check of l_MTC0: the static equilibrium there puts the CE at (1 + x0) l_opt.
        let p = MuscleParams::default()
            .validate()
            .unwrap_or_else(|e| unreachable!("{e}"));
        let l_ce =
            hill_physics::muscle::equilibrium_l_ce(&p, cal.u0, cal.l_mtc0).unwrap_or(f64::NAN);
        assert!((l_ce - p.l_ce_opt * (1.0 + cal.x0)).abs() < 1e-9, "{l_ce}");
    }
}
