//! One module per FMU: the variable table (the single source of truth for the modelDescription)
//! and the [`fmi_export::FmuModel`] implementation that moves values between the FMI layer and the
//! physics of [`hill_physics`]. No FFI here; the cdylib crates under `fmus/<id>/` only invoke
//! [`fmi_export::export_fmu!`] on these types.
#![forbid(unsafe_code)]

/// The one list of the project's FMUs: `module::Type` of each, in packaging order. It declares the
/// modules and builds [`MODELS`], which xtask packages and every test iterates.
macro_rules! models {
    ($($module:ident :: $ty:ident),* $(,)?) => {
        $(pub mod $module;)*

        /// Every FMU of the project (identifier, GUID, modelDescription.xml, table problems).
        pub const MODELS: &[fmi_export::ModelInfo] = &[$(fmi_export::ModelInfo::of::<$module::$ty>()),*];
    };
}

models! {
    contractile_element::ContractileElement,
    muscle::Muscle,
    pendulum::Pendulum,
    delay_pid::DelayPid,
    motor_disc_rig::MotorDiscRig,
}

/// The model identifiers of [`MODELS`].
pub fn ids() -> impl Iterator<Item = &'static str> {
    MODELS.iter().map(|m| m.id)
}

/// Reject a non-finite result before it becomes an output.
pub(crate) fn finite(name: &str, x: f64) -> Result<f64, fmi_export::ModelError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(fmi_export::ModelError::Error(format!(
            "{name} became {x} (not finite)"
        )))
    }
}

/// Copy the Jacobian `j` into the row-major `d` of [`fmi_export::FmuModel::partials`], rows
/// and columns in the order of `spec` (matched by name; a name `j` does not have stays 0).
pub(crate) fn fill_partials<const R: usize, const C: usize>(
    j: &hill_physics::jacobian::Jacobian<R, C>,
    spec: &fmi_export::Partials,
    d: &mut [f64],
) {
    let nk = spec.knowns.len();
    for (i, (row, _)) in spec.unknowns.iter().enumerate() {
        for (k, col) in spec.knowns.iter().enumerate() {
            if let Some(x) = d.get_mut(i * nk + k) {
                *x = j.get(row, col).unwrap_or(0.0);
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod partials_check;

#[cfg(test)]
mod tests {
    /// The GUIDs are fingerprints of the modelDescriptions (`fmi_export::xml::guid`), so no two FMUs
    /// share one (delay_pid and motor_disc_rig once did when they were written by hand), and
    /// every table is valid.
    #[test]
    fn guids_are_unique_and_tables_valid() {
        for (i, m) in crate::MODELS.iter().enumerate() {
            let g = (m.guid)();
            assert!(
                (m.model_description)().contains(&format!(" guid=\"{g}\" ")),
                "{}",
                m.id
            );
            for n in &crate::MODELS[i + 1..] {
                assert_ne!(g, (n.guid)(), "{} and {}", m.id, n.id);
                assert_ne!(m.id, n.id);
            }
            let problems = (m.problems)();
            assert!(problems.is_empty(), "{}: {problems:?}", m.id);
        }
    }

    /// Every output and initial unknown of every FMU carries its `dependencies` (the variable
    /// tables declare each output's direct feedthrough; tests/feedthrough.rs measures it).
    #[test]
    fn every_unknown_declares_its_dependencies() {
        for m in crate::MODELS {
            let xml = (m.model_description)();
            let unknowns: Vec<&str> = xml
                .lines()
                .filter(|l| l.trim_start().starts_with("<Unknown "))
                .collect();
            assert!(!unknowns.is_empty(), "{}", m.id);
            for l in unknowns {
                assert!(
                    l.contains(" dependencies=\"") && l.contains(" dependenciesKind=\""),
                    "{}: {l}",
                    m.id
                );
            }
        }
    }
}
