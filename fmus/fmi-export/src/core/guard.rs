//! The guard every FMI function of both versions runs through ([`with_in`]): the instance behind
//! the C pointer ([`instance`]), the call-order check against the function's mask, panics caught
//! (fatal), and the status escalation (an error moves the instance to the error state). The
//! version's names come in a [`Version`]; each version wraps it with its own
//! ([`crate::fmi2::machine::with`], [`crate::fmi3::machine::with3`]).

use crate::core::instance::{instance_magic, Instance};
use crate::core::log::{Category, Log};
use crate::core::machine::{Version, ERROR, FATAL};
use crate::core::model::{FmuModel, ModelError};
use crate::core::status::*;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The instance behind `c` if it is an instance of model `M`: null, misaligned and foreign
/// pointers (another model's instances, freed instances) give `None`.
///
/// # Safety
/// `c` is null or was returned by an instantiate function of an FMU of this layer and is used by no other
/// call at the same time.
pub unsafe fn instance<'a, M: FmuModel>(c: Component) -> Option<&'a mut Instance<M>> {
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

/// Run `f` on the instance behind `c` if the current state is in `mask` (a mask of the state
/// machine of version `v`); otherwise log an illegal call sequence. Catches panics (Fatal), and
/// applies the status escalation: an Error moves the instance to the error state, Fatal to the
/// fatal state. The status values of FMI 2.0 and 3.0 are the same integers.
///
/// # Safety
/// As [`instance`].
pub unsafe fn with_in<M: FmuModel>(
    v: &Version,
    c: Component,
    func: &str,
    mask: u32,
    f: impl FnOnce(&mut Instance<M>) -> fmiStatus,
) -> fmiStatus {
    // SAFETY: the contract of `with` is that of `instance`.
    let Some(inst) = (unsafe { instance::<M>(c) }) else {
        return fmiError;
    };
    if inst.run.state & mask == 0 {
        if inst.run.state == FATAL {
            return fmiError;
        }
        let msg = format!(
            "{func}: Illegal call sequence (the FMU is in state {}).",
            (v.state_name)(inst.run.state)
        );
        inst.core.error(&msg);
        return fmiError;
    }
    inst.core.worst = fmiOK;
    let status = match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(s) => s.max(inst.core.worst),
        Err(_) => {
            inst.core.log(
                fmiFatal,
                Category::StatusFatal,
                &format!("{func}: internal error (panic caught)."),
            );
            inst.run.state = FATAL;
            return fmiFatal;
        }
    };
    if status == fmiError {
        inst.run.state = ERROR;
    } else if status == fmiFatal {
        inst.run.state = FATAL;
    }
    if inst.core.enabled(Category::All) {
        inst.core.log(
            fmiOK,
            Category::All,
            &format!("{func} -> {}", (v.status_name)(status)),
        );
    }
    status
}

/// The status of a model error `e` of the call `func`, logged: fmiError for
/// [`ModelError::Error`], fmiDiscard for [`ModelError::Discard`].
pub fn model_status(inst: &mut Instance<impl FmuModel>, func: &str, e: ModelError) -> fmiStatus {
    match e {
        ModelError::Error(m) => {
            inst.core.error(&format!("{func}: {m}"));
            fmiError
        }
        ModelError::Discard(m) => {
            inst.core
                .log(fmiDiscard, Category::StatusDiscard, &format!("{func}: {m}"));
            fmiDiscard
        }
    }
}

/// A function this FMU does not provide (its capability flag is false, or it needs variables the
/// FMU does not have): fmiError with a message, in the states of `mask` of version `v`.
///
/// # Safety
/// As [`instance`].
pub unsafe fn unsupported<M: FmuModel>(
    v: &Version,
    c: Component,
    func: &str,
    why: &str,
    mask: u32,
) -> fmiStatus {
    // SAFETY: `c` is passed on under this function's contract.
    unsafe {
        with_in::<M>(v, c, func, mask, |inst| {
            inst.core.error(&format!("{func}: not supported ({why})."));
            fmiError
        })
    }
}
