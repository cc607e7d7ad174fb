//! The data the E6 maps draw their linear boundary from ([`super::e6maps`]), on the maps' own
//! experiment files, pinned to the closed forms of the torque loop.

use super::e6agree::{agreement, agrees, reason, Run};
use super::e6maps::{Cell, Setup};
use super::{Options, Verdict, C64};
use crate::experiments::e5::STEP;
use crate::outcome::Status;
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
        .cells(&Options::at_step(STEP))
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
        .cell(0.0, 1.01 * mgh, 0.0, &Options::at_step(STEP))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(Verdict::of(c.abscissa), Verdict::Unstable);
}

#[test]
fn muscle_cells_are_stable_only_if_every_branch_is() {
    let s = setup("e6_gains_muscles");
    assert!(s.muscles);
    for (kp, kd) in [(1.0, 0.3), (0.0, 0.0), (4.0, 2.0), (2.0, 0.5)] {
        let c = s
            .cell(0.0, kp, kd, &Options::at_step(STEP))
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
fn the_agreement_rule() {
    for s in Status::ALL {
        // Unstable: anything but upright agrees; stable: anything but growing or toppled.
        let unstable = agrees(false, s);
        let stable = agrees(true, s);
        match s {
            Status::Failed => assert!(unstable.is_none() && stable.is_none()),
            Status::Upright => assert_eq!((unstable, stable), (Some(false), Some(true))),
            Status::Swaying => assert_eq!((unstable, stable), (Some(true), Some(true))),
            Status::Growing | Status::Toppled => {
                assert_eq!((unstable, stable), (Some(true), Some(false)))
            }
        }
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
        response: [C64::new(0.0, 0.0); 2],
    };
    let run = |status, early, late| Run {
        status,
        early,
        late,
    };
    let upright = run(Status::Upright, 2e-3, 1e-3);
    assert_eq!(reason(&cell(0.05, None), &upright, 60.0), "finite horizon");
    let still = run(Status::Upright, 0.0, 0.0);
    assert_eq!(reason(&cell(2.0, None), &still, 60.0), "not excited");
    let kink = cell(0.5, Some([-0.2, 0.5, 0.1]));
    assert_eq!(reason(&kink, &upright, 60.0), "kink");
    let all = cell(0.5, Some([0.4, 0.5, 0.45]));
    let cycle = run(Status::Upright, 1e-3, 1e-3);
    assert_eq!(reason(&all, &cycle, 60.0), "bounded");
    assert_eq!(reason(&all, &upright, 60.0), "nonlinearity");
    let toppled = run(Status::Toppled, f64::NAN, f64::NAN);
    assert_eq!(reason(&cell(-1.0, None), &toppled, 60.0), "nonlinearity");
    // A tiny simulated map: 2 x 2 cells of the torque PD plane under the 1 Hz sine, statuses given.
    let mut s = setup("e6_gains_torque");
    s.kp = vec![0.0, 500.0];
    s.kd = vec![0.0, 500.0];
    let cells = s
        .cells(&Options::at_step(STEP))
        .unwrap_or_else(|e| panic!("{e}"));
    let stable = cells
        .iter()
        .find(|c| c.ki == 0.0 && c.kp == 500.0 && c.kd == 500.0)
        .unwrap_or_else(|| panic!("no cell"));
    assert!(stable.stable());
    let h = stable.response[0];
    let dir = std::env::temp_dir().join(format!("hill-e6agree-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    let csv = dir.join("sim.csv");
    // The stable cell sways 10 % more than predicted, 2 deg late.
    let (amp, ph) = (1.1 * h.norm().to_radians(), h.arg() - 2f64.to_radians());
    std::fs::write(
        &csv,
        format!(
            "index,case,ctrl.Kd,ctrl.Kp,status,t_end,peak_abs_pendulum.beta,peak_late,\
             residual_early,residual_late,steady_amplitude,steady_phase,time_within_limit,error\n\
             0,PD | 1 Hz,0,0,upright,60,0.01,0.01,0,0,0.01,0,60,\"\"\n\
             1,PD | 1 Hz,0,500,toppled,3,0.5,NaN,NaN,NaN,NaN,NaN,2,\"\"\n\
             2,PD | 1 Hz,500,0,toppled,3,0.5,NaN,NaN,NaN,NaN,NaN,2,\"\"\n\
             3,PD | 1 Hz,500,500,upright,60,0.02,0.02,0.01,0.0001,{amp},{ph},60,\"\"\n"
        ),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let (a, sway) = agreement(&s, &cells, &csv, 60.0).unwrap_or_else(|e| panic!("{e}"));
    let _ = std::fs::remove_dir_all(&dir);
    let a = &a[&("PD".to_string(), "1 Hz".to_string())];
    assert_eq!(
        (a.cells, a.agree(), a.count(false, Status::Upright)),
        (4, 3, 1),
        "{a:?}"
    );
    assert_eq!(a.reasons.get("not excited"), Some(&1));
    // The band |Re s| < 0.1 leaves out the stable cell (its slowest mode is within it).
    let outside = |c: &Cell| c.ki == 0.0 && c.abscissa.abs() >= super::e6agree::RE_BAND;
    let n_out = cells.iter().filter(|c| outside(c)).count();
    assert!(!outside(stable) && n_out == 3, "{:?}", stable.abscissa);
    assert_eq!((a.outside, a.outside_agree), (3, 2));
    assert_eq!(sway.len(), 1);
    assert!(
        (a.sway[0].0 - 0.1).abs() < 1e-9 && (a.sway[0].1 + 2.0).abs() < 1e-9,
        "{:?}",
        a.sway
    );
}
