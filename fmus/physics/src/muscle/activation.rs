//! Hatze's activation dynamics as used by Haeufle et al. (2014), parameters of Table 2 of the
//! paper: the activation state gamma (normalised Ca2+ concentration) follows the stimulation u
//! with the rate m, and the activation q depends on gamma and the CE length.

use super::forces::pow_nu;
use super::ValidParams;

/// Hatze: dgamma/dt = m (u - gamma).
#[inline(always)]
pub fn gamma_dot(p: &ValidParams, u: f64, gamma: f64) -> f64 {
    p.hatze_m * (u - gamma)
}

/// The partials of [`gamma_dot`]: (d/du, d/dgamma) = (m, -m).
#[inline(always)]
pub fn gamma_dot_partials(p: &ValidParams) -> (f64, f64) {
    (p.hatze_m, -p.hatze_m)
}

/// Hatze: rho = c eta (k - 1)/(k - l_CE/l_opt) l_CE/l_opt. Defined for
/// 0 <= l_CE < k l_CE,opt.
#[inline(always)]
pub fn rho(p: &ValidParams, l_ce: f64) -> f64 {
    let lr = l_ce / p.l_ce_opt;
    p.hatze_c * p.hatze_eta * (p.hatze_k - 1.0) / (p.hatze_k - lr) * lr
}

/// Hatze: q = (q0 + (rho gamma)^nu) / (1 + (rho gamma)^nu). rho gamma is clamped at 0 from below
/// (gamma < 0 is unphysical; it can only appear in trial stages).
#[inline(always)]
pub fn q_hatze(p: &ValidParams, gamma: f64, l_ce: f64) -> f64 {
    let rg = pow_nu((rho(p, l_ce) * gamma).max(0.0), p.hatze_nu);
    (p.hatze_q0 + rg) / (1.0 + rg)
}
