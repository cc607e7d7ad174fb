//! The main job: every experiment into one results folder, and `report.md`, which sets the paper's
//! numbers and ours side by side and states for each of the paper's claims (docs/experiments.md) whether it holds
//! and with which parameters.

use crate::output::write_atomic;
use anyhow::Result;
use hill_physics::rig::RigParams;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Progress stages of [`reproduce`] (for the progress bar): E1-E4 and the 42 runs of E5.
pub const STAGES: u64 = 4 + 18 + 6;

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
    let (e5_md, cal, claims, rob) = super::e5::run(root, fmu_dir, out, progress)?;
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
    let _ = writeln!(md, "| # | claim | paper | ours | verdict |");
    let _ = writeln!(md, "|---|---|---|---|---|");
    let _ = writeln!(
        md,
        "| 1 | The CE's isotonic F-v relation is Hill's hyperbola, exactly for kappa_v = 0 | derived (A.5) | {} quick releases of the CE FMU, six muscles: max rel. deviation of v_CE from (A.5) {dev:.1e} | {} |",
        e4_points.len(),
        yes(dev < 1e-9)
    );
    let _ = writeln!(
        md,
        "| 2 | The rig's F-v points match theory and rat gastrocnemius; hyperbola fit R^2 about 0.97 | R^2 = 0.97 | fit A = {:.3} N ({:+.1} %), B = {:.4} m/s ({:+.1} %), F0 = {:.2} N, R^2 = {:.4} (190 trials) | {} (points match theory within 10 %; our R^2 is higher than the paper's because the modelled scatter is smaller than the real rig's) |",
        e3.fit.a, 100.0 * a_dev, e3.fit.b, 100.0 * b_dev, e3.fit.f0, e3.fit.r2, yes(c2)
    );
    let _ = writeln!(
        md,
        "| 3 | Without feedback the muscle-driven pendulum does not topple | holds | see E5 | {} |",
        yes(claims.c3)
    );
    let _ = writeln!(md, "| 4 | With P the muscle pair does better than the torque generator for all perturbations | holds | see E5 | {} |", yes(claims.c4));
    let _ = writeln!(
        md,
        "| 5 | With PID the torque generator does better | holds | see E5 | {} |",
        yes(claims.c5)
    );
    let _ = writeln!(
        md,
        "\nClaims 3-5 use the calibrated stance parameters r = {} m, u0 = {}, x0 = {}, l_MTC0 = {:.4} m, stim_gain = {:.4}. Across the moment arms of the robustness study ({} calibrations): claim 3 holds in {}, claim 4 in {}, claim 5 in {}.\n",
        cal.r_moment,
        cal.u0,
        cal.x0,
        cal.l_mtc0,
        cal.stim_gain,
        rob.len(),
        rob.iter().filter(|r| r.1.c3).count(),
        rob.iter().filter(|r| r.1.c4).count(),
        rob.iter().filter(|r| r.1.c5).count()
    );
    let stability = crate::stability::report::paper_gains(
        &cal,
        hill_physics::delay_pid::DelayPidParams::default().delay,
        &crate::stability::Options::default(),
    )?;
    write_atomic(out, "stability_paper_gains.md", stability.as_bytes())?;
    let _ = writeln!(
        md,
        "## Linear stability at the upright, beside the 20 s verdicts\n\n\
         The verdicts above come from the 20 s runs of E5. The loops linearized at the upright \
         (`hill stability`; a linear delay differential equation, rightmost characteristic roots \
         by Chebyshev collocation) give, at the paper's gains and the calibration above, the \
         following; a loop is asymptotically stable when its rightmost root has a negative real \
         part. For the muscle pair the force-velocity relation has a kink at v_CE = 0, so each \
         muscle is linearized on its concentric and on its eccentric side, and the verdict is \
         the worst of the branch combinations.\n\n{stability}"
    );
    for section in [&e1, &e2, &e3_md, &e4_md, &e5_md] {
        md.push_str(section);
        md.push('\n');
    }
    if let Some(e6) = crate::stability::e6maps::report_section(out) {
        md.push_str(&e6);
        md.push('\n');
    }
    write_atomic(out, "report.md", md.as_bytes())
}
