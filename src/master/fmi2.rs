//! FMI 2.0 co-simulation import for the stepping: the archive unpacked and its modelDescription
//! read by the `fmi` crate, the binary loaded ONCE per FMU through the `fmi-sys` bindings and
//! shared by every instance (the `fmi` crate's instances each load the library again: with the
//! probe instance of the import gone, every run of a file reloaded and relocated every binary),
//! and the functions of the stepping loop (get / set, fmi2DoStep) resolved once into plain
//! function pointers, so that each FMI call of a communication step is one indirect call.

use super::fmu::FmuInfo;
use anyhow::{anyhow, bail, Result};
use fmi::fmi2::binding::{self, fmi2Component, fmi2FMUstate, fmi2Status, Fmi2Binding};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::{CallbackFunctions, Fmi2Error};
use fmi::traits::FmiImport;
use std::ffi::CString;
use std::path::Path;
use std::ptr::null_mut;
use std::sync::Arc;

type GetReal = unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut f64) -> fmi2Status;
type SetReal = unsafe extern "C" fn(fmi2Component, *const u32, usize, *const f64) -> fmi2Status;
type GetInt = unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut i32) -> fmi2Status;
type SetInt = unsafe extern "C" fn(fmi2Component, *const u32, usize, *const i32) -> fmi2Status;
type DoStep = unsafe extern "C" fn(fmi2Component, f64, f64, i32) -> fmi2Status;

/// The functions of the stepping loop, resolved once per binary.
#[derive(Clone, Copy)]
struct Hot {
    get_real: GetReal,
    set_real: SetReal,
    get_integer: GetInt,
    set_integer: SetInt,
    get_boolean: GetInt,
    set_boolean: SetInt,
    do_step: DoStep,
}

/// fmi2OK and fmi2Warning pass; every other status is an error (fmi2Pending, which the master
/// never asks for, and unknown values as fmi2Error).
#[inline]
fn check(s: fmi2Status) -> Result<(), Fmi2Error> {
    match s {
        binding::fmi2Status_fmi2OK | binding::fmi2Status_fmi2Warning => Ok(()),
        binding::fmi2Status_fmi2Discard => Err(Fmi2Error::Discard),
        binding::fmi2Status_fmi2Fatal => Err(Fmi2Error::Fatal),
        _ => Err(Fmi2Error::Error),
    }
}

/// The name of the first of `names` whose symbol is missing (`ok` false).
fn first_missing<'a>(names: &[(&'a str, bool)]) -> Vec<&'a str> {
    names
        .iter()
        .filter(|(_, ok)| !ok)
        .map(|(n, _)| *n)
        .collect()
}

/// The FMI 2.0 FMU of `info` unpacked by the `fmi` crate (into a temporary folder, removed when
/// the import is dropped), with the GUID of its modelDescription checked against `info`'s. The
/// one unpacking of an FMI 2.0 FMU, for the co-simulation ([`Import2::open`]) and the monolithic
/// mode ([`unpack_me`]).
fn unpack(info: &FmuInfo) -> Result<Fmi2Import> {
    let import: Fmi2Import = fmi::import::from_path(&info.path)
        .map_err(|e| anyhow!("importing {}: {e}", info.path.display()))?;
    if import.model_description().guid != info.guid {
        bail!(
            "{}: GUID mismatch between the archive and the importer",
            info.path.display()
        );
    }
    Ok(import)
}

/// The FMI 2.0 FMU of `info` unpacked for Model Exchange: its instances are made by the `fmi`
/// crate (`Fmi2Import::instantiate_me`), which loads the binary from its own folder table, so
/// this fails, naming both paths, where that table and [`super::fmu::platform`] disagree (on
/// aarch64 macOS the `fmi` crate 0.8 knows no FMI 2.0 folder).
pub fn unpack_me(info: &FmuInfo) -> Result<Fmi2Import> {
    let import = unpack(info)?;
    let theirs = import.shared_lib_path(&info.model_identifier);
    match theirs {
        Ok(p) if p == Path::new(&info.binary) => Ok(import),
        other => bail!(
            "FMU {}: the Model Exchange import (the `fmi` crate) would load {} rather than the \
             binary of this platform, {}",
            info.path.display(),
            match other {
                Ok(p) => p.display().to_string(),
                Err(e) => format!("nothing ({e})"),
            },
            info.binary
        ),
    }
}

/// One FMI 2.0 FMU, unpacked and its binary loaded once; instances share the library.
pub struct Import2 {
    lib: Arc<Fmi2Binding>,
    hot: Hot,
    guid: CString,
    resources: CString,
    /// The unpacked archive (removed after the last instance and the library are gone).
    import: Arc<Fmi2Import>,
}

/// The function pointer of a symbol the import checked.
macro_rules! resolved {
    ($lib:expr, $name:ident) => {
        *$lib
            .$name
            .as_ref()
            .map_err(|e| anyhow!("{}: {e}", stringify!($name)))?
    };
}

impl Import2 {
    /// Unpack the FMU of `info`, check its GUID, load its binary and resolve every function the
    /// master calls.
    pub fn open(info: &FmuInfo) -> Result<Self> {
        let import = unpack(info)?;
        let so = import.archive_path().join(&info.binary);
        // SAFETY: loading the FMU's binary runs its initializers; an FMU is trusted code (as in
        // every FMI importer).
        let lib = unsafe { Fmi2Binding::new(&so) }.map_err(|e| {
            anyhow!(
                "FMU {}: loading its binary {}: {e}",
                info.path.display(),
                info.binary
            )
        })?;
        let missing = first_missing(&[
            ("fmi2Instantiate", lib.fmi2Instantiate.is_ok()),
            ("fmi2FreeInstance", lib.fmi2FreeInstance.is_ok()),
            ("fmi2SetupExperiment", lib.fmi2SetupExperiment.is_ok()),
            (
                "fmi2EnterInitializationMode",
                lib.fmi2EnterInitializationMode.is_ok(),
            ),
            (
                "fmi2ExitInitializationMode",
                lib.fmi2ExitInitializationMode.is_ok(),
            ),
            ("fmi2GetReal", lib.fmi2GetReal.is_ok()),
            ("fmi2SetReal", lib.fmi2SetReal.is_ok()),
            ("fmi2GetInteger", lib.fmi2GetInteger.is_ok()),
            ("fmi2SetInteger", lib.fmi2SetInteger.is_ok()),
            ("fmi2GetBoolean", lib.fmi2GetBoolean.is_ok()),
            ("fmi2SetBoolean", lib.fmi2SetBoolean.is_ok()),
            ("fmi2DoStep", lib.fmi2DoStep.is_ok()),
            ("fmi2GetBooleanStatus", lib.fmi2GetBooleanStatus.is_ok()),
            ("fmi2Terminate", lib.fmi2Terminate.is_ok()),
        ]);
        if !missing.is_empty() {
            bail!(
                "FMU {}: its binary does not export {}",
                info.path.display(),
                missing.join(", ")
            );
        }
        let hot = Hot {
            get_real: resolved!(lib, fmi2GetReal),
            set_real: resolved!(lib, fmi2SetReal),
            get_integer: resolved!(lib, fmi2GetInteger),
            set_integer: resolved!(lib, fmi2SetInteger),
            get_boolean: resolved!(lib, fmi2GetBoolean),
            set_boolean: resolved!(lib, fmi2SetBoolean),
            do_step: resolved!(lib, fmi2DoStep),
        };
        let guid = CString::new(info.guid.as_str()).map_err(|_| anyhow!("GUID with a NUL"))?;
        let resources = CString::new(import.canonical_resource_path_string())
            .map_err(|_| anyhow!("resource path with a NUL"))?;
        Ok(Self {
            lib: Arc::new(lib),
            hot,
            guid,
            resources,
            import: Arc::new(import),
        })
    }

    /// fmi2Instantiate as co-simulation (not visible, logging off), with the `fmi` crate's
    /// callbacks (its logger, calloc / free).
    pub fn instantiate_cs(&self, name: &str) -> Result<Instance2> {
        let cname = CString::new(name).map_err(|_| anyhow!("instance name with a NUL"))?;
        let callbacks = Box::<CallbackFunctions>::default();
        // SAFETY: every string is NUL-terminated and outlives the call; the callbacks (layout of
        // fmi2CallbackFunctions, `repr(C)`) live as long as the instance, which frees it first.
        let component = unsafe {
            self.lib.fmi2Instantiate(
                cname.as_ptr(),
                binding::fmi2Type_fmi2CoSimulation,
                self.guid.as_ptr(),
                self.resources.as_ptr(),
                &*callbacks as *const CallbackFunctions as *const _,
                0,
                0,
            )
        };
        if component.is_null() {
            bail!("fmi2Instantiate returned NULL");
        }
        Ok(Instance2 {
            hot: self.hot,
            component,
            states: Vec::new(),
            lib: Arc::clone(&self.lib),
            _callbacks: callbacks,
            _import: Arc::clone(&self.import),
        })
    }
}

/// One FMI 2.0 co-simulation instance (freed on drop, after its FMU states).
pub struct Instance2 {
    hot: Hot,
    component: fmi2Component,
    states: Vec<fmi2FMUstate>,
    lib: Arc<Fmi2Binding>,
    _callbacks: Box<CallbackFunctions>,
    _import: Arc<Fmi2Import>,
}

impl Drop for Instance2 {
    fn drop(&mut self) {
        // SAFETY: each state and the instance were returned by this library, freed once here.
        unsafe {
            if self.lib.fmi2FreeFMUstate.is_ok() {
                for s in &mut self.states {
                    self.lib.fmi2FreeFMUstate(self.component, s);
                }
            }
            self.lib.fmi2FreeInstance(self.component);
        }
    }
}

/// An FMU state of [`Instance2`]: its index in the instance's states.
#[derive(Debug, Clone, Copy)]
pub struct State2(usize);

// The calls below pass the component the library returned and slices whose lengths are the
// counts given (the shorter of value references and values); FMI 2.0 requires nothing more of
// the caller. The symbols were checked by `Import2::open`.
impl Instance2 {
    pub fn setup_experiment(&mut self, start: f64, stop: f64) -> Result<(), Fmi2Error> {
        // SAFETY: see the impl comment.
        check(unsafe {
            self.lib
                .fmi2SetupExperiment(self.component, 0, 0.0, start, 1, stop)
        })
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), Fmi2Error> {
        // SAFETY: see the impl comment.
        check(unsafe { self.lib.fmi2EnterInitializationMode(self.component) })
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), Fmi2Error> {
        // SAFETY: see the impl comment.
        check(unsafe { self.lib.fmi2ExitInitializationMode(self.component) })
    }

    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), Fmi2Error> {
        let n = vrs.len().min(out.len());
        // SAFETY: see the impl comment.
        check(unsafe { (self.hot.get_real)(self.component, vrs.as_ptr(), n, out.as_mut_ptr()) })
    }

    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], v: &[f64]) -> Result<(), Fmi2Error> {
        let n = vrs.len().min(v.len());
        // SAFETY: see the impl comment.
        check(unsafe { (self.hot.set_real)(self.component, vrs.as_ptr(), n, v.as_ptr()) })
    }

    #[inline]
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), Fmi2Error> {
        let n = vrs.len().min(out.len());
        // SAFETY: see the impl comment.
        check(unsafe { (self.hot.get_integer)(self.component, vrs.as_ptr(), n, out.as_mut_ptr()) })
    }

    #[inline]
    pub fn set_integer(&mut self, vrs: &[u32], v: &[i32]) -> Result<(), Fmi2Error> {
        let n = vrs.len().min(v.len());
        // SAFETY: see the impl comment.
        check(unsafe { (self.hot.set_integer)(self.component, vrs.as_ptr(), n, v.as_ptr()) })
    }

    /// Booleans as 0 / 1 (fmi2Boolean is a C int).
    #[inline]
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), Fmi2Error> {
        let n = vrs.len().min(out.len());
        // SAFETY: see the impl comment.
        check(unsafe { (self.hot.get_boolean)(self.component, vrs.as_ptr(), n, out.as_mut_ptr()) })
    }

    #[inline]
    pub fn set_boolean(&mut self, vrs: &[u32], v: &[i32]) -> Result<(), Fmi2Error> {
        let n = vrs.len().min(v.len());
        // SAFETY: see the impl comment.
        check(unsafe { (self.hot.set_boolean)(self.component, vrs.as_ptr(), n, v.as_ptr()) })
    }

    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64, no_prior: bool) -> Result<(), Fmi2Error> {
        // SAFETY: see the impl comment.
        check(unsafe { (self.hot.do_step)(self.component, t, h, i32::from(no_prior)) })
    }

    /// fmi2GetBooleanStatus(fmi2Terminated), after fmi2DoStep returned fmi2Discard.
    pub fn terminated(&mut self) -> Result<bool, Fmi2Error> {
        let mut v = 0;
        // SAFETY: see the impl comment; the out-pointer is a local.
        check(unsafe {
            self.lib.fmi2GetBooleanStatus(
                self.component,
                binding::fmi2StatusKind_fmi2Terminated,
                &mut v,
            )
        })?;
        Ok(v != 0)
    }

    /// fmi2GetFMUstate into a new state (fmi2Error if the binary has no FMU-state functions).
    pub fn get_fmu_state(&mut self) -> Result<State2, Fmi2Error> {
        if self.lib.fmi2GetFMUstate.is_err() || self.lib.fmi2FreeFMUstate.is_err() {
            return Err(Fmi2Error::Error);
        }
        let mut s: fmi2FMUstate = null_mut();
        // SAFETY: see the impl comment; a null state asks the FMU for a new one.
        check(unsafe { self.lib.fmi2GetFMUstate(self.component, &mut s) })?;
        if s.is_null() {
            return Err(Fmi2Error::Fatal);
        }
        self.states.push(s);
        Ok(State2(self.states.len() - 1))
    }

    /// fmi2GetFMUstate into the existing state `k` (overwritten).
    pub fn update_fmu_state(&mut self, k: State2) -> Result<(), Fmi2Error> {
        let s = self.states.get_mut(k.0).ok_or(Fmi2Error::Error)?;
        // SAFETY: see the impl comment; `s` is a state of this instance (so the symbol exists).
        check(unsafe { self.lib.fmi2GetFMUstate(self.component, s) })
    }

    /// fmi2SetFMUstate of the state `k`.
    pub fn set_fmu_state(&mut self, k: State2) -> Result<(), Fmi2Error> {
        let s = *self.states.get(k.0).ok_or(Fmi2Error::Error)?;
        if self.lib.fmi2SetFMUstate.is_err() {
            return Err(Fmi2Error::Error);
        }
        // SAFETY: see the impl comment; `s` is a state of this instance.
        check(unsafe { self.lib.fmi2SetFMUstate(self.component, s) })
    }

    pub fn terminate(&mut self) -> Result<(), Fmi2Error> {
        // SAFETY: see the impl comment.
        check(unsafe { self.lib.fmi2Terminate(self.component) })
    }
}
