//! Creating, configuring, initializing, terminating, resetting and freeing an instance.

use super::ptr::{c_str, slice};
use super::{model_status, with, with_in};
use crate::ffi::*;
use crate::instance::Instance;
use crate::log::Core;
use crate::machine::*;
use crate::machine::{Version, V2};
use crate::state::RunState;
use crate::FmuModel;
use std::ffi::CString;
use std::panic::{catch_unwind, AssertUnwindSafe};

pub unsafe fn instantiate<M: FmuModel>(
    name: fmi2String,
    ty: fmi2Type,
    guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `functions` is null or points to the importer's callback table (FMI 2.0,
        // 2.1.5), which it does not change during the call.
        let Some(functions) = (unsafe { slice(functions, 1) }).and_then(<[_]>::first) else {
            return std::ptr::null_mut();
        };
        let Some(logger) = functions.logger else {
            return std::ptr::null_mut();
        };
        let env = functions.componentEnvironment;
        // SAFETY: `name` is null or a NUL-terminated string, as FMI 2.0 requires of it.
        let name_str = unsafe { c_str(name) }.unwrap_or("");
        let mut core = Core::new(
            CString::new(if name_str.is_empty() { "?" } else { name_str }).unwrap_or_default(),
            Some(logger),
            env,
            logging_on != fmi2False,
        );
        if name_str.is_empty() {
            core.error("fmi2Instantiate: the instance name is null or empty.");
            return std::ptr::null_mut();
        }
        let me = ty == fmi2ModelExchange && M::MODEL_EXCHANGE.is_some();
        if ty != fmi2CoSimulation && !me {
            let what = if M::MODEL_EXCHANGE.is_some() {
                "fmi2ModelExchange (fmuType = 0) and fmi2CoSimulation (fmuType = 1)"
            } else {
                "only fmi2CoSimulation (fmuType = 1)"
            };
            core.error(&format!(
                "fmi2Instantiate: {} supports {what}, got fmuType = {ty}.",
                M::MODEL_IDENTIFIER
            ));
            return std::ptr::null_mut();
        }
        let own = crate::xml::guid::<M>();
        // SAFETY: `guid` is null or a NUL-terminated string, as FMI 2.0 requires of it.
        match unsafe { c_str(guid) } {
            Some(g) if g == own => {}
            g => {
                core.error(&format!(
                    "fmi2Instantiate: wrong GUID {:?}, expected \"{own}\".",
                    g.unwrap_or("(null)"),
                ));
                return std::ptr::null_mut();
            }
        }
        let mut inst = Box::new(Instance::<M>::new(core));
        inst.me = me;
        Box::into_raw(inst) as fmi2Component
    }));
    r.unwrap_or(std::ptr::null_mut())
}

pub unsafe fn free_instance<M: FmuModel>(c: fmi2Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `c` is passed on under this function's contract (the module's).
        let Some(inst) = (unsafe { super::instance::<M>(c) }) else {
            return;
        };
        inst.magic = 0;
        // SAFETY: `instance` checked that `c` is an `Instance<M>`, and every one was made by
        // `Box::into_raw` in `instantiate`; the importer frees it once and uses it no more
        // (FMI 2.0, 2.1.5), and the reference above is not used after this line. The FMU states
        // it owns are dropped with it.
        drop(unsafe { Box::from_raw(c.cast::<Instance<M>>()) });
    }));
}

pub unsafe fn set_debug_logging<M: FmuModel>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    cats: *const fmi2String,
) -> fmi2Status {
    let (func, mask) = ("fmi2SetDebugLogging", MASK_SET_DEBUG_LOGGING);
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe { debug_logging_in::<M>(&V2, func, mask, c, on != fmi2False, n, cats) }
}

/// The body of fmi2SetDebugLogging and fmi3SetDebugLogging.
///
/// # Safety
/// `cats` is null or an array of `n` NUL-terminated strings, `c` as for [`with_in`].
pub(crate) unsafe fn debug_logging_in<M: FmuModel>(
    v: &Version,
    func: &str,
    mask: u32,
    c: fmi2Component,
    on: bool,
    n: usize,
    cats: *const fmi2String,
) -> fmi2Status {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: `cats` is null or an array of `n` strings (fmi2SetDebugLogging,
        // fmi3SetDebugLogging).
        let Some(cats) = (unsafe { slice(cats, n) }) else {
            inst.core
                .error(&format!("{func}: categories is null but nCategories > 0."));
            return fmi2Error;
        };
        let mut names = Vec::with_capacity(n);
        for (i, &p) in cats.iter().enumerate() {
            // SAFETY: each category is null or a NUL-terminated string (as above).
            match unsafe { c_str(p) } {
                Some(s) => names.push(s),
                None => {
                    inst.core
                        .error(&format!("{func}: category {i} is null or not UTF-8."));
                    return fmi2Error;
                }
            }
        }
        match inst.core.set_categories(on, &names) {
            Ok(()) => fmi2OK,
            Err(e) => {
                inst.core.error(&format!("{func}: {e}."));
                fmi2Error
            }
        }
    };
    // SAFETY: `c` is passed on under this function's contract.
    unsafe { with_in::<M>(v, c, func, mask, f) }
}

pub unsafe fn setup_experiment<M: FmuModel>(
    c: fmi2Component,
    _tol_def: fmi2Boolean,
    _tol: fmi2Real,
    start: fmi2Real,
    stop_def: fmi2Boolean,
    stop: fmi2Real,
) -> fmi2Status {
    let func = "fmi2SetupExperiment";
    let f = |inst: &mut Instance<M>| experiment_in(inst, func, start, stop_def != fmi2False, stop);
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, func, MASK_SETUP_EXPERIMENT, f) }
}

/// Check and store the start and stop time (fmi2SetupExperiment, fmi3EnterInitializationMode).
pub(crate) fn experiment_in<M: FmuModel>(
    inst: &mut Instance<M>,
    func: &str,
    start: f64,
    stop_defined: bool,
    stop: f64,
) -> fmi2Status {
    if !start.is_finite() {
        inst.core
            .error(&format!("{func}: startTime = {start} is not finite."));
        return fmi2Error;
    }
    if stop_defined && (!stop.is_finite() || stop < start) {
        inst.core.error(&format!(
            "{func}: stopTime = {stop} must be finite and >= startTime = {start}."
        ));
        return fmi2Error;
    }
    let run = &mut inst.run;
    run.start_time = start;
    run.time = start;
    run.last_successful_time = start;
    run.stop_time = if stop_defined { Some(stop) } else { None };
    fmi2OK
}

pub unsafe fn enter_initialization_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    let f = |inst: &mut Instance<M>| {
        inst.run.state = INITIALIZATION_MODE;
        inst.run.time = inst.run.start_time;
        inst.run.dirty = true;
        fmi2OK
    };
    let (func, mask) = (
        "fmi2EnterInitializationMode",
        MASK_ENTER_INITIALIZATION_MODE,
    );
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, func, mask, f) }
}

pub unsafe fn exit_initialization_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    let f = |inst: &mut Instance<M>| {
        if inst.me {
            return crate::api_me::exit_initialization_mode(inst, "fmi2ExitInitializationMode");
        }
        let run = &mut inst.run;
        let t0 = run.time;
        match run.model.initialize(&mut run.values, t0, &mut inst.core) {
            Ok(()) => {
                run.dirty = false;
                run.state = STEP_COMPLETE;
                run.last_successful_time = t0;
                fmi2OK
            }
            Err(e) => model_status(inst, "fmi2ExitInitializationMode", e).max(fmi2Error),
        }
    };
    let (func, mask) = ("fmi2ExitInitializationMode", MASK_EXIT_INITIALIZATION_MODE);
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, func, mask, f) }
}

pub unsafe fn terminate<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    let f = |inst: &mut Instance<M>| {
        inst.run.state = TERMINATED;
        fmi2OK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, "fmi2Terminate", MASK_TERMINATE, f) }
}

/// Back to the state right after instantiation: start values, fresh model. The FMU states taken
/// so far stay valid.
pub unsafe fn reset<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    let f = |inst: &mut Instance<M>| {
        inst.run = RunState::new();
        fmi2OK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, "fmi2Reset", MASK_RESET, f) }
}
