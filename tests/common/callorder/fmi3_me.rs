//! FMI 3.0 Model Exchange, section 3.2 (the Model Exchange state machine) and section 2.3 (the
//! states common to all interfaces).
//!
//! The error column: after fmi3Error only fmi3SetFMUState, fmi3Reset and fmi3FreeInstance
//! remain (and fmi3SetDebugLogging), the layer's reading of the standard, documented in the
//! README ("FMI 3.0").

use super::Table;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum St {
    Instantiated,
    Init,
    Event,
    Ct,
    Terminated,
    Error,
}
use St::*;

pub static TABLE: Table<St> = Table {
    source: "FMI 3.0 Model Exchange, sections 3.2 and 2.3",
    columns: &[
        (Instantiated, "Instantiated"),
        (Init, "Initialization Mode"),
        (Event, "Event Mode"),
        (Ct, "Continuous-Time Mode"),
        (Terminated, "Terminated"),
        (Error, "error"),
    ],
    grid: "
        function                             inst init evnt cont term err
        fmi3EnterInitializationMode          x    -    -    -    -    -
        fmi3ExitInitializationMode           -    x    -    -    -    -
        fmi3EnterEventMode                   -    -    -    x    -    -
        fmi3UpdateDiscreteStates             -    -    x    -    -    -
        fmi3EnterContinuousTimeMode          -    -    x    -    -    -
        fmi3CompletedIntegratorStep          -    -    -    x    -    -
        fmi3SetTime                          -    -    x    x    -    -
        fmi3SetContinuousStates              -    -    -    x    -    -
        fmi3GetContinuousStateDerivatives    -    x    x    x    x    -
        fmi3GetEventIndicators               -    x    x    x    x    -
        fmi3GetContinuousStates              -    x    x    x    x    -
        fmi3GetNominalsOfContinuousStates    -    x    x    x    x    -
        fmi3GetDirectionalDerivative         -    x    x    x    x    -
        fmi3GetAdjointDerivative             -    x    x    x    x    -
        fmi3GetNumberOfContinuousStates      x    x    x    x    x    -
        fmi3GetNumberOfEventIndicators       x    x    x    x    x    -
        fmi3GetFloat64                       -    x    x    x    x    -
        fmi3GetFMUState                      x    x    x    x    x    -
        fmi3Terminate                        -    -    x    x    -    -
        fmi3Reset                            x    x    x    x    x    x
        fmi3DoStep                           -    -    -    -    -    -
        fmi3EnterStepMode                    -    -    -    -    -    -
    ",
    next,
    error: Error,
};

/// The standard's state after a successful call of `func` in `st`.
fn next(func: &str, st: St) -> Option<St> {
    Some(match func {
        "fmi3EnterInitializationMode" => Init,
        "fmi3ExitInitializationMode" | "fmi3EnterEventMode" => Event,
        "fmi3EnterContinuousTimeMode" => Ct,
        "fmi3Terminate" => Terminated,
        "fmi3Reset" => Instantiated,
        _ => st,
    })
}
