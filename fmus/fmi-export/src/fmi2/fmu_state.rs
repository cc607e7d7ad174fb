//! The FMI 2.0 FMU state functions: the bodies of [`crate::core::fmu_state`] with [`KIT2`] (FMI
//! 2.0's names and masks) and the GUID as the identity of a serialized state.

use super::ffi::*;
use super::machine::{MASK_FMU_STATE, SNAPSHOT_STATES, V2};
use super::xml::guid;
use crate::core::fmu_state::*;
use crate::core::model::FmuModel;
use crate::core::wrap::thin;

/// FMI 2.0.
static KIT2: Kit = Kit {
    v: &V2,
    get: "fmi2GetFMUstate",
    set: "fmi2SetFMUstate",
    free: "fmi2FreeFMUstate",
    size: "fmi2SerializedFMUstateSize",
    serialize: "fmi2SerializeFMUstate",
    deserialize: "fmi2DeSerializeFMUstate",
    mask_get: MASK_FMU_STATE,
    mask_set: MASK_FMU_STATE,
    mask_free: MASK_FMU_STATE,
    states: &SNAPSHOT_STATES,
};

thin! { KIT2, fmi2Component, fmi2Status;
    /// fmi2GetFMUstate.
    get_fmu_state => get_in [] (s: *mut fmi2FMUstate);
    /// fmi2SetFMUstate.
    set_fmu_state => set_in [] (s: fmi2FMUstate);
    /// fmi2FreeFMUstate.
    free_fmu_state => free_in [] (s: *mut fmi2FMUstate);
    /// fmi2SerializedFMUstateSize.
    serialized_fmu_state_size => size_in [guid::<M>] (s: fmi2FMUstate, size: *mut usize);
}

/// fmi2SerializeFMUstate.
///
/// # Safety
/// The contract of fmi2SerializeFMUstate.
pub unsafe fn serialize_fmu_state<M: FmuModel>(
    c: fmi2Component,
    s: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: the arguments are passed on under this function's contract; the bytes are bytes
    // whatever the signedness of C's char.
    unsafe { serialize_in::<M>(&KIT2, guid::<M>, c, s, bytes.cast(), size) }
}

/// fmi2DeSerializeFMUstate.
///
/// # Safety
/// The contract of fmi2DeSerializeFMUstate.
pub unsafe fn deserialize_fmu_state<M: FmuModel>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    s: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: as above.
    unsafe { deserialize_in::<M>(&KIT2, guid::<M>, c, bytes.cast(), size, s) }
}
