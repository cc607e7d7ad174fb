//! FMI 2.0: co-simulation and Model Exchange, generic over the model. Each function is the
//! core's body ([`crate::core`]) with FMI 2.0's names, masks ([`machine`]) and C types
//! ([`ffi`]), or, where FMI 2.0 has something of its own (fmi2Instantiate, fmi2DoStep and the
//! status queries, the String functions, the fmi2EventInfo), its own body here.
//! [`crate::export_fmu!`] ([`export`]) wraps each in a `#[no_mangle] extern "C"` function.
//! Every function catches unwinding and checks its pointers and the call-order state before it
//! touches anything.
//!
//! Each `unsafe fn` here has the contract of the FMI 2.0 function of the same name: every
//! pointer argument is null or valid as FMI 2.0 describes it (arrays of the given length, the
//! component from fmi2Instantiate of this FMU or another of this layer, not freed, and not used
//! by two calls at the same time).
//!
//! - [`ffi`]: the C types; [`machine`]: the states' names, the masks, [`machine::V2`];
//! - [`lifecycle`], [`values`], [`step`], [`fmu_state`]: co-simulation (and what Model Exchange
//!   shares with it); [`me`]: Model Exchange; [`derivatives`]: the directional (and adjoint)
//!   derivatives;
//! - [`xml`]: the modelDescription.xml and the GUID; [`export`]: [`crate::export_fmu!`].
#![allow(
    clippy::missing_safety_doc,
    clippy::too_many_arguments,
    non_upper_case_globals
)]

pub mod derivatives;
pub mod export;
pub mod ffi;
pub mod fmu_state;
pub mod lifecycle;
pub mod machine;
pub mod me;
pub mod step;
pub mod values;
pub mod xml;

pub use derivatives::*;
pub use fmu_state::*;
pub use lifecycle::*;
pub use me::*;
pub use step::*;
pub use values::*;

use crate::core::model::FmuModel;
use ffi::{fmi2Component, fmi2Status};
use std::os::raw::c_char;

/// fmi2GetTypesPlatform: "default".
pub fn types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// fmi2GetVersion: "2.0".
pub fn version() -> *const c_char {
    c"2.0".as_ptr()
}

/// An optional function this FMU does not provide (its capability flag is false): fmi2Error
/// with a message, in the states of `mask`.
pub unsafe fn unsupported<M: FmuModel>(
    c: fmi2Component,
    func: &str,
    why: &str,
    mask: u32,
) -> fmi2Status {
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { crate::core::guard::unsupported::<M>(&machine::V2, c, func, why, mask) }
}
