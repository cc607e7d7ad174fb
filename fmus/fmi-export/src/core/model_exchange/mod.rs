//! The one Model Exchange core of both FMI versions (FMI 2.0, chapter 3; FMI 3.0, chapter 3),
//! generic over the model: one body per function, with the version's names, masks and
//! [`Version`] in a [`Kit`] ([`crate::fmi2::me`] has FMI 2.0's, [`crate::fmi3::me`] FMI 3.0's;
//! the masks are in [`crate::fmi2::machine`] and [`crate::fmi3::machine`]). Each version's
//! wrapper is one row, and [`crate::export_fmu!`] wraps that in a `#[no_mangle] extern "C"`
//! function. They run through [`with_in`] like the co-simulation functions: the same pointer and call-order checks,
//! logging and status escalation; a Model Exchange function called on a co-simulation instance is
//! an illegal call sequence whatever the state (`with_me`). Each `unsafe fn` here has the
//! contract of the FMI function of the same name (the pointers are null or valid arrays of the
//! given length, the instance is one of this layer's).
//!
//! The model's part is the `me_*` methods of [`FmuModel`]: the layer keeps the time, evaluates
//! the model lazily (once after each change of time, states or inputs, like the outputs of
//! co-simulation after a set) and reads the derivatives from the derivative variables the
//! evaluation wrote.
#![allow(clippy::missing_safety_doc)]

pub mod events;

pub use events::*;

use crate::core::guard::{instance, model_status, with_in};
use crate::core::instance::Instance;
use crate::core::machine::*;
use crate::core::me_spec::MeSpec;
use crate::core::model::FmuModel;
use crate::core::ptr::{slice, slice_out};
use crate::core::status::*;

/// One function of a [`Kit`]: its name and the states it is allowed in.
pub struct Call {
    /// The function's name in the version (fmi2SetTime, fmi3SetTime).
    pub name: &'static str,
    /// The states it may be called in.
    pub mask: u32,
}

/// What the Model Exchange functions of one FMI version need: the version's names and
/// messages, and per function its name and mask.
pub struct Kit {
    pub v: &'static Version,
    pub enter_event_mode: Call,
    /// fmi2NewDiscreteStates, fmi3UpdateDiscreteStates.
    pub update_discrete_states: Call,
    pub enter_continuous_time_mode: Call,
    pub completed_integrator_step: Call,
    pub set_time: Call,
    pub set_continuous_states: Call,
    /// fmi2GetDerivatives, fmi3GetContinuousStateDerivatives.
    pub get_derivatives: Call,
    pub get_event_indicators: Call,
    pub get_continuous_states: Call,
    pub get_nominals: Call,
}

/// Whether `c` is a Model Exchange instance of model `M`.
///
/// # Safety
/// As [`instance`].
pub unsafe fn is_me<M: FmuModel>(c: Component) -> bool {
    // SAFETY: the contract is that of `instance`; the reference ends here.
    unsafe { instance::<M>(c) }.is_some_and(|i| i.me)
}

/// [`with_in`] for the Model Exchange function `call`: on a co-simulation instance
/// its mask is empty (an illegal call sequence in every state, the state unchanged).
///
/// # Safety
/// As [`instance`].
pub unsafe fn with_me<M: FmuModel>(
    v: &Version,
    c: Component,
    call: &Call,
    f: impl FnOnce(&mut Instance<M>) -> fmiStatus,
) -> fmiStatus {
    // SAFETY: the contract of `with_me` is that of `is_me` and `with_in`.
    let mask = if unsafe { is_me::<M>(c) } {
        call.mask
    } else {
        0
    };
    // SAFETY: as above.
    unsafe { with_in::<M>(v, c, call.name, mask, f) }
}

/// The model's Model Exchange declaration. Only a Model Exchange instance reaches the functions
/// that use it (fmi2Instantiate refuses fmi2ModelExchange without one, and the others' states
/// are not in their masks), so the empty declaration is never used.
fn spec<M: FmuModel>() -> MeSpec {
    M::MODEL_EXCHANGE.unwrap_or(MeSpec {
        states: &[],
        event_indicators: &[],
        derivative_inputs: &[],
    })
}

/// The position in the Real values of the variable `name`.
fn real_index<M: FmuModel>(name: &str) -> Option<usize> {
    M::VARIABLES
        .iter()
        .find(|d| d.name == name)
        .map(|d| d.index as usize)
}

/// fmi2ExitInitializationMode / fmi3ExitInitializationMode (`func`) of a Model Exchange
/// instance: the model's initialization, its first evaluation, then Event Mode (the importer's
/// first event iteration follows).
pub fn exit_initialization_mode<M: FmuModel>(inst: &mut Instance<M>, func: &str) -> fmiStatus {
    let run = &mut inst.run;
    let t0 = run.time;
    let r = run
        .model
        .initialize(&mut run.values, t0, &mut inst.core)
        .and_then(|()| run.model.me_evaluate(&mut run.values, t0, &mut inst.core));
    match r {
        Ok(()) => {
            run.dirty = false;
            run.state = EVENT_MODE;
            run.last_successful_time = t0;
            fmiOK
        }
        Err(e) => model_status(inst, func, e).max(fmiError),
    }
}

/// Bring the outputs and derivatives of a Model Exchange instance up to date before a get: in
/// Initialization Mode the model's initialization (the states follow from it) and its first
/// evaluation, in Event and Continuous-Time Mode an evaluation at the current time, states and
/// inputs.
pub fn refresh<M: FmuModel>(inst: &mut Instance<M>, func: &str) -> fmiStatus {
    let run = &mut inst.run;
    if !run.dirty {
        return fmiOK;
    }
    let t = run.time;
    let r = match run.state {
        // FMI 3.0 allows the states, derivatives and event indicators here: the initialization
        // and the evaluation of fmi2/fmi3ExitInitializationMode.
        INITIALIZATION_MODE => run
            .model
            .initialize(&mut run.values, t, &mut inst.core)
            .and_then(|()| run.model.me_evaluate(&mut run.values, t, &mut inst.core)),
        EVENT_MODE | CONTINUOUS_TIME_MODE => {
            run.model.me_evaluate(&mut run.values, t, &mut inst.core)
        }
        _ => return fmiOK,
    };
    match r {
        Ok(()) => {
            inst.run.dirty = false;
            fmiOK
        }
        Err(e) => model_status(inst, func, e),
    }
}

/// The check of an array length against the model's count (`what`: "nx" or "ni").
fn check_len<M: FmuModel>(
    inst: &mut Instance<M>,
    func: &str,
    what: &str,
    n: usize,
    want: usize,
) -> bool {
    if n == want {
        return true;
    }
    inst.core.error(&format!(
        "{func}: {what} = {n}, but {} has {want}.",
        M::MODEL_IDENTIFIER
    ));
    false
}

pub unsafe fn set_time_in<M: FmuModel>(k: &Kit, c: Component, t: f64) -> fmiStatus {
    let func = k.set_time.name;
    let f = |inst: &mut Instance<M>| {
        if !t.is_finite() {
            inst.core
                .error(&format!("{func}: time = {t} is not finite."));
            return fmiError;
        }
        // No check against the stopTime: a solver's trial stages may lie past it (CVODE steps
        // over the end and interpolates back).
        if t.to_bits() != inst.run.time.to_bits() {
            inst.run.time = t;
            inst.run.dirty = true;
        }
        fmiOK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_me::<M>(k.v, c, &k.set_time, f) }
}

pub unsafe fn set_continuous_states_in<M: FmuModel>(
    k: &Kit,
    c: Component,
    x: *const f64,
    nx: usize,
) -> fmiStatus {
    let func = k.set_continuous_states.name;
    let f = |inst: &mut Instance<M>| {
        if !check_len(inst, func, "nx", nx, spec::<M>().states.len()) {
            return fmiError;
        }
        // SAFETY: `x` is null or an array of `nx` reals (fmi2SetContinuousStates,
        // fmi3SetContinuousStates).
        let Some(x) = (unsafe { slice(x, nx) }) else {
            inst.core
                .error(&format!("{func}: x is null with nx = {nx}."));
            return fmiError;
        };
        if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            let name = spec::<M>().states[i].state;
            inst.core
                .error(&format!("{func}: x[{i}] ({name}) = {v} is not finite."));
            return fmiError;
        }
        match inst.run.model.me_set_states(x) {
            Ok(()) => {
                inst.run.dirty = true;
                fmiOK
            }
            Err(e) => model_status(inst, func, e),
        }
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_me::<M>(k.v, c, &k.set_continuous_states, f) }
}

/// The vectors a Model Exchange instance hands out, each with its getter in both versions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Vector {
    /// fmi2GetContinuousStates, fmi3GetContinuousStates.
    States,
    /// fmi2GetDerivatives, fmi3GetContinuousStateDerivatives.
    Derivatives,
    /// fmi2GetEventIndicators, fmi3GetEventIndicators.
    EventIndicators,
    /// fmi2GetNominalsOfContinuousStates, fmi3GetNominalsOfContinuousStates.
    Nominals,
}

/// The body of the getters of a vector ([`Vector`]): the length and pointer checks, the lazy
/// evaluation ([`refresh`]; not for the nominals, which are constants), then the values.
///
/// # Safety
/// `out` is null or an array of `n` reals, `c` as for [`with_in`].
pub unsafe fn get_vector_in<M: FmuModel>(
    k: &Kit,
    which: Vector,
    c: Component,
    out: *mut f64,
    n: usize,
) -> fmiStatus {
    let (call, what, want) = match which {
        Vector::States => (&k.get_continuous_states, "nx", n_states::<M>()),
        Vector::Derivatives => (&k.get_derivatives, "nx", n_states::<M>()),
        Vector::EventIndicators => (&k.get_event_indicators, "ni", n_indicators::<M>()),
        Vector::Nominals => (&k.get_nominals, "nx", n_states::<M>()),
    };
    let func = call.name;
    let f = |inst: &mut Instance<M>| {
        if !check_len(inst, func, what, n, want) {
            return fmiError;
        }
        // SAFETY: by the contract, `out` is null or an array of `n` reals.
        let Some(out) = (unsafe { slice_out(out, n) }) else {
            inst.core
                .error(&format!("{func}: the array is null with {what} = {n}."));
            return fmiError;
        };
        let s = if which == Vector::Nominals {
            fmiOK
        } else {
            refresh(inst, func)
        };
        if s > fmiWarning {
            return s;
        }
        let mut v = vec![0.0; n];
        fill(inst, which, &mut v);
        for (o, x) in out.iter_mut().zip(v) {
            o.write(x);
        }
        s
    };
    // SAFETY: `c` is passed on under this function's contract.
    unsafe { with_me::<M>(k.v, c, call, f) }
}

/// The values of vector `which` of the instance, into `v` (of the model's length).
fn fill<M: FmuModel>(inst: &Instance<M>, which: Vector, v: &mut [f64]) {
    let run = &inst.run;
    let states = spec::<M>().states;
    match which {
        Vector::States => run.model.me_get_states(v),
        Vector::Derivatives => {
            for (d, s) in v.iter_mut().zip(states) {
                *d = real_index::<M>(s.derivative).map_or(f64::NAN, |i| run.values.real[i]);
            }
        }
        Vector::EventIndicators => run.model.me_event_indicators(&run.values, run.time, v),
        Vector::Nominals => {
            for (n, s) in v.iter_mut().zip(states) {
                *n = s.nominal;
            }
        }
    }
}

/// The number of continuous states.
pub fn n_states<M: FmuModel>() -> usize {
    spec::<M>().states.len()
}

/// The number of event indicators.
pub fn n_indicators<M: FmuModel>() -> usize {
    spec::<M>().event_indicators.len()
}
