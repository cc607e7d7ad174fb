//! The Model Exchange parts of the FMI 2.0 modelDescription ([`crate::xml`]), from the model's
//! [`crate::me::MeSpec`]: the `<ModelExchange>` element, `numberOfEventIndicators`, the
//! `derivative` (and `nominal`) attributes of the states' derivative variables, and the
//! ModelStructure's `<Derivatives>`.
//!
//! The ModelStructure is shared by both interfaces (FMI 2.0, section 2.2.8). Its knowns are the
//! inputs and, for Model Exchange, the continuous states: for an FMU with Model Exchange every
//! output's `<Outputs>` dependencies therefore name the states as well (all of them, kind
//! `dependent`: a superset is safe), beside the inputs of its direct feedthrough
//! ([`crate::structure`]); a co-simulation importer looks only at the inputs among them. The
//! derivative variables that are no outputs (`der(...)`, causality local) are `<InitialUnknowns>`
//! too, depending on every input and parameter.

use crate::structure::Unknown;
use crate::vars::{Causality, Kind};
use crate::FmuModel;

/// The 1-based index of the variable `name`.
fn index_of<M: FmuModel>(name: &str) -> Option<usize> {
    M::VARIABLES
        .iter()
        .position(|d| d.name == name)
        .map(|i| i + 1)
}

/// numberOfEventIndicators.
pub fn number_of_event_indicators<M: FmuModel>() -> usize {
    M::MODEL_EXCHANGE.map_or(0, |s| s.event_indicators.len())
}

/// The `<ModelExchange>` element (one line, indented), or "" for a co-simulation-only FMU.
pub fn element<M: FmuModel>() -> String {
    if M::MODEL_EXCHANGE.is_none() {
        return String::new();
    }
    format!(
        "  <ModelExchange modelIdentifier=\"{}\" needsExecutionTool=\"false\" completedIntegratorStepNotNeeded=\"true\" canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"false\"/>\n",
        M::MODEL_IDENTIFIER
    )
}

/// The extra attributes of the `<Real>` of the variable in row `row`: `derivative` (the 1-based
/// index of the state it is the derivative of) and, for a state, its `nominal` unless 1.
pub fn real_attributes<M: FmuModel>(row: usize) -> String {
    let Some(spec) = M::MODEL_EXCHANGE else {
        return String::new();
    };
    let Some(d) = M::VARIABLES.get(row) else {
        return String::new();
    };
    let mut a = String::new();
    for s in spec.states {
        if s.state == d.name && s.nominal != 1.0 {
            a += &format!(" nominal=\"{}\"", crate::xml::num(s.nominal));
        }
    }
    for s in spec.states {
        if s.derivative == d.name {
            if let Some(i) = index_of::<M>(s.state) {
                a += &format!(" derivative=\"{i}\"");
            }
        }
    }
    a
}

/// The 1-based indices of the states, ordered.
fn state_indices<M: FmuModel>() -> Vec<usize> {
    let mut v: Vec<usize> = M::MODEL_EXCHANGE
        .map_or(&[][..], |s| s.states)
        .iter()
        .filter_map(|s| index_of::<M>(s.state))
        .collect();
    v.sort_unstable();
    v
}

/// Merge `extra` (kind `dependent`) into declared dependencies, ordered by index.
fn merged(
    deps: Option<Vec<(usize, &'static str)>>,
    extra: &[usize],
) -> Option<Vec<(usize, &'static str)>> {
    let mut d = deps?;
    for &i in extra {
        if !d.iter().any(|x| x.0 == i) {
            d.push((i, "dependent"));
        }
    }
    d.sort_unstable();
    Some(d)
}

/// The `<Outputs>`: [`crate::structure::outputs`] with the states added for Model Exchange.
pub fn outputs<M: FmuModel>() -> Vec<Unknown> {
    let states = state_indices::<M>();
    crate::structure::outputs::<M>()
        .into_iter()
        .map(|u| Unknown {
            index: u.index,
            dependencies: merged(u.dependencies, &states),
        })
        .collect()
}

/// The `<Derivatives>`: per state its derivative variable, depending on every state and on the
/// declared [`crate::me::MeSpec::derivative_inputs`].
pub fn derivatives<M: FmuModel>() -> Vec<Unknown> {
    let Some(spec) = M::MODEL_EXCHANGE else {
        return Vec::new();
    };
    let mut knowns = state_indices::<M>();
    knowns.extend(
        spec.derivative_inputs
            .iter()
            .filter_map(|n| index_of::<M>(n)),
    );
    knowns.sort_unstable();
    knowns.dedup();
    spec.states
        .iter()
        .filter_map(|s| index_of::<M>(s.derivative))
        .map(|index| Unknown {
            index,
            dependencies: Some(knowns.iter().map(|&k| (k, "dependent")).collect()),
        })
        .collect()
}

/// The `<InitialUnknowns>`: [`crate::structure::initial_unknowns`] and the derivative variables
/// that are not outputs, ordered by index.
pub fn initial_unknowns<M: FmuModel>() -> Vec<Unknown> {
    let mut list = crate::structure::initial_unknowns::<M>();
    let Some(spec) = M::MODEL_EXCHANGE else {
        return list;
    };
    let knowns: Vec<(usize, &'static str)> = M::VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, d)| matches!(d.causality, Causality::Input | Causality::Parameter))
        .map(|(i, _)| (i + 1, "dependent"))
        .collect();
    for s in spec.states {
        let Some(i) = index_of::<M>(s.derivative) else {
            continue;
        };
        if M::VARIABLES[i - 1].causality == Causality::Local && !list.iter().any(|u| u.index == i) {
            list.push(Unknown {
                index: i,
                dependencies: Some(knowns.clone()),
            });
        }
    }
    list.sort_by_key(|u| u.index);
    list
}

/// The problems of the Model Exchange declaration: states and derivatives that are no Real
/// variables of the table, a derivative that is an input or parameter, a nominal <= 0.
pub fn problems<M: FmuModel>() -> Vec<String> {
    let Some(spec) = M::MODEL_EXCHANGE else {
        return Vec::new();
    };
    let mut p = Vec::new();
    let real = |n: &str| {
        M::VARIABLES
            .iter()
            .find(|d| d.name == n && matches!(d.kind, Kind::Real { .. }))
    };
    for s in spec.states {
        for n in [s.state, s.derivative] {
            match real(n) {
                None => p.push(format!("Model Exchange: {n} is no Real variable")),
                Some(d) if matches!(d.causality, Causality::Input | Causality::Parameter) => {
                    p.push(format!("Model Exchange: {n} is an input or parameter"))
                }
                _ => {}
            }
        }
        if !(s.nominal > 0.0 && s.nominal.is_finite()) {
            p.push(format!(
                "Model Exchange: nominal of {} must be > 0",
                s.state
            ));
        }
    }
    for z in spec.event_indicators {
        if M::VARIABLES.iter().any(|d| d.name == z.name) || z.name == "time" {
            p.push(format!(
                "Model Exchange: event indicator {} has the name of a variable",
                z.name
            ));
        }
    }
    for n in spec.derivative_inputs {
        if !M::VARIABLES
            .iter()
            .any(|d| d.name == *n && d.causality == Causality::Input)
        {
            p.push(format!("Model Exchange: derivative input {n} is no input"));
        }
    }
    p
}
