//! The muscle's analytic Jacobians for the FMI derivative functions: [`Muscle::jacobian`] (the
//! state derivatives and outputs by the states, the inputs and F_max, l_CE,opt, l_SEE,0 at fixed
//! states: Event, Continuous-Time and Step Mode) and [`Muscle::initial_jacobian`] (the
//! InitialUnknowns by the inputs and those parameters in Initialization Mode, total through the
//! initial state: gamma_0 = u or gamma_start, l_CE,0 the static equilibrium or l_CE_start).

use super::{Muscle, GAMMA_START_IS_U, INIT_EQUILIBRIUM, L_MTC, U, V_MTC};
use fmi_export::Values;
use hill_physics::jacobian::Jacobian;
use hill_physics::muscle::{self as phys, MuscleInputs};

/// The knowns of [`Muscle::jacobian`]: the continuous states, the Real inputs (a_MTC, the
/// acceleration of the co-simulation's input hold, moves nothing at the instant it is set, so its
/// column is 0) and the main parameters F_max, l_CE,opt and l_SEE,0 (at fixed states and inputs;
/// FMI 3.0 only, [`fmi_export::Partials`]).
pub const JACOBIAN_KNOWNS: [&str; 9] = [
    "l_CE", "gamma", "u", "l_MTC", "v_MTC", "a_MTC", "F_max", "l_CE_opt", "l_SEE0",
];
/// The unknowns of [`Muscle::jacobian`]: the state derivatives (v_CE, an output too, and
/// der(gamma)) and the other Real outputs.
pub const JACOBIAN_UNKNOWNS: [&str; 12] = [
    "v_CE",
    "der(gamma)",
    "F_MTC",
    "l_CE",
    "q",
    "gamma",
    "F_SEE",
    "F_PEE",
    "F_CE",
    "F_SDE",
    "F_isom",
    "l_SEE",
];

/// The four kinematic knowns of [`phys::partials`] (l_CE, gamma, l_MTC, v_MTC) and its three
/// parameters (F_max, l_CE,opt, l_SEE,0): the row of an unknown that depends on all of them.
pub(super) const LGLV_P: &[&str] = &["l_CE", "gamma", "l_MTC", "v_MTC", "F_max", "l_CE_opt", "l_SEE0"];

impl Muscle {
    /// The Jacobian of the state derivatives and the Real outputs by the states and the Real
    /// inputs at the current state for `inputs`, from the analytic partials of the laws
    /// ([`phys::partials::jacobian`]: the force balance (M8)-(M10) by the implicit function
    /// theorem, Hatze's (M11), (M12), the element forces (M1)-(M7)) on the branch of the
    /// force-velocity relation that the evaluation takes there ([`phys::solve_v_ce`]: at the
    /// kink v_CE = 0, the concentric one). `None` before initialization.
    pub fn jacobian(&self, inputs: &MuscleInputs) -> Option<Jacobian<12, 9>> {
        let m = self.m.as_ref()?;
        let p = &m.p;
        let (l_ce, gamma) = (m.s.l_ce, m.s.gamma);
        let q = phys::q_hatze(p, gamma, l_ce);
        let lf = phys::LengthForces::new(p, l_ce, inputs.l_mtc);
        let branch = phys::solve_v_ce(p, l_ce, q, &lf, inputs.v_mtc).branch;
        let pt = phys::partials::MusclePoint {
            l_ce,
            gamma,
            l_mtc: inputs.l_mtc,
            v_mtc: inputs.v_mtc,
        };
        let jm = phys::partials::jacobian(p, &pt, branch);
        // (l_CE, gamma, l_MTC, v_MTC) and (F_max, l_CE_opt, l_SEE0) -> the knowns' order.
        let cols = |z: [f64; 4], q: [f64; 3]| [z[0], z[1], 0.0, z[2], z[3], 0.0, q[0], q[1], q[2]];
        let (dg_du, dg_dgamma) = phys::gamma_dot_partials(p);
        let (o, po) = (&jm.outputs, &jm.by_params.outputs);
        let none = [0.0; 3];
        let mut j = Jacobian::zeros(JACOBIAN_UNKNOWNS, JACOBIAN_KNOWNS);
        j.d = [
            cols(jm.dv, jm.by_params.dv),
            [0.0, dg_dgamma, dg_du, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            cols(jm.df, jm.by_params.df),
            cols([1.0, 0.0, 0.0, 0.0], none),
            cols(o.q, po.q),
            cols([0.0, 1.0, 0.0, 0.0], none),
            cols(o.f_see, po.f_see),
            cols(o.f_pee, po.f_pee),
            cols(o.f_ce, po.f_ce),
            cols(o.f_sde, po.f_sde),
            cols(o.f_isom, po.f_isom),
            cols(o.l_see, po.l_see),
        ];
        Some(j)
    }
}


/// The knowns of [`Muscle::initial_jacobian`] (Initialization Mode): the Real inputs and the
/// parameters F_max, l_CE,opt and l_SEE,0 (`initial="exact"`; the others are not provided).
pub const INITIAL_KNOWNS: [&str; 7] = ["u", "l_MTC", "v_MTC", "a_MTC", "F_max", "l_CE_opt", "l_SEE0"];
/// The unknowns of [`Muscle::initial_jacobian`]: the Real InitialUnknowns (the outputs and
/// der(gamma)), in the order of [`JACOBIAN_UNKNOWNS`].
pub const INITIAL_UNKNOWNS: [&str; 12] = JACOBIAN_UNKNOWNS;
/// The initial knowns of the velocity-dependent InitialUnknowns (v_CE, F_MTC, F_CE, F_SDE).
pub(super) const INITIAL_KIN: &[&str] = &["u", "l_MTC", "v_MTC", "F_max", "l_CE_opt", "l_SEE0"];
/// The initial knowns of the lengths and the length-dependent forces.
pub(super) const INITIAL_LEN: &[&str] = &["u", "l_MTC", "F_max", "l_CE_opt", "l_SEE0"];
/// The columns of [`JACOBIAN_KNOWNS`] that [`INITIAL_KNOWNS`] are.
const INITIAL_COLUMNS: [usize; 7] = [2, 3, 4, 5, 6, 7, 8];

impl Muscle {
    /// The Jacobian of the Real InitialUnknowns by [`INITIAL_KNOWNS`] in Initialization Mode,
    /// after the initialization for the values `v`: total derivatives through the initial state,
    /// d y / d k = dy/dk + dy/dl_CE dl_CE,0/dk + dy/dgamma dgamma_0/dk with the partials of
    /// [`Muscle::jacobian`]. gamma_0 is u (`gamma_start_is_u`, slope 1) or gamma_start (slope 0);
    /// l_CE,0 is the static equilibrium S(l_CE,0) = 0 at gamma_0 (`init_equilibrium`, slopes
    /// -(dS/dk + dS/dgamma dgamma_0/dk) / (dS/dl_CE) from
    /// [`phys::partials::equilibrium_partials`]) or l_CE_start (slope 0). `None` before the
    /// initialization.
    pub fn initial_jacobian(&self, v: &Values) -> Option<Jacobian<12, 7>> {
        let m = self.m.as_ref()?;
        let inputs = MuscleInputs {
            u: v.real[U],
            l_mtc: v.real[L_MTC],
            v_mtc: v.real[V_MTC],
        };
        let j = self.jacobian(&inputs)?;
        let mut dg = [0.0; 7];
        if v.boolean[GAMMA_START_IS_U] {
            dg[0] = 1.0;
        }
        let mut dl = [0.0; 7];
        if v.boolean[INIT_EQUILIBRIUM] {
            let e = phys::partials::equilibrium_partials(&m.p, m.s.gamma, inputs.l_mtc, m.s.l_ce);
            let [s_l, s_g, s_lmtc] = e.by_state;
            let [s_f, s_o, s_s] = e.by_params;
            let direct = [0.0, s_lmtc, 0.0, 0.0, s_f, s_o, s_s];
            for k in 0..7 {
                dl[k] = -(direct[k] + s_g * dg[k]) / s_l;
            }
        }
        let mut t = Jacobian::zeros(INITIAL_UNKNOWNS, INITIAL_KNOWNS);
        for (row, jr) in t.d.iter_mut().zip(&j.d) {
            for (k, x) in row.iter_mut().enumerate() {
                *x = jr[INITIAL_COLUMNS[k]] + jr[0] * dl[k] + jr[1] * dg[k];
            }
        }
        Some(t)
    }
}
