//! The Model Exchange derivatives and event indicators of contractile_element, muscle and
//! pendulum (in process, through their `FmuModel::me_*` methods) against the physics functions
//! of hill_physics called directly, at random states and inputs: the FMUs' derivatives are the
//! physics' right-hand sides, bit for bit.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmi_export::{FmuModel, NullLog, Values};
use hill_physics::ce::{AePdeLaw, Ce, CeInputs, CeParams, CeState, SeMode};
use hill_physics::muscle::{self as phys, MuscleParams};
use hill_physics::pendulum::{PendulumInputs, PendulumParams};

mod capi;
use capi::Rng;

fn idx<M: FmuModel>(name: &str) -> usize {
    M::VARIABLES
        .iter()
        .find(|d| d.name == name)
        .unwrap_or_else(|| panic!("{name}"))
        .index as usize
}

/// The derivatives as the layer reads them: the values of the derivative variables.
fn derivatives<M: FmuModel>(v: &Values) -> Vec<f64> {
    M::MODEL_EXCHANGE
        .unwrap()
        .states
        .iter()
        .map(|s| v.real[idx::<M>(s.derivative)])
        .collect()
}

fn initialized<M: FmuModel>(v: &mut Values) -> M {
    let mut m = M::new();
    m.initialize(v, 0.0, &mut NullLog).unwrap();
    m
}

#[test]
fn muscle_derivatives_are_the_force_balance_and_hatze() {
    type M = hill_fmus::muscle::Muscle;
    let p = MuscleParams::default().validate().unwrap();
    let mut rng = Rng(1);
    let mut v = Values::start(M::VARIABLES);
    let mut m: M = initialized(&mut v);
    let mut z = [0.0; 5];
    for _ in 0..2000 {
        let x = [rng.range(0.05, 0.15), rng.range(0.0, 1.0)];
        let (u, l_mtc, v_mtc) = (
            rng.range(0.0, 1.0),
            rng.range(0.30, 0.40),
            rng.range(-0.5, 0.5),
        );
        v.real[idx::<M>("u")] = u;
        v.real[idx::<M>("l_MTC")] = l_mtc;
        v.real[idx::<M>("v_MTC")] = v_mtc;
        m.me_set_states(&x).unwrap();
        m.me_evaluate(&mut v, 0.0, &mut NullLog).unwrap();
        let o = phys::evaluate(&p, x[0], x[1], l_mtc, v_mtc);
        let want = [o.v_ce, phys::gamma_dot(&p, u, x[1])];
        assert_eq!(derivatives::<M>(&v), want);
        let mut got = [0.0; 2];
        m.me_get_states(&mut got);
        assert_eq!(got, x);
        m.me_event_indicators(&v, 0.0, &mut z);
        let l_see = phys::l_see(l_mtc, x[0]);
        assert_eq!(z[0], l_see - p.l_see0);
        assert_eq!(z[1], l_see - p.l_nll());
        assert_eq!(z[2], x[0] - p.l_ce_opt);
        assert_eq!(z[3], x[0] - p.l_pee0());
        assert_eq!(z[4], o.v_ce);
        // The switches the indicators mark: F_SEE = 0 exactly where the first is <= 0.
        assert_eq!(o.f_see == 0.0, z[0] <= 0.0);
        assert_eq!(o.branch == phys::Branch::Eccentric, z[4] > 0.0);
    }
}

#[test]
fn muscle_counts_each_flagged_evaluation_as_a_numerical_event() {
    // Without serial damping a tendon force above the eccentric limit has no balancing v_CE
    // (branch mismatch, hill_physics::muscle::quadratic_root): each such derivative evaluation is
    // one numerical event, counted by the physics' own flag.
    type M = hill_fmus::muscle::Muscle;
    let p = MuscleParams {
        d_se: 0.0,
        ..MuscleParams::default()
    }
    .validate()
    .unwrap();
    let mut rng = Rng(7);
    let mut v = Values::start(M::VARIABLES);
    v.real[idx::<M>("D_SE")] = 0.0;
    let mut m: M = initialized(&mut v);
    let start = v.integer[idx::<M>("numerical_events")];
    let mut flagged = 0;
    for _ in 0..500 {
        let x = [rng.range(0.05, 0.15), rng.range(0.0, 1.0)];
        let (l_mtc, v_mtc) = (rng.range(0.30, 0.40), rng.range(-0.5, 0.5));
        v.real[idx::<M>("l_MTC")] = l_mtc;
        v.real[idx::<M>("v_MTC")] = v_mtc;
        m.me_set_states(&x).unwrap();
        m.me_evaluate(&mut v, 0.0, &mut NullLog).unwrap();
        flagged += i32::from(phys::evaluate(&p, x[0], x[1], l_mtc, v_mtc).flag.is_event());
        assert_eq!(v.integer[idx::<M>("numerical_events")] - start, flagged);
    }
    assert!(flagged > 10, "only {flagged} of 500 points were flagged");
}

#[test]
fn pendulum_derivatives_are_the_equation_of_motion() {
    type M = hill_fmus::pendulum::Pendulum;
    let p = PendulumParams::default();
    let mut rng = Rng(2);
    let mut v = Values::start(M::VARIABLES);
    let mut m: M = initialized(&mut v);
    for _ in 0..2000 {
        let x = [rng.range(-0.5, 0.5), rng.range(-2.0, 2.0)];
        let u = PendulumInputs {
            tau: rng.range(-50.0, 50.0),
            f_flexor: rng.range(0.0, 2000.0),
            f_extensor: rng.range(0.0, 2000.0),
        };
        v.real[idx::<M>("tau")] = u.tau;
        v.real[idx::<M>("F_flexor")] = u.f_flexor;
        v.real[idx::<M>("F_extensor")] = u.f_extensor;
        m.me_set_states(&x).unwrap();
        m.me_evaluate(&mut v, rng.range(0.0, 5.0), &mut NullLog)
            .unwrap();
        let want = [x[1], p.angular_acceleration(x[0], p.total_torque(&u))];
        assert_eq!(derivatives::<M>(&v), want);
        let mut z = [0.0];
        m.me_event_indicators(&v, 0.0, &mut z);
        assert_eq!(z[0], p.topple_angle - x[0].abs());
    }
    // The topple: past topple_angle the event update latches `toppled` and ends the simulation.
    m.me_set_states(&[0.6, 1.0]).unwrap();
    m.me_evaluate(&mut v, 1.0, &mut NullLog).unwrap();
    let e = m.me_event_update(&mut v, 1.0, &mut NullLog).unwrap();
    assert!(e.terminate.unwrap().contains("toppled"));
    assert!(v.boolean[idx::<M>("toppled")]);
}

#[test]
fn ce_derivatives_are_the_force_balance() {
    type M = hill_fmus::contractile_element::ContractileElement;
    let mut rng = Rng(3);
    let mut v = Values::start(M::VARIABLES);
    for (mode, clamped) in [(1, false), (1, true), (0, false), (0, true)] {
        v.integer[idx::<M>("se_mode")] = mode;
        v.boolean[idx::<M>("clamped")] = clamped;
        let mut m: M = initialized(&mut v);
        let r = &v.real;
        let p = CeParams {
            law: AePdeLaw {
                f_ae_max: r[idx::<M>("F_AE_max")],
                d_pde_max: r[idx::<M>("D_PDE_max")],
                r_pde: r[idx::<M>("R_PDE")],
            },
            mode: if mode == 1 {
                SeMode::Spring
            } else {
                SeMode::Gearing
            },
            kappa_v: r[idx::<M>("kappa_v")],
            k_se: r[idx::<M>("k_SE")],
            l_se0: r[idx::<M>("l_SE0")],
            m_load: 0.0,
        };
        let ce = Ce::new(p, 0.2);
        for _ in 0..500 {
            let x = [rng.range(0.09, 0.11), rng.range(0.19, 0.21)];
            let u = CeInputs {
                q: rng.range(0.0, 1.0),
                f_ext: rng.range(0.0, 13.0),
                clamped,
            };
            v.real[idx::<M>("activation")] = u.q;
            v.real[idx::<M>("F_ext")] = u.f_ext;
            m.me_set_states(&x).unwrap();
            m.me_evaluate(&mut v, 0.0, &mut NullLog).unwrap();
            let s = CeState {
                l_ae: x[0],
                l_ce: x[1],
                v_ce: 0.0,
            };
            let d = ce.rhs(&s, &u);
            assert_eq!(
                derivatives::<M>(&v),
                d[..2],
                "mode {mode} clamped {clamped}"
            );
            let mut z = [0.0];
            m.me_event_indicators(&v, 0.0, &mut z);
            if mode == 1 && clamped {
                assert_eq!(z[0], x[1] - x[0] - p.l_se0);
            }
        }
    }
    // A load mass needs the end velocity as a state: Model Exchange refuses it.
    v.real[idx::<M>("m_load")] = 0.1;
    let mut m: M = initialized(&mut v);
    assert!(m.me_evaluate(&mut v, 0.0, &mut NullLog).is_err());
}
