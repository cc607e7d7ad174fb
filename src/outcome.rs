//! The stance outcome of one run (E5, E6; docs/experiments.md, "The stance outcome"): one status
//! of [`Status`] and the graded [`Measures`] beside it, from the trace of beta (the deviation of
//! S1 from the foot, the feedback signal of Fig. 4) and the foot forcing. This is the one
//! definition: E5 (`experiments::e5`), the sweeps (`sweep`), their resume path, and the Python
//! masters (`scripts/sweep.py`, `scripts/reproduce_fmpy.py`) mirror [`classify`] line by line;
//! `tests/python/test_e6_sweep.py` checks both give the same status on the traces of
//! `tests/data/sweep_status_traces.csv`.
//!
//! - `toppled`: the run ended early because the pendulum passed its topple angle (30 deg; an FMU
//!   ended the run with fmi2Discard + fmi2Terminated); `failed`: the run returned an error, or it
//!   is too short for the windows below.
//! - A run that reached its stop time is judged on two windows at its end, each of whole forcing
//!   periods ([`windows`]): the late window (the last W) and the early window (the W before it),
//!   W = the largest number of forcing periods T that fits in min([`WINDOW`], run / 4), i.e. 10 s
//!   (ten periods of the 1 Hz sine, one of the 0.1 Hz sine; T = 1 s for the ramp, which is
//!   constant after 1 s, and for no perturbation). The residual d(t) = beta(t) - beta(t - T)
//!   removes the forced response (it repeats with T); its peaks |d| over the two windows are
//!   `early` and `late`. With the 60 s runs of E5 and E6 ([`LONG_STOP`]) the windows use the
//!   last 3 periods of the 0.1 Hz sine ([30, 60] s: 30 s of transient before them) and the last
//!   21 periods at 1 Hz.
//! - [`decide`]: **growing** if `late` > [`FLOOR`] and `late` > [`GROWTH`] `early` (the part of
//!   the motion that does not repeat with the forcing grows by more than 5 % over one window:
//!   an envelope rate above ln(1.05) / 10 s = 4.9e-3 1/s); otherwise the loop stands at the end
//!   and is **upright** if the peak |beta| of the late window is at most [`SWAY_LIMIT`] (5 deg),
//!   else **swaying** (an entrained or bounded oscillation, or a leaning equilibrium).
//! - The sway limit, 5 deg of the foot: five times the foot perturbation's 1 deg amplitude, and
//!   about the backward limit of stability of human stance (the sway angle at which the centre
//!   of mass leaves the support of the feet backwards: about 4.5 deg, forwards about 8 deg, as
//!   clinical posturography takes them, Nashner's limits of stability). A stance task that
//!   sways further would need a step; one that stays within it stands, whether it has come to
//!   rest or keeps a small bounded sway.
//!
//! Graded measures ([`Measures`]): the time upright (the topple time, or the run's length), the
//! time within the sway limit, the peak |beta| over the run and over the late window, the
//! envelope rate ln(late / early) / W, and for the sines the steady sway: the amplitude and the
//! phase of beta's component at the forcing frequency over the late window (whole periods, so the
//! projection is exact for a periodic response), relative to alpha = A sin(omega t)
//! (beta ~ R sin(omega t + phi)). `stability::response` gives the linear loop's prediction.
//!
//! Indices, not times, define the windows: T / step and W / step samples (rounded), counted from
//! the last sample, so that the Rust and the Python masters, whose time grids may differ in the
//! last bit, compare the same samples.

use hill_physics::pendulum::Perturbation;

/// Sway limit (rad): 5 deg of the foot (module doc).
pub const SWAY_LIMIT: f64 = 5.0 * std::f64::consts::PI / 180.0;
/// Length of the E5 and E6 runs (s): a transient of 30 s, then three periods of the 0.1 Hz sine.
pub const LONG_STOP: f64 = 60.0;
/// Longest window (s); windows are whole forcing periods.
pub const WINDOW: f64 = 10.0;
/// Residual peak (rad) at or below which the motion counts as repeating with the forcing
/// exactly (the solvers' rounding).
pub const FLOOR: f64 = 1e-9;
/// Growing needs the late residual peak above GROWTH times the early one.
pub const GROWTH: f64 = 1.05;

/// The outcome class of one run (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Status {
    Upright,
    Swaying,
    Growing,
    Toppled,
    Failed,
}

impl Status {
    /// All statuses, in the order of the tables.
    pub const ALL: [Status; 5] = [
        Status::Upright,
        Status::Swaying,
        Status::Growing,
        Status::Toppled,
        Status::Failed,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Status::Upright => "upright",
            Status::Swaying => "swaying",
            Status::Growing => "growing",
            Status::Toppled => "toppled",
            Status::Failed => "failed",
        }
    }

    /// The status named `s` (`None` for another word, e.g. the `settled` of older files).
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|x| x.as_str() == s)
    }

    /// True when the pendulum stands at the end of the run (upright or swaying).
    pub fn stands(self) -> bool {
        matches!(self, Status::Upright | Status::Swaying)
    }
}

/// The foot forcing of a run: the perturbation of (P2) and its amplitude (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forcing {
    pub perturbation: Perturbation,
    pub amplitude: f64,
}

impl Forcing {
    /// The perturbation with the paper's amplitude, 1 deg.
    pub fn new(perturbation: Perturbation) -> Self {
        Self {
            perturbation,
            amplitude: 1.0_f64.to_radians(),
        }
    }

    /// From the pendulum FMU's `perturbation` code (another value: no perturbation).
    pub fn from_code(code: f64) -> Self {
        let p = if code.fract() == 0.0 && code.abs() < 8.0 {
            Perturbation::from_code(code as i32).unwrap_or_default()
        } else {
            Perturbation::None
        };
        Self::new(p)
    }

    /// The period T of the residual (s): 10 s for the 0.1 Hz sine, else 1 s.
    pub fn period(&self) -> f64 {
        match self.perturbation {
            Perturbation::Sine01Hz => 10.0,
            _ => 1.0,
        }
    }

    /// The sine's frequency (Hz); `None` for the ramp and no perturbation.
    pub fn frequency(&self) -> Option<f64> {
        match self.perturbation {
            Perturbation::Sine1Hz => Some(1.0),
            Perturbation::Sine01Hz => Some(0.1),
            _ => None,
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum End {
    /// At its stop time.
    Reached,
    /// The pendulum toppled at this time (s).
    Toppled(f64),
    /// An error ended it.
    Failed,
}

/// The samples of beta (rad) of one run, one per communication step from `start`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trace<'a> {
    pub start: f64,
    pub step: f64,
    pub beta: &'a [f64],
    pub end: End,
}

impl<'a> Trace<'a> {
    /// From sample times `t` (uniform), beta, and the topple time if the run toppled.
    pub fn of_times(t: &[f64], beta: &'a [f64], toppled_at: Option<f64>) -> Self {
        let n = t.len().min(beta.len());
        let step = if n >= 2 {
            (t[n - 1] - t[0]) / (n - 1) as f64
        } else {
            f64::NAN
        };
        Self {
            start: t.first().copied().unwrap_or(0.0),
            step,
            beta: &beta[..n],
            end: toppled_at.map_or(End::Reached, End::Toppled),
        }
    }
}

/// The steady sway under a sine: beta ~ amplitude sin(omega t + phase) over the late window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steady {
    /// rad
    pub amplitude: f64,
    /// Phase relative to the foot's alpha = A sin(omega t) (rad, in (-pi, pi]).
    pub phase: f64,
}

/// The status and the graded measures of one run (module doc); NaN where not defined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measures {
    pub status: Status,
    /// The topple time, or the run's length (s).
    pub time_upright: f64,
    /// The first time |beta| exceeds [`SWAY_LIMIT`], else [`Self::time_upright`] (s).
    pub time_within_limit: f64,
    /// Peak |beta| over the run (rad).
    pub peak: f64,
    /// Peak |beta| over the late window (rad).
    pub late_peak: f64,
    /// Peak residual |beta(t) - beta(t - T)| over the early and the late window (rad).
    pub early: f64,
    pub late: f64,
    /// Envelope rate ln(late / early) / W (1/s; NaN when both are at the floor).
    pub rate: f64,
    /// Sines only: the steady sway over the late window.
    pub steady: Option<Steady>,
    pub toppled_at: Option<f64>,
    /// The windows are whole forcing periods (false only for runs too short for one period).
    pub whole_periods: bool,
}

impl Measures {
    /// A run with this status and no measures (NaN; for constructed cases).
    pub fn new(status: Status) -> Self {
        Self {
            status,
            time_upright: f64::NAN,
            time_within_limit: f64::NAN,
            peak: f64::NAN,
            late_peak: f64::NAN,
            early: f64::NAN,
            late: f64::NAN,
            rate: f64::NAN,
            steady: None,
            toppled_at: None,
            whole_periods: false,
        }
    }
}

/// [`classify`] of a run sampled at the uniform times `t`, toppled at `toppled_at` if it did,
/// under the perturbation `p` with the paper's amplitude.
pub fn classify_times(
    t: &[f64],
    beta: &[f64],
    toppled_at: Option<f64>,
    p: Perturbation,
) -> Measures {
    classify(&Trace::of_times(t, beta, toppled_at), &Forcing::new(p))
}

/// The windows of a run of `n` samples: (lag m, width w, whole periods) in samples (module
/// doc), or `None` when the run is too short (n < 2 w + m + 1).
pub fn windows(n: usize, step: f64, period: f64) -> Option<(usize, usize, bool)> {
    if n < 2 || step.is_nan() || step <= 0.0 {
        return None;
    }
    let span = (n - 1) as f64 * step;
    let m = (period / step).round() as usize;
    let k = (WINDOW.min(span / 4.0) / period + 1e-9).floor();
    let (m, w, whole) = if k >= 1.0 {
        (m, (k * period / step).round() as usize, true)
    } else {
        let w = (span / 4.0 / step).floor() as usize;
        (m.min(w), w, false)
    };
    (m >= 1 && w >= 1 && n > 2 * w + m).then_some((m, w, whole))
}

/// The status of a run that reached its stop time, from the residual peaks and the late-window
/// peak |beta| (module doc). NaN measures: `failed`.
pub fn decide(early: f64, late: f64, late_peak: f64) -> Status {
    if !(early.is_finite() && late.is_finite() && late_peak.is_finite()) {
        Status::Failed
    } else if late > FLOOR && late > GROWTH * early {
        Status::Growing
    } else if late_peak <= SWAY_LIMIT {
        Status::Upright
    } else {
        Status::Swaying
    }
}

/// The steady sway of `beta` (samples from `start` every `step`, the window from index `from`
/// to the end) at `frequency` (module doc).
pub fn steady(beta: &[f64], from: usize, start: f64, step: f64, frequency: f64) -> Steady {
    let omega = 2.0 * std::f64::consts::PI * frequency;
    let (mut a, mut b) = (0.0, 0.0);
    for (k, x) in beta.iter().enumerate().skip(from) {
        let t = start + k as f64 * step;
        a += x * (omega * t).sin();
        b += x * (omega * t).cos();
    }
    let w = (beta.len() - from) as f64;
    let (a, b) = (2.0 * a / w, 2.0 * b / w);
    Steady {
        amplitude: a.hypot(b),
        phase: b.atan2(a),
    }
}

/// The status and measures of `trace` under `forcing` (module doc).
pub fn classify(trace: &Trace, forcing: &Forcing) -> Measures {
    let beta = trace.beta;
    let n = beta.len();
    let peak = beta.iter().fold(0.0, |m: f64, b| m.max(b.abs()));
    let length = if n >= 1 {
        (n - 1) as f64 * trace.step
    } else {
        0.0
    };
    let time_upright = match trace.end {
        End::Reached => trace.start + length,
        End::Toppled(t) => t,
        End::Failed => f64::NAN,
    };
    let time_within_limit = beta
        .iter()
        .position(|b| b.is_nan() || b.abs() > SWAY_LIMIT)
        .map_or(time_upright, |k| trace.start + k as f64 * trace.step);
    let mut out = Measures {
        time_upright,
        time_within_limit,
        peak,
        ..Measures::new(Status::Failed)
    };
    match trace.end {
        End::Failed => return out,
        End::Toppled(t) => {
            out.status = Status::Toppled;
            out.toppled_at = Some(t);
            return out;
        }
        End::Reached => {}
    }
    let Some((m, w, whole)) = windows(n, trace.step, forcing.period()) else {
        return out;
    };
    if !beta.iter().all(|b| b.is_finite()) {
        return out;
    }
    let residual_peak = |from: usize, to: usize| {
        let mut p = 0.0f64;
        for k in from..to {
            let d = (beta[k] - beta[k - m]).abs();
            if d > p {
                p = d;
            }
        }
        p
    };
    out.early = residual_peak(n - 2 * w, n - w);
    out.late = residual_peak(n - w, n);
    out.late_peak = beta[n - w..].iter().fold(0.0, |p: f64, b| p.max(b.abs()));
    out.whole_periods = whole;
    if !(out.early <= FLOOR && out.late <= FLOOR) {
        out.rate = (out.late.max(FLOOR * 1e-3) / out.early.max(FLOOR * 1e-3)).ln()
            / (w as f64 * trace.step);
    }
    if let (Some(f), true) = (forcing.frequency(), whole) {
        out.steady = Some(steady(beta, n - w, trace.start, trace.step, f));
    }
    out.status = decide(out.early, out.late, out.late_peak);
    out
}

#[cfg(test)]
#[path = "outcome_tests.rs"]
mod tests;
