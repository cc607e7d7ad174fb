//! The status values of an FMI call. FMI 2.0's `fmi2Status` and FMI 3.0's `fmi3Status` are the
//! same C `int` with the same values (fmi2OK = fmi3OK = 0, ..., fmi2Fatal = fmi3Fatal = 4), so
//! the version-neutral core returns these and each version's functions pass them on unchanged.
#![allow(non_upper_case_globals, non_camel_case_types)]

use std::os::raw::c_int;

/// The status of an FMI call (`fmi2Status`, `fmi3Status`).
pub type fmiStatus = c_int;
/// fmi2OK, fmi3OK.
pub const fmiOK: fmiStatus = 0;
/// fmi2Warning, fmi3Warning.
pub const fmiWarning: fmiStatus = 1;
/// fmi2Discard, fmi3Discard.
pub const fmiDiscard: fmiStatus = 2;
/// fmi2Error, fmi3Error.
pub const fmiError: fmiStatus = 3;
/// fmi2Fatal, fmi3Fatal.
pub const fmiFatal: fmiStatus = 4;

/// What an FMI instance pointer is (`fmi2Component`, `fmi3Instance`).
pub type Component = *mut std::ffi::c_void;
/// What an FMU state pointer is (`fmi2FMUstate`, `fmi3FMUState`).
pub type FmuStatePtr = *mut std::ffi::c_void;
