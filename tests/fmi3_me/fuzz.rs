//! The random calls of the FMI 3.0 Model Exchange fuzz ([`call`]) and the fuzz itself
//! ([`fuzz`], the runner of tests/common/callorder).

use super::*;

/// The time of the fuzz's instance.
#[derive(Default)]
pub struct Time(f64);

/// A call of `f` with random arguments: with a chance of 0.15 bad ones (NaN, infinite states,
/// one element too many, null pointers), else valid ones.
pub fn call(i: &I, f: &str, rng: &mut Rng, t: &mut Time) -> i32 {
    let bad = rng.chance(0.15);
    let (fmu, nx, nz) = (i.fmu, i.fmu.nx, i.fmu.nz);
    let n = |want: usize, rng: &mut Rng| {
        if bad && rng.chance(0.5) {
            want + 1
        } else {
            want
        }
    };
    match f {
        "fmi3SetTime" => {
            t.0 += rng.range(0.0, 0.01);
            i.set_time(if bad { f64::NAN } else { t.0 })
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
            let len = n(nx, rng);
            let p = if bad && rng.chance(0.3) {
                null()
            } else {
                x.as_ptr()
            };
            i.sink.clear();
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
            let len = n(want, rng);
            let mut v = vec![0.0; len];
            let p = if bad && rng.chance(0.3) {
                null_mut()
            } else {
                v.as_mut_ptr()
            };
            unsafe { g(i.c, p, len) }
        }
        "fmi3GetDirectionalDerivative" | "fmi3GetAdjointDerivative" if bad => {
            // Random value references (unknown ones, time, inputs as unknowns), wrong lengths,
            // null arrays.
            let g: FDer = f!(fmu, f => FDer);
            let top = fmu.vars.len() + 3;
            let z = [rng.below(top) as u32, rng.below(top) as u32];
            let u = [rng.below(top) as u32];
            let seed = [1.0, -1.0];
            let mut out = [0.0; 2];
            let sp = if rng.chance(0.3) {
                null()
            } else {
                seed.as_ptr()
            };
            let (ns, nout) = if f == "fmi3GetAdjointDerivative" {
                (2, 1)
            } else {
                (1, 2)
            };
            unsafe {
                g(
                    i.c,
                    z.as_ptr(),
                    2,
                    u.as_ptr(),
                    1,
                    sp,
                    n(ns, rng).min(2),
                    out.as_mut_ptr(),
                    nout,
                )
            }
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
        _ => {
            if f == "fmi3Reset" || f == "fmi3EnterInitializationMode" {
                t.0 = 0.0;
            }
            super::call(i, f)
        }
    }
}

/// Random calls of the ME functions and the shared ones (`FMI3_ME_FUZZ_CALLS` per FMU, default
/// 10 000), each status and the state after each call checked against the table's state machine.
#[test]
fn fuzz() {
    let calls = Fuzz::calls_from_env("FMI3_ME_FUZZ_CALLS", 10_000);
    let mut statuses = [0u64; 5];
    for id in ME_FMUS {
        let cfg = Fuzz {
            calls,
            seed: 0x2545_f491_4f6c_dd1d ^ u64::from(crc32fast::hash(id.as_bytes())),
            weights: &[],
            fresh: 0.002,
            leave_error: None,
        };
        let counts = callorder::fuzz(&Me3::new(id), &cfg);
        for (a, b) in statuses.iter_mut().zip(counts) {
            *a += b;
        }
    }
    let total: u64 = statuses.iter().sum();
    println!("fmi3 ME fuzz: {total} calls over {} FMUs, statuses OK/Warning/Discard/Error/Fatal = {statuses:?}", ME_FMUS.len());
    assert_eq!(total, (calls * ME_FMUS.len()) as u64);
}
