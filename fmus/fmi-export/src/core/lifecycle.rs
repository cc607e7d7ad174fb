//! The bodies of the lifecycle functions of both versions: freeing an instance, debug logging,
//! the experiment's start and stop time, entering and leaving Initialization Mode, terminating
//! and resetting. Each version's function checks its own arguments and calls one of these
//! inside its guard ([`crate::fmi2::machine::with`], [`crate::fmi3::machine::with3`]); the
//! target states are the same bits in both versions ([`crate::core::machine`]).

use crate::core::guard::{model_status, with_in};
use crate::core::instance::Instance;
use crate::core::machine::{Version, INITIALIZATION_MODE, STEP_COMPLETE, TERMINATED};
use crate::core::model::FmuModel;
use crate::core::ptr::{c_str, slice};
use crate::core::state::RunState;
use crate::core::status::*;
use std::os::raw::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// fmi2FreeInstance, fmi3FreeInstance: the instance and the FMU states it owns are dropped; a
/// pointer that is not an instance of model `M` is ignored.
///
/// # Safety
/// `c` is null or an instance of this layer that is used by no other call at the same time and
/// by none after this one.
pub unsafe fn free_instance<M: FmuModel>(c: Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `c` is passed on under this function's contract .
        let Some(inst) = (unsafe { crate::core::guard::instance::<M>(c) }) else {
            return;
        };
        inst.magic = 0;
        // SAFETY: `instance` checked that `c` is an `Instance<M>`, and every one was made by
        // `Box::into_raw` in `instantiate`; the importer frees it once and uses it no more
        // (FMI 2.0, 2.1.5; FMI 3.0, fmi3FreeInstance), and the reference above is not used after this line. The FMU states
        // it owns are dropped with it.
        drop(unsafe { Box::from_raw(c.cast::<Instance<M>>()) });
    }));
}

/// The body of fmi2SetDebugLogging and fmi3SetDebugLogging.
///
/// # Safety
/// `cats` is null or an array of `n` NUL-terminated strings, `c` as for [`with_in`].
pub unsafe fn debug_logging_in<M: FmuModel>(
    v: &Version,
    func: &str,
    mask: u32,
    c: Component,
    on: bool,
    n: usize,
    cats: *const *const c_char,
) -> fmiStatus {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: `cats` is null or an array of `n` strings (fmi2SetDebugLogging,
        // fmi3SetDebugLogging).
        let Some(cats) = (unsafe { slice(cats, n) }) else {
            inst.core
                .error(&format!("{func}: categories is null but nCategories > 0."));
            return fmiError;
        };
        let mut names = Vec::with_capacity(n);
        for (i, &p) in cats.iter().enumerate() {
            // SAFETY: each category is null or a NUL-terminated string (as above).
            match unsafe { c_str(p) } {
                Some(s) => names.push(s),
                None => {
                    inst.core
                        .error(&format!("{func}: category {i} is null or not UTF-8."));
                    return fmiError;
                }
            }
        }
        match inst.core.set_categories(on, &names) {
            Ok(()) => fmiOK,
            Err(e) => {
                inst.core.error(&format!("{func}: {e}."));
                fmiError
            }
        }
    };
    // SAFETY: `c` is passed on under this function's contract.
    unsafe { with_in::<M>(v, c, func, mask, f) }
}

/// Check and store the start and stop time (fmi2SetupExperiment, fmi3EnterInitializationMode).
pub fn experiment_in<M: FmuModel>(
    inst: &mut Instance<M>,
    func: &str,
    start: f64,
    stop_defined: bool,
    stop: f64,
) -> fmiStatus {
    if !start.is_finite() {
        inst.core
            .error(&format!("{func}: startTime = {start} is not finite."));
        return fmiError;
    }
    if stop_defined && (!stop.is_finite() || stop < start) {
        inst.core.error(&format!(
            "{func}: stopTime = {stop} must be finite and >= startTime = {start}."
        ));
        return fmiError;
    }
    let run = &mut inst.run;
    run.start_time = start;
    run.time = start;
    run.last_successful_time = start;
    run.stop_time = if stop_defined { Some(stop) } else { None };
    fmiOK
}

/// fmi2EnterInitializationMode, and fmi3EnterInitializationMode after [`experiment_in`]: to
/// Initialization Mode at the start time; the outputs are computed at the first get or at exit.
pub fn enter_initialization<M: FmuModel>(inst: &mut Instance<M>) -> fmiStatus {
    inst.run.state = INITIALIZATION_MODE;
    inst.run.time = inst.run.start_time;
    inst.run.dirty = true;
    fmiOK
}

/// fmi2ExitInitializationMode, fmi3ExitInitializationMode (`func`): the model's initialization,
/// then co-simulation's stepComplete / Step Mode (FMI 3.0's eventModeUsed is false, so there is
/// no Event Mode before it), or for a Model Exchange instance
/// [`crate::core::model_exchange::exit_initialization_mode`].
pub fn exit_initialization<M: FmuModel>(inst: &mut Instance<M>, func: &str) -> fmiStatus {
    if inst.me {
        return crate::core::model_exchange::exit_initialization_mode(inst, func);
    }
    let run = &mut inst.run;
    let t0 = run.time;
    match run.model.initialize(&mut run.values, t0, &mut inst.core) {
        Ok(()) => {
            run.dirty = false;
            run.state = STEP_COMPLETE;
            run.last_successful_time = t0;
            fmiOK
        }
        Err(e) => model_status(inst, func, e).max(fmiError),
    }
}

/// fmi2Terminate, fmi3Terminate.
pub fn terminate<M: FmuModel>(inst: &mut Instance<M>) -> fmiStatus {
    inst.run.state = TERMINATED;
    fmiOK
}

/// fmi2Reset, fmi3Reset: back to the state right after instantiation (start values, fresh
/// model). The FMU states taken so far stay valid.
pub fn reset<M: FmuModel>(inst: &mut Instance<M>) -> fmiStatus {
    inst.run = RunState::new();
    fmiOK
}
