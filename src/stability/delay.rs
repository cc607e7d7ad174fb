//! The feedback delay swept (E5's "copes better with the 0.1 s delay", section 2.5): per actuator
//! and controller, the fraction of stable gains in a gain range and the critical delays, from the
//! linearization at the upright ([`super::torque_loop`], [`super::muscle_loop`]).
//!
//! - P: the Kp range (Kd = 0), the controller in its P mode;
//! - PID: the Kp x Kd range with the paper's Ki (torque 50 N m/(rad s), muscles 0.3 1/(rad s)).
//!
//! A gain counts as stable when its verdict is [`Verdict::Stable`] (muscles: on every branch
//! combination of the kink, checked one after the other and stopped at the first that is not).
//! The fraction is the share of stable grid points. The critical delay with any stable gain is
//! the largest delay of the delay grid with a stable grid point (so it is limited by both
//! grids); the critical delay of one gain pair is bisected between the grid delays to 1e-5 s.
//!
//! Closed forms (tests): the torque P loop J theta'' = m g h theta - Kp theta(t - tau) is
//! unstable for every tau > 0 and every Kp (fraction 0); without delay the PD is stable exactly
//! for Kp > m g h and Kd > 0; the torque PD is stabilizable for tau < sqrt(2 J / (m g h))
//! (Stepan 2009, Phil. Trans. R. Soc. A 367:1195), its stable region shrinking to
//! (Kp, Kd) = (m g h, m g h tau) there.

use super::{loops, Options, Spectrum, Verdict};
use anyhow::Result;
use hill_physics::delay_pid::{ControllerMode, DelayPidParams};
use hill_physics::muscle::{Branch, MuscleParams};
use hill_physics::pendulum::PendulumParams;

/// The plant a sweep acts on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Plant<'a> {
    Torque(&'a PendulumParams),
    Muscles(&'a PendulumParams, &'a MuscleParams),
}

/// Whether the loop with controller `c` is linearly stable (module doc). An unresolved spectrum
/// (too few collocation nodes) is retried with twice the nodes, once.
pub fn is_stable(plant: Plant, c: &DelayPidParams, opt: &Options) -> Result<bool> {
    let spectrum = |dde: &super::LinearDde| -> Result<Spectrum> {
        Spectrum::of(dde, opt).or_else(|_| {
            Spectrum::of(
                dde,
                &Options {
                    collocation: 2 * opt.collocation,
                    ..*opt
                },
            )
        })
    };
    match plant {
        Plant::Torque(p) => {
            Ok(spectrum(&loops::torque_dde(p, c, opt.derivative)?)?.verdict() == Verdict::Stable)
        }
        Plant::Muscles(p, m) => {
            for (f, e) in [
                (Branch::Concentric, Branch::Concentric),
                (Branch::Concentric, Branch::Eccentric),
                (Branch::Eccentric, Branch::Eccentric),
            ] {
                let dde = loops::muscle_dde(p, m, c, opt.derivative, f, e)?;
                if spectrum(&dde)?.verdict() != Verdict::Stable {
                    return Ok(false);
                }
            }
            Ok(true)
        }
    }
}

/// `base` with the delay and the gains (P: the P mode with kp; PID: the PID with kp, kd and
/// base's Ki).
pub fn controller(
    base: &DelayPidParams,
    mode: ControllerMode,
    delay: f64,
    kp: f64,
    kd: f64,
) -> DelayPidParams {
    DelayPidParams {
        controller: mode,
        delay,
        kp,
        kd: if mode == ControllerMode::P { 0.0 } else { kd },
        ..*base
    }
}

/// The fraction of stable gains at `delay`: over `kp` (P) or `kp` x `kd` (PID); with the
/// number of stable points and of points.
pub fn stable_fraction(
    plant: Plant,
    base: &DelayPidParams,
    mode: ControllerMode,
    delay: f64,
    kp: &[f64],
    kd: &[f64],
    opt: &Options,
) -> Result<(usize, usize)> {
    let cells: Vec<(f64, f64)> = if mode == ControllerMode::P {
        kp.iter().map(|&p| (p, 0.0)).collect()
    } else {
        kp.iter()
            .flat_map(|&p| kd.iter().map(move |&d| (p, d)))
            .collect()
    };
    let stable = crate::par::map(&cells, |&(p, d)| {
        is_stable(plant, &controller(base, mode, delay, p, d), opt)
    })
    .into_iter()
    .collect::<Result<Vec<bool>>>()?;
    Ok((stable.iter().filter(|s| **s).count(), cells.len()))
}

/// The largest delay at which `stable(delay)` holds: the last stable delay of the increasing
/// grid `delays`, then bisected towards the next grid delay to 1e-5 s. None when no grid delay
/// is stable; the last grid delay when it is stable (the critical delay is at least that).
pub fn critical_delay(delays: &[f64], stable: impl Fn(f64) -> Result<bool>) -> Result<Option<f64>> {
    let mut last = None;
    for (k, &d) in delays.iter().enumerate() {
        if stable(d)? {
            last = Some(k);
        }
    }
    let Some(k) = last else {
        return Ok(None);
    };
    let Some(&next) = delays.get(k + 1) else {
        return Ok(Some(delays[k]));
    };
    let (mut lo, mut hi) = (delays[k], next);
    while hi - lo > 1e-5 {
        let mid = 0.5 * (lo + hi);
        if stable(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(Some(lo))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiments::e5::STEP;
    use crate::stability::Derivative;

    fn pend() -> PendulumParams {
        PendulumParams::default()
    }

    fn mgh() -> f64 {
        let p = pend();
        p.m * p.g * p.h_cog
    }

    fn exact() -> Options {
        Options {
            derivative: Derivative::Exact,
            collocation: 12,
            ..Options::at_step(STEP)
        }
    }

    fn pd() -> DelayPidParams {
        DelayPidParams {
            ki: 0.0,
            ..DelayPidParams::default()
        }
    }

    #[test]
    fn torque_p_has_no_stable_gain_for_any_positive_delay() {
        let p = pend();
        let kp: Vec<f64> = (0..=20).map(|i| 100.0 * i as f64).collect();
        for delay in [0.0, 0.01, 0.1, 0.3] {
            let (n, _) = stable_fraction(
                Plant::Torque(&p),
                &pd(),
                ControllerMode::P,
                delay,
                &kp,
                &[],
                &exact(),
            )
            .unwrap_or_else(|e| panic!("{e}"));
            // At delay 0 the loop is at best marginal (J s^2 + Kp - m g h: imaginary roots).
            assert_eq!(n, 0, "delay {delay}");
        }
    }

    #[test]
    fn delay_free_pd_is_stable_exactly_for_kp_above_mgh_and_kd_above_0() {
        let p = pend();
        let kp: Vec<f64> = (0..=10).map(|i| 100.0 * i as f64 + 7.0).collect();
        let kd = [0.0, 10.0, 100.0, 500.0];
        let (n, total) = stable_fraction(
            Plant::Torque(&p),
            &pd(),
            ControllerMode::Pid,
            0.0,
            &kp,
            &kd,
            &exact(),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let expect = kp.iter().filter(|&&k| k > mgh()).count() * 3;
        assert_eq!((n, total), (expect, 44));
    }

    #[test]
    fn torque_pd_critical_delay_is_sqrt_2j_over_mgh() {
        let p = pend();
        let tau_c = (2.0 * p.j / mgh()).sqrt();
        // Below tau_c the stable region is a thin patch right of Kp = m g h near Kd = m g h tau
        // (at 0.9 tau_c about 6 N m wide in Kp, Kd from m g h tau to about 1.2 m g h tau).
        // Above tau_c no gain is stable.
        let stable_near = |tau: f64| -> bool {
            let mut any = false;
            for i in 1..=12 {
                for j in 0..=20 {
                    let kp = mgh() + 0.5 * i as f64;
                    let kd = mgh() * tau * (1.0 + 0.01 * j as f64);
                    let c = controller(&pd(), ControllerMode::Pid, tau, kp, kd);
                    any |= is_stable(Plant::Torque(&p), &c, &exact()).unwrap_or(false);
                }
            }
            any
        };
        assert!(
            stable_near(0.9 * tau_c),
            "stabilizable below tau_c = {tau_c}"
        );
        assert!(
            !stable_near(1.05 * tau_c),
            "not stabilizable above tau_c = {tau_c}"
        );
    }

    #[test]
    fn critical_delay_bisects_the_last_transition() {
        let delays = [0.0, 0.1, 0.2, 0.3];
        let c = critical_delay(&delays, |d| Ok(d < 0.1234)).unwrap_or_else(|e| panic!("{e}"));
        assert!(c.is_some_and(|c| (c - 0.1234).abs() < 2e-5), "{c:?}");
        let none = critical_delay(&delays, |_| Ok(false)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(none, None);
        let all = critical_delay(&delays, |_| Ok(true)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(all, Some(0.3));
    }

    /// The sweep's coarse collocation (N = 12) gives the verdicts of N = 24 at the largest delay.
    #[test]
    fn coarse_collocation_agrees_with_a_finer_one_at_0_3_s() {
        let p = pend();
        let m = MuscleParams::default();
        let cal = crate::experiments::e5::calibration().unwrap_or_else(|e| panic!("{e}"));
        let pm = PendulumParams {
            r_moment: cal.r_moment,
            l_mtc0: cal.l_mtc0,
            ..pend()
        };
        let base = crate::stance::paper_controller(
            crate::stance::Actuator::Muscles,
            ControllerMode::Pid,
            0.3,
            &cal,
        );
        let coarse = Options {
            collocation: 12,
            ..Options::at_step(STEP)
        };
        let fine = Options {
            collocation: 24,
            ..Options::at_step(STEP)
        };
        for (kp, kd) in [(0.5, 0.2), (1.0, 0.3), (2.0, 1.0), (0.2, 0.0)] {
            let c = controller(&base, ControllerMode::Pid, 0.3, kp, kd);
            let a =
                is_stable(Plant::Muscles(&pm, &m), &c, &coarse).unwrap_or_else(|e| panic!("{e}"));
            let b = is_stable(Plant::Muscles(&pm, &m), &c, &fine).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(a, b, "muscles Kp {kp} Kd {kd}");
        }
        let tb = crate::stance::paper_controller(
            crate::stance::Actuator::Torque,
            ControllerMode::Pid,
            0.3,
            &cal,
        );
        for (kp, kd) in [(600.0, 150.0), (500.0, 500.0)] {
            let c = controller(&tb, ControllerMode::Pid, 0.3, kp, kd);
            let a = is_stable(Plant::Torque(&p), &c, &coarse).unwrap_or_else(|e| panic!("{e}"));
            let b = is_stable(Plant::Torque(&p), &c, &fine).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(a, b, "torque Kp {kp} Kd {kd}");
        }
    }
}
