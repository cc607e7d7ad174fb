//! modelDescription.xml, generated from the variable table (the single source of truth).

use crate::log::Category;
use crate::vars::{Causality, Kind, Variability};
use crate::FmuModel;
use std::any::TypeId;
use std::fmt::Write;
use std::sync::{Mutex, PoisonError};

/// `s` escaped for XML/HTML text and attribute values (`&`, `<`, `>`, `"`).
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A real number as the XML writes it: shortest round-trip form.
pub(crate) fn num(x: f64) -> String {
    let s = format!("{x:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

/// The SI base-unit exponents of the units used by the models.
fn base_unit(unit: &str) -> Option<&'static str> {
    Some(match unit {
        "m" => r#"m="1""#,
        "m/s" => r#"m="1" s="-1""#,
        "m/s2" => r#"m="1" s="-2""#,
        "s" => r#"s="1""#,
        "1/s" => r#"s="-1""#,
        "N" => r#"kg="1" m="1" s="-2""#,
        "N/m" => r#"kg="1" s="-2""#,
        "N.s/m" => r#"kg="1" s="-1""#,
        "N.m" => r#"kg="1" m="2" s="-2""#,
        "N.m/rad" => r#"kg="1" m="2" s="-2" rad="-1""#,
        "kg" => r#"kg="1""#,
        "kg.m2" => r#"kg="1" m="2""#,
        "rad" => r#"rad="1""#,
        "rad/s" => r#"rad="1" s="-1""#,
        "rad/s2" => r#"rad="1" s="-2""#,
        "rad.s" => r#"rad="1" s="1""#,
        "mol/l" => r#"mol="1" m="-3" factor="1000""#,
        "l/mol" => r#"mol="-1" m="3" factor="0.001""#,
        "1" => "",
        _ => return None,
    })
}

fn display_unit(name: &str) -> Option<&'static str> {
    Some(match name {
        "deg" => r#"<DisplayUnit name="deg" factor="57.29577951308232"/>"#,
        "deg/s" => r#"<DisplayUnit name="deg/s" factor="57.29577951308232"/>"#,
        "mm" => r#"<DisplayUnit name="mm" factor="1000"/>"#,
        "ms" => r#"<DisplayUnit name="ms" factor="1000"/>"#,
        _ => return None,
    })
}

/// The fingerprint of the model's modelDescription: FNV-1a (64 bit) of the XML with the GUID left
/// out (an empty `guid` attribute), as the 12 hex digits of its low 48 bits. The GUID is
/// [`FmuModel::GUID_PREFIX`] followed by it ([`guid`]), so the GUID changes whenever the XML does,
/// as FMI 2.0 asks of it ("fingerprint of xml-file content"): an importer's cached
/// modelDescription cannot be paired with a binary of other variables, a serialized state of
/// another version is refused, and no two FMUs share a GUID. The FMI 3.0 instantiationToken is
/// made the same way from the FMI 3.0 modelDescription ([`crate::xml3::token`]).
pub fn fingerprint<M: FmuModel>() -> String {
    hash48(&model_description_with_guid::<M>(""))
}

/// The low 48 bits of the FNV-1a (64 bit) hash of `xml`, as 12 hex digits.
pub(crate) fn hash48(xml: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in xml.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{:012x}", h & 0xffff_ffff_ffff)
}

/// The GUID of model `M`: [`FmuModel::GUID_PREFIX`], the [`fingerprint`] of its modelDescription
/// and `}`. Computed at the first use in the process and kept (one small string per model type).
pub fn guid<M: FmuModel>() -> &'static str {
    cached::<M>(2, || format!("{}{}}}", M::GUID_PREFIX, fingerprint::<M>()))
}

/// The string `make` gives for model `M` and FMI version `version`, computed once per process.
pub(crate) fn cached<M: FmuModel>(version: u8, make: impl FnOnce() -> String) -> &'static str {
    type Cache = Vec<((TypeId, u8), &'static str)>;
    static CACHE: Mutex<Cache> = Mutex::new(Vec::new());
    // A panic while the lock is held cannot leave the list inconsistent (push is the only write).
    let cache = CACHE.lock().unwrap_or_else(PoisonError::into_inner);
    let key = (TypeId::of::<M>(), version);
    if let Some(&(_, g)) = cache.iter().find(|(k, _)| *k == key) {
        return g;
    }
    // The lock is released before `make` could need it again (the cache of another version).
    drop(cache);
    let g: &'static str = Box::leak(make().into_boxed_str());
    let mut cache = CACHE.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some(&(_, g)) = cache.iter().find(|(k, _)| *k == key) {
        return g;
    }
    cache.push((key, g));
    g
}

/// Problems that make the table unfit for an XML (unknown units, bad value references, bad
/// dependency declarations).
pub fn problems<M: FmuModel>() -> Vec<String> {
    let mut p = crate::vars::check_table(M::VARIABLES);
    p.extend(crate::structure::problems::<M>());
    p.extend(crate::xml_me::problems::<M>());
    for d in M::VARIABLES {
        if let Some(u) = d.unit {
            if base_unit(u).is_none() {
                p.push(format!("{}: unit \"{u}\" has no UnitDefinition", d.name));
            }
        }
        if let Some(du) = d.display_unit {
            if display_unit(du).is_none() {
                p.push(format!("{}: display unit \"{du}\" is not known", d.name));
            }
        }
    }
    p
}

/// The `author` of every FMU of the workspace (as in LICENSE-MIT and CITATION.cff).
pub const AUTHOR: &str = "The hill_cosim authors";
/// The `copyright` of every FMU.
pub const COPYRIGHT: &str = "Copyright 2026 The hill_cosim authors";
/// The `license` of every FMU: the SPDX expression of the workspace's Cargo.toml; the texts are
/// in the FMU's documentation/LICENSE.txt.
pub const LICENSE: &str = "MIT OR Apache-2.0";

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
        nei = crate::xml_me::number_of_event_indicators::<M>(),
    );
    x.push_str(&crate::xml_me::element::<M>());
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#,
        M::MODEL_IDENTIFIER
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
                x.push_str(&crate::xml_me::real_attributes::<M>(i));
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
        ("Outputs", crate::xml_me::outputs::<M>()),
        ("Derivatives", crate::xml_me::derivatives::<M>()),
        ("InitialUnknowns", crate::xml_me::initial_unknowns::<M>()),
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

/// The elements both versions' modelDescriptions have in the same form: UnitDefinitions,
/// LogCategories and DefaultExperiment (indented by two spaces, each line ending in a newline),
/// with `type_definitions` (a complete `<TypeDefinitions>` element or empty) between the
/// UnitDefinitions and the LogCategories, where both versions' schemas place it.
pub(crate) fn common_elements<M: FmuModel>(type_definitions: &str) -> String {
    let mut x = String::new();
    let mut units: Vec<(&str, Option<&str>)> = Vec::new();
    for d in M::VARIABLES {
        if let Some(u) = d.unit {
            match units.iter_mut().find(|(n, _)| *n == u) {
                Some(entry) => {
                    if entry.1.is_none() {
                        entry.1 = d.display_unit;
                    }
                }
                None => units.push((u, d.display_unit)),
            }
        }
    }
    units.sort_by(|a, b| a.0.cmp(b.0));
    if !units.is_empty() {
        let _ = writeln!(x, "  <UnitDefinitions>");
        for (u, du) in &units {
            let base = base_unit(u).unwrap_or("");
            let _ = write!(x, r#"    <Unit name="{}"><BaseUnit {}/>"#, esc(u), base);
            if let Some(du) = du.and_then(display_unit) {
                let _ = write!(x, "{du}");
            }
            let _ = writeln!(x, "</Unit>");
        }
        let _ = writeln!(x, "  </UnitDefinitions>");
    }
    x.push_str(type_definitions);

    let _ = writeln!(x, "  <LogCategories>");
    for c in Category::ALL {
        let _ = writeln!(
            x,
            r#"    <Category name="{}" description="{}"/>"#,
            c.name(),
            esc(c.description())
        );
    }
    let _ = writeln!(x, "  </LogCategories>");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0" stopTime="{}" stepSize="{}"/>"#,
        num(M::DEFAULT_STOP_TIME),
        num(M::DEFAULT_STEP_SIZE)
    );

    x
}
