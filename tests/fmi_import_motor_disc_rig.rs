//! The packaged motor_disc_rig FMU through a real importer, the `fmi` crate: it gives the same
//! numbers as the rig physics that E2/E3 call directly (`hill_physics::rig`), bit for bit at the
//! 1-ms sample step, and the same to 1e-6 relative (docs/conventions.md, "Time and integration") at a 2.5-ms communication
//! step (exact encoders).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use fmi::fmi2::instance::{CoSimulation, Common};
use hill_physics::rig::{Rig, RigInputs, RigParams};

const OUT: [&str; 8] = ["y1", "y2", "l_AE", "l_CE", "v_CE", "F_CE", "F_cmd", "T_PDE"];

/// Run the FMU for a quick release (activation 1, F_ext, t_QR = 3 s) to `t_end` with step `h`;
/// returns the outputs of OUT every `every` steps.
fn fmu_run(f_ext: f64, seed: i32, ppr: i32, h: f64, t_end: f64, every: usize) -> Vec<[f64; 8]> {
    let import = common::import("motor_disc_rig");
    let v = |n: &str| common::vr(&import, n);
    let outs: Vec<u32> = OUT.iter().map(|n| v(n)).collect();
    let mut inst = import
        .instantiate_cs("rig", false, true)
        .expect("instantiate");
    inst.setup_experiment(None, 0.0, Some(t_end)).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.set_real(&[v("activation"), v("F_ext")], &[1.0, f_ext])
        .unwrap();
    inst.set_integer(&[v("seed"), v("encoder_ppr")], &[seed, ppr])
        .unwrap();
    inst.exit_initialization_mode().unwrap();
    let n = (t_end / h).round() as usize;
    let mut trace = Vec::new();
    for k in 0..n {
        inst.do_step(k as f64 * h, h, true).unwrap();
        if (k + 1) % every == 0 {
            let mut o = [0.0; 8];
            inst.get_real(&outs, &mut o).unwrap();
            trace.push(o);
        }
    }
    inst.terminate().unwrap();
    trace
}

/// The same with the physics directly, stepped at 1 ms.
fn physics_run(f_ext: f64, seed: u64, counts: f64, t_end: f64, every: usize) -> Vec<[f64; 8]> {
    let p = RigParams {
        seed,
        counts_per_rev: counts,
        ..RigParams::default_hardware()
    };
    let u = RigInputs { q: 1.0, f_ext };
    let mut rig = Rig::new(p, 0.0, &u).unwrap();
    let tol = hill_physics::rig::TOLERANCE;
    let n = (t_end / 1e-3).round() as usize;
    let mut trace = Vec::new();
    for k in 0..n {
        rig.step(&u, 1e-3, &tol).unwrap();
        if (k + 1) % every == 0 {
            let s = &rig.s;
            trace.push([
                s.y1,
                s.y2,
                rig.l_ae(),
                rig.l_ce(),
                s.v_ce,
                s.f_ce,
                s.f_cmd,
                s.t_pde,
            ]);
        }
    }
    trace
}

#[test]
fn fmu_gives_the_numbers_of_the_physics() {
    for f_ext in [0.0, 6.7] {
        let fmu = fmu_run(f_ext, 31, 5000, 1e-3, 3.5, 50);
        let phys = physics_run(f_ext, 31, 20000.0, 3.5, 50);
        assert_eq!(fmu.len(), 70);
        assert_eq!(fmu, phys, "F_ext = {f_ext}: FMU and physics differ");
    }
}

#[test]
fn communication_step_does_not_change_the_result() {
    // Exact encoders (a count flip from a 1e-12 difference would otherwise be a legitimate
    // divergence): 2.5-ms communication steps against the physics at 1 ms, every 5 ms.
    let fmu = fmu_run(4.0, 5, 0, 2.5e-3, 3.5, 2);
    let phys = physics_run(4.0, 5, 0.0, 3.5, 5);
    assert_eq!(fmu.len(), phys.len());
    let mut worst = 0.0f64;
    for (k, (a, b)) in fmu.iter().zip(&phys).enumerate() {
        for j in 0..8 {
            // Relative to the signal's size, at least 1 mm, 1 mm/s, 1 mN, 1e-3 N m.
            let dev = (a[j] - b[j]).abs() / b[j].abs().max(1e-3);
            worst = worst.max(dev);
            assert!(
                dev <= 1e-6,
                "t = {} ms, {}: {} vs {}",
                5 * (k + 1),
                OUT[j],
                a[j],
                b[j]
            );
        }
    }
    eprintln!("largest relative deviation between 2.5-ms and 1-ms steps: {worst:.2e}");
}
