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
