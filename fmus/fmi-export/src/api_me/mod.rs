//! The Model Exchange functions of both FMI versions (FMI 2.0, chapter 3; FMI 3.0, chapter 3),
//! generic over the model: one body per function, with the version's names, masks and
//! [`crate::machine::Version`] in a `Kit` (`fmi2` has FMI 2.0's, `crate::api3::me` FMI
//! 3.0's; the state machines are [`crate::machine_me`] and [`crate::machine3`]).
//! [`crate::export_fmu!`] wraps each in a `#[no_mangle] extern "C"` function. They run through
//! `api::with_in` like the co-simulation functions: the same pointer and call-order checks,
//! logging and status escalation; a Model Exchange function called on a co-simulation instance is
//! an illegal call sequence whatever the state (`with_me`). Each `unsafe fn` here has the
//! contract of the FMI function of the same name (the pointers are null or valid arrays of the
//! given length, the instance is one of this layer's).
//!
//! The model's part is the `me_*` methods of [`FmuModel`]: the layer keeps the time, evaluates
//! the model lazily (once after each change of time, states or inputs, like the outputs of
//! co-simulation after a set) and reads the derivatives from the derivative variables the
//! evaluation wrote.
#![allow(clippy::missing_safety_doc, clippy::too_many_arguments)]

mod events;
mod fmi2;

pub(crate) use events::*;
pub use fmi2::*;

use crate::api::model_status;
use crate::api::ptr::{slice, slice_out};
use crate::ffi::*;
use crate::instance::Instance;
use crate::machine::Version;
use crate::machine_me::*;
use crate::me::MeSpec;
use crate::FmuModel;

/// One function of a [`Kit`]: its name and the states it is allowed in.
pub(crate) struct Call {
    pub name: &'static str,
    pub mask: u32,
}

/// What the Model Exchange functions of one FMI version need: the version's names and
/// messages, and per function its name and mask.
pub(crate) struct Kit {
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
/// As `api::instance`.
pub(crate) unsafe fn is_me<M: FmuModel>(c: fmi2Component) -> bool {
    // SAFETY: the contract is that of `instance`; the reference ends here.
    unsafe { crate::api::instance::<M>(c) }.is_some_and(|i| i.me)
}

/// [`crate::api::with_in`] for the Model Exchange function `call`: on a co-simulation instance
/// its mask is empty (an illegal call sequence in every state, the state unchanged).
///
/// # Safety
/// As `api::instance`.
pub(crate) unsafe fn with_me<M: FmuModel>(
    v: &Version,
    c: fmi2Component,
    call: &Call,
    f: impl FnOnce(&mut Instance<M>) -> fmi2Status,
) -> fmi2Status {
    // SAFETY: the contract of `with_me` is that of `is_me` and `with_in`.
    let mask = if unsafe { is_me::<M>(c) } {
        call.mask
    } else {
        0
    };
    // SAFETY: as above.
    unsafe { crate::api::with_in::<M>(v, c, call.name, mask, f) }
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
pub(crate) fn exit_initialization_mode<M: FmuModel>(
    inst: &mut Instance<M>,
    func: &str,
) -> fmi2Status {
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
            fmi2OK
        }
        Err(e) => model_status(inst, func, e).max(fmi2Error),
    }
}

/// Bring the outputs and derivatives of a Model Exchange instance up to date before a get: in
/// Initialization Mode the model's initialization (the states follow from it) and its first
/// evaluation, in Event and Continuous-Time Mode an evaluation at the current time, states and
/// inputs.
pub(crate) fn refresh<M: FmuModel>(inst: &mut Instance<M>, func: &str) -> fmi2Status {
    let run = &mut inst.run;
    if !run.dirty {
        return fmi2OK;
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
        _ => return fmi2OK,
    };
    match r {
        Ok(()) => {
            inst.run.dirty = false;
            fmi2OK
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

pub(crate) unsafe fn set_time_in<M: FmuModel>(k: &Kit, c: fmi2Component, t: f64) -> fmi2Status {
    let func = k.set_time.name;
    let f = |inst: &mut Instance<M>| {
        if !t.is_finite() {
            inst.core
                .error(&format!("{func}: time = {t} is not finite."));
            return fmi2Error;
        }
        // No check against the stopTime: a solver's trial stages may lie past it (CVODE steps
        // over the end and interpolates back).
        if t.to_bits() != inst.run.time.to_bits() {
            inst.run.time = t;
            inst.run.dirty = true;
        }
        fmi2OK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_me::<M>(k.v, c, &k.set_time, f) }
}

pub(crate) unsafe fn set_continuous_states_in<M: FmuModel>(
    k: &Kit,
    c: fmi2Component,
    x: *const f64,
    nx: usize,
) -> fmi2Status {
    let func = k.set_continuous_states.name;
    let f = |inst: &mut Instance<M>| {
        if !check_len(inst, func, "nx", nx, spec::<M>().states.len()) {
            return fmi2Error;
        }
        // SAFETY: `x` is null or an array of `nx` reals (fmi2SetContinuousStates,
        // fmi3SetContinuousStates).
        let Some(x) = (unsafe { slice(x, nx) }) else {
            inst.core
                .error(&format!("{func}: x is null with nx = {nx}."));
            return fmi2Error;
        };
        if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            let name = spec::<M>().states[i].state;
            inst.core
                .error(&format!("{func}: x[{i}] ({name}) = {v} is not finite."));
            return fmi2Error;
        }
        match inst.run.model.me_set_states(x) {
            Ok(()) => {
                inst.run.dirty = true;
                fmi2OK
            }
            Err(e) => model_status(inst, func, e),
        }
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_me::<M>(k.v, c, &k.set_continuous_states, f) }
}

/// The shared body of the getters of a vector (states, derivatives, event indicators,
/// nominals): the length and pointer checks, the lazy evaluation (`refresh`), then `fill`.
///
/// # Safety
/// `out` is null or an array of `n` reals, `c` as for [`with`].
unsafe fn get_vector<M: FmuModel>(
    k: &Kit,
    c: fmi2Component,
    call: &Call,
    what: &str,
    want: fn() -> usize,
    out: *mut fmi2Real,
    n: usize,
    evaluate: bool,
    fill: impl Fn(&Instance<M>, &mut [f64]),
) -> fmi2Status {
    let func = call.name;
    let f = |inst: &mut Instance<M>| {
        if !check_len(inst, func, what, n, want()) {
            return fmi2Error;
        }
        // SAFETY: by the contract, `out` is null or an array of `n` reals.
        let Some(out) = (unsafe { slice_out(out, n) }) else {
            inst.core
                .error(&format!("{func}: the array is null with {what} = {n}."));
            return fmi2Error;
        };
        let s = if evaluate {
            refresh(inst, func)
        } else {
            fmi2OK
        };
        if s > fmi2Warning {
            return s;
        }
        let mut v = vec![0.0; n];
        fill(inst, &mut v);
        for (o, x) in out.iter_mut().zip(v) {
            o.write(x);
        }
        s
    };
    // SAFETY: `c` is passed on under this function's contract.
    unsafe { with_me::<M>(k.v, c, call, f) }
}

/// The number of continuous states.
pub(crate) fn n_states<M: FmuModel>() -> usize {
    spec::<M>().states.len()
}

/// The number of event indicators.
pub(crate) fn n_indicators<M: FmuModel>() -> usize {
    spec::<M>().event_indicators.len()
}

pub(crate) unsafe fn get_continuous_states_in<M: FmuModel>(
    k: &Kit,
    c: fmi2Component,
    x: *mut f64,
    nx: usize,
) -> fmi2Status {
    let fill = |inst: &Instance<M>, x: &mut [f64]| inst.run.model.me_get_states(x);
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe {
        get_vector::<M>(
            k,
            c,
            &k.get_continuous_states,
            "nx",
            n_states::<M>,
            x,
            nx,
            true,
            fill,
        )
    }
}

pub(crate) unsafe fn get_derivatives_in<M: FmuModel>(
    k: &Kit,
    c: fmi2Component,
    dx: *mut f64,
    nx: usize,
) -> fmi2Status {
    let fill = |inst: &Instance<M>, dx: &mut [f64]| {
        for (d, s) in dx.iter_mut().zip(spec::<M>().states) {
            *d = real_index::<M>(s.derivative).map_or(f64::NAN, |i| inst.run.values.real[i]);
        }
    };
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe {
        get_vector::<M>(
            k,
            c,
            &k.get_derivatives,
            "nx",
            n_states::<M>,
            dx,
            nx,
            true,
            fill,
        )
    }
}

pub(crate) unsafe fn get_event_indicators_in<M: FmuModel>(
    k: &Kit,
    c: fmi2Component,
    z: *mut f64,
    ni: usize,
) -> fmi2Status {
    let fill = |inst: &Instance<M>, z: &mut [f64]| {
        let run = &inst.run;
        run.model.me_event_indicators(&run.values, run.time, z);
    };
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe {
        get_vector::<M>(
            k,
            c,
            &k.get_event_indicators,
            "ni",
            n_indicators::<M>,
            z,
            ni,
            true,
            fill,
        )
    }
}

pub(crate) unsafe fn get_nominals_in<M: FmuModel>(
    k: &Kit,
    c: fmi2Component,
    x: *mut f64,
    nx: usize,
) -> fmi2Status {
    let fill = |_: &Instance<M>, x: &mut [f64]| {
        for (n, s) in x.iter_mut().zip(spec::<M>().states) {
            *n = s.nominal;
        }
    };
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe {
        get_vector::<M>(
            k,
            c,
            &k.get_nominals,
            "nx",
            n_states::<M>,
            x,
            nx,
            false,
            fill,
        )
    }
}
