//! FMI 3.0 Model Exchange through the C ABI of the packaged FMI 3.0 FMUs
//! (`target/fmu/fmi3/<id>.fmu`) of the models that offer it (contractile_element, muscle,
//! pendulum).
//!
//! The call-order matrix and the fuzz are those of the runner of tests/common/callorder, with its
//! FMI 3.0 Model Exchange table (written out by hand from the standard, section 3.2 and 2.3, not
//! derived from fmi_export's masks; docs/conformance-tests.md). This file says how to reach each
//! state on a fresh ME instance ([`reach`]), how to call each function with valid arguments
//! ([`call`]) and with random ones ([`fuzz::call`]), and how to read the state from the outside
//! ([`probe`]: the message of a call that is illegal everywhere names the state).
//!
//! Then: a fuzz of the ME functions and the shared ones (random order and arguments: null
//! pointers, wrong lengths, non-finite values; `FMI3_ME_FUZZ_CALLS` per FMU, default 10 000),
//! each status checked against a model of the state machine; the derivatives and event
//! indicators bit for bit against the FMI 2.0 Model Exchange of the same FMU at several times,
//! states and inputs; FMU states in Continuous-Time Mode; the pendulum's topple ending the
//! simulation (terminateSimulation); ME functions refused on co-simulation instances; and
//! fmi3InstantiateModelExchange refused by the co-simulation-only FMUs.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "common/callorder/mod.rs"]
mod callorder;
mod capi;

use callorder::fmi3_me::{St, St::*, TABLE};
use callorder::{Fuzz, Harness, ERROR, OK};
use capi::{Msg, Rng, Sink};
use fmi_export::ffi::*;
use std::ffi::{c_void, CStr, CString};
use std::io::Read;
use std::os::raw::c_char;
use std::path::PathBuf;
use std::ptr::{null, null_mut};

const ME_FMUS: [&str; 3] = ["contractile_element", "muscle", "pendulum"];

type Inst = *mut c_void;
type Logger3 = unsafe extern "C" fn(*mut c_void, i32, *const c_char, *const c_char);

#[cfg(windows)]
const BINARY: (&str, &str) = ("x86_64-windows", "dll");
#[cfg(all(not(windows), not(target_arch = "aarch64")))]
const BINARY: (&str, &str) = ("x86_64-linux", "so");
#[cfg(all(not(windows), target_arch = "aarch64"))]
const BINARY: (&str, &str) = ("aarch64-linux", "so");

unsafe extern "C" fn logger(env: *mut c_void, status: i32, _c: *const c_char, msg: *const c_char) {
    let sink = unsafe { &*(env as *const Sink) };
    let text = unsafe { CStr::from_ptr(msg) }
        .to_string_lossy()
        .into_owned();
    sink.msgs.lock().unwrap().push(Msg {
        status,
        category: String::new(),
        text,
    });
}

/// A loaded FMI 3.0 FMU: its binary, token and Float64 variables (name, vr, causality).
struct Fmu3 {
    id: &'static str,
    lib: &'static libloading::Library,
    token: String,
    vars: Vec<(String, u32, String)>,
    nx: usize,
    nz: usize,
}

fn load(id: &'static str) -> Fmu3 {
    let path = capi::root().join(format!("target/fmu/fmi3/{id}.fmu"));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap();
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    let (platform, ext) = BINARY;
    let mut so = Vec::new();
    zip.by_name(&format!("binaries/{platform}/{id}.{ext}"))
        .unwrap()
        .read_to_end(&mut so)
        .unwrap();
    static N: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("fmi3me-{}-{n}-{id}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{id}.{ext}"));
    std::fs::write(&file, &so).unwrap();
    let lib: &'static libloading::Library = Box::leak(Box::new(
        unsafe { libloading::Library::new(&file) }.unwrap(),
    ));
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let root = doc.root_element();
    let vars = root
        .descendants()
        .filter(|n| n.has_tag_name("Float64") && n.attribute("valueReference").is_some())
        .map(|n| {
            (
                n.attribute("name").unwrap().to_string(),
                n.attribute("valueReference").unwrap().parse().unwrap(),
                n.attribute("causality").unwrap_or("local").to_string(),
            )
        })
        .collect();
    let count = |tag: &str| root.descendants().filter(|n| n.has_tag_name(tag)).count();
    Fmu3 {
        id,
        lib,
        token: root.attribute("instantiationToken").unwrap().to_string(),
        vars,
        nx: count("ContinuousStateDerivative"),
        nz: count("EventIndicator"),
    }
}

impl Fmu3 {
    fn vr(&self, name: &str) -> u32 {
        self.vars.iter().find(|v| v.0 == name).unwrap().1
    }
}

/// `lib.get::<F>(name)` as a plain function pointer.
macro_rules! f {
    ($fmu:expr, $name:expr => $t:ty) => {
        *unsafe {
            $fmu.lib
                .get::<$t>(CString::new($name).unwrap().as_bytes_with_nul())
        }
        .unwrap()
    };
}

type F0 = unsafe extern "C" fn(Inst) -> i32;
type FVec = unsafe extern "C" fn(Inst, *mut f64, usize) -> i32;
type FSetX = unsafe extern "C" fn(Inst, *const f64, usize) -> i32;
type FNum = unsafe extern "C" fn(Inst, *mut usize) -> i32;
type FUpd = unsafe extern "C" fn(
    Inst,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut f64,
) -> i32;
type FCis = unsafe extern "C" fn(Inst, u8, *mut bool, *mut bool) -> i32;
type FTime = unsafe extern "C" fn(Inst, f64) -> i32;
type FGetF64 = unsafe extern "C" fn(Inst, *const u32, usize, *mut f64, usize) -> i32;
type FSetF64 = unsafe extern "C" fn(Inst, *const u32, usize, *const f64, usize) -> i32;
type FState = unsafe extern "C" fn(Inst, *mut *mut c_void) -> i32;
/// fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative.
type FDer = unsafe extern "C" fn(
    Inst,
    *const u32,
    usize,
    *const u32,
    usize,
    *const f64,
    usize,
    *mut f64,
    usize,
) -> i32;
type FSetState = unsafe extern "C" fn(Inst, *mut c_void) -> i32;
type FInstME = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    u8,
    u8,
    *mut c_void,
    Option<Logger3>,
) -> Inst;

/// One FMI 3.0 instance with its log.
struct I<'a> {
    fmu: &'a Fmu3,
    c: Inst,
    sink: Box<Sink>,
}

impl<'a> I<'a> {
    /// A Model Exchange instance.
    fn me(fmu: &'a Fmu3) -> Self {
        let sink = Box::<Sink>::default();
        let c = instantiate_me(fmu, &sink);
        assert!(!c.is_null(), "{}: {:?}", fmu.id, sink.take());
        I { fmu, c, sink }
    }
    fn call0(&self, name: &str) -> i32 {
        let f: F0 = f!(self.fmu, name => F0);
        unsafe { f(self.c) }
    }
    fn init(&self) -> i32 {
        type F = unsafe extern "C" fn(Inst, u8, f64, f64, u8, f64) -> i32;
        let f: F = f!(self.fmu, "fmi3EnterInitializationMode" => F);
        unsafe { f(self.c, 0, 0.0, 0.0, 0, 0.0) }
    }
    fn vec(&self, name: &str, n: usize) -> (i32, Vec<f64>) {
        let f: FVec = f!(self.fmu, name => FVec);
        let mut v = vec![f64::NAN; n];
        let s = unsafe { f(self.c, v.as_mut_ptr(), n) };
        (s, v)
    }
    fn set_x(&self, x: &[f64]) -> i32 {
        let f: FSetX = f!(self.fmu, "fmi3SetContinuousStates" => FSetX);
        unsafe { f(self.c, x.as_ptr(), x.len()) }
    }
    fn set_time(&self, t: f64) -> i32 {
        let f: FTime = f!(self.fmu, "fmi3SetTime" => FTime);
        unsafe { f(self.c, t) }
    }
    fn set(&self, name: &str, x: f64) -> i32 {
        let f: FSetF64 = f!(self.fmu, "fmi3SetFloat64" => FSetF64);
        let vr = self.fmu.vr(name);
        unsafe { f(self.c, &vr, 1, &x, 1) }
    }
    fn get(&self, name: &str) -> f64 {
        let f: FGetF64 = f!(self.fmu, "fmi3GetFloat64" => FGetF64);
        let (vr, mut x) = (self.fmu.vr(name), f64::NAN);
        assert_eq!(unsafe { f(self.c, &vr, 1, &mut x, 1) }, OK);
        x
    }
    /// fmi3UpdateDiscreteStates: (status, terminateSimulation).
    fn update(&self) -> (i32, bool) {
        let f: FUpd = f!(self.fmu, "fmi3UpdateDiscreteStates" => FUpd);
        let (mut a, mut term, mut c, mut d, mut e, mut t) = (true, false, true, true, true, 0.0);
        let s = unsafe { f(self.c, &mut a, &mut term, &mut c, &mut d, &mut e, &mut t) };
        if s == OK {
            assert!(!a && !c && !e, "{}", self.fmu.id);
        }
        (s, term)
    }
    /// Instantiated -> Continuous-Time Mode with the start values.
    fn start(&self) {
        self.start_with(&[]);
    }
    /// Instantiated -> Continuous-Time Mode, the Float64 values `sets` set in Initialization Mode.
    fn start_with(&self, sets: &[(&str, f64)]) {
        assert_eq!(self.init(), OK);
        for (name, value) in sets {
            assert_eq!(self.set(name, *value), OK, "{name}");
        }
        assert_eq!(
            self.call0("fmi3ExitInitializationMode"),
            OK,
            "{:?}",
            self.sink.take()
        );
        assert_eq!(self.update(), (OK, false));
        assert_eq!(self.call0("fmi3EnterContinuousTimeMode"), OK);
    }
    fn last_msg(&self) -> String {
        let m = self.sink.take();
        m.iter()
            .rev()
            .find(|m| !m.text.contains(" -> fmi3"))
            .map(|m| m.text.clone())
            .unwrap_or_default()
    }
}

impl Drop for I<'_> {
    fn drop(&mut self) {
        type F = unsafe extern "C" fn(Inst);
        let f: F = f!(self.fmu, "fmi3FreeInstance" => F);
        unsafe { f(self.c) }
    }
}

fn instantiate_me(fmu: &Fmu3, sink: &Sink) -> Inst {
    let inst: FInstME = f!(fmu, "fmi3InstantiateModelExchange" => FInstME);
    let name = CString::new("me3").unwrap();
    let token = CString::new(fmu.token.clone()).unwrap();
    let env = sink as *const Sink as *mut c_void;
    unsafe {
        inst(
            name.as_ptr(),
            token.as_ptr(),
            null(),
            0,
            1,
            env,
            Some(logger),
        )
    }
}

/// The state of the instance, from the message of fmi3ActivateModelPartition (illegal in every
/// state of these FMUs).
fn probe(i: &I) -> Option<St> {
    i.sink.clear();
    type F = unsafe extern "C" fn(Inst, u32, f64) -> i32;
    let f: F = f!(i.fmu, "fmi3ActivateModelPartition" => F);
    assert_eq!(unsafe { f(i.c, 0, 0.0) }, ERROR);
    TABLE.state_in(&i.last_msg())
}

/// Drive a fresh instance into `st`.
fn reach(i: &I, st: St) {
    match st {
        Instantiated => {}
        Init => assert_eq!(i.init(), OK),
        Event => {
            assert_eq!(i.init(), OK);
            assert_eq!(i.call0("fmi3ExitInitializationMode"), OK);
        }
        Ct => i.start(),
        Terminated => {
            i.start();
            assert_eq!(i.call0("fmi3Terminate"), OK);
        }
        Error => {
            // A wrong number of states is an error of the importer.
            i.start();
            assert_eq!(i.vec("fmi3GetContinuousStates", i.fmu.nx + 1).0, ERROR);
        }
    }
    assert_eq!(probe(i), Some(st), "{}", i.fmu.id);
}

/// Call `f` with valid arguments.
fn call(i: &I, f: &str) -> i32 {
    let (nx, nz) = (i.fmu.nx, i.fmu.nz);
    match f {
        "fmi3EnterInitializationMode" => i.init(),
        "fmi3UpdateDiscreteStates" => i.update().0,
        "fmi3CompletedIntegratorStep" => {
            let g: FCis = f!(i.fmu, f => FCis);
            let (mut e, mut t) = (true, true);
            let s = unsafe { g(i.c, 1, &mut e, &mut t) };
            assert!(s != OK || (!e && !t));
            s
        }
        "fmi3SetTime" => i.set_time(0.0),
        "fmi3SetContinuousStates" => {
            let (_, x) = i.vec("fmi3GetContinuousStates", nx);
            i.set_x(&x)
        }
        "fmi3GetContinuousStateDerivatives"
        | "fmi3GetContinuousStates"
        | "fmi3GetNominalsOfContinuousStates" => i.vec(f, nx).0,
        "fmi3GetEventIndicators" => i.vec(f, nz).0,
        "fmi3GetNumberOfContinuousStates" | "fmi3GetNumberOfEventIndicators" => {
            let g: FNum = f!(i.fmu, f => FNum);
            let mut n = usize::MAX;
            let s = unsafe { g(i.c, &mut n) };
            if s == OK {
                let want = if f.contains("Continuous") { nx } else { nz };
                assert_eq!(n, want, "{}: {f}", i.fmu.id);
            }
            s
        }
        "fmi3GetDirectionalDerivative" | "fmi3GetAdjointDerivative" => {
            // d (first Float64 output) / d (first Float64 input).
            let g: FDer = f!(i.fmu, f => FDer);
            let pick = |c: &str| i.fmu.vars.iter().find(|v| v.2 == c).unwrap().1;
            let (z, u) = (pick("output"), pick("input"));
            let mut x = 0.0;
            unsafe { g(i.c, &z, 1, &u, 1, [1.0].as_ptr(), 1, &mut x, 1) }
        }
        "fmi3GetFloat64" => {
            let g: FGetF64 = f!(i.fmu, f => FGetF64);
            let vr = i.fmu.vars.iter().find(|v| v.2 == "output").unwrap().1;
            let mut x = 0.0;
            unsafe { g(i.c, &vr, 1, &mut x, 1) }
        }
        "fmi3GetFMUState" => {
            let g: FState = f!(i.fmu, f => FState);
            let mut s = null_mut();
            unsafe { g(i.c, &mut s) }
        }
        "fmi3DoStep" => {
            type F = unsafe extern "C" fn(
                Inst,
                f64,
                f64,
                u8,
                *mut bool,
                *mut bool,
                *mut bool,
                *mut f64,
            ) -> i32;
            let g: F = f!(i.fmu, f => F);
            let (mut a, mut b, mut c, mut d) = (false, false, false, 0.0);
            unsafe { g(i.c, 0.0, 1e-3, 0, &mut a, &mut b, &mut c, &mut d) }
        }
        _ => i.call0(f),
    }
}

/// The FMI 3.0 Model Exchange of one FMU for the runner of tests/common/callorder.
struct Me3(&'static Fmu3);

impl Me3 {
    fn new(id: &'static str) -> Me3 {
        Me3(Box::leak(Box::new(load(id))))
    }
}

impl Harness for Me3 {
    type State = St;
    type Inst = I<'static>;
    type Arg = ();
    type Ctx = fuzz::Time;

    fn id(&self) -> &str {
        self.0.id
    }
    fn table(&self) -> &'static callorder::Table<St> {
        &TABLE
    }
    fn reach(&self, st: St) -> I<'static> {
        let i = I::me(self.0);
        reach(&i, st);
        i
    }
    fn call(&self, i: &mut I<'static>, f: &str, _: ()) -> i32 {
        call(i, f)
    }
    fn probe(&self, i: &I<'static>) -> Option<St> {
        probe(i)
    }
    fn log(&self, i: &I<'static>) -> Vec<(i32, String)> {
        i.sink
            .take()
            .into_iter()
            .map(|m| (m.status, m.text))
            .collect()
    }
    fn fuzz_call(
        &self,
        i: &mut I<'static>,
        f: &str,
        _: St,
        rng: &mut Rng,
        t: &mut fuzz::Time,
    ) -> (i32, Option<St>) {
        (fuzz::call(i, f, rng, t), None)
    }
}

#[test]
fn call_order_matrix() {
    let cells = callorder::matrix(ME_FMUS.map(Me3::new));
    assert_eq!(
        cells,
        ME_FMUS.len() * TABLE.rows().len() * TABLE.columns.len()
    );
}

#[test]
fn illegal_calls_in_a_row_leave_the_state() {
    for id in ME_FMUS {
        let calls = callorder::illegal_in_a_row(&Me3::new(id));
        println!("{id}: {calls} illegal calls in a row");
    }
}

/// The Model Exchange functions on a co-simulation instance: illegal in every state it reaches.
#[test]
fn me_functions_refuse_co_simulation_instances() {
    type FInstCS = unsafe extern "C" fn(
        *const c_char,
        *const c_char,
        *const c_char,
        u8,
        u8,
        u8,
        u8,
        *const u32,
        usize,
        *mut c_void,
        Option<Logger3>,
        *const c_void,
    ) -> Inst;
    for id in ME_FMUS {
        let fmu = load(id);
        for stage in 0..3 {
            let sink = Box::<Sink>::default();
            let make: FInstCS = f!(fmu, "fmi3InstantiateCoSimulation" => FInstCS);
            let (name, token) = (
                CString::new("cs").unwrap(),
                CString::new(fmu.token.clone()).unwrap(),
            );
            let env = &*sink as *const Sink as *mut c_void;
            let c = unsafe {
                make(
                    name.as_ptr(),
                    token.as_ptr(),
                    null(),
                    0,
                    1,
                    0,
                    0,
                    null(),
                    0,
                    env,
                    Some(logger),
                    null(),
                )
            };
            let i = I { fmu: &fmu, c, sink };
            if stage >= 1 {
                assert_eq!(i.init(), OK);
            }
            if stage == 2 {
                assert_eq!(i.call0("fmi3ExitInitializationMode"), OK);
            }
            for f in [
                "fmi3GetContinuousStates",
                "fmi3GetContinuousStateDerivatives",
                "fmi3GetEventIndicators",
                "fmi3GetNominalsOfContinuousStates",
                "fmi3GetNumberOfContinuousStates",
                "fmi3EnterContinuousTimeMode",
                "fmi3UpdateDiscreteStates",
                "fmi3SetTime",
            ] {
                i.sink.clear();
                assert_eq!(call(&i, f), ERROR, "{id}: {f} at stage {stage}");
                assert!(i.last_msg().contains("Illegal call sequence"), "{id}: {f}");
            }
        }
    }
}

#[test]
fn co_simulation_only_fmus_refuse_model_exchange() {
    for id in ["delay_pid", "motor_disc_rig"] {
        let fmu = load(id);
        assert_eq!((fmu.nx, fmu.nz), (0, 0));
        let sink = Box::<Sink>::default();
        assert!(instantiate_me(&fmu, &sink).is_null(), "{id}");
        let m = sink.take();
        assert!(
            m.iter().any(|m| m
                .text
                .contains("fmi3InstantiateModelExchange: not supported")),
            "{id}: {m:?}"
        );
    }
}

#[test]
fn fmu_states_work_in_continuous_time_mode() {
    for id in ME_FMUS {
        let fmu = load(id);
        let i = I::me(&fmu);
        i.start();
        assert_eq!(i.set_time(0.1), OK);
        let (_, x0) = i.vec("fmi3GetContinuousStates", fmu.nx);
        let (_, d0) = i.vec("fmi3GetContinuousStateDerivatives", fmu.nx);
        let get: FState = f!(fmu, "fmi3GetFMUState" => FState);
        let set: FSetState = f!(fmu, "fmi3SetFMUState" => FSetState);
        let mut s = null_mut();
        assert_eq!(unsafe { get(i.c, &mut s) }, OK);
        let x1: Vec<f64> = x0.iter().map(|v| v * 1.01).collect();
        assert_eq!(i.set_time(0.2), OK);
        assert_eq!(i.set_x(&x1), OK);
        assert_eq!(i.vec("fmi3GetContinuousStates", fmu.nx).1, x1, "{id}");
        assert_eq!(unsafe { set(i.c, s) }, OK);
        assert_eq!(probe(&i), Some(Ct));
        let (_, x) = i.vec("fmi3GetContinuousStates", fmu.nx);
        let (_, d) = i.vec("fmi3GetContinuousStateDerivatives", fmu.nx);
        assert_eq!((x, d), (x0, d0), "{id}");
        // Serialized and restored into a fresh ME instance.
        type FSize = unsafe extern "C" fn(Inst, *mut c_void, *mut usize) -> i32;
        type FSer = unsafe extern "C" fn(Inst, *mut c_void, *mut u8, usize) -> i32;
        type FDe = unsafe extern "C" fn(Inst, *const u8, usize, *mut *mut c_void) -> i32;
        let (size, ser, de): (FSize, FSer, FDe) = (
            f!(fmu, "fmi3SerializedFMUStateSize" => FSize),
            f!(fmu, "fmi3SerializeFMUState" => FSer),
            f!(fmu, "fmi3DeserializeFMUState" => FDe),
        );
        let mut n = 0;
        assert_eq!(unsafe { size(i.c, s, &mut n) }, OK);
        let mut blob = vec![0u8; n];
        assert_eq!(unsafe { ser(i.c, s, blob.as_mut_ptr(), n) }, OK);
        let j = I::me(&fmu);
        let mut s2 = null_mut();
        assert_eq!(unsafe { de(j.c, blob.as_ptr(), n, &mut s2) }, OK);
        assert_eq!(unsafe { set(j.c, s2) }, OK);
        assert_eq!(probe(&j), Some(Ct));
        assert_eq!(
            j.vec("fmi3GetContinuousStateDerivatives", fmu.nx).1,
            i.vec("fmi3GetContinuousStateDerivatives", fmu.nx).1
        );
    }
}

#[test]
fn the_pendulum_topple_terminates_the_simulation() {
    let fmu = load("pendulum");
    let i = I::me(&fmu);
    i.start();
    let (_, z) = i.vec("fmi3GetEventIndicators", 1);
    assert!(z[0] > 0.0);
    let topple = i.get("topple_angle");
    assert_eq!(i.set_time(1.0), OK);
    assert_eq!(i.set_x(&[topple + 1e-3, 0.5]), OK);
    let (_, z) = i.vec("fmi3GetEventIndicators", 1);
    assert!(z[0] < 0.0, "{z:?}");
    assert_eq!(i.call0("fmi3EnterEventMode"), OK);
    i.sink.clear();
    assert_eq!(i.update(), (OK, true));
    assert!(i
        .sink
        .take()
        .iter()
        .any(|m| m.text.contains("simulation terminated at t = 1")));
    type FGetB = unsafe extern "C" fn(Inst, *const u32, usize, *mut u8, usize) -> i32;
    let g: FGetB = f!(fmu, "fmi3GetBoolean" => FGetB);
    let root = capi::root().join("modelDescription/fmi3/pendulum.xml");
    let xml = std::fs::read_to_string(root).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let vr: u32 = doc
        .descendants()
        .find(|n| n.attribute("name") == Some("toppled"))
        .and_then(|n| n.attribute("valueReference"))
        .unwrap()
        .parse()
        .unwrap();
    let mut b = 0u8;
    assert_eq!(unsafe { g(i.c, &vr, 1, &mut b, 1) }, OK);
    assert_eq!(b, 1);
    assert_eq!(i.call0("fmi3Terminate"), OK);
    assert_eq!(probe(&i), Some(Terminated));
}

/// The derivatives and event indicators against FMI 2.0 Model Exchange.
#[path = "fmi3_me/fmi2.rs"]
mod fmi2;

/// The fuzz.
#[path = "fmi3_me/fuzz.rs"]
mod fuzz;

/// fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative against FMI 2.0's directional
/// derivative and each other.
#[path = "fmi3_me/derivatives.rs"]
mod derivatives;
