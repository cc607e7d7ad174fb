//! The FMI 2.0 C types (fmi2TypesPlatform.h, fmi2FunctionTypes.h), written out for export.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::os::raw::{c_char, c_int, c_uint, c_void};

/// An FMU instance (what fmi2Instantiate returns).
pub type fmi2Component = *mut c_void;
/// The importer's pointer passed back to its callbacks.
pub type fmi2ComponentEnvironment = *mut c_void;
/// An FMU state (what fmi2GetFMUstate hands out).
pub type fmi2FMUstate = *mut c_void;
/// A value reference (unsigned int).
pub type fmi2ValueReference = c_uint;
/// fmi2Real (double).
pub type fmi2Real = f64;
/// fmi2Integer (int).
pub type fmi2Integer = c_int;
/// fmi2Boolean (int: fmi2True or fmi2False).
pub type fmi2Boolean = c_int;

/// True.
pub const fmi2True: fmi2Boolean = 1;
/// False.
pub const fmi2False: fmi2Boolean = 0;

/// fmi2Char (char).
pub type fmi2Char = c_char;
/// A NUL-terminated string.
pub type fmi2String = *const fmi2Char;
/// A byte of a serialized FMU state (char).
pub type fmi2Byte = c_char;
/// The status of an FMI 2.0 call.
pub type fmi2Status = c_int;

/// All is well.
pub const fmi2OK: fmi2Status = 0;
/// Things are not quite right; the computation can go on.
pub const fmi2Warning: fmi2Status = 1;
/// This step or value could not be computed; the importer may retry or stop.
pub const fmi2Discard: fmi2Status = 2;
/// The call failed; the instance is in the error state.
pub const fmi2Error: fmi2Status = 3;
/// The instance is unusable.
pub const fmi2Fatal: fmi2Status = 4;
/// An asynchronous step is running (never here).
pub const fmi2Pending: fmi2Status = 5;

/// The interface of fmi2Instantiate (fmi2ModelExchange, fmi2CoSimulation).
pub type fmi2Type = c_int;

/// fmuType Model Exchange.
pub const fmi2ModelExchange: fmi2Type = 0;
/// fmuType co-simulation.
pub const fmi2CoSimulation: fmi2Type = 1;

/// The kind of a status query (fmi2GetXxxStatus).
pub type fmi2StatusKind = c_int;

/// fmi2GetStatus: the status of an asynchronous fmi2DoStep.
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
/// fmi2GetStringStatus: what a pending step does.
pub const fmi2PendingStatus: fmi2StatusKind = 1;
/// fmi2GetRealStatus: the end of the last successful step.
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
/// fmi2GetBooleanStatus: the model ended the simulation.
pub const fmi2Terminated: fmi2StatusKind = 3;

/// The importer's logger (a printf-style variadic function).
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
>;
/// The importer's calloc (not used: canNotUseMemoryManagementFunctions).
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// The importer's free (not used).
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// The callback of an asynchronous step (never called).
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>;

/// The callbacks of fmi2Instantiate.
#[repr(C)]
pub struct fmi2CallbackFunctions {
    /// The logger (required).
    pub logger: fmi2CallbackLogger,
    /// calloc (not used).
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// free (not used).
    pub freeMemory: fmi2CallbackFreeMemory,
    /// The end of an asynchronous step (not used).
    pub stepFinished: fmi2StepFinished,
    /// Passed back to the logger.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// What fmi2NewDiscreteStates reports (Model Exchange, FMI 2.0 section 3.2.2).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct fmi2EventInfo {
    /// Another event iteration is needed (never).
    pub newDiscreteStatesNeeded: fmi2Boolean,
    /// The model ended the simulation.
    pub terminateSimulation: fmi2Boolean,
    /// The nominals changed (never).
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    /// The event changed the continuous states.
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    /// `nextEventTime` holds the next time event.
    pub nextEventTimeDefined: fmi2Boolean,
    /// The next time event.
    pub nextEventTime: fmi2Real,
}
