//! fmi2DoStep, fmi2CancelStep and the co-simulation status queries.

use super::ptr::out;
use super::values::refresh;
use super::{model_status, with};
use crate::ffi::*;
use crate::instance::Instance;
use crate::machine::*;
use crate::{Category, FmuModel, Log, StepOutcome};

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

/// The checks of a step's arguments (fmi2DoStep, fmi3DoStep): a finite positive step size, the
/// FMU's own time as the communication point, no step past the stop time.
pub(crate) fn step_checks<M: FmuModel>(
    inst: &mut Instance<M>,
    func: &str,
    t: f64,
    h: f64,
) -> fmi2Status {
    if !h.is_finite() || h <= 0.0 {
        inst.core.error(&format!(
            "{func}: communicationStepSize = {h} must be finite and > 0."
        ));
        return fmi2Error;
    }
    let tol = 1e-9 * inst.run.time.abs().max(1.0);
    if !t.is_finite() || (t - inst.run.time).abs() > tol {
        inst.core.error(&format!(
            "{func}: currentCommunicationPoint = {t} does not match the FMU's time {} (last communication point).",
            inst.run.time
        ));
        return fmi2Error;
    }
    if let Some(stop) = inst.run.stop_time {
        if t + h > stop + 1e-9 * stop.abs().max(1.0) {
            let from = if func.starts_with("fmi3") {
                "fmi3EnterInitializationMode"
            } else {
                "fmi2SetupExperiment"
            };
            inst.core.error(&format!(
                "{func}: step to {} goes past the stopTime {stop} of {from}.",
                t + h
            ));
            return fmi2Error;
        }
    }
    fmi2OK
}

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

pub unsafe fn get_integer_status<M: FmuModel>(
    c: fmi2Component,
    k: fmi2StatusKind,
    _v: *mut fmi2Integer,
) -> fmi2Status {
    let f = |inst: &mut Instance<M>| not_available(inst, "fmi2GetIntegerStatus", k);
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, "fmi2GetIntegerStatus", MASK_GET_STATUS, f) }
}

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

pub unsafe fn get_string_status<M: FmuModel>(
    c: fmi2Component,
    k: fmi2StatusKind,
    _v: *mut fmi2String,
) -> fmi2Status {
    let f = |inst: &mut Instance<M>| not_available(inst, "fmi2GetStringStatus", k);
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with::<M>(c, "fmi2GetStringStatus", MASK_GET_STATUS, f) }
}
