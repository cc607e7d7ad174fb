//! The directional and adjoint derivatives of both versions (fmi2GetDirectionalDerivative,
//! fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative): one body, [`derivative_in`], for
//! the forward product J seed and the adjoint product seed^T J of the same Jacobian, which the
//! model computes from its analytic partials ([`FmuModel::partials`]).
//!
//! What a model declares ([`Partials`](crate::core::partials::Partials),
//! [`FmuModel::PARTIALS`]): its unknowns (the state derivatives and the Real outputs) with, per
//! unknown, the knowns (the continuous states and the Real inputs) of its structurally non-zero
//! partials. That pattern is also the
//! ModelStructure's `dependencies` of the outputs' states and of the derivatives
//! ([`crate::core::structure`]), so an importer's sparsity and the values agree.
//!
//! A model may also declare parameters among its knowns (the muscle's F_max, l_CE_opt, l_SEE0):
//! partials at fixed states and inputs, which FMI 3.0 allows outside Initialization Mode (its
//! knowns of the `<Output>` and `<ContinuousStateDerivative>` dependencies include the
//! parameters, [`Version::parameters_are_knowns`]); FMI 2.0 does not see them there (its knowns
//! are the states and inputs, the error is as for any other variable). In Initialization Mode the
//! unknowns are the InitialUnknowns and the knowns the inputs and parameters, in both versions: a
//! model with [`FmuModel::INITIAL_PARTIALS`] answers there with the derivatives total through its
//! initialization; one without answers as after it and refuses parameters.
//!
//! The guard is that of every function ([`with_in`]: pointer, call-order state, panics caught,
//! status escalation). A value reference that is unknown, of another type or not among the
//! declared unknowns (knowns) is an error naming it; a model without partials answers as an
//! unsupported function does.

#![allow(clippy::too_many_arguments)]

use crate::core::guard::{model_status, with_in};
use crate::core::instance::Instance;
use crate::core::log::{Category, Log};
use crate::core::machine::{Version, INITIALIZATION_MODE};
use crate::core::model::FmuModel;
use crate::core::ptr::{slice, slice_out};
use crate::core::status::*;
use crate::core::values::refresh;
use crate::core::vars::{lookup, Causality, Ty};

/// Whether the variable `name` of `M` is a parameter (a known only where
/// [`Version::parameters_are_knowns`]).
fn is_parameter<M: FmuModel>(name: &str) -> bool {
    M::VARIABLES
        .iter()
        .any(|d| d.name == name && d.causality == Causality::Parameter)
}

/// Which product of the Jacobian J = d unknowns / d knowns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Product {
    /// J seed: the seed by the knowns, the sensitivity by the unknowns
    /// (fmi2GetDirectionalDerivative, fmi3GetDirectionalDerivative).
    Forward,
    /// seed^T J: the seed by the unknowns, the sensitivity by the knowns
    /// (fmi3GetAdjointDerivative).
    Adjoint,
}

/// The positions of the value references `vrs` among the declared names (`pick`), or the
/// message for the first that is no Real variable or not declared (`what`: "unknown", "known").
fn resolve<M: FmuModel>(
    v: &Version,
    vrs: &[u32],
    what: &str,
    pick: impl Fn(&str) -> Option<usize>,
    declared: &str,
) -> Result<Vec<usize>, String> {
    vrs.iter()
        .map(|&r| {
            let d = lookup(M::VARIABLES, r, Ty::Real, v.type_name)?;
            pick(d.name).ok_or_else(|| {
                format!(
                    "value reference {r} ({}) is no {what} of the derivatives ({declared})",
                    d.name
                )
            })
        })
        .collect()
}

/// The body of fmi2GetDirectionalDerivative (`n_seed`, `n_sens` are then the lengths FMI 2.0
/// implies), fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative: resolve the unknowns'
/// and knowns' value references, bring the model up to date ([`refresh`]: the lazy
/// evaluation of the outputs, in Model Exchange the evaluation at the current time, states and
/// inputs), take its Jacobian ([`FmuModel::partials`]) and write the product `p` with the seed.
///
/// # Safety
/// `unknowns` (`n_unknowns`), `knowns` (`n_knowns`), `seed` (`n_seed`) and `sens` (`n_sens`)
/// are null or arrays of their lengths; `c` as for [`with_in`].
pub unsafe fn derivative_in<M: FmuModel>(
    v: &Version,
    mask: u32,
    func: &str,
    why_unsupported: &str,
    p: Product,
    c: Component,
    unknowns: *const u32,
    n_unknowns: usize,
    knowns: *const u32,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sens: *mut f64,
    n_sens: usize,
) -> fmiStatus {
    let f = |inst: &mut Instance<M>| {
        let initialization = inst.run.state & INITIALIZATION_MODE != 0;
        let initial = if initialization {
            M::INITIAL_PARTIALS
        } else {
            None
        };
        let Some(spec) = initial.or(M::PARTIALS) else {
            inst.core
                .error(&format!("{func}: not supported ({why_unsupported})."));
            return fmiError;
        };
        let (want_seed, want_sens) = match p {
            Product::Forward => (n_knowns, n_unknowns),
            Product::Adjoint => (n_unknowns, n_knowns),
        };
        if n_seed != want_seed || n_sens != want_sens {
            inst.core.error(&format!(
                "{func}: nSeed = {n_seed} and nSensitivity = {n_sens}, but nUnknowns = {n_unknowns} and nKnowns = {n_knowns} need {want_seed} and {want_sens}."
            ));
            return fmiError;
        }
        if n_unknowns == 0 || n_knowns == 0 {
            // SAFETY: by the contract, `sens` is null or an array of `n_sens` reals.
            if let Some(out) = unsafe { slice_out(sens, n_sens) } {
                for o in out {
                    o.write(0.0);
                }
            }
            return fmiOK;
        }
        // SAFETY: by the contract, each pointer is null or an array of its length; the output
        // does not overlap the inputs (FMI 2.0, 3.0).
        let arrays = unsafe {
            (
                slice(unknowns, n_unknowns),
                slice(knowns, n_knowns),
                slice(seed, n_seed),
                slice_out(sens, n_sens),
            )
        };
        let (Some(unknowns), Some(knowns), Some(seed), Some(sens)) = arrays else {
            inst.core.error(&format!(
                "{func}: a null array (unknowns, knowns, seed or sensitivity) with nUnknowns = {n_unknowns}, nKnowns = {n_knowns}."
            ));
            return fmiError;
        };
        let names =
            |list: &mut dyn Iterator<Item = &'static str>| list.collect::<Vec<_>>().join(", ");
        let rows = resolve::<M>(
            v,
            unknowns,
            "unknown",
            |n| spec.row(n),
            &names(&mut spec.unknowns.iter().map(|u| u.0)),
        );
        // Outside Initialization Mode, FMI 2.0 does not see the parameters among the knowns.
        let visible =
            |n: &str| initial.is_some() || v.parameters_are_knowns || !is_parameter::<M>(n);
        let cols = resolve::<M>(
            v,
            knowns,
            "known",
            |n| spec.col(n).filter(|_| visible(n)),
            &names(&mut spec.knowns.iter().copied().filter(|n| visible(n))),
        );
        let (rows, cols) = match (rows, cols) {
            (Ok(r), Ok(c)) => (r, c),
            (Err(why), _) | (_, Err(why)) => {
                inst.core.error(&format!("{func}: {why}."));
                return fmiError;
            }
        };
        let parameter = cols.iter().find(|&&j| is_parameter::<M>(spec.knowns[j]));
        if let (true, None, Some(j)) = (initialization, initial, parameter) {
            inst.core.error(&format!(
                "{func}: the derivatives by the parameter {} are those at fixed states (Event, Continuous-Time and Step Mode); in Initialization Mode the initial state depends on it and that derivative is not provided.",
                spec.knowns[*j]
            ));
            return fmiError;
        }
        let s = refresh(inst, func);
        if s > fmiWarning {
            return s;
        }
        let nk = spec.knowns.len();
        let mut jac = vec![0.0; spec.unknowns.len() * nk];
        let run = &mut inst.run;
        let computed = if initial.is_some() {
            run.model.initial_partials(&run.values, run.time, &mut jac)
        } else {
            run.model.partials(&run.values, run.time, inst.me, &mut jac)
        };
        if let Err(e) = computed {
            return model_status(inst, func, e).max(s);
        }
        if let Some(i) = jac.iter().position(|x| !x.is_finite()) {
            inst.core.log(
                fmiDiscard,
                Category::StatusDiscard,
                &format!(
                    "{func}: d {} / d {} is not finite at the current state.",
                    spec.unknowns[i / nk].0,
                    spec.knowns[i % nk]
                ),
            );
            return fmiDiscard;
        }
        let at = |i: usize, j: usize| jac[rows[i] * nk + cols[j]];
        match p {
            Product::Forward => {
                for (i, o) in sens.iter_mut().enumerate() {
                    o.write((0..cols.len()).map(|j| at(i, j) * seed[j]).sum());
                }
            }
            Product::Adjoint => {
                for (j, o) in sens.iter_mut().enumerate() {
                    o.write((0..rows.len()).map(|i| seed[i] * at(i, j)).sum());
                }
            }
        }
        s
    };
    // SAFETY: `c` is passed on under this function's contract.
    unsafe { with_in::<M>(v, c, func, mask, f) }
}
