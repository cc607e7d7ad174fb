//! The parameters of the muscle-tendon unit: [`MuscleParams`] as given (Table 2 of the paper and
//! the defaults of Haeufle et al. 2014), and [`ValidParams`], the parameters after
//! [`MuscleParams::validate`] together with the constants derived from them. Every law of the
//! sibling modules takes a [`ValidParams`], so a law never sees an unchecked parameter and no
//! derived constant (two of them cost a `powf`) is computed more than once per validation.

use super::MuscleError;
use serde::{Deserialize, Serialize};

/// All parameters of the muscle-tendon unit. Defaults: Table 2 of the paper (human tibialis
/// anterior) and, where Table 2 is silent, the defaults of Haeufle et al. (2014).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MuscleParams {
    /// l_CE,opt: optimal CE length (m). Table 2: 0.1.
    pub l_ce_opt: f64,
    /// F_max: maximum isometric CE force (N). Table 2: 10000.
    pub f_max: f64,
    /// dW_asc: width of the ascending limb of F_isom (1). Table 2: 0.57.
    pub dw_asc: f64,
    /// dW_des: width of the descending limb of F_isom (1). Table 2: 0.57.
    pub dw_des: f64,
    /// nu_asc: exponent of the ascending limb of F_isom (1). Table 2 (nu_CE): 4.0.
    pub nu_asc: f64,
    /// nu_des: exponent of the descending limb of F_isom (1). Table 2 (nu_CE): 4.0.
    pub nu_des: f64,
    /// A_rel,0: Hill parameter A normalised to F_max at full activation (1). Table 2: 0.25.
    pub a_rel0: f64,
    /// B_rel,0: Hill parameter B normalised to l_CE,opt at full activation (1/s). Table 2: 2.25.
    pub b_rel0: f64,
    /// l_SEE,0: slack length of the SEE (m). Table 2: 0.23.
    pub l_see0: f64,
    /// dU_SEE,nll: relative SEE stretch at the end of the non-linear part (1). Table 2: 0.1825.
    pub du_see_nll: f64,
    /// dU_SEE,l: relative SEE stretch from dF_SEE,0 to 2 dF_SEE,0 in the linear part (1). Table 2: 0.073.
    pub du_see_l: f64,
    /// dF_SEE,0: SEE force at l_nll, the end of the non-linear part (N). Table 2: 10000.
    pub df_see0: f64,
    /// D_SE: dimensionless SDE damping (1). Table 2: 0.3.
    pub d_se: f64,
    /// R_SE: minimum SDE damping normalised to d_SE,max (1). Table 2: 0.01.
    pub r_se: f64,
    /// F_ecc: eccentric force at infinite lengthening velocity, relative to q F_isom F_max (1). Haeufle: 1.5.
    pub f_ecc: f64,
    /// S_ecc: slope ratio eccentric/concentric of F_CE(v_CE) at v_CE = 0 (1). Haeufle: 2.0.
    pub s_ecc: f64,
    /// L_PEE,0: PEE slack length relative to l_CE,opt (1). Haeufle: 0.9.
    pub l_pee0_rel: f64,
    /// nu_PEE: exponent of the PEE force-length relation (1). Haeufle: 2.5.
    pub nu_pee: f64,
    /// F_PEE: PEE force at l_CE = (1 + dW_des) l_CE,opt relative to F_max (1). Haeufle: 2.0.
    pub f_pee: f64,
    /// Hatze m: activation rate constant (1/s). Haeufle: 11.3.
    pub hatze_m: f64,
    /// Hatze c (mol/l). Haeufle: 1.37e-4.
    pub hatze_c: f64,
    /// Hatze eta (l/mol). Haeufle: 5.27e4.
    pub hatze_eta: f64,
    /// Hatze k: length-dependence constant (1). Haeufle: 2.9. l_CE must stay below k l_CE,opt.
    pub hatze_k: f64,
    /// Hatze q0: minimum activation (1). Haeufle: 0.005.
    pub hatze_q0: f64,
    /// Hatze nu: exponent (1). Haeufle: 3.
    pub hatze_nu: f64,
}

impl Default for MuscleParams {
    fn default() -> Self {
        Self {
            l_ce_opt: 0.1,
            f_max: 10000.0,
            dw_asc: 0.57,
            dw_des: 0.57,
            nu_asc: 4.0,
            nu_des: 4.0,
            a_rel0: 0.25,
            b_rel0: 2.25,
            l_see0: 0.23,
            du_see_nll: 0.1825,
            du_see_l: 0.073,
            df_see0: 10000.0,
            d_se: 0.3,
            r_se: 0.01,
            f_ecc: 1.5,
            s_ecc: 2.0,
            l_pee0_rel: 0.9,
            nu_pee: 2.5,
            f_pee: 2.0,
            hatze_m: 11.3,
            hatze_c: 1.37e-4,
            hatze_eta: 5.27e4,
            hatze_k: 2.9,
            hatze_q0: 0.005,
            hatze_nu: 3.0,
        }
    }
}

impl MuscleParams {
    /// Check every parameter for finiteness and its physical range (the first failing one, in
    /// this order, is reported) and compute the derived constants: the only way to a
    /// [`ValidParams`]. All conditions are first evaluated without branches, and only a failure
    /// walks the checks one by one for the message.
    pub fn validate(&self) -> Result<ValidParams, MuscleError> {
        self.check()?;
        Ok(ValidParams::derive(*self))
    }

    fn check(&self) -> Result<(), MuscleError> {
        macro_rules! checks {
            ($(($name:expr, $value:expr, $ok:expr, $expected:expr)),* $(,)?) => {{
                let all = [$($value.is_finite() & $ok),*];
                if all.iter().fold(true, |a, &b| a & b) {
                    return Ok(());
                }
                $({
                    let (value, ok): (f64, bool) = ($value, $ok);
                    if !value.is_finite() || !ok {
                        return Err(MuscleError::InvalidParameter { name: $name, value, expected: $expected });
                    }
                })*
                Ok(())
            }};
        }
        checks!(
            ("l_CE_opt", self.l_ce_opt, self.l_ce_opt > 0.0, "> 0"),
            ("F_max", self.f_max, self.f_max > 0.0, "> 0"),
            ("dW_asc", self.dw_asc, self.dw_asc > 0.0, "> 0"),
            ("dW_des", self.dw_des, self.dw_des > 0.0, "> 0"),
            ("nu_asc", self.nu_asc, self.nu_asc > 0.0, "> 0"),
            ("nu_des", self.nu_des, self.nu_des > 0.0, "> 0"),
            ("A_rel0", self.a_rel0, self.a_rel0 > 0.0, "> 0"),
            ("B_rel0", self.b_rel0, self.b_rel0 > 0.0, "> 0"),
            ("l_SEE0", self.l_see0, self.l_see0 > 0.0, "> 0"),
            ("dU_SEE_nll", self.du_see_nll, self.du_see_nll > 0.0, "> 0"),
            ("dU_SEE_l", self.du_see_l, self.du_see_l > 0.0, "> 0"),
            ("dF_SEE0", self.df_see0, self.df_see0 > 0.0, "> 0"),
            ("D_SE", self.d_se, self.d_se >= 0.0, ">= 0"),
            (
                "R_SE",
                self.r_se,
                (0.0..=1.0).contains(&self.r_se),
                "in [0, 1]"
            ),
            ("F_ecc", self.f_ecc, self.f_ecc > 1.0, "> 1"),
            ("S_ecc", self.s_ecc, self.s_ecc > 0.0, "> 0"),
            (
                "L_PEE0",
                self.l_pee0_rel,
                self.l_pee0_rel > 0.0 && self.l_pee0_rel < 1.0 + self.dw_des,
                "in (0, 1 + dW_des)"
            ),
            ("nu_PEE", self.nu_pee, self.nu_pee > 0.0, "> 0"),
            ("F_PEE_rel", self.f_pee, self.f_pee >= 0.0, ">= 0"),
            ("hatze_m", self.hatze_m, self.hatze_m > 0.0, "> 0"),
            ("hatze_c", self.hatze_c, self.hatze_c > 0.0, "> 0"),
            ("hatze_eta", self.hatze_eta, self.hatze_eta > 0.0, "> 0"),
            ("hatze_k", self.hatze_k, self.hatze_k > 1.0, "> 1"),
            (
                "hatze_q0",
                self.hatze_q0,
                (0.0..1.0).contains(&self.hatze_q0),
                "in [0, 1)"
            ),
            ("hatze_nu", self.hatze_nu, self.hatze_nu > 0.0, "> 0"),
        )
    }
}

/// [`MuscleParams`] that passed [`MuscleParams::validate`], with the derived constants of
/// Haeufle et al. (2014) computed once. It dereferences to the [`MuscleParams`] it was made from
/// (read-only: a change of a parameter needs a new validation). Serialized as the
/// [`MuscleParams`]; deserializing validates again.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "MuscleParams", into = "MuscleParams")]
pub struct ValidParams {
    p: MuscleParams,
    l_pee0: f64,
    k_pee: f64,
    l_nll: f64,
    nu_see: f64,
    k_see_nl: f64,
    k_see_l: f64,
    d_se_max: f64,
    l_ce_max: f64,
}

impl ValidParams {
    /// The derived constants of `p` (which has passed the checks).
    fn derive(p: MuscleParams) -> Self {
        let nu_see = p.du_see_nll / p.du_see_l;
        Self {
            p,
            l_pee0: p.l_pee0_rel * p.l_ce_opt,
            k_pee: p.f_pee * p.f_max
                / libm::pow(p.l_ce_opt * (p.dw_des + 1.0 - p.l_pee0_rel), p.nu_pee),
            l_nll: (1.0 + p.du_see_nll) * p.l_see0,
            nu_see,
            k_see_nl: p.df_see0 / libm::pow(p.du_see_nll * p.l_see0, nu_see),
            k_see_l: p.df_see0 / (p.du_see_l * p.l_see0),
            d_se_max: p.d_se * p.f_max * p.a_rel0 / (p.l_ce_opt * p.b_rel0),
            l_ce_max: p.hatze_k * p.l_ce_opt,
        }
    }

    /// The parameters as given.
    pub fn params(&self) -> &MuscleParams {
        &self.p
    }

    /// l_PEE,0 = L_PEE,0 l_CE,opt (m): the PEE slack length.
    #[inline]
    pub fn l_pee0(&self) -> f64 {
        self.l_pee0
    }

    /// K_PEE = F_PEE F_max / (l_CE,opt (dW_des + 1 - L_PEE,0))^nu_PEE (N/m^nu_PEE): the PEE
    /// carries F_PEE F_max at l_CE = (1 + dW_des) l_CE,opt.
    #[inline]
    pub fn k_pee(&self) -> f64 {
        self.k_pee
    }

    /// l_nll = (1 + dU_SEE,nll) l_SEE,0 (m): end of the non-linear SEE part.
    #[inline]
    pub fn l_nll(&self) -> f64 {
        self.l_nll
    }

    /// nu_SEE = dU_SEE,nll / dU_SEE,l (1): makes the SEE stiffness continuous at l_nll.
    #[inline]
    pub fn nu_see(&self) -> f64 {
        self.nu_see
    }

    /// K_SEE,nl = dF_SEE,0 / (dU_SEE,nll l_SEE,0)^nu_SEE (N/m^nu_SEE).
    #[inline]
    pub fn k_see_nl(&self) -> f64 {
        self.k_see_nl
    }

    /// K_SEE,l = dF_SEE,0 / (dU_SEE,l l_SEE,0) (N/m).
    #[inline]
    pub fn k_see_l(&self) -> f64 {
        self.k_see_l
    }

    /// d_SE,max = D_SE F_max A_rel,0 / (l_CE,opt B_rel,0) (N s/m).
    #[inline]
    pub fn d_se_max(&self) -> f64 {
        self.d_se_max
    }

    /// k l_CE,opt (m): the CE length range in which the model is defined is (0, k l_CE,opt)
    /// (Hatze's rho has a pole at l_CE = k l_CE,opt).
    #[inline]
    pub fn l_ce_max(&self) -> f64 {
        self.l_ce_max
    }
}

impl std::ops::Deref for ValidParams {
    type Target = MuscleParams;
    fn deref(&self) -> &MuscleParams {
        &self.p
    }
}

impl TryFrom<MuscleParams> for ValidParams {
    type Error = MuscleError;
    fn try_from(p: MuscleParams) -> Result<Self, MuscleError> {
        p.validate()
    }
}

impl From<ValidParams> for MuscleParams {
    fn from(v: ValidParams) -> Self {
        v.p
    }
}
