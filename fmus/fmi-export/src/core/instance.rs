//! One FMU instance: its logger, its [`RunState`] and the FMU states it handed
//! out.

use crate::core::log::Core;
use crate::core::model::FmuModel;
use crate::core::state::RunState;

/// Magic number at the start of every instance, to refuse pointers that are not ours.
pub const INSTANCE_MAGIC: u64 = 0x4849_4c4c_464d_5532; // "HILLFMU2"

/// The magic of an instance of model `M`: [`INSTANCE_MAGIC`] mixed with an FNV-1a hash of the
/// model identifier, so that an instance handed to another FMU's functions is refused too.
pub fn instance_magic<M: FmuModel>() -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in M::MODEL_IDENTIFIER.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    INSTANCE_MAGIC ^ h
}

/// What an fmi2Component and an fmi3Instance point to. `repr(C)` with `magic` first: the first 8 bytes of every
/// instance of every model of this layer are its magic, so the entry points can read them
/// before they treat the pointer as an `Instance<M>` of their own model.
#[repr(C)]
pub struct Instance<M: FmuModel> {
    /// [`instance_magic`] of `M` while the instance lives, 0 once freed.
    pub magic: u64,
    /// The logger and the status of the current call.
    pub core: Core,
    /// What an FMU state snapshots.
    pub run: RunState<M>,
    /// FMU states handed out by this instance. An fmi2FMUstate is the address of one of these
    /// boxes; it is only ever compared with them, never dereferenced, so a foreign or freed
    /// pointer is refused and the states live exactly as long as the instance keeps them.
    pub snapshots: Vec<Box<RunState<M>>>,
    /// Instantiated for Model Exchange (fmi2ModelExchange, fmi3InstantiateModelExchange): its
    /// states are those of the Model Exchange state machine.
    pub me: bool,
}

impl<M: FmuModel> Instance<M> {
    /// A fresh instance (co-simulation until the instantiate function says otherwise).
    pub fn new(core: Core) -> Self {
        Self {
            magic: instance_magic::<M>(),
            core,
            run: RunState::new(),
            snapshots: Vec::new(),
            me: false,
        }
    }

    /// The position in [`Self::snapshots`] of the FMU state `s`, if it is one of this instance.
    pub fn snapshot(&self, s: *const std::ffi::c_void) -> Option<usize> {
        if s.is_null() {
            return None;
        }
        self.snapshots
            .iter()
            .position(|b| std::ptr::eq(&**b as *const RunState<M> as *const _, s))
    }
}
