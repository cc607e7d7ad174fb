//! E5, Fig. 4: the pendulum with the torque generator or the muscle pair, without feedback, with
//! the P and with the PID controller, for the three foot perturbations; feedback delay 0.1 s.
//!
//! The experiment files `experiments/e5_torque.json` and `experiments/e5_muscles.json` are generated
//! from the calibration ([`crate::stance::calibrate`]) by `hill calibrate`; a test fails when the
//! committed files differ from what the calibration gives. Each case is co-simulated with the FMUs
//! by the Rust master and compared with the monolithic reference of [`crate::stance::reference`]
//! and with the FMUs' own monolithic integration ([`super::e5_mono`]).

use crate::master::{Algorithm, Experiment, Loaded, Prepared, Value};
use crate::output::{write_atomic, Csv};
use crate::stance::{self, Actuator, Calibration, Trace};
use anyhow::{anyhow, Result};
use hill_physics::delay_pid::ControllerMode;
use hill_physics::muscle::MuscleParams;
use hill_physics::pendulum::{PendulumParams, Perturbation};
use std::collections::BTreeMap;
use std::fmt::Write;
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
/// later is not better). The verdicts by stability are those of [`super::e5_verdict`].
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

fn yes(b: bool) -> &'static str {
    if b {
        "holds"
    } else {
        "does not hold"
    }
}

/// What [`run`] returns: the Markdown, the calibration, the 20 s verdicts on claims 3-5, the
/// verdicts by stability ([`super::e5_verdict`]), the report's section on the two references of
/// the coupling error ([`super::e5_mono::section`]), the 18 cases and the appendix on the 20 s rule.
pub type Outcome = (
    String,
    Calibration,
    Claims,
    super::e5_verdict::Decided,
    String,
    Vec<CaseResult>,
    String,
);

/// Run E5 and write its outputs; returns the Markdown, the calibration and the verdicts on claims 3-5.
pub fn run(
    root: &Path,
    fmu_dir: &Path,
    out: &Path,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Outcome> {
    let cal = calibration()?;
    let results = simulate(root, fmu_dir, &cal, progress)?;
    let monos = super::e5_mono::simulate(root, fmu_dir)?;
    if monos.len() != results.len() {
        return Err(anyhow!(
            "{} monolithic runs for {} cases",
            monos.len(),
            results.len()
        ));
    }
    // Traces.
    for r in &results {
        let stem = format!(
            "e5_{:?}_{}_{}",
            r.actuator,
            r.mode,
            r.perturbation.replace([' ', '.'], "")
        )
        .to_lowercase();
        let mut csv = Csv::new(&["time_s", "beta_cosim_rad", "beta_reference_rad"]);
        for (k, t) in r.cosim.t.iter().enumerate() {
            let rb = r
                .reference
                .beta
                .get(k)
                .map_or(String::new(), |b| b.to_string());
            csv.row(&[t.to_string(), r.cosim.beta[k].to_string(), rb]);
        }
        write_atomic(
            &out.join("e5_traces"),
            &format!("{stem}.csv"),
            &csv.into_bytes(),
        )?;
    }
    // Table.
    let mut csv = Csv::new(&[
        "actuator",
        "controller",
        "perturbation",
        "toppled_at_s",
        "peak_abs_beta_deg",
        "rms_beta_deg",
        "reference_peak_abs_beta_deg",
        "coupling_error_deg",
        "coupling_error_pct_of_peak",
        "monolithic_toppled_at_s",
        "coupling_error_vs_monolithic_deg",
        "coupling_error_vs_monolithic_pct_of_peak",
    ]);
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## E5: Fig. 4, stance with torque generator and muscle pair\n"
    );
    let _ = writeln!(
        md,
        "Calibration (procedure in `src/stance.rs`, `calibrate`): moment arm r = {} m, upright CE length x0 = {} (l_CE/l_CE,opt - 1), \
         co-contraction u0 = {:.4}, l_MTC0 = {:.6} m; static joint stiffness {:.0} N m/rad = {:.2} m g h; torque per unit stimulation \
         {:.0} N m, stim_gain = {:.5} (muscle Kp = 1 has the static torque gain of torque Kp = 500 N m/rad).\n",
        cal.r_moment, cal.x0, cal.u0, cal.l_mtc0, cal.stiffness, cal.stiffness / cal.gravity_stiffness, cal.torque_per_stimulation, cal.stim_gain
    );
    let _ = writeln!(md, "The first 20 s of each case (the E5 files' stop time; the 60 s status follows below):\n\n| actuator | controller | perturbation | toppled at (first 20 s) [s] | peak abs beta, 0-20 s [deg] | RMS beta [deg] | reference peak [deg] | coupling error [deg] | of peak | vs monolithic FMUs [deg] | of peak |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|");
    let mut worst_pct: f64 = 0.0;
    for (r, mono) in results.iter().zip(&monos) {
        let ce = r.coupling_error();
        let cm = super::e5_mono::coupling_error(&r.cosim, mono);
        let pm = 100.0 * cm / mono.peak_abs().max(1e-300);
        let pct = 100.0 * ce / r.reference.peak_abs().max(1e-300);
        worst_pct = worst_pct.max(pct);
        let topple = r
            .cosim
            .toppled_at
            .map_or("-".to_string(), |t| format!("{t:.3}"));
        csv.row(&[
            format!("{:?}", r.actuator),
            r.mode.into(),
            r.perturbation.into(),
            topple.clone(),
            format!("{:.6}", r.cosim.peak_abs().to_degrees()),
            format!("{:.6}", r.cosim.rms().to_degrees()),
            format!("{:.6}", r.reference.peak_abs().to_degrees()),
            format!("{:.3e}", ce.to_degrees()),
            format!("{pct:.3}"),
            mono.toppled_at
                .map_or("-".to_string(), |t| format!("{t:.6}")),
            format!("{:.3e}", cm.to_degrees()),
            format!("{pm:.2e}"),
        ]);
        let _ = writeln!(
            md,
            "| {:?} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.2e} | {:.2} % | {:.2e} | {:.1e} % |",
            r.actuator,
            r.mode,
            r.perturbation,
            topple,
            r.cosim.peak_abs().to_degrees(),
            r.cosim.rms().to_degrees(),
            r.reference.peak_abs().to_degrees(),
            ce.to_degrees(),
            pct,
            cm.to_degrees(),
            pm
        );
    }
    write_atomic(out, "e5_table.csv", &csv.into_bytes())?;
    let c = claims(&|a, m, p| {
        results
            .iter()
            .find(|r| r.actuator == a && r.mode == m && r.perturbation == p)
            .map(|r| r.cosim.clone())
    });
    let _ = writeln!(md, "\nCoupling error of the 1 ms Gauss-Seidel co-simulation against the monolithic reference ({} ms Dormand-Prince steps on the coupled ODE, the delayed measurement Hermite-interpolated from its own trajectory): largest {worst_pct:.2} % of the reference's peak |beta| (target 1 %).\n", REFERENCE_STEP * 1e3);
    let mut twenty = String::new();
    let _ = writeln!(
        twenty,
        "## Appendix: the 20 s rule\n\nThe rule of the first reproduction, kept for comparison: a loop did better when it was upright at 20 s (the E5 files' stop time) where the other toppled, or both were upright and its peak |beta| over the 20 s was smaller; both toppled: neither. It counts a loop that grows or topples after 20 s as upright. By it, at the E5 calibration:\n"
    );
    let _ = writeln!(
        twenty,
        "- 3. Without feedback the muscle-driven pendulum does not topple: **{}**.",
        yes(c.c3)
    );
    let _ = writeln!(twenty, "- 4. With P the muscle pair does better than the torque generator for all three perturbations: **{}**.", yes(c.c4));
    let _ = writeln!(
        twenty,
        "- 5. With PID the torque generator does better: **{}**.",
        yes(c.c5)
    );
    let outcome = |t: &Trace| match t.toppled_at {
        Some(x) => format!("toppled at {x:.2} s (within 20 s)"),
        None => format!(
            "upright at 20 s, peak over 0-20 s {:.2} deg",
            t.peak_abs().to_degrees()
        ),
    };
    for mode in ["P", "PID"] {
        let _ = writeln!(
            twenty,
            "
  {mode}, muscles vs torque generator:"
        );
        for (_, p) in PERTURBATIONS {
            let get = |a: Actuator| {
                results
                    .iter()
                    .find(|r| r.actuator == a && r.mode == mode && r.perturbation == p)
            };
            if let (Some(m), Some(t)) = (get(Actuator::Muscles), get(Actuator::Torque)) {
                let _ = writeln!(
                    twenty,
                    "  - {p}: muscles {}; torque generator {}.",
                    outcome(&m.cosim),
                    outcome(&t.cosim)
                );
            }
        }
    }
    // The unstable equilibrium of the torque generator without feedback: from a small tilt, per
    // perturbation, in-process (the FMUs' coupling), over the long run.
    let tilts = crate::par::map(&PERTURBATIONS, |&(pert, _)| {
        let mut tilt = stance::e5_setup(Actuator::Torque, ControllerMode::None, pert, &cal);
        tilt.pendulum.theta_start = TILT_DEG.to_radians();
        stance::in_process(&tilt, crate::outcome::LONG_STOP, STEP, true)
    })
    .into_iter()
    .collect::<Result<Vec<Trace>>>()?;
    let tr = &tilts[0];
    let _ = writeln!(
        md,
        "\nThe torque generator without feedback sits on the unstable upright equilibrium: the foot perturbation reaches it only through \
         feedback, so from exactly upright it never moves (beta = -alpha, peak 1 deg). A tilt of 0.001 deg at the start makes it topple at \
         t = {} s (growth rate sqrt(m g h / J) = 3.21 1/s).",
        tr.toppled_at.map_or("(did not topple)".to_string(), |t| format!("{t:.3}"))
    );
    // Verdicts by stability: the linear verdicts and the statuses of the long runs.
    let runs: Vec<_> = results
        .iter()
        .map(|r| {
            let sim = super::e5_verdict::classify_long(&r.long, r.perturbation);
            (r.actuator, r.mode, r.perturbation, Some(sim))
        })
        .collect();
    let decided = super::e5_verdict::decide(&cal, 0.1, &runs)?;
    let (table, scsv) = super::e5_verdict::table(&decided);
    write_atomic(out, "e5_status.csv", &scsv.into_bytes())?;
    let _ = writeln!(
        md,
        "\n### The 18 loops: linear verdict and {} s status\n\nStrict criterion: {}. The simulated status is `upright`, `swaying`, `growing`, `toppled` or `failed` (`src/outcome.rs`): growing when the residual beta(t) - beta(t - T) (T = 1 s for the ramp and 1 Hz, 10 s for 0.1 Hz: the part of the response that does not repeat with the forcing) grows by more than 5 % from the window before the last 10 s to the last 10 s, else upright when the peak |beta| of the last 10 s is within 5 deg of the foot, swaying beyond. The torque generator without feedback is simulated exactly upright, where it never moves (`upright` at the unstable equilibrium; the linear verdict decides).\n\n{table}",
        crate::outcome::LONG_STOP,
        super::e5_verdict::CRITERION
    );
    super::e5_fig4::write(out, &results, &tilts, &cal)?;
    let _ = writeln!(
        md,
        "\n![Fig. 4](fig4_beta_grid.png)\n\nFigure: `fig4_beta_grid.png` / `.svg`, the paper's \
         layout: rows ramp / 1 Hz / 0.1 Hz, columns no feedback / P / PID; beta of both actuators \
         with the foot angle alpha over the {} s runs, a topple marked by a cross at the end of \
         its trace, the 1 Hz row pale with its envelope over the forcing periods; the torque \
         generator without feedback also from a tilt of {TILT_DEG} deg.\n\n\
         ![Fig. 4, 1 Hz zoom](fig4_1hz_zoom.png)\n\n\
         `fig4_1hz_zoom`: the 1 Hz runs at full resolution over the first and the last {} s.\n\n\
         ![Fig. 4, torque and stimulation](fig4_torque_stim.png)\n\n\
         `fig4_torque_stim`: per perturbation the joint torque of both actuators and the muscle \
         pair's stimulations. Tables: `e5_table.csv` (20 s), `e5_status.csv` (verdicts); traces \
         (20 s): `e5_traces/`.",
        crate::outcome::LONG_STOP,
        super::e5_fig4::ZOOM
    );
    write_atomic(out, "e5_fig4.md", md.as_bytes())?;
    let mono_md = super::e5_mono::section(&results, &monos);
    Ok((md, cal, c, decided, mono_md, results, twenty))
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
