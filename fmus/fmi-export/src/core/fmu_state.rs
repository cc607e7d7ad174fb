//! The FMU state functions of both versions (fmi2GetFMUstate / fmi3GetFMUState, set, free and
//! the serialization), one body each, with the version's names and masks in a [`Kit`] and its
//! identity (the FMI 2.0 GUID, the FMI 3.0 instantiationToken) as an argument. An FMU
//! state is a boxed [`RunState`] owned by the instance ([`Instance::snapshots`]); the pointer the
//! importer gets is only compared with those boxes, never dereferenced.

use crate::core::guard::with_in;
use crate::core::instance::Instance;
use crate::core::machine::{foreign_state, Version};
use crate::core::model::FmuModel;
use crate::core::ptr::{in_out, out, slice, slice_out};
use crate::core::state::RunState;
use crate::core::status::*;

/// What the FMU state functions of one FMI version need: names, masks, the serialized
/// identity and the states a serialized state may hold.
pub struct Kit {
    pub v: &'static Version,
    pub get: &'static str,
    pub set: &'static str,
    pub free: &'static str,
    pub size: &'static str,
    pub serialize: &'static str,
    pub deserialize: &'static str,
    pub mask_get: u32,
    pub mask_set: u32,
    pub mask_free: u32,
    /// The states a serialized state may hold.
    pub states: &'static [u32],
}

/// The pointer handed out for a state.
fn handle<M: FmuModel>(b: &RunState<M>) -> FmuStatePtr {
    b as *const RunState<M> as FmuStatePtr
}

/// fmi2GetFMUstate, fmi3GetFMUState: a new state, or the given one overwritten.
///
/// # Safety
/// `s` is null or points to an FMU state pointer, `c` as for [`with_in`].
pub unsafe fn get_in<M: FmuModel>(k: &Kit, c: Component, s: *mut FmuStatePtr) -> fmiStatus {
    let func = k.get;
    let f = |inst: &mut Instance<M>| {
        // SAFETY: `s` is null or points to an initialized FMU state pointer (null or a state of
        // this instance) that the importer does not touch during the call (fmi2GetFMUstate,
        // fmi3GetFMUState).
        let Some(s) = (unsafe { in_out(s) }) else {
            inst.core
                .error(&format!("{func}: FMUstate pointer is null."));
            return fmiError;
        };
        if !s.is_null() {
            let Some(i) = inst.snapshot(*s) else {
                inst.core.error(&format!(
                    "{func}: *FMUstate is neither null nor a state of this instance."
                ));
                return fmiError;
            };
            (*inst.snapshots[i]).clone_from(&inst.run);
            return fmiOK;
        }
        let snap = Box::new(inst.run.clone());
        *s = handle(&snap);
        inst.snapshots.push(snap);
        fmiOK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_in::<M>(k.v, c, func, k.mask_get, f) }
}

/// fmi2SetFMUstate, fmi3SetFMUState: the instance restored from a state of its own.
///
/// # Safety
/// As [`with_in`].
pub unsafe fn set_in<M: FmuModel>(k: &Kit, c: Component, s: FmuStatePtr) -> fmiStatus {
    let func = k.set;
    let f = |inst: &mut Instance<M>| {
        let Some(i) = inst.snapshot(s) else {
            inst.core.error(&format!(
                "{func}: FMUstate is null or not a state of this instance."
            ));
            return fmiError;
        };
        // In place: the value vectors (and the model, where its clone_from does) keep their
        // allocations.
        inst.run.clone_from(&inst.snapshots[i]);
        fmiOK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_in::<M>(k.v, c, func, k.mask_set, f) }
}

/// fmi2FreeFMUstate, fmi3FreeFMUState.
///
/// # Safety
/// `s` is null or points to an FMU state pointer, `c` as for [`with_in`].
pub unsafe fn free_in<M: FmuModel>(k: &Kit, c: Component, s: *mut FmuStatePtr) -> fmiStatus {
    let func = k.free;
    let f = |inst: &mut Instance<M>| {
        // SAFETY: `s` is null or points to an initialized FMU state pointer that the importer
        // does not touch during the call (fmi2FreeFMUstate, fmi3FreeFMUState).
        let Some(s) = (unsafe { in_out(s) }) else {
            inst.core
                .error(&format!("{func}: FMUstate pointer is null."));
            return fmiError;
        };
        if s.is_null() {
            return fmiOK;
        }
        let Some(i) = inst.snapshot(*s) else {
            inst.core.error(&format!(
                "{func}: *FMUstate is not a state of this instance."
            ));
            return fmiError;
        };
        drop(inst.snapshots.swap_remove(i));
        *s = std::ptr::null_mut();
        fmiOK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_in::<M>(k.v, c, func, k.mask_free, f) }
}

fn serialized<M: FmuModel>(
    token: &str,
    inst: &mut Instance<M>,
    func: &str,
    s: FmuStatePtr,
) -> Result<Vec<u8>, fmiStatus> {
    let Some(i) = inst.snapshot(s) else {
        inst.core.error(&format!(
            "{func}: FMUstate is null or not a state of this instance."
        ));
        return Err(fmiError);
    };
    inst.snapshots[i].serialize_as(token).map_err(|e| {
        inst.core.error(&format!("{func}: {e}."));
        fmiError
    })
}

/// fmi2SerializedFMUstateSize, fmi3SerializedFMUStateSize (`token`: the identity the
/// serialized state carries).
///
/// # Safety
/// `size` is null or writable, `c` as for [`with_in`].
pub unsafe fn size_in<M: FmuModel>(
    k: &Kit,
    token: fn() -> &'static str,
    c: Component,
    s: FmuStatePtr,
    size: *mut usize,
) -> fmiStatus {
    let func = k.size;
    let f = |inst: &mut Instance<M>| {
        // SAFETY: `size` is null or points to a writable size_t (fmi2SerializedFMUstateSize,
        // fmi3SerializedFMUStateSize).
        let Some(size) = (unsafe { out(size) }) else {
            inst.core.error(&format!("{func}: size pointer is null."));
            return fmiError;
        };
        match serialized(token(), inst, func, s) {
            Ok(b) => {
                size.write(b.len());
                fmiOK
            }
            Err(st) => st,
        }
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_in::<M>(k.v, c, func, k.mask_get, f) }
}

/// fmi2SerializeFMUstate, fmi3SerializeFMUState.
///
/// # Safety
/// `bytes` is null or a writable buffer of `size` bytes, `c` as for [`with_in`].
pub unsafe fn serialize_in<M: FmuModel>(
    k: &Kit,
    token: fn() -> &'static str,
    c: Component,
    s: FmuStatePtr,
    bytes: *mut u8,
    size: usize,
) -> fmiStatus {
    let func = k.serialize;
    let f = |inst: &mut Instance<M>| {
        if bytes.is_null() {
            inst.core
                .error(&format!("{func}: serializedState is null."));
            return fmiError;
        }
        match serialized(token(), inst, func, s) {
            Ok(b) if b.len() <= size => {
                // SAFETY: `bytes` is non-null and, by the contract of fmi2SerializeFMUstate and
                // fmi3SerializeFMUState, a writable buffer of `size` bytes, of which the first
                // `b.len() <= size` are written here.
                let Some(buf) = (unsafe { slice_out(bytes.cast::<u8>(), b.len()) }) else {
                    inst.core
                        .error(&format!("{func}: serializedState is not a buffer."));
                    return fmiError;
                };
                for (o, &x) in buf.iter_mut().zip(&b) {
                    o.write(x);
                }
                fmiOK
            }
            Ok(b) => {
                inst.core.error(&format!(
                    "{func}: buffer of {size} bytes is too small, {} needed.",
                    b.len()
                ));
                fmiError
            }
            Err(st) => st,
        }
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_in::<M>(k.v, c, func, k.mask_get, f) }
}

/// fmi2DeSerializeFMUstate, fmi3DeserializeFMUState: the state must carry `token` and be one
/// of the instance's interface.
///
/// # Safety
/// `bytes` is null or `size` readable bytes, `s` null or an FMU state pointer, `c` as for
/// [`with_in`].
pub unsafe fn deserialize_in<M: FmuModel>(
    k: &Kit,
    token: fn() -> &'static str,
    c: Component,
    bytes: *const u8,
    size: usize,
    s: *mut FmuStatePtr,
) -> fmiStatus {
    let func = k.deserialize;
    let f = |inst: &mut Instance<M>| {
        // SAFETY: `bytes` is null or `size` readable bytes and `s` null or an initialized FMU
        // state pointer, neither touched by the importer during the call
        // (fmi2DeSerializeFMUstate, fmi3DeserializeFMUState).
        let buf = unsafe { slice(bytes.cast::<u8>(), size) }.filter(|_| !bytes.is_null());
        // SAFETY: see above.
        let (Some(buf), Some(s)) = (buf, unsafe { in_out(s) }) else {
            inst.core.error(&format!(
                "{func}: serializedState or FMUstate pointer is null."
            ));
            return fmiError;
        };
        let target = if s.is_null() {
            None
        } else {
            let Some(i) = inst.snapshot(*s) else {
                inst.core.error(&format!(
                    "{func}: *FMUstate is neither null nor a state of this instance."
                ));
                return fmiError;
            };
            Some(i)
        };
        let data = match RunState::<M>::deserialize_as(buf, token(), k.states) {
            Ok(d) => d,
            Err(e) => {
                inst.core.error(&format!("{func}: {e}."));
                return fmiError;
            }
        };
        if foreign_state(inst.me, data.state) {
            inst.core.error(&format!(
                "{func}: the serialized state is one of the other interface (state {}).",
                (k.v.state_name)(data.state)
            ));
            return fmiError;
        }
        match target {
            Some(i) => *inst.snapshots[i] = data,
            None => {
                let snap = Box::new(data);
                *s = handle(&snap);
                inst.snapshots.push(snap);
            }
        }
        fmiOK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_in::<M>(k.v, c, func, k.mask_get, f) }
}
