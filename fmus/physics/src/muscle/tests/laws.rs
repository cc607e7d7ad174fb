//! The element laws: forces, the v_CE quadratic, Hatze activation.

use super::super::*;
use super::{hyperbola, rel, see_length_for, valid};

#[test]
fn defaults_are_table_2() {
    let p = valid();
    assert!(p.validate().is_ok());
    assert_eq!(
        (p.l_ce_opt, p.f_max, p.dw_asc, p.dw_des, p.nu_asc, p.nu_des),
        (0.1, 10000.0, 0.57, 0.57, 4.0, 4.0)
    );
    assert_eq!(
        (p.a_rel0, p.b_rel0, p.l_see0, p.du_see_nll, p.du_see_l),
        (0.25, 2.25, 0.23, 0.1825, 0.073)
    );
    assert_eq!(
        (p.df_see0, p.d_se, p.r_se, p.f_ecc, p.s_ecc),
        (10000.0, 0.3, 0.01, 1.5, 2.0)
    );
    assert_eq!((p.l_pee0_rel, p.nu_pee, p.f_pee), (0.9, 2.5, 2.0));
    assert_eq!(
        (
            p.hatze_m,
            p.hatze_c,
            p.hatze_eta,
            p.hatze_k,
            p.hatze_q0,
            p.hatze_nu
        ),
        (11.3, 1.37e-4, 5.27e4, 2.9, 0.005, 3.0)
    );
    // d_SE,max = 0.3 * 10000 * 0.25 / (0.1 * 2.25).
    assert!(rel(p.d_se_max(), 750.0 / 0.225) < 1e-14);
}

#[test]
fn force_length_relation() {
    let p = valid();
    assert_eq!(f_isom(&p, p.l_ce_opt), 1.0);
    for x in [0.05, 0.2, 0.4, 0.57, 0.8] {
        let long = f_isom(&p, p.l_ce_opt * (1.0 + x));
        let short = f_isom(&p, p.l_ce_opt * (1.0 - x));
        assert!(rel(long, short) < 1e-12, "symmetry at x = {x}");
        assert!(rel(long, (-(x / 0.57f64).powi(4)).exp()) < 1e-12);
    }
    // At x = dW the force is exp(-1).
    assert!(rel(f_isom(&p, p.l_ce_opt * 1.57), (-1.0f64).exp()) < 1e-12);
    // Unequal limbs: each side uses its own width.
    let q = MuscleParams {
        dw_asc: 0.3,
        nu_asc: 2.0,
        ..*p
    }
    .validate()
    .unwrap();
    assert!(rel(f_isom(&q, 0.07), (-(0.3f64 / 0.3).powi(2)).exp()) < 1e-12);
    assert!(rel(f_isom(&q, 0.13), (-(0.3f64 / 0.57).powi(4)).exp()) < 1e-12);
}

#[test]
fn pee_force() {
    let p = valid();
    for l in [0.0, 0.05, 0.089, 0.0899999, 0.09] {
        assert_eq!(f_pee(&p, l), 0.0, "l = {l}");
    }
    // K_PEE is defined so that F_PEE((1 + dW_des) l_opt) = F_PEE F_max.
    assert!(rel(f_pee(&p, 0.157), 2.0 * 10000.0) < 1e-12);
    // At l_opt: K_PEE (0.01 m)^2.5 with K_PEE = 20000 / (0.1 * 0.67)^2.5.
    assert!(
        rel(
            f_pee(&p, 0.1),
            20000.0 / 0.067f64.powf(2.5) * 0.01f64.powf(2.5)
        ) < 1e-12
    );
}

#[test]
fn see_force_and_stiffness_are_continuous() {
    let p = valid();
    assert_eq!(f_see(&p, 0.2), 0.0);
    assert_eq!(f_see(&p, p.l_see0), 0.0);
    let l_nll = p.l_nll();
    assert!(rel(l_nll, 0.23 * 1.1825) < 1e-15);
    // Force: both pieces give dF_SEE0 at l_nll.
    let left = p.k_see_nl() * (l_nll - p.l_see0).powf(p.nu_see());
    assert!(rel(left, p.df_see0) < 1e-12);
    assert!(rel(f_see(&p, l_nll), p.df_see0) < 1e-12);
    assert!(rel(f_see(&p, l_nll - 1e-12), p.df_see0) < 1e-6);
    // Stiffness: second-order one-sided finite differences on both sides.
    let d = 1e-6;
    let k_left = (3.0 * f_see(&p, l_nll - 1e-15) - 4.0 * f_see(&p, l_nll - d)
        + f_see(&p, l_nll - 2.0 * d))
        / (2.0 * d);
    let k_right = (-3.0 * f_see(&p, l_nll) + 4.0 * f_see(&p, l_nll + d)
        - f_see(&p, l_nll + 2.0 * d))
        / (2.0 * d);
    let k_l = 10000.0 / (0.073 * 0.23);
    assert!(rel(k_right, k_l) < 1e-6, "right {k_right} vs {k_l}");
    assert!(rel(k_left, k_l) < 1e-6, "left {k_left} vs {k_l}");
    assert!(rel(k_left, k_right) < 1e-6);
}

#[test]
fn force_velocity_relation() {
    let p = valid();
    let l = p.l_ce_opt;
    // Isometric force at l_opt, q = 1, equals F_max.
    assert!(rel(f_ce(&p, l, 0.0, 1.0), p.f_max) < 1e-14);
    for q in [0.05, 0.3, 0.7, 1.0] {
        assert!(rel(f_ce(&p, l, 0.0, q), q * p.f_max) < 1e-14);
        // Unloaded shortening velocity: F_CE = 0 at v0 = -l_opt B_rel q F_isom / A_rel.
        let a = 0.25 * (1.0 + 3.0 * q) / 4.0;
        let b = 2.25 * (3.0 + 4.0 * q) / 7.0;
        let v0 = -l * b * q / a;
        assert!(
            f_ce(&p, l, v0, q).abs() < 1e-9 * p.f_max,
            "q {q}: F_CE(v0) = {}",
            f_ce(&p, l, v0, q)
        );
        if q == 1.0 {
            assert!(rel(v0, -0.1 * 2.25 / 0.25) < 1e-14);
        }
        // Eccentric force approaches F_ecc q F_isom F_max.
        let lim = 1.5 * q * p.f_max;
        let e1 = (f_ce(&p, l, 1e3, q) - lim).abs();
        let e2 = (f_ce(&p, l, 1e5, q) - lim).abs();
        assert!(
            e2 < e1 && rel(f_ce(&p, l, 1e5, q), lim) < 1e-6,
            "q {q}: {e1} {e2}"
        );
        assert!(f_ce(&p, l, 0.1, q) > q * p.f_max && f_ce(&p, l, 0.1, q) < lim);
        // Eccentric slope at v = 0 is S_ecc times the concentric one.
        let dv = 1e-7;
        let s_con = (f_ce(&p, l, 0.0, q) - f_ce(&p, l, -dv, q)) / dv;
        let s_ecc = (f_ce(&p, l, dv, q) - f_ce(&p, l, 0.0, q)) / dv;
        assert!(rel(s_ecc / s_con, 2.0) < 1e-5, "q {q}: {}", s_ecc / s_con);
    }
}

#[test]
fn inverted_force_velocity_is_hills_hyperbola() {
    let p = valid();
    for l_ce in [0.08, 0.1, 0.12] {
        for q in [0.1, 0.5, 1.0] {
            let f0 = q * f_isom(&p, l_ce) * p.f_max;
            for load in [0.0, 0.1, 0.3, 0.5, 0.8, 0.95] {
                let f = load * f0;
                let v = hyperbola(&p, l_ce, q, f);
                assert!(v <= 0.0);
                let back = f_ce(&p, l_ce, v, q);
                assert!(
                    (back - f).abs() < 1e-12 * f0,
                    "l {l_ce} q {q} load {load}: {back} vs {f}"
                );
            }
        }
    }
}

/// Residual of the force balance relative to the forces involved.
fn balance_error(o: &MuscleOutputs) -> f64 {
    let lhs = o.f_see + o.f_sde;
    let rhs = o.f_ce + o.f_pee;
    (lhs - rhs).abs() / lhs.abs().max(rhs.abs()).max(1.0)
}

#[test]
fn force_balance_at_solved_velocity() {
    let p = valid();
    let l_ce = 0.1;
    let mut seen = [false; 3];
    for gamma in [0.0, 0.1, 0.5, 1.0] {
        for f_load in [50.0, 2000.0, 6000.0, 9500.0, 15000.0] {
            let l_mtc = l_ce + see_length_for(&p, f_load);
            for v_mtc in [-0.5, -0.05, 0.0, 0.05, 0.5] {
                let o = evaluate(&p, l_ce, gamma, l_mtc, v_mtc);
                assert_eq!(o.flag, VceFlag::Quadratic);
                let e = balance_error(&o);
                assert!(e < 1e-9, "gamma {gamma} F {f_load} v {v_mtc}: {e} {o:?}");
                assert!(rel(o.f_see, f_load) < 1e-9);
                assert_eq!(o.branch == Branch::Eccentric, o.v_ce > 0.0);
                seen[if o.v_ce > 0.0 { 1 } else { 0 }] = true;
            }
        }
    }
    // q = 1 exactly, through the solver directly.
    for f_load in [2000.0, 10000.0, 12000.0] {
        for v_mtc in [-0.3, 0.0, 0.3] {
            let l_mtc = l_ce + see_length_for(&p, f_load);
            let sol = solve_v_ce(&p, l_ce, 1.0, &LengthForces::new(&p, l_ce, l_mtc), v_mtc);
            let fc = f_ce(&p, l_ce, sol.v_ce, 1.0);
            let fp = f_pee(&p, l_ce);
            let fd = f_sde(&p, fc, fp, v_mtc, sol.v_ce);
            let e = (f_load + fd - fc - fp).abs() / (fc + fp).abs();
            assert!(e < 1e-9, "q=1 F {f_load} v {v_mtc}: {e}");
            seen[2] = true;
        }
    }
    assert!(seen.iter().all(|&s| s));
    // Isometric: a load exactly equal to q F_max F_isom + F_PEE with v_MTC = 0 gives v_CE = 0.
    let q = q_hatze(&p, 1.0, l_ce);
    let f = q * p.f_max + f_pee(&p, l_ce);
    let o = evaluate(&p, l_ce, 1.0, l_ce + see_length_for(&p, f), 0.0);
    assert!(o.v_ce.abs() < 1e-12, "{}", o.v_ce);
}

#[test]
fn quadratic_degenerate_cases_are_flagged() {
    // C2 = 0: linear.
    let (v, flag) = quadratic_root(
        &Quadratic {
            c2: 0.0,
            c1: -2.0,
            c0: 1.0,
            d0: 0.0,
        },
        RootSign::Minus,
    );
    assert_eq!((v, flag), (0.5, VceFlag::Linear));
    // C2 = C1 = 0.
    let (v, flag) = quadratic_root(
        &Quadratic {
            c2: 0.0,
            c1: 0.0,
            c0: 1.0,
            d0: 0.0,
        },
        RootSign::Plus,
    );
    assert_eq!((v, flag), (0.0, VceFlag::Degenerate));
    // Negative discriminant: v^2 + 2v + 5 = 0 has no real root; the vertex -1 is returned.
    let (v, flag) = quadratic_root(
        &Quadratic {
            c2: 1.0,
            c1: 2.0,
            c0: 5.0,
            d0: 0.0,
        },
        RootSign::Minus,
    );
    assert_eq!(v, -1.0);
    assert_eq!(
        flag,
        VceFlag::NegativeDiscriminant {
            discriminant: -16.0
        }
    );
    assert!(flag.is_event());
    // Regular roots, both signs and cancellation-free forms: (v - 2)(v + 3) = v^2 + v - 6.
    for scale in [1.0, -1.0, 1e-12] {
        let c = Quadratic {
            c2: scale,
            c1: scale,
            c0: -6.0 * scale,
            d0: 0.0,
        };
        assert!(
            rel(
                quadratic_root(&c, RootSign::Minus).0,
                if scale > 0.0 { -3.0 } else { 2.0 }
            ) < 1e-14
        );
        assert!(
            rel(
                quadratic_root(&c, RootSign::Plus).0,
                if scale > 0.0 { 2.0 } else { -3.0 }
            ) < 1e-14
        );
    }
    // Tiny C2 tends to the linear root without cancellation: 1e-20 v^2 - v + 1 = 0.
    let (v, _) = quadratic_root(
        &Quadratic {
            c2: 1e-20,
            c1: -1.0,
            c0: 1.0,
            d0: 0.0,
        },
        RootSign::Minus,
    );
    assert!(rel(v, 1.0) < 1e-15, "{v}");
}

#[test]
fn hatze_activation() {
    let p = valid();
    // rho(l_opt) = c eta.
    assert!(rel(rho(&p, 0.1), 1.37e-4 * 5.27e4) < 1e-14);
    let rg: f64 = 1.37e-4 * 5.27e4 * 0.5;
    assert!(
        rel(
            q_hatze(&p, 0.5, 0.1),
            (0.005 + rg.powi(3)) / (1.0 + rg.powi(3))
        ) < 1e-14
    );
    assert_eq!(q_hatze(&p, 0.0, 0.1), 0.005);
    assert_eq!(gamma_dot(&p, 1.0, 0.25), 11.3 * 0.75);
}

/// pow_nu equals the C library's powf (glibc, an independent implementation) to within
/// (4 + nu) ulp for the exponents of the fast path (Table 2's 2.5, 3 and 4 among them; repeated
/// multiplication loses about an ulp per multiplication) and for whole exponents above 4, and is
/// `libm::pow` itself for any other exponent.
#[test]
fn pow_nu_matches_powf() {
    for nu in [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.5, 16.0] {
        for k in 0..2000 {
            let x = 1e-3 * f64::from(k) * 1.37;
            let (a, b) = (pow_nu(x, nu), x.powf(nu));
            assert!(
                (a - b).abs() <= (4.0 + nu) * f64::EPSILON * b.abs(),
                "x = {x}, nu = {nu}: {a} vs {b}"
            );
        }
    }
    for nu in [0.3, 2.25, 16.5, 40.0, -1.0, f64::NAN] {
        let x = 0.731_f64;
        assert_eq!(
            pow_nu(x, nu).to_bits(),
            libm::pow(x, nu).to_bits(),
            "nu = {nu}"
        );
    }
}

/// The equilibrium partials ([`partials::equilibrium_partials`]) give the initial CE length's
/// sensitivity -(dS/dz)/(dS/dl_CE) by gamma, l_MTC, F_max, l_CE,opt and l_SEE,0: against central
/// differences of the re-solved equilibrium ([`equilibrium_l_ce`], bisection to rounding level)
/// with the parameter or input moved, 1e-6 relative, at three activations.
#[test]
fn equilibrium_sensitivity_matches_resolved_equilibria() {
    let base = MuscleParams::default();
    let l0 = |m: &MuscleParams, gamma: f64, l_mtc: f64| {
        equilibrium_l_ce(&m.validate().unwrap(), gamma, l_mtc).unwrap()
    };
    for (gamma, l_mtc) in [(0.05, 0.33), (0.3, 0.34), (0.9, 0.345)] {
        let p = base.validate().unwrap();
        let l_ce = l0(&base, gamma, l_mtc);
        let e = partials::equilibrium_partials(&p, gamma, l_mtc, l_ce);
        let s_l = e.by_state[0];
        // (analytic, central difference) per known.
        let fd = |f: &dyn Fn(f64) -> f64, x: f64| {
            let h = 1e-4 * x;
            let d1 = (f(x + h) - f(x - h)) / (2.0 * h);
            let d2 = (f(x + h / 2.0) - f(x - h / 2.0)) / h;
            (4.0 * d2 - d1) / 3.0
        };
        let with = |set: fn(&mut MuscleParams, f64)| {
            move |x: f64| {
                let mut m = base;
                set(&mut m, x);
                l0(&m, gamma, l_mtc)
            }
        };
        let cases: [(&str, f64, f64); 5] = [
            (
                "gamma",
                -e.by_state[1] / s_l,
                fd(&|g| l0(&base, g, l_mtc), gamma),
            ),
            (
                "l_MTC",
                -e.by_state[2] / s_l,
                fd(&|l| l0(&base, gamma, l), l_mtc),
            ),
            (
                "F_max",
                -e.by_params[partials::F_MAX] / s_l,
                fd(&with(|m, x| m.f_max = x), base.f_max),
            ),
            (
                "l_CE_opt",
                -e.by_params[partials::L_CE_OPT] / s_l,
                fd(&with(|m, x| m.l_ce_opt = x), base.l_ce_opt),
            ),
            (
                "l_SEE0",
                -e.by_params[partials::L_SEE0] / s_l,
                fd(&with(|m, x| m.l_see0 = x), base.l_see0),
            ),
        ];
        for (name, an, num) in cases {
            let r = (an - num).abs() / an.abs().max(num.abs()).max(1e-12);
            assert!(
                r <= 1e-6,
                "gamma {gamma}: dl_CE,0/d{name}: {an} vs {num} ({r:e})"
            );
        }
    }
}
