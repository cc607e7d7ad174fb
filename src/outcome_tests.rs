//! Tests of [`super`]: the statuses on synthetic traces (independent of any simulation), the
//! shared traces of `tests/data/sweep_status_traces.csv` (also read by
//! `tests/python/test_e6_sweep.py`, which writes them), and the steady sway against the
//! amplitude and phase the traces were built with.

use super::*;
use std::f64::consts::TAU;

const STEP: f64 = 1e-3;

fn sampled(stop: f64, f: impl Fn(f64) -> f64) -> Vec<f64> {
    let n = (stop / STEP).round() as usize;
    (0..=n).map(|k| f(k as f64 * STEP)).collect()
}

fn run(beta: &[f64], p: Perturbation) -> Measures {
    classify(
        &Trace {
            start: 0.0,
            step: STEP,
            beta,
            end: End::Reached,
        },
        &Forcing::new(p),
    )
}

fn deg(x: f64) -> f64 {
    x.to_radians()
}

#[test]
fn an_entrained_20_deg_sine_sways() {
    for (p, f) in [(Perturbation::Sine1Hz, 1.0), (Perturbation::Sine01Hz, 0.1)] {
        let b = sampled(LONG_STOP, |t| deg(20.0) * (TAU * f * t + 0.4).sin());
        let m = run(&b, p);
        assert_eq!(m.status, Status::Swaying, "{f} Hz: {m:?}");
        assert!(m.late <= 1e-12 && m.whole_periods, "{m:?}");
        let s = m.steady.unwrap_or(Steady {
            amplitude: f64::NAN,
            phase: f64::NAN,
        });
        assert!((s.amplitude - deg(20.0)).abs() < 1e-9, "{s:?}");
        assert!((s.phase - 0.4).abs() < 1e-9, "{s:?}");
    }
}

#[test]
fn a_9_deg_lean_sways_and_a_decaying_2_deg_sway_is_upright() {
    // A lean settling onto 9 deg at -0.1 1/s (no oscillation left), under the ramp.
    let b = sampled(LONG_STOP, |t| deg(9.0) * (1.0 - (-0.1 * t).exp()));
    let m = run(&b, Perturbation::Ramp);
    assert_eq!(m.status, Status::Swaying, "{m:?}");
    assert!((m.rate + 0.1).abs() < 0.01, "{m:?}");
    // 2 deg free sway at 0.53 Hz decaying at -0.05 1/s on a 0.5 deg forced 1 Hz response.
    let b = sampled(LONG_STOP, |t| {
        deg(2.0) * (-0.05 * t).exp() * (TAU * 0.53 * t).sin() + deg(0.5) * (TAU * t + 1.0).sin()
    });
    let m = run(&b, Perturbation::Sine1Hz);
    assert_eq!(m.status, Status::Upright, "{m:?}");
    assert!((m.rate + 0.05).abs() < 0.01, "{m:?}");
    assert_eq!(m.time_within_limit, LONG_STOP);
    // The steady sway of the late window: the forced 0.5 deg, phase 1 rad (the free part has
    // decayed to e^-2.5 of 2 deg and is not at the forcing frequency).
    let s = m
        .steady
        .map_or((f64::NAN, f64::NAN), |s| (s.amplitude, s.phase));
    assert!((s.0 - deg(0.5)).abs() < deg(0.02), "{s:?}");
    assert!((s.1 - 1.0).abs() < 0.05, "{s:?}");
}

#[test]
fn growing_bounded_and_toppled_runs() {
    // A free oscillation growing at 0.02 1/s from 0.5 deg: growing, though within the limit.
    let b = sampled(LONG_STOP, |t| {
        deg(0.5) * (0.02 * t).exp() * (TAU * 0.53 * t).sin()
    });
    let m = run(&b, Perturbation::Sine1Hz);
    assert_eq!(m.status, Status::Growing, "{m:?}");
    assert!((m.rate - 0.02).abs() < 0.01, "{m:?}");
    // A bounded (clipped) limit cycle not locked to the forcing: 12 deg swaying, 3 deg upright.
    for (a, want) in [(12.0, Status::Swaying), (3.0, Status::Upright)] {
        let b = sampled(LONG_STOP, |t| {
            (deg(2.0 * a) * (TAU * 0.53 * t).sin()).clamp(-deg(a), deg(a))
        });
        assert_eq!(run(&b, Perturbation::Ramp).status, want, "{a} deg");
    }
    // Toppled: the status of the run's end, the time upright its topple time.
    let b = sampled(7.5, |t| 1e-2 * (0.5 * t).exp());
    let m = classify(
        &Trace::of_times(&sampled(7.5, |t| t), &b, Some(7.5)),
        &Forcing::new(Perturbation::Ramp),
    );
    assert_eq!(m.status, Status::Toppled);
    assert_eq!((m.time_upright, m.toppled_at), (7.5, Some(7.5)));
    let within = 5.0_f64.to_radians() / 1e-2;
    assert!(
        (m.time_within_limit - 2.0 * within.ln()).abs() < 2.0 * STEP,
        "{m:?}"
    );
}

#[test]
fn windows_are_whole_periods_and_short_runs_fail() {
    // 60 s at 1 ms: 10 s windows, lags of 1 s and 10 s.
    assert_eq!(windows(60_001, STEP, 1.0), Some((1000, 10_000, true)));
    assert_eq!(windows(60_001, STEP, 10.0), Some((10_000, 10_000, true)));
    // 20 s: five 1 Hz periods; shorter than one 0.1 Hz period (tests only).
    assert_eq!(windows(20_001, STEP, 1.0), Some((1000, 5000, true)));
    assert_eq!(windows(20_001, STEP, 10.0), Some((5000, 5000, false)));
    assert_eq!(windows(3, STEP, 1.0), None);
    let m = run(&[0.0, 0.1], Perturbation::Ramp);
    assert_eq!(m.status, Status::Failed);
    let m = run(
        &sampled(20.0, |t| if t > 19.0 { f64::NAN } else { 0.0 }),
        Perturbation::Ramp,
    );
    assert_eq!(m.status, Status::Failed);
    for s in Status::ALL {
        assert_eq!(Status::parse(s.as_str()), Some(s));
    }
    assert_eq!(Status::parse("settled"), None);
    assert_eq!(decide(1e-3, 1e-3, deg(5.0)), Status::Upright);
    assert_eq!(decide(1e-3, 1e-3, deg(5.01)), Status::Swaying);
    assert_eq!(decide(1e-3, 1.06e-3, 0.0), Status::Growing);
    assert_eq!(decide(0.0, 1e-10, 0.0), Status::Upright);
    assert_eq!(Forcing::from_code(3.0).period(), 10.0);
    assert_eq!(Forcing::from_code(2.0).frequency(), Some(1.0));
    assert_eq!(Forcing::from_code(2.5).perturbation, Perturbation::None);
}

/// The shared traces (`time` and one column per case named `<expected status>_<what>`,
/// `_0.1Hz` / `_1Hz` / otherwise the ramp as the forcing; a toppled case ends (NaN) where the
/// run would have ended).
fn shared_traces() -> (Vec<f64>, Vec<(String, Vec<f64>)>) {
    let text = include_str!("../tests/data/sweep_status_traces.csv");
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
    let t = cols[0].clone();
    (t, head.into_iter().zip(cols).skip(1).collect())
}

#[test]
fn the_shared_traces_get_their_status() {
    let (t, cases) = shared_traces();
    assert!(cases.len() >= 8, "{}", cases.len());
    for (name, v) in &cases {
        let want = name.split('_').next().unwrap_or_default();
        let p = if name.ends_with("_0.1Hz") {
            Perturbation::Sine01Hz
        } else if name.ends_with("_1Hz") {
            Perturbation::Sine1Hz
        } else {
            Perturbation::Ramp
        };
        let k = v.iter().position(|x| x.is_nan()).unwrap_or(v.len());
        let toppled = (k < v.len()).then(|| t[k - 1]);
        let m = classify(
            &Trace::of_times(&t[..k], &v[..k], toppled),
            &Forcing::new(p),
        );
        assert_eq!(m.status.as_str(), want, "{name}: {m:?}");
    }
}
