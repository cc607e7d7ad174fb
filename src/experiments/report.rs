//! The main job: every experiment into one results folder, and `report.md`, which sets the paper's
//! numbers and ours side by side and states for each of the paper's claims (docs/experiments.md) whether it holds
//! and with which parameters.

use crate::output::write_atomic;
use anyhow::Result;
use hill_physics::rig::RigParams;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Progress stages of [`reproduce`] (for the progress bar): E1-E4, the 42 runs of E5, the
/// calibration grid and the delay sweep.
pub const STAGES: u64 = 4 + 18 + 6 + 2;

fn plain(b: bool) -> &'static str {
    if b {
        "holds"
    } else {
        "does not hold"
    }
}

fn yes(b: bool) -> &'static str {
    if b {
        "**holds**"
    } else {
        "**does not hold**"
    }
}

/// Run E1-E5 into `out` and write `out/report.md` (last, atomically: a report that exists is complete).
pub fn reproduce(
    root: &Path,
    fmu_dir: &Path,
    out: &Path,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<PathBuf> {
    progress("E1 Table 1");
    let e1 = super::e1::run(out)?;
    progress("E2 isometric");
    let e2 = super::e2::run(out)?;
    progress("E3 quick releases on the rig");
    let hw = RigParams::default_hardware();
    let e3 = super::e3::compute(&hw)?;
    let e3_md = super::e3::write(out, &hw, &e3)?;
    progress("E4 six muscles");
    let (e4_md, e4_points) = super::e4::run(
        &root.join("experiments/e4_fv_six_muscles.json"),
        fmu_dir,
        out,
    )?;
    let (e5_md, cal, claims, rob, decided, mono_md) = super::e5::run(root, fmu_dir, out, progress)?;
    progress("E5 calibration grid and literal gains");
    let (grid_md, grid_csv, choices) = super::e5_calgrid::run(&cal, &decided)?;
    write_atomic(out, "e5_calibration_grid.csv", &grid_csv.into_bytes())?;
    progress("E5 delay sweep");
    let delay_md = super::e5_delay::run(root, fmu_dir, out, &cal)?;
    super::muscle_curves::run(fmu_dir, out)?;

    let dev = super::e4::max_rel_dev(&e4_points);
    let (ta, tb, _) = e3.theory;
    let a_dev = (e3.fit.a - ta) / ta;
    let b_dev = (e3.fit.b - tb) / tb;
    let c2 = a_dev.abs() < 0.1 && b_dev.abs() < 0.1;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Reproduction of Schmitt et al. 2013 (Comput. Math. Methods Med. 2013, 570878)\n"
    );
    let _ = writeln!(md, "Produced by `bash scripts/reproduce.sh` (`hill reproduce`). Every number below is computed in this run.\n");
    let _ = writeln!(
        md,
        "## The paper's claims (how each is decided: docs/experiments.md)\n"
    );
    let _ = writeln!(
        md,
        "| # | claim | paper | ours | what the code tests | verdict | 20 s rule |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|");
    let _ = writeln!(
        md,
        "| 1 | The CE's isotonic F-v relation is Hill's hyperbola, exactly for kappa_v = 0 | derived (A.5) | {} quick releases of the CE FMU, six muscles: max rel. deviation of v_CE from (A.5) {dev:.1e} | E4: the largest relative deviation of the simulated v_CE from (A.5) is below 1e-9, with kappa_v = 0 only (the case kappa_v > 0, where (A.5) is not exact, is not tested) | {} | - |",
        e4_points.len(),
        yes(dev < 1e-9)
    );
    let _ = writeln!(
        md,
        "| 2 | The rig's F-v points match theory and rat gastrocnemius; hyperbola fit R^2 about 0.97 | R^2 = 0.97 | fit A = {:.3} N ({:+.1} %), B = {:.4} m/s ({:+.1} %), F0 = {:.2} N, R^2 = {:.4} (190 trials) | E3: the hyperbola fitted to the 190 simulated rig points has A and B within 10 % of the theory values (the rat gastrocnemius' A = 2.68 N, B = 0.042 m/s, the rig's defaults); single points are not compared with theory, F0 is not tested, R^2 is reported, not tested (ours is higher than the paper's because the modelled scatter is smaller than the real rig's) | {} | - |",
        e3.fit.a, 100.0 * a_dev, e3.fit.b, 100.0 * b_dev, e3.fit.f0, e3.fit.r2, yes(c2)
    );
    let dc = decided.claims;
    let _ = writeln!(
        md,
        "| 3 | Without feedback the muscle-driven pendulum does not topple | holds | {} | E5 by stability: the muscle pair without feedback is stable for all three perturbations | {} | {} |",
        super::e5_verdict::numbers(&decided, 3),
        yes(dc.c3),
        yes(claims.c3)
    );
    let _ = writeln!(
        md,
        "| 4 | With P the muscle pair does better than the torque generator for all perturbations | holds | {} | E5 by stability: with P the muscle pair is better than the torque generator for each perturbation | {} | {} |",
        super::e5_verdict::numbers(&decided, 4),
        yes(dc.c4),
        yes(claims.c4)
    );
    let _ = writeln!(
        md,
        "| 5 | With PID the torque generator does better | holds | {} | E5 by stability: with PID the torque generator is better than the muscle pair for each perturbation | {} | {} |",
        super::e5_verdict::numbers(&decided, 5),
        yes(dc.c5),
        yes(claims.c5)
    );
    let _ = writeln!(
        md,
        "\nCriterion of claims 3-5 (`src/experiments/e5_verdict.rs`): {}. The 20 s rule (beside it): upright at 20 s where the other toppled, or both upright and the smaller peak |beta|; it counts a loop that grows or topples after 20 s as upright.\n",
        super::e5_verdict::CRITERION
    );
    let (n_all, a3, a4, a5) = super::e5_calgrid::count(&choices, |c| !c.literal);
    let (n_adm, b3, b4, b5) = super::e5_calgrid::count(&choices, |c| !c.literal && c.admissible());
    let (n_lit, l3, l4, l5) = super::e5_calgrid::count(&choices, |c| c.literal);
    let literal = super::e5_calgrid::literal_at(&choices, &cal).map(|c| c.decided.claims);
    let _ = writeln!(
        md,
        "Claims 3-5 use the calibrated stance parameters r = {} m, u0 = {}, x0 = {}, l_MTC0 = {:.4} m, stim_gain = {:.4}. \
         The calibration admits only points where the muscles alone are stiffer than gravity: static joint stiffness \
         K >= {} m g h (here K = {:.2} m g h). That presupposes claim 3: at an admitted point the pair holds the upright \
         statically without feedback. Across the moment arms of the 20 s robustness study ({} calibrations): claim 3 holds in {}, claim 4 in {}, claim 5 in {} (20 s rule).\n",
        cal.r_moment,
        cal.u0,
        cal.x0,
        cal.l_mtc0,
        cal.stim_gain,
        super::e5::MARGIN,
        cal.stiffness / cal.gravity_stiffness,
        rob.len(),
        rob.iter().filter(|r| r.1.c3).count(),
        rob.iter().filter(|r| r.1.c4).count(),
        rob.iter().filter(|r| r.1.c5).count()
    );
    let _ = writeln!(
        md,
        "### The calibration varied, and the paper's literal muscle gains\n\n\
         The claims by stability over a grid of calibration choices: moment arm r in {:?} m x co-contraction u0 in {:?}, the CE at its \
         optimum in the upright (x0 = 0), each with its own l_MTC0 and the stim_gain of equal static loop gains; and each with the paper's \
         literal muscle gains (P 1, PID 1 / 0.3 / 0.3 as stimulation per rad: stim_gain = 1). Each grid point appears twice (equal static loop gains, literal gains); the E5 calibration with the literal gains is a row of its own unless it is a grid point. \
         Only linearly stable muscle loops are simulated (in-process with the FMUs' coupling, all three perturbations, 30 s and 60 s when the 30 s run is not clearly decided: toppled, or the residual halved from 10-20 s to 20-30 s); the torque generator's cases are E5's.\n\n\
         - Equal static loop gains, all {n_all} choices: claim 3 holds in {a3}, claim 4 in {a4}, claim 5 in {a5}.\n\
         - Of these the {n_adm} admissible ones (K >= {} m g h): claim 3 in {b3}, claim 4 in {b4}, claim 5 in {b5}.\n\
         - Literal gains (stim_gain 1), {n_lit} choices: claim 3 in {l3}, claim 4 in {l4}, claim 5 in {l5}; \
         at the E5 calibration: claim 3 {}, claim 4 {}, claim 5 {}.\n\n{grid_md}\nCSV: `e5_calibration_grid.csv`.\n",
        super::e5_calgrid::R_CHOICES,
        super::e5_calgrid::U0_CHOICES,
        super::e5::MARGIN,
        literal.map_or("-", |c| plain(c.c3)),
        literal.map_or("-", |c| plain(c.c4)),
        literal.map_or("-", |c| plain(c.c5)),
    );
    md.push_str(&delay_md);
    let stability = crate::stability::report::paper_gains(
        &cal,
        hill_physics::delay_pid::DelayPidParams::default().delay,
        &crate::stability::Options::default(),
    )?;
    write_atomic(out, "stability_paper_gains.md", stability.as_bytes())?;
    let _ = writeln!(
        md,
        "## Linear stability at the upright at the paper's gains\n\n\
         The loops linearized at the upright \
         (`hill stability`; a linear delay differential equation, rightmost characteristic roots \
         by Chebyshev collocation) give, at the paper's gains and the calibration above, the \
         following; a loop is asymptotically stable when its rightmost root has a negative real \
         part. For the muscle pair the force-velocity relation has a kink at v_CE = 0, so each \
         muscle is linearized on its concentric and on its eccentric side, and the verdict is \
         the worst of the branch combinations.\n\n{stability}"
    );
    for section in [&e1, &e2, &e3_md, &e4_md, &e5_md, &mono_md] {
        md.push_str(section);
        md.push('\n');
    }
    if let Some(e6) = crate::stability::e6maps::report_section(out) {
        md.push_str(&e6);
        md.push('\n');
    }
    write_atomic(out, "report.md", md.as_bytes())
}
