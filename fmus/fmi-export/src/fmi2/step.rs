//! fmi2DoStep, fmi2CancelStep and the co-simulation status queries.

use super::ffi::*;
use super::machine::*;
use crate::core::guard::model_status;
use crate::core::instance::Instance;
use crate::core::log::{Category, Log};
use crate::core::model::{FmuModel, StepOutcome};
use crate::core::ptr::out;
use crate::core::step::step_checks;
use crate::core::values::refresh;

/// fmi2DoStep: one step; a step that ends the simulation returns fmi2Discard and sets
/// fmi2Terminated.
pub unsafe fn do_step<M: FmuModel>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_prior: fmi2Boolean,
) -> fmi2Status {
    let f = |inst: &mut Instance<M>| {
        let s = step_checks(inst, "fmi2DoStep", t, h);
        if s != fmi2OK {
            return s;
        }
        if inst.run.dirty && !M::STEP_READS_INPUTS {
            let s = refresh(inst, "fmi2DoStep");
            if s > fmi2Warning {
                return s;
            }
        }
        let run = &mut inst.run;
        match run.model.do_step(&mut run.values, t, h, &mut inst.core) {
            Ok(StepOutcome::Continue) => {
                run.time = t + h;
                run.last_successful_time = run.time;
                run.dirty = false;
                fmi2OK
            }
            Ok(StepOutcome::Terminate(why)) => {
                run.time = t + h;
                run.last_successful_time = run.time;
                run.dirty = false;
                run.terminated = true;
                run.state = STEP_FAILED;
                inst.core.log(
                    fmi2Discard,
                    Category::Events,
                    &format!(
                        "fmi2DoStep: simulation terminated at t = {}: {why}.",
                        run.time
                    ),
                );
                fmi2Discard
            }
            Err(e) => {
                let s = model_status(inst, "fmi2DoStep", e);
                if s == fmi2Discard {
                    inst.run.state = STEP_FAILED;
                }
                s
            }
        }
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, "fmi2DoStep", MASK_DO_STEP, f) }
}

/// fmi2CancelStep: never a step in progress (an illegal call in every state).
pub unsafe fn cancel_step<M: FmuModel>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, "fmi2CancelStep", MASK_CANCEL_STEP, |_| fmi2Error) }
}

/// A status kind this FMU does not report: fmi2Discard with a message.
fn not_available(inst: &mut Instance<impl FmuModel>, func: &str, k: fmi2StatusKind) -> fmi2Status {
    inst.core.log(
        fmi2Discard,
        Category::StatusDiscard,
        &format!("{func}: status kind {k} is not available."),
    );
    fmi2Discard
}

/// fmi2GetStatus: no status kind is available (no asynchronous steps).
pub unsafe fn get_status<M: FmuModel>(
    c: fmi2Component,
    k: fmi2StatusKind,
    _v: *mut fmi2Status,
) -> fmi2Status {
    let f = |inst: &mut Instance<M>| {
        inst.core.log(fmi2Discard, Category::StatusDiscard, &format!(
            "fmi2GetStatus: status kind {k} is not available (fmi2DoStep never runs asynchronously)."
        ));
        fmi2Discard
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, "fmi2GetStatus", MASK_GET_STATUS, f) }
}

/// fmi2GetRealStatus: fmi2LastSuccessfulTime.
pub unsafe fn get_real_status<M: FmuModel>(
    c: fmi2Component,
    k: fmi2StatusKind,
    v: *mut fmi2Real,
) -> fmi2Status {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: `v` is null or points to a writable fmi2Real (FMI 2.0, fmi2GetRealStatus).
        let Some(v) = (unsafe { out(v) }) else {
            inst.core.error("fmi2GetRealStatus: value pointer is null.");
            return fmi2Error;
        };
        if k == fmi2LastSuccessfulTime {
            v.write(inst.run.last_successful_time);
            fmi2OK
        } else {
            not_available(inst, "fmi2GetRealStatus", k)
        }
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, "fmi2GetRealStatus", MASK_GET_STATUS, f) }
}

/// fmi2GetIntegerStatus: no status kind is available.
pub unsafe fn get_integer_status<M: FmuModel>(
    c: fmi2Component,
    k: fmi2StatusKind,
    _v: *mut fmi2Integer,
) -> fmi2Status {
    let f = |inst: &mut Instance<M>| not_available(inst, "fmi2GetIntegerStatus", k);
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, "fmi2GetIntegerStatus", MASK_GET_STATUS, f) }
}

/// fmi2GetBooleanStatus: fmi2Terminated.
pub unsafe fn get_boolean_status<M: FmuModel>(
    c: fmi2Component,
    k: fmi2StatusKind,
    v: *mut fmi2Boolean,
) -> fmi2Status {
    let f = |inst: &mut Instance<M>| {
        // SAFETY: `v` is null or points to a writable fmi2Boolean (FMI 2.0,
        // fmi2GetBooleanStatus).
        let Some(v) = (unsafe { out(v) }) else {
            inst.core
                .error("fmi2GetBooleanStatus: value pointer is null.");
            return fmi2Error;
        };
        if k == fmi2Terminated {
            v.write(if inst.run.terminated {
                fmi2True
            } else {
                fmi2False
            });
            fmi2OK
        } else {
            not_available(inst, "fmi2GetBooleanStatus", k)
        }
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, "fmi2GetBooleanStatus", MASK_GET_STATUS, f) }
}

/// fmi2GetStringStatus: no status kind is available.
pub unsafe fn get_string_status<M: FmuModel>(
    c: fmi2Component,
    k: fmi2StatusKind,
    _v: *mut fmi2String,
) -> fmi2Status {
    let f = |inst: &mut Instance<M>| not_available(inst, "fmi2GetStringStatus", k);
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, "fmi2GetStringStatus", MASK_GET_STATUS, f) }
}
