//! [`open_fmus`]: the one routine that opens the FMUs of an experiment file, for the
//! co-simulation ([`super::sim::Prepared::new`]) and the monolithic mode
//! ([`super::monolithic::Monolithic::new`]). The binaries are loaded afterwards by the mode
//! (the co-simulation imports of [`super::slave::Import`], the Model Exchange import of the
//! monolithic mode), each from [`FmuInfo::binary`].

use super::experiment::Loaded;
use super::fmu::FmuInfo;
use anyhow::{bail, Result};
use std::path::Path;

/// The instances of an experiment file with their FMUs, in stepping-declaration order.
pub struct Opened {
    /// Instance names: the file's `order`, then the other instances by name.
    pub names: Vec<String>,
    /// The FMU of each instance of `names`.
    pub infos: Vec<FmuInfo>,
}

/// Open and check the FMU of every instance of `loaded` ([`FmuInfo::open`]): FMUs named by model
/// identifier come from `fmu_dir` (an error naming the folder when it does not exist), and each
/// FMU must be of the FMI version its instance is run with ([`Loaded::fmi_version`]). Every
/// error carries the file and line of the instance's entry.
pub fn open_fmus(loaded: &Loaded, fmu_dir: &Path) -> Result<Opened> {
    let exp = &loaded.exp;
    let mut names: Vec<String> = exp.order.clone();
    for k in exp.fmus.keys() {
        if !names.contains(k) {
            names.push(k.clone());
        }
    }
    if let Some((n, spec)) = exp.fmus.iter().find(|(_, s)| !s.fmu().ends_with(".fmu")) {
        super::require_fmu_dir(fmu_dir)
            .map_err(|e| loaded.err(spec.fmu(), format!("instance \"{n}\": {e:#}")))?;
    }
    let mut infos = Vec::new();
    for n in &names {
        let path = loaded.fmu_file(n, fmu_dir);
        let spec = exp.fmus[n].fmu();
        let info = FmuInfo::open(&path)
            .map_err(|e| loaded.err(spec, format!("instance \"{n}\": {e:#}")))?;
        let want = loaded.fmi_version(n);
        if info.version != want {
            bail!(loaded.err(
                spec,
                format!(
                    "instance \"{n}\": FMU {} is an FMI {} FMU, but the instance is run with \
                     FMI {want}: give its entry \"fmi_version\": \"{}\" (or another file)",
                    path.display(),
                    info.version,
                    info.version
                )
            ));
        }
        infos.push(info);
    }
    Ok(Opened { names, infos })
}
