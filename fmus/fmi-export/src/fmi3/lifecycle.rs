//! fmi3Instantiate*, fmi3EnterInitializationMode, fmi3ExitInitializationMode, fmi3Terminate,
//! fmi3Reset and the mode changes this FMU does not have.

use super::ffi::*;
use super::machine::*;
use super::unsupported;
use crate::core::instance::Instance;
use crate::core::lifecycle as body;
use crate::core::log::Core;
use crate::core::model::FmuModel;
use crate::core::ptr::c_str;
use std::ffi::CString;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The logging part of an instance to be, and its name, or `None` when the name is empty (the
/// error is logged).
pub(crate) fn core(
    func: &str,
    name: fmi3String,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
    logging_on: fmi3Boolean,
) -> Option<Core> {
    // SAFETY: `name` is null or a NUL-terminated string, as FMI 3.0 requires of it.
    let name_str = unsafe { c_str(name) }.unwrap_or("");
    let mut core = Core::new3(
        CString::new(if name_str.is_empty() { "?" } else { name_str }).unwrap_or_default(),
        log,
        env,
        logging_on != fmi3False,
    );
    if name_str.trim().is_empty() {
        core.error(&format!("{func}: the instance name is null or empty."));
        return None;
    }
    Some(core)
}

/// fmi3InstantiateCoSimulation: refuses eventModeUsed and required intermediate variables
/// (hasEventMode and providesIntermediateUpdate are false).
pub unsafe fn instantiate_co_simulation<M: FmuModel>(
    name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required: *const fmi3ValueReference,
    n_required: usize,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
    _intermediate_update: fmi3Callback,
) -> fmi3Instance {
    let func = "fmi3InstantiateCoSimulation";
    let r = catch_unwind(AssertUnwindSafe(|| {
        let Some(mut core) = core(func, name, env, log, logging_on) else {
            return std::ptr::null_mut();
        };
        // SAFETY: `token` is null or a NUL-terminated string, as FMI 3.0 requires of it.
        if !unsafe { check_token::<M>(&mut core, func, token) } {
            return std::ptr::null_mut();
        }
        if event_mode_used != fmi3False {
            core.error(&format!(
                "{func}: eventModeUsed = true, but {} has no Event Mode (hasEventMode = false).",
                M::MODEL_IDENTIFIER
            ));
            return std::ptr::null_mut();
        }
        if n_required > 0 {
            core.error(&format!(
                "{func}: {n_required} requiredIntermediateVariables, but {} provides no \
                 intermediate update (providesIntermediateUpdate = false).",
                M::MODEL_IDENTIFIER
            ));
            return std::ptr::null_mut();
        }
        Box::into_raw(Box::new(Instance::<M>::new(core))) as fmi3Instance
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// Whether `token` is the FMU's instantiationToken; if not, the error is logged.
///
/// # Safety
/// `token` is null or a NUL-terminated string.
pub(crate) unsafe fn check_token<M: FmuModel>(
    core: &mut Core,
    func: &str,
    token: fmi3String,
) -> bool {
    let own = super::xml::token::<M>();
    // SAFETY: `token` is null or a NUL-terminated string, as FMI 3.0 requires of it.
    match unsafe { c_str(token) } {
        Some(g) if g == own => true,
        g => {
            core.error(&format!(
                "{func}: wrong instantiationToken {:?}, expected \"{own}\".",
                g.unwrap_or("(null)"),
            ));
            false
        }
    }
}

/// fmi3InstantiateScheduledExecution, and fmi3InstantiateModelExchange of an FMU without Model
/// Exchange: the error goes to the importer's logger and no instance is made.
pub unsafe fn instantiate_other<M: FmuModel>(
    func: &str,
    name: fmi3String,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if let Some(mut core) = core(func, name, env, log, logging_on) {
            core.error(&format!(
                "{func}: not supported ({} implements {}).",
                M::MODEL_IDENTIFIER,
                if M::MODEL_EXCHANGE.is_some() {
                    "Co-Simulation and Model Exchange only"
                } else {
                    "Co-Simulation only"
                }
            ));
        }
    }));
    std::ptr::null_mut()
}

/// fmi3FreeInstance.
pub unsafe fn free_instance<M: FmuModel>(c: fmi3Instance) {
    // SAFETY: the instance is the same type for both versions; the contract is the core's.
    unsafe { body::free_instance::<M>(c) }
}

/// fmi3SetDebugLogging.
pub unsafe fn set_debug_logging<M: FmuModel>(
    c: fmi3Instance,
    on: fmi3Boolean,
    n: usize,
    cats: *const fmi3String,
) -> fmi3Status {
    let func = "fmi3SetDebugLogging";
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe {
        body::debug_logging_in::<M>(
            &V3,
            func,
            MASK_SET_DEBUG_LOGGING,
            c,
            on != fmi3False,
            n,
            cats,
        )
    }
}

/// fmi3EnterInitializationMode: the start and stop time (the tolerance is not used), then
/// Initialization Mode.
pub unsafe fn enter_initialization_mode<M: FmuModel>(
    c: fmi3Instance,
    _tol_def: fmi3Boolean,
    _tol: fmi3Float64,
    start: fmi3Float64,
    stop_def: fmi3Boolean,
    stop: fmi3Float64,
) -> fmi3Status {
    let func = "fmi3EnterInitializationMode";
    let f = |inst: &mut Instance<M>| {
        let s = body::experiment_in(inst, func, start, stop_def != fmi3False, stop);
        if s != fmi3OK {
            return s;
        }
        body::enter_initialization(inst)
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with3::<M>(c, func, MASK_ENTER_INITIALIZATION_MODE, f) }
}

/// fmi3ExitInitializationMode: eventModeUsed is false (instantiation refuses true), so a
/// co-simulation instance goes straight to Step Mode.
pub unsafe fn exit_initialization_mode<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    let func = "fmi3ExitInitializationMode";
    let f = |inst: &mut Instance<M>| body::exit_initialization(inst, func);
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with3::<M>(c, func, MASK_EXIT_INITIALIZATION_MODE, f) }
}

/// fmi3Terminate.
pub unsafe fn terminate<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with3::<M>(c, "fmi3Terminate", MASK_TERMINATE, body::terminate) }
}

/// fmi3Reset: back to Instantiated. The FMU states taken so far stay valid.
pub unsafe fn reset<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with3::<M>(c, "fmi3Reset", MASK_RESET, body::reset) }
}

/// fmi3EnterConfigurationMode: not supported (no structural parameters).
pub unsafe fn enter_configuration_mode<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    let (func, why) = (
        "fmi3EnterConfigurationMode",
        "the FMU has no structural parameters",
    );
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { unsupported::<M>(c, func, why, MASK_ENTER_CONFIGURATION_MODE) }
}

/// fmi3ExitConfigurationMode: not supported (no structural parameters).
pub unsafe fn exit_configuration_mode<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    let (func, why) = (
        "fmi3ExitConfigurationMode",
        "the FMU has no structural parameters",
    );
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { unsupported::<M>(c, func, why, MASK_EXIT_CONFIGURATION_MODE) }
}

/// A function of Scheduled Execution or of clocks: an instance of this FMU is never in a state
/// that allows it, so every call is an illegal call sequence (fmi3Error, the state unchanged).
pub unsafe fn other_interface<M: FmuModel>(c: fmi3Instance, func: &str) -> fmi3Status {
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with3::<M>(c, func, MASK_OTHER_INTERFACE, |_| fmi3Error) }
}
