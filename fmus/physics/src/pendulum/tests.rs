//! Tests of the pendulum (theta0 cosh(lambda t), energy, topple, perturbations, interpolation).
use super::*;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn run(pend: &mut Pendulum, u: &PendulumInputs, h: f64, n: usize) {
    for k in 0..n {
        assert!(pend.step(u, k as f64 * h, h).is_ok());
    }
}

#[test]
fn default_is_the_validated_paper_pendulum() -> Result<(), String> {
    assert_eq!(
        Pendulum::default(),
        Pendulum::new(PendulumParams::default())?
    );
    Ok(())
}

#[test]
fn growth_rate_of_the_paper_pendulum() {
    let lambda = PendulumParams::default().growth_rate();
    // sqrt(50 * 9.81 * 0.95 / 45.125) = sqrt(10.32631...) = 3.213459 1/s.
    assert!((lambda - 3.21).abs() < 5e-3, "{lambda}");
    assert!((lambda - 3.213_458_540).abs() < 1e-8, "{lambda}");
}

#[test]
fn small_angle_fall_is_cosh() -> Result<(), String> {
    let theta0 = 1e-6;
    let p = PendulumParams {
        theta_start: theta0,
        ..Default::default()
    };
    let lambda = p.growth_rate();
    let mut pend = Pendulum::new(p)?;
    let h = 1e-3;
    let mut worst = 0.0f64;
    for k in 0..1000 {
        assert!(pend
            .step(&PendulumInputs::default(), k as f64 * h, h)
            .is_ok());
        let t = (k + 1) as f64 * h;
        worst = worst.max(rel(pend.s.theta, theta0 * (lambda * t).cosh()));
        worst = worst.max(rel(pend.s.omega, theta0 * lambda * (lambda * t).sinh()));
    }
    // The nonlinearity sin(theta) - theta is ~theta^3/6, i.e. ~1e-11 relative here.
    eprintln!("cosh: worst relative {worst:e}");
    assert!(worst < 1e-6, "worst relative deviation {worst}");
    assert!(!pend.outputs(1.0).toppled);
    Ok(())
}

#[test]
fn energy_is_conserved_without_torque() -> Result<(), String> {
    // From theta = 0.3 rad at rest the pendulum falls through the hanging position and swings up
    // to 2 pi - 0.3 and back: a large, slow-near-the-top oscillation. Topple is ignored.
    let p = PendulumParams {
        theta_start: 0.3,
        ..Default::default()
    };
    let mut pend = Pendulum::new(p)?;
    let e0 = p.energy(pend.s.theta, pend.s.omega);
    let h = 1e-3;
    let mut worst = 0.0f64;
    let mut theta_max = 0.0f64;
    for k in 0..10_000 {
        assert!(pend
            .step(&PendulumInputs::default(), k as f64 * h, h)
            .is_ok());
        worst = worst.max(rel(p.energy(pend.s.theta, pend.s.omega), e0));
        theta_max = theta_max.max(pend.s.theta);
    }
    eprintln!("energy: worst relative drift {worst:e}");
    assert!(worst < 1e-8, "energy drift {worst}");
    assert!(
        theta_max > 3.0,
        "the swing passes the hanging position: {theta_max}"
    );
    assert!(pend.outputs(10.0).toppled, "toppled is latched");
    Ok(())
}

#[test]
fn one_ms_steps_match_a_tight_reference() -> Result<(), String> {
    let p = PendulumParams {
        theta_start: 0.02,
        ..Default::default()
    };
    let u = PendulumInputs {
        tau: -20.0,
        f_flexor: 100.0,
        f_extensor: 300.0,
    };
    let mut pend = Pendulum::new(p)?;
    run(&mut pend, &u, 1e-3, 1000);
    let tau_total = p.total_torque(&u);
    let mut f = |_t: f64, y: &[f64; 2], d: &mut [f64; 2]| {
        d[0] = y[1];
        d[1] = p.angular_acceleration(y[0], tau_total);
    };
    let mut y = [0.02, 0.0];
    let mut hg = 1e-3;
    let tight = Tolerance {
        rtol: 1e-12,
        atol: 1e-16,
        max_steps: 1_000_000,
    };
    assert!(ode::integrate_adaptive(&mut f, 0.0, 1.0, &mut y, &tight, &mut hg).is_ok());
    eprintln!(
        "1 ms vs rtol 1e-12 reference: theta {:e}, omega {:e}",
        rel(pend.s.theta, y[0]),
        rel(pend.s.omega, y[1])
    );
    assert!(
        rel(pend.s.theta, y[0]) < 1e-6,
        "{} vs {}",
        pend.s.theta,
        y[0]
    );
    assert!(
        rel(pend.s.omega, y[1]) < 1e-6,
        "{} vs {}",
        pend.s.omega,
        y[1]
    );
    assert!(
        rel(pend.s.theta, y[0]) < 1e-9,
        "measured {}",
        rel(pend.s.theta, y[0])
    );
    Ok(())
}

#[test]
fn alpha_follows_the_formulas() -> Result<(), String> {
    let a = 1.0_f64.to_radians();
    for &t in &[-0.5_f64, 0.0, 0.1, 0.25, 0.5, 0.999, 1.0, 1.7, 3.3, 12.0] {
        let ramp = PendulumParams {
            perturbation: Perturbation::Ramp,
            ..Default::default()
        };
        let s1 = PendulumParams {
            perturbation: Perturbation::Sine1Hz,
            ..Default::default()
        };
        let s01 = PendulumParams {
            perturbation: Perturbation::Sine01Hz,
            ..Default::default()
        };
        let none = PendulumParams::default();
        let ramp_ref = if t < 0.0 { 0.0 } else { a * t.min(1.0) };
        assert_eq!(none.alpha(t), 0.0);
        assert!((ramp.alpha(t) - ramp_ref).abs() < 1e-15, "ramp t={t}");
        assert!(
            (s1.alpha(t) - a * (2.0 * PI * t).sin()).abs() < 1e-15,
            "1 Hz t={t}"
        );
        assert!(
            (s01.alpha(t) - a * (0.2 * PI * t).sin()).abs() < 1e-15,
            "0.1 Hz t={t}"
        );
        // Derivatives against central differences (away from the ramp's kinks).
        let d = 1e-5;
        for p in [ramp, s1, s01] {
            if p.perturbation == Perturbation::Ramp && [0.0, 1.0].contains(&t) {
                continue;
            }
            let fd = (p.alpha(t + d) - p.alpha(t - d)) / (2.0 * d);
            assert!(
                (p.alpha_dot(t) - fd).abs() < 1e-9,
                "{:?} alpha_dot t={t}",
                p.perturbation
            );
            let fdd = (p.alpha_dot(t + d) - p.alpha_dot(t - d)) / (2.0 * d);
            assert!(
                (p.alpha_ddot(t) - fdd).abs() < 1e-7,
                "{:?} alpha_ddot t={t}",
                p.perturbation
            );
        }
    }
    let s1 = PendulumParams {
        perturbation: Perturbation::Sine1Hz,
        ..Default::default()
    };
    assert!((s1.alpha(0.25) - a).abs() < 1e-15);
    let s01 = PendulumParams {
        perturbation: Perturbation::Sine01Hz,
        ..Default::default()
    };
    assert!((s01.alpha(2.5) - a).abs() < 1e-15);
    for c in 0..4 {
        assert_eq!(Perturbation::from_code(c).map(Perturbation::code), Ok(c));
    }
    assert!(Perturbation::from_code(4)
        .err()
        .unwrap_or_default()
        .contains("perturbation = 4"));
    assert!(Perturbation::from_code(-1).is_err());
    Ok(())
}

#[test]
fn muscle_geometry_and_signs() -> Result<(), String> {
    let p = PendulumParams {
        perturbation: Perturbation::Sine1Hz,
        theta_start: 0.01,
        ..Default::default()
    };
    let r = p.r_moment;
    // Forward lean stretches the extensor; extensor force restores (negative torque).
    let mut pend = Pendulum::new(p)?;
    let o = pend.outputs(0.0);
    assert!(o.beta > 0.0 && o.l_mtc_extensor > p.l_mtc0 && o.l_mtc_flexor < p.l_mtc0);
    assert!(
        p.total_torque(&PendulumInputs {
            tau: 0.0,
            f_flexor: 0.0,
            f_extensor: 100.0
        }) < 0.0
    );
    assert!(
        p.total_torque(&PendulumInputs {
            tau: 0.0,
            f_flexor: 100.0,
            f_extensor: 0.0
        }) > 0.0
    );
    // Along a trajectory, v_MTC is the time derivative of l_MTC.
    let u = PendulumInputs {
        tau: -30.0,
        f_flexor: 200.0,
        f_extensor: 250.0,
    };
    let h = 1e-5;
    let mut worst = 0.0f64;
    let mut worst_a = 0.0f64;
    let pend_ddot = |s: &Pendulum, t: f64, u: &PendulumInputs| s.beta_ddot(t, u);
    let mut o0_state = pend.clone();
    for k in 0..20_000 {
        let t = k as f64 * h;
        let o0 = pend.outputs(t);
        assert!(pend.step(&u, t, h).is_ok());
        let o1 = pend.outputs(t + h);
        let fd_e = (o1.l_mtc_extensor - o0.l_mtc_extensor) / h;
        let fd_f = (o1.l_mtc_flexor - o0.l_mtc_flexor) / h;
        worst = worst.max((fd_e - 0.5 * (o0.v_mtc_extensor + o1.v_mtc_extensor)).abs());
        worst = worst.max((fd_f - 0.5 * (o0.v_mtc_flexor + o1.v_mtc_flexor)).abs());
        // beta'' (the MTC acceleration / r) is the derivative of beta_dot.
        let fd_b = (o1.beta_dot - o0.beta_dot) / h;
        let mean_b = 0.5 * (pend_ddot(&o0_state, t, &u) + pend.beta_ddot(t + h, &u));
        worst_a = worst_a.max((fd_b - mean_b).abs());
        o0_state = pend.clone();
        // Geometry identities.
        assert!((o1.l_mtc_extensor + o1.l_mtc_flexor - 2.0 * p.l_mtc0).abs() < 1e-15);
        assert!((o1.beta - (o1.theta - o1.alpha)).abs() < 1e-18);
        assert!((o1.v_mtc_extensor - r * (o1.omega - p.alpha_dot(t + h))).abs() < 1e-18);
        // Power balance: tau_muscle beta_dot = -(F_ext v_ext + F_flex v_flex).
        let tau_m = p.total_torque(&u) - u.tau;
        let pw =
            tau_m * o1.beta_dot + u.f_extensor * o1.v_mtc_extensor + u.f_flexor * o1.v_mtc_flexor;
        assert!(pw.abs() < 1e-12, "{pw}");
    }
    // Trapezoid difference error of ~h^2 |l'''| / 12 (|l'''| ~ r A (2 pi)^3 + r theta'''):
    eprintln!("v_MTC vs finite difference: worst {worst:e} m/s");
    assert!(
        worst < 1e-8,
        "v_MTC vs finite difference of l_MTC: {worst} m/s"
    );
    eprintln!("beta'' vs finite difference of beta_dot: worst {worst_a:e} rad/s^2");
    assert!(
        worst_a < 1e-6,
        "beta'' vs finite difference of beta_dot: {worst_a} rad/s^2"
    );
    Ok(())
}

#[test]
fn invalid_inputs_and_parameters_are_errors() -> Result<(), String> {
    let mut pend = Pendulum::new(PendulumParams::default())?;
    let before = pend.clone();
    let e = pend
        .step(
            &PendulumInputs {
                tau: f64::NAN,
                ..Default::default()
            },
            0.0,
            1e-3,
        )
        .err()
        .unwrap_or_default();
    assert!(e.contains("tau") && e.contains("NaN"), "{e}");
    let e = pend
        .step(
            &PendulumInputs {
                f_flexor: f64::INFINITY,
                ..Default::default()
            },
            0.0,
            1e-3,
        )
        .err()
        .unwrap_or_default();
    assert!(e.contains("F_flexor") && e.contains("inf"), "{e}");
    let e = pend
        .step(
            &PendulumInputs {
                f_extensor: f64::NEG_INFINITY,
                ..Default::default()
            },
            0.0,
            1e-3,
        )
        .err()
        .unwrap_or_default();
    assert!(e.contains("F_extensor"), "{e}");
    assert!(pend.step(&PendulumInputs::default(), 0.0, -1e-3).is_err());
    assert_eq!(pend, before);
    let e = Pendulum::new(PendulumParams {
        j: 0.0,
        ..Default::default()
    })
    .err()
    .unwrap_or_default();
    assert!(e.contains('J'), "{e}");
    let e = Pendulum::new(PendulumParams {
        r_moment: f64::NAN,
        ..Default::default()
    })
    .err()
    .unwrap_or_default();
    assert!(e.contains("r_moment"), "{e}");
    Ok(())
}

#[test]
fn topples_and_keeps_stepping() -> Result<(), String> {
    let p = PendulumParams {
        theta_start: 0.01,
        ..Default::default()
    };
    let mut pend = Pendulum::new(p)?;
    let h = 1e-3;
    let mut t_topple = None;
    for k in 0..3000 {
        let t = k as f64 * h;
        assert!(pend.step(&PendulumInputs::default(), t, h).is_ok());
        if t_topple.is_none() && pend.outputs(t + h).toppled {
            t_topple = Some(t + h);
        }
    }
    // Linear estimate: 0.01 cosh(lambda t) = 30 deg at t = acosh(52.4) / 3.2135 = 1.46 s; the
    // nonlinear fall is a little faster.
    let tt = t_topple.unwrap_or(f64::NAN);
    assert!(tt > 1.3 && tt < 1.47, "{tt}");
    assert!(pend.outputs(3.0).toppled && pend.s.theta.is_finite());
    Ok(())
}
