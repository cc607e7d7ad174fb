//! Model Exchange call order and fuzzing through the C ABI (tests/capi), for the FMUs that offer
//! Model Exchange (contractile_element, muscle, pendulum), with the runner of
//! tests/common/callorder and its FMI 2.0 Model Exchange table (section 3.2.3, written out by hand
//! from the standard, not derived from fmi_export's masks; docs/conformance-tests.md).
//!
//! This file says how to reach each state on a fresh ME instance, how to call each function with
//! valid arguments and with random ones (null pointers, wrong lengths, non-finite values), and how
//! to read the state from the outside ([`Me::probe`]: the message of fmi2CancelStep, illegal in
//! every state, names the state). As for co-simulation (tests/conformance_matrix.rs) the layer is
//! lenient with an input set in `instantiated`. The fuzz makes at least 10^4 calls per FMU
//! (HILL_FUZZ_CALLS).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "common/callorder/mod.rs"]
mod callorder;
mod capi;

use callorder::fmi2_me::{St, St::*, TABLE};
use callorder::{Fuzz, Harness};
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

/// One ME FMU: its binary's ME functions and its numbers of states and event indicators.
struct Me {
    fmu: &'static Fmu,
    me: MeApi,
    nx: usize,
    ni: usize,
}

impl Me {
    fn new(id: &str) -> Me {
        let fmu = load(id);
        let (nx, ni) = sizes(fmu);
        Me {
            fmu,
            me: me_api(fmu),
            nx,
            ni,
        }
    }
}

/// The time of the fuzz's instance.
#[derive(Default)]
struct Time(f64);

impl Harness for Me {
    type State = St;
    type Inst = Inst;
    type Arg = ();
    type Ctx = Time;

    fn id(&self) -> &str {
        &self.fmu.id
    }
    fn table(&self) -> &'static callorder::Table<St> {
        &TABLE
    }
    fn log(&self, i: &Inst) -> Vec<(i32, String)> {
        i.sink
            .take()
            .into_iter()
            .map(|m| (m.status, m.text))
            .collect()
    }

    /// The state of the instance, from the message of fmi2CancelStep (illegal in every state).
    fn probe(&self, i: &Inst) -> Option<St> {
        let s = unsafe { (i.api().fmi2CancelStep)(i.c) };
        assert_eq!(s, fmi2Error);
        let msgs = i.sink.take();
        TABLE.state_in(&msgs.last().expect("a message").text)
    }

    /// A fresh ME instance in state `st`.
    fn reach(&self, st: St) -> Inst {
        let i = instantiate(self.fmu);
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
            Ct => assert_eq!(unsafe { (self.me.enter_ct_mode)(i.c) }, fmi2OK),
            Terminated => assert_eq!(i.terminate(), fmi2OK),
            Error => {
                let input = i.fmu.vars_where(Ty::Real, "input")[0];
                assert_eq!(i.set_real(&[input.vr], &[f64::NAN]), fmi2Error);
            }
            _ => unreachable!(),
        }
        i.sink.clear();
        assert_eq!(self.probe(&i), Some(st));
        i
    }

    /// Call `f` with valid arguments; the status.
    fn call(&self, i: &mut Inst, f: &str, _: ()) -> fmi2Status {
        let (me, nx, ni) = (&self.me, self.nx, self.ni);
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
                "fmi2GetDirectionalDerivative" => {
                    // d (first Real output) / d (first Real input).
                    (i.api().fmi2GetDirectionalDerivative)(
                        c,
                        &output.vr,
                        1,
                        &input.vr,
                        1,
                        [1.0].as_ptr(),
                        x.as_mut_ptr(),
                    )
                }
                "fmi2DoStep" => i.do_step(0.0, 1e-3),
                _ => panic!("{f}"),
            }
        }
    }

    /// A call with random arguments: a random length (mostly right, sometimes wrong), a random
    /// pointer (sometimes null), states near the nominals, times going forward or NaN.
    fn fuzz_call(
        &self,
        i: &mut Inst,
        f: &str,
        _: St,
        rng: &mut Rng,
        t: &mut Time,
    ) -> (i32, Option<St>) {
        let (me, nx, ni) = (&self.me, self.nx, self.ni);
        let len = |rng: &mut Rng, want: usize| if rng.chance(0.9) { want } else { rng.below(6) };
        let null = rng.chance(0.05);
        let mut buf = vec![0.0; 8];
        let p = if null { null_mut() } else { buf.as_mut_ptr() };
        let c = i.c;
        let s = unsafe {
            match f {
                "fmi2SetTime" => {
                    t.0 += rng.range(0.0, 0.01);
                    let x = if rng.chance(0.02) { f64::NAN } else { t.0 };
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
                    i.sink.clear();
                    (me.set_states)(c, xp, len(rng, nx))
                }
                "fmi2GetEventIndicators" => (me.get_indicators)(c, p, len(rng, ni)),
                "fmi2GetContinuousStates" => (me.get_states)(c, p, len(rng, nx)),
                "fmi2GetDerivatives" => (me.get_derivatives)(c, p, len(rng, nx)),
                "fmi2GetNominalsOfContinuousStates" => (me.get_nominals)(c, p, len(rng, nx)),
                "fmi2GetDirectionalDerivative" => {
                    // Random value references (some unknown, of another type or no unknown),
                    // sometimes a null array.
                    let n = self.fmu.vars.len() as u32 + 2;
                    let z = [rng.below(n as usize) as u32, rng.below(n as usize) as u32];
                    let u = [rng.below(n as usize) as u32];
                    let seed = [rng.range(-2.0, 2.0)];
                    let sp = if null {
                        std::ptr::null()
                    } else {
                        seed.as_ptr()
                    };
                    (i.api().fmi2GetDirectionalDerivative)(c, z.as_ptr(), 2, u.as_ptr(), 1, sp, p)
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
                    let v = *rng.pick(&self.fmu.vars_where(Ty::Real, "input"));
                    let x = rng.range(
                        v.min.unwrap_or(-10.0).max(-10.0),
                        v.max.unwrap_or(10.0).min(10.0),
                    );
                    i.set_real(&[v.vr], &[x])
                }
                _ => {
                    if f == "fmi2SetupExperiment" {
                        t.0 = 0.0;
                    }
                    self.call(i, f, ())
                }
            }
        };
        (s, None)
    }
}

#[test]
fn model_exchange_call_order_matrix() {
    let cells = callorder::matrix(ME_FMUS.map(Me::new));
    assert_eq!(
        cells,
        ME_FMUS.len() * TABLE.rows().len() * TABLE.columns.len()
    );
}

#[test]
fn illegal_calls_in_a_row_leave_the_state() {
    for id in ME_FMUS {
        let calls = callorder::illegal_in_a_row(&Me::new(id));
        println!("{id}: {calls} illegal calls in a row");
    }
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

#[test]
fn fuzz_model_exchange_functions() {
    let calls = Fuzz::calls_from_env("HILL_FUZZ_CALLS", 12_000);
    let mut total = 0;
    for (seed, id) in ME_FMUS.iter().enumerate() {
        let cfg = Fuzz {
            calls,
            seed: 0x5eed_0000 + seed as u64,
            // Fewer resets, to get deep into the runs; out of the error state now and then.
            weights: &[("fmi2Reset", 0.3)],
            fresh: 0.0,
            leave_error: Some(("fmi2Reset", 0.2)),
        };
        let counts = callorder::fuzz(&Me::new(id), &cfg);
        total += counts.iter().sum::<u64>();
    }
    println!("fmi2 ME fuzz: {total} calls over {} FMUs", ME_FMUS.len());
    assert_eq!(total, (calls * ME_FMUS.len()) as u64);
}
