//! hill_cosim: the co-simulation master and the paper's experiments.
//!
//! The experiments call the physics of [`hill_physics`] directly where no coupling is involved
//! (E1), and drive the packaged FMUs where the paper's result is a co-simulation.

pub mod bench;
pub mod experiments;
pub mod master;
pub mod outcome;
pub mod output;
pub mod par;
pub mod plot;
pub mod ssp;
pub mod stability;
pub mod stance;
pub mod sweep;
