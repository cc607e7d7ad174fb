//! The main job: every experiment into one results folder, and `report.md`, a results section:
//! a summary of the conditional verdicts, the assumptions and what cannot be tested, the claims
//! table (each claim in the paper's sense and strictly, with its criterion and its share over the
//! admissible calibrations and both gain mappings), E1-E4, E5, the calibrations, the sensitivity,
//! the delay, E6, an appendix (coupling error, numerics, the 20 s rule) and an index of the files.

use super::e5::calgrid::Member;
use super::registry::{need, Job, MAIN_JOB};
use super::report_text::{self, Facts};
use crate::output::write_atomic;
use anyhow::Result;
use std::path::{Path, PathBuf};

/// Progress stages of [`reproduce`] (for the progress bar): each experiment of the main job, and
/// E5 once more per case (18).
pub const STAGES: u64 = MAIN_JOB.len() as u64 + 18;

/// Run the main job ([`super::registry::MAIN_JOB`]: E1-E5 and the studies) into `out` and write
/// `out/report.md` (last, atomically: a report that exists is complete).
pub fn reproduce(
    root: &Path,
    fmu_dir: &Path,
    out: &Path,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<PathBuf> {
    let mut job = Job::new(root, fmu_dir, out, progress);
    for e in MAIN_JOB {
        progress(e.name());
        e.run(&mut job)?;
    }
    let md = assemble(&job)?;
    write_atomic(out, "report.md", md.as_bytes())
}

/// `report.md` from what the main job left in `job`.
pub fn assemble(job: &Job) -> Result<String> {
    let (e1, e2) = (need(&job.e1, "E1")?, need(&job.e2, "E2")?);
    let (_, e3, e3_md) = need(&job.e3, "E3")?;
    let (e4_md, e4_points) = need(&job.e4, "E4")?;
    let (e5_md, cal, claims20, _, mono_md, _, twenty) = need(&job.e5, "E5")?;
    let (delay_md, e5_delay) = need(&job.delay, "E5 delay sweep")?;
    let (study, _) = need(&job.study, "E5 delay sweep")?;
    let (search_md, search) = need(&job.search, "E5 gain search")?;
    let (members, unreachable, family_md) = need(&job.calibrations, "E5 calibrations")?;
    let sens_md = need(&job.sensitivity, "E5 sensitivity")?;
    let stability = need(&job.stability, "the paper's gains")?;
    let (ta, tb, _) = e3.theory;
    let facts = Facts {
        c1_dev: super::e4::max_rel_dev(e4_points),
        c1_points: e4_points.len(),
        c2_a: (e3.fit.a, (e3.fit.a - ta) / ta),
        c2_b: (e3.fit.b, (e3.fit.b - tb) / tb),
        c2_f0_r2: (e3.fit.f0, e3.fit.r2),
        cal: *cal,
        verdicts: job.verdicts()?,
        study,
        delay: *e5_delay,
        search: *search,
        members,
        unreachable,
        claims20: *claims20,
    };
    let admissible: Vec<&Member> = members.iter().filter(|m| m.admissible()).collect();
    let mut md = String::new();
    md.push_str(&report_text::head(&facts, &admissible));
    for s in [e1, e2, e3_md, e4_md] {
        md.push_str(s);
        md.push('\n');
    }
    md.push_str("![Fig. 3a](e3_fig3a.png)\n\n![Fig. 3b](fig3b_fv_six_muscles.png)\n\n");
    md.push_str("![Fig. 3b normalized](fig3b_normalized.png)\n\n");
    md.push_str("The muscle FMU's characteristic curves (`hill muscle-curves`): ");
    md.push_str("![muscle characteristics](muscle_characteristics.png)\n\n");
    md.push_str(e5_md);
    md.push('\n');
    md.push_str(&report_text::claim_details(&facts, search_md));
    md.push_str(&report_text::calibrations(&facts, family_md));
    md.push_str(sens_md);
    md.push('\n');
    md.push_str(delay_md);
    md.push_str("![delay sweep](fig5_delay_sweep.png)\n\n");
    md.push_str(&format!(
        "## Linear stability at the upright at the paper's gains\n\n\
         The loops linearized at the upright (`hill stability`; rightmost characteristic roots by \
         Chebyshev collocation) at the paper's gains and the E5 calibration; for the muscle pair \
         each muscle linearized on both sides of the force-velocity kink, the worst combination \
         decides.\n\n{stability}\n"
    ));
    md.push_str(&report_text::e6(job.out));
    md.push_str("# Appendix\n\n");
    md.push_str(mono_md);
    md.push('\n');
    md.push_str(report_text::NUMERICS);
    md.push_str(twenty);
    md.push('\n');
    md.push_str(&report_text::index(job.out)?);
    Ok(report_text::wrap(&md, 100))
}
