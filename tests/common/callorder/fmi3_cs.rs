//! FMI 3.0 co-simulation, section 4.2 (the co-simulation state machine) and section 2.3 (the
//! states common to all interfaces), for an instance made with eventModeUsed = false.
//!
//! The FMUs declare neither structural parameters nor hasEventMode nor
//! providesIntermediateUpdate, so Configuration, Reconfiguration, Event and Intermediate Update
//! Mode are never reached and have no column. The error column: after fmi3Error only
//! fmi3SetFMUState, fmi3FreeFMUState, fmi3Reset and fmi3FreeInstance remain (and
//! fmi3SetDebugLogging), the layer's reading of the standard (README "FMI 3.0").
//! fmi3EvaluateDiscreteStates (providesEvaluateDiscreteStates is false) and
//! fmi3ActivateModelPartition (Scheduled Execution) are allowed in no state of such an instance,
//! nor are the Model Exchange functions.

use super::Table;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum St {
    Instantiated,
    Init,
    Step,
    Terminated,
    Error,
}
use St::*;

pub static TABLE: Table<St> = Table {
    source: "FMI 3.0 co-simulation, sections 4.2 and 2.3",
    columns: &[
        (Instantiated, "Instantiated"),
        (Init, "Initialization Mode"),
        (Step, "Step Mode"),
        (Terminated, "Terminated"),
        (Error, "error"),
    ],
    grid: "
        function                              inst init step term err
        fmi3SetDebugLogging                   x    x    x    x    x
        fmi3EnterInitializationMode           x    -    -    -    -
        fmi3ExitInitializationMode            -    x    -    -    -
        fmi3EnterConfigurationMode            x    -    x    -    -
        fmi3ExitConfigurationMode             -    -    -    -    -
        fmi3EnterEventMode                    -    -    x    -    -
        fmi3EnterStepMode                     -    -    -    -    -
        fmi3EvaluateDiscreteStates            -    -    -    -    -
        fmi3ActivateModelPartition            -    -    -    -    -
        fmi3EnterContinuousTimeMode           -    -    -    -    -
        fmi3UpdateDiscreteStates              -    -    -    -    -
        fmi3SetTime                           -    -    -    -    -
        fmi3GetContinuousStates               -    -    -    -    -
        fmi3GetFloat64                        -    x    x    x    -
        fmi3GetInt32                          -    x    x    x    -
        fmi3GetBoolean                        -    x    x    x    -
        fmi3SetFloat64                        x    x    x    -    -
        fmi3SetInt32                          x    x    x    -    -
        fmi3SetBoolean                        x    x    x    -    -
        fmi3GetNumberOfVariableDependencies   x    x    x    x    -
        fmi3GetDirectionalDerivative          -    x    x    x    -
        fmi3GetAdjointDerivative              -    x    x    x    -
        fmi3GetOutputDerivatives              -    -    x    x    -
        fmi3DoStep                            -    -    x    -    -
        fmi3GetFMUState                       x    x    x    x    -
        fmi3SetFMUState                       x    x    x    x    x
        fmi3FreeFMUState                      x    x    x    x    x
        fmi3SerializedFMUStateSize            x    x    x    x    -
        fmi3SerializeFMUState                 x    x    x    x    -
        fmi3DeserializeFMUState               x    x    x    x    -
        fmi3Terminate                         -    -    x    -    -
        fmi3Reset                             x    x    x    x    x
    ",
    next,
    error: Error,
};

/// The standard's state after a successful call of `func` in `st`.
fn next(func: &str, st: St) -> Option<St> {
    Some(match func {
        "fmi3EnterInitializationMode" => Init,
        "fmi3ExitInitializationMode" => Step,
        "fmi3Terminate" => Terminated,
        "fmi3Reset" => Instantiated,
        _ => st,
    })
}
