//! FMI 2.0.x Model Exchange, section 3.2.3: the functions allowed per state.
//!
//! Marks other than `x`: 7, always but the values are usable for debugging only; 1, 3, 4, 5, for
//! some variables only (1: variability != constant with initial = exact or approx; 2: outputs,
//! continuous-time states and state derivatives; 3: variability != constant with initial = exact,
//! or inputs; 4: inputs and tunable parameters; 5: continuous-time inputs). The layer is lenient
//! with an input set in `instantiated`, as for co-simulation ([`super::fmi2_cs`]).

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
    source: "FMI 2.0 Model Exchange, section 3.2.3",
    columns: &[
        (Instantiated, "instantiated"),
        (Init, "initializationMode"),
        (Event, "eventMode"),
        (Ct, "continuousTimeMode"),
        (Terminated, "terminated"),
        (Error, "error"),
    ],
    grid: "
        function                           inst init evnt cont term err
        fmi2SetDebugLogging                x    x    x    x    x    x
        fmi2SetupExperiment                x    -    -    -    -    -
        fmi2EnterInitializationMode        x    -    -    -    -    -
        fmi2ExitInitializationMode         -    x    -    -    -    -
        fmi2Terminate                      -    -    x    x    -    -
        fmi2Reset                          x    x    x    x    x    x
        fmi2GetReal                        -    2    x    x    x    7
        fmi2SetReal                        1    3    4    5    -    -
        fmi2GetFMUstate                    x    x    x    x    x    7
        fmi2EnterEventMode                 -    -    x    x    -    -
        fmi2NewDiscreteStates              -    -    x    -    -    -
        fmi2EnterContinuousTimeMode        -    -    x    -    -    -
        fmi2CompletedIntegratorStep        -    -    -    x    -    -
        fmi2SetTime                        -    -    x    x    -    -
        fmi2SetContinuousStates            -    -    -    x    -    -
        fmi2GetEventIndicators             -    x    x    x    x    7
        fmi2GetContinuousStates            -    x    x    x    x    7
        fmi2GetDerivatives                 -    -    x    x    x    7
        fmi2GetNominalsOfContinuousStates  x    -    x    x    x    7
        fmi2GetDirectionalDerivative       -    x    x    x    x    7
        fmi2DoStep                         -    -    -    -    -    -
    ",
    next,
    error: Error,
};

/// The standard's state after an allowed call of `func` in `st`.
fn next(func: &str, st: St) -> Option<St> {
    Some(match func {
        "fmi2EnterInitializationMode" => Init,
        "fmi2ExitInitializationMode" | "fmi2EnterEventMode" => Event,
        "fmi2Terminate" => Terminated,
        "fmi2Reset" => Instantiated,
        "fmi2EnterContinuousTimeMode" => Ct,
        _ => st,
    })
}
