//! The FMI 3.0 C types (fmi3PlatformTypes.h, fmi3FunctionTypes.h), written out for export.
//!
//! `fmi3Boolean` is C's `bool` (one byte). The exported functions take it as a `u8` argument
//! and read arrays of it as bytes, so that a byte other than 0 or 1 from an importer is a value
//! to check (as FMI 2.0's fmi2Boolean is), never undefined behaviour; what they write is 0 or 1.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::os::raw::{c_char, c_int, c_void};

/// An FMU instance (what the fmi3Instantiate functions return).
pub type fmi3Instance = *mut c_void;
/// The importer's pointer passed back to its logger.
pub type fmi3InstanceEnvironment = *mut c_void;
/// An FMU state (what fmi3GetFMUState hands out).
pub type fmi3FMUState = *mut c_void;
/// A value reference.
pub type fmi3ValueReference = u32;
/// fmi3Float32.
pub type fmi3Float32 = f32;
/// fmi3Float64.
pub type fmi3Float64 = f64;
/// fmi3Int8.
pub type fmi3Int8 = i8;
/// fmi3UInt8.
pub type fmi3UInt8 = u8;
/// fmi3Int16.
pub type fmi3Int16 = i16;
/// fmi3UInt16.
pub type fmi3UInt16 = u16;
/// fmi3Int32.
pub type fmi3Int32 = i32;
/// fmi3UInt32.
pub type fmi3UInt32 = u32;
/// fmi3Int64.
pub type fmi3Int64 = i64;
/// fmi3UInt64.
pub type fmi3UInt64 = u64;
/// C `bool`, as a byte (see the module documentation).
pub type fmi3Boolean = u8;

/// True.
pub const fmi3True: fmi3Boolean = 1;
/// False.
pub const fmi3False: fmi3Boolean = 0;

/// fmi3Char (char).
pub type fmi3Char = c_char;
/// A NUL-terminated string.
pub type fmi3String = *const fmi3Char;
/// A byte.
pub type fmi3Byte = u8;
/// A Binary value (a pointer to bytes).
pub type fmi3Binary = *const fmi3Byte;
/// A clock value (C bool, as a byte).
pub type fmi3Clock = u8;
/// The status of an FMI 3.0 call.
pub type fmi3Status = c_int;

/// All is well.
pub const fmi3OK: fmi3Status = 0;
/// Things are not quite right; the computation can go on.
pub const fmi3Warning: fmi3Status = 1;
/// This step or value could not be computed.
pub const fmi3Discard: fmi3Status = 2;
/// The call failed; the instance is in the error state.
pub const fmi3Error: fmi3Status = 3;
/// The instance is unusable.
pub const fmi3Fatal: fmi3Status = 4;

/// The kind of a dependency (fmi3GetVariableDependencies).
pub type fmi3DependencyKind = c_int;

/// Independent.
pub const fmi3Independent: fmi3DependencyKind = 0;
/// Constant factor.
pub const fmi3Constant: fmi3DependencyKind = 1;
/// Factor of fixed parameters.
pub const fmi3Fixed: fmi3DependencyKind = 2;
/// Factor of tunable parameters.
pub const fmi3Tunable: fmi3DependencyKind = 3;
/// Factor of discrete variables.
pub const fmi3Discrete: fmi3DependencyKind = 4;
/// No particular structure.
pub const fmi3Dependent: fmi3DependencyKind = 5;

/// The qualifier of a clock interval.
pub type fmi3IntervalQualifier = c_int;

/// `fmi3LogMessageCallback`: no instance name and no format string (the message is plain text).
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;

/// The callbacks this FMU never calls (no intermediate update, no clocks, no preemption): only
/// their pointers pass through the instantiate functions.
pub type fmi3Callback = *const c_void;
