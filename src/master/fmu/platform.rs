//! Where an FMU archive keeps the binary of the host the master runs on.
//!
//! FMI 2.0 (section 2.1.3 of the standard) names one folder per operating system and word size
//! under `binaries/`: `win64`, `linux64`, `darwin64` (and the 32-bit ones, which this master is
//! never built for); it defines none for aarch64 Linux or aarch64 Windows. The FMUs of this
//! project ship `darwin64` as a universal2 library (x86_64 and arm64), so it serves both macOS
//! hosts. FMI 3.0 (section 2.5.1.1) names the folder by a platform tuple `<arch>-<sys>`:
//! `x86_64-linux`, `aarch64-linux`, `x86_64-windows`, `aarch64-windows`, `x86_64-darwin`,
//! `aarch64-darwin`. The library is `<modelIdentifier>` with the host's shared-library suffix
//! (`.so`, `.dll`, `.dylib`).
//!
//! The host is chosen at compile time ([`HOST`], by `cfg`), so a master built for Windows looks
//! in `win64` / `x86_64-windows` for `.dll` files.

use super::FmiVersion;

/// The binary folders and the library suffix of one host.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Platform {
    /// The host as an FMI 3.0 platform tuple, for messages (`x86_64-linux`, ...).
    pub name: &'static str,
    /// The folder under `binaries/` of an FMI 2.0 FMU; `None` where FMI 2.0 defines none.
    pub fmi2: Option<&'static str>,
    /// The folder under `binaries/` of an FMI 3.0 FMU.
    pub fmi3: &'static str,
    /// The shared-library suffix, with its dot.
    pub suffix: &'static str,
}

impl Platform {
    /// The folder under `binaries/` for FMI `version`, if the standard defines one here.
    pub fn folder(&self, version: FmiVersion) -> Option<&'static str> {
        match version {
            FmiVersion::V2 => self.fmi2,
            FmiVersion::V3 => Some(self.fmi3),
        }
    }

    /// The path inside the archive of the binary of `model_identifier` for FMI `version`
    /// (`binaries/linux64/muscle.so`), if the standard defines a folder here.
    pub fn binary(&self, version: FmiVersion, model_identifier: &str) -> Option<String> {
        self.folder(version)
            .map(|dir| format!("binaries/{dir}/{model_identifier}{}", self.suffix))
    }
}

/// The hosts this master is built for.
pub const PLATFORMS: [Platform; 6] = [
    Platform {
        name: "x86_64-linux",
        fmi2: Some("linux64"),
        fmi3: "x86_64-linux",
        suffix: ".so",
    },
    Platform {
        name: "aarch64-linux",
        fmi2: None,
        fmi3: "aarch64-linux",
        suffix: ".so",
    },
    Platform {
        name: "x86_64-windows",
        fmi2: Some("win64"),
        fmi3: "x86_64-windows",
        suffix: ".dll",
    },
    Platform {
        name: "aarch64-windows",
        fmi2: None,
        fmi3: "aarch64-windows",
        suffix: ".dll",
    },
    Platform {
        name: "x86_64-darwin",
        fmi2: Some("darwin64"),
        fmi3: "x86_64-darwin",
        suffix: ".dylib",
    },
    Platform {
        name: "aarch64-darwin",
        fmi2: Some("darwin64"),
        fmi3: "aarch64-darwin",
        suffix: ".dylib",
    },
];

/// The host this master was compiled for; `None` on a host outside [`PLATFORMS`].
pub const HOST: Option<Platform> = host();

const fn host() -> Option<Platform> {
    let arch = if cfg!(target_arch = "x86_64") {
        0
    } else if cfg!(target_arch = "aarch64") {
        1
    } else {
        return None;
    };
    let os = if cfg!(target_os = "linux") {
        0
    } else if cfg!(target_os = "windows") {
        1
    } else if cfg!(target_os = "macos") {
        2
    } else {
        return None;
    };
    Some(PLATFORMS[2 * os + arch])
}

/// The host for messages: its FMI 3.0 tuple, or Rust's names of an unknown one.
pub fn host_name() -> String {
    match HOST {
        Some(p) => p.name.to_string(),
        None => format!("{}-{}", std::env::consts::ARCH, std::env::consts::OS),
    }
}

/// Why an FMU of FMI `version` cannot have a binary for this host: the standard (or this
/// master) names no folder for it.
pub fn no_folder(version: FmiVersion) -> String {
    match (HOST, version) {
        (Some(_), FmiVersion::V2) => format!(
            "FMI 2.0 defines no binary folder for this platform ({}): its folders are linux64, \
             win64 and darwin64; run the instance with FMI 3.0",
            host_name()
        ),
        _ => format!(
            "this master knows no FMI {version} binary folder for this platform ({}): it is \
             built for x86_64 and aarch64 Linux, Windows and macOS",
            host_name()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The folders of the standards (FMI 2.0 section 2.1.3, FMI 3.0 section 2.5.1.1), written
    /// out here as the standards list them.
    #[test]
    fn every_host_has_the_folders_of_the_standards() {
        let want = [
            (
                "x86_64-linux",
                Some("binaries/linux64/m.so"),
                "binaries/x86_64-linux/m.so",
            ),
            ("aarch64-linux", None, "binaries/aarch64-linux/m.so"),
            (
                "x86_64-windows",
                Some("binaries/win64/m.dll"),
                "binaries/x86_64-windows/m.dll",
            ),
            ("aarch64-windows", None, "binaries/aarch64-windows/m.dll"),
            (
                "x86_64-darwin",
                Some("binaries/darwin64/m.dylib"),
                "binaries/x86_64-darwin/m.dylib",
            ),
            (
                "aarch64-darwin",
                Some("binaries/darwin64/m.dylib"),
                "binaries/aarch64-darwin/m.dylib",
            ),
        ];
        assert_eq!(PLATFORMS.len(), want.len());
        for (p, (name, two, three)) in PLATFORMS.iter().zip(want) {
            assert_eq!(p.name, name);
            assert_eq!(p.binary(FmiVersion::V2, "m").as_deref(), two, "{name}");
            assert_eq!(
                p.binary(FmiVersion::V3, "m").as_deref(),
                Some(three),
                "{name}"
            );
        }
    }

    /// The host is the one Rust's target constants name (the FMI spelling `darwin` of macOS).
    #[test]
    fn the_host_is_the_compile_target() {
        let os = match std::env::consts::OS {
            "macos" => "darwin",
            other => other,
        };
        let want = format!("{}-{os}", std::env::consts::ARCH);
        assert_eq!(host_name(), want);
        if let Some(h) = HOST {
            assert_eq!(h.suffix, std::env::consts::DLL_SUFFIX);
        }
    }
}
