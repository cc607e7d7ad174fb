//! The CE velocity from the force balance of the muscle-tendon unit (Haeufle et al. 2014):
//! F_SEE + F_SDE = F_CE + F_PEE with the Hill relation of either branch is a quadratic in v_CE,
//! C2 v_CE^2 + C1 v_CE + C0 = 0; its root on the matching branch is v_CE.

use super::forces::{hill_concentric, hill_eccentric, HillParams, LengthForces};
use super::ValidParams;
use serde::{Deserialize, Serialize};

/// Coefficients of the force balance F_SEE + F_SDE = F_CE + F_PEE written as
/// C2 v_CE^2 + C1 v_CE + C0 = 0 (Haeufle 2014), and D0 (see [`quadratic`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quadratic {
    /// C2, the coefficient of v_CE^2.
    pub c2: f64,
    /// C1, the coefficient of v_CE.
    pub c1: f64,
    /// C0, the constant term.
    pub c0: f64,
    /// D0 (see [`quadratic`]).
    pub d0: f64,
}

/// The coefficients (Haeufle 2014), for the Hill parameters of either branch, the activation q
/// and the length-dependent forces `f` ([`LengthForces`]):
/// D0 = l_opt B_rel d_SE,max (R_SE + (1 - R_SE)(q F_isom + F_PEE/F_max));
/// C2 = d_SE,max (R_SE - (A_rel - F_PEE/F_max)(1 - R_SE));
/// C1 = -C2 v_MTC - D0 - F_SEE + F_PEE - F_max A_rel;
/// C0 = D0 v_MTC + l_opt B_rel (F_SEE - F_PEE - F_max q F_isom).
#[inline(always)]
pub fn quadratic(
    p: &ValidParams,
    hill: HillParams,
    q: f64,
    f: &LengthForces,
    v_mtc: f64,
) -> Quadratic {
    let (f_isom, f_see, f_pee) = (f.f_isom, f.f_see, f.f_pee);
    let d = p.d_se_max();
    let lb = p.l_ce_opt * hill.b_rel;
    let pee_rel = f_pee / p.f_max;
    let d0 = lb * d * (p.r_se + (1.0 - p.r_se) * (q * f_isom + pee_rel));
    let c2 = d * (p.r_se - (hill.a_rel - pee_rel) * (1.0 - p.r_se));
    let c1 = -c2 * v_mtc - d0 - f_see + f_pee - p.f_max * hill.a_rel;
    let c0 = d0 * v_mtc + lb * (f_see - f_pee - p.f_max * q * f_isom);
    Quadratic { c2, c1, c0, d0 }
}

/// Which root of the quadratic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RootSign {
    /// (-C1 - sqrt(C1^2 - 4 C2 C0)) / (2 C2): the concentric branch.
    Minus,
    /// (-C1 + sqrt(C1^2 - 4 C2 C0)) / (2 C2): the eccentric branch.
    Plus,
}

/// How a v_CE was obtained. Everything except `Quadratic` and `Linear` is a numerical event that
/// the caller should log; the value returned is still finite.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub enum VceFlag {
    /// Regular root of the quadratic.
    #[default]
    Quadratic,
    /// C2 == 0: the linear equation C1 v + C0 = 0 was solved.
    Linear,
    /// C1^2 - 4 C2 C0 < 0: no real root; the vertex v = -C1/(2 C2) (the real part of both roots,
    /// where the residual of the quadratic is smallest) was taken. Carries the discriminant.
    NegativeDiscriminant {
        /// C1^2 - 4 C2 C0.
        discriminant: f64,
    },
    /// C2 == 0 and C1 == 0: no solution for v; v_CE = 0 was taken.
    Degenerate,
    /// The concentric root was > 0 but the eccentric root was <= 0 (a non-monotone force
    /// balance): v_CE = 0, where both branches agree, was taken.
    BranchMismatch,
}

impl VceFlag {
    /// True for the numerical events (not `Quadratic`/`Linear`).
    pub fn is_event(&self) -> bool {
        !matches!(self, VceFlag::Quadratic | VceFlag::Linear)
    }
}

/// The selected root of C2 v^2 + C1 v + C0 = 0, computed without cancellation (when -C1 and the
/// signed square root have opposite signs the equivalent form 2 C0 / (-C1 -+ sqrt) is used).
/// Degenerate cases are flagged, never NaN for finite coefficients.
#[inline(always)]
pub fn quadratic_root(c: &Quadratic, sign: RootSign) -> (f64, VceFlag) {
    if c.c2 == 0.0 {
        if c.c1 == 0.0 {
            return (0.0, VceFlag::Degenerate);
        }
        return (-c.c0 / c.c1, VceFlag::Linear);
    }
    let disc = c.c1 * c.c1 - 4.0 * c.c2 * c.c0;
    if disc < 0.0 {
        return (
            -c.c1 / (2.0 * c.c2),
            VceFlag::NegativeDiscriminant { discriminant: disc },
        );
    }
    let s = match sign {
        RootSign::Minus => -1.0,
        RootSign::Plus => 1.0,
    };
    let sq = s * disc.sqrt();
    if -c.c1 * s >= 0.0 {
        ((-c.c1 + sq) / (2.0 * c.c2), VceFlag::Quadratic)
    } else {
        (2.0 * c.c0 / (-c.c1 - sq), VceFlag::Quadratic)
    }
}

/// Which branch of the force-velocity relation a v_CE lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Branch {
    /// v_CE <= 0: the concentric (shortening) branch.
    #[default]
    Concentric,
    /// v_CE > 0: the eccentric (lengthening) branch.
    Eccentric,
}

/// Result of [`solve_v_ce`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VceSolution {
    /// v_CE (m/s, negative = shortening).
    pub v_ce: f64,
    /// The branch of the force-velocity relation it lies on.
    pub branch: Branch,
    /// How it was found.
    pub flag: VceFlag,
}

/// v_CE from the force balance F_SEE + F_SDE = F_CE + F_PEE (Haeufle 2014) at CE length `l_ce`
/// with the length-dependent forces `f` (normally `LengthForces::new(p, l_ce, l_mtc)`), the
/// activation `q` (normally [`super::q_hatze`]) and the MTC velocity `v_mtc`: the minus root of
/// [`quadratic`] with the concentric Hill parameters; if that is > 0, the plus root with the
/// eccentric ones ([`hill_eccentric`]).
#[inline(always)]
pub fn solve_v_ce(p: &ValidParams, l_ce: f64, q: f64, f: &LengthForces, v_mtc: f64) -> VceSolution {
    let con = quadratic(p, hill_concentric(p, l_ce, q, f.f_isom), q, f, v_mtc);
    // Both roots are computed before either is looked at: the eccentric one does not depend on
    // the concentric one, so the processor overlaps the two chains of divisions and square roots
    // (the same operations, so the same numbers, as computing it only when it is needed).
    let ecc = quadratic(p, hill_eccentric(p, l_ce, q, f.f_isom), q, f, v_mtc);
    let (v, flag) = quadratic_root(&con, RootSign::Minus);
    let (v_e, flag_e) = quadratic_root(&ecc, RootSign::Plus);
    if v <= 0.0 {
        return VceSolution {
            v_ce: v,
            branch: Branch::Concentric,
            flag,
        };
    }
    let (v, flag) = (v_e, flag_e);
    if v > 0.0 {
        VceSolution {
            v_ce: v,
            branch: Branch::Eccentric,
            flag,
        }
    } else {
        VceSolution {
            v_ce: 0.0,
            branch: Branch::Concentric,
            flag: VceFlag::BranchMismatch,
        }
    }
}
