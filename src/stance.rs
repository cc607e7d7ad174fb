//! The stance task of section 2.5 without FMI: the pendulum with either actuator and the delayed
//! controller, assembled from the physics of `hill_physics`.
//!
//! - [`reference`]: the monolithic reference. One ODE for all continuous states (theta, omega, and
//!   l_CE, gamma of both muscles, plus the PID integral), integrated with small fixed Dormand-Prince
//!   steps; the delayed measurement is read from the reference's own dense history. No coupling
//!   step, so the difference to a co-simulation is the coupling error.
//! - [`in_process`]: the same models stepped exactly like the co-simulation (fixed communication
//!   step, the same Gauss-Seidel order as the experiment files), but as plain Rust calls. This is the
//!   baseline of the FMI-overhead benchmark and a cross-check of the FMU results.
//! - [`calibrate`]: the documented choice of l_MTC0, co-contraction u0 and the stimulation mapping.

use anyhow::{anyhow, Result};
use hill_physics::delay_pid::{AntiWindup, ControllerMode, DelayPid, DelayPidParams};
use hill_physics::muscle::{self, statics, Muscle, MuscleInputs, MuscleParams, ValidParams};
use hill_physics::ode;
use hill_physics::pendulum::{Pendulum, PendulumInputs, PendulumParams, Perturbation};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Actuator {
    Torque,
    Muscles,
}

/// Everything that defines one stance run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Setup {
    pub actuator: Actuator,
    pub pendulum: PendulumParams,
    pub controller: DelayPidParams,
    pub muscle: MuscleParams,
}

/// beta(t) of one run, with the time it toppled (if it did).
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    pub t: Vec<f64>,
    pub beta: Vec<f64>,
    pub toppled_at: Option<f64>,
}

impl Trace {
    pub fn peak_abs(&self) -> f64 {
        self.beta.iter().fold(0.0, |m, b| m.max(b.abs()))
    }
    pub fn rms(&self) -> f64 {
        let n = self.beta.len().max(1) as f64;
        (self.beta.iter().map(|b| b * b).sum::<f64>() / n).sqrt()
    }
}

/// The muscle parameters, validated (the static laws of [`statics`] take them so).
fn valid(p: &MuscleParams) -> Result<ValidParams> {
    p.validate().map_err(|e| anyhow!("{e}"))
}

/// The result of the calibration procedure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    pub r_moment: f64,
    pub u0: f64,
    /// Relative CE length x0 = l_CE/l_CE,opt - 1 of both muscles in the upright equilibrium.
    pub x0: f64,
    pub l_mtc0: f64,
    /// Static joint stiffness of the pair at the chosen point (N m/rad).
    pub stiffness: f64,
    /// m g h: the stiffness needed for static stability of the upright (N m/rad).
    pub gravity_stiffness: f64,
    /// Static torque per unit stimulation difference at the chosen point (N m).
    pub torque_per_stimulation: f64,
    /// stim_gain making the muscle P controller with Kp = 1 statically equal to the torque P
    /// controller with Kp = 500 N m/rad.
    pub stim_gain: f64,
}

/// Moment arm of the E5 calibration (m), from human ankle anatomy: the Achilles tendon's moment
/// arm at rest is 4.3-5.6 cm from 15 deg dorsiflexion to 30 deg plantarflexion (Maganaris,
/// Baltzopoulos and Sargeant 2000, Eur. J. Appl. Physiol. 83:363) and 47.9 +- 4.5 mm at the
/// neutral ankle (Wolfram et al. 2018, R. Soc. Open Sci. 5:171358).
pub const R_ANATOMY: f64 = 0.05;

/// The intrinsic (feedback-free) joint stiffness of the E5 calibration, in m g h: the stiffness
/// claim 3 presupposes (the muscles alone hold the upright statically), with a 25 % margin.
pub const K_E5: f64 = 1.25;

/// Measured intrinsic ankle stiffness in human quiet standing, in m g h: 0.64 (Casadio, Morasso and
/// Sanguineti 2005, Gait Posture 21:410) and 0.91 +- 0.23 (Loram and Lakie 2002, J. Physiol.
/// 545:1041); both below gravity's m g h.
pub const K_MEASURED: [f64; 2] = [0.64, 0.91];

/// The co-contraction range searched by [`calibrate_stiffness`].
pub const U0_RANGE: (f64, f64) = (0.006, 0.99);
/// The upright CE lengths x0 = l_CE / l_CE,opt - 1 tried in this order: the optimum, then down the
/// ascending limb (where the force-length slope adds stiffness).
pub const X0_ORDER: [f64; 4] = [0.0, -0.1, -0.2, -0.3];

/// The static joint stiffness (S2) of the pair at moment arm `r` and co-contraction `u0`, with the
/// CE at its optimum length in the upright (x0 = 0) and l_MTC0 from the static equilibrium (S1).
pub fn calibration_at(
    p: &MuscleParams,
    pend: &PendulumParams,
    r: f64,
    u0: f64,
) -> Result<Calibration> {
    calibration_at_x(p, pend, r, 0.0, u0)
}

/// [`calibration_at`] with the CE at (1 + x0) l_CE,opt in the upright.
pub fn calibration_at_x(
    p: &MuscleParams,
    pend: &PendulumParams,
    r: f64,
    x0: f64,
    u0: f64,
) -> Result<Calibration> {
    let v = valid(p)?;
    let l_mtc0 = statics::l_mtc_for(&v, u0, v.l_ce_opt * (1.0 + x0)).map_err(|e| anyhow!("{e}"))?;
    let stiffness = statics::joint_stiffness(&v, u0, r, l_mtc0).map_err(|e| anyhow!("{e}"))?;
    let g = statics::stimulation_torque_gain(&v, u0, r, l_mtc0).map_err(|e| anyhow!("{e}"))?;
    Ok(Calibration {
        r_moment: r,
        u0,
        x0,
        l_mtc0,
        stiffness,
        gravity_stiffness: pend.m * pend.g * pend.h_cog,
        torque_per_stimulation: g,
        stim_gain: 500.0 / g,
    })
}

/// The calibration of the stance task (docs/experiments.md, "Calibration"):
/// 1. the moment arm r = [`R_ANATOMY`] (human ankle anatomy);
/// 2. the least co-contraction u0 whose static joint stiffness (S2) is `k_rel` m g h, with the CE
///    in the upright at the first length of [`X0_ORDER`] that reaches it (the optimum if it can)
///    and l_MTC0 from the static equilibrium (S1);
/// 3. stim_gain = 500 / (dtau/dc) (S3, S4), so that the paper's muscle gain Kp = 1 has the static
///    torque gain of the paper's torque gain Kp = 500 N m/rad: both actuators get the same static
///    loop gain and differ only in their dynamics.
pub fn calibrate(p: &MuscleParams, pend: &PendulumParams, k_rel: f64) -> Result<Calibration> {
    calibrate_stiffness(p, pend, R_ANATOMY, k_rel)
}

/// Steps 2-3 of [`calibrate`] at the moment arm `r`. K is not monotonic in u0 (at the optimum it
/// comes mostly from the tendon and Hatze's length dependence), so u0 is scanned in steps of 0.01
/// over [`U0_RANGE`] for the first u0 with K >= `k_rel` m g h, and that crossing is bisected to
/// 1e-12 in u0; an error when no x0 of [`X0_ORDER`] reaches it.
pub fn calibrate_stiffness(
    p: &MuscleParams,
    pend: &PendulumParams,
    r: f64,
    k_rel: f64,
) -> Result<Calibration> {
    let k_grav = pend.m * pend.g * pend.h_cog;
    let target = k_rel * k_grav;
    let (u_lo, u_hi) = U0_RANGE;
    let n = ((u_hi - u_lo) / 0.01).round() as usize;
    let mut best = 0.0_f64;
    for &x0 in &X0_ORDER {
        let at = |u0: f64| calibration_at_x(p, pend, r, x0, u0);
        let mut prev = u_lo;
        for k in 0..=n {
            let u = (u_lo + 0.01 * k as f64).min(u_hi);
            let kk = at(u)?.stiffness;
            best = best.max(kk);
            if kk >= target {
                if k == 0 {
                    return at(u);
                }
                let (mut lo, mut hi) = (prev, u);
                while hi - lo > 1e-12 {
                    let mid = 0.5 * (lo + hi);
                    if at(mid)?.stiffness < target {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                return at(hi);
            }
            prev = u;
        }
    }
    Err(anyhow!(
        "at r = {r} m no u0 in {U0_RANGE:?} and x0 in {X0_ORDER:?} gives K = {k_rel} m g h (at most {:.3} m g h)",
        best / k_grav
    ))
}

/// The paper's controller for an actuator and mode: torque P 500 / PID 500, 50, 500; muscle P 1 /
/// PID 1, 0.3, 0.3 (Fig. 4 caption).
pub fn paper_controller(
    actuator: Actuator,
    mode: ControllerMode,
    delay: f64,
    cal: &Calibration,
) -> DelayPidParams {
    let (kp, ki, kd) = match actuator {
        Actuator::Torque => (500.0, 50.0, 500.0),
        Actuator::Muscles => (1.0, 0.3, 0.3),
    };
    DelayPidParams {
        delay,
        controller: mode,
        kp,
        ki,
        kd,
        u0: cal.u0,
        stim_gain: cal.stim_gain,
        anti_windup: match actuator {
            Actuator::Torque => AntiWindup::Off,
            Actuator::Muscles => AntiWindup::Stimulation,
        },
        ..DelayPidParams::default()
    }
}

/// The foot angle and its rate at `tt` inside the reference step whose midpoint is `t_mid`. The
/// ramp's slope is piecewise constant with its kink at t = 1 s on a step boundary (the step
/// divides 1 s), so within a step it is the slope of the step's interior: the right-hand side
/// stays smooth on every step (the stage at the step's end sees the left-hand limit).
fn foot(pp: &PendulumParams, tt: f64, t_mid: f64) -> (f64, f64) {
    match pp.perturbation {
        Perturbation::Ramp => (pp.alpha(tt), pp.alpha_dot(t_mid)),
        _ => (pp.alpha(tt), pp.alpha_dot(tt)),
    }
}

/// The delayed measurement of the reference: for every reference step [t_k, t_k + h] the cubic
/// Hermite interpolant of beta through its values at both ends and its one-sided derivatives
/// omega - dalpha/dt there (from inside the step, so the ramp's kink stays exact). Interpolation
/// error h^4 max|d4 beta/dt4| / 384 in the value and O(h^3) in the slope; the delay being a
/// whole number m of steps, the stage c of step j reads interval j - m at the same fraction c
/// (no time search, no ambiguity at the nodes). Before the first interval: the start value,
/// slope 0 (the delay_pid FMU's extension before start + delay).
struct HermiteDelay {
    /// Per step k: beta(t_k), beta(t_k + h), dbeta/dt(t_k+), dbeta/dt((t_k + h)-).
    steps: Vec<[f64; 4]>,
    m: usize,
    h: f64,
    x0: f64,
}

impl HermiteDelay {
    /// (value, slope) of the delayed signal at stage fraction `c` of step `j`.
    fn at(&self, j: usize, c: f64) -> (f64, f64) {
        if j < self.m {
            return (self.x0, 0.0);
        }
        let [a, b, da, db] = self.steps[j - self.m];
        let (s2, s3) = (c * c, c * c * c);
        let h = self.h;
        let x = (2.0 * s3 - 3.0 * s2 + 1.0) * a
            + (s3 - 2.0 * s2 + c) * h * da
            + (3.0 * s2 - 2.0 * s3) * b
            + (s3 - s2) * h * db;
        let dx = (6.0 * s2 - 6.0 * c) * (a - b) / h
            + (3.0 * s2 - 4.0 * c + 1.0) * da
            + (3.0 * s2 - 2.0 * c) * db;
        (x, dx)
    }
}

/// The monolithic reference of one run up to `t_end` with fixed Dormand-Prince steps `h`,
/// sampled every `every` steps. `h` must divide the feedback delay (and, for the ramp, 1 s) into
/// whole steps; E5 uses [`crate::experiments::e5::REFERENCE_STEP`].
///
/// One ODE for all continuous states: theta, omega, l_CE and gamma of both muscles, and the PID
/// integral. The delayed measurement x(t - delay) and its slope come from the reference's own
/// trajectory ([`HermiteDelay`]) and the foot motion is smooth on every step ([`foot`]), so the
/// scheme keeps its order on the smooth stretches: the result is the solution of the coupled
/// equations up to the integration error, with no coupling step.
pub fn reference(s: &Setup, t_end: f64, h: f64, every: usize) -> Result<Trace> {
    let pp = s.pendulum;
    let cp = s.controller;
    let mp = valid(&s.muscle)?;
    let muscles = s.actuator == Actuator::Muscles;
    let r = pp.r_moment;
    let beta0 = pp.theta_start - pp.alpha(0.0);
    let m_f = cp.delay / h;
    let m = m_f.round();
    if !(h > 0.0 && (m_f - m).abs() <= 1e-9 * m.max(1.0)) {
        return Err(anyhow!(
            "the reference step h = {h} s must divide the delay {} s into whole steps",
            cp.delay
        ));
    }
    // y = [theta, omega, l_CE flexor, gamma flexor, l_CE extensor, gamma extensor, integral of e]
    let mut y = [pp.theta_start, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    if muscles {
        y[2] = muscle::equilibrium_l_ce(&mp, cp.u0, pp.l_mtc0 - r * beta0)
            .map_err(|e| anyhow!("flexor: {e}"))?;
        y[3] = cp.u0;
        y[4] = muscle::equilibrium_l_ce(&mp, cp.u0, pp.l_mtc0 + r * beta0)
            .map_err(|e| anyhow!("extensor: {e}"))?;
        y[5] = cp.u0;
    }
    let n = (t_end / h).round() as usize;
    let every = every.max(1);
    let mut delay = HermiteDelay {
        steps: Vec::with_capacity(n),
        m: m as usize,
        h,
        x0: beta0,
    };
    let mut trace = Trace {
        t: Vec::with_capacity(n / every + 2),
        beta: Vec::with_capacity(n / every + 2),
        toppled_at: None,
    };
    trace.t.push(0.0);
    trace.beta.push(beta0);
    for k in 0..n {
        let t = k as f64 * h;
        let t_mid = t + 0.5 * h;
        let delay_ref = &delay;
        let mut f = |tt: f64, y: &[f64; 7], d: &mut [f64; 7]| {
            let (alpha, alpha_dot) = foot(&pp, tt, t_mid);
            let beta = y[0] - alpha;
            let beta_dot = y[1] - alpha_dot;
            let (yd, yd_dot) = delay_ref.at(k, (tt - t) / h);
            let e = cp.setpoint - yd;
            let e_dot = -yd_dot;
            let out = cp.output(e, y[6], e_dot);
            let tau = if muscles {
                let (uf, ue) = cp.stimulations(cp.stimulation(out));
                let (lf, vf) = (pp.l_mtc0 - r * beta, -r * beta_dot);
                let (le, ve) = (pp.l_mtc0 + r * beta, r * beta_dot);
                let of = muscle::evaluate(&mp, y[2], y[3], lf, vf);
                let oe = muscle::evaluate(&mp, y[4], y[5], le, ve);
                d[2] = of.v_ce;
                d[3] = muscle::gamma_dot(&mp, uf, y[3]);
                d[4] = oe.v_ce;
                d[5] = muscle::gamma_dot(&mp, ue, y[5]);
                r * (of.f_mtc - oe.f_mtc)
            } else {
                d[2] = 0.0;
                d[3] = 0.0;
                d[4] = 0.0;
                d[5] = 0.0;
                cp.torque(out)
            };
            d[0] = y[1];
            d[1] = pp.angular_acceleration(y[0], tau);
            // The integrand of I, under the delay_pid FMU's conditional integration.
            d[6] = if cp.controller == ControllerMode::Pid && !cp.integration_blocked(out, e) {
                e
            } else {
                0.0
            };
        };
        let (alpha_a, alpha_dot_a) = foot(&pp, t, t_mid);
        let (beta_a, beta_dot_a) = (y[0] - alpha_a, y[1] - alpha_dot_a);
        ode::dopri5_step(&mut f, t, &mut y, h);
        if y.iter().any(|v| !v.is_finite()) {
            return Err(anyhow!("the reference became non-finite at t = {}", t + h));
        }
        let (alpha_b, alpha_dot_b) = foot(&pp, t + h, t_mid);
        let beta = y[0] - alpha_b;
        delay
            .steps
            .push([beta_a, beta, beta_dot_a, y[1] - alpha_dot_b]);
        if (k + 1) % every == 0 {
            trace.t.push(t + h);
            trace.beta.push(beta);
        }
        if y[0].abs() > pp.topple_angle {
            trace.toppled_at = Some(t + h);
            trace.t.push(t + h);
            trace.beta.push(beta);
            break;
        }
    }
    Ok(trace)
}

/// The in-process co-simulation: controller, then the muscles, then the pendulum, each stepped
/// over the communication step `h` with the values of the others as the co-simulation moves them
/// (the same Gauss-Seidel order as `experiments/e5_*.json`), with the pendulum's MTC accelerations
/// passed to the muscles as the files connect `pendulum.a_MTC_*` to `*.a_MTC`.
pub fn in_process(s: &Setup, t_end: f64, h: f64, interpolate: bool) -> Result<Trace> {
    in_process_with(s, t_end, h, interpolate, true)
}

/// [`in_process`] with the choice of `accel`: true passes the MTC accelerations of the pendulum at
/// the start of each step to the muscles (second-order hold of l_MTC, first-order hold of v_MTC,
/// as the FMUs do with the connections `pendulum.a_MTC_* -> *.a_MTC`); false holds v_MTC.
pub fn in_process_with(
    s: &Setup,
    t_end: f64,
    h: f64,
    interpolate: bool,
    accel: bool,
) -> Result<Trace> {
    let pp = s.pendulum;
    let muscles = s.actuator == Actuator::Muscles;
    let mut pend = Pendulum::new(pp).map_err(|e| anyhow!(e))?;
    let o0 = pend.outputs(0.0);
    let mut ctrl = DelayPid::new(s.controller, 0.0, o0.beta).map_err(|e| anyhow!(e))?;
    let mut flex = Muscle::equilibrium(s.muscle, s.controller.u0, o0.l_mtc_flexor)
        .map_err(|e| anyhow!("flexor: {e}"))?;
    let mut ext = Muscle::equilibrium(s.muscle, s.controller.u0, o0.l_mtc_extensor)
        .map_err(|e| anyhow!("extensor: {e}"))?;
    let n = ((t_end / h) - 1e-9).ceil() as usize;
    let mut trace = Trace {
        t: Vec::with_capacity(n + 1),
        beta: Vec::with_capacity(n + 1),
        toppled_at: None,
    };
    trace.t.push(0.0);
    trace.beta.push(o0.beta);
    let mut po = o0;
    let (mut f_flex, mut f_ext) = (0.0, 0.0);
    if muscles {
        f_flex = flex
            .outputs(&MuscleInputs {
                u: s.controller.u0,
                l_mtc: po.l_mtc_flexor,
                v_mtc: po.v_mtc_flexor,
            })
            .f_mtc;
        f_ext = ext
            .outputs(&MuscleInputs {
                u: s.controller.u0,
                l_mtc: po.l_mtc_extensor,
                v_mtc: po.v_mtc_extensor,
            })
            .f_mtc;
    }
    let mut u_prev = PendulumInputs {
        tau: 0.0,
        f_flexor: f_flex,
        f_extensor: f_ext,
    };
    let mut u_prev_stim = (s.controller.u0, s.controller.u0);
    for k in 0..n {
        let t = k as f64 * h;
        ctrl.set_inputs(t, po.beta, 0.0).map_err(|e| anyhow!(e))?;
        ctrl.step(t, h).map_err(|e| anyhow!(e))?;
        let co = ctrl.outputs(t + h);
        let mut tau = 0.0;
        if muscles {
            let fi = MuscleInputs {
                u: co.u_flexor,
                l_mtc: po.l_mtc_flexor,
                v_mtc: po.v_mtc_flexor,
            };
            let ei = MuscleInputs {
                u: co.u_extensor,
                l_mtc: po.l_mtc_extensor,
                v_mtc: po.v_mtc_extensor,
            };
            // u(t + h) is known (the controller stepped first): with `interpolate` it moves
            // linearly from its value at t, as the muscle FMU does with `interpolate_u`.
            let (uf0, ue0) = if interpolate {
                u_prev_stim
            } else {
                (fi.u, ei.u)
            };
            // MTC accelerations at t (the forces at t are those of the previous step's end).
            let a_ext = if accel {
                pp.r_moment * pend.beta_ddot(t, &u_prev)
            } else {
                0.0
            };
            flex.step_accel(fi, uf0, -a_ext, h)
                .map_err(|e| anyhow!("flexor at t = {t}: {e}"))?;
            ext.step_accel(ei, ue0, a_ext, h)
                .map_err(|e| anyhow!("extensor at t = {t}: {e}"))?;
            u_prev_stim = (fi.u, ei.u);
            f_flex = flex.outputs(&fi.advanced_accel(h, -a_ext)).f_mtc;
            f_ext = ext.outputs(&ei.advanced_accel(h, a_ext)).f_mtc;
        } else {
            tau = co.tau;
        }
        let u_now = PendulumInputs {
            tau,
            f_flexor: f_flex,
            f_extensor: f_ext,
        };
        // The actuators have already stepped to t + h: with `interpolate` the joint torque moves
        // linearly from its value at t to its value at t + h over the pendulum's step.
        let u0 = if interpolate { u_prev } else { u_now };
        pend.step_interpolated(&u0, &u_now, t, h)
            .map_err(|e| anyhow!(e))?;
        u_prev = u_now;
        po = pend.outputs(t + h);
        trace.t.push(t + h);
        trace.beta.push(po.beta);
        if po.toppled {
            trace.toppled_at = Some(t + h);
            break;
        }
    }
    Ok(trace)
}

/// The stance setup of E5 for an actuator, controller mode and perturbation, with the calibration.
pub fn e5_setup(
    actuator: Actuator,
    mode: ControllerMode,
    perturbation: Perturbation,
    cal: &Calibration,
) -> Setup {
    let pendulum = PendulumParams {
        perturbation,
        r_moment: cal.r_moment,
        l_mtc0: cal.l_mtc0,
        ..PendulumParams::default()
    };
    Setup {
        actuator,
        pendulum,
        controller: paper_controller(actuator, mode, 0.1, cal),
        muscle: MuscleParams::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn max_diff_deg(a: &Trace, b: &Trace) -> f64 {
        // Compare at the common sample times (a toppled run ends with an off-grid sample).
        let n = a.beta.len().min(b.beta.len());
        (0..n)
            .filter(|&k| (a.t[k] - b.t[k]).abs() < 1e-9)
            .map(|k| (a.beta[k] - b.beta[k]).abs())
            .fold(0.0, f64::max)
            .to_degrees()
    }

    /// The reference is tight: at the E5 step it moves by less than 1e-6 deg when the step is
    /// halved (muscle P with the ramp: kink of the foot at 1 s and of the delayed signal at 1.1 s;
    /// torque PID with the 1 Hz sine: the derivative of the delayed signal).
    #[test]
    fn reference_converges_to_below_1e_6_deg() {
        let cal = crate::experiments::e5::calibration().unwrap_or_else(|e| panic!("{e}"));
        let h = crate::experiments::e5::REFERENCE_STEP;
        let every = (1e-3 / h).round() as usize;
        for (act, mode, pert) in [
            (Actuator::Muscles, ControllerMode::P, Perturbation::Ramp),
            (Actuator::Torque, ControllerMode::Pid, Perturbation::Sine1Hz),
        ] {
            let s = e5_setup(act, mode, pert, &cal);
            let a = reference(&s, 3.0, h, every).unwrap_or_else(|e| panic!("{e}"));
            let b = reference(&s, 3.0, h / 2.0, 2 * every).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(a.beta.len(), 3001);
            let d = max_diff_deg(&a, &b);
            assert!(
                d < 1e-6,
                "{act:?} {mode:?} {pert:?}: {d:e} deg between h and h/2"
            );
            assert!(
                a.peak_abs().to_degrees() > 0.5,
                "the perturbation moved the pendulum"
            );
        }
    }

    /// The delayed signal of the reference is exact for a cubic (Hermite interpolation), with the
    /// start value before the first step.
    #[test]
    fn hermite_delay_is_exact_for_cubics() {
        let h = 0.01;
        let x = |t: f64| 1.0 + 2.0 * t - 3.0 * t * t + 0.5 * t * t * t;
        let dx = |t: f64| 2.0 - 6.0 * t + 1.5 * t * t;
        let steps = (0..10).map(|k| {
            let (a, b) = (k as f64 * h, (k + 1) as f64 * h);
            [x(a), x(b), dx(a), dx(b)]
        });
        let d = HermiteDelay {
            steps: steps.collect(),
            m: 3,
            h,
            x0: 7.0,
        };
        assert_eq!(d.at(2, 0.5), (7.0, 0.0));
        for j in 3..13 {
            for c in [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0] {
                let t = (j - 3) as f64 * h + c * h;
                let (v, s) = d.at(j, c);
                assert!((v - x(t)).abs() < 1e-14, "{v} vs {}", x(t));
                assert!((s - dx(t)).abs() < 1e-12, "{s} vs {}", dx(t));
            }
        }
    }

    #[test]
    fn reference_refuses_a_step_that_does_not_divide_the_delay() {
        let cal = crate::experiments::e5::calibration().unwrap_or_else(|e| panic!("{e}"));
        let s = e5_setup(
            Actuator::Torque,
            ControllerMode::P,
            Perturbation::Ramp,
            &cal,
        );
        assert!(reference(&s, 0.1, 3e-4, 1).is_err());
    }
}
