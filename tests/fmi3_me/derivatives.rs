//! fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative of the FMI 3.0 Model Exchange
//! FMUs: the forward Jacobian (unit seeds) bit for bit that of fmi2GetDirectionalDerivative of
//! the FMI 2.0 FMU at the same states and inputs, the adjoint with unit seeds its rows (the
//! transpose), a weighted seed the weighted sum, a zero seed zeros, and wrong seed or
//! sensitivity lengths refused. The finite-difference and pattern checks are
//! tests/directional_derivatives.rs (the same binary answers both versions).

use super::fmi2::{driven, me2};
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
