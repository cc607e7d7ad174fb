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
        // No switching surface passes the torque loop's upright: one side.
        assert_eq!(c.spectra.len(), 1);
        assert!(c.linearization.sides[0].signs.is_empty());
        let got = &c.spectra[0];
        let d = distance(got, &want, 4);
        println!(
            "{}: through FMI {} / in process {} ({d:.1e})",
            c.case,
            got.rightmost(),
            want.rightmost()
        );
        assert!(d <= TOL, "{}: {d}", c.case);
        assert_eq!(got.verdict(), want.verdict(), "{}", c.case);
        assert_eq!(c.linearization.states, ["pendulum.theta", "pendulum.omega"]);
        worst = worst.max(d);
    }
    println!("torque: largest relative distance of the first 4 roots {worst:.1e}");
}

#[test]
fn e5_muscle_roots_through_fmi_equal_the_in_process_roots_on_every_side_of_the_kink() {
    let cases = analyse(&e5_file("e5_muscles.json"), &resting()).unwrap();
    assert_eq!(cases.len(), 9);
    let opt = Options::at_step(e5::STEP);
    let cal = e5::calibration().unwrap();
    let m = hill_physics::muscle::MuscleParams::default();
    let mut worst = 0.0_f64;
    for c in &cases {
        let ms = stability::muscle_loop(&pendulum(), &m, &c.controller, &opt).unwrap();
        // The switching surface through the upright: v_CE = 0 of each muscle (indicator 5).
        assert_eq!(c.spectra.len(), 4, "{}", c.case);
        for (side, got) in c.linearization.sides.iter().zip(&c.spectra) {
            let names: Vec<&str> = side.signs.iter().map(|(n, _)| n.as_str()).collect();
            assert_eq!(names, ["flexor z5", "extensor z5"], "{}", c.case);
            // v_CE <= 0 is the concentric branch.
            let (f, e) = (side.signs[0].1 < 0.0, side.signs[1].1 < 0.0);
            let want = match (f, e) {
                (true, true) => &ms.concentric,
                (false, false) => &ms.eccentric,
                // Flexor concentric, extensor eccentric, and its mirror image.
                _ => &ms.mixed,
            };
            let d = distance(got, want, 4);
            println!(
                "{} {:?}: through FMI {} / in process {} ({d:.1e})",
                c.case,
                side.signs,
                got.rightmost(),
                want.rightmost()
            );
            assert!(d <= TOL, "{} {:?}: {d}", c.case, side.signs);
            worst = worst.max(d);
        }
        // The worst side is the report's root (e5_status.csv, stability_paper_gains.md).
        let (_, w) = c.worst();
        let report = hill_cosim::experiments::e5::verdict::linear_of(
            hill_cosim::stance::Actuator::Muscles,
            &cal,
            &c.controller,
        )
        .unwrap();
        let d = (w.rightmost() - report.root).norm() / (1.0 + report.root.norm());
        assert!(d <= TOL, "{}: {} vs {}", c.case, w.rightmost(), report.root);
        assert_eq!(w.verdict(), ms.verdict(), "{}", c.case);
        assert_eq!(c.linearization.states.len(), 6);
        let f = c
            .linearization
            .f
            .iter()
            .fold(0.0_f64, |a, x| a.max(x.abs()));
        assert!(f <= fmi_loop::EQUILIBRIUM_TOL, "{}: {f}", c.case);
    }
    println!("muscles: largest relative distance of the first 4 roots {worst:.1e}");
}

#[test]
fn a_moving_start_and_a_file_without_one_controller_are_refused_by_name() {
    // The E5 sines move the foot from t = 0: the muscles are not at rest there.
    let e = analyse(&e5_file("e5_muscles.json"), &BTreeMap::new()).unwrap_err();
    let msg = format!("{e:#}");
    assert!(msg.contains("not an equilibrium"), "{msg}");
    assert!(
        msg.contains("der(") && msg.contains("pendulum.perturbation=0"),
        "{msg}"
    );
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

#[test]
fn the_command_prints_the_worst_side_and_refuses_a_moving_start() {
    let hill = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_hill"))
            .env("RUST_BACKTRACE", "0")
            .arg("--fmu-dir")
            .arg(fmu_dir())
            .arg("stability")
            .arg(e5_file("e5_muscles.json"))
            .args(args)
            .output()
            .unwrap()
    };
    let ok = hill(&["--set", "pendulum.perturbation=0"]);
    let text = String::from_utf8_lossy(&ok.stdout);
    assert!(ok.status.success(), "{text}");
    // The P rows: the report's root 0.22388 +- 3.30215i, on the concentric side of both muscles.
    let p_rows: Vec<&str> = text.lines().filter(|l| l.starts_with("| P \\|")).collect();
    assert_eq!(p_rows.len(), 3, "{text}");
    for row in p_rows {
        assert!(row.contains("0.22388 ± 3.30215i | unstable"), "{row}");
        assert!(row.contains("flexor z5 < 0, extensor z5 < 0"), "{row}");
    }
    let moving = hill(&[]);
    let err = String::from_utf8_lossy(&moving.stderr);
    assert!(!moving.status.success());
    assert!(
        err.contains("not an equilibrium") && err.contains("none | ramp"),
        "{err}"
    );
    let bad = hill(&["--set", "pendulum.perturbation"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("NAME=VALUE"));
}
