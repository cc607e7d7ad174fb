//! The frequency response of a linearized stance loop to the foot rotation alpha: the steady sway
//! beta = H(i omega) alpha that a linearly stable loop settles onto under alpha = A sin(omega t)
//! (amplitude |H| A, phase arg H relative to the foot), the prediction beside the simulated steady
//! sway of [`crate::outcome`].
//!
//! The loops of [`super::loops`] are linearized at alpha = 0, where beta = theta. With the foot
//! rotating, every term that the loop forms from the measured or the muscle-tendon geometry sees
//! beta = theta - alpha and beta_dot = omega - alpha_dot: the controller (D2)-(D4) on
//! beta(t - delay) (and its integral), the muscle lengths and velocities (P6). Only two terms are
//! absolute: gravity, J omega' = m g h theta + ..., and the kinematics theta' = omega (the foot
//! turns about the joint axis, which does not move). So with x = X e^{i omega t} and
//! alpha = e^{i omega t}, M(i omega) X = -B(i omega) with
//! B = A0' e_theta + i omega A0' e_omega + sum_k e^{-i omega tau_k} A_k (e_theta + i omega e_omega),
//! A0' = A0 without the gravity entry (omega, theta) and the kinematic entry (theta, omega), M the
//! characteristic matrix; then H = X_theta - 1.
//!
//! Independent check (`tests`): the delayed P torque loop, J theta'' = m g h theta -
//! Kp (theta - alpha)(t - d), has H = Kp e^{-i omega d} / (Kp e^{-i omega d} - m g h - J omega^2) - 1.

use super::dde::{LinearDde, C64};
use anyhow::{anyhow, Result};
use hill_physics::pendulum::PendulumParams;
use nalgebra::{DMatrix, DVector};

const THETA: usize = 0;
const OMEGA: usize = 1;

/// beta / alpha at s = i `omega` (rad/s) of a loop of [`super::loops`] built with pendulum `p`.
pub fn foot_response(dde: &LinearDde, p: &PendulumParams, omega: f64) -> Result<C64> {
    let n = dde.dim();
    if n < 2 {
        return Err(anyhow!("a stance loop has at least theta and omega"));
    }
    let s = C64::new(0.0, omega);
    let mut a0 = dde.a0.clone();
    a0[(OMEGA, THETA)] -= p.m * p.g * p.h_cog / p.j;
    a0[(THETA, OMEGA)] -= 1.0;
    let column = |a: &DMatrix<f64>, factor: C64| -> DVector<C64> {
        DVector::from_fn(n, |r, _| {
            (C64::new(a[(r, THETA)], 0.0) + s * a[(r, OMEGA)]) * factor
        })
    };
    let mut b = column(&a0, C64::new(1.0, 0.0));
    for (tau, a) in &dde.delayed {
        b += column(a, (-s * *tau).exp());
    }
    let m = dde.characteristic_matrix(s);
    let x = m
        .lu()
        .solve(&(-b))
        .ok_or_else(|| anyhow!("the loop has a characteristic root at {s}"))?;
    Ok(x[THETA] - 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::loops::torque_dde;
    use crate::stability::Derivative;
    use hill_physics::delay_pid::{ControllerMode, DelayPidParams};

    #[test]
    fn the_delayed_p_torque_loop_has_its_closed_form() {
        let p = PendulumParams::default();
        let (mgh, j) = (p.m * p.g * p.h_cog, p.j);
        for (kp, d) in [(500.0, 0.1), (1500.0, 0.05), (0.0, 0.1)] {
            let c = DelayPidParams {
                controller: ControllerMode::P,
                kp,
                delay: d,
                ..DelayPidParams::default()
            };
            let dde = torque_dde(&p, &c, Derivative::Exact).unwrap_or_else(|e| panic!("{e}"));
            for omega in [0.2 * std::f64::consts::PI, 2.0 * std::f64::consts::PI] {
                let h = foot_response(&dde, &p, omega).unwrap_or_else(|e| panic!("{e}"));
                let g = C64::new(0.0, -omega * d).exp() * kp;
                let want = g / (g - mgh - j * omega * omega) - 1.0;
                assert!(
                    (h - want).norm() < 1e-12 * (1.0 + want.norm()),
                    "{kp} {omega}: {h} {want}"
                );
            }
        }
    }

    #[test]
    fn the_pd_loop_with_the_fmu_derivative_matches_its_closed_form() {
        // Backward difference over h: e_dot = -(beta(t-d) - beta(t-d-h)) / h.
        let p = PendulumParams::default();
        let (mgh, j, h) = (p.m * p.g * p.h_cog, p.j, 1e-3);
        let c = DelayPidParams {
            controller: ControllerMode::Pid,
            kp: 500.0,
            kd: 300.0,
            ki: 0.0,
            delay: 0.1,
            ..DelayPidParams::default()
        };
        let dde = torque_dde(&p, &c, Derivative::BackwardDifference { step: h })
            .unwrap_or_else(|e| panic!("{e}"));
        let omega = 2.0 * std::f64::consts::PI;
        let z = |tau: f64| C64::new(0.0, -omega * tau).exp();
        let g = z(0.1) * c.kp + (z(0.1) - z(0.1 + h)) * (c.kd / h);
        let want = g / (g - mgh - j * omega * omega) - 1.0;
        let got = foot_response(&dde, &p, omega).unwrap_or_else(|e| panic!("{e}"));
        assert!((got - want).norm() < 1e-12, "{got} {want}");
    }
}
