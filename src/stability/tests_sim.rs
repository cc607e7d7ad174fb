//! The linearized muscle loop against the non-linear monolithic reference of the stance task
//! (`stance::reference`, exact derivative of the delayed signal): from a small tilt, the rates
//! and frequencies of the simulated beta(t) (a Prony fit) are the rightmost roots of the mixed
//! branch (one muscle shortening while the other lengthens).

use super::*;
use crate::experiments::e5::STEP;
use crate::stance::{e5_setup, reference, Actuator};
use hill_physics::delay_pid::ControllerMode;
use hill_physics::pendulum::Perturbation;
use nalgebra::{DMatrix, DVector};

/// Prony's method of order `k` on the samples `x` spaced `dt`: least squares for
/// x[n + k] = sum_i p_i x[n + i], then s = ln(z) / dt for the roots z of z^k - sum p_i z^i.
fn prony(x: &[f64], dt: f64, k: usize) -> Vec<C64> {
    let rows = x.len() - k;
    let a = DMatrix::from_fn(rows, k, |r, c| x[r + c]);
    let b = DVector::from_fn(rows, |r, _| x[r + k]);
    let p = a
        .svd(true, true)
        .solve(&b, 1e-300)
        .unwrap_or_else(|e| panic!("{e}"));
    // Companion matrix of z^k - p_{k-1} z^{k-1} - ... - p_0.
    let comp = DMatrix::from_fn(k, k, |r, c| {
        if r == k - 1 {
            p[c]
        } else if c == r + 1 {
            1.0
        } else {
            0.0
        }
    });
    comp.complex_eigenvalues()
        .iter()
        .map(|z| z.ln() / dt)
        .collect()
}

#[test]
fn linearization_predicts_the_reference_simulation() {
    // The first reproduction's E5 point, at which the pinned roots were measured.
    let (_, cal) = super::tests_muscle::calibrated();
    let opt = Options {
        derivative: Derivative::Exact,
        ..Options::at_step(STEP)
    };
    // (mode, fit window (s), Prony order, tolerance on the rightmost root (1/s)). Measured fits
    // against the mixed branch: none -2.5863 +- 1.6021i / -2.5766 +- 1.6062i (and -3.237 /
    // -3.171); P -0.0321 +- 3.5036i / -0.0262 +- 3.5132i; PID -0.25477 / -0.25412 (and
    // -0.589 +- 4.990i / -0.581 +- 4.988i). The other branches are farther than the tolerance:
    // PID concentric -0.24871, eccentric -0.25995; P concentric 0.2156 +- 3.4465i.
    for (mode, (t0, t1), order, tol) in [
        (ControllerMode::None, (1.0, 5.0), 3, 0.02),
        (ControllerMode::P, (4.0, 20.0), 2, 0.02),
        (ControllerMode::Pid, (6.0, 20.0), 3, 0.002),
    ] {
        let mut s = e5_setup(Actuator::Muscles, mode, Perturbation::None, &cal);
        s.pendulum.theta_start = 1e-4;
        let tr = reference(&s, t1, 2.5e-4, 4).unwrap_or_else(|e| panic!("{e}"));
        let every = 50; // 0.05 s
        let x: Vec<f64> = tr.beta[(t0 / 1e-3) as usize..]
            .iter()
            .step_by(every)
            .copied()
            .collect();
        let fit = prony(&x, every as f64 * 1e-3, order);
        let sp = muscle_loop(&s.pendulum, &s.muscle, &s.controller, &opt)
            .unwrap_or_else(|e| panic!("{e}"));
        let predicted = sp.mixed.rightmost();
        let d = |sp: &Spectrum| {
            fit.iter()
                .map(|f| (f - sp.rightmost()).norm())
                .fold(f64::INFINITY, f64::min)
        };
        assert!(d(&sp.mixed) < tol, "{mode:?}: {fit:?} vs {predicted}");
        assert!(
            d(&sp.concentric) > tol && d(&sp.eccentric) > tol,
            "{mode:?}: {fit:?}"
        );
    }
}
