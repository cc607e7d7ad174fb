//! The FMI 3.0 C API of the packaged FMI 3.0 FMUs (`target/fmu/fmi3/<id>.fmu`), called directly
//! through `libloading`: the call-order matrix of the FMI 3.0 co-simulation state table, the set
//! rules and messages (the same as FMI 2.0's), FMU states (get/set and serialization round
//! trips continue bit-identically), the variable dependencies against the ModelStructure, the
//! pendulum's topple (terminateSimulation), threads, a random-call fuzz (`FMI3_FUZZ_CALLS` calls
//! per FMU, default 10 000), and the traces of the default experiment through FMI 3.0 against
//! those through FMI 2.0 of the same binary, bit for bit.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    non_snake_case
)]

#[path = "common/callorder/mod.rs"]
mod callorder;
mod capi;

use callorder::{ERROR, OK, WARNING};
use capi::Rng;
use std::ffi::{c_void, CStr, CString};
use std::io::Read;
use std::os::raw::c_char;
use std::path::PathBuf;
use std::ptr::{null, null_mut};
use std::sync::Mutex;

type Inst = *mut c_void;

/// The FMI 3.0 platform folder and binary extension this test loads (the `capi_tests` crate runs
/// it under Wine against the Windows binaries).
#[cfg(windows)]
const BINARY: (&str, &str) = ("x86_64-windows", "dll");
#[cfg(not(windows))]
const BINARY: (&str, &str) = ("x86_64-linux", "so");
type Logger = unsafe extern "C" fn(*mut c_void, i32, *const c_char, *const c_char);

/// The log of one instance (its instanceEnvironment points to it).
#[derive(Default)]
struct Sink(Mutex<Vec<(i32, String)>>);

unsafe extern "C" fn logger(
    env: *mut c_void,
    status: i32,
    _cat: *const c_char,
    msg: *const c_char,
) {
    let sink = unsafe { &*(env as *const Sink) };
    let text = unsafe { CStr::from_ptr(msg) }
        .to_string_lossy()
        .into_owned();
    sink.0.lock().unwrap().push((status, text));
}

struct Var {
    name: String,
    vr: u32,
    ty: String,
    causality: String,
    start: Option<f64>,
}

/// A loaded FMI 3.0 FMU.
struct Fmu {
    id: String,
    lib: &'static libloading::Library,
    token: String,
    vars: Vec<Var>,
    xml: String,
}

/// A folder of its own for each binary loaded (a file being rewritten while another test has it
/// mapped would crash that test).
fn tmp_dir(what: &str, id: &str) -> PathBuf {
    static N: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let pid = std::process::id();
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("{what}-{pid}-{n}-{id}"))
}

fn load(id: &str) -> Fmu {
    let path = capi::root().join(format!("target/fmu/fmi3/{id}.fmu"));
    assert!(
        path.exists(),
        "{} missing: run `cargo xtask package`",
        path.display()
    );
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap();
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    let mut so = Vec::new();
    let (platform, ext) = BINARY;
    zip.by_name(&format!("binaries/{platform}/{id}.{ext}"))
        .unwrap()
        .read_to_end(&mut so)
        .unwrap();
    let dir = tmp_dir("fmi3", id);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{id}.{ext}"));
    std::fs::write(&file, &so).unwrap();
    let lib: &'static libloading::Library = Box::leak(Box::new(
        unsafe { libloading::Library::new(&file) }.unwrap(),
    ));
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let root = doc.root_element();
    let token = root.attribute("instantiationToken").unwrap().to_string();
    let vars = root
        .descendants()
        .find(|n| n.has_tag_name("ModelVariables"))
        .unwrap()
        .children()
        .filter(|n| n.is_element())
        .map(|n| Var {
            name: n.attribute("name").unwrap().into(),
            vr: n.attribute("valueReference").unwrap().parse().unwrap(),
            ty: n.tag_name().name().into(),
            causality: n.attribute("causality").unwrap_or("local").into(),
            start: n.attribute("start").and_then(|s| s.parse().ok()),
        })
        .collect();
    Fmu {
        id: id.to_string(),
        lib,
        token,
        vars,
        xml,
    }
}

/// `lib.get::<F>(name)` as a plain function pointer.
macro_rules! f {
    ($fmu:expr, $name:literal : $t:ty) => {
        *unsafe { $fmu.lib.get::<$t>(concat!($name, "\0").as_bytes()) }.unwrap()
    };
}

type F0 = unsafe extern "C" fn(Inst) -> i32;
type FGetF64 = unsafe extern "C" fn(Inst, *const u32, usize, *mut f64, usize) -> i32;
type FSetF64 = unsafe extern "C" fn(Inst, *const u32, usize, *const f64, usize) -> i32;
type FSetBool = unsafe extern "C" fn(Inst, *const u32, usize, *const u8, usize) -> i32;
type FState = unsafe extern "C" fn(Inst, *mut *mut c_void) -> i32;
type FSetState = unsafe extern "C" fn(Inst, *mut c_void) -> i32;
type FDoStep =
    unsafe extern "C" fn(Inst, f64, f64, u8, *mut bool, *mut bool, *mut bool, *mut f64) -> i32;

/// One instance with its log.
struct I<'a> {
    fmu: &'a Fmu,
    c: Inst,
    sink: Box<Sink>,
}

impl<'a> I<'a> {
    fn new(fmu: &'a Fmu) -> Self {
        type FInst = unsafe extern "C" fn(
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
            Option<Logger>,
            *const c_void,
        ) -> Inst;
        let inst: FInst = f!(fmu, "fmi3InstantiateCoSimulation": FInst);
        let sink = Box::<Sink>::default();
        let (name, token) = (
            CString::new("i").unwrap(),
            CString::new(fmu.token.clone()).unwrap(),
        );
        let env = &*sink as *const Sink as *mut c_void;
        let c = unsafe {
            inst(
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
        assert!(!c.is_null());
        I { fmu, c, sink }
    }
    fn call0(&self, name: &str) -> i32 {
        let n = CString::new(name).unwrap();
        let f: libloading::Symbol<F0> = unsafe { self.fmu.lib.get(n.as_bytes_with_nul()) }.unwrap();
        unsafe { f(self.c) }
    }
    fn init(&self, stop: Option<f64>) -> i32 {
        type F = unsafe extern "C" fn(Inst, u8, f64, f64, u8, f64) -> i32;
        let f: F = f!(self.fmu, "fmi3EnterInitializationMode": F);
        unsafe {
            f(
                self.c,
                0,
                0.0,
                0.0,
                u8::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }
    fn start(&self) {
        assert_eq!(self.init(None), OK);
        assert_eq!(
            self.call0("fmi3ExitInitializationMode"),
            OK,
            "{:?}",
            self.msgs()
        );
    }
    fn get(&self, vrs: &[u32]) -> (i32, Vec<f64>) {
        let f: FGetF64 = f!(self.fmu, "fmi3GetFloat64": FGetF64);
        let mut v = vec![0.0; vrs.len()];
        let s = unsafe { f(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) };
        (s, v)
    }
    fn set(&self, vr: u32, x: f64) -> i32 {
        let f: FSetF64 = f!(self.fmu, "fmi3SetFloat64": FSetF64);
        unsafe { f(self.c, &vr, 1, &x, 1) }
    }
    fn set_bool(&self, vr: u32, x: u8) -> i32 {
        let f: FSetBool = f!(self.fmu, "fmi3SetBoolean": FSetBool);
        unsafe { f(self.c, &vr, 1, &x, 1) }
    }
    /// doStep: (status, terminateSimulation, lastSuccessfulTime).
    fn step(&self, t: f64, h: f64) -> (i32, bool, f64) {
        let f: FDoStep = f!(self.fmu, "fmi3DoStep": FDoStep);
        let (mut e, mut term, mut early, mut last) = (true, false, true, f64::NAN);
        let s = unsafe { f(self.c, t, h, 0, &mut e, &mut term, &mut early, &mut last) };
        if s <= 1 {
            assert!(!e && !early);
        }
        (s, term, last)
    }
    fn msgs(&self) -> Vec<(i32, String)> {
        std::mem::take(&mut *self.sink.0.lock().unwrap())
    }
    /// The last message other than logAll's "fmi3Xxx -> status" line.
    fn last_msg(&self) -> String {
        let msgs = self.msgs();
        let m = msgs.iter().rev().find(|m| !m.1.contains(" -> fmi3"));
        m.map(|m| m.1.clone()).unwrap_or_default()
    }
}

impl Drop for I<'_> {
    fn drop(&mut self) {
        type F = unsafe extern "C" fn(Inst);
        let f: F = f!(self.fmu, "fmi3FreeInstance": F);
        unsafe { f(self.c) }
    }
}

fn ids() -> Vec<&'static str> {
    hill_fmus::ids().collect()
}

fn outputs(fmu: &Fmu) -> Vec<u32> {
    fmu.vars
        .iter()
        .filter(|v| v.causality == "output" && v.ty == "Float64")
        .map(|v| v.vr)
        .collect()
}

/// The FMI 3.0 co-simulation side of the runner of tests/common/callorder.
#[path = "fmi3_api/callorder.rs"]
mod cs3;

/// Every function of the FMI 3.0 co-simulation table (tests/common/callorder/fmi3_cs.rs) in
/// every state, for every FMU.
#[test]
fn call_order_matrix() {
    let cells = cs3::matrix();
    println!("call-order cells checked: {cells}");
}

#[test]
fn illegal_calls_in_a_row_leave_the_state() {
    for id in ids() {
        let calls = callorder::illegal_in_a_row(&cs3::Cs3::new(id));
        println!("{id}: {calls} illegal calls in a row");
    }
}

#[test]
fn bad_values_have_the_fmi2_rules_and_messages() {
    let fmu = load("contractile_element");
    let vr = |n: &str| fmu.vars.iter().find(|v| v.name == n).unwrap().vr;
    let i = I::new(&fmu);
    assert_eq!(i.set(vr("activation"), f64::NAN), ERROR);
    assert_eq!(
        i.last_msg(),
        "fmi3SetFloat64: activation (vr 0) = NaN is not finite."
    );
    let i = I::new(&fmu);
    assert_eq!(i.set(vr("activation"), 1.5), ERROR);
    assert_eq!(
        i.last_msg(),
        "fmi3SetFloat64: activation (vr 0) = 1.5 is outside its range [0, 1]."
    );
    let i = I::new(&fmu);
    assert_eq!(i.set(vr("se_mode"), 1.0), ERROR);
    assert_eq!(
        i.last_msg(),
        "fmi3SetFloat64: value reference 18 is se_mode, a Int32 variable, not a Float64 one."
    );
    let i = I::new(&fmu);
    assert_eq!(i.set_bool(vr("clamped"), 2), ERROR);
    assert_eq!(
        i.last_msg(),
        "fmi3SetBoolean: clamped (vr 19) = 2 is neither fmi3True (1) nor fmi3False (0)."
    );
    let i = I::new(&fmu);
    i.start();
    assert_eq!(i.set(vr("k_SE"), 1.0), ERROR);
    assert!(i
        .last_msg()
        .contains("is a fixed parameter and cannot be set after initialization"));
    // A type the FMU has none of names the value reference.
    let i = I::new(&fmu);
    i.start();
    type F = unsafe extern "C" fn(Inst, *const u32, usize, *mut f32, usize) -> i32;
    let get32: F = f!(fmu, "fmi3GetFloat32": F);
    let (r, mut x) = (2u32, 0f32);
    assert_eq!(unsafe { get32(i.c, &r, 1, &mut x, 1) }, ERROR);
    assert_eq!(
        i.last_msg(),
        "fmi3GetFloat32: value reference 2 is F_CE, a Float64 variable, not a Float32 one (contractile_element has no Float32 variables)."
    );
    // After fmi3Error only fmi3SetFMUState, fmi3Reset and fmi3FreeInstance remain.
    assert_eq!(i.get(&[2]).0, ERROR);
    assert_eq!(i.call0("fmi3Reset"), OK);
    i.start();
    assert_eq!(i.get(&[2]).0, OK);
}

/// Steps `n` of size `h` from `t`, the outputs after each.
fn run(i: &I, t: f64, h: f64, n: usize) -> Vec<Vec<u64>> {
    let outs = outputs(i.fmu);
    (0..n)
        .map(|k| {
            let (s, term, _) = i.step(t + k as f64 * h, h);
            assert!(s <= 1 && !term, "{:?}", i.msgs());
            i.get(&outs).1.iter().map(|x| x.to_bits()).collect()
        })
        .collect()
}

#[test]
fn fmu_states_round_trip_bit_identically() {
    type FSize = unsafe extern "C" fn(Inst, *mut c_void, *mut usize) -> i32;
    type FSer = unsafe extern "C" fn(Inst, *mut c_void, *mut u8, usize) -> i32;
    type FDe = unsafe extern "C" fn(Inst, *const u8, usize, *mut *mut c_void) -> i32;
    for id in ids() {
        let fmu = load(id);
        let (get_s, set_s, free_s): (FState, FSetState, FState) = (
            f!(fmu, "fmi3GetFMUState": FState),
            f!(fmu, "fmi3SetFMUState": FSetState),
            f!(fmu, "fmi3FreeFMUState": FState),
        );
        let (size, ser, de): (FSize, FSer, FDe) = (
            f!(fmu, "fmi3SerializedFMUStateSize": FSize),
            f!(fmu, "fmi3SerializeFMUState": FSer),
            f!(fmu, "fmi3DeserializeFMUState": FDe),
        );
        let h = 1e-3;
        let a = I::new(&fmu);
        a.start();
        run(&a, 0.0, h, 50);
        let mut st = null_mut();
        assert_eq!(unsafe { get_s(a.c, &mut st) }, OK);
        let first = run(&a, 50.0 * h, h, 50);
        assert_eq!(unsafe { set_s(a.c, st) }, OK);
        assert_eq!(run(&a, 50.0 * h, h, 50), first, "{id}: set state");
        let mut n = 0;
        assert_eq!(unsafe { size(a.c, st, &mut n) }, OK);
        let mut buf = vec![0u8; n];
        assert_eq!(unsafe { ser(a.c, st, buf.as_mut_ptr(), n) }, OK);
        let b = I::new(&fmu);
        let mut st_b = null_mut();
        assert_eq!(
            unsafe { de(b.c, buf.as_ptr(), n, &mut st_b) },
            OK,
            "{:?}",
            b.msgs()
        );
        assert_eq!(unsafe { set_s(b.c, st_b) }, OK);
        assert_eq!(run(&b, 50.0 * h, h, 50), first, "{id}: deserialized state");
        // A corrupt blob is refused.
        buf[n / 2] ^= 0xff;
        let mut st_c = null_mut();
        assert_eq!(unsafe { de(b.c, buf.as_ptr(), n, &mut st_c) }, ERROR);
        assert_eq!(unsafe { free_s(a.c, &mut st) }, OK);
        assert!(st.is_null());
    }
}

#[test]
fn variable_dependencies_are_the_model_structure() {
    type FN = unsafe extern "C" fn(Inst, u32, *mut usize) -> i32;
    type FD =
        unsafe extern "C" fn(Inst, u32, *mut usize, *mut u32, *mut usize, *mut i32, usize) -> i32;
    for id in ids() {
        let fmu = load(id);
        let (num, deps): (FN, FD) = (
            f!(fmu, "fmi3GetNumberOfVariableDependencies": FN),
            f!(fmu, "fmi3GetVariableDependencies": FD),
        );
        let doc = roxmltree::Document::parse(&fmu.xml).unwrap();
        let i = I::new(&fmu);
        i.start();
        for o in doc.descendants().filter(|n| n.has_tag_name("Output")) {
            let vr: u32 = o.attribute("valueReference").unwrap().parse().unwrap();
            let want: Vec<u32> = o
                .attribute("dependencies")
                .unwrap()
                .split_whitespace()
                .map(|s| s.parse().unwrap())
                .collect();
            let mut n = 0;
            assert_eq!(unsafe { num(i.c, vr, &mut n) }, OK);
            assert_eq!(n, want.len());
            let (mut ed, mut ind, mut ei, mut k) = (vec![9; n], vec![0; n], vec![9; n], vec![0; n]);
            let s = unsafe {
                deps(
                    i.c,
                    vr,
                    ed.as_mut_ptr(),
                    ind.as_mut_ptr(),
                    ei.as_mut_ptr(),
                    k.as_mut_ptr(),
                    n,
                )
            };
            assert_eq!(s, OK, "{id}");
            assert_eq!(ind, want, "{id} vr {vr}");
            assert!(ed.iter().chain(&ei).all(|&e| e == 0));
            assert!(k.iter().all(|&k| k == 2 || k == 5), "{k:?}");
        }
    }
}

#[test]
fn the_pendulum_topple_sets_terminate_simulation() {
    let fmu = load("pendulum");
    let vr = |n: &str| fmu.vars.iter().find(|v| v.name == n).map(|v| v.vr);
    let i = I::new(&fmu);
    // A large initial lean and no torque: it falls.
    assert_eq!(i.set(vr("theta_start").unwrap(), 0.3), OK, "{:?}", i.msgs());
    i.start();
    let h = 1e-3;
    let mut t = 0.0;
    let (term_t, last) = loop {
        let (s, term, last) = i.step(t, h);
        assert!(s <= 1, "{:?}", i.msgs());
        t += h;
        if term {
            break (t, last);
        }
        assert!(t < 60.0, "no topple");
    };
    assert_eq!(last.to_bits(), term_t.to_bits());
    assert!(i
        .msgs()
        .iter()
        .any(|m| m.1.contains("simulation terminated")));
    // The outputs of that step can be read; the next step is refused.
    assert_eq!(i.get(&[vr("theta").unwrap()]).0, OK);
    assert_eq!(i.step(t, h).0, ERROR);
    assert!(i.last_msg().contains("terminateSimulation"));
    assert_eq!(i.call0("fmi3Reset"), OK);
}

#[test]
fn instances_in_threads_give_the_same_traces() {
    for id in ids() {
        let fmu = load(id);
        let one = {
            let i = I::new(&fmu);
            i.start();
            run(&i, 0.0, 1e-3, 200)
        };
        std::thread::scope(|s| {
            let hs: Vec<_> = (0..4)
                .map(|_| {
                    s.spawn(|| {
                        let i = I::new(&fmu);
                        i.start();
                        run(&i, 0.0, 1e-3, 200)
                    })
                })
                .collect();
            for h in hs {
                assert_eq!(h.join().unwrap(), one, "{id}");
            }
        });
    }
}

/// The default experiment through the FMI 2.0 functions of the FMI 2.0 FMU's binary and through
/// the FMI 3.0 functions of the FMI 3.0 FMU's: every output, bit for bit.
#[test]
fn fmi3_traces_equal_fmi2_traces() {
    for id in ids() {
        let fmu = load(id);
        let i = I::new(&fmu);
        i.start();
        let three = run(&i, 0.0, 1e-3, 500);
        let c2 = capi2::trace(id, &outputs(&fmu), 500);
        assert_eq!(three, c2, "{id}");
    }
}

/// The FMI 2.0 side of [`fmi3_traces_equal_fmi2_traces`].
#[path = "fmi3_api/fmi2.rs"]
mod capi2;

/// Random calls of the FMI 3.0 co-simulation functions of the table: any order, any state,
/// random and bad arguments (null pointers, foreign value references, non-finite and
/// out-of-range values, wrong sizes, FMU states restored; `FMI3_FUZZ_CALLS` calls per FMU, default
/// 10 000). Nothing may crash or return fmi3Fatal; an illegal call must say so; the state after
/// each call is the table's.
#[test]
fn fuzz() {
    let calls = callorder::Fuzz::calls_from_env("FMI3_FUZZ_CALLS", 10_000);
    let mut statuses = [0u64; 5];
    for id in ids() {
        let cfg = callorder::Fuzz {
            calls,
            seed: 0x9e37_79b9_7f4a_7c15u64 ^ u64::from(crc32fast::hash(id.as_bytes())),
            weights: &[
                ("fmi3DoStep", 6.0),
                ("fmi3GetFloat64", 2.0),
                ("fmi3SetFloat64", 2.0),
                ("fmi3Reset", 0.5),
            ],
            fresh: 0.01,
            // Out of the error state now and then, to get deep into the runs.
            leave_error: Some(("fmi3Reset", 0.3)),
        };
        let counts = callorder::fuzz(&cs3::Cs3::new(id), &cfg);
        for (a, b) in statuses.iter_mut().zip(counts) {
            *a += b;
        }
    }
    let total: u64 = statuses.iter().sum();
    println!("fmi3 fuzz: {total} calls over {} FMUs, statuses OK/Warning/Discard/Error/Fatal = {statuses:?}", ids().len());
    assert_eq!(total, (calls * ids().len()) as u64);
}
