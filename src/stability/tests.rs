//! The torque loop against closed forms of its characteristic equation
//! J s^2 - m g h + (Kp + Kd s + Ki / s) e^{-s tau} = 0, and the collocation's convergence in N.

use super::*;
use crate::experiments::e5::STEP;
use hill_physics::delay_pid::ControllerMode;

fn pend() -> PendulumParams {
    PendulumParams::default()
}

fn mgh() -> f64 {
    let p = pend();
    p.m * p.g * p.h_cog
}

fn ctrl(mode: ControllerMode, kp: f64, ki: f64, kd: f64, delay: f64) -> DelayPidParams {
    DelayPidParams {
        controller: mode,
        kp,
        ki,
        kd,
        delay,
        ..DelayPidParams::default()
    }
}

fn exact() -> Options {
    Options {
        derivative: Derivative::Exact,
        ..Options::at_step(STEP)
    }
}

fn spectrum(c: &DelayPidParams, opt: &Options) -> Spectrum {
    torque_loop(&pend(), c, opt).unwrap_or_else(|e| panic!("{e}"))
}

/// Distance from `s` to the nearest root of the spectrum.
fn nearest(sp: &Spectrum, s: C64) -> f64 {
    sp.roots
        .iter()
        .map(|r| (r - s).norm())
        .fold(f64::INFINITY, f64::min)
}

/// Scalar Newton on J s^2 - m g h + Kp e^{-s tau} = 0 from `s`; returns the root and the residual
/// relative to the size of the terms, |f(s)| / (J |s|^2 + m g h + Kp |e^{-s tau}|).
fn newton_delayed_p(kp: f64, tau: f64, mut s: C64) -> (C64, f64) {
    let j = pend().j;
    let f = |s: C64| s * s * j - mgh() + (-s * tau).exp() * kp;
    let df = |s: C64| s * 2.0 * j - (-s * tau).exp() * (kp * tau);
    for _ in 0..50 {
        let step = f(s) / df(s);
        s -= step;
        if step.norm() < 1e-15 * (1.0 + s.norm()) {
            break;
        }
    }
    let size = j * s.norm_sqr() + mgh() + kp * (-s * tau).exp().norm();
    (s, f(s).norm() / size)
}

#[test]
fn undelayed_p_loop_has_the_roots_of_j_s2_plus_kp_minus_mgh() {
    let j = pend().j;
    for kp in [0.0, 100.0, 0.5 * mgh(), 0.99 * mgh()] {
        let sp = spectrum(&ctrl(ControllerMode::P, kp, 0.0, 0.0, 0.0), &exact());
        let w = ((mgh() - kp) / j).sqrt();
        assert_eq!(sp.roots.len(), 2);
        assert!((sp.rightmost() - C64::new(w, 0.0)).norm() < 1e-12 * w.max(1.0));
        assert!((sp.roots[1] - C64::new(-w, 0.0)).norm() < 1e-12 * w.max(1.0));
        assert_eq!(sp.verdict(), Verdict::Unstable, "Kp = {kp} < m g h");
    }
    // No feedback: the growth rate (P5).
    let none = spectrum(&ctrl(ControllerMode::None, 500.0, 0.0, 0.0, 0.1), &exact());
    assert!((none.abscissa() - pend().growth_rate()).abs() < 1e-12);
    // Kp > m g h without delay: +-i sqrt((Kp - m g h)/J), marginal (no damping).
    for kp in [500.0, 2000.0] {
        let sp = spectrum(&ctrl(ControllerMode::P, kp, 0.0, 0.0, 0.0), &exact());
        let w = ((kp - mgh()) / j).sqrt();
        assert!((sp.rightmost() - C64::new(0.0, w)).norm() < 1e-12 * w);
        assert_eq!(sp.verdict(), Verdict::Marginal);
    }
}

#[test]
fn boundary_kp_equal_mgh_has_a_root_at_zero() {
    // Without delay (P): a double root at 0, resolved to about sqrt(eps).
    let sp = spectrum(&ctrl(ControllerMode::P, mgh(), 0.0, 0.0, 0.0), &exact());
    assert!(sp.roots.iter().all(|r| r.norm() < 1e-7), "{:?}", sp.roots);
    // A simple root at 0 with a derivative term, with and without delay, either derivative law.
    for (delay, kd) in [(0.0, 50.0), (0.1, 50.0), (0.05, 200.0)] {
        for opt in [exact(), Options::at_step(STEP)] {
            if delay == 0.0 && opt.derivative != Derivative::Exact {
                continue;
            }
            let sp = spectrum(&ctrl(ControllerMode::Pid, mgh(), 0.0, kd, delay), &opt);
            // (the (0.1, 50) case has a second root at -0.08: the pair is nearly double)
            assert!(
                nearest(&sp, C64::new(0.0, 0.0)) < 1e-10,
                "{:?}",
                &sp.roots[..3]
            );
        }
    }
}

#[test]
fn delay_free_pd_has_the_roots_of_the_quadratic() {
    let j = pend().j;
    for (kp, kd) in [
        (500.0, 500.0),
        (2000.0, 50.0),
        (800.0, 10.0),
        (100.0, 300.0),
    ] {
        let sp = spectrum(&ctrl(ControllerMode::Pid, kp, 0.0, kd, 0.0), &exact());
        let disc = C64::new(kd * kd - 4.0 * j * (kp - mgh()), 0.0).sqrt();
        let r1 = (C64::new(-kd, 0.0) + disc) / (2.0 * j);
        let r2 = (C64::new(-kd, 0.0) - disc) / (2.0 * j);
        assert_eq!(sp.roots.len(), 2);
        for r in [r1, r2] {
            assert!(
                nearest(&sp, r) < 1e-12 * (1.0 + r.norm()),
                "{r} vs {:?}",
                sp.roots
            );
        }
        let expect = if kp > mgh() {
            Verdict::Stable
        } else {
            Verdict::Unstable
        };
        assert_eq!(sp.verdict(), expect);
    }
}

#[test]
fn delay_free_pid_roots_solve_the_cubic() {
    // J s^3 + Kd s^2 + (Kp - m g h) s + Ki = 0.
    let j = pend().j;
    let (kp, ki, kd) = (500.0, 50.0, 500.0);
    let sp = spectrum(&ctrl(ControllerMode::Pid, kp, ki, kd, 0.0), &exact());
    assert_eq!(sp.roots.len(), 3);
    for s in &sp.roots {
        let p = s * s * s * j + s * s * kd + s * (kp - mgh()) + ki;
        assert!(p.norm() < 1e-10 * (1.0 + s.norm().powi(3) * j), "{s}: {p}");
    }
}

#[test]
fn delayed_p_roots_match_newton_on_the_characteristic_equation() {
    for (kp, tau) in [(500.0, 0.1), (2000.0, 0.1), (500.0, 0.02), (300.0, 0.2)] {
        let c = ctrl(ControllerMode::P, kp, 0.0, 0.0, tau);
        // N = 32: the second pair has |s| up to 550 for tau = 0.02 (N / tau = 1600).
        let fine = Options {
            collocation: 32,
            ..exact()
        };
        let raw = Options {
            refine: false,
            ..fine
        };
        let guess = spectrum(&c, &raw);
        let refined = spectrum(&c, &fine);
        // The rightmost pair to 1e-10, the next pair (|s| up to 550 for tau = 0.02) to 1e-7.
        for (k, g) in guess.roots.iter().take(4).enumerate() {
            let (s, res) = newton_delayed_p(kp, tau, *g);
            let tol = if k < 2 { 1e-10 } else { 1e-7 };
            assert!(res < 1e-10, "Kp {kp}, tau {tau}: residual {res:e} at {s}");
            assert!((s - g).norm() < tol * (1.0 + s.norm()), "{s} vs guess {g}");
            assert!(nearest(&refined, s) < tol * (1.0 + s.norm()));
        }
        assert!(refined.residual < 1e-14, "{}", refined.residual);
    }
}

#[test]
fn collocation_converges_spectrally_in_n() {
    // Kp = 500, tau = 0.1: rightmost pair 0.5253 +- 0.6632i.
    let c = ctrl(ControllerMode::P, 500.0, 0.0, 0.0, 0.1);
    let dde = loops::torque_dde(&pend(), &c, Derivative::Exact).unwrap_or_else(|e| panic!("{e}"));
    let (root, res) = newton_delayed_p(500.0, 0.1, C64::new(0.5, 0.7));
    assert!(res < 1e-12 && (root - C64::new(0.52528, 0.66319)).norm() < 1e-5);
    let err = |n: usize| {
        let roots = collocation::collocation_roots(&dde, n).unwrap_or_else(|e| panic!("{e}"));
        roots
            .iter()
            .map(|r| (r - root).norm())
            .fold(f64::INFINITY, f64::min)
    };
    let errs: Vec<f64> = (2..=6).map(err).collect();
    // Measured: 1.8e-4, 6.4e-7, 2.7e-9, 8.7e-12, 4.7e-14: each node gains more than two digits.
    for w in errs.windows(2) {
        assert!(w[1] < w[0] / 100.0, "{errs:?}");
    }
    assert!(errs[4] < 1e-12, "{errs:?}");
    for n in [8, 16, 32, 64] {
        assert!(err(n) < 1e-11, "N = {n}: {:e}", err(n));
    }
}

#[test]
fn torque_p_is_unstable_for_every_positive_delay() {
    for tau in [0.001, 0.01, 0.05, 0.1, 0.3] {
        for kp in [0.5 * mgh(), mgh() + 1.0, 2.0 * mgh(), 500.0, 5000.0] {
            let sp = spectrum(&ctrl(ControllerMode::P, kp, 0.0, 0.0, tau), &exact());
            assert_eq!(sp.verdict(), Verdict::Unstable, "Kp {kp}, tau {tau}");
        }
    }
}

#[test]
fn kp_below_mgh_is_unstable_whatever_the_derivative_gain() {
    for tau in [0.0, 0.05, 0.1] {
        for kd in [0.0, 50.0, 500.0] {
            for ki in [0.0, 50.0] {
                for opt in [exact(), Options::at_step(STEP)] {
                    let c = ctrl(ControllerMode::Pid, 0.9 * mgh(), ki, kd, tau);
                    let sp = spectrum(&c, &opt);
                    assert_eq!(
                        sp.verdict(),
                        Verdict::Unstable,
                        "tau {tau}, Kd {kd}, Ki {ki}"
                    );
                    // PD: a real root > 0, as J s^2 - m g h + (Kp + Kd s) e^{-s tau} changes sign
                    // on (0, inf).
                    assert!(
                        ki != 0.0 || sp.roots.iter().any(|r| r.im.abs() < 1e-9 && r.re > 0.0),
                        "tau {tau}, Kd {kd}, Ki {ki}: {:?}",
                        &sp.roots[..2]
                    );
                }
            }
        }
    }
}

#[test]
fn paper_torque_gains_p_unstable_pid_stable() {
    let p = spectrum(
        &ctrl(ControllerMode::P, 500.0, 0.0, 0.0, 0.1),
        &Options::at_step(STEP),
    );
    assert_eq!(p.verdict(), Verdict::Unstable);
    assert!((p.rightmost() - C64::new(0.525281, 0.663188)).norm() < 1e-6);
    for opt in [exact(), Options::at_step(STEP)] {
        let pid = spectrum(&ctrl(ControllerMode::Pid, 500.0, 50.0, 500.0, 0.1), &opt);
        assert_eq!(pid.verdict(), Verdict::Stable);
        assert!((pid.rightmost() - C64::new(-0.0326, 0.3317)).norm() < 1e-3);
    }
}

#[test]
fn backward_difference_tends_to_the_exact_derivative() {
    let c = ctrl(ControllerMode::Pid, 500.0, 50.0, 500.0, 0.1);
    let exact_root = spectrum(&c, &exact()).rightmost();
    let mut last = f64::INFINITY;
    for step in [4e-3, 2e-3, 1e-3, 5e-4] {
        let opt = Options {
            derivative: Derivative::BackwardDifference { step },
            ..Options::at_step(STEP)
        };
        let d = (spectrum(&c, &opt).rightmost() - exact_root).norm();
        assert!(d < last * 0.6 && d < 0.1 * step, "step {step}: {d:e}");
        last = d;
    }
}

#[test]
fn gain_map_marks_the_stability_boundary() {
    let base = ctrl(ControllerMode::Pid, 0.0, 0.0, 0.0, 0.1);
    let kp: Vec<f64> = (0..=8).map(|i| 250.0 * i as f64).collect();
    let kd: Vec<f64> = (0..=4).map(|i| 250.0 * i as f64).collect();
    let map =
        scan::torque_gain_map(&pend(), &base, &kp, &kd, &exact()).unwrap_or_else(|e| panic!("{e}"));
    for (i, &p) in kp.iter().enumerate() {
        // Kd = 0 (P): unstable for every Kp; Kp < m g h: unstable for every Kd.
        assert_eq!(map.verdict(i, 0), Verdict::Unstable);
        if p < mgh() {
            assert!((0..kd.len()).all(|j| map.verdict(i, j) == Verdict::Unstable));
        }
    }
    assert_eq!(map.verdict(2, 2), Verdict::Stable); // Kp 500, Kd 500 (the paper's PD part)
    let b = map.boundary();
    assert!(!b.is_empty() && b.iter().all(|&(i, j)| map.verdict(i, j) == Verdict::Stable));
    assert!(b.contains(&(2, 1)) || b.contains(&(2, 2)));
}
