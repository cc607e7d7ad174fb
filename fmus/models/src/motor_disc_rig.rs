//! `motor_disc_rig`: the artificial-muscle hardware of section 2.3 (Fig. 1b; docs/models/motor_disc_rig.md) with
//! its 1 kHz real-time AE/PDE controller inside (physics in [`hill_physics::rig`]).
//!
//! Why the controller is inside the FMU and not a second FMU: on the real rig the law (A.1),
//! (A.2), (A.4) ran on its own real-time target (Simulink Real-Time Windows Target) at 1 kHz on
//! its own sampled encoder and load-cell signals, with a zero-order hold of the torque command.
//! That sampling, the differencing of the encoder and the hold are properties of the hardware
//! that shape Fig. 3a. Outside the FMU they would be tied to the importer's communication step
//! (any size here) and add a step of coupling delay that the rig did not have. The law itself is
//! not copied: the controller calls `AePdeLaw::commanded_force` of `hill_physics::ce`, the same
//! code the `contractile_element` FMU uses.
//!
//! Inputs: `activation` (sampled at 1 kHz), `F_ext` (the load motor's set force, acting after the
//! release at `t_QR`). Measured outputs are the values of the last sample (held between samples).

use crate::finite;
use fmi_export::{Causality::*, FmuModel, Log, ModelError, StepOutcome, Values, VarDef};
use hill_physics::ce::AePdeLaw;
use hill_physics::rig::{Rig, RigInputs, RigParams, Variation};
use serde::{Deserialize, Serialize};

// Rat gastrocnemius (Table 1) with kappa_v = 0 through the inverse of (A.6), as contractile_element.
const RAT_A: f64 = 2.68;
const RAT_B: f64 = 0.042;
const RAT_F_MAX: f64 = 13.4;
const R_PDE0: f64 = RAT_A / (RAT_A + RAT_F_MAX);
const D_PDE_MAX0: f64 = RAT_F_MAX / ((1.0 - R_PDE0) * RAT_B);

const INF: f64 = f64::INFINITY;

fmi_export::variables! {
    ACTIVATION = real("activation", Input, "1", 1.0, "AE activation q in [0, 1], sampled by the 1 kHz controller; F_AE = q F_AE_max (A.4)").range(0.0, 1.0);
    F_EXT = real("F_ext", Input, "N", 5.0, "Set force of the load motor on the CE end after the release at t_QR (pulls the CE longer)").range(0.0, INF);
    Y1 = real("y1", Output, "m", 0.0, "AE/PDE length y1 = l_AE as the disc encoder reads it (quantized, last sample)").discrete().display("mm").depends(&[]);
    Y2 = real("y2", Output, "m", 0.0, "CE length y2 = l_CE as the load-motor encoder reads it (quantized, last sample)").discrete().display("mm").depends(&[]);
    L_AE = real("l_AE", Output, "m", 0.0, "True AE/PDE length (plant state)").display("mm").depends(&[]);
    L_CE = real("l_CE", Output, "m", 0.0, "True CE length (plant state)").display("mm").depends(&[]);
    V_CE = real("v_CE", Output, "m/s", 0.0, "CE velocity as the rig measures it: least-squares slope of the y2 encoder over the last n_slope samples (negative = shortening)").discrete().depends(&[]);
    V_AE = real("v_AE", Output, "m/s", 0.0, "AE velocity: least-squares slope of the y1 encoder over the last n_slope samples").discrete().depends(&[]);
    V_CE_TRUE = real("v_CE_true", Output, "m/s", 0.0, "True CE end velocity (plant state)").depends(&[]);
    F_CE = real("F_CE", Output, "N", 0.0, "CE force as the load cell in the rope reads it (offset and noise included, last sample)").discrete().depends(&[]);
    F_SE = real("F_SE", Output, "N", 0.0, "True rope tension k_SE max(0, l_CE - l_AE - l_SE0)").depends(&[]);
    F_CMD = real("F_cmd", Output, "N", 0.0, "Commanded rope force F_AE + F_PDE = (T_AE + T_PDE) / r_disc, eq. (4), after the torque limit").discrete().depends(&[]);
    F_AE_CMD = real("F_AE_cmd", Output, "N", 0.0, "Commanded AE force q F_AE_max (A.4), after the torque limit").discrete().depends(&[]);
    F_PDE_CMD = real("F_PDE_cmd", Output, "N", 0.0, "Commanded PDE force d_PDE(F_CE) v_AE (A.1), (A.2) on the measured signals, after the torque limit").discrete().depends(&[]);
    T_AE = real("T_AE", Output, "N.m", 0.0, "AE motor torque command (limited to +-T_max)").discrete().depends(&[]);
    T_PDE = real("T_PDE", Output, "N.m", 0.0, "PDE motor torque command (limited to +-T_max)").discrete().depends(&[]);
    F_AE_MAX = real("F_AE_max", Parameter, "N", RAT_F_MAX, "Maximum AE force F_AE,max of the law (rat gastrocnemius, Table 1)").range(0.0, INF);
    D_PDE_MAX = real("D_PDE_max", Parameter, "N.s/m", D_PDE_MAX0, "Maximum PDE damping D_PDE,max (A.2), from (A.6) with B = 0.042 m/s").range(0.0, INF);
    R_PDE = real("R_PDE", Parameter, "1", R_PDE0, "Force-independent fraction R_PDE of the PDE damping (A.2), from (A.6) with A = 2.68 N").range(0.0, 1.0);
    R_DISC = real("r_disc", Parameter, "m", 0.05, "Disc radius r_disc (paper, section 2.3)").range(0.0, INF);
    J_DISC = real("J_disc", Parameter, "kg.m2", 1.0e-3, "Combined inertia of the two rotors and the disc (not in the paper: two EC-max 40 class rotors and a steel disc of 12 mm)").range(0.0, INF);
    T_MAX = real("T_max", Parameter, "N.m", 1.0, "Torque limit of each motor (not in the paper: short-time torque of an EC-max 40 class motor)").range(0.0, INF);
    B_DISC = real("b_disc", Parameter, "N.s/m", 0.1, "Viscous friction of the disc at the rope (not in the paper)").range(0.0, INF);
    F_COULOMB = real("f_coulomb", Parameter, "N", 0.08, "Coulomb friction of the disc at the rope, f tanh(v / v_coulomb) (not in the paper: about 2 mN.m per motor)").range(0.0, INF);
    V_COULOMB = real("v_coulomb", Parameter, "m/s", 1e-3, "Velocity scale of the smoothed Coulomb friction").range(0.0, INF);
    K_SE = real("k_SE", Parameter, "N/m", 2401.0, "SE spring stiffness (paper)").range(0.0, INF);
    L_SE0 = real("l_SE0", Parameter, "m", 0.1, "Unstretched SE length").range(0.0, INF);
    L_CE_START = real("l_CE_start", Parameter, "m", 0.5, "CE length at the start, SE unstretched").range(0.0, INF);
    M_LOAD = real("m_load", Parameter, "kg", 0.02, "Mass moved with the CE end after release (clamp, magnet anchor, load-motor rotor and pulley at the rope); 0 = massless end").range(0.0, INF);
    C_LOAD = real("c_load", Parameter, "N.s/m", 2.0, "Viscous damping of the load path to the frame (load motor, rope); ignored with a massless end").range(0.0, INF);
    R_LOAD = real("r_load", Parameter, "m", 0.05, "Pulley radius of the load motor that carries the y2 encoder (not in the paper)").range(0.0, INF);
    DT_SAMPLE = real("dt_sample", Parameter, "s", 1e-3, "Sampling period of the controller and the data acquisition (paper: 1 kHz)").range(0.0, INF).display("ms");
    SIGMA_CELL = real("sigma_cell", Parameter, "N", 0.03, "Load-cell noise, standard deviation per sample (not in the paper)").range(0.0, INF);
    SIGMA_TORQUE_GAIN = real("sigma_torque_gain", Parameter, "1", 0.01, "Trial-to-trial relative error of the AE/PDE motor torque").range(0.0, INF);
    SIGMA_FRICTION = real("sigma_friction", Parameter, "1", 0.2, "Trial-to-trial relative spread of the disc friction").range(0.0, INF);
    SIGMA_LOAD_GAIN = real("sigma_load_gain", Parameter, "1", 0.01, "Trial-to-trial relative error of the load motor force").range(0.0, INF);
    SIGMA_LOAD_OFFSET = real("sigma_load_offset", Parameter, "N", 0.02, "Trial-to-trial offset of the load motor force").range(0.0, INF);
    SIGMA_CELL_OFFSET = real("sigma_cell_offset", Parameter, "N", 0.02, "Trial-to-trial load-cell offset (tare drift)").range(0.0, INF);
    T_QR = real("t_QR", Parameter, "s", 3.0, "Release time of the electromagnet (paper: 3 s); must not lie before the start time");
    ENCODER_PPR = integer("encoder_ppr", Parameter, 5000, 0, 1_000_000, "Encoder pulses per revolution (paper: 5000); 0 = no quantization");
    QUADRATURE = integer("quadrature", Parameter, 4, 1, 4, "Quadrature decoding factor (counts per pulse: 1, 2 or 4)");
    N_DIFF_CTRL = integer("n_diff_ctrl", Parameter, 2, 1, 1000, "The controller's v_AE: backward difference of y1 over this many samples");
    N_SLOPE = integer("n_slope", Parameter, 20, 2, 100_000, "Samples in the least-squares slope that gives the reported v_CE and v_AE");
    SEED = integer("seed", Parameter, 1, i32::MIN, i32::MAX, "Seed of the trial-to-trial variation and of the load-cell noise (SplitMix64)");
    SATURATED_SAMPLES = integer("saturated_samples", Output, 0, 0, i32::MAX, "Number of samples so far at which a torque command was limited to T_max").depends(&[]);
    IDEAL = boolean("ideal", Parameter, false, "Theory check: no inertia, massless end, no friction, no quantization, no noise, no variation");
    SATURATED = boolean("saturated", Output, false, "A torque command was limited to T_max at the last sample").depends(&[]);
    RELEASED = boolean("released", Output, false, "The electromagnet has released the CE end").depends(&[]);
}

/// Upper bound on controller samples in one fmi2DoStep (1e4 s of rig time at 1 kHz).
const MAX_SAMPLES_PER_STEP: f64 = 1e7;

/// The FMU's internal state: the rig and whether the saturation warning was logged.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MotorDiscRig {
    rig: Rig,
    warned_saturation: bool,
    released_logged: bool,
}

fn inputs(v: &Values) -> RigInputs {
    RigInputs {
        q: v.real[ACTIVATION],
        f_ext: v.real[F_EXT],
    }
}

/// Parameters from the values (the rig's own validation names the parameter and value).
pub fn params(v: &Values) -> Result<RigParams, ModelError> {
    let r = &v.real;
    let i = &v.integer;
    if ![1, 2, 4].contains(&i[QUADRATURE]) {
        return Err(ModelError::Error(format!(
            "quadrature = {} is not 1, 2 or 4",
            i[QUADRATURE]
        )));
    }
    let p = RigParams {
        law: AePdeLaw {
            f_ae_max: r[F_AE_MAX],
            d_pde_max: r[D_PDE_MAX],
            r_pde: r[R_PDE],
        },
        r_disc: r[R_DISC],
        j_disc: r[J_DISC],
        t_max: r[T_MAX],
        b_disc: r[B_DISC],
        f_coulomb: r[F_COULOMB],
        v_coulomb: r[V_COULOMB],
        k_se: r[K_SE],
        l_se0: r[L_SE0],
        l_ce_start: r[L_CE_START],
        m_load: r[M_LOAD],
        c_load: r[C_LOAD],
        r_load: r[R_LOAD],
        counts_per_rev: f64::from(i[ENCODER_PPR]) * f64::from(i[QUADRATURE]),
        dt_sample: r[DT_SAMPLE],
        n_diff_ctrl: i[N_DIFF_CTRL].max(1) as usize,
        n_slope: i[N_SLOPE].max(2) as usize,
        sigma_cell: r[SIGMA_CELL],
        variation: Variation {
            torque_gain: r[SIGMA_TORQUE_GAIN],
            friction: r[SIGMA_FRICTION],
            load_gain: r[SIGMA_LOAD_GAIN],
            load_offset: r[SIGMA_LOAD_OFFSET],
            cell_offset: r[SIGMA_CELL_OFFSET],
        },
        t_qr: r[T_QR],
        // The Integer seed's bits (negative seeds are distinct seeds too).
        seed: u64::from(i[SEED] as u32),
        ideal: v.boolean[IDEAL],
    };
    p.validate().map_err(ModelError::Error)?;
    Ok(p)
}

impl MotorDiscRig {
    fn write_outputs(&self, v: &mut Values) -> Result<(), ModelError> {
        let s = &self.rig.s;
        let rig = &self.rig;
        v.real[Y1] = finite("y1", s.y1)?;
        v.real[Y2] = finite("y2", s.y2)?;
        v.real[L_AE] = finite("l_AE", rig.l_ae())?;
        v.real[L_CE] = finite("l_CE", rig.l_ce())?;
        v.real[V_CE] = finite("v_CE", s.v_ce)?;
        v.real[V_AE] = finite("v_AE", s.v_ae)?;
        v.real[V_CE_TRUE] = finite("v_CE_true", rig.v_ce_true())?;
        v.real[F_CE] = finite("F_CE", s.f_ce)?;
        v.real[F_SE] = finite("F_SE", rig.f_se())?;
        v.real[F_CMD] = finite("F_cmd", s.f_cmd)?;
        v.real[F_AE_CMD] = finite("F_AE_cmd", s.f_ae_cmd)?;
        v.real[F_PDE_CMD] = finite("F_PDE_cmd", s.f_pde_cmd)?;
        v.real[T_AE] = finite("T_AE", s.t_ae)?;
        v.real[T_PDE] = finite("T_PDE", s.t_pde)?;
        v.integer[SATURATED_SAMPLES] = i32::try_from(rig.saturated_samples).unwrap_or(i32::MAX);
        v.boolean[SATURATED] = s.saturated;
        v.boolean[RELEASED] = rig.released;
        Ok(())
    }

    /// Log the first torque saturation as a warning (once per instance), and the release.
    fn report(&mut self, log: &mut dyn Log) {
        if self.rig.saturated_samples > 0 && !self.warned_saturation {
            self.warned_saturation = true;
            let s = &self.rig.s;
            log.warning(&format!(
                "torque command beyond T_max = {} N.m at t = {} s (T_AE = {} N.m, T_PDE = {} N.m after limiting): \
                 the torque is saturated at +-T_max (logged once; see the outputs saturated and saturated_samples)",
                self.rig.p.t_max, s.t, s.t_ae, s.t_pde
            ));
        }
        if self.rig.released && !self.released_logged {
            self.released_logged = true;
            if log.enabled(fmi_export::Category::Events) {
                log.event(&format!(
                    "electromagnet released the CE end at t_QR = {} s",
                    self.rig.p.t_qr
                ));
            }
        }
    }
}

impl FmuModel for MotorDiscRig {
    const MODEL_IDENTIFIER: &'static str = "motor_disc_rig";
    const DESCRIPTION: &'static str =
        "Motor-disc rig of Schmitt et al. 2013 (section 2.3, Fig. 1b): AE and PDE motors on one disc, SE spring, electromagnet, load motor, encoders, load cell, with its 1 kHz AE/PDE controller";
    const VARIABLES: &'static [VarDef] = VARIABLES;
    /// The controller's first sample at the start time reads the activation (and, with t_QR at the
    /// start time, the load force).
    const INITIAL_STATE_INPUTS: &'static [&'static str] = &["activation", "F_ext"];
    /// The quick release of E3 (section 2.3): held until t_QR = 3 s at the default activation 1,
    /// released onto the default F_ext = 5 N, read at 3.5 s. 5 ms communication steps (the
    /// controller samples at 1 kHz inside them): at most 1000 points, so `fmpy.simulate_fmu`
    /// steps at stepSize.
    const DEFAULT_STOP_TIME: f64 = 3.5;
    const DEFAULT_STEP_SIZE: f64 = 5e-3;
    const DOC_OUTPUTS: &'static [&'static str] = &["F_CE", "v_CE", "l_CE"];

    fn new() -> Self {
        let rig = Rig::new_unchecked(
            RigParams::default_hardware(),
            0.0,
            &RigInputs { q: 0.0, f_ext: 0.0 },
        );
        Self {
            rig,
            warned_saturation: false,
            released_logged: false,
        }
    }

    fn initialize(&mut self, v: &mut Values, t0: f64, log: &mut dyn Log) -> Result<(), ModelError> {
        let p = params(v)?;
        self.rig = Rig::new(p, t0, &inputs(v)).map_err(ModelError::Error)?;
        self.warned_saturation = false;
        self.released_logged = false;
        self.report(log);
        self.write_outputs(v)
    }

    /// A restored state's parameters, times, plant state and sample clock.
    fn check_restored(&self) -> Result<(), String> {
        self.rig.check_consistent()
    }

    fn do_step(
        &mut self,
        v: &mut Values,
        t: f64,
        h: f64,
        log: &mut dyn Log,
    ) -> Result<StepOutcome, ModelError> {
        // The step takes one controller sample per dt_sample: refuse a step that would need an
        // unbounded number of them (h = 1e300 s, dt_sample = 1e-300 s, or a time so large that
        // the sample times t0 + k dt_sample are no longer distinct doubles) instead of running on.
        let dt = self.rig.p.dt_sample;
        let samples = h / dt;
        if samples.is_nan() || samples > MAX_SAMPLES_PER_STEP {
            return Err(ModelError::Error(format!(
                "communicationStepSize h = {h} s needs {samples:e} controller samples of dt_sample = {dt} s; at most {MAX_SAMPLES_PER_STEP:e} per step"
            )));
        }
        let resolution = (t.abs() + h) * f64::EPSILON;
        if resolution > 1e-3 * dt {
            return Err(ModelError::Error(format!(
                "at t = {t} s the time resolution {resolution:e} s is too coarse for the controller clock dt_sample = {dt} s"
            )));
        }
        let u = inputs(v);
        self.rig
            .step(&u, h, &hill_physics::rig::TOLERANCE)
            .map_err(|e| ModelError::Error(format!("integration of the rig failed: {e}")))?;
        self.report(log);
        self.write_outputs(v)?;
        Ok(StepOutcome::Continue)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_consistent() {
        assert_eq!(
            fmi_export::xml::problems::<MotorDiscRig>(),
            Vec::<String>::new()
        );
    }

    #[test]
    fn table_defaults_are_the_physics_defaults() {
        let v = Values::start(VARIABLES);
        let p = params(&v).unwrap_or_else(|e| panic!("{e:?}"));
        let d = RigParams::default_hardware();
        assert_eq!(p, RigParams { law: p.law, ..d });
        assert!((p.law.hill_a() - 2.68).abs() < 1e-12);
        assert!((p.law.hill_b(0.0) - 0.042).abs() < 1e-12);
        assert!((p.law.f_ae_max - d.law.f_ae_max).abs() < 1e-12);
        assert!((p.law.d_pde_max - d.law.d_pde_max).abs() < 1e-9);
        assert!((p.law.r_pde - d.law.r_pde).abs() < 1e-15);
        assert!(Rig::new(d, 0.0, &RigInputs { q: 0.0, f_ext: 0.0 }).is_ok());
    }
}
