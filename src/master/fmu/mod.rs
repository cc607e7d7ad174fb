//! An FMU file as the master knows it before loading anything: its FMI version ([`FmiVersion`]),
//! the checks of the archive (zip structure, no path outside the archive's root,
//! modelDescription.xml, co-simulation, the binary of this host present, [`platform`]) and the
//! variable table with units ([`vars`]). Everything that loads an FMU's binary (the
//! co-simulation imports [`super::fmi2`] and [`super::fmi3`], the monolithic mode's Model
//! Exchange import) starts from an [`FmuInfo`] and loads [`FmuInfo::binary`]; the FMUs of an
//! experiment file are opened by [`super::open::open_fmus`], for both modes.

pub mod platform;
mod vars;

pub use vars::{VarInfo, VarType};

use anyhow::{anyhow, bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The FMI version an FMU is (its modelDescription's `fmiVersion`) and an instance is imported
/// with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum FmiVersion {
    #[default]
    #[serde(rename = "2.0")]
    V2,
    #[serde(rename = "3.0")]
    V3,
}

impl FmiVersion {
    /// `"2.0"` or `"3.0"` (also `"2"`, `"3"`); `None` for anything else.
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim() {
            "2.0" | "2" => Some(Self::V2),
            "3.0" | "3" => Some(Self::V3),
            _ => None,
        }
    }

    /// The prefix of the C functions: `fmi2` or `fmi3`.
    pub fn prefix(self) -> &'static str {
        match self {
            Self::V2 => "fmi2",
            Self::V3 => "fmi3",
        }
    }
}

/// `2.0` or `3.0`, as the `fmiVersion` attribute writes it.
impl std::fmt::Display for FmiVersion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::V2 => "2.0",
            Self::V3 => "3.0",
        })
    }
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
    /// The path inside the archive of the binary of this host ([`platform::HOST`]), e.g.
    /// `binaries/linux64/muscle.so`; [`FmuInfo::open`] checked that the archive holds it.
    pub binary: String,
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
    /// interface, no binary for this host ([`platform`]: FMI 2.0 `linux64`, `win64`,
    /// `darwin64`; FMI 3.0 the platform tuple, e.g. `x86_64-linux`), naming the folder.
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
        let so = binary_in(&names, version, &model_identifier, path)?;
        let vars = match root.children().find(|n| n.has_tag_name("ModelVariables")) {
            Some(mv) => match version {
                FmiVersion::V2 => vars::vars2(mv, path)?,
                FmiVersion::V3 => vars::vars3(mv, &vars::type_units(root), path)?,
            },
            None => HashMap::new(),
        };
        Ok(Self {
            path: path.to_path_buf(),
            version,
            guid,
            model_identifier,
            binary: so,
            vars,
        })
    }
}

/// The binary of this host in the archive whose entries are `names`: its path, or an error
/// naming the FMU and the folder (none for this host; no such folder in the archive; a binary of
/// another name there, which says that the modelIdentifier does not match it).
fn binary_in(
    names: &[String],
    version: FmiVersion,
    model_identifier: &str,
    path: &Path,
) -> Result<String> {
    let found = platform::HOST
        .and_then(|h| Some((h, h.folder(version)?, h.binary(version, model_identifier)?)));
    let Some((host, dir, so)) = found else {
        bail!("FMU {}: {}", path.display(), platform::no_folder(version));
    };
    if names.contains(&so) {
        return Ok(so);
    }
    let folder = format!("binaries/{dir}/");
    let present: Vec<&str> = names
        .iter()
        .map(String::as_str)
        .filter(|n| n.starts_with(&folder) && n.len() > folder.len())
        .collect();
    if present.is_empty() {
        bail!(
            "FMU {} has no binary {so} for this platform ({}): its folder {folder} is missing \
             or empty",
            path.display(),
            host.name
        );
    }
    bail!(
        "FMU {} has no binary {so} for this platform: its modelIdentifier \"{model_identifier}\" does not match the binary in the archive ({})",
        path.display(),
        present.join(", ")
    )
}
