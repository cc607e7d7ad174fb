//! The muscle-tendon unit with its state (l_CE, gamma) and the step over one communication
//! step: the ODE dl_CE/dt = v_CE (the force balance, [`solve_v_ce`]) and dgamma/dt (Hatze,
//! [`gamma_dot`]), integrated with error-controlled Dormand-Prince substeps
//! ([`ode::integrate_adaptive`]), and the outputs at a state ([`evaluate`]).

use super::activation::{gamma_dot, q_hatze};
use super::equilibrium::equilibrium_l_ce;
use super::forces::{f_ce_hill, f_sde, hill_concentric, hill_eccentric, LengthForces};
use super::trial::{self, StateRange};
use super::v_ce::{solve_v_ce, Branch, VceFlag};
use super::{MuscleError, MuscleParams, ValidParams};
use crate::ode::{self, Tolerance};
use serde::{Deserialize, Serialize};

/// Inputs of the muscle at a communication point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MuscleInputs {
    /// u: neural stimulation in [0, 1] (1).
    pub u: f64,
    /// l_MTC: muscle-tendon unit length (m).
    pub l_mtc: f64,
    /// v_MTC: muscle-tendon unit velocity (m/s, negative = shortening).
    pub v_mtc: f64,
}

impl MuscleInputs {
    /// u in [0, 1]; l_MTC finite and > 0; v_MTC finite.
    pub fn validate(&self) -> Result<(), MuscleError> {
        if !self.u.is_finite() || !(0.0..=1.0).contains(&self.u) {
            return Err(MuscleError::InvalidInput {
                name: "u",
                value: self.u,
                expected: "finite, in [0, 1]",
            });
        }
        if !self.l_mtc.is_finite() || self.l_mtc <= 0.0 {
            return Err(MuscleError::InvalidInput {
                name: "l_MTC",
                value: self.l_mtc,
                expected: "finite, > 0 m",
            });
        }
        if !self.v_mtc.is_finite() {
            return Err(MuscleError::InvalidInput {
                name: "v_MTC",
                value: self.v_mtc,
                expected: "finite",
            });
        }
        Ok(())
    }

    /// The inputs `tau` seconds after the communication point under the step's input model:
    /// l_MTC + v_MTC tau, with u and v_MTC held.
    pub fn advanced(&self, tau: f64) -> Self {
        Self {
            l_mtc: self.l_mtc + self.v_mtc * tau,
            ..*self
        }
    }

    /// The inputs `tau` seconds after the communication point under a second-order hold of the
    /// kinematics with the MTC acceleration `a_mtc` (m/s^2): l_MTC + v_MTC tau + a_MTC tau^2 / 2 and
    /// v_MTC + a_MTC tau, u held. With `a_mtc = 0` this is [`MuscleInputs::advanced`].
    pub fn advanced_accel(&self, tau: f64, a_mtc: f64) -> Self {
        if a_mtc == 0.0 {
            return self.advanced(tau);
        }
        Self {
            l_mtc: self.l_mtc + self.v_mtc * tau + 0.5 * a_mtc * tau * tau,
            v_mtc: self.v_mtc + a_mtc * tau,
            ..*self
        }
    }
}

/// State of the muscle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MuscleState {
    /// l_CE: contractile element length (m).
    pub l_ce: f64,
    /// gamma: Hatze activation state (normalised Ca2+ concentration, 1).
    pub gamma: f64,
}

/// Counts of flagged v_CE solutions ([`VceFlag::is_event`]) met in right-hand-side evaluations
/// of [`Muscle::step`] (including trial stages of rejected substeps). Compare before and after a
/// step to log them.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MuscleEvents {
    /// Solutions with a negative discriminant ([`VceFlag::NegativeDiscriminant`]).
    pub negative_discriminant: u64,
    /// Degenerate quadratics ([`VceFlag::Degenerate`]).
    pub degenerate: u64,
    /// Branch mismatches ([`VceFlag::BranchMismatch`]).
    pub branch_mismatch: u64,
    /// The most recent negative discriminant (0 if none yet).
    pub last_discriminant: f64,
    /// Evaluations at a trial state outside the physical range, inside its trial neighbourhood
    /// ([`super::trial`]; Model Exchange only: the co-simulation step never evaluates one).
    pub trial_states: u64,
}

impl MuscleEvents {
    /// Count `flag` if it is one ([`VceFlag::is_event`]).
    pub fn record(&mut self, flag: VceFlag) {
        match flag {
            VceFlag::NegativeDiscriminant { discriminant } => {
                self.negative_discriminant += 1;
                self.last_discriminant = discriminant;
            }
            VceFlag::Degenerate => self.degenerate += 1,
            VceFlag::BranchMismatch => self.branch_mismatch += 1,
            VceFlag::Quadratic | VceFlag::Linear => {}
        }
    }

    /// Total number of events.
    pub fn total(&self) -> u64 {
        self.negative_discriminant + self.degenerate + self.branch_mismatch + self.trial_states
    }
}

/// Everything the muscle puts out at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MuscleOutputs {
    /// F_MTC = F_SEE + F_SDE (N).
    pub f_mtc: f64,
    /// l_CE (m).
    pub l_ce: f64,
    /// v_CE (m/s, negative = shortening).
    pub v_ce: f64,
    /// q: Hatze activation (1).
    pub q: f64,
    /// gamma: Hatze activation state (1).
    pub gamma: f64,
    /// F_SEE (N).
    pub f_see: f64,
    /// F_PEE (N).
    pub f_pee: f64,
    /// F_CE (N).
    pub f_ce: f64,
    /// F_SDE (N).
    pub f_sde: f64,
    /// F_isom (1).
    pub f_isom: f64,
    /// l_SEE (m).
    pub l_see: f64,
    /// Branch of the force-velocity relation.
    pub branch: Branch,
    /// How v_CE was solved.
    pub flag: VceFlag,
}

/// Everything at state (`l_ce`, `gamma`) for the MTC kinematics `l_mtc`, `v_mtc`: the
/// activation q, the element forces, v_CE from the force balance and F_MTC = F_SEE + F_SDE.
pub fn evaluate(p: &ValidParams, l_ce: f64, gamma: f64, l_mtc: f64, v_mtc: f64) -> MuscleOutputs {
    let q = q_hatze(p, gamma, l_ce);
    let lf = LengthForces::new(p, l_ce, l_mtc);
    let sol = solve_v_ce(p, l_ce, q, &lf, v_mtc);
    evaluate_from(p, l_ce, gamma, v_mtc, q, &lf, &sol)
}

/// The rest of [`evaluate`] from its activation, length forces and v_CE solution.
fn evaluate_from(
    p: &ValidParams,
    l_ce: f64,
    gamma: f64,
    v_mtc: f64,
    q: f64,
    lf: &LengthForces,
    sol: &super::v_ce::VceSolution,
) -> MuscleOutputs {
    let hill = match sol.branch {
        Branch::Concentric => hill_concentric(p, l_ce, q, lf.f_isom),
        Branch::Eccentric => hill_eccentric(p, l_ce, q, lf.f_isom),
    };
    let fc = f_ce_hill(p, hill, q, lf.f_isom, sol.v_ce);
    let fd = f_sde(p, fc, lf.f_pee, v_mtc, sol.v_ce);
    MuscleOutputs {
        f_mtc: lf.f_see + fd,
        l_ce,
        v_ce: sol.v_ce,
        q,
        gamma,
        f_see: lf.f_see,
        f_pee: lf.f_pee,
        f_ce: fc,
        f_sde: fd,
        f_isom: lf.f_isom,
        l_see: lf.l_see,
        branch: sol.branch,
        flag: sol.flag,
    }
}

/// The last right-hand-side evaluation of a step: its arguments (bits of l_CE, gamma, l_MTC,
/// v_MTC) and its activation, length forces and v_CE solution. When the step's last stage was
/// evaluated at the step's end (the Dormand-Prince FSAL point: the new state and the kinematics at
/// t + h), [`Muscle::outputs`] at the end takes these instead of evaluating them again, bit for bit
/// the same numbers. Derived data, not state: not serialized, and two memos compare equal.
#[derive(Debug, Clone, Copy, Default)]
struct Memo(Option<([u64; 4], f64, LengthForces, super::v_ce::VceSolution)>);

impl PartialEq for Memo {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// The muscle-tendon unit with its state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Muscle {
    /// The parameters, validated (serialized as [`MuscleParams`]; deserializing validates).
    pub p: ValidParams,
    /// The state.
    pub s: MuscleState,
    /// Tolerance of the error-controlled substeps of [`Muscle::step`].
    pub tol: Tolerance,
    /// Numerical events met so far.
    pub events: MuscleEvents,
    /// Last accepted substep of the integrator (0 = none yet).
    h_last: f64,
    #[serde(skip)]
    memo: Memo,
}

/// What [`Muscle::step_accel`] changes (state, event counts, substep size, memo), taken by
/// [`Muscle::mark`] and put back by [`Muscle::rewind`]: a rollback that copies these few values
/// instead of cloning the whole muscle with its parameters.
#[derive(Debug, Clone, Copy)]
pub struct StepMark {
    s: MuscleState,
    events: MuscleEvents,
    h_last: f64,
    memo: Memo,
}

impl Muscle {
    /// The part of the muscle a step changes, for [`Muscle::rewind`].
    pub fn mark(&self) -> StepMark {
        StepMark {
            s: self.s,
            events: self.events,
            h_last: self.h_last,
            memo: self.memo,
        }
    }

    /// Back to the state of `mark` (taken from this muscle; the parameters and tolerance are
    /// not part of it).
    pub fn rewind(&mut self, mark: StepMark) {
        self.s = mark.s;
        self.events = mark.events;
        self.h_last = mark.h_last;
        self.memo = mark.memo;
    }

    /// A muscle in a user-given state (parameters and state validated).
    pub fn new(p: MuscleParams, l_ce: f64, gamma: f64) -> Result<Self, MuscleError> {
        Self::from_valid(p.validate()?, l_ce, gamma)
    }

    /// [`Muscle::new`] with the parameters validated already.
    fn from_valid(p: ValidParams, l_ce: f64, gamma: f64) -> Result<Self, MuscleError> {
        let m = Self {
            p,
            s: MuscleState { l_ce, gamma },
            tol: Tolerance::default(),
            events: MuscleEvents::default(),
            h_last: 0.0,
            memo: Memo::default(),
        };
        m.check_state(&m.s)?;
        Ok(m)
    }

    /// Initialization by static equilibrium (Haeufle 2014 at rest): gamma = u and l_CE from
    /// [`equilibrium_l_ce`], so that F_SEE(l_MTC - l_CE) = q(gamma, l_CE) F_max F_isom(l_CE) + F_PEE(l_CE).
    pub fn equilibrium(p: MuscleParams, u: f64, l_mtc: f64) -> Result<Self, MuscleError> {
        MuscleInputs {
            u,
            l_mtc,
            v_mtc: 0.0,
        }
        .validate()?;
        let p = p.validate()?;
        let l_ce = equilibrium_l_ce(&p, u, l_mtc)?;
        Self::from_valid(p, l_ce, u)
    }

    fn check_state(&self, s: &MuscleState) -> Result<(), MuscleError> {
        check_state(&self.p, s)
    }

    /// The state check of [`Muscle::checked_outputs`] (l_CE in (0, k l_CE,opt), gamma finite).
    pub fn check_valid_state(&self) -> Result<(), MuscleError> {
        self.check_state(&self.s)
    }

    /// Advance by one communication step `h` (s) with error-controlled Dormand-Prince substeps
    /// ([`ode::integrate_adaptive`] with `self.tol`).
    ///
    /// Input model: `inputs` are the values at the start of the step; u and v_MTC are held and
    /// l_MTC moves linearly with slope v_MTC: l_MTC(t0 + tau) = l_MTC + v_MTC tau (first-order
    /// hold, consistent with v_MTC = dl_MTC/dt). After the step the kinematics are
    /// `inputs.advanced(h)`; pass that to [`Muscle::outputs`].
    ///
    /// On error the state is unchanged. `h == 0` does nothing.
    pub fn step(&mut self, inputs: MuscleInputs, h: f64) -> Result<(), MuscleError> {
        self.step_with_u_start(inputs, inputs.u, h)
    }

    /// [`Muscle::step`] with the stimulation moving linearly from `u_start` at the start of the
    /// step to `inputs.u` at its end (first-order hold of u). For a Gauss-Seidel master that steps
    /// the controller first, `inputs.u` is the value at the end of the step; holding it over the
    /// whole step would advance the stimulation by half a step.
    pub fn step_with_u_start(
        &mut self,
        inputs: MuscleInputs,
        u_start: f64,
        h: f64,
    ) -> Result<(), MuscleError> {
        self.step_accel(inputs, u_start, 0.0, h)
    }

    /// [`Muscle::step_with_u_start`] with a second-order hold of the MTC kinematics: over the step
    /// l_MTC(t0 + tau) = l_MTC + v_MTC tau + a_MTC tau^2 / 2 and v_MTC(t0 + tau) = v_MTC + a_MTC tau
    /// ([`MuscleInputs::advanced_accel`]), with `a_mtc` the MTC acceleration at the start of the
    /// step (m/s^2; the pendulum puts it out). The serial damper force depends on v_MTC directly,
    /// so holding v_MTC (a_MTC = 0) makes the force lag by O(h); with a_MTC the lag is O(h^2).
    pub fn step_accel(
        &mut self,
        inputs: MuscleInputs,
        u_start: f64,
        a_mtc: f64,
        h: f64,
    ) -> Result<(), MuscleError> {
        if !a_mtc.is_finite() {
            return Err(MuscleError::InvalidInput {
                name: "a_MTC",
                value: a_mtc,
                expected: "finite",
            });
        }
        inputs.validate()?;
        MuscleInputs {
            u: u_start,
            ..inputs
        }
        .validate()?;
        if !h.is_finite() || h < 0.0 {
            return Err(MuscleError::InvalidInput {
                name: "communicationStepSize",
                value: h,
                expected: "finite, >= 0 s",
            });
        }
        self.check_state(&self.s)?;
        if h == 0.0 {
            return Ok(());
        }
        let p = self.p;
        let mut events = self.events;
        let mut failure: Option<MuscleError> = None;
        let mut y = [self.s.l_ce, self.s.gamma];
        let mut h_last = if self.h_last > 0.0 { self.h_last } else { h };
        let mut last = Memo::default();
        let result = {
            let mut f = |t: f64, y: &[f64; 2], d: &mut [f64; 2]| {
                let s = MuscleState {
                    l_ce: y[0],
                    gamma: y[1],
                };
                if let Err(e) = check_state(&p, &s) {
                    failure = Some(e);
                    *d = [f64::NAN; 2];
                    return;
                }
                let q = q_hatze(&p, s.gamma, s.l_ce);
                let k = inputs.advanced_accel(t, a_mtc);
                let lf = LengthForces::new(&p, s.l_ce, k.l_mtc);
                let sol = solve_v_ce(&p, s.l_ce, q, &lf, k.v_mtc);
                // Only a stage at the step's end can be the FSAL point the outputs need.
                if t == h {
                    last = Memo(Some((
                        [
                            s.l_ce.to_bits(),
                            s.gamma.to_bits(),
                            k.l_mtc.to_bits(),
                            k.v_mtc.to_bits(),
                        ],
                        q,
                        lf,
                        sol,
                    )));
                }
                events.record(sol.flag);
                d[0] = sol.v_ce;
                d[1] = gamma_dot(&p, u_start + (inputs.u - u_start) * (t / h), s.gamma);
            };
            ode::integrate_adaptive(&mut f, 0.0, h, &mut y, &self.tol, &mut h_last)
        };
        if let Err(e) = result {
            return Err(failure.unwrap_or(MuscleError::Integration(e)));
        }
        let s = MuscleState {
            l_ce: y[0],
            gamma: y[1],
        };
        self.check_state(&s)?;
        self.s = s;
        self.events = events;
        self.h_last = h_last;
        self.memo = last;
        Ok(())
    }

    /// Outputs in the current state for the MTC kinematics in `inputs` (only l_MTC and v_MTC are
    /// used; pass the kinematics valid now, e.g. `inputs.advanced(h)` after a step). Finite for
    /// valid inputs and state; see [`Muscle::checked_outputs`].
    pub fn outputs(&self, inputs: &MuscleInputs) -> MuscleOutputs {
        if let Memo(Some((key, q, lf, sol))) = &self.memo {
            let now = [
                self.s.l_ce.to_bits(),
                self.s.gamma.to_bits(),
                inputs.l_mtc.to_bits(),
                inputs.v_mtc.to_bits(),
            ];
            if *key == now {
                return evaluate_from(
                    &self.p,
                    self.s.l_ce,
                    self.s.gamma,
                    inputs.v_mtc,
                    *q,
                    lf,
                    sol,
                );
            }
        }
        evaluate(
            &self.p,
            self.s.l_ce,
            self.s.gamma,
            inputs.l_mtc,
            inputs.v_mtc,
        )
    }

    /// [`Muscle::outputs`] after validating inputs and state, and checking that every output is finite.
    pub fn checked_outputs(&self, inputs: &MuscleInputs) -> Result<MuscleOutputs, MuscleError> {
        inputs.validate()?;
        self.check_state(&self.s)?;
        finite_outputs(self.outputs(inputs))
    }

    /// [`Muscle::checked_outputs`] for a state that may be a solver's trial state
    /// ([`trial::classify`]): a state outside the physical range but inside its trial
    /// neighbourhood evaluates (the laws are continuous there; the state is not altered), and
    /// the range is returned with the outputs for the caller to count; a state beyond it, or
    /// non-finite, is [`MuscleError::OutsideTrialRange`].
    pub fn trial_outputs(
        &self,
        inputs: &MuscleInputs,
    ) -> Result<(MuscleOutputs, StateRange), MuscleError> {
        inputs.validate()?;
        let range = trial::classify(&self.p, &self.s)?;
        Ok((finite_outputs(self.outputs(inputs))?, range))
    }

    /// The state check of a restored FMU state: within the trial neighbourhood
    /// ([`trial::classify`]), since a Model Exchange instance may be saved at a trial state.
    pub fn check_trial_state(&self) -> Result<StateRange, MuscleError> {
        trial::classify(&self.p, &self.s)
    }
}

/// `o` if its eight computed outputs are finite, else the first non-finite one as an error.
fn finite_outputs(o: MuscleOutputs) -> Result<MuscleOutputs, MuscleError> {
    let all = [
        ("F_MTC", o.f_mtc),
        ("v_CE", o.v_ce),
        ("q", o.q),
        ("F_SEE", o.f_see),
        ("F_PEE", o.f_pee),
        ("F_CE", o.f_ce),
        ("F_SDE", o.f_sde),
        ("F_isom", o.f_isom),
    ];
    for (name, value) in all {
        if !value.is_finite() {
            return Err(MuscleError::NonPhysicalState {
                name,
                value,
                min: f64::NEG_INFINITY,
                max: f64::INFINITY,
            });
        }
    }
    Ok(o)
}

/// The physical range of the state ([`trial::check_physical`]).
fn check_state(p: &ValidParams, s: &MuscleState) -> Result<(), MuscleError> {
    trial::check_physical(p, s)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failed unwrap is a failed test
mod memo_tests {
    use super::*;

    /// After a 1 ms step the outputs at the step's end come from the step's last stage, equal bit
    /// for bit to a fresh evaluation; other kinematics evaluate afresh.
    #[test]
    fn outputs_after_a_step_reuse_its_last_stage_bit_for_bit() {
        let mut m = Muscle::equilibrium(MuscleParams::default(), 0.3, 0.33).unwrap();
        let mut hits = 0;
        for k in 0..200 {
            let t = k as f64 * 1e-3;
            let i = MuscleInputs {
                u: 0.3 + 0.2 * (10.0 * t).sin(),
                l_mtc: 0.33 + 0.01 * (3.0 * t).sin(),
                v_mtc: 0.03 * (3.0 * t).cos(),
            };
            m.step_accel(i, i.u, -0.09 * (3.0 * t).sin(), 1e-3).unwrap();
            let end = i.advanced_accel(1e-3, -0.09 * (3.0 * t).sin());
            let fresh = evaluate(&m.p, m.s.l_ce, m.s.gamma, end.l_mtc, end.v_mtc);
            hits +=
                usize::from(matches!(m.memo.0, Some((key, ..)) if key[2] == end.l_mtc.to_bits()));
            let o = m.outputs(&end);
            assert_eq!(format!("{o:?}"), format!("{fresh:?}"));
            let other = MuscleInputs {
                l_mtc: end.l_mtc + 1e-6,
                ..end
            };
            let o = m.outputs(&other);
            let fresh = evaluate(&m.p, m.s.l_ce, m.s.gamma, other.l_mtc, other.v_mtc);
            assert_eq!(format!("{o:?}"), format!("{fresh:?}"));
        }
        assert!(hits > 150, "{hits}");
    }
}
