//! fmi2Instantiate (the only FMI 2.0 lifecycle function with a body of its own) and the thin
//! FMI 2.0 wrappers of the lifecycle bodies of [`crate::core::lifecycle`].

use super::ffi::*;
use super::machine::*;
use crate::core::instance::Instance;
use crate::core::lifecycle as body;
use crate::core::log::Core;
use crate::core::model::FmuModel;
use crate::core::ptr::{c_str, slice};
use std::ffi::CString;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// fmi2Instantiate: checks the callbacks, the instance name, the fmuType (fmi2ModelExchange only
/// for a model with [`FmuModel::MODEL_EXCHANGE`]) and the GUID; NULL with the reason logged
/// otherwise.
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
        let own = super::xml::guid::<M>();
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

/// fmi2FreeInstance.
pub unsafe fn free_instance<M: FmuModel>(c: fmi2Component) {
    // SAFETY: the contract is that of the core's body.
    unsafe { body::free_instance::<M>(c) }
}

/// fmi2SetDebugLogging.
pub unsafe fn set_debug_logging<M: FmuModel>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    cats: *const fmi2String,
) -> fmi2Status {
    let (func, mask) = ("fmi2SetDebugLogging", MASK_SET_DEBUG_LOGGING);
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe { body::debug_logging_in::<M>(&V2, func, mask, c, on != fmi2False, n, cats) }
}

/// fmi2SetupExperiment: the start and stop time (the tolerance is not used).
pub unsafe fn setup_experiment<M: FmuModel>(
    c: fmi2Component,
    _tol_def: fmi2Boolean,
    _tol: fmi2Real,
    start: fmi2Real,
    stop_def: fmi2Boolean,
    stop: fmi2Real,
) -> fmi2Status {
    let func = "fmi2SetupExperiment";
    let f = |inst: &mut Instance<M>| {
        body::experiment_in(inst, func, start, stop_def != fmi2False, stop)
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, func, MASK_SETUP_EXPERIMENT, f) }
}

/// fmi2EnterInitializationMode.
pub unsafe fn enter_initialization_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    let (func, mask) = (
        "fmi2EnterInitializationMode",
        MASK_ENTER_INITIALIZATION_MODE,
    );
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, func, mask, body::enter_initialization) }
}

/// fmi2ExitInitializationMode.
pub unsafe fn exit_initialization_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    let (func, mask) = ("fmi2ExitInitializationMode", MASK_EXIT_INITIALIZATION_MODE);
    let f = |inst: &mut Instance<M>| body::exit_initialization(inst, func);
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, func, mask, f) }
}

/// fmi2Terminate.
pub unsafe fn terminate<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, "fmi2Terminate", MASK_TERMINATE, body::terminate) }
}

/// fmi2Reset: back to the state right after instantiation. The FMU states stay valid.
pub unsafe fn reset<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, "fmi2Reset", MASK_RESET, body::reset) }
}
