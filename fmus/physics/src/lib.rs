//! Physics of the models of Schmitt et al. (2013), "Theoretical Hill-type muscle and stability:
//! numerical model and application", as plain Rust: no FFI, no `unsafe`. The FMUs, the
//! co-simulation master, the tests and the benchmarks all call these functions directly.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod ce;
pub mod delay_pid;
pub mod jacobian;
pub mod muscle;
pub mod ode;
pub mod pendulum;
pub mod rig;
