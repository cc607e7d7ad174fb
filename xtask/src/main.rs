//! `cargo xtask package [--check-stale] [--platform linux64,win64,aarch64-linux,darwin64]`: write
//! `modelDescription/<id>.xml` from the variable tables (with `--check-stale`: fail if a committed
//! file differs instead), build every FMU's binaries for the platforms (default: all four, see
//! [`platforms`]; aarch64-linux goes into the FMI 3.0 FMUs only) and write `target/fmu/<id>.fmu`. Every binary is built before any FMU is
//! written, and each FMU is written to a temporary file and renamed, so a failure leaves no
//! partial FMU. It also writes the FMI 3.0 FMU `target/fmu/fmi3/<id>.fmu` of every model (the
//! same binaries, FMI 3.0 platform folders, `modelDescription/fmi3/<id>.xml`). The archives are reproducible: fixed entry order and timestamps, and the
//! `generationDateAndTime` of the packaged modelDescription is the time of the commit.
//!
//! `cargo xtask wheel`: the Python wheel `target/wheels/hill_fmus-<version>-py3-none-any.whl` of
//! the packaged FMUs (see [`wheel`]).
//!
//! `cargo xtask model-descriptions [--check]`: only (re)write or check the XML files.
//!
//! `cargo xtask default-run <id>`: print the default experiment of an FMU, run in-process (the
//! figure of its documentation), as CSV: `time` and the `DOC_OUTPUTS`, shortest round-trip
//! numbers (`tests/python/test_default_runs.py` compares fmpy's `simulate_fmu(path)` with it).

mod archive;
mod docs;
mod fat;
mod platforms;
mod wheel;

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"))
}

/// Compare (or write) the committed modelDescription files with the generated ones: FMI 2.0 in
/// `modelDescription/<id>.xml`, FMI 3.0 in `modelDescription/fmi3/<id>.xml`.
fn model_descriptions(update: bool) -> Result<()> {
    let dir = root().join("modelDescription");
    std::fs::create_dir_all(dir.join("fmi3"))?;
    let mut stale = Vec::new();
    for m in hill_fmus::MODELS {
        let (id, problems) = (m.id, (m.problems)());
        if !problems.is_empty() {
            bail!(
                "variable table of {id} has problems:\n  {}",
                problems.join("\n  ")
            );
        }
        for (path, xml) in [
            (dir.join(format!("{id}.xml")), (m.model_description)()),
            (
                dir.join("fmi3").join(format!("{id}.xml")),
                (m.model_description3)(),
            ),
        ] {
            let current = std::fs::read_to_string(&path).unwrap_or_default();
            if current != xml {
                if update {
                    std::fs::write(&path, &xml)
                        .with_context(|| format!("writing {}", path.display()))?;
                    eprintln!("wrote {}", path.display());
                } else {
                    stale.push(path.display().to_string());
                }
            }
        }
    }
    if !stale.is_empty() {
        bail!(
            "stale modelDescription files (run `cargo xtask model-descriptions`): {}",
            stale.join(", ")
        );
    }
    Ok(())
}

fn package(update: bool, platforms: &[platforms::Platform]) -> Result<()> {
    if !platforms.iter().any(|p| p.fmi2) {
        bail!("--platform names no FMI 2.0 platform (aarch64-linux is FMI 3.0 only): add linux64");
    }
    model_descriptions(update)?;
    let root = root();
    let target = target_dir();
    platforms::check_tools(&root, platforms)?;
    let fmus: Vec<(&str, String)> = hill_fmus::MODELS
        .iter()
        .map(|m| (m.id, (m.model_description)()))
        .collect();
    let ids: Vec<&str> = fmus.iter().map(|(id, _)| *id).collect();
    // Every binary of every platform first: a failed build writes no FMU.
    let mut binaries = Vec::new();
    for p in platforms {
        let paths = platforms::build(&root, &target, *p, &ids)?;
        let mut read = Vec::new();
        for path in paths {
            read.push(std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?);
        }
        binaries.push((*p, read));
    }
    let stamp = archive::generation_time(&root);
    let out_dir = target.join("fmu");
    std::fs::create_dir_all(out_dir.join("fmi3"))?;
    let license = docs::license_txt(&root)?;
    for (k, (id, xml)) in fmus.iter().enumerate() {
        let m = &hill_fmus::MODELS[k];
        let index = docs::index_html(&root, id, xml, &default_run_svg(m)?)?;
        let files: Vec<(String, &[u8])> = binaries
            .iter()
            .filter(|(p, _)| p.fmi2)
            .map(|(p, bins)| {
                (
                    format!("binaries/{}/{id}.{}", p.name, p.ext),
                    bins[k].as_slice(),
                )
            })
            .collect();
        let dest = out_dir.join(format!("{id}.fmu"));
        let documentation = [
            ("index.html", index.clone()),
            ("LICENSE.txt", license.clone()),
        ];
        archive::write_fmu(&dest, id, xml, stamp.as_deref(), &files, &documentation)?;
        println!("{}", dest.display());

        // The FMI 3.0 FMU: the same binaries (they export both versions' functions), in the
        // FMI 3.0 platform folders, with the FMI 3.0 modelDescription.
        let mut thin = Vec::new();
        for p in platforms {
            for (tuple, path) in platforms::thin(&target, *p, id) {
                let bytes =
                    std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
                thin.push((format!("binaries/{tuple}/{id}.{}", p.ext), bytes));
            }
        }
        let files: Vec<(String, &[u8])> = thin
            .iter()
            .map(|(n, b)| (n.clone(), b.as_slice()))
            .collect();
        let index3 = index.replace("FMI 2.0 FMU", "FMI 3.0 FMU");
        let documentation = [("index.html", index3), ("LICENSE.txt", license.clone())];
        let dest = out_dir.join("fmi3").join(format!("{id}.fmu"));
        let xml3 = (m.model_description3)();
        archive::write_fmu(&dest, id, &xml3, stamp.as_deref(), &files, &documentation)?;
        println!("{}", dest.display());
    }
    Ok(())
}

/// The figure of the FMU's documentation: its default experiment (`FmuModel::DOC_OUTPUTS`).
fn default_run_svg(m: &fmi_export::ModelInfo) -> Result<String> {
    let run =
        (m.default_run)().map_err(|e| anyhow::anyhow!("{}: default experiment: {e}", m.id))?;
    Ok(docs::svg(
        &format!("{}: default experiment", m.id),
        &run.time,
        &run.outputs,
    ))
}

/// The default experiment of `id` as CSV (see the module documentation).
fn default_run_csv(id: &str) -> Result<String> {
    let m = hill_fmus::MODELS
        .iter()
        .find(|m| m.id == id)
        .ok_or_else(|| anyhow::anyhow!("no FMU {id}"))?;
    let run = (m.default_run)().map_err(|e| anyhow::anyhow!("{id}: default experiment: {e}"))?;
    let mut csv = String::from("time");
    for (name, _) in &run.outputs {
        csv += &format!(",{name}");
    }
    csv.push('\n');
    for (k, t) in run.time.iter().enumerate() {
        csv += &format!("{t:?}");
        for (_, y) in &run.outputs {
            csv += &format!(",{:?}", y[k]);
        }
        csv.push('\n');
    }
    Ok(csv)
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let flag = |f: &str| args.iter().any(|a| a == f);
    let value = |f: &str| {
        args.iter()
            .position(|a| a == f)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    match args.first().map(String::as_str) {
        // `--check-stale` fails on stale committed files instead of rewriting them (CI, tests).
        Some("package") => {
            let platforms = match value("--platform") {
                Some(list) => platforms::parse(&list)?,
                None if flag("--platform") => bail!("--platform needs a list, e.g. linux64,win64"),
                None => platforms::ALL.to_vec(),
            };
            package(!flag("--check-stale"), &platforms)
        }
        Some("model-descriptions") => model_descriptions(!flag("--check")),
        Some("wheel") => {
            let ids: Vec<&str> = hill_fmus::MODELS.iter().map(|m| m.id).collect();
            let whl = wheel::build(&root(), &target_dir(), &ids)?;
            println!("{}", whl.display());
            Ok(())
        }
        Some("default-run") => {
            let id = args.get(1).context("usage: cargo xtask default-run <id>")?;
            print!("{}", default_run_csv(id)?);
            Ok(())
        }
        _ => bail!(
            "usage: cargo xtask package [--check-stale] [--platform linux64,win64,aarch64-linux,darwin64] | \
             cargo xtask wheel | cargo xtask model-descriptions [--check] | \
             cargo xtask default-run <id>"
        ),
    }
}
