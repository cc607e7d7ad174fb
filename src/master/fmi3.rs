//! FMI 3.0 co-simulation import: the archive unpacked into a temporary folder, the binary loaded
//! once through the `fmi-sys` crate's bindings (shared by the instances; the get / set and
//! fmi3DoStep calls of the stepping loop through function pointers resolved at import) (the `fmi` crate 0.8's own FMI 3.0 importer reads our
//! FMUs, `tests/fmi3_import.rs`, but its FMU-state functions are compiled out), and one
//! instance: initialization, get / set of
//! Float64, Int32 and Boolean, fmi3DoStep, FMU states, terminate. The variable table comes from
//! [`super::fmu::FmuInfo`], which reads both versions' modelDescription.xml.

use super::fmu::FmuInfo;
use anyhow::{anyhow, bail, Context, Result};
use fmi_sys::fmi3::Fmi3Binding;
use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Arc;

/// A status other than fmi3OK / fmi3Warning, by its FMI name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Status3(pub u32);

impl std::fmt::Display for Status3 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            0 => f.write_str("fmi3OK"),
            1 => f.write_str("fmi3Warning"),
            2 => f.write_str("fmi3Discard"),
            3 => f.write_str("fmi3Error"),
            4 => f.write_str("fmi3Fatal"),
            s => write!(f, "fmi3Status {s}"),
        }
    }
}

/// fmi3Discard.
pub const DISCARD: Status3 = Status3(2);

type GetF64 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut f64, usize) -> u32;
type SetF64 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *const f64, usize) -> u32;
type GetI32 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut i32, usize) -> u32;
type SetI32 = unsafe extern "C" fn(*mut c_void, *const u32, usize, *const i32, usize) -> u32;
type GetBool = unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut bool, usize) -> u32;
type SetBool = unsafe extern "C" fn(*mut c_void, *const u32, usize, *const bool, usize) -> u32;
type DoStep = unsafe extern "C" fn(
    *mut c_void,
    f64,
    f64,
    bool,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut f64,
) -> u32;

/// The functions of the stepping loop, resolved once per binary (one indirect call each).
#[derive(Clone, Copy)]
struct Hot {
    get_float64: GetF64,
    set_float64: SetF64,
    get_int32: GetI32,
    set_int32: SetI32,
    get_boolean: GetBool,
    set_boolean: SetBool,
    do_step: DoStep,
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

/// fmi3OK and fmi3Warning pass; every other status is an error.
fn check(s: u32) -> Result<(), Status3> {
    if s <= 1 {
        Ok(())
    } else {
        Err(Status3(s))
    }
}

/// One FMI 3.0 FMU, unpacked and its binary loaded once; instances share the library.
pub struct Import3 {
    lib: Arc<Fmi3Binding>,
    hot: Hot,
    token: CString,
    resources: Option<CString>,
    /// The unpacked archive (removed when the import is dropped, after every instance).
    _dir: Arc<tempfile::TempDir>,
}

impl Import3 {
    /// Unpack the FMU of `info` and load its binary for this platform ([`FmuInfo::binary`]).
    pub fn open(info: &FmuInfo) -> Result<Self> {
        let path = &info.path;
        let dir = tempfile::Builder::new()
            .prefix("hill_fmi3_")
            .tempdir()
            .context("creating a folder to unpack the FMU into")?;
        let file = std::fs::File::open(path)
            .with_context(|| format!("FMU {} cannot be opened", path.display()))?;
        let mut zip = zip::ZipArchive::new(file)
            .map_err(|e| anyhow!("FMU {} is not a valid zip archive: {e}", path.display()))?;
        zip.extract(dir.path())
            .map_err(|e| anyhow!("FMU {}: unpacking failed: {e}", path.display()))?;
        let so = dir.path().join(&info.binary);
        // SAFETY: loading the FMU's binary runs its initializers; an FMU is trusted code (as in
        // every FMI importer).
        let lib = unsafe { Fmi3Binding::new(&so) }
            .map_err(|e| anyhow!("FMU {}: loading {}: {e}", path.display(), so.display()))?;
        let missing: Vec<&str> = [
            (
                "fmi3InstantiateCoSimulation",
                lib.fmi3InstantiateCoSimulation.is_ok(),
            ),
            ("fmi3FreeInstance", lib.fmi3FreeInstance.is_ok()),
            (
                "fmi3EnterInitializationMode",
                lib.fmi3EnterInitializationMode.is_ok(),
            ),
            (
                "fmi3ExitInitializationMode",
                lib.fmi3ExitInitializationMode.is_ok(),
            ),
            ("fmi3GetFloat64", lib.fmi3GetFloat64.is_ok()),
            ("fmi3SetFloat64", lib.fmi3SetFloat64.is_ok()),
            ("fmi3GetInt32", lib.fmi3GetInt32.is_ok()),
            ("fmi3SetInt32", lib.fmi3SetInt32.is_ok()),
            ("fmi3GetBoolean", lib.fmi3GetBoolean.is_ok()),
            ("fmi3SetBoolean", lib.fmi3SetBoolean.is_ok()),
            ("fmi3DoStep", lib.fmi3DoStep.is_ok()),
            ("fmi3GetFMUState", lib.fmi3GetFMUState.is_ok()),
            ("fmi3SetFMUState", lib.fmi3SetFMUState.is_ok()),
            ("fmi3FreeFMUState", lib.fmi3FreeFMUState.is_ok()),
            ("fmi3Terminate", lib.fmi3Terminate.is_ok()),
        ]
        .into_iter()
        .filter(|(_, ok)| !ok)
        .map(|(name, _)| name)
        .collect();
        if !missing.is_empty() {
            bail!(
                "FMU {}: the binary {} does not export {}",
                path.display(),
                so.display(),
                missing.join(", ")
            );
        }
        let res = dir.path().join("resources");
        let resources = if res.is_dir() {
            let mut s = res.to_string_lossy().into_owned();
            s.push(std::path::MAIN_SEPARATOR);
            Some(CString::new(s).context("resource path")?)
        } else {
            None
        };
        let hot = Hot {
            get_float64: resolved!(lib, fmi3GetFloat64),
            set_float64: resolved!(lib, fmi3SetFloat64),
            get_int32: resolved!(lib, fmi3GetInt32),
            set_int32: resolved!(lib, fmi3SetInt32),
            get_boolean: resolved!(lib, fmi3GetBoolean),
            set_boolean: resolved!(lib, fmi3SetBoolean),
            do_step: resolved!(lib, fmi3DoStep),
        };
        Ok(Self {
            lib: Arc::new(lib),
            hot,
            token: CString::new(info.guid.as_str()).context("instantiationToken")?,
            resources,
            _dir: Arc::new(dir),
        })
    }

    /// fmi3InstantiateCoSimulation (not visible, logging off, no event mode, no early return).
    pub fn instantiate_cs(&self, name: &str) -> Result<Instance3> {
        let cname = CString::new(name).context("instance name")?;
        let env = Box::new(cname.clone());
        // SAFETY: every string is NUL-terminated and outlives the call; the environment (the
        // boxed name the logger reads) lives as long as the instance, which frees it first.
        let ptr = unsafe {
            self.lib.fmi3InstantiateCoSimulation(
                cname.as_ptr(),
                self.token.as_ptr(),
                self.resources.as_ref().map_or(null(), |r| r.as_ptr()),
                false,
                false,
                false,
                false,
                null(),
                0,
                &*env as *const CString as *mut c_void,
                Some(log_message),
                None,
            )
        };
        if ptr.is_null() {
            bail!("fmi3InstantiateCoSimulation returned NULL");
        }
        Ok(Instance3 {
            hot: self.hot,
            lib: Arc::clone(&self.lib),
            ptr,
            states: Vec::new(),
            bools: Vec::new(),
            _env: env,
            _dir: Arc::clone(&self._dir),
        })
    }
}

/// The FMU's messages to the `log` facade, at the levels the `fmi` crate uses for FMI 2.0.
unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: u32,
    _category: *const c_char,
    message: *const c_char,
) {
    let level = match status {
        0 => log::Level::Info,
        1 => log::Level::Warn,
        2 => log::Level::Trace,
        _ => log::Level::Error,
    };
    let text = |p: *const c_char| {
        if p.is_null() {
            String::from("NULL")
        } else {
            // SAFETY: a non-null message of the FMU is a NUL-terminated string (FMI 3.0).
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let name = if env.is_null() {
        String::from("fmi3")
    } else {
        // SAFETY: the environment is the instance's boxed name (see `instantiate_cs`).
        unsafe { &*(env as *const CString) }
            .to_string_lossy()
            .into_owned()
    };
    log::logger().log(
        &log::Record::builder()
            .args(format_args!("{}", text(message)))
            .level(level)
            .target(&name)
            .build(),
    );
}

/// How fmi3DoStep ended when it returned fmi3OK or fmi3Warning.
pub struct Stepped {
    pub terminate_simulation: bool,
}

/// One FMI 3.0 co-simulation instance (freed on drop, after its FMU states).
pub struct Instance3 {
    hot: Hot,
    lib: Arc<Fmi3Binding>,
    ptr: *mut c_void,
    states: Vec<*mut c_void>,
    /// The conversion buffer of Boolean gets and sets (fmi3Boolean is a C `bool`).
    bools: Vec<bool>,
    _env: Box<CString>,
    _dir: Arc<tempfile::TempDir>,
}

impl Drop for Instance3 {
    fn drop(&mut self) {
        // SAFETY: each state and the instance were returned by this library, freed once here.
        unsafe {
            for s in &mut self.states {
                self.lib.fmi3FreeFMUState(self.ptr, s);
            }
            self.lib.fmi3FreeInstance(self.ptr);
        }
    }
}

// The calls below pass the instance pointer the library returned and slices whose lengths are
// the counts given; FMI 3.0 requires nothing more of the caller.
impl Instance3 {
    /// fmi3EnterInitializationMode without tolerance, with the stop time.
    pub fn enter_initialization_mode(&mut self, start: f64, stop: f64) -> Result<(), Status3> {
        // SAFETY: see the impl comment.
        check(unsafe {
            self.lib
                .fmi3EnterInitializationMode(self.ptr, false, 0.0, start, true, stop)
        })
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), Status3> {
        // SAFETY: see the impl comment.
        check(unsafe { self.lib.fmi3ExitInitializationMode(self.ptr) })
    }

    pub fn get_float64(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), Status3> {
        let n = vrs.len().min(out.len());
        // SAFETY: see the impl comment.
        check(unsafe { (self.hot.get_float64)(self.ptr, vrs.as_ptr(), n, out.as_mut_ptr(), n) })
    }

    pub fn set_float64(&mut self, vrs: &[u32], v: &[f64]) -> Result<(), Status3> {
        let n = vrs.len().min(v.len());
        // SAFETY: see the impl comment.
        check(unsafe { (self.hot.set_float64)(self.ptr, vrs.as_ptr(), n, v.as_ptr(), n) })
    }

    pub fn get_int32(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), Status3> {
        let n = vrs.len().min(out.len());
        // SAFETY: see the impl comment.
        check(unsafe { (self.hot.get_int32)(self.ptr, vrs.as_ptr(), n, out.as_mut_ptr(), n) })
    }

    pub fn set_int32(&mut self, vrs: &[u32], v: &[i32]) -> Result<(), Status3> {
        let n = vrs.len().min(v.len());
        // SAFETY: see the impl comment.
        check(unsafe { (self.hot.set_int32)(self.ptr, vrs.as_ptr(), n, v.as_ptr(), n) })
    }

    /// fmi3GetBoolean into 0 / 1 (the master's FMI 2.0 convention).
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), Status3> {
        let n = vrs.len().min(out.len());
        self.bools.resize(n.max(self.bools.len()), false);
        // SAFETY: see the impl comment.
        check(unsafe {
            (self.hot.get_boolean)(self.ptr, vrs.as_ptr(), n, self.bools.as_mut_ptr(), n)
        })?;
        for (o, b) in out.iter_mut().zip(&self.bools[..n]) {
            *o = i32::from(*b);
        }
        Ok(())
    }

    /// fmi3SetBoolean from 0 / non-zero.
    pub fn set_boolean(&mut self, vrs: &[u32], v: &[i32]) -> Result<(), Status3> {
        let n = vrs.len().min(v.len());
        self.bools.resize(n.max(self.bools.len()), false);
        for (b, x) in self.bools.iter_mut().zip(&v[..n]) {
            *b = *x != 0;
        }
        // SAFETY: see the impl comment.
        check(unsafe { (self.hot.set_boolean)(self.ptr, vrs.as_ptr(), n, self.bools.as_ptr(), n) })
    }

    /// fmi3DoStep; fmi3OK / fmi3Warning with terminateSimulation, or the status.
    pub fn do_step(&mut self, t: f64, h: f64, no_prior: bool) -> Result<Stepped, Status3> {
        let (mut ehn, mut term, mut early, mut last) = (false, false, false, t);
        // SAFETY: see the impl comment; the four out-pointers are locals.
        check(unsafe {
            (self.hot.do_step)(
                self.ptr, t, h, no_prior, &mut ehn, &mut term, &mut early, &mut last,
            )
        })?;
        Ok(Stepped {
            terminate_simulation: term,
        })
    }

    /// fmi3GetFMUState into a new state; returns its index for [`Instance3::set_fmu_state`].
    pub fn get_fmu_state(&mut self) -> Result<usize, Status3> {
        let mut s = null_mut();
        // SAFETY: see the impl comment; a null state asks the FMU for a new one.
        check(unsafe { self.lib.fmi3GetFMUState(self.ptr, &mut s) })?;
        if s.is_null() {
            return Err(Status3(4));
        }
        self.states.push(s);
        Ok(self.states.len() - 1)
    }

    /// fmi3GetFMUState into the existing state `k` (overwritten).
    pub fn update_fmu_state(&mut self, k: usize) -> Result<(), Status3> {
        let s = self.states.get_mut(k).ok_or(Status3(3))?;
        // SAFETY: see the impl comment; `s` is a state of this instance.
        check(unsafe { self.lib.fmi3GetFMUState(self.ptr, s) })
    }

    /// fmi3SetFMUState of the state `k`.
    pub fn set_fmu_state(&mut self, k: usize) -> Result<(), Status3> {
        let s = *self.states.get(k).ok_or(Status3(3))?;
        // SAFETY: see the impl comment; `s` is a state of this instance.
        check(unsafe { self.lib.fmi3SetFMUState(self.ptr, s) })
    }

    pub fn terminate(&mut self) -> Result<(), Status3> {
        // SAFETY: see the impl comment.
        check(unsafe { self.lib.fmi3Terminate(self.ptr) })
    }
}
