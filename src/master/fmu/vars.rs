//! The variable table of an FMU with units, read from its modelDescription (the `fmi` crate's
//! schema does not carry units): FMI 2.0 `<ScalarVariable>` elements with a type child, FMI 3.0
//! `<Float64>`, `<Int32>`, `<Boolean>`, ... elements.

use anyhow::{anyhow, Result};
use std::collections::HashMap;
use std::path::Path;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
}

/// The FMI type name (`Real`, `Integer`, `Boolean`, `String`).
impl std::fmt::Display for VarType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        })
    }
}

#[derive(Debug, Clone)]
pub struct VarInfo {
    pub name: String,
    pub vr: u32,
    pub ty: VarType,
    pub causality: String,
    pub variability: String,
    pub unit: Option<String>,
}

fn value_reference(node: roxmltree::Node, name: &str, path: &Path) -> Result<u32> {
    node.attribute("valueReference")
        .and_then(|v| v.parse().ok())
        .ok_or_else(|| {
            anyhow!(
                "FMU {}: variable {name} has no valid valueReference",
                path.display()
            )
        })
}

/// The variables of an FMI 2.0 `<ModelVariables>`: `<ScalarVariable>` with a type child.
pub(super) fn vars2(mv: roxmltree::Node, path: &Path) -> Result<HashMap<String, VarInfo>> {
    let mut vars = HashMap::new();
    for sv in mv.children().filter(|n| n.has_tag_name("ScalarVariable")) {
        let name = sv.attribute("name").unwrap_or_default().to_string();
        let vr = value_reference(sv, &name, path)?;
        let Some(elem) = sv.children().find(|n| n.is_element()) else {
            continue;
        };
        let ty = match elem.tag_name().name() {
            "Real" => VarType::Real,
            "Integer" | "Enumeration" => VarType::Integer,
            "Boolean" => VarType::Boolean,
            _ => VarType::String,
        };
        vars.insert(
            name.clone(),
            VarInfo {
                name,
                vr,
                ty,
                causality: sv.attribute("causality").unwrap_or("local").to_string(),
                variability: sv
                    .attribute("variability")
                    .unwrap_or("continuous")
                    .to_string(),
                unit: elem.attribute("unit").map(str::to_string),
            },
        );
    }
    Ok(vars)
}

/// The units of an FMI 3.0 `<TypeDefinitions>`: type name to its `unit` attribute.
pub(super) fn type_units(root: roxmltree::Node) -> HashMap<String, String> {
    root.children()
        .filter(|n| n.has_tag_name("TypeDefinitions"))
        .flat_map(|td| td.children().filter(|n| n.is_element()))
        .filter_map(|t| {
            Some((
                t.attribute("name")?.to_string(),
                t.attribute("unit")?.to_string(),
            ))
        })
        .collect()
}

/// The variables of an FMI 3.0 `<ModelVariables>`: one element per variable named by its type.
/// Float64, Int32 and Boolean are the types the master moves (as FMI 2.0's Real, Integer and
/// Boolean); the others are listed as [`VarType::String`], which the master refuses by name. A
/// variable's unit is its own `unit` attribute, else that of its `declaredType` (`type_units`).
pub(super) fn vars3(
    mv: roxmltree::Node,
    type_units: &HashMap<String, String>,
    path: &Path,
) -> Result<HashMap<String, VarInfo>> {
    let mut vars = HashMap::new();
    for v in mv.children().filter(|n| n.is_element()) {
        let name = v.attribute("name").unwrap_or_default().to_string();
        let vr = value_reference(v, &name, path)?;
        let ty = match v.tag_name().name() {
            "Float64" => VarType::Real,
            "Int32" => VarType::Integer,
            "Boolean" => VarType::Boolean,
            _ => VarType::String,
        };
        let variability = match (v.attribute("variability"), ty) {
            (Some(x), _) => x,
            (None, VarType::Real) => "continuous",
            (None, _) => "discrete",
        };
        vars.insert(
            name.clone(),
            VarInfo {
                name,
                vr,
                ty,
                causality: v.attribute("causality").unwrap_or("local").to_string(),
                variability: variability.to_string(),
                unit: v.attribute("unit").map(str::to_string).or_else(|| {
                    v.attribute("declaredType")
                        .and_then(|t| type_units.get(t))
                        .cloned()
                }),
            },
        );
    }
    Ok(vars)
}
