//! Trial states: the neighbourhood of the physical state range on which the muscle's right-hand
//! side is evaluated for an importer's solver (Model Exchange), docs/models/muscle.md (M15) and
//! docs/model-exchange-robustness.md.
//!
//! The physical range of the state is l_CE in (0, k l_CE,opt) and gamma in [0, 1]. A solver
//! (CVODE's predictor, the stages of a Runge-Kutta step) may try states slightly outside it:
//! gamma a little above 1 when u = 1 (dgamma/dt = m (u - gamma) drives gamma to its bound), a
//! little below 0 when u = 0. The laws are defined and continuous there without altering the
//! state: q of (M12) clamps rho gamma at 0 from below and is smooth through gamma = 1 (q < 1 for
//! every gamma); for l_CE <= 0, rho <= 0 and rho gamma is clamped at 0 as well, F_isom and the
//! Hill relation are smooth and F_PEE = 0. So such a state evaluates; it is counted
//! ([`super::MuscleEvents::trial_states`]). A state beyond the trial margins below, or non-finite,
//! is refused ([`MuscleError::OutsideTrialRange`] naming the bounds): an importer then gets
//! fmi2Discard and may retry with a smaller step.

use super::{MuscleError, MuscleState, ValidParams};

/// How far gamma may lie outside [0, 1] in a trial state (1): gamma in [-0.1, 1.1] evaluates.
/// The exact solution never leaves [0, 1] (u is in [0, 1]), and a solver's trial states stay
/// within its local error of it (2.7e-5 above 1 for fmusim's CVODE); a tenth of the range is a
/// bound no converging solver reaches.
pub const GAMMA_TRIAL_MARGIN: f64 = 0.1;

/// How far l_CE may lie below 0 in a trial state, relative to l_CE,opt (1): l_CE > -0.1 l_CE,opt
/// evaluates. Above, the range ends at the pole of Hatze's rho, k l_CE,opt (no margin: rho changes
/// sign there, so the law is not continuous across it).
pub const L_CE_TRIAL_MARGIN_REL: f64 = 0.1;

/// The tolerance of the physical range of gamma ([0, 1] up to it) that the co-simulation's own
/// integrator accepts (its trial stages outside are refused and the substep retried smaller).
pub const GAMMA_ROUNDING: f64 = 1e-9;

/// Where a state lies for an evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateRange {
    /// Inside the physical range (gamma up to [`GAMMA_ROUNDING`]).
    Physical,
    /// Outside the physical range, inside the trial neighbourhood: evaluated, and counted.
    Trial,
}

/// l_CE in (0, k l_CE,opt) and gamma in [0, 1] up to [`GAMMA_ROUNDING`], both finite: the range
/// the co-simulation step integrates in (gamma is not clamped: the ODE keeps it in [0, 1]).
pub fn check_physical(p: &ValidParams, s: &MuscleState) -> Result<(), MuscleError> {
    let max = p.l_ce_max();
    if !s.l_ce.is_finite() || s.l_ce <= 0.0 || s.l_ce >= max {
        return Err(MuscleError::NonPhysicalState {
            name: "l_CE",
            value: s.l_ce,
            min: 0.0,
            max,
        });
    }
    if !s.gamma.is_finite() || s.gamma < -GAMMA_ROUNDING || s.gamma > 1.0 + GAMMA_ROUNDING {
        return Err(MuscleError::NonPhysicalState {
            name: "gamma",
            value: s.gamma,
            min: 0.0,
            max: 1.0,
        });
    }
    Ok(())
}

/// Classify a state for an evaluation: [`StateRange::Physical`], [`StateRange::Trial`] (within
/// [`GAMMA_TRIAL_MARGIN`] and [`L_CE_TRIAL_MARGIN_REL`]) or an error naming the trial bounds.
pub fn classify(p: &ValidParams, s: &MuscleState) -> Result<StateRange, MuscleError> {
    if check_physical(p, s).is_ok() {
        return Ok(StateRange::Physical);
    }
    check_within(
        p,
        s,
        -L_CE_TRIAL_MARGIN_REL * p.l_ce_opt,
        GAMMA_TRIAL_MARGIN,
    )?;
    Ok(StateRange::Trial)
}

/// l_CE in (`l_min`, k l_CE,opt) and gamma in [-`margin`, 1 + `margin`], both finite.
fn check_within(
    p: &ValidParams,
    s: &MuscleState,
    l_min: f64,
    margin: f64,
) -> Result<(), MuscleError> {
    let max = p.l_ce_max();
    if !s.l_ce.is_finite() || s.l_ce <= l_min || s.l_ce >= max {
        return Err(MuscleError::OutsideTrialRange {
            name: "l_CE",
            value: s.l_ce,
            min: l_min,
            max,
        });
    }
    if !s.gamma.is_finite() || s.gamma < -margin || s.gamma > 1.0 + margin {
        return Err(MuscleError::OutsideTrialRange {
            name: "gamma",
            value: s.gamma,
            min: -margin,
            max: 1.0 + margin,
        });
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failed unwrap is a failed test
mod tests {
    use super::super::{evaluate, MuscleParams};
    use super::*;

    fn valid() -> ValidParams {
        MuscleParams::default().validate().unwrap()
    }

    fn state(l_ce: f64, gamma: f64) -> MuscleState {
        MuscleState { l_ce, gamma }
    }

    #[test]
    fn the_neighbourhood_is_the_stated_bound() {
        let p = valid();
        let physical = [state(0.1, 0.0), state(0.1, 1.0), state(0.1, 1.0 + 1e-10)];
        for s in physical {
            assert_eq!(classify(&p, &s).unwrap(), StateRange::Physical, "{s:?}");
        }
        // the trial state fmusim 0.8.0's CVODE tried (gamma = 1.0000273628927032), and the edges of (M15).
        let trial = [
            state(0.1, 1.0000273628927032),
            state(0.1, -1e-6),
            state(0.1, 1.1),
            state(0.1, -0.1),
            state(0.0, 0.5),
            state(-0.0099, 0.5),
        ];
        for s in trial {
            assert_eq!(classify(&p, &s).unwrap(), StateRange::Trial, "{s:?}");
        }
        let far = [
            state(0.1, 1.1 + 1e-12),
            state(0.1, -0.1 - 1e-12),
            state(-0.0101, 0.5),
            state(0.29, 0.5),
            state(f64::NAN, 0.5),
            state(0.1, f64::INFINITY),
        ];
        for s in far {
            assert!(
                matches!(classify(&p, &s), Err(MuscleError::OutsideTrialRange { .. })),
                "{s:?}"
            );
        }
    }

    /// The laws are continuous across the bounds of the physical range: the outputs at a trial
    /// state 1e-9 outside differ from those on the bound by O(1e-9) (against the bound's own
    /// evaluation), and every output is finite up to the trial bounds.
    #[test]
    fn the_laws_are_continuous_across_the_physical_bounds() {
        let p = valid();
        let at = |l_ce: f64, gamma: f64| evaluate(&p, l_ce, gamma, 0.34, 0.05);
        for (on, out) in [
            ((0.1, 1.0), (0.1, 1.0 + 1e-9)),
            ((0.1, 0.0), (0.1, -1e-9)),
            ((1e-9, 0.5), (-1e-9, 0.5)),
        ] {
            let (a, b) = (at(on.0, on.1), at(out.0, out.1));
            for (x, y) in [
                (a.f_mtc, b.f_mtc),
                (a.v_ce, b.v_ce),
                (a.q, b.q),
                (a.f_ce, b.f_ce),
            ] {
                assert!(
                    (x - y).abs() <= 1e-5 * x.abs().max(1.0),
                    "{on:?} {out:?}: {x} {y}"
                );
            }
        }
        for (l, g) in [(0.1, 1.1), (0.1, -0.1), (-0.0099, 1.0), (0.289, 1.1)] {
            let o = at(l, g);
            assert!(
                [o.f_mtc, o.v_ce, o.q, o.f_ce, o.f_sde, o.f_isom]
                    .iter()
                    .all(|x| x.is_finite()),
                "{o:?}"
            );
        }
    }
}
