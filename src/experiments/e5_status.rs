//! The simulated status of a stance run (E5, Fig. 4): `settled`, `growing`, `toppled` or `failed`,
//! decided on a run of [`LONG_STOP`] s rather than by "upright at 20 s".
//!
//! The foot perturbations keep forcing the loop (the sines for ever, the ramp holds its end value
//! after 1 s), so a stable loop does not return to rest: it settles onto the forced response,
//! which repeats with the forcing's period T (any T for the ramp's constant end value). The test
//! therefore looks at the part of beta that does not repeat, the residual
//! d(t) = beta(t) - beta(t - T), with T = 1 s for the ramp and the 1 Hz sine and 10 s for the
//! 0.1 Hz sine ([`lag`]). For an asymptotically stable loop d decays to 0; for a growing
//! oscillation it grows; for a bounded oscillation that is not locked to the forcing (a clipped
//! limit cycle) it stays.
//!
//! [`classify`]: with the early window [`EARLY`] = [10 s, 20 s] (after the ramp and one period of
//! the 0.1 Hz sine) and the late window, the last [`WINDOW`] s of the run:
//! - `toppled`: the pendulum reached |theta| = 30 deg (the run ended early);
//! - `settled`: the late-window peak |d| is at least 1 % below the early-window peak
//!   ([`DECAY`]: decaying), or both are below [`FLOOR`] (at rest to rounding);
//! - `growing`: upright at the end, and the late-window peak is not 1 % below the early one
//!   (growing, or a bounded oscillation that does not decay);
//! - `failed`: the run could not be done or is too short to decide (shorter than 30 s and upright).
//!
//! The envelope rate ln(late / early) / (distance of the window centres) is reported beside it
//! (1/s; negative = decaying); for a loop that settles it approaches the rightmost root's real part.

use hill_physics::pendulum::Perturbation;

/// Length of the long E5 runs (s).
pub const LONG_STOP: f64 = 60.0;
/// Length of the early and the late window (s).
pub const WINDOW: f64 = 10.0;
/// The early window [EARLY, EARLY + WINDOW] (s).
pub const EARLY: f64 = 10.0;
/// Residuals below this (rad) count as rest.
pub const FLOOR: f64 = 1e-12;
/// Settled needs the late-window peak below DECAY times the early one (a rate below
/// ln(0.99) / 40 s = -2.5e-4 1/s over the 60 s run; a sampled bounded oscillation is not
/// decaying).
pub const DECAY: f64 = 0.99;

/// The simulated status of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Settled,
    Growing,
    Toppled,
    Failed,
}

impl Status {
    pub fn name(self) -> &'static str {
        match self {
            Self::Settled => "settled",
            Self::Growing => "growing",
            Self::Toppled => "toppled",
            Self::Failed => "failed",
        }
    }
}

/// A classified run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Classified {
    pub status: Status,
    /// Peak |d| in the early and in the late window (rad; NaN when not available).
    pub early: f64,
    pub late: f64,
    /// Envelope rate ln(late / early) / (window distance) (1/s; NaN when not available or at rest).
    pub rate: f64,
    /// When the pendulum toppled (s).
    pub toppled_at: Option<f64>,
    /// Peak |beta| over the whole run (rad).
    pub peak: f64,
}

/// The forcing period T of the residual (module doc).
pub fn lag(p: Perturbation) -> f64 {
    match p {
        Perturbation::Sine01Hz => 10.0,
        _ => 1.0,
    }
}

/// Classify the run `beta` sampled at the times `t` (uniform step), ended early at `toppled_at`
/// if it toppled, with the forcing period `lag` (module doc).
pub fn classify(t: &[f64], beta: &[f64], toppled_at: Option<f64>, lag: f64) -> Classified {
    let peak = beta.iter().fold(0.0, |m: f64, b| m.max(b.abs()));
    let nan = Classified {
        status: Status::Failed,
        early: f64::NAN,
        late: f64::NAN,
        rate: f64::NAN,
        toppled_at,
        peak,
    };
    if toppled_at.is_some() {
        return Classified {
            status: Status::Toppled,
            ..nan
        };
    }
    let n = t.len().min(beta.len());
    if n < 3 {
        return nan;
    }
    let (t0, t_end) = (t[0], t[n - 1]);
    let dt = (t_end - t0) / (n - 1) as f64;
    let m = (lag / dt).round() as usize;
    let decidable = dt > 0.0 && t_end >= EARLY + 2.0 * WINDOW && m > 0 && m < n;
    if !decidable {
        return nan;
    }
    let window_peak = |a: f64, b: f64| {
        (m..n)
            .filter(|&k| t[k] >= a - 1e-9 && t[k] <= b + 1e-9)
            .map(|k| (beta[k] - beta[k - m]).abs())
            .fold(0.0, f64::max)
    };
    let early = window_peak(EARLY, EARLY + WINDOW);
    let late = window_peak(t_end - WINDOW, t_end);
    let distance = t_end - WINDOW - EARLY;
    let at_rest = early < FLOOR && late < FLOOR;
    let rate = if at_rest {
        f64::NAN
    } else {
        (late.max(FLOOR * 1e-3) / early.max(FLOOR * 1e-3)).ln() / distance
    };
    let status = if at_rest || late < DECAY * early {
        Status::Settled
    } else {
        Status::Growing
    };
    Classified {
        status,
        early,
        late,
        rate,
        toppled_at,
        peak,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(f: impl Fn(f64) -> f64, t_end: f64) -> (Vec<f64>, Vec<f64>) {
        let n = (t_end / 1e-2).round() as usize;
        let t: Vec<f64> = (0..=n).map(|k| k as f64 * 1e-2).collect();
        let b = t.iter().map(|&x| f(x)).collect();
        (t, b)
    }

    #[test]
    fn a_decaying_transient_on_a_forced_response_settles_with_its_rate() {
        // Forced 1 Hz response plus a transient decaying at -0.05 1/s at 0.53 Hz.
        let (t, b) = run(
            |x| {
                0.02 * (std::f64::consts::TAU * x).sin()
                    + 0.01 * (-0.05 * x).exp() * (3.33 * x).sin()
            },
            60.0,
        );
        let c = classify(&t, &b, None, 1.0);
        assert_eq!(c.status, Status::Settled);
        assert!((c.rate + 0.05).abs() < 0.01, "{}", c.rate);
    }

    #[test]
    fn a_growing_or_bounded_free_oscillation_is_growing() {
        for (sigma, want) in [(0.02, 0.02), (0.0, 0.0)] {
            let (t, b) = run(|x| 0.01 * (sigma * x).exp() * (3.33 * x).sin(), 60.0);
            let c = classify(&t, &b, None, 1.0);
            assert_eq!(c.status, Status::Growing, "sigma {sigma}");
            assert!((c.rate - want).abs() < 0.01, "{}", c.rate);
        }
    }

    #[test]
    fn rest_settles_toppled_and_short_runs_are_decided_so() {
        let (t, b) = run(|x| -(0.01 * x).sin() * 0.0, 60.0);
        assert_eq!(classify(&t, &b, None, 10.0).status, Status::Settled);
        assert_eq!(classify(&t, &b, Some(3.0), 1.0).status, Status::Toppled);
        let (t, b) = run(|x| x, 20.0);
        assert_eq!(classify(&t, &b, None, 1.0).status, Status::Failed);
    }

    #[test]
    fn the_0_1_hz_forcing_repeats_with_its_period() {
        let (t, b) = run(|x| 0.03 * (0.1 * std::f64::consts::TAU * x).sin(), 60.0);
        assert_eq!(
            classify(&t, &b, None, lag(Perturbation::Sine01Hz)).status,
            Status::Settled
        );
    }
}
