//! What an FMU state snapshots ([`RunState`]), and its serialized form.
//!
//! An instance holds one [`RunState`]; fmi2GetFMUstate / fmi3GetFMUState clones it into a state of
//! its own, the set functions clone it back (`clone_from`, reusing the allocations), fmi2Reset /
//! fmi3Reset rebuilds it with [`RunState::new`] and the serialize functions encode it.
//!
//! Serialized layout (all integers little-endian):
//! `"HILLFMUS"` | format version u32 | identifier length u32 | identifier | GUID length u32 | GUID |
//! payload length u64 | payload (postcard of [`RunState`]) | CRC-32 of everything before it.
//! Every length is checked against the buffer before it is read; the identifier, GUID and format
//! version must match this FMU, the checksum must match, and the decoded values must fit the
//! variable table.

use crate::core::machine::INSTANTIATED;
use crate::core::model::FmuModel;
use crate::core::vars::Values;
use serde::{Deserialize, Serialize};

/// The first bytes of every serialized state.
pub const MAGIC: &[u8; 8] = b"HILLFMUS";
/// The format version of the serialized states this layer writes and reads.
pub const FORMAT_VERSION: u32 = 1;

/// Everything an FMU state restores: the state-machine state, the variable values, the model's
/// internal state and the time keeping. Model data only, no pointers. (The field order is the
/// serialized order of format version 1.)
#[derive(Serialize, Deserialize)]
#[serde(bound = "M: FmuModel")]
pub struct RunState<M: FmuModel> {
    /// The state-machine state (a bit of [`crate::core::machine`]).
    pub state: u32,
    /// The values of the variables.
    pub values: Values,
    /// The model's internal state.
    pub model: M,
    /// The start time of the experiment.
    pub start_time: f64,
    /// The stop time of the experiment, if defined.
    pub stop_time: Option<f64>,
    /// The FMU's time.
    pub time: f64,
    /// The end of the last successful step (fmi2LastSuccessfulTime, fmi3DoStep's
    /// lastSuccessfulTime).
    pub last_successful_time: f64,
    /// The model has ended the simulation (fmi2Terminated, terminateSimulation).
    pub terminated: bool,
    /// Inputs or tunable parameters were set since outputs were last computed.
    pub dirty: bool,
}

impl<M: FmuModel> Clone for RunState<M> {
    fn clone(&self) -> Self {
        Self {
            state: self.state,
            values: self.values.clone(),
            model: self.model.clone(),
            start_time: self.start_time,
            stop_time: self.stop_time,
            time: self.time,
            last_successful_time: self.last_successful_time,
            terminated: self.terminated,
            dirty: self.dirty,
        }
    }

    /// Field by field, so that the value vectors (and the model, where its `clone_from` does)
    /// reuse their allocations.
    fn clone_from(&mut self, other: &Self) {
        self.state = other.state;
        self.values.clone_from(&other.values);
        self.model.clone_from(&other.model);
        self.start_time = other.start_time;
        self.stop_time = other.stop_time;
        self.time = other.time;
        self.last_successful_time = other.last_successful_time;
        self.terminated = other.terminated;
        self.dirty = other.dirty;
    }
}

impl<M: FmuModel> Default for RunState<M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<M: FmuModel> RunState<M> {
    /// The state right after instantiation or fmi2Reset: start values, fresh model.
    pub fn new() -> Self {
        Self {
            state: INSTANTIATED,
            values: Values::start(M::VARIABLES),
            model: M::new(),
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            last_successful_time: 0.0,
            terminated: false,
            dirty: true,
        }
    }

    /// The serialized form carrying `guid` (the FMI 2.0 GUID or the FMI 3.0 instantiationToken).
    pub fn serialize_as(&self, guid: &str) -> Result<Vec<u8>, String> {
        let payload =
            postcard::to_allocvec(self).map_err(|e| format!("cannot encode the state: {e}"))?;
        let id = M::MODEL_IDENTIFIER.as_bytes();
        let guid = guid.as_bytes();
        let mut out =
            Vec::with_capacity(8 + 4 + 4 + id.len() + 4 + guid.len() + 8 + payload.len() + 4);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(id.len() as u32).to_le_bytes());
        out.extend_from_slice(id);
        out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
        out.extend_from_slice(guid);
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&payload);
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        Ok(out)
    }

    /// Decode and check a state that must carry `own` (GUID or instantiationToken) and hold one
    /// of `states`.
    pub fn deserialize_as(bytes: &[u8], own: &str, states: &[u32]) -> Result<Self, String> {
        let mut r = Reader { b: bytes, pos: 0 };
        if r.take(8)? != MAGIC {
            return Err("not a serialized FMU state of this project (bad magic)".into());
        }
        let version = r.u32()?;
        if version != FORMAT_VERSION {
            return Err(format!(
                "serialized state has format version {version}, this FMU reads {FORMAT_VERSION}"
            ));
        }
        let n = r.u32()? as usize;
        let id = r.take(n)?;
        if id != M::MODEL_IDENTIFIER.as_bytes() {
            return Err(format!(
                "serialized state belongs to FMU \"{}\", not \"{}\"",
                String::from_utf8_lossy(id),
                M::MODEL_IDENTIFIER
            ));
        }
        let n = r.u32()? as usize;
        let guid = r.take(n)?;
        if guid != own.as_bytes() {
            return Err(format!(
                "serialized state has GUID {}, this FMU is {own}",
                String::from_utf8_lossy(guid),
            ));
        }
        let n = usize::try_from(r.u64()?).map_err(|_| "payload length too large".to_string())?;
        let payload = r.take(n)?;
        let body_end = r.pos;
        let crc = r.u32()?;
        if r.pos != bytes.len() {
            return Err(format!(
                "{} trailing bytes after the serialized state",
                bytes.len() - r.pos
            ));
        }
        if crc32fast::hash(&bytes[..body_end]) != crc {
            return Err("checksum mismatch: the serialized state is corrupt".into());
        }
        let data: RunState<M> =
            postcard::from_bytes(payload).map_err(|e| format!("cannot decode the state: {e}"))?;
        data.check(states)?;
        data.model
            .check_restored()
            .map_err(|e| format!("the serialized model state is not valid: {e}"))?;
        Ok(data)
    }

    fn check(&self, states: &[u32]) -> Result<(), String> {
        let start = Values::start(M::VARIABLES);
        if self.values.real.len() != start.real.len()
            || self.values.integer.len() != start.integer.len()
            || self.values.boolean.len() != start.boolean.len()
        {
            return Err("serialized state does not fit this FMU's variables".into());
        }
        // The error state too: see [`crate::fmi2::machine::SNAPSHOT_STATES`] (restoring such a state puts the
        // instance back into the error state).
        if !states.contains(&self.state) {
            return Err(format!(
                "serialized state has an invalid state-machine state {}",
                self.state
            ));
        }
        if !self.time.is_finite() || !self.start_time.is_finite() {
            return Err("serialized state has a non-finite time".into());
        }
        Ok(())
    }
}

struct Reader<'a> {
    b: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.b.len())
            .ok_or_else(|| {
                format!(
                    "serialized state is truncated: {} bytes, needed {} at offset {}",
                    self.b.len(),
                    n,
                    self.pos
                )
            })?;
        let s = &self.b[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32, String> {
        let s = self.take(4)?;
        Ok(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
    }
    fn u64(&mut self) -> Result<u64, String> {
        let s = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(s);
        Ok(u64::from_le_bytes(a))
    }
}
