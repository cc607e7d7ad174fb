//! The FMI 3.0 modelDescription.xml, generated from the same variable table as the FMI 2.0 one
//! ([`crate::fmi2::xml`]): the same variables with the same value references (unique across types, see
//! [`crate::core::vars::numbered`]), units, ranges, start values, causality, variability and `initial`,
//! the same ModelStructure (with value references instead of indices) and the same
//! UnitDefinitions, LogCategories and DefaultExperiment. Real is written as `Float64`, Integer
//! as `Int32`.
//!
//! A Float64 variable's `unit` and `displayUnit` are given by its `declaredType`: one
//! `<Float64Type>` per distinct (unit, displayUnit) pair in `<TypeDefinitions>`, named
//! `<quantity>_<unit>` (`Force_N`, `Length_m`) with `_<displayUnit>` appended when there is one
//! (`Length_m_mm`), and `_nominal<value>` for the type of a Model Exchange state whose nominal
//! is not 1 (`Length_m_mm_nominal0.1`; the nominal is on the type too) ([`type_name`]). FMI 3.0 allows the unit on either the variable or its type;
//! the type is the form the `fmi` crate's strict schema reader (fmi-schema 0.8) accepts, which
//! refuses `unit`/`displayUnit` on `<Float64>` itself.
//!
//! The instantiationToken is made like the FMI 2.0 GUID: [`FmuModel::GUID_PREFIX`], the
//! fingerprint of this XML with an empty token, and `}` ([`token`]). It differs from the FMI 2.0
//! GUID, so a state serialized through one version's API is refused by the other's.
//!
//! The capability flags say what the FMI 3.0 API of [`crate::fmi3`] does: variable communication
//! step sizes, FMU states with serialization; no Event Mode, no intermediate update, no early
//! return, no directional or adjoint derivatives, no output derivatives. A model with Model
//! Exchange also gets `<ModelExchange>` and its ModelStructure elements (below).
//!
//! The Model Exchange parts, from the model's [`crate::me::MeSpec`], as [`crate::fmi2::xml`]
//! writes them for FMI 2.0: the `<ModelExchange>`
//! element, the `derivative` attribute (the value reference of the state), the states' `nominal`
//! (on their `declaredType`), the event indicators, and the ModelStructure's
//! `<ContinuousStateDerivative>` and `<EventIndicator>` elements.
//!
//! FMI 3.0 lists each event indicator as a variable: a local continuous Float64 per
//! [`crate::me::MeIndicator`], with the value references after `time` ([`indicator_vr`]), so the
//! table's value references stay those of FMI 2.0. fmi3GetFloat64 of one gives the indicator's
//! value (as fmi3GetEventIndicators does). The knowns of the ModelStructure are those of FMI 2.0
//! (the inputs and the continuous states): the `<Output>` and `<InitialUnknown>` lists are
//! [`me_outputs`] and [`me_initial_unknowns`], the derivatives
//! [`me_derivatives`], and each event indicator depends on every state and on the
//! derivative inputs (a superset is safe). Event indicators are no InitialUnknowns (FMI 3.0
//! lists outputs, calculated parameters, states and derivatives there).

use crate::core::model::FmuModel;
use crate::core::structure::{
    initial_unknowns, me_derivatives, me_initial_unknowns, me_outputs, outputs, Unknown,
};
use crate::core::vars::{Causality, Kind, Variability};
use crate::core::xml::{cached, common_elements, esc, hash48, num, AUTHOR, COPYRIGHT, LICENSE};
use std::fmt::Write;

/// The instantiationToken of model `M` (computed once per process).
pub fn token<M: FmuModel>() -> &'static str {
    cached::<M>(3, || {
        let fingerprint = hash48(&with_token::<M>(""));
        format!("{}{fingerprint}}}", M::GUID_PREFIX)
    })
}

/// The value reference of the independent variable `time` (FMI 3.0 requires exactly one): the one
/// after the table's last, so the table's value references are those of FMI 2.0. fmi3GetFloat64
/// gives the FMU's time for it.
pub fn time_vr<M: FmuModel>() -> u32 {
    M::VARIABLES.len() as u32
}

/// The complete FMI 3.0 modelDescription.xml of the model.
pub fn model_description<M: FmuModel>() -> String {
    with_token::<M>(token::<M>())
}

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

/// The physical quantity of a unit of the variable tables, by dimension (the first part of a
/// type's name); `None` for a unit not listed (the type is then named after the unit alone).
fn quantity(unit: &str) -> Option<&'static str> {
    Some(match unit {
        "1" => "Dimensionless",
        "1/s" => "Rate",
        "m" => "Length",
        "m/s" => "Velocity",
        "m/s2" => "Acceleration",
        "s" => "Time",
        "N" => "Force",
        "N/m" => "Stiffness",
        "N.s/m" => "Damping",
        "N.m" => "Torque",
        "N.m/rad" => "RotationalStiffness",
        "kg" => "Mass",
        "kg.m2" => "Inertia",
        "rad" => "Angle",
        "rad/s" => "AngularVelocity",
        "rad/s2" => "AngularAcceleration",
        "rad.s" => "AngleTime",
        "mol/l" => "Concentration",
        "l/mol" => "InverseConcentration",
        _ => return None,
    })
}

/// The name of the `<Float64Type>` of a (unit, displayUnit) pair: `<quantity>_<unit>`, then
/// `_<displayUnit>` if there is one (`Length_m_mm`); a unit without a listed quantity gives
/// `Unit_<unit>`. Distinct pairs give distinct names.
fn type_name(unit: &str, display_unit: Option<&str>, nominal: Option<&str>) -> String {
    let mut name = format!("{}_{unit}", quantity(unit).unwrap_or("Unit"));
    if let Some(du) = display_unit {
        name.push('_');
        name.push_str(du);
    }
    if let Some(n) = nominal {
        name.push_str("_nominal");
        name.push_str(n);
    }
    name
}

/// The (unit, displayUnit, nominal) of the `declaredType` of the Float64 in row `row`, if it
/// has a unit (the nominal of a Model Exchange state, [`nominal`]).
fn float_type<M: FmuModel>(
    row: usize,
) -> Option<(&'static str, Option<&'static str>, Option<String>)> {
    let d = M::VARIABLES.get(row)?;
    if !matches!(d.kind, Kind::Real { .. }) {
        return None;
    }
    Some((d.unit?, d.display_unit, nominal::<M>(row)))
}

/// `<TypeDefinitions>` with one `<Float64Type>` per distinct (unit, displayUnit, nominal) of the
/// table's Real variables, sorted by unit, display unit and nominal; empty if no variable has a
/// unit.
fn type_definitions<M: FmuModel>() -> String {
    let mut pairs: Vec<_> = (0..M::VARIABLES.len())
        .filter_map(float_type::<M>)
        .collect();
    pairs.sort_unstable();
    pairs.dedup();
    let mut x = String::new();
    if pairs.is_empty() {
        return x;
    }
    let _ = writeln!(x, "  <TypeDefinitions>");
    for (u, du, nominal) in pairs {
        let _ = write!(
            x,
            r#"    <Float64Type name="{}" unit="{}""#,
            esc(&type_name(u, du, nominal.as_deref())),
            esc(u)
        );
        if let Some(du) = du {
            let _ = write!(x, r#" displayUnit="{}""#, esc(du));
        }
        if let Some(n) = &nominal {
            let _ = write!(x, r#" nominal="{n}""#);
        }
        let _ = writeln!(x, "/>");
    }
    let _ = writeln!(x, "  </TypeDefinitions>");
    x
}

fn with_token<M: FmuModel>(token: &str) -> String {
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        "<!-- Generated from the variable table of {} by fmi_export; do not edit by hand. -->",
        M::MODEL_IDENTIFIER
    );
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{id}" instantiationToken="{token}" description="{desc}" author="{author}" version="{ver}" copyright="{copyright}" license="{license}" generationTool="hill_cosim fmi_export {ver}" variableNamingConvention="structured">"#,
        id = M::MODEL_IDENTIFIER,
        desc = esc(M::DESCRIPTION),
        ver = env!("CARGO_PKG_VERSION"),
        author = AUTHOR,
        copyright = COPYRIGHT,
        license = LICENSE,
    );
    x.push_str(&element::<M>());
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="{d}" providesAdjointDerivatives="{d}" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>"#,
        M::MODEL_IDENTIFIER,
        d = M::PARTIALS.is_some()
    );
    // The log categories' descriptions name the statuses as FMI 3.0 does.
    x.push_str(
        &common_elements::<M>(&type_definitions::<M>()).replace("return fmi2", "return fmi3"),
    );

    let _ = writeln!(x, "  <ModelVariables>");
    let _ = writeln!(
        x,
        r#"    <Float64 name="time" valueReference="{}" description="Simulation time (the independent variable)" causality="independent" variability="continuous"/>"#,
        time_vr::<M>()
    );
    for (row, d) in M::VARIABLES.iter().enumerate() {
        let tag = match d.kind {
            Kind::Real { .. } => "Float64",
            Kind::Integer { .. } => "Int32",
            Kind::Boolean { .. } => "Boolean",
        };
        let _ = write!(
            x,
            r#"    <{tag} name="{}" valueReference="{}" description="{}" causality="{}" variability="{}""#,
            esc(d.name),
            d.vr,
            esc(d.description),
            causality(d.causality),
            variability(d.variability)
        );
        if let Some(init) = d.initial() {
            let _ = write!(x, r#" initial="{init}""#);
        }
        let start = d.has_start();
        match d.kind {
            Kind::Real { start: s, min, max } => {
                if let Some((u, du, nominal)) = float_type::<M>(row) {
                    let ty = type_name(u, du, nominal.as_deref());
                    let _ = write!(x, r#" declaredType="{}""#, esc(&ty));
                }
                if let Some(m) = min {
                    let _ = write!(x, r#" min="{}""#, num(m));
                }
                if let Some(m) = max {
                    let _ = write!(x, r#" max="{}""#, num(m));
                }
                if start {
                    let _ = write!(x, r#" start="{}""#, num(s));
                }
                x.push_str(&float64_attributes::<M>(row));
            }
            Kind::Integer { start: s, min, max } => {
                if let Some(m) = min {
                    let _ = write!(x, r#" min="{m}""#);
                }
                if let Some(m) = max {
                    let _ = write!(x, r#" max="{m}""#);
                }
                if start {
                    let _ = write!(x, r#" start="{s}""#);
                }
            }
            Kind::Boolean { start: s } => {
                if start {
                    let _ = write!(x, r#" start="{s}""#);
                }
            }
        }
        let _ = writeln!(x, "/>");
    }
    x.push_str(&indicator_variables::<M>());
    let _ = writeln!(x, "  </ModelVariables>");

    let _ = writeln!(x, "  <ModelStructure>");
    // An unknown's index is its value reference + 1 (the table's rows are the value references;
    // the event indicators' variables follow `time`).
    let vr = |index: usize| index.saturating_sub(1);
    for (tag, list) in model_structure::<M>() {
        for u in &list {
            let _ = write!(x, r#"    <{tag} valueReference="{}""#, vr(u.index));
            if let Some(deps) = &u.dependencies {
                let list = |f: &dyn Fn(&(usize, &str)) -> String| {
                    deps.iter().map(f).collect::<Vec<_>>().join(" ")
                };
                let _ = write!(
                    x,
                    r#" dependencies="{}" dependenciesKind="{}""#,
                    list(&|d| vr(d.0).to_string()),
                    list(&|d| d.1.to_string())
                );
            }
            let _ = writeln!(x, "/>");
        }
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

/// The `<ModelExchange>` element (one line, indented), or "" for a co-simulation-only FMU.
/// `needsCompletedIntegratorStep` is false: the models have no step events.
pub fn element<M: FmuModel>() -> String {
    if M::MODEL_EXCHANGE.is_none() {
        return String::new();
    }
    format!(
        "  <ModelExchange modelIdentifier=\"{}\" needsExecutionTool=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"{d}\" providesAdjointDerivatives=\"{d}\" providesPerElementDependencies=\"false\" needsCompletedIntegratorStep=\"false\" providesEvaluateDiscreteStates=\"false\"/>\n",
        M::MODEL_IDENTIFIER,
        d = M::PARTIALS.is_some()
    )
}

/// The value reference of event indicator `i`: after `time` ([`time_vr`]).
pub fn indicator_vr<M: FmuModel>(i: usize) -> u32 {
    (M::VARIABLES.len() + 1 + i) as u32
}

/// The event indicator whose variable has value reference `vr`, if any.
pub fn indicator_of<M: FmuModel>(vr: u32) -> Option<usize> {
    let n = M::MODEL_EXCHANGE.map_or(0, |s| s.event_indicators.len());
    (0..n).find(|&i| indicator_vr::<M>(i) == vr)
}

/// The `nominal` of the state in row `row`, unless 1 (written on its `declaredType`, the form
/// the `fmi` crate's strict reader accepts, (the module documentation)).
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
    let knowns = me_derivatives::<M>(false)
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
            ("Output", outputs::<M>()),
            ("InitialUnknown", initial_unknowns::<M>()),
        ];
    }
    vec![
        ("Output", me_outputs::<M>(true)),
        ("ContinuousStateDerivative", me_derivatives::<M>(true)),
        ("InitialUnknown", me_initial_unknowns::<M>()),
        ("EventIndicator", event_indicators::<M>()),
    ]
}
