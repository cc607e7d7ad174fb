//! The linear stability of a loop of FMUs through FMI (`hill stability <file>`,
//! src/stability/fmi_loop.rs): the E5 files linearized through the FMUs' directional derivatives
//! against the in-process linearization of the same loops (src/stability/loops.rs, the muscle's
//! partials and the pendulum's equations, no FMI), root by root; and the refusals of a start
//! that is not an equilibrium and of a file without one controller.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use hill_cosim::experiments::e5;
use hill_cosim::master::{Loaded, Value};
use hill_cosim::stability::fmi_loop::{self, CaseLoop};
use hill_cosim::stability::{self, Options, Spectrum};
use hill_physics::pendulum::PendulumParams;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The roots through FMI and in process agree to this, relative to 1 + |s|.
const TOL: f64 = 1e-8;

fn fmu_dir() -> PathBuf {
    common::fmu_path("pendulum").parent().unwrap().to_path_buf()
}

fn resting() -> BTreeMap<String, Value> {
    BTreeMap::from([("pendulum.perturbation".to_string(), Value::Number(0.0))])
}

fn analyse(file: &Path, set: &BTreeMap<String, Value>) -> anyhow::Result<Vec<CaseLoop>> {
    let loaded = Loaded::from_file(file)?;
    fmi_loop::analyse(loaded, &fmu_dir(), 16, set)
}

fn e5_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("experiments")
        .join(name)
}

fn pendulum() -> PendulumParams {
    let cal = e5::calibration().unwrap();
    PendulumParams {
        r_moment: cal.r_moment,
        l_mtc0: cal.l_mtc0,
        ..PendulumParams::default()
    }
}

/// The largest relative distance of the first `n` roots (upper half plane and the real axis).
fn distance(a: &Spectrum, b: &Spectrum, n: usize) -> f64 {
    let upper = |s: &Spectrum| -> Vec<_> {
        s.roots
            .iter()
            .filter(|r| r.im >= -1e-12)
            .take(n)
            .copied()
            .collect()
    };
    let (ua, ub) = (upper(a), upper(b));
    assert_eq!(ua.len(), ub.len(), "{:?} vs {:?}", a.roots, b.roots);
    ua.iter()
        .zip(&ub)
        .map(|(x, y)| (x - y).norm() / (1.0 + y.norm()))
        .fold(0.0, f64::max)
}

#[test]
fn e5_torque_roots_through_fmi_equal_the_in_process_roots() {
    let cases = analyse(&e5_file("e5_torque.json"), &resting()).unwrap();
    assert_eq!(cases.len(), 9);
    let opt = Options::at_step(e5::STEP);
    let mut worst = 0.0_f64;
    for c in &cases {
        let want = stability::torque_loop(&pendulum(), &c.controller, &opt).unwrap();
        let d = distance(&c.spectrum, &want, 4);
        println!(
            "{}: through FMI {} / in process {} ({d:.1e})",
            c.case,
            c.spectrum.rightmost(),
            want.rightmost()
        );
        assert!(d <= TOL, "{}: {d}", c.case);
        assert_eq!(c.spectrum.verdict(), want.verdict(), "{}", c.case);
        assert_eq!(c.linearization.states, ["pendulum.theta", "pendulum.omega"]);
        worst = worst.max(d);
    }
    println!("torque: largest relative distance of the first 4 roots {worst:.1e}");
}

#[test]
fn e5_muscle_roots_through_fmi_equal_one_branch_of_the_in_process_roots() {
    let cases = analyse(&e5_file("e5_muscles.json"), &resting()).unwrap();
    assert_eq!(cases.len(), 9);
    let opt = Options::at_step(e5::STEP);
    let m = hill_physics::muscle::MuscleParams::default();
    let mut worst = 0.0_f64;
    for c in &cases {
        let ms = stability::muscle_loop(&pendulum(), &m, &c.controller, &opt).unwrap();
        let (branch, d) = ms
            .branches()
            .iter()
            .map(|(n, s)| (*n, distance(&c.spectrum, s, 4)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        println!(
            "{}: through FMI {} / in process, {branch} branch, {} ({d:.1e})",
            c.case,
            c.spectrum.rightmost(),
            ms.branches()
                .iter()
                .find(|b| b.0 == branch)
                .unwrap()
                .1
                .rightmost()
        );
        assert!(d <= TOL, "{}: {d}", c.case);
        // At the exact upright both muscles sit at the same point, so they take the same side.
        assert_ne!(branch, "mixed", "{}", c.case);
        assert_eq!(c.linearization.states.len(), 6);
        let f = c.linearization.f.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
        assert!(f <= fmi_loop::EQUILIBRIUM_TOL, "{}: {f}", c.case);
        worst = worst.max(d);
    }
    println!("muscles: largest relative distance of the first 4 roots {worst:.1e}");
}

#[test]
fn a_moving_start_and_a_file_without_one_controller_are_refused_by_name() {
    // The E5 sines move the foot from t = 0: the muscles are not at rest there.
    let e = analyse(&e5_file("e5_muscles.json"), &BTreeMap::new()).unwrap_err();
    let msg = format!("{e:#}");
    assert!(msg.contains("not an equilibrium"), "{msg}");
    assert!(msg.contains("der(") && msg.contains("pendulum.perturbation=0"), "{msg}");
    // A tilted start.
    let mut tilted = resting();
    tilted.insert("pendulum.theta_start".into(), Value::Number(0.02));
    let e = analyse(&e5_file("e5_torque.json"), &tilted).unwrap_err();
    let msg = format!("{e:#}");
    assert!(msg.contains("der(pendulum.omega)"), "{msg}");
    // No controller.
    let e = analyse(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/ce_clamp_release.json"),
        &BTreeMap::new(),
    )
    .unwrap_err();
    assert!(format!("{e:#}").contains("exactly one delay_pid"), "{e:#}");
}
