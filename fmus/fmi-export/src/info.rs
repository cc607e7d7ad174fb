//! [`ModelInfo`]: what the project's tools (xtask, tests) need of one FMU, without its type.

use crate::core::model::FmuModel;
use crate::{default_run, fmi2, fmi3};

/// What the project's tools need of one FMU, without its type: see [`ModelInfo::of`].
#[derive(Debug, Clone, Copy)]
pub struct ModelInfo {
    /// The model identifier (the name of the cdylib crate, the .so and the .fmu).
    pub id: &'static str,
    /// The GUID ([`fmi2::xml::guid`]).
    pub guid: fn() -> &'static str,
    /// The modelDescription.xml ([`fmi2::xml::model_description`]).
    pub model_description: fn() -> String,
    /// The FMI 3.0 instantiationToken ([`fmi3::xml::token`]).
    pub token3: fn() -> &'static str,
    /// The FMI 3.0 modelDescription.xml ([`fmi3::xml::model_description`]).
    pub model_description3: fn() -> String,
    /// The problems of its variable table ([`crate::core::xml::problems`]); empty for a valid table.
    pub problems: fn() -> Vec<String>,
    /// The default experiment run in-process ([`default_run::run`]).
    pub default_run: fn() -> Result<default_run::DefaultRun, String>,
}

impl ModelInfo {
    /// The tools' view of model `M`.
    pub const fn of<M: FmuModel>() -> Self {
        Self {
            id: M::MODEL_IDENTIFIER,
            guid: fmi2::xml::guid::<M>,
            model_description: fmi2::xml::model_description::<M>,
            token3: fmi3::xml::token::<M>,
            model_description3: fmi3::xml::model_description::<M>,
            problems: crate::core::xml::problems::<M>,
            default_run: default_run::run::<M>,
        }
    }
}
