//! The shared FMI export layer of every FMU of the workspace: FMI 2.0 and FMI 3.0, co-simulation
//! and Model Exchange, in one binary.
//!
//! An FMU is a type that implements [`FmuModel`]: a variable table ([`VarDef`] rows written with
//! [`variables!`], the single source of truth for both modelDescription.xml files and the value
//! references) and the model equations (`initialize`, `calculate`, `do_step`, and for Model
//! Exchange the `me_*` methods with a [`me::MeSpec`]). [`export_fmu!`] then emits every C
//! function of FMI 2.0 and FMI 3.0 for it. This crate does everything else, once for all FMUs,
//! after the pattern of the Modelica Reference FMUs:
//!
//! - the call-order state machines: each function checks the states it is allowed in and
//!   otherwise logs "fmi2Xxx: Illegal call sequence." (or fmi3Xxx) and returns an error (the
//!   state is left as it was); a function of one interface called on an instance of the other
//!   is an illegal call in every state;
//! - instantiate checks (GUID or instantiationToken, instance name, logger, interface); the
//!   instance name is copied;
//! - the set-time checks (causality/variability per state, finiteness, the table's min/max),
//!   each failing with a message naming variable, value reference and value;
//! - logging through the importer's logger with the categories `logEvents`, `logStatusWarning`,
//!   `logStatusDiscard`, `logStatusError`, `logStatusFatal`, `logAll`;
//! - status escalation: any error moves the instance to the error state (only get, reset and
//!   free remain), a panic is caught and reported as fatal; nothing unwinds into C;
//! - get/set/free FMU state, and serialization in a versioned, checksummed format holding model
//!   data only (no pointers); a foreign or truncated blob is rejected;
//! - variable communication step sizes, reset, and the co-simulation status queries;
//! - Model Exchange of both versions for a model that declares [`FmuModel::MODEL_EXCHANGE`]
//!   (its states, derivative variables and event indicators, [`me`]);
//! - both modelDescription.xml files, their ModelStructure, the GUID and the instantiationToken.
//!
//! Layout (docs/fmi-layer.md has it file by file, and where a new FMI function goes):
//!
//! - `core`: what is the same in both versions and both interfaces: the model trait, the
//!   variable table ([`vars`]) and ModelStructure ([`structure`]), the instance, the guard
//!   every function runs through, status names and the shared state bits, FMU state and its
//!   serialization ([`RunState`]), logging ([`Log`]), the body of each function both versions
//!   have, the one Model Exchange core, and what both modelDescription writers share;
//! - [`fmi2`]: FMI 2.0: its C types ([`ffi`]), state masks, co-simulation and Model Exchange
//!   functions (thin wrappers of the core's bodies), modelDescription writer ([`xml`]) and
//!   [`export_fmu!`];
//! - [`fmi3`]: FMI 3.0, the same parts ([`ffi3`], [`export_fmu3!`]);
//! - [`default_run`]: the default experiment run in-process; [`ModelInfo`]: what the tools
//!   need of an FMU.

#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

mod core;
pub mod default_run;
pub mod fmi2;
pub mod fmi3;
mod info;

pub use crate::core::log::{Category, Log, NullLog};
pub use crate::core::model::{FmuModel, ModelError, StepOutcome};
pub use crate::core::partials::Partials;
pub use crate::core::state::RunState;
pub use crate::core::vars::{Causality, Kind, Values, VarDef, Variability};
pub use crate::core::{me_spec as me, structure, vars};
pub use fmi2::ffi;
pub use fmi3::ffi as ffi3;
pub use info::ModelInfo;

/// The FMI 2.0 modelDescription.xml and the table checks, under their former path:
/// the GUID and modelDescription of [`fmi2::xml`], and the table checks and shared constants of
/// the writers.
pub mod xml {
    pub use crate::core::xml::{esc, problems, AUTHOR, COPYRIGHT, LICENSE};
    pub use crate::fmi2::xml::{fingerprint, guid, model_description};
}
