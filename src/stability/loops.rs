//! The linearized stance loops of section 2.5 as linear DDEs x'(t) = A0 x(t) + sum_k A_k
//! x(t - tau_k), at the upright (theta = omega = 0, alpha = 0, so beta = theta):
//!
//! - pendulum (P3) with sin(theta) ~ theta: J omega' = m g h_COG theta + tau_total;
//! - controller (D2)-(D4) on e = -beta(t - delay): out = Kp e + Ki I + Kd e_dot, I' = e (the
//!   anti-windup (D6) and the clamps (D7) are inactive at the upright), with e_dot linearized as
//!   the law forms it ([`Derivative`]);
//! - torque generator: tau_total = out;
//! - muscle pair: (P4) tau_total = r (F_flexor - F_extensor) with the geometry (P6)
//!   l_MTC = l_MTC0 -+ r beta, v_MTC = -+ r beta_dot (flexor, extensor), the stimulations (D7)
//!   u = u0 +- stim_gain out, Hatze (M11) gamma' = m (u - gamma), and each muscle's
//!   l_CE' = v_CE and F_MTC linearized on a chosen branch ([`super::muscle_lin`]) at its static
//!   equilibrium (M13) at u0 and l_MTC0.
//!
//! States: torque [theta, omega, (I)]; muscles [theta, omega, l_CE,f, gamma_f, l_CE,e,
//! gamma_e, (I)]. I is present for the PID with Ki != 0 (with Ki = 0 it would only add a root
//! at 0 that the output never sees).

use super::dde::LinearDde;
use super::muscle_lin::{self, MuscleJacobian, MusclePoint, GAMMA, L_CE, L_MTC, V_MTC};
use super::Derivative;
use anyhow::{anyhow, Result};
use hill_physics::delay_pid::{ControllerMode, DelayPidParams};
use hill_physics::muscle::{equilibrium_l_ce, Branch, MuscleParams, ValidParams};
use hill_physics::pendulum::PendulumParams;
use nalgebra::{DMatrix, DVector};

const THETA: usize = 0;
const OMEGA: usize = 1;

/// The linearized controller output: out(t) = ki I(t) + sum over `terms` (tau, g_theta, g_omega)
/// of g_theta theta(t - tau) + g_omega omega(t - tau).
#[derive(Debug, Clone, PartialEq)]
pub struct Feedback {
    /// Whether the integral state is present (PID with Ki != 0), and Ki.
    pub integral: Option<f64>,
    /// (tau, g_theta, g_omega).
    pub terms: Vec<(f64, f64, f64)>,
}

/// The law (D2)-(D4) linearized at the upright with setpoint 0: e = -theta(t - d);
/// e_dot = -omega(t - d) ([`Derivative::Exact`]) or -(theta(t - d) - theta(t - d - h)) / h
/// ([`Derivative::BackwardDifference`], the FMU's slope of the segment ending at the query time).
pub fn feedback(c: &DelayPidParams, derivative: Derivative) -> Result<Feedback> {
    let d = c.delay;
    if !(d.is_finite() && d >= 0.0) {
        return Err(anyhow!("delay = {d} s must be finite and >= 0"));
    }
    Ok(match c.controller {
        ControllerMode::None => Feedback {
            integral: None,
            terms: Vec::new(),
        },
        ControllerMode::P => Feedback {
            integral: None,
            terms: vec![(d, -c.kp, 0.0)],
        },
        ControllerMode::Pid => {
            let integral = (c.ki != 0.0).then_some(c.ki);
            let terms = match derivative {
                Derivative::Exact => vec![(d, -c.kp, -c.kd)],
                Derivative::BackwardDifference { step } => {
                    if !(step.is_finite() && step > 0.0) {
                        return Err(anyhow!("difference step {step} s must be > 0"));
                    }
                    vec![(d, -c.kp - c.kd / step, 0.0), (d + step, c.kd / step, 0.0)]
                }
            };
            Feedback { integral, terms }
        }
    })
}

/// What the controller measures as beta, linear in the plant's states x: beta = value x, and,
/// for the exact derivative law, beta_dot = rate x.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    pub value: DVector<f64>,
    pub rate: Option<DVector<f64>>,
}

impl Measurement {
    /// beta = theta, beta_dot = omega (the loops of this module: the states start with theta,
    /// omega).
    pub fn theta(n: usize) -> Self {
        let unit = |k: usize| DVector::from_fn(n, |i, _| if i == k { 1.0 } else { 0.0 });
        Self {
            value: unit(THETA),
            rate: Some(unit(OMEGA)),
        }
    }
}

/// Closes the loop: `plant` (the open-loop Jacobian of the n_p physical states) with the
/// controller output entering through the column `input`: x' = plant x + input out, the
/// controller reading beta as `measure` says, plus the integral state I' = -beta(t - delay)
/// appended when present.
pub fn close(
    plant: DMatrix<f64>,
    input: DVector<f64>,
    measure: &Measurement,
    fb: &Feedback,
    delay: f64,
) -> Result<LinearDde> {
    let np = plant.nrows();
    if plant.ncols() != np || input.len() != np || measure.value.len() != np {
        return Err(anyhow!(
            "the plant ({} x {}), its input ({}) and the measurement ({}) differ in size",
            plant.nrows(),
            plant.ncols(),
            input.len(),
            measure.value.len()
        ));
    }
    let n = np + usize::from(fb.integral.is_some());
    let mut a0 = DMatrix::<f64>::zeros(n, n);
    a0.view_mut((0, 0), (np, np)).copy_from(&plant);
    let mut b = DVector::<f64>::zeros(n);
    b.rows_mut(0, np).copy_from(&input);
    if let Some(ki) = fb.integral {
        for r in 0..n {
            a0[(r, np)] += b[r] * ki;
        }
    }
    let mut dde = LinearDde::new(a0);
    // The entries of the measurement's non-zero columns are assigned gain * c (so the loops of
    // this module, whose measurement is a unit row, get exactly the gains, signed zeros
    // included, as before the measurement was a row).
    let place = |row: &mut DMatrix<f64>, r: usize, of: &DVector<f64>, gain: f64| {
        for (k, &c) in of.iter().enumerate() {
            if c != 0.0 {
                row[(r, k)] = if row[(r, k)] == 0.0 {
                    gain * c
                } else {
                    row[(r, k)] + gain * c
                };
            }
        }
    };
    if fb.integral.is_some() {
        let mut ai = DMatrix::<f64>::zeros(n, n);
        place(&mut ai, np, &measure.value, -1.0);
        dde.add_delayed(delay, ai)?;
    }
    for &(tau, g_theta, g_omega) in &fb.terms {
        let mut g = DMatrix::<f64>::zeros(1, n);
        place(&mut g, 0, &measure.value, g_theta);
        match &measure.rate {
            Some(rate) => place(&mut g, 0, rate, g_omega),
            None if g_omega != 0.0 => {
                return Err(anyhow!(
                    "the exact derivative law needs the rate of the measurement"
                ))
            }
            None => {}
        }
        dde.add_delayed(tau, &b * g)?;
    }
    Ok(dde)
}

/// The torque loop: states [theta, omega, (I)], J omega' = m g h theta + out.
pub fn torque_dde(
    p: &PendulumParams,
    c: &DelayPidParams,
    derivative: Derivative,
) -> Result<LinearDde> {
    let fb = feedback(c, derivative)?;
    let mgh = p.m * p.g * p.h_cog;
    let plant = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, mgh / p.j, 0.0]);
    let input = DVector::from_column_slice(&[0.0, 1.0 / p.j]);
    close(plant, input, &Measurement::theta(2), &fb, c.delay)
}

/// The upright operating point of both muscles: l_MTC = l_MTC0, v_MTC = 0, gamma = u0 and l_CE of
/// the static equilibrium (M13) (the same for flexor and extensor).
pub fn upright_point(m: &ValidParams, p: &PendulumParams, u0: f64) -> Result<MusclePoint> {
    let l_ce =
        equilibrium_l_ce(m, u0, p.l_mtc0).map_err(|e| anyhow!("upright equilibrium: {e}"))?;
    Ok(MusclePoint {
        l_ce,
        gamma: u0,
        l_mtc: p.l_mtc0,
        v_mtc: 0.0,
    })
}

/// The muscle loop with the flexor linearized on `flexor` and the extensor on `extensor` (each
/// muscle's one-sided Jacobian at the upright, [`muscle_lin::jacobian`]).
/// States [theta, omega, l_CE,f, gamma_f, l_CE,e, gamma_e, (I)].
pub fn muscle_dde(
    p: &PendulumParams,
    m: &MuscleParams,
    c: &DelayPidParams,
    derivative: Derivative,
    flexor: Branch,
    extensor: Branch,
) -> Result<LinearDde> {
    let mp = m.validate().map_err(|e| anyhow!("{e}"))?;
    let pt = upright_point(&mp, p, c.u0)?;
    let jf = muscle_lin::jacobian(&mp, &pt, flexor);
    let je = muscle_lin::jacobian(&mp, &pt, extensor);
    let fb = feedback(c, derivative)?;
    let (r, j) = (p.r_moment, p.j);
    let mgh = p.m * p.g * p.h_cog;
    let mut a = DMatrix::<f64>::zeros(6, 6);
    // (P6): d l_MTC / d theta = d v_MTC / d omega = -r (flexor), +r (extensor).
    let place = |a: &mut DMatrix<f64>, jm: &MuscleJacobian, sgn: f64, lc: usize| {
        // l_CE' = v_CE
        a[(lc, THETA)] = jm.dv[L_MTC] * sgn * r;
        a[(lc, OMEGA)] = jm.dv[V_MTC] * sgn * r;
        a[(lc, lc)] = jm.dv[L_CE];
        a[(lc, lc + 1)] = jm.dv[GAMMA];
        // omega' += (torque sign) r F_MTC / J, torque +r F_flexor, -r F_extensor (P4)
        let t = -sgn * r / j;
        a[(OMEGA, THETA)] += t * jm.df[L_MTC] * sgn * r;
        a[(OMEGA, OMEGA)] += t * jm.df[V_MTC] * sgn * r;
        a[(OMEGA, lc)] = t * jm.df[L_CE];
        a[(OMEGA, lc + 1)] = t * jm.df[GAMMA];
        // gamma' = m (u - gamma) (M11)
        a[(lc + 1, lc + 1)] = -mp.hatze_m;
    };
    a[(THETA, OMEGA)] = 1.0;
    a[(OMEGA, THETA)] = mgh / j;
    place(&mut a, &jf, -1.0, 2);
    place(&mut a, &je, 1.0, 4);
    // (D7): u_flexor = u0 + stim_gain out, u_extensor = u0 - stim_gain out.
    let mut input = DVector::<f64>::zeros(6);
    input[3] = mp.hatze_m * c.stim_gain;
    input[5] = -mp.hatze_m * c.stim_gain;
    close(a, input, &Measurement::theta(6), &fb, c.delay)
}
