//! The FMI 2.0 Model Exchange state machine (FMI 2.0, section 3.2.3, the table of the function
//! calls allowed per state): per ME function the mask of the states in which it may be called.
//!
//! An instance of fmuType fmi2ModelExchange goes instantiated -> initializationMode ->
//! eventMode <-> continuousTimeMode -> terminated, with error and fatal as in co-simulation. The
//! states are bits of the same `u32` as the co-simulation states ([`crate::machine`], which also
//! holds the two ME bits and the masks of the functions both interfaces share): the checks, the
//! logging and the status escalation of `api::with_in` are one code for both interfaces.

pub use crate::machine::{
    CONTINUOUS_TIME_MODE, ERROR, EVENT_MODE, FATAL, INITIALIZATION_MODE, INSTANTIATED,
    STEP_COMPLETE, STEP_FAILED, TERMINATED,
};

/// The states only a Model Exchange instance enters.
pub const ME_MODES: u32 = EVENT_MODE | CONTINUOUS_TIME_MODE;

pub const MASK_ENTER_EVENT_MODE: u32 = EVENT_MODE | CONTINUOUS_TIME_MODE;
pub const MASK_NEW_DISCRETE_STATES: u32 = EVENT_MODE;
pub const MASK_ENTER_CONTINUOUS_TIME_MODE: u32 = EVENT_MODE;
pub const MASK_COMPLETED_INTEGRATOR_STEP: u32 = CONTINUOUS_TIME_MODE;
pub const MASK_SET_TIME: u32 = EVENT_MODE | CONTINUOUS_TIME_MODE;
pub const MASK_SET_CONTINUOUS_STATES: u32 = CONTINUOUS_TIME_MODE;
pub const MASK_GET_EVENT_INDICATORS: u32 =
    INITIALIZATION_MODE | EVENT_MODE | CONTINUOUS_TIME_MODE | TERMINATED | ERROR;
pub const MASK_GET_CONTINUOUS_STATES: u32 = MASK_GET_EVENT_INDICATORS;
pub const MASK_GET_DERIVATIVES: u32 = EVENT_MODE | CONTINUOUS_TIME_MODE | TERMINATED | ERROR;
pub const MASK_GET_NOMINALS: u32 =
    INSTANTIATED | EVENT_MODE | CONTINUOUS_TIME_MODE | TERMINATED | ERROR;

/// Whether a state-machine state belongs to the other interface than the instance's (`me`: the
/// instance is a Model Exchange one): such an FMU state is refused by fmi2DeSerializeFMUstate.
pub fn foreign_state(me: bool, state: u32) -> bool {
    if me {
        state & (STEP_COMPLETE | STEP_FAILED) != 0
    } else {
        state & ME_MODES != 0
    }
}
