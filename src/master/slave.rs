//! One interface over both FMI versions for the stepping: [`Import`] (an FMU loaded once) and
//! [`Slave`] (one co-simulation instance), FMI 2.0 through [`super::fmi2`], FMI 3.0 through
//! [`super::fmi3`]. The master calls the same functions in the same order for both; only the
//! names of the calls in messages and the way a step ends the simulation differ
//! (fmi2Discard + fmi2Terminated, fmi3OK + terminateSimulation).

use super::fmi2::{Import2, Instance2, State2};
use super::fmi3::{Import3, Instance3, Status3, DISCARD};
use super::fmu::{FmiVersion, FmuInfo};
use anyhow::{anyhow, Result};
use fmi::fmi2::Fmi2Error;

/// A status an FMU returned that is not OK / Warning.
#[derive(Debug)]
pub enum FmiError {
    V2(Fmi2Error),
    V3(Status3),
}

impl FmiError {
    /// The C function `name` (without prefix, FMI 2.0 spelling) of this error's version.
    pub fn call(&self, name: &str) -> String {
        match self {
            Self::V2(_) => format!("fmi2{name}"),
            Self::V3(_) => format!("fmi3{}", name.replace("FMUstate", "FMUState")),
        }
    }
}

/// The FMI name of the status (`fmi2Discard`, `fmi3Error`, ...).
impl std::fmt::Display for FmiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::V2(Fmi2Error::Discard) => f.write_str("fmi2Discard"),
            Self::V2(Fmi2Error::Error) => f.write_str("fmi2Error"),
            Self::V2(Fmi2Error::Fatal) => f.write_str("fmi2Fatal"),
            Self::V2(other) => write!(f, "{other}"),
            Self::V3(s) => write!(f, "{s}"),
        }
    }
}

/// How a completed call of doStep left the simulation.
pub enum StepEnd {
    /// The step is done; the simulation goes on.
    Done,
    /// The step is done and the FMU ended the simulation.
    Terminated,
    /// The FMU could not complete the step.
    Discarded,
}

/// An FMU imported once, its binary loaded. (One per FMU of a file: the size of the FMI 2.0
/// variant does not matter, and unboxed it costs the FMI 2.0 path nothing.)
#[allow(clippy::large_enum_variant)]
pub enum Import {
    V2(Import2),
    V3(Import3),
}

impl Import {
    /// Import the FMU of `info` with its version, checking that its binary loads and
    /// instantiates (so that a missing or broken binary or a refused GUID / instantiationToken
    /// is reported before anything runs).
    pub fn open(info: &FmuInfo) -> Result<Self> {
        let import = match info.version {
            FmiVersion::V2 => Self::V2(Import2::open(info)?),
            FmiVersion::V3 => Self::V3(Import3::open(info)?),
        };
        import.instantiate("probe").map_err(|e| {
            anyhow!(
                "FMU {} cannot be instantiated (binary missing or broken, or {} {} not \
                 accepted): {e}",
                info.path.display(),
                match info.version {
                    FmiVersion::V2 => "GUID",
                    FmiVersion::V3 => "instantiationToken",
                },
                info.guid
            )
        })?;
        Ok(import)
    }

    /// A new co-simulation instance (not visible, logging off).
    pub fn instantiate(&self, name: &str) -> Result<Slave> {
        Ok(match self {
            Self::V2(i) => Slave::V2(i.instantiate_cs(name)?),
            Self::V3(i) => Slave::V3(i.instantiate_cs(name)?),
        })
    }
}

/// An FMU state saved by [`Slave::get_state`].
pub enum State {
    V2(State2),
    V3(usize),
}

/// A state of the other version: never made by the master.
fn wrong_state() -> FmiError {
    FmiError::V3(Status3(3))
}

/// One co-simulation instance of either version. (A few per run, in one Vec: the FMI 2.0
/// variant stays unboxed so that its calls take no extra indirection.)
#[allow(clippy::large_enum_variant)]
pub enum Slave {
    V2(Instance2),
    V3(Instance3),
}

impl Slave {
    pub fn version(&self) -> FmiVersion {
        match self {
            Self::V2(_) => FmiVersion::V2,
            Self::V3(_) => FmiVersion::V3,
        }
    }

    /// FMI 2.0: fmi2SetupExperiment (no tolerance, the stop time) and
    /// fmi2EnterInitializationMode; FMI 3.0: fmi3EnterInitializationMode with the same times.
    /// The error names the call that failed.
    pub fn enter_initialization(
        &mut self,
        start: f64,
        stop: f64,
    ) -> std::result::Result<(), (String, FmiError)> {
        match self {
            Self::V2(i) => {
                i.setup_experiment(start, stop)
                    .map_err(|e| ("fmi2SetupExperiment".into(), FmiError::V2(e)))?;
                i.enter_initialization_mode()
                    .map_err(|e| ("fmi2EnterInitializationMode".into(), FmiError::V2(e)))?;
            }
            Self::V3(i) => i
                .enter_initialization_mode(start, stop)
                .map_err(|e| ("fmi3EnterInitializationMode".into(), FmiError::V3(e)))?,
        }
        Ok(())
    }

    pub fn exit_initialization(&mut self) -> std::result::Result<(), FmiError> {
        match self {
            Self::V2(i) => i.exit_initialization_mode().map_err(FmiError::V2),
            Self::V3(i) => i.exit_initialization_mode().map_err(FmiError::V3),
        }
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> std::result::Result<(), FmiError> {
        match self {
            Self::V2(i) => i.get_real(vrs, out).map_err(FmiError::V2),
            Self::V3(i) => i.get_float64(vrs, out).map_err(FmiError::V3),
        }
    }

    pub fn set_real(&mut self, vrs: &[u32], v: &[f64]) -> std::result::Result<(), FmiError> {
        match self {
            Self::V2(i) => i.set_real(vrs, v).map_err(FmiError::V2),
            Self::V3(i) => i.set_float64(vrs, v).map_err(FmiError::V3),
        }
    }

    pub fn get_integer(
        &mut self,
        vrs: &[u32],
        out: &mut [i32],
    ) -> std::result::Result<(), FmiError> {
        match self {
            Self::V2(i) => i.get_integer(vrs, out).map_err(FmiError::V2),
            Self::V3(i) => i.get_int32(vrs, out).map_err(FmiError::V3),
        }
    }

    pub fn set_integer(&mut self, vrs: &[u32], v: &[i32]) -> std::result::Result<(), FmiError> {
        match self {
            Self::V2(i) => i.set_integer(vrs, v).map_err(FmiError::V2),
            Self::V3(i) => i.set_int32(vrs, v).map_err(FmiError::V3),
        }
    }

    /// Booleans as 0 / 1.
    pub fn get_boolean(
        &mut self,
        vrs: &[u32],
        out: &mut [i32],
    ) -> std::result::Result<(), FmiError> {
        match self {
            Self::V2(i) => i.get_boolean(vrs, out).map_err(FmiError::V2),
            Self::V3(i) => i.get_boolean(vrs, out).map_err(FmiError::V3),
        }
    }

    /// Booleans from 0 / non-zero.
    pub fn set_boolean(&mut self, vrs: &[u32], v: &[i32]) -> std::result::Result<(), FmiError> {
        match self {
            Self::V2(i) => i.set_boolean(vrs, v).map_err(FmiError::V2),
            Self::V3(i) => i.set_boolean(vrs, v).map_err(FmiError::V3),
        }
    }

    /// One doStep from `t` to `t + h`. FMI 2.0: fmi2Discard with fmi2Terminated is
    /// [`StepEnd::Terminated`], without it [`StepEnd::Discarded`]; FMI 3.0: fmi3OK / fmi3Warning
    /// with terminateSimulation is [`StepEnd::Terminated`], fmi3Discard [`StepEnd::Discarded`]
    /// (the step was not taken, as with FMI 2.0).
    pub fn do_step(
        &mut self,
        t: f64,
        h: f64,
        no_prior: bool,
    ) -> std::result::Result<StepEnd, FmiError> {
        match self {
            Self::V2(i) => match i.do_step(t, h, no_prior) {
                Ok(_) => Ok(StepEnd::Done),
                Err(Fmi2Error::Discard) => Ok(if i.terminated().unwrap_or(false) {
                    StepEnd::Terminated
                } else {
                    StepEnd::Discarded
                }),
                Err(e) => Err(FmiError::V2(e)),
            },
            Self::V3(i) => match i.do_step(t, h, no_prior) {
                Ok(s) if s.terminate_simulation => Ok(StepEnd::Terminated),
                Ok(_) => Ok(StepEnd::Done),
                Err(DISCARD) => Ok(StepEnd::Discarded),
                Err(e) => Err(FmiError::V3(e)),
            },
        }
    }

    /// Save the FMU state into a new state.
    pub fn get_state(&mut self) -> std::result::Result<State, FmiError> {
        match self {
            Self::V2(i) => i.get_fmu_state().map(State::V2).map_err(FmiError::V2),
            Self::V3(i) => i.get_fmu_state().map(State::V3).map_err(FmiError::V3),
        }
    }

    /// Save the FMU state into `s` (overwritten).
    pub fn update_state(&mut self, s: &State) -> std::result::Result<(), FmiError> {
        match (self, s) {
            (Self::V2(i), State::V2(s)) => i.update_fmu_state(*s).map_err(FmiError::V2),
            (Self::V3(i), State::V3(k)) => i.update_fmu_state(*k).map_err(FmiError::V3),
            _ => Err(wrong_state()),
        }
    }

    /// Restore the FMU state `s`.
    pub fn set_state(&mut self, s: &State) -> std::result::Result<(), FmiError> {
        match (self, s) {
            (Self::V2(i), State::V2(s)) => i.set_fmu_state(*s).map_err(FmiError::V2),
            (Self::V3(i), State::V3(k)) => i.set_fmu_state(*k).map_err(FmiError::V3),
            _ => Err(wrong_state()),
        }
    }

    pub fn terminate(&mut self) -> std::result::Result<(), FmiError> {
        match self {
            Self::V2(i) => i.terminate().map_err(FmiError::V2),
            Self::V3(i) => i.terminate().map_err(FmiError::V3),
        }
    }
}
