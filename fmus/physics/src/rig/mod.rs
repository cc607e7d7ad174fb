//! The motor-disc rig of section 2.3 (Fig. 1b): the artificial muscle
//! hardware whose AE and PDE are two electric motors on one disc.
//!
//! Plant: the AE and PDE motors (Maxon EC-max 40 class) drive one disc of radius r_disc = 0.05 m
//! that coils a steel rope. The rope runs through the SE spring (k_SE = 2401 N/m) to the CE end,
//! which an electromagnet holds until t_QR; after the release a load motor pulls the CE end with
//! the set external force F_ext, through the load mass `m_load`. Coordinates follow Fig. 1a:
//! y1 = l_AE (the rope point on the disc, shortening = winding), y2 = l_CE (the CE end), with
//! l_SE = y2 - y1 and the rope tension F_SE = k_SE max(0, l_SE - l_SE0) (a rope cannot push).
//!
//! Equations of motion between two samples (the motor command is held, zero-order hold):
//! - disc, in rope coordinates, m_disc = J / r_disc^2:
//!   m_disc y1'' = F_SE - F_motor - b_disc y1' - f_coulomb tanh(y1' / v_coulomb),
//!   F_motor = (1 + e_T)(T_AE + T_PDE) / r_disc (eq. (4) of the paper, with a torque-gain error);
//! - CE end while held: y2 = const; after release with `m_load` > 0:
//!   m_load y2'' = F_load - F_SE - c_load y2', F_load = max(0, (1 + e_L) F_ext + d_L);
//!   with `m_load` = 0 the end is massless: F_SE = F_load at once (y2 = y1 + l_SE0 + F_load/k_SE).
//!
//! Controller: the law (A.1), (A.2), (A.4) is
//! [`AePdeLaw::commanded_force`](crate::ce::AePdeLaw::commanded_force) (written once, in
//! [`crate::ce`], shared with the theoretical CE). It runs at 1 kHz on the sampled signals, as the
//! paper's Simulink Real-Time Windows Target did: at each sample t_k the encoders (quantized y1,
//! y2) and the load cell (with offset and noise) are read, v_AE is the backward difference of the
//! y1 encoder over `n_diff_ctrl` samples, F_cmd = commanded_force(q, F_CE measured, v_AE measured)
//! is split into T_AE = r F_AE and T_PDE = r F_PDE, each torque is limited to +-`t_max`, and the
//! torques are held until t_(k+1). The rig's reported v_CE is the least-squares slope of the y2
//! encoder over the last `n_slope` samples (as one would differentiate the recorded y2(t)).
//!
//! `ideal`: the theory check. No inertia (the disc moves so that the motor force equals the rope
//! force, i.e. commanded_force(q, F_SE, v) = F_SE solved for v; the law is affine in v), a
//! massless CE end, no friction, exact continuous signals, no noise, no trial variation. The
//! ideal rig is then the spring-mode CE of [`crate::ce`].
//!
//! Values the paper does not give are fields of [`RigParams`] with the documented defaults of
//! [`RigParams::default_hardware`].
//!
//! Integration: between two samples the plant is solved exactly where it is linear ([`exact`]:
//! the friction saturated, the rope taut), else with error-controlled Dormand-Prince substeps at
//! [`TOLERANCE`].
//!
//! Modules: [`params`] (the parameters and the trial-to-trial variation), [`exact`] (the exact
//! step of the linear regimes); this module holds the
//! rig itself, its plant and its sampled controller.

pub mod exact;
pub mod params;

pub use params::{RigParams, SplitMix64, TrialDraw, Variation};

use crate::ode::{self, OdeError, Tolerance};
use serde::{Deserialize, Serialize};

/// Inputs of the rig, held over a step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RigInputs {
    /// AE activation q in [0, 1] (sampled by the controller).
    pub q: f64,
    /// Set external force of the load motor after release (N, >= 0; pulls the CE longer).
    pub f_ext: f64,
}

/// What the data acquisition and the controller hold after the last sample.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Sample {
    /// Time of the sample (s).
    pub t: f64,
    /// Encoder readings (m): y1 = l_AE, y2 = l_CE.
    pub y1: f64,
    /// Encoder reading y2 = l_CE (m).
    pub y2: f64,
    /// Load cell (N).
    pub f_ce: f64,
    /// Controller's v_AE (backward difference over n_diff_ctrl samples) (m/s).
    pub v_ae_ctrl: f64,
    /// Least-squares slopes over n_slope samples of y1 and y2 (m/s): the reported v_AE, v_CE.
    pub v_ae: f64,
    /// The reported v_CE (m/s), the slope of y2.
    pub v_ce: f64,
    /// Commanded forces after the torque limit (N): F_AE, F_PDE and their sum F_cmd.
    pub f_ae_cmd: f64,
    /// Commanded F_PDE (N).
    pub f_pde_cmd: f64,
    /// Commanded F_cmd = F_AE + F_PDE (N).
    pub f_cmd: f64,
    /// Commanded motor torques after the torque limit (N m).
    pub t_ae: f64,
    /// Commanded PDE motor torque (N m).
    pub t_pde: f64,
    /// Whether a torque hit the limit at this sample.
    pub saturated: bool,
}

/// The rig with its plant and controller state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rig {
    /// The parameters.
    pub p: RigParams,
    /// The values of this trial's variation.
    pub draw: TrialDraw,
    rng: SplitMix64,
    /// Time (s).
    pub t: f64,
    t0: f64,
    /// Index of the next sample (sample k is at t0 + k dt_sample).
    k_next: u64,
    /// Plant state: y1, y1', y2, y2' (m, m/s).
    pub y: [f64; 4],
    /// The quick release has happened.
    pub released: bool,
    /// Last sample and the sampled histories (newest last) of y1 and y2.
    pub s: Sample,
    hist_y1: Vec<f64>,
    hist_y2: Vec<f64>,
    /// Number of samples at which a torque was limited, since the start.
    pub saturated_samples: u64,
    h_last: f64,
    /// The matrices of the exact step ([`exact`]): derived from the parameters, not state.
    #[serde(skip)]
    exact: exact::Cache,
}

/// Time tolerance for coinciding instants (s, relative to max(1, |t|)).
fn same_time(a: f64, b: f64) -> bool {
    if !(a.is_finite() && b.is_finite()) {
        return a == b && a.is_finite();
    }
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

impl Rig {
    /// A rig at rest at time `t0`: the SE unstretched, the CE end held (released at once if
    /// t_QR <= t0), and the first sample taken with the inputs `u`.
    pub fn new(p: RigParams, t0: f64, u: &RigInputs) -> Result<Self, String> {
        p.validate()?;
        if p.t_qr < t0 && !same_time(p.t_qr, t0) {
            return Err(format!("t_QR = {} lies before the start time {t0}", p.t_qr));
        }
        Ok(Self::new_unchecked(p, t0, u))
    }

    /// [`Rig::new`] without the parameter checks (for parameters known to be valid, such as
    /// [`RigParams::default_hardware`]).
    pub fn new_unchecked(p: RigParams, t0: f64, u: &RigInputs) -> Self {
        let mut rng = SplitMix64::new(p.seed);
        let draw = if p.ideal {
            TrialDraw::NONE
        } else {
            TrialDraw::draw(&p.variation, &mut rng)
        };
        let y1 = p.l_ce_start - p.l_se0;
        let mut rig = Self {
            p,
            draw,
            rng,
            t: t0,
            t0,
            k_next: 0,
            y: [y1, 0.0, p.l_ce_start, 0.0],
            released: false,
            s: Sample::default(),
            hist_y1: Vec::new(),
            hist_y2: Vec::new(),
            saturated_samples: 0,
            h_last: f64::INFINITY,
            exact: exact::Cache::default(),
        };
        if same_time(p.t_qr, t0) {
            rig.release(u);
        }
        rig.take_sample(u);
        rig
    }

    fn massless_end(&self) -> bool {
        self.p.ideal || self.p.m_load <= 0.0
    }

    /// Force of the load motor on the CE end (N).
    pub fn f_load(&self, u: &RigInputs) -> f64 {
        ((1.0 + self.draw.load_gain) * u.f_ext + self.draw.load_offset).max(0.0)
    }

    /// True rope (SE) tension at plant state `y` (N).
    pub fn f_se_at(&self, y: &[f64; 4]) -> f64 {
        self.p.k_se * (y[2] - y[0] - self.p.l_se0).max(0.0)
    }

    /// True rope tension now (N).
    pub fn f_se(&self) -> f64 {
        self.f_se_at(&self.y)
    }

    /// Release the electromagnet.
    fn release(&mut self, u: &RigInputs) {
        self.released = true;
        self.y[3] = 0.0;
        if self.massless_end() {
            self.enforce_massless(u);
        }
    }

    /// A massless released end carries F_load at once: l_SE = l_SE0 + F_load / k_SE.
    fn enforce_massless(&mut self, u: &RigInputs) {
        self.y[2] = self.y[0] + self.p.l_se0 + self.f_load(u) / self.p.k_se;
        self.y[3] = self.y[1];
    }

    /// Ideal disc velocity: the zero-inertia limit, where the motor force equals the rope force.
    /// commanded_force(q, F, v) = F_AE(q) + d_PDE(F) v is affine in v, so
    /// v = (F - c(0)) / (c(1) - c(0)) with c(v) = commanded_force(q, F, v).
    fn ideal_velocity(&self, q: f64, f_se: f64) -> f64 {
        let law = &self.p.law;
        let c0 = law.commanded_force(q, f_se, 0.0);
        let c1 = law.commanded_force(q, f_se, 1.0);
        (f_se - c0) / (c1 - c0)
    }

    fn quantize(&self, x: f64, radius: f64, phase: f64) -> f64 {
        if self.p.ideal || self.p.counts_per_rev <= 0.0 {
            return x;
        }
        let res = std::f64::consts::TAU * radius / self.p.counts_per_rev;
        ((x / res) + phase).floor() * res
    }

    /// Least-squares slope of equally spaced samples (dt apart).
    fn slope(hist: &[f64], dt: f64) -> f64 {
        let n = hist.len();
        if n < 2 {
            return 0.0;
        }
        let mean_i = (n as f64 - 1.0) / 2.0;
        let mean_y = hist.iter().sum::<f64>() / n as f64;
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for (i, &y) in hist.iter().enumerate() {
            let di = i as f64 - mean_i;
            sxy += di * (y - mean_y);
            sxx += di * di;
        }
        sxy / sxx / dt
    }

    /// Take sample number `k_next` at the current time: read the sensors, run the controller
    /// (the law of [`AePdeLaw::commanded_force`]), limit the torques and hold them.
    fn take_sample(&mut self, u: &RigInputs) {
        let p = self.p;
        let dt = p.dt_sample;
        let start1 = p.l_ce_start - p.l_se0;
        // Encoders measure displacements from the start (incremental), at the disc (y1) and at
        // the load motor's pulley (y2).
        let y1 = start1 + self.quantize(self.y[0] - start1, p.r_disc, self.draw.phase1);
        let y2 = p.l_ce_start + self.quantize(self.y[2] - p.l_ce_start, p.r_load, self.draw.phase2);
        let noise = if p.ideal || p.sigma_cell <= 0.0 {
            0.0
        } else {
            p.sigma_cell * self.rng.normal()
        };
        let f_ce = self.f_se() + self.draw.cell_offset + noise;
        let cap = p.n_slope.max(p.n_diff_ctrl + 1);
        self.hist_y1.push(y1);
        self.hist_y2.push(y2);
        if self.hist_y1.len() > cap {
            self.hist_y1.remove(0);
            self.hist_y2.remove(0);
        }
        let n1 = self.hist_y1.len();
        let law = p.law;
        let mut s = Sample {
            t: self.t,
            y1,
            y2,
            f_ce,
            ..Sample::default()
        };
        if p.ideal {
            s.v_ae_ctrl = self.ideal_velocity(u.q, f_ce);
            s.v_ae = s.v_ae_ctrl;
            s.v_ce = if !self.released { 0.0 } else { s.v_ae_ctrl };
        } else {
            let back = p.n_diff_ctrl.min(n1 - 1);
            s.v_ae_ctrl = if back == 0 {
                0.0
            } else {
                (y1 - self.hist_y1[n1 - 1 - back]) / (back as f64 * dt)
            };
            let from = n1.saturating_sub(p.n_slope);
            s.v_ae = Self::slope(&self.hist_y1[from..], dt);
            s.v_ce = Self::slope(&self.hist_y2[from..], dt);
        }
        // The law, once: F_cmd = F_AE + F_PDE (eq. (4) with (A.1), (A.2), (A.4)).
        let f_cmd = law.commanded_force(u.q, f_ce, s.v_ae_ctrl);
        let f_ae = law.f_ae(u.q);
        let f_pde = f_cmd - f_ae;
        let (mut t_ae, mut t_pde) = (p.r_disc * f_ae, p.r_disc * f_pde);
        if !p.ideal {
            if t_ae.abs() > p.t_max || t_pde.abs() > p.t_max {
                s.saturated = true;
                self.saturated_samples += 1;
            }
            t_ae = t_ae.clamp(-p.t_max, p.t_max);
            t_pde = t_pde.clamp(-p.t_max, p.t_max);
        }
        s.t_ae = t_ae;
        s.t_pde = t_pde;
        s.f_ae_cmd = t_ae / p.r_disc;
        s.f_pde_cmd = t_pde / p.r_disc;
        s.f_cmd = s.f_ae_cmd + s.f_pde_cmd;
        self.s = s;
        self.k_next += 1;
    }

    fn derivative(&self, y: &[f64; 4], u: &RigInputs, d: &mut [f64; 4]) {
        let p = &self.p;
        if p.ideal {
            let f_se = if self.released {
                self.f_load(u)
            } else {
                self.f_se_at(y)
            };
            let v = self.ideal_velocity(u.q, f_se);
            d[0] = v;
            d[1] = 0.0;
            d[2] = if self.released { v } else { 0.0 };
            d[3] = 0.0;
            return;
        }
        let massless = self.massless_end() && self.released;
        let f_se = if massless {
            self.f_load(u)
        } else {
            self.f_se_at(y)
        };
        let f_motor = (1.0 + self.draw.torque_gain) * self.s.f_cmd;
        let ff = self.draw.friction_factor;
        let friction = ff * (p.b_disc * y[1] + p.f_coulomb * libm::tanh(y[1] / p.v_coulomb));
        d[0] = y[1];
        d[1] = (f_se - f_motor - friction) / p.m_disc();
        if !self.released {
            d[2] = 0.0;
            d[3] = 0.0;
        } else if massless {
            d[2] = y[1];
            d[3] = 0.0;
        } else {
            d[2] = y[3];
            d[3] = (self.f_load(u) - f_se - p.c_load * y[3]) / p.m_load;
        }
    }

    /// Integrate the plant with the held command from `self.t` to `t1`.
    fn integrate_to(&mut self, u: &RigInputs, t1: f64, tol: &Tolerance) -> Result<(), OdeError> {
        if t1 <= self.t {
            return Ok(());
        }
        // Where the plant is linear over the interval its exact solution ([`exact`]); else the
        // error-controlled substeps.
        let mut cache = std::mem::take(&mut self.exact);
        let exact = cache.step(self, u, t1 - self.t);
        self.exact = cache;
        if let Some(y) = exact {
            self.y = y;
            self.t = t1;
            if self.released && self.massless_end() {
                self.enforce_massless(u);
            }
            return Ok(());
        }
        let mut h = if self.h_last.is_finite() {
            self.h_last
        } else {
            t1 - self.t
        };
        // The hardware rig integrates the displacements from the start of the interval, so that
        // the error control holds the positions to atol + rtol |displacement| rather than to
        // rtol |y| (0.4 m: 4e-11 m at rtol 1e-10), far below the encoder's count of 1.6e-5 m;
        // the ideal rig, without encoders, integrates the positions themselves.
        let base = if self.p.ideal {
            [0.0; 4]
        } else {
            [self.y[0], 0.0, self.y[2], 0.0]
        };
        let mut y = [
            self.y[0] - base[0],
            self.y[1],
            self.y[2] - base[2],
            self.y[3],
        ];
        {
            // The right-hand side reads the rig (held command, draw, release state) but does not
            // change it: a pure function of y, so the integrator may reuse its evaluations.
            let this = &*self;
            let mut f = |_t: f64, d_y: &[f64; 4], d: &mut [f64; 4]| {
                let y = [base[0] + d_y[0], d_y[1], base[2] + d_y[2], d_y[3]];
                this.derivative(&y, u, d)
            };
            ode::integrate_adaptive_pure(&mut f, self.t, t1, &mut y, tol, &mut h)?;
        }
        let y = [base[0] + y[0], y[1], base[2] + y[2], y[3]];
        self.h_last = h;
        self.y = y;
        self.t = t1;
        if self.p.ideal {
            // Keep the velocities as outputs of the quasi-static solution.
            let f_se = if self.released {
                self.f_load(u)
            } else {
                self.f_se()
            };
            self.y[1] = self.ideal_velocity(u.q, f_se);
            self.y[3] = if self.released { self.y[1] } else { 0.0 };
        }
        if self.released && self.massless_end() {
            self.enforce_massless(u);
        }
        Ok(())
    }

    /// The invariants a rig keeps between steps, for a state that comes from outside (a
    /// deserialized FMU state): valid parameters, finite times and plant state, and a sample clock
    /// whose next sample lies in [t, t + dt_sample] (otherwise a step would first walk through every
    /// sample between the clock and t).
    pub fn check_consistent(&self) -> Result<(), String> {
        self.p.validate()?;
        if !(self.t.is_finite() && self.t0.is_finite() && self.y.iter().all(|x| x.is_finite())) {
            return Err(format!(
                "non-finite time {} / {} or plant state {:?}",
                self.t, self.t0, self.y
            ));
        }
        let ts = self.next_sample_time();
        let dt = self.p.dt_sample;
        if !((ts >= self.t || same_time(ts, self.t))
            && (ts <= self.t + dt || same_time(ts, self.t + dt)))
        {
            return Err(format!("the next sample at t = {ts} s is not within one sample period {dt} s after t = {} s", self.t));
        }
        Ok(())
    }

    /// Time of the next sample (s).
    pub fn next_sample_time(&self) -> f64 {
        self.t0 + self.k_next as f64 * self.p.dt_sample
    }

    /// Advance by `h` with inputs `u` held. Samples falling inside (t, t + h] are taken at their
    /// instant (one at t + h included); a release at t_QR happens before a sample at the same
    /// instant. Returns the number of samples taken.
    pub fn step(&mut self, u: &RigInputs, h: f64, tol: &Tolerance) -> Result<u64, OdeError> {
        let t_end = self.t + h;
        let mut taken = 0;
        loop {
            let ts = self.next_sample_time();
            let tq = if self.released {
                f64::INFINITY
            } else {
                self.p.t_qr
            };
            let t_evt = ts.min(tq);
            if t_evt < t_end || same_time(t_evt, t_end) {
                let t_evt = if same_time(t_evt, t_end) {
                    t_end
                } else {
                    t_evt
                };
                self.integrate_to(u, t_evt, tol)?;
                if !self.released && same_time(tq, t_evt) {
                    self.release(u);
                }
                if same_time(ts, t_evt) {
                    self.take_sample(u);
                    taken += 1;
                }
            } else {
                self.integrate_to(u, t_end, tol)?;
                return Ok(taken);
            }
        }
    }

    /// True AE length l_AE = y1 (m).
    pub fn l_ae(&self) -> f64 {
        self.y[0]
    }

    /// True CE length l_CE = y2 (m).
    pub fn l_ce(&self) -> f64 {
        self.y[2]
    }

    /// True CE velocity (m/s).
    pub fn v_ce_true(&self) -> f64 {
        self.y[3]
    }
}

/// The integration tolerance of the rig's error-controlled substeps (where the exact step of
/// [`exact`] does not apply: the disc slower than 20 mm/s or the rope near slack), used by
/// [`quick_release`], E3 and the `motor_disc_rig` FMU. The encoders quantize the positions to
/// 1.6e-5 m and the controller acts on the counts, so a count that flips with the integration error
/// changes a trial: at rtol 1e-10 (with the positions from the start of each sample) three of E3's
/// scatter variants print other digits than a run at rtol 1e-13, at rtol 1e-11 none does (nor at
/// 1e-12).
pub const TOLERANCE: Tolerance = Tolerance {
    rtol: 1e-11,
    atol: 1e-13,
    max_steps: 100_000,
};

/// One trial of the quick-release protocol of section 2.3 on the rig (physics only): activation
/// `q` from t = 0, the end held until `p.t_qr`, then loaded by `f_ext`; stepped at the 1-ms sample
/// rate up to `t_eval`. Returns the last sample (the rig's F_CE(t_eval), v_CE(t_eval)) and the
/// number of samples at which a torque was limited.
pub fn quick_release(
    p: RigParams,
    q: f64,
    f_ext: f64,
    t_eval: f64,
) -> Result<(Sample, u64), String> {
    let u = RigInputs { q, f_ext };
    let mut rig = Rig::new(p, 0.0, &u)?;
    let n = (t_eval / p.dt_sample).round() as u64;
    let tol = TOLERANCE;
    for _ in 0..n {
        rig.step(&u, p.dt_sample, &tol)
            .map_err(|e| format!("rig integration failed: {e}"))?;
    }
    Ok((rig.s, rig.saturated_samples))
}

#[cfg(test)]
mod tests;
