//! The main job as one list ([`MAIN_JOB`]): every experiment implements [`Experiment`] (its name,
//! the files it writes into the results folder, and its run, which computes, writes those files
//! and leaves its report section and its results in the [`Job`] for the experiments after it and
//! for the report). `hill reproduce` ([`super::report::reproduce`]) runs the list in order and then
//! assembles `report.md` from the job; `hill bench` times each entry of the same list.
//!
//! A new experiment: a module of its own (a folder when it has several files, like `e3/` and
//! `e5/`), a unit struct implementing [`Experiment`] here, its place in [`MAIN_JOB`] (after the
//! experiments whose results it reads), a field of [`Job`] for what others need of it, and its
//! section's place in [`super::report::assemble`].

use super::claims::{self, Delay, GainSearch, Run, Study, Verdicts};
use super::e3::E3;
use super::e5::calgrid::{self, Member, TorqueSide, Unreachable};
use super::e5::study::Outcome;
use super::e5::STEP;
use crate::output::write_atomic;
use crate::stance::{Actuator, Calibration};
use anyhow::{anyhow, Result};
use hill_physics::rig::RigParams;
use std::path::Path;

/// One experiment of the main job.
pub trait Experiment: Sync {
    /// What the progress bar and `hill bench` call it.
    fn name(&self) -> &'static str;
    /// The files it writes into the results folder, by name or by stem (`e3_fig3a`: its PNG and
    /// SVG), as `report.md`'s index ([`super::report_text::DESCRIBED`]) describes them.
    fn files(&self) -> &'static [&'static str];
    /// Compute, write [`Experiment::files`] into `job.out`, and leave the report section and the
    /// results in `job`.
    fn run(&self, job: &mut Job) -> Result<()>;
}

/// What the experiments of one main job share: where things are, and what each left.
pub struct Job<'a> {
    pub root: &'a Path,
    pub fmu_dir: &'a Path,
    pub out: &'a Path,
    /// Called with a stage name as each stage begins (E5 also per case).
    pub progress: &'a (dyn Fn(&str) + Sync),
    pub e1: Option<String>,
    pub e2: Option<String>,
    /// E3: the rig's hardware parameters, the result and its section.
    pub e3: Option<(RigParams, E3, String)>,
    /// E4: its section and the simulated points.
    pub e4: Option<(String, Vec<super::e4::Point>)>,
    pub e5: Option<Outcome>,
    /// The 60 s E5 runs as the verdicts see them, and the torque side of the claims.
    pub study: Option<(Study, TorqueSide)>,
    /// The delay sweep's section and the delay part of claim 4.
    pub delay: Option<(String, Delay)>,
    /// The gain search's section and result.
    pub search: Option<(String, GainSearch)>,
    /// The calibration grid: its members, the unreachable points and its section.
    pub calibrations: Option<(Vec<Member>, Vec<Unreachable>, String)>,
    pub sensitivity: Option<String>,
    /// The table at the paper's gains (`stability_paper_gains.md`).
    pub stability: Option<String>,
}

impl<'a> Job<'a> {
    /// A job writing into `out`, nothing run yet.
    pub fn new(
        root: &'a Path,
        fmu_dir: &'a Path,
        out: &'a Path,
        progress: &'a (dyn Fn(&str) + Sync),
    ) -> Self {
        Self {
            root,
            fmu_dir,
            out,
            progress,
            e1: None,
            e2: None,
            e3: None,
            e4: None,
            e5: None,
            study: None,
            delay: None,
            search: None,
            calibrations: None,
            sensitivity: None,
            stability: None,
        }
    }

    /// The E5 calibration (after [`E5`]).
    pub fn calibration(&self) -> Result<Calibration> {
        need(&self.e5, "E5").map(|o| o.1)
    }

    /// The verdicts on claims 3-5 (after the gain search).
    pub fn verdicts(&self) -> Result<Verdicts> {
        let (study, _) = need(&self.study, "E5 delay sweep")?;
        let (_, delay) = need(&self.delay, "E5 delay sweep")?;
        let (_, search) = need(&self.search, "E5 gain search")?;
        Ok(claims::decide(study, Some(delay), Some(*search)))
    }
}

/// The result `r` of experiment `name`, or an error saying it has not run.
pub fn need<'r, T>(r: &'r Option<T>, name: &str) -> Result<&'r T> {
    r.as_ref()
        .ok_or_else(|| anyhow!("{name} has not run (the main job runs it first)"))
}

/// The runs of E5 (the 60 s co-simulations through the FMUs) as the verdicts see them.
fn e5_runs(
    decided: &super::e5::verdict::Decided,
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
                let stood = j.sim.is_some_and(|c| calgrid::stood(&c));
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

/// E1: Table 1.
pub struct E1;
/// E2: the rig's isometric contractions.
pub struct E2;
/// E3: the rig's quick releases, Fig. 3a.
pub struct E3Releases;
/// E4: the six muscles' F-v, Fig. 3b.
pub struct E4;
/// E5: Fig. 4, the stance task (its cases, references, verdicts and figure).
pub struct E5;
/// E5: the feedback delay swept.
pub struct E5Delay;
/// E5: claim 5 over the PID gain plane.
pub struct E5Search;
/// E5: the claims over the admissible calibrations and both gain mappings.
pub struct E5Calibrations;
/// E5: the claims' sensitivity to the muscle's parameters.
pub struct E5Sensitivity;
/// The muscle FMU's characteristic curves.
pub struct MuscleCurves;
/// The linear stability table at the paper's gains.
pub struct PaperGains;

/// The main job, in order (each entry after those whose results it reads).
pub const MAIN_JOB: [&dyn Experiment; 11] = [
    &E1,
    &E2,
    &E3Releases,
    &E4,
    &E5,
    &E5Delay,
    &E5Search,
    &E5Calibrations,
    &E5Sensitivity,
    &MuscleCurves,
    &PaperGains,
];

impl Experiment for E1 {
    fn name(&self) -> &'static str {
        "E1 Table 1"
    }
    fn files(&self) -> &'static [&'static str] {
        &["e1_table1"]
    }
    fn run(&self, job: &mut Job) -> Result<()> {
        job.e1 = Some(super::e1::run(job.out)?);
        Ok(())
    }
}

impl Experiment for E2 {
    fn name(&self) -> &'static str {
        "E2 isometric"
    }
    fn files(&self) -> &'static [&'static str] {
        &[
            "e2_isometric.csv",
            "e2_isometric_trace.csv",
            "e2_isometric.md",
        ]
    }
    fn run(&self, job: &mut Job) -> Result<()> {
        job.e2 = Some(super::e2::run(job.out)?);
        Ok(())
    }
}

impl Experiment for E3Releases {
    fn name(&self) -> &'static str {
        "E3 quick releases on the rig"
    }
    fn files(&self) -> &'static [&'static str] {
        &[
            "e3_fv_points.csv",
            "e3_fit.csv",
            "e3_scatter_causes.csv",
            "e3_fig3a",
            "e3_quick_release.md",
        ]
    }
    fn run(&self, job: &mut Job) -> Result<()> {
        let hw = RigParams::default_hardware();
        let e3 = super::e3::compute(&hw)?;
        let md = super::e3::report::write(job.out, &hw, &e3)?;
        job.e3 = Some((hw, e3, md));
        Ok(())
    }
}

impl Experiment for E4 {
    fn name(&self) -> &'static str {
        "E4 six muscles"
    }
    fn files(&self) -> &'static [&'static str] {
        &[
            "e4_fv_six_muscles",
            "fig3b_fv_six_muscles",
            "fig3b_normalized",
        ]
    }
    fn run(&self, job: &mut Job) -> Result<()> {
        let file = job.root.join("experiments/e4_fv_six_muscles.json");
        job.e4 = Some(super::e4::run(&file, job.fmu_dir, job.out)?);
        Ok(())
    }
}

impl Experiment for E5 {
    fn name(&self) -> &'static str {
        "E5 stance"
    }
    fn files(&self) -> &'static [&'static str] {
        &[
            "e5_table.csv",
            "e5_traces",
            "e5_status.csv",
            "e5_fig4.md",
            "fig4_beta_grid",
            "fig4_torque_stim",
            "fig4_1hz_zoom",
        ]
    }
    fn run(&self, job: &mut Job) -> Result<()> {
        job.e5 = Some(super::e5::study::run(
            job.root,
            job.fmu_dir,
            job.out,
            job.progress,
        )?);
        Ok(())
    }
}

impl Experiment for E5Delay {
    fn name(&self) -> &'static str {
        "E5 delay sweep"
    }
    fn files(&self) -> &'static [&'static str] {
        &[
            "e5_delay_sweep.csv",
            "e5_delay_critical.csv",
            "fig5_delay_sweep",
        ]
    }
    fn run(&self, job: &mut Job) -> Result<()> {
        let cal = job.calibration()?;
        let (md, delay) = super::e5::delay::run(job.root, job.fmu_dir, job.out, &cal)?;
        let (_, _, _, decided, _, results, _) = need(&job.e5, "E5")?;
        let study = e5_runs(decided, results)?;
        let torque = TorqueSide {
            p: study.torque_p.clone(),
            pid: study.torque_pid.clone(),
            p_critical: delay.critical[0],
            p_share: delay.share_at_0_1[0],
        };
        job.study = Some((study, torque));
        job.delay = Some((
            md,
            Delay {
                muscles_critical: delay.critical[2],
                torque_critical: delay.critical[0],
                muscles_share: delay.share_at_0_1[2],
                torque_share: delay.share_at_0_1[0],
                delay: calgrid::DELAY,
            },
        ));
        Ok(())
    }
}

impl Experiment for E5Search {
    fn name(&self) -> &'static str {
        "E5 claim 5: the gain plane"
    }
    fn files(&self) -> &'static [&'static str] {
        &["e5_claim5_search.csv"]
    }
    fn run(&self, job: &mut Job) -> Result<()> {
        let (search, cells) = super::e5::search::search(&job.calibration()?)?;
        let (md, csv) = super::e5::search::write(&search, &cells);
        write_atomic(job.out, "e5_claim5_search.csv", &csv.into_bytes())?;
        job.search = Some((md, search));
        Ok(())
    }
}

impl Experiment for E5Calibrations {
    fn name(&self) -> &'static str {
        "E5 calibrations and gain mappings"
    }
    fn files(&self) -> &'static [&'static str] {
        &["e5_calibration_grid.csv"]
    }
    fn run(&self, job: &mut Job) -> Result<()> {
        let (_, torque) = need(&job.study, "E5 delay sweep")?;
        let (members, unreachable) = calgrid::run(torque)?;
        let (md, csv) = calgrid::table(&members);
        write_atomic(job.out, "e5_calibration_grid.csv", &csv.into_bytes())?;
        job.calibrations = Some((members, unreachable, md));
        Ok(())
    }
}

impl Experiment for E5Sensitivity {
    fn name(&self) -> &'static str {
        "E5 sensitivity to the muscle"
    }
    fn files(&self) -> &'static [&'static str] {
        &["e5_sensitivity.csv", "fig_sensitivity"]
    }
    fn run(&self, job: &mut Job) -> Result<()> {
        let (_, torque) = need(&job.study, "E5 delay sweep")?;
        let (md, _) = super::e5::sensitivity::run(job.out, torque)?;
        job.sensitivity = Some(md);
        Ok(())
    }
}

impl Experiment for MuscleCurves {
    fn name(&self) -> &'static str {
        "muscle characteristics"
    }
    fn files(&self) -> &'static [&'static str] {
        &["muscle_characteristics"]
    }
    fn run(&self, job: &mut Job) -> Result<()> {
        super::muscle_curves::run(job.fmu_dir, job.out)
    }
}

impl Experiment for PaperGains {
    fn name(&self) -> &'static str {
        "linear stability at the paper's gains"
    }
    fn files(&self) -> &'static [&'static str] {
        &["stability_paper_gains.md"]
    }
    fn run(&self, job: &mut Job) -> Result<()> {
        let md = crate::stability::report::paper_gains(
            &job.calibration()?,
            hill_physics::delay_pid::DelayPidParams::default().delay,
            &crate::stability::Options::at_step(STEP),
        )?;
        write_atomic(job.out, "stability_paper_gains.md", md.as_bytes())?;
        job.stability = Some(md);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::MAIN_JOB;
    use crate::experiments::report_text::DESCRIBED;

    /// The index entries that are not one experiment's files: the report, the E6 and fmpy
    /// folders (written by scripts), a stale file of an older run, and the catch-alls.
    const NOT_THE_JOBS: [&str; 8] = [
        "report.md",
        "e6",
        "fmpy",
        "e5_robustness.csv",
        "e5_monolithic",
        "e4_",
        "e5_",
        "fig",
    ];

    #[test]
    fn every_file_of_the_index_is_one_experiments_and_every_experiments_file_is_described() {
        for (stem, _) in DESCRIBED {
            let owners: Vec<&str> = MAIN_JOB
                .iter()
                .filter(|e| e.files().contains(&stem))
                .map(|e| e.name())
                .collect();
            let want = usize::from(!NOT_THE_JOBS.contains(&stem));
            assert_eq!(owners.len(), want, "{stem}: {owners:?}");
        }
        for e in MAIN_JOB {
            for f in e.files() {
                assert!(DESCRIBED.iter().any(|(k, _)| k == f), "{}: {f}", e.name());
            }
        }
        let mut names: Vec<&str> = MAIN_JOB.iter().map(|e| e.name()).collect();
        names.dedup();
        assert_eq!(names.len(), MAIN_JOB.len());
    }
}
