//! The FMI 3.0 FMU state functions: the bodies of [`crate::core::fmu_state`] with [`KIT3`] (FMI
//! 3.0's names and masks) and the instantiationToken as the identity of a serialized state.

use super::ffi::*;
use super::machine::*;
use super::xml::token;
use crate::core::fmu_state::*;
use crate::core::model::FmuModel;
use crate::core::wrap::thin;

/// FMI 3.0.
static KIT3: Kit = Kit {
    v: &V3,
    get: "fmi3GetFMUState",
    set: "fmi3SetFMUState",
    free: "fmi3FreeFMUState",
    size: "fmi3SerializedFMUStateSize",
    serialize: "fmi3SerializeFMUState",
    deserialize: "fmi3DeserializeFMUState",
    mask_get: MASK_GET_FMU_STATE,
    mask_set: MASK_SET_FMU_STATE,
    mask_free: MASK_FREE_FMU_STATE,
    states: &SNAPSHOT_STATES,
};

thin! { KIT3, fmi3Instance, fmi3Status;
    /// fmi3GetFMUState.
    get_fmu_state => get_in [] (s: *mut fmi3FMUState);
    /// fmi3SetFMUState.
    set_fmu_state => set_in [] (s: fmi3FMUState);
    /// fmi3FreeFMUState.
    free_fmu_state => free_in [] (s: *mut fmi3FMUState);
    /// fmi3SerializedFMUStateSize.
    serialized_fmu_state_size => size_in [token::<M>] (s: fmi3FMUState, size: *mut usize);
    /// fmi3SerializeFMUState.
    serialize_fmu_state => serialize_in [token::<M>] (s: fmi3FMUState, bytes: *mut fmi3Byte, size: usize);
    /// fmi3DeserializeFMUState.
    deserialize_fmu_state => deserialize_in [token::<M>] (bytes: *const fmi3Byte, size: usize, s: *mut fmi3FMUState);
}
