//! Property / fuzz test of the FMI 2.0 C API of every packaged FMU (through tests/capi): seeded
//! random call sequences with random values: NaN, infinities, huge, tiny and negative numbers,
//! null pointers, wrong value references, zero-length arrays, random log categories, random and
//! mutated bytes for fmi2DeSerializeFMUstate, foreign and stale FMU-state pointers.
//!
//! Properties checked on every call: no crash or hang, no panic inside the FMU (it would surface
//! as fmi2Fatal), a status in fmi2OK..fmi2Fatal, every fmi2Error on a live instance comes with a
//! logged message, fmi2SetReal never accepts a non-finite value, fmi2GetBoolean gives only 0/1,
//! fmi2SerializeFMUstate never writes past the state's size, and no NaN is returned by a
//! successful getter.
//!
//! Forged states (payload edited, checksum recomputed: something only a deliberate forger
//! produces) are decoded and checked (the layer's checks and the model's `check_restored`: its
//! parameters, finite state variables, the rig's sample clock); an accepted one is restored, read
//! and stepped like any other state, and must not panic or hang either. Only the NaN and Boolean
//! value properties exempt them: the restored variable values are the forger's.
//!
//! Short run (CI): 20,000 calls per FMU. Long run:
//!   HILL_FUZZ_CALLS=1000000 cargo test --release --test fuzz_c_api -- --nocapture
//! HILL_FUZZ_SEED selects the seed (default 1), HILL_FUZZ_FMUS=muscle,pendulum a subset,
//! HILL_FUZZ_VERBOSE=1 prints the statuses per function. Under valgrind memcheck (the short run):
//!   cargo test --release --test fuzz_c_api --no-run
//!   HILL_FUZZ_WATCHDOG=900 valgrind --error-exitcode=1 --errors-for-leak-kinds=definite \
//!       --leak-check=full target/release/deps/fuzz_c_api-<hash> --test-threads=1
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod capi;

use capi::*;
use fmi_export::ffi::*;
use std::collections::BTreeMap;
use std::ffi::CString;
use std::os::raw::c_void;
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

/// For the watchdog: calls made so far, and the operation and step size of the current one.
static PROGRESS: AtomicU64 = AtomicU64::new(0);
static CURRENT_OP: AtomicU64 = AtomicU64::new(0);
static CURRENT_H: AtomicU64 = AtomicU64::new(0);
static CURRENT_FORGED: AtomicU64 = AtomicU64::new(0);

/// Abort with a description when no call returns for 600 s (HILL_FUZZ_WATCHDOG seconds; a hang is
/// a failure too). The limit is a hang detector, far above the slowest call on a loaded machine
/// (a call takes milliseconds), so that the test does not depend on the machine's speed.
fn watchdog(id: &'static str) -> std::sync::mpsc::Sender<()> {
    let (tx, rx) = std::sync::mpsc::channel::<()>();
    let secs = env_u64("HILL_FUZZ_WATCHDOG", 600);
    std::thread::spawn(move || {
        let mut last = u64::MAX;
        loop {
            match rx.recv_timeout(std::time::Duration::from_secs(secs)) {
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
                _ => return,
            }
            let now = PROGRESS.load(Relaxed);
            if now == last {
                eprintln!(
                    "{id}: no FMI call returned for {secs} s (op {}, forged state {}, h = {})",
                    CURRENT_OP.load(Relaxed),
                    CURRENT_FORGED.load(Relaxed),
                    f64::from_bits(CURRENT_H.load(Relaxed))
                );
                std::process::abort();
            }
            last = now;
        }
    });
    tx
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|s| s.replace('_', "").parse().ok())
        .unwrap_or(default)
}

/// One live instance with the FMU states it handed out.
struct Live {
    inst: Inst,
    states: Vec<fmi2FMUstate>,
    /// Restored a state whose payload was edited (values taken as they are).
    forged: bool,
    /// States decoded from edited payloads.
    forged_states: Vec<fmi2FMUstate>,
    /// Returned fmi2Fatal; freed before the next operation.
    dead: bool,
}

struct Fuzz {
    fmu: &'static Fmu,
    rng: Rng,
    live: Vec<Live>,
    /// Freed states and states of freed instances (must be refused, never dereferenced).
    stale: Vec<fmi2FMUstate>,
    /// Valid serialized states seen so far.
    blobs: Vec<Vec<u8>>,
    calls: u64,
    statuses: [u64; 6],
    /// Per function: calls by returned status.
    per_fn: BTreeMap<String, [u64; 6]>,
    fatal: Vec<String>,
    /// fmi2Fatal on instances that restored a forged state (counted apart; a failure like any other).
    forged_fatal: u64,
    silent_errors: Vec<String>,
    nan_outputs: Vec<String>,
    names: Vec<CString>,
    categories: Vec<CString>,
}

const SPECIAL: [f64; 14] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    1e308,
    -1e308,
    f64::MAX,
    f64::MIN_POSITIVE,
    5e-324,
    -1.0,
    1e-300,
    1e300,
    -1e-9,
];

impl Fuzz {
    fn new(fmu: &'static Fmu, seed: u64) -> Self {
        let categories = [
            "logEvents",
            "logStatusWarning",
            "logStatusDiscard",
            "logStatusError",
            "logStatusFatal",
            "logAll",
            "bogus",
            "",
        ]
        .iter()
        .map(|s| CString::new(*s).unwrap())
        .collect();
        Fuzz {
            fmu,
            rng: Rng(seed ^ crc32fast::hash(fmu.id.as_bytes()) as u64),
            live: Vec::new(),
            stale: Vec::new(),
            blobs: Vec::new(),
            calls: 0,
            statuses: [0; 6],
            per_fn: BTreeMap::new(),
            fatal: Vec::new(),
            forged_fatal: 0,
            silent_errors: Vec::new(),
            nan_outputs: Vec::new(),
            names: vec![CString::new("fuzz").unwrap()],
            categories,
        }
    }

    fn real(&mut self, v: Option<&Var>) -> f64 {
        let r = &mut self.rng;
        match r.below(12) {
            0..=5 => {
                // In range (around the start value when there is no range).
                let v = v.cloned();
                let start = v.as_ref().and_then(|v| v.start).unwrap_or(0.0);
                let lo = v
                    .as_ref()
                    .and_then(|v| v.min)
                    .unwrap_or(start - 1.0 - start.abs());
                let hi = v
                    .as_ref()
                    .and_then(|v| v.max)
                    .unwrap_or(start + 1.0 + start.abs());
                r.range(lo, hi)
            }
            6 | 7 => v.and_then(|v| v.start).unwrap_or(0.0),
            8 => *r.pick(&SPECIAL),
            9 => f64::from_bits(r.next_u64()),
            10 => r.range(-1e6, 1e6),
            _ => {
                v.and_then(|v| if r.chance(0.5) { v.min } else { v.max })
                    .unwrap_or(1.0)
                    * (1.0 + r.range(-1e-9, 1e-9))
            }
        }
    }

    fn int(&mut self, v: Option<&Var>) -> i32 {
        let r = &mut self.rng;
        match r.below(6) {
            0..=2 => {
                let lo = v.and_then(|v| v.min).unwrap_or(-3.0) as i64;
                let hi = v.and_then(|v| v.max).unwrap_or(3.0) as i64;
                (lo + r.below((hi - lo + 1).clamp(1, 1 << 20) as usize) as i64) as i32
            }
            3 => *r.pick(&[i32::MIN, i32::MAX, -1, 0, 1, 2]),
            4 => v.and_then(|v| v.start).unwrap_or(0.0) as i32,
            _ => r.next_u64() as i32,
        }
    }

    fn bool(&mut self) -> i32 {
        *self.rng.pick(&[0, 1, 0, 1, 0, 1, 2, -1, i32::MIN])
    }

    /// Value references of type `ty`: mostly valid ones, sometimes one of another type (value
    /// references are unique across types), one past the last, or random.
    fn vrs(&mut self, ty: Ty, n: usize) -> Vec<u32> {
        let all = self.fmu.vars.len() as u32;
        let of_ty: Vec<u32> = self
            .fmu
            .vars
            .iter()
            .filter(|v| v.ty == ty)
            .map(|v| v.vr)
            .collect();
        (0..n)
            .map(|_| match self.rng.below(12) {
                0 => all,
                1 => u32::MAX,
                2 => self.rng.next_u64() as u32,
                3 => self.rng.below(all as usize) as u32,
                _ if !of_ty.is_empty() => *self.rng.pick(&of_ty),
                _ => 0,
            })
            .collect()
    }

    fn var_of(&self, ty: Ty, vr: u32) -> Option<&'static Var> {
        self.fmu.vars.iter().find(|v| v.ty == ty && v.vr == vr)
    }

    /// Count a call and check its status and messages; true when it was an illegal call.
    fn note(&mut self, what: &str, status: fmi2Status, who: Option<usize>) -> bool {
        self.calls += 1;
        PROGRESS.fetch_add(1, Relaxed);
        assert!(
            (0..=5).contains(&status),
            "{}: {what} returned status {status}",
            self.fmu.id
        );
        self.statuses[status as usize] += 1;
        let key = what.split('(').next().unwrap_or(what).to_string();
        self.per_fn.entry(key).or_default()[status as usize] += 1;
        let Some(k) = who else { return false };
        let msgs = self.live[k].inst.sink.take();
        if status == fmi2Fatal {
            if self.live[k].forged {
                self.forged_fatal += 1;
            }
            if self.fatal.len() < 20 {
                self.fatal.push(format!(
                    "{what}{}: {msgs:?}",
                    if self.live[k].forged {
                        " (after a forged state)"
                    } else {
                        ""
                    }
                ));
            }
            // After fmi2Fatal the instance is unusable: freed at the next operation.
            self.live[k].dead = true;
        }
        if self.live[k].dead {
            return false;
        }
        if status == fmi2Error
            && !msgs.iter().any(|m| m.status >= fmi2Error)
            && self.silent_errors.len() < 20
        {
            self.silent_errors.push(what.to_string());
        }
        let illegal = msgs
            .iter()
            .any(|m| m.text.contains("Illegal call sequence"));
        if status == fmi2Error && !illegal && self.rng.chance(0.6) {
            // What a master does after fmi2Error: restore an earlier state, or reset.
            let l = &self.live[k];
            let (api, c) = (*l.inst.api(), l.inst.c);
            let own = (!l.states.is_empty() && !l.forged)
                .then(|| l.states[self.rng.below(l.states.len())]);
            let (what, s) = match own {
                Some(p) if self.rng.chance(0.7) => {
                    self.live[k].forged |= self.live[k].forged_states.contains(&p);
                    ("fmi2SetFMUstate(recover)", unsafe {
                        (api.fmi2SetFMUstate)(c, p)
                    })
                }
                _ => {
                    self.live[k].forged = false;
                    ("fmi2Reset(recover)", unsafe { (api.fmi2Reset)(c) })
                }
            };
            self.note(what, s, Some(k));
        }
        illegal
    }

    fn pick_live(&mut self) -> Option<usize> {
        (!self.live.is_empty()).then(|| self.rng.below(self.live.len()))
    }

    /// A state pointer to pass: one of this instance's, another instance's, a stale one, a fake
    /// one (an address that is no state at all), or null.
    fn some_state(&mut self, k: usize) -> fmi2FMUstate {
        let fake = &self.calls as *const u64 as fmi2FMUstate;
        match self.rng.below(8) {
            0..=3 if !self.live[k].states.is_empty() => *self.rng.pick(&self.live[k].states),
            4 => {
                let j = self.rng.below(self.live.len());
                self.live[j].states.first().copied().unwrap_or(fake)
            }
            5 if !self.stale.is_empty() => *self.rng.pick(&self.stale),
            6 => fake,
            _ => null_mut(),
        }
    }

    fn instantiate(&mut self) {
        let fmu = self.fmu;
        let good = self.rng.chance(0.75);
        let sink = Box::new(Sink::default());
        let env = &*sink as *const Sink as *mut c_void;
        let mut cb = Callbacks {
            logger: Some(logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            env,
        };
        let guid = CString::new(fmu.guid.as_str()).unwrap();
        let resources = [
            null(),
            c"".as_ptr(),
            c"file:///nonexistent/resources".as_ptr(),
            c"\xff\xfe".as_ptr(),
        ];
        let res = *self.rng.pick(&resources);
        let mut name = self.names[0].as_ptr();
        let mut g = guid.as_ptr();
        let mut ty = fmi2CoSimulation;
        let mut cbp: *const Callbacks = &cb;
        if !good {
            match self.rng.below(7) {
                0 => g = c"{00000000-0000-0000-0000-000000000000}".as_ptr(),
                1 => g = null(),
                2 => name = c"".as_ptr(),
                3 => name = null(),
                4 => cbp = null(),
                5 => {
                    cb.logger = None;
                    cbp = &cb;
                }
                _ => {
                    // The continuous models accept fmi2ModelExchange (tests/me_conformance.rs).
                    let me = ["contractile_element", "muscle", "pendulum"].contains(&&*fmu.id);
                    let bad: &[fmi2Type] = if me {
                        &[2, -1, i32::MAX]
                    } else {
                        &[fmi2ModelExchange, 2, -1, i32::MAX]
                    };
                    ty = *self.rng.pick(bad);
                }
            }
        }
        let logging = *self.rng.pick(&[fmi2True, fmi2False, 7]);
        let c = unsafe {
            (fmu.api.fmi2Instantiate)(name, ty, g, res, cbp, self.rng.below(2) as i32, logging)
        };
        self.calls += 1;
        if good {
            assert!(
                !c.is_null(),
                "{}: a valid fmi2Instantiate failed: {:?}",
                fmu.id,
                sink.take()
            );
        } else {
            assert!(c.is_null(), "{}: a bad fmi2Instantiate succeeded", fmu.id);
            if !cbp.is_null() && cb.logger.is_some() {
                assert!(
                    !sink.take().is_empty(),
                    "{}: a refused fmi2Instantiate logged nothing",
                    fmu.id
                );
            }
            return;
        }
        let inst = Inst::adopt(fmu, c, sink);
        // Keep the instance's logger pointing at its own sink (adopt moved the Box, not the heap).
        inst.sink.clear();
        self.live.push(Live {
            inst,
            states: Vec::new(),
            forged: false,
            forged_states: Vec::new(),
            dead: false,
        });
    }

    /// Walk an instance forward along the ordinary life cycle (to reach the deep states often).
    fn advance(&mut self, k: usize) {
        let i = &self.live[k].inst;
        let api = *i.api();
        let c = i.c;
        let t = i.last_successful_time();
        self.calls += 1;
        let (what, s) = unsafe {
            if let Some(t) = t {
                let h = if self.rng.chance(0.8) {
                    1e-3
                } else {
                    10f64.powf(self.rng.range(-5.0, -1.5))
                };
                CURRENT_H.store(h.to_bits(), Relaxed);
                ("fmi2DoStep(ordinary)", (api.fmi2DoStep)(c, t, h, fmi2True))
            } else {
                // Not stepping yet: the next call of the ordinary sequence that is legal.
                if self.rng.chance(0.2) {
                    let s = (api.fmi2SetupExperiment)(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
                    self.note("fmi2SetupExperiment(ordinary)", s, Some(k));
                }
                let s = (api.fmi2EnterInitializationMode)(c);
                self.note("fmi2EnterInitializationMode(ordinary)", s, Some(k));
                if s == fmi2OK && self.rng.chance(0.5) {
                    // Set a few values in initialization mode.
                    self.set(k, 0);
                }
                (
                    "fmi2ExitInitializationMode(ordinary)",
                    (api.fmi2ExitInitializationMode)(c),
                )
            }
        };
        if self.note(what, s, Some(k)) {
            // Stuck (error, terminated, stepFailed): start over as a master would.
            let s = unsafe { (api.fmi2Reset)(c) };
            self.live[k].forged = false;
            self.note("fmi2Reset(ordinary)", s, Some(k));
        }
    }

    fn step(&mut self) {
        while let Some(k) = self.live.iter().position(|l| l.dead) {
            let mut l = self.live.swap_remove(k);
            self.stale.append(&mut l.states);
            l.inst.free();
            self.calls += 1;
        }
        if self.live.is_empty() || (self.live.len() < 3 && self.rng.chance(0.02)) {
            self.instantiate();
            return;
        }
        let k = self.pick_live().unwrap();
        let api = *self.live[k].inst.api();
        let c = self.live[k].inst.c;
        let op = self.rng.below(120);
        CURRENT_OP.store(op as u64, Relaxed);
        CURRENT_FORGED.store(u64::from(self.live[k].forged), Relaxed);
        unsafe {
            match op {
                0..=29 | 100.. => self.advance(k),
                30 => {
                    // Free the instance with all its states.
                    let mut l = self.live.swap_remove(k);
                    self.stale.append(&mut l.states);
                    l.inst.free();
                    self.calls += 1;
                    if self.rng.chance(0.5) {
                        (api.fmi2FreeInstance)(null_mut());
                        self.calls += 1;
                    }
                }
                31..=32 => {
                    let n = self.rng.below(4);
                    let mut cats: Vec<fmi2String> = (0..n)
                        .map(|_| self.rng.pick(&self.categories).as_ptr())
                        .collect();
                    if n > 0 && self.rng.chance(0.1) {
                        cats[0] = null();
                    }
                    let p = if self.rng.chance(0.1) {
                        null()
                    } else {
                        cats.as_ptr()
                    };
                    let on = *self.rng.pick(&[fmi2True, fmi2False, 5]);
                    let s = (api.fmi2SetDebugLogging)(
                        c,
                        on,
                        n,
                        if n == 0 && self.rng.chance(0.5) {
                            null()
                        } else {
                            p
                        },
                    );
                    self.note("fmi2SetDebugLogging", s, Some(k));
                }
                33 => {
                    let start = if self.rng.chance(0.7) {
                        0.0
                    } else {
                        self.real(None)
                    };
                    let stop = self.real(None);
                    let (td, sd) = (self.rng.below(2) as i32, self.rng.below(3) as i32);
                    let tol = self.real(None);
                    let s = (api.fmi2SetupExperiment)(c, td, tol, start, sd, stop);
                    self.note("fmi2SetupExperiment", s, Some(k));
                }
                34 => {
                    let s = (api.fmi2EnterInitializationMode)(c);
                    self.note("fmi2EnterInitializationMode", s, Some(k));
                }
                35 => {
                    let s = (api.fmi2ExitInitializationMode)(c);
                    self.note("fmi2ExitInitializationMode", s, Some(k));
                }
                36 => {
                    let s = (api.fmi2Terminate)(c);
                    self.note("fmi2Terminate", s, Some(k));
                }
                37 => {
                    let s = (api.fmi2Reset)(c);
                    self.note("fmi2Reset", s, Some(k));
                    self.live[k].forged = false;
                }
                38..=45 => self.set(k, op),
                46..=55 => self.get(k, op),
                56..=59 => {
                    let t = self.live[k].inst.last_successful_time().unwrap_or(0.0);
                    self.calls += 1;
                    let cur = if self.rng.chance(0.8) {
                        t
                    } else {
                        t + *self.rng.pick(&[1e-3, -1e-3, 1e-12, f64::NAN, 1e9])
                    };
                    // Huge steps (1e300, f64::MAX) included: an FMU must refuse or finish them, never hang.
                    let h = match self.rng.below(4) {
                        0 => *self.rng.pick(&SPECIAL),
                        _ => 10f64.powf(self.rng.range(-10.0, -1.3)),
                    };
                    CURRENT_H.store(h.to_bits(), Relaxed);
                    let s = (api.fmi2DoStep)(c, cur, h, self.rng.below(3) as i32);
                    self.note(&format!("fmi2DoStep(t = {cur}, h = {h})"), s, Some(k));
                }
                60 => {
                    let s = (api.fmi2CancelStep)(c);
                    self.note("fmi2CancelStep", s, Some(k));
                }
                61..=64 => {
                    let kind = *self.rng.pick(&[0, 1, 2, 3, -1, 4, i32::MAX]);
                    let nullv = self.rng.chance(0.15);
                    let (mut st, mut r, mut i, mut b, mut sv) = (0, 0.0, 0, 0, null());
                    let s = match self.rng.below(5) {
                        0 => (api.fmi2GetStatus)(c, kind, if nullv { null_mut() } else { &mut st }),
                        1 => (api.fmi2GetRealStatus)(
                            c,
                            kind,
                            if nullv { null_mut() } else { &mut r },
                        ),
                        2 => (api.fmi2GetIntegerStatus)(
                            c,
                            kind,
                            if nullv { null_mut() } else { &mut i },
                        ),
                        3 => (api.fmi2GetBooleanStatus)(
                            c,
                            kind,
                            if nullv { null_mut() } else { &mut b },
                        ),
                        _ => (api.fmi2GetStringStatus)(
                            c,
                            kind,
                            if nullv { null_mut() } else { &mut sv },
                        ),
                    };
                    self.note("fmi2Get*Status", s, Some(k));
                }
                65..=69 => {
                    // fmi2GetFMUstate: new, overwrite an own one, or bad pointers.
                    let mut s_ptr = match self.rng.below(6) {
                        0..=2 => null_mut(),
                        _ => self.some_state(k),
                    };
                    let before = s_ptr;
                    let outer_null = self.rng.chance(0.05);
                    let s =
                        (api.fmi2GetFMUstate)(c, if outer_null { null_mut() } else { &mut s_ptr });
                    self.note("fmi2GetFMUstate", s, Some(k));
                    if s == fmi2OK && before.is_null() && !outer_null {
                        self.live[k].states.push(s_ptr);
                    }
                    if s == fmi2OK && !outer_null && self.live[k].forged {
                        // A snapshot of forged data is forged too.
                        self.live[k].forged_states.push(s_ptr);
                    }
                    if self.live[k].states.len() > 12 {
                        let mut p = self.live[k].states.remove(0);
                        let s = (api.fmi2FreeFMUstate)(c, &mut p);
                        self.note("fmi2FreeFMUstate(trim)", s, Some(k));
                        if s != fmi2OK {
                            // Still owned by the instance; freed with it.
                            self.live[k].states.push(p);
                        } else {
                            self.stale.push(p);
                        }
                    }
                }
                70..=73 => {
                    let p = self.some_state(k);
                    let s = (api.fmi2SetFMUstate)(c, p);
                    if s == fmi2OK && self.live[k].forged_states.contains(&p) {
                        self.live[k].forged = true;
                    }
                    self.note("fmi2SetFMUstate", s, Some(k));
                }
                74..=75 => {
                    let mut p = self.some_state(k);
                    let orig = p;
                    let outer_null = self.rng.chance(0.1);
                    let s = (api.fmi2FreeFMUstate)(c, if outer_null { null_mut() } else { &mut p });
                    self.note("fmi2FreeFMUstate", s, Some(k));
                    if s == fmi2OK && !outer_null && !orig.is_null() {
                        assert!(
                            p.is_null(),
                            "{}: fmi2FreeFMUstate did not null the pointer",
                            self.fmu.id
                        );
                        let l = &mut self.live[k];
                        if let Some(pos) = l.states.iter().position(|&q| q == orig) {
                            l.states.swap_remove(pos);
                            self.stale.push(orig);
                        }
                    }
                }
                76..=80 => self.serialize(k),
                81..=89 => self.deserialize(k),
                90..=92 => {
                    let n = self.rng.below(3);
                    let vr = self.vrs(Ty::Real, n.max(1));
                    let mut out = vec![0.0; n.max(1)];
                    let order = vec![1; n.max(1)];
                    let np = self.rng.chance(0.3);
                    let s = match self.rng.below(3) {
                        0 => (api.fmi2GetDirectionalDerivative)(
                            c,
                            if np { null() } else { vr.as_ptr() },
                            n,
                            vr.as_ptr(),
                            n,
                            out.as_ptr(),
                            out.as_mut_ptr(),
                        ),
                        1 => (api.fmi2SetRealInputDerivatives)(
                            c,
                            vr.as_ptr(),
                            n,
                            if np { null() } else { order.as_ptr() },
                            out.as_ptr(),
                        ),
                        _ => (api.fmi2GetRealOutputDerivatives)(
                            c,
                            vr.as_ptr(),
                            n,
                            order.as_ptr(),
                            if np { null_mut() } else { out.as_mut_ptr() },
                        ),
                    };
                    self.note("optional function", s, Some(k));
                }
                93..=99 => {
                    // Any function with a null instance.
                    let s = match self.rng.below(6) {
                        0 => (api.fmi2DoStep)(null_mut(), 0.0, 1e-3, 1),
                        1 => (api.fmi2GetReal)(null_mut(), null(), 0, null_mut()),
                        2 => (api.fmi2SetFMUstate)(null_mut(), null_mut()),
                        3 => (api.fmi2Reset)(null_mut()),
                        4 => (api.fmi2DeSerializeFMUstate)(null_mut(), null(), 0, null_mut()),
                        _ => (api.fmi2SetDebugLogging)(null_mut(), 1, 0, null()),
                    };
                    assert_eq!(s, fmi2Error, "{}: a call with a null instance", self.fmu.id);
                    self.note("null instance", s, None);
                }
            }
        }
    }

    unsafe fn set(&mut self, k: usize, op: usize) {
        let api = *self.live[k].inst.api();
        let c = self.live[k].inst.c;
        let n = *self.rng.pick(&[0, 1, 1, 1, 2, 3, 5]);
        let null_vr = self.rng.chance(0.04);
        let null_v = self.rng.chance(0.04);
        let s = match op % 4 {
            0 | 1 => {
                let vr = self.vrs(Ty::Real, n);
                let v: Vec<f64> = vr
                    .iter()
                    .map(|&r| {
                        let var = self.var_of(Ty::Real, r);
                        self.real(var)
                    })
                    .collect();
                let s = (api.fmi2SetReal)(
                    c,
                    if null_vr { null() } else { vr.as_ptr() },
                    n,
                    if null_v { null() } else { v.as_ptr() },
                );
                if s <= fmi2Warning && n > 0 && !null_vr && !null_v {
                    assert!(
                        v.iter().all(|x| x.is_finite()),
                        "{}: fmi2SetReal accepted {v:?} for {vr:?}",
                        self.fmu.id
                    );
                }
                s
            }
            2 => {
                let (ty, is_bool) = if self.rng.chance(0.5) {
                    (Ty::Integer, false)
                } else {
                    (Ty::Boolean, true)
                };
                let vr = self.vrs(ty, n);
                let v: Vec<i32> = vr
                    .iter()
                    .map(|&r| {
                        let var = self.var_of(ty, r);
                        if is_bool {
                            self.bool()
                        } else {
                            self.int(var)
                        }
                    })
                    .collect();
                let (vp, xp) = (
                    if null_vr { null() } else { vr.as_ptr() },
                    if null_v { null() } else { v.as_ptr() },
                );
                if is_bool {
                    (api.fmi2SetBoolean)(c, vp, n, xp)
                } else {
                    (api.fmi2SetInteger)(c, vp, n, xp)
                }
            }
            _ => {
                let vr = self.vrs(Ty::String, n);
                let strs: Vec<fmi2String> = (0..n)
                    .map(|i| if i % 2 == 0 { c"text".as_ptr() } else { null() })
                    .collect();
                (api.fmi2SetString)(
                    c,
                    if null_vr { null() } else { vr.as_ptr() },
                    n,
                    if null_v { null() } else { strs.as_ptr() },
                )
            }
        };
        self.note("fmi2Set*", s, Some(k));
    }

    unsafe fn get(&mut self, k: usize, op: usize) {
        let api = *self.live[k].inst.api();
        let c = self.live[k].inst.c;
        let n = *self.rng.pick(&[0, 1, 2, 4, 8]);
        let null_vr = self.rng.chance(0.04);
        let null_v = self.rng.chance(0.04);
        let ty = *self
            .rng
            .pick(&[Ty::Real, Ty::Real, Ty::Integer, Ty::Boolean, Ty::String]);
        let _ = op;
        let vr = self.vrs(ty, n);
        let vp = if null_vr { null() } else { vr.as_ptr() };
        let s = match ty {
            Ty::Real => {
                let mut v = vec![0.0; n];
                let s =
                    (api.fmi2GetReal)(c, vp, n, if null_v { null_mut() } else { v.as_mut_ptr() });
                if s <= fmi2Warning
                    && !self.live[k].forged
                    && v.iter().any(|x| x.is_nan())
                    && self.nan_outputs.len() < 20
                {
                    let names: Vec<_> = vr
                        .iter()
                        .map(|&r| self.var_of(Ty::Real, r).map(|v| v.name.clone()))
                        .collect();
                    self.nan_outputs.push(format!("{names:?} = {v:?}"));
                }
                s
            }
            Ty::Integer | Ty::Boolean => {
                let mut v = vec![0; n];
                let f = if ty == Ty::Integer {
                    api.fmi2GetInteger
                } else {
                    api.fmi2GetBoolean
                };
                let s = f(c, vp, n, if null_v { null_mut() } else { v.as_mut_ptr() });
                if ty == Ty::Boolean && s <= fmi2Warning && !self.live[k].forged {
                    assert!(
                        v.iter().all(|&b| b == 0 || b == 1),
                        "{}: fmi2GetBoolean gave {v:?}",
                        self.fmu.id
                    );
                }
                s
            }
            Ty::String => {
                let mut v = vec![null(); n];
                (api.fmi2GetString)(c, vp, n, if null_v { null_mut() } else { v.as_mut_ptr() })
            }
        };
        self.note("fmi2Get*", s, Some(k));
    }

    unsafe fn serialize(&mut self, k: usize) {
        let api = *self.live[k].inst.api();
        let c = self.live[k].inst.c;
        let p = self.some_state(k);
        let mut size = 0usize;
        let null_size = self.rng.chance(0.05);
        let s =
            (api.fmi2SerializedFMUstateSize)(c, p, if null_size { null_mut() } else { &mut size });
        self.note("fmi2SerializedFMUstateSize", s, Some(k));
        if s != fmi2OK {
            return;
        }
        let cap = match self.rng.below(6) {
            0 => size.saturating_sub(1),
            1 => 0,
            2 => size + 17,
            _ => size,
        };
        let mut buf = vec![0xAAu8; cap.max(1)];
        let nullb = self.rng.chance(0.05);
        let s = (api.fmi2SerializeFMUstate)(
            c,
            p,
            if nullb {
                null_mut()
            } else {
                buf.as_mut_ptr() as *mut fmi2Byte
            },
            cap,
        );
        self.note("fmi2SerializeFMUstate", s, Some(k));
        if s == fmi2OK {
            assert!(
                cap >= size && !nullb,
                "{}: serialized into a buffer of {cap} < {size}",
                self.fmu.id
            );
            assert!(
                buf[size..].iter().all(|&b| b == 0xAA),
                "{}: fmi2SerializeFMUstate wrote past the state's size",
                self.fmu.id
            );
            buf.truncate(size);
            if self.live[k].forged_states.contains(&p) {
                // A valid checksum over forged content: keep it out of the pool of valid blobs.
                return;
            }
            if self.blobs.len() < 32 {
                self.blobs.push(buf);
            } else {
                let i = self.rng.below(32);
                self.blobs[i] = buf;
            }
        }
    }

    unsafe fn deserialize(&mut self, k: usize) {
        let api = *self.live[k].inst.api();
        let c = self.live[k].inst.c;
        let mut forged = false;
        let mut bytes: Vec<u8> = if self.blobs.is_empty() || self.rng.chance(0.15) {
            let n = self.rng.below(300);
            let mut b: Vec<u8> = (0..n).map(|_| self.rng.next_u64() as u8).collect();
            if self.rng.chance(0.5) && n >= 8 {
                b[..8].copy_from_slice(b"HILLFMUS");
            }
            b
        } else {
            let mut b = self.rng.pick(&self.blobs).clone();
            match self.rng.below(9) {
                0 => {}
                1 => {
                    let n = self.rng.below(b.len());
                    b.truncate(n);
                }
                2 => b.extend((0..self.rng.below(9) + 1).map(|_| self.rng.next_u64() as u8)),
                3 => {
                    let i = self.rng.below(b.len());
                    b[i] ^= 1 << self.rng.below(8);
                }
                4 => {
                    // A length field made huge.
                    let i = 8 + 4 * self.rng.below(3);
                    b[i..i + 4].copy_from_slice(&u32::MAX.to_le_bytes());
                }
                _ => {
                    // Structure-aware: edit the payload and fix the checksum, so the decoder and
                    // the checks of the decoded state see it.
                    let r = payload_range(&b);
                    for _ in 0..self.rng.below(4) + 1 {
                        let i = r.start + self.rng.below(r.len());
                        b[i] = match self.rng.below(3) {
                            0 => self.rng.next_u64() as u8,
                            1 => b[i] ^ (1 << self.rng.below(8)),
                            _ => *self.rng.pick(&[0, 0xff, 0x7f, 0x80]),
                        };
                    }
                    if self.rng.chance(0.2) {
                        // Truncate or grow the payload, keeping the header consistent.
                        let keep = r.start + self.rng.below(r.len() + 1);
                        b.truncate(keep);
                        if self.rng.chance(0.5) {
                            b.extend((0..self.rng.below(16)).map(|_| self.rng.next_u64() as u8));
                        }
                        let n = (b.len() - r.start) as u64;
                        b[r.start - 8..r.start].copy_from_slice(&n.to_le_bytes());
                        b.extend([0u8; 4]);
                    }
                    fix_crc(&mut b);
                    forged = true;
                }
            }
            b
        };
        let mut s_ptr = if self.rng.chance(0.8) {
            null_mut()
        } else {
            self.some_state(k)
        };
        let before = s_ptr;
        let (nullb, nulls) = (self.rng.chance(0.03), self.rng.chance(0.03));
        if bytes.is_empty() {
            bytes.reserve(1);
        }
        let s = (api.fmi2DeSerializeFMUstate)(
            c,
            if nullb {
                null()
            } else {
                bytes.as_ptr() as *const fmi2Byte
            },
            bytes.len(),
            if nulls { null_mut() } else { &mut s_ptr },
        );
        self.note("fmi2DeSerializeFMUstate", s, Some(k));
        if s == fmi2OK && !nulls {
            if before.is_null() {
                self.live[k].states.push(s_ptr);
            }
            if forged {
                self.live[k].forged_states.push(s_ptr);
                // Restore it now and then: the model must cope with whatever the decoder accepted.
                if self.rng.chance(0.5) {
                    let s = (api.fmi2SetFMUstate)(c, s_ptr);
                    self.note("fmi2SetFMUstate(forged)", s, Some(k));
                    self.live[k].forged = true;
                }
            }
        }
    }
}

fn run(id: &'static str, calls: u64, seed: u64) -> (String, Vec<String>) {
    let _watchdog = watchdog(id);
    let fmu = load(id);
    let mut f = Fuzz::new(fmu, seed);
    let t0 = std::time::Instant::now();
    while f.calls < calls {
        f.step();
    }
    for mut l in f.live.drain(..) {
        l.inst.free();
    }
    let secs = t0.elapsed().as_secs_f64();
    let mut problems = Vec::new();
    if !f.fatal.is_empty() {
        problems.push(format!(
            "{id}: fmi2Fatal (a panic inside the FMU):\n{}",
            f.fatal.join("\n")
        ));
    }
    if !f.silent_errors.is_empty() {
        problems.push(format!(
            "{id}: fmi2Error without a logged message: {:?}",
            f.silent_errors
        ));
    }
    if !f.nan_outputs.is_empty() {
        problems.push(format!(
            "{id}: NaN returned by a successful getter: {:?}",
            f.nan_outputs
        ));
    }
    let names = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"];
    let fmt = |a: &[u64; 6]| {
        names
            .iter()
            .zip(a)
            .filter(|(_, &n)| n > 0)
            .map(|(s, n)| format!("{s} {n}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut out = format!(
        "{id}: {} calls in {secs:.1} s, seed {seed}: {}; fmi2Fatal after a forged state: {}\n",
        f.calls,
        fmt(&f.statuses),
        f.forged_fatal
    );
    if std::env::var_os("HILL_FUZZ_VERBOSE").is_some() {
        for (k, a) in &f.per_fn {
            out.push_str(&format!("    {k:<40} {}\n", fmt(a)));
        }
    }
    (out, problems)
}

#[test]
fn random_call_sequences_never_crash_and_always_explain_errors() {
    let calls = env_u64("HILL_FUZZ_CALLS", 20_000);
    let seed = env_u64("HILL_FUZZ_SEED", 1);
    let mut problems = Vec::new();
    let only = std::env::var("HILL_FUZZ_FMUS").unwrap_or_default();
    for id in fmus().filter(|id| only.is_empty() || only.split(',').any(|o| o == *id)) {
        let (out, p) = run(id, calls, seed);
        println!("{out}");
        problems.extend(p);
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn extreme_start_times_and_step_sizes_return() {
    // Each call must return (the watchdog aborts after 60 s without progress) with a status; the
    // result is printed for the README table.
    let _watchdog = watchdog("extreme");
    for id in fmus() {
        let fmu = load(id);
        let mut line = format!("{id}:");
        for t0 in [0.0, 1e9, 1e15, 1e300, -1e300] {
            for h in [1e-3, 5e-324, 1e-300, 1e3, 1e300, f64::MAX] {
                if std::env::var_os("HILL_FUZZ_VERBOSE").is_some() {
                    eprintln!("{id}: t0 = {t0:e}, h = {h:e}");
                }
                let inst = Inst::new(fmu, "extreme");
                let s = unsafe {
                    (inst.api().fmi2SetupExperiment)(inst.c, fmi2False, 0.0, t0, fmi2False, 0.0)
                };
                assert_eq!(s, fmi2OK);
                assert_eq!(inst.enter_init(), fmi2OK);
                let s = inst.exit_init();
                let t = std::time::Instant::now();
                CURRENT_H.store(h.to_bits(), Relaxed);
                let step = if s <= fmi2Warning {
                    inst.do_step(t0, h)
                } else {
                    -s
                };
                PROGRESS.fetch_add(1, Relaxed);
                let msgs = inst.sink.take();
                if step == fmi2Error {
                    assert!(
                        msgs.iter().any(|m| m.status == fmi2Error),
                        "{id}: t0 {t0} h {h}: no message"
                    );
                }
                if step <= fmi2Warning {
                    for v in fmu
                        .vars
                        .iter()
                        .filter(|v| v.causality == "output" && v.ty == Ty::Real)
                    {
                        let x = inst.get(&v.name);
                        assert!(
                            !x.is_nan(),
                            "{id}: t0 {t0} h {h}: {} = NaN after fmi2DoStep returned {step}",
                            v.name
                        );
                    }
                }
                line.push_str(&format!(
                    " [{t0:e},{h:e}]={step}/{:.2}s",
                    t.elapsed().as_secs_f64()
                ));
            }
        }
        println!("{line}");
    }
}
