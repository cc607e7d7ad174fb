//! fmi3DoStep, the variable dependencies of the ModelStructure, and the derivative functions this
//! FMU does not provide.

use super::ffi::*;
use super::machine::*;
use super::xml::model_structure;
use crate::core::guard::model_status;
use crate::core::instance::Instance;
use crate::core::log::{Category, Log};
use crate::core::model::{FmuModel, ModelError, StepOutcome};
use crate::core::model_exchange::is_me;
use crate::core::ptr::{out, slice_out};
use crate::core::step::step_checks;
use crate::core::structure::Unknown;
use crate::core::values::refresh;

/// One step. A step the model ends the simulation with (the pendulum's topple) is taken
/// (fmi3OK, `lastSuccessfulTime` = t + h) and sets `terminateSimulation`; a step the model cannot
/// compute (fmi3Discard) is not (`lastSuccessfulTime` = t) and sets it too. Either way the next
/// fmi3DoStep is refused until fmi3SetFMUState restores an earlier state (or fmi3Terminate,
/// fmi3Reset). `eventHandlingNeeded` and `earlyReturn` are always false (no Event Mode, no early
/// return).
pub unsafe fn do_step<M: FmuModel>(
    c: fmi3Instance,
    t: fmi3Float64,
    h: fmi3Float64,
    _no_prior: fmi3Boolean,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    let func = "fmi3DoStep";
    let f = |inst: &mut Instance<M>| {
        // SAFETY: each pointer is null or points to a writable value of its type (FMI 3.0,
        // fmi3DoStep), untouched by the importer during the call.
        let outs = unsafe {
            (
                out(event_handling_needed),
                out(terminate_simulation),
                out(early_return),
                out(last_successful_time),
            )
        };
        let (Some(ehn), Some(term), Some(early), Some(last)) = outs else {
            inst.core.error(&format!(
                "{func}: eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime is null."
            ));
            return fmi3Error;
        };
        ehn.write(false);
        early.write(false);
        term.write(inst.run.terminated);
        last.write(inst.run.last_successful_time);
        if inst.run.terminated {
            inst.core.error(&format!(
                "{func}: the simulation was terminated at t = {} (terminateSimulation); call fmi3Terminate, fmi3Reset or fmi3SetFMUState.",
                inst.run.last_successful_time
            ));
            return fmi3Error;
        }
        let s = step_checks(inst, func, t, h);
        if s != fmi3OK {
            return s;
        }
        if inst.run.dirty && !M::STEP_READS_INPUTS {
            let s = refresh(inst, func);
            if s > fmi3Warning {
                return s;
            }
        }
        let run = &mut inst.run;
        match run.model.do_step(&mut run.values, t, h, &mut inst.core) {
            Ok(outcome) => {
                run.time = t + h;
                run.last_successful_time = run.time;
                run.dirty = false;
                last.write(run.time);
                if let StepOutcome::Terminate(why) = outcome {
                    run.terminated = true;
                    term.write(true);
                    let msg = format!("{func}: simulation terminated at t = {}: {why}.", run.time);
                    inst.core.log(fmi3OK, Category::Events, &msg);
                }
                fmi3OK
            }
            Err(e) => {
                let discard = matches!(e, ModelError::Discard(_));
                let s = model_status(inst, func, e);
                if discard {
                    inst.run.terminated = true;
                    term.write(true);
                }
                s
            }
        }
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with3::<M>(c, func, MASK_DO_STEP, f) }
}

/// fmi3EnterStepMode: only from the Event Mode of co-simulation, which this FMU never enters (a
/// Model Exchange instance's Event Mode does not allow it either).
pub unsafe fn enter_step_mode<M: FmuModel>(c: fmi3Instance) -> fmi3Status {
    // SAFETY: `c` is passed on under this function's contract (the module's).
    let mask = if unsafe { is_me::<M>(c) } {
        0
    } else {
        MASK_ENTER_STEP_MODE
    };
    // SAFETY: as above.
    unsafe { with3::<M>(c, "fmi3EnterStepMode", mask, |_| fmi3Error) }
}

/// The dependencies of the unknown with value reference `vr` as (value reference, kind), from
/// the ModelStructure of the current state: the InitialUnknowns before Step Mode (Event Mode),
/// the Outputs (and state derivatives and event indicators) from then on.
fn dependencies<M: FmuModel>(
    state: u32,
    vr: u32,
) -> Result<Vec<(u32, fmi3DependencyKind)>, String> {
    let initial = state & (INSTANTIATED | INITIALIZATION_MODE) != 0;
    // The lists of the modelDescription: the InitialUnknowns, or the Outputs (with Model
    // Exchange also the ContinuousStateDerivatives and EventIndicators).
    let list: Vec<Unknown> = model_structure::<M>()
        .into_iter()
        .filter(|(tag, _)| (*tag == "InitialUnknown") == initial)
        .flat_map(|(_, l)| l)
        .collect();
    let what = if initial {
        "initial unknown"
    } else {
        "output, state derivative or event indicator"
    };
    let Some(u) = list.into_iter().find(|u| u.index == vr as usize + 1) else {
        return Err(match M::VARIABLES.get(vr as usize) {
            Some(d) => format!(
                "value reference {vr} ({}) is not an {what} of the ModelStructure",
                d.name
            ),
            None => format!("unknown value reference {vr}"),
        });
    };
    let Some(deps) = u.dependencies else {
        return Err(format!(
            "the dependencies of value reference {vr} are not declared"
        ));
    };
    Ok(deps
        .into_iter()
        .map(|(index, kind)| {
            let k = match kind {
                "fixed" => fmi3Fixed,
                "constant" => fmi3Constant,
                _ => fmi3Dependent,
            };
            (index.saturating_sub(1) as u32, k)
        })
        .collect())
}

/// fmi3GetNumberOfVariableDependencies, from the ModelStructure.
pub unsafe fn get_number_of_variable_dependencies<M: FmuModel>(
    c: fmi3Instance,
    vr: fmi3ValueReference,
    n: *mut usize,
) -> fmi3Status {
    let func = "fmi3GetNumberOfVariableDependencies";
    let f = |inst: &mut Instance<M>| {
        // SAFETY: `n` is null or points to a writable size_t (FMI 3.0, this function).
        let Some(n) = (unsafe { out(n) }) else {
            inst.core.error(&format!("{func}: nDependencies is null."));
            return fmi3Error;
        };
        match dependencies::<M>(inst.run.state, vr) {
            Ok(d) => {
                n.write(d.len());
                fmi3OK
            }
            Err(e) => {
                inst.core.error(&format!("{func}: {e}."));
                fmi3Error
            }
        }
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with3::<M>(c, func, MASK_DEPENDENCIES, f) }
}

/// fmi3GetVariableDependencies, from the ModelStructure (scalars: element indices 0).
pub unsafe fn get_variable_dependencies<M: FmuModel>(
    c: fmi3Instance,
    dependent: fmi3ValueReference,
    element_of_dependent: *mut usize,
    independents: *mut fmi3ValueReference,
    element_of_independents: *mut usize,
    kinds: *mut fmi3DependencyKind,
    n: usize,
) -> fmi3Status {
    let func = "fmi3GetVariableDependencies";
    let f = |inst: &mut Instance<M>| {
        let deps = match dependencies::<M>(inst.run.state, dependent) {
            Ok(d) => d,
            Err(e) => {
                inst.core.error(&format!("{func}: {e}."));
                return fmi3Error;
            }
        };
        if n != deps.len() {
            inst.core.error(&format!(
                "{func}: nDependencies = {n}, but value reference {dependent} has {} (fmi3GetNumberOfVariableDependencies).",
                deps.len()
            ));
            return fmi3Error;
        }
        // SAFETY: each array is null or has `n` writable elements (FMI 3.0, this function).
        let arrays = unsafe {
            (
                slice_out(element_of_dependent, n),
                slice_out(independents, n),
                slice_out(element_of_independents, n),
                slice_out(kinds, n),
            )
        };
        let (Some(ed), Some(ind), Some(ei), Some(k)) = arrays else {
            inst.core.error(&format!(
                "{func}: an array is null with nDependencies = {n}."
            ));
            return fmi3Error;
        };
        for (i, (vr, kind)) in deps.into_iter().enumerate() {
            // Scalars only: element index 0 (FMI 3.0: 0 for a scalar).
            ed[i].write(0);
            ind[i].write(vr);
            ei[i].write(0);
            k[i].write(kind);
        }
        fmi3OK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with3::<M>(c, func, MASK_DEPENDENCIES, f) }
}
