//! The mode changes of Model Exchange: fmi2EnterEventMode, fmi2NewDiscreteStates (the event
//! iteration), fmi2EnterContinuousTimeMode and fmi2CompletedIntegratorStep.

use super::{refresh, with};
use crate::api::model_status;
use crate::api::ptr::out;
use crate::ffi::*;
use crate::instance::Instance;
use crate::machine_me::*;
use crate::{Category, FmuModel, Log};

fn boolean(b: bool) -> fmi2Boolean {
    if b {
        fmi2True
    } else {
        fmi2False
    }
}

pub unsafe fn enter_event_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    let f = |inst: &mut Instance<M>| {
        inst.run.state = EVENT_MODE;
        fmi2OK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, "fmi2EnterEventMode", MASK_ENTER_EVENT_MODE, f) }
}

pub unsafe fn enter_continuous_time_mode<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    let f = |inst: &mut Instance<M>| {
        inst.run.state = CONTINUOUS_TIME_MODE;
        fmi2OK
    };
    let (func, mask) = (
        "fmi2EnterContinuousTimeMode",
        MASK_ENTER_CONTINUOUS_TIME_MODE,
    );
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, func, mask, f) }
}

/// One event iteration: the model's event update at the current time for the values as set.
/// The models of this layer have no discrete states that depend on each other, so one iteration
/// settles the event (newDiscreteStatesNeeded is false).
pub unsafe fn new_discrete_states<M: FmuModel>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    let func = "fmi2NewDiscreteStates";
    let f = |inst: &mut Instance<M>| {
        // SAFETY: `info` is null or points to a writable fmi2EventInfo (FMI 2.0,
        // fmi2NewDiscreteStates).
        let Some(info) = (unsafe { out(info) }) else {
            inst.core.error(&format!("{func}: eventInfo is null."));
            return fmi2Error;
        };
        let s = refresh(inst, func);
        if s > fmi2Warning {
            return s;
        }
        let run = &mut inst.run;
        let t = run.time;
        let e = match run
            .model
            .me_event_update(&mut run.values, t, &mut inst.core)
        {
            Ok(e) => e,
            Err(e) => return model_status(inst, func, e),
        };
        // The outputs and derivatives after the event.
        inst.run.dirty = true;
        let s = refresh(inst, func).max(s);
        if s > fmi2Warning {
            return s;
        }
        if let Some(why) = &e.terminate {
            inst.run.terminated = true;
            inst.core.log(
                fmi2OK,
                Category::Events,
                &format!("{func}: simulation terminated at t = {t}: {why}."),
            );
        }
        info.write(fmi2EventInfo {
            newDiscreteStatesNeeded: fmi2False,
            terminateSimulation: boolean(e.terminate.is_some()),
            nominalsOfContinuousStatesChanged: fmi2False,
            valuesOfContinuousStatesChanged: boolean(e.states_changed),
            nextEventTimeDefined: boolean(e.next_event_time.is_some()),
            nextEventTime: e.next_event_time.unwrap_or(0.0),
        });
        s
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, func, MASK_NEW_DISCRETE_STATES, f) }
}

/// The end of an accepted integrator step. The models have no step events, so neither
/// enterEventMode nor terminateSimulation is ever requested here (completedIntegratorStepNotNeeded
/// is true).
pub unsafe fn completed_integrator_step<M: FmuModel>(
    c: fmi2Component,
    _no_set_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    let func = "fmi2CompletedIntegratorStep";
    let f = |inst: &mut Instance<M>| {
        // SAFETY: both are null or point to a writable fmi2Boolean (FMI 2.0,
        // fmi2CompletedIntegratorStep).
        let (Some(e), Some(t)) = (unsafe { out(enter_event_mode) }, unsafe {
            out(terminate_simulation)
        }) else {
            inst.core.error(&format!(
                "{func}: enterEventMode or terminateSimulation is null."
            ));
            return fmi2Error;
        };
        e.write(fmi2False);
        t.write(fmi2False);
        inst.run.last_successful_time = inst.run.time;
        fmi2OK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, func, MASK_COMPLETED_INTEGRATOR_STEP, f) }
}
