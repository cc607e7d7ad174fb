//! The contractile element CE of the paper's appendix: an active element AE, a parallel damping
//! element PDE with force-dependent damping, and a serial element SE (Fig. 1a).
//!
//! [`AePdeLaw`] is the AE/PDE force law (A.1), (A.2), (A.4). It is written once and used both by the
//! theoretical CE ([`Ce`]) and by the real-time controller of the motor-disc rig.

use crate::ode::{self, OdeError, Tolerance};
use serde::{Deserialize, Serialize};

/// Parameters of the AE/PDE force law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AePdeLaw {
    /// F_AE,max: the AE force at full activation (N).
    pub f_ae_max: f64,
    /// D_PDE,max: PDE damping at F_CE = F_AE,max (N s/m), (A.2).
    pub d_pde_max: f64,
    /// R_PDE: minimum damping normalised to D_PDE,max (1), (A.2).
    pub r_pde: f64,
}

impl AePdeLaw {
    /// (A.4): the AE force, equal to the isometric CE force F_CE,0, for activation `q` in [0, 1].
    pub fn f_ae(&self, q: f64) -> f64 {
        q * self.f_ae_max
    }

    /// (A.2): d_PDE(F_CE) = D_PDE,max ((1 - R_PDE) F_CE / F_AE,max + R_PDE).
    pub fn d_pde(&self, f_ce: f64) -> f64 {
        self.d_pde_max * ((1.0 - self.r_pde) * f_ce / self.f_ae_max + self.r_pde)
    }

    /// (A.1): F_PDE = d_PDE(F_CE) dl_AE/dt.
    pub fn f_pde(&self, f_ce: f64, v_ae: f64) -> f64 {
        self.d_pde(f_ce) * v_ae
    }

    /// Eq. (4) of the paper: the force F_AE + F_PDE that the two motors must put on the rope, given
    /// the activation, the measured CE force and the measured AE velocity. This is the rig's
    /// real-time control law.
    pub fn commanded_force(&self, q: f64, f_ce: f64, v_ae: f64) -> f64 {
        self.f_ae(q) + self.f_pde(f_ce, v_ae)
    }

    /// (2) solved for the AE velocity: F_CE = F_AE + d_PDE(F_CE) v_AE, so
    /// v_AE = (F_CE - F_AE) / d_PDE(F_CE). Negative = shortening.
    pub fn v_ae(&self, q: f64, f_ce: f64) -> f64 {
        (f_ce - self.f_ae(q)) / self.d_pde(f_ce)
    }

    /// The analytic partials of [`AePdeLaw::v_ae`]: (dv_AE/dq, dv_AE/dF_CE) =
    /// (-F_AE,max / d_PDE, (d_PDE - (F_CE - F_AE) d_PDE') / d_PDE^2) with
    /// d_PDE' = D_PDE,max (1 - R_PDE) / F_AE,max, the slope of (A.2).
    pub fn v_ae_partials(&self, q: f64, f_ce: f64) -> (f64, f64) {
        let d = self.d_pde(f_ce);
        let num = f_ce - self.f_ae(q);
        (-self.f_ae_max / d, (d - num * self.d_pde_slope()) / (d * d))
    }

    /// d d_PDE / d F_CE of (A.2): D_PDE,max (1 - R_PDE) / F_AE,max.
    pub fn d_pde_slope(&self) -> f64 {
        self.d_pde_max * (1.0 - self.r_pde) / self.f_ae_max
    }

    /// (A.6): Hill parameter A = R_PDE / (1 - R_PDE) F_AE,max (N).
    pub fn hill_a(&self) -> f64 {
        self.r_pde / (1.0 - self.r_pde) * self.f_ae_max
    }

    /// (A.6): Hill parameter B = F_AE,max / ((1 - R_PDE)(1 - kappa_v) D_PDE,max) (m/s).
    pub fn hill_b(&self, kappa_v: f64) -> f64 {
        self.f_ae_max / ((1.0 - self.r_pde) * (1.0 - kappa_v) * self.d_pde_max)
    }

    /// (A.7): maximum shortening velocity B F_CE,0 / A for activation `q` (m/s, positive).
    pub fn v_max(&self, q: f64, kappa_v: f64) -> f64 {
        self.hill_b(kappa_v) * self.f_ae(q) / self.hill_a()
    }

    /// Inverse of (A.6): the law whose hyperbola has Hill parameters `a`, `b` at `f_max`, with
    /// D_PDE,max chosen for the given kappa_v. Returns the law; `(1 - kappa_v) D_PDE,max` is
    /// [`from_hill_params`].
    pub fn from_hill(a: f64, b: f64, f_max: f64, kappa_v: f64) -> Self {
        let (r_pde, d_eff) = from_hill_params(a, b, f_max);
        Self {
            f_ae_max: f_max,
            d_pde_max: d_eff / (1.0 - kappa_v),
            r_pde,
        }
    }
}

/// Inverse of (A.6): R_PDE = A / (A + F_max) and (1 - kappa_v) D_PDE,max = F_max / ((1 - R_PDE) B).
pub fn from_hill_params(a: f64, b: f64, f_max: f64) -> (f64, f64) {
    let r_pde = a / (a + f_max);
    (r_pde, f_max / ((1.0 - r_pde) * b))
}

/// (A.5): the isotonic CE velocity on Hill's hyperbola, v = -B (F_CE,0 - F) / (F + A).
pub fn hill_velocity(f: f64, f0: f64, a: f64, b: f64) -> f64 {
    -b * (f0 - f) / (f + a)
}

/// How the serial element is represented.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SeMode {
    /// The theory's kinematic gearing kappa_v = dl_SE/dl_CE (A.3); the SE carries no force law.
    Gearing,
    /// The hardware: a linear spring of stiffness k_SE (rope that cannot push).
    Spring,
}

/// All parameters of the contractile element.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CeParams {
    /// The AE and PDE force laws and their parameters.
    pub law: AePdeLaw,
    /// How the serial element is represented.
    pub mode: SeMode,
    /// kappa_v (A.3), used in [`SeMode::Gearing`] (1).
    pub kappa_v: f64,
    /// k_SE: SE spring stiffness (N/m), [`SeMode::Spring`].
    pub k_se: f64,
    /// Unstretched SE length (m), [`SeMode::Spring`].
    pub l_se0: f64,
    /// Mass moved with the CE end after release (kg); 0 = massless end, the external force acts
    /// directly on the SE.
    pub m_load: f64,
}

impl CeParams {
    /// Rat gastrocnemius (Table 1: A 2.68 N, B 0.042 m/s, F_max 13.4 N) with kappa_v = 0 and the
    /// rig's spring k_SE = 2401 N/m.
    pub fn rat_gastrocnemius() -> Self {
        Self {
            law: AePdeLaw::from_hill(2.68, 0.042, 13.4, 0.0),
            mode: SeMode::Spring,
            kappa_v: 0.0,
            k_se: 2401.0,
            l_se0: 0.1,
            m_load: 0.0,
        }
    }

    /// Tension in the SE spring for a given extension (the rope cannot push).
    pub fn spring_force(&self, extension: f64) -> f64 {
        self.k_se * extension.max(0.0)
    }
}

/// Time-varying inputs of the CE.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CeInputs {
    /// AE activation q in [0, 1].
    pub q: f64,
    /// External force on the CE end (N, positive pulls the CE longer).
    pub f_ext: f64,
    /// true: the CE end is held (isometric).
    pub clamped: bool,
}

/// State of the CE: AE/PDE length y1, CE length y2 and the CE end velocity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CeState {
    /// l_AE = l_PDE = y1 (m).
    pub l_ae: f64,
    /// l_CE = y2 (m).
    pub l_ce: f64,
    /// v_CE = dl_CE/dt (m/s): a state only with a load mass; otherwise the last evaluated value.
    pub v_ce: f64,
}

/// Everything the CE puts out at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CeOutputs {
    /// F_CE: the force of the CE (N).
    pub f_ce: f64,
    /// F_AE: the force of the active element (N).
    pub f_ae: f64,
    /// F_PDE: the force of the parallel damper (N).
    pub f_pde: f64,
    /// v_AE: the velocity of the active element (m/s, negative = shortening).
    pub v_ae: f64,
    /// v_CE: the velocity of the CE (m/s, negative = shortening).
    pub v_ce: f64,
    /// d_PDE: the damping coefficient of the PDE (N s/m).
    pub d_pde: f64,
}

/// The gradients of the [`CeOutputs`] by (l_AE, l_CE, q, F_ext) ([`Ce::output_partials`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CePartials {
    /// Gradient of F_CE (N per m, m, 1, N).
    pub f_ce: [f64; 4],
    /// Gradient of F_AE.
    pub f_ae: [f64; 4],
    /// Gradient of F_PDE.
    pub f_pde: [f64; 4],
    /// Gradient of v_AE = dl_AE/dt.
    pub v_ae: [f64; 4],
    /// Gradient of v_CE = dl_CE/dt.
    pub v_ce: [f64; 4],
    /// Gradient of d_PDE.
    pub d_pde: [f64; 4],
}

/// The contractile element with its state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ce {
    /// The parameters.
    pub p: CeParams,
    /// The state.
    pub s: CeState,
    /// Last accepted substep of the error-controlled integrator.
    h_last: f64,
}

impl Ce {
    /// A CE at rest at length `l_ce`: the spring unstretched (Spring) or l_AE = l_CE (Gearing).
    pub fn new(p: CeParams, l_ce: f64) -> Self {
        let l_ae = match p.mode {
            SeMode::Spring => l_ce - p.l_se0,
            SeMode::Gearing => l_ce,
        };
        Self {
            p,
            s: CeState {
                l_ae,
                l_ce,
                v_ce: 0.0,
            },
            h_last: f64::INFINITY,
        }
    }

    /// The SE (= CE) force in the current state for the given inputs.
    fn f_se(&self, s: &CeState, u: &CeInputs) -> f64 {
        match self.p.mode {
            SeMode::Gearing => {
                if u.clamped {
                    self.p.law.f_ae(u.q)
                } else {
                    u.f_ext
                }
            }
            SeMode::Spring => {
                if u.clamped || self.p.m_load > 0.0 {
                    self.p.spring_force(s.l_ce - s.l_ae - self.p.l_se0)
                } else {
                    u.f_ext
                }
            }
        }
    }

    /// Forces and velocities of the elements at state `s` (the force balance (2) solved).
    pub fn outputs_at(&self, s: &CeState, u: &CeInputs) -> CeOutputs {
        let law = &self.p.law;
        let f_ce = self.f_se(s, u);
        let (v_ae, v_ce) = match self.p.mode {
            SeMode::Gearing => {
                if u.clamped {
                    (0.0, 0.0)
                } else {
                    let v_ae = law.v_ae(u.q, f_ce);
                    // (A.3): dl_AE/dt = (1 - kappa_v) dl_CE/dt.
                    (v_ae, v_ae / (1.0 - self.p.kappa_v))
                }
            }
            SeMode::Spring => {
                let v_ae = law.v_ae(u.q, f_ce);
                let v_ce = if u.clamped {
                    0.0
                } else if self.p.m_load > 0.0 {
                    s.v_ce
                } else {
                    v_ae // massless end, constant F_SE = F_ext: l_SE constant
                };
                (v_ae, v_ce)
            }
        };
        CeOutputs {
            f_ce,
            f_ae: law.f_ae(u.q),
            f_pde: f_ce - law.f_ae(u.q),
            v_ae,
            v_ce,
            d_pde: law.d_pde(f_ce),
        }
    }

    /// The analytic partials of [`Ce::outputs_at`] by (l_AE, l_CE, q, F_ext) for a massless end
    /// (m_load = 0; with a load mass the end velocity is a state and `None` is returned). At the
    /// slack point of the clamped spring (extension 0) the branch the force took: F_SE = 0.
    pub fn output_partials(&self, s: &CeState, u: &CeInputs) -> Option<CePartials> {
        if self.p.m_load > 0.0 && self.p.mode == SeMode::Spring {
            return None;
        }
        let law = &self.p.law;
        let f_ce = self.f_se(s, u);
        // d F_CE by (l_AE, l_CE, q, F_ext), the branches of `f_se`.
        let df = match (self.p.mode, u.clamped) {
            (SeMode::Gearing, true) => [0.0, 0.0, law.f_ae_max, 0.0],
            (SeMode::Spring, true) => {
                let k = if s.l_ce - s.l_ae - self.p.l_se0 > 0.0 {
                    self.p.k_se
                } else {
                    0.0
                };
                [-k, k, 0.0, 0.0]
            }
            (_, false) => [0.0, 0.0, 0.0, 1.0],
        };
        let (dv_dq, dv_df) = law.v_ae_partials(u.q, f_ce);
        let mut dv_ae = df.map(|x| dv_df * x);
        dv_ae[2] += dv_dq;
        let dv_ce = match (self.p.mode, u.clamped) {
            (_, true) => [0.0; 4],
            (SeMode::Gearing, false) => dv_ae.map(|x| x / (1.0 - self.p.kappa_v)),
            (SeMode::Spring, false) => dv_ae,
        };
        let df_ae = [0.0, 0.0, law.f_ae_max, 0.0];
        let mut df_pde = df;
        df_pde[2] -= law.f_ae_max;
        Some(CePartials {
            f_ce: df,
            f_ae: df_ae,
            f_pde: df_pde,
            v_ae: if self.p.mode == SeMode::Gearing && u.clamped {
                [0.0; 4]
            } else {
                dv_ae
            },
            v_ce: dv_ce,
            d_pde: df.map(|x| law.d_pde_slope() * x),
        })
    }

    /// Outputs in the current state.
    pub fn outputs(&self, u: &CeInputs) -> CeOutputs {
        self.outputs_at(&self.s, u)
    }

    fn derivative(&self, y: &[f64; 3], u: &CeInputs, d: &mut [f64; 3]) {
        let s = CeState {
            l_ae: y[0],
            l_ce: y[1],
            v_ce: y[2],
        };
        let o = self.outputs_at(&s, u);
        d[0] = o.v_ae;
        if self.p.mode == SeMode::Spring && !u.clamped && self.p.m_load > 0.0 {
            d[1] = y[2];
            d[2] = (u.f_ext - o.f_ce) / self.p.m_load;
        } else {
            d[1] = o.v_ce;
            d[2] = 0.0;
        }
    }

    /// The right-hand side of the CE's ODE at state `s` for the inputs `u`: (dl_AE/dt, dl_CE/dt,
    /// dv_CE/dt), from the force balance (2) solved for v_AE, (A.1)-(A.4), and for a load mass
    /// its equation of motion. What [`Ce::step`] integrates; an FMU's Model Exchange derivatives.
    pub fn rhs(&self, s: &CeState, u: &CeInputs) -> [f64; 3] {
        let mut d = [0.0; 3];
        self.derivative(&[s.l_ae, s.l_ce, s.v_ce], u, &mut d);
        d
    }

    /// Apply the instantaneous constraints of the inputs `u` to the state, as [`Ce::step`] does
    /// at its start: a clamped end stops, a released massless end on the spring takes the length
    /// at which the SE carries F_ext.
    pub fn apply_constraints(&mut self, u: &CeInputs) {
        self.enforce_constraints(u);
    }

    /// Apply a change of inputs that acts instantly (a release of a massless end sets the SE to
    /// carry F_ext at once; a clamp stops the end).
    fn enforce_constraints(&mut self, u: &CeInputs) {
        if u.clamped {
            self.s.v_ce = 0.0;
        } else if self.p.mode == SeMode::Spring && self.p.m_load <= 0.0 {
            self.s.l_ce = self.s.l_ae + self.p.l_se0 + u.f_ext.max(0.0) / self.p.k_se;
        }
    }

    /// Advance by `h` with constant inputs, error-controlled to `tol`.
    pub fn step(&mut self, u: &CeInputs, h: f64, tol: &Tolerance) -> Result<(), OdeError> {
        self.enforce_constraints(u);
        let mut y = [self.s.l_ae, self.s.l_ce, self.s.v_ce];
        let this = self.clone();
        let mut f = |_t: f64, y: &[f64; 3], d: &mut [f64; 3]| this.derivative(y, u, d);
        let mut h_last = if self.h_last.is_finite() {
            self.h_last
        } else {
            h
        };
        ode::integrate_adaptive(&mut f, 0.0, h, &mut y, tol, &mut h_last)?;
        self.h_last = h_last;
        self.s = CeState {
            l_ae: y[0],
            l_ce: y[1],
            v_ce: y[2],
        };
        self.enforce_constraints(u);
        if self.p.m_load <= 0.0 || u.clamped || self.p.mode == SeMode::Gearing {
            self.s.v_ce = self.outputs(u).v_ce;
        }
        Ok(())
    }
}

/// Closed-form time for the clamped spring CE to rise from force `f_start` to `f` under constant
/// activation: separating dF/dt = k_SE (F_AE - F) / d_PDE(F) gives
/// t(F) = D/k [ -(1-R)(F - F_start)/F_max - ((1-R) F_AE/F_max + R) ln((F_AE - F)/(F_AE - F_start)) ].
/// An independent reference for the integrator.
pub fn isometric_rise_time(law: &AePdeLaw, k_se: f64, q: f64, f_start: f64, f: f64) -> f64 {
    let fa = law.f_ae(q);
    let r = law.r_pde;
    let fm = law.f_ae_max;
    law.d_pde_max / k_se
        * (-(1.0 - r) * (f - f_start) / fm
            - ((1.0 - r) * fa / fm + r) * libm::log((fa - f) / (fa - f_start)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The six muscles of Table 1: (name, A N, B m/s, F_max N).
    const TABLE1: [(&str, f64, f64, f64); 6] = [
        ("piglet gastrocnemius", 3.0, 0.015, 30.0),
        ("cat soleus", 4.8, 0.042, 21.0),
        ("cat tenuissimus", 0.05, 0.057, 0.18),
        ("rat gastrocnemius", 2.68, 0.042, 13.4),
        ("rat tibialis anterior", 4.3, 0.053, 4.3),
        ("frog sartorius", 0.18, 0.012, 0.67),
    ];

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    #[test]
    fn a_and_b_follow_from_a6() {
        for &(name, a, b, fm) in &TABLE1 {
            for kappa in [0.0, 0.3] {
                let law = AePdeLaw::from_hill(a, b, fm, kappa);
                assert!(rel(law.hill_a(), a) < 1e-12, "{name}: A");
                assert!(rel(law.hill_b(kappa), b) < 1e-12, "{name}: B");
                // (A.7) v_max = B F0 / A.
                assert!(
                    rel(law.v_max(1.0, kappa), b * fm / a) < 1e-12,
                    "{name}: v_max"
                );
                assert!(
                    rel(law.v_max(0.5, kappa), b * 0.5 * fm / a) < 1e-12,
                    "{name}: v_max(q)"
                );
            }
        }
    }

    #[test]
    fn isotonic_steady_state_is_hills_hyperbola() {
        for &(name, a, b, fm) in &TABLE1 {
            for mode in [SeMode::Gearing, SeMode::Spring] {
                for kappa in [0.0, 0.25] {
                    if mode == SeMode::Spring && kappa != 0.0 {
                        continue;
                    }
                    let law = AePdeLaw::from_hill(a, b, fm, kappa);
                    let p = CeParams {
                        law,
                        mode,
                        kappa_v: kappa,
                        k_se: 2401.0,
                        l_se0: 0.1,
                        m_load: 0.0,
                    };
                    for load in [0.0, 0.05, 0.2, 0.5, 0.8, 0.99] {
                        let f_ext = load * fm;
                        let mut ce = Ce::new(p, 0.2);
                        let u = CeInputs {
                            q: 1.0,
                            f_ext,
                            clamped: false,
                        };
                        ce.step(&u, 1e-3, &Tolerance::default()).ok();
                        let o = ce.outputs(&u);
                        let v_ref = hill_velocity(f_ext, fm, a, b);
                        assert!(
                            rel(o.v_ce, v_ref) < 1e-9
                                || (v_ref.abs() < 1e-12 && o.v_ce.abs() < 1e-12),
                            "{name} {mode:?} kappa {kappa} load {load}: {} vs {v_ref}",
                            o.v_ce
                        );
                        assert!(rel(o.f_ce, f_ext) < 1e-12 || f_ext == 0.0);
                    }
                }
            }
        }
    }

    #[test]
    fn clamped_spring_rise_matches_closed_form() {
        let p = CeParams::rat_gastrocnemius();
        let mut ce = Ce::new(p, 0.2);
        let u = CeInputs {
            q: 1.0,
            f_ext: 0.0,
            clamped: true,
        };
        let tol = Tolerance::default();
        let mut worst = 0.0f64;
        for n in 1..=400 {
            ce.step(&u, 1e-3, &tol).ok();
            let t = n as f64 * 1e-3;
            let f = ce.outputs(&u).f_ce;
            let t_ref = isometric_rise_time(&p.law, p.k_se, 1.0, 0.0, f);
            worst = worst.max((t_ref - t).abs());
        }
        // Absolute error in time (s) against the closed form, over 0.4 s of rise.
        assert!(worst < 1e-9, "time error {worst} s");
        // After many time constants the force is the isometric force F_AE (A.4).
        for _ in 0..3000 {
            ce.step(&u, 1e-3, &tol).ok();
        }
        assert!(rel(ce.outputs(&u).f_ce, p.law.f_ae_max) < 1e-6);
    }

    #[test]
    fn one_ms_steps_agree_with_a_tight_reference_with_a_load_mass() {
        // Spring mode with a 50 g load: clamp 0.3 s, release against 5 N (a damped spring-mass
        // transient), 0.2 s more. 1 ms steps at the default tolerance vs 0.1 ms steps at rtol 1e-13.
        let p = CeParams {
            m_load: 0.05,
            ..CeParams::rat_gastrocnemius()
        };
        let tight = Tolerance {
            rtol: 1e-13,
            atol: 1e-15,
            max_steps: 1_000_000,
        };
        let run = |h: f64, tol: &Tolerance| {
            let mut ce = Ce::new(p, 0.2);
            let mut out = Vec::new();
            let n = (0.5 / h).round() as usize;
            let every = (1e-3 / h).round() as usize;
            for k in 0..n {
                let clamped = (k as f64) * h < 0.3 - 1e-12;
                let u = CeInputs {
                    q: 1.0,
                    f_ext: 5.0,
                    clamped,
                };
                ce.step(&u, h, tol).ok();
                if (k + 1) % every == 0 {
                    out.push((ce.s.l_ce, ce.s.l_ae, ce.outputs(&u).f_ce));
                }
            }
            out
        };
        let a = run(1e-3, &Tolerance::default());
        let b = run(1e-4, &tight);
        assert_eq!(a.len(), b.len());
        let mut worst = 0.0f64;
        for (x, y) in a.iter().zip(&b) {
            worst = worst
                .max(rel(x.0, y.0))
                .max(rel(x.1, y.1))
                .max((x.2 - y.2).abs() / 13.4);
        }
        eprintln!("CE with load mass, 1 ms vs tight reference: {worst:e}");
        assert!(worst < 1e-6, "worst relative difference {worst:e}");
    }
}
