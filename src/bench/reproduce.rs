//! The whole E1-E5 reproduction: `hill reproduce` as a child process (wall time, CPU time, peak
//! memory), and an in-process breakdown by experiment.

use super::measure::{process_cpu, run_measured};
use super::{scratch_dir, verdict, Ctx, Target};
use anyhow::{anyhow, Result};
use std::fmt::Write as _;
use std::process::Command;
use std::time::{Duration, Instant};

/// The whole reproduction (skipped with `--no-reproduce`).
pub(super) fn reproduce(ctx: &Ctx, md: &mut String, targets: &mut Vec<Target>) -> Result<()> {
    let Ctx {
        root,
        fmu_dir,
        opts,
        slow,
        ..
    } = *ctx;
    let _ = writeln!(
        md,
        "## The whole E1-E5 reproduction (`hill reproduce`, FMUs already built)\n"
    );
    if opts.reproduce {
        let dir = scratch_dir("reproduce")?;
        let exe = std::env::current_exe()?;
        let mut runs = Vec::new();
        for _ in 0..slow {
            runs.push(run_measured(
                Command::new(&exe)
                    .current_dir(root)
                    .arg("reproduce")
                    .arg("--out")
                    .arg(dir.join("results"))
                    .arg("--fmu-dir")
                    .arg(fmu_dir)
                    .stdout(std::process::Stdio::null())
                    .stderr(std::process::Stdio::null()),
            )?);
        }
        let best = runs
            .iter()
            .min_by_key(|u| u.wall)
            .copied()
            .ok_or_else(|| anyhow!("no run"))?;
        let rss = runs.iter().map(|u| u.max_rss).max().unwrap_or(0) as f64 / 1048576.0;
        let cpu = (best.user + best.system).as_secs_f64();
        let _ = writeln!(
            md,
            "| wall [s] | CPU user + system [s] | CPU / wall | peak RSS [MB] |"
        );
        let _ = writeln!(md, "|---|---|---|---|");
        let _ = writeln!(
            md,
            "| {:.2} | {cpu:.2} | {:.2} | {rss:.1} |\n",
            best.wall.as_secs_f64(),
            cpu / best.wall.as_secs_f64()
        );
        // In-process breakdown (the same functions `reproduce` calls, one after the other).
        let out = dir.join("stages");
        // The main job's list, as `hill reproduce` runs it (each experiment after those whose
        // results it reads).
        let mut stages: Vec<(&str, Duration, Duration)> = Vec::new();
        let no_progress = |_: &str| {};
        let mut job = crate::experiments::registry::Job::new(root, fmu_dir, &out, &no_progress);
        for e in crate::experiments::registry::MAIN_JOB {
            let (t, c) = (Instant::now(), process_cpu());
            e.run(&mut job)?;
            stages.push((e.name(), t.elapsed(), process_cpu().saturating_sub(c)));
        }
        let _ = writeln!(
            md,
            "In-process breakdown (one run, {} threads; CPU of all threads):\n",
            crate::par::threads()
        );
        let _ = writeln!(md, "| stage | wall [s] | CPU [s] |");
        let _ = writeln!(md, "|---|---|---|");
        for (name, d, c) in &stages {
            let _ = writeln!(
                md,
                "| {name} | {:.2} | {:.2} |",
                d.as_secs_f64(),
                c.as_secs_f64()
            );
        }
        let _ = writeln!(md);
        targets.push((
            "E1-E5 reproduction, wall (2 cores)".into(),
            "< 1 s".into(),
            format!(
                "{:.2} s (CPU {cpu:.2} s, so at least {:.2} s on 2 free cores) {}",
                best.wall.as_secs_f64(),
                cpu / 2.0,
                verdict(best.wall.as_secs_f64() < 1.0)
            ),
        ));
        targets.push((
            "E1-E5 reproduction, peak memory".into(),
            "< 100 MB".into(),
            format!("{rss:.1} MB {}", verdict(rss < 100.0)),
        ));
        let _ = std::fs::remove_dir_all(&dir);
    } else {
        let _ = writeln!(md, "Skipped (--no-reproduce).\n");
    }
    Ok(())
}
