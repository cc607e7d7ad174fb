//! The FMI 3.0 co-simulation interface of one FMU for the runner of tests/common/callorder
//! ([`Cs3`]): how each state of the table (tests/common/callorder/fmi3_cs.rs) is reached, how each
//! function is called with valid arguments ([`Cs3::call`]) and with random ones
//! ([`Cs3::fuzz_call`]: null pointers, foreign value references, non-finite and out-of-range
//! values, wrong sizes, FMU states restored), and how the state is read from the outside
//! ([`Cs3::probe`]: the message of fmi3ActivateModelPartition, illegal in every state, names it).
// The `f!` lookups carry an unsafe block of their own, here inside the unsafe blocks of the calls.
#![allow(unused_unsafe)]

use super::*;
use callorder::fmi3_cs::{St, TABLE};
use callorder::{Expect, Harness};

/// An instance, and the FMU state it took in Step Mode before it was driven into the error
/// state (where fmi3GetFMUState is not allowed, the FMU state functions use that one).
pub struct Inst3 {
    i: I<'static>,
    saved: *mut c_void,
}

pub struct Cs3(pub &'static Fmu);

impl Cs3 {
    pub fn new(id: &str) -> Cs3 {
        Cs3(Box::leak(Box::new(load(id))))
    }
    fn var(&self, causality: &str) -> &'static Var {
        let fmu: &'static Fmu = self.0;
        let v = fmu
            .vars
            .iter()
            .find(|v| v.causality == causality && v.ty == "Float64");
        v.unwrap_or_else(|| panic!("no Float64 {causality}"))
    }
    /// The FMU state of `x` the FMU state functions work on: the saved one, or a new one (null
    /// where fmi3GetFMUState is not allowed: the call under test then says it is illegal).
    fn state(&self, x: &Inst3) -> *mut c_void {
        if !x.saved.is_null() {
            return x.saved;
        }
        let get: FState = f!(self.0, "fmi3GetFMUState": FState);
        let mut s = null_mut();
        unsafe { get(x.i.c, &mut s) };
        x.i.msgs();
        s
    }
    /// A serialized FMU state of another, fresh instance.
    fn blob(&self) -> Vec<u8> {
        let i = I::new(self.0);
        let get: FState = f!(self.0, "fmi3GetFMUState": FState);
        let (size, ser): (FSize, FSer) = (
            f!(self.0, "fmi3SerializedFMUStateSize": FSize),
            f!(self.0, "fmi3SerializeFMUState": FSer),
        );
        let (mut s, mut n) = (null_mut(), 0);
        unsafe {
            assert_eq!(get(i.c, &mut s), OK);
            assert_eq!(size(i.c, s, &mut n), OK);
            let mut blob = vec![0u8; n];
            assert_eq!(ser(i.c, s, blob.as_mut_ptr(), n), OK);
            blob
        }
    }
}

type FSize = unsafe extern "C" fn(Inst, *mut c_void, *mut usize) -> i32;
type FSer = unsafe extern "C" fn(Inst, *mut c_void, *mut u8, usize) -> i32;
type FDe = unsafe extern "C" fn(Inst, *const u8, usize, *mut *mut c_void) -> i32;
type FVrs<T> = unsafe extern "C" fn(Inst, *const u32, usize, T, usize) -> i32;

/// What the fuzz of one instance remembers: the time, and the FMU states it took (with the time
/// and the state they hold).
#[derive(Default)]
pub struct Ctx {
    t: f64,
    states: Vec<(*mut c_void, f64, St)>,
}

impl Harness for Cs3 {
    type State = St;
    type Inst = Inst3;
    type Arg = Option<u32>;
    type Ctx = Ctx;

    fn id(&self) -> &str {
        &self.0.id
    }
    fn table(&self) -> &'static callorder::Table<St> {
        &TABLE
    }
    fn log(&self, x: &Inst3) -> Vec<(i32, String)> {
        x.i.msgs()
    }
    fn probe(&self, x: &Inst3) -> Option<St> {
        type F = unsafe extern "C" fn(Inst, u32, f64) -> i32;
        let f: F = f!(self.0, "fmi3ActivateModelPartition": F);
        x.i.msgs();
        assert_eq!(unsafe { f(x.i.c, 0, 0.0) }, ERROR);
        TABLE.state_in(&x.i.last_msg())
    }
    fn reach(&self, st: St) -> Inst3 {
        let mut x = Inst3 {
            i: I::new(self.0),
            saved: null_mut(),
        };
        match st {
            St::Instantiated => {}
            St::Init => assert_eq!(x.i.init(None), OK),
            St::Step => x.i.start(),
            St::Terminated => {
                x.i.start();
                assert_eq!(x.i.call0("fmi3Terminate"), OK);
            }
            St::Error => {
                x.i.start();
                x.saved = self.state(&x);
                assert_eq!(x.i.set(self.var("input").vr, f64::NAN), ERROR);
            }
        }
        assert_eq!(self.probe(&x), Some(st), "{}", self.0.id);
        x
    }
    /// The getters and setters with no values, and the Float64 ones on an output / an input.
    fn args(&self, func: &str) -> Vec<Option<u32>> {
        match func {
            "fmi3GetFloat64" => vec![None, Some(self.var("output").vr)],
            "fmi3SetFloat64" => vec![None, Some(self.var("input").vr)],
            _ => vec![None],
        }
    }
    fn label(&self, vr: Option<u32>) -> String {
        let name = |vr| &self.0.vars.iter().find(|v| v.vr == vr).unwrap().name;
        vr.map(|vr| format!(" {}", name(vr))).unwrap_or_default()
    }
    /// The table's, but for the functions the FMUs do not provide ("not supported" where the
    /// standard allows them), and fmi3SetFMUState in the error state (the FMU state it restores
    /// was taken in Step Mode).
    fn expect(&self, func: &str, cell: &str, st: St, _: Option<u32>) -> Expect<St> {
        let unsupported = [
            "fmi3EnterConfigurationMode",
            "fmi3EnterEventMode",
            "fmi3GetOutputDerivatives",
        ];
        let derivatives = ["fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative"];
        let directional = self
            .0
            .xml
            .contains(r#"providesDirectionalDerivatives="true""#);
        match (cell, func, st) {
            ("-", _, _) => Expect::Illegal,
            (_, f, _) if unsupported.contains(&f) => Expect::Refused("not supported"),
            (_, f, _) if derivatives.contains(&f) && !directional => {
                Expect::Refused("not supported")
            }
            (_, "fmi3SetFMUState", St::Error) => Expect::Ok {
                next: Some(St::Step),
                discard_ok: false,
            },
            _ => Expect::Ok {
                next: (TABLE.next)(func, st),
                discard_ok: false,
            },
        }
    }
    fn call(&self, x: &mut Inst3, func: &str, vr: Option<u32>) -> i32 {
        let (fmu, c) = (self.0, x.i.c);
        let vrs: Vec<u32> = vr.into_iter().collect();
        let (vp, n) = (vrs.as_ptr(), vrs.len());
        let (out, input) = (self.var("output").vr, self.var("input").vr);
        let mut buf = [0.0f64; 4];
        unsafe {
            match func {
                "fmi3SetDebugLogging" => {
                    type F = unsafe extern "C" fn(Inst, u8, usize, *const *const c_char) -> i32;
                    f!(fmu, "fmi3SetDebugLogging": F)(c, 1, 0, null())
                }
                "fmi3EnterInitializationMode" => x.i.init(None),
                "fmi3ActivateModelPartition" => {
                    type F = unsafe extern "C" fn(Inst, u32, f64) -> i32;
                    f!(fmu, "fmi3ActivateModelPartition": F)(c, 0, 0.0)
                }
                "fmi3UpdateDiscreteStates" => {
                    type F = unsafe extern "C" fn(
                        Inst,
                        *mut bool,
                        *mut bool,
                        *mut bool,
                        *mut bool,
                        *mut bool,
                        *mut f64,
                    ) -> i32;
                    let mut b = [false; 5];
                    let p = b.as_mut_ptr();
                    let g: F = f!(fmu, "fmi3UpdateDiscreteStates": F);
                    g(
                        c,
                        p,
                        p.add(1),
                        p.add(2),
                        p.add(3),
                        p.add(4),
                        buf.as_mut_ptr(),
                    )
                }
                "fmi3SetTime" => {
                    type F = unsafe extern "C" fn(Inst, f64) -> i32;
                    f!(fmu, "fmi3SetTime": F)(c, 0.0)
                }
                "fmi3GetContinuousStates" => {
                    type F = unsafe extern "C" fn(Inst, *mut f64, usize) -> i32;
                    f!(fmu, "fmi3GetContinuousStates": F)(c, buf.as_mut_ptr(), 0)
                }
                "fmi3GetFloat64" => {
                    f!(fmu, "fmi3GetFloat64": FGetF64)(c, vp, n, buf.as_mut_ptr(), n)
                }
                "fmi3GetInt32" => {
                    let mut v = [0i32; 1];
                    f!(fmu, "fmi3GetInt32": FVrs<*mut i32>)(c, vp, 0, v.as_mut_ptr(), 0)
                }
                "fmi3GetBoolean" => {
                    let mut v = [false; 1];
                    f!(fmu, "fmi3GetBoolean": FVrs<*mut bool>)(c, vp, 0, v.as_mut_ptr(), 0)
                }
                "fmi3SetFloat64" => {
                    let v = fmu.vars.iter().find(|v| Some(v.vr) == vr);
                    let x = [v.and_then(|v| v.start).unwrap_or(0.0)];
                    f!(fmu, "fmi3SetFloat64": FSetF64)(c, vp, n, x.as_ptr(), n)
                }
                "fmi3SetInt32" => {
                    f!(fmu, "fmi3SetInt32": FVrs<*const i32>)(c, vp, 0, [0].as_ptr(), 0)
                }
                "fmi3SetBoolean" => f!(fmu, "fmi3SetBoolean": FSetBool)(c, vp, 0, [0].as_ptr(), 0),
                "fmi3GetNumberOfVariableDependencies" => {
                    type F = unsafe extern "C" fn(Inst, u32, *mut usize) -> i32;
                    let mut k = 0;
                    f!(fmu, "fmi3GetNumberOfVariableDependencies": F)(c, out, &mut k)
                }
                "fmi3GetDirectionalDerivative" | "fmi3GetAdjointDerivative" => {
                    type F = unsafe extern "C" fn(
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
                    let g: F = if func == "fmi3GetAdjointDerivative" {
                        f!(fmu, "fmi3GetAdjointDerivative": F)
                    } else {
                        f!(fmu, "fmi3GetDirectionalDerivative": F)
                    };
                    g(
                        c,
                        &out,
                        1,
                        &input,
                        1,
                        [1.0].as_ptr(),
                        1,
                        buf.as_mut_ptr(),
                        1,
                    )
                }
                "fmi3GetOutputDerivatives" => {
                    type F = unsafe extern "C" fn(
                        Inst,
                        *const u32,
                        usize,
                        *const i32,
                        *mut f64,
                        usize,
                    ) -> i32;
                    let g: F = f!(fmu, "fmi3GetOutputDerivatives": F);
                    g(c, &out, 1, [1].as_ptr(), buf.as_mut_ptr(), 1)
                }
                "fmi3DoStep" => x.i.step(0.0, 1e-3).0,
                "fmi3GetFMUState" => {
                    let mut s = null_mut();
                    let st = f!(fmu, "fmi3GetFMUState": FState)(c, &mut s);
                    if st == OK {
                        assert_eq!(f!(fmu, "fmi3FreeFMUState": FState)(c, &mut s), OK);
                    }
                    st
                }
                "fmi3SetFMUState"
                | "fmi3FreeFMUState"
                | "fmi3SerializedFMUStateSize"
                | "fmi3SerializeFMUState" => {
                    let mut s = self.state(x);
                    let mut size = 0;
                    match func {
                        "fmi3SetFMUState" => f!(fmu, "fmi3SetFMUState": FSetState)(c, s),
                        "fmi3FreeFMUState" => {
                            x.saved = null_mut();
                            f!(fmu, "fmi3FreeFMUState": FState)(c, &mut s)
                        }
                        "fmi3SerializedFMUStateSize" => {
                            f!(fmu, "fmi3SerializedFMUStateSize": FSize)(c, s, &mut size)
                        }
                        _ => {
                            let ser: FSer = f!(fmu, "fmi3SerializeFMUState": FSer);
                            let size_of: FSize = f!(fmu, "fmi3SerializedFMUStateSize": FSize);
                            size_of(c, s, &mut size);
                            x.i.msgs();
                            let mut b = vec![0u8; size.max(1)];
                            ser(c, s, b.as_mut_ptr(), size)
                        }
                    }
                }
                "fmi3DeserializeFMUState" => {
                    let blob = self.blob();
                    let mut s = null_mut();
                    f!(fmu, "fmi3DeserializeFMUState": FDe)(c, blob.as_ptr(), blob.len(), &mut s)
                }
                f => x.i.call0(f),
            }
        }
    }
    /// A call with random arguments: value references of the FMU or foreign ones, 0 to 2 of
    /// them, null arrays, wrong sizes, NaN / infinite / negative / huge values, negative step
    /// sizes, a stop time, FMU states taken earlier (or none) restored.
    fn fuzz_call(
        &self,
        x: &mut Inst3,
        func: &str,
        st: St,
        rng: &mut Rng,
        ctx: &mut Ctx,
    ) -> (i32, Option<St>) {
        let (fmu, c) = (self.0, x.i.c);
        let r = rng.next_u64();
        let vr = if r.is_multiple_of(7) {
            (r >> 8) as u32
        } else {
            fmu.vars[(r >> 8) as usize % fmu.vars.len()].vr
        };
        let n = ((r >> 40) % 3) as usize;
        let vrs = vec![vr; n];
        let value = match (r >> 20) % 6 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => -1.0,
            3 => 1e9,
            _ => ((r >> 24) % 1000) as f64 / 1000.0,
        };
        let s = unsafe {
            match func {
                "fmi3EnterInitializationMode" => x.i.init(if r.is_multiple_of(3) {
                    Some(ctx.t + 0.5)
                } else {
                    None
                }),
                "fmi3DoStep" => {
                    let (s, _, last) =
                        x.i.step(ctx.t, if r.is_multiple_of(11) { -1.0 } else { 1e-3 });
                    if s <= WARNING {
                        ctx.t = last;
                    }
                    s
                }
                "fmi3GetFloat64" => {
                    let mut v = vec![0.0; n + 1];
                    let p = if r.is_multiple_of(13) {
                        null()
                    } else {
                        vrs.as_ptr()
                    };
                    let nv = if r.is_multiple_of(5) { n + 1 } else { n };
                    f!(fmu, "fmi3GetFloat64": FGetF64)(c, p, n, v.as_mut_ptr(), nv)
                }
                "fmi3SetFloat64" => {
                    let v = vec![value; n + 1];
                    let nv = if r.is_multiple_of(17) { n + 1 } else { n };
                    f!(fmu, "fmi3SetFloat64": FSetF64)(c, vrs.as_ptr(), n, v.as_ptr(), nv)
                }
                "fmi3GetInt32" => {
                    let mut v = vec![0; n];
                    let g: FVrs<*mut i32> = f!(fmu, "fmi3GetInt32": FVrs<*mut i32>);
                    g(c, vrs.as_ptr(), n, v.as_mut_ptr(), n)
                }
                "fmi3SetBoolean" => {
                    let v = vec![(r >> 50) as u8 % 3; n];
                    f!(fmu, "fmi3SetBoolean": FSetBool)(c, vrs.as_ptr(), n, v.as_ptr(), n)
                }
                "fmi3Reset" => {
                    ctx.t = 0.0;
                    x.i.call0(func)
                }
                "fmi3GetFMUState" => {
                    let mut s = null_mut();
                    let status = f!(fmu, "fmi3GetFMUState": FState)(c, &mut s);
                    if status == OK {
                        ctx.states.push((s, ctx.t, st));
                    }
                    status
                }
                "fmi3SetFMUState" => {
                    let k = (r >> 30) as usize % (ctx.states.len() + 1);
                    let (s, t, to) = ctx.states.get(k).copied().unwrap_or((null_mut(), 0.0, st));
                    let status = f!(fmu, "fmi3SetFMUState": FSetState)(c, s);
                    if status == OK {
                        ctx.t = t;
                        return (status, Some(to));
                    }
                    status
                }
                _ => self.call(x, func, None),
            }
        };
        (s, None)
    }
}

/// The matrix of every FMU.
pub fn matrix() -> usize {
    callorder::matrix(ids().into_iter().map(Cs3::new))
}
