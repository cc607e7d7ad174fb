//! fmi2GetDirectionalDerivative of the packaged FMUs through the C ABI (`target/fmu/<id>.fmu`,
//! tests/capi), in Model Exchange and co-simulation, for the three FMUs with analytic partials
//! (muscle, contractile_element, pendulum):
//!
//! - the Jacobian of the state derivatives and Real outputs by the states and Real inputs (one
//!   unit seed per known) against central finite differences of fmi2GetReal after
//!   fmi2SetContinuousStates / fmi2SetReal (Richardson-extrapolated, steps 1e-4 and 5e-5 of the
//!   known's magnitude): 1e-6 relative, at points away from the force-velocity kink;
//! - the union of the non-zero entries over the points equals the ModelStructure's
//!   `dependencies` (Outputs and Derivatives, restricted to the states and Real inputs);
//! - a seed of zeros gives zeros, a combined seed the combination of the columns;
//! - the guard: unknown value references, a parameter as known, an input as unknown, null
//!   arrays (fmi2Error naming the reference), and the call before initialization (illegal call
//!   sequence); an FMU without partials answers "not supported".
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod capi;

use capi::*;
use fmi_export::ffi::*;
use std::collections::{BTreeSet, HashMap};
use std::ffi::CString;
use std::os::raw::c_void;
use std::ptr::{null, null_mut};

/// The ModelStructure of an FMU's modelDescription.xml: the unknowns (the 1-based indices of
/// the derivatives and Real outputs), the states (the variables a derivative points to), and the
/// declared dependencies of each unknown.
struct Structure {
    unknowns: Vec<usize>,
    /// The derivatives in the order of the state vector.
    derivatives: Vec<usize>,
    states: Vec<usize>,
    deps: HashMap<usize, BTreeSet<usize>>,
}

fn structure(id: &str) -> Structure {
    let xml = std::fs::read_to_string(root().join(format!("modelDescription/{id}.xml"))).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let svs: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("ScalarVariable"))
        .collect();
    // The <Derivatives> in order (the order of the state vector), each with derivative="k":
    // state k.
    let derivatives: Vec<usize> = doc
        .descendants()
        .find(|n| n.has_tag_name("Derivatives"))
        .unwrap()
        .children()
        .filter(|n| n.has_tag_name("Unknown"))
        .map(|u| u.attribute("index").unwrap().parse().unwrap())
        .collect();
    let states: Vec<usize> = derivatives
        .iter()
        .map(|&d| {
            svs[d - 1]
                .children()
                .find(|n| n.has_tag_name("Real"))
                .and_then(|r| r.attribute("derivative"))
                .unwrap()
                .parse()
                .unwrap()
        })
        .collect();
    let mut deps: HashMap<usize, BTreeSet<usize>> = HashMap::new();
    let mut unknowns = Vec::new();
    for list in ["Outputs", "Derivatives"] {
        let Some(el) = doc.descendants().find(|n| n.has_tag_name(list)) else {
            continue;
        };
        for u in el.children().filter(|n| n.has_tag_name("Unknown")) {
            let index: usize = u.attribute("index").unwrap().parse().unwrap();
            let is_real = svs[index - 1].children().any(|n| n.has_tag_name("Real"));
            if !is_real {
                continue;
            }
            let d: BTreeSet<usize> = u
                .attribute("dependencies")
                .unwrap_or("")
                .split_whitespace()
                .map(|s| s.parse().unwrap())
                .collect();
            if let Some(prev) = deps.insert(index, d.clone()) {
                assert_eq!(
                    prev, d,
                    "{id}: {index} differs between Outputs and Derivatives"
                );
            } else {
                unknowns.push(index);
            }
        }
    }
    assert_eq!(
        derivatives.iter().filter(|d| unknowns.contains(d)).count(),
        derivatives.len()
    );
    Structure {
        unknowns,
        derivatives,
        states,
        deps,
    }
}

/// A Model Exchange instance (fmuType fmi2ModelExchange).
fn instantiate_me(fmu: &'static Fmu) -> Inst {
    let sink = Box::new(Sink::default());
    let cb = Callbacks {
        logger: Some(logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        env: &*sink as *const Sink as *mut c_void,
    };
    let name = CString::new("dd").unwrap();
    let guid = CString::new(fmu.guid.as_str()).unwrap();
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
    assert!(!c.is_null(), "{}: {:?}", fmu.id, sink.take());
    Inst::adopt(fmu, c, sink)
}

fn sym<T: Copy>(fmu: &Fmu, name: &str) -> T {
    unsafe { *fmu.lib.get::<T>(format!("{name}\0").as_bytes()).unwrap() }
}

type FVec = unsafe extern "C" fn(fmi2Component, *mut f64, usize) -> fmi2Status;
type FSetX = unsafe extern "C" fn(fmi2Component, *const f64, usize) -> fmi2Status;
type FEvent = unsafe extern "C" fn(fmi2Component, *mut fmi2EventInfo) -> fmi2Status;
type F0 = unsafe extern "C" fn(fmi2Component) -> fmi2Status;

/// One test point: parameters set before initialization, then (ME) the states and the inputs.
struct Point {
    params: &'static [(&'static str, f64)],
    x: &'static [f64],
    inputs: &'static [(&'static str, f64)],
}

fn points(id: &str) -> Vec<Point> {
    const NONE: &[(&str, f64)] = &[];
    match id {
        "muscle" => vec![
            Point {
                params: NONE,
                x: &[0.095, 0.8],
                inputs: &[("u", 0.3), ("l_MTC", 0.335), ("v_MTC", -0.1)],
            },
            Point {
                params: NONE,
                x: &[0.1005, 0.05],
                inputs: &[("u", 0.5), ("l_MTC", 0.35), ("v_MTC", 0.05)],
            },
            Point {
                params: NONE,
                x: &[0.11, 0.3],
                inputs: &[("u", 0.1), ("l_MTC", 0.35), ("v_MTC", -0.3)],
            },
            Point {
                params: NONE,
                x: &[0.085, 0.6],
                inputs: &[("u", 0.9), ("l_MTC", 0.33), ("v_MTC", 0.2)],
            },
        ],
        "contractile_element" => [(1.0, 1.0), (1.0, 0.0), (0.0, 1.0), (0.0, 0.0)]
            .iter()
            .map(|&(mode, clamped)| Point {
                params: match (mode == 1.0, clamped == 1.0) {
                    (true, true) => &[("se_mode", 1.0), ("kappa_v", 0.2), ("clamped", 1.0)],
                    (true, false) => &[("se_mode", 1.0), ("kappa_v", 0.2), ("clamped", 0.0)],
                    (false, true) => &[("se_mode", 0.0), ("kappa_v", 0.2), ("clamped", 1.0)],
                    (false, false) => &[("se_mode", 0.0), ("kappa_v", 0.2), ("clamped", 0.0)],
                },
                x: &[0.1, 0.203],
                inputs: &[("activation", 0.7), ("F_ext", 6.0)],
            })
            .collect(),
        "pendulum" => vec![
            Point {
                params: &[("r_moment", 0.08)],
                x: &[0.1, -0.4],
                inputs: &[("tau", 3.0), ("F_flexor", 120.0), ("F_extensor", 80.0)],
            },
            Point {
                params: &[("r_moment", 0.08)],
                x: &[-0.3, 1.2],
                inputs: &[("tau", -2.0), ("F_flexor", 60.0), ("F_extensor", 150.0)],
            },
        ],
        _ => panic!("{id}"),
    }
}

const WITH_PARTIALS: [&str; 3] = ["muscle", "contractile_element", "pendulum"];

/// Set a parameter or input of any type by name.
fn set_any(i: &Inst, name: &str, x: f64) {
    let v = i.fmu.var(name);
    let s = match v.ty {
        Ty::Real => i.set_real(&[v.vr], &[x]),
        Ty::Integer => i.set_integer(&[v.vr], &[x as i32]),
        Ty::Boolean => i.set_boolean(&[v.vr], &[x as i32]),
        Ty::String => panic!("{name}"),
    };
    assert_eq!(s, fmi2OK, "{name}: {:?}", i.sink.take());
}

/// fmi2GetDirectionalDerivative for the unknowns `z` and knowns `u` with `seed`.
fn dd(i: &Inst, z: &[u32], u: &[u32], seed: &[f64]) -> (fmi2Status, Vec<f64>) {
    let mut out = vec![f64::NAN; z.len()];
    let s = unsafe {
        (i.api().fmi2GetDirectionalDerivative)(
            i.c,
            z.as_ptr(),
            z.len(),
            u.as_ptr(),
            u.len(),
            seed.as_ptr(),
            out.as_mut_ptr(),
        )
    };
    (s, out)
}

/// The Jacobian, column by column (unit seeds).
fn jacobian(i: &Inst, z: &[u32], u: &[u32]) -> Vec<Vec<f64>> {
    let mut cols = Vec::new();
    for k in 0..u.len() {
        let mut seed = vec![0.0; u.len()];
        seed[k] = 1.0;
        let (s, col) = dd(i, z, u, &seed);
        assert_eq!(s, fmi2OK, "{}: {:?}", i.fmu.id, i.sink.take());
        cols.push(col);
    }
    // rows by columns
    (0..z.len())
        .map(|r| cols.iter().map(|c| c[r]).collect())
        .collect()
}

/// The largest relative deviation of `an` from `fd` (of max(|fd|, |an|, 1e-6)); panics above
/// `tol` with the entry.
fn compare(
    id: &str,
    what: &str,
    an: &[Vec<f64>],
    fd: &[Vec<f64>],
    names: (&[String], &[String]),
    tol: f64,
) -> f64 {
    let mut worst = 0.0_f64;
    for (r, (ra, rf)) in an.iter().zip(fd).enumerate() {
        for (k, (a, f)) in ra.iter().zip(rf).enumerate() {
            let rel = (a - f).abs() / a.abs().max(f.abs()).max(1e-6);
            assert!(
                rel <= tol,
                "{id} {what}: d {} / d {}: fmi2GetDirectionalDerivative {a}, central difference {f} (rel {rel:e})",
                names.0[r],
                names.1[k]
            );
            worst = worst.max(rel);
        }
    }
    worst
}

/// Richardson-extrapolated central differences of `eval` in each of the knowns `base`.
fn central(
    base: &[f64],
    eval: &mut dyn FnMut(usize, f64) -> Vec<f64>,
    rows: usize,
) -> Vec<Vec<f64>> {
    let mut fd = vec![vec![0.0; base.len()]; rows];
    for (k, &b) in base.iter().enumerate() {
        let h = 1e-4 * b.abs().max(1e-3);
        let (p1, m1) = (eval(k, b + h), eval(k, b - h));
        let (p2, m2) = (eval(k, b + h / 2.0), eval(k, b - h / 2.0));
        for r in 0..rows {
            let d1 = (p1[r] - m1[r]) / (2.0 * h);
            let d2 = (p2[r] - m2[r]) / h;
            fd[r][k] = (4.0 * d2 - d1) / 3.0;
        }
        eval(k, b); // back to the point
    }
    fd
}

#[test]
fn model_exchange_jacobian_matches_central_differences_and_the_dependencies() {
    for id in WITH_PARTIALS {
        let fmu = load(id);
        assert!(fmu.directional, "{id}");
        let st = structure(id);
        let vr_of = |index: usize| fmu.vars[index - 1].vr;
        let name_of = |index: usize| fmu.vars[index - 1].name.clone();
        let inputs: Vec<usize> = fmu
            .vars
            .iter()
            .enumerate()
            .filter(|(_, v)| v.ty == Ty::Real && v.causality == "input")
            .map(|(k, _)| k + 1)
            .collect();
        let knowns: Vec<usize> = st.states.iter().chain(&inputs).copied().collect();
        let z: Vec<u32> = st.unknowns.iter().map(|&i| vr_of(i)).collect();
        let u: Vec<u32> = knowns.iter().map(|&i| vr_of(i)).collect();
        let names = (
            st.unknowns.iter().map(|&i| name_of(i)).collect::<Vec<_>>(),
            knowns.iter().map(|&i| name_of(i)).collect::<Vec<_>>(),
        );
        let nx = st.states.len();
        let mut nonzero = vec![vec![false; knowns.len()]; z.len()];
        let mut worst = 0.0_f64;
        for p in points(id) {
            let i = instantiate_me(fmu);
            assert_eq!(i.setup(0.0), fmi2OK);
            assert_eq!(i.enter_init(), fmi2OK);
            for &(n, x) in p.params {
                set_any(&i, n, x);
            }
            assert_eq!(i.exit_init(), fmi2OK, "{id}: {:?}", i.sink.take());
            let mut info = fmi2EventInfo::default();
            assert_eq!(
                unsafe { sym::<FEvent>(fmu, "fmi2NewDiscreteStates")(i.c, &mut info) },
                fmi2OK
            );
            assert_eq!(
                unsafe { sym::<F0>(fmu, "fmi2EnterContinuousTimeMode")(i.c) },
                fmi2OK
            );
            let set_x: FSetX = sym(fmu, "fmi2SetContinuousStates");
            let get_dx: FVec = sym(fmu, "fmi2GetDerivatives");
            assert_eq!(unsafe { set_x(i.c, p.x.as_ptr(), nx) }, fmi2OK);
            for &(n, x) in p.inputs {
                set_any(&i, n, x);
            }
            // The derivatives are the derivative variables' values.
            let mut dx = vec![0.0; nx];
            assert_eq!(unsafe { get_dx(i.c, dx.as_mut_ptr(), nx) }, fmi2OK);
            let jac = jacobian(&i, &z, &u);
            // Central differences of fmi2GetReal (derivatives and outputs) and fmi2GetDerivatives.
            let base: Vec<f64> =
                p.x.iter()
                    .copied()
                    .chain(inputs.iter().map(|&k| i.get(&fmu.vars[k - 1].name)))
                    .collect();
            let mut x = p.x.to_vec();
            let mut eval = |k: usize, val: f64| -> Vec<f64> {
                if k < nx {
                    x[k] = val;
                    assert_eq!(unsafe { set_x(i.c, x.as_ptr(), nx) }, fmi2OK);
                } else {
                    assert_eq!(i.set_real(&[u[k]], &[val]), fmi2OK);
                }
                let mut y = vec![0.0; z.len()];
                assert_eq!(i.get_real(&z, &mut y), fmi2OK, "{:?}", i.sink.take());
                let mut d = vec![0.0; nx];
                assert_eq!(unsafe { get_dx(i.c, d.as_mut_ptr(), nx) }, fmi2OK);
                for (q, dv) in st.derivatives.iter().zip(&d) {
                    let r = st.unknowns.iter().position(|u| u == q).unwrap();
                    assert_eq!(y[r].to_bits(), dv.to_bits(), "{id}");
                }
                y
            };
            let fd = central(&base, &mut eval, z.len());
            worst = worst.max(compare(id, "ME", &jac, &fd, (&names.0, &names.1), 1e-6));
            for (r, row) in jac.iter().enumerate() {
                for (k, a) in row.iter().enumerate() {
                    nonzero[r][k] |= *a != 0.0;
                }
            }
            // A zero seed gives zeros; a combined seed the combination of the columns.
            let (s, zero) = dd(&i, &z, &u, &vec![0.0; u.len()]);
            assert_eq!(s, fmi2OK);
            assert!(zero.iter().all(|&v| v == 0.0), "{id}: {zero:?}");
            let seed: Vec<f64> = (0..u.len()).map(|k| 0.5 - k as f64 * 0.3).collect();
            let (s, comb) = dd(&i, &z, &u, &seed);
            assert_eq!(s, fmi2OK);
            for (r, c) in comb.iter().enumerate() {
                let want: f64 = jac[r].iter().zip(&seed).map(|(a, b)| a * b).sum();
                assert!(
                    (c - want).abs() <= 1e-12 * want.abs().max(1e-12),
                    "{id}: {c} {want}"
                );
            }
        }
        // The measured pattern is the ModelStructure's.
        for (r, &q) in st.unknowns.iter().enumerate() {
            let measured: BTreeSet<usize> = knowns
                .iter()
                .enumerate()
                .filter(|(k, _)| nonzero[r][*k])
                .map(|(_, &k)| k)
                .collect();
            let declared: BTreeSet<usize> = st.deps[&q]
                .iter()
                .copied()
                .filter(|k| knowns.contains(k))
                .collect();
            assert_eq!(measured, declared, "{id}: dependencies of {}", name_of(q));
        }
        println!("{id}: Model Exchange, max relative deviation from central differences {worst:e}");
    }
}

#[test]
fn co_simulation_jacobian_by_the_inputs_matches_central_differences() {
    for id in WITH_PARTIALS {
        let fmu = load(id);
        let outputs: Vec<&Var> = fmu.vars_where(Ty::Real, "output");
        let inputs: Vec<&Var> = fmu.vars_where(Ty::Real, "input");
        let z: Vec<u32> = outputs.iter().map(|v| v.vr).collect();
        let u: Vec<u32> = inputs.iter().map(|v| v.vr).collect();
        let names = (
            outputs.iter().map(|v| v.name.clone()).collect::<Vec<_>>(),
            inputs.iter().map(|v| v.name.clone()).collect::<Vec<_>>(),
        );
        let mut worst = 0.0_f64;
        for p in points(id) {
            let i = Inst::new(fmu, "dd-cs");
            assert_eq!(i.setup(0.0), fmi2OK);
            assert_eq!(i.enter_init(), fmi2OK);
            // The inputs are set after the step only: the muscle's input hold takes a value
            // set again with the same bits as not set (l_MTC then moves on with v_MTC).
            for &(n, x) in p.params {
                set_any(&i, n, x);
            }
            if id == "muscle" {
                // Start at the point's state (not the static equilibrium, where v_CE is at the
                // kink).
                set_any(&i, "init_equilibrium", 0.0);
                set_any(&i, "l_CE_start", p.x[0]);
                set_any(&i, "gamma_start", p.x[1]);
            }
            assert_eq!(i.exit_init(), fmi2OK, "{id}: {:?}", i.sink.take());
            assert!(
                i.do_step(0.0, 1e-6) <= fmi2Warning,
                "{id}: {:?}",
                i.sink.take()
            );
            for &(n, x) in p.inputs {
                set_any(&i, n, x);
            }
            let jac = jacobian(&i, &z, &u);
            let base: Vec<f64> = inputs.iter().map(|v| i.get(&v.name)).collect();
            let mut eval = |k: usize, val: f64| -> Vec<f64> {
                assert_eq!(i.set_real(&[u[k]], &[val]), fmi2OK);
                let mut y = vec![0.0; z.len()];
                assert_eq!(i.get_real(&z, &mut y), fmi2OK, "{:?}", i.sink.take());
                y
            };
            let fd = central(&base, &mut eval, z.len());
            worst = worst.max(compare(id, "CS", &jac, &fd, (&names.0, &names.1), 1e-6));
        }
        println!("{id}: co-simulation, max relative deviation from central differences {worst:e}");
    }
}

/// A fresh ME instance in Continuous-Time Mode at the start values.
fn running(id: &str) -> Inst {
    let fmu = load(id);
    let i = instantiate_me(fmu);
    assert_eq!(i.setup(0.0), fmi2OK);
    assert_eq!(i.enter_init(), fmi2OK);
    assert_eq!(i.exit_init(), fmi2OK);
    i.sink.clear();
    i
}

/// The last message that is no status trace.
fn message(i: &Inst) -> String {
    i.sink
        .take()
        .iter()
        .rev()
        .find(|m| !m.text.contains(" -> fmi2"))
        .map(|m| m.text.clone())
        .unwrap_or_default()
}

#[test]
fn bad_arguments_are_errors_naming_the_reference() {
    for id in WITH_PARTIALS {
        let fmu = load(id);
        let out = fmu.first(Ty::Real, "output").unwrap();
        let input = fmu.first(Ty::Real, "input").unwrap();
        let param = fmu.first(Ty::Real, "parameter").unwrap();
        let expect = |z: &[u32], u: &[u32], what: &str| {
            let i = running(id);
            let (s, _) = dd(&i, z, u, &vec![1.0; u.len()]);
            let m = message(&i);
            assert_eq!(s, fmi2Error, "{id}: {z:?} {u:?}");
            assert!(m.contains(what), "{id}: {m}");
        };
        expect(&[9999], &[input.vr], "unknown value reference 9999");
        expect(&[out.vr], &[9999], "unknown value reference 9999");
        expect(
            &[out.vr],
            &[param.vr],
            &format!("value reference {} ({})", param.vr, param.name),
        );
        expect(
            &[input.vr],
            &[input.vr],
            &format!(
                "value reference {} ({}) is no unknown",
                input.vr, input.name
            ),
        );
        // Null arrays with n > 0.
        let nulls: [(bool, bool, bool, bool); 4] = [
            (true, false, false, false),
            (false, true, false, false),
            (false, false, true, false),
            (false, false, false, true),
        ];
        for (nz, nu, ns, no) in nulls {
            let i = running(id);
            let (zv, uv, seed) = ([out.vr], [input.vr], [1.0]);
            let mut o = [0.0];
            let s = unsafe {
                (i.api().fmi2GetDirectionalDerivative)(
                    i.c,
                    if nz { null() } else { zv.as_ptr() },
                    1,
                    if nu { null() } else { uv.as_ptr() },
                    1,
                    if ns { null() } else { seed.as_ptr() },
                    if no { null_mut() } else { o.as_mut_ptr() },
                )
            };
            assert_eq!(s, fmi2Error, "{id}");
            assert!(message(&i).contains("null"), "{id}");
        }
        // Before initialization: an illegal call sequence, the state unchanged.
        let i = instantiate_me(fmu);
        let (s, _) = dd(&i, &[out.vr], &[input.vr], &[1.0]);
        assert_eq!(s, fmi2Error);
        assert!(message(&i).contains("Illegal call sequence"), "{id}");
        assert_eq!(i.setup(0.0), fmi2OK);
    }
    // An FMU without partials: "not supported".
    for id in ["delay_pid", "motor_disc_rig"] {
        let fmu = load(id);
        assert!(!fmu.directional, "{id}");
        let i = Inst::new(fmu, "dd");
        assert_eq!(i.setup(0.0), fmi2OK);
        assert_eq!(i.enter_init(), fmi2OK);
        assert_eq!(i.exit_init(), fmi2OK);
        i.sink.clear();
        let out = fmu.first(Ty::Real, "output").unwrap();
        let input = fmu.first(Ty::Real, "input").unwrap();
        let (s, _) = dd(&i, &[out.vr], &[input.vr], &[1.0]);
        assert_eq!(s, fmi2Error);
        assert!(message(&i).contains("not supported"), "{id}");
    }
}
