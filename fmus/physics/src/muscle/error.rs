//! The errors of the muscle-tendon unit.

use crate::ode::OdeError;

/// Why a muscle operation was refused. The state is unchanged when one is returned.
#[derive(Debug, Clone, PartialEq)]
pub enum MuscleError {
    /// An input (u, l_MTC, v_MTC) or the step size is non-finite or out of range.
    InvalidInput {
        /// The input.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The range it must lie in.
        expected: &'static str,
    },
    /// A parameter is non-finite or out of range.
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The range it must lie in.
        expected: &'static str,
    },
    /// A state left the range in which the model is defined.
    NonPhysicalState {
        /// The state.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The lower end of the range.
        min: f64,
        /// The upper end of the range.
        max: f64,
    },
    /// A state lies outside the trial neighbourhood of its range ([`super::trial`]): too far
    /// outside for a solver's trial state, or non-finite. `min`, `max` are the trial bounds.
    OutsideTrialRange {
        /// The state variable.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The lower trial bound.
        min: f64,
        /// The upper trial bound.
        max: f64,
    },
    /// No static equilibrium for the given l_MTC and u; the message carries the numbers.
    NoEquilibrium {
        /// The l_MTC (m).
        l_mtc: f64,
        /// The stimulation u.
        u: f64,
        /// Why not, with the numbers.
        reason: String,
    },
    /// The error-controlled integration failed.
    Integration(OdeError),
}

impl std::fmt::Display for MuscleError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MuscleError::InvalidInput {
                name,
                value,
                expected,
            } => {
                write!(f, "invalid input {name} = {value} (expected {expected})")
            }
            MuscleError::InvalidParameter {
                name,
                value,
                expected,
            } => {
                write!(
                    f,
                    "invalid parameter {name} = {value} (expected {expected})"
                )
            }
            MuscleError::NonPhysicalState {
                name,
                value,
                min,
                max,
            } => {
                write!(f, "state {name} = {value} left its range ({min}, {max})")
            }
            MuscleError::OutsideTrialRange {
                name,
                value,
                min,
                max,
            } => {
                write!(
                    f,
                    "state {name} = {value} is outside the range a solver's trial state may take, ({min}, {max}) (the physical range widened by the trial margin, docs/model-exchange-robustness.md)"
                )
            }
            MuscleError::NoEquilibrium { l_mtc, u, reason } => {
                write!(
                    f,
                    "no static equilibrium at l_MTC = {l_mtc} m, u = {u}: {reason}"
                )
            }
            MuscleError::Integration(e) => write!(f, "muscle integration failed: {e}"),
        }
    }
}

impl std::error::Error for MuscleError {}

impl From<OdeError> for MuscleError {
    fn from(e: OdeError) -> Self {
        MuscleError::Integration(e)
    }
}
