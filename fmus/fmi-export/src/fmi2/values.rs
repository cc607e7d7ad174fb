//! fmi2GetXxx and fmi2SetXxx: the bodies of [`crate::core::values`] with FMI 2.0's names, masks
//! and Boolean check; fmi2GetString and fmi2SetString (no model has String variables).

use super::ffi::*;
use super::machine::{with, MASK_GET, MASK_SET, V2};
use crate::core::instance::Instance;
use crate::core::model::FmuModel;
use crate::core::ptr::slice;
use crate::core::values::{check_integer, check_real, get_in, set_in};
use crate::core::vars::{Ty, VarDef};

/// [`get_in`] for FMI 2.0.
///
/// # Safety
/// As [`get_in`].
unsafe fn get<M: FmuModel, T: Copy>(
    c: fmi2Component,
    func: &str,
    ty: Ty,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut T,
    read: impl Fn(&Instance<M>, usize) -> T,
) -> fmi2Status {
    // SAFETY: the arguments are passed on under this function's contract.
    let none = |_: &Instance<M>, _| None;
    unsafe { get_in::<M, T>(&V2, MASK_GET, c, func, ty, vr, n, out, &read, none) }
}

/// fmi2GetReal.
pub unsafe fn get_real<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *mut fmi2Real,
) -> fmi2Status {
    let read = |inst: &Instance<M>, r: usize| inst.run.values.real[r];
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe { get::<M, f64>(c, "fmi2GetReal", Ty::Real, vr, n, v, read) }
}

/// fmi2GetInteger.
pub unsafe fn get_integer<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *mut fmi2Integer,
) -> fmi2Status {
    let read = |inst: &Instance<M>, r: usize| inst.run.values.integer[r];
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe { get::<M, i32>(c, "fmi2GetInteger", Ty::Integer, vr, n, v, read) }
}

/// fmi2GetBoolean.
pub unsafe fn get_boolean<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *mut fmi2Boolean,
) -> fmi2Status {
    let read = |inst: &Instance<M>, r: usize| i32::from(inst.run.values.boolean[r]);
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe { get::<M, i32>(c, "fmi2GetBoolean", Ty::Boolean, vr, n, v, read) }
}

/// fmi2GetString and fmi2SetString: no model of this layer has String variables, so every value
/// reference is unknown.
///
/// # Safety
/// `vr` is null or an array of `n` value references, `c` as for [`with`].
unsafe fn no_strings<M: FmuModel>(
    c: fmi2Component,
    func: &str,
    mask: u32,
    vr: *const fmi2ValueReference,
    n: usize,
) -> fmi2Status {
    let f = |inst: &mut Instance<M>| {
        if n == 0 {
            return fmi2OK;
        }
        // SAFETY: by the contract, `vr` is null or an array of `n` value references.
        let r = unsafe { slice(vr, n) }.and_then(|v| v.first().copied());
        inst.core.error(&format!(
            "{func}: unknown value reference {} ({} has no String variables).",
            r.unwrap_or(0),
            M::MODEL_IDENTIFIER
        ));
        fmi2Error
    };
    // SAFETY: `c` is passed on under this function's contract.
    unsafe { with::<M>(c, func, mask, f) }
}

/// fmi2GetString: no String variables, so every value reference is unknown.
pub unsafe fn get_string<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _v: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe { no_strings::<M>(c, "fmi2GetString", MASK_GET, vr, n) }
}

/// fmi2SetString: no String variables, so every value reference is unknown.
pub unsafe fn set_string<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _v: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe { no_strings::<M>(c, "fmi2SetString", MASK_SET, vr, n) }
}

/// [`set_in`] for FMI 2.0.
///
/// # Safety
/// As [`set_in`].
unsafe fn set<M: FmuModel, T: Copy + std::fmt::Display>(
    c: fmi2Component,
    func: &str,
    ty: Ty,
    vr: *const fmi2ValueReference,
    n: usize,
    vals: *const T,
    check: impl Fn(&VarDef, T) -> Result<(), String>,
    store: impl Fn(&mut Instance<M>, usize, T),
) -> fmi2Status {
    // SAFETY: the arguments are passed on under this function's contract.
    unsafe { set_in::<M, T>(&V2, MASK_SET, c, func, ty, vr, n, vals, check, store) }
}

fn check_boolean(_: &VarDef, x: i32) -> Result<(), String> {
    if x == fmi2False || x == fmi2True {
        Ok(())
    } else {
        Err("is neither fmi2True (1) nor fmi2False (0)".into())
    }
}

/// fmi2SetReal.
pub unsafe fn set_real<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Real,
) -> fmi2Status {
    let store = |inst: &mut Instance<M>, r: usize, x: f64| inst.run.values.real[r] = x;
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe { set::<M, f64>(c, "fmi2SetReal", Ty::Real, vr, n, v, check_real, store) }
}

/// fmi2SetInteger.
pub unsafe fn set_integer<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Integer,
) -> fmi2Status {
    let store = |inst: &mut Instance<M>, r: usize, x: i32| inst.run.values.integer[r] = x;
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe {
        set::<M, i32>(
            c,
            "fmi2SetInteger",
            Ty::Integer,
            vr,
            n,
            v,
            check_integer,
            store,
        )
    }
}

/// fmi2SetBoolean.
pub unsafe fn set_boolean<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Boolean,
) -> fmi2Status {
    let store =
        |inst: &mut Instance<M>, r: usize, x: i32| inst.run.values.boolean[r] = x != fmi2False;
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe {
        set::<M, i32>(
            c,
            "fmi2SetBoolean",
            Ty::Boolean,
            vr,
            n,
            v,
            check_boolean,
            store,
        )
    }
}
