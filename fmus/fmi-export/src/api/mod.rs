//! The FMI 2.0 co-simulation functions, generic over the model. [`crate::export_fmu!`] wraps each in
//! a `#[no_mangle] extern "C"` function. Every function here catches unwinding, checks its
//! pointers and the call-order state before it touches anything.
//!
//! The raw pointers of the C API are turned into references and slices in one place, [`ptr`]
//! and [`with`]; the functions themselves work on those. Each `unsafe fn` here has the contract of
//! the FMI 2.0 function of the same name: every pointer argument is null or valid as FMI 2.0
//! describes it (arrays of the given length, the component from fmi2Instantiate of this FMU or
//! another of this layer, not freed, and not used by two calls at the same time).
#![allow(
    clippy::missing_safety_doc,
    clippy::too_many_arguments,
    non_upper_case_globals
)]

pub(crate) mod fmu_state;
pub(crate) mod lifecycle;
pub(crate) mod ptr;
pub(crate) mod step;
pub(crate) mod values;

pub use fmu_state::*;
pub use lifecycle::*;
pub use step::*;
pub use values::*;

use crate::ffi::*;
use crate::instance::{instance_magic, Instance};
use crate::machine::{Version, ERROR, FATAL, V2};
use crate::{Category, FmuModel, Log, ModelError};
use std::os::raw::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};

pub fn types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn version() -> *const c_char {
    c"2.0".as_ptr()
}

/// The instance behind `c` if it is an instance of model `M`: null, misaligned and foreign
/// pointers (another model's instances, freed instances) give `None`.
///
/// # Safety
/// `c` is null or was returned by fmi2Instantiate of an FMU of this layer and is used by no other
/// call at the same time.
pub(crate) unsafe fn instance<'a, M: FmuModel>(c: fmi2Component) -> Option<&'a mut Instance<M>> {
    if c.is_null() || !c.cast::<u64>().is_aligned() {
        return None;
    }
    // SAFETY: `c` is non-null and aligned and, by the contract, points to a live instance of some
    // model of this layer; every `Instance<_>` is `repr(C)` with its `u64` magic first, so the
    // first 8 bytes are initialized and readable whatever the model.
    let magic = unsafe { c.cast::<u64>().read() };
    if magic != instance_magic::<M>() {
        return None;
    }
    // SAFETY: the magic says the instance is an `Instance<M>` (the magic of each model differs);
    // the contract says no other call uses it now, so this is the only reference for `'a`.
    Some(unsafe { &mut *c.cast::<Instance<M>>() })
}

/// [`with_in`] for FMI 2.0.
///
/// # Safety
/// As [`instance`].
unsafe fn with<M: FmuModel>(
    c: fmi2Component,
    func: &str,
    mask: u32,
    f: impl FnOnce(&mut Instance<M>) -> fmi2Status,
) -> fmi2Status {
    // SAFETY: the contract of `with` is that of `with_in`.
    unsafe { with_in::<M>(&V2, c, func, mask, f) }
}

/// Run `f` on the instance behind `c` if the current state is in `mask` (a mask of the state
/// machine of version `v`); otherwise log an illegal call sequence. Catches panics (Fatal), and
/// applies the status escalation: an Error moves the instance to the error state, Fatal to the
/// fatal state. The status values of FMI 2.0 and 3.0 are the same integers.
///
/// # Safety
/// As [`instance`].
pub(crate) unsafe fn with_in<M: FmuModel>(
    v: &Version,
    c: fmi2Component,
    func: &str,
    mask: u32,
    f: impl FnOnce(&mut Instance<M>) -> fmi2Status,
) -> fmi2Status {
    // SAFETY: the contract of `with` is that of `instance`.
    let Some(inst) = (unsafe { instance::<M>(c) }) else {
        return fmi2Error;
    };
    if inst.run.state & mask == 0 {
        if inst.run.state == FATAL {
            return fmi2Error;
        }
        let msg = format!(
            "{func}: Illegal call sequence (the FMU is in state {}).",
            (v.state_name)(inst.run.state)
        );
        inst.core.error(&msg);
        return fmi2Error;
    }
    inst.core.worst = fmi2OK;
    let status = match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(s) => s.max(inst.core.worst),
        Err(_) => {
            inst.core.log(
                fmi2Fatal,
                Category::StatusFatal,
                &format!("{func}: internal error (panic caught)."),
            );
            inst.run.state = FATAL;
            return fmi2Fatal;
        }
    };
    if status == fmi2Error {
        inst.run.state = ERROR;
    } else if status == fmi2Fatal {
        inst.run.state = FATAL;
    }
    if inst.core.enabled(Category::All) {
        inst.core.log(
            fmi2OK,
            Category::All,
            &format!("{func} -> {}", (v.status_name)(status)),
        );
    }
    status
}

pub(crate) fn status_name(s: fmi2Status) -> &'static str {
    match s {
        fmi2OK => "fmi2OK",
        fmi2Warning => "fmi2Warning",
        fmi2Discard => "fmi2Discard",
        fmi2Error => "fmi2Error",
        fmi2Fatal => "fmi2Fatal",
        _ => "fmi2Pending",
    }
}

pub(crate) fn model_status(
    inst: &mut Instance<impl FmuModel>,
    func: &str,
    e: ModelError,
) -> fmi2Status {
    match e {
        ModelError::Error(m) => {
            inst.core.error(&format!("{func}: {m}"));
            fmi2Error
        }
        ModelError::Discard(m) => {
            inst.core.log(
                fmi2Discard,
                Category::StatusDiscard,
                &format!("{func}: {m}"),
            );
            fmi2Discard
        }
    }
}

/// An optional function this FMU does not provide (its capability flag is false).
pub unsafe fn unsupported<M: FmuModel>(
    c: fmi2Component,
    func: &str,
    why: &str,
    mask: u32,
) -> fmi2Status {
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe {
        with::<M>(c, func, mask, |inst| {
            inst.core.error(&format!("{func}: not supported ({why})."));
            fmi2Error
        })
    }
}
