//! The FMI 2.0 co-simulation state machine (FMI 2.0, section 4.2.4): the states as bits, and per
//! function the mask of the states in which it may be called. A call outside its mask logs
//! "fmi2Xxx: Illegal call sequence." and returns fmi2Error without changing the state.

/// States of the FMI 2.0 co-simulation state machine, as bit masks.
pub const INSTANTIATED: u32 = 1 << 0;
pub const INITIALIZATION_MODE: u32 = 1 << 1;
pub const STEP_COMPLETE: u32 = 1 << 2;
pub const STEP_FAILED: u32 = 1 << 3;
pub const TERMINATED: u32 = 1 << 4;
pub const ERROR: u32 = 1 << 5;
pub const FATAL: u32 = 1 << 6;
/// The Model Exchange states (FMI 2.0, section 3.2.3; [`crate::machine_me`]). Event Mode has the
/// bit of FMI 3.0's Event Mode ([`crate::machine3::EVENT_MODE`]).
pub const EVENT_MODE: u32 = 1 << 7;
pub const CONTINUOUS_TIME_MODE: u32 = 1 << 11;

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

// Allowed states per function (FMI 2.0 standard, section 4.2.4 state machine of co-simulation;
// the functions both interfaces have also carry the Model Exchange states of section 3.2.3, which
// a co-simulation instance never enters).
const ME: u32 = EVENT_MODE | CONTINUOUS_TIME_MODE;
const ANY_LIVE: u32 =
    INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR | ME;
pub const MASK_SET_DEBUG_LOGGING: u32 = ANY_LIVE;
pub const MASK_SETUP_EXPERIMENT: u32 = INSTANTIATED;
pub const MASK_ENTER_INITIALIZATION_MODE: u32 = INSTANTIATED;
pub const MASK_EXIT_INITIALIZATION_MODE: u32 = INITIALIZATION_MODE;
pub const MASK_TERMINATE: u32 = STEP_COMPLETE | STEP_FAILED | ME;
pub const MASK_RESET: u32 = ANY_LIVE;
pub const MASK_GET: u32 =
    INITIALIZATION_MODE | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR | ME;
pub const MASK_SET: u32 = INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE | ME;
pub const MASK_FMU_STATE: u32 = ANY_LIVE;
pub const MASK_GET_DIRECTIONAL_DERIVATIVE: u32 =
    INITIALIZATION_MODE | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR | ME;
pub const MASK_SET_REAL_INPUT_DERIVATIVES: u32 = INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE;
pub const MASK_GET_REAL_OUTPUT_DERIVATIVES: u32 = STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR;
pub const MASK_DO_STEP: u32 = STEP_COMPLETE;
/// No asynchronous steps: there is never a step in progress to cancel.
pub const MASK_CANCEL_STEP: u32 = 0;
pub const MASK_GET_STATUS: u32 = STEP_COMPLETE | STEP_FAILED | TERMINATED;

/// What differs between the FMI versions in the checks and messages the two C APIs share
/// (`api::with_in`, the getters and setters): the state names and the type names. The states of
/// both machines are bits of one `u32`, and the bits of the states they have in common are the
/// same (FMI 3.0's Step Mode is FMI 2.0's stepComplete; see `crate::machine3`).
pub struct Version {
    pub state_name: fn(u32) -> &'static str,
    pub type_name: fn(crate::vars::Ty) -> &'static str,
    pub status_name: fn(i32) -> &'static str,
    /// The modelDescription has the independent variable `time` after the table's variables
    /// (FMI 3.0, [`crate::xml3::time_vr`]): a get of that value reference gives the time.
    pub has_time: bool,
}

/// FMI 2.0.
pub static V2: Version = Version {
    state_name,
    type_name: |ty| match ty {
        crate::vars::Ty::Real => "Real",
        crate::vars::Ty::Integer => "Integer",
        crate::vars::Ty::Boolean => "Boolean",
    },
    status_name: crate::api::status_name,
    has_time: false,
};
