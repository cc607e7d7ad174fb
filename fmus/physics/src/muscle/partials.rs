//! The linearization of one muscle-tendon unit ([`super`], docs/models/muscle.md)
//! on a chosen branch of its force-velocity relation: the partial derivatives of the CE velocity
//! v_CE (the right-hand side dl_CE/dt, (M10)) and of the MTC force F_MTC = F_SEE + F_SDE (M8)
//! with respect to l_CE, the Hatze state gamma, l_MTC and v_MTC.
//!
//! v_CE is the root of the force balance (M8), R(v) = F_SEE + F_SDE(v) - F_CE(v) - F_PEE = 0,
//! with F_CE of (M6) on the branch's Hill parameters ((M4) concentric, (M5) eccentric). By the
//! implicit function theorem dv_CE/dz = -(dR/dz) / (dR/dv) for z in (l_CE, gamma, l_MTC, v_MTC),
//! and dF_MTC/dz = d(F_SEE + F_SDE)/dz + d F_SDE/dv dv_CE/dz. The partials are analytic: the
//! Hatze slope dq/dgamma and dq/dl_CE of (M12) (through rho), the CE force-length slope of (M1)
//! (also inside A_rel via L_A, (M4)), the force-velocity slope dF_CE/dv_CE of (M6) and the
//! dependence of (M6) on the Hill parameters (M4)/(M5), the PEE slope (M2), the SEE stiffness
//! (M3) and the SDE damping (M7).
//!
//! The same function gives the partials by the parameters F_max, l_CE,opt and l_SEE,0 at fixed
//! states and inputs ([`MuscleJacobian::by_params`], index constants [`F_MAX`], [`L_CE_OPT`],
//! [`L_SEE0`]), from the laws' scalings rather than new slopes: F_isom (M1), q (M12) through rho,
//! and F_PEE / F_max (M2) are functions of l_CE / l_CE,opt, so d/d l_CE,opt = -(l_CE / l_CE,opt)
//! d/d l_CE; F_CE / F_max (M4)-(M6) is a function of l_CE / l_CE,opt, v_CE / l_CE,opt and gamma,
//! so dF_CE/dl_CE,opt = -(l_CE dF_CE/dl_CE + v_CE dF_CE/dv_CE) / l_CE,opt and dF_CE/dF_max =
//! F_CE / F_max; F_SEE / dF_SEE,0 (M3) is a function of l_SEE / l_SEE,0, so dF_SEE/dl_SEE,0 =
//! -(l_SEE / l_SEE,0) dF_SEE/dl_SEE; d_SE,max (M7) is proportional to F_max / l_CE,opt. The force
//! balance then gives dv_CE/dp = -(dR/dp) / (dR/dv) as for the states.
//!
//! At the upright operating point v_CE = v_MTC = 0 the relation has a kink: both branches give the
//! same force, but the eccentric slope dF_CE/dv_CE is S_ecc times the concentric one. The
//! Jacobian is therefore one-sided, one per branch; [`jacobian`] takes the branch.

use super::{
    f_isom, f_pee, hill_concentric, hill_eccentric, l_see, pow_nu, q_hatze, quadratic,
    quadratic_root, rho, Branch, HillParams, LengthForces, RootSign, ValidParams,
};

/// Index of l_CE in a [`MuscleJacobian`] row (l_CE, gamma, l_MTC, v_MTC).
pub const L_CE: usize = 0;
/// Index of gamma in a [`MuscleJacobian`] row.
pub const GAMMA: usize = 1;
/// Index of l_MTC in a [`MuscleJacobian`] row.
pub const L_MTC: usize = 2;
/// Index of v_MTC in a [`MuscleJacobian`] row.
pub const V_MTC: usize = 3;

/// Index of F_max in a [`ParamPartials`] row (F_max, l_CE,opt, l_SEE,0).
pub const F_MAX: usize = 0;
/// Index of l_CE,opt in a [`ParamPartials`] row.
pub const L_CE_OPT: usize = 1;
/// Index of l_SEE,0 in a [`ParamPartials`] row.
pub const L_SEE0: usize = 2;

/// The point of linearization of one muscle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MusclePoint {
    /// CE length l_CE (m).
    pub l_ce: f64,
    /// Hatze activation state gamma (1).
    pub gamma: f64,
    /// MTC length l_MTC (m).
    pub l_mtc: f64,
    /// MTC velocity v_MTC (m/s).
    pub v_mtc: f64,
}

/// Partial derivatives of v_CE and F_MTC with respect to (l_CE, gamma, l_MTC, v_MTC) (index
/// constants [`L_CE`] ... [`V_MTC`]) on one branch, with the value v_CE of that branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MuscleJacobian {
    /// The branch of the force-velocity relation the partials are taken on.
    pub branch: Branch,
    /// v_CE on the branch at the point (m/s).
    pub v_ce: f64,
    /// d v_CE / d(l_CE, gamma, l_MTC, v_MTC).
    pub dv: [f64; 4],
    /// d F_MTC / d(l_CE, gamma, l_MTC, v_MTC).
    pub df: [f64; 4],
    /// The force-velocity slope dF_CE/dv_CE (N s/m) of the branch.
    pub fv_slope: f64,
    /// The partials of the other outputs of [`super::evaluate`] by (l_CE, gamma, l_MTC, v_MTC),
    /// v_CE's dependence included (total derivatives along the force balance).
    pub outputs: OutputPartials,
    /// The partials by the parameters (F_max, l_CE,opt, l_SEE,0) at fixed states and inputs.
    pub by_params: ParamPartials,
}

/// d / d(F_max, l_CE,opt, l_SEE,0) (index constants [`F_MAX`], [`L_CE_OPT`], [`L_SEE0`]) of
/// v_CE, F_MTC and the other outputs at fixed states and inputs, on the Jacobian's branch (module
/// doc); the states themselves, der(gamma) and l_SEE do not depend on them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamPartials {
    /// d v_CE / d(F_max, l_CE,opt, l_SEE,0).
    pub dv: [f64; 3],
    /// d F_MTC / d(F_max, l_CE,opt, l_SEE,0).
    pub df: [f64; 3],
    /// The other outputs, v_CE's dependence included.
    pub outputs: OutputPartials<3>,
}

/// d output / d(l_CE, gamma, l_MTC, v_MTC) (N = 4) or d(F_max, l_CE,opt, l_SEE,0) (N = 3,
/// [`ParamPartials`]) of the outputs of [`super::evaluate`] besides v_CE and F_MTC
/// ([`MuscleJacobian::dv`], [`MuscleJacobian::df`]), on the Jacobian's branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputPartials<const N: usize = 4> {
    /// Hatze's activation q (M12).
    pub q: [f64; N],
    /// F_isom (M1).
    pub f_isom: [f64; N],
    /// F_PEE (M2).
    pub f_pee: [f64; N],
    /// F_SEE (M3).
    pub f_see: [f64; N],
    /// l_SEE = |l_MTC - l_CE|.
    pub l_see: [f64; N],
    /// F_CE (M6) at v_CE.
    pub f_ce: [f64; N],
    /// F_SDE (M7) at v_CE.
    pub f_sde: [f64; N],
}

/// d F_isom / d l_CE of (M1).
fn f_isom_slope(p: &ValidParams, l_ce: f64) -> f64 {
    let x = l_ce / p.l_ce_opt - 1.0;
    let (dw, nu) = if l_ce >= p.l_ce_opt {
        (p.dw_des, p.nu_des)
    } else {
        (p.dw_asc, p.nu_asc)
    };
    let a = (x / dw).abs();
    if a == 0.0 {
        return 0.0; // nu > 1 for Table 2 (nu_CE = 4); the slope vanishes at the optimum
    }
    -f_isom(p, l_ce) * nu * pow_nu(a, nu - 1.0) * x.signum() / dw / p.l_ce_opt
}

/// d F_PEE / d l_CE of (M2).
fn f_pee_slope(p: &ValidParams, l_ce: f64) -> f64 {
    let l0 = p.l_pee0();
    if l_ce >= l0 {
        p.k_pee() * p.nu_pee * pow_nu(l_ce - l0, p.nu_pee - 1.0)
    } else {
        0.0
    }
}

/// d F_SEE / d l_SEE of (M3): the tendon stiffness.
fn f_see_slope(p: &ValidParams, l_see: f64) -> f64 {
    if l_see <= p.l_see0 {
        0.0
    } else if l_see < p.l_nll() {
        p.k_see_nl() * p.nu_see() * pow_nu(l_see - p.l_see0, p.nu_see() - 1.0)
    } else {
        p.k_see_l()
    }
}

/// (dq/dgamma, dq/dl_CE) of Hatze's (M12).
fn q_slopes(p: &ValidParams, gamma: f64, l_ce: f64) -> (f64, f64) {
    let r = rho(p, l_ce);
    let rg = r * gamma;
    if rg <= 0.0 {
        return (0.0, 0.0); // clamped at 0 (M12); the clamp is not reached at an operating point
    }
    let nu = p.hatze_nu;
    let pw = pow_nu(rg, nu);
    let dq_dpw = (1.0 - p.hatze_q0) / ((1.0 + pw) * (1.0 + pw));
    let dpw_drg = nu * pow_nu(rg, nu - 1.0);
    let lr = l_ce / p.l_ce_opt;
    let k = p.hatze_k;
    let drho_dl = p.hatze_c * p.hatze_eta * (k - 1.0) * k / ((k - lr) * (k - lr)) / p.l_ce_opt;
    (dq_dpw * dpw_drg * r, dq_dpw * dpw_drg * gamma * drho_dl)
}

/// Hill parameters of the branch and their partials with respect to q and F_isom:
/// (hill, dA/dq, dA/dF, dB/dq, dB/dF).
fn hill_with_slopes(
    p: &ValidParams,
    branch: Branch,
    l_ce: f64,
    q: f64,
    fi: f64,
) -> (HillParams, [f64; 4]) {
    let con = hill_concentric(p, l_ce, q, fi);
    // (M4): A_rel = L_A A0 (1 + 3q)/4 with L_A = 1 or F_isom; B_rel = B0 (3 + 4q)/7.
    let long = l_ce >= p.l_ce_opt;
    let l_a = if long { fi } else { 1.0 };
    let ca_q = l_a * p.a_rel0 * 0.75;
    let ca_f = if long {
        p.a_rel0 * (1.0 + 3.0 * q) / 4.0
    } else {
        0.0
    };
    let cb_q = p.b_rel0 * 4.0 / 7.0;
    match branch {
        Branch::Concentric => (con, [ca_q, ca_f, cb_q, 0.0]),
        Branch::Eccentric => {
            // (M5): A_e = -F_ecc q F; B_e = k P B_c / (P + A_c), P = q F, k = (1 - F_ecc)/S_ecc.
            let ecc = hill_eccentric(p, l_ce, q, fi);
            let kk = (1.0 - p.f_ecc) / p.s_ecc;
            let pp = q * fi;
            let den = pp + con.a_rel;
            // dB_e = k [(dP B_c + P dB_c)(P + A_c) - P B_c (dP + dA_c)] / (P + A_c)^2
            let db = |dp: f64, da_c: f64, db_c: f64| {
                kk * ((dp * con.b_rel + pp * db_c) * den - pp * con.b_rel * (dp + da_c))
                    / (den * den)
            };
            let slopes = [
                -p.f_ecc * fi,
                -p.f_ecc * q,
                db(fi, ca_q, cb_q),
                db(q, ca_f, 0.0),
            ];
            (ecc, slopes)
        }
    }
}

/// The one-sided Jacobian of v_CE and F_MTC on `branch` at `pt` (module doc). v_CE is the
/// branch's root of the force balance (M9) ((M10) steps 1 or 2, the minus root for the concentric
/// branch, the plus root for the eccentric one), whether or not (M10) would select this branch
/// there: at the kink v_CE = 0 both roots vanish and each branch gives its one-sided derivative.
pub fn jacobian(p: &ValidParams, pt: &MusclePoint, branch: Branch) -> MuscleJacobian {
    let MusclePoint {
        l_ce,
        gamma,
        l_mtc,
        v_mtc,
    } = *pt;
    let q = q_hatze(p, gamma, l_ce);
    let lf = LengthForces::new(p, l_ce, l_mtc);
    let fi = lf.f_isom;
    let (hill, [a_q, a_f, b_q, b_f]) = hill_with_slopes(p, branch, l_ce, q, fi);
    let sign = match branch {
        Branch::Concentric => RootSign::Minus,
        Branch::Eccentric => RootSign::Plus,
    };
    let (v, _) = quadratic_root(&quadratic(p, hill, q, &lf, v_mtc), sign);

    // (M6) F_CE = F_max (N / D - A), N = q F_isom + A, D = 1 - v / (l_opt B).
    let lb = p.l_ce_opt * hill.b_rel;
    let nn = q * fi + hill.a_rel;
    let dd = 1.0 - v / lb;
    let f_ce = p.f_max * (nn / dd - hill.a_rel);
    let fce_v = p.f_max * nn / (dd * dd * lb);
    let dnd_db = -nn / (dd * dd) * v / (lb * hill.b_rel); // d(N/D)/dB
    let fce_q = p.f_max * ((fi + a_q) / dd + dnd_db * b_q - a_q);
    let fce_f = p.f_max * ((q + a_f) / dd + dnd_db * b_f - a_f);
    let (q_g, q_l) = q_slopes(p, gamma, l_ce);
    let fi_l = f_isom_slope(p, l_ce);

    // Total partials at fixed v, over z = (l_CE, gamma, l_MTC, v_MTC).
    let fce_z = [fce_q * q_l + fce_f * fi_l, fce_q * q_g, 0.0, 0.0];
    let fpee_z = [f_pee_slope(p, l_ce), 0.0, 0.0, 0.0];
    let s = if l_mtc >= l_ce { 1.0 } else { -1.0 }; // d l_SEE / d l_MTC, (M3) l_SEE = |l_MTC - l_CE|
    let k_see = f_see_slope(p, lf.l_see);
    let fsee_z = [-s * k_see, 0.0, s * k_see, 0.0];
    let w_z = [0.0, 0.0, 0.0, 1.0]; // W = v_MTC - v_CE

    // (M7) F_SDE = d (S) W, S = (1 - R_SE)(F_CE + F_PEE)/F_max + R_SE.
    let d = p.d_se_max();
    let ss = (1.0 - p.r_se) * (f_ce + lf.f_pee) / p.f_max + p.r_se;
    let w = v_mtc - v;
    let sde = |dfce: f64, dfpee: f64, dw: f64| {
        d * ((1.0 - p.r_se) / p.f_max * (dfce + dfpee) * w + ss * dw)
    };
    let fsde_v = sde(fce_v, 0.0, -1.0);
    let r_v = fsde_v - fce_v; // dR/dv (F_SEE and F_PEE do not depend on v)
    let mut dv = [0.0; 4];
    let mut df = [0.0; 4];
    let mut d_fce = [0.0; 4];
    let mut d_fsde = [0.0; 4];
    for z in 0..4 {
        let fsde_z = sde(fce_z[z], fpee_z[z], w_z[z]);
        let r_z = fsee_z[z] + fsde_z - fce_z[z] - fpee_z[z];
        dv[z] = -r_z / r_v;
        df[z] = fsee_z[z] + fsde_z + fsde_v * dv[z];
        d_fce[z] = fce_z[z] + fce_v * dv[z];
        d_fsde[z] = fsde_z + fsde_v * dv[z];
    }
    // By the parameters at fixed states, inputs and v (module doc), then along the balance.
    let lr = l_ce / p.l_ce_opt;
    let fpee_p = [lf.f_pee / p.f_max, -lr * fpee_z[0], 0.0];
    let fce_p = [
        f_ce / p.f_max,
        -(l_ce * fce_z[0] + v * fce_v) / p.l_ce_opt,
        0.0,
    ];
    let fsee_p = [0.0, 0.0, -(lf.l_see / p.l_see0) * k_see];
    // (M7) with d_SE,max = D_SE F_max A_rel,0 / (l_CE,opt B_rel,0). S depends on F_CE / F_max
    // and F_PEE / F_max, which do not move with F_max, so dF_SDE/dF_max = F_SDE / F_max; by
    // l_CE,opt both d_SE,max and S move.
    let fsde_p = [
        d * ss * w / p.f_max,
        -d / p.l_ce_opt * ss * w + sde(fce_p[1], fpee_p[1], 0.0),
        0.0,
    ];
    let mut by_params = ParamPartials {
        dv: [0.0; 3],
        df: [0.0; 3],
        outputs: OutputPartials {
            q: [0.0, -lr * q_l, 0.0],
            f_isom: [0.0, -lr * fi_l, 0.0],
            f_pee: fpee_p,
            f_see: fsee_p,
            l_see: [0.0; 3],
            f_ce: [0.0; 3],
            f_sde: [0.0; 3],
        },
    };
    for k in 0..3 {
        let r_p = fsee_p[k] + fsde_p[k] - fce_p[k] - fpee_p[k];
        let dv_p = -r_p / r_v;
        by_params.dv[k] = dv_p;
        by_params.df[k] = fsee_p[k] + fsde_p[k] + fsde_v * dv_p;
        by_params.outputs.f_ce[k] = fce_p[k] + fce_v * dv_p;
        by_params.outputs.f_sde[k] = fsde_p[k] + fsde_v * dv_p;
    }
    MuscleJacobian {
        branch,
        v_ce: v,
        dv,
        df,
        fv_slope: fce_v,
        outputs: OutputPartials {
            q: [q_l, q_g, 0.0, 0.0],
            f_isom: [fi_l, 0.0, 0.0, 0.0],
            f_pee: fpee_z,
            f_see: fsee_z,
            l_see: [-s, 0.0, s, 0.0],
            f_ce: d_fce,
            f_sde: d_fsde,
        },
        by_params,
    }
}

/// The partials of the static equilibrium's residual S = F_SEE(l_MTC - l_CE) - q F_max F_isom -
/// F_PEE ([`super::equilibrium_residual`], v_CE = v_MTC = 0) at (`gamma`, `l_mtc`, `l_ce`): what
/// the initial CE length's sensitivity dl_CE,0/dz = -(dS/dz) / (dS/dl_CE) needs (implicit
/// function theorem on S(l_CE,0) = 0). The parameters' columns by the scalings of the module doc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquilibriumPartials {
    /// dS / d(l_CE, gamma, l_MTC) (N/m, N, N/m).
    pub by_state: [f64; 3],
    /// dS / d(F_max, l_CE,opt, l_SEE,0) (index constants [`F_MAX`], [`L_CE_OPT`], [`L_SEE0`]).
    pub by_params: [f64; 3],
}

/// [`EquilibriumPartials`] at (`gamma`, `l_mtc`, `l_ce`).
pub fn equilibrium_partials(
    p: &ValidParams,
    gamma: f64,
    l_mtc: f64,
    l_ce: f64,
) -> EquilibriumPartials {
    let q = q_hatze(p, gamma, l_ce);
    let fi = f_isom(p, l_ce);
    let (q_g, q_l) = q_slopes(p, gamma, l_ce);
    let fi_l = f_isom_slope(p, l_ce);
    let fpee_l = f_pee_slope(p, l_ce);
    let s = if l_mtc >= l_ce { 1.0 } else { -1.0 };
    let l_see = l_see(l_mtc, l_ce);
    let k_see = f_see_slope(p, l_see);
    // The CE and PEE part C = q F_max F_isom + F_PEE, a function of l_CE / l_CE,opt (and of
    // F_max linearly): dC/dl_CE,opt = -(l_CE / l_CE,opt) dC/dl_CE.
    let c_l = p.f_max * (q_l * fi + q * fi_l) + fpee_l;
    EquilibriumPartials {
        by_state: [-s * k_see - c_l, -p.f_max * q_g * fi, s * k_see],
        by_params: [
            -q * fi - f_pee(p, l_ce) / p.f_max,
            l_ce / p.l_ce_opt * c_l,
            -(l_see / p.l_see0) * k_see,
        ],
    }
}
