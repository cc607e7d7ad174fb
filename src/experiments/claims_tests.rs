//! The claim logic on constructed cases (`tests/data/claims_cases.json`, whose expected verdicts
//! are written by hand; `tests/python/test_claims.py` decides the same cases with
//! `scripts/claims.py`), and on runs made from traces.

use super::*;

#[derive(Deserialize)]
struct Case {
    name: String,
    study: Study,
    delay: Option<Delay>,
    cells: Option<Vec<Cell>>,
    expect: Verdicts,
}

#[derive(Deserialize)]
struct Cases {
    cases: Vec<Case>,
}

#[test]
fn the_constructed_cases_are_decided_as_written() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/claims_cases.json");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let cases: Cases = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(cases.cases.len(), 4);
    for c in &cases.cases {
        let search = c.cells.as_deref().map(GainSearch::of);
        let got = decide(&c.study, c.delay.as_ref(), search);
        assert_eq!(got, c.expect, "{}", c.name);
    }
}

fn up(peak: f64) -> Run {
    Run {
        toppled_at: None,
        peak_fig: peak,
        peak_long: peak,
        stood: true,
        linear_stable: true,
    }
}

#[test]
fn staying_up_longer_is_better_in_the_paper_sense_only() {
    let late = Run {
        toppled_at: Some(31.6),
        peak_fig: 0.05,
        peak_long: 0.52,
        stood: false,
        linear_stable: false,
    };
    let early = Run {
        toppled_at: Some(2.4),
        ..late
    };
    assert!(better_graded(&late, &early, FIG_HORIZON));
    assert!(better_graded(&late, &early, LONG_HORIZON));
    assert!(!better_strict(&late, &early) && !better_strict(&early, &late));
    // Both up over the figure's horizon: the smaller peak decides; over 60 s the topple does.
    assert!(better_graded(&late, &up(0.1), FIG_HORIZON));
    assert!(!better_graded(&late, &up(0.1), LONG_HORIZON));
    assert_eq!(late.graded(FIG_HORIZON).time_upright, 20.0);
    assert_eq!(late.graded(LONG_HORIZON).time_upright, 31.6);
    // Equal: neither is better.
    assert!(!better_graded(&up(0.1), &up(0.1), LONG_HORIZON));
}

#[test]
fn a_run_from_a_trace_takes_its_peaks_over_the_two_horizons() {
    let t: Vec<f64> = (0..=600).map(|k| 0.1 * k as f64).collect();
    // |beta| rises to 0.2 at 20 s, then to 0.5 at 50 s.
    let beta: Vec<f64> = t
        .iter()
        .map(|&x| {
            if x <= 20.0 {
                0.01 * x
            } else {
                -0.01 * x.min(50.0)
            }
        })
        .collect();
    let r = Run::from_trace(&t, &beta, None, true, false);
    assert!((r.peak_fig - 0.2).abs() < 1e-12 && (r.peak_long - 0.5).abs() < 1e-12);
    assert!(!r.stable() && r.up_for(LONG_HORIZON));
}

#[test]
fn the_delay_part_needs_both_measures() {
    let d = Delay {
        muscles_critical: Some(0.2),
        torque_critical: None,
        muscles_share: 0.0,
        torque_share: 0.0,
        delay: 0.1,
    };
    assert!(!d.paper() && d.strict());
    let d = Delay {
        muscles_share: 0.1,
        ..d
    };
    assert!(d.paper());
}

#[test]
fn strictly_a_growing_or_unstable_loop_is_never_better() {
    let stable = up(0.2);
    // Stood for 60 s with a small peak, but growing (the status does not stand).
    let growing = Run {
        stood: false,
        ..up(0.01)
    };
    assert!(!better_strict(&growing, &stable) && better_strict(&stable, &growing));
    // Upright in simulation but linearly unstable (e.g. exactly upright): not stable.
    let unstable = Run {
        linear_stable: false,
        ..up(0.0)
    };
    assert!(!unstable.stable() && better_strict(&stable, &unstable));
    // Two stable loops: the smaller 60 s peak wins.
    assert!(better_strict(&up(0.1), &stable) && !better_strict(&stable, &up(0.1)));
}
