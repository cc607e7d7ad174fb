//! The instances of a monolithic run (Model Exchange or sampled co-simulation), typed get and
//! set on either, and the failures of a right-hand side.

use super::super::fmu::{VarInfo, VarType};
use super::super::slave::{FmiError, Slave};
use anyhow::anyhow;
use fmi::fmi2::instance::{Common, InstanceME};
use fmi::fmi2::Fmi2Error;

/// One instance of a run.
pub(super) enum Inst {
    /// Boxed: an FMI 2.0 ME instance is about ten times the size of a co-simulation one.
    Me(Box<InstanceME>),
    Cs(Slave),
}

/// Why a right-hand side failed: an FMU discarded the state (the step is retried smaller), or
/// an error.
pub(super) enum Fail {
    Discard,
    Error(anyhow::Error),
}

impl From<anyhow::Error> for Fail {
    fn from(e: anyhow::Error) -> Self {
        Fail::Error(e)
    }
}

pub(super) fn me_err(name: &str, call: &str, t: f64, e: Fmi2Error) -> anyhow::Error {
    anyhow!("{name}: {call} at t = {t} returned {}", FmiError::V2(e))
}

pub(super) fn discard_or(e: Fmi2Error, name: &str, call: &str, t: f64) -> Fail {
    match e {
        Fmi2Error::Discard => Fail::Discard,
        e => Fail::Error(me_err(name, call, t, e)),
    }
}

pub(super) fn fail_to_anyhow(f: Fail) -> anyhow::Error {
    match f {
        Fail::Discard => anyhow!("an FMU discarded the state at an output point or event"),
        Fail::Error(e) => e,
    }
}

/// A value of either kind of instance, as f64 (Booleans 0 / 1).
pub(super) fn get_var(inst: &mut Inst, v: &VarInfo) -> std::result::Result<f64, FmiError> {
    match inst {
        Inst::Me(i) => {
            let vr = [v.vr];
            match v.ty {
                VarType::Real => {
                    let mut x = [0.0];
                    i.get_real(&vr, &mut x).map_err(FmiError::V2)?;
                    Ok(x[0])
                }
                VarType::Integer => {
                    let mut x = [0];
                    i.get_integer(&vr, &mut x).map_err(FmiError::V2)?;
                    Ok(f64::from(x[0]))
                }
                _ => {
                    let mut x = [0];
                    i.get_boolean(&vr, &mut x).map_err(FmiError::V2)?;
                    Ok(f64::from(x[0]))
                }
            }
        }
        Inst::Cs(s) => {
            let vr = [v.vr];
            match v.ty {
                VarType::Real => {
                    let mut x = [0.0];
                    s.get_real(&vr, &mut x)?;
                    Ok(x[0])
                }
                VarType::Integer => {
                    let mut x = [0];
                    s.get_integer(&vr, &mut x)?;
                    Ok(f64::from(x[0]))
                }
                _ => {
                    let mut x = [0];
                    s.get_boolean(&vr, &mut x)?;
                    Ok(f64::from(x[0]))
                }
            }
        }
    }
}

/// Set a value of either kind of instance from f64 (Integers truncated, Booleans non-zero).
pub(super) fn set_var(inst: &mut Inst, v: &VarInfo, x: f64) -> std::result::Result<(), FmiError> {
    let vr = [v.vr];
    match (inst, v.ty) {
        (Inst::Me(i), VarType::Real) => i.set_real(&vr, &[x]).map(|_| ()).map_err(FmiError::V2),
        (Inst::Me(i), VarType::Integer) => i
            .set_integer(&vr, &[x as i32])
            .map(|_| ())
            .map_err(FmiError::V2),
        (Inst::Me(i), _) => i
            .set_boolean(&vr, &[i32::from(x != 0.0)])
            .map(|_| ())
            .map_err(FmiError::V2),
        (Inst::Cs(s), VarType::Real) => s.set_real(&vr, &[x]),
        (Inst::Cs(s), VarType::Integer) => s.set_integer(&vr, &[x as i32]),
        (Inst::Cs(s), _) => s.set_boolean(&vr, &[i32::from(x != 0.0)]),
    }
}
