//! Opening an FMU: checks of the archive before anything runs (zip structure, no path outside the
//! archive's root, modelDescription.xml, co-simulation, binary present), and the variable table
//! with units read from the modelDescription (the `fmi` crate's schema does not carry units), of
//! an FMI 2.0 (`<ScalarVariable>` with a type child) or FMI 3.0 (`<Float64>`, `<Int32>`,
//! `<Boolean>`, ... elements) modelDescription.

use super::slave::FmiVersion;
use anyhow::{anyhow, bail, Context, Result};
use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};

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

/// What the master knows about one FMU file.
#[derive(Debug, Clone)]
pub struct FmuInfo {
    pub path: PathBuf,
    /// The `fmiVersion` of the modelDescription.
    pub version: FmiVersion,
    /// FMI 2.0: the guid; FMI 3.0: the instantiationToken.
    pub guid: String,
    pub model_identifier: String,
    pub vars: HashMap<String, VarInfo>,
}

/// The text of the modelDescription.xml of the FMU file at `path` (an error naming the file
/// when it cannot be opened, is not a zip archive or has no modelDescription.xml).
pub fn model_description(path: &Path) -> Result<String> {
    let file = std::fs::File::open(path)
        .with_context(|| format!("FMU {} cannot be opened", path.display()))?;
    let mut zip = zip::ZipArchive::new(file)
        .map_err(|e| anyhow!("FMU {} is not a valid zip archive: {e}", path.display()))?;
    read_model_description(&mut zip, path)
}

/// The modelDescription.xml of the opened archive of the FMU at `path`.
fn read_model_description(zip: &mut zip::ZipArchive<std::fs::File>, path: &Path) -> Result<String> {
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .map_err(|_| {
            anyhow!(
                "FMU {} has no modelDescription.xml at its root",
                path.display()
            )
        })?
        .read_to_string(&mut xml)
        .with_context(|| format!("FMU {}: reading modelDescription.xml", path.display()))?;
    Ok(xml)
}

impl FmuInfo {
    /// Open and check an FMU file. Fails with a message naming the file for: a missing file, a
    /// file that is not a zip, an entry whose path leaves the archive's root, a missing or
    /// malformed modelDescription.xml, an fmiVersion other than 2.0 and 3.0, no co-simulation
    /// interface, a missing binary for this platform (FMI 2.0: linux64; FMI 3.0: the platform
    /// tuple, e.g. x86_64-linux).
    pub fn open(path: &Path) -> Result<Self> {
        let file = std::fs::File::open(path)
            .with_context(|| format!("FMU {} cannot be opened", path.display()))?;
        let mut zip = zip::ZipArchive::new(file)
            .map_err(|e| anyhow!("FMU {} is not a valid zip archive: {e}", path.display()))?;
        let mut names = Vec::new();
        for i in 0..zip.len() {
            let entry = zip
                .by_index(i)
                .map_err(|e| anyhow!("FMU {}: entry {i} is corrupt: {e}", path.display()))?;
            let name = entry.name().to_string();
            if entry.enclosed_name().is_none()
                || name.starts_with('/')
                || name.split(['/', '\\']).any(|c| c == "..")
            {
                bail!("FMU {} contains the entry \"{name}\" whose path leaves the archive's root; refusing to unpack it", path.display());
            }
            names.push(name);
        }
        let xml = read_model_description(&mut zip, path)?;
        let doc = roxmltree::Document::parse(&xml).map_err(|e| {
            anyhow!(
                "FMU {}: modelDescription.xml is malformed: {e}",
                path.display()
            )
        })?;
        let root = doc.root_element();
        let version = match root.attribute("fmiVersion") {
            Some("2.0") => FmiVersion::V2,
            Some("3.0") => FmiVersion::V3,
            other => bail!(
                "FMU {} is not an FMI 2.0 or 3.0 FMU (fmiVersion = {})",
                path.display(),
                other.unwrap_or("missing")
            ),
        };
        let token_attr = match version {
            FmiVersion::V2 => "guid",
            FmiVersion::V3 => "instantiationToken",
        };
        let guid = root
            .attribute(token_attr)
            .ok_or_else(|| {
                anyhow!(
                    "FMU {}: modelDescription has no {token_attr}",
                    path.display()
                )
            })?
            .to_string();
        let cs = root
            .children()
            .find(|n| n.has_tag_name("CoSimulation"))
            .ok_or_else(|| anyhow!("FMU {} has no CoSimulation interface", path.display()))?;
        let model_identifier = cs
            .attribute("modelIdentifier")
            .unwrap_or_default()
            .to_string();
        let (so, bin_dir) = match version {
            FmiVersion::V2 => (
                format!("binaries/linux64/{model_identifier}.so"),
                "binaries/linux64/".to_string(),
            ),
            FmiVersion::V3 => (
                super::fmi3::platform_binary(&model_identifier),
                format!("{}/", super::fmi3::binary_dir()),
            ),
        };
        if !names.contains(&so) {
            let present: Vec<&str> = names
                .iter()
                .map(String::as_str)
                .filter(|n| n.starts_with(&bin_dir))
                .collect();
            if present.is_empty() {
                bail!(
                    "FMU {} has no binary {so} for this platform",
                    path.display()
                );
            }
            bail!(
                "FMU {} has no binary {so} for this platform: its modelIdentifier \"{model_identifier}\" does not match the binary in the archive ({})",
                path.display(),
                present.join(", ")
            );
        }
        let vars = match root.children().find(|n| n.has_tag_name("ModelVariables")) {
            Some(mv) => match version {
                FmiVersion::V2 => vars2(mv, path)?,
                FmiVersion::V3 => vars3(mv, &type_units(root), path)?,
            },
            None => HashMap::new(),
        };
        Ok(Self {
            path: path.to_path_buf(),
            version,
            guid,
            model_identifier,
            vars,
        })
    }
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
fn vars2(mv: roxmltree::Node, path: &Path) -> Result<HashMap<String, VarInfo>> {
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
fn type_units(root: roxmltree::Node) -> HashMap<String, String> {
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
fn vars3(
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
