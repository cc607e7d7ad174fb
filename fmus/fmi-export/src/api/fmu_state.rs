//! fmi2GetFMUstate, fmi2SetFMUstate, fmi2FreeFMUstate and their serialization, and the same
//! functions of FMI 3.0 (one body each, with the version's names and masks in a [`Kit`]). An FMU
//! state is a boxed [`RunState`] owned by the instance ([`Instance::snapshots`]); the pointer the
//! importer gets is only compared with those boxes, never dereferenced.

use super::ptr::{in_out, out, slice, slice_out};
use super::with_in;
use crate::ffi::*;
use crate::instance::Instance;
use crate::machine::{Version, MASK_FMU_STATE, SNAPSHOT_STATES, V2};
use crate::state::RunState;
use crate::FmuModel;

/// What the FMU state functions of one FMI version need: names, masks, the serialized
/// identity and the states a serialized state may hold.
pub(crate) struct Kit {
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
    /// FMI 3.0: the serialized state carries the instantiationToken, not the GUID.
    pub v3: bool,
    pub states: &'static [u32],
}

/// FMI 2.0.
pub(crate) static KIT2: Kit = Kit {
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
    v3: false,
    states: &SNAPSHOT_STATES,
};

impl Kit {
    /// The identity a serialized state of model `M` carries in this version.
    fn token<M: FmuModel>(&self) -> &'static str {
        if self.v3 {
            crate::xml3::token::<M>()
        } else {
            crate::xml::guid::<M>()
        }
    }
}

/// The pointer handed out for a state.
fn handle<M: FmuModel>(b: &RunState<M>) -> fmi2FMUstate {
    b as *const RunState<M> as fmi2FMUstate
}

/// The FMI 2.0 functions: each the shared body with [`KIT2`].
macro_rules! v2 {
    ($($name:ident => $inner:ident ( $($arg:ident : $t:ty),* );)*) => {$(
        pub unsafe fn $name<M: FmuModel>(c: fmi2Component, $($arg: $t),*) -> fmi2Status {
            // SAFETY: the arguments are passed on under this function's contract (the module's).
            unsafe { $inner::<M>(&KIT2, c, $($arg),*) }
        }
    )*};
}
v2! {
    get_fmu_state => get_in(s: *mut fmi2FMUstate);
    set_fmu_state => set_in(s: fmi2FMUstate);
    free_fmu_state => free_in(s: *mut fmi2FMUstate);
    serialized_fmu_state_size => size_in(s: fmi2FMUstate, size: *mut usize);
    serialize_fmu_state => serialize_in(s: fmi2FMUstate, bytes: *mut fmi2Byte, size: usize);
    deserialize_fmu_state => deserialize_in(bytes: *const fmi2Byte, size: usize, s: *mut fmi2FMUstate);
}

pub(crate) unsafe fn get_in<M: FmuModel>(
    k: &Kit,
    c: fmi2Component,
    s: *mut fmi2FMUstate,
) -> fmi2Status {
    let func = k.get;
    let f = |inst: &mut Instance<M>| {
        // SAFETY: `s` is null or points to an initialized FMU state pointer (null or a state of
        // this instance) that the importer does not touch during the call (fmi2GetFMUstate,
        // fmi3GetFMUState).
        let Some(s) = (unsafe { in_out(s) }) else {
            inst.core
                .error(&format!("{func}: FMUstate pointer is null."));
            return fmi2Error;
        };
        if !s.is_null() {
            let Some(i) = inst.snapshot(*s) else {
                inst.core.error(&format!(
                    "{func}: *FMUstate is neither null nor a state of this instance."
                ));
                return fmi2Error;
            };
            (*inst.snapshots[i]).clone_from(&inst.run);
            return fmi2OK;
        }
        let snap = Box::new(inst.run.clone());
        *s = handle(&snap);
        inst.snapshots.push(snap);
        fmi2OK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_in::<M>(k.v, c, func, k.mask_get, f) }
}

pub(crate) unsafe fn set_in<M: FmuModel>(k: &Kit, c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
    let func = k.set;
    let f = |inst: &mut Instance<M>| {
        let Some(i) = inst.snapshot(s) else {
            inst.core.error(&format!(
                "{func}: FMUstate is null or not a state of this instance."
            ));
            return fmi2Error;
        };
        // In place: the value vectors (and the model, where its clone_from does) keep their
        // allocations.
        inst.run.clone_from(&inst.snapshots[i]);
        fmi2OK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_in::<M>(k.v, c, func, k.mask_set, f) }
}

pub(crate) unsafe fn free_in<M: FmuModel>(
    k: &Kit,
    c: fmi2Component,
    s: *mut fmi2FMUstate,
) -> fmi2Status {
    let func = k.free;
    let f = |inst: &mut Instance<M>| {
        // SAFETY: `s` is null or points to an initialized FMU state pointer that the importer
        // does not touch during the call (fmi2FreeFMUstate, fmi3FreeFMUState).
        let Some(s) = (unsafe { in_out(s) }) else {
            inst.core
                .error(&format!("{func}: FMUstate pointer is null."));
            return fmi2Error;
        };
        if s.is_null() {
            return fmi2OK;
        }
        let Some(i) = inst.snapshot(*s) else {
            inst.core.error(&format!(
                "{func}: *FMUstate is not a state of this instance."
            ));
            return fmi2Error;
        };
        drop(inst.snapshots.swap_remove(i));
        *s = std::ptr::null_mut();
        fmi2OK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_in::<M>(k.v, c, func, k.mask_free, f) }
}

fn serialized<M: FmuModel>(
    k: &Kit,
    inst: &mut Instance<M>,
    func: &str,
    s: fmi2FMUstate,
) -> Result<Vec<u8>, fmi2Status> {
    let Some(i) = inst.snapshot(s) else {
        inst.core.error(&format!(
            "{func}: FMUstate is null or not a state of this instance."
        ));
        return Err(fmi2Error);
    };
    inst.snapshots[i].serialize_as(k.token::<M>()).map_err(|e| {
        inst.core.error(&format!("{func}: {e}."));
        fmi2Error
    })
}

pub(crate) unsafe fn size_in<M: FmuModel>(
    k: &Kit,
    c: fmi2Component,
    s: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    let func = k.size;
    let f = |inst: &mut Instance<M>| {
        // SAFETY: `size` is null or points to a writable size_t (fmi2SerializedFMUstateSize,
        // fmi3SerializedFMUStateSize).
        let Some(size) = (unsafe { out(size) }) else {
            inst.core.error(&format!("{func}: size pointer is null."));
            return fmi2Error;
        };
        match serialized(k, inst, func, s) {
            Ok(b) => {
                size.write(b.len());
                fmi2OK
            }
            Err(st) => st,
        }
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_in::<M>(k.v, c, func, k.mask_get, f) }
}

pub(crate) unsafe fn serialize_in<M: FmuModel>(
    k: &Kit,
    c: fmi2Component,
    s: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    let func = k.serialize;
    let f = |inst: &mut Instance<M>| {
        if bytes.is_null() {
            inst.core
                .error(&format!("{func}: serializedState is null."));
            return fmi2Error;
        }
        match serialized(k, inst, func, s) {
            Ok(b) if b.len() <= size => {
                // SAFETY: `bytes` is non-null and, by the contract of fmi2SerializeFMUstate and
                // fmi3SerializeFMUState, a writable buffer of `size` bytes, of which the first
                // `b.len() <= size` are written here.
                let Some(buf) = (unsafe { slice_out(bytes.cast::<u8>(), b.len()) }) else {
                    inst.core
                        .error(&format!("{func}: serializedState is not a buffer."));
                    return fmi2Error;
                };
                for (o, &x) in buf.iter_mut().zip(&b) {
                    o.write(x);
                }
                fmi2OK
            }
            Ok(b) => {
                inst.core.error(&format!(
                    "{func}: buffer of {size} bytes is too small, {} needed.",
                    b.len()
                ));
                fmi2Error
            }
            Err(st) => st,
        }
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_in::<M>(k.v, c, func, k.mask_get, f) }
}

pub(crate) unsafe fn deserialize_in<M: FmuModel>(
    k: &Kit,
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    s: *mut fmi2FMUstate,
) -> fmi2Status {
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
            return fmi2Error;
        };
        let target = if s.is_null() {
            None
        } else {
            let Some(i) = inst.snapshot(*s) else {
                inst.core.error(&format!(
                    "{func}: *FMUstate is neither null nor a state of this instance."
                ));
                return fmi2Error;
            };
            Some(i)
        };
        let data = match RunState::<M>::deserialize_as(buf, k.token::<M>(), k.states) {
            Ok(d) => d,
            Err(e) => {
                inst.core.error(&format!("{func}: {e}."));
                return fmi2Error;
            }
        };
        if crate::machine_me::foreign_state(inst.me, data.state) {
            inst.core.error(&format!(
                "{func}: the serialized state is one of the other interface (state {}).",
                (k.v.state_name)(data.state)
            ));
            return fmi2Error;
        }
        match target {
            Some(i) => *inst.snapshots[i] = data,
            None => {
                let snap = Box::new(data);
                *s = handle(&snap);
                inst.snapshots.push(snap);
            }
        }
        fmi2OK
    };
    // SAFETY: `c` is passed on under this function's contract (the module's).
    unsafe { with_in::<M>(k.v, c, func, k.mask_get, f) }
}
