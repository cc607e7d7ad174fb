//! Linear stability of the stance loops of section 2.5 of the paper (the pendulum of
//! docs/models/pendulum.md with the delayed controller of docs/models/delay_pid.md, driven by the
//! torque generator or the muscle pair of docs/models/muscle.md) at the upright.
//!
//! 1. The loop is linearized at theta = 0 into a linear retarded DDE
//!    x'(t) = A0 x(t) + sum_k A_k x(t - tau_k) ([`loops`], [`muscle_lin`], [`dde`]).
//! 2. Its rightmost characteristic roots come from the Chebyshev collocation of the
//!    infinitesimal generator (Breda, Maset, Vermiglio 2005, SIAM J. Sci. Comput. 27:482;
//!    [`collocation`]) with N intervals, and the rightmost few are refined by Newton's method on
//!    det M(s) = 0 (M the characteristic matrix).
//! 3. Verdict ([`Verdict`]): stable if every root has Re s < -[`MARGINAL_TOL`], unstable if one
//!    has Re s > [`MARGINAL_TOL`], else marginal. This is the stability of the linearization: the
//!    upright is locally asymptotically stable if the verdict is stable, and unstable if it is
//!    unstable (the sin theta, clamp and anti-windup non-linearities do not act at the upright).
//! 4. The muscles' force-velocity relation has a kink at v_CE = 0, where the upright sits: the
//!    linearization is one-sided. [`muscle_loop`] gives the spectrum for both muscles on the
//!    concentric branch, both on the eccentric branch, and mixed (flexor concentric, extensor
//!    eccentric; by the mirror symmetry beta -> -beta the other mix has the same spectrum; it is
//!    what an antagonistic oscillation meets, one muscle shortening while the other lengthens).
//!    The loop switches between these frozen-branch linear systems as the velocities change sign;
//!    [`MuscleSpectra::verdict`] is "stable" only if every branch combination is stable (the
//!    worst root decides), which is the conservative reading. Frozen-branch stability is neither
//!    necessary nor sufficient for the switching system in general; when all branches agree the
//!    verdict does not depend on which side of the kink the motion is on. Measured: from a small
//!    tilt, the non-linear monolithic reference (`stance::reference`) decays with the rightmost
//!    roots of the mixed branch (to 0.001-0.01 1/s, `tests_sim`), not with those of the others.
//!
//! Not modelled: the co-simulation's sampling and holds (1 ms steps in E5; their effect on beta
//! is the coupling error of E5, below 1 %), and the FMU's backward difference for delays shorter
//! than a step.
//!
//! The module lives in the root crate rather than in `hill_physics`: it needs the E5 calibration
//! (`stance`, `experiments::e5`) and `nalgebra`, which the FMU binaries built from `hill_physics`
//! have no use for. It calls only the physics' laws (no FMI).
//!
//! [`scan`] maps the rightmost real part over a Kp x Kd grid; [`e6maps`] does so on the E6 gain
//! maps' own grids and counts where simulation and theory agree (`hill e6-theory`); [`report`]
//! tabulates the paper's gains (`hill stability`); [`fmi_loop`] analyses the loop of an
//! experiment file through its FMUs' directional derivatives (`hill stability <file>`).

pub mod collocation;
pub mod dde;
pub mod delay;
pub mod e6agree;
pub mod e6arm;
pub mod e6maps;
pub mod fmi_loop;
pub mod loops;
/// The muscle's partial derivatives, defined once in the physics ([`hill_physics::muscle::partials`]).
pub use hill_physics::muscle::partials as muscle_lin;
pub mod report;
pub mod response;
pub mod scan;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_e6;
#[cfg(test)]
mod tests_muscle;
#[cfg(test)]
mod tests_sim;

pub use dde::{LinearDde, C64};
pub use scan::{gain_map, GainMap};

use anyhow::{anyhow, Result};
use hill_physics::delay_pid::DelayPidParams;
use hill_physics::muscle::{Branch, MuscleParams};
use hill_physics::pendulum::PendulumParams;

/// |Re s| at or below this (1/s) counts as marginal: a time constant beyond 10^7 s.
pub const MARGINAL_TOL: f64 = 1e-7;

/// How the derivative term e_dot of (D3) is formed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Derivative {
    /// e_dot = -d/dt beta(t - delay), the exact slope of the delayed signal (the monolithic
    /// reference `stance::reference` reads it from a Hermite interpolant).
    Exact,
    /// e_dot = -(beta(t - delay) - beta(t - delay - step)) / step: the delay_pid FMU's slope of the
    /// piecewise-linear history at a sample time (D3) with communication step `step`, for
    /// delay >= step.
    BackwardDifference { step: f64 },
}

/// Options of the analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Collocation intervals N (N + 1 Chebyshev nodes on [-tau_max, 0]).
    pub collocation: usize,
    /// The derivative law.
    pub derivative: Derivative,
    /// Refine the rightmost [`REFINED`] roots by Newton's method.
    pub refine: bool,
}

/// The rightmost roots refined by Newton (conjugates counted separately).
pub const REFINED: usize = 6;

impl Options {
    /// N = 16, the FMU's derivative at the communication step `step` (s) of the loop's master
    /// (the E5 and E6 files: 1 ms), Newton refinement. Measured: without refinement the
    /// rightmost roots of the muscle loop (Kp 0 ... 4, Kd 0 ... 2, every branch) agree with
    /// N = 64 to 1e-11 for N >= 10; those of the torque loop at the paper's P gain to 5e-14 for
    /// N >= 6 (`collocation_converges_spectrally_in_n`). One muscle spectrum takes about 12 ms
    /// (Schur form of a 119 x 119 matrix).
    pub fn at_step(step: f64) -> Self {
        Self {
            collocation: 16,
            derivative: Derivative::BackwardDifference { step },
            refine: true,
        }
    }
}

/// The verdict on a spectrum (module doc, 3.).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Stable,
    Marginal,
    Unstable,
}

impl Verdict {
    /// The verdict for the rightmost real part `re`.
    pub fn of(re: f64) -> Self {
        if re > MARGINAL_TOL {
            Self::Unstable
        } else if re < -MARGINAL_TOL {
            Self::Stable
        } else {
            Self::Marginal
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Stable => "stable",
            Self::Marginal => "marginal",
            Self::Unstable => "unstable",
        }
    }
}

/// Relative residual ([`LinearDde::residual`]) below which a collocation eigenvalue counts as a
/// resolved characteristic root. Eigenvalues of large modulus (beyond about N / tau_max) are
/// artefacts of the discretization; their residuals are of order 0.1 and more.
pub const RESOLVED: f64 = 1e-6;

/// Characteristic roots of a loop, rightmost first.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// The resolved roots by decreasing real part: the collocation eigenvalues, the first
    /// [`REFINED`] replaced by their Newton refinement (when it converged near the collocation
    /// value), without the unresolved ones (residual above [`RESOLVED`]).
    pub roots: Vec<C64>,
    /// Relative residual of the rightmost root ([`LinearDde::residual`]).
    pub residual: f64,
    /// Collocation eigenvalues left out as unresolved.
    pub unresolved: usize,
    /// Collocation intervals N used.
    pub collocation: usize,
}

impl Spectrum {
    /// The roots of `dde` (module doc, 2.). Refuses (asks for a larger N) when an unresolved
    /// eigenvalue lies to the right of the rightmost resolved root.
    pub fn of(dde: &LinearDde, opt: &Options) -> Result<Self> {
        let mut all = collocation::collocation_roots(dde, opt.collocation)?;
        if opt.refine {
            for r in all.iter_mut().take(REFINED) {
                if let Ok((s, _)) = dde.newton(*r, 50) {
                    if (s - *r).norm() <= 1e-2 * (1.0 + r.norm()) {
                        *r = s;
                    }
                }
            }
            all.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
        }
        let (mut roots, mut residual, mut worst_unresolved) = (Vec::new(), 0.0, None);
        for s in all.iter() {
            let res = dde.residual(*s);
            if res <= RESOLVED {
                if roots.is_empty() {
                    residual = res;
                }
                roots.push(*s);
            } else if worst_unresolved.is_none() {
                worst_unresolved = Some(*s);
            }
        }
        if let (Some(u), Some(r)) = (worst_unresolved, roots.first()) {
            if u.re > r.re + MARGINAL_TOL {
                return Err(anyhow!(
                    "the collocation eigenvalue {u} right of the rightmost resolved root {r} is \
                     not resolved with N = {}: increase N",
                    opt.collocation
                ));
            }
        }
        if roots.is_empty() && !all.is_empty() {
            return Err(anyhow!(
                "no collocation eigenvalue is resolved with N = {}: increase N",
                opt.collocation
            ));
        }
        Ok(Self {
            unresolved: all.len() - roots.len(),
            roots,
            residual,
            collocation: opt.collocation,
        })
    }

    /// The rightmost root (the first; 0 for an empty spectrum).
    pub fn rightmost(&self) -> C64 {
        self.roots.first().copied().unwrap_or_default()
    }

    /// The spectral abscissa: the largest real part.
    pub fn abscissa(&self) -> f64 {
        self.rightmost().re
    }

    pub fn verdict(&self) -> Verdict {
        Verdict::of(self.abscissa())
    }
}

/// The spectra of the muscle loop on the branch combinations of the kink (module doc, 4.).
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleSpectra {
    /// Both muscles on the concentric branch.
    pub concentric: Spectrum,
    /// Both muscles on the eccentric branch.
    pub eccentric: Spectrum,
    /// Flexor concentric, extensor eccentric (= flexor eccentric, extensor concentric).
    pub mixed: Spectrum,
}

impl MuscleSpectra {
    /// The three spectra with their names.
    pub fn branches(&self) -> [(&'static str, &Spectrum); 3] {
        [
            ("concentric", &self.concentric),
            ("eccentric", &self.eccentric),
            ("mixed", &self.mixed),
        ]
    }

    /// The largest spectral abscissa of the branch combinations.
    pub fn abscissa(&self) -> f64 {
        self.branches()
            .iter()
            .fold(f64::NEG_INFINITY, |m, (_, s)| m.max(s.abscissa()))
    }

    /// Stable only if every branch combination is stable (the worst root decides).
    pub fn verdict(&self) -> Verdict {
        Verdict::of(self.abscissa())
    }

    /// True when all branch combinations have the same verdict.
    pub fn branches_agree(&self) -> bool {
        let v = self.concentric.verdict();
        v == self.eccentric.verdict() && v == self.mixed.verdict()
    }
}

/// The torque loop (pendulum, controller `c` with its delay and gains, torque generator).
pub fn torque_loop(p: &PendulumParams, c: &DelayPidParams, opt: &Options) -> Result<Spectrum> {
    Spectrum::of(&loops::torque_dde(p, c, opt.derivative)?, opt)
}

/// The muscle loop (pendulum with r_moment and l_MTC0 of `p`, the muscles `m`, controller `c` with
/// its delay, gains, u0 and stim_gain) on the three branch combinations of the kink.
pub fn muscle_loop(
    p: &PendulumParams,
    m: &MuscleParams,
    c: &DelayPidParams,
    opt: &Options,
) -> Result<MuscleSpectra> {
    let spectrum = |f: Branch, e: Branch| -> Result<Spectrum> {
        Spectrum::of(&loops::muscle_dde(p, m, c, opt.derivative, f, e)?, opt)
    };
    Ok(MuscleSpectra {
        concentric: spectrum(Branch::Concentric, Branch::Concentric)?,
        eccentric: spectrum(Branch::Eccentric, Branch::Eccentric)?,
        mixed: spectrum(Branch::Concentric, Branch::Eccentric)?,
    })
}
