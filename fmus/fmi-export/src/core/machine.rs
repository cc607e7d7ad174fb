//! The states of the FMI state machines as bits of one `u32`, shared by both versions and both
//! interfaces: the states FMI 2.0 and FMI 3.0 have in common have the same bit (FMI 3.0's Step
//! Mode is FMI 2.0's stepComplete, Event Mode and Continuous-Time Mode are FMI 2.0's eventMode
//! and continuousTimeMode), so the set-time rules, the lazy output computation and the status
//! escalation are one code. Each version names its states and writes the masks of its
//! functions from these bits ([`crate::fmi2::machine`], [`crate::fmi3::machine`]); what differs
//! in the messages is a [`Version`].

use crate::core::vars::Ty;

/// Instantiated (both versions).
pub const INSTANTIATED: u32 = 1 << 0;
/// Initialization Mode (both versions).
pub const INITIALIZATION_MODE: u32 = 1 << 1;
/// FMI 2.0's stepComplete, FMI 3.0's Step Mode.
pub const STEP_COMPLETE: u32 = 1 << 2;
/// FMI 2.0's stepFailed (FMI 3.0 has none).
pub const STEP_FAILED: u32 = 1 << 3;
/// Terminated (both versions).
pub const TERMINATED: u32 = 1 << 4;
/// The error state: only get, reset, free (and in FMI 3.0 restoring an FMU state) remain.
pub const ERROR: u32 = 1 << 5;
/// The fatal state: every call but free is refused.
pub const FATAL: u32 = 1 << 6;
/// Event Mode (Model Exchange of both versions; FMI 3.0 co-simulation's, never entered here).
pub const EVENT_MODE: u32 = 1 << 7;
/// FMI 3.0's Configuration Mode (never entered: no structural parameters).
pub const CONFIGURATION_MODE: u32 = 1 << 8;
/// FMI 3.0's Reconfiguration Mode (never entered).
pub const RECONFIGURATION_MODE: u32 = 1 << 9;
/// FMI 3.0's Intermediate Update Mode (never entered: no intermediate update).
pub const INTERMEDIATE_UPDATE_MODE: u32 = 1 << 10;
/// Continuous-Time Mode (Model Exchange of both versions).
pub const CONTINUOUS_TIME_MODE: u32 = 1 << 11;

/// The states only a Model Exchange instance enters.
pub const ME_MODES: u32 = EVENT_MODE | CONTINUOUS_TIME_MODE;

/// Whether a state-machine state belongs to the other interface than the instance's (`me`: the
/// instance is a Model Exchange one): such an FMU state is refused by fmi2DeSerializeFMUstate
/// and fmi3DeserializeFMUState.
pub fn foreign_state(me: bool, state: u32) -> bool {
    if me {
        state & (STEP_COMPLETE | STEP_FAILED) != 0
    } else {
        state & ME_MODES != 0
    }
}

/// What differs between the FMI versions in the checks and messages the core's bodies share
/// ([`crate::core::guard::with_in`], the getters and setters): the state names, the type names
/// and the status names.
pub struct Version {
    /// The name of a state bit, as the version's standard names it.
    pub state_name: fn(u32) -> &'static str,
    /// The name of a variable type, as the version names it (Real / Float64, Integer / Int32).
    pub type_name: fn(Ty) -> &'static str,
    /// The name of a status value (fmi2OK / fmi3OK, ...).
    pub status_name: fn(i32) -> &'static str,
    /// The modelDescription has the independent variable `time` after the table's variables
    /// (FMI 3.0, [`crate::fmi3::xml::time_vr`]): a get of that value reference gives the time.
    pub has_time: bool,
    /// Parameters can be knowns of the directional and adjoint derivatives outside
    /// Initialization Mode (FMI 3.0, section 2.4.8, the knowns of `<Output>` and
    /// `<ContinuousStateDerivative>` in Event Mode, Continuous-Time Mode and at communication
    /// points include causality = parameter; FMI 2.0's are the states and inputs only).
    pub parameters_are_knowns: bool,
}
