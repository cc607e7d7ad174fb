//! The shared FMI 2.0 co-simulation export layer.
//!
//! An FMU is a type that implements [`FmuModel`]: a variable table ([`VarDef`] rows written with
//! [`variables!`], the single source of truth for the modelDescription.xml and the value
//! references) and the model equations (`initialize`, `calculate`, `do_step`). [`export_fmu!`]
//! then emits every FMI 2.0 co-simulation C function for it. This crate does everything else, once for all FMUs, after the pattern of the Modelica
//! Reference FMUs:
//!
//! - the call-order state machine: each function checks the states it is allowed in and otherwise
//!   logs "fmi2Xxx: Illegal call sequence." and returns fmi2Error (the state is left as it was);
//! - instantiate checks (GUID, instance name, logger, fmuType); the instance name is copied;
//! - the set-time checks of the FMI 2.0 rules (causality/variability per state), of finiteness and of
//!   the table's min/max, each failing with a message naming variable, value reference and value;
//! - logging through the importer's logger with the categories `logEvents`, `logStatusWarning`,
//!   `logStatusDiscard`, `logStatusError`, `logStatusFatal`, `logAll`;
//! - status escalation: any fmi2Error moves the instance to the error state (only get, reset and
//!   free remain), a panic is caught and reported as fmi2Fatal; nothing unwinds into C;
//! - get/set/free FMU state, and serialization in a versioned, checksummed format holding model
//!   data only (no pointers); a foreign or truncated blob is rejected with fmi2Error;
//! - variable communication step sizes, `fmi2Reset`, and the co-simulation status queries;
//! - FMI 2.0 and FMI 3.0 Model Exchange for a model that declares [`FmuModel::MODEL_EXCHANGE`]
//!   (its states, derivative variables and event indicators, [`me`]): the ME state machines
//!   ([`machine_me`], [`machine3`]), the ME functions of both versions (one body each,
//!   [`api_me`]; thin FMI 3.0 wrappers in [`api3`]) and the `<ModelExchange>` parts of the
//!   modelDescriptions ([`xml_me`], [`xml3_me`]), in the same binary and modelDescription as
//!   co-simulation.
//!
//! Modules: [`machine`] (states and per-function masks), `log` (categories, [`Log`], the instance's
//! logger), `state` (the [`RunState`] an FMU state snapshots, and its serialized form), `instance`,
//! [`api`] (the FMI functions, by job; the only place that handles C pointers), `export`
//! ([`export_fmu!`]), [`vars`], [`structure`] and [`xml`] (the table, the ModelStructure's dependencies, the
//! modelDescription and the GUID).

#![deny(unsafe_op_in_unsafe_fn)]

pub mod api;
pub mod api3;
pub mod api_me;
pub mod default_run;
mod export;
mod export3;
mod export_me;
pub mod ffi;
pub mod ffi3;
mod instance;
mod log;
pub mod machine;
pub mod machine3;
pub mod machine_me;
pub mod me;
mod state;
pub mod structure;
pub mod vars;
pub mod xml;
pub mod xml3;
pub mod xml3_me;
pub mod xml_me;

pub use log::{Category, Log, NullLog};
pub use state::RunState;
pub use vars::{Causality, Kind, Values, VarDef, Variability};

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
    const MODEL_IDENTIFIER: &'static str;
    /// The FMU's GUID, written into the modelDescription.xml and checked at instantiation, is this
    /// prefix followed by the fingerprint of the modelDescription and `}` ([`xml::guid`]).
    const GUID_PREFIX: &'static str = "{6a1c3f0e-2b7d-4c55-9f0e-";
    const DESCRIPTION: &'static str;
    /// The variable table; value references per type must be 0, 1, 2, ... in table order.
    const VARIABLES: &'static [VarDef];
    /// Default experiment of the modelDescription.
    const DEFAULT_STOP_TIME: f64 = 10.0;
    const DEFAULT_STEP_SIZE: f64 = 1e-3;
    /// True when `do_step` takes the current inputs itself (with every check `calculate` makes) and
    /// writes all outputs: the layer then skips the lazy `calculate` before a step that follows a
    /// set, whose outputs at t the step would overwrite at once (one model evaluation less per
    /// step for a master that sets, steps, gets).
    const STEP_READS_INPUTS: bool = false;
    /// The Real outputs that show the model's behaviour in its default experiment: the figure of
    /// the FMU's documentation ([`default_run`]). Empty: the first four Real outputs.
    const DOC_OUTPUTS: &'static [&'static str] = &[];
    /// The inputs from which `initialize` computes the initial state (e.g. an equilibrium): in
    /// Initialization Mode every output depends on them ([`structure`]).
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

    /// Model Exchange of FMI 2.0 and 3.0 ([`me`]): the continuous states and event indicators.
    /// `None` (the default): co-simulation only, fmi2Instantiate refuses fmi2ModelExchange and
    /// fmi3InstantiateModelExchange returns NULL. With `Some`, the
    /// model implements the `me_*` methods below; the layer calls [`FmuModel::initialize`] in
    /// Initialization Mode as for co-simulation, then `me_evaluate`.
    const MODEL_EXCHANGE: Option<me::MeSpec> = None;

    /// The continuous states x in the order of [`me::MeSpec::states`] (`x.len()` is their number).
    fn me_get_states(&self, _x: &mut [f64]) {}

    /// Take the continuous states x (fmi2SetContinuousStates; finite, checked by the layer). An
    /// `Err` refuses them (the state is then unchanged).
    fn me_set_states(&mut self, _x: &[f64]) -> Result<(), ModelError> {
        Err(ModelError::Error("no Model Exchange".into()))
    }

    /// Evaluate the model at time `t` for its states and the inputs in `v`: write every output
    /// and every derivative variable of [`me::MeSpec::states`] (the derivatives the importer's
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
    ) -> Result<me::MeEvent, ModelError> {
        Ok(me::MeEvent::default())
    }
}

/// What the project's tools need of one FMU, without its type: see [`ModelInfo::of`].
#[derive(Debug, Clone, Copy)]
pub struct ModelInfo {
    /// The model identifier (the name of the cdylib crate, the .so and the .fmu).
    pub id: &'static str,
    /// The GUID ([`xml::guid`]).
    pub guid: fn() -> &'static str,
    /// The modelDescription.xml ([`xml::model_description`]).
    pub model_description: fn() -> String,
    /// The FMI 3.0 instantiationToken ([`xml3::token`]).
    pub token3: fn() -> &'static str,
    /// The FMI 3.0 modelDescription.xml ([`xml3::model_description`]).
    pub model_description3: fn() -> String,
    /// The problems of its variable table ([`xml::problems`]); empty for a valid table.
    pub problems: fn() -> Vec<String>,
    /// The default experiment run in-process ([`default_run::run`]).
    pub default_run: fn() -> Result<default_run::DefaultRun, String>,
}

impl ModelInfo {
    pub const fn of<M: FmuModel>() -> Self {
        Self {
            id: M::MODEL_IDENTIFIER,
            guid: xml::guid::<M>,
            model_description: xml::model_description::<M>,
            token3: xml3::token::<M>,
            model_description3: xml3::model_description::<M>,
            problems: xml::problems::<M>,
            default_run: default_run::run::<M>,
        }
    }
}
