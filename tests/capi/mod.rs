//! A small C-ABI importer for the conformance, fuzz, leak and thread tests: it unpacks a packaged
//! FMU (`target/fmu/<id>.fmu`), loads the binary of this test's platform with `libloading`
//! (`binaries/linux64/<id>.so`; built for Windows, `binaries/win64/<id>.dll`: the `capi_tests`
//! crate of this folder, run under Wine by scripts/test-win64.sh) and calls the FMI 2.0
//! functions directly, so that tests can pass null pointers, wrong value references and
//! random bytes that an ordinary importer (the `fmi` crate, fmpy) would never let through. The
//! variable list comes from the FMU's own modelDescription.xml, not from the Rust tables.
#![allow(
    dead_code,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    non_snake_case
)]

use fmi_export::ffi::*;
use std::collections::HashMap;
use std::ffi::{CStr, CString};
use std::io::Read;
use std::os::raw::{c_char, c_void};
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

/// The identifiers of every FMU of the project: the one list `hill_fmus::MODELS`.
pub fn fmus() -> impl Iterator<Item = &'static str> {
    hill_fmus::ids()
}

/// The logger as the FMU calls it. The FMI 2.0 logger is variadic; the layer always passes a
/// message without format directives ('%' doubled), so no variadic argument is ever read and the
/// non-variadic definition is call-compatible on x86-64 System V and Win64.
pub type LoggerFn =
    unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String);

/// `fmi2CallbackFunctions` with the logger typed as above (same layout).
#[repr(C)]
pub struct Callbacks {
    pub logger: Option<LoggerFn>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, fmi2Status)>,
    pub env: *mut c_void,
}

#[derive(Debug, Clone)]
pub struct Msg {
    pub status: fmi2Status,
    pub category: String,
    pub text: String,
}

/// Where one instance's log messages go (the componentEnvironment points to it).
#[derive(Default)]
pub struct Sink {
    pub msgs: Mutex<Vec<Msg>>,
}

impl Sink {
    pub fn take(&self) -> Vec<Msg> {
        std::mem::take(&mut *self.msgs.lock().unwrap())
    }
    pub fn clear(&self) {
        self.msgs.lock().unwrap().clear();
    }
}

pub unsafe extern "C" fn logger(
    env: *mut c_void,
    _name: fmi2String,
    status: fmi2Status,
    cat: fmi2String,
    msg: fmi2String,
) {
    if env.is_null() {
        return;
    }
    let s = |p: fmi2String| {
        if p.is_null() {
            String::from("(null)")
        } else {
            CStr::from_ptr(p).to_string_lossy().into_owned()
        }
    };
    let sink = &*(env as *const Sink);
    // The message is a printf format: undo the '%' doubling.
    let text = s(msg).replace("%%", "%");
    if let Ok(mut m) = sink.msgs.lock() {
        m.push(Msg {
            status,
            category: s(cat),
            text,
        });
    }
}

macro_rules! api {
    ($($name:ident : fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        /// The FMI 2.0 co-simulation functions of one loaded binary.
        #[derive(Clone, Copy)]
        pub struct Api {
            $(pub $name: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }
        impl Api {
            unsafe fn load(lib: &'static libloading::Library) -> Api {
                Api {
                    $($name: *lib.get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(concat!(stringify!($name), "\0").as_bytes())
                        .unwrap_or_else(|e| panic!("symbol {}: {e}", stringify!($name))),)*
                }
            }
        }
    };
}

type C = fmi2Component;
type Vr = *const fmi2ValueReference;
type S = fmi2FMUstate;

api! {
    fmi2GetTypesPlatform: fn() -> *const c_char;
    fmi2GetVersion: fn() -> *const c_char;
    fmi2SetDebugLogging: fn(C, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
    fmi2Instantiate: fn(fmi2String, fmi2Type, fmi2String, fmi2String, *const Callbacks, fmi2Boolean, fmi2Boolean) -> C;
    fmi2FreeInstance: fn(C);
    fmi2SetupExperiment: fn(C, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> fmi2Status;
    fmi2EnterInitializationMode: fn(C) -> fmi2Status;
    fmi2ExitInitializationMode: fn(C) -> fmi2Status;
    fmi2Terminate: fn(C) -> fmi2Status;
    fmi2Reset: fn(C) -> fmi2Status;
    fmi2GetReal: fn(C, Vr, usize, *mut fmi2Real) -> fmi2Status;
    fmi2GetInteger: fn(C, Vr, usize, *mut fmi2Integer) -> fmi2Status;
    fmi2GetBoolean: fn(C, Vr, usize, *mut fmi2Boolean) -> fmi2Status;
    fmi2GetString: fn(C, Vr, usize, *mut fmi2String) -> fmi2Status;
    fmi2SetReal: fn(C, Vr, usize, *const fmi2Real) -> fmi2Status;
    fmi2SetInteger: fn(C, Vr, usize, *const fmi2Integer) -> fmi2Status;
    fmi2SetBoolean: fn(C, Vr, usize, *const fmi2Boolean) -> fmi2Status;
    fmi2SetString: fn(C, Vr, usize, *const fmi2String) -> fmi2Status;
    fmi2GetFMUstate: fn(C, *mut S) -> fmi2Status;
    fmi2SetFMUstate: fn(C, S) -> fmi2Status;
    fmi2FreeFMUstate: fn(C, *mut S) -> fmi2Status;
    fmi2SerializedFMUstateSize: fn(C, S, *mut usize) -> fmi2Status;
    fmi2SerializeFMUstate: fn(C, S, *mut fmi2Byte, usize) -> fmi2Status;
    fmi2DeSerializeFMUstate: fn(C, *const fmi2Byte, usize, *mut S) -> fmi2Status;
    fmi2GetDirectionalDerivative: fn(C, Vr, usize, Vr, usize, *const fmi2Real, *mut fmi2Real) -> fmi2Status;
    fmi2SetRealInputDerivatives: fn(C, Vr, usize, *const fmi2Integer, *const fmi2Real) -> fmi2Status;
    fmi2GetRealOutputDerivatives: fn(C, Vr, usize, *const fmi2Integer, *mut fmi2Real) -> fmi2Status;
    fmi2DoStep: fn(C, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
    fmi2CancelStep: fn(C) -> fmi2Status;
    fmi2GetStatus: fn(C, fmi2StatusKind, *mut fmi2Status) -> fmi2Status;
    fmi2GetRealStatus: fn(C, fmi2StatusKind, *mut fmi2Real) -> fmi2Status;
    fmi2GetIntegerStatus: fn(C, fmi2StatusKind, *mut fmi2Integer) -> fmi2Status;
    fmi2GetBooleanStatus: fn(C, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;
    fmi2GetStringStatus: fn(C, fmi2StatusKind, *mut fmi2String) -> fmi2Status;
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Ty {
    Real,
    Integer,
    Boolean,
    String,
}

/// One ScalarVariable of the modelDescription.xml.
#[derive(Debug, Clone)]
pub struct Var {
    pub name: String,
    pub vr: u32,
    pub ty: Ty,
    pub causality: String,
    pub variability: String,
    /// The `initial` attribute (None when the XML has none, as for inputs).
    pub initial: Option<String>,
    pub start: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// A loaded FMU: its binary's functions and its modelDescription.
pub struct Fmu {
    /// The loaded binary (never unloaded).
    pub lib: &'static libloading::Library,
    pub id: String,
    pub guid: String,
    /// The `<CoSimulation>`'s providesDirectionalDerivative.
    pub directional: bool,
    pub api: Api,
    pub vars: Vec<Var>,
    /// Number of variables per type (valid value references are 0..count).
    pub count: HashMap<Ty, u32>,
}

impl Fmu {
    pub fn var(&self, name: &str) -> &Var {
        self.vars
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("{}: no variable {name}", self.id))
    }
    pub fn vars_where(&self, ty: Ty, causality: &str) -> Vec<&Var> {
        self.vars
            .iter()
            .filter(|v| v.ty == ty && v.causality == causality)
            .collect()
    }
    pub fn first(&self, ty: Ty, causality: &str) -> Option<&Var> {
        self.vars
            .iter()
            .find(|v| v.ty == ty && v.causality == causality)
    }
}

/// The folder under `binaries/` and the file extension of the binary this process can load.
/// aarch64 Linux is an FMI 3.0 platform only: its binary (which exports the FMI 2.0 functions
/// too) is read from the FMI 3.0 FMU `target/fmu/fmi3/<id>.fmu` (the `capi_tests` crate built
/// for aarch64-unknown-linux-gnu, run under qemu-user by scripts/test-aarch64.sh).
#[cfg(windows)]
pub const PLATFORM: (&str, &str) = ("win64", "dll");
#[cfg(all(not(windows), not(target_arch = "aarch64")))]
pub const PLATFORM: (&str, &str) = ("linux64", "so");
#[cfg(all(not(windows), target_arch = "aarch64"))]
pub const PLATFORM: (&str, &str) = ("aarch64-linux", "so");

/// The workspace root: the root crate's folder, or two folders up for `capi_tests`.
pub fn root() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    if dir.ends_with("tests/capi") {
        dir.join("../..")
    } else {
        dir
    }
}

fn fmu_file(id: &str) -> PathBuf {
    let p = root().join("target/fmu").join(format!("{id}.fmu"));
    assert!(
        p.exists(),
        "{} is missing: run `cargo xtask package` first",
        p.display()
    );
    p
}

/// Load (once per process) the packaged FMU `id`.
pub fn load(id: &str) -> &'static Fmu {
    static CACHE: OnceLock<Mutex<HashMap<String, &'static Fmu>>> = OnceLock::new();
    let cache = CACHE.get_or_init(Default::default);
    let mut c = cache.lock().unwrap();
    if let Some(f) = c.get(id) {
        return f;
    }
    let f: &'static Fmu = Box::leak(Box::new(open(id)));
    c.insert(id.to_string(), f);
    f
}

fn open(id: &str) -> Fmu {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu_file(id)).unwrap()).unwrap();
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    let (platform, ext) = PLATFORM;
    let mut so = Vec::new();
    if platform == "aarch64-linux" {
        let fmi3 = root().join("target/fmu/fmi3").join(format!("{id}.fmu"));
        zip = zip::ZipArchive::new(std::fs::File::open(fmi3).unwrap()).unwrap();
    }
    zip.by_name(&format!("binaries/{platform}/{id}.{ext}"))
        .unwrap()
        .read_to_end(&mut so)
        .unwrap();
    // Unpack the binary into a directory of this process, dlopen it, then remove the file (the
    // mapping stays valid).
    let dir =
        PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("capi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{id}.{ext}"));
    std::fs::write(&path, &so).unwrap();
    let lib: &'static libloading::Library = Box::leak(Box::new(
        unsafe { libloading::Library::new(&path) }.unwrap(),
    ));
    let _ = std::fs::remove_file(&path);
    let _ = std::fs::remove_dir(&dir);
    let api = unsafe { Api::load(lib) };

    let doc = roxmltree::Document::parse(&xml).unwrap();
    let root = doc.root_element();
    let guid = root.attribute("guid").unwrap().to_string();
    let directional = root
        .children()
        .find(|n| n.has_tag_name("CoSimulation"))
        .and_then(|n| n.attribute("providesDirectionalDerivative"))
        == Some("true");
    let mut vars = Vec::new();
    let mut count = HashMap::new();
    for sv in root
        .descendants()
        .filter(|n| n.has_tag_name("ScalarVariable"))
    {
        let elem = sv.children().find(|n| n.is_element()).unwrap();
        let ty = match elem.tag_name().name() {
            "Real" => Ty::Real,
            "Integer" | "Enumeration" => Ty::Integer,
            "Boolean" => Ty::Boolean,
            _ => Ty::String,
        };
        let num = |a: &str| {
            elem.attribute(a).map(|s| match s {
                "true" => 1.0,
                "false" => 0.0,
                s => s.parse::<f64>().unwrap(),
            })
        };
        let v = Var {
            name: sv.attribute("name").unwrap().to_string(),
            vr: sv.attribute("valueReference").unwrap().parse().unwrap(),
            ty,
            causality: sv.attribute("causality").unwrap_or("local").to_string(),
            variability: sv
                .attribute("variability")
                .unwrap_or("continuous")
                .to_string(),
            initial: sv.attribute("initial").map(str::to_string),
            start: num("start"),
            min: num("min"),
            max: num("max"),
        };
        *count.entry(ty).or_insert(0u32) += 1;
        vars.push(v);
    }
    Fmu {
        lib,
        id: id.to_string(),
        guid,
        directional,
        api,
        vars,
        count,
    }
}

/// One instance with its own log sink. Freed on drop (unless already freed).
pub struct Inst {
    pub fmu: &'static Fmu,
    pub c: fmi2Component,
    pub sink: Box<Sink>,
    cb: Box<Callbacks>,
}

// An instance is used by one thread at a time; the FMU has no global mutable state (docs/conventions.md, "FMI behaviour").
unsafe impl Send for Inst {}

impl Inst {
    pub fn new(fmu: &'static Fmu, name: &str) -> Inst {
        Self::try_new(fmu, name, true)
            .unwrap_or_else(|m| panic!("{}: fmi2Instantiate failed: {m:?}", fmu.id))
    }

    /// Instantiate; on failure return the messages logged.
    pub fn try_new(fmu: &'static Fmu, name: &str, logging_on: bool) -> Result<Inst, Vec<Msg>> {
        let sink = Box::new(Sink::default());
        let cb = Box::new(Callbacks {
            logger: Some(logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            env: &*sink as *const Sink as *mut c_void,
        });
        let name = CString::new(name).unwrap();
        let guid = CString::new(fmu.guid.as_str()).unwrap();
        let c = unsafe {
            (fmu.api.fmi2Instantiate)(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                std::ptr::null(),
                &*cb,
                fmi2False,
                i32::from(logging_on),
            )
        };
        if c.is_null() {
            return Err(sink.take());
        }
        Ok(Inst { fmu, c, sink, cb })
    }

    /// Take over an instance created by a direct fmi2Instantiate call whose logger writes to `sink`.
    pub fn adopt(fmu: &'static Fmu, c: fmi2Component, sink: Box<Sink>) -> Inst {
        let cb = Box::new(Callbacks {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            env: std::ptr::null_mut(),
        });
        Inst { fmu, c, sink, cb }
    }

    pub fn api(&self) -> &Api {
        &self.fmu.api
    }

    pub fn free(&mut self) {
        if !self.c.is_null() {
            unsafe { (self.fmu.api.fmi2FreeInstance)(self.c) };
            self.c = std::ptr::null_mut();
        }
    }

    pub fn setup(&self, t0: f64) -> fmi2Status {
        unsafe { (self.api().fmi2SetupExperiment)(self.c, fmi2False, 0.0, t0, fmi2False, 0.0) }
    }
    pub fn enter_init(&self) -> fmi2Status {
        unsafe { (self.api().fmi2EnterInitializationMode)(self.c) }
    }
    pub fn exit_init(&self) -> fmi2Status {
        unsafe { (self.api().fmi2ExitInitializationMode)(self.c) }
    }
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { (self.api().fmi2DoStep)(self.c, t, h, fmi2True) }
    }
    pub fn terminate(&self) -> fmi2Status {
        unsafe { (self.api().fmi2Terminate)(self.c) }
    }
    pub fn set_real(&self, vr: &[u32], v: &[f64]) -> fmi2Status {
        assert_eq!(vr.len(), v.len());
        unsafe { (self.api().fmi2SetReal)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    pub fn set_integer(&self, vr: &[u32], v: &[i32]) -> fmi2Status {
        unsafe { (self.api().fmi2SetInteger)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    pub fn set_boolean(&self, vr: &[u32], v: &[i32]) -> fmi2Status {
        unsafe { (self.api().fmi2SetBoolean)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    pub fn get_real(&self, vr: &[u32], v: &mut [f64]) -> fmi2Status {
        assert_eq!(vr.len(), v.len());
        unsafe { (self.api().fmi2GetReal)(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) }
    }
    pub fn get_integer(&self, vr: &[u32], v: &mut [i32]) -> fmi2Status {
        unsafe { (self.api().fmi2GetInteger)(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) }
    }
    pub fn get_boolean(&self, vr: &[u32], v: &mut [i32]) -> fmi2Status {
        unsafe { (self.api().fmi2GetBoolean)(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) }
    }
    /// Set a variable of any numeric type by name from an f64 (Boolean: non-zero = true).
    pub fn set(&self, name: &str, x: f64) -> fmi2Status {
        let v = self.fmu.var(name);
        match v.ty {
            Ty::Real => self.set_real(&[v.vr], &[x]),
            Ty::Integer => self.set_integer(&[v.vr], &[x as i32]),
            Ty::Boolean => self.set_boolean(&[v.vr], &[i32::from(x != 0.0)]),
            Ty::String => panic!("string"),
        }
    }
    pub fn get(&self, name: &str) -> f64 {
        let v = self.fmu.var(name);
        let (s, x) = match v.ty {
            Ty::Real => {
                let mut x = [0.0];
                (self.get_real(&[v.vr], &mut x), x[0])
            }
            Ty::Integer => {
                let mut x = [0];
                (self.get_integer(&[v.vr], &mut x), f64::from(x[0]))
            }
            Ty::Boolean => {
                let mut x = [0];
                (self.get_boolean(&[v.vr], &mut x), f64::from(x[0]))
            }
            Ty::String => panic!("string"),
        };
        assert!(
            s <= fmi2Warning,
            "{}: get {name} returned {s}: {:?}",
            self.fmu.id,
            self.sink.take()
        );
        x
    }
    pub fn terminated(&self) -> Option<bool> {
        let mut b = -1;
        let s = unsafe { (self.api().fmi2GetBooleanStatus)(self.c, fmi2Terminated, &mut b) };
        (s == fmi2OK).then_some(b == fmi2True)
    }
    pub fn last_successful_time(&self) -> Option<f64> {
        let mut t = f64::NAN;
        let s = unsafe { (self.api().fmi2GetRealStatus)(self.c, fmi2LastSuccessfulTime, &mut t) };
        (s == fmi2OK).then_some(t)
    }
    /// fmi2GetFMUstate into a new state.
    pub fn get_state(&self) -> (fmi2Status, S) {
        let mut s: S = std::ptr::null_mut();
        let st = unsafe { (self.api().fmi2GetFMUstate)(self.c, &mut s) };
        (st, s)
    }
    pub fn set_state(&self, s: S) -> fmi2Status {
        unsafe { (self.api().fmi2SetFMUstate)(self.c, s) }
    }
    pub fn free_state(&self, s: &mut S) -> fmi2Status {
        unsafe { (self.api().fmi2FreeFMUstate)(self.c, s) }
    }
    /// Serialize a state (size query + serialize).
    pub fn serialize(&self, s: S) -> Result<Vec<u8>, fmi2Status> {
        let mut n = 0usize;
        let st = unsafe { (self.api().fmi2SerializedFMUstateSize)(self.c, s, &mut n) };
        if st != fmi2OK {
            return Err(st);
        }
        let mut b = vec![0u8; n];
        let st = unsafe {
            (self.api().fmi2SerializeFMUstate)(self.c, s, b.as_mut_ptr() as *mut fmi2Byte, n)
        };
        if st != fmi2OK {
            return Err(st);
        }
        Ok(b)
    }
    pub fn deserialize(&self, b: &[u8]) -> (fmi2Status, S) {
        let mut s: S = std::ptr::null_mut();
        let st = unsafe {
            (self.api().fmi2DeSerializeFMUstate)(
                self.c,
                b.as_ptr() as *const fmi2Byte,
                b.len(),
                &mut s,
            )
        };
        (st, s)
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        self.free();
    }
}

/// Offset of the postcard payload in a serialized state (layout documented in
/// fmus/fmi-export/src/state.rs: magic, version, identifier, GUID, payload length, payload, CRC).
pub fn payload_range(blob: &[u8]) -> std::ops::Range<usize> {
    let u32_at = |o: usize| u32::from_le_bytes(blob[o..o + 4].try_into().unwrap()) as usize;
    let mut o = 12;
    o += 4 + u32_at(o);
    o += 4 + u32_at(o);
    let n = u64::from_le_bytes(blob[o..o + 8].try_into().unwrap()) as usize;
    o += 8;
    o..o + n
}

/// Recompute the trailing CRC-32 after an edit of the body.
pub fn fix_crc(blob: &mut [u8]) {
    let n = blob.len();
    let crc = crc32fast::hash(&blob[..n - 4]);
    blob[n - 4..].copy_from_slice(&crc.to_le_bytes());
}

/// SplitMix64: small, seedable, good enough for test inputs.
#[derive(Clone)]
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }
    pub fn chance(&mut self, p: f64) -> bool {
        self.f64() < p
    }
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.f64()
    }
    pub fn pick<'a, T>(&mut self, xs: &'a [T]) -> &'a T {
        &xs[self.below(xs.len())]
    }
}
