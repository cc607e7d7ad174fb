//! fmi3GetXxx and fmi3SetXxx: Float64, Int32 and Boolean through the getters and setters FMI 2.0
//! uses ([`crate::api::values`]: the same lookup, set-time rules and messages), every other type
//! (the FMU has no variables of it) answered with fmi3Error naming the value reference.

use super::with3;
use crate::api::ptr::slice;
use crate::api::values::{check_integer, check_real, get_in, set_in};
use crate::ffi3::*;
use crate::instance::Instance;
use crate::machine3::*;
use crate::vars::{Ty, VarDef};
use crate::FmuModel;

/// The variables are scalars: `nValues` must equal `nValueReferences`. Otherwise fmi3Error.
///
/// # Safety
/// `c` as for [`with3`].
unsafe fn scalars<M: FmuModel>(
    c: fmi3Instance,
    func: &str,
    mask: u32,
    nvr: usize,
    n_values: usize,
) -> Option<fmi3Status> {
    if nvr == n_values {
        return None;
    }
    let f = |inst: &mut Instance<M>| {
        inst.core.error(&format!(
            "{func}: nValues = {n_values} but nValueReferences = {nvr} (the FMU has only scalar variables)."
        ));
        fmi3Error
    };
    // SAFETY: `c` is passed on under this function's contract.
    Some(unsafe { with3::<M>(c, func, mask, f) })
}

/// The Float64 variables after the table's: `time` ([`crate::xml3::time_vr`]) and the event
/// indicators ([`crate::xml3_me::indicator_vr`], the values fmi3GetEventIndicators gives).
fn extra_float64<M: FmuModel>(inst: &Instance<M>, vr: u32) -> Option<f64> {
    if vr == crate::xml3::time_vr::<M>() {
        return Some(inst.run.time);
    }
    let i = crate::xml3_me::indicator_of::<M>(vr)?;
    let mut z = vec![0.0; crate::api_me::n_indicators::<M>()];
    let run = &inst.run;
    run.model.me_event_indicators(&run.values, run.time, &mut z);
    z.get(i).copied()
}

pub unsafe fn get_float64<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    let func = "fmi3GetFloat64";
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe {
        if let Some(s) = scalars::<M>(c, func, MASK_GET, nvr, n_values) {
            return s;
        }
        let read = |inst: &Instance<M>, i: usize| inst.run.values.real[i];
        get_in::<M, f64>(
            &V3,
            MASK_GET,
            c,
            func,
            Ty::Real,
            vr,
            nvr,
            v,
            read,
            extra_float64,
        )
    }
}

pub unsafe fn get_int32<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *mut fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    let func = "fmi3GetInt32";
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe {
        if let Some(s) = scalars::<M>(c, func, MASK_GET, nvr, n_values) {
            return s;
        }
        let read = |inst: &Instance<M>, i: usize| inst.run.values.integer[i];
        get_in::<M, i32>(
            &V3,
            MASK_GET,
            c,
            func,
            Ty::Integer,
            vr,
            nvr,
            v,
            read,
            |_, _| None,
        )
    }
}

pub unsafe fn get_boolean<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *mut fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    let func = "fmi3GetBoolean";
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe {
        if let Some(s) = scalars::<M>(c, func, MASK_GET, nvr, n_values) {
            return s;
        }
        let read = |inst: &Instance<M>, i: usize| u8::from(inst.run.values.boolean[i]);
        get_in::<M, u8>(
            &V3,
            MASK_GET,
            c,
            func,
            Ty::Boolean,
            vr,
            nvr,
            v,
            read,
            |_, _| None,
        )
    }
}

fn check_boolean(_: &VarDef, x: u8) -> Result<(), String> {
    if x == fmi3False || x == fmi3True {
        Ok(())
    } else {
        Err("is neither fmi3True (1) nor fmi3False (0)".into())
    }
}

pub unsafe fn set_float64<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *const fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    let func = "fmi3SetFloat64";
    let store = |inst: &mut Instance<M>, i: usize, x: f64| inst.run.values.real[i] = x;
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe {
        if let Some(s) = scalars::<M>(c, func, MASK_SET, nvr, n_values) {
            return s;
        }
        set_in::<M, f64>(
            &V3,
            MASK_SET,
            c,
            func,
            Ty::Real,
            vr,
            nvr,
            v,
            check_real,
            store,
        )
    }
}

pub unsafe fn set_int32<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *const fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    let func = "fmi3SetInt32";
    let store = |inst: &mut Instance<M>, i: usize, x: i32| inst.run.values.integer[i] = x;
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe {
        if let Some(s) = scalars::<M>(c, func, MASK_SET, nvr, n_values) {
            return s;
        }
        set_in::<M, i32>(
            &V3,
            MASK_SET,
            c,
            func,
            Ty::Integer,
            vr,
            nvr,
            v,
            check_integer,
            store,
        )
    }
}

pub unsafe fn set_boolean<M: FmuModel>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    v: *const fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    let func = "fmi3SetBoolean";
    let store = |inst: &mut Instance<M>, i: usize, x: u8| inst.run.values.boolean[i] = x != 0;
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe {
        if let Some(s) = scalars::<M>(c, func, MASK_SET, nvr, n_values) {
            return s;
        }
        set_in::<M, u8>(
            &V3,
            MASK_SET,
            c,
            func,
            Ty::Boolean,
            vr,
            nvr,
            v,
            check_boolean,
            store,
        )
    }
}

/// A getter or setter of a type the FMU has no variables of (`ty` as FMI 3.0 names it): with
/// value references, fmi3Error naming the first and what it is; with none, fmi3OK.
///
/// # Safety
/// `vr` is null or an array of `nvr` value references, `c` as for [`with3`].
pub unsafe fn no_variables<M: FmuModel>(
    c: fmi3Instance,
    func: &str,
    ty: &str,
    mask: u32,
    vr: *const fmi3ValueReference,
    nvr: usize,
) -> fmi3Status {
    let f = |inst: &mut Instance<M>| {
        if nvr == 0 {
            return fmi3OK;
        }
        // SAFETY: by the contract, `vr` is null or an array of `nvr` value references.
        let Some(&r) = unsafe { slice(vr, nvr) }.and_then(<[_]>::first) else {
            inst.core.error(&format!(
                "{func}: valueReferences is null with nValueReferences = {nvr}."
            ));
            return fmi3Error;
        };
        let what = match M::VARIABLES.get(r as usize) {
            Some(d) => format!(
                "value reference {r} is {}, a {} variable, not a {ty} one",
                d.name,
                (V3.type_name)(d.kind.ty())
            ),
            None => format!("unknown value reference {r}"),
        };
        inst.core.error(&format!(
            "{func}: {what} ({} has no {ty} variables).",
            M::MODEL_IDENTIFIER
        ));
        fmi3Error
    };
    // SAFETY: `c` is passed on under this function's contract.
    unsafe { with3::<M>(c, func, mask, f) }
}
