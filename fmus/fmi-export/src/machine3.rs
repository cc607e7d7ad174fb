//! The FMI 3.0 state machines of co-simulation and Model Exchange (the standard's state machines
//! and the function calls allowed per state, sections 2.3, 3.2 and 4.2): the states as bits, and
//! per function the mask of the states in which it may be called. A call outside its mask logs
//! "fmi3Xxx: Illegal call sequence." and returns fmi3Error without changing the state.
//!
//! The states FMI 3.0 shares with FMI 2.0 have the same bits as in [`crate::machine`] (Step Mode
//! is stepComplete's bit), so the set-time rules, the lazy output computation and the status
//! escalation are one code for both versions. The instance enters only Instantiated,
//! Initialization Mode, Step Mode, Terminated and the error states: `hasEventMode` and
//! `providesIntermediateUpdate` are false and there are no structural parameters, so Event
//! Mode, Intermediate Update Mode and (Re)Configuration Mode exist here only to write the masks
//! as the standard's table does. There is no stepFailed state: a step that ends the simulation
//! (the pendulum's topple, a step the model cannot compute) sets `terminateSimulation`, and the
//! next fmi3DoStep is refused until fmi3Terminate, fmi3Reset or fmi3SetFMUState.
//!
//! A Model Exchange instance (fmi3InstantiateModelExchange) goes Instantiated -> Initialization
//! Mode -> Event Mode <-> Continuous-Time Mode -> Terminated, with the error states as for
//! co-simulation; Event Mode and Continuous-Time Mode have the bits of FMI 2.0's eventMode and
//! continuousTimeMode ([`crate::machine_me`]). A function of one interface called on an instance
//! of the other is an illegal call sequence whatever the state ([`crate::api_me`]).

use crate::machine as m2;

pub const INSTANTIATED: u32 = m2::INSTANTIATED;
pub const INITIALIZATION_MODE: u32 = m2::INITIALIZATION_MODE;
pub const STEP_MODE: u32 = m2::STEP_COMPLETE;
pub const TERMINATED: u32 = m2::TERMINATED;
pub const ERROR: u32 = m2::ERROR;
pub const FATAL: u32 = m2::FATAL;
pub const EVENT_MODE: u32 = 1 << 7;
pub const CONFIGURATION_MODE: u32 = 1 << 8;
pub const RECONFIGURATION_MODE: u32 = 1 << 9;
pub const INTERMEDIATE_UPDATE_MODE: u32 = 1 << 10;
pub const CONTINUOUS_TIME_MODE: u32 = m2::CONTINUOUS_TIME_MODE;

/// The states an FMU state may hold: those in which fmi3GetFMUState is allowed.
pub const SNAPSHOT_STATES: [u32; 6] = [
    INSTANTIATED,
    INITIALIZATION_MODE,
    STEP_MODE,
    TERMINATED,
    EVENT_MODE,
    CONTINUOUS_TIME_MODE,
];

pub fn state_name(s: u32) -> &'static str {
    match s {
        INSTANTIATED => "Instantiated",
        INITIALIZATION_MODE => "Initialization Mode",
        STEP_MODE => "Step Mode",
        TERMINATED => "Terminated",
        ERROR => "error",
        FATAL => "fatal",
        EVENT_MODE => "Event Mode",
        CONFIGURATION_MODE => "Configuration Mode",
        RECONFIGURATION_MODE => "Reconfiguration Mode",
        INTERMEDIATE_UPDATE_MODE => "Intermediate Update Mode",
        CONTINUOUS_TIME_MODE => "Continuous-Time Mode",
        _ => "unknown",
    }
}

/// The states with a working instance (not the error states).
const LIVE: u32 = INSTANTIATED
    | CONFIGURATION_MODE
    | INITIALIZATION_MODE
    | EVENT_MODE
    | STEP_MODE
    | INTERMEDIATE_UPDATE_MODE
    | RECONFIGURATION_MODE
    | CONTINUOUS_TIME_MODE
    | TERMINATED;

/// After fmi3Error the importer may restore an FMU state, reset or free the instance (FMI 3.0,
/// the meaning of fmi3Error); logging and freeing FMU states stay allowed too.
pub const MASK_SET_DEBUG_LOGGING: u32 = LIVE | ERROR;
pub const MASK_ENTER_INITIALIZATION_MODE: u32 = INSTANTIATED;
pub const MASK_EXIT_INITIALIZATION_MODE: u32 = INITIALIZATION_MODE;
pub const MASK_TERMINATE: u32 = EVENT_MODE | STEP_MODE | CONTINUOUS_TIME_MODE;
pub const MASK_RESET: u32 = LIVE | ERROR;
pub const MASK_GET: u32 = INITIALIZATION_MODE
    | EVENT_MODE
    | STEP_MODE
    | INTERMEDIATE_UPDATE_MODE
    | CONTINUOUS_TIME_MODE
    | TERMINATED;
/// In Continuous-Time Mode only continuous inputs (`crate::api::values`).
pub const MASK_SET: u32 = INSTANTIATED
    | INITIALIZATION_MODE
    | EVENT_MODE
    | STEP_MODE
    | INTERMEDIATE_UPDATE_MODE
    | CONTINUOUS_TIME_MODE;
pub const MASK_DEPENDENCIES: u32 = LIVE;
pub const MASK_GET_FMU_STATE: u32 =
    INSTANTIATED | INITIALIZATION_MODE | EVENT_MODE | STEP_MODE | CONTINUOUS_TIME_MODE | TERMINATED;
pub const MASK_SET_FMU_STATE: u32 = MASK_GET_FMU_STATE | ERROR;
pub const MASK_FREE_FMU_STATE: u32 = MASK_GET_FMU_STATE | ERROR;
pub const MASK_DERIVATIVES: u32 =
    INITIALIZATION_MODE | EVENT_MODE | STEP_MODE | CONTINUOUS_TIME_MODE | TERMINATED;
pub const MASK_ENTER_CONFIGURATION_MODE: u32 = INSTANTIATED | STEP_MODE;
pub const MASK_EXIT_CONFIGURATION_MODE: u32 = CONFIGURATION_MODE | RECONFIGURATION_MODE;
pub const MASK_CLOCKS: u32 = LIVE;
pub const MASK_DISCRETE_STATES: u32 = EVENT_MODE;
pub const MASK_ENTER_STEP_MODE: u32 = EVENT_MODE;
pub const MASK_GET_OUTPUT_DERIVATIVES: u32 = STEP_MODE | INTERMEDIATE_UPDATE_MODE | TERMINATED;
pub const MASK_DO_STEP: u32 = STEP_MODE;
/// The Scheduled Execution functions: no instance is ever in one of their states.
pub const MASK_OTHER_INTERFACE: u32 = 0;

// Model Exchange (FMI 3.0, section 3.2 and the common states of section 2.3). Only a Model
// Exchange instance passes these masks ([`crate::api_me`]).
/// fmi3EnterEventMode of a Model Exchange instance (of a co-simulation one: "not supported",
/// hasEventMode is false, in Step Mode).
pub const MASK_ME_ENTER_EVENT_MODE: u32 = CONTINUOUS_TIME_MODE;
pub const MASK_ME_ENTER_CONTINUOUS_TIME_MODE: u32 = EVENT_MODE;
pub const MASK_ME_COMPLETED_INTEGRATOR_STEP: u32 = CONTINUOUS_TIME_MODE;
pub const MASK_ME_SET_TIME: u32 = EVENT_MODE | CONTINUOUS_TIME_MODE;
pub const MASK_ME_SET_CONTINUOUS_STATES: u32 = CONTINUOUS_TIME_MODE;
/// fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators, fmi3GetContinuousStates.
pub const MASK_ME_EVALUATE: u32 =
    INITIALIZATION_MODE | EVENT_MODE | CONTINUOUS_TIME_MODE | TERMINATED;
/// Initialization Mode and the Initialized super state.
pub const MASK_ME_GET_NOMINALS: u32 = MASK_ME_EVALUATE;
/// fmi3GetNumberOfContinuousStates, fmi3GetNumberOfEventIndicators: every live state.
pub const MASK_ME_GET_NUMBER: u32 = LIVE;

/// FMI 3.0 for the shared checks and messages.
pub static V3: m2::Version = m2::Version {
    state_name,
    type_name: |ty| match ty {
        crate::vars::Ty::Real => "Float64",
        crate::vars::Ty::Integer => "Int32",
        crate::vars::Ty::Boolean => "Boolean",
    },
    status_name: |s| match s {
        0 => "fmi3OK",
        1 => "fmi3Warning",
        2 => "fmi3Discard",
        3 => "fmi3Error",
        _ => "fmi3Fatal",
    },
    has_time: true,
};
