//! The FMI 2.0 Model Exchange functions: each the body of the one Model Exchange core
//! ([`crate::core::model_exchange`]) with [`KIT2`] (the names and masks of FMI 2.0, section
//! 3.2.3, [`super::machine`]); the two whose results FMI 2.0 returns in its own form
//! (fmi2EventInfo, fmi2Boolean) convert them here.

use super::ffi::*;
use super::machine::*;
use crate::core::me_spec::MeEvent;
use crate::core::model::FmuModel;
use crate::core::model_exchange::*;
use crate::core::ptr::out;
use crate::core::wrap::thin;

/// FMI 2.0.
static KIT2: Kit = Kit {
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

thin! { KIT2, fmi2Component, fmi2Status;
    /// fmi2EnterEventMode.
    enter_event_mode => enter_event_mode_in [] ();
    /// fmi2EnterContinuousTimeMode.
    enter_continuous_time_mode => enter_continuous_time_mode_in [] ();
    /// fmi2SetTime.
    set_time => set_time_in [] (t: fmi2Real);
    /// fmi2SetContinuousStates.
    set_continuous_states => set_continuous_states_in [] (x: *const fmi2Real, nx: usize);
    /// fmi2GetDerivatives.
    get_derivatives => get_vector_in [Vector::Derivatives] (dx: *mut fmi2Real, nx: usize);
    /// fmi2GetEventIndicators.
    get_event_indicators => get_vector_in [Vector::EventIndicators] (z: *mut fmi2Real, ni: usize);
    /// fmi2GetContinuousStates.
    get_continuous_states => get_vector_in [Vector::States] (x: *mut fmi2Real, nx: usize);
    /// fmi2GetNominalsOfContinuousStates.
    get_nominals_of_continuous_states => get_vector_in [Vector::Nominals] (x: *mut fmi2Real, nx: usize);
}

fn boolean(b: bool) -> fmi2Boolean {
    if b {
        fmi2True
    } else {
        fmi2False
    }
}

/// fmi2NewDiscreteStates: one event iteration, its outcome in the fmi2EventInfo.
///
/// # Safety
/// The contract of fmi2NewDiscreteStates.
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

/// fmi2CompletedIntegratorStep.
///
/// # Safety
/// The contract of fmi2CompletedIntegratorStep.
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
