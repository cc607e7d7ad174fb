//! `muscle`: the macroscopic muscle-tendon unit of Haeufle et al. (2014) with Hatze's activation
//! dynamics (docs/models/muscle.md; Table 2 of the paper), physics in [`hill_physics::muscle`].
//!
//! Inputs: the neural stimulation `u`, the MTC length `l_MTC` and velocity `v_MTC`. States: l_CE
//! and the activation state gamma, integrated inside fmi2DoStep with error-controlled
//! Dormand-Prince 5(4) substeps (`rtol`, `atol`).
//!
//! Input model (polynomial hold of the kinematics): l_MTC moves with the last set v_MTC and a_MTC
//! from the value and time at which it was last set,
//! l_MTC(t) = l_MTC,set + v_MTC,set (t - t_set) + a_MTC (t - t_set)^2 / 2 and
//! v_MTC(t) = v_MTC,set + a_MTC (t - t_set); u is held. With the default a_MTC = 0 this is a
//! first-order hold of l_MTC with v_MTC held. If only v_MTC (or only a_MTC) is set, l_MTC (and
//! v_MTC) continue from their current extrapolated values. Connecting
//! the pendulum's `a_MTC_*` removes the O(h) lag of the serial damper force behind a held v_MTC
//! (docs/models/muscle.md (M14); BENCHMARKS.md: about 35x less coupling error at 1 ms in E5). The outputs at the
//! end of a step are those at t + h for the inputs as last set, i.e. with l_MTC(t + h); a set of
//! l_MTC or v_MTC at t + h recomputes them (`calculate`) for the new values, so a Gauss-Seidel
//! master gets F_MTC consistent with the kinematics it passes.
//!
//! Initialization: gamma starts at `gamma_start` (default 0.01, at rest), or with `gamma_start_is_u`
//! at the u given at fmi2ExitInitializationMode. With `init_equilibrium` (default true) the initial
//! l_CE solves the static equilibrium F_SEE(l_MTC - l_CE) = q F_max F_isom(l_CE) + F_PEE(l_CE) at
//! that gamma for the l_MTC given; otherwise l_CE = `l_CE_start`. A missing equilibrium is an
//! fmi2Error with the numbers in the message. The defaults (u = 1 against the resting gamma) make
//! the default experiment an isometric contraction.

use crate::finite;
use fmi_export::me::{MeIndicator, MeSpec, MeState};
use fmi_export::{Causality::*, FmuModel, Log, ModelError, StepOutcome, Values, VarDef};
use hill_physics::muscle::{
    self as phys, MuscleError, MuscleEvents, MuscleInputs, MuscleOutputs, MuscleParams,
};
use hill_physics::ode::Tolerance;
use hold::Hold;
use jacobian::{INITIAL_KIN, INITIAL_LEN, LGLV_P};
pub use jacobian::{INITIAL_KNOWNS, INITIAL_UNKNOWNS, JACOBIAN_KNOWNS, JACOBIAN_UNKNOWNS};
use serde::{Deserialize, Serialize};

mod hold;
mod jacobian;

const INF: f64 = f64::INFINITY;

/// Start of `l_MTC` (m): l_SEE0 + l_CE,opt + 1 cm of tendon stretch; with u = 0.01 the static
/// equilibrium puts l_CE close to l_CE,opt (the tendon then carries about 200 N).
const L_MTC_START: f64 = 0.34;
/// Start of `gamma_start`: the activation state of a low resting stimulation, 0.01.
const GAMMA_REST: f64 = 0.01;
/// Start of `u`: full stimulation. With the resting `gamma_start` the default experiment shows an
/// isometric contraction: gamma rises along Hatze's dgamma/dt = m (u - gamma), and F_MTC with it.
const U_START: f64 = 1.0;

fmi_export::variables! {
    U = real("u", Input, "1", U_START, "Neural stimulation u in [0, 1] (input of Hatze's activation dynamics dgamma/dt = m (u - gamma)); default 1 against the resting gamma_start: an isometric contraction").range(0.0, 1.0);
    L_MTC = real("l_MTC", Input, "m", L_MTC_START, "Muscle-tendon unit length; between communication points it moves with v_MTC (first-order hold)").range(0.0, INF).display("mm");
    V_MTC = real("v_MTC", Input, "m/s", 0.0, "Muscle-tendon unit velocity dl_MTC/dt (negative = shortening)");
    F_MTC = real("F_MTC", Output, "N", 0.0, "MTC force F_MTC = F_SEE + F_SDE").depends(&["l_MTC", "v_MTC"]);
    L_CE = real("l_CE", Output, "m", 0.0, "Contractile element length (state)").display("mm").depends(&[]);
    V_CE = real("v_CE", Output, "m/s", 0.0, "CE velocity from the force balance F_SEE + F_SDE = F_CE + F_PEE (negative = shortening)").depends(&["l_MTC", "v_MTC"]);
    Q = real("q", Output, "1", 0.0, "Activation q = (q0 + (rho gamma)^nu) / (1 + (rho gamma)^nu) (Hatze)").depends(&[]);
    GAMMA = real("gamma", Output, "1", 0.0, "Hatze activation state (normalised Ca2+ concentration, state)").depends(&[]);
    F_SEE = real("F_SEE", Output, "N", 0.0, "Serial elastic element (tendon) force").depends(&["l_MTC"]);
    F_PEE = real("F_PEE", Output, "N", 0.0, "Parallel elastic element force").depends(&[]);
    F_CE = real("F_CE", Output, "N", 0.0, "Contractile element force (concentric or eccentric Hill relation)").depends(&["l_MTC", "v_MTC"]);
    F_SDE = real("F_SDE", Output, "N", 0.0, "Serial damping element force").depends(&["l_MTC", "v_MTC"]);
    F_ISOM = real("F_isom", Output, "1", 0.0, "Force-length relation F_isom(l_CE)").depends(&[]);
    L_SEE = real("l_SEE", Output, "m", 0.0, "SEE length |l_MTC - l_CE|").display("mm").depends(&["l_MTC"]);
    L_CE_OPT = real("l_CE_opt", Parameter, "m", 0.1, "Optimal CE length l_CE,opt (Table 2)").range(0.0, INF);
    F_MAX = real("F_max", Parameter, "N", 10000.0, "Maximum isometric CE force F_max (Table 2)").range(0.0, INF);
    DW_ASC = real("dW_asc", Parameter, "1", 0.57, "Width of the ascending limb of F_isom (Table 2: dW)").range(0.0, INF);
    DW_DES = real("dW_des", Parameter, "1", 0.57, "Width of the descending limb of F_isom (Table 2: dW)").range(0.0, INF);
    NU_ASC = real("nu_asc", Parameter, "1", 4.0, "Exponent of the ascending limb of F_isom (Table 2: nu_CE)").range(0.0, INF);
    NU_DES = real("nu_des", Parameter, "1", 4.0, "Exponent of the descending limb of F_isom (Table 2: nu_CE)").range(0.0, INF);
    A_REL0 = real("A_rel0", Parameter, "1", 0.25, "Hill parameter A_rel,0 relative to F_max (Table 2)").range(0.0, INF);
    B_REL0 = real("B_rel0", Parameter, "1/s", 2.25, "Hill parameter B_rel,0 relative to l_CE,opt (Table 2)").range(0.0, INF);
    L_SEE0 = real("l_SEE0", Parameter, "m", 0.23, "SEE slack length l_SEE,0 (Table 2)").range(0.0, INF);
    DU_SEE_NLL = real("dU_SEE_nll", Parameter, "1", 0.1825, "Relative SEE stretch at the end of its non-linear part (Table 2: dU_SEE,nll)").range(0.0, INF);
    DU_SEE_L = real("dU_SEE_l", Parameter, "1", 0.073, "Relative SEE stretch of the linear part per dF_SEE0 (Table 2: dU_SEE,l)").range(0.0, INF);
    DF_SEE0 = real("dF_SEE0", Parameter, "N", 10000.0, "SEE force at the end of its non-linear part (Table 2: dF_SEE,0)").range(0.0, INF);
    D_SE = real("D_SE", Parameter, "1", 0.3, "Dimensionless SDE damping D_SE (Table 2); d_SE,max = D_SE F_max A_rel0 / (l_CE_opt B_rel0)").range(0.0, INF);
    R_SE = real("R_SE", Parameter, "1", 0.01, "Force-independent fraction R_SE of the SDE damping (Table 2)").range(0.0, 1.0);
    F_ECC = real("F_ecc", Parameter, "1", 1.5, "Eccentric force limit relative to q F_isom F_max (Haeufle 2014); > 1").range(1.0, INF);
    S_ECC = real("S_ecc", Parameter, "1", 2.0, "Ratio of eccentric to concentric slope of F_CE(v_CE) at v_CE = 0 (Haeufle 2014)").range(0.0, INF);
    L_PEE0 = real("L_PEE0", Parameter, "1", 0.9, "PEE slack length relative to l_CE_opt (Haeufle 2014)").range(0.0, INF);
    NU_PEE = real("nu_PEE", Parameter, "1", 2.5, "Exponent of the PEE force-length relation (Haeufle 2014)").range(0.0, INF);
    F_PEE_REL = real("F_PEE_rel", Parameter, "1", 2.0, "F_PEE of Haeufle 2014: PEE force at l_CE = (1 + dW_des) l_CE_opt relative to F_max").range(0.0, INF);
    HATZE_M = real("hatze_m", Parameter, "1/s", 11.3, "Hatze activation rate constant m (Haeufle 2014)").range(0.0, INF);
    HATZE_C = real("hatze_c", Parameter, "mol/l", 1.37e-4, "Hatze constant c (Haeufle 2014)").range(0.0, INF);
    HATZE_ETA = real("hatze_eta", Parameter, "l/mol", 5.27e4, "Hatze constant eta (Haeufle 2014)").range(0.0, INF);
    HATZE_K = real("hatze_k", Parameter, "1", 2.9, "Hatze length constant k (Haeufle 2014); l_CE must stay below k l_CE_opt").range(1.0, INF);
    HATZE_Q0 = real("hatze_q0", Parameter, "1", 0.005, "Hatze minimum activation q0 (Haeufle 2014)").range(0.0, 1.0);
    HATZE_NU = real("hatze_nu", Parameter, "1", 3.0, "Hatze exponent nu (Haeufle 2014)").range(0.0, INF);
    L_CE_START = real("l_CE_start", Parameter, "m", 0.1, "Initial l_CE when init_equilibrium = false (ignored otherwise); must lie in (0, min(l_MTC, hatze_k l_CE_opt))").range(0.0, INF).display("mm");
    RTOL = real("rtol", Parameter, "1", 1e-10, "Relative tolerance of the internal Dormand-Prince 5(4) substeps").range(1e-14, 1e-3);
    ATOL = real("atol", Parameter, "1", 1e-12, "Absolute tolerance of the internal substeps (m for l_CE, 1 for gamma)").range(1e-16, 1e-3);
    A_MTC = real("a_MTC", Input, "m/s2", 0.0, "Muscle-tendon unit acceleration dv_MTC/dt at the communication point; over a step l_MTC and v_MTC then move with it (second-order hold of l_MTC, first-order of v_MTC; 0: v_MTC held, l_MTC linear)");
    GAMMA_START = real("gamma_start", Parameter, "1", GAMMA_REST, "Activation state gamma at the start time (with init_equilibrium the static equilibrium is solved at it), unless gamma_start_is_u; default 0.01, a resting muscle").range(0.0, 1.0);
    NUMERICAL_EVENTS = integer("numerical_events", Output, 0, 0, i32::MAX, "Numerical events so far (negative discriminant, degenerate or branch-mismatch v_CE solutions); each step that meets one returns a warning status").depends(&[]);
    INIT_EQUILIBRIUM = boolean("init_equilibrium", Parameter, true, "true: the initial l_CE is calculated from the static equilibrium F_SEE = q F_max F_isom + F_PEE at the initial l_MTC and gamma (gamma_start, or u with gamma_start_is_u); false: l_CE = l_CE_start");
    INTERPOLATE_U = boolean("interpolate_u", Parameter, false, "false: u held over each step; true: u set before a step is its value at the end of the step and moves linearly from the previous step's value (for a Gauss-Seidel master that steps the controller first)");
    GAMMA_START_IS_U = boolean("gamma_start_is_u", Parameter, false, "true: gamma starts at the input u at initialization instead of gamma_start (a muscle in equilibrium with its stimulation; the experiments use it)");
    DER_GAMMA = real("der(gamma)", Local, "1/s", 0.0, "Hatze dgamma/dt = m (u - gamma) for the stimulation as set (the derivative of the Model Exchange state gamma)");
}

/// The FMU's internal state: the physics (parameters, l_CE, gamma, integrator state, event
/// counts), the input hold and whether the tendon was slack at the last output.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Muscle {
    m: Option<phys::Muscle>,
    hold: Hold,
    slack: bool,
    /// u of the previous step (the start of the interpolation with `interpolate_u`).
    u_prev: f64,
    /// The FMU's time (the last communication point, as the layer computes it): a set of the
    /// inputs takes effect in the hold from it, whether the layer's `calculate` or `do_step`
    /// takes them.
    time: f64,
}

/// The parameters from the values, checked by [`MuscleParams::validate`] (whose messages use the
/// FMU's variable names).
fn params(v: &Values) -> Result<MuscleParams, ModelError> {
    let r = &v.real;
    let p = MuscleParams {
        l_ce_opt: r[L_CE_OPT],
        f_max: r[F_MAX],
        dw_asc: r[DW_ASC],
        dw_des: r[DW_DES],
        nu_asc: r[NU_ASC],
        nu_des: r[NU_DES],
        a_rel0: r[A_REL0],
        b_rel0: r[B_REL0],
        l_see0: r[L_SEE0],
        du_see_nll: r[DU_SEE_NLL],
        du_see_l: r[DU_SEE_L],
        df_see0: r[DF_SEE0],
        d_se: r[D_SE],
        r_se: r[R_SE],
        f_ecc: r[F_ECC],
        s_ecc: r[S_ECC],
        l_pee0_rel: r[L_PEE0],
        nu_pee: r[NU_PEE],
        f_pee: r[F_PEE_REL],
        hatze_m: r[HATZE_M],
        hatze_c: r[HATZE_C],
        hatze_eta: r[HATZE_ETA],
        hatze_k: r[HATZE_K],
        hatze_q0: r[HATZE_Q0],
        hatze_nu: r[HATZE_NU],
    };
    p.validate().map_err(|e| ModelError::Error(e.to_string()))?;
    Ok(p)
}

/// Errors of the physics as FMI statuses: bad inputs, parameters and a missing equilibrium are
/// fmi2Error; a state that left its range or a failed integration discards the step (the state is
/// unchanged, the importer may retry with other inputs or a smaller step).
fn model_error(context: &str, e: MuscleError) -> ModelError {
    match e {
        MuscleError::NonPhysicalState { .. }
        | MuscleError::OutsideTrialRange { .. }
        | MuscleError::Integration(_) => {
            ModelError::Discard(format!("{context}: {e}"))
        }
        _ => ModelError::Error(format!("{context}: {e}")),
    }
}

/// The one warning of a step that met numerical events (or whose outputs did).
fn report_events(
    before: &MuscleEvents,
    after: &MuscleEvents,
    output_flag: phys::VceFlag,
    t: f64,
    log: &mut dyn Log,
) {
    // The flagged v_CE solutions (trial states are counted and logged by `evaluate_me`).
    let n = (after.total() - after.trial_states) - (before.total() - before.trial_states);
    if n == 0 && !output_flag.is_event() {
        return;
    }
    let mut msg = format!("numerical events at t = {t} s:");
    if n > 0 {
        msg += &format!(
            " {} negative discriminant(s) (last {:e}), {} degenerate, {} branch mismatch(es) of the v_CE quadratic in this step's right-hand-side evaluations;",
            after.negative_discriminant - before.negative_discriminant,
            after.last_discriminant,
            after.degenerate - before.degenerate,
            after.branch_mismatch - before.branch_mismatch
        );
    }
    if output_flag.is_event() {
        msg += &format!(" the outputs were evaluated with {output_flag:?};");
    }
    msg += " the substitute v_CE of hill_physics::muscle::quadratic_root was used";
    log.warning(&msg);
}

/// a_MTC must be finite (checked before the hold takes it, so a bad value changes nothing).
fn check_a_mtc(v: &Values) -> Result<(), ModelError> {
    let a = v.real[A_MTC];
    if a.is_finite() {
        Ok(())
    } else {
        Err(ModelError::Error(format!(
            "inputs: a_MTC = {a} m/s2 must be finite"
        )))
    }
}

/// The error of an l_MTC that leaves no room for the SEE.
fn l_mtc_too_short(l_mtc: f64) -> MuscleError {
    MuscleError::InvalidInput {
        name: "l_MTC",
        value: l_mtc,
        expected: "longer than l_CE (the SEE length l_MTC - l_CE must be positive)",
    }
}

impl Muscle {
    fn muscle(&self) -> Result<&phys::Muscle, ModelError> {
        self.m
            .as_ref()
            .ok_or_else(|| ModelError::Error("the muscle is not initialized".into()))
    }

    /// The inputs valid at time `t` under the hold.
    fn inputs_at(&self, v: &Values, t: f64) -> MuscleInputs {
        self.hold.at(v.real[U], t)
    }

    /// The checks of [`Muscle::outputs`] without the evaluation: valid inputs and state, and
    /// l_MTC > l_CE.
    fn check_inputs(&self, inputs: &MuscleInputs) -> Result<(), MuscleError> {
        let m = self.muscle().map_err(|_| MuscleError::InvalidInput {
            name: "state",
            value: f64::NAN,
            expected: "initialized",
        })?;
        inputs.validate()?;
        m.check_valid_state()?;
        if inputs.l_mtc <= m.s.l_ce {
            return Err(l_mtc_too_short(inputs.l_mtc));
        }
        Ok(())
    }

    /// Outputs for `inputs`, with the geometric check l_MTC > l_CE.
    fn outputs(&self, inputs: &MuscleInputs) -> Result<MuscleOutputs, MuscleError> {
        let m = self.muscle().map_err(|_| MuscleError::InvalidInput {
            name: "state",
            value: f64::NAN,
            expected: "initialized",
        })?;
        let o = m.checked_outputs(inputs)?;
        if inputs.l_mtc <= o.l_ce {
            return Err(l_mtc_too_short(inputs.l_mtc));
        }
        Ok(o)
    }

    /// The outputs for `inputs` written to `v`, their numerical events logged (`context` names
    /// the caller in an error). A co-simulation recomputation after a set: its flagged v_CE
    /// solution is logged but not counted (as a step's output evaluation is not).
    fn evaluate(
        &mut self,
        v: &mut Values,
        inputs: &MuscleInputs,
        context: &str,
        t: f64,
        log: &mut dyn Log,
    ) -> Result<(), ModelError> {
        let o = self
            .outputs(inputs)
            .map_err(|e| model_error(context, e))?;
        report_events(
            &MuscleEvents::default(),
            &MuscleEvents::default(),
            o.flag,
            t,
            log,
        );
        self.write_outputs(v, &o, t, log)
    }

    /// Model Exchange: the outputs for `inputs` at the state the importer's solver set, which may
    /// be a trial state ([`phys::trial`]): inside the trial neighbourhood it evaluates and counts
    /// in `numerical_events` (logged under logEvents), beyond it (or with no room for the SEE,
    /// l_MTC <= l_CE) the evaluation is discarded with the reason. Each evaluation is a
    /// right-hand side of the solver, so a flagged v_CE solution counts, as the substeps'
    /// evaluations of a co-simulation step do.
    fn evaluate_me(
        &mut self,
        v: &mut Values,
        inputs: &MuscleInputs,
        t: f64,
        log: &mut dyn Log,
    ) -> Result<(), ModelError> {
        let context = format!("Model Exchange evaluation at t = {t} s");
        let (o, range) = self
            .muscle()?
            .trial_outputs(inputs)
            .map_err(|e| model_error(&context, e))?;
        if inputs.l_mtc <= o.l_ce {
            return Err(ModelError::Discard(format!(
                "{context}: state l_CE = {} m leaves no room for the SEE at l_MTC = {} m",
                o.l_ce, inputs.l_mtc
            )));
        }
        if let Some(m) = self.m.as_mut() {
            m.events.record(o.flag);
            if range == phys::StateRange::Trial {
                m.events.trial_states += 1;
                if log.enabled(fmi_export::Category::Events) {
                    log.event(&format!(
                        "trial state at t = {t} s outside the physical range, evaluated (numerical_events): l_CE = {} m, gamma = {}",
                        o.l_ce, o.gamma
                    ));
                }
            }
        }
        report_events(
            &MuscleEvents::default(),
            &MuscleEvents::default(),
            o.flag,
            t,
            log,
        );
        self.write_outputs(v, &o, t, log)
    }

    /// The outputs `o` of [`Muscle::outputs`] (checked) written to `v`, with der(gamma) and the
    /// event count; a change of the tendon's slackness is logged.
    fn write_outputs(
        &mut self,
        v: &mut Values,
        o: &MuscleOutputs,
        t: f64,
        log: &mut dyn Log,
    ) -> Result<(), ModelError> {
        // Every output is finite already: `outputs` checked the eight computed ones
        // ([`phys::Muscle::checked_outputs`]) and the state (l_CE, gamma), and l_SEE is the
        // distance of two finite lengths; so they are written without a second check.
        let r = &mut v.real;
        r[F_MTC] = o.f_mtc;
        r[L_CE] = o.l_ce;
        r[V_CE] = o.v_ce;
        r[Q] = o.q;
        r[GAMMA] = o.gamma;
        r[F_SEE] = o.f_see;
        r[F_PEE] = o.f_pee;
        r[F_CE] = o.f_ce;
        r[F_SDE] = o.f_sde;
        r[F_ISOM] = o.f_isom;
        r[L_SEE] = o.l_see;
        if let Some(m) = &self.m {
            let g = phys::gamma_dot(&m.p, v.real[U], o.gamma);
            v.real[DER_GAMMA] = finite("der(gamma)", g)?;
        }
        let events = self.m.as_ref().map_or(0, |m| m.events.total());
        v.integer[NUMERICAL_EVENTS] = i32::try_from(events).unwrap_or(i32::MAX);
        let slack = o.f_see == 0.0;
        if slack != self.slack && log.enabled(fmi_export::Category::Events) {
            let what = if slack {
                "slack (F_SEE = 0)"
            } else {
                "taut again"
            };
            log.event(&format!(
                "tendon {what} at t = {t} s: l_SEE = {} m, l_SEE0 = {} m",
                o.l_see, v.real[L_SEE0]
            ));
        }
        self.slack = slack;
        Ok(())
    }
}

impl FmuModel for Muscle {
    const MODEL_IDENTIFIER: &'static str = "muscle";
    const DESCRIPTION: &'static str =
        "Muscle-tendon unit of Haeufle et al. 2014 (CE, PEE, SEE, SDE, eccentric branch) with Hatze activation; Table 2 of Schmitt et al. 2013";
    const VARIABLES: &'static [VarDef] = VARIABLES;
    /// The static equilibrium at gamma = u for the l_MTC given (`init_equilibrium`).
    const INITIAL_STATE_INPUTS: &'static [&'static str] = &["u", "l_MTC"];
    const DEFAULT_STOP_TIME: f64 = 1.0;
    const DOC_OUTPUTS: &'static [&'static str] = &["F_MTC", "l_CE", "v_CE", "q"];
    /// `do_step` takes the inputs through the hold and checks them itself.
    const STEP_READS_INPUTS: bool = true;

    fn new() -> Self {
        Self {
            m: None,
            hold: Hold::new(L_MTC_START, 0.0, 0.0, 0.0),
            slack: false,
            u_prev: U_START,
            time: 0.0,
        }
    }

    fn initialize(&mut self, v: &mut Values, t0: f64, log: &mut dyn Log) -> Result<(), ModelError> {
        let p = params(v)?;
        let inputs = MuscleInputs {
            u: v.real[U],
            l_mtc: v.real[L_MTC],
            v_mtc: v.real[V_MTC],
        };
        inputs
            .validate()
            .map_err(|e| ModelError::Error(e.to_string()))?;
        check_a_mtc(v)?;
        // The physics' equilibrium is stated for gamma = u; with gamma_start its "u" is gamma_start.
        let (gamma, context) = if v.boolean[GAMMA_START_IS_U] {
            (inputs.u, String::from("initial state"))
        } else {
            let g = v.real[GAMMA_START];
            (g, format!("initial state at gamma_start = {g} (u of the equilibrium)"))
        };
        let mut m = if v.boolean[INIT_EQUILIBRIUM] {
            phys::Muscle::equilibrium(p, gamma, inputs.l_mtc)
                .map_err(|e| ModelError::Error(format!("{context}: {e}")))?
        } else {
            let l_ce = v.real[L_CE_START];
            phys::Muscle::new(p, l_ce, gamma).map_err(|e| {
                ModelError::Error(format!("initial state from l_CE_start = {l_ce} m: {e}"))
            })?
        };
        m.tol = Tolerance {
            rtol: v.real[RTOL],
            atol: v.real[ATOL],
            ..Tolerance::default()
        };
        self.m = Some(m);
        self.hold = Hold::new(inputs.l_mtc, inputs.v_mtc, v.real[A_MTC], t0);
        self.slack = false;
        self.u_prev = inputs.u;
        self.time = t0;
        let o = self
            .outputs(&inputs)
            .map_err(|e| ModelError::Error(format!("initial state: {e}")))?;
        if log.enabled(fmi_export::Category::Events) {
            let how = if v.boolean[INIT_EQUILIBRIUM] {
                "static equilibrium"
            } else {
                "l_CE_start"
            };
            log.event(&format!(
                "initial state ({how}) at t = {t0} s: l_CE = {} m, gamma = {}, q = {}, F_SEE = {} N, F_CE + F_PEE = {} N",
                o.l_ce,
                o.gamma,
                o.q,
                o.f_see,
                o.f_ce + o.f_pee
            ));
        }
        report_events(
            &MuscleEvents::default(),
            &MuscleEvents::default(),
            o.flag,
            t0,
            log,
        );
        self.write_outputs(v, &o, t0, log)
    }

    fn calculate(&mut self, v: &mut Values, t: f64, log: &mut dyn Log) -> Result<(), ModelError> {
        check_a_mtc(v)?;
        self.hold
            .update(v.real[L_MTC], v.real[V_MTC], v.real[A_MTC], t);
        let inputs = self.inputs_at(v, t);
        self.evaluate(v, &inputs, "inputs", t, log)
    }

    /// Model Exchange: the states l_CE and gamma with their derivatives v_CE (the force balance
    /// F_SEE + F_SDE = F_CE + F_PEE solved, [`phys::evaluate`], as in the co-simulation step) and
    /// der(gamma) (Hatze, [`phys::gamma_dot`]), for the inputs u, l_MTC, v_MTC as set (`a_MTC`,
    /// the hold and `interpolate_u` are co-simulation matters). Five event indicators, one per
    /// branch switch of the right-hand side: the slack tendon l_SEE - l_SEE0 (F_SEE = 0 below),
    /// the end of the SEE's non-linear part l_SEE - l_nll, the limbs of F_isom (and L_A of
    /// A_rel) l_CE - l_CE_opt, the PEE slack length l_CE - L_PEE0 l_CE_opt, and v_CE, the switch
    /// between the concentric and the eccentric Hill relation.
    const MODEL_EXCHANGE: Option<MeSpec> = Some(MeSpec {
        states: &[
            MeState {
                state: "l_CE",
                derivative: "v_CE",
                nominal: 0.1,
            },
            MeState {
                state: "gamma",
                derivative: "der(gamma)",
                nominal: 1.0,
            },
        ],
        event_indicators: &[
            MeIndicator {
                name: "z_slack",
                description: "Event indicator l_SEE - l_SEE0: the slack tendon (F_SEE = 0 below)",
            },
            MeIndicator {
                name: "z_nll",
                description: "Event indicator l_SEE - l_nll: the end of the SEE's non-linear part",
            },
            MeIndicator {
                name: "z_opt",
                description: "Event indicator l_CE - l_CE_opt: the limbs of F_isom (and L_A of A_rel)",
            },
            MeIndicator {
                name: "z_pee",
                description: "Event indicator l_CE - L_PEE0 l_CE_opt: the PEE slack length",
            },
            MeIndicator {
                name: "z_v_CE",
                description: "Event indicator v_CE: the switch between the concentric and the eccentric Hill relation",
            },
        ],
        derivative_inputs: &["u", "l_MTC", "v_MTC"],
    });

    /// The analytic partials of [`Muscle::jacobian`]; the pattern is that of the laws (F_PEE's
    /// slope is 0 below its slack length, q's by gamma and l_CE where rho gamma <= 0). The
    /// columns of F_max, l_CE_opt and l_SEE0 are FMI 3.0's (FMI 2.0 does not see parameters
    /// here; in Initialization Mode [`FmuModel::INITIAL_PARTIALS`] applies instead).
    const PARTIALS: Option<fmi_export::Partials> = Some(fmi_export::Partials {
        unknowns: &[
            ("v_CE", LGLV_P),
            ("der(gamma)", &["gamma", "u"]),
            ("F_MTC", LGLV_P),
            ("l_CE", &["l_CE"]),
            ("q", &["l_CE", "gamma", "l_CE_opt"]),
            ("gamma", &["gamma"]),
            ("F_SEE", &["l_CE", "l_MTC", "l_SEE0"]),
            ("F_PEE", &["l_CE", "F_max", "l_CE_opt"]),
            ("F_CE", LGLV_P),
            ("F_SDE", LGLV_P),
            ("F_isom", &["l_CE", "l_CE_opt"]),
            ("l_SEE", &["l_CE", "l_MTC"]),
        ],
        knowns: &JACOBIAN_KNOWNS,
    });

    /// Model Exchange: the inputs as set; co-simulation: those of the input hold at `t` (as the
    /// outputs were computed).
    fn partials(
        &self,
        v: &Values,
        t: f64,
        model_exchange: bool,
        d: &mut [f64],
    ) -> Result<(), ModelError> {
        let inputs = if model_exchange {
            MuscleInputs {
                u: v.real[U],
                l_mtc: v.real[L_MTC],
                v_mtc: v.real[V_MTC],
            }
        } else {
            self.inputs_at(v, t)
        };
        let j = self
            .jacobian(&inputs)
            .ok_or_else(|| ModelError::Error("the muscle is not initialized".into()))?;
        if let Some(spec) = Self::PARTIALS {
            crate::fill_partials(&j, &spec, d);
        }
        Ok(())
    }

    /// Initialization Mode: the InitialUnknowns by the inputs and F_max, l_CE,opt, l_SEE,0,
    /// total through the initial state ([`Muscle::initial_jacobian`]). The pattern is the union
    /// over the initialization options: through the equilibrium every length and force moves
    /// with u (gamma_start_is_u), l_MTC and the parameters, the velocity-dependent ones also
    /// with v_MTC; gamma and der(gamma) only with u.
    const INITIAL_PARTIALS: Option<fmi_export::Partials> = Some(fmi_export::Partials {
        unknowns: &[
            ("v_CE", INITIAL_KIN),
            ("der(gamma)", &["u"]),
            ("F_MTC", INITIAL_KIN),
            ("l_CE", INITIAL_LEN),
            ("q", INITIAL_LEN),
            ("gamma", &["u"]),
            ("F_SEE", INITIAL_LEN),
            ("F_PEE", INITIAL_LEN),
            ("F_CE", INITIAL_KIN),
            ("F_SDE", INITIAL_KIN),
            ("F_isom", INITIAL_LEN),
            ("l_SEE", INITIAL_LEN),
        ],
        knowns: &INITIAL_KNOWNS,
    });

    fn initial_partials(&self, v: &Values, _t: f64, d: &mut [f64]) -> Result<(), ModelError> {
        let j = self
            .initial_jacobian(v)
            .ok_or_else(|| ModelError::Error("the muscle is not initialized".into()))?;
        if let Some(spec) = Self::INITIAL_PARTIALS {
            crate::fill_partials(&j, &spec, d);
        }
        Ok(())
    }

    fn me_get_states(&self, x: &mut [f64]) {
        if let (Some(m), [l_ce, gamma]) = (&self.m, x) {
            *l_ce = m.s.l_ce;
            *gamma = m.s.gamma;
        }
    }

    fn me_set_states(&mut self, x: &[f64]) -> Result<(), ModelError> {
        let m = self
            .m
            .as_mut()
            .ok_or_else(|| ModelError::Error("the muscle is not initialized".into()))?;
        if let [l_ce, gamma] = x {
            m.s.l_ce = *l_ce;
            m.s.gamma = *gamma;
        }
        Ok(())
    }

    /// A trial state near the range (l_CE in (0, k l_CE,opt), gamma in [0, 1]) evaluates and
    /// counts; one beyond the trial margins ([`phys::GAMMA_TRIAL_MARGIN`],
    /// [`phys::L_CE_TRIAL_MARGIN_REL`]) discards the evaluation: the importer's solver may retry
    /// with a smaller step ([`Muscle::evaluate_me`]).
    fn me_evaluate(&mut self, v: &mut Values, t: f64, log: &mut dyn Log) -> Result<(), ModelError> {
        let inputs = MuscleInputs {
            u: v.real[U],
            l_mtc: v.real[L_MTC],
            v_mtc: v.real[V_MTC],
        };
        self.evaluate_me(v, &inputs, t, log)
    }

    fn me_event_indicators(&self, v: &Values, _t: f64, z: &mut [f64]) {
        let (Some(m), [slack, nll, opt, pee, branch]) = (&self.m, z) else {
            return;
        };
        let l_see = phys::l_see(v.real[L_MTC], m.s.l_ce);
        *slack = l_see - m.p.l_see0;
        *nll = l_see - m.p.l_nll();
        *opt = m.s.l_ce - m.p.l_ce_opt;
        *pee = m.s.l_ce - m.p.l_pee0();
        *branch = v.real[V_CE];
    }

    /// A restored state's parameters, l_CE and gamma, and the input hold.
    fn check_restored(&self) -> Result<(), String> {
        if let Some(m) = &self.m {
            m.p.validate().map_err(|e| e.to_string())?;
            m.check_trial_state().map_err(|e| e.to_string())?;
        }
        let h = &self.hold;
        if ![
            h.seen_l,
            h.seen_v,
            h.seen_a,
            h.l_ref,
            h.v_ref,
            h.t_ref,
            self.u_prev,
            self.time,
        ]
        .iter()
        .all(|x| x.is_finite())
        {
            return Err("non-finite input hold, previous u or time".into());
        }
        Ok(())
    }

    fn do_step(
        &mut self,
        v: &mut Values,
        t: f64,
        h: f64,
        log: &mut dyn Log,
    ) -> Result<StepOutcome, ModelError> {
        check_a_mtc(v)?;
        self.hold
            .update(v.real[L_MTC], v.real[V_MTC], v.real[A_MTC], self.time);
        let inputs = self.inputs_at(v, t);
        // The inputs and the geometry at the start of the step (an input error), with the checks
        // of `outputs` short of evaluating the muscle (the step evaluates it from the same state).
        self.check_inputs(&inputs)
            .map_err(|e| model_error("inputs", e))?;
        let Some(m) = self.m.as_mut() else {
            return Err(ModelError::Error("the muscle is not initialized".into()));
        };
        let saved = m.mark();
        let before = m.events;
        let u_start = if v.boolean[INTERPOLATE_U] {
            self.u_prev
        } else {
            inputs.u
        };
        let a = self.hold.seen_a;
        m.step_accel(inputs, u_start, a, h)
            .map_err(|e| model_error(&format!("step from t = {t} s"), e))?;
        let after = m.events;
        let end = inputs.advanced_accel(h, a);
        let o = match self.outputs(&end) {
            Ok(o) => o,
            Err(e) => {
                // Roll back: the step is discarded and the FMU stays at t.
                if let Some(m) = self.m.as_mut() {
                    m.rewind(saved);
                }
                return Err(ModelError::Discard(format!(
                    "step from t = {t} s to {} s: {e}",
                    t + h
                )));
            }
        };
        self.u_prev = inputs.u;
        self.time = t + h;
        report_events(&before, &after, o.flag, t + h, log);
        self.write_outputs(v, &o, t + h, log)?;
        Ok(StepOutcome::Continue)
    }
}

#[cfg(test)]
mod tests;
