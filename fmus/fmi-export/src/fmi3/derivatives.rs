//! fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative: the core's one body
//! ([`crate::core::derivatives`]) with FMI 3.0's names and mask, the forward and the adjoint
//! product of the same Jacobian.

use super::ffi::*;
use super::machine::{MASK_DERIVATIVES, V3};
use crate::core::derivatives::{derivative_in, Product};
use crate::core::model::FmuModel;

/// fmi3GetDirectionalDerivative: sensitivity = J seed (FMI 3.0, section 2.2.11).
pub unsafe fn get_directional_derivative<M: FmuModel>(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> fmi3Status {
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe {
        derivative_in::<M>(
            &V3,
            MASK_DERIVATIVES,
            "fmi3GetDirectionalDerivative",
            "providesDirectionalDerivatives is false",
            Product::Forward,
            c,
            unknowns,
            n_unknowns,
            knowns,
            n_knowns,
            seed,
            n_seed,
            sensitivity,
            n_sensitivity,
        )
    }
}

/// fmi3GetAdjointDerivative: sensitivity = seed^T J (FMI 3.0, section 2.2.11).
pub unsafe fn get_adjoint_derivative<M: FmuModel>(
    c: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> fmi3Status {
    // SAFETY: the arguments are passed on under this function's contract (the module's).
    unsafe {
        derivative_in::<M>(
            &V3,
            MASK_DERIVATIVES,
            "fmi3GetAdjointDerivative",
            "providesAdjointDerivatives is false",
            Product::Adjoint,
            c,
            unknowns,
            n_unknowns,
            knowns,
            n_knowns,
            seed,
            n_seed,
            sensitivity,
            n_sensitivity,
        )
    }
}
