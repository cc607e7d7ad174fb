//! The batches of coupled and recorded values: per instance and type the value references to get
//! or set in one FMI call, and the slots of the master's flat buffers they move from or to.
//! The connection buffer is numbered so that each instance's coupled outputs of one type are
//! consecutive slots ([`renumber`]): their get writes straight into the buffer.

use super::super::fmu::VarType;
use super::super::slave::{FmiError, Slave};

/// Values of one type to move between an instance and the master's buffer.
#[derive(Default, Debug, Clone)]
struct TypedBatch {
    vrs: Vec<u32>,
    slots: Vec<usize>,
    /// The first slot when `slots` are consecutive (`s0, s0 + 1, ...`): the values are got
    /// straight into the buffer, without the conversion buffer.
    run: Option<usize>,
}

impl TypedBatch {
    fn push(&mut self, vr: u32, slot: usize) {
        self.vrs.push(vr);
        self.slots.push(slot);
        self.update_run();
    }

    fn update_run(&mut self) {
        self.run = self
            .slots
            .first()
            .copied()
            .filter(|&s0| self.slots.iter().enumerate().all(|(k, &s)| s == s0 + k));
    }
}

#[derive(Default, Debug, Clone)]
pub(super) struct Batch {
    real: TypedBatch,
    int: TypedBatch,
    bool: TypedBatch,
}

/// The conversion buffers of one run (as long as the longest batch).
pub(super) struct Scratch {
    real: Vec<f64>,
    int: Vec<i32>,
}

impl Scratch {
    pub(super) fn new(n: usize) -> Self {
        Self {
            real: vec![0.0; n],
            int: vec![0; n],
        }
    }
}

impl Batch {
    pub(super) fn push(&mut self, ty: VarType, vr: u32, slot: usize) {
        let b = match ty {
            VarType::Real => &mut self.real,
            VarType::Integer => &mut self.int,
            _ => &mut self.bool,
        };
        b.push(vr, slot);
    }

    /// The slots of this batch, real then integer then boolean.
    pub(super) fn slots(&self) -> impl Iterator<Item = usize> + '_ {
        self.real
            .slots
            .iter()
            .chain(&self.int.slots)
            .chain(&self.bool.slots)
            .copied()
    }

    /// Renumber the slots (`new[old]`).
    pub(super) fn map_slots(&mut self, new: &[usize]) {
        for b in [&mut self.real, &mut self.int, &mut self.bool] {
            for s in &mut b.slots {
                *s = new[*s];
            }
            b.update_run();
        }
    }

    /// The longest of the three typed batches.
    pub(super) fn len(&self) -> usize {
        self.real
            .vrs
            .len()
            .max(self.int.vrs.len())
            .max(self.bool.vrs.len())
    }

    pub(super) fn get(
        &self,
        inst: &mut Slave,
        buf: &mut [f64],
        tmp: &mut Scratch,
    ) -> std::result::Result<(), FmiError> {
        if !self.real.vrs.is_empty() {
            let n = self.real.vrs.len();
            if let Some(s0) = self.real.run {
                inst.get_real(&self.real.vrs, &mut buf[s0..s0 + n])?;
            } else {
                inst.get_real(&self.real.vrs, &mut tmp.real[..n])?;
                for (k, &s) in self.real.slots.iter().enumerate() {
                    buf[s] = tmp.real[k];
                }
            }
        }
        if !self.int.vrs.is_empty() {
            let n = self.int.vrs.len();
            inst.get_integer(&self.int.vrs, &mut tmp.int[..n])?;
            for (k, &s) in self.int.slots.iter().enumerate() {
                buf[s] = f64::from(tmp.int[k]);
            }
        }
        if !self.bool.vrs.is_empty() {
            let n = self.bool.vrs.len();
            inst.get_boolean(&self.bool.vrs, &mut tmp.int[..n])?;
            for (k, &s) in self.bool.slots.iter().enumerate() {
                buf[s] = f64::from(tmp.int[k]);
            }
        }
        Ok(())
    }

    pub(super) fn set(
        &self,
        inst: &mut Slave,
        buf: &[f64],
        tmp: &mut Scratch,
    ) -> std::result::Result<(), FmiError> {
        if !self.real.vrs.is_empty() {
            let n = self.real.vrs.len();
            for (k, &s) in self.real.slots.iter().enumerate() {
                tmp.real[k] = buf[s];
            }
            inst.set_real(&self.real.vrs, &tmp.real[..n])?;
        }
        if !self.int.vrs.is_empty() {
            let n = self.int.vrs.len();
            for (k, &s) in self.int.slots.iter().enumerate() {
                tmp.int[k] = buf[s] as i32;
            }
            inst.set_integer(&self.int.vrs, &tmp.int[..n])?;
        }
        if !self.bool.vrs.is_empty() {
            let n = self.bool.vrs.len();
            for (k, &s) in self.bool.slots.iter().enumerate() {
                tmp.int[k] = i32::from(buf[s] != 0.0);
            }
            inst.set_boolean(&self.bool.vrs, &tmp.int[..n])?;
        }
        Ok(())
    }
}

/// The numbering of the connection buffer in which each of `outs` (one batch per instance, in
/// stepping order) covers consecutive slots per type: `new[old]` for the slots `0..n` the
/// batches were built with (each slot is the source of exactly one batch entry).
pub(super) fn renumber(outs: &[Batch], n: usize) -> Vec<usize> {
    let mut new: Vec<usize> = (0..n).collect();
    for (k, old) in outs.iter().flat_map(Batch::slots).enumerate() {
        new[old] = k;
    }
    new
}
