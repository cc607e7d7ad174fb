//! Claims 3-5 of the paper decided twice: in the paper's sense (the graded comparison its Fig. 4
//! makes) and strictly (by stability). The logic sees each run only through [`Run`], a small
//! interface over the run's outcome (when it toppled, its peak sway over the two horizons, whether
//! it stood and whether its linearization is stable), so a change of the simulated statuses
//! changes [`Run::from_trace`] and nothing here. `scripts/claims.py` mirrors this module line by
//! line; `tests/data/claims_cases.json` holds constructed cases both must decide alike.
//!
//! Horizons: the paper does not give the length of its Fig. 4; [`FIG_HORIZON`] = 20 s (two
//! periods of the 0.1 Hz sine, the stop time of the E5 files) stands for it, and
//! [`LONG_HORIZON`] = 60 s (six periods) is the long run of E5.
//!
//! Paper's sense (graded, over a horizon H):
//! - time upright = the topple time, or H when the loop stays up for H; peak sway = the peak
//!   |beta| until then. Actuator a performed better than b when it stayed up longer, or both stayed
//!   up equally long and a swayed less ([`better_graded`]).
//! - Claim 3: the muscle pair without feedback does not topple within H, for all three
//!   perturbations.
//! - Claim 4: with P the muscle pair performed better under all three perturbations, over 20 s and
//!   over 60 s; its delay part ([`Delay`]): the critical delay of the paper's muscle P gains
//!   exceeds the torque generator's (no stable delay counts as 0) and the muscle pair's share of
//!   stable P gains at 0.1 s exceeds the torque generator's.
//! - Claim 5: a search of the PID gain plane ([`GainSearch`]): no cell where both actuators stand
//!   (their 60 s runs end `upright` or `swaying` under all three perturbations: neither toppled
//!   nor growing) has the muscle pair swaying less under all three.
//!
//! Strict (by stability): a loop is stable when its linearization at the upright has its rightmost
//! root in Re s < 0 and its 60 s run stood; a stable loop beats an unstable one, of two stable
//! ones the smaller peak |beta| over 60 s wins, a toppled or growing loop is never better
//! ([`better_strict`]). Claim 3: the muscle pair without feedback is stable for all three; claim
//! 4: with P the muscle pair is better for all three, and its delay part: the paper's muscle P
//! loop is stable at 0.1 s and the torque P loop is not; claim 5: with the paper's PID gains the
//! torque generator is better for all three.

use serde::{Deserialize, Serialize};

/// The horizon standing for the unstated length of Fig. 4 (s).
pub const FIG_HORIZON: f64 = 20.0;
/// The long horizon (s).
pub const LONG_HORIZON: f64 = 60.0;
/// Times closer than this count as equal (s).
const SAME_TIME: f64 = 1e-9;

/// The outcome of one run as the verdicts see it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Run {
    /// When the pendulum toppled (s); None when it stayed up for the whole run.
    pub toppled_at: Option<f64>,
    /// Peak |beta| over [0, min(FIG_HORIZON, toppled_at)] (rad).
    pub peak_fig: f64,
    /// Peak |beta| over [0, min(LONG_HORIZON, toppled_at)] (rad).
    pub peak_long: f64,
    /// The simulated status says it stood: `upright` or `swaying` at the end of the run
    /// ([`crate::outcome::Status::stands`]; not growing, not toppled, not failed).
    pub stood: bool,
    /// The linearization at the upright is asymptotically stable.
    pub linear_stable: bool,
}

/// Time upright and peak sway over one horizon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Graded {
    pub time_upright: f64,
    pub peak: f64,
}

impl Run {
    /// The run of the samples `beta` at the times `t`, toppled at `toppled_at`, with the status and
    /// the linear verdict.
    pub fn from_trace(
        t: &[f64],
        beta: &[f64],
        toppled_at: Option<f64>,
        stood: bool,
        linear_stable: bool,
    ) -> Self {
        let peak_to = |h: f64| {
            t.iter()
                .zip(beta)
                .filter(|(x, _)| **x <= h + 1e-9)
                .fold(0.0, |m: f64, (_, b)| m.max(b.abs()))
        };
        Self {
            toppled_at,
            peak_fig: peak_to(FIG_HORIZON),
            peak_long: peak_to(LONG_HORIZON),
            stood,
            linear_stable,
        }
    }

    /// Time upright and peak sway over `horizon` (FIG_HORIZON or LONG_HORIZON).
    pub fn graded(&self, horizon: f64) -> Graded {
        let time_upright = self.toppled_at.map_or(horizon, |t| t.min(horizon));
        let peak = if horizon <= FIG_HORIZON {
            self.peak_fig
        } else {
            self.peak_long
        };
        Graded { time_upright, peak }
    }

    /// Stayed up for the whole `horizon`.
    pub fn up_for(&self, horizon: f64) -> bool {
        self.toppled_at.is_none_or(|t| t >= horizon)
    }

    /// Strictly stable: linearly stable and stood.
    pub fn stable(&self) -> bool {
        self.linear_stable && self.stood
    }
}

/// The paper's sense over `horizon`: a stayed up longer, or as long and swayed less.
pub fn better_graded(a: &Run, b: &Run, horizon: f64) -> bool {
    let (ga, gb) = (a.graded(horizon), b.graded(horizon));
    if (ga.time_upright - gb.time_upright).abs() > SAME_TIME {
        return ga.time_upright > gb.time_upright;
    }
    ga.peak < gb.peak
}

/// The strict sense: a stable and b not, or both stable and a swayed less over 60 s.
pub fn better_strict(a: &Run, b: &Run) -> bool {
    a.stable() && (!b.stable() || a.peak_long < b.peak_long)
}

/// The delay part of claim 4: the paper's P gains' critical delays (None: stable at no grid
/// delay) and the shares of stable P gains at the paper's 0.1 s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Delay {
    pub muscles_critical: Option<f64>,
    pub torque_critical: Option<f64>,
    pub muscles_share: f64,
    pub torque_share: f64,
    /// The paper's delay (s).
    pub delay: f64,
}

impl Delay {
    /// Critical delay larger and stable share larger.
    pub fn paper(&self) -> bool {
        let (m, t) = (
            self.muscles_critical.unwrap_or(0.0),
            self.torque_critical.unwrap_or(0.0),
        );
        m > t && self.muscles_share > self.torque_share
    }

    /// The paper's muscle P loop is stable at the paper's delay, the torque P loop is not.
    pub fn strict(&self) -> bool {
        let stable_at = |c: Option<f64>| c.is_some_and(|c| c >= self.delay);
        stable_at(self.muscles_critical) && !stable_at(self.torque_critical)
    }
}

/// One cell of the PID gain plane: per perturbation the muscle and the torque run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    pub muscles: Vec<Run>,
    pub torque: Vec<Run>,
}

/// The counts of the gain-plane search of claim 5.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GainSearch {
    pub cells: usize,
    /// Both actuators stand (`upright` or `swaying` at 60 s) under all perturbations.
    pub both_stand: usize,
    /// Of those: the torque generator sways less under all perturbations.
    pub torque_better: usize,
    /// Of those: the muscle pair sways less under all perturbations.
    pub muscles_better: usize,
    /// Of those: neither.
    pub mixed: usize,
    pub only_muscles_stand: usize,
    pub only_torque_stands: usize,
}

impl GainSearch {
    pub fn of(cells: &[Cell]) -> Self {
        let mut s = Self {
            cells: cells.len(),
            ..Self::default()
        };
        let stands = |runs: &[Run]| !runs.is_empty() && runs.iter().all(|r| r.stood);
        for c in cells {
            match (stands(&c.muscles), stands(&c.torque)) {
                (true, true) => {
                    s.both_stand += 1;
                    let pairs = || c.muscles.iter().zip(&c.torque);
                    if pairs().all(|(m, t)| t.peak_long < m.peak_long) {
                        s.torque_better += 1;
                    } else if pairs().all(|(m, t)| m.peak_long < t.peak_long) {
                        s.muscles_better += 1;
                    } else {
                        s.mixed += 1;
                    }
                }
                (true, false) => s.only_muscles_stand += 1,
                (false, true) => s.only_torque_stands += 1,
                (false, false) => {}
            }
        }
        s
    }

    /// Claim 5 in the paper's sense: no cell where both stand has the muscle pair better.
    pub fn paper(&self) -> bool {
        self.muscles_better == 0
    }
}

/// The runs of one study: per controller mode ("none", "P", "PID") and perturbation (in the
/// order of `super::e5::PERTURBATIONS`) the muscle and the torque run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Study {
    pub muscles_none: Vec<Run>,
    pub muscles_p: Vec<Run>,
    pub torque_p: Vec<Run>,
    pub muscles_pid: Vec<Run>,
    pub torque_pid: Vec<Run>,
}

/// A verdict in both senses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Verdict {
    pub paper: bool,
    pub strict: bool,
}

/// The verdicts of one study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Verdicts {
    pub c3: Verdict,
    /// Claim 4, the perturbations (paper: over both horizons).
    pub c4: Verdict,
    /// Claim 4 over FIG_HORIZON and over LONG_HORIZON alone (paper's sense).
    pub c4_fig: bool,
    pub c4_long: bool,
    /// Claim 4, the delay part (None: not computed).
    pub c4_delay: Option<Verdict>,
    /// Claim 5 (paper: the gain search; None when no search was made).
    pub c5: Verdict,
    pub c5_search: Option<GainSearch>,
}

fn all_pairs(a: &[Run], b: &[Run], f: impl Fn(&Run, &Run) -> bool) -> bool {
    !a.is_empty() && a.len() == b.len() && a.iter().zip(b).all(|(x, y)| f(x, y))
}

/// Decide the claims of `s`, with the delay part `delay` and the gain search `search` where
/// computed. Without a search claim 5's paper sense is decided at the paper's gains by the graded
/// comparison over both horizons (the report says which).
pub fn decide(s: &Study, delay: Option<&Delay>, search: Option<GainSearch>) -> Verdicts {
    let c3 = Verdict {
        paper: !s.muscles_none.is_empty() && s.muscles_none.iter().all(|r| r.up_for(LONG_HORIZON)),
        strict: !s.muscles_none.is_empty() && s.muscles_none.iter().all(Run::stable),
    };
    let c4_fig = all_pairs(&s.muscles_p, &s.torque_p, |m, t| {
        better_graded(m, t, FIG_HORIZON)
    });
    let c4_long = all_pairs(&s.muscles_p, &s.torque_p, |m, t| {
        better_graded(m, t, LONG_HORIZON)
    });
    let c4 = Verdict {
        paper: c4_fig && c4_long,
        strict: all_pairs(&s.muscles_p, &s.torque_p, better_strict),
    };
    let c4_delay = delay.map(|d| Verdict {
        paper: d.paper(),
        strict: d.strict(),
    });
    let at_point = all_pairs(&s.torque_pid, &s.muscles_pid, |t, m| {
        better_graded(t, m, FIG_HORIZON) && better_graded(t, m, LONG_HORIZON)
    });
    let c5 = Verdict {
        paper: search.map_or(at_point, |g| g.paper()),
        strict: all_pairs(&s.torque_pid, &s.muscles_pid, better_strict),
    };
    Verdicts {
        c3,
        c4,
        c4_fig,
        c4_long,
        c4_delay,
        c5,
        c5_search: search,
    }
}

#[cfg(test)]
#[path = "claims_tests.rs"]
mod tests;
