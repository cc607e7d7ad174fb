//! What the monolithic mode reads of an FMI 2.0 modelDescription beyond [`FmuInfo`]: whether
//! the FMU offers Model Exchange, its numbers of continuous states (the `<Derivatives>` entries)
//! and event indicators, and the ModelStructure dependencies of its outputs and derivatives on
//! its inputs (FMI 2.0, section 2.2.8), which order the connections inside a right-hand side.

use super::super::fmu::{model_description, FmuInfo};
use anyhow::{anyhow, Result};
use std::collections::HashMap;

/// The Model Exchange interface of one FMU.
#[derive(Debug, Clone)]
pub(super) struct MeDesc {
    pub n_states: usize,
    pub n_indicators: usize,
    /// Output name -> the inputs it depends on; `None`: no `dependencies` attribute (it may
    /// depend on every input).
    pub output_deps: HashMap<String, Option<Vec<String>>>,
    /// The inputs some derivative depends on; `None`: a derivative without a `dependencies`
    /// attribute (it may depend on every input).
    pub derivative_deps: Option<Vec<String>>,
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
    if !root.children().any(|n| n.has_tag_name("ModelExchange")) {
        return Ok(None);
    }
    let n_indicators = root
        .attribute("numberOfEventIndicators")
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    // Variables by their 1-based index in <ModelVariables>.
    let names: Vec<(String, String)> = root
        .children()
        .find(|n| n.has_tag_name("ModelVariables"))
        .map(|mv| {
            mv.children()
                .filter(|n| n.has_tag_name("ScalarVariable"))
                .map(|sv| {
                    (
                        sv.attribute("name").unwrap_or_default().to_string(),
                        sv.attribute("causality").unwrap_or("local").to_string(),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    let by_index = |s: &str| -> Option<&(String, String)> {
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
                .filter(|(_, c)| c == "input")
                .map(|(n, _)| n.clone())
                .collect()
        })
    };
    let mut output_deps = HashMap::new();
    for u in unknowns("Outputs") {
        let Some((name, _)) = u.attribute("index").and_then(by_index) else {
            continue;
        };
        output_deps.insert(name.clone(), inputs_of(&u));
    }
    let derivatives = unknowns("Derivatives");
    let mut derivative_deps = Some(Vec::new());
    for u in &derivatives {
        match (inputs_of(u), derivative_deps.as_mut()) {
            (Some(d), Some(all)) => all.extend(d),
            _ => derivative_deps = None,
        }
    }
    Ok(Some(MeDesc {
        n_states: derivatives.len(),
        n_indicators,
        output_deps,
        derivative_deps,
    }))
}
