//! The muscle linearization against one-sided finite differences of the muscle physics
//! (`hill_physics::muscle::evaluate`: v_CE = dl_CE/dt and F_MTC), the static stiffness of the
//! calibration, and the muscle loop at the paper's gains.

use super::muscle_lin::{jacobian, MusclePoint, GAMMA, L_CE, L_MTC};
use super::*;
use crate::experiments::e5::STEP as E5_STEP;
use hill_physics::delay_pid::ControllerMode;
use hill_physics::muscle::{evaluate, statics, ValidParams};

fn params() -> ValidParams {
    MuscleParams::default()
        .validate()
        .unwrap_or_else(|e| panic!("{e}"))
}

pub(super) fn calibrated() -> (PendulumParams, crate::stance::Calibration) {
    // The first reproduction's E5 point (r 0.08 m, u0 0.06, x0 0), at which the pinned roots
    // were measured; the E5 calibration now follows the rule of `stance::calibrate`.
    let cal = crate::stance::calibration_at(
        &MuscleParams::default(),
        &PendulumParams::default(),
        0.08,
        0.06,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let p = PendulumParams {
        r_moment: cal.r_moment,
        l_mtc0: cal.l_mtc0,
        ..PendulumParams::default()
    };
    (p, cal)
}

fn shifted(pt: &MusclePoint, z: usize, d: f64) -> MusclePoint {
    let mut q = *pt;
    match z {
        L_CE => q.l_ce += d,
        GAMMA => q.gamma += d,
        L_MTC => q.l_mtc += d,
        _ => q.v_mtc += d,
    }
    q
}

/// One-sided second-order differences (-3 f(0) + 4 f(d) - f(2 d)) / (2 d) of (v_CE, F_MTC) in the
/// input `z` on the side of the sign of `d`, with the branch that `evaluate` selects there (the
/// same at d and 2 d).
fn one_sided(p: &ValidParams, pt: &MusclePoint, z: usize, d: f64) -> (f64, f64, Branch) {
    let ev = |q: &MusclePoint| evaluate(p, q.l_ce, q.gamma, q.l_mtc, q.v_mtc);
    let (o0, o1, o2) = (ev(pt), ev(&shifted(pt, z, d)), ev(&shifted(pt, z, 2.0 * d)));
    assert_eq!(o1.branch, o2.branch, "input {z}, side {d}");
    let fd = |a: f64, b: f64, c: f64| (-3.0 * a + 4.0 * b - c) / (2.0 * d);
    (
        fd(o0.v_ce, o1.v_ce, o2.v_ce),
        fd(o0.f_mtc, o1.f_mtc, o2.f_mtc),
        o1.branch,
    )
}

/// The difference step of every input (m, 1, m, m/s). Measured worst deviation with it: 6e-8 at
/// the upright, 3e-8 away from the kink (1e-6: 7e-7, truncation; 1e-7: 1e-7, rounding).
const STEP: f64 = 3e-7;

/// Relative agreement 1e-6, for entries below 1e-3 of the largest of their row (`scale`) relative
/// to 1e-3 `scale` (such a near-zero entry, e.g. dF_MTC/dv_MTC = 0.054 N s/m beside
/// dF_MTC/dl_CE ~ 1e5 N/m, cancels in the differences).
fn close(fd: f64, an: f64, scale: f64) -> bool {
    (fd - an).abs() <= 1e-6 * an.abs().max(1e-3 * scale)
}

/// Compares the analytic Jacobian with the one-sided differences on both sides of every input;
/// returns the branches met and the worst relative deviation (as [`close`] measures it).
fn check_point(p: &ValidParams, pt: &MusclePoint) -> (Vec<Branch>, f64) {
    let (mut met, mut worst) = (Vec::new(), 0.0_f64);
    for z in 0..4 {
        for side in [1.0, -1.0] {
            let (dv, df, branch) = one_sided(p, pt, z, side * STEP);
            let j = jacobian(p, pt, branch);
            let (sv, sf) = (
                j.dv.iter().fold(0.0_f64, |m, x| m.max(x.abs())),
                j.df.iter().fold(0.0_f64, |m, x| m.max(x.abs())),
            );
            assert!(
                close(dv, j.dv[z], sv),
                "dv_CE/d[{z}] side {side} {branch:?}: fd {dv:e}, analytic {:e}",
                j.dv[z]
            );
            assert!(
                close(df, j.df[z], sf),
                "dF_MTC/d[{z}] side {side} {branch:?}: fd {df:e}, analytic {:e}",
                j.df[z]
            );
            for (a, b, sc) in [(dv, j.dv[z], sv), (df, j.df[z], sf)] {
                worst = worst.max((a - b).abs() / b.abs().max(1e-3 * sc));
            }
            met.push(branch);
        }
    }
    (met, worst)
}

#[test]
fn upright_jacobian_matches_one_sided_differences_on_both_branches() {
    let mp = params();
    let (pend, cal) = calibrated();
    let pt = loops::upright_point(&mp, &pend, cal.u0).unwrap_or_else(|e| panic!("{e}"));
    let (met, worst) = check_point(&mp, &pt);
    println!("upright: worst relative deviation {worst:e}");
    // Both sides of the kink are exercised: stretching (l_MTC, v_MTC up) is eccentric, more
    // activation is concentric.
    assert!(met.contains(&Branch::Concentric) && met.contains(&Branch::Eccentric));
    // At the kink the branches differ only through the force-velocity slope (M5): S_ecc times.
    let (c, e) = (
        jacobian(&mp, &pt, Branch::Concentric),
        jacobian(&mp, &pt, Branch::Eccentric),
    );
    assert!((e.fv_slope / c.fv_slope - mp.s_ecc).abs() < 1e-12);
    assert!(c.v_ce.abs() < 1e-12 && e.v_ce.abs() < 1e-12);
    assert!((c.dv[L_CE] / e.dv[L_CE] - c.dv[L_MTC] / e.dv[L_MTC]).abs() < 1e-12);
}

#[test]
fn jacobian_matches_one_sided_differences_away_from_the_kink() {
    // Both limbs of F_isom (M1), both branches (M4)/(M5), a moving MTC.
    let mp = params();
    for (x, gamma, v_mtc) in [
        (-0.1, 0.3, -0.05),
        (-0.1, 0.3, 0.05),
        (0.12, 0.6, -0.02),
        (0.12, 0.6, 0.08),
        (-0.25, 0.05, 0.01),
    ] {
        let l_ce = mp.l_ce_opt * (1.0 + x);
        let pt = MusclePoint {
            l_ce,
            gamma,
            l_mtc: l_ce + 1.06 * mp.l_see0,
            v_mtc,
        };
        let (met, worst) = check_point(&mp, &pt);
        println!("{x} {gamma} {v_mtc}: worst relative deviation {worst:e}");
        assert!(
            met.windows(2).all(|w| w[0] == w[1]),
            "one branch off the kink"
        );
        let o = evaluate(&mp, pt.l_ce, pt.gamma, pt.l_mtc, pt.v_mtc);
        assert!((jacobian(&mp, &pt, o.branch).v_ce - o.v_ce).abs() < 1e-15);
    }
}

#[test]
fn linearized_static_stiffness_equals_the_calibration() {
    // Without feedback, the static torque slope of the linearization (muscle states at their
    // new rest for a held theta) is the static joint stiffness (S2) of the calibration.
    let (pend, cal) = calibrated();
    let m = MuscleParams::default();
    let c = DelayPidParams {
        controller: ControllerMode::None,
        u0: cal.u0,
        ..DelayPidParams::default()
    };
    let k_statics = statics::joint_stiffness(&params(), cal.u0, cal.r_moment, cal.l_mtc0)
        .unwrap_or_else(|e| panic!("{e}"));
    let mgh = pend.m * pend.g * pend.h_cog;
    for (f, e) in [
        (Branch::Concentric, Branch::Concentric),
        (Branch::Eccentric, Branch::Eccentric),
        (Branch::Concentric, Branch::Eccentric),
    ] {
        let dde = loops::muscle_dde(&pend, &m, &c, Derivative::Exact, f, e)
            .unwrap_or_else(|e| panic!("{e}"));
        let a = &dde.a0;
        let mut dtau = a[(1, 0)] - mgh / pend.j;
        for lc in [2, 4] {
            dtau += a[(1, lc)] * (-a[(lc, 0)] / a[(lc, lc)]);
        }
        let k = -dtau * pend.j;
        assert!((k / k_statics - 1.0).abs() < 1e-6, "{k} vs {k_statics}");
        assert!((k / cal.stiffness - 1.0).abs() < 1e-6);
    }
}

#[test]
fn mixed_branches_are_mirror_symmetric() {
    let (pend, cal) = calibrated();
    let c = crate::stance::paper_controller(
        crate::stance::Actuator::Muscles,
        ControllerMode::Pid,
        0.1,
        &cal,
    );
    let opt = Options::at_step(E5_STEP);
    let m = MuscleParams::default();
    let a = loops::muscle_dde(
        &pend,
        &m,
        &c,
        opt.derivative,
        Branch::Concentric,
        Branch::Eccentric,
    );
    let b = loops::muscle_dde(
        &pend,
        &m,
        &c,
        opt.derivative,
        Branch::Eccentric,
        Branch::Concentric,
    );
    let (a, b) = (
        Spectrum::of(&a.unwrap_or_else(|e| panic!("{e}")), &opt).unwrap_or_else(|e| panic!("{e}")),
        Spectrum::of(&b.unwrap_or_else(|e| panic!("{e}")), &opt).unwrap_or_else(|e| panic!("{e}")),
    );
    for (x, y) in a.roots.iter().zip(&b.roots).take(6) {
        assert!((x - y).norm() < 1e-9 * (1.0 + x.norm()), "{x} vs {y}");
    }
}

#[test]
fn paper_muscle_gains() {
    let (pend, cal) = calibrated();
    let m = MuscleParams::default();
    let run = |mode| {
        let c = crate::stance::paper_controller(crate::stance::Actuator::Muscles, mode, 0.1, &cal);
        muscle_loop(&pend, &m, &c, &Options::at_step(E5_STEP)).unwrap_or_else(|e| panic!("{e}"))
    };
    // No feedback: stable on every branch (claim 3 of docs/experiments.md).
    let none = run(ControllerMode::None);
    assert_eq!(none.verdict(), Verdict::Stable);
    assert!(none.branches_agree());
    // P: unstable on the concentric branch, (barely) stable on the mixed and eccentric ones.
    let p = run(ControllerMode::P);
    assert_eq!(p.concentric.verdict(), Verdict::Unstable);
    assert_eq!(p.mixed.verdict(), Verdict::Stable);
    assert_eq!(p.eccentric.verdict(), Verdict::Stable);
    assert_eq!(p.verdict(), Verdict::Unstable);
    assert!((p.concentric.rightmost() - C64::new(0.2156, 3.4465)).norm() < 1e-3);
    assert!((p.mixed.rightmost() - C64::new(-0.0262, 3.5132)).norm() < 1e-3);
    // PID: stable on every branch, a slow real root near -0.25 1/s.
    let pid = run(ControllerMode::Pid);
    assert_eq!(pid.verdict(), Verdict::Stable);
    assert!(pid.branches_agree());
    assert!((pid.abscissa() + 0.2487).abs() < 1e-3);
    for (_, s) in pid.branches() {
        assert!(s.residual < 1e-12, "{}", s.residual);
    }
}
