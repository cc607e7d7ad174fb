//! Model Exchange call order and fuzzing through the C ABI (tests/capi), for the FMUs that offer
//! Model Exchange (contractile_element, muscle, pendulum).
//!
//! The EXPECTED table is written out by hand from the FMI 2.0.x standard, section 3.2.3 (the
//! table of the functions allowed per state of Model Exchange), not derived from fmi_export's
//! masks. Each function is called with valid arguments on a fresh ME instance driven into each
//! state; the state afterwards is read from the outside ([`probe`]: the message of a call that is
//! illegal everywhere names the state) and compared with the standard's next state. `-`: the call
//! must return fmi2Error with "Illegal call sequence" and leave the state; `x`, `7` (debugging
//! only), `2`/`3`/`4`/`5` (per variable: outputs and states; inputs and exact parameters;
//! inputs and tunable parameters; continuous inputs): it must succeed. As for co-simulation
//! (tests/conformance_matrix.rs) the layer is lenient with an input set in `instantiated`.
//!
//! The fuzz test then makes random calls of the ME functions and the functions both interfaces
//! share (at least 10^4 per FMU, or HILL_FUZZ_CALLS), with random arguments (null pointers, wrong
//! lengths, non-finite values), and checks each status against a model of the state machine.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod capi;

use capi::*;
use fmi_export::ffi::*;
use std::ffi::CString;
use std::os::raw::c_void;
use std::ptr::null_mut;

const ME_FMUS: [&str; 3] = ["contractile_element", "muscle", "pendulum"];

/// The Model Exchange functions of a loaded binary.
struct MeApi {
    enter_event_mode: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    new_discrete_states: unsafe extern "C" fn(fmi2Component, *mut fmi2EventInfo) -> fmi2Status,
    enter_ct_mode: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    completed_step: unsafe extern "C" fn(
        fmi2Component,
        fmi2Boolean,
        *mut fmi2Boolean,
        *mut fmi2Boolean,
    ) -> fmi2Status,
    set_time: unsafe extern "C" fn(fmi2Component, fmi2Real) -> fmi2Status,
    set_states: unsafe extern "C" fn(fmi2Component, *const fmi2Real, usize) -> fmi2Status,
    get_derivatives: unsafe extern "C" fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status,
    get_indicators: unsafe extern "C" fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status,
    get_states: unsafe extern "C" fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status,
    get_nominals: unsafe extern "C" fn(fmi2Component, *mut fmi2Real, usize) -> fmi2Status,
}

fn me_api(fmu: &Fmu) -> MeApi {
    macro_rules! sym {
        ($n:literal) => {
            unsafe { *fmu.lib.get(concat!($n, "\0").as_bytes()).expect($n) }
        };
    }
    MeApi {
        enter_event_mode: sym!("fmi2EnterEventMode"),
        new_discrete_states: sym!("fmi2NewDiscreteStates"),
        enter_ct_mode: sym!("fmi2EnterContinuousTimeMode"),
        completed_step: sym!("fmi2CompletedIntegratorStep"),
        set_time: sym!("fmi2SetTime"),
        set_states: sym!("fmi2SetContinuousStates"),
        get_derivatives: sym!("fmi2GetDerivatives"),
        get_indicators: sym!("fmi2GetEventIndicators"),
        get_states: sym!("fmi2GetContinuousStates"),
        get_nominals: sym!("fmi2GetNominalsOfContinuousStates"),
    }
}

/// The numbers of states and event indicators in the modelDescription.
fn sizes(fmu: &Fmu) -> (usize, usize) {
    let xml =
        std::fs::read_to_string(root().join(format!("modelDescription/{}.xml", fmu.id))).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let nx = doc
        .descendants()
        .find(|n| n.has_tag_name("Derivatives"))
        .map_or(0, |d| {
            d.children().filter(|c| c.has_tag_name("Unknown")).count()
        });
    let ni = doc
        .root_element()
        .attribute("numberOfEventIndicators")
        .unwrap()
        .parse()
        .unwrap();
    (nx, ni)
}

/// A Model Exchange instance (fmuType fmi2ModelExchange).
fn instantiate(fmu: &'static Fmu) -> Inst {
    let sink = Box::new(Sink::default());
    let cb = Callbacks {
        logger: Some(logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        env: &*sink as *const Sink as *mut c_void,
    };
    let name = CString::new("me").unwrap();
    let guid = CString::new(fmu.guid.as_str()).unwrap();
    let c = unsafe {
        (fmu.api.fmi2Instantiate)(
            name.as_ptr(),
            fmi2ModelExchange,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            fmi2False,
            fmi2True,
        )
    };
    assert!(!c.is_null(), "{}: {:?}", fmu.id, sink.take());
    Inst::adopt(fmu, c, sink)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum St {
    Instantiated,
    Init,
    Event,
    Ct,
    Terminated,
    Error,
}
use St::*;

const STATES: [St; 6] = [Instantiated, Init, Event, Ct, Terminated, Error];

/// FMI 2.0.x section 3.2.3. Columns: instantiated, initializationMode, eventMode,
/// continuousTimeMode, terminated, error.
#[rustfmt::skip]
const TABLE: &[(&str, [&str; 6])] = &[
    //                                       inst init evnt cont term err
    ("fmi2SetDebugLogging",                ["x", "x", "x", "x", "x", "x"]),
    ("fmi2SetupExperiment",                ["x", "-", "-", "-", "-", "-"]),
    ("fmi2EnterInitializationMode",        ["x", "-", "-", "-", "-", "-"]),
    ("fmi2ExitInitializationMode",         ["-", "x", "-", "-", "-", "-"]),
    ("fmi2Terminate",                      ["-", "-", "x", "x", "-", "-"]),
    ("fmi2Reset",                          ["x", "x", "x", "x", "x", "x"]),
    ("fmi2GetReal",                        ["-", "2", "x", "x", "x", "7"]),
    ("fmi2SetReal",                        ["1", "3", "4", "5", "-", "-"]),
    ("fmi2GetFMUstate",                    ["x", "x", "x", "x", "x", "7"]),
    ("fmi2EnterEventMode",                 ["-", "-", "x", "x", "-", "-"]),
    ("fmi2NewDiscreteStates",              ["-", "-", "x", "-", "-", "-"]),
    ("fmi2EnterContinuousTimeMode",        ["-", "-", "x", "-", "-", "-"]),
    ("fmi2CompletedIntegratorStep",        ["-", "-", "-", "x", "-", "-"]),
    ("fmi2SetTime",                        ["-", "-", "x", "x", "-", "-"]),
    ("fmi2SetContinuousStates",            ["-", "-", "-", "x", "-", "-"]),
    ("fmi2GetEventIndicators",             ["-", "x", "x", "x", "x", "7"]),
    ("fmi2GetContinuousStates",            ["-", "x", "x", "x", "x", "7"]),
    ("fmi2GetDerivatives",                 ["-", "-", "x", "x", "x", "7"]),
    ("fmi2GetNominalsOfContinuousStates",  ["x", "-", "x", "x", "x", "7"]),
    ("fmi2DoStep",                         ["-", "-", "-", "-", "-", "-"]),
];

/// The standard's state after an allowed call of `f` in `st`.
fn next(f: &str, st: St) -> St {
    match f {
        "fmi2EnterInitializationMode" => Init,
        "fmi2ExitInitializationMode" => Event,
        "fmi2Terminate" => Terminated,
        "fmi2Reset" => Instantiated,
        "fmi2EnterEventMode" => Event,
        "fmi2EnterContinuousTimeMode" => Ct,
        _ => st,
    }
}

/// The state of the instance, from the message of fmi2CancelStep (illegal in every state).
fn probe(i: &Inst) -> St {
    i.sink.clear();
    let s = unsafe { (i.api().fmi2CancelStep)(i.c) };
    assert_eq!(s, fmi2Error);
    let msgs = i.sink.take();
    let text = &msgs.last().expect("a message").text;
    for (name, st) in [
        ("state instantiated", Instantiated),
        ("state initializationMode", Init),
        ("state eventMode", Event),
        ("state continuousTimeMode", Ct),
        ("state terminated", Terminated),
        ("state error", Error),
    ] {
        if text.contains(&format!("{name})")) {
            return st;
        }
    }
    panic!("{}: no state in {text:?}", i.fmu.id)
}

/// A fresh ME instance in state `st`.
fn reach(fmu: &'static Fmu, st: St) -> Inst {
    let i = instantiate(fmu);
    let me = me_api(fmu);
    if st == Instantiated {
        return i;
    }
    assert_eq!(i.setup(0.0), fmi2OK);
    assert_eq!(i.enter_init(), fmi2OK);
    if st == Init {
        return i;
    }
    assert_eq!(i.exit_init(), fmi2OK, "{:?}", i.sink.take());
    match st {
        Event => {}
        Ct => assert_eq!(unsafe { (me.enter_ct_mode)(i.c) }, fmi2OK),
        Terminated => assert_eq!(i.terminate(), fmi2OK),
        Error => {
            let input = i.fmu.vars_where(Ty::Real, "input")[0];
            assert_eq!(i.set_real(&[input.vr], &[f64::NAN]), fmi2Error);
        }
        _ => unreachable!(),
    }
    assert_eq!(probe(&i), st);
    i
}

/// Call `f` with valid arguments; the status.
fn call(i: &Inst, f: &str, me: &MeApi, (nx, ni): (usize, usize)) -> fmi2Status {
    let c = i.c;
    let mut x = vec![0.0; nx.max(ni).max(1)];
    let input = i.fmu.vars_where(Ty::Real, "input")[0];
    let output = i.fmu.vars_where(Ty::Real, "output")[0];
    unsafe {
        match f {
            "fmi2SetDebugLogging" => {
                (i.api().fmi2SetDebugLogging)(c, fmi2True, 0, std::ptr::null())
            }
            "fmi2SetupExperiment" => i.setup(0.0),
            "fmi2EnterInitializationMode" => i.enter_init(),
            "fmi2ExitInitializationMode" => i.exit_init(),
            "fmi2Terminate" => i.terminate(),
            "fmi2Reset" => (i.api().fmi2Reset)(c),
            "fmi2GetReal" => i.get_real(&[output.vr], &mut x[..1]),
            "fmi2SetReal" => i.set_real(&[input.vr], &[input.start.unwrap_or(0.0)]),
            "fmi2GetFMUstate" => {
                let mut s = null_mut();
                (i.api().fmi2GetFMUstate)(c, &mut s)
            }
            "fmi2EnterEventMode" => (me.enter_event_mode)(c),
            "fmi2NewDiscreteStates" => {
                let mut e = fmi2EventInfo::default();
                (me.new_discrete_states)(c, &mut e)
            }
            "fmi2EnterContinuousTimeMode" => (me.enter_ct_mode)(c),
            "fmi2CompletedIntegratorStep" => {
                let (mut a, mut b) = (0, 0);
                (me.completed_step)(c, fmi2True, &mut a, &mut b)
            }
            "fmi2SetTime" => (me.set_time)(c, 0.0),
            "fmi2SetContinuousStates" => {
                // The states as they are.
                let mut s = vec![0.0; nx];
                let _ = (me.get_states)(c, s.as_mut_ptr(), nx);
                i.sink.clear();
                (me.set_states)(c, s.as_ptr(), nx)
            }
            "fmi2GetEventIndicators" => (me.get_indicators)(c, x.as_mut_ptr(), ni),
            "fmi2GetContinuousStates" => (me.get_states)(c, x.as_mut_ptr(), nx),
            "fmi2GetDerivatives" => (me.get_derivatives)(c, x.as_mut_ptr(), nx),
            "fmi2GetNominalsOfContinuousStates" => (me.get_nominals)(c, x.as_mut_ptr(), nx),
            "fmi2DoStep" => i.do_step(0.0, 1e-3),
            _ => panic!("{f}"),
        }
    }
}

#[test]
fn model_exchange_call_order_matrix() {
    let mut checked = 0;
    for id in ME_FMUS {
        let fmu = load(id);
        let me = me_api(fmu);
        let n = sizes(fmu);
        for &(f, row) in TABLE {
            for (k, &st) in STATES.iter().enumerate() {
                let i = reach(fmu, st);
                i.sink.clear();
                let s = call(&i, f, &me, n);
                let msgs = i.sink.take();
                let illegal = msgs
                    .iter()
                    .any(|m| m.text.contains("Illegal call sequence"));
                if row[k] == "-" {
                    assert!(
                        s == fmi2Error && illegal,
                        "{id}: {f} in {st:?}: {s} {msgs:?}"
                    );
                    assert_eq!(probe(&i), st, "{id}: {f} in {st:?} changed the state");
                } else {
                    assert!(s <= fmi2Warning, "{id}: {f} in {st:?}: {s} {msgs:?}");
                    assert_eq!(probe(&i), next(f, st), "{id}: {f} in {st:?}");
                }
                checked += 1;
            }
        }
    }
    eprintln!("{checked} (FMU, function, state) cells checked");
    assert_eq!(checked, ME_FMUS.len() * TABLE.len() * STATES.len());
}

/// fmi2ModelExchange is refused by the co-simulation-only FMUs, accepted by the others; a
/// serialized ME state is refused by a co-simulation instance and the other way round.
#[test]
fn instantiation_and_states_per_interface() {
    for id in fmus() {
        let fmu = load(id);
        let sink = Box::new(Sink::default());
        let cb = Callbacks {
            logger: Some(logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            env: &*sink as *const Sink as *mut c_void,
        };
        let guid = CString::new(fmu.guid.as_str()).unwrap();
        let c = unsafe {
            (fmu.api.fmi2Instantiate)(
                c"x".as_ptr(),
                fmi2ModelExchange,
                guid.as_ptr(),
                std::ptr::null(),
                &cb,
                fmi2False,
                fmi2True,
            )
        };
        let offers = ME_FMUS.contains(&id);
        assert_eq!(!c.is_null(), offers, "{id}: {:?}", sink.take());
        if c.is_null() {
            continue;
        }
        let me = Inst::adopt(fmu, c, sink);
        let cs = Inst::new(fmu, "cs");
        for i in [&me, &cs] {
            assert_eq!(i.setup(0.0), fmi2OK);
            assert_eq!(i.enter_init(), fmi2OK);
            assert_eq!(i.exit_init(), fmi2OK);
        }
        for (from, to) in [(&me, &cs), (&cs, &me)] {
            let (s, st) = from.get_state();
            assert_eq!(s, fmi2OK);
            let blob = from.serialize(st).unwrap();
            to.sink.clear();
            let (s, _) = to.deserialize(&blob);
            assert_eq!(s, fmi2Error, "{id}");
            assert!(to
                .sink
                .take()
                .iter()
                .any(|m| m.text.contains("other interface")));
            // Back to a usable instance for the next direction.
            assert_eq!(unsafe { (to.api().fmi2Reset)(to.c) }, fmi2OK);
            assert_eq!(to.setup(0.0), fmi2OK);
            assert_eq!(to.enter_init(), fmi2OK);
            assert_eq!(to.exit_init(), fmi2OK);
        }
    }
}

/// The tracked state after a call of `f` returned `s` in `st` (allowed calls only).
fn after(f: &str, st: St, s: fmi2Status) -> St {
    if s >= fmi2Error {
        Error
    } else {
        next(f, st)
    }
}

fn allowed(f: &str, st: St) -> bool {
    let k = STATES.iter().position(|&x| x == st).unwrap();
    TABLE.iter().find(|r| r.0 == f).unwrap().1[k] != "-"
}

#[test]
fn fuzz_model_exchange_functions() {
    let calls: usize = std::env::var("HILL_FUZZ_CALLS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(12_000); // about 11,600 calls made (skipped resets excepted)
    for (seed, id) in ME_FMUS.iter().enumerate() {
        let fmu = load(id);
        let me = me_api(fmu);
        let (nx, ni) = sizes(fmu);
        let mut rng = Rng(0x5eed_0000 + seed as u64);
        let mut i = instantiate(fmu);
        let mut st = Instantiated;
        let mut t = 0.0;
        let mut counts = [0usize; 5];
        let mut last = Vec::new();
        for n in 0..calls {
            let f = TABLE[rng.below(TABLE.len())].0;
            // A random length: mostly right, sometimes wrong; a random pointer: sometimes null.
            let len =
                |rng: &mut Rng, want: usize| if rng.chance(0.9) { want } else { rng.below(6) };
            let null = rng.chance(0.05);
            let mut buf = vec![0.0; 8];
            let p = if null { null_mut() } else { buf.as_mut_ptr() };
            let c = i.c;
            let s = unsafe {
                match f {
                    "fmi2SetTime" => {
                        t += rng.range(0.0, 0.01);
                        let x = if rng.chance(0.02) { f64::NAN } else { t };
                        (me.set_time)(c, x)
                    }
                    "fmi2SetContinuousStates" => {
                        // Near the nominals (a call that changes no state, whatever it returns).
                        let mut x = vec![0.0; 8];
                        let _ = (me.get_nominals)(c, x.as_mut_ptr(), nx);
                        for v in &mut x {
                            *v *= 1.0 + rng.range(-0.5, 0.5);
                        }
                        if rng.chance(0.02) {
                            x[rng.below(nx)] = f64::INFINITY;
                        }
                        let xp = if null { std::ptr::null() } else { x.as_ptr() };
                        (me.set_states)(c, xp, len(&mut rng, nx))
                    }
                    "fmi2GetEventIndicators" => (me.get_indicators)(c, p, len(&mut rng, ni)),
                    "fmi2GetContinuousStates" => (me.get_states)(c, p, len(&mut rng, nx)),
                    "fmi2GetDerivatives" => (me.get_derivatives)(c, p, len(&mut rng, nx)),
                    "fmi2GetNominalsOfContinuousStates" => {
                        (me.get_nominals)(c, p, len(&mut rng, nx))
                    }
                    "fmi2NewDiscreteStates" => {
                        let mut e = fmi2EventInfo::default();
                        let ep = if null { null_mut() } else { &mut e as *mut _ };
                        (me.new_discrete_states)(c, ep)
                    }
                    "fmi2CompletedIntegratorStep" => {
                        let (mut a, mut b) = (7, 7);
                        let ap = if null { null_mut() } else { &mut a as *mut _ };
                        let s = (me.completed_step)(c, fmi2True, ap, &mut b);
                        if s == fmi2OK {
                            assert_eq!((a, b), (fmi2False, fmi2False));
                        }
                        s
                    }
                    "fmi2SetReal" if rng.chance(0.5) => {
                        let v = *rng.pick(&fmu.vars_where(Ty::Real, "input"));
                        let x = rng.range(
                            v.min.unwrap_or(-10.0).max(-10.0),
                            v.max.unwrap_or(10.0).min(10.0),
                        );
                        i.set_real(&[v.vr], &[x])
                    }
                    "fmi2Reset" if rng.chance(0.7) => {
                        // Fewer resets, to get deep into the runs.
                        continue;
                    }
                    "fmi2SetupExperiment"
                    | "fmi2EnterInitializationMode"
                    | "fmi2ExitInitializationMode" => {
                        if f == "fmi2SetupExperiment" {
                            t = 0.0;
                        }
                        call(&i, f, &me, (nx, ni))
                    }
                    _ => call(&i, f, &me, (nx, ni)),
                }
            };
            assert!((0..=3).contains(&s), "{id}: call {n} {f}: status {s}");
            counts[s as usize] += 1;
            last.push((f, s, st));
            if last.len() > 8 {
                last.remove(0);
            }
            if !allowed(f, st) {
                assert_eq!(
                    s, fmi2Error,
                    "{id}: call {n} {f} in {st:?} allowed; last {last:?}"
                );
            } else {
                st = after(f, st, s);
            }
            if st == Error && rng.chance(0.2) {
                assert_eq!(unsafe { (i.api().fmi2Reset)(i.c) }, fmi2OK);
                st = Instantiated;
            }
            if n % 997 == 0 {
                assert_eq!(probe(&i), st, "{id}: call {n} {f}");
                i.sink.clear();
            }
            let _ = i.sink.take();
        }
        assert_eq!(probe(&i), st);
        let made: usize = counts.iter().sum();
        eprintln!("{id}: {made} calls, statuses OK/Warning/Discard/Error/Fatal {counts:?}");
        assert!(made >= calls * 9 / 10, "{id}: {made} calls");
        i.free();
    }
}
