//! `contractile_element`: the CE of the paper's appendix (Fig. 1a), AE + PDE + SE, in the
//! kinematic-gearing mode (kappa_v, theory) or the spring mode (k_SE, the hardware's SE), with
//! the CE end held (clamped) until release and then loaded by F_ext.

use crate::finite;
use fmi_export::me::{MeEvent, MeIndicator, MeSpec, MeState};
use fmi_export::{Causality::*, FmuModel, Log, ModelError, StepOutcome, Values, VarDef};
use hill_physics::ce::{Ce, CeInputs, CeParams, SeMode};
use hill_physics::jacobian::Jacobian;
use hill_physics::ode::Tolerance;
use serde::{Deserialize, Serialize};

// Defaults: the rat gastrocnemius row of Table 1 (A 2.68 N, B 0.042 m/s, F_max 13.4 N) with
// kappa_v = 0, through the inverse of (A.6).
const RAT_A: f64 = 2.68;
const RAT_B: f64 = 0.042;
const RAT_F_MAX: f64 = 13.4;
const R_PDE0: f64 = RAT_A / (RAT_A + RAT_F_MAX);
const D_PDE_MAX0: f64 = RAT_F_MAX / ((1.0 - R_PDE0) * RAT_B);

const INF: f64 = f64::INFINITY;

/// The default experiment: full activation, released, against 5 N (37 % of F_max): the CE
/// shortens at once at the velocity of Hill's hyperbola (A.5) for that load, -0.0459 m/s.
const F_EXT_START: f64 = 5.0;

fmi_export::variables! {
    ACTIVATION = real("activation", Input, "1", 1.0, "AE activation q in [0, 1]; F_AE = q F_AE_max (A.4)").range(0.0, 1.0);
    F_EXT = real("F_ext", Input, "N", F_EXT_START, "External force on the CE end after release (pulls the CE longer)").range(0.0, INF);
    F_CE = real("F_CE", Output, "N", 0.0, "CE force F_CE = F_SE = F_AE + F_PDE (2)").depends(&["activation", "F_ext", "clamped"]);
    V_CE = real("v_CE", Output, "m/s", 0.0, "CE velocity dl_CE/dt (negative = shortening)").depends(&["activation", "F_ext", "clamped"]);
    L_CE = real("l_CE", Output, "m", 0.0, "CE length y2").display("mm").depends(&[]);
    L_AE = real("l_AE", Output, "m", 0.0, "AE/PDE length y1 = l_CE - l_SE (3)").display("mm").depends(&[]);
    F_AE = real("F_AE", Output, "N", 0.0, "AE force q F_AE_max (A.4)").depends_linearly(&["activation"]);
    F_PDE = real("F_PDE", Output, "N", 0.0, "PDE force d_PDE dl_AE/dt (A.1)").depends(&["activation", "F_ext", "clamped"]);
    V_AE = real("v_AE", Output, "m/s", 0.0, "AE/PDE velocity dl_AE/dt").depends(&["activation", "F_ext", "clamped"]);
    D_PDE = real("d_PDE", Output, "N.s/m", 0.0, "PDE damping coefficient d_PDE(F_CE) (A.2)").depends(&["activation", "F_ext", "clamped"]);
    F_AE_MAX = real("F_AE_max", Parameter, "N", RAT_F_MAX, "Maximum AE force F_AE,max (rat gastrocnemius, Table 1)").range(0.0, INF);
    D_PDE_MAX = real("D_PDE_max", Parameter, "N.s/m", D_PDE_MAX0, "Maximum PDE damping D_PDE,max (A.2), from (A.6) with B = 0.042 m/s").range(0.0, INF);
    R_PDE = real("R_PDE", Parameter, "1", R_PDE0, "Force-independent fraction R_PDE of the PDE damping (A.2), from (A.6) with A = 2.68 N").range(0.0, 1.0);
    KAPPA_V = real("kappa_v", Parameter, "1", 0.0, "Velocity ratio kappa_v = dl_SE/dl_CE (A.3), gearing mode only").range(0.0, 1.0);
    K_SE = real("k_SE", Parameter, "N/m", 2401.0, "SE spring stiffness (spring mode)").range(0.0, INF);
    L_SE0 = real("l_SE0", Parameter, "m", 0.1, "Unstretched SE length (spring mode)").range(0.0, INF);
    L_CE_START = real("l_CE_start", Parameter, "m", 0.2, "CE length at the start, SE unstretched").range(0.0, INF);
    M_LOAD = real("m_load", Parameter, "kg", 0.0, "Mass moved with the CE end after release (0 = massless end; spring mode)").range(0.0, INF);
    SE_MODE = integer("se_mode", Parameter, 1, 0, 1, "Serial element: 0 = kinematic gearing kappa_v (theory), 1 = linear spring k_SE (hardware)");
    CLAMPED = boolean("clamped", Input, false, "true: the CE end is held by the electromagnet (isometric); false: released, loaded by F_ext");
}

/// The FMU's internal state: the CE and whether the end was clamped at the last step.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ContractileElement {
    ce: Ce,
    was_clamped: bool,
}

impl ContractileElement {
    fn inputs(v: &Values) -> CeInputs {
        CeInputs {
            q: v.real[ACTIVATION],
            f_ext: v.real[F_EXT],
            clamped: v.boolean[CLAMPED],
        }
    }

    fn write_outputs(&self, v: &mut Values) -> Result<(), ModelError> {
        let u = Self::inputs(v);
        let o = self.ce.outputs(&u);
        v.real[F_CE] = finite("F_CE", o.f_ce)?;
        v.real[V_CE] = finite("v_CE", o.v_ce)?;
        v.real[L_CE] = finite("l_CE", self.ce.s.l_ce)?;
        v.real[L_AE] = finite("l_AE", self.ce.s.l_ae)?;
        v.real[F_AE] = finite("F_AE", o.f_ae)?;
        v.real[F_PDE] = finite("F_PDE", o.f_pde)?;
        v.real[V_AE] = finite("v_AE", o.v_ae)?;
        v.real[D_PDE] = finite("d_PDE", o.d_pde)?;
        Ok(())
    }
}

/// Parameters from the values, with the checks the table's ranges cannot express.
fn params(v: &Values) -> Result<(CeParams, f64), ModelError> {
    let r = &v.real;
    let positive = |i: usize, name: &str| {
        if r[i] > 0.0 {
            Ok(r[i])
        } else {
            Err(ModelError::Error(format!("{name} = {} must be > 0", r[i])))
        }
    };
    let mode = match v.integer[SE_MODE] {
        0 => SeMode::Gearing,
        1 => SeMode::Spring,
        m => {
            return Err(ModelError::Error(format!(
                "se_mode = {m} is not 0 (gearing) or 1 (spring)"
            )))
        }
    };
    let f_ae_max = positive(F_AE_MAX, "F_AE_max")?;
    let d_pde_max = positive(D_PDE_MAX, "D_PDE_max")?;
    if !(0.0..1.0).contains(&r[R_PDE]) || r[R_PDE] == 0.0 {
        return Err(ModelError::Error(format!(
            "R_PDE = {} must lie in (0, 1) (A = R/(1-R) F_max, (A.6))",
            r[R_PDE]
        )));
    }
    if !(0.0..1.0).contains(&r[KAPPA_V]) {
        return Err(ModelError::Error(format!(
            "kappa_v = {} must lie in [0, 1)",
            r[KAPPA_V]
        )));
    }
    let k_se = positive(K_SE, "k_SE")?;
    let l_ce = positive(L_CE_START, "l_CE_start")?;
    if mode == SeMode::Spring && l_ce <= r[L_SE0] {
        return Err(ModelError::Error(format!(
            "l_CE_start = {l_ce} must exceed l_SE0 = {} (the AE/PDE length would be <= 0)",
            r[L_SE0]
        )));
    }
    let law = hill_physics::ce::AePdeLaw {
        f_ae_max,
        d_pde_max,
        r_pde: r[R_PDE],
    };
    Ok((
        CeParams {
            law,
            mode,
            kappa_v: r[KAPPA_V],
            k_se,
            l_se0: r[L_SE0],
            m_load: r[M_LOAD],
        },
        l_ce,
    ))
}

/// The knowns of [`ContractileElement::jacobian`]: the continuous states and the Real inputs.
pub const JACOBIAN_KNOWNS: [&str; 4] = ["l_AE", "l_CE", "activation", "F_ext"];
/// The unknowns of [`ContractileElement::jacobian`]: the state derivatives (the outputs v_AE,
/// v_CE) and the other Real outputs.
pub const JACOBIAN_UNKNOWNS: [&str; 8] =
    ["v_AE", "v_CE", "F_CE", "l_CE", "l_AE", "F_AE", "F_PDE", "d_PDE"];

impl ContractileElement {
    /// The Jacobian of the state derivatives and the Real outputs by the states and the Real
    /// inputs at the current state, from the analytic partials of (2),
    /// (A.1)-(A.4) ([`Ce::output_partials`]; at the slack point of the clamped spring the branch
    /// the force took). `None` with a load mass (no Model Exchange form).
    pub fn jacobian(&self, v: &Values) -> Option<Jacobian<8, 4>> {
        let d = self.ce.output_partials(&self.ce.s, &Self::inputs(v))?;
        let mut j = Jacobian::zeros(JACOBIAN_UNKNOWNS, JACOBIAN_KNOWNS);
        j.d = [
            d.v_ae,
            d.v_ce,
            d.f_ce,
            [0.0, 1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0],
            d.f_ae,
            d.f_pde,
            d.d_pde,
        ];
        Some(j)
    }

    /// The Jacobian of the InitialUnknowns by the Real inputs in Initialization Mode, total
    /// through the initial state: a released massless end on the spring starts at l_CE = l_AE +
    /// l_SE0 + max(F_ext, 0) / k_SE, so dl_CE,0/dF_ext = 1/k_SE there (for F_ext > 0) and 0
    /// otherwise; l_AE starts at its parameter. `None` with a load mass.
    pub fn initial_jacobian(&self, v: &Values) -> Option<Jacobian<8, 2>> {
        let j = self.jacobian(v)?;
        let u = Self::inputs(v);
        let p = &self.ce.p;
        let released = !u.clamped && p.mode == SeMode::Spring && p.m_load <= 0.0;
        let dl_ce = if released && u.f_ext > 0.0 {
            1.0 / p.k_se
        } else {
            0.0
        };
        let mut t = Jacobian::zeros(JACOBIAN_UNKNOWNS, INITIAL_KNOWNS);
        for (row, jr) in t.d.iter_mut().zip(&j.d) {
            // Columns of JACOBIAN_KNOWNS: l_AE, l_CE, activation, F_ext.
            *row = [jr[2], jr[3] + jr[1] * dl_ce];
        }
        Some(t)
    }
}

/// The knowns of [`ContractileElement::initial_jacobian`] (Initialization Mode): the Real
/// inputs.
pub const INITIAL_KNOWNS: [&str; 2] = ["activation", "F_ext"];

impl FmuModel for ContractileElement {
    const MODEL_IDENTIFIER: &'static str = "contractile_element";
    /// At initialization the inputs' constraints set the lengths (a released massless end takes
    /// l_CE = l_AE + l_SE0 + F_ext / k_SE at once), so the initial l_CE and l_AE depend on them.
    const INITIAL_STATE_INPUTS: &'static [&'static str] = &["activation", "F_ext", "clamped"];
    const DESCRIPTION: &'static str =
        "Contractile element of Schmitt et al. 2013 (appendix A): active element, force-dependent parallel damper, serial element";
    const VARIABLES: &'static [VarDef] = VARIABLES;
    /// 1 s of shortening at the default load: l_CE from 0.2021 m to 0.1562 m.
    const DEFAULT_STOP_TIME: f64 = 1.0;
    const DOC_OUTPUTS: &'static [&'static str] = &["F_CE", "v_CE", "l_CE"];

    fn new() -> Self {
        Self {
            ce: Ce::new(CeParams::rat_gastrocnemius(), 0.2),
            was_clamped: false,
        }
    }

    fn initialize(
        &mut self,
        v: &mut Values,
        _t0: f64,
        _log: &mut dyn Log,
    ) -> Result<(), ModelError> {
        let (p, l_ce) = params(v)?;
        self.ce = Ce::new(p, l_ce);
        self.was_clamped = v.boolean[CLAMPED];
        // The instantaneous constraints of the inputs, as the first step applies them at its
        // start: a released massless end takes l_CE = l_AE + l_SE0 + F_ext / k_SE at once, so the
        // outputs at t0 are the limit of the first step (and Model Exchange's at t0).
        self.ce.apply_constraints(&Self::inputs(v));
        self.write_outputs(v)
    }

    /// After a set of the inputs: the outputs. The lengths are not moved here (the next step
    /// applies the inputs' constraints at its start): l_CE and l_AE declare no direct
    /// feedthrough (tests/feedthrough.rs measures it).
    fn calculate(&mut self, v: &mut Values, _t: f64, _log: &mut dyn Log) -> Result<(), ModelError> {
        self.write_outputs(v)
    }

    /// Model Exchange: the states l_AE and l_CE with their derivatives v_AE and v_CE (the force
    /// balance (2) solved, [`Ce::rhs`]); a massless CE end only (`m_load` = 0: the end's velocity
    /// is then no state). One event indicator: with the spring clamped, the SE extension
    /// l_CE - l_AE - l_SE0, where the rope goes slack (F_SE = k_SE max(extension, 0)); 1 otherwise.
    const MODEL_EXCHANGE: Option<MeSpec> = Some(MeSpec {
        states: &[
            MeState {
                state: "l_AE",
                derivative: "v_AE",
                nominal: 0.1,
            },
            MeState {
                state: "l_CE",
                derivative: "v_CE",
                nominal: 0.1,
            },
        ],
        event_indicators: &[MeIndicator {
            name: "z_SE",
            description: "Event indicator: with the spring clamped, the SE extension l_CE - l_AE - l_SE0 (the rope goes slack at 0); 1 otherwise",
        }],
        derivative_inputs: &["activation", "F_ext", "clamped"],
    });

    /// The analytic partials of [`ContractileElement::jacobian`]; the pattern is the union over
    /// the SE modes and the clamp (clamped on the spring, F_CE follows the states; released,
    /// F_ext; clamped with the gearing, the activation).
    const PARTIALS: Option<fmi_export::Partials> = Some(fmi_export::Partials {
        unknowns: &[
            ("v_AE", &JACOBIAN_KNOWNS),
            ("v_CE", &["activation", "F_ext"]),
            ("F_CE", &JACOBIAN_KNOWNS),
            ("l_CE", &["l_CE"]),
            ("l_AE", &["l_AE"]),
            ("F_AE", &["activation"]),
            ("F_PDE", &JACOBIAN_KNOWNS),
            ("d_PDE", &JACOBIAN_KNOWNS),
        ],
        knowns: &JACOBIAN_KNOWNS,
    });

    /// Initialization Mode: the InitialUnknowns by the inputs, the initial l_CE moving with
    /// F_ext ([`ContractileElement::initial_jacobian`]).
    const INITIAL_PARTIALS: Option<fmi_export::Partials> = Some(fmi_export::Partials {
        unknowns: &[
            ("v_AE", &INITIAL_KNOWNS),
            ("v_CE", &INITIAL_KNOWNS),
            ("F_CE", &INITIAL_KNOWNS),
            ("l_CE", &["F_ext"]),
            ("l_AE", &[]),
            ("F_AE", &["activation"]),
            ("F_PDE", &INITIAL_KNOWNS),
            ("d_PDE", &INITIAL_KNOWNS),
        ],
        knowns: &INITIAL_KNOWNS,
    });

    fn initial_partials(&self, v: &Values, _t: f64, d: &mut [f64]) -> Result<(), ModelError> {
        let j = self.initial_jacobian(v).ok_or_else(|| {
            ModelError::Error("no partial derivatives with a load mass (m_load > 0)".into())
        })?;
        if let Some(spec) = Self::INITIAL_PARTIALS {
            crate::fill_partials(&j, &spec, d);
        }
        Ok(())
    }

    /// Both interfaces: the inputs as set (the outputs follow them at once).
    fn partials(
        &self,
        v: &Values,
        _t: f64,
        _model_exchange: bool,
        d: &mut [f64],
    ) -> Result<(), ModelError> {
        let j = self.jacobian(v).ok_or_else(|| {
            ModelError::Error("no partial derivatives with a load mass (m_load > 0)".into())
        })?;
        if let Some(spec) = Self::PARTIALS {
            crate::fill_partials(&j, &spec, d);
        }
        Ok(())
    }

    fn me_get_states(&self, x: &mut [f64]) {
        if let [l_ae, l_ce] = x {
            *l_ae = self.ce.s.l_ae;
            *l_ce = self.ce.s.l_ce;
        }
    }

    fn me_set_states(&mut self, x: &[f64]) -> Result<(), ModelError> {
        if let [l_ae, l_ce] = x {
            self.ce.s.l_ae = *l_ae;
            self.ce.s.l_ce = *l_ce;
        }
        Ok(())
    }

    fn me_evaluate(&mut self, v: &mut Values, _t: f64, _log: &mut dyn Log) -> Result<(), ModelError> {
        if self.ce.p.m_load > 0.0 {
            return Err(ModelError::Error(format!(
                "m_load = {} kg: Model Exchange supports a massless CE end only (m_load = 0); use co-simulation",
                self.ce.p.m_load
            )));
        }
        self.write_outputs(v)
    }

    fn me_event_indicators(&self, v: &Values, _t: f64, z: &mut [f64]) {
        if let [z] = z {
            let s = &self.ce.s;
            *z = if self.ce.p.mode == SeMode::Spring && v.boolean[CLAMPED] {
                s.l_ce - s.l_ae - self.ce.p.l_se0
            } else {
                1.0
            };
        }
    }

    /// A clamp or release (the Boolean input `clamped` changes in Event Mode) and a new F_ext
    /// act at once, as at the start of a co-simulation step ([`Ce::apply_constraints`]).
    fn me_event_update(
        &mut self,
        v: &mut Values,
        t: f64,
        log: &mut dyn Log,
    ) -> Result<MeEvent, ModelError> {
        let u = Self::inputs(v);
        if u.clamped != self.was_clamped {
            if log.enabled(fmi_export::Category::Events) {
                let what = if u.clamped { "clamped" } else { "released" };
                log.event(&format!("CE end {what} at t = {t}"));
            }
            self.was_clamped = u.clamped;
        }
        let before = [self.ce.s.l_ae.to_bits(), self.ce.s.l_ce.to_bits()];
        self.ce.apply_constraints(&u);
        let after = [self.ce.s.l_ae.to_bits(), self.ce.s.l_ce.to_bits()];
        Ok(MeEvent {
            states_changed: before != after,
            ..MeEvent::default()
        })
    }

    fn do_step(
        &mut self,
        v: &mut Values,
        t: f64,
        h: f64,
        log: &mut dyn Log,
    ) -> Result<StepOutcome, ModelError> {
        let u = Self::inputs(v);
        if u.clamped != self.was_clamped {
            if log.enabled(fmi_export::Category::Events) {
                let what = if u.clamped { "clamped" } else { "released" };
                log.event(&format!(
                    "CE end {what} at t = {t} (F_CE = {} N)",
                    v.real[F_CE]
                ));
            }
            self.was_clamped = u.clamped;
        }
        self.ce
            .step(&u, h, &Tolerance::default())
            .map_err(|e| ModelError::Error(format!("integration of the CE failed: {e}")))?;
        self.write_outputs(v)?;
        Ok(StepOutcome::Continue)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn real_value(v: &Values, name: &str) -> f64 {
        VARIABLES
            .iter()
            .find(|d| d.name == name && matches!(d.kind, fmi_export::Kind::Real { .. }))
            .map_or(f64::NAN, |d| v.real[d.index as usize])
    }

    /// The start values with SE mode `mode` (0 gearing, 1 spring), `clamped`, kappa_V 0.2,
    /// activation 0.7 and F_ext 6 N: the points of the Jacobian tests.
    fn values_for(mode: i32, clamped: bool) -> Values {
        let mut v = Values::start(VARIABLES);
        v.integer[SE_MODE] = mode;
        v.real[KAPPA_V] = 0.2;
        v.boolean[CLAMPED] = clamped;
        v.real[ACTIVATION] = 0.7;
        v.real[F_EXT] = 6.0;
        v
    }

    /// Initialization Mode: the InitialUnknowns by activation and F_ext, the initial l_CE moved
    /// with F_ext where the end is released ([`ContractileElement::initial_jacobian`]), against
    /// central differences between CEs initialized anew (both SE modes, clamped and released).
    #[test]
    fn initial_jacobian_matches_reinitializations() {
        let mut worst = 0.0_f64;
        for (mode, clamped) in [(1, true), (1, false), (0, true), (0, false)] {
            let v = values_for(mode, clamped);
            let context = format!("mode {mode} clamped {clamped}");
            let r = crate::partials_check::check_initial::<ContractileElement>(&v, 1e-6, 1e-6, &context)
                .unwrap();
            worst = worst.max(r);
        }
        eprintln!("contractile_element, Initialization Mode: max relative deviation {worst:e}");
    }

    /// The Jacobian against central finite differences of the Model Exchange evaluation, in both
    /// SE modes, clamped (taut spring) and released, to 1e-6 relative.
    #[test]
    fn jacobian_matches_central_differences() {
        let mut log = fmi_export::NullLog;
        for (mode, clamped) in [(1, true), (1, false), (0, true), (0, false)] {
            let mut v = values_for(mode, clamped);
            let mut m = ContractileElement::new();
            m.initialize(&mut v, 0.0, &mut log).unwrap();
            // A taut spring: the SE stretched by 3 mm.
            let x = [0.1, 0.203];
            m.me_set_states(&x).unwrap();
            m.me_evaluate(&mut v, 0.0, &mut log).unwrap();
            let jac = m.jacobian(&v).unwrap();
            let base = [x[0], x[1], 0.7, 6.0];
            for (k, &b) in base.iter().enumerate() {
                let h = 1e-6 * b.abs().max(1e-3);
                let eval = |val: f64| {
                    let mut w = v.clone();
                    let mut mm = m.clone();
                    let mut s = x;
                    match k {
                        0 | 1 => s[k] = val,
                        2 => w.real[ACTIVATION] = val,
                        _ => w.real[F_EXT] = val,
                    }
                    mm.me_set_states(&s).unwrap();
                    mm.me_evaluate(&mut w, 0.0, &mut fmi_export::NullLog).unwrap();
                    JACOBIAN_UNKNOWNS.map(|n| real_value(&w, n))
                };
                let (plus, minus) = (eval(b + h), eval(b - h));
                for (i, name) in JACOBIAN_UNKNOWNS.iter().enumerate() {
                    let fd = (plus[i] - minus[i]) / (2.0 * h);
                    let an = jac.d[i][k];
                    assert!(
                        (fd - an).abs() <= 1e-6 * fd.abs().max(an.abs()).max(1e-6),
                        "mode {mode} clamped {clamped}: d {name} / d {}: analytic {an}, central difference {fd}",
                        JACOBIAN_KNOWNS[k]
                    );
                }
            }
        }
    }

    /// The declared pattern of the partials is the union of the measured non-zero entries over
    /// the SE modes and the clamp (the values against central differences to 1e-6 relative).
    #[test]
    fn partials_pattern_is_the_declared_one() {
        let mut log = fmi_export::NullLog;
        let mut measured = Vec::new();
        let mut worst = 0.0_f64;
        for (mode, clamped) in [(1, true), (1, false), (0, true), (0, false)] {
            let mut v = values_for(mode, clamped);
            let mut m = ContractileElement::new();
            m.initialize(&mut v, 0.0, &mut log).unwrap();
            let r = crate::partials_check::check_me(&m, &v, &[0.1, 0.203], 1e-6, 1e-6, "CE")
                .unwrap();
            worst = worst.max(r.max_rel);
            measured.push(r);
        }
        eprintln!("contractile_element: max relative deviation from central differences {worst:e}");
        crate::partials_check::assert_pattern::<ContractileElement>(&measured);
    }

    #[test]
    fn table_is_consistent() {
        assert_eq!(
            fmi_export::xml::problems::<ContractileElement>(),
            Vec::<String>::new()
        );
    }

    #[test]
    fn defaults_are_the_rat_gastrocnemius_row() {
        let law = hill_physics::ce::AePdeLaw {
            f_ae_max: RAT_F_MAX,
            d_pde_max: D_PDE_MAX0,
            r_pde: R_PDE0,
        };
        assert!((law.hill_a() - 2.68).abs() < 1e-12);
        assert!((law.hill_b(0.0) - 0.042).abs() < 1e-12);
    }
}
