//! The platforms every FMU ships binaries for, and how each is built from this Linux machine.
//!
//! - `linux64`: `cargo zigbuild` for `x86_64-unknown-linux-gnu.2.17`, so no symbol needs a glibc
//!   newer than 2.17 (RHEL/CentOS 7 and every later Linux).
//! - `win64`: `cargo build --target x86_64-pc-windows-gnu`, linked by Debian's mingw-w64
//!   (`.cargo/config.toml`); Rust's own self-contained mingw start files and libgcc are linked
//!   statically, so the DLL imports only Windows system DLLs.
//! - `aarch64-linux` (FMI 3.0 only: FMI 2.0 defines no aarch64 Linux platform): `cargo zigbuild`
//!   for `aarch64-unknown-linux-gnu.2.17`, the same glibc 2.17 floor as linux64.
//! - `darwin64`: `cargo zigbuild` for `x86_64-apple-darwin` and `aarch64-apple-darwin`, merged per
//!   FMU into one universal2 dylib by [`crate::fat`] (not zigbuild's own `universal2-apple-darwin`
//!   target: cargo-zigbuild 0.25 pairs the two architectures' artifacts in the order cargo
//!   finishes them, so with several FMUs a dylib could get another FMU's arm64 code).
//!
//! Every binary is built with the `dist` profile (release code, no debug info, stripped) and with
//! the build paths remapped (`--remap-path-prefix`), so the files carry no path of this machine.
//! A missing tool or target is an error that names it; nothing is skipped silently.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

/// One platform of the FMUs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Platform {
    /// The name given to `--platform`: for the FMI 2.0 platforms the folder under `binaries/`
    /// (FMI 2.0, section 2.1.1 names), for the FMI 3.0-only one its FMI 3.0 tuple.
    pub name: &'static str,
    /// Whether the FMI 2.0 FMU carries it (in `binaries/<name>/`).
    pub fmi2: bool,
    /// The targets given to cargo (with zigbuild's glibc suffix for Linux); two for darwin64,
    /// whose binaries are merged into one universal file.
    cargo_targets: &'static [&'static str],
    /// The folder under `target/` that cargo writes each target's binaries to.
    target_dirs: &'static [&'static str],
    /// Built with `cargo zigbuild` (zig as the linker) rather than plain `cargo build`.
    zig: bool,
    /// The rustup targets the build needs.
    rust_targets: &'static [&'static str],
    prefix: &'static str,
    /// The file extension of the shared library.
    pub ext: &'static str,
    /// The FMI 3.0 platform tuples (the folders under `binaries/` of the FMI 3.0 FMUs), one per
    /// entry of `target_dirs`: FMI 3.0 has no universal folder, so darwin64 ships its two thin
    /// dylibs (the slices of the FMI 2.0 universal file) in two folders.
    pub fmi3: &'static [&'static str],
}

pub const ALL: [Platform; 4] = [
    Platform {
        name: "linux64",
        fmi2: true,
        cargo_targets: &["x86_64-unknown-linux-gnu.2.17"],
        target_dirs: &["x86_64-unknown-linux-gnu"],
        zig: true,
        rust_targets: &["x86_64-unknown-linux-gnu"],
        prefix: "lib",
        ext: "so",
        fmi3: &["x86_64-linux"],
    },
    Platform {
        name: "win64",
        fmi2: true,
        cargo_targets: &["x86_64-pc-windows-gnu"],
        target_dirs: &["x86_64-pc-windows-gnu"],
        zig: false,
        rust_targets: &["x86_64-pc-windows-gnu"],
        prefix: "",
        ext: "dll",
        fmi3: &["x86_64-windows"],
    },
    Platform {
        name: "aarch64-linux",
        fmi2: false,
        cargo_targets: &["aarch64-unknown-linux-gnu.2.17"],
        target_dirs: &["aarch64-unknown-linux-gnu"],
        zig: true,
        rust_targets: &["aarch64-unknown-linux-gnu"],
        prefix: "lib",
        ext: "so",
        fmi3: &["aarch64-linux"],
    },
    Platform {
        name: "darwin64",
        fmi2: true,
        cargo_targets: &["x86_64-apple-darwin", "aarch64-apple-darwin"],
        target_dirs: &["x86_64-apple-darwin", "aarch64-apple-darwin"],
        zig: true,
        rust_targets: &["x86_64-apple-darwin", "aarch64-apple-darwin"],
        prefix: "lib",
        ext: "dylib",
        fmi3: &["x86_64-darwin", "aarch64-darwin"],
    },
];

/// The platforms named in a comma-separated list (`--platform linux64,win64`).
pub fn parse(list: &str) -> Result<Vec<Platform>> {
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        match ALL.iter().find(|p| p.name == name) {
            Some(p) if !out.contains(p) => out.push(*p),
            Some(_) => {}
            None => bail!(
                "unknown platform \"{name}\" (known: {})",
                ALL.map(|p| p.name).join(", ")
            ),
        }
    }
    if out.is_empty() {
        bail!("--platform names no platform");
    }
    Ok(out)
}

fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

/// The PATH with the project's venv first: cargo-zigbuild finds zig as `python3 -m ziglang`
/// (the `ziglang` package of requirements-build.txt).
fn path_with_venv(root: &Path) -> std::ffi::OsString {
    let venv = root.join(".venv").join("bin");
    let mut paths = vec![venv];
    if let Some(p) = std::env::var_os("PATH") {
        paths.extend(std::env::split_paths(&p));
    }
    std::env::join_paths(paths).unwrap_or_default()
}

fn runs(cmd: &mut Command) -> bool {
    cmd.stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

/// Check that every tool and rustup target the platforms need is there, naming what is missing.
pub fn check_tools(root: &Path, platforms: &[Platform]) -> Result<()> {
    let mut missing = Vec::new();
    let sysroot = Command::new("rustc")
        .args(["--print", "sysroot"])
        .output()
        .context("running rustc --print sysroot")?;
    let sysroot = PathBuf::from(String::from_utf8_lossy(&sysroot.stdout).trim());
    for p in platforms {
        for t in p.rust_targets {
            if !sysroot
                .join("lib")
                .join("rustlib")
                .join(t)
                .join("lib")
                .is_dir()
            {
                missing.push(format!(
                    "the Rust standard library for {t} (`rustup target add {t}`)"
                ));
            }
        }
        if p.zig {
            if !runs(Command::new(cargo()).args(["zigbuild", "--help"])) {
                missing.push("cargo-zigbuild (`cargo install --locked cargo-zigbuild`)".into());
            }
            let zig = Command::new("python3")
                .args(["-m", "ziglang", "version"])
                .env("PATH", path_with_venv(root))
                .output();
            if !zig.map(|o| o.status.success()).unwrap_or(false) {
                missing.push("zig (`.venv/bin/pip install ziglang`, see scripts/setup.sh)".into());
            }
        }
        if p.name == "win64" && !runs(Command::new("x86_64-w64-mingw32-gcc").arg("--version")) {
            missing.push(
                "the mingw-w64 linker x86_64-w64-mingw32-gcc (Debian package gcc-mingw-w64-x86-64)"
                    .into(),
            );
        }
    }
    missing.dedup();
    if !missing.is_empty() {
        bail!(
            "cannot build the FMU binaries for {}: missing {}. Run scripts/setup.sh, or choose \
             platforms with --platform.",
            platforms
                .iter()
                .map(|p| p.name)
                .collect::<Vec<_>>()
                .join(", "),
            missing.join("; ")
        );
    }
    Ok(())
}

/// The rustc flags that keep this machine's paths out of the binaries.
fn remap_flags(root: &Path) -> String {
    let mut flags = vec![format!(
        "--remap-path-prefix={}=/hill_cosim",
        root.display()
    )];
    let cargo_home = std::env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cargo")));
    if let Some(home) = cargo_home {
        flags.push(format!("--remap-path-prefix={}=/cargo", home.display()));
    }
    if let Some(rustup) = std::env::var_os("RUSTUP_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".rustup")))
    {
        flags.push(format!("--remap-path-prefix={}=/rustup", rustup.display()));
    }
    flags.join("\u{1f}")
}

/// The rustc flags of one platform: the remapping; for macOS an install name without a path
/// (the linker would write the build folder's path into the dylib) and no debug stabs (`-S`:
/// their N_OSO entries carry the object files' modification times, which zig's linker hashes
/// into LC_UUID even though the symbols are stripped afterwards, so two builds would differ);
/// for Windows no link time in the PE headers (GNU ld writes one by default).
fn rustflags(root: &Path, platform: Platform) -> String {
    let mut flags = remap_flags(root);
    if platform.ext == "dylib" {
        flags.push_str("\u{1f}-Clink-arg=-Wl,-install_name,@rpath/fmu.dylib");
        flags.push_str("\u{1f}-Clink-arg=-Wl,-S");
    }
    if platform.ext == "dll" {
        flags.push_str("\u{1f}-Clink-arg=-Wl,--no-insert-timestamp");
    }
    flags
}

/// The thin binaries of `id` that [`build`] made for `platform`, with their FMI 3.0 platform
/// tuples: for darwin64 the two slices it merged.
pub fn thin(target: &Path, platform: Platform, id: &str) -> Vec<(&'static str, PathBuf)> {
    let file = format!("{}{id}.{}", platform.prefix, platform.ext);
    platform
        .target_dirs
        .iter()
        .zip(platform.fmi3)
        .map(|(dir, tuple)| (*tuple, target.join(dir).join("dist").join(&file)))
        .collect()
}

/// Build the cdylibs `ids` for `platform`; returns the path of each binary, in the order of `ids`
/// (for darwin64 the universal file merged from the two architectures' binaries, written to
/// `target/universal2-apple-darwin/dist`).
pub fn build(root: &Path, target: &Path, platform: Platform, ids: &[&str]) -> Result<Vec<PathBuf>> {
    let mut cmd = Command::new(cargo());
    cmd.current_dir(root)
        .env("PATH", path_with_venv(root))
        .env("CARGO_ENCODED_RUSTFLAGS", rustflags(root, platform))
        .arg(if platform.zig { "zigbuild" } else { "build" })
        .args(["--profile", "dist"]);
    for t in platform.cargo_targets {
        cmd.args(["--target", t]);
    }
    for id in ids {
        cmd.args(["-p", id]);
    }
    eprintln!(
        "building the FMU binaries for {} ({})",
        platform.name,
        platform.cargo_targets.join(", ")
    );
    let status = cmd.status().context("running cargo")?;
    if !status.success() {
        bail!("cargo build of the FMUs for {} failed", platform.name);
    }
    let file = |id: &str| format!("{}{id}.{}", platform.prefix, platform.ext);
    if let [dir] = platform.target_dirs {
        let dir = target.join(dir).join("dist");
        return Ok(ids.iter().map(|id| dir.join(file(id))).collect());
    }
    let out_dir = target.join("universal2-apple-darwin").join("dist");
    std::fs::create_dir_all(&out_dir)?;
    let mut out = Vec::new();
    for id in ids {
        let mut slices = Vec::new();
        for dir in platform.target_dirs {
            let path = target.join(dir).join("dist").join(file(id));
            slices
                .push(std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?);
        }
        let path = out_dir.join(file(id));
        let fat = crate::fat::universal(&slices)
            .with_context(|| format!("merging {}", path.display()))?;
        std::fs::write(&path, fat).with_context(|| format!("writing {}", path.display()))?;
        out.push(path);
    }
    Ok(out)
}
