//! The inverted pendulum of section 2.5 (Fig. 2): segment S1 (leg/trunk) on a hinge, the foot S2
//! rotated by a prescribed perturbation angle alpha.
//!
//! Angles (all rad, forward positive):
//! - theta: absolute angle of S1 from the vertical (the integrated state),
//! - alpha: the foot rotation (prescribed perturbation, section 2.5 (a)-(c)),
//! - beta = theta - alpha: the deviation of S1 relative to the foot, the feedback signal of Fig. 4.
//!
//! Equation of motion about the hinge (the foot rotates about the hinge axis, so the hinge does not
//! move and alpha enters only through the actuators):
//!
//! J theta'' = m g h_COG sin(theta) + tau_total,   tau_total = tau + r (F_flexor - F_extensor).
//!
//! Muscle geometry with a constant moment arm r:
//! l_MTC,ext = l_MTC0 + r beta, l_MTC,flex = l_MTC0 - r beta, v_MTC,ext = r beta_dot,
//! v_MTC,flex = -r beta_dot.
//!
//! Sign convention (checked in the tests): a forward lean beta > 0 stretches the extensor
//! (l_MTC,ext > l_MTC0) and shortens the flexor. A pulling extensor force F_extensor > 0 gives the
//! torque -r F_extensor < 0, i.e. backwards: it restores beta > 0. The torque law is the virtual work
//! of the two muscle forces: tau_muscle = -F_ext dl_ext/dbeta - F_flex dl_flex/dbeta
//! = r (F_flexor - F_extensor), so the joint power tau_muscle beta_dot equals
//! -(F_ext v_ext + F_flex v_flex) (muscles absorb power while being stretched).
//! The muscle torque acts between S1 and the foot; since the foot is prescribed, only its reaction on
//! S1 enters the equation of motion.

use crate::ode::{self, Tolerance};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The foot perturbations of section 2.5. FMU parameter `perturbation` (Integer).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Perturbation {
    /// Code 0: alpha = 0.
    #[default]
    None,
    /// Code 1, (a): alpha = A min(t, 1) for t >= 0, 0 for t < 0.
    Ramp,
    /// Code 2, (b): alpha = A sin(2 pi t).
    Sine1Hz,
    /// Code 3, (c): alpha = A sin(0.2 pi t).
    Sine01Hz,
}

impl Perturbation {
    /// The FMU Integer code: 0 none, 1 ramp, 2 1 Hz sine, 3 0.1 Hz sine.
    pub fn from_code(code: i32) -> Result<Self, String> {
        match code {
            0 => Ok(Self::None),
            1 => Ok(Self::Ramp),
            2 => Ok(Self::Sine1Hz),
            3 => Ok(Self::Sine01Hz),
            _ => Err(format!(
                "perturbation = {code} is not a valid code (0 none, 1 ramp, 2 1 Hz sine, 3 0.1 Hz sine)"
            )),
        }
    }

    /// Inverse of [`Perturbation::from_code`].
    pub fn code(self) -> i32 {
        match self {
            Self::None => 0,
            Self::Ramp => 1,
            Self::Sine1Hz => 2,
            Self::Sine01Hz => 3,
        }
    }

    /// Angular frequency of the sine perturbations (rad/s); 0 for the others.
    fn omega(self) -> f64 {
        match self {
            Self::Sine1Hz => 2.0 * PI,
            Self::Sine01Hz => 0.2 * PI,
            Self::None | Self::Ramp => 0.0,
        }
    }

    /// alpha(t) (rad) for amplitude `a` (rad).
    pub fn alpha(self, a: f64, t: f64) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Ramp => a * t.clamp(0.0, 1.0),
            Self::Sine1Hz | Self::Sine01Hz => a * libm::sin(self.omega() * t),
        }
    }

    /// d alpha/dt (rad/s). The ramp's kinks are taken from the right: A on [0, 1), 0 elsewhere.
    pub fn alpha_dot(self, a: f64, t: f64) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Ramp => {
                if (0.0..1.0).contains(&t) {
                    a
                } else {
                    0.0
                }
            }
            Self::Sine1Hz | Self::Sine01Hz => {
                let w = self.omega();
                a * w * libm::cos(w * t)
            }
        }
    }

    /// d^2 alpha/dt^2 (rad/s^2); the ramp's kinks (Dirac impulses) are left out.
    pub fn alpha_ddot(self, a: f64, t: f64) -> f64 {
        match self {
            Self::None | Self::Ramp => 0.0,
            Self::Sine1Hz | Self::Sine01Hz => {
                let w = self.omega();
                -a * w * w * libm::sin(w * t)
            }
        }
    }
}

/// Parameters of the pendulum. [`Default`] holds the paper's values (section 2.5) and, for what the
/// paper does not give (r, l_MTC0, topple limit), provisional defaults to be calibrated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PendulumParams {
    /// m: mass of S1 (kg), paper 50.
    pub m: f64,
    /// J: moment of inertia of S1 about the hinge (kg m^2), paper 45.125.
    pub j: f64,
    /// h_COG: hinge to centre of gravity (m), paper 0.95.
    pub h_cog: f64,
    /// g: gravitational acceleration (m/s^2), 9.81.
    pub g: f64,
    /// Which foot perturbation alpha(t) is applied.
    pub perturbation: Perturbation,
    /// A: perturbation amplitude (rad), paper 1 deg.
    pub alpha_amplitude: f64,
    /// r: moment arm of both muscles (m). Not in the paper; provisional 0.05.
    pub r_moment: f64,
    /// l_MTC0: muscle-tendon length of both muscles at beta = 0 (m). Not in the paper; 0.33.
    pub l_mtc0: f64,
    /// theta at t = 0 (rad); the paper starts upright, 0. omega starts at 0.
    pub theta_start: f64,
    /// |theta| beyond which the pendulum counts as toppled (rad), default 30 deg.
    pub topple_angle: f64,
    /// Error control of the substeps inside one communication step.
    pub tol: Tolerance,
}

impl Default for PendulumParams {
    fn default() -> Self {
        Self {
            m: 50.0,
            j: 45.125,
            h_cog: 0.95,
            g: 9.81,
            perturbation: Perturbation::None,
            alpha_amplitude: 1.0_f64.to_radians(),
            r_moment: 0.05,
            l_mtc0: 0.33,
            theta_start: 0.0,
            topple_angle: 30.0_f64.to_radians(),
            tol: Tolerance {
                rtol: 1e-10,
                atol: 1e-14,
                max_steps: 100_000,
            },
        }
    }
}

fn check_finite(name: &str, v: f64) -> Result<(), String> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(format!("{name} = {v} is not a finite number"))
    }
}

fn check_positive(name: &str, v: f64) -> Result<(), String> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(format!("{name} = {v} must be a finite number > 0"))
    }
}

impl PendulumParams {
    /// Checks every parameter; the message names the offending FMU variable and its value.
    pub fn validate(&self) -> Result<(), String> {
        check_positive("m", self.m)?;
        check_positive("J", self.j)?;
        check_finite("h_COG", self.h_cog)?;
        check_finite("g", self.g)?;
        check_finite("alpha_amplitude", self.alpha_amplitude)?;
        check_finite("r_moment", self.r_moment)?;
        check_finite("l_MTC0", self.l_mtc0)?;
        check_finite("theta_start", self.theta_start)?;
        check_positive("topple_angle", self.topple_angle)?;
        if !(self.tol.rtol > 0.0
            && self.tol.atol >= 0.0
            && self.tol.rtol.is_finite()
            && self.tol.atol.is_finite())
        {
            return Err(format!(
                "tolerance rtol = {}, atol = {} must be finite, rtol > 0, atol >= 0",
                self.tol.rtol, self.tol.atol
            ));
        }
        Ok(())
    }

    /// alpha(t) of the chosen perturbation (rad).
    pub fn alpha(&self, t: f64) -> f64 {
        self.perturbation.alpha(self.alpha_amplitude, t)
    }

    /// d alpha/dt (rad/s).
    pub fn alpha_dot(&self, t: f64) -> f64 {
        self.perturbation.alpha_dot(self.alpha_amplitude, t)
    }

    /// d^2 alpha/dt^2 (rad/s^2).
    pub fn alpha_ddot(&self, t: f64) -> f64 {
        self.perturbation.alpha_ddot(self.alpha_amplitude, t)
    }

    /// Growth rate lambda = sqrt(m g h_COG / J) (1/s) of the linearised upright equilibrium,
    /// J theta'' = m g h theta: theta = theta0 cosh(lambda t) from rest.
    pub fn growth_rate(&self) -> f64 {
        (self.m * self.g * self.h_cog / self.j).sqrt()
    }

    /// tau_total = tau + r (F_flexor - F_extensor) (N m, forward positive).
    pub fn total_torque(&self, u: &PendulumInputs) -> f64 {
        u.tau + self.r_moment * (u.f_flexor - u.f_extensor)
    }

    /// theta'' = (m g h sin(theta) + tau_total) / J.
    pub fn angular_acceleration(&self, theta: f64, tau_total: f64) -> f64 {
        (self.m * self.g * self.h_cog * libm::sin(theta) + tau_total) / self.j
    }

    /// The analytic partials of [`PendulumParams::angular_acceleration`] (docs/models/pendulum.md
    /// (P3)): (d theta''/d theta, d theta''/d tau_total) = (m g h cos(theta) / J, 1 / J).
    pub fn angular_acceleration_partials(&self, theta: f64) -> (f64, f64) {
        (
            self.m * self.g * self.h_cog * libm::cos(theta) / self.j,
            1.0 / self.j,
        )
    }

    /// The partials of [`PendulumParams::total_torque`] (P4) by (tau, F_flexor, F_extensor):
    /// (1, r, -r).
    pub fn total_torque_partials(&self) -> [f64; 3] {
        [1.0, self.r_moment, -self.r_moment]
    }

    /// E = 0.5 J omega^2 + m g h cos(theta) (J): conserved without torque.
    pub fn energy(&self, theta: f64, omega: f64) -> f64 {
        0.5 * self.j * omega * omega + self.m * self.g * self.h_cog * libm::cos(theta)
    }
}

/// Inputs of the pendulum, constant over one communication step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PendulumInputs {
    /// `tau`: torque of the direct torque generator (N m, forward positive).
    pub tau: f64,
    /// `F_flexor`: flexor force (N, pulling positive); torque +r F_flexor.
    pub f_flexor: f64,
    /// `F_extensor`: extensor force (N, pulling positive); torque -r F_extensor.
    pub f_extensor: f64,
}

impl PendulumInputs {
    /// All inputs finite; the message names the FMU variable and the value.
    pub fn validate(&self) -> Result<(), String> {
        check_finite("tau", self.tau)?;
        check_finite("F_flexor", self.f_flexor)?;
        check_finite("F_extensor", self.f_extensor)
    }
}

/// State of the pendulum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PendulumState {
    /// theta (rad).
    pub theta: f64,
    /// omega = d theta/dt (rad/s).
    pub omega: f64,
    /// Latched: |theta| exceeded `topple_angle` at the end of some step (stays true afterwards).
    pub toppled: bool,
}

/// Everything the pendulum puts out at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PendulumOutputs {
    /// theta: the angle of S1 (rad, forward positive).
    pub theta: f64,
    /// omega: its angular velocity (rad/s).
    pub omega: f64,
    /// alpha: its angular acceleration (rad/s^2).
    pub alpha: f64,
    /// beta = theta - alpha.
    pub beta: f64,
    /// beta_dot = omega - alpha_dot.
    pub beta_dot: f64,
    /// l_MTC,ext = l_MTC0 + r beta.
    pub l_mtc_extensor: f64,
    /// v_MTC,ext = r beta_dot.
    pub v_mtc_extensor: f64,
    /// l_MTC,flex = l_MTC0 - r beta.
    pub l_mtc_flexor: f64,
    /// v_MTC,flex = -r beta_dot.
    pub v_mtc_flexor: f64,
    /// |theta| > topple_angle now, or at the end of any earlier step.
    pub toppled: bool,
}

/// The pendulum with its state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pendulum {
    /// The parameters.
    pub p: PendulumParams,
    /// The state.
    pub s: PendulumState,
    /// Last accepted substep of the error-controlled integrator (part of the state so that a
    /// restored state continues bit-identically).
    h_last: f64,
}

impl Default for Pendulum {
    /// The paper's pendulum ([`PendulumParams::default`], which validates) upright at rest.
    fn default() -> Self {
        let p = PendulumParams::default();
        Self {
            p,
            s: PendulumState {
                theta: p.theta_start,
                omega: 0.0,
                toppled: false,
            },
            h_last: 0.0,
        }
    }
}

impl Pendulum {
    /// The pendulum at rest at theta = `theta_start`.
    pub fn new(p: PendulumParams) -> Result<Self, String> {
        p.validate()?;
        let toppled = p.theta_start.abs() > p.topple_angle;
        Ok(Self {
            p,
            s: PendulumState {
                theta: p.theta_start,
                omega: 0.0,
                toppled,
            },
            h_last: 0.0,
        })
    }

    /// Outputs at time `t` in the current state.
    pub fn outputs(&self, t: f64) -> PendulumOutputs {
        let p = &self.p;
        let alpha = p.alpha(t);
        let beta = self.s.theta - alpha;
        let beta_dot = self.s.omega - p.alpha_dot(t);
        let r = p.r_moment;
        PendulumOutputs {
            theta: self.s.theta,
            omega: self.s.omega,
            alpha,
            beta,
            beta_dot,
            l_mtc_extensor: p.l_mtc0 + r * beta,
            v_mtc_extensor: r * beta_dot,
            l_mtc_flexor: p.l_mtc0 - r * beta,
            v_mtc_flexor: -r * beta_dot,
            toppled: self.s.toppled || self.s.theta.abs() > p.topple_angle,
        }
    }

    /// beta'' = theta'' - alpha''(t) (rad/s^2) in the current state with the inputs `u`: the
    /// acceleration of the MTC lengths is then -r beta'' (flexor) and +r beta'' (extensor).
    pub fn beta_ddot(&self, t: f64, u: &PendulumInputs) -> f64 {
        let p = &self.p;
        p.angular_acceleration(self.s.theta, p.total_torque(u)) - p.alpha_ddot(t)
    }

    /// Advance from `t` to `t + h` with the inputs held constant, error-controlled to `p.tol`
    /// (Dormand-Prince 5(4) substeps). Non-finite inputs, `t` or `h`, or `h < 0`, are errors that
    /// leave the state unchanged. After toppling the integration goes on; `toppled` stays set.
    pub fn step(&mut self, u: &PendulumInputs, t: f64, h: f64) -> Result<(), String> {
        self.step_interpolated(u, u, t, h)
    }

    /// Advance from `t` to `t + h` with the joint torque moving linearly from its value for the
    /// inputs `u0` at `t` to its value for `u1` at `t + h` (first-order hold between two
    /// communication points). With `u0 == u1` this is [`Pendulum::step`]. A Gauss-Seidel master that
    /// steps the actuators before the pendulum knows their outputs at `t + h`: interpolating then
    /// removes the half-step lag of a zero-order hold.
    pub fn step_interpolated(
        &mut self,
        u0: &PendulumInputs,
        u: &PendulumInputs,
        t: f64,
        h: f64,
    ) -> Result<(), String> {
        u0.validate()?;
        u.validate()?;
        check_finite("time", t)?;
        if !(h.is_finite() && h >= 0.0) {
            return Err(format!(
                "communication step size h = {h} must be finite and >= 0"
            ));
        }
        if h == 0.0 {
            return Ok(());
        }
        let p = self.p;
        let (a0, a1) = (p.total_torque(u0), p.total_torque(u));
        let mut f = |tt: f64, y: &[f64; 2], d: &mut [f64; 2]| {
            d[0] = y[1];
            d[1] = p.angular_acceleration(y[0], a0 + (a1 - a0) * ((tt - t) / h));
        };
        let mut y = [self.s.theta, self.s.omega];
        let mut h_last = if self.h_last > 0.0 && self.h_last.is_finite() {
            self.h_last
        } else {
            h
        };
        ode::integrate_adaptive(&mut f, t, t + h, &mut y, &p.tol, &mut h_last)
            .map_err(|e| e.to_string())?;
        self.h_last = h_last;
        self.s.theta = y[0];
        self.s.omega = y[1];
        if y[0].abs() > p.topple_angle {
            self.s.toppled = true;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
