//! `pendulum`: the inverted pendulum S1 on the perturbed foot S2 of section 2.5 (Fig. 2,
//! docs/models/pendulum.md), with a direct torque port `tau` and two muscle force ports through the
//! constant moment arm `r_moment`. The physics is [`hill_physics::pendulum`]:
//!
//! J theta'' = m g h_COG sin(theta) + tau + r (F_flexor - F_extensor),  beta = theta - alpha(t),
//! l_MTC,ext = l_MTC0 + r beta, l_MTC,flex = l_MTC0 - r beta, v_MTC,ext = r beta_dot = -v_MTC,flex.
//!
//! Angles are rad, forward positive; a forward lean (beta > 0) stretches the extensor, whose pull
//! gives the restoring torque -r F_extensor. The inputs are held constant over a communication step
//! (or, with `interpolate_inputs`, interpolated linearly from the previous step's values);
//! the outputs depend on the state only (no direct feedthrough), except the MTC accelerations
//! `a_MTC_*` = -+r beta'', which need the forces acting now: without `interpolate_inputs` those are
//! the inputs as set (direct feedthrough), with it the values set before the last step (its end
//! values). When |theta| passes
//! `topple_angle` the step is completed and the FMU ends the simulation: fmi2DoStep returns
//! fmi2Discard with fmi2GetBooleanStatus(fmi2Terminated) = true ([`StepOutcome::Terminate`]); the
//! outputs at the end of that step (with `toppled` = true) can still be read.

use crate::finite;
use fmi_export::me::{MeEvent, MeIndicator, MeSpec, MeState};
use fmi_export::{Causality::*, FmuModel, Log, ModelError, StepOutcome, Values, VarDef};
use hill_physics::jacobian::Jacobian;
use hill_physics::pendulum::{Pendulum as Plant, PendulumInputs, PendulumParams, Perturbation};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

const INF: f64 = f64::INFINITY;
const DEG: f64 = PI / 180.0;
/// Largest `topple_angle`: one full turn. A swing without torque from theta_start stays within
/// (theta_start, 2 pi - theta_start), so this value switches the topple check off for it.
const TOPPLE_MAX: f64 = 2.0 * PI;

fmi_export::variables! {
    TAU = real("tau", Input, "N.m", 0.0, "Torque of the direct torque generator on S1 (forward positive), held over the step");
    F_FLEXOR = real("F_flexor", Input, "N", 0.0, "Flexor muscle force (pulling positive; the muscle model's serial damper can make it slightly negative at a slack tendon); torque +r_moment F_flexor");
    F_EXTENSOR = real("F_extensor", Input, "N", 0.0, "Extensor muscle force (pulling positive, see F_flexor); torque -r_moment F_extensor (restores a forward lean)");
    THETA = real("theta", Output, "rad", 0.0, "Absolute angle of S1 from the vertical (forward positive)").display("deg").depends(&[]);
    OMEGA = real("omega", Output, "rad/s", 0.0, "Angular velocity d theta/dt of S1").display("deg/s").depends(&[]);
    ALPHA = real("alpha", Output, "rad", 0.0, "Foot rotation alpha(t) of the prescribed perturbation").display("deg").depends(&[]);
    BETA = real("beta", Output, "rad", 0.0, "beta = theta - alpha: lean of S1 relative to the foot (the feedback signal of Fig. 4)").display("deg").depends(&[]);
    BETA_DOT = real("beta_dot", Output, "rad/s", 0.0, "d beta/dt = omega - d alpha/dt").display("deg/s").depends(&[]);
    L_MTC_FLEXOR = real("l_MTC_flexor", Output, "m", 0.0, "Flexor muscle-tendon length l_MTC0 - r_moment beta").display("mm").depends(&[]);
    V_MTC_FLEXOR = real("v_MTC_flexor", Output, "m/s", 0.0, "Flexor lengthening velocity -r_moment beta_dot").depends(&[]);
    L_MTC_EXTENSOR = real("l_MTC_extensor", Output, "m", 0.0, "Extensor muscle-tendon length l_MTC0 + r_moment beta").display("mm").depends(&[]);
    V_MTC_EXTENSOR = real("v_MTC_extensor", Output, "m/s", 0.0, "Extensor lengthening velocity r_moment beta_dot").depends(&[]);
    M = real("m", Parameter, "kg", 50.0, "Mass of S1 (section 2.5)").range(0.0, INF);
    J = real("J", Parameter, "kg.m2", 45.125, "Moment of inertia of S1 about the hinge (section 2.5)").range(0.0, INF);
    H_COG = real("h_COG", Parameter, "m", 0.95, "Hinge to centre of gravity of S1 (section 2.5)").range(0.0, INF);
    G = real("g", Parameter, "m/s2", 9.81, "Gravitational acceleration").range(0.0, INF);
    ALPHA_AMPLITUDE = real("alpha_amplitude", Parameter, "rad", DEG, "Amplitude A of the foot perturbation (paper: 1 deg)").range(-PI, PI).display("deg");
    R_MOMENT = real("r_moment", Parameter, "m", 0.05, "Moment arm of both muscles about the hinge (not in the paper)").range(0.0, INF);
    L_MTC0 = real("l_MTC0", Parameter, "m", 0.33, "Muscle-tendon length of both muscles at beta = 0 (not in the paper)").range(0.0, INF).display("mm");
    THETA_START = real("theta_start", Parameter, "rad", DEG, "theta at the start time (omega starts at 0); default 1 deg, so the default experiment shows the fall and the topple (the experiments set 0)").range(-PI, PI).display("deg");
    TOPPLE_ANGLE = real("topple_angle", Parameter, "rad", 30.0 * DEG, "|theta| beyond which S1 has toppled and the simulation ends (max 2 pi: never for a free swing)").range(0.0, TOPPLE_MAX).display("deg");
    A_MTC_FLEXOR = real("a_MTC_flexor", Output, "m/s2", 0.0, "Flexor MTC acceleration -r_moment beta'' now, for the forces acting now (with interpolate_inputs: those set before the last step; otherwise the inputs as set); connect to the muscle's a_MTC for a second-order hold of l_MTC").depends_linearly(&["tau", "F_flexor", "F_extensor"]);
    A_MTC_EXTENSOR = real("a_MTC_extensor", Output, "m/s2", 0.0, "Extensor MTC acceleration r_moment beta'' now (see a_MTC_flexor)").depends_linearly(&["tau", "F_flexor", "F_extensor"]);
    PERTURBATION = integer("perturbation", Parameter, 0, 0, 3, "Foot perturbation alpha(t): 0 none, 1 ramp A min(t, 1), 2 A sin(2 pi t), 3 A sin(0.2 pi t)");
    TOPPLED = boolean("toppled", Output, false, "|theta| > topple_angle (latched); the step that sets it ends the simulation (FMI 2.0: fmi2Discard and fmi2Terminated; FMI 3.0: terminateSimulation)").depends(&[]);
    INTERPOLATE_INPUTS = boolean("interpolate_inputs", Parameter, false, "false: inputs held over each step (zero-order hold); true: the inputs set before a step are taken as the values at its end and the torque moves linearly from the previous step's values (for a Gauss-Seidel master that steps the actuators first)");
    DER_OMEGA = real("der(omega)", Local, "rad/s2", 0.0, "Angular acceleration theta'' = (m g h_COG sin(theta) + tau + r_moment (F_flexor - F_extensor)) / J for the inputs acting now (the derivative of the Model Exchange state omega)");
}

/// The time of the ramp's kink: perturbation 1 is alpha = A min(t, 1).
const RAMP_END: f64 = 1.0;

/// The FMU's internal state: the plant (theta, omega, latched topple flag, integrator step).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Pendulum {
    plant: Plant,
    /// The inputs of the previous step (the start of the interpolation).
    prev: PendulumInputs,
    /// Model Exchange only: the time event at the ramp's kink (t = 1 s) has been handled. Until
    /// then the foot's rate at t = 1 s is the ramp's slope A (the left-hand limit, for the
    /// solver's stages that end exactly at the event); after it, 0 (co-simulation never reads it).
    ramp_passed: bool,
}

fn inputs(v: &Values) -> PendulumInputs {
    PendulumInputs {
        tau: v.real[TAU],
        f_flexor: v.real[F_FLEXOR],
        f_extensor: v.real[F_EXTENSOR],
    }
}

/// Parameters from the values; the checks the table ranges cannot express (strict positivity)
/// are done by [`PendulumParams::validate`] and here.
fn params(v: &Values) -> Result<PendulumParams, ModelError> {
    let r = &v.real;
    let perturbation =
        Perturbation::from_code(v.integer[PERTURBATION]).map_err(ModelError::Error)?;
    let p = PendulumParams {
        m: r[M],
        j: r[J],
        h_cog: r[H_COG],
        g: r[G],
        perturbation,
        alpha_amplitude: r[ALPHA_AMPLITUDE],
        r_moment: r[R_MOMENT],
        l_mtc0: r[L_MTC0],
        theta_start: r[THETA_START],
        topple_angle: r[TOPPLE_ANGLE],
        ..PendulumParams::default()
    };
    p.validate().map_err(ModelError::Error)?;
    if p.l_mtc0 <= 0.0 {
        return Err(ModelError::Error(format!(
            "l_MTC0 = {} m must be > 0",
            p.l_mtc0
        )));
    }
    Ok(p)
}

impl Pendulum {
    /// The inputs acting at the current communication point: with `interpolate_inputs` the values
    /// set before the last step are its end values, so those; otherwise the inputs as set.
    fn inputs_now(&self, v: &Values) -> PendulumInputs {
        if v.boolean[INTERPOLATE_INPUTS] {
            self.prev
        } else {
            inputs(v)
        }
    }

    fn write_outputs(&self, v: &mut Values, t: f64) -> Result<(), ModelError> {
        let o = self.plant.outputs(t);
        let u = self.inputs_now(v);
        let a = self.plant.p.r_moment * self.plant.beta_ddot(t, &u);
        let p = &self.plant.p;
        let theta_ddot = p.angular_acceleration(self.plant.s.theta, p.total_torque(&u));
        v.real[DER_OMEGA] = finite("der(omega)", theta_ddot)?;
        v.real[A_MTC_FLEXOR] = finite("a_MTC_flexor", -a)?;
        v.real[A_MTC_EXTENSOR] = finite("a_MTC_extensor", a)?;
        v.real[THETA] = finite("theta", o.theta)?;
        v.real[OMEGA] = finite("omega", o.omega)?;
        v.real[ALPHA] = finite("alpha", o.alpha)?;
        v.real[BETA] = finite("beta", o.beta)?;
        v.real[BETA_DOT] = finite("beta_dot", o.beta_dot)?;
        v.real[L_MTC_FLEXOR] = finite("l_MTC_flexor", o.l_mtc_flexor)?;
        v.real[V_MTC_FLEXOR] = finite("v_MTC_flexor", o.v_mtc_flexor)?;
        v.real[L_MTC_EXTENSOR] = finite("l_MTC_extensor", o.l_mtc_extensor)?;
        v.real[V_MTC_EXTENSOR] = finite("v_MTC_extensor", o.v_mtc_extensor)?;
        v.boolean[TOPPLED] = o.toppled;
        Ok(())
    }
}

/// The knowns of [`Pendulum::jacobian`]: the continuous states and the inputs.
pub const JACOBIAN_KNOWNS: [&str; 5] = ["theta", "omega", "tau", "F_flexor", "F_extensor"];
/// The unknowns of [`Pendulum::jacobian`]: the state derivatives (omega = der(theta),
/// der(omega)) and the Real outputs.
pub const JACOBIAN_UNKNOWNS: [&str; 12] = [
    "omega",
    "der(omega)",
    "theta",
    "alpha",
    "beta",
    "beta_dot",
    "l_MTC_flexor",
    "v_MTC_flexor",
    "l_MTC_extensor",
    "v_MTC_extensor",
    "a_MTC_flexor",
    "a_MTC_extensor",
];

/// The knowns of the accelerations (der(omega), a_MTC_*): theta and the three inputs.
const ACC: &[&str] = &["theta", "tau", "F_flexor", "F_extensor"];
/// The knowns of the InitialUnknowns' derivatives (Initialization Mode): the Real inputs. The
/// initial state is theta_start and omega = 0, which the inputs do not move.
pub const INITIAL_KNOWNS: [&str; 3] = ["tau", "F_flexor", "F_extensor"];

impl Pendulum {
    /// The Jacobian of the state derivatives and the Real outputs by the states and the inputs
    /// at the current state, from the analytic partials of the equation of
    /// motion (P3), (P4) ([`PendulumParams::angular_acceleration_partials`],
    /// [`PendulumParams::total_torque_partials`]) and the linear geometry (P6), (P7). With
    /// `interpolate_inputs` in co-simulation the accelerations follow the inputs of the last step,
    /// not those just set, so their partials by the inputs are 0 there; in Model Exchange
    /// (`model_exchange`) the inputs act as set.
    pub fn jacobian(&self, v: &Values, model_exchange: bool) -> Jacobian<12, 5> {
        let p = &self.plant.p;
        let (d_theta, d_torque) = p.angular_acceleration_partials(self.plant.s.theta);
        let inputs_act = model_exchange || !v.boolean[INTERPOLATE_INPUTS];
        let dt = p.total_torque_partials();
        // theta'' by (theta, omega, tau, F_flexor, F_extensor).
        let mut acc = [d_theta, 0.0, 0.0, 0.0, 0.0];
        if inputs_act {
            for k in 0..3 {
                acc[2 + k] = d_torque * dt[k];
            }
        }
        let r = p.r_moment;
        let unit = |k: usize| {
            let mut e = [0.0; 5];
            e[k] = 1.0;
            e
        };
        let scale = |x: [f64; 5], c: f64| x.map(|a| c * a);
        let mut j = Jacobian::zeros(JACOBIAN_UNKNOWNS, JACOBIAN_KNOWNS);
        // beta = theta - alpha(t), beta_dot = omega - alpha_dot(t), beta'' = theta'' - alpha''.
        let rows = [
            unit(1),
            acc,
            unit(0),
            [0.0; 5],
            unit(0),
            unit(1),
            scale(unit(0), -r),
            scale(unit(1), -r),
            scale(unit(0), r),
            scale(unit(1), r),
            scale(acc, -r),
            scale(acc, r),
        ];
        j.d = rows;
        j
    }
}

impl FmuModel for Pendulum {
    const MODEL_IDENTIFIER: &'static str = "pendulum";
    const DESCRIPTION: &'static str =
        "Inverted pendulum S1 on a perturbed foot S2 of Schmitt et al. 2013 (section 2.5, Fig. 2), with a torque port and two muscle ports";
    const VARIABLES: &'static [VarDef] = VARIABLES;
    /// From the default lean of 1 deg the pendulum topples at t = 1.276 s (theta = 30 deg).
    /// 2 ms: at most 1000 communication points, so `fmpy.simulate_fmu` steps at stepSize.
    const DEFAULT_STOP_TIME: f64 = 2.0;
    const DEFAULT_STEP_SIZE: f64 = 2e-3;
    const DOC_OUTPUTS: &'static [&'static str] = &["theta", "omega"];

    fn new() -> Self {
        Self {
            plant: Plant::default(),
            prev: PendulumInputs {
                tau: 0.0,
                f_flexor: 0.0,
                f_extensor: 0.0,
            },
            ramp_passed: false,
        }
    }

    fn initialize(
        &mut self,
        v: &mut Values,
        t0: f64,
        _log: &mut dyn Log,
    ) -> Result<(), ModelError> {
        self.plant = Plant::new(params(v)?).map_err(ModelError::Error)?;
        self.prev = inputs(v);
        self.ramp_passed = false;
        self.write_outputs(v, t0)
    }

    /// Without `interpolate_inputs` the accelerations follow the inputs as set (with it, no output
    /// depends on the inputs set since the last step).
    fn calculate(&mut self, v: &mut Values, t: f64, _log: &mut dyn Log) -> Result<(), ModelError> {
        if v.boolean[INTERPOLATE_INPUTS] {
            return Ok(());
        }
        inputs(v).validate().map_err(ModelError::Error)?;
        self.write_outputs(v, t)
    }

    /// A restored state's parameters, angle, velocity and last inputs.
    fn check_restored(&self) -> Result<(), String> {
        self.plant.p.validate()?;
        self.prev.validate()?;
        if !(self.plant.s.theta.is_finite() && self.plant.s.omega.is_finite()) {
            return Err(format!(
                "non-finite theta {} or omega {}",
                self.plant.s.theta, self.plant.s.omega
            ));
        }
        Ok(())
    }

    /// Model Exchange: the states theta and omega (their derivatives omega and der(omega), the
    /// equation of motion of section 2.5), and one event indicator, topple_angle - |theta|:
    /// the topple that ends the simulation at the end of a co-simulation step.
    const MODEL_EXCHANGE: Option<MeSpec> = Some(MeSpec {
        states: &[
            MeState {
                state: "theta",
                derivative: "omega",
                nominal: 1.0,
            },
            MeState {
                state: "omega",
                derivative: "der(omega)",
                nominal: 1.0,
            },
        ],
        event_indicators: &[MeIndicator {
            name: "z_topple",
            description: "Event indicator topple_angle - |theta|: negative once S1 has toppled",
        }],
        derivative_inputs: &["tau", "F_flexor", "F_extensor"],
    });

    /// The analytic partials of [`Pendulum::jacobian`].
    const PARTIALS: Option<fmi_export::Partials> = Some(fmi_export::Partials {
        unknowns: &[
            ("omega", &["omega"]),
            ("der(omega)", ACC),
            ("theta", &["theta"]),
            ("alpha", &[]),
            ("beta", &["theta"]),
            ("beta_dot", &["omega"]),
            ("l_MTC_flexor", &["theta"]),
            ("v_MTC_flexor", &["omega"]),
            ("l_MTC_extensor", &["theta"]),
            ("v_MTC_extensor", &["omega"]),
            ("a_MTC_flexor", ACC),
            ("a_MTC_extensor", ACC),
        ],
        knowns: &JACOBIAN_KNOWNS,
    });

    /// Initialization Mode: the InitialUnknowns by the inputs. The initial state does not move
    /// with them and the initialization takes them as set (also with `interpolate_inputs`), so
    /// these are the input columns of [`Pendulum::jacobian`] in its Model Exchange form.
    const INITIAL_PARTIALS: Option<fmi_export::Partials> = Some(fmi_export::Partials {
        unknowns: &[
            ("omega", &[]),
            ("der(omega)", &INITIAL_KNOWNS),
            ("theta", &[]),
            ("alpha", &[]),
            ("beta", &[]),
            ("beta_dot", &[]),
            ("l_MTC_flexor", &[]),
            ("v_MTC_flexor", &[]),
            ("l_MTC_extensor", &[]),
            ("v_MTC_extensor", &[]),
            ("a_MTC_flexor", &INITIAL_KNOWNS),
            ("a_MTC_extensor", &INITIAL_KNOWNS),
        ],
        knowns: &INITIAL_KNOWNS,
    });

    fn initial_partials(&self, v: &Values, _t: f64, d: &mut [f64]) -> Result<(), ModelError> {
        if let Some(spec) = Self::INITIAL_PARTIALS {
            crate::fill_partials(&self.jacobian(v, true), &spec, d);
        }
        Ok(())
    }

    /// Co-simulation with `interpolate_inputs`: the accelerations follow the inputs of the last
    /// step, so their partials by the inputs are 0 ([`Pendulum::jacobian`]).
    fn partials(
        &self,
        v: &Values,
        _t: f64,
        model_exchange: bool,
        d: &mut [f64],
    ) -> Result<(), ModelError> {
        let j = self.jacobian(v, model_exchange);
        if let Some(spec) = Self::PARTIALS {
            crate::fill_partials(&j, &spec, d);
        }
        Ok(())
    }

    fn me_get_states(&self, x: &mut [f64]) {
        if let [theta, omega] = x {
            *theta = self.plant.s.theta;
            *omega = self.plant.s.omega;
        }
    }

    fn me_set_states(&mut self, x: &[f64]) -> Result<(), ModelError> {
        if let [theta, omega] = x {
            self.plant.s.theta = *theta;
            self.plant.s.omega = *omega;
        }
        Ok(())
    }

    /// The inputs act as set (the importer's solver sees them as continuous): `interpolate_inputs`
    /// is a co-simulation matter, so the inputs of the interpolation are the current ones.
    fn me_evaluate(&mut self, v: &mut Values, t: f64, _log: &mut dyn Log) -> Result<(), ModelError> {
        let u = inputs(v);
        u.validate().map_err(ModelError::Error)?;
        self.prev = u;
        self.write_outputs(v, t)?;
        // Before the ramp's time event: the slope A up to and including t = 1 s.
        let p = &self.plant.p;
        if p.perturbation == Perturbation::Ramp && !self.ramp_passed && t == RAMP_END {
            let beta_dot = self.plant.s.omega - p.alpha_amplitude;
            v.real[BETA_DOT] = finite("beta_dot", beta_dot)?;
            v.real[V_MTC_EXTENSOR] = finite("v_MTC_extensor", p.r_moment * beta_dot)?;
            v.real[V_MTC_FLEXOR] = finite("v_MTC_flexor", -p.r_moment * beta_dot)?;
        }
        Ok(())
    }

    fn me_event_indicators(&self, _v: &Values, _t: f64, z: &mut [f64]) {
        if let [z] = z {
            *z = self.plant.p.topple_angle - self.plant.s.theta.abs();
        }
    }

    /// |theta| at or past topple_angle: `toppled` latches and the simulation ends, as after the
    /// co-simulation step that passes it. The ramp (perturbation 1, A min(t, 1)) has a kink at
    /// t = 1 s: until it is handled, nextEventTime = 1 s (a time event, so that the solver stops
    /// there instead of integrating across the kink); at it the foot's rate switches to 0.
    fn me_event_update(
        &mut self,
        v: &mut Values,
        t: f64,
        _log: &mut dyn Log,
    ) -> Result<MeEvent, ModelError> {
        let p = &self.plant.p;
        let ramp = p.perturbation == Perturbation::Ramp;
        if ramp && t >= RAMP_END && !self.ramp_passed {
            // The layer evaluates the outputs after the event: the rate from the right.
            self.ramp_passed = true;
        }
        let next_event_time = (ramp && !self.ramp_passed).then_some(RAMP_END);
        let p = &self.plant.p;
        if self.plant.s.toppled || self.plant.s.theta.abs() < p.topple_angle {
            return Ok(MeEvent {
                next_event_time,
                ..MeEvent::default()
            });
        }
        self.plant.s.toppled = true;
        v.boolean[TOPPLED] = true;
        Ok(MeEvent {
            terminate: Some(format!(
                "the pendulum toppled: theta = {:.4} deg ({} rad) reached topple_angle = {:.4} deg",
                self.plant.s.theta / DEG,
                self.plant.s.theta,
                p.topple_angle / DEG
            )),
            ..MeEvent::default()
        })
    }

    fn do_step(
        &mut self,
        v: &mut Values,
        t: f64,
        h: f64,
        _log: &mut dyn Log,
    ) -> Result<StepOutcome, ModelError> {
        let u = inputs(v);
        let u0 = if v.boolean[INTERPOLATE_INPUTS] {
            self.prev
        } else {
            u
        };
        self.plant
            .step_interpolated(&u0, &u, t, h)
            .map_err(|e| ModelError::Error(format!("pendulum step at t = {t} s: {e}")))?;
        self.prev = u;
        self.write_outputs(v, t + h)?;
        if v.boolean[TOPPLED] {
            let p = &self.plant.p;
            return Ok(StepOutcome::Terminate(format!(
                "the pendulum toppled: theta = {:.4} deg ({} rad) is past topple_angle = {:.4} deg",
                self.plant.s.theta / DEG,
                self.plant.s.theta,
                p.topple_angle / DEG
            )));
        }
        Ok(StepOutcome::Continue)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use fmi_export::NullLog as NoLog;

    fn start() -> Values {
        Values::start(VARIABLES)
    }

    fn real_value(v: &Values, name: &str) -> f64 {
        VARIABLES
            .iter()
            .find(|d| d.name == name && matches!(d.kind, fmi_export::Kind::Real { .. }))
            .map_or(f64::NAN, |d| v.real[d.index as usize])
    }

    /// The Jacobian against central finite differences of the Model Exchange evaluation (states
    /// set, inputs set, outputs read), step 1e-6 of each known, to 1e-6 relative.
    #[test]
    fn partials_pattern_is_the_declared_one() -> Result<(), ModelError> {
        let mut v = start();
        v.real[R_MOMENT] = 0.08;
        let mut m = Pendulum::new();
        m.initialize(&mut v, 0.0, &mut NoLog)?;
        v.real[TAU] = 3.0;
        v.real[F_FLEXOR] = 120.0;
        v.real[F_EXTENSOR] = 80.0;
        let mut measured = Vec::new();
        let mut worst = 0.0_f64;
        for x in [[0.1, -0.4], [-0.3, 1.2]] {
            let r = crate::partials_check::check_me(&m, &v, &x, 1e-6, 1e-6, "pendulum")?;
            worst = worst.max(r.max_rel);
            measured.push(r);
        }
        eprintln!("pendulum: max relative deviation from central differences {worst:e}");
        crate::partials_check::assert_pattern::<Pendulum>(&measured);
        Ok(())
    }

    /// Initialization Mode: the InitialUnknowns by the inputs against central differences
    /// between pendulums initialized anew with the input moved, with and without
    /// `interpolate_inputs`.
    #[test]
    fn initial_jacobian_matches_reinitializations() -> Result<(), ModelError> {
        for interpolate in [false, true] {
            let mut v = start();
            v.real[R_MOMENT] = 0.08;
            v.boolean[INTERPOLATE_INPUTS] = interpolate;
            v.real[TAU] = 3.0;
            v.real[F_FLEXOR] = 120.0;
            v.real[F_EXTENSOR] = 80.0;
            let context = format!("interpolate_inputs {interpolate}");
            let r = crate::partials_check::check_initial::<Pendulum>(&v, 1e-6, 1e-6, &context)?;
            eprintln!("pendulum, Initialization Mode ({context}): max relative deviation {r:e}");
        }
        Ok(())
    }

    #[test]
    fn jacobian_matches_central_differences() -> Result<(), ModelError> {
        let mut v = start();
        v.integer[PERTURBATION] = 2;
        v.real[R_MOMENT] = 0.08;
        let mut m = Pendulum::new();
        m.initialize(&mut v, 0.0, &mut NoLog)?;
        let t = 0.3;
        for (theta, omega) in [(0.1, -0.4), (-0.3, 1.2), (0.0, 0.0)] {
            v.real[TAU] = 3.0;
            v.real[F_FLEXOR] = 120.0;
            v.real[F_EXTENSOR] = 80.0;
            m.me_set_states(&[theta, omega])?;
            m.me_evaluate(&mut v, t, &mut NoLog)?;
            let jac = m.jacobian(&v, true);
            let known = |v: &mut Values, m: &mut Pendulum, k: usize, x: f64| -> Result<(), ModelError> {
                let mut s = [theta, omega];
                match k {
                    0 | 1 => s[k] = x,
                    2 => v.real[TAU] = x,
                    3 => v.real[F_FLEXOR] = x,
                    _ => v.real[F_EXTENSOR] = x,
                }
                m.me_set_states(&s)
            };
            let base = [theta, omega, 3.0, 120.0, 80.0];
            for (k, &b) in base.iter().enumerate() {
                let h = 1e-6 * b.abs().max(1.0);
                let eval = |x: f64| -> Result<Vec<f64>, ModelError> {
                    let mut w = v.clone();
                    let mut mm = m.clone();
                    known(&mut w, &mut mm, k, x)?;
                    mm.me_evaluate(&mut w, t, &mut NoLog)?;
                    Ok(JACOBIAN_UNKNOWNS.iter().map(|n| real_value(&w, n)).collect())
                };
                let (plus, minus) = (eval(b + h)?, eval(b - h)?);
                for (i, name) in JACOBIAN_UNKNOWNS.iter().enumerate() {
                    let fd = (plus[i] - minus[i]) / (2.0 * h);
                    let an = jac.d[i][k];
                    assert!(
                        (fd - an).abs() <= 1e-6 * fd.abs().max(an.abs()).max(1e-3),
                        "d {name} / d {}: analytic {an}, central difference {fd}",
                        JACOBIAN_KNOWNS[k]
                    );
                }
            }
        }
        Ok(())
    }

    #[test]
    fn table_is_consistent() {
        assert_eq!(
            fmi_export::xml::problems::<Pendulum>(),
            Vec::<String>::new()
        );
    }

    #[test]
    fn start_values_are_the_physics_defaults() -> Result<(), ModelError> {
        let p = params(&start())?;
        // The physics starts upright; the FMU's default experiment leans 1 deg.
        let d = PendulumParams {
            theta_start: DEG,
            ..PendulumParams::default()
        };
        assert_eq!(p, d);
        // Paper values (section 2.5) and the 1 deg / 30 deg defaults.
        assert_eq!((p.m, p.j, p.h_cog, p.g), (50.0, 45.125, 0.95, 9.81));
        assert!((p.alpha_amplitude - 1f64.to_radians()).abs() < 1e-17);
        assert!((p.topple_angle - 30f64.to_radians()).abs() < 1e-16);
        Ok(())
    }

    #[test]
    fn topple_ends_the_simulation_after_the_step() -> Result<(), ModelError> {
        let mut v = start();
        v.real[THETA_START] = 0.01;
        let mut m = Pendulum::new();
        m.initialize(&mut v, 0.0, &mut NoLog)?;
        let h = 1e-3;
        let mut n = 0;
        loop {
            let out = m.do_step(&mut v, n as f64 * h, h, &mut NoLog)?;
            n += 1;
            if let StepOutcome::Terminate(why) = out {
                assert!(why.contains("topple_angle = 30.0000 deg"), "{why}");
                break;
            }
            assert!(!v.boolean[TOPPLED] && n < 2000);
        }
        // The outputs are those at the end of the terminating step.
        assert!(v.boolean[TOPPLED] && v.real[THETA] > 30f64.to_radians());
        assert!((1300..1470).contains(&n), "{n}");
        Ok(())
    }

    /// a_MTC_* is the time derivative of v_MTC_* (central difference over two 1e-5 s steps), follows
    /// a set of the forces at once without `interpolate_inputs` (direct feedthrough), and with it
    /// keeps the forces of the last step until the next one.
    #[test]
    fn accelerations_are_the_derivative_of_the_velocities() -> Result<(), ModelError> {
        let mut v = start();
        v.real[THETA_START] = 0.02;
        v.real[R_MOMENT] = 0.08;
        v.integer[PERTURBATION] = 2;
        v.real[F_FLEXOR] = 900.0;
        v.real[F_EXTENSOR] = 1400.0;
        let mut m = Pendulum::new();
        m.initialize(&mut v, 0.0, &mut NoLog)?;
        let h = 1e-5;
        let mut prev_v = v.real[V_MTC_EXTENSOR];
        let mut prev_a = v.real[A_MTC_EXTENSOR];
        for n in 0..200 {
            m.do_step(&mut v, f64::from(n) * h, h, &mut NoLog)?;
            let fd = (v.real[V_MTC_EXTENSOR] - prev_v) / h;
            let mean = 0.5 * (prev_a + v.real[A_MTC_EXTENSOR]);
            assert!(
                (fd - mean).abs() < 1e-6 * mean.abs().max(1.0),
                "step {n}: {fd} vs {mean}"
            );
            assert_eq!(v.real[A_MTC_FLEXOR], -v.real[A_MTC_EXTENSOR]);
            prev_v = v.real[V_MTC_EXTENSOR];
            prev_a = v.real[A_MTC_EXTENSOR];
        }
        // Feedthrough: 100 N more extensor force is 8 N m more restoring torque.
        let a0 = v.real[A_MTC_EXTENSOR];
        v.real[F_EXTENSOR] += 100.0;
        m.calculate(&mut v, 200.0 * h, &mut NoLog)?;
        let want = -0.08 * 0.08 * 100.0 / 45.125;
        assert!(
            (v.real[A_MTC_EXTENSOR] - a0 - want).abs() < 1e-12,
            "{} vs {}",
            v.real[A_MTC_EXTENSOR] - a0,
            want
        );
        // With interpolate_inputs the forces set now act at the end of the next step.
        v.boolean[INTERPOLATE_INPUTS] = true;
        let a1 = v.real[A_MTC_EXTENSOR];
        v.real[F_EXTENSOR] += 100.0;
        m.calculate(&mut v, 200.0 * h, &mut NoLog)?;
        assert_eq!(v.real[A_MTC_EXTENSOR], a1);
        Ok(())
    }

    /// Model Exchange: the ramp's kink at t = 1 s is a time event (nextEventTime = 1 s until it
    /// is handled); at t = 1 s the rate is the slope A before the event and 0 after it. The
    /// other perturbations declare no time event.
    #[test]
    fn ramp_kink_is_a_model_exchange_time_event() -> Result<(), ModelError> {
        for code in 0..4 {
            let mut v = start();
            v.integer[PERTURBATION] = code;
            v.real[THETA_START] = 0.0;
            let mut m = Pendulum::new();
            m.initialize(&mut v, 0.0, &mut NoLog)?;
            let e = m.me_event_update(&mut v, 0.0, &mut NoLog)?;
            assert_eq!(e.next_event_time, (code == 1).then_some(1.0), "{code}");
        }
        let mut v = start();
        v.integer[PERTURBATION] = 1;
        v.real[THETA_START] = 0.0;
        let mut m = Pendulum::new();
        m.initialize(&mut v, 0.0, &mut NoLog)?;
        let a = v.real[ALPHA_AMPLITUDE];
        m.me_evaluate(&mut v, 1.0, &mut NoLog)?;
        assert_eq!(v.real[BETA_DOT], -a);
        assert_eq!(v.real[V_MTC_EXTENSOR], -v.real[R_MOMENT] * a);
        let e = m.me_event_update(&mut v, 1.0, &mut NoLog)?;
        assert_eq!(e, MeEvent::default());
        m.me_evaluate(&mut v, 1.0, &mut NoLog)?;
        assert_eq!(v.real[BETA_DOT], 0.0);
        Ok(())
    }

    #[test]
    fn bad_parameters_are_errors_at_initialization() {
        for (vr, x, needle) in [
            (M, 0.0, "m = 0"),
            (J, 0.0, "J = 0"),
            (L_MTC0, 0.0, "l_MTC0 = 0"),
            (TOPPLE_ANGLE, 0.0, "topple_angle = 0"),
        ] {
            let mut v = start();
            v.real[vr] = x;
            let e = Pendulum::new().initialize(&mut v, 0.0, &mut NoLog);
            assert!(
                matches!(&e, Err(ModelError::Error(m)) if m.contains(needle)),
                "{e:?}"
            );
        }
        let mut v = start();
        v.integer[PERTURBATION] = 7;
        let e = Pendulum::new().initialize(&mut v, 0.0, &mut NoLog);
        assert!(
            matches!(&e, Err(ModelError::Error(m)) if m.contains("perturbation = 7")),
            "{e:?}"
        );
    }

    #[test]
    fn postcard_round_trip_continues_bit_identically() -> Result<(), ModelError> {
        let mut v = start();
        v.real[THETA_START] = 0.02;
        v.integer[PERTURBATION] = 2;
        v.real[TAU] = -5.0;
        let mut a = Pendulum::new();
        a.initialize(&mut v, 0.0, &mut NoLog)?;
        let h = 1e-3;
        for n in 0..200 {
            a.do_step(&mut v, n as f64 * h, h, &mut NoLog)?;
        }
        let bytes = postcard::to_allocvec(&a).map_err(|e| ModelError::Error(e.to_string()))?;
        let mut b: Pendulum =
            postcard::from_bytes(&bytes).map_err(|e| ModelError::Error(e.to_string()))?;
        let mut w = v.clone();
        for n in 200..400 {
            a.do_step(&mut v, n as f64 * h, h, &mut NoLog)?;
            b.do_step(&mut w, n as f64 * h, h, &mut NoLog)?;
            assert_eq!(v, w);
        }
        assert_eq!(a.plant, b.plant);
        Ok(())
    }
}
