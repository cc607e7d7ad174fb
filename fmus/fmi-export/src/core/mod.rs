//! The version-neutral core of the layer: what FMI 2.0 and FMI 3.0, co-simulation and Model
//! Exchange share. Nothing here names a version's C types or masks: each version's functions
//! ([`crate::fmi2`], [`crate::fmi3`]) pass their names, masks and messages in (a
//! [`machine::Version`] and a kit of (name, mask) per function) and call one body here.
//!
//! - the model side: [`model`] (the [`crate::FmuModel`] trait), [`vars`] (the variable table),
//!   [`structure`] (the ModelStructure's dependencies), [`me_spec`] (the Model Exchange
//!   declaration), [`partials`] (the declared pattern of the analytic partials);
//! - the instance: [`instance`], [`state`] (the [`state::RunState`] an FMU state snapshots, and
//!   its serialized form), [`log`] (categories, [`log::Log`], the instance's logger), [`status`];
//! - the guard every function runs through: [`guard::with_in`] (pointer and call-order checks,
//!   panics caught, status escalation), with the state bits of [`machine`] and the C pointers
//!   of [`ptr`];
//! - the bodies of the functions both versions have: [`lifecycle`], [`values`], [`step`],
//!   [`fmu_state`], [`derivatives`] (directional and adjoint), and the one Model Exchange core
//!   [`model_exchange`];
//! - what both modelDescription writers share: [`xml`];
//! - the row macros: [`wrap::thin`] (a version's thin wrapper of a body) and the export tables
//!   of [`export`] (a version's exported C function).
//!
//! A new FMI function both versions have is one body here (in the file of its kind), one
//! `thin!` row per version, its mask rows and its export rows (docs/fmi-layer.md).

pub mod derivatives;
pub mod export;
pub mod fmu_state;
pub mod guard;
pub mod instance;
pub mod lifecycle;
pub mod log;
pub mod machine;
pub mod me_spec;
pub mod model;
pub mod model_exchange;
pub mod partials;
pub mod ptr;
pub mod state;
pub mod status;
pub mod step;
pub mod structure;
pub mod values;
pub mod vars;
pub mod wrap;
pub mod xml;
