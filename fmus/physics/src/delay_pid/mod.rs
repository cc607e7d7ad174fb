//! The feedback of section 2.5: a transport delay of the measured signal (the physiological delay,
//! Delta t = 0.1 s) followed by none / P / PID control towards the upright posture, with the
//! controller output used either as a torque command or split antagonistically into two muscle
//! stimulations.
//!
//! Delay. Every communication point's measurement is stored as a sample (t_k, x_k) in a ring
//! buffer ([`History`]). The delayed signal is x^(t - delay), where x^ is the piecewise-linear
//! interpolant of the samples, held at the first sample's value before it (so before t0 + delay
//! the delayed signal is the initial value x(t0)) and at the newest value after the newest sample
//! (only reached when delay < step). For a signal that is piecewise linear between communication
//! points this is exactly the shifted signal, for any (variable) step sizes; otherwise the error is
//! the linear-interpolation error, at most h^2 max|x''| / 8.
//!
//! Control on e(t) = setpoint - x^(t - delay):
//! - P: out = Kp e,
//! - PID: out = Kp e + Ki I + Kd e_dot with I = integral of e (see anti-windup) and
//!   e_dot = -d/dt x^(t - delay), the slope of the interpolated history (derivative on the
//!   measurement: setpoint changes do not kick). At a sample time the slope of the segment ending
//!   there is taken, i.e. the backward difference over the last stored step; with delay an integer
//!   multiple of a constant step this is exactly (x_k - x_{k-1}) / h of the delayed samples.
//!
//! Outputs: tau = clamp(out, -tau_max, tau_max) (torque command, N m) and, with c = stim_gain out,
//! u_flexor = clip(u0 + c, 0, 1), u_extensor = clip(u0 - c, 0, 1).
//!
//! Sign convention (matches [`crate::pendulum`]): the measurement is beta, forward lean positive.
//! beta > 0 gives e = 0 - beta < 0, so out < 0: tau < 0 pushes backwards, and u_extensor = u0 - c
//! rises above u0 while u_flexor falls; the extensor force gives the restoring torque -r F_extensor.
//!
//! Anti-windup by conditional integration: over a step [t, t + h] the integral increment
//! dI = h setpoint - integral of x^ over [t - delay, t + h - delay] (exact for the piecewise-linear
//! history) is added unless the output at t is saturated and the increment would push it further
//! into the saturation. Which output counts is [`AntiWindup`]: the stimulation pair is saturated
//! when neither stimulation can change any more, |c| >= max(u0, 1 - u0); the torque when
//! |out| >= tau_max.
//!
//! Modules: [`history`] (the delay line's samples and interpolant) and [`law`] (the control law and
//! the anti-windup); this module holds the parameters and the controller with its state.

pub mod history;
pub mod law;

pub use history::{History, HistoryRepr, Sample, DEFAULT_HISTORY_CAPACITY, MAX_HISTORY_CAPACITY};
pub use law::{AntiWindup, ControllerMode};

use serde::{Deserialize, Serialize};

/// Parameters of the delay and controller. [`Default`]: delay 0.1 s, PID with the paper's muscle
/// gains 1 / 0.3 / 0.3, u0 = 0.05, setpoint 0, stim_gain 1, stimulation anti-windup.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DelayPidParams {
    /// `delay`: transport delay of the measurement (s), >= 0.
    pub delay: f64,
    /// `controller`: none / P / PID.
    pub controller: ControllerMode,
    /// `Kp` (output per unit error; N m/rad for the torque generator).
    pub kp: f64,
    /// `Ki` (output per unit error and second).
    pub ki: f64,
    /// `Kd` (output per unit error rate, i.e. times s).
    pub kd: f64,
    /// `u0`: baseline co-contraction stimulation of both muscles, in [0, 1].
    pub u0: f64,
    /// Start value of the `setpoint` input.
    pub setpoint: f64,
    /// `stim_gain`: c = stim_gain out, the stimulation per unit controller output (default 1: the
    /// paper's muscle gains act directly on stimulation). The torque output does not use it.
    pub stim_gain: f64,
    /// `tau_max`: limit of the torque command (N m), > 0; default f64::MAX (no limit).
    pub tau_max: f64,
    /// `anti_windup`: which saturation stops the integrator.
    pub anti_windup: AntiWindup,
    /// Samples the history can hold (3 ..= [`MAX_HISTORY_CAPACITY`]); allocated once. A delay that
    /// would need more samples at the step sizes used is an error at the step that overflows.
    pub history_capacity: usize,
}

impl Default for DelayPidParams {
    fn default() -> Self {
        Self {
            delay: 0.1,
            controller: ControllerMode::Pid,
            kp: 1.0,
            ki: 0.3,
            kd: 0.3,
            u0: 0.05,
            setpoint: 0.0,
            stim_gain: 1.0,
            tau_max: f64::MAX,
            anti_windup: AntiWindup::Stimulation,
            history_capacity: DEFAULT_HISTORY_CAPACITY,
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

impl DelayPidParams {
    /// Checks every parameter; the message names the FMU variable and its value.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.delay.is_finite() && self.delay >= 0.0) {
            return Err(format!("delay = {} s must be finite and >= 0", self.delay));
        }
        check_finite("Kp", self.kp)?;
        check_finite("Ki", self.ki)?;
        check_finite("Kd", self.kd)?;
        if !(0.0..=1.0).contains(&self.u0) {
            return Err(format!("u0 = {} must lie in [0, 1]", self.u0));
        }
        check_finite("setpoint", self.setpoint)?;
        check_finite("stim_gain", self.stim_gain)?;
        if self.tau_max.is_nan() || self.tau_max <= 0.0 {
            return Err(format!("tau_max = {} N m must be > 0", self.tau_max));
        }
        if !(3..=MAX_HISTORY_CAPACITY).contains(&self.history_capacity) {
            return Err(format!(
                "history_capacity = {} must lie in 3..={MAX_HISTORY_CAPACITY}",
                self.history_capacity
            ));
        }
        Ok(())
    }
}
/// The state: history, integrator and the current inputs. This is the FMU state.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct DelayPidState {
    /// Measurement samples of the delay line.
    pub history: History,
    /// I = integral of e (error times s).
    pub integral: f64,
    /// Current `setpoint` input.
    pub setpoint: f64,
}

impl Clone for DelayPidState {
    fn clone(&self) -> Self {
        Self {
            history: self.history.clone(),
            integral: self.integral,
            setpoint: self.setpoint,
        }
    }

    /// Reuses the history's buffer ([`History::clone_from`]).
    fn clone_from(&mut self, source: &Self) {
        self.history.clone_from(&source.history);
        self.integral = source.integral;
        self.setpoint = source.setpoint;
    }
}

/// Everything the controller puts out at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DelayPidOutputs {
    /// `tau`: torque command (N m), out clamped to +-tau_max.
    pub tau: f64,
    /// `u_flexor` = clip(u0 + c, 0, 1).
    pub u_flexor: f64,
    /// `u_extensor` = clip(u0 - c, 0, 1).
    pub u_extensor: f64,
    /// `delayed_measurement` = x^(t - delay).
    pub delayed_measurement: f64,
    /// e = setpoint - delayed_measurement.
    pub error: f64,
    /// de/dt = -dx^/dt (t - delay).
    pub error_dot: f64,
    /// I = integral of e.
    pub integral: f64,
    /// Unclamped controller output.
    pub out: f64,
    /// c = stim_gain out.
    pub c: f64,
}

/// Delay line and controller.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct DelayPid {
    /// The parameters.
    pub p: DelayPidParams,
    /// The state (delay line, integrator, previous error).
    pub s: DelayPidState,
}

impl Clone for DelayPid {
    fn clone(&self) -> Self {
        Self {
            p: self.p,
            s: self.s.clone(),
        }
    }

    /// Reuses the history's buffer ([`History::clone_from`]).
    fn clone_from(&mut self, source: &Self) {
        self.p = source.p;
        self.s.clone_from(&source.s);
    }
}

impl Default for DelayPid {
    /// [`DelayPidParams::default`] (which validates) with the measurement 0 stored at t = 0.
    fn default() -> Self {
        let p = DelayPidParams::default();
        Self {
            p,
            s: DelayPidState {
                history: History::new(p.history_capacity, 0.0, 0.0),
                integral: 0.0,
                setpoint: p.setpoint,
            },
        }
    }
}

impl DelayPid {
    /// A controller whose history starts with the measurement `x0` at `t0` (the value the delayed
    /// signal has until t0 + delay); the setpoint starts at `p.setpoint`, the integral at 0.
    pub fn new(p: DelayPidParams, t0: f64, x0: f64) -> Result<Self, String> {
        p.validate()?;
        check_finite("time", t0)?;
        check_finite("measurement", x0)?;
        Ok(Self {
            p,
            s: DelayPidState {
                history: History::new(p.history_capacity, t0, x0),
                integral: 0.0,
                setpoint: p.setpoint,
            },
        })
    }

    /// Set the inputs at communication time `t` (>= the newest stored time; the same time again
    /// replaces the sample). Non-finite values, or a history too short for the delay at these step
    /// sizes, are errors that leave the state unchanged.
    pub fn set_inputs(&mut self, t: f64, measurement: f64, setpoint: f64) -> Result<(), String> {
        check_finite("time", t)?;
        check_finite("measurement", measurement)?;
        check_finite("setpoint", setpoint)?;
        self.s
            .history
            .push(t, measurement, t - self.p.delay)
            .map_err(|e| format!("delay = {} s: {e}", self.p.delay))?;
        self.s.setpoint = setpoint;
        Ok(())
    }

    /// Outputs at time `t` (normally the time of the last [`DelayPid::set_inputs`]).
    pub fn outputs(&self, t: f64) -> DelayPidOutputs {
        let p = &self.p;
        let tq = t - p.delay;
        let y = self.s.history.value(tq);
        let e = self.s.setpoint - y;
        let e_dot = -self.s.history.slope(tq);
        let out = p.output(e, self.s.integral, e_dot);
        let c = p.stimulation(out);
        let (u_flexor, u_extensor) = p.stimulations(c);
        DelayPidOutputs {
            tau: p.torque(out),
            u_flexor,
            u_extensor,
            delayed_measurement: y,
            error: e,
            error_dot: e_dot,
            integral: self.s.integral,
            out,
            c,
        }
    }

    /// Advance the integrator from `t` to `t + h` (PID mode only) with the setpoint held and the
    /// exact integral of the delayed history; conditional integration
    /// ([`DelayPidParams::integration_blocked`]) as described in the module documentation.
    pub fn step(&mut self, t: f64, h: f64) -> Result<(), String> {
        check_finite("time", t)?;
        if !(h.is_finite() && h >= 0.0) {
            return Err(format!(
                "communication step size h = {h} must be finite and >= 0"
            ));
        }
        if self.p.controller != ControllerMode::Pid || h == 0.0 {
            return Ok(());
        }
        let p = &self.p;
        let di = h * self.s.setpoint - self.s.history.integral(t - p.delay, t + h - p.delay);
        if !p.integration_blocked(self.outputs(t).out, di) {
            self.s.integral += di;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
