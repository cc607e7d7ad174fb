//! The FMI 3.0 Model Exchange functions (FMI 3.0, chapter 3): each the body of the one Model
//! Exchange core ([`crate::core::model_exchange`]) with [`KIT3`] (FMI 3.0's names and the masks
//! of [`super::machine`]), plus
//! fmi3InstantiateModelExchange and the two counts. A model without
//! [`crate::FmuModel::MODEL_EXCHANGE`] refuses fmi3InstantiateModelExchange (NULL, with the
//! reason logged), so no instance of it reaches the others.

use super::ffi::*;
use super::lifecycle::{check_token, core, instantiate_other};
use super::machine::*;
use super::unsupported;
use crate::core::instance::Instance;
use crate::core::me_spec::MeEvent;
use crate::core::model::FmuModel;
use crate::core::model_exchange::*;
use crate::core::ptr::out;
use crate::core::wrap::thin;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// FMI 3.0.
static KIT3: Kit = Kit {
    v: &V3,
    enter_event_mode: Call {
        name: "fmi3EnterEventMode",
        mask: MASK_ME_ENTER_EVENT_MODE,
    },
    update_discrete_states: Call {
        name: "fmi3UpdateDiscreteStates",
        mask: MASK_DISCRETE_STATES,
    },
    enter_continuous_time_mode: Call {
        name: "fmi3EnterContinuousTimeMode",
        mask: MASK_ME_ENTER_CONTINUOUS_TIME_MODE,
    },
    completed_integrator_step: Call {
        name: "fmi3CompletedIntegratorStep",
        mask: MASK_ME_COMPLETED_INTEGRATOR_STEP,
    },
    set_time: Call {
        name: "fmi3SetTime",
        mask: MASK_ME_SET_TIME,
    },
    set_continuous_states: Call {
        name: "fmi3SetContinuousStates",
        mask: MASK_ME_SET_CONTINUOUS_STATES,
    },
    get_derivatives: Call {
        name: "fmi3GetContinuousStateDerivatives",
        mask: MASK_ME_EVALUATE,
    },
    get_event_indicators: Call {
        name: "fmi3GetEventIndicators",
        mask: MASK_ME_EVALUATE,
    },
    get_continuous_states: Call {
        name: "fmi3GetContinuousStates",
        mask: MASK_ME_EVALUATE,
    },
    get_nominals: Call {
        name: "fmi3GetNominalsOfContinuousStates",
        mask: MASK_ME_GET_NOMINALS,
    },
};

/// fmi3InstantiateModelExchange (NULL for a model without Model Exchange).
pub unsafe fn instantiate_model_exchange<M: FmuModel>(
    name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
) -> fmi3Instance {
    let func = "fmi3InstantiateModelExchange";
    if M::MODEL_EXCHANGE.is_none() {
        // SAFETY: the arguments are passed on under this function's contract (the module's).
        return unsafe { instantiate_other::<M>(func, name, logging_on, env, log) };
    }
    let r = catch_unwind(AssertUnwindSafe(|| {
        let Some(mut core) = core(func, name, env, log, logging_on) else {
            return std::ptr::null_mut();
        };
        // SAFETY: `token` is null or a NUL-terminated string, as FMI 3.0 requires of it.
        if !unsafe { check_token::<M>(&mut core, func, token) } {
            return std::ptr::null_mut();
        }
        let mut inst = Instance::<M>::new(core);
        inst.me = true;
        Box::into_raw(Box::new(inst)) as fmi3Instance
    }));
    r.unwrap_or(std::ptr::null_mut())
}

/// Model Exchange: from Continuous-Time Mode to Event Mode. Co-simulation: not supported
/// (hasEventMode is false), in Step Mode.
pub unsafe fn enter_event_mode<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    // SAFETY: `c` is passed on under this function's contract (the module's).
    if unsafe { is_me::<M>(c) } {
        // SAFETY: as above.
        return unsafe { enter_event_mode_me::<M>(c) };
    }
    let (func, why) = ("fmi3EnterEventMode", "hasEventMode is false");
    // SAFETY: as above.
    unsafe { unsupported::<M>(c, func, why, STEP_MODE) }
}

/// fmi3EnterEventMode of a Model Exchange instance (from Continuous-Time Mode).
unsafe fn enter_event_mode_me<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { enter_event_mode_in::<M>(&KIT3, c) }
}

thin! { KIT3, fmi3Instance, fmi3Status;
    /// fmi3EnterContinuousTimeMode.
    enter_continuous_time_mode => enter_continuous_time_mode_in [] ();
    /// fmi3SetTime.
    set_time => set_time_in [] (t: fmi3Float64);
    /// fmi3SetContinuousStates.
    set_continuous_states => set_continuous_states_in [] (x: *const fmi3Float64, nx: usize);
    /// fmi3GetContinuousStateDerivatives.
    get_continuous_state_derivatives => get_vector_in [Vector::Derivatives] (dx: *mut fmi3Float64, nx: usize);
    /// fmi3GetEventIndicators.
    get_event_indicators => get_vector_in [Vector::EventIndicators] (z: *mut fmi3Float64, ni: usize);
    /// fmi3GetContinuousStates.
    get_continuous_states => get_vector_in [Vector::States] (x: *mut fmi3Float64, nx: usize);
    /// fmi3GetNominalsOfContinuousStates.
    get_nominals_of_continuous_states => get_vector_in [Vector::Nominals] (x: *mut fmi3Float64, nx: usize);
}

/// fmi3UpdateDiscreteStates: one event iteration, its outcome in the result pointers.
pub unsafe fn update_discrete_states<M: FmuModel>(
    c: fmi3Instance,
    discrete_states_need_update: *mut bool,
    terminate_simulation: *mut bool,
    nominals_changed: *mut bool,
    values_changed: *mut bool,
    next_event_time_defined: *mut bool,
    next_event_time: *mut fmi3Float64,
) -> fmi3Status {
    // SAFETY: each pointer is null or points to a writable value of its type that the importer
    // does not touch during the call (FMI 3.0, fmi3UpdateDiscreteStates).
    let outs = unsafe {
        (
            out(discrete_states_need_update),
            out(terminate_simulation),
            out(nominals_changed),
            out(values_changed),
            out(next_event_time_defined),
            out(next_event_time),
        )
    };
    let ok = matches!(outs, (Some(_), Some(_), Some(_), Some(_), Some(_), Some(_)));
    let write = |e: &MeEvent| {
        if let (Some(need), Some(term), Some(nom), Some(val), Some(def), Some(next)) = outs {
            need.write(false);
            term.write(e.terminate.is_some());
            nom.write(false);
            val.write(e.states_changed);
            def.write(e.next_event_time.is_some());
            next.write(e.next_event_time.unwrap_or(0.0));
        }
    };
    let msg = "discreteStatesNeedUpdate, terminateSimulation, nominalsOfContinuousStatesChanged, \
               valuesOfContinuousStatesChanged, nextEventTimeDefined or nextEventTime is null.";
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { update_discrete_states_in::<M>(&KIT3, c, ok, msg, write) }
}

/// fmi3CompletedIntegratorStep.
pub unsafe fn completed_integrator_step<M: FmuModel>(
    c: fmi3Instance,
    _no_set_prior: fmi3Boolean,
    enter_event_mode: *mut bool,
    terminate_simulation: *mut bool,
) -> fmi3Status {
    // SAFETY: both are null or point to a writable bool (FMI 3.0, fmi3CompletedIntegratorStep).
    let (e, t) = unsafe { (out(enter_event_mode), out(terminate_simulation)) };
    let ok = e.is_some() && t.is_some();
    let write = |enter: bool, term: bool| {
        if let (Some(e), Some(t)) = (e, t) {
            e.write(enter);
            t.write(term);
        }
    };
    let msg = "enterEventMode or terminateSimulation is null.";
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { completed_integrator_step_in::<M>(&KIT3, c, ok, msg, write) }
}

/// fmi3GetNumberOfContinuousStates and fmi3GetNumberOfEventIndicators (`count`): Model
/// Exchange instances only, in every live state.
///
/// # Safety
/// `n` is null or points to a writable size_t, `c` as for [`with3`].
unsafe fn number<M: FmuModel>(
    c: fmi3Instance,
    func: &'static str,
    what: &str,
    n: *mut usize,
    count: fn() -> usize,
) -> fmi3Status {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: `n` is null or points to a writable size_t (FMI 3.0, this function).
        let Some(n) = (unsafe { out(n) }) else {
            inst.core.error(&format!("{func}: {what} is null."));
            return fmi3Error;
        };
        n.write(count());
        fmi3OK
    };
    let call = Call {
        name: func,
        mask: MASK_ME_GET_NUMBER,
    };
    // SAFETY: `c` is passed on under this function's contract.
    unsafe { with_me::<M>(&V3, c, &call, f) }
}

/// fmi3GetNumberOfContinuousStates.
pub unsafe fn get_number_of_continuous_states<M: FmuModel>(
    c: fmi3Instance,
    n: *mut usize,
) -> fmi3Status {
    let func = "fmi3GetNumberOfContinuousStates";
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe { number::<M>(c, func, "nContinuousStates", n, n_states::<M>) }
}

/// fmi3GetNumberOfEventIndicators.
pub unsafe fn get_number_of_event_indicators<M: FmuModel>(
    c: fmi3Instance,
    n: *mut usize,
) -> fmi3Status {
    let func = "fmi3GetNumberOfEventIndicators";
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe { number::<M>(c, func, "nEventIndicators", n, n_indicators::<M>) }
}
