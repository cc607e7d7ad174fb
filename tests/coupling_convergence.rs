//! Jacobi and Gauss-Seidel co-simulations of the muscle-driven stance task (E5, P controller, ramp)
//! converge to the monolithic reference as the communication step shrinks, and at 1 ms the
//! Gauss-Seidel run is within 0.01 % of the reference's peak |beta| (with the MTC acceleration
//! connected; 0.21 % without).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use hill_cosim::master::{Algorithm, Loaded, Prepared};
use hill_cosim::stance::{self, Actuator};
use hill_physics::delay_pid::ControllerMode;
use hill_physics::pendulum::Perturbation;
use std::path::Path;

const STOP: f64 = 6.0;

fn max_err(times: &[f64], beta: &[f64], reference: &stance::Trace) -> f64 {
    // The reference is sampled every 1 ms; compare at the common points (multiples of 2 ms).
    let mut worst: f64 = 0.0;
    for (t, b) in times.iter().zip(beta) {
        let k = (t / 2e-3).round();
        if (k * 2e-3 - t).abs() < 1e-9 {
            let j = (k * 2.0) as usize;
            if let Some(r) = reference.beta.get(j) {
                worst = worst.max((b - r).abs());
            }
        }
    }
    worst
}

#[test]
fn jacobi_and_gauss_seidel_converge_to_the_monolithic_reference() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let _ = common::fmu_path("muscle");
    let cal = hill_cosim::experiments::e5::calibration().unwrap();
    let setup = stance::e5_setup(
        Actuator::Muscles,
        ControllerMode::P,
        Perturbation::Ramp,
        &cal,
    );
    let reference = stance::reference(&setup, STOP, 1e-4, 10).unwrap();
    let peak = reference.peak_abs();
    for alg in [Algorithm::GaussSeidel, Algorithm::Jacobi] {
        let mut errs = Vec::new();
        for h in [2e-3, 1e-3, 5e-4] {
            let mut loaded = Loaded::from_file(&root.join("experiments/e5_muscles.json")).unwrap();
            loaded.exp.stop = STOP;
            loaded.exp.step = h;
            loaded.exp.algorithm = alg;
            let prep = Prepared::new(loaded, common::fmu_path("muscle").parent().unwrap()).unwrap();
            let (name, set) = prep.points()[3].clone();
            assert_eq!(name, "P | ramp");
            let r = prep.run(&set).unwrap();
            assert!(r.ended_early.is_none());
            errs.push(max_err(
                &r.times,
                &r.column("pendulum.beta").unwrap(),
                &reference,
            ));
        }
        eprintln!(
            "{alg:?}: max |delta beta| / peak at 2, 1, 0.5 ms: {:?}",
            errs.iter().map(|e| e / peak).collect::<Vec<_>>()
        );
        assert!(
            errs[0] > errs[1] && errs[1] > errs[2],
            "{alg:?} does not converge: {errs:?}"
        );
        if alg == Algorithm::GaussSeidel {
            // Measured: 1.5e-5 of peak with the MTC acceleration connected.
            assert!(
                errs[1] < 1e-4 * peak,
                "Gauss-Seidel at 1 ms: {} of peak",
                errs[1] / peak
            );
        }
    }
}

#[test]
fn variable_steps_with_rollback_meet_the_reference_with_fewer_steps() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let fmu_dir = common::fmu_path("muscle").parent().unwrap().to_path_buf();
    let cal = hill_cosim::experiments::e5::calibration().unwrap();
    let setup = stance::e5_setup(
        Actuator::Muscles,
        ControllerMode::Pid,
        Perturbation::Ramp,
        &cal,
    );
    let reference = stance::reference(&setup, STOP, 1e-4, 10).unwrap();
    let mut loaded = Loaded::from_file(&root.join("experiments/e5_muscles.json")).unwrap();
    loaded.exp.stop = STOP;
    loaded.exp.variable_step = Some(hill_cosim::master::experiment::VariableStep {
        tolerance: 1e-7,
        min_step: 1e-4,
        max_step: 2e-2,
    });
    let prep = Prepared::new(loaded, &fmu_dir).unwrap();
    let (name, set) = prep.points()[6].clone();
    assert_eq!(name, "PID | ramp");
    let r = prep.run(&set).unwrap();
    assert!(r.ended_early.is_none());
    assert!((r.times.last().unwrap() - STOP).abs() < 1e-9);
    // Compare with the reference (sampled every 1 ms) by linear interpolation of the reference.
    let beta = r.column("pendulum.beta").unwrap();
    let mut worst: f64 = 0.0;
    for (t, b) in r.times.iter().zip(&beta) {
        let x = t / 1e-3;
        let j = x.floor() as usize;
        if j + 1 < reference.beta.len() {
            let w = x - j as f64;
            let rb = reference.beta[j] * (1.0 - w) + reference.beta[j + 1] * w;
            worst = worst.max((b - rb).abs());
        }
    }
    let steps = r.times.len() - 1;
    eprintln!(
        "variable steps: {steps} accepted steps for {STOP} s, max |delta beta| {:.3e} of peak",
        worst / reference.peak_abs()
    );
    // Measured at the E5 calibration (r 0.05 m): 976 steps, 2.5e-4 of peak (at tolerance 1e-6
    // 411 steps, 2.4e-3 of peak; the former calibration r 0.08 m gave 535 steps, 6.1e-4).
    assert!(worst < 2e-3 * reference.peak_abs());
    assert!(steps < (STOP / 1e-3) as usize / 4, "{steps} steps");
    let h: Vec<f64> = r.times.windows(2).map(|w| w[1] - w[0]).collect();
    let (hmin, hmax) = h
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(
        hmax > 2.0 * hmin,
        "the step size did not adapt: {hmin} .. {hmax}"
    );
}

#[test]
fn variable_steps_end_on_event_times() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let fmu_dir = common::fmu_path("contractile_element")
        .parent()
        .unwrap()
        .to_path_buf();
    let mut loaded = Loaded::from_file(&root.join("experiments/ce_clamp_release.json")).unwrap();
    loaded.exp.variable_step = Some(hill_cosim::master::experiment::VariableStep {
        tolerance: 1e-8,
        min_step: 1e-5,
        max_step: 0.1,
    });
    let prep = Prepared::new(loaded, &fmu_dir).unwrap();
    let r = prep.run(&Default::default()).unwrap();
    assert!(
        r.times.iter().any(|t| (t - 3.0).abs() < 1e-12),
        "no step ends at the release"
    );
    let v = *r.column("ce.v_CE").unwrap().last().unwrap();
    let v_hill = -0.042 * (13.4 - 5.0) / (5.0 + 2.68);
    assert!((v - v_hill).abs() < 1e-9 * v_hill.abs(), "{v} vs {v_hill}");
}

/// The MTC acceleration (`pendulum.a_MTC_*` -> `*.a_MTC`) makes the coupling error of the muscle
/// P ramp case second order in the communication step, so that 10 ms steps stay within 1 % of the
/// reference's peak |beta| over the whole 20 s. Without the connections the held v_MTC makes the
/// serial damper force lag by O(H) (measured: 0.69 % with, 5.1 % without at 10 ms; 0.16 % with at
/// 5 ms).
#[test]
fn mtc_acceleration_makes_large_steps_accurate() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let fmu_dir = common::fmu_path("muscle").parent().unwrap().to_path_buf();
    let cal = hill_cosim::experiments::e5::calibration().unwrap();
    let stop = 20.0;
    let setup = stance::e5_setup(
        Actuator::Muscles,
        ControllerMode::P,
        Perturbation::Ramp,
        &cal,
    );
    let reference = stance::reference(&setup, stop, 2.5e-4, 4).unwrap();
    let peak = reference.peak_abs();
    let run = |h: f64, accel: bool| {
        let mut loaded = Loaded::from_file(&root.join("experiments/e5_muscles.json")).unwrap();
        let before = loaded.exp.connections.len();
        if !accel {
            loaded.exp.connections.retain(|c| !c.to.ends_with(".a_MTC"));
            assert_eq!(
                loaded.exp.connections.len(),
                before - 2,
                "the file connects both muscles' a_MTC"
            );
        }
        loaded.exp.stop = stop;
        loaded.exp.step = h;
        let prep = Prepared::new(loaded, &fmu_dir).unwrap();
        let (name, set) = prep.points()[3].clone();
        assert_eq!(name, "P | ramp");
        let r = prep.run(&set).unwrap();
        assert!(r.ended_early.is_none());
        max_err(&r.times, &r.column("pendulum.beta").unwrap(), &reference) / peak
    };
    let (with_5, with_10, without_10) = (run(5e-3, true), run(1e-2, true), run(1e-2, false));
    eprintln!("P ramp, error / peak: with a_MTC {with_5:.3e} (5 ms), {with_10:.3e} (10 ms); without {without_10:.3e} (10 ms)");
    assert!(with_10 < 0.01, "{with_10}");
    assert!(without_10 > 5.0 * with_10, "{without_10} vs {with_10}");
    // Second order: halving the step divides the error by about 4 (first order: 2).
    assert!(with_10 / with_5 > 3.2, "{with_10} / {with_5}");
}
