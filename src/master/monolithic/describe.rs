//! What the monolithic mode reads of an FMI 2.0 modelDescription beyond [`FmuInfo`]: whether
//! the FMU offers Model Exchange, its numbers of continuous states (the `<Derivatives>` entries)
//! and event indicators, and the ModelStructure dependencies of its outputs and derivatives on
//! its inputs (FMI 2.0, section 2.2.8), which order the connections inside a right-hand side, and
//! for the linearization ([`super::linearize`]) the value references of the states and
//! derivatives and whether the FMU provides directional derivatives.

use super::super::fmu::{model_description, FmuInfo};
use anyhow::{anyhow, Result};
use std::collections::HashMap;

/// The Model Exchange interface of one FMU.
#[derive(Debug, Clone)]
pub(super) struct MeDesc {
    pub n_indicators: usize,
    /// Output name -> the inputs it depends on; `None`: no `dependencies` attribute (it may
    /// depend on every input).
    pub output_deps: HashMap<String, Option<Vec<String>>>,
    /// The inputs some derivative depends on; `None`: a derivative without a `dependencies`
    /// attribute (it may depend on every input).
    pub derivative_deps: Option<Vec<String>>,
    /// The continuous states (name, value reference) in the order of `<Derivatives>` (the order
    /// of fmi2GetContinuousStates; their number is the FMU's number of states), and the value
    /// reference of each one's derivative.
    pub states: Vec<(String, u32)>,
    pub derivatives: Vec<u32>,
    /// `providesDirectionalDerivative` of the `<ModelExchange>` element.
    pub directional: bool,
}

impl MeDesc {
    /// Whether output `out` may depend on input `inp`.
    pub fn depends(&self, out: &str, inp: &str) -> bool {
        match self.output_deps.get(out) {
            Some(Some(deps)) => deps.iter().any(|d| d == inp),
            _ => true,
        }
    }

    /// Whether some derivative may depend on input `inp`.
    pub fn derivatives_depend(&self, inp: &str) -> bool {
        self.derivative_deps
            .as_ref()
            .is_none_or(|d| d.iter().any(|x| x == inp))
    }
}

/// The Model Exchange description of the FMU of `info`, or `None` when its modelDescription
/// has no `<ModelExchange>` element.
pub(super) fn describe(info: &FmuInfo) -> Result<Option<MeDesc>> {
    let path = &info.path;
    let xml = model_description(path)?;
    let doc = roxmltree::Document::parse(&xml)
        .map_err(|e| anyhow!("FMU {}: modelDescription.xml: {e}", path.display()))?;
    let root = doc.root_element();
    let Some(me) = root.children().find(|n| n.has_tag_name("ModelExchange")) else {
        return Ok(None);
    };
    let directional = me.attribute("providesDirectionalDerivative") == Some("true");
    let n_indicators = root
        .attribute("numberOfEventIndicators")
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    // Variables by their 1-based index in <ModelVariables>: name, causality, value reference and
    // (for a derivative) the index of its state.
    let names: Vec<Var> = root
        .children()
        .find(|n| n.has_tag_name("ModelVariables"))
        .map(|mv| {
            mv.children()
                .filter(|n| n.has_tag_name("ScalarVariable"))
                .map(|sv| Var {
                    name: sv.attribute("name").unwrap_or_default().to_string(),
                    causality: sv.attribute("causality").unwrap_or("local").to_string(),
                    vr: sv.attribute("valueReference").and_then(|v| v.parse().ok()),
                    state: sv
                        .children()
                        .find(|n| n.has_tag_name("Real"))
                        .and_then(|r| r.attribute("derivative"))
                        .map(str::to_string),
                })
                .collect()
        })
        .unwrap_or_default();
    let by_index = |s: &str| -> Option<&Var> {
        s.parse::<usize>()
            .ok()
            .and_then(|i| i.checked_sub(1))
            .and_then(|i| names.get(i))
    };
    let structure = root.children().find(|n| n.has_tag_name("ModelStructure"));
    let unknowns = |tag: &str| -> Vec<roxmltree::Node> {
        structure
            .and_then(|s| s.children().find(|n| n.has_tag_name(tag)))
            .map(|o| o.children().filter(|n| n.has_tag_name("Unknown")).collect())
            .unwrap_or_default()
    };
    let inputs_of = |u: &roxmltree::Node| -> Option<Vec<String>> {
        u.attribute("dependencies").map(|d| {
            d.split_whitespace()
                .filter_map(by_index)
                .filter(|v| v.causality == "input")
                .map(|v| v.name.clone())
                .collect()
        })
    };
    let mut output_deps = HashMap::new();
    for u in unknowns("Outputs") {
        let Some(v) = u.attribute("index").and_then(by_index) else {
            continue;
        };
        output_deps.insert(v.name.clone(), inputs_of(&u));
    }
    let derivatives = unknowns("Derivatives");
    let mut derivative_deps = Some(Vec::new());
    let (mut states, mut derivative_vrs) = (Vec::new(), Vec::new());
    let bad = |what: &str| anyhow!("FMU {}: modelDescription.xml: {what}", path.display());
    for u in &derivatives {
        let der = u
            .attribute("index")
            .and_then(by_index)
            .ok_or_else(|| bad("a <Derivatives> entry has no valid index"))?;
        let state = der.state.as_deref().and_then(by_index).ok_or_else(|| {
            bad(&format!(
                "the derivative {} names no valid state (its derivative attribute)",
                der.name
            ))
        })?;
        match (der.vr, state.vr) {
            (Some(d), Some(s)) => {
                derivative_vrs.push(d);
                states.push((state.name.clone(), s));
            }
            _ => {
                return Err(bad(&format!(
                    "{} or its state has no valueReference",
                    der.name
                )))
            }
        }
        match (inputs_of(u), derivative_deps.as_mut()) {
            (Some(d), Some(all)) => all.extend(d),
            _ => derivative_deps = None,
        }
    }
    Ok(Some(MeDesc {
        n_indicators,
        output_deps,
        derivative_deps,
        states,
        derivatives: derivative_vrs,
        directional,
    }))
}

/// A `<ScalarVariable>` as far as [`describe`] reads it.
struct Var {
    name: String,
    causality: String,
    vr: Option<u32>,
    /// The `derivative` attribute of its `<Real>`: the 1-based index of the state it is the
    /// derivative of.
    state: Option<String>,
}
