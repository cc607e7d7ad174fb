//! What the step functions of both versions share: the checks of a step's arguments.

use crate::core::instance::Instance;
use crate::core::model::FmuModel;
use crate::core::status::*;

/// The checks of a step's arguments (fmi2DoStep, fmi3DoStep): a finite positive step size, the
/// FMU's own time as the communication point, no step past the stop time.
pub fn step_checks<M: FmuModel>(inst: &mut Instance<M>, func: &str, t: f64, h: f64) -> fmiStatus {
    if !h.is_finite() || h <= 0.0 {
        inst.core.error(&format!(
            "{func}: communicationStepSize = {h} must be finite and > 0."
        ));
        return fmiError;
    }
    let tol = 1e-9 * inst.run.time.abs().max(1.0);
    if !t.is_finite() || (t - inst.run.time).abs() > tol {
        inst.core.error(&format!(
            "{func}: currentCommunicationPoint = {t} does not match the FMU's time {} (last communication point).",
            inst.run.time
        ));
        return fmiError;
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
            return fmiError;
        }
    }
    fmiOK
}
