//! The FMI 2.0 state machines: co-simulation (FMI 2.0, section 4.2.4) and Model Exchange
//! (section 3.2.3, the table of the function calls allowed per state), on the state bits of
//! [`crate::core::machine`]; per function the mask of the states in which it may be called. A
//! call outside its mask logs "fmi2Xxx: Illegal call sequence." and returns fmi2Error without
//! changing the state. [`V2`] names the states, types and statuses for the core's messages, and
//! [`with`] is the core's guard with it.
//!
//! A Model Exchange instance goes instantiated -> initializationMode -> eventMode <->
//! continuousTimeMode -> terminated, with error and fatal as in co-simulation; the functions
//! both interfaces have carry the Model Exchange states in their masks too (a co-simulation
//! instance never enters them).
//!
//! A new FMI 2.0 function gets its `MASK_` row here.

use crate::core::guard::with_in;
use crate::core::instance::Instance;
use crate::core::machine::Version;
pub use crate::core::machine::{
    CONTINUOUS_TIME_MODE, ERROR, EVENT_MODE, FATAL, INITIALIZATION_MODE, INSTANTIATED, ME_MODES,
    STEP_COMPLETE, STEP_FAILED, TERMINATED,
};
use crate::core::model::FmuModel;
use crate::core::status::{fmiStatus, Component};
use crate::core::vars::Ty;

/// The states an FMU state may hold: every state of both interfaces but fatal (fmi2GetFMUstate
/// is allowed in the error state, so its states must survive a serialization round trip).
pub const SNAPSHOT_STATES: [u32; 8] = [
    INSTANTIATED,
    INITIALIZATION_MODE,
    STEP_COMPLETE,
    STEP_FAILED,
    TERMINATED,
    ERROR,
    EVENT_MODE,
    CONTINUOUS_TIME_MODE,
];

/// The FMI 2.0 name of a state.
pub fn state_name(s: u32) -> &'static str {
    match s {
        INSTANTIATED => "instantiated",
        INITIALIZATION_MODE => "initializationMode",
        STEP_COMPLETE => "stepComplete",
        STEP_FAILED => "stepFailed",
        TERMINATED => "terminated",
        ERROR => "error",
        FATAL => "fatal",
        EVENT_MODE => "eventMode",
        CONTINUOUS_TIME_MODE => "continuousTimeMode",
        _ => "unknown",
    }
}

/// The FMI 2.0 name of a status value.
pub fn status_name(s: fmiStatus) -> &'static str {
    match s {
        0 => "fmi2OK",
        1 => "fmi2Warning",
        2 => "fmi2Discard",
        3 => "fmi2Error",
        4 => "fmi2Fatal",
        _ => "fmi2Pending",
    }
}

// Co-simulation (FMI 2.0 standard, section 4.2.4; the functions both interfaces have also carry
// the Model Exchange states of section 3.2.3).
const ME: u32 = ME_MODES;
const ANY_LIVE: u32 =
    INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR | ME;
/// fmi2SetDebugLogging.
pub const MASK_SET_DEBUG_LOGGING: u32 = ANY_LIVE;
/// fmi2SetupExperiment.
pub const MASK_SETUP_EXPERIMENT: u32 = INSTANTIATED;
/// fmi2EnterInitializationMode.
pub const MASK_ENTER_INITIALIZATION_MODE: u32 = INSTANTIATED;
/// fmi2ExitInitializationMode.
pub const MASK_EXIT_INITIALIZATION_MODE: u32 = INITIALIZATION_MODE;
/// fmi2Terminate.
pub const MASK_TERMINATE: u32 = STEP_COMPLETE | STEP_FAILED | ME;
/// fmi2Reset.
pub const MASK_RESET: u32 = ANY_LIVE;
/// fmi2GetReal, fmi2GetInteger, fmi2GetBoolean, fmi2GetString.
pub const MASK_GET: u32 =
    INITIALIZATION_MODE | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR | ME;
/// fmi2SetReal, fmi2SetInteger, fmi2SetBoolean, fmi2SetString.
pub const MASK_SET: u32 = INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE | ME;
/// The FMU state functions (get, set, free, serialize, deserialize).
pub const MASK_FMU_STATE: u32 = ANY_LIVE;
/// fmi2GetDirectionalDerivative.
pub const MASK_GET_DIRECTIONAL_DERIVATIVE: u32 =
    INITIALIZATION_MODE | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR | ME;
/// fmi2SetRealInputDerivatives.
pub const MASK_SET_REAL_INPUT_DERIVATIVES: u32 = INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE;
/// fmi2GetRealOutputDerivatives.
pub const MASK_GET_REAL_OUTPUT_DERIVATIVES: u32 = STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR;
/// fmi2DoStep.
pub const MASK_DO_STEP: u32 = STEP_COMPLETE;
/// fmi2CancelStep. No asynchronous steps: there is never a step in progress to cancel.
pub const MASK_CANCEL_STEP: u32 = 0;
/// fmi2GetStatus and the typed status queries.
pub const MASK_GET_STATUS: u32 = STEP_COMPLETE | STEP_FAILED | TERMINATED;

// Model Exchange (FMI 2.0, section 3.2.3). Only a Model Exchange instance passes these masks
// ([`crate::core::model_exchange::with_me`]).
/// fmi2EnterEventMode.
pub const MASK_ENTER_EVENT_MODE: u32 = EVENT_MODE | CONTINUOUS_TIME_MODE;
/// fmi2NewDiscreteStates.
pub const MASK_NEW_DISCRETE_STATES: u32 = EVENT_MODE;
/// fmi2EnterContinuousTimeMode.
pub const MASK_ENTER_CONTINUOUS_TIME_MODE: u32 = EVENT_MODE;
/// fmi2CompletedIntegratorStep.
pub const MASK_COMPLETED_INTEGRATOR_STEP: u32 = CONTINUOUS_TIME_MODE;
/// fmi2SetTime.
pub const MASK_SET_TIME: u32 = EVENT_MODE | CONTINUOUS_TIME_MODE;
/// fmi2SetContinuousStates.
pub const MASK_SET_CONTINUOUS_STATES: u32 = CONTINUOUS_TIME_MODE;
/// fmi2GetEventIndicators.
pub const MASK_GET_EVENT_INDICATORS: u32 =
    INITIALIZATION_MODE | EVENT_MODE | CONTINUOUS_TIME_MODE | TERMINATED | ERROR;
/// fmi2GetContinuousStates.
pub const MASK_GET_CONTINUOUS_STATES: u32 = MASK_GET_EVENT_INDICATORS;
/// fmi2GetDerivatives.
pub const MASK_GET_DERIVATIVES: u32 = EVENT_MODE | CONTINUOUS_TIME_MODE | TERMINATED | ERROR;
/// fmi2GetNominalsOfContinuousStates.
pub const MASK_GET_NOMINALS: u32 =
    INSTANTIATED | EVENT_MODE | CONTINUOUS_TIME_MODE | TERMINATED | ERROR;

/// FMI 2.0's names for the core's checks and messages.
pub static V2: Version = Version {
    state_name,
    type_name: |ty| match ty {
        Ty::Real => "Real",
        Ty::Integer => "Integer",
        Ty::Boolean => "Boolean",
    },
    status_name,
    has_time: false,
    parameters_are_knowns: false,
};

/// [`with_in`] for FMI 2.0.
///
/// # Safety
/// As [`with_in`].
pub(crate) unsafe fn with<M: FmuModel>(
    c: Component,
    func: &str,
    mask: u32,
    f: impl FnOnce(&mut Instance<M>) -> fmiStatus,
) -> fmiStatus {
    // SAFETY: the contract of `with` is that of `with_in`.
    unsafe { with_in::<M>(&V2, c, func, mask, f) }
}
