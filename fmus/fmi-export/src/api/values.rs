//! fmi2GetXxx and fmi2SetXxx: value references resolved through the variable table, the set-time
//! checks of FMI 2.0 (causality and variability per state, finiteness, the table's min/max), and
//! the lazy computation of the outputs after a set.

use super::ptr::{slice, slice_out};
use super::{model_status, with, with_in};
use crate::ffi::*;
use crate::instance::Instance;
use crate::machine::*;
use crate::vars::{lookup, Causality, Kind, Ty, VarDef, Variability};
use crate::FmuModel;

/// Bring outputs up to date before a get or a step (the FMU computes lazily after sets).
pub(crate) fn refresh<M: FmuModel>(inst: &mut Instance<M>, func: &str) -> fmi2Status {
    if inst.me {
        return crate::api_me::refresh(inst, func);
    }
    let run = &mut inst.run;
    if !run.dirty || run.state & (INITIALIZATION_MODE | STEP_COMPLETE) == 0 {
        return fmi2OK;
    }
    let t = run.time;
    let r = if run.state == INITIALIZATION_MODE {
        run.model.initialize(&mut run.values, t, &mut inst.core)
    } else {
        run.model.calculate(&mut run.values, t, &mut inst.core)
    };
    match r {
        Ok(()) => {
            inst.run.dirty = false;
            fmi2OK
        }
        Err(e) => model_status(inst, func, e),
    }
}

/// Shared body of the getters of both FMI versions: resolve each value reference of type `ty`
/// and write its value (`read` gets the variable's position in its type's vector). With
/// `v.has_time`, a Real value reference after the table's is first offered to `extra` (FMI
/// 3.0's `time` and event indicators, [`crate::api3::get_float64`]).
///
/// # Safety
/// `vr` and `out` are null or arrays of `n` elements, `c` as for [`with`].
pub(crate) unsafe fn get_in<M: FmuModel, T: Copy>(
    v: &Version,
    mask: u32,
    c: fmi2Component,
    func: &str,
    ty: Ty,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut T,
    read: impl Fn(&Instance<M>, usize) -> T,
    extra: impl Fn(&Instance<M>, u32) -> Option<T>,
) -> fmi2Status {
    let f = |inst: &mut Instance<M>| {
        if n == 0 {
            return fmi2OK;
        }
        // SAFETY: by the contract, `vr` and `out` are null or arrays of `n` elements, `out` not
        // overlapping `vr` (FMI 2.0, fmi2GetXxx).
        let (Some(vr), Some(out)) = (unsafe { slice(vr, n) }, unsafe { slice_out(out, n) }) else {
            inst.core.error(&format!(
                "{func}: vr or value array is null with nvr = {n}."
            ));
            return fmi2Error;
        };
        let s = refresh(inst, func);
        if s > fmi2Warning {
            return s;
        }
        for (&r, o) in vr.iter().zip(out.iter_mut()) {
            if v.has_time && ty == Ty::Real && r as usize >= M::VARIABLES.len() {
                if let Some(x) = extra(inst, r) {
                    o.write(x);
                    continue;
                }
            }
            match lookup(M::VARIABLES, r, ty, v.type_name) {
                Ok(d) => {
                    o.write(read(inst, d.index as usize));
                }
                Err(why) => {
                    inst.core.error(&format!("{func}: {why}."));
                    return fmi2Error;
                }
            }
        }
        s
    };
    // SAFETY: `c` is passed on under this function's contract.
    unsafe { with_in::<M>(v, c, func, mask, f) }
}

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

pub unsafe fn get_string<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _v: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe { no_strings::<M>(c, "fmi2GetString", MASK_GET, vr, n) }
}

pub unsafe fn set_string<M: FmuModel>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _v: *const fmi2String,
) -> fmi2Status {
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe { no_strings::<M>(c, "fmi2SetString", MASK_SET, vr, n) }
}

/// Whether `d` may be set in `state` (FMI 2.0, section 4.2.4 and the fmi2SetXXX conditions; FMI
/// 3.0, the same rules in its Step Mode, which has the bit of FMI 2.0's stepComplete).
fn settable(d: &VarDef, state: u32) -> Result<(), &'static str> {
    match d.causality {
        Causality::Output | Causality::CalculatedParameter | Causality::Local => {
            return Err("is not an input or parameter and can never be set");
        }
        _ => {}
    }
    if d.variability == Variability::Constant {
        return Err("is a constant");
    }
    if state & (STEP_COMPLETE | EVENT_MODE) != 0 {
        let ok = d.causality == Causality::Input
            || (d.causality == Causality::Parameter && d.variability == Variability::Tunable);
        if !ok {
            return Err("is a fixed parameter and cannot be set after initialization");
        }
    }
    // Model Exchange, Continuous-Time Mode: only continuous inputs (FMI 2.0, section 3.2.3).
    if state == CONTINUOUS_TIME_MODE
        && (d.causality != Causality::Input || d.variability != Variability::Continuous)
    {
        return Err("is not a continuous input and can only be set in Event Mode");
    }
    Ok(())
}

/// Shared body of the setters of both FMI versions. All values are checked before any is stored,
/// so a rejected call changes nothing (`store` gets the variable's position in its type's
/// vector).
///
/// # Safety
/// `vr` and `vals` are null or arrays of `n` elements, `c` as for [`with`].
pub(crate) unsafe fn set_in<M: FmuModel, T: Copy + std::fmt::Display>(
    v: &Version,
    mask: u32,
    c: fmi2Component,
    func: &str,
    ty: Ty,
    vr: *const fmi2ValueReference,
    n: usize,
    vals: *const T,
    check: impl Fn(&VarDef, T) -> Result<(), String>,
    store: impl Fn(&mut Instance<M>, usize, T),
) -> fmi2Status {
    let f = |inst: &mut Instance<M>| {
        if n == 0 {
            return fmi2OK;
        }
        // SAFETY: by the contract, `vr` and `vals` are null or arrays of `n` elements that the
        // importer does not change during the call (FMI 2.0, fmi2SetXxx).
        let (Some(vr), Some(vals)) = (unsafe { slice(vr, n) }, unsafe { slice(vals, n) }) else {
            inst.core.error(&format!(
                "{func}: vr or value array is null with nvr = {n}."
            ));
            return fmi2Error;
        };
        for (&r, &x) in vr.iter().zip(vals) {
            let d = match lookup(M::VARIABLES, r, ty, v.type_name) {
                Ok(d) => d,
                Err(why) => {
                    inst.core.error(&format!("{func}: {why}."));
                    return fmi2Error;
                }
            };
            if let Err(why) = settable(d, inst.run.state) {
                inst.core.error(&format!(
                    "{func}: {} (vr {r}) {why} (state {}).",
                    d.name,
                    (v.state_name)(inst.run.state)
                ));
                return fmi2Error;
            }
            if let Err(why) = check(d, x) {
                inst.core
                    .error(&format!("{func}: {} (vr {r}) = {x} {why}.", d.name));
                return fmi2Error;
            }
        }
        for (&r, &x) in vr.iter().zip(vals) {
            if let Some(d) = M::VARIABLES.get(r as usize) {
                store(inst, d.index as usize, x);
            }
        }
        inst.run.dirty = true;
        fmi2OK
    };
    // SAFETY: `c` is passed on under this function's contract.
    unsafe { with_in::<M>(v, c, func, mask, f) }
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

pub(crate) fn check_real(d: &VarDef, x: f64) -> Result<(), String> {
    if !x.is_finite() {
        return Err("is not finite".into());
    }
    if let Kind::Real { min, max, .. } = d.kind {
        if min.is_some_and(|m| x < m) || max.is_some_and(|m| x > m) {
            return Err(format!(
                "is outside its range [{}, {}]",
                min.map_or("-inf".into(), |m| m.to_string()),
                max.map_or("inf".into(), |m| m.to_string())
            ));
        }
    }
    Ok(())
}

pub(crate) fn check_integer(d: &VarDef, x: i32) -> Result<(), String> {
    if let Kind::Integer { min, max, .. } = d.kind {
        if min.is_some_and(|m| x < m) || max.is_some_and(|m| x > m) {
            return Err(format!(
                "is outside its range [{}, {}]",
                min.unwrap_or(i32::MIN),
                max.unwrap_or(i32::MAX)
            ));
        }
    }
    Ok(())
}

fn check_boolean(_: &VarDef, x: i32) -> Result<(), String> {
    if x == fmi2False || x == fmi2True {
        Ok(())
    } else {
        Err("is neither fmi2True (1) nor fmi2False (0)".into())
    }
}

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
