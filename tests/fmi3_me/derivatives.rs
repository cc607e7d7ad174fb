//! fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative of the FMI 3.0 Model Exchange
//! FMUs: the forward Jacobian (unit seeds) bit for bit that of fmi2GetDirectionalDerivative of
//! the FMI 2.0 FMU at the same states and inputs, the adjoint with unit seeds its rows (the
//! transpose), a weighted seed the weighted sum, a zero seed zeros, and wrong seed or
//! sensitivity lengths refused. The finite-difference and pattern checks are
//! tests/directional_derivatives.rs (the same binary answers both versions).

use super::fmi2::{driven, me2, me2_initializing};
use super::*;

/// The continuous states of each FMU (the knowns besides the inputs).
fn states(id: &str) -> &'static [&'static str] {
    match id {
        "muscle" => &["l_CE", "gamma"],
        "pendulum" => &["theta", "omega"],
        _ => &["l_AE", "l_CE"],
    }
}

/// (status, sensitivity) of `f` with the seed.
fn call(i: &I, f: &str, z: &[u32], u: &[u32], seed: &[f64], n_sens: usize) -> (i32, Vec<f64>) {
    let g: FDer = f!(i.fmu, f => FDer);
    let mut out = vec![f64::NAN; n_sens];
    let s = unsafe {
        g(
            i.c,
            z.as_ptr(),
            z.len(),
            u.as_ptr(),
            u.len(),
            seed.as_ptr(),
            seed.len(),
            out.as_mut_ptr(),
            n_sens,
        )
    };
    (s, out)
}

#[test]
fn adjoint_is_the_transpose_and_forward_equals_fmi2() {
    for id in ME_FMUS {
        let fmu = load(id);
        let three = I::me(&fmu);
        three.start();
        let two = me2(id);
        let unknown = |v: &&(String, u32, String)| v.2 == "output" || v.0.starts_with("der(");
        let z: Vec<u32> = fmu.vars.iter().filter(unknown).map(|v| v.1).collect();
        let u: Vec<u32> = states(id)
            .iter()
            .map(|n| fmu.vr(n))
            .chain(fmu.vars.iter().filter(|v| v.2 == "input").map(|v| v.1))
            .collect();
        let (_, x0) = three.vec("fmi3GetContinuousStates", fmu.nx);
        let x: Vec<f64> = x0.iter().map(|v| v * 1.001).collect();
        for (name, vals) in driven(id) {
            assert_eq!(three.set(name, vals[1]), OK);
            assert_eq!(two.i.set(name, vals[1]), fmi2OK);
        }
        assert_eq!(three.set_x(&x), OK);
        assert_eq!(unsafe { (two.set_x)(two.i.c, x.as_ptr(), x.len()) }, fmi2OK);
        let unit = |n: usize, k: usize| {
            let mut e = vec![0.0; n];
            e[k] = 1.0;
            e
        };
        // Forward: column k of J, FMI 3.0 and FMI 2.0.
        let mut cols = Vec::new();
        for k in 0..u.len() {
            let (s, col) = call(
                &three,
                "fmi3GetDirectionalDerivative",
                &z,
                &u,
                &unit(u.len(), k),
                z.len(),
            );
            assert_eq!(s, OK, "{id}: {:?}", three.sink.take());
            let mut col2 = vec![f64::NAN; z.len()];
            let s2 = unsafe {
                (two.i.api().fmi2GetDirectionalDerivative)(
                    two.i.c,
                    z.as_ptr(),
                    z.len(),
                    u.as_ptr(),
                    u.len(),
                    unit(u.len(), k).as_ptr(),
                    col2.as_mut_ptr(),
                )
            };
            assert_eq!(s2, fmi2OK);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&col), bits(&col2), "{id}: column {k}");
            cols.push(col);
        }
        let jac: Vec<Vec<f64>> = (0..z.len())
            .map(|r| cols.iter().map(|c| c[r]).collect())
            .collect();
        assert!(jac.iter().flatten().any(|&a| a != 0.0), "{id}");
        // Adjoint: row r of J with a unit seed on unknown r.
        for (r, row) in jac.iter().enumerate() {
            let (s, got) = call(
                &three,
                "fmi3GetAdjointDerivative",
                &z,
                &u,
                &unit(z.len(), r),
                u.len(),
            );
            assert_eq!(s, OK, "{id}: {:?}", three.sink.take());
            assert_eq!(&got, row, "{id}: row {r}");
        }
        // A weighted seed: w^T J.
        let w: Vec<f64> = (0..z.len()).map(|r| 1.0 - 0.37 * r as f64).collect();
        let (s, got) = call(&three, "fmi3GetAdjointDerivative", &z, &u, &w, u.len());
        assert_eq!(s, OK);
        for (k, g) in got.iter().enumerate() {
            let want: f64 = (0..z.len()).map(|r| w[r] * jac[r][k]).sum();
            let scale: f64 = (0..z.len()).map(|r| (w[r] * jac[r][k]).abs()).sum();
            assert!(
                (g - want).abs() <= 1e-14 * scale.max(1e-300),
                "{id}: {g} {want}"
            );
        }
        // Zero seeds give zeros.
        for (f, ns, no) in [
            ("fmi3GetDirectionalDerivative", u.len(), z.len()),
            ("fmi3GetAdjointDerivative", z.len(), u.len()),
        ] {
            let (s, got) = call(&three, f, &z, &u, &vec![0.0; ns], no);
            assert_eq!(s, OK);
            assert!(got.iter().all(|&g| g == 0.0), "{id} {f}: {got:?}");
        }
        // Wrong lengths: refused, naming them.
        let (s, _) = call(
            &three,
            "fmi3GetAdjointDerivative",
            &z,
            &u,
            &vec![1.0; u.len()],
            z.len(),
        );
        assert_eq!(s, ERROR, "{id}");
        assert!(three.last_msg().contains("nSeed"), "{id}");
    }
}

/// The muscle's parameters that fmi3GetDirectionalDerivative takes as knowns.
const MUSCLE_PARAMETERS: [&str; 3] = ["F_max", "l_CE_opt", "l_SEE0"];

/// The FMI 3.0 ModelStructure's dependencies (Output and ContinuousStateDerivative) of the muscle
/// as unknown value reference -> its known value references.
fn muscle_dependencies() -> std::collections::HashMap<u32, Vec<u32>> {
    let xml =
        std::fs::read_to_string(capi::root().join("modelDescription/fmi3/muscle.xml")).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("Output") || n.has_tag_name("ContinuousStateDerivative"))
        .map(|n| {
            let vr = n.attribute("valueReference").unwrap().parse().unwrap();
            let deps = n
                .attribute("dependencies")
                .unwrap_or("")
                .split_whitespace()
                .map(|d| d.parse().unwrap())
                .collect();
            (vr, deps)
        })
        .collect()
}

/// The Float64 outputs and derivatives of `fmu` as (name, value reference), and their value
/// references.
fn unknowns(fmu: &Fmu3) -> (Vec<(String, u32)>, Vec<u32>) {
    let unknown = |v: &&(String, u32, String)| v.2 == "output" || v.0.starts_with("der(");
    let z: Vec<(String, u32)> = fmu
        .vars
        .iter()
        .filter(unknown)
        .map(|v| (v.0.clone(), v.1))
        .collect();
    let zr = z.iter().map(|v| v.1).collect();
    (z, zr)
}

/// The Richardson-extrapolated central difference of `f` at `x` (steps 1e-4 |x| and half of it):
/// error O(h^4), per component.
fn central(f: impl Fn(f64) -> Vec<f64>, x: f64) -> Vec<f64> {
    let h = 1e-4 * x.abs();
    let (a, b, a2, b2) = (f(x + h), f(x - h), f(x + h / 2.0), f(x - h / 2.0));
    (0..a.len())
        .map(|r| (4.0 * (a2[r] - b2[r]) / h - (a[r] - b[r]) / (2.0 * h)) / 3.0)
        .collect()
}

/// A muscle in Continuous-Time Mode with the parameters `params` set in Initialization Mode,
/// the driven inputs of case 1 and the states `x` (`None`: those of its initialization).
fn muscle_at<'a>(fmu: &'a Fmu3, params: &[(&str, f64)], x: Option<&[f64]>) -> I<'a> {
    let i = I::me(fmu);
    let inputs = driven("muscle").iter().map(|(name, vals)| (*name, vals[1]));
    let sets: Vec<(&str, f64)> = params.iter().copied().chain(inputs).collect();
    i.start_with(&sets);
    if let Some(x) = x {
        assert_eq!(i.set_x(x), OK);
    }
    i
}

/// fmi3GetDirectionalDerivative by F_max, l_CE,opt and l_SEE,0 (the partials at fixed states and
/// inputs) against central differences between instances whose parameter was set apart (steps
/// 1e-4 and 5e-5 relative, Richardson-extrapolated), 1e-6 relative, at three states on both
/// branches; fmi3GetAdjointDerivative by them is the transpose; the union of the non-zero
/// entries is the ModelStructure's dependencies on the parameters (FMI 2.0 refuses them there,
/// tests/directional_derivatives.rs).
#[test]
fn muscle_derivatives_by_parameters_match_central_differences() {
    let fmu = load("muscle");
    let base = muscle_at(&fmu, &[], None);
    let (_, x0) = base.vec("fmi3GetContinuousStates", fmu.nx);
    let (z, zr) = unknowns(&fmu);
    let p: Vec<u32> = MUSCLE_PARAMETERS.iter().map(|n| fmu.vr(n)).collect();
    let p0: Vec<f64> = MUSCLE_PARAMETERS.iter().map(|n| base.get(n)).collect();
    let deps = muscle_dependencies();
    let mut seen = vec![vec![false; p.len()]; z.len()];
    let (mut worst, mut signs) = (0.0_f64, [false; 2]);
    for scale in [[1.001, 1.0], [1.04, 0.7], [0.96, 1.3]] {
        let x: Vec<f64> = x0.iter().zip(scale).map(|(v, s)| v * s).collect();
        let i = muscle_at(&fmu, &[], Some(&x));
        signs[usize::from(i.get("v_CE") > 0.0)] = true;
        let mut jac = vec![vec![0.0; p.len()]; z.len()];
        for (k, name) in MUSCLE_PARAMETERS.iter().enumerate() {
            let mut seed = vec![0.0; p.len()];
            seed[k] = 1.0;
            let (s, col) = call(&i, "fmi3GetDirectionalDerivative", &zr, &p, &seed, z.len());
            assert_eq!(s, OK, "{name}: {:?}", i.sink.take());
            let outputs = |value: f64| -> Vec<f64> {
                let m = muscle_at(&fmu, &[(name, value)], Some(&x));
                z.iter().map(|(n, _)| m.get(n)).collect()
            };
            let fds = central(outputs, p0[k]);
            for (r, ((zn, _), &fd)) in z.iter().zip(&fds).enumerate() {
                let an = col[r];
                let rel = (fd - an).abs() / fd.abs().max(an.abs()).max(1e-6);
                assert!(
                    rel <= 1e-6,
                    "d {zn} / d {name}: analytic {an}, central difference {fd}"
                );
                worst = worst.max(rel);
                jac[r][k] = an;
                seen[r][k] |= an != 0.0;
                if an != 0.0 {
                    assert!(
                        deps[&z[r].1].contains(&p[k]),
                        "d {zn} / d {name} = {an} undeclared"
                    );
                }
            }
        }
        for (r, row) in jac.iter().enumerate() {
            let mut seed = vec![0.0; z.len()];
            seed[r] = 1.0;
            let (s, got) = call(&i, "fmi3GetAdjointDerivative", &zr, &p, &seed, p.len());
            assert_eq!(s, OK);
            assert_eq!(&got, row, "row {}", z[r].0);
        }
    }
    assert_eq!(
        signs,
        [true, true],
        "both branches of the force-velocity relation"
    );
    for (r, (zn, vr)) in z.iter().enumerate() {
        for (k, name) in MUSCLE_PARAMETERS.iter().enumerate() {
            let declared = deps.get(vr).is_some_and(|d| d.contains(&p[k]));
            assert_eq!(
                seen[r][k], declared,
                "d {zn} / d {name}: measured vs declared"
            );
        }
    }
    eprintln!("muscle, FMI 3.0: derivatives by F_max, l_CE_opt, l_SEE0 within {worst:e} of central differences");
}

/// The knowns of each FMU's derivatives in Initialization Mode: its Real inputs (and the
/// muscle's three parameters), with the values set before the initialization.
fn initial_knowns(id: &str) -> Vec<(&'static str, f64)> {
    let mut k: Vec<(&str, f64)> = driven(id).iter().map(|(n, v)| (*n, v[1])).collect();
    match id {
        "muscle" => k.extend([
            ("v_MTC", 0.05),
            ("F_max", 10000.0),
            ("l_CE_opt", 0.1),
            ("l_SEE0", 0.23),
        ]),
        "pendulum" => k.push(("F_extensor", 80.0)),
        _ => {}
    }
    k
}

/// Initialization Mode, every Model Exchange FMU: the InitialUnknowns' derivatives by the
/// inputs (and the muscle's parameters) are total through the initial state (the muscle's
/// equilibrium, the CE's released spring), against instances initialized with the known moved,
/// 1e-6 relative, and FMI 2.0's bit for bit the same; a state is no known there (it is an
/// initial unknown).
#[test]
fn initialization_mode_derivatives_match_reinitialized_instances() {
    for id in ME_FMUS {
        let fmu = load(id);
        let (z, zr) = unknowns(&fmu);
        let knowns = initial_knowns(id);
        let kr: Vec<u32> = knowns.iter().map(|(n, _)| fmu.vr(n)).collect();
        let initializing = |moved: Option<(&str, f64)>| {
            let i = I::me(&fmu);
            assert_eq!(i.init(), OK);
            for (name, value) in knowns.iter().copied().chain(moved) {
                assert_eq!(i.set(name, value), OK, "{id}: {name}");
            }
            i
        };
        let i = initializing(None);
        // The FMI 2.0 interface of the same binary, in Initialization Mode with the same values.
        let two = me2_initializing(id);
        for (name, value) in &knowns {
            assert_eq!(two.i.set(name, *value), fmi2OK, "{id}: {name}");
        }
        let mut worst = 0.0_f64;
        for (k, (name, value)) in knowns.iter().enumerate() {
            let mut seed = vec![0.0; kr.len()];
            seed[k] = 1.0;
            let (s, col) = call(&i, "fmi3GetDirectionalDerivative", &zr, &kr, &seed, z.len());
            assert_eq!(s, OK, "{id} {name}: {:?}", i.sink.take());
            let mut col2 = vec![f64::NAN; z.len()];
            let s2 = unsafe {
                (two.i.api().fmi2GetDirectionalDerivative)(
                    two.i.c,
                    zr.as_ptr(),
                    zr.len(),
                    kr.as_ptr(),
                    kr.len(),
                    seed.as_ptr(),
                    col2.as_mut_ptr(),
                )
            };
            assert_eq!(s2, fmi2OK, "{id} {name}");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&col), bits(&col2), "{id}: FMI 2.0 and 3.0 by {name}");
            let at = |x: f64| -> Vec<f64> {
                let m = initializing(Some((name, x)));
                z.iter().map(|(n, _)| m.get(n)).collect()
            };
            for (r, ((zn, _), &fd)) in z.iter().zip(&central(at, *value)).enumerate() {
                let rel = (fd - col[r]).abs() / fd.abs().max(col[r].abs()).max(1e-6);
                assert!(
                    rel <= 1e-6,
                    "{id}: initial d {zn} / d {name}: analytic {}, central difference {fd}",
                    col[r]
                );
                worst = worst.max(rel);
            }
        }
        eprintln!(
            "{id}, FMI 3.0 Initialization Mode: by {} knowns within {worst:e}",
            knowns.len()
        );
        let state = fmu.vr(states(id)[0]);
        let (s, _) = call(
            &i,
            "fmi3GetDirectionalDerivative",
            &zr,
            &[state],
            &[1.0],
            z.len(),
        );
        assert_eq!(s, ERROR, "{id}");
        let m = i.last_msg();
        assert!(
            m.contains(&format!("({}) is no known", states(id)[0])),
            "{id}: {m}"
        );
    }
}
