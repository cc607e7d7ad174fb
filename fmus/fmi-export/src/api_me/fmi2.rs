//! The FMI 2.0 Model Exchange functions: each the shared body of [`super`] with [`KIT2`] (the
//! names and masks of FMI 2.0, section 3.2.3, [`crate::machine_me`]).

use super::*;
use crate::api::ptr::out;
use crate::machine::V2;
use crate::me::MeEvent;

/// FMI 2.0.
pub(crate) static KIT2: Kit = Kit {
    v: &V2,
    enter_event_mode: Call {
        name: "fmi2EnterEventMode",
        mask: MASK_ENTER_EVENT_MODE,
    },
    update_discrete_states: Call {
        name: "fmi2NewDiscreteStates",
        mask: MASK_NEW_DISCRETE_STATES,
    },
    enter_continuous_time_mode: Call {
        name: "fmi2EnterContinuousTimeMode",
        mask: MASK_ENTER_CONTINUOUS_TIME_MODE,
    },
    completed_integrator_step: Call {
        name: "fmi2CompletedIntegratorStep",
        mask: MASK_COMPLETED_INTEGRATOR_STEP,
    },
    set_time: Call {
        name: "fmi2SetTime",
        mask: MASK_SET_TIME,
    },
    set_continuous_states: Call {
        name: "fmi2SetContinuousStates",
        mask: MASK_SET_CONTINUOUS_STATES,
    },
    get_derivatives: Call {
        name: "fmi2GetDerivatives",
        mask: MASK_GET_DERIVATIVES,
    },
    get_event_indicators: Call {
        name: "fmi2GetEventIndicators",
        mask: MASK_GET_EVENT_INDICATORS,
    },
    get_continuous_states: Call {
        name: "fmi2GetContinuousStates",
        mask: MASK_GET_CONTINUOUS_STATES,
    },
    get_nominals: Call {
        name: "fmi2GetNominalsOfContinuousStates",
        mask: MASK_GET_NOMINALS,
    },
};

fn boolean(b: bool) -> fmi2Boolean {
    if b {
        fmi2True
    } else {
        fmi2False
    }
}

pub unsafe fn enter_event_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { enter_event_mode_in::<M>(&KIT2, c) }
}

pub unsafe fn enter_continuous_time_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    // SAFETY: as above.
    unsafe { enter_continuous_time_mode_in::<M>(&KIT2, c) }
}

pub unsafe fn new_discrete_states<M: FmuModel>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    // SAFETY: `info` is null or points to a writable fmi2EventInfo that the importer does not
    // touch during the call (FMI 2.0, fmi2NewDiscreteStates).
    let info = unsafe { out(info) };
    let ok = info.is_some();
    let write = |e: &MeEvent| {
        if let Some(info) = info {
            info.write(fmi2EventInfo {
                newDiscreteStatesNeeded: fmi2False,
                terminateSimulation: boolean(e.terminate.is_some()),
                nominalsOfContinuousStatesChanged: fmi2False,
                valuesOfContinuousStatesChanged: boolean(e.states_changed),
                nextEventTimeDefined: boolean(e.next_event_time.is_some()),
                nextEventTime: e.next_event_time.unwrap_or(0.0),
            });
        }
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { update_discrete_states_in::<M>(&KIT2, c, ok, "eventInfo is null.", write) }
}

pub unsafe fn completed_integrator_step<M: FmuModel>(
    c: fmi2Component,
    _no_set_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: both are null or point to a writable fmi2Boolean (FMI 2.0,
    // fmi2CompletedIntegratorStep).
    let (e, t) = unsafe { (out(enter_event_mode), out(terminate_simulation)) };
    let ok = e.is_some() && t.is_some();
    let write = |enter: bool, term: bool| {
        if let (Some(e), Some(t)) = (e, t) {
            e.write(boolean(enter));
            t.write(boolean(term));
        }
    };
    let msg = "enterEventMode or terminateSimulation is null.";
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { completed_integrator_step_in::<M>(&KIT2, c, ok, msg, write) }
}

pub unsafe fn set_time<M: FmuModel>(c: fmi2Component, t: fmi2Real) -> fmi2Status {
    // SAFETY: as above.
    unsafe { set_time_in::<M>(&KIT2, c, t) }
}

pub unsafe fn set_continuous_states<M: FmuModel>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe { set_continuous_states_in::<M>(&KIT2, c, x, nx) }
}

pub unsafe fn get_derivatives<M: FmuModel>(
    c: fmi2Component,
    dx: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: as above.
    unsafe { get_derivatives_in::<M>(&KIT2, c, dx, nx) }
}

pub unsafe fn get_event_indicators<M: FmuModel>(
    c: fmi2Component,
    z: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    // SAFETY: as above.
    unsafe { get_event_indicators_in::<M>(&KIT2, c, z, ni) }
}

pub unsafe fn get_continuous_states<M: FmuModel>(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: as above.
    unsafe { get_continuous_states_in::<M>(&KIT2, c, x, nx) }
}

pub unsafe fn get_nominals_of_continuous_states<M: FmuModel>(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: as above.
    unsafe { get_nominals_in::<M>(&KIT2, c, x, nx) }
}
