//! The main job: every experiment into one results folder, and `report.md`, a results section:
//! a summary of the conditional verdicts, the assumptions and what cannot be tested, the claims
//! table (each claim in the paper's sense and strictly, with its criterion and its share over the
//! admissible calibrations and both gain mappings), E1-E4, E5, the calibrations, the sensitivity,
//! the delay, E6, an appendix (coupling error, numerics, the 20 s rule) and an index of the files.

use super::claims::{self, Delay, Run, Study, Verdicts};
use super::e5::STEP;
use super::e5_calgrid::{self, Member, TorqueSide};
use super::report_text::{self, Facts};
use crate::output::write_atomic;
use crate::stance::Actuator;
use anyhow::{anyhow, Result};
use hill_physics::rig::RigParams;
use std::path::{Path, PathBuf};

/// Progress stages of [`reproduce`] (for the progress bar): E1-E4, the 18 runs of E5, the
/// delay sweep, the gain search, the calibrations and the sensitivity.
pub const STAGES: u64 = 4 + 18 + 4 + 4;

/// The runs of E5 (the 60 s co-simulations through the FMUs) as the verdicts see them.
fn e5_runs(
    decided: &super::e5_verdict::Decided,
    results: &[super::e5::CaseResult],
) -> Result<Study> {
    let runs = |a: Actuator, mode: &str| -> Result<Vec<Run>> {
        super::e5::PERTURBATIONS
            .iter()
            .map(|(_, p)| {
                let r = results
                    .iter()
                    .find(|r| r.actuator == a && r.mode == mode && r.perturbation == *p)
                    .ok_or_else(|| anyhow!("E5: no run {a:?} {mode} {p}"))?;
                let j = decided
                    .get(a, mode, p)
                    .ok_or_else(|| anyhow!("E5: no verdict {a:?} {mode} {p}"))?
                    .judged;
                let stood = j.sim.is_some_and(|c| e5_calgrid::stood(&c));
                Ok(Run::from_trace(
                    &r.long.t,
                    &r.long.beta,
                    r.long.toppled_at,
                    stood,
                    j.linear.stable(),
                ))
            })
            .collect()
    };
    Ok(Study {
        muscles_none: runs(Actuator::Muscles, "none")?,
        muscles_p: runs(Actuator::Muscles, "P")?,
        torque_p: runs(Actuator::Torque, "P")?,
        muscles_pid: runs(Actuator::Muscles, "PID")?,
        torque_pid: runs(Actuator::Torque, "PID")?,
    })
}

/// Run E1-E5 and the studies into `out` and write `out/report.md` (last, atomically: a report that
/// exists is complete).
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
    let e3_md = super::e3::report::write(out, &hw, &e3)?;
    progress("E4 six muscles");
    let (e4_md, e4_points) = super::e4::run(
        &root.join("experiments/e4_fv_six_muscles.json"),
        fmu_dir,
        out,
    )?;
    let (e5_md, cal, claims20, decided, mono_md, results, twenty) =
        super::e5_run::run(root, fmu_dir, out, progress)?;
    progress("E5 delay sweep");
    let (delay_md, delay) = super::e5_delay::run(root, fmu_dir, out, &cal)?;
    let study = e5_runs(&decided, &results)?;
    let torque = TorqueSide {
        p: study.torque_p.clone(),
        pid: study.torque_pid.clone(),
        p_critical: delay.critical[0],
        p_share: delay.share_at_0_1[0],
    };
    progress("E5 claim 5: the gain plane");
    let (search, cells) = super::e5_search::search(&cal)?;
    let (search_md, search_csv) = super::e5_search::write(&search, &cells);
    write_atomic(out, "e5_claim5_search.csv", &search_csv.into_bytes())?;
    let e5_delay = Delay {
        muscles_critical: delay.critical[2],
        torque_critical: delay.critical[0],
        muscles_share: delay.share_at_0_1[2],
        torque_share: delay.share_at_0_1[0],
        delay: e5_calgrid::DELAY,
    };
    let verdicts: Verdicts = claims::decide(&study, Some(&e5_delay), Some(search));
    progress("E5 calibrations and gain mappings");
    let (members, unreachable) = e5_calgrid::run(&torque)?;
    let (family_md, family_csv) = e5_calgrid::table(&members);
    write_atomic(out, "e5_calibration_grid.csv", &family_csv.into_bytes())?;
    progress("E5 sensitivity to the muscle");
    let (sens_md, _) = super::e5_sensitivity::run(out, &torque)?;
    super::muscle_curves::run(fmu_dir, out)?;
    let stability = crate::stability::report::paper_gains(
        &cal,
        hill_physics::delay_pid::DelayPidParams::default().delay,
        &crate::stability::Options::at_step(STEP),
    )?;
    write_atomic(out, "stability_paper_gains.md", stability.as_bytes())?;

    let (ta, tb, _) = e3.theory;
    let facts = Facts {
        c1_dev: super::e4::max_rel_dev(&e4_points),
        c1_points: e4_points.len(),
        c2_a: (e3.fit.a, (e3.fit.a - ta) / ta),
        c2_b: (e3.fit.b, (e3.fit.b - tb) / tb),
        c2_f0_r2: (e3.fit.f0, e3.fit.r2),
        cal,
        verdicts,
        study: &study,
        delay: e5_delay,
        search,
        members: &members,
        unreachable: &unreachable,
        claims20,
    };
    let admissible: Vec<&Member> = members.iter().filter(|m| m.admissible()).collect();
    let mut md = String::new();
    md.push_str(&report_text::head(&facts, &admissible));
    for s in [&e1, &e2, &e3_md, &e4_md] {
        md.push_str(s);
        md.push('\n');
    }
    md.push_str("![Fig. 3a](e3_fig3a.png)\n\n![Fig. 3b](fig3b_fv_six_muscles.png)\n\n");
    md.push_str("![Fig. 3b normalized](fig3b_normalized.png)\n\n");
    md.push_str("The muscle FMU's characteristic curves (`hill muscle-curves`): ");
    md.push_str("![muscle characteristics](muscle_characteristics.png)\n\n");
    md.push_str(&e5_md);
    md.push('\n');
    md.push_str(&report_text::claim_details(&facts, &search_md));
    md.push_str(&report_text::calibrations(&facts, &family_md));
    md.push_str(&sens_md);
    md.push('\n');
    md.push_str(&delay_md);
    md.push_str("![delay sweep](fig5_delay_sweep.png)\n\n");
    md.push_str(&format!(
        "## Linear stability at the upright at the paper's gains\n\n\
         The loops linearized at the upright (`hill stability`; rightmost characteristic roots by \
         Chebyshev collocation) at the paper's gains and the E5 calibration; for the muscle pair \
         each muscle linearized on both sides of the force-velocity kink, the worst combination \
         decides.\n\n{stability}\n"
    ));
    md.push_str(&report_text::e6(out));
    md.push_str("# Appendix\n\n");
    md.push_str(&mono_md);
    md.push('\n');
    md.push_str(report_text::NUMERICS);
    md.push_str(&twenty);
    md.push('\n');
    md.push_str(&report_text::index(out)?);
    let md = report_text::wrap(&md, 100);
    write_atomic(out, "report.md", md.as_bytes())
}
