//! Tests of the muscle FMU: the table, the start values, initialization, numerical events and
//! the Model Exchange trial states.
#![allow(clippy::unwrap_used, clippy::panic)] // a failed unwrap is a failed test
use super::*;
use fmi_export::Category;

#[derive(Default)]
struct TestLog(Vec<(Category, String)>);

impl Log for TestLog {
    fn log(&mut self, _status: fmi_export::ffi::fmi2Status, category: Category, message: &str) {
        self.0.push((category, message.to_string()));
    }
    fn enabled(&self, _category: Category) -> bool {
        true
    }
}

#[test]
fn table_is_consistent() {
    assert_eq!(fmi_export::xml::problems::<Muscle>(), Vec::<String>::new());
}

#[test]
fn start_values_are_the_physics_defaults() {
    let v = Values::start(VARIABLES);
    assert_eq!(params(&v).unwrap(), MuscleParams::default());
    assert_eq!(v.real[RTOL], Tolerance::default().rtol);
    assert_eq!(v.real[ATOL], Tolerance::default().atol);
}

/// Issue 26: fmusim's trial state gamma = 1.0000273628927032 evaluates (counted in
/// numerical_events, logged under logEvents, der(gamma) pulls it back), a state beyond the
/// trial bound gamma <= 1.1 is discarded naming the bound, and so is l_CE >= l_MTC.
#[test]
fn model_exchange_evaluates_trial_states_and_discards_far_ones() {
    let mut v = Values::start(VARIABLES);
    v.boolean[GAMMA_START_IS_U] = true;
    let mut log = TestLog::default();
    let mut m = Muscle::new();
    m.initialize(&mut v, 0.0, &mut log).unwrap();
    let mut x = [0.0; 2];
    m.me_get_states(&mut x);
    assert_eq!(x[1], 1.0);
    m.me_evaluate(&mut v, 0.0, &mut log).unwrap();
    assert_eq!(v.integer[NUMERICAL_EVENTS], 0);
    m.me_set_states(&[x[0], 1.0000273628927032]).unwrap();
    m.me_evaluate(&mut v, 0.0, &mut log).unwrap();
    assert_eq!(v.integer[NUMERICAL_EVENTS], 1);
    assert!(v.real[DER_GAMMA] < 0.0 && v.real[Q] < 1.0);
    assert!(log
        .0
        .iter()
        .any(|(c, msg)| *c == Category::Events && msg.contains("trial state")));
    m.me_set_states(&[x[0], 1.2]).unwrap();
    match m.me_evaluate(&mut v, 0.0, &mut log) {
        Err(ModelError::Discard(msg)) => {
            assert!(msg.contains("gamma = 1.2") && msg.contains("1.1"), "{msg}")
        }
        other => panic!("{other:?}"),
    }
    m.me_set_states(&[0.28, 0.5]).unwrap();
    v.real[L_MTC] = 0.27;
    match m.me_evaluate(&mut v, 0.0, &mut log) {
        Err(ModelError::Discard(msg)) => assert!(msg.contains("no room"), "{msg}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn numerical_events_give_one_warning() {
    let mut log = TestLog::default();
    let before = MuscleEvents::default();
    report_events(&before, &before, phys::VceFlag::Quadratic, 0.0, &mut log);
    assert!(log.0.is_empty());
    let after = MuscleEvents {
        negative_discriminant: 3,
        degenerate: 0,
        branch_mismatch: 1,
        last_discriminant: -2.5,
        trial_states: 0,
    };
    report_events(&before, &after, phys::VceFlag::Quadratic, 0.25, &mut log);
    assert_eq!(log.0.len(), 1);
    let (cat, msg) = &log.0[0];
    assert_eq!(*cat, Category::StatusWarning);
    assert!(
        msg.contains("t = 0.25")
            && msg.contains("3 negative discriminant")
            && msg.contains("-2.5e0")
            && msg.contains("1 branch"),
        "{msg}"
    );
    let mut log = TestLog::default();
    report_events(
        &before,
        &before,
        phys::VceFlag::NegativeDiscriminant { discriminant: -1.0 },
        0.0,
        &mut log,
    );
    assert_eq!(log.0.len(), 1);
}

#[test]
fn initialization_and_steps_through_the_trait() {
    let mut v = Values::start(VARIABLES);
    let mut log = TestLog::default();
    let mut m = Muscle::new();
    m.initialize(&mut v, 0.0, &mut log).unwrap();
    let residual = phys::equilibrium_residual(
        &MuscleParams::default().validate().unwrap(),
        GAMMA_REST,
        L_MTC_START,
        v.real[L_CE],
    );
    assert!(residual.abs() < 1e-9 * v.real[F_SEE], "{residual}");
    assert!(
        v.real[L_CE] > 0.1 && v.real[L_CE] < 0.102,
        "{}",
        v.real[L_CE]
    );
    // Too short: no equilibrium, fmi2Error naming l_MTC with the numbers.
    let mut short = Values::start(VARIABLES);
    short.real[L_MTC] = 0.2;
    match Muscle::new().initialize(&mut short, 0.0, &mut log) {
        Err(ModelError::Error(msg)) => assert!(
            msg.contains("l_MTC = 0.2") && msg.contains("l_SEE0 = 0.23"),
            "{msg}"
        ),
        other => panic!("{other:?}"),
    }
    // l_MTC shorter than l_CE after initialization: an input error.
    v.real[L_MTC] = 0.05;
    match m.calculate(&mut v, 0.0, &mut log) {
        Err(ModelError::Error(msg)) => assert!(msg.contains("l_MTC = 0.05"), "{msg}"),
        other => panic!("{other:?}"),
    }
}

/// The analytic Jacobian ([`Muscle::jacobian`] through [`FmuModel::partials`]) against central
/// differences of the Model Exchange evaluation to 1e-6 relative, at points on both branches of
/// the force-velocity relation away from the kink, on both limbs of F_isom, below and above the
/// PEE slack length; the union of the non-zero entries is the declared pattern.
#[test]
fn jacobian_matches_central_differences_and_the_pattern() {
    use crate::partials_check::{assert_pattern, check_me};
    let mut log = fmi_export::NullLog;
    let mut v = Values::start(VARIABLES);
    let mut m = Muscle::new();
    m.initialize(&mut v, 0.0, &mut log).unwrap();
    // (l_CE, gamma, u, l_MTC, v_MTC)
    let points = [
        (0.1005, 0.5, 0.7, 0.34, 0.05),
        (0.095, 0.8, 0.3, 0.335, -0.1),
        (0.085, 0.6, 0.9, 0.33, 0.2),
        (0.11, 0.3, 0.1, 0.35, -0.3),
        (0.105, 0.05, 0.5, 0.345, 0.01),
        (0.1005, 0.1, 0.5, 0.35, 0.2),
        (0.1005, 0.05, 0.5, 0.35, 0.05),
        (0.0995, 0.2, 0.5, 0.355, 0.05),
        (0.0995, 0.5, 0.5, 0.36, 0.05),
        (0.092, 0.95, 0.95, 0.327, -0.02),
    ];
    let mut measured = Vec::new();
    let mut worst = 0.0_f64;
    let mut signs = [false; 2];
    for (l_ce, gamma, u, l_mtc, v_mtc) in points {
        v.real[U] = u;
        v.real[L_MTC] = l_mtc;
        v.real[V_MTC] = v_mtc;
        let mut w = v.clone();
        let mut mm = m.clone();
        mm.me_set_states(&[l_ce, gamma]).unwrap();
        mm.me_evaluate(&mut w, 0.0, &mut log).unwrap();
        let v_ce = w.real[V_CE];
        assert!(v_ce.abs() > 1e-4, "{l_ce} {gamma}: v_CE = {v_ce} near the kink");
        signs[usize::from(v_ce > 0.0)] = true;
        let r = check_me(&m, &v, &[l_ce, gamma], 1e-6, 1e-6, &format!("{l_ce} {gamma} {u} {l_mtc} {v_mtc} (v_CE {v_ce})")).unwrap();
        worst = worst.max(r.max_rel);
        measured.push(r);
    }
    assert_eq!(signs, [true, true], "both branches");
    eprintln!("muscle: max relative deviation from central differences {worst:e}");
    assert_pattern::<Muscle>(&measured);
}

/// At the kink v_CE = 0 (the static equilibrium with v_MTC = 0, where the two branches'
/// one-sided partials differ) the Jacobian is that of the branch the evaluation took.
#[test]
fn jacobian_at_the_kink_is_the_evaluated_branch() {
    let mut log = fmi_export::NullLog;
    let mut v = Values::start(VARIABLES);
    v.real[U] = 0.3;
    v.boolean[GAMMA_START_IS_U] = true;
    v.real[V_MTC] = 0.0;
    let mut m = Muscle::new();
    m.initialize(&mut v, 0.0, &mut log).unwrap();
    m.me_evaluate(&mut v, 0.0, &mut log).unwrap();
    assert!(v.real[V_CE].abs() < 1e-9, "{}", v.real[V_CE]);
    let inputs = MuscleInputs {
        u: 0.3,
        l_mtc: v.real[L_MTC],
        v_mtc: 0.0,
    };
    let j = m.jacobian(&inputs).unwrap();
    let mu = m.m.as_ref().unwrap();
    let (s, p) = (mu.s, &mu.p);
    let taken = phys::evaluate(p, s.l_ce, s.gamma, inputs.l_mtc, 0.0).branch;
    let pt = phys::partials::MusclePoint {
        l_ce: s.l_ce,
        gamma: s.gamma,
        l_mtc: inputs.l_mtc,
        v_mtc: 0.0,
    };
    let on = |b| phys::partials::jacobian(p, &pt, b);
    let (con, ecc) = (on(phys::Branch::Concentric), on(phys::Branch::Eccentric));
    assert!((con.dv[3] - ecc.dv[3]).abs() > 1e-3 * con.dv[3].abs());
    let want = if taken == phys::Branch::Concentric { con } else { ecc };
    assert_eq!(j.get("v_CE", "v_MTC"), Some(want.dv[3]));
    assert_eq!(j.get("F_MTC", "l_CE"), Some(want.df[0]));
}

/// Initialization Mode ([`Muscle::initial_jacobian`] through [`FmuModel::initial_partials`]):
/// the InitialUnknowns' derivatives by u, l_MTC, v_MTC and F_max, l_CE_opt, l_SEE0 against
/// central differences between models initialized anew with the known moved (the equilibrium
/// re-solved), 1e-6 relative, for every combination of init_equilibrium and gamma_start_is_u;
/// no entry outside the declared pattern ([`crate::partials_check::check_initial`]).
#[test]
fn initial_jacobian_matches_resolved_initializations() {
    let mut worst = 0.0_f64;
    for (equilibrium, is_u, u, l_mtc, v_mtc) in [
        (true, true, 0.3, 0.34, 0.05),
        (true, false, 0.7, 0.335, -0.1),
        (false, true, 0.5, 0.345, 0.02),
        (false, false, 0.9, 0.33, -0.05),
    ] {
        let mut v = Values::start(VARIABLES);
        v.boolean[INIT_EQUILIBRIUM] = equilibrium;
        v.boolean[GAMMA_START_IS_U] = is_u;
        v.real[GAMMA_START] = 0.4;
        v.real[L_CE_START] = 0.098;
        v.real[U] = u;
        v.real[L_MTC] = l_mtc;
        v.real[V_MTC] = v_mtc;
        let context = format!("init_equilibrium {equilibrium}, gamma_start_is_u {is_u}");
        let r = crate::partials_check::check_initial::<Muscle>(&v, 1e-6, 1e-6, &context).unwrap();
        worst = worst.max(r);
    }
    eprintln!("muscle, Initialization Mode: max relative deviation {worst:e}");
}
