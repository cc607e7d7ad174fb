//! What a model declares and returns for Model Exchange (FMI 2.0 and FMI 3.0, chapter 3): the
//! continuous states with their derivative variables ([`MeSpec`]) and the outcome of an event
//! iteration ([`MeEvent`]). The model functions are the `me_*` methods of [`crate::FmuModel`];
//! an FMU with [`crate::FmuModel::MODEL_EXCHANGE`] `= None` is co-simulation only.

/// One continuous state: a Real variable of the table and the Real variable that is its time
/// derivative (`derivative="..."` in the modelDescription; a state may be the derivative of
/// another, like the pendulum's omega).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeState {
    /// The name of the state's Real variable.
    pub state: &'static str,
    /// The name of the Real variable that is its time derivative.
    pub derivative: &'static str,
    /// fmi2GetNominalsOfContinuousStates and the `nominal` attribute of the state variable.
    pub nominal: f64,
}

/// One event indicator: an event happens where its value changes sign.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeIndicator {
    /// The name of its Float64 variable in the FMI 3.0 modelDescription (which lists the event
    /// indicators as variables; FMI 2.0 has only their number).
    pub name: &'static str,
    /// Its description.
    pub description: &'static str,
}

/// The Model Exchange interface of an FMU.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeSpec {
    /// The continuous states x, in the order of fmi2GetContinuousStates.
    pub states: &'static [MeState],
    /// The event indicators, in the order of fmi2GetEventIndicators (numberOfEventIndicators is
    /// their number). FMI 3.0 names each as a variable ([`crate::fmi3::xml`]).
    pub event_indicators: &'static [MeIndicator],
    /// The inputs the derivatives depend on (with every state they are the `<Derivatives>`
    /// dependencies of the ModelStructure; a superset is safe).
    pub derivative_inputs: &'static [&'static str],
}

/// The outcome of an event iteration (fmi2NewDiscreteStates), for the fmi2EventInfo.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeEvent {
    /// The model has reached its end (the pendulum toppled): terminateSimulation, with the reason.
    pub terminate: Option<String>,
    /// The event changed the continuous states (valuesOfContinuousStatesChanged).
    pub states_changed: bool,
    /// The next time event, if any (nextEventTimeDefined, nextEventTime).
    pub next_event_time: Option<f64>,
}
