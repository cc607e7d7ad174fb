//! The macroscopic muscle-tendon unit (MTC) of Haeufle, Günther, Bayer, Schmitt (2014),
//! "Hill-type muscle model with serial damping and eccentric force-velocity relation",
//! J Biomech 47:1531 (ref. \[11\]/\[17\] of the paper), with Hatze's activation dynamics; the
//! parameters of the paper's Table 2 (human tibialis anterior).
//!
//! Elements: the contractile element CE with force-length relation F_isom and a
//! concentric/eccentric Hill force-velocity relation, the parallel elastic element PEE, the serial
//! elastic element SEE (tendon) and the serial damping element SDE. The CE velocity follows from
//! the force balance F_SEE + F_SDE = F_CE + F_PEE, a quadratic in v_CE.
//!
//! States: l_CE and the Hatze activation state gamma. Inputs: the neural stimulation u in [0, 1],
//! the MTC length l_MTC and its velocity v_MTC. Velocities are negative for shortening.
//!
//! One module per job, everything re-exported here:
//! - [`params`]: [`MuscleParams`] and the validated [`ValidParams`] with the derived constants;
//! - [`forces`]: the element forces F_isom, F_PEE, F_SEE, F_CE (Hill relation), F_SDE;
//! - [`v_ce`]: v_CE from the quadratic of the force balance;
//! - [`activation`]: Hatze's activation dynamics;
//! - [`equilibrium`]: the static equilibrium that gives the initial l_CE;
//! - [`statics`]: static force, joint stiffness and torque gain of the antagonistic pair;
//! - [`stepper`]: the muscle with its state, the ODE step and the outputs;
//! - [`trial`]: the trial-state neighbourhood of the state range (Model Exchange);
//! - [`partials`]: the analytic partial derivatives of v_CE and the outputs on a branch of the
//!   force-velocity relation (the linearization, the FMUs' directional derivatives).
//!
//! Everything is `f64` on fixed-size arrays; a step does not allocate (only an error message of
//! [`MuscleError::NoEquilibrium`] owns a `String`).

pub mod activation;
pub mod equilibrium;
mod error;
pub mod forces;
pub mod params;
pub mod partials;
pub mod statics;
pub mod stepper;
pub mod trial;
pub mod v_ce;

pub use activation::{gamma_dot, gamma_dot_partials, q_hatze, rho};
pub use equilibrium::{equilibrium_l_ce, equilibrium_residual, EQUILIBRIUM_TOL, L_CE_MIN_REL};
pub use error::MuscleError;
pub use forces::{
    f_ce, f_ce_hill, f_isom, f_pee, f_sde, f_see, hill_concentric, hill_eccentric, l_see, pow_nu,
    HillParams, LengthForces,
};
pub use params::{MuscleParams, ValidParams};
pub use statics::{joint_stiffness, l_mtc_for, static_force, stimulation_torque_gain};
pub use stepper::{
    evaluate, Muscle, MuscleEvents, MuscleInputs, MuscleOutputs, MuscleState, StepMark,
};
pub use trial::{StateRange, GAMMA_TRIAL_MARGIN, L_CE_TRIAL_MARGIN_REL};
pub use v_ce::{
    quadratic, quadratic_root, solve_v_ce, Branch, Quadratic, RootSign, VceFlag, VceSolution,
};

#[cfg(test)]
mod tests;
