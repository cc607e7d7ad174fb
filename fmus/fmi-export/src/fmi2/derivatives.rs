//! fmi2GetDirectionalDerivative: the core's body ([`crate::core::derivatives`]) with FMI 2.0's
//! name and mask; FMI 2.0 passes no array lengths for the seed and the result (they are those
//! of the knowns and the unknowns).

use super::ffi::*;
use super::machine::{MASK_GET_DIRECTIONAL_DERIVATIVE, V2};
use crate::core::derivatives::{derivative_in, Product};
use crate::core::model::FmuModel;

/// fmi2GetDirectionalDerivative: dz = J dv for the unknowns `z` and the knowns `u` (FMI 2.0,
/// section 2.1.9).
pub unsafe fn get_directional_derivative<M: FmuModel>(
    c: fmi2Component,
    z: *const fmi2ValueReference,
    nz: usize,
    u: *const fmi2ValueReference,
    nu: usize,
    dv: *const fmi2Real,
    dz: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: the arguments are passed on under this function's contract (the module's): `dv`
    // has the knowns' length and `dz` the unknowns'.
    unsafe {
        derivative_in::<M>(
            &V2,
            MASK_GET_DIRECTIONAL_DERIVATIVE,
            "fmi2GetDirectionalDerivative",
            "providesDirectionalDerivative is false",
            Product::Forward,
            c,
            z,
            nz,
            u,
            nu,
            dv,
            nu,
            dz,
            nz,
        )
    }
}
