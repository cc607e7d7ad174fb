//! Call-order conformance: every FMI 2.0 co-simulation function called in every state of the
//! state machine, for every packaged FMU, through the C ABI (tests/capi).
//!
//! The matrix is that of the runner of tests/common/callorder, with its FMI 2.0 co-simulation
//! table (tests/common/callorder/fmi2_cs.rs, written out by hand from the FMI 2.0.x standard,
//! section 4.2.4, "State Machine of Calling Sequence from Master to Slave"; not derived from
//! fmi_export's masks; docs/conformance-tests.md). Each call is made with valid arguments on a
//! fresh instance driven into the state ([`reach`], [`call`]); afterwards the state the instance
//! is in is determined from the outside (see [`probe`]) and compared with the state the
//! standard's state machine gives.
//!
//! - `-` (not allowed): the call must return fmi2Error, log "Illegal call sequence" and leave the
//!   state as it was (README "FMI behaviour": an illegal call does not change the state).
//! - `x`, `7`, `8` (allowed; 7 and 8: values usable for debugging only): the call must succeed and
//!   lead to the standard's next state.
//! - `1`, `2`, `3`, `6` (allowed for some variables only): checked per variable class (parameter,
//!   input, output) present in the FMU; see [`set_allowed`] and [`get_allowed`].
//!
//! Where the layer deliberately differs (all documented in README "FMI behaviour"):
//! - A set refused by a footnote (an output; a fixed parameter after initialization) is a bad value
//!   to the layer: fmi2Error with a message naming the variable, and the instance moves to the
//!   error state (not "Illegal call sequence").
//! - Lenient where the table is narrower: an input may be set in `instantiated` (footnote 1 names
//!   only variables with initial = exact/approx; FMI 2.0 inputs carry no `initial`), and any
//!   variable may be read in `initializationMode` (footnote 2 names outputs and states).
//! - The optional functions whose capability flag is false (fmi2GetDirectionalDerivative of the
//!   FMUs without derivatives, fmi2SetRealInputDerivatives, fmi2GetRealOutputDerivatives) return
//!   fmi2Error "not supported" in
//!   the states where the table allows them (which, as any fmi2Error, moves to the error state).
//! - fmi2GetStatus / fmi2GetIntegerStatus / fmi2GetStringStatus return fmi2Discard (the status is
//!   not available: fmi2DoStep never returns fmi2Pending), which the standard allows for them.
//! - stepInProgress and stepCanceled never occur (canRunAsynchronuously = false), so they have no
//!   column; fmi2CancelStep is therefore illegal in every reachable state.
//!
//! Reaching the states: stepFailed needs a step that returns fmi2Discard. The pendulum gets there
//! for real (theta_start = 0.5 rad beyond topple_angle = 0.1 rad: the first step topples, returns
//! fmi2Discard with fmi2Terminated = true). The other four FMUs never discard with valid inputs,
//! so for them stepFailed is reached by restoring an FMU state whose recorded state-machine state
//! was edited to stepFailed (a CRC-fixed serialized state, see [`reach`]). The error state is
//! reached by a bad set (NaN into a Real input).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "common/callorder/mod.rs"]
mod callorder;
mod capi;

use callorder::fmi2_cs::{St, St::*, TABLE};
use callorder::{Expect, Harness};
use capi::*;
use fmi_export::ffi::*;
use std::ptr::{null, null_mut};

/// Footnotes 1, 3, 6 for one variable.
fn set_allowed(st: St, v: &Var) -> bool {
    let non_constant = v.variability != "constant";
    let initial = v.initial.as_deref();
    match st {
        Instantiated => non_constant && matches!(initial, Some("exact") | Some("approx")),
        InitializationMode => (non_constant && initial == Some("exact")) || v.causality == "input",
        StepComplete => {
            (v.causality == "parameter" && v.variability == "tunable") || v.causality == "input"
        }
        _ => false,
    }
}

/// Footnote 2 (the other cells of the getters are unconditional).
fn get_allowed(st: St, v: &Var) -> bool {
    st != InitializationMode || v.causality == "output"
}

/// The expectation for one cell, with the layer's documented choices applied.
fn expect(
    func: &str,
    cell: &str,
    st: St,
    var: Option<&'static Var>,
    directional: bool,
) -> Expect<St> {
    let unsupported = matches!(
        func,
        "fmi2SetRealInputDerivatives" | "fmi2GetRealOutputDerivatives"
    ) || (func == "fmi2GetDirectionalDerivative" && !directional);
    let discard_ok = matches!(
        func,
        "fmi2GetStatus" | "fmi2GetIntegerStatus" | "fmi2GetStringStatus"
    );
    let allowed = match (cell, var) {
        ("-", _) => false,
        ("1" | "3" | "6", Some(v)) => {
            if set_allowed(st, v) {
                true
            } else if st == Instantiated && v.causality == "input" {
                // Lenient (README): inputs may be set before initialization.
                true
            } else {
                return Expect::Refused(&v.name);
            }
        }
        ("2", Some(v)) => {
            // Lenient (README): any variable can be read in initialization mode.
            let _ = get_allowed(st, v);
            true
        }
        _ => true,
    };
    if !allowed {
        Expect::Illegal
    } else if unsupported {
        Expect::Refused("not supported")
    } else {
        Expect::Ok {
            next: (TABLE.next)(func, st),
            discard_ok,
        }
    }
}

const NAN_INPUT: f64 = f64::NAN;

/// A fresh instance of `fmu` driven into `st`.
fn reach(fmu: &'static Fmu, st: St) -> Inst {
    let inst = Inst::new(fmu, "matrix");
    if st == Instantiated {
        return inst;
    }
    assert_eq!(inst.setup(0.0), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    let pendulum_fails = st == StepFailed && fmu.id == "pendulum";
    if pendulum_fails {
        assert_eq!(inst.set("theta_start", 0.5), fmi2OK);
        assert_eq!(inst.set("topple_angle", 0.1), fmi2OK);
    }
    if st == InitializationMode {
        return inst;
    }
    assert!(
        inst.exit_init() <= fmi2Warning,
        "{}: exit init: {:?}",
        fmu.id,
        inst.sink.take()
    );
    match st {
        StepComplete => {}
        StepFailed if pendulum_fails => {
            assert_eq!(
                inst.do_step(0.0, 1e-3),
                fmi2Discard,
                "{:?}",
                inst.sink.take()
            );
            assert_eq!(inst.terminated(), Some(true));
        }
        StepFailed => {
            // Edit the state-machine state recorded in a serialized FMU state from stepComplete
            // to stepFailed (the first payload field; bits 1 << 2 and 1 << 3 of
            // fmus/fmi-export/src/machine.rs, one-byte varints), fix the CRC and restore it.
            let (s, snap) = inst.get_state();
            assert_eq!(s, fmi2OK);
            let mut blob = inst.serialize(snap).unwrap();
            let p = payload_range(&blob).start;
            assert_eq!(
                blob[p],
                1 << 2,
                "{}: payload does not start with the stepComplete state",
                fmu.id
            );
            blob[p] = 1 << 3;
            fix_crc(&mut blob);
            let (s, failed) = inst.deserialize(&blob);
            assert_eq!(s, fmi2OK, "{:?}", inst.sink.take());
            assert_eq!(inst.set_state(failed), fmi2OK);
        }
        Terminated => assert_eq!(inst.terminate(), fmi2OK),
        Error => {
            let input = fmu.first(Ty::Real, "input").unwrap();
            assert_eq!(inst.set_real(&[input.vr], &[NAN_INPUT]), fmi2Error);
        }
        _ => unreachable!(),
    }
    inst.sink.clear();
    inst
}

/// Whether a call is legal in the current state, told from the outside: fmi2Error together with
/// "Illegal call sequence" means illegal.
fn legal(inst: &Inst, f: impl FnOnce(&Inst) -> fmi2Status) -> bool {
    inst.sink.clear();
    let s = f(inst);
    let msgs = inst.sink.take();
    !(s == fmi2Error
        && msgs
            .iter()
            .any(|m| m.text.contains("Illegal call sequence")))
}

/// The state an instance is in, from calls whose legality differs between the states (the
/// standard's table): fmi2SetReal with no values (legal in instantiated, initializationMode,
/// stepComplete), fmi2GetBooleanStatus (stepComplete, stepFailed, terminated), fmi2GetReal with no
/// values (all but instantiated), and as the last, consuming call fmi2Terminate (stepFailed but
/// not terminated). Illegal calls do not change the state, so the probe does not disturb itself.
fn probe(inst: &Inst) -> Option<St> {
    let api = *inst.api();
    let c = inst.c;
    let set = legal(inst, |_| unsafe { (api.fmi2SetReal)(c, null(), 0, null()) });
    let mut b = 0;
    let status = legal(inst, |_| unsafe {
        (api.fmi2GetBooleanStatus)(c, fmi2Terminated, &mut b)
    });
    let get = legal(inst, |_| unsafe {
        (api.fmi2GetReal)(c, null(), 0, null_mut())
    });
    match (set, status, get) {
        (true, true, true) => Some(StepComplete),
        (true, false, true) => Some(InitializationMode),
        (true, false, false) => Some(Instantiated),
        (false, true, true) => Some(if legal(inst, |i| i.terminate()) {
            StepFailed
        } else {
            Terminated
        }),
        (false, false, true) => Some(Error),
        _ => None,
    }
}

/// Make the call `func` with valid arguments (for the getters and setters: on `var`, or with no
/// values when `var` is None). Returns the status (FreeInstance: fmi2OK).
fn call(inst: &mut Inst, func: &str, var: Option<&Var>) -> fmi2Status {
    let api = *inst.api();
    let c = inst.c;
    let vr = var.map(|v| [v.vr]);
    let (vrp, n) = match &vr {
        Some(a) => (a.as_ptr(), 1usize),
        None => (null(), 0usize),
    };
    let start = var.and_then(|v| v.start).unwrap_or(0.0);
    let mut r = [0.0f64];
    let mut i = [0i32];
    let mut s: fmi2String = null();
    unsafe {
        match func {
            "fmi2SetDebugLogging" => (api.fmi2SetDebugLogging)(c, fmi2True, 0, null()),
            "fmi2FreeInstance" => {
                inst.free();
                fmi2OK
            }
            "fmi2SetupExperiment" => {
                (api.fmi2SetupExperiment)(c, fmi2False, 0.0, 0.0, fmi2False, 0.0)
            }
            "fmi2EnterInitializationMode" => (api.fmi2EnterInitializationMode)(c),
            "fmi2ExitInitializationMode" => (api.fmi2ExitInitializationMode)(c),
            "fmi2Terminate" => (api.fmi2Terminate)(c),
            "fmi2Reset" => (api.fmi2Reset)(c),
            "fmi2GetReal" => (api.fmi2GetReal)(c, vrp, n, r.as_mut_ptr()),
            "fmi2GetInteger" => (api.fmi2GetInteger)(c, vrp, n, i.as_mut_ptr()),
            "fmi2GetBoolean" => (api.fmi2GetBoolean)(c, vrp, n, i.as_mut_ptr()),
            "fmi2GetString" => (api.fmi2GetString)(c, vrp, n, &mut s),
            "fmi2SetReal" => (api.fmi2SetReal)(c, vrp, n, [start].as_ptr()),
            "fmi2SetInteger" => (api.fmi2SetInteger)(c, vrp, n, [start as i32].as_ptr()),
            "fmi2SetBoolean" => (api.fmi2SetBoolean)(c, vrp, n, [i32::from(start != 0.0)].as_ptr()),
            "fmi2SetString" => (api.fmi2SetString)(c, vrp, n, [c"x".as_ptr()].as_ptr()),
            "fmi2GetFMUstate" => {
                let (st, mut snap) = inst.get_state();
                if st == fmi2OK {
                    assert_eq!(inst.free_state(&mut snap), fmi2OK);
                }
                st
            }
            "fmi2SetFMUstate"
            | "fmi2FreeFMUstate"
            | "fmi2SerializedFMUstateSize"
            | "fmi2SerializeFMUstate"
            | "fmi2DeSerializeFMUstate" => {
                // A state of this instance, taken in the current state (legal in every state).
                let (st, mut snap) = inst.get_state();
                if st != fmi2OK {
                    return st;
                }
                inst.sink.clear();
                match func {
                    "fmi2SetFMUstate" => (api.fmi2SetFMUstate)(c, snap),
                    "fmi2FreeFMUstate" => (api.fmi2FreeFMUstate)(c, &mut snap),
                    "fmi2SerializedFMUstateSize" => {
                        let mut size = 0usize;
                        let st = (api.fmi2SerializedFMUstateSize)(c, snap, &mut size);
                        assert!(st != fmi2OK || size > 0);
                        st
                    }
                    "fmi2SerializeFMUstate" => {
                        let mut size = 0usize;
                        assert_eq!((api.fmi2SerializedFMUstateSize)(c, snap, &mut size), fmi2OK);
                        let mut buf = vec![0u8; size];
                        (api.fmi2SerializeFMUstate)(
                            c,
                            snap,
                            buf.as_mut_ptr() as *mut fmi2Byte,
                            size,
                        )
                    }
                    _ => {
                        let blob = inst.serialize(snap).unwrap();
                        inst.sink.clear();
                        let mut out: fmi2FMUstate = null_mut();
                        (api.fmi2DeSerializeFMUstate)(
                            c,
                            blob.as_ptr() as *const fmi2Byte,
                            blob.len(),
                            &mut out,
                        )
                    }
                }
            }
            "fmi2GetDirectionalDerivative" => {
                // With derivatives: d (first Real output) / d (first Real input).
                let fmu = inst.fmu;
                let pick = |causality| fmu.first(Ty::Real, causality).map_or(0, |v| v.vr);
                let (u, z) = if fmu.directional {
                    ([pick("output")], [pick("input")])
                } else {
                    ([0u32], [0u32])
                };
                (api.fmi2GetDirectionalDerivative)(
                    c,
                    u.as_ptr(),
                    1,
                    z.as_ptr(),
                    1,
                    [1.0].as_ptr(),
                    r.as_mut_ptr(),
                )
            }
            "fmi2SetRealInputDerivatives" => (api.fmi2SetRealInputDerivatives)(
                c,
                [0u32].as_ptr(),
                1,
                [1].as_ptr(),
                [0.0].as_ptr(),
            ),
            "fmi2GetRealOutputDerivatives" => (api.fmi2GetRealOutputDerivatives)(
                c,
                [0u32].as_ptr(),
                1,
                [1].as_ptr(),
                r.as_mut_ptr(),
            ),
            "fmi2DoStep" => (api.fmi2DoStep)(c, 0.0, 1e-3, fmi2True),
            "fmi2CancelStep" => (api.fmi2CancelStep)(c),
            "fmi2GetStatus" => {
                let mut v = -1;
                (api.fmi2GetStatus)(c, fmi2DoStepStatus, &mut v)
            }
            "fmi2GetRealStatus" => {
                (api.fmi2GetRealStatus)(c, fmi2LastSuccessfulTime, r.as_mut_ptr())
            }
            "fmi2GetIntegerStatus" => {
                (api.fmi2GetIntegerStatus)(c, fmi2DoStepStatus, i.as_mut_ptr())
            }
            "fmi2GetBooleanStatus" => (api.fmi2GetBooleanStatus)(c, fmi2Terminated, i.as_mut_ptr()),
            "fmi2GetStringStatus" => (api.fmi2GetStringStatus)(c, fmi2PendingStatus, &mut s),
            f => panic!("no call for {f}"),
        }
    }
}

/// The variables a getter/setter row is checked on: one per causality class present, for its type.
fn classes(fmu: &'static Fmu, func: &str) -> Vec<Option<&'static Var>> {
    let ty = if func.ends_with("Real") {
        Ty::Real
    } else if func.ends_with("Integer") {
        Ty::Integer
    } else if func.ends_with("Boolean") {
        Ty::Boolean
    } else {
        return vec![None];
    };
    let mut out = vec![None];
    for causality in ["parameter", "input", "output"] {
        if let Some(v) = fmu.first(ty, causality) {
            out.push(Some(v));
        }
    }
    out
}

/// FMI 2.0 co-simulation of one FMU for the runner of tests/common/callorder: the getter and
/// setter rows are checked with no values and on one variable per causality class.
struct Cs(&'static Fmu);

impl Harness for Cs {
    type State = St;
    type Inst = Inst;
    type Arg = Option<&'static Var>;
    type Ctx = ();

    fn id(&self) -> &str {
        &self.0.id
    }
    fn table(&self) -> &'static callorder::Table<St> {
        &TABLE
    }
    fn reach(&self, st: St) -> Inst {
        reach(self.0, st)
    }
    fn call(&self, i: &mut Inst, func: &str, var: Self::Arg) -> fmi2Status {
        call(i, func, var)
    }
    fn probe(&self, i: &Inst) -> Option<St> {
        if i.c.is_null() {
            None
        } else {
            probe(i)
        }
    }
    fn log(&self, i: &Inst) -> Vec<(i32, String)> {
        i.sink
            .take()
            .into_iter()
            .map(|m| (m.status, m.text))
            .collect()
    }
    fn args(&self, func: &str) -> Vec<Self::Arg> {
        classes(self.0, func)
    }
    fn label(&self, var: Self::Arg) -> String {
        var.map(|v| format!(" {} ({})", v.name, v.causality))
            .unwrap_or_default()
    }
    fn expect(&self, func: &str, cell: &str, st: St, var: Self::Arg) -> Expect<St> {
        // Without values (n = 0) a conditional cell is a plain call-order question.
        let plain = var.is_none() && cell.chars().all(|c| c.is_ascii_digit());
        expect(
            func,
            if plain { "x" } else { cell },
            st,
            var,
            self.0.directional,
        )
    }
}

#[test]
fn every_function_in_every_state_follows_the_fmi2_table() {
    let cells = callorder::matrix(fmus().map(|id| Cs(load(id))));
    println!("{cells} cells checked (ok = allowed and succeeded, ds = fmi2Discard allowed, IL = illegal call sequence, rf = refused value)");
}

#[test]
fn illegal_calls_leave_every_state_as_it_was_even_repeated() {
    // Every illegal call of the table, one after another on the same instance: the state stays.
    for id in fmus() {
        let calls = callorder::illegal_in_a_row(&Cs(load(id)));
        println!("{id}: {calls} illegal calls in a row");
    }
}

#[test]
fn the_error_state_is_left_by_restoring_an_earlier_fmu_state_or_by_reset() {
    for id in fmus() {
        let fmu = load(id);
        let inst = reach(fmu, StepComplete);
        let (s, snap) = inst.get_state();
        assert_eq!(s, fmi2OK);
        let input = fmu.first(Ty::Real, "input").unwrap();
        assert_eq!(inst.set_real(&[input.vr], &[f64::INFINITY]), fmi2Error);
        let msgs = inst.sink.take();
        assert!(
            msgs.iter()
                .any(|m| m.text.contains(&input.name) && m.text.contains("inf")),
            "{id}: {msgs:?}"
        );
        assert_eq!(probe(&inst), Some(Error));
        assert_eq!(inst.do_step(0.0, 1e-3), fmi2Error);
        // fmi2SetFMUstate (allowed in the error state) brings back the stepComplete state.
        assert_eq!(inst.set_state(snap), fmi2OK);
        assert!(
            inst.do_step(0.0, 1e-3) <= fmi2Warning,
            "{id}: {:?}",
            inst.sink.take()
        );
        assert_eq!(inst.last_successful_time(), Some(1e-3));
        // Reset from the error state gives a fresh instance that runs again.
        assert_eq!(inst.set_real(&[input.vr], &[f64::NAN]), fmi2Error);
        assert_eq!(unsafe { (inst.api().fmi2Reset)(inst.c) }, fmi2OK);
        assert_eq!(probe(&inst), Some(Instantiated));
        let inst2 = reach(fmu, StepComplete);
        assert!(inst2.do_step(0.0, 1e-3) <= fmi2Warning);
    }
}

#[test]
fn instantiate_refuses_bad_arguments_with_a_message_and_platform_functions_work_without_instance() {
    for id in fmus() {
        let fmu = load(id);
        let api = fmu.api;
        unsafe {
            assert_eq!(
                std::ffi::CStr::from_ptr((api.fmi2GetTypesPlatform)())
                    .to_str()
                    .unwrap(),
                "default"
            );
            assert_eq!(
                std::ffi::CStr::from_ptr((api.fmi2GetVersion)())
                    .to_str()
                    .unwrap(),
                "2.0"
            );
        }
        let sink = Box::new(Sink::default());
        let cb = Callbacks {
            logger: Some(logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            env: &*sink as *const Sink as *mut std::os::raw::c_void,
        };
        let no_logger = Callbacks { logger: None, ..cb };
        let guid = std::ffi::CString::new(fmu.guid.clone()).unwrap();
        let inst = |name: fmi2String, ty: fmi2Type, guid: fmi2String, cb: *const Callbacks| unsafe {
            (api.fmi2Instantiate)(name, ty, guid, null(), cb, fmi2False, fmi2False)
        };
        let cases: [(&str, fmi2String, fmi2Type, fmi2String, &str); 6] = [
            (
                "wrong GUID",
                c"a".as_ptr(),
                fmi2CoSimulation,
                c"{not-the-guid}".as_ptr(),
                "wrong GUID",
            ),
            (
                "null GUID",
                c"a".as_ptr(),
                fmi2CoSimulation,
                null(),
                "wrong GUID",
            ),
            (
                "empty name",
                c"".as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                "instance name",
            ),
            (
                "null name",
                null(),
                fmi2CoSimulation,
                guid.as_ptr(),
                "instance name",
            ),
            (
                "model exchange",
                c"a".as_ptr(),
                fmi2ModelExchange,
                guid.as_ptr(),
                "fmi2CoSimulation",
            ),
            (
                "fmuType 7",
                c"a".as_ptr(),
                7,
                guid.as_ptr(),
                "fmi2CoSimulation",
            ),
        ];
        for (what, name, ty, g, text) in cases {
            // The continuous models offer Model Exchange too (tests/me_conformance.rs).
            let me = ["contractile_element", "muscle", "pendulum"].contains(&id);
            if what == "model exchange" && me {
                continue;
            }
            let c = inst(name, ty, g, &cb);
            assert!(c.is_null(), "{id}: {what} instantiated");
            let msgs = sink.take();
            assert!(
                msgs.iter()
                    .any(|m| m.status == fmi2Error && m.text.contains(text)),
                "{id}: {what}: {msgs:?}"
            );
        }
        assert!(
            inst(c"a".as_ptr(), fmi2CoSimulation, guid.as_ptr(), &no_logger).is_null(),
            "{id}: no logger"
        );
        assert!(
            inst(c"a".as_ptr(), fmi2CoSimulation, guid.as_ptr(), null()).is_null(),
            "{id}: no callbacks"
        );
        // A null fmuResourceLocation is legal; the name is copied (the caller's buffer may go).
        let mut name = std::ffi::CString::new("short-lived")
            .unwrap()
            .into_bytes_with_nul();
        let c = inst(
            name.as_ptr() as fmi2String,
            fmi2CoSimulation,
            guid.as_ptr(),
            &cb,
        );
        assert!(!c.is_null());
        name.iter_mut().for_each(|b| *b = b'X');
        name[3] = 0;
        drop(name);
        unsafe { (api.fmi2FreeInstance)(c) };
    }
}

#[test]
fn a_null_instance_is_refused_by_every_function() {
    for id in fmus() {
        let fmu = load(id);
        let mut inst = Inst::new(fmu, "x");
        let real = inst.c;
        inst.c = null_mut();
        for func in TABLE.functions() {
            let s = call(&mut inst, func, None);
            if func != "fmi2FreeInstance" {
                assert_eq!(s, fmi2Error, "{id}: {func}(NULL)");
            }
        }
        inst.c = real;
    }
}
