//! The status of one sweep point (E6, docs/experiments.md): `settled`, `growing`, `toppled` or
//! `failed`. This is the one definition; `scripts/sweep.py` mirrors it line by line
//! (`drift`, `decide`) and `tests/python/test_e6_sweep.py` checks that both give the same status
//! on the same traces (`tests/data/sweep_status_traces.csv`) and results files.
//!
//! - `toppled`: an FMU ended the run with fmi2Discard + fmi2Terminated (the pendulum passing its
//!   topple angle, 30 deg); `failed`: the run returned an error or an FMU discarded a step
//!   without terminating.
//! - A run that reaches the stop time is `settled` or `growing` by its **drift**, the change of
//!   the metric (beta) over a lag L: d_L(t) = beta(t) - beta(t - L), for the two lags of
//!   [`LAGS`], L = 1 s and L = 10 s, the periods of the perturbations (P2). The lag that decides
//!   is the point's forcing period ([`forcing_lag`]): 10 s for the 0.1 Hz sine
//!   (`pendulum.perturbation` = 3), 1 s for the 1 Hz sine, the ramp (constant after 1 s) and no
//!   perturbation. A loop that converges to its forced periodic response or to an equilibrium
//!   has d_L -> 0; a growing oscillation, a bounded (e.g. stimulation-clipped) limit cycle, or
//!   any response not locked to the forcing keeps it away from 0. Two windows at the end of the
//!   run, each of W = (T - 10 s) / 2 (T the run's length; with 20 s runs: early [10, 15) s, late
//!   [15, 20] s), give the peaks of |d_L| over each, for both lags: the columns
//!   `drift_1s_early`, `drift_1s_late`, `drift_10s_early`, `drift_10s_late`.
//! - **settled** if for the deciding lag `late <= `[`FLOOR`] (converged to the rounding of the
//!   solvers) or `late <= (1 - `[`DECAY_MARGIN`]`) early` (the envelope of the free motion
//!   decays by at least 1 % over the 5 s between the windows: a decay rate below about
//!   -2e-3 1/s; the large stimulation-clipped limit cycles of the muscle maps vary by 0.1-1 %
//!   between the windows); **growing** otherwise, i.e. the late-window peak of |d_L| is not
//!   clearly below the early one: growing and bounded oscillations alike, and loops that decay more slowly
//!   than the margin (which the 20 s horizon cannot tell from marginal ones). With the 10 s lag
//!   and 20 s runs the early window compares beta on [10, 15) s with [0, 5) s, so a slow
//!   transient still large at 5-10 s can make a stable loop read as growing (finite horizon).
//! - Runs shorter than 20 s use the lags min(L, T / 2) (then d_L vanishes in steady state only
//!   for the forcing periods that divide the lag: such short runs are for tests, not verdicts).
//!
//! Indices, not times, define the windows: L / step samples (rounded), the windows counted from
//! the last sample, so that the Rust and the Python masters, whose time grids may differ in the
//! last bit, compare the same samples.

/// The lags L of the drift (s): the periods of the perturbations of (P2).
pub const LAGS: [f64; 2] = [1.0, 10.0];
/// Relative decay of the drift peak from the early to the late window needed for `settled`.
pub const DECAY_MARGIN: f64 = 1e-2;
/// Late-window drift peak (in the metric's unit, rad for beta) at or below which a run counts as
/// settled whatever the early window (both at the level of the solvers' rounding).
pub const FLOOR: f64 = 1e-9;

/// The outcome class of one point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Settled,
    Growing,
    Toppled,
    Failed,
}

impl Status {
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Settled => "settled",
            Status::Growing => "growing",
            Status::Toppled => "toppled",
            Status::Failed => "failed",
        }
    }

    /// The status named `s` (`None` for another word, e.g. the `upright` of older files).
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "settled" => Some(Status::Settled),
            "growing" => Some(Status::Growing),
            "toppled" => Some(Status::Toppled),
            "failed" => Some(Status::Failed),
            _ => None,
        }
    }

    /// True for the two statuses of a run that reached its stop time.
    pub fn upright(self) -> bool {
        matches!(self, Status::Settled | Status::Growing)
    }
}

/// The peaks of |beta(t) - beta(t - L)| over the early and the late window, per lag of
/// [`LAGS`] (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drift {
    pub early: [f64; 2],
    pub late: [f64; 2],
}

impl Drift {
    /// All NaN: no drift (a toppled or failed run, or too few samples).
    pub const NONE: Drift = Drift {
        early: [f64::NAN; 2],
        late: [f64::NAN; 2],
    };

    /// The four values in the order of the CSV columns (1 s early, late, 10 s early, late).
    pub fn cells(&self) -> [f64; 4] {
        [self.early[0], self.late[0], self.early[1], self.late[1]]
    }

    /// From the four CSV values.
    pub fn from_cells(c: [f64; 4]) -> Self {
        Drift {
            early: [c[0], c[2]],
            late: [c[1], c[3]],
        }
    }
}

/// The CSV column names of [`Drift::cells`].
pub const DRIFT_COLUMNS: [&str; 4] = [
    "drift_1s_early",
    "drift_1s_late",
    "drift_10s_early",
    "drift_10s_late",
];

/// The index into [`LAGS`] of the lag that decides a point (module doc): 1 (10 s) when the
/// point sets `pendulum.perturbation` to 3 (the 0.1 Hz sine), else 0 (1 s).
pub fn forcing_lag(set: &std::collections::BTreeMap<String, crate::master::Value>) -> usize {
    match set.get("pendulum.perturbation") {
        Some(crate::master::Value::Number(x)) if *x == 3.0 => 1,
        _ => 0,
    }
}

/// The lags used for a run from `start` to `stop` (module doc).
pub fn lags(start: f64, stop: f64) -> [f64; 2] {
    LAGS.map(|l| l.min(0.5 * (stop - start)))
}

/// The drift of the samples `values` (one per communication step `step`, from `start` to `stop`).
pub fn drift(values: &[f64], start: f64, stop: f64, step: f64) -> Drift {
    let ms = lags(start, stop).map(|l| (l / step).round());
    if !ms.iter().all(|&m| m >= 1.0) {
        return Drift::NONE;
    }
    let ms = ms.map(|m| m as usize);
    let n = values.len();
    let m_max = ms[0].max(ms[1]);
    if n < m_max + 2 {
        return Drift::NONE;
    }
    let w = (n - m_max) / 2;
    let peak = |m: usize, from: usize, to: usize| {
        let mut p = 0.0f64;
        for k in from..to {
            let d = (values[k] - values[k - m]).abs();
            if d > p {
                p = d;
            }
        }
        p
    };
    Drift {
        early: ms.map(|m| peak(m, n - 2 * w, n - w)),
        late: ms.map(|m| peak(m, n - w, n)),
    }
}

/// The status of a run that reached its stop time, from its drift and the index `lag` of the
/// deciding lag (module doc).
pub fn decide(d: Drift, lag: usize) -> Status {
    let j = lag.min(1);
    if d.late[j] <= FLOOR || d.late[j] <= (1.0 - DECAY_MARGIN) * d.early[j] {
        Status::Settled
    } else {
        Status::Growing
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shared traces of `tests/data/sweep_status_traces.csv` (written by
    /// `tests/python/test_e6_sweep.py::write_traces`): `time` and one column per case, named
    /// `<expected status>_<what>`, sampled every 0.02 s over 20 s; a toppled case ends (NaN) where
    /// the run would have ended.
    fn traces() -> Vec<(String, Vec<f64>)> {
        let text = include_str!("../../tests/data/sweep_status_traces.csv");
        let mut lines = text.lines();
        let head: Vec<String> = lines
            .next()
            .unwrap_or_default()
            .split(',')
            .map(String::from)
            .collect();
        let mut cols = vec![Vec::new(); head.len()];
        for line in lines {
            for (j, c) in line.split(',').enumerate() {
                cols[j].push(c.parse::<f64>().unwrap_or(f64::NAN));
            }
        }
        head.into_iter().zip(cols).skip(1).collect()
    }

    #[test]
    fn synthetic_traces_get_their_status() {
        let t = traces();
        assert!(t.len() >= 6, "{}", t.len());
        for (name, v) in &t {
            let want = name.split('_').next().unwrap_or_default();
            let got = match v.iter().position(|x| x.is_nan()) {
                // The run ended early: the master's status, not the drift's.
                Some(_) if want == "toppled" => Status::Toppled,
                Some(k) => panic!("{name}: NaN at {k}"),
                None => decide(
                    drift(v, 0.0, 20.0, 0.02),
                    usize::from(name.contains("0.1Hz")),
                ),
            };
            assert_eq!(
                got.as_str(),
                want,
                "{name}: {:?}",
                drift(v, 0.0, 20.0, 0.02)
            );
        }
    }

    fn sampled(f: impl Fn(f64) -> f64) -> Vec<f64> {
        (0..=20000).map(|k| f(k as f64 * 0.001)).collect()
    }

    #[test]
    fn decaying_forced_response_settles_and_limit_cycles_grow() {
        use std::f64::consts::PI;
        // Forced 1 Hz response plus a decaying free oscillation at 0.53 Hz.
        let forced = |t: f64| 0.01 * (2.0 * PI * t + 0.3).sin();
        let free = |t: f64, s: f64| 0.02 * (s * t).exp() * (2.0 * PI * 0.53 * t).sin();
        for (s, want) in [
            (-0.5, Status::Settled),
            (-0.01, Status::Settled),
            (0.0, Status::Growing),
            (0.02, Status::Growing),
        ] {
            let v = sampled(|t| forced(t) + free(t, s));
            assert_eq!(decide(drift(&v, 0.0, 20.0, 0.001), 0), want, "rate {s}");
        }
        // A ramp to an offset (no oscillation left): settled; a clipped oscillation: growing.
        let v = sampled(|t| 0.01 * t.min(1.0) + 0.005 * (-2.0 * t).exp());
        assert_eq!(decide(drift(&v, 0.0, 20.0, 0.001), 0), Status::Settled);
        let v = sampled(|t| (0.2 * (2.0 * PI * 0.53 * t).sin()).clamp(-0.1, 0.1));
        for lag in [0, 1] {
            assert_eq!(decide(drift(&v, 0.0, 20.0, 0.001), lag), Status::Growing);
        }
        // The 0.1 Hz forcing repeats after L = 10 s: its steady response alone is settled.
        let v = sampled(|t| 0.05 * (0.2 * PI * t).sin());
        let d = drift(&v, 0.0, 20.0, 0.001);
        assert!(
            d.late[1] < 1e-12 && decide(d, 1) == Status::Settled,
            "{d:?}"
        );
    }

    #[test]
    fn too_short_runs_have_no_drift() {
        let d = drift(&[0.0, 1.0], 0.0, 0.001, 0.001);
        assert!(d.cells().iter().all(|x| x.is_nan()), "{d:?}");
        assert_eq!(
            Drift::from_cells([1.0, 2.0, 3.0, 4.0]).cells(),
            [1.0, 2.0, 3.0, 4.0]
        );
        assert!(decide(Drift::NONE, 0) == Status::Growing);
        let mut set = std::collections::BTreeMap::new();
        assert_eq!(forcing_lag(&set), 0);
        set.insert(
            "pendulum.perturbation".to_string(),
            crate::master::Value::Number(3.0),
        );
        assert_eq!(forcing_lag(&set), 1);
        for s in ["settled", "growing", "toppled", "failed"] {
            assert_eq!(Status::parse(s).map(Status::as_str), Some(s));
        }
        assert_eq!(Status::parse("upright"), None);
    }
}
