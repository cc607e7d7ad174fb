//! The binaries inside the packaged FMUs (`target/fmu/<id>.fmu`, `cargo xtask package`), read
//! with the `object` crate: what each platform's file exports and imports, the glibc floor of
//! linux64, both architectures of the universal2 darwin64 file, the sizes, and that no path of
//! the build machine is inside (xtask/src/platforms.rs remaps them).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod capi;

use capi::fmus;
use object::read::elf::ElfFile64;

use object::read::macho::{FatArch, MachOFatFile32, MachOFile64};
use object::read::pe::PeFile64;
use object::{Endianness, NameOrOrdinal, Object};
use std::collections::BTreeSet;
use std::io::Read;

/// The functions of the FMI 2.0 Model Exchange API (FMI 2.0.x, section 3.2): every binary has
/// them (the co-simulation-only FMUs refuse fmi2ModelExchange at fmi2Instantiate).
const FMI2_ME: [&str; 10] = [
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

/// The functions of the FMI 2.0 co-simulation API (FMI 2.0.x, sections 2.1 and 4.2).
const FMI2_CS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// The FMU `id` as (path in the archive, bytes) for every entry, and the size of the .fmu.
fn entries(id: &str) -> (Vec<(String, Vec<u8>)>, u64) {
    entries_of(&capi::root().join("target/fmu").join(format!("{id}.fmu")))
}

/// The entries and size of the .fmu at `path`.
fn entries_of(path: &std::path::Path) -> (Vec<(String, Vec<u8>)>, u64) {
    let file = std::fs::File::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}: run `cargo xtask package` first", path.display()));
    let size = file.metadata().unwrap().len();
    let mut zip = zip::ZipArchive::new(file).unwrap();
    let mut out = Vec::new();
    for i in 0..zip.len() {
        let mut f = zip.by_index(i).unwrap();
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes).unwrap();
        out.push((f.name().to_string(), bytes));
    }
    (out, size)
}

fn binary(id: &str, platform: &str, ext: &str) -> Vec<u8> {
    let name = format!("binaries/{platform}/{id}.{ext}");
    entries(id)
        .0
        .into_iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("{id}.fmu has no {name}"))
        .1
}

/// The aarch64 Linux binary of `id`: only the FMI 3.0 FMU carries it (FMI 2.0 defines no aarch64
/// Linux platform), in `binaries/aarch64-linux/<id>.so`.
fn aarch64_linux(id: &str) -> Vec<u8> {
    let path = capi::root()
        .join("target/fmu/fmi3")
        .join(format!("{id}.fmu"));
    let name = format!("binaries/aarch64-linux/{id}.so");
    entries_of(&path)
        .0
        .into_iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("{}: no {name}", path.display()))
        .1
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The exported names (ordinal-only exports as "#<ordinal>").
fn exports<'a>(obj: &impl Object<'a>) -> BTreeSet<String> {
    obj.exports()
        .unwrap()
        .map(|e| match e.unwrap().name() {
            NameOrOrdinal::Name(n) => text(n),
            NameOrOrdinal::Ordinal(o) => format!("#{o}"),
        })
        .collect()
}

/// The libraries the file needs (DT_NEEDED, the PE import directory, the Mach-O dylib commands).
fn import_libraries<'a>(obj: &impl Object<'a>) -> BTreeSet<String> {
    obj.import_libraries()
        .unwrap()
        .map(|l| text(l.unwrap().name()))
        .collect()
}

/// The FMI 3.0 functions (fmi3Functions.h): every binary exports them too, for the FMI 3.0 FMU
/// that ships the same binary.
const FMI3: [&str; 75] = [
    "fmi3ActivateModelPartition",
    "fmi3CompletedIntegratorStep",
    "fmi3DeserializeFMUState",
    "fmi3DoStep",
    "fmi3EnterConfigurationMode",
    "fmi3EnterContinuousTimeMode",
    "fmi3EnterEventMode",
    "fmi3EnterInitializationMode",
    "fmi3EnterStepMode",
    "fmi3EvaluateDiscreteStates",
    "fmi3ExitConfigurationMode",
    "fmi3ExitInitializationMode",
    "fmi3FreeFMUState",
    "fmi3FreeInstance",
    "fmi3GetAdjointDerivative",
    "fmi3GetBinary",
    "fmi3GetBoolean",
    "fmi3GetClock",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetContinuousStates",
    "fmi3GetDirectionalDerivative",
    "fmi3GetEventIndicators",
    "fmi3GetFMUState",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt16",
    "fmi3GetInt32",
    "fmi3GetInt64",
    "fmi3GetInt8",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetOutputDerivatives",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3GetString",
    "fmi3GetUInt16",
    "fmi3GetUInt32",
    "fmi3GetUInt64",
    "fmi3GetUInt8",
    "fmi3GetVariableDependencies",
    "fmi3GetVersion",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateScheduledExecution",
    "fmi3Reset",
    "fmi3SerializeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SetBinary",
    "fmi3SetBoolean",
    "fmi3SetClock",
    "fmi3SetContinuousStates",
    "fmi3SetDebugLogging",
    "fmi3SetFMUState",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt16",
    "fmi3SetInt32",
    "fmi3SetInt64",
    "fmi3SetInt8",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3SetString",
    "fmi3SetTime",
    "fmi3SetUInt16",
    "fmi3SetUInt32",
    "fmi3SetUInt64",
    "fmi3SetUInt8",
    "fmi3Terminate",
    "fmi3UpdateDiscreteStates",
];

/// The functions every binary exports: those of FMI 2.0 and of FMI 3.0.
fn fmi2() -> BTreeSet<String> {
    FMI2_CS
        .iter()
        .chain(&FMI2_ME)
        .chain(&FMI3)
        .map(|s| s.to_string())
        .collect()
}

/// "GLIBC_2.2.5" as [2, 2, 5]; None for anything else (GLIBC_PRIVATE, other libraries' versions).
fn glibc_version(name: &str) -> Option<Vec<u32>> {
    name.strip_prefix("GLIBC_")?
        .split('.')
        .map(|p| p.parse().ok())
        .collect()
}

/// The versions the ELF file needs, as (library, version): its verneed table, which lists every
/// version any of its dynamic symbols refers to (what the dynamic loader checks).
fn needed_versions(so: &[u8]) -> Vec<(String, String)> {
    let elf = ElfFile64::<Endianness>::parse(so).unwrap();
    let endian = elf.endian();
    let sections = elf.elf_section_table();
    let Some((mut needs, link)) = sections.gnu_verneed(endian, so).unwrap() else {
        return Vec::new();
    };
    let strings = sections.strings(endian, so, link).unwrap();
    let mut out = Vec::new();
    while let Some((need, mut auxs)) = needs.next().unwrap() {
        let file = text(need.file(endian, strings).unwrap());
        while let Some(aux) = auxs.next().unwrap() {
            out.push((file.clone(), text(aux.name(endian, strings).unwrap())));
        }
    }
    out
}

/// linux64 (cargo-zigbuild against glibc 2.17): no symbol version newer than GLIBC_2.17, only
/// glibc's own libraries needed, exactly the FMI 2.0 functions exported.
#[test]
fn linux64_needs_at_most_glibc_2_17_and_exports_the_fmi2_functions() {
    const GLIBC: [&str; 5] = [
        "libc.so.6",
        "libm.so.6",
        "libdl.so.2",
        "libpthread.so.0",
        "ld-linux-x86-64.so.2",
    ];
    for id in fmus() {
        let so = binary(id, "linux64", "so");
        let versions = needed_versions(&so);
        assert!(!versions.is_empty(), "{id}: no symbol versions at all");
        for (lib, v) in &versions {
            let ok = glibc_version(v).is_some_and(|n| n <= vec![2, 17]);
            assert!(
                ok,
                "{id}.so needs {v} (from {lib}): newer than GLIBC_2.17 or not glibc's"
            );
        }
        let elf = ElfFile64::<Endianness>::parse(so.as_slice()).unwrap();
        for lib in import_libraries(&elf) {
            assert!(GLIBC.contains(&lib.as_str()), "{id}.so needs {lib}");
        }
        assert_eq!(exports(&elf), fmi2(), "{id}.so: exports");
    }
}

/// aarch64-linux (cargo-zigbuild against glibc 2.17, the first glibc of the aarch64 port; FMI 3.0
/// FMUs only): an AArch64 ELF file, no symbol version newer than GLIBC_2.17, only glibc's own
/// libraries needed, the FMI 2.0 and 3.0 functions exported and nothing else, no C math function
/// imported, under 1 MB, no path of the build machine inside, its own FMU's code.
#[test]
fn aarch64_linux_needs_at_most_glibc_2_17_and_exports_the_fmi_functions() {
    const GLIBC: [&str; 5] = [
        "libc.so.6",
        "libm.so.6",
        "libdl.so.2",
        "libpthread.so.0",
        "ld-linux-aarch64.so.1",
    ];
    let markers: Vec<(&str, String)> = fmus().map(|id| (id, marker(id))).collect();
    let paths = machine_paths();
    for id in fmus() {
        let so = aarch64_linux(id);
        assert!(
            so.len() < 1_000_000,
            "{id}.so (aarch64) has {} bytes",
            so.len()
        );
        let versions = needed_versions(&so);
        assert!(!versions.is_empty(), "{id}: no symbol versions at all");
        for (lib, v) in &versions {
            let ok = glibc_version(v).is_some_and(|n| n <= vec![2, 17]);
            assert!(ok, "{id}.so (aarch64) needs {v} (from {lib})");
        }
        let elf = ElfFile64::<Endianness>::parse(so.as_slice()).unwrap();
        assert_eq!(elf.architecture(), object::Architecture::Aarch64, "{id}.so");
        for lib in import_libraries(&elf) {
            assert!(
                GLIBC.contains(&lib.as_str()),
                "{id}.so (aarch64) needs {lib}"
            );
        }
        assert_eq!(exports(&elf), fmi2(), "{id}.so (aarch64): exports");
        let math: Vec<_> = imported_names(&elf)
            .into_iter()
            .filter(|n| {
                let base = n.split('@').next().unwrap_or(n);
                C_MATH.contains(&base) || C_MATH.iter().any(|f| base == format!("{f}f"))
            })
            .collect();
        assert!(math.is_empty(), "{id}.so (aarch64) imports {math:?}");
        for p in &paths {
            assert!(
                !contains(&so, p.as_bytes()),
                "{id}.so (aarch64) contains {p}"
            );
        }
        for (other, g) in &markers {
            let has = contains(&so, g.as_bytes());
            assert_eq!(
                has,
                *other == id,
                "{id}.so (aarch64): description of {other}"
            );
        }
    }
}

/// win64 (mingw-w64, libgcc and winpthread linked statically): exactly the FMI 2.0 functions
/// exported (nothing of Rust's or ours besides), only DLLs of Windows itself imported.
#[test]
fn win64_exports_exactly_the_fmi2_functions_and_imports_only_windows_dlls() {
    const SYSTEM: [&str; 8] = [
        "kernel32.dll",
        "ntdll.dll",
        "msvcrt.dll",
        "advapi32.dll",
        "bcrypt.dll",
        "bcryptprimitives.dll",
        "userenv.dll",
        "ws2_32.dll",
    ];
    for id in fmus() {
        let dll = binary(id, "win64", "dll");
        let pe = PeFile64::parse(dll.as_slice()).unwrap();
        assert_eq!(exports(&pe), fmi2(), "{id}.dll: exports");
        for lib in import_libraries(&pe) {
            let lower = lib.to_ascii_lowercase();
            for mingw in ["libgcc_s", "libwinpthread", "libstdc++"] {
                assert!(!lower.starts_with(mingw), "{id}.dll imports mingw's {lib}");
            }
            assert!(
                SYSTEM.contains(&lower.as_str()) || lower.starts_with("api-ms-win-"),
                "{id}.dll imports {lib}, not a Windows system DLL"
            );
        }
    }
}

/// darwin64 (universal2): both architectures, x86_64 and arm64; each exports every FMI 2.0
/// function (Mach-O names carry a leading '_') and needs only /usr/lib/libSystem.B.dylib.
/// Besides the FMI functions the macOS linker exports two symbols of Rust's standard library
/// (`rust_eh_personality`, std's `EMPTY_PANIC`); nothing of the FMU's own code may be exported.
#[test]
fn darwin64_both_architectures_export_the_fmi2_functions_and_need_only_libsystem() {
    let want: BTreeSet<String> = FMI2_CS
        .iter()
        .chain(&FMI2_ME)
        .chain(&FMI3)
        .map(|f| format!("_{f}"))
        .collect();
    for id in fmus() {
        let dylib = binary(id, "darwin64", "dylib");
        let fat = MachOFatFile32::parse(dylib.as_slice()).unwrap();
        let arches: Vec<_> = fat.arches().iter().map(|a| a.architecture()).collect();
        assert_eq!(
            arches,
            [object::Architecture::X86_64, object::Architecture::Aarch64],
            "{id}.dylib: architectures"
        );
        for arch in fat.arches() {
            let name = format!("{id}.dylib ({:?})", arch.architecture());
            let macho = MachOFile64::<Endianness>::parse(arch.data(dylib.as_slice()).unwrap())
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            let exported = exports(&macho);
            let missing: Vec<_> = want.difference(&exported).collect();
            assert!(missing.is_empty(), "{name} does not export {missing:?}");
            for other in exported.difference(&want) {
                let rust_std = other == "_rust_eh_personality" || other.contains("3std");
                assert!(rust_std, "{name} exports {other}");
            }
            let libs = import_libraries(&macho);
            assert_eq!(
                libs.into_iter().collect::<Vec<_>>(),
                ["/usr/lib/libSystem.B.dylib"],
                "{name}: libraries"
            );
        }
    }
}

/// The elementary functions of a C math library. The physics takes them from the pure-Rust `libm`
/// crate, linked into each binary, so that every platform computes the same bits (see
/// tests/platform_runs.rs); a binary that imported one of these would compute with glibc's,
/// msvcrt's or Apple's version instead.
const C_MATH: [&str; 22] = [
    "exp", "exp2", "expm1", "log", "log2", "log10", "log1p", "pow", "sin", "cos", "tan", "sinh",
    "cosh", "tanh", "asin", "acos", "atan", "atan2", "cbrt", "hypot", "sincos", "fma",
];

/// The names of the symbols `obj` imports, without Mach-O's leading '_'.
fn imported_names<'a>(obj: &impl Object<'a>) -> Vec<String> {
    let names: Vec<String> = obj
        .imports()
        .unwrap()
        .map(|i| {
            let n = match i.unwrap().name() {
                NameOrOrdinal::Name(n) => String::from_utf8_lossy(n).into_owned(),
                NameOrOrdinal::Ordinal(o) => format!("#{o}"),
            };
            n.strip_prefix('_').map(str::to_owned).unwrap_or(n)
        })
        .collect();
    assert!(
        !names.is_empty(),
        "no imports at all: the reader found nothing"
    );
    names
}

#[test]
fn no_binary_imports_an_elementary_function_of_the_c_library() {
    let is_math = |n: &str| {
        let base = n.split('@').next().unwrap_or(n);
        C_MATH.contains(&base) || C_MATH.iter().any(|f| base == format!("{f}f"))
    };
    for id in fmus() {
        let so = binary(id, "linux64", "so");
        let mut found: Vec<(String, String)> = Vec::new();
        let elf = ElfFile64::<Endianness>::parse(so.as_slice()).unwrap();
        found.extend(
            imported_names(&elf)
                .into_iter()
                .map(|n| ("linux64".into(), n)),
        );
        let dll = binary(id, "win64", "dll");
        let pe = PeFile64::parse(dll.as_slice()).unwrap();
        found.extend(imported_names(&pe).into_iter().map(|n| ("win64".into(), n)));
        let dylib = binary(id, "darwin64", "dylib");
        let fat = MachOFatFile32::parse(dylib.as_slice()).unwrap();
        for arch in fat.arches() {
            let macho =
                MachOFile64::<Endianness>::parse(arch.data(dylib.as_slice()).unwrap()).unwrap();
            let tag = format!("darwin64 {:?}", arch.architecture());
            found.extend(imported_names(&macho).into_iter().map(|n| (tag.clone(), n)));
        }
        let math: Vec<_> = found.iter().filter(|(_, n)| is_math(n)).collect();
        assert!(math.is_empty(), "{id} imports C math functions: {math:?}");
    }
}

/// Every binary under 1 MB (10^6 bytes): the .so, the .dll, and each architecture of the
/// universal2 .dylib (x86_64 and arm64, each a binary of its own; FMI 3.0 ships them in separate
/// folders). The universal2 file holds the two, under 1.4 MB (the muscle's, the largest: 1.31 MB
/// with its derivatives by parameters, 675 kB + 606 kB). Every .fmu under 3 MB.
#[test]
fn binaries_and_fmus_are_small() {
    for id in fmus() {
        let (files, size) = entries(id);
        assert!(size < 3_000_000, "{id}.fmu has {size} bytes");
        let mut platforms = 0;
        for (name, bytes) in &files {
            if name.starts_with("binaries/") {
                platforms += 1;
                let slices = if name.ends_with(".dylib") {
                    assert!(
                        bytes.len() < 1_400_000,
                        "{id}.fmu: {name} has {} bytes",
                        bytes.len()
                    );
                    let fat = MachOFatFile32::parse(bytes.as_slice()).unwrap();
                    let sizes = fat.arches().iter().map(|a| a.size() as usize).collect();
                    sizes
                } else {
                    vec![bytes.len()]
                };
                for n in slices {
                    assert!(n < 1_000_000, "{id}.fmu: {name} has a binary of {n} bytes");
                }
            }
        }
        assert_eq!(platforms, 3, "{id}.fmu: binaries of 3 platforms");
    }
}

/// The paths of this machine a build could leave in a binary: the checkout, the home folder, the
/// cargo and rustup homes, a target folder given by CARGO_TARGET_DIR.
fn machine_paths() -> Vec<String> {
    let env = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
    let home = env("HOME");
    let mut paths = vec![
        capi::root().canonicalize().unwrap().display().to_string(),
        env!("CARGO_MANIFEST_DIR").to_string(),
    ];
    paths.extend(env("CARGO_TARGET_DIR"));
    paths.extend(env("CARGO_HOME").or_else(|| home.as_ref().map(|h| format!("{h}/.cargo"))));
    paths.extend(env("RUSTUP_HOME").or_else(|| home.as_ref().map(|h| format!("{h}/.rustup"))));
    // The home folder itself, with its separator (a bare "/root" could be any word).
    paths.extend(home.filter(|h| h.len() > 1).map(|h| format!("{h}/")));
    paths.sort();
    paths.dedup();
    paths
}

fn contains(hay: &[u8], needle: &[u8]) -> bool {
    hay.windows(needle.len()).any(|w| w == needle)
}

/// No path of the build machine in any binary of any platform (xtask remaps them to
/// /hill_cosim, /cargo and /rustup).
#[test]
fn no_binary_contains_a_path_of_the_build_machine() {
    let paths = machine_paths();
    for id in fmus() {
        for (name, bytes) in entries(id).0 {
            if !name.starts_with("binaries/") {
                continue;
            }
            for p in &paths {
                assert!(
                    !contains(&bytes, p.as_bytes()),
                    "{id}.fmu: {name} contains {p}"
                );
            }
        }
    }
}

/// The description of the FMU's modelDescription.xml: every binary carries its own model's (the
/// GUID is computed at run time from the variable table, so it is not in the binary as text).
fn marker(id: &str) -> String {
    let (files, _) = entries(id);
    let xml = files
        .iter()
        .find(|(n, _)| n == "modelDescription.xml")
        .map(|(_, b)| text(b))
        .unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    doc.root_element()
        .attribute("description")
        .unwrap()
        .to_string()
}

/// Each binary, and each architecture of a universal2 file separately, is the code of its own
/// FMU: it contains the FMU's description and no other FMU's (a build that pairs the
/// architectures of different FMUs into one universal file fails here).
#[test]
fn every_binary_and_architecture_is_its_own_fmus_code() {
    let markers: Vec<(&str, String)> = fmus().map(|id| (id, marker(id))).collect();
    for id in fmus() {
        let mut parts = vec![
            ("linux64".to_string(), binary(id, "linux64", "so")),
            ("win64".to_string(), binary(id, "win64", "dll")),
        ];
        let dylib = binary(id, "darwin64", "dylib");
        let fat = MachOFatFile32::parse(dylib.as_slice()).unwrap();
        for arch in fat.arches() {
            let slice = arch.data(dylib.as_slice()).unwrap().to_vec();
            parts.push((format!("darwin64 {:?}", arch.architecture()), slice));
        }
        for (what, bytes) in &parts {
            for (other, g) in &markers {
                let has = contains(bytes, g.as_bytes());
                assert_eq!(
                    has,
                    *other == id,
                    "{id}.fmu, {what}: {} the description of {other}",
                    if has { "contains" } else { "lacks" }
                );
            }
        }
    }
}

#[test]
fn glibc_versions_parse() {
    assert_eq!(glibc_version("GLIBC_2.2.5"), Some(vec![2, 2, 5]));
    assert!(glibc_version("GLIBC_2.17").unwrap() <= vec![2, 17]);
    assert!(glibc_version("GLIBC_2.18").unwrap() > vec![2, 17]);
    assert!(glibc_version("GLIBC_2.34").unwrap() > vec![2, 17]);
    assert_eq!(glibc_version("GLIBC_PRIVATE"), None);
    assert_eq!(glibc_version("GCC_3.0"), None);
}
