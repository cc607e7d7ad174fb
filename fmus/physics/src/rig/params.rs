//! The parameters of the motor-disc rig ([`RigParams`], with the documented hardware defaults)
//! and its seeded trial-to-trial variation: the PRNG ([`SplitMix64`]), the standard deviations
//! ([`Variation`]) and the values drawn for one trial ([`TrialDraw`]).

use crate::ce::AePdeLaw;
use serde::{Deserialize, Serialize};

/// SplitMix64 (Steele, Lea, Flood 2014): a small, fast, serializable PRNG for the seeded
/// trial-to-trial variation and the load-cell noise. Deterministic across platforms.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal by the Box-Muller transform (two uniforms per call, no cached value).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        (-2.0 * libm::log(u1)).sqrt() * libm::cos(std::f64::consts::TAU * u2)
    }
}

/// Standard deviations of the trial-to-trial variation, drawn once per trial from the seed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Variation {
    /// Relative error of the AE/PDE motor torque (torque constant, temperature), (1).
    pub torque_gain: f64,
    /// Relative spread of the disc friction (Coulomb and viscous) (1).
    pub friction: f64,
    /// Relative error of the load motor force (1).
    pub load_gain: f64,
    /// Offset of the load motor force (N).
    pub load_offset: f64,
    /// Load-cell offset (tare drift) between trials (N).
    pub cell_offset: f64,
}

impl Variation {
    /// No variation: the ideal trial.
    pub const NONE: Variation = Variation {
        torque_gain: 0.0,
        friction: 0.0,
        load_gain: 0.0,
        load_offset: 0.0,
        cell_offset: 0.0,
    };
}

/// All parameters of the rig.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RigParams {
    /// The AE/PDE law the controller runs (A.1), (A.2), (A.4).
    pub law: AePdeLaw,
    /// Disc radius r_disc (m): 0.05 (paper, section 2.3).
    pub r_disc: f64,
    /// Combined inertia of the two rotors and the disc about the disc axis (kg m^2).
    pub j_disc: f64,
    /// Torque limit of each of the AE and PDE motors (N m).
    pub t_max: f64,
    /// Viscous friction of the disc, in rope coordinates (N s/m).
    pub b_disc: f64,
    /// Coulomb friction of the disc, in rope coordinates (N).
    pub f_coulomb: f64,
    /// Velocity scale of the smoothed Coulomb friction f_c tanh(v / v_c) (m/s).
    pub v_coulomb: f64,
    /// SE spring stiffness k_SE (N/m): 2401 (paper).
    pub k_se: f64,
    /// Unstretched SE length l_SE0 (m).
    pub l_se0: f64,
    /// CE length y2 at the start, SE unstretched (m).
    pub l_ce_start: f64,
    /// Mass moved with the CE end after release: rope clamp, magnet anchor and the load motor's
    /// rotor and pulley reflected to the rope (kg). 0 = massless end.
    pub m_load: f64,
    /// Viscous damping of the load path to the frame (load motor bearings and its force loop,
    /// air, rope) (N s/m). Ignored with a massless end.
    pub c_load: f64,
    /// Radius of the load motor pulley that carries the y2 encoder (m).
    pub r_load: f64,
    /// Encoder pulses per revolution (5000, paper) times the quadrature factor (1, 2, 4) =
    /// counts per revolution. 0 = no quantization.
    pub counts_per_rev: f64,
    /// Sampling period of the real-time controller and the data acquisition (s): 1 ms (paper).
    pub dt_sample: f64,
    /// The controller's v_AE: backward difference of the y1 encoder over this many samples.
    pub n_diff_ctrl: usize,
    /// The reported v_CE and v_AE: least-squares slope over this many samples of y2 and y1.
    pub n_slope: usize,
    /// Load-cell noise, standard deviation per sample (N).
    pub sigma_cell: f64,
    /// Trial-to-trial variation.
    pub variation: Variation,
    /// Release time of the electromagnet t_QR (s): 3 s (paper).
    pub t_qr: f64,
    /// Seed of the trial-to-trial variation and of the noise.
    pub seed: u64,
    /// The theory check: no inertia, massless end, no friction, no quantization, no noise, no
    /// variation, continuous controller.
    pub ideal: bool,
}

impl RigParams {
    /// The hardware defaults. From the paper: r_disc 0.05 m, k_SE 2401 N/m, 5000 pulses/rev,
    /// 1 kHz, t_QR 3 s; the AE/PDE law is the rat gastrocnemius row of Table 1 (A 2.68 N,
    /// B 0.042 m/s, F_max 13.4 N, kappa_v = 0), which Fig. 3a compares with.
    ///
    /// Not in the paper (plausible values, all parameters):
    /// - `j_disc` 1.0e-3 kg m^2: two EC-max 40 class rotors (order 1e-5 kg m^2 each) and a steel
    ///   disc of 0.05 m radius and about 12 mm thickness (0.74 kg, 0.92e-3 kg m^2). That is
    ///   0.4 kg at the rope. It also keeps the 1 kHz velocity feedback d_PDE T / m_disc <= 0.96
    ///   (below 2, where a sampled damper on an inertia goes unstable).
    /// - `t_max` 1.0 N m per motor (short-time torque of an EC-max 40 class motor on a
    ///   DEC 70/10 class current controller). The steady PDE force |F_PDE| <= F_AE,max = 13.4 N
    ///   needs 0.67 N m, and Fig. 3a shows no saturation.
    /// - `f_coulomb` 0.08 N (about 2 mN m bearing and iron-loss friction per motor / r_disc),
    ///   `b_disc` 0.1 N s/m, `v_coulomb` 1 mm/s.
    /// - `m_load` 0.02 kg, `c_load` 2 N s/m: the load-mass mode on the SE spring
    ///   (sqrt(k_SE / m_load) = 346 rad/s, 55 Hz) is damped to zeta = 0.14 and settles in about
    ///   50 ms, long before t_eval - t_QR = 0.5 s.
    /// - `r_load` 0.05 m; `counts_per_rev` 20000 (5000 pulses x4 quadrature decoding), which
    ///   is 15.7 um of rope per count.
    /// - `n_diff_ctrl` 2 (2 ms backward difference), `n_slope` 20 (20 ms slope window).
    /// - `sigma_cell` 0.03 N (MLP-25 class cell, 111 N range, with amplifier and 16-bit ADC).
    /// - variation: torque gain 1 %, friction 20 %, load gain 1 %, load offset 0.02 N, load-cell
    ///   offset 0.02 N.
    /// - `l_se0` 0.1 m, `l_ce_start` 0.5 m (enough rope for 0.5 s of unloaded shortening at
    ///   v_max = 0.21 m/s).
    pub fn default_hardware() -> Self {
        Self {
            law: AePdeLaw::from_hill(2.68, 0.042, 13.4, 0.0),
            r_disc: 0.05,
            j_disc: 1.0e-3,
            t_max: 1.0,
            b_disc: 0.1,
            f_coulomb: 0.08,
            v_coulomb: 1e-3,
            k_se: 2401.0,
            l_se0: 0.1,
            l_ce_start: 0.5,
            m_load: 0.02,
            c_load: 2.0,
            r_load: 0.05,
            counts_per_rev: 20000.0,
            dt_sample: 1e-3,
            n_diff_ctrl: 2,
            n_slope: 20,
            sigma_cell: 0.03,
            variation: Variation {
                torque_gain: 0.01,
                friction: 0.2,
                load_gain: 0.01,
                load_offset: 0.02,
                cell_offset: 0.02,
            },
            t_qr: 3.0,
            seed: 1,
            ideal: false,
        }
    }

    /// The same rig with every imperfection off ([`RigParams::ideal`]).
    pub fn ideal() -> Self {
        Self {
            ideal: true,
            ..Self::default_hardware()
        }
    }

    /// Combined disc inertia at the rope, J / r_disc^2 (kg).
    pub fn m_disc(&self) -> f64 {
        self.j_disc / (self.r_disc * self.r_disc)
    }

    /// Check the parameters; the message names the parameter and its value.
    pub fn validate(&self) -> Result<(), String> {
        let pos = |name: &str, x: f64| {
            if x > 0.0 && x.is_finite() {
                Ok(())
            } else {
                Err(format!("{name} = {x} must be > 0"))
            }
        };
        let nonneg = |name: &str, x: f64| {
            if x >= 0.0 && x.is_finite() {
                Ok(())
            } else {
                Err(format!("{name} = {x} must be >= 0"))
            }
        };
        pos("F_AE_max", self.law.f_ae_max)?;
        pos("D_PDE_max", self.law.d_pde_max)?;
        if !(self.law.r_pde > 0.0 && self.law.r_pde < 1.0) {
            return Err(format!("R_PDE = {} must lie in (0, 1)", self.law.r_pde));
        }
        pos("r_disc", self.r_disc)?;
        pos("J_disc", self.j_disc)?;
        pos("T_max", self.t_max)?;
        nonneg("b_disc", self.b_disc)?;
        nonneg("f_coulomb", self.f_coulomb)?;
        pos("v_coulomb", self.v_coulomb)?;
        pos("k_SE", self.k_se)?;
        pos("l_SE0", self.l_se0)?;
        if self.l_ce_start <= self.l_se0 || !self.l_ce_start.is_finite() {
            return Err(format!(
                "l_CE_start = {} must exceed l_SE0 = {}",
                self.l_ce_start, self.l_se0
            ));
        }
        nonneg("m_load", self.m_load)?;
        nonneg("c_load", self.c_load)?;
        pos("r_load", self.r_load)?;
        nonneg("encoder counts per revolution", self.counts_per_rev)?;
        pos("dt_sample", self.dt_sample)?;
        if self.n_diff_ctrl == 0 || self.n_slope < 2 {
            return Err(format!(
                "n_diff_ctrl = {} must be >= 1 and n_slope = {} >= 2",
                self.n_diff_ctrl, self.n_slope
            ));
        }
        nonneg("sigma_cell", self.sigma_cell)?;
        let v = &self.variation;
        for (name, x) in [
            ("sigma_torque_gain", v.torque_gain),
            ("sigma_friction", v.friction),
            ("sigma_load_gain", v.load_gain),
            ("sigma_load_offset", v.load_offset),
            ("sigma_cell_offset", v.cell_offset),
        ] {
            nonneg(name, x)?;
        }
        if self.t_qr.is_nan() {
            return Err("t_QR = NaN".into());
        }
        Ok(())
    }
}

/// The values of one trial's variation, drawn from the seed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrialDraw {
    /// Relative torque error e_T of the AE/PDE motors.
    pub torque_gain: f64,
    /// Friction factor (>= 0) applied to f_coulomb and b_disc.
    pub friction_factor: f64,
    /// Relative load-force error e_L.
    pub load_gain: f64,
    /// Load-force offset d_L (N).
    pub load_offset: f64,
    /// Load-cell offset (N).
    pub cell_offset: f64,
    /// Encoder phases (fraction of a count) at the start, y1 and y2.
    pub phase1: f64,
    /// Encoder phase of y2 at the start (fraction of a count).
    pub phase2: f64,
}

impl TrialDraw {
    pub(super) const NONE: TrialDraw = TrialDraw {
        torque_gain: 0.0,
        friction_factor: 1.0,
        load_gain: 0.0,
        load_offset: 0.0,
        cell_offset: 0.0,
        phase1: 0.0,
        phase2: 0.0,
    };

    pub(super) fn draw(v: &Variation, rng: &mut SplitMix64) -> Self {
        // Fixed order of draws: the same seed gives the same trial.
        let torque_gain = v.torque_gain * rng.normal();
        let friction_factor = (1.0 + v.friction * rng.normal()).max(0.0);
        let load_gain = v.load_gain * rng.normal();
        let load_offset = v.load_offset * rng.normal();
        let cell_offset = v.cell_offset * rng.normal();
        let phase1 = rng.uniform();
        let phase2 = rng.uniform();
        Self {
            torque_gain,
            friction_factor,
            load_gain,
            load_offset,
            cell_offset,
            phase1,
            phase2,
        }
    }
}
