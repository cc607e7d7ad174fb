//! The element forces of the muscle-tendon unit (Haeufle et al. 2014, section 2; parameters in
//! Table 2 of the paper): the CE force-length relation F_isom, the parallel elastic element PEE,
//! the serial elastic element SEE (tendon), the CE force-velocity (Hill) relation with its
//! concentric and eccentric branches, and the serial damping element SDE.

use super::ValidParams;
use serde::{Deserialize, Serialize};

/// x^nu for x >= 0, the power law of the element functions. Table 2's exponents are whole or
/// half-whole (nu_CE = 4, nu_PEE = nu_SEE = 2.5, Hatze nu = 3): for those, x^nu is computed as
/// x^n (repeated multiplication) times sqrt(x) for the half, which equals `powf` to within a few
/// ulp and costs a fraction of it (`pow` was half the run time of a muscle step). Whole powers
/// above 4 and other exponents go to `libm::pow` (not `powi`, which LLVM lowers to the C
/// library's `pow` on Windows, so the bits would depend on the platform).
#[inline(always)]
pub fn pow_nu(x: f64, nu: f64) -> f64 {
    let twice = 2.0 * nu;
    // `as` saturates and maps NaN to 0, so the round trip is exact only for whole 2 nu in range
    // (and no call to `trunc`, which is a libm call without SSE4.1).
    let t = twice as i32;
    if (0..=32).contains(&t) && f64::from(t) == twice {
        let whole = match t / 2 {
            0 => 1.0,
            1 => x,
            2 => x * x,
            3 => x * x * x,
            4 => {
                let x2 = x * x;
                x2 * x2
            }
            n => libm::pow(x, f64::from(n)),
        };
        if t % 2 == 0 {
            whole
        } else {
            whole * x.sqrt()
        }
    } else {
        libm::pow(x, nu)
    }
}

/// CE force-length relation (Haeufle 2014), x = l_CE/l_CE,opt - 1:
/// F_isom = exp(-|x/dW_des|^nu_des) for l_CE >= l_CE,opt, else exp(-|x/dW_asc|^nu_asc).
#[inline(always)]
pub fn f_isom(p: &ValidParams, l_ce: f64) -> f64 {
    let x = l_ce / p.l_ce_opt - 1.0;
    if l_ce >= p.l_ce_opt {
        libm::exp(-pow_nu((x / p.dw_des).abs(), p.nu_des))
    } else {
        libm::exp(-pow_nu((x / p.dw_asc).abs(), p.nu_asc))
    }
}

/// PEE force (Haeufle 2014): F_PEE = K_PEE (l_CE - l_PEE,0)^nu_PEE for l_CE >= l_PEE,0, else 0,
/// with l_PEE,0 and K_PEE of [`ValidParams`].
#[inline(always)]
pub fn f_pee(p: &ValidParams, l_ce: f64) -> f64 {
    let l0 = p.l_pee0();
    if l_ce >= l0 {
        p.k_pee() * pow_nu(l_ce - l0, p.nu_pee)
    } else {
        0.0
    }
}

/// SEE force (Haeufle 2014) as a function of the SEE length l_SEE:
/// 0 for l_SEE <= l_SEE,0; K_SEE,nl (l_SEE - l_SEE,0)^nu_SEE for l_SEE,0 < l_SEE < l_nll;
/// dF_SEE,0 + K_SEE,l (l_SEE - l_nll) for l_SEE >= l_nll. Force and stiffness are continuous
/// at l_nll because nu_SEE = dU_nll/dU_l.
#[inline(always)]
pub fn f_see(p: &ValidParams, l_see: f64) -> f64 {
    if l_see <= p.l_see0 {
        0.0
    } else if l_see < p.l_nll() {
        p.k_see_nl() * pow_nu(l_see - p.l_see0, p.nu_see())
    } else {
        p.df_see0 + p.k_see_l() * (l_see - p.l_nll())
    }
}

/// SEE length l_SEE = |l_MTC - l_CE|.
#[inline(always)]
pub fn l_see(l_mtc: f64, l_ce: f64) -> f64 {
    (l_mtc - l_ce).abs()
}

/// The forces that depend on the lengths only, at CE length l_CE and MTC length l_MTC: what the
/// force balance ([`super::solve_v_ce`]) needs besides the activation and the velocities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LengthForces {
    /// F_isom(l_CE) (1).
    pub f_isom: f64,
    /// F_PEE(l_CE) (N).
    pub f_pee: f64,
    /// l_SEE = |l_MTC - l_CE| (m).
    pub l_see: f64,
    /// F_SEE(l_SEE) (N).
    pub f_see: f64,
}

impl LengthForces {
    /// [`f_isom`], [`f_pee`], [`l_see`] and [`f_see`] at (`l_ce`, `l_mtc`).
    #[inline(always)]
    pub fn new(p: &ValidParams, l_ce: f64, l_mtc: f64) -> Self {
        let l_see = l_see(l_mtc, l_ce);
        Self {
            f_isom: f_isom(p, l_ce),
            f_pee: f_pee(p, l_ce),
            l_see,
            f_see: f_see(p, l_see),
        }
    }
}

/// Normalised Hill parameters of the CE force-velocity relation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HillParams {
    /// A_rel (1, relative to F_max).
    pub a_rel: f64,
    /// B_rel (1/s, relative to l_CE,opt).
    pub b_rel: f64,
}

/// Concentric Hill parameters (Haeufle 2014) for the activation q and `f_isom` = F_isom(l_CE):
/// A_rel = L_A A_rel,0 (1 + 3q)/4 with L_A = 1 for l_CE < l_CE,opt, else F_isom(l_CE);
/// B_rel = B_rel,0 (3 + 4q)/7.
#[inline(always)]
pub fn hill_concentric(p: &ValidParams, l_ce: f64, q: f64, f_isom: f64) -> HillParams {
    let l_a = if l_ce < p.l_ce_opt { 1.0 } else { f_isom };
    HillParams {
        a_rel: l_a * p.a_rel0 * (1.0 + 3.0 * q) / 4.0,
        b_rel: p.b_rel0 * (3.0 + 4.0 * q) / 7.0,
    }
}

/// Eccentric Hill parameters (Haeufle 2014) for the activation q and `f_isom` = F_isom(l_CE):
/// A_rel,e = -F_ecc q F_isom; B_rel,e = q F_isom (1 - F_ecc) / (q F_isom + A_rel) B_rel / S_ecc,
/// with the concentric A_rel, B_rel of [`hill_concentric`]. They make F_CE continuous at
/// v_CE = 0 with S_ecc times the concentric slope, and F_CE -> F_ecc q F_isom F_max for
/// v_CE -> +inf.
#[inline(always)]
pub fn hill_eccentric(p: &ValidParams, l_ce: f64, q: f64, f_isom: f64) -> HillParams {
    let c = hill_concentric(p, l_ce, q, f_isom);
    let qf = q * f_isom;
    HillParams {
        a_rel: -p.f_ecc * qf,
        b_rel: qf * (1.0 - p.f_ecc) / (qf + c.a_rel) * c.b_rel / p.s_ecc,
    }
}

/// CE force for given Hill parameters (Haeufle 2014, the Hill relation of either branch):
/// F_CE = F_max ((q F_isom + A_rel) / (1 - v_CE/(l_CE,opt B_rel)) - A_rel).
#[inline(always)]
pub fn f_ce_hill(p: &ValidParams, hill: HillParams, q: f64, f_isom: f64, v_ce: f64) -> f64 {
    p.f_max * ((q * f_isom + hill.a_rel) / (1.0 - v_ce / (p.l_ce_opt * hill.b_rel)) - hill.a_rel)
}

/// CE force F_CE(l_CE, v_CE, q): [`f_ce_hill`] with the concentric parameters for v_CE <= 0 and
/// the eccentric ones for v_CE > 0.
pub fn f_ce(p: &ValidParams, l_ce: f64, v_ce: f64, q: f64) -> f64 {
    let fi = f_isom(p, l_ce);
    let hill = if v_ce > 0.0 {
        hill_eccentric(p, l_ce, q, fi)
    } else {
        hill_concentric(p, l_ce, q, fi)
    };
    f_ce_hill(p, hill, q, fi, v_ce)
}

/// SDE force (Haeufle 2014):
/// F_SDE = d_SE,max ((1 - R_SE)(F_CE + F_PEE)/F_max + R_SE)(v_MTC - v_CE).
#[inline(always)]
pub fn f_sde(p: &ValidParams, f_ce: f64, f_pee: f64, v_mtc: f64, v_ce: f64) -> f64 {
    p.d_se_max() * ((1.0 - p.r_se) * (f_ce + f_pee) / p.f_max + p.r_se) * (v_mtc - v_ce)
}
