//! The FMI 3.0 state machines of co-simulation and Model Exchange (the standard's state machines
//! and the function calls allowed per state, sections 2.3, 3.2 and 4.2): the states as bits, and
//! per function the mask of the states in which it may be called. A call outside its mask logs
//! "fmi3Xxx: Illegal call sequence." and returns fmi3Error without changing the state.
//!
//! The states FMI 3.0 shares with FMI 2.0 have the same bits ([`crate::core::machine`]; Step
//! Mode is stepComplete's bit), so the set-time rules, the lazy output computation and the status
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
//! continuousTimeMode. A function of one interface called on an instance of the other is an
//! illegal call sequence whatever the state ([`crate::core::model_exchange::with_me`]).
//!
//! [`V3`] names the states, types and statuses for the core's messages, and [`with3`] is the
//! core's guard with it. A new FMI 3.0 function gets its `MASK_` row here.

use crate::core::guard::with_in;
use crate::core::instance::Instance;
use crate::core::machine::Version;
pub use crate::core::machine::{
    CONFIGURATION_MODE, CONTINUOUS_TIME_MODE, ERROR, EVENT_MODE, FATAL, INITIALIZATION_MODE,
    INSTANTIATED, INTERMEDIATE_UPDATE_MODE, RECONFIGURATION_MODE, TERMINATED,
};
use crate::core::model::FmuModel;
use crate::core::status::{fmiStatus, Component};
use crate::core::vars::Ty;

/// Step Mode: the bit of FMI 2.0's stepComplete.
pub const STEP_MODE: u32 = crate::core::machine::STEP_COMPLETE;

/// The states an FMU state may hold: those in which fmi3GetFMUState is allowed.
pub const SNAPSHOT_STATES: [u32; 6] = [
    INSTANTIATED,
    INITIALIZATION_MODE,
    STEP_MODE,
    TERMINATED,
    EVENT_MODE,
    CONTINUOUS_TIME_MODE,
];

/// The FMI 3.0 name of a state.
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
/// fmi3EnterInitializationMode.
pub const MASK_ENTER_INITIALIZATION_MODE: u32 = INSTANTIATED;
/// fmi3ExitInitializationMode.
pub const MASK_EXIT_INITIALIZATION_MODE: u32 = INITIALIZATION_MODE;
/// fmi3Terminate.
pub const MASK_TERMINATE: u32 = EVENT_MODE | STEP_MODE | CONTINUOUS_TIME_MODE;
/// fmi3Reset.
pub const MASK_RESET: u32 = LIVE | ERROR;
/// fmi3GetFloat64 and the other getters.
pub const MASK_GET: u32 = INITIALIZATION_MODE
    | EVENT_MODE
    | STEP_MODE
    | INTERMEDIATE_UPDATE_MODE
    | CONTINUOUS_TIME_MODE
    | TERMINATED;
/// In Continuous-Time Mode only continuous inputs ([`crate::core::values`]).
pub const MASK_SET: u32 = INSTANTIATED
    | INITIALIZATION_MODE
    | EVENT_MODE
    | STEP_MODE
    | INTERMEDIATE_UPDATE_MODE
    | CONTINUOUS_TIME_MODE;
/// fmi3GetNumberOfVariableDependencies, fmi3GetVariableDependencies.
pub const MASK_DEPENDENCIES: u32 = LIVE;
/// fmi3GetFMUState, fmi3SerializedFMUStateSize, fmi3SerializeFMUState, fmi3DeserializeFMUState.
pub const MASK_GET_FMU_STATE: u32 =
    INSTANTIATED | INITIALIZATION_MODE | EVENT_MODE | STEP_MODE | CONTINUOUS_TIME_MODE | TERMINATED;
/// fmi3SetFMUState (also in the error state).
pub const MASK_SET_FMU_STATE: u32 = MASK_GET_FMU_STATE | ERROR;
/// fmi3FreeFMUState (also in the error state).
pub const MASK_FREE_FMU_STATE: u32 = MASK_GET_FMU_STATE | ERROR;
/// fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative.
pub const MASK_DERIVATIVES: u32 =
    INITIALIZATION_MODE | EVENT_MODE | STEP_MODE | CONTINUOUS_TIME_MODE | TERMINATED;
/// fmi3EnterConfigurationMode.
pub const MASK_ENTER_CONFIGURATION_MODE: u32 = INSTANTIATED | STEP_MODE;
/// fmi3ExitConfigurationMode.
pub const MASK_EXIT_CONFIGURATION_MODE: u32 = CONFIGURATION_MODE | RECONFIGURATION_MODE;
/// The clock functions (get/set clock, interval, shift).
pub const MASK_CLOCKS: u32 = LIVE;
/// fmi3UpdateDiscreteStates.
pub const MASK_DISCRETE_STATES: u32 = EVENT_MODE;
/// fmi3EnterStepMode (of a co-simulation instance).
pub const MASK_ENTER_STEP_MODE: u32 = EVENT_MODE;
/// fmi3GetOutputDerivatives.
pub const MASK_GET_OUTPUT_DERIVATIVES: u32 = STEP_MODE | INTERMEDIATE_UPDATE_MODE | TERMINATED;
/// fmi3DoStep.
pub const MASK_DO_STEP: u32 = STEP_MODE;
/// The Scheduled Execution functions: no instance is ever in one of their states.
pub const MASK_OTHER_INTERFACE: u32 = 0;

// Model Exchange (FMI 3.0, section 3.2 and the common states of section 2.3). Only a Model
// Exchange instance passes these masks ([`crate::core::model_exchange::with_me`]).
/// fmi3EnterEventMode of a Model Exchange instance (of a co-simulation one: "not supported",
/// hasEventMode is false, in Step Mode).
pub const MASK_ME_ENTER_EVENT_MODE: u32 = CONTINUOUS_TIME_MODE;
/// fmi3EnterContinuousTimeMode.
pub const MASK_ME_ENTER_CONTINUOUS_TIME_MODE: u32 = EVENT_MODE;
/// fmi3CompletedIntegratorStep.
pub const MASK_ME_COMPLETED_INTEGRATOR_STEP: u32 = CONTINUOUS_TIME_MODE;
/// fmi3SetTime.
pub const MASK_ME_SET_TIME: u32 = EVENT_MODE | CONTINUOUS_TIME_MODE;
/// fmi3SetContinuousStates.
pub const MASK_ME_SET_CONTINUOUS_STATES: u32 = CONTINUOUS_TIME_MODE;
/// fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators, fmi3GetContinuousStates.
pub const MASK_ME_EVALUATE: u32 =
    INITIALIZATION_MODE | EVENT_MODE | CONTINUOUS_TIME_MODE | TERMINATED;
/// Initialization Mode and the Initialized super state.
pub const MASK_ME_GET_NOMINALS: u32 = MASK_ME_EVALUATE;
/// fmi3GetNumberOfContinuousStates, fmi3GetNumberOfEventIndicators: every live state.
pub const MASK_ME_GET_NUMBER: u32 = LIVE;

/// FMI 3.0's names for the core's checks and messages.
pub static V3: Version = Version {
    state_name,
    type_name: |ty| match ty {
        Ty::Real => "Float64",
        Ty::Integer => "Int32",
        Ty::Boolean => "Boolean",
    },
    status_name: |s| match s {
        0 => "fmi3OK",
        1 => "fmi3Warning",
        2 => "fmi3Discard",
        3 => "fmi3Error",
        _ => "fmi3Fatal",
    },
    has_time: true,
    parameters_are_knowns: true,
};

/// [`with_in`] for FMI 3.0.
///
/// # Safety
/// `c` is null or an instance of this layer, used by no other call at the same time.
pub(crate) unsafe fn with3<M: FmuModel>(
    c: Component,
    func: &str,
    mask: u32,
    f: impl FnOnce(&mut Instance<M>) -> fmiStatus,
) -> fmiStatus {
    // SAFETY: the contract of `with3` is that of `with_in`.
    unsafe { with_in::<M>(&V3, c, func, mask, f) }
}
