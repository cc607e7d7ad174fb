//! The bodies of the getters and setters of both versions: value references resolved through
//! the variable table, the set-time rules (causality and variability per state, finiteness, the
//! table's min/max), and the lazy computation of the outputs after a set ([`refresh`]).

#![allow(clippy::too_many_arguments)]

use crate::core::guard::{model_status, with_in};
use crate::core::instance::Instance;
use crate::core::machine::*;
use crate::core::model::FmuModel;
use crate::core::ptr::{slice, slice_out};
use crate::core::status::*;
use crate::core::vars::{lookup, Causality, Kind, Ty, VarDef, Variability};

/// Bring outputs up to date before a get or a step (the FMU computes lazily after sets).
pub fn refresh<M: FmuModel>(inst: &mut Instance<M>, func: &str) -> fmiStatus {
    if inst.me {
        return crate::core::model_exchange::refresh(inst, func);
    }
    let run = &mut inst.run;
    if !run.dirty || run.state & (INITIALIZATION_MODE | STEP_COMPLETE) == 0 {
        return fmiOK;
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
            fmiOK
        }
        Err(e) => model_status(inst, func, e),
    }
}

/// Shared body of the getters of both FMI versions: resolve each value reference of type `ty`
/// and write its value (`read` gets the variable's position in its type's vector). With
/// `v.has_time`, a Real value reference after the table's is first offered to `extra` (FMI
/// 3.0's `time` and event indicators, [`crate::fmi3::get_float64`]).
///
/// # Safety
/// `vr` and `out` are null or arrays of `n` elements, `c` as for [`with_in`].
pub unsafe fn get_in<M: FmuModel, T: Copy>(
    v: &Version,
    mask: u32,
    c: Component,
    func: &str,
    ty: Ty,
    vr: *const u32,
    n: usize,
    out: *mut T,
    read: impl Fn(&Instance<M>, usize) -> T,
    extra: impl Fn(&Instance<M>, u32) -> Option<T>,
) -> fmiStatus {
    let f = |inst: &mut Instance<M>| {
        if n == 0 {
            return fmiOK;
        }
        // SAFETY: by the contract, `vr` and `out` are null or arrays of `n` elements, `out` not
        // overlapping `vr` (FMI 2.0, fmi2GetXxx).
        let (Some(vr), Some(out)) = (unsafe { slice(vr, n) }, unsafe { slice_out(out, n) }) else {
            inst.core.error(&format!(
                "{func}: vr or value array is null with nvr = {n}."
            ));
            return fmiError;
        };
        let s = refresh(inst, func);
        if s > fmiWarning {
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
                    return fmiError;
                }
            }
        }
        s
    };
    // SAFETY: `c` is passed on under this function's contract.
    unsafe { with_in::<M>(v, c, func, mask, f) }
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
/// `vr` and `vals` are null or arrays of `n` elements, `c` as for [`with_in`].
pub unsafe fn set_in<M: FmuModel, T: Copy + std::fmt::Display>(
    v: &Version,
    mask: u32,
    c: Component,
    func: &str,
    ty: Ty,
    vr: *const u32,
    n: usize,
    vals: *const T,
    check: impl Fn(&VarDef, T) -> Result<(), String>,
    store: impl Fn(&mut Instance<M>, usize, T),
) -> fmiStatus {
    let f = |inst: &mut Instance<M>| {
        if n == 0 {
            return fmiOK;
        }
        // SAFETY: by the contract, `vr` and `vals` are null or arrays of `n` elements that the
        // importer does not change during the call (FMI 2.0, fmi2SetXxx).
        let (Some(vr), Some(vals)) = (unsafe { slice(vr, n) }, unsafe { slice(vals, n) }) else {
            inst.core.error(&format!(
                "{func}: vr or value array is null with nvr = {n}."
            ));
            return fmiError;
        };
        for (&r, &x) in vr.iter().zip(vals) {
            let d = match lookup(M::VARIABLES, r, ty, v.type_name) {
                Ok(d) => d,
                Err(why) => {
                    inst.core.error(&format!("{func}: {why}."));
                    return fmiError;
                }
            };
            if let Err(why) = settable(d, inst.run.state) {
                inst.core.error(&format!(
                    "{func}: {} (vr {r}) {why} (state {}).",
                    d.name,
                    (v.state_name)(inst.run.state)
                ));
                return fmiError;
            }
            if let Err(why) = check(d, x) {
                inst.core
                    .error(&format!("{func}: {} (vr {r}) = {x} {why}.", d.name));
                return fmiError;
            }
        }
        for (&r, &x) in vr.iter().zip(vals) {
            if let Some(d) = M::VARIABLES.get(r as usize) {
                store(inst, d.index as usize, x);
            }
        }
        inst.run.dirty = true;
        fmiOK
    };
    // SAFETY: `c` is passed on under this function's contract.
    unsafe { with_in::<M>(v, c, func, mask, f) }
}

/// The set-time check of a Real (Float64) value: finite and within the table's range.
pub fn check_real(d: &VarDef, x: f64) -> Result<(), String> {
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

/// The set-time check of an Integer (Int32) value: within the table's range.
pub fn check_integer(d: &VarDef, x: i32) -> Result<(), String> {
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
