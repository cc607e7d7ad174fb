//! The FMI 2.0 modelDescription.xml, generated from the variable table (the single source of
//! truth), with its Model Exchange parts for a model that declares
//! [`crate::FmuModel::MODEL_EXCHANGE`]: the `<ModelExchange>` element, `numberOfEventIndicators`,
//! the `derivative` (and `nominal`) attributes of the states' derivative variables, and the
//! ModelStructure's `<Derivatives>` ([`crate::core::structure`] has the lists both versions
//! write). The GUID is the fingerprint of this XML ([`guid`]).

use crate::core::model::FmuModel;
use crate::core::structure::{me_derivatives, me_initial_unknowns, me_outputs};
use crate::core::vars::{Causality, Kind, Variability};
use crate::core::xml::{cached, common_elements, esc, hash48, num, AUTHOR, COPYRIGHT, LICENSE};
use std::fmt::Write;

pub use crate::core::xml::problems;

/// The fingerprint of the model's modelDescription: FNV-1a (64 bit) of the XML with the GUID left
/// out (an empty `guid` attribute), as the 12 hex digits of its low 48 bits. The GUID is
/// [`FmuModel::GUID_PREFIX`] followed by it ([`guid`]), so the GUID changes whenever the XML does,
/// as FMI 2.0 asks of it ("fingerprint of xml-file content"): an importer's cached
/// modelDescription cannot be paired with a binary of other variables, a serialized state of
/// another version is refused, and no two FMUs share a GUID. The FMI 3.0 instantiationToken is
/// made the same way from the FMI 3.0 modelDescription ([`crate::fmi3::xml::token`]).
pub fn fingerprint<M: FmuModel>() -> String {
    hash48(&model_description_with_guid::<M>(""))
}

/// The GUID of model `M`: [`FmuModel::GUID_PREFIX`], the [`fingerprint`] of its modelDescription
/// and `}`. Computed at the first use in the process and kept (one small string per model type).
pub fn guid<M: FmuModel>() -> &'static str {
    cached::<M>(2, || format!("{}{}}}", M::GUID_PREFIX, fingerprint::<M>()))
}

/// The complete modelDescription.xml of the model.
pub fn model_description<M: FmuModel>() -> String {
    model_description_with_guid::<M>(guid::<M>())
}

fn model_description_with_guid<M: FmuModel>(guid: &str) -> String {
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        "<!-- Generated from the variable table of {} by fmi_export; do not edit by hand. -->",
        M::MODEL_IDENTIFIER
    );
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{id}" guid="{guid}" description="{desc}" author="{author}" version="{ver}" copyright="{copyright}" license="{license}" generationTool="hill_cosim fmi_export {ver}" variableNamingConvention="structured" numberOfEventIndicators="{nei}">"#,
        id = M::MODEL_IDENTIFIER,
        desc = esc(M::DESCRIPTION),
        ver = env!("CARGO_PKG_VERSION"),
        author = AUTHOR,
        copyright = COPYRIGHT,
        license = LICENSE,
        nei = number_of_event_indicators::<M>(),
    );
    x.push_str(&element::<M>());
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="{}"/>"#,
        M::MODEL_IDENTIFIER,
        M::PARTIALS.is_some()
    );

    x.push_str(&common_elements::<M>(""));

    let _ = writeln!(x, "  <ModelVariables>");
    for (i, d) in M::VARIABLES.iter().enumerate() {
        let causality = match d.causality {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        };
        let variability = match d.variability {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        };
        let _ = writeln!(x, "    <!-- {} -->", i + 1);
        let _ = write!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{}" description="{}" causality="{causality}" variability="{variability}""#,
            esc(d.name),
            d.vr,
            esc(d.description)
        );
        if let Some(init) = d.initial() {
            let _ = write!(x, r#" initial="{init}""#);
        }
        let _ = write!(x, ">");
        let start = d.has_start();
        match d.kind {
            Kind::Real { start: s, min, max } => {
                let _ = write!(x, "<Real");
                if let Some(u) = d.unit {
                    let _ = write!(x, r#" unit="{}""#, esc(u));
                }
                if let Some(du) = d.display_unit {
                    let _ = write!(x, r#" displayUnit="{}""#, esc(du));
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
                x.push_str(&real_attributes::<M>(i));
                let _ = write!(x, "/>");
            }
            Kind::Integer { start: s, min, max } => {
                let _ = write!(x, "<Integer");
                if let Some(m) = min {
                    let _ = write!(x, r#" min="{m}""#);
                }
                if let Some(m) = max {
                    let _ = write!(x, r#" max="{m}""#);
                }
                if start {
                    let _ = write!(x, r#" start="{s}""#);
                }
                let _ = write!(x, "/>");
            }
            Kind::Boolean { start: s } => {
                let _ = write!(x, "<Boolean");
                if start {
                    let _ = write!(x, r#" start="{s}""#);
                }
                let _ = write!(x, "/>");
            }
        }
        let _ = writeln!(x, "</ScalarVariable>");
    }
    let _ = writeln!(x, "  </ModelVariables>");

    let _ = writeln!(x, "  <ModelStructure>");
    for (tag, list) in [
        ("Outputs", me_outputs::<M>(false)),
        ("Derivatives", me_derivatives::<M>(false)),
        ("InitialUnknowns", me_initial_unknowns::<M>()),
    ] {
        if list.is_empty() {
            continue;
        }
        let _ = writeln!(x, "    <{tag}>");
        for u in &list {
            let _ = writeln!(
                x,
                r#"      <Unknown index="{}"{}/>"#,
                u.index,
                u.attributes()
            );
        }
        let _ = writeln!(x, "    </{tag}>");
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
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
        "  <ModelExchange modelIdentifier=\"{}\" needsExecutionTool=\"false\" completedIntegratorStepNotNeeded=\"true\" canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"{}\"/>\n",
        M::MODEL_IDENTIFIER,
        M::PARTIALS.is_some()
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
            a += &format!(" nominal=\"{}\"", num(s.nominal));
        }
    }
    for s in spec.states {
        if s.derivative == d.name {
            if let Some(i) = crate::core::structure::index_of::<M>(s.state) {
                a += &format!(" derivative=\"{i}\"");
            }
        }
    }
    a
}
