//! `cargo xtask wheel`: the Python wheel `target/wheels/hill_fmus-<version>-py3-none-any.whl` of
//! the packaged FMUs (run `cargo xtask package` first).
//!
//! It stages the package in `target/wheel-build/`: `pyproject.toml`, `README.md` and the module
//! `hill_fmus/` (`__init__.py`, `py.typed`) from `xtask/wheel/` with `@VERSION@` replaced by the
//! workspace version of Cargo.toml, the two license files, the ten FMUs as
//! `hill_fmus/fmus/fmi2/<id>.fmu` (copies of `target/fmu/<id>.fmu`) and
//! `hill_fmus/fmus/fmi3/<id>.fmu` (of `target/fmu/fmi3/<id>.fmu`), and the experiment files as
//! `hill_fmus/experiments/*.json`. Then the venv's pinned hatchling (requirements.txt) builds
//! the wheel from it, offline and without build isolation, with `SOURCE_DATE_EPOCH` set to the
//! commit time, so the wheel of a commit is the same bytes each time. The FMUs hold native
//! binaries, but Python loads none of them: the wheel is pure (`py3-none-any`).

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The version of the wheel: the workspace version (xtask's own is `version.workspace`).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

fn copy(from: &Path, to: &Path) -> Result<()> {
    if let Some(dir) = to.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::copy(from, to)
        .with_context(|| format!("copying {} to {}", from.display(), to.display()))?;
    Ok(())
}

/// Copy a template of `xtask/wheel/` with the version filled in.
fn template(root: &Path, stage: &Path, rel: &str) -> Result<()> {
    let from = root.join("xtask/wheel").join(rel);
    let text =
        std::fs::read_to_string(&from).with_context(|| format!("reading {}", from.display()))?;
    let to = stage.join(rel);
    if let Some(dir) = to.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(&to, text.replace("@VERSION@", VERSION))
        .with_context(|| format!("writing {}", to.display()))
}

/// Build the wheel; returns its path.
pub fn build(root: &Path, target: &Path, ids: &[&str]) -> Result<PathBuf> {
    let fmu_dir = target.join("fmu");
    let mut missing = Vec::new();
    for id in ids {
        for f in [
            fmu_dir.join(format!("{id}.fmu")),
            fmu_dir.join("fmi3").join(format!("{id}.fmu")),
        ] {
            if !f.is_file() {
                missing.push(f.display().to_string());
            }
        }
    }
    if !missing.is_empty() {
        bail!(
            "the wheel needs the packaged FMUs; missing {}: run `cargo xtask package` first",
            missing.join(", ")
        );
    }
    let python = root.join(".venv/bin/python");
    let hatchling = Command::new(&python)
        .args(["-c", "import hatchling"])
        .output();
    if !hatchling.map(|o| o.status.success()).unwrap_or(false) {
        bail!(
            "the wheel is built by hatchling in the venv: {} cannot import it (scripts/setup.sh \
             installs requirements.txt)",
            python.display()
        );
    }

    let stage = target.join("wheel-build");
    if stage.exists() {
        std::fs::remove_dir_all(&stage).with_context(|| format!("removing {}", stage.display()))?;
    }
    for rel in [
        "pyproject.toml",
        "README.md",
        "hill_fmus/__init__.py",
        "hill_fmus/py.typed",
    ] {
        template(root, &stage, rel)?;
    }
    for lic in ["LICENSE-MIT", "LICENSE-APACHE"] {
        copy(&root.join(lic), &stage.join(lic))?;
    }
    let pkg = stage.join("hill_fmus");
    for id in ids {
        let name = format!("{id}.fmu");
        copy(&fmu_dir.join(&name), &pkg.join("fmus/fmi2").join(&name))?;
        copy(
            &fmu_dir.join("fmi3").join(&name),
            &pkg.join("fmus/fmi3").join(&name),
        )?;
    }
    let experiments = root.join("experiments");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&experiments)
        .with_context(|| format!("reading {}", experiments.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    if files.is_empty() {
        bail!("no experiment files in {}", experiments.display());
    }
    for f in &files {
        if let Some(name) = f.file_name() {
            copy(f, &pkg.join("experiments").join(name))?;
        }
    }

    let out_dir = target.join("wheels");
    std::fs::create_dir_all(&out_dir)?;
    let wheel = out_dir.join(format!("hill_fmus-{VERSION}-py3-none-any.whl"));
    if wheel.exists() {
        std::fs::remove_file(&wheel).with_context(|| format!("removing {}", wheel.display()))?;
    }
    let mut cmd = Command::new(&python);
    cmd.current_dir(&stage)
        .args([
            "-m",
            "hatchling",
            "build",
            "--target",
            "wheel",
            "--directory",
        ])
        .arg(&out_dir)
        .env("PIP_NO_INDEX", "1");
    if let Some(secs) = crate::archive::commit_time(root) {
        cmd.env("SOURCE_DATE_EPOCH", secs.to_string());
    }
    let out = cmd.output().context("running hatchling")?;
    if !out.status.success() {
        bail!(
            "hatchling failed:\n{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    if !wheel.is_file() {
        bail!(
            "hatchling wrote no {}:\n{}",
            wheel.display(),
            String::from_utf8_lossy(&out.stdout)
        );
    }
    Ok(wheel)
}
