//! The paper's experiments (docs/experiments.md).

pub mod claims;
pub mod e1;
pub mod e2;
pub mod e3;
pub mod e4;
pub mod e5;
pub mod figures;
pub mod muscle_curves;
pub mod registry;
pub mod report;
pub mod report_text;

use crate::master::monolithic::{Monolithic, Options};
use crate::master::{Loaded, Prepared, RunResult, Value};
use crate::output::write_atomic;
use anyhow::Result;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Run every point of an experiment file and write one CSV per run (`<name>[_<k>].csv`); a run
/// that an FMU ended early gets `_ENDED_EARLY` in its name and a first comment line saying why.
pub fn run_file(file: &Path, fmu_dir: &Path, out: &Path) -> Result<Vec<PathBuf>> {
    let loaded = Loaded::from_file(file)?;
    let name = loaded.exp.name.clone();
    let prep = Prepared::new(loaded, fmu_dir)?;
    write_runs(&name, &prep.points(), out, |set| prep.run(set))
}

/// [`run_file`] in the monolithic mode ([`crate::master::monolithic`]): the same CSV files, with
/// the Model Exchange FMUs integrated as one ODE and the instances of `opts.sampled` stepped as
/// co-simulation at the output points.
pub fn run_file_monolithic(
    file: &Path,
    fmu_dir: &Path,
    out: &Path,
    opts: Options,
) -> Result<Vec<PathBuf>> {
    let loaded = Loaded::from_file(file)?;
    let name = loaded.exp.name.clone();
    let points = loaded.exp.points();
    let mono = Monolithic::new(loaded, fmu_dir, opts)?;
    write_runs(&name, &points, out, |set| mono.run(set))
}

fn write_runs(
    name: &str,
    points: &[(String, BTreeMap<String, Value>)],
    out: &Path,
    run: impl Fn(&BTreeMap<String, Value>) -> Result<RunResult>,
) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    for (k, (_case, set)) in points.iter().enumerate() {
        let r = run(set)?;
        let stem = if points.len() == 1 {
            name.to_string()
        } else {
            format!("{name}_{k}")
        };
        let (stem, text) = match &r.ended_early {
            Some((t, why)) => (
                format!("{stem}_ENDED_EARLY"),
                format!("# ended early at t = {t}: {why}\n{}", r.to_csv()),
            ),
            None => (stem, r.to_csv()),
        };
        written.push(write_atomic(out, &format!("{stem}.csv"), text.as_bytes())?);
    }
    Ok(written)
}
