//! The co-simulation master: experiment files, FMU checks, and fixed-step Jacobi / Gauss-Seidel
//! coupling of FMI 2.0 and FMI 3.0 co-simulation FMUs (the FMU file, its FMI version and the
//! binary folder of this host, [`fmu`]; the FMUs of a file opened for either mode, [`open`]; FMI
//! 2.0 unpacked by the `fmi` crate and called through the `fmi-sys` bindings, [`fmi2`]; FMI 3.0
//! through the same bindings, [`fmi3`]; one interface over both, [`slave`]), and the monolithic
//! mode over the FMI 2.0 Model Exchange FMUs, [`monolithic`].

pub mod experiment;
pub mod fmi2;
pub mod fmi3;
pub mod fmu;
pub mod monolithic;
pub mod open;
pub mod sim;
pub mod slave;

pub use experiment::{Algorithm, Experiment, FmuSpec, Loaded, Value};
pub use fmu::FmiVersion;
pub use sim::{Prepared, Profile, Rows, RunResult};

/// Where the FMUs are when neither `--fmu-dir` nor `HILL_FMU_DIR` says otherwise: the
/// `target/fmu` folder of the checkout this crate was built in (`cargo xtask package` writes it).
pub const BUILD_FMU_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/target/fmu");

/// The FMU folder from `HILL_FMU_DIR`, else [`BUILD_FMU_DIR`].
pub fn default_fmu_dir() -> std::path::PathBuf {
    std::env::var_os("HILL_FMU_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::PathBuf::from(BUILD_FMU_DIR))
}

/// Fails, naming the folder and how to give another one, when the FMU folder does not exist.
pub fn require_fmu_dir(dir: &std::path::Path) -> anyhow::Result<()> {
    if dir.is_dir() {
        return Ok(());
    }
    anyhow::bail!(
        "the FMU folder {} does not exist: package the FMUs with `cargo xtask package`, or give \
         their folder with --fmu-dir <DIR> or the HILL_FMU_DIR environment variable",
        dir.display()
    )
}

/// The FMI version set by [`set_default_fmi_version`] (0: not set, 2, 3).
static DEFAULT_FMI: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(0);

/// Make `v` the FMI version of the instances whose experiment-file entry names none, for the
/// files loaded from now on (`hill --fmi 3`).
pub fn set_default_fmi_version(v: FmiVersion) {
    let n = match v {
        FmiVersion::V2 => 2,
        FmiVersion::V3 => 3,
    };
    DEFAULT_FMI.store(n, std::sync::atomic::Ordering::Relaxed);
}

/// The FMI version of the instances whose entry names none: the one set by
/// [`set_default_fmi_version`], else `HILL_FMI_VERSION` (`2.0` or `3.0`), else FMI 2.0.
pub fn default_fmi_version() -> anyhow::Result<FmiVersion> {
    match DEFAULT_FMI.load(std::sync::atomic::Ordering::Relaxed) {
        2 => return Ok(FmiVersion::V2),
        3 => return Ok(FmiVersion::V3),
        _ => {}
    }
    match std::env::var("HILL_FMI_VERSION") {
        Ok(s) if !s.is_empty() => FmiVersion::parse(&s).ok_or_else(|| {
            anyhow::anyhow!(
                "HILL_FMI_VERSION = \"{s}\" is not an FMI version this master imports; give \"2.0\" or \"3.0\""
            )
        }),
        _ => Ok(FmiVersion::V2),
    }
}

/// Whether the reason of a run that ended early says an FMU ended the simulation after
/// completing its step (FMI 2.0: fmi2Discard with fmi2Terminated; FMI 3.0: terminateSimulation),
/// rather than that it could not complete a step.
pub fn ended_by_termination(reason: &str) -> bool {
    reason.contains("fmi2Terminated = true") || reason.contains("terminateSimulation = true")
}
