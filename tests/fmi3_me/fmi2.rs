//! [`derivatives_equal_fmi2`]: the FMI 3.0 Model Exchange derivatives and event indicators bit
//! for bit against the FMI 2.0 Model Exchange of the same FMU (target/fmu/<id>.fmu).

use super::*;

/// The FMI 2.0 Model Exchange instance of the same FMU (target/fmu/<id>.fmu).
pub(super) struct Me2 {
    pub(super) i: capi::Inst,
    get_dx: unsafe extern "C" fn(fmi2Component, *mut f64, usize) -> fmi2Status,
    get_z: unsafe extern "C" fn(fmi2Component, *mut f64, usize) -> fmi2Status,
    pub(super) set_x: unsafe extern "C" fn(fmi2Component, *const f64, usize) -> fmi2Status,
    set_t: unsafe extern "C" fn(fmi2Component, f64) -> fmi2Status,
}

pub(super) fn me2(id: &str) -> Me2 {
    let m = me2_initializing(id);
    macro_rules! sym {
        ($n:literal) => {
            unsafe { *m.i.fmu.lib.get(concat!($n, "\0").as_bytes()).unwrap() }
        };
    }
    type E = unsafe extern "C" fn(fmi2Component, *mut fmi2EventInfo) -> fmi2Status;
    let nds: E = sym!("fmi2NewDiscreteStates");
    type F = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
    let ect: F = sym!("fmi2EnterContinuousTimeMode");
    assert_eq!(m.i.exit_init(), fmi2OK);
    let mut info = std::mem::MaybeUninit::<fmi2EventInfo>::uninit();
    assert_eq!(unsafe { nds(m.i.c, info.as_mut_ptr()) }, fmi2OK);
    assert_eq!(unsafe { ect(m.i.c) }, fmi2OK);
    m
}

/// The FMI 2.0 Model Exchange instance of the same FMU in Initialization Mode.
pub(super) fn me2_initializing(id: &str) -> Me2 {
    let fmu = capi::load(id);
    let sink = Box::new(Sink::default());
    let cb = capi::Callbacks {
        logger: Some(capi::logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        env: &*sink as *const Sink as *mut c_void,
    };
    let (name, guid) = (
        CString::new("me2").unwrap(),
        CString::new(fmu.guid.as_str()).unwrap(),
    );
    let c = unsafe {
        (fmu.api.fmi2Instantiate)(
            name.as_ptr(),
            fmi2ModelExchange,
            guid.as_ptr(),
            null(),
            &cb,
            fmi2False,
            fmi2True,
        )
    };
    assert!(!c.is_null(), "{id}: {:?}", sink.take());
    let i = capi::Inst::adopt(fmu, c, sink);
    macro_rules! sym {
        ($n:literal) => {
            unsafe { *fmu.lib.get(concat!($n, "\0").as_bytes()).unwrap() }
        };
    }
    let m = Me2 {
        i,
        get_dx: sym!("fmi2GetDerivatives"),
        get_z: sym!("fmi2GetEventIndicators"),
        set_x: sym!("fmi2SetContinuousStates"),
        set_t: sym!("fmi2SetTime"),
    };
    assert_eq!(m.i.setup(0.0), fmi2OK);
    assert_eq!(m.i.enter_init(), fmi2OK);
    m
}

/// The continuous inputs driven in [`derivatives_equal_fmi2`], with values in their ranges.
pub(super) fn driven(id: &str) -> &'static [(&'static str, [f64; 3])] {
    match id {
        "muscle" => &[("u", [0.2, 0.6, 0.95]), ("l_MTC", [0.33, 0.34, 0.345])],
        "pendulum" => &[("tau", [1.0, -2.0, 5.0]), ("F_flexor", [0.0, 100.0, 300.0])],
        _ => &[("activation", [0.3, 0.8, 1.0]), ("F_ext", [2.0, 5.0, 8.0])],
    }
}

#[test]
fn derivatives_equal_fmi2() {
    let mut points = 0;
    for id in ME_FMUS {
        let fmu = load(id);
        let three = I::me(&fmu);
        three.start();
        let two = me2(id);
        let (_, x0) = three.vec("fmi3GetContinuousStates", fmu.nx);
        for k in 0..3 {
            for (t, scale) in [(0.0, 1.0), (0.25, 1.001), (0.7, 0.999), (1.3, 1.002)] {
                let x: Vec<f64> = x0.iter().map(|v| v * scale).collect();
                assert_eq!(three.set_time(t), OK);
                assert_eq!(unsafe { (two.set_t)(two.i.c, t) }, fmi2OK);
                for (name, vals) in driven(id) {
                    assert_eq!(three.set(name, vals[k]), OK, "{id}: {name}");
                    assert_eq!(two.i.set(name, vals[k]), fmi2OK, "{id}: {name}");
                }
                assert_eq!(three.set_x(&x), OK);
                assert_eq!(unsafe { (two.set_x)(two.i.c, x.as_ptr(), x.len()) }, fmi2OK);
                let (s, dx3) = three.vec("fmi3GetContinuousStateDerivatives", fmu.nx);
                let (s2, z3) = three.vec("fmi3GetEventIndicators", fmu.nz);
                let mut dx2 = vec![f64::NAN; fmu.nx];
                let mut z2 = vec![f64::NAN; fmu.nz];
                let s3 = unsafe { (two.get_dx)(two.i.c, dx2.as_mut_ptr(), fmu.nx) };
                let s4 = unsafe { (two.get_z)(two.i.c, z2.as_mut_ptr(), fmu.nz) };
                assert_eq!((s, s2, s3, s4), (OK, OK, fmi2OK, fmi2OK), "{id} t = {t}");
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&dx3),
                    bits(&dx2),
                    "{id}: derivatives at t = {t}, x = {x:?}"
                );
                assert_eq!(
                    bits(&z3),
                    bits(&z2),
                    "{id}: event indicators at t = {t}, x = {x:?}"
                );
                // The indicator variables give the same values.
                let f: FGetF64 = f!(fmu, "fmi3GetFloat64" => FGetF64);
                let vrs: Vec<u32> = fmu
                    .vars
                    .iter()
                    .filter(|v| v.0.starts_with("z_"))
                    .map(|v| v.1)
                    .collect();
                let mut zv = vec![f64::NAN; vrs.len()];
                assert_eq!(
                    unsafe { f(three.c, vrs.as_ptr(), vrs.len(), zv.as_mut_ptr(), zv.len()) },
                    OK
                );
                assert_eq!(bits(&zv), bits(&z3), "{id}");
                points += 1;
            }
        }
    }
    println!(
        "fmi3 ME derivatives and event indicators bit-identical to FMI 2.0 at {points} points"
    );
}
