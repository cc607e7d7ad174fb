//! The FMI 3.0 functions (co-simulation, and Model Exchange in `me` over the shared bodies of
//! [`crate::api_me`]), generic over the model, on the same instance, state,
//! checks, logging and status escalation as the FMI 2.0 functions of [`crate::api`]: the shared
//! bodies take the version's [`crate::machine::Version`] and masks of [`crate::machine3`].
//! [`crate::export_fmu!`] wraps each in a `#[no_mangle] extern "C"` function. Every function
//! catches unwinding and checks its pointers and the call-order state before it touches anything.
//!
//! Each `unsafe fn` here has the contract of the FMI 3.0 function of the same name: every pointer
//! argument is null or valid as FMI 3.0 describes it (arrays of the given length, the instance
//! from fmi3InstantiateCoSimulation of this FMU or another of this layer, not freed, and not
//! used by two calls at the same time).
#![allow(
    clippy::missing_safety_doc,
    clippy::too_many_arguments,
    non_upper_case_globals
)]

mod lifecycle;
mod me;
mod step;
mod values;

pub use lifecycle::*;
pub use me::*;
pub use step::*;
pub use values::*;

use crate::api::with_in;
use crate::ffi3::*;
use crate::instance::Instance;
use crate::machine3::V3;
use crate::FmuModel;
use std::os::raw::c_char;

pub fn version() -> *const c_char {
    c"3.0".as_ptr()
}

/// [`crate::api::with_in`] for FMI 3.0.
///
/// # Safety
/// `c` is null or an instance of this layer, used by no other call at the same time.
pub(crate) unsafe fn with3<M: FmuModel>(
    c: fmi3Instance,
    func: &str,
    mask: u32,
    f: impl FnOnce(&mut Instance<M>) -> fmi3Status,
) -> fmi3Status {
    // SAFETY: the contract of `with3` is that of `with_in`.
    unsafe { with_in::<M>(&V3, c, func, mask, f) }
}

/// A function this FMU does not provide (its capability flag is false, or it needs variables the
/// FMU does not have): fmi3Error with a message, in the states of `mask`.
pub unsafe fn unsupported<M: FmuModel>(
    c: fmi3Instance,
    func: &str,
    why: &str,
    mask: u32,
) -> fmi3Status {
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe {
        with3::<M>(c, func, mask, |inst| {
            inst.core.error(&format!("{func}: not supported ({why})."));
            fmi3Error
        })
    }
}

/// The FMU state functions of FMI 3.0: the bodies of [`crate::api::fmu_state`] with its names,
/// masks, instantiationToken and states.
static KIT3: crate::api::fmu_state::Kit = crate::api::fmu_state::Kit {
    v: &V3,
    get: "fmi3GetFMUState",
    set: "fmi3SetFMUState",
    free: "fmi3FreeFMUState",
    size: "fmi3SerializedFMUStateSize",
    serialize: "fmi3SerializeFMUState",
    deserialize: "fmi3DeserializeFMUState",
    mask_get: crate::machine3::MASK_GET_FMU_STATE,
    mask_set: crate::machine3::MASK_SET_FMU_STATE,
    mask_free: crate::machine3::MASK_FREE_FMU_STATE,
    v3: true,
    states: &crate::machine3::SNAPSHOT_STATES,
};

/// The FMI 3.0 FMU state functions: each the shared body with [`KIT3`].
macro_rules! v3 {
    ($($name:ident => $inner:ident ( $($arg:ident : $t:ty),* );)*) => {$(
        pub unsafe fn $name<M: FmuModel>(c: fmi3Instance, $($arg: $t),*) -> fmi3Status {
            // SAFETY: the arguments are passed on under this function's contract (the module's).
            unsafe { crate::api::fmu_state::$inner::<M>(&KIT3, c, $($arg),*) }
        }
    )*};
}
v3! {
    get_fmu_state => get_in(s: *mut fmi3FMUState);
    set_fmu_state => set_in(s: fmi3FMUState);
    free_fmu_state => free_in(s: *mut fmi3FMUState);
    serialized_fmu_state_size => size_in(s: fmi3FMUState, size: *mut usize);
}

pub unsafe fn serialize_fmu_state<M: FmuModel>(
    c: fmi3Instance,
    s: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    // SAFETY: the arguments are passed on under this function's contract (the module's); the
    // bytes are bytes whatever their signedness.
    unsafe { crate::api::fmu_state::serialize_in::<M>(&KIT3, c, s, bytes.cast(), size) }
}

pub unsafe fn deserialize_fmu_state<M: FmuModel>(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    s: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: as above.
    unsafe { crate::api::fmu_state::deserialize_in::<M>(&KIT3, c, bytes.cast(), size, s) }
}
