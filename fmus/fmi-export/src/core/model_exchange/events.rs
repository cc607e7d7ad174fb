//! The mode changes of Model Exchange, for both FMI versions: enter Event Mode, the event
//! iteration (fmi2NewDiscreteStates, fmi3UpdateDiscreteStates), enter Continuous-Time Mode and
//! the completed integrator step. The result arguments differ between the versions (FMI 2.0's
//! fmi2EventInfo, FMI 3.0's separate pointers): the caller checks them and writes the results.

use super::{refresh, with_me, Kit};
use crate::core::guard::model_status;
use crate::core::instance::Instance;
use crate::core::log::{Category, Log};
use crate::core::machine::*;
use crate::core::me_spec::MeEvent;
use crate::core::model::FmuModel;
use crate::core::status::*;

pub unsafe fn enter_event_mode_in<M: FmuModel>(k: &Kit, c: Component) -> fmiStatus {
    let f = |inst: &mut Instance<M>| {
        inst.run.state = EVENT_MODE;
        fmiOK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_me::<M>(k.v, c, &k.enter_event_mode, f) }
}

pub unsafe fn enter_continuous_time_mode_in<M: FmuModel>(k: &Kit, c: Component) -> fmiStatus {
    let f = |inst: &mut Instance<M>| {
        inst.run.state = CONTINUOUS_TIME_MODE;
        fmiOK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_me::<M>(k.v, c, &k.enter_continuous_time_mode, f) }
}

/// One event iteration: the model's event update at the current time for the values as set.
/// The models of this layer have no discrete states that depend on each other, so one iteration
/// settles the event (newDiscreteStatesNeeded / discreteStatesNeedUpdate is false).
///
/// `outs_ok`: the result pointers are valid (otherwise `null_msg` is logged and the call fails);
/// `write` gets the outcome of a successful iteration.
pub unsafe fn update_discrete_states_in<M: FmuModel>(
    k: &Kit,
    c: Component,
    outs_ok: bool,
    null_msg: &str,
    write: impl FnOnce(&MeEvent),
) -> fmiStatus {
    let func = k.update_discrete_states.name;
    let f = |inst: &mut Instance<M>| {
        if !outs_ok {
            inst.core.error(&format!("{func}: {null_msg}"));
            return fmiError;
        }
        let s = refresh(inst, func);
        if s > fmiWarning {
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
        if s > fmiWarning {
            return s;
        }
        if let Some(why) = &e.terminate {
            inst.run.terminated = true;
            inst.core.log(
                fmiOK,
                Category::Events,
                &format!("{func}: simulation terminated at t = {t}: {why}."),
            );
        }
        write(&e);
        s
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_me::<M>(k.v, c, &k.update_discrete_states, f) }
}

/// The end of an accepted integrator step. The models have no step events, so neither
/// enterEventMode nor terminateSimulation is ever requested here (FMI 2.0's
/// completedIntegratorStepNotNeeded is true, FMI 3.0's needsCompletedIntegratorStep false).
/// `outs_ok` and `null_msg` as for [`update_discrete_states_in`]; `write(false, false)` writes
/// enterEventMode and terminateSimulation.
pub unsafe fn completed_integrator_step_in<M: FmuModel>(
    k: &Kit,
    c: Component,
    outs_ok: bool,
    null_msg: &str,
    write: impl FnOnce(bool, bool),
) -> fmiStatus {
    let func = k.completed_integrator_step.name;
    let f = |inst: &mut Instance<M>| {
        if !outs_ok {
            inst.core.error(&format!("{func}: {null_msg}"));
            return fmiError;
        }
        write(false, false);
        inst.run.last_successful_time = inst.run.time;
        fmiOK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_me::<M>(k.v, c, &k.completed_integrator_step, f) }
}
