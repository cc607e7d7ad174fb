//! FMI 2.0.x co-simulation, section 4.2.4 ("State Machine of Calling Sequence from Master to
//! Slave"): which function may be called in which state.
//!
//! fmi2GetTypesPlatform and fmi2GetVersion are allowed everywhere, also without an instance, and
//! fmi2Instantiate only in "start": tests/conformance_matrix.rs tests them separately.
//! stepInProgress and stepCanceled need canRunAsynchronuously = true, which no FMU of the project
//! has, so they have no column. Footnotes of the standard's table:
//!  1: for a variable with variability != constant that has initial = exact or approx;
//!  2: for a variable with causality = output, or continuous-time states or state derivatives;
//!  3: for a variable with variability != constant that has initial = exact, or causality = input;
//!  6: for a variable with causality = parameter and variability = tunable, or causality = input;
//!  7: always, but retrieved values are usable for debugging only;
//!  8: always, but if status is other than fmi2Terminated, retrieved values are usable for
//!     debugging only.

use super::Table;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum St {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}
use St::*;

pub static TABLE: Table<St> = Table {
    source: "FMI 2.0 co-simulation, section 4.2.4",
    columns: &[
        (Instantiated, "instantiated"),
        (InitializationMode, "initializationMode"),
        (StepComplete, "stepComplete"),
        (StepFailed, "stepFailed"),
        (Terminated, "terminated"),
        (Error, "error"),
    ],
    grid: "
        function                      inst init cmpl fail term err
        fmi2SetDebugLogging           x    x    x    x    x    x
        fmi2FreeInstance              x    x    x    x    x    x
        fmi2SetupExperiment           x    -    -    -    -    -
        fmi2EnterInitializationMode   x    -    -    -    -    -
        fmi2ExitInitializationMode    -    x    -    -    -    -
        fmi2Terminate                 -    -    x    x    -    -
        fmi2Reset                     x    x    x    x    x    x
        fmi2GetReal                   -    2    x    8    x    7
        fmi2GetInteger                -    2    x    8    x    7
        fmi2GetBoolean                -    2    x    8    x    7
        fmi2GetString                 -    2    x    8    x    7
        fmi2SetReal                   1    3    6    -    -    -
        fmi2SetInteger                1    3    6    -    -    -
        fmi2SetBoolean                1    3    6    -    -    -
        fmi2SetString                 1    3    6    -    -    -
        fmi2GetFMUstate               x    x    x    8    x    7
        fmi2SetFMUstate               x    x    x    x    x    x
        fmi2FreeFMUstate              x    x    x    x    x    x
        fmi2SerializedFMUstateSize    x    x    x    x    x    x
        fmi2SerializeFMUstate         x    x    x    x    x    x
        fmi2DeSerializeFMUstate       x    x    x    x    x    x
        fmi2GetDirectionalDerivative  -    x    x    8    x    7
        fmi2SetRealInputDerivatives   x    x    x    -    -    -
        fmi2GetRealOutputDerivatives  -    -    x    8    x    7
        fmi2DoStep                    -    -    x    -    -    -
        fmi2CancelStep                -    -    -    -    -    -
        fmi2GetStatus                 -    -    x    x    x    -
        fmi2GetRealStatus             -    -    x    x    x    -
        fmi2GetIntegerStatus          -    -    x    x    x    -
        fmi2GetBooleanStatus          -    -    x    x    x    -
        fmi2GetStringStatus           -    -    x    x    x    -
    ",
    next,
    error: Error,
};

/// The standard's state after an allowed call in `st` (None: the instance is freed).
fn next(func: &str, st: St) -> Option<St> {
    Some(match func {
        "fmi2FreeInstance" => return None,
        "fmi2SetupExperiment" | "fmi2Reset" => Instantiated,
        "fmi2EnterInitializationMode" => InitializationMode,
        "fmi2ExitInitializationMode" => StepComplete,
        "fmi2Terminate" => Terminated,
        _ => st,
    })
}
