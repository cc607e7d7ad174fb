//! [`fuzz`]: random calls of the FMI 3.0 Model Exchange functions.

use super::*;

/// Random calls of the ME functions and the shared ones, each status checked against the state
/// machine of [`TABLE`] (the model's state is compared with [`probe`] after every call).
#[test]
fn fuzz() {
    let calls: u64 = std::env::var("FMI3_ME_FUZZ_CALLS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    let fns: Vec<&str> = TABLE.iter().map(|r| r.0).collect();
    let mut statuses = [0u64; 5];
    for id in ME_FMUS {
        let fmu = load(id);
        let mut rng = capi::Rng(0x2545_f491_4f6c_dd1d ^ u64::from(crc32fast::hash(id.as_bytes())));
        let mut i = I::me(&fmu);
        let mut st = Instantiated;
        let mut t = 0.0;
        for _ in 0..calls {
            let f = fns[rng.below(fns.len())];
            let bad = rng.chance(0.15);
            let (nx, nz) = (fmu.nx, fmu.nz);
            let n = |want: usize, rng: &mut capi::Rng| {
                if bad && rng.chance(0.5) {
                    want + 1
                } else {
                    want
                }
            };
            let s = match f {
                "fmi3SetTime" => {
                    t += rng.range(0.0, 0.01);
                    i.set_time(if bad { f64::NAN } else { t })
                }
                "fmi3SetContinuousStates" => {
                    let (_, x) = i.vec("fmi3GetContinuousStates", nx);
                    let x: Vec<f64> = x
                        .iter()
                        .map(|v| {
                            if bad && rng.chance(0.5) {
                                f64::INFINITY
                            } else {
                                v * rng.range(0.98, 1.02)
                            }
                        })
                        .collect();
                    let g: FSetX = f!(fmu, f => FSetX);
                    let len = n(nx, &mut rng);
                    let p = if bad && rng.chance(0.3) {
                        null()
                    } else {
                        x.as_ptr()
                    };
                    if len > x.len() && !p.is_null() {
                        i.set_x(&x[..]) // never read past the array
                    } else {
                        unsafe { g(i.c, p, len) }
                    }
                }
                "fmi3GetContinuousStateDerivatives"
                | "fmi3GetContinuousStates"
                | "fmi3GetNominalsOfContinuousStates"
                | "fmi3GetEventIndicators" => {
                    let want = if f == "fmi3GetEventIndicators" {
                        nz
                    } else {
                        nx
                    };
                    let g: FVec = f!(fmu, f => FVec);
                    let len = n(want, &mut rng);
                    let mut v = vec![0.0; len];
                    let p = if bad && rng.chance(0.3) {
                        null_mut()
                    } else {
                        v.as_mut_ptr()
                    };
                    unsafe { g(i.c, p, len) }
                }
                "fmi3UpdateDiscreteStates" if bad => {
                    let g: FUpd = f!(fmu, f => FUpd);
                    let mut b = false;
                    unsafe { g(i.c, &mut b, null_mut(), &mut b, &mut b, &mut b, null_mut()) }
                }
                "fmi3GetNumberOfContinuousStates" | "fmi3GetNumberOfEventIndicators" if bad => {
                    let g: FNum = f!(fmu, f => FNum);
                    unsafe { g(i.c, null_mut()) }
                }
                "fmi3Reset" | "fmi3EnterInitializationMode" => {
                    t = 0.0;
                    call(&i, f)
                }
                _ => call(&i, f),
            };
            assert!((0..=4).contains(&s), "{id}: {f} gave {s}");
            statuses[s as usize] += 1;
            let msg = i.last_msg();
            assert!(!msg.contains("panic"), "{id}: {msg}");
            if !allowed(f, st) {
                assert_eq!(s, ERROR, "{id}: {f} in {st:?}");
                assert!(
                    msg.contains("Illegal call sequence"),
                    "{id}: {f} in {st:?}: {msg}"
                );
            } else if s <= 1 {
                st = next(f, st);
            } else if s == ERROR {
                st = Error;
            }
            assert_eq!(probe(&i), st, "{id}: after {f} (status {s})");
            if rng.chance(0.002) {
                i = I::me(&fmu);
                st = Instantiated;
                t = 0.0;
            }
        }
    }
    println!("fmi3 ME fuzz: {} calls over {} FMUs, statuses OK/Warning/Discard/Error/Fatal = {statuses:?}", calls * 3, ME_FMUS.len());
    assert_eq!(statuses[4], 0, "no call may be fatal");
}
