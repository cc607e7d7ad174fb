//! What a model is to the layer: the [`FmuModel`] trait (identity, variable table, equations,
//! optionally Model Exchange), the errors its functions return ([`ModelError`]) and what a step
//! means ([`StepOutcome`]). Implementations contain no FFI.

use crate::core::log::Log;
use crate::core::me_spec;
use crate::core::partials::Partials;
use crate::core::vars::{Values, VarDef};
use serde::{de::DeserializeOwned, Serialize};

/// A model error raised by [`FmuModel`] functions.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    /// The request cannot be carried out; the instance can no longer be used (fmi2Error).
    Error(String),
    /// This step or value could not be computed; the importer may roll back or stop (fmi2Discard).
    Discard(String),
}

/// What a successful step means for the simulation.
#[derive(Debug, Clone, PartialEq)]
pub enum StepOutcome {
    /// The step was taken; the simulation can go on.
    Continue,
    /// The step was taken and the model has reached its end (for example a fallen pendulum):
    /// fmi2DoStep returns fmi2Discard and fmi2GetBooleanStatus(fmi2Terminated) gives true.
    Terminate(String),
}

/// One FMU: its identity, its variable table and its equations. Implementations contain no FFI.
///
/// All variable values live in [`Values`] (owned by the layer); the model type holds only the
/// internal state that is not a variable (integrator state, histories). Both are part of the
/// FMU state.
pub trait FmuModel: Clone + Serialize + DeserializeOwned + 'static {
    /// The model identifier: the name of the cdylib crate, of its binaries and of the .fmu.
    const MODEL_IDENTIFIER: &'static str;
    /// The FMU's GUID, written into the modelDescription.xml and checked at instantiation, is this
    /// prefix followed by the fingerprint of the modelDescription and `}` ([`crate::fmi2::xml::guid`]).
    const GUID_PREFIX: &'static str = "{6a1c3f0e-2b7d-4c55-9f0e-";
    /// The description in the modelDescriptions.
    const DESCRIPTION: &'static str;
    /// The variable table; value references per type must be 0, 1, 2, ... in table order.
    const VARIABLES: &'static [VarDef];
    /// The stop time of the default experiment of the modelDescription.
    const DEFAULT_STOP_TIME: f64 = 10.0;
    /// The step size of the default experiment.
    const DEFAULT_STEP_SIZE: f64 = 1e-3;
    /// True when `do_step` takes the current inputs itself (with every check `calculate` makes) and
    /// writes all outputs: the layer then skips the lazy `calculate` before a step that follows a
    /// set, whose outputs at t the step would overwrite at once (one model evaluation less per
    /// step for a master that sets, steps, gets).
    const STEP_READS_INPUTS: bool = false;
    /// The Real outputs that show the model's behaviour in its default experiment: the figure of
    /// the FMU's documentation ([`crate::default_run`]). Empty: the first four Real outputs.
    const DOC_OUTPUTS: &'static [&'static str] = &[];
    /// The inputs from which `initialize` computes the initial state (e.g. an equilibrium): in
    /// Initialization Mode every output depends on them ([`crate::core::structure`]).
    const INITIAL_STATE_INPUTS: &'static [&'static str] = &[];

    /// The internal state right after instantiation or reset.
    fn new() -> Self;

    /// Set up the internal state from the parameters and inputs in `v` at time `t0`, and compute
    /// the outputs. Called at fmi2ExitInitializationMode (and on a get in initialization mode).
    fn initialize(&mut self, v: &mut Values, t0: f64, log: &mut dyn Log) -> Result<(), ModelError>;

    /// Recompute the outputs in `v` from the state and the current inputs (after a set of an input
    /// or a tunable parameter). The default does nothing: outputs that do not depend directly on
    /// inputs stay as computed by the last step.
    fn calculate(
        &mut self,
        _v: &mut Values,
        _t: f64,
        _log: &mut dyn Log,
    ) -> Result<(), ModelError> {
        Ok(())
    }

    /// Advance from `t` to `t + h` with the inputs in `v`, and write the outputs at `t + h`.
    fn do_step(
        &mut self,
        v: &mut Values,
        t: f64,
        h: f64,
        log: &mut dyn Log,
    ) -> Result<StepOutcome, ModelError>;

    /// Check an internal state that fmi2DeSerializeFMUstate decoded. Serialized states come from
    /// outside, so what a model trusts in the states it made itself (parameters validated at
    /// initialization, finite state variables) is checked here; an `Err` refuses the state with
    /// fmi2Error and the message. The default accepts every state.
    fn check_restored(&self) -> Result<(), String> {
        Ok(())
    }

    /// Model Exchange of FMI 2.0 and 3.0 ([`me_spec`]): the continuous states and event indicators.
    /// `None` (the default): co-simulation only, fmi2Instantiate refuses fmi2ModelExchange and
    /// fmi3InstantiateModelExchange returns NULL. With `Some`, the
    /// model implements the `me_*` methods below; the layer calls [`FmuModel::initialize`] in
    /// Initialization Mode as for co-simulation, then `me_evaluate`.
    const MODEL_EXCHANGE: Option<me_spec::MeSpec> = None;

    /// The continuous states x in the order of [`me_spec::MeSpec::states`] (`x.len()` is their number).
    fn me_get_states(&self, _x: &mut [f64]) {}

    /// Take the continuous states x (fmi2SetContinuousStates; finite, checked by the layer). An
    /// `Err` refuses them (the state is then unchanged).
    fn me_set_states(&mut self, _x: &[f64]) -> Result<(), ModelError> {
        Err(ModelError::Error("no Model Exchange".into()))
    }

    /// Evaluate the model at time `t` for its states and the inputs in `v`: write every output
    /// and every derivative variable of [`me_spec::MeSpec::states`] (the derivatives the importer's
    /// solver integrates are read from them).
    fn me_evaluate(
        &mut self,
        _v: &mut Values,
        _t: f64,
        _log: &mut dyn Log,
    ) -> Result<(), ModelError> {
        Err(ModelError::Error("no Model Exchange".into()))
    }

    /// The event indicators at time `t` for the states and the values `v` (after `me_evaluate`);
    /// an event happens where one changes sign.
    fn me_event_indicators(&self, _v: &Values, _t: f64, _z: &mut [f64]) {}

    /// The event iteration at time `t` (fmi2NewDiscreteStates): update the discrete state (and
    /// the continuous states, if the event resets them) for the values in `v`.
    fn me_event_update(
        &mut self,
        _v: &mut Values,
        _t: f64,
        _log: &mut dyn Log,
    ) -> Result<me_spec::MeEvent, ModelError> {
        Ok(me_spec::MeEvent::default())
    }

    /// The analytic partial derivatives ([`crate::core::derivatives`]): the unknowns (state
    /// derivatives and Real outputs) with their non-zero pattern, and the knowns (continuous
    /// states and Real inputs). `Some`: fmi2GetDirectionalDerivative,
    /// fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative answer from [`FmuModel::partials`]
    /// (providesDirectionalDerivative, providesAdjointDerivatives true), and the
    /// ModelStructure's dependencies of the outputs and derivatives are the pattern. `None` (the
    /// default): those functions return an error.
    const PARTIALS: Option<Partials> = None;

    /// The Jacobian d unknowns / d knowns of [`FmuModel::PARTIALS`] at the current state and the
    /// values `v` at time `t`, after the evaluation that computed the outputs (co-simulation: the
    /// last step or `calculate`; Model Exchange, `model_exchange`: `me_evaluate`), row-major into
    /// `d` (rows the unknowns, columns the knowns). Entries outside the declared pattern must be 0.
    fn partials(
        &self,
        _v: &Values,
        _t: f64,
        _model_exchange: bool,
        _d: &mut [f64],
    ) -> Result<(), ModelError> {
        Err(ModelError::Error("no partial derivatives".into()))
    }

    /// The partial derivatives in Initialization Mode (FMI 2.0, section 2.1.9; FMI 3.0, section
    /// 2.2.12): the unknowns are Real InitialUnknowns, the knowns inputs and `initial="exact"`
    /// parameters, and the derivatives are total through [`FmuModel::initialize`] (the muscle's
    /// initial CE length moves with them, by its equilibrium). `Some`: the derivative functions
    /// answer from [`FmuModel::initial_partials`] in Initialization Mode, in both versions.
    /// `None` (the default): they answer there as after it ([`FmuModel::PARTIALS`] at the
    /// initialized state), without parameters.
    const INITIAL_PARTIALS: Option<Partials> = None;

    /// The Jacobian of [`FmuModel::INITIAL_PARTIALS`] for the values `v` at the start time `t`,
    /// after the initialization that computed the outputs, row-major into `d`.
    fn initial_partials(&self, _v: &Values, _t: f64, _d: &mut [f64]) -> Result<(), ModelError> {
        Err(ModelError::Error(
            "no partial derivatives in Initialization Mode".into(),
        ))
    }
}
