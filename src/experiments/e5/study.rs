//! The E5 study as `hill e5` and the report run it ([`run`]): the cases of [`super::e5`]
//! co-simulated, the monolithic runs of [`super::mono`], the verdicts by stability of
//! [`super::verdict`], Fig. 4 ([`super::fig4`]), and E5's files and report section.

use super::*;
use crate::output::{write_atomic, Csv};
use crate::stance::{self, Actuator, Calibration, Trace};
use anyhow::{anyhow, Result};
use hill_physics::delay_pid::ControllerMode;
use std::fmt::Write;
use std::path::Path;

/// What [`run`] returns: the Markdown, the calibration, the 20 s verdicts on claims 3-5, the
/// verdicts by stability ([`super::verdict`]), the report's section on the two references of
/// the coupling error ([`super::mono::section`]), the 18 cases and the appendix on the 20 s rule.
pub type Outcome = (
    String,
    Calibration,
    Claims,
    super::verdict::Decided,
    String,
    Vec<CaseResult>,
    String,
);

/// Run E5 and write its outputs; returns the Markdown, the calibration and the verdicts on claims 3-5.
pub fn run(
    root: &Path,
    fmu_dir: &Path,
    out: &Path,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<Outcome> {
    let cal = calibration()?;
    let results = simulate(root, fmu_dir, &cal, progress)?;
    let monos = super::mono::simulate(root, fmu_dir)?;
    if monos.len() != results.len() {
        return Err(anyhow!(
            "{} monolithic runs for {} cases",
            monos.len(),
            results.len()
        ));
    }
    // Traces.
    for r in &results {
        let stem = format!(
            "e5_{:?}_{}_{}",
            r.actuator,
            r.mode,
            r.perturbation.replace([' ', '.'], "")
        )
        .to_lowercase();
        let mut csv = Csv::new(&["time_s", "beta_cosim_rad", "beta_reference_rad"]);
        for (k, t) in r.cosim.t.iter().enumerate() {
            let rb = r
                .reference
                .beta
                .get(k)
                .map_or(String::new(), |b| b.to_string());
            csv.row(&[t.to_string(), r.cosim.beta[k].to_string(), rb]);
        }
        write_atomic(
            &out.join("e5_traces"),
            &format!("{stem}.csv"),
            &csv.into_bytes(),
        )?;
    }
    // Table.
    let mut csv = Csv::new(&[
        "actuator",
        "controller",
        "perturbation",
        "toppled_at_s",
        "peak_abs_beta_deg",
        "rms_beta_deg",
        "reference_peak_abs_beta_deg",
        "coupling_error_deg",
        "coupling_error_pct_of_peak",
        "monolithic_toppled_at_s",
        "coupling_error_vs_monolithic_deg",
        "coupling_error_vs_monolithic_pct_of_peak",
    ]);
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## E5: Fig. 4, stance with torque generator and muscle pair\n"
    );
    let _ = writeln!(
        md,
        "Calibration (procedure in `src/stance.rs`, `calibrate`): moment arm r = {} m, upright CE length x0 = {} (l_CE/l_CE,opt - 1), \
         co-contraction u0 = {:.4}, l_MTC0 = {:.6} m; static joint stiffness {:.0} N m/rad = {:.2} m g h; torque per unit stimulation \
         {:.0} N m, stim_gain = {:.5} (muscle Kp = 1 has the static torque gain of torque Kp = 500 N m/rad).\n",
        cal.r_moment, cal.x0, cal.u0, cal.l_mtc0, cal.stiffness, cal.stiffness / cal.gravity_stiffness, cal.torque_per_stimulation, cal.stim_gain
    );
    let _ = writeln!(md, "The first 20 s of each case (the E5 files' stop time; the 60 s status follows below):\n\n| actuator | controller | perturbation | toppled at (first 20 s) [s] | peak abs beta, 0-20 s [deg] | RMS beta [deg] | reference peak [deg] | coupling error [deg] | of peak | vs monolithic FMUs [deg] | of peak |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|");
    let mut worst_pct: f64 = 0.0;
    for (r, mono) in results.iter().zip(&monos) {
        let ce = r.coupling_error();
        let cm = super::mono::coupling_error(&r.cosim, mono);
        let pm = 100.0 * cm / mono.peak_abs().max(1e-300);
        let pct = 100.0 * ce / r.reference.peak_abs().max(1e-300);
        worst_pct = worst_pct.max(pct);
        let topple = r
            .cosim
            .toppled_at
            .map_or("-".to_string(), |t| format!("{t:.3}"));
        csv.row(&[
            format!("{:?}", r.actuator),
            r.mode.into(),
            r.perturbation.into(),
            topple.clone(),
            format!("{:.6}", r.cosim.peak_abs().to_degrees()),
            format!("{:.6}", r.cosim.rms().to_degrees()),
            format!("{:.6}", r.reference.peak_abs().to_degrees()),
            format!("{:.3e}", ce.to_degrees()),
            format!("{pct:.3}"),
            mono.toppled_at
                .map_or("-".to_string(), |t| format!("{t:.6}")),
            format!("{:.3e}", cm.to_degrees()),
            format!("{pm:.2e}"),
        ]);
        let _ = writeln!(
            md,
            "| {:?} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.2e} | {:.2} % | {:.2e} | {:.1e} % |",
            r.actuator,
            r.mode,
            r.perturbation,
            topple,
            r.cosim.peak_abs().to_degrees(),
            r.cosim.rms().to_degrees(),
            r.reference.peak_abs().to_degrees(),
            ce.to_degrees(),
            pct,
            cm.to_degrees(),
            pm
        );
    }
    write_atomic(out, "e5_table.csv", &csv.into_bytes())?;
    let c = claims(&|a, m, p| {
        results
            .iter()
            .find(|r| r.actuator == a && r.mode == m && r.perturbation == p)
            .map(|r| r.cosim.clone())
    });
    let _ = writeln!(md, "\nCoupling error of the 1 ms Gauss-Seidel co-simulation against the monolithic reference ({} ms Dormand-Prince steps on the coupled ODE, the delayed measurement Hermite-interpolated from its own trajectory): largest {worst_pct:.2} % of the reference's peak |beta| (target 1 %).\n", REFERENCE_STEP * 1e3);
    let mut twenty = String::new();
    let _ = writeln!(
        twenty,
        "## Appendix: the 20 s rule\n\nThe rule of the first reproduction, kept for comparison: a loop did better when it was upright at 20 s (the E5 files' stop time) where the other toppled, or both were upright and its peak |beta| over the 20 s was smaller; both toppled: neither. It counts a loop that grows or topples after 20 s as upright. By it, at the E5 calibration:\n"
    );
    let _ = writeln!(
        twenty,
        "- 3. Without feedback the muscle-driven pendulum does not topple: **{}**.",
        yes(c.c3)
    );
    let _ = writeln!(twenty, "- 4. With P the muscle pair does better than the torque generator for all three perturbations: **{}**.", yes(c.c4));
    let _ = writeln!(
        twenty,
        "- 5. With PID the torque generator does better: **{}**.",
        yes(c.c5)
    );
    let outcome = |t: &Trace| match t.toppled_at {
        Some(x) => format!("toppled at {x:.2} s (within 20 s)"),
        None => format!(
            "upright at 20 s, peak over 0-20 s {:.2} deg",
            t.peak_abs().to_degrees()
        ),
    };
    for mode in ["P", "PID"] {
        let _ = writeln!(
            twenty,
            "
  {mode}, muscles vs torque generator:"
        );
        for (_, p) in PERTURBATIONS {
            let get = |a: Actuator| {
                results
                    .iter()
                    .find(|r| r.actuator == a && r.mode == mode && r.perturbation == p)
            };
            if let (Some(m), Some(t)) = (get(Actuator::Muscles), get(Actuator::Torque)) {
                let _ = writeln!(
                    twenty,
                    "  - {p}: muscles {}; torque generator {}.",
                    outcome(&m.cosim),
                    outcome(&t.cosim)
                );
            }
        }
    }
    // The unstable equilibrium of the torque generator without feedback: from a small tilt, per
    // perturbation, in-process (the FMUs' coupling), over the long run.
    let tilts = crate::par::map(&PERTURBATIONS, |&(pert, _)| {
        let mut tilt = stance::e5_setup(Actuator::Torque, ControllerMode::None, pert, &cal);
        tilt.pendulum.theta_start = TILT_DEG.to_radians();
        stance::in_process(&tilt, crate::outcome::LONG_STOP, STEP, true)
    })
    .into_iter()
    .collect::<Result<Vec<Trace>>>()?;
    let tr = &tilts[0];
    let _ = writeln!(
        md,
        "\nThe torque generator without feedback sits on the unstable upright equilibrium: the foot perturbation reaches it only through \
         feedback, so from exactly upright it never moves (beta = -alpha, peak 1 deg). A tilt of 0.001 deg at the start makes it topple at \
         t = {} s (growth rate sqrt(m g h / J) = 3.21 1/s).",
        tr.toppled_at.map_or("(did not topple)".to_string(), |t| format!("{t:.3}"))
    );
    // Verdicts by stability: the linear verdicts and the statuses of the long runs.
    let runs: Vec<_> = results
        .iter()
        .map(|r| {
            let sim = super::verdict::classify_long(&r.long, r.perturbation);
            (r.actuator, r.mode, r.perturbation, Some(sim))
        })
        .collect();
    let decided = super::verdict::decide(&cal, 0.1, &runs)?;
    let (table, scsv) = super::verdict::table(&decided);
    write_atomic(out, "e5_status.csv", &scsv.into_bytes())?;
    let _ = writeln!(
        md,
        "\n### The 18 loops: linear verdict and {} s status\n\nStrict criterion: {}. The simulated status is `upright`, `swaying`, `growing`, `toppled` or `failed` (`src/outcome.rs`): growing when the residual beta(t) - beta(t - T) (T = 1 s for the ramp and 1 Hz, 10 s for 0.1 Hz: the part of the response that does not repeat with the forcing) grows by more than 5 % from the window before the last 10 s to the last 10 s, else upright when the peak |beta| of the last 10 s is within 5 deg of the foot, swaying beyond. The torque generator without feedback is simulated exactly upright, where it never moves (`upright` at the unstable equilibrium; the linear verdict decides).\n\n{table}",
        crate::outcome::LONG_STOP,
        super::verdict::CRITERION
    );
    super::fig4::write(out, &results, &tilts, &cal)?;
    let _ = writeln!(
        md,
        "\n![Fig. 4](fig4_beta_grid.png)\n\nFigure: `fig4_beta_grid.png` / `.svg`, the paper's \
         layout: rows ramp / 1 Hz / 0.1 Hz, columns no feedback / P / PID; beta of both actuators \
         with the foot angle alpha over the {} s runs, a topple marked by a cross at the end of \
         its trace, the 1 Hz row pale with its envelope over the forcing periods; the torque \
         generator without feedback also from a tilt of {TILT_DEG} deg.\n\n\
         ![Fig. 4, 1 Hz zoom](fig4_1hz_zoom.png)\n\n\
         `fig4_1hz_zoom`: the 1 Hz runs at full resolution over the first and the last {} s.\n\n\
         ![Fig. 4, torque and stimulation](fig4_torque_stim.png)\n\n\
         `fig4_torque_stim`: per perturbation the joint torque of both actuators and the muscle \
         pair's stimulations. Tables: `e5_table.csv` (20 s), `e5_status.csv` (verdicts); traces \
         (20 s): `e5_traces/`.",
        crate::outcome::LONG_STOP,
        super::fig4::ZOOM
    );
    write_atomic(out, "e5_fig4.md", md.as_bytes())?;
    let mono_md = super::mono::section(&results, &monos);
    Ok((md, cal, c, decided, mono_md, results, twenty))
}

fn yes(b: bool) -> &'static str {
    if b {
        "holds"
    } else {
        "does not hold"
    }
}
