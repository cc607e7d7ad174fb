//! The data the E6 maps draw their linear boundary from ([`super::e6maps`]), on the maps' own
//! experiment files, pinned to the closed forms of the torque loop.

use super::e6maps::{agreement, reason, Cell, Run, Setup};
use super::{Options, Verdict};
use crate::sweep::Status;
use std::path::Path;

fn setup(stem: &str) -> Setup {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    Setup::from_file(&root.join(format!("experiments/{stem}.json")))
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn torque_map_boundary_data_follow_the_closed_forms() {
    let mut s = setup("e6_gains_torque");
    assert!(!s.muscles && s.planes.len() == 2 && s.base.delay > 0.0);
    let mgh = s.pendulum.m * s.pendulum.g * s.pendulum.h_cog;
    // A coarse subgrid of the map's own grid (every 5th Kp and Kd).
    s.kp = s.kp.iter().step_by(5).copied().collect();
    s.kd = s.kd.iter().step_by(5).copied().collect();
    let cells = s
        .cells(&Options::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(cells.len(), 2 * s.kp.len() * s.kd.len());
    for c in &cells {
        // Kd = 0 (P, PI): unstable for any delay > 0; Kp <= m g h: unstable for every Kd.
        if c.kd == 0.0 || c.kp <= mgh {
            assert!(!c.stable(), "{c:?} (m g h = {mgh})");
        }
    }
    // The paper's PD part (500 / 500) is stable in the PD plane, and the stable set is not empty
    // in the PID plane.
    let pd = cells
        .iter()
        .find(|c| c.ki == 0.0 && c.kp == 500.0 && c.kd == 500.0);
    assert!(pd.is_some_and(Cell::stable), "{pd:?}");
    assert!(cells.iter().any(|c| c.ki > 0.0 && c.stable()));
    // At Kd = 0 the rightmost root is real and positive just above Kp = m g h (delay > 0).
    let c = s
        .cell(0.0, 1.01 * mgh, 0.0, &Options::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(Verdict::of(c.abscissa), Verdict::Unstable);
}

#[test]
fn muscle_cells_are_stable_only_if_every_branch_is() {
    let s = setup("e6_gains_muscles");
    assert!(s.muscles);
    for (kp, kd) in [(1.0, 0.3), (0.0, 0.0), (4.0, 2.0), (2.0, 0.5)] {
        let c = s
            .cell(0.0, kp, kd, &Options::default())
            .unwrap_or_else(|e| panic!("{e}"));
        let b = c.branches.unwrap_or_else(|| panic!("no branches"));
        assert_eq!(
            c.abscissa,
            b.iter().fold(f64::NEG_INFINITY, |m, &x| m.max(x))
        );
        assert_eq!(
            c.stable(),
            b.iter().all(|&x| Verdict::of(x) == Verdict::Stable),
            "{c:?}"
        );
    }
}

#[test]
fn disagreements_get_a_reason_and_counts_add_up() {
    let cell = |a: f64, b: Option<[f64; 3]>| Cell {
        ki: 0.0,
        kp: 1.0,
        kd: 1.0,
        abscissa: a,
        branches: b,
    };
    let run = |status, drift_late, peak, sine| Run {
        status,
        drift_late,
        peak,
        sine,
    };
    let settled = run(Status::Settled, 1e-3, 0.3, true);
    assert_eq!(reason(&cell(0.01, None), &settled, 20.0), "finite horizon");
    let still = run(Status::Settled, 0.0, 0.02, true);
    assert_eq!(reason(&cell(2.0, None), &still, 20.0), "not excited");
    let kink = cell(0.5, Some([-0.2, 0.5, 0.1]));
    assert_eq!(reason(&kink, &settled, 20.0), "kink");
    let all = cell(0.5, Some([0.4, 0.5, 0.45]));
    assert_eq!(reason(&all, &settled, 20.0), "entrained");
    let ramp = run(Status::Settled, 1e-3, 0.3, false);
    assert_eq!(reason(&cell(0.5, None), &ramp, 20.0), "nonlinearity");
    let toppled = run(Status::Toppled, f64::NAN, 0.5, true);
    assert_eq!(reason(&cell(-1.0, None), &toppled, 20.0), "nonlinearity");
    // A tiny simulated map: 2 x 2 cells of the torque PD plane, statuses given.
    let mut s = setup("e6_gains_torque");
    s.kp = vec![0.0, 500.0];
    s.kd = vec![0.0, 500.0];
    let cells = s
        .cells(&Options::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let dir = std::env::temp_dir().join(format!("hill-e6agree-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    let csv = dir.join("sim.csv");
    std::fs::write(
        &csv,
        "index,case,ctrl.Kd,ctrl.Kp,status,t_end,peak_abs_pendulum.beta,drift_1s_early,\
         drift_1s_late,drift_10s_early,drift_10s_late,error\n\
         0,PD | ramp,0,0,settled,20,0.01,0,0,0.01,0,\"\"\n\
         1,PD | ramp,0,500,toppled,3,0.5,NaN,NaN,NaN,NaN,\"\"\n\
         2,PD | ramp,500,0,toppled,3,0.5,NaN,NaN,NaN,NaN,\"\"\n\
         3,PD | ramp,500,500,settled,20,0.02,0.01,0.0001,0.01,0.0001,\"\"\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let a = agreement(&s, &cells, &csv, 20.0).unwrap_or_else(|e| panic!("{e}"));
    let _ = std::fs::remove_dir_all(&dir);
    let a = &a[&("PD".to_string(), "ramp".to_string())];
    assert_eq!((a.cells, a.agree(), a.unstable_settled), (4, 3, 1), "{a:?}");
    assert_eq!(a.reasons.get("not excited"), Some(&1));
}
