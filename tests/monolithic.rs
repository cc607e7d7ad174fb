//! The monolithic mode (`src/master/monolithic/`) against independent references: E5 cases
//! (torque generator and muscle pair) against the same equations integrated in-process with the
//! controller sampled the same way, the free fall of the pendulum against a tight integration of
//! J theta'' = m g h sin(theta) and its topple time, the refusal of an FMU without Model
//! Exchange in the ODE, and the ramp's time event at t = 1 s.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use hill_cosim::experiments::e5;
use hill_cosim::master::monolithic::{Monolithic, Options};
use hill_cosim::master::Loaded;
use hill_cosim::stance::{self, Actuator};
use hill_physics::delay_pid::{ControllerMode, DelayPid};
use hill_physics::muscle;
use hill_physics::ode::{integrate_adaptive, Tolerance};
use hill_physics::pendulum::{PendulumParams, Perturbation};
use std::path::{Path, PathBuf};

fn fmu_dir() -> PathBuf {
    common::fmu_path("pendulum").parent().unwrap().to_path_buf()
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn tmp_file(tag: &str, text: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hill-mono-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join("exp.json");
    std::fs::write(&p, text).unwrap();
    p
}

fn sampled_ctrl() -> Options {
    Options {
        sampled: vec!["ctrl".into()],
        ..Options::default()
    }
}

/// The E5 setup integrated in-process as one ODE (theta, omega and l_CE, gamma of both
/// muscles; hill_physics, no FMI), with the controller sampled as the monolithic mode samples
/// the delay_pid FMU: stepped at the 1 ms points with beta there, its outputs linear over each
/// interval from their values at both ends. Each interval is integrated with error-controlled
/// Dormand-Prince substeps (rtol 1e-12); the ramp's rate is the one of the interval's interior
/// (the kink at 1 s is a point). beta at the points up to `stop` or the topple.
fn sampled_reference(s: &stance::Setup, stop: f64, h: f64) -> Vec<f64> {
    let pp = s.pendulum;
    let mp = s.muscle.validate().unwrap();
    let muscles = s.actuator == Actuator::Muscles;
    let r = pp.r_moment;
    let u0 = s.controller.u0;
    let mut y = [pp.theta_start, 0.0, 0.0, u0, 0.0, u0];
    if muscles {
        y[2] = muscle::equilibrium_l_ce(&mp, u0, pp.l_mtc0).unwrap();
        y[4] = muscle::equilibrium_l_ce(&mp, u0, pp.l_mtc0).unwrap();
    }
    let mut ctrl = DelayPid::new(s.controller, 0.0, pp.theta_start - pp.alpha(0.0)).unwrap();
    let o = ctrl.outputs(0.0);
    let mut prev = (o.tau, o.u_flexor, o.u_extensor);
    let tol = Tolerance {
        rtol: 1e-12,
        atol: 1e-14,
        max_steps: 1_000_000,
    };
    let mut hg = h;
    let mut beta = vec![y[0] - pp.alpha(0.0)];
    let n = (stop / h).round() as usize;
    for k in 0..n {
        let t = k as f64 * h;
        ctrl.set_inputs(t, y[0] - pp.alpha(t), 0.0).unwrap();
        ctrl.step(t, h).unwrap();
        let o = ctrl.outputs(t + h);
        let next = (o.tau, o.u_flexor, o.u_extensor);
        let t_mid = t + 0.5 * h;
        let mut f = |tt: f64, y: &[f64; 6], d: &mut [f64; 6]| {
            let c = (tt - t) / h;
            let lin = |a: f64, b: f64| a + (b - a) * c;
            let alpha_dot = match pp.perturbation {
                Perturbation::Ramp => pp.alpha_dot(t_mid),
                _ => pp.alpha_dot(tt),
            };
            let b = y[0] - pp.alpha(tt);
            let bd = y[1] - alpha_dot;
            let torque = if muscles {
                let of = muscle::evaluate(&mp, y[2], y[3], pp.l_mtc0 - r * b, -r * bd);
                let oe = muscle::evaluate(&mp, y[4], y[5], pp.l_mtc0 + r * b, r * bd);
                d[2] = of.v_ce;
                d[3] = muscle::gamma_dot(&mp, lin(prev.1, next.1), y[3]);
                d[4] = oe.v_ce;
                d[5] = muscle::gamma_dot(&mp, lin(prev.2, next.2), y[5]);
                r * (of.f_mtc - oe.f_mtc)
            } else {
                d[2..].fill(0.0);
                lin(prev.0, next.0)
            };
            d[0] = y[1];
            d[1] = pp.angular_acceleration(y[0], torque);
        };
        integrate_adaptive(&mut f, t, t + h, &mut y, &tol, &mut hg).unwrap();
        prev = next;
        beta.push(y[0] - pp.alpha(t + h));
        if y[0].abs() > pp.topple_angle {
            break;
        }
    }
    beta
}

/// E5 cases through the FMUs (Model Exchange, one ODE) against [`sampled_reference`]: they agree
/// to 1e-6 deg (the tolerances), over 4 s; the ramp includes its time event and the kink of the
/// delayed signal, the muscle cases the muscles' state events (branch switches of the
/// force-velocity relation at v_CE = 0 and of F_isom at l_CE,opt).
#[test]
fn e5_cases_agree_with_the_in_process_ode_with_the_same_sampled_controller() {
    let cal = e5::calibration().unwrap();
    let stop = 4.0;
    for (act, mode, k_mode, pert, k_pert) in [
        (
            Actuator::Torque,
            ControllerMode::Pid,
            2,
            Perturbation::Sine1Hz,
            1,
        ),
        (
            Actuator::Torque,
            ControllerMode::P,
            1,
            Perturbation::Ramp,
            0,
        ),
        (
            Actuator::Muscles,
            ControllerMode::P,
            1,
            Perturbation::Ramp,
            0,
        ),
        (
            Actuator::Muscles,
            ControllerMode::Pid,
            2,
            Perturbation::Sine1Hz,
            1,
        ),
        (
            Actuator::Muscles,
            ControllerMode::None,
            0,
            Perturbation::Sine01Hz,
            2,
        ),
    ] {
        let mut loaded = Loaded::from_file(&e5::experiment_path(root(), act)).unwrap();
        loaded.exp.stop = stop;
        let points = loaded.exp.points();
        let mono = Monolithic::new(loaded, &fmu_dir(), sampled_ctrl()).unwrap();
        let (r, stats) = mono.run_with_stats(&points[3 * k_mode + k_pert].1).unwrap();
        let beta = r.column("pendulum.beta").unwrap();
        let want = sampled_reference(&stance::e5_setup(act, mode, pert, &cal), stop, 1e-3);
        let n = beta.len().min(want.len());
        assert!(n > 2400, "{act:?} {mode:?} {pert:?}: {n} points");
        // On the common 1 ms points (a toppled run ends with the located crossing, off the grid).
        let d = (0..n)
            .filter(|&k| (r.times[k] - k as f64 * 1e-3).abs() < 1e-12)
            .map(|k| (beta[k] - want[k]).abs())
            .fold(0.0, f64::max)
            .to_degrees();
        let peak = want.iter().fold(0.0f64, |m, b| m.max(b.abs())).to_degrees();
        eprintln!(
            "{act:?} {mode:?} {pert:?}: max |diff| {d:.3e} deg (peak {peak:.3} deg); {stats:?}",
            stats = (
                stats.steps,
                stats.rejected,
                stats.rhs,
                stats.state_events.len(),
                &stats.time_events
            )
        );
        assert!(d < 1e-6, "{act:?} {mode:?} {pert:?}: {d:e} deg");
        if pert == Perturbation::Ramp {
            assert_eq!(stats.time_events, vec![1.0]);
        }
        if act == Actuator::Muscles {
            assert!(!stats.state_events.is_empty());
        }
    }
}

const FALL: &str = r#"{
  "name": "fall",
  "fmus": {"pendulum": "pendulum"},
  "step": 0.001,
  "stop": 2.0,
  "record": ["pendulum.theta", "pendulum.omega"]
}
"#;

/// The free fall from 1 deg (no controller, no perturbation): theta(t) against Dormand-Prince
/// on J theta'' = m g h sin(theta) (rtol 1e-13), and the topple time (theta = 30 deg) located in
/// the reference by bisection on re-integrations from the last point before it.
#[test]
fn pendulum_fall_and_topple_time_match_a_tight_integration() {
    let loaded = Loaded::from_file(&tmp_file("fall", FALL)).unwrap();
    let mono = Monolithic::new(loaded, &fmu_dir(), Options::default()).unwrap();
    let (r, stats) = mono.run_with_stats(&Default::default()).unwrap();
    let p = PendulumParams::default();
    let tol = Tolerance {
        rtol: 1e-13,
        atol: 1e-15,
        max_steps: 1_000_000,
    };
    let mut f = |_t: f64, y: &[f64; 2], d: &mut [f64; 2]| {
        d[0] = y[1];
        d[1] = p.m * p.g * p.h_cog * y[0].sin() / p.j;
    };
    let mut y = [1f64.to_radians(), 0.0];
    let mut hg = 1e-3;
    let theta = r.column("pendulum.theta").unwrap();
    let (t_end, why) = r.ended_early.clone().expect("the pendulum topples");
    assert!(why.contains("terminateSimulation = true"), "{why}");
    assert!(hill_cosim::master::ended_by_termination(&why));
    let mut max_d: f64 = 0.0;
    let mut k = 0;
    let topple = 30f64.to_radians();
    let t_ref = loop {
        let t = k as f64 * 1e-3;
        if k < theta.len() && (r.times[k] - t).abs() < 1e-12 {
            max_d = max_d.max((theta[k] - y[0]).abs());
        }
        let mut next = y;
        integrate_adaptive(&mut f, t, t + 1e-3, &mut next, &tol, &mut hg).unwrap();
        if next[0] >= topple {
            // Bisection on the time of theta = 30 deg inside [t, t + 1 ms].
            let (mut a, mut b) = (0.0, 1e-3);
            while b - a > 1e-13 {
                let mid = 0.5 * (a + b);
                let mut z = y;
                let mut hz = mid;
                integrate_adaptive(&mut f, t, t + mid, &mut z, &tol, &mut hz).unwrap();
                if z[0] >= topple {
                    b = mid;
                } else {
                    a = mid;
                }
            }
            break t + b;
        }
        y = next;
        k += 1;
    };
    eprintln!(
        "fall: topple at {t_end} s (reference {t_ref} s), max |theta diff| {max_d:e} rad; {} steps, {} rejected",
        stats.steps, stats.rejected
    );
    assert!(max_d < 1e-9, "{max_d:e} rad");
    assert!((t_end - t_ref).abs() < 1e-9, "{t_end} vs {t_ref}");
    // The last row is the located crossing, theta = 30 deg there (past it by at most the
    // bracket's width).
    let last = *theta.last().unwrap();
    assert!(last >= topple && last - topple < 1e-9, "{last}");
    assert_eq!(*r.times.last().unwrap(), t_end);
}

/// An FMU without Model Exchange in the ODE is refused before anything runs, naming the
/// instance, its FMU and the way out (--sampled).
#[test]
fn an_fmu_without_model_exchange_in_the_ode_is_refused_by_name() {
    let text = r#"{
  "name": "rig",
  "fmus": {"rig": "motor_disc_rig", "pendulum": "pendulum"},
  "step": 0.001,
  "stop": 0.01
}
"#;
    let loaded = Loaded::from_file(&tmp_file("rig", text)).unwrap();
    let e = match Monolithic::new(loaded, &fmu_dir(), Options::default()) {
        Ok(_) => panic!("accepted an FMU without Model Exchange"),
        Err(e) => format!("{e:#}"),
    };
    for needle in [
        "instance \"rig\"",
        "motor_disc_rig",
        "offers no FMI 2.0 Model Exchange",
        "--sampled rig",
    ] {
        assert!(e.contains(needle), "{needle:?} not in: {e}");
    }
    // Sampled, it runs (as co-simulation at the output points).
    let loaded = Loaded::from_file(&tmp_file("rig2", text)).unwrap();
    let opts = Options {
        sampled: vec!["rig".into()],
        ..Options::default()
    };
    let r = Monolithic::new(loaded, &fmu_dir(), opts)
        .unwrap()
        .run(&Default::default())
        .unwrap();
    assert_eq!(r.times.len(), 11);
}

/// The ramp A min(t, 1) declares its kink as a time event (nextEventTime = 1 s): the solver ends
/// a step exactly on it and none crosses it, also when 1 s is no output point (step 0.3 s).
#[test]
fn the_ramp_kink_is_a_time_event_no_step_crosses() {
    let text = r#"{
  "name": "ramp",
  "fmus": {"pendulum": "pendulum"},
  "start_values": {"pendulum.perturbation": 1, "pendulum.theta_start": 0.0},
  "step": 0.3,
  "stop": 1.5,
  "record": ["pendulum.beta", "pendulum.beta_dot"]
}
"#;
    let loaded = Loaded::from_file(&tmp_file("ramp", text)).unwrap();
    let opts = Options {
        trace_steps: true,
        ..Options::default()
    };
    let mono = Monolithic::new(loaded, &fmu_dir(), opts).unwrap();
    let (r, stats) = mono.run_with_stats(&Default::default()).unwrap();
    assert!(r.ended_early.is_none());
    assert_eq!(stats.time_events, vec![1.0]);
    assert!(stats.step_ends.contains(&1.0));
    let mut prev = 0.0;
    for &e in &stats.step_ends {
        assert!(
            !(prev < 1.0 && e > 1.0),
            "a step crosses t = 1 s: {prev} -> {e}"
        );
        prev = e;
    }
    // Upright at rest (theta = omega = 0 stays): beta_dot = -A before the kink, 0 after it.
    let bd = r.column("pendulum.beta_dot").unwrap();
    assert_eq!(bd[3], -1f64.to_radians());
    assert_eq!(bd[4], 0.0);
}

/// Scheduled input changes: the E4 quick release (`ce.clamped` = false at 0.1 s, an event of
/// the file) reaches the contractile element's Model Exchange in Event Mode; v_CE and l_CE at
/// 0.2 s are the co-simulation's (the CE with its massless end has l_CE as its only dynamic
/// state, v_CE algebraic in F_ext: both integrators are far below 1e-9 here).
#[test]
fn scheduled_events_release_the_ce_as_in_the_co_simulation() {
    let path = root().join("experiments/e4_fv_six_muscles.json");
    let loaded = Loaded::from_file(&path).unwrap();
    let points = loaded.exp.points();
    let mono = Monolithic::new(loaded, &fmu_dir(), Options::default()).unwrap();
    let cs =
        hill_cosim::master::Prepared::new(Loaded::from_file(&path).unwrap(), &fmu_dir()).unwrap();
    for (_, set) in points.iter().take(4) {
        let (a, b) = (mono.run(set).unwrap(), cs.run(set).unwrap());
        for var in ["ce.v_CE", "ce.l_CE"] {
            let (x, y) = (a.column(var).unwrap(), b.column(var).unwrap());
            assert_eq!(x.len(), y.len());
            // Clamped until the event, moving after it.
            assert_eq!(x[50], y[50]);
            let (xe, ye) = (*x.last().unwrap(), *y.last().unwrap());
            assert!(
                (xe - ye).abs() <= 1e-9 * ye.abs().max(1e-3),
                "{var}: {xe} vs {ye}"
            );
        }
        let v = a.column("ce.v_CE").unwrap();
        assert!(v[150] < 0.0 && v[50] == 0.0, "{} {}", v[50], v[150]);
    }
}

/// Outputs that depend on their own inputs through the connections (the CE's v_CE depends on
/// F_ext, the muscle's F_MTC on v_MTC): an algebraic loop, refused with the connections named.
#[test]
fn an_algebraic_loop_among_model_exchange_fmus_is_refused() {
    let text = r#"{
  "name": "loop",
  "fmus": {"ce": "contractile_element", "m": "muscle"},
  "connections": [
    {"from": "ce.v_CE", "to": "m.v_MTC"},
    {"from": "m.F_MTC", "to": "ce.F_ext"}
  ],
  "step": 0.001,
  "stop": 0.01
}
"#;
    let loaded = Loaded::from_file(&tmp_file("loop", text)).unwrap();
    let e = match Monolithic::new(loaded, &fmu_dir(), Options::default()) {
        Ok(_) => panic!("accepted an algebraic loop"),
        Err(e) => format!("{e:#}"),
    };
    assert!(e.contains("algebraic loop"), "{e}");
    assert!(
        e.contains("ce.v_CE -> m.v_MTC") && e.contains("m.F_MTC -> ce.F_ext"),
        "{e}"
    );
}
