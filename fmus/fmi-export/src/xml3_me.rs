//! The Model Exchange parts of the FMI 3.0 modelDescription ([`crate::xml3`]), from the model's
//! [`crate::me::MeSpec`], as [`crate::xml_me`] writes them for FMI 2.0: the `<ModelExchange>`
//! element, the `derivative` attribute (the value reference of the state), the states' `nominal`
//! (on their `declaredType`), the event indicators, and the ModelStructure's
//! `<ContinuousStateDerivative>` and `<EventIndicator>` elements.
//!
//! FMI 3.0 lists each event indicator as a variable: a local continuous Float64 per
//! [`crate::me::MeIndicator`], with the value references after `time` ([`indicator_vr`]), so the
//! table's value references stay those of FMI 2.0. fmi3GetFloat64 of one gives the indicator's
//! value (as fmi3GetEventIndicators does). The knowns of the ModelStructure are those of FMI 2.0
//! (the inputs and the continuous states): the `<Output>` and `<InitialUnknown>` lists are
//! [`crate::xml_me::outputs`] and [`crate::xml_me::initial_unknowns`], the derivatives
//! [`crate::xml_me::derivatives`], and each event indicator depends on every state and on the
//! derivative inputs (a superset is safe). Event indicators are no InitialUnknowns (FMI 3.0
//! lists outputs, calculated parameters, states and derivatives there).

use crate::structure::Unknown;
use crate::xml::{esc, num};
use crate::FmuModel;
use std::fmt::Write;

/// The `<ModelExchange>` element (one line, indented), or "" for a co-simulation-only FMU.
/// `needsCompletedIntegratorStep` is false: the models have no step events.
pub fn element<M: FmuModel>() -> String {
    if M::MODEL_EXCHANGE.is_none() {
        return String::new();
    }
    format!(
        "  <ModelExchange modelIdentifier=\"{}\" needsExecutionTool=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"false\" providesAdjointDerivatives=\"false\" providesPerElementDependencies=\"false\" needsCompletedIntegratorStep=\"false\" providesEvaluateDiscreteStates=\"false\"/>\n",
        M::MODEL_IDENTIFIER
    )
}

/// The value reference of event indicator `i`: after `time` ([`crate::xml3::time_vr`]).
pub fn indicator_vr<M: FmuModel>(i: usize) -> u32 {
    (M::VARIABLES.len() + 1 + i) as u32
}

/// The event indicator whose variable has value reference `vr`, if any.
pub fn indicator_of<M: FmuModel>(vr: u32) -> Option<usize> {
    let n = M::MODEL_EXCHANGE.map_or(0, |s| s.event_indicators.len());
    (0..n).find(|&i| indicator_vr::<M>(i) == vr)
}

/// The `nominal` of the state in row `row`, unless 1 (written on its `declaredType`, the form
/// the `fmi` crate's strict reader accepts, [`crate::xml3`]).
pub fn nominal<M: FmuModel>(row: usize) -> Option<String> {
    let (spec, d) = (M::MODEL_EXCHANGE?, M::VARIABLES.get(row)?);
    let s = spec.states.iter().find(|s| s.state == d.name)?;
    (s.nominal != 1.0).then(|| num(s.nominal))
}

/// The extra attributes of the `<Float64>` in row `row`: `derivative` (the state's value
/// reference) for a derivative variable.
pub fn float64_attributes<M: FmuModel>(row: usize) -> String {
    let (Some(spec), Some(d)) = (M::MODEL_EXCHANGE, M::VARIABLES.get(row)) else {
        return String::new();
    };
    let mut a = String::new();
    for s in spec.states {
        if s.derivative == d.name {
            if let Some(state) = M::VARIABLES.iter().find(|v| v.name == s.state) {
                let _ = write!(a, " derivative=\"{}\"", state.vr);
            }
        }
    }
    a
}

/// The `<Float64>` variables of the event indicators (indented lines), "" without any.
pub fn indicator_variables<M: FmuModel>() -> String {
    let mut x = String::new();
    let Some(spec) = M::MODEL_EXCHANGE else {
        return x;
    };
    for (i, z) in spec.event_indicators.iter().enumerate() {
        let _ = writeln!(
            x,
            r#"    <Float64 name="{}" valueReference="{}" description="{}" causality="local" variability="continuous"/>"#,
            esc(z.name),
            indicator_vr::<M>(i),
            esc(z.description)
        );
    }
    x
}

/// The `<EventIndicator>`s: per indicator its variable (index = value reference + 1, like the
/// table's rows), depending on every state and derivative input.
pub fn event_indicators<M: FmuModel>() -> Vec<Unknown> {
    let Some(spec) = M::MODEL_EXCHANGE else {
        return Vec::new();
    };
    // The knowns of the derivatives: the states and the derivative inputs.
    let knowns = crate::xml_me::derivatives::<M>()
        .into_iter()
        .next()
        .and_then(|u| u.dependencies)
        .unwrap_or_default();
    (0..spec.event_indicators.len())
        .map(|i| Unknown {
            index: indicator_vr::<M>(i) as usize + 1,
            dependencies: Some(knowns.clone()),
        })
        .collect()
}

/// The ModelStructure of the FMI 3.0 modelDescription as (element name, unknowns), in the order
/// of the schema: outputs, continuous state derivatives, initial unknowns, event indicators.
pub fn model_structure<M: FmuModel>() -> Vec<(&'static str, Vec<Unknown>)> {
    if M::MODEL_EXCHANGE.is_none() {
        return vec![
            ("Output", crate::structure::outputs::<M>()),
            ("InitialUnknown", crate::structure::initial_unknowns::<M>()),
        ];
    }
    vec![
        ("Output", crate::xml_me::outputs::<M>()),
        (
            "ContinuousStateDerivative",
            crate::xml_me::derivatives::<M>(),
        ),
        ("InitialUnknown", crate::xml_me::initial_unknowns::<M>()),
        ("EventIndicator", event_indicators::<M>()),
    ]
}
