//! The files and the report section of E3 ([`super`] computes the study): the CSVs of every
//! trial and of the fits, the scatter's causes, Fig. 3a ([`super::figure`]) and
//! `e3_quick_release.md`.

use super::{fit_hyperbola, fv, E3, PAPER_R2, RAT_A, RAT_B, RAT_F_MAX, T_EVAL, T_QR};
use crate::output::{write_atomic, Csv};
use anyhow::{anyhow, Result};
use hill_physics::ce::hill_velocity;
use hill_physics::rig::RigParams;
use std::fmt::Write;
use std::path::Path;

/// Write `e3_fv_points.csv`, `e3_fit.csv`, `e3_scatter_causes.csv`, `e3_fig3a.png`/`.svg` and
/// `e3_quick_release.md`;
/// returns the Markdown.
pub fn run(out: &Path) -> Result<String> {
    let hw = RigParams::default_hardware();
    let e = super::compute(&hw)?;
    write(out, &hw, &e)
}

/// Write the E3 outputs of a computed study (see [`run`]); returns the Markdown.
pub fn write(out: &Path, hw: &RigParams, e: &E3) -> Result<String> {
    let hw = *hw;
    let mut csv = Csv::new(&[
        "force_index",
        "repetition",
        "seed",
        "F_ext_N",
        "F_CE_N",
        "v_CE_m_per_s",
        "v_hill_theory_at_F_CE_m_per_s",
        "saturated_samples",
        "ideal_F_CE_N",
        "ideal_v_CE_m_per_s",
    ]);
    let (ta, tb, tf0) = e.theory;
    for (p, q) in e.points.iter().zip(&e.ideal_points) {
        csv.row(&[
            p.i.to_string(),
            p.rep.to_string(),
            p.seed.to_string(),
            format!("{:.4}", p.f_ext),
            format!("{:.6}", p.f_ce),
            format!("{:.7}", p.v_ce),
            format!("{:.7}", hill_velocity(p.f_ce, tf0, ta, tb)),
            p.saturated_samples.to_string(),
            format!("{:.9}", q.f_ce),
            format!("{:.9}", q.v_ce),
        ]);
    }
    write_atomic(out, "e3_fv_points.csv", &csv.into_bytes())?;

    let mut fit_csv = Csv::new(&["curve", "A_N", "B_m_per_s", "F0_N", "R2", "rms_v_m_per_s"]);
    let f = &e.fit;
    let g = &e.ideal_fit;
    fit_csv.row(&[
        "rig_fit".into(),
        format!("{:.5}", f.a),
        format!("{:.6}", f.b),
        format!("{:.5}", f.f0),
        format!("{:.5}", f.r2),
        format!("{:.3e}", f.rms),
    ]);
    fit_csv.row(&[
        "ideal_rig_fit".into(),
        format!("{:.6}", g.a),
        format!("{:.7}", g.b),
        format!("{:.6}", g.f0),
        format!("{:.8}", g.r2),
        format!("{:.3e}", g.rms),
    ]);
    fit_csv.row(&[
        "theory_A6".into(),
        format!("{ta:.5}"),
        format!("{tb:.6}"),
        format!("{tf0:.5}"),
        String::new(),
        String::new(),
    ]);
    fit_csv.row(&[
        "rat_gastrocnemius_table1".into(),
        RAT_A.to_string(),
        RAT_B.to_string(),
        RAT_F_MAX.to_string(),
        String::new(),
        String::new(),
    ]);
    write_atomic(out, "e3_fit.csv", &fit_csv.into_bytes())?;

    // Figure: force over shortening velocity, as Fig. 3a.
    super::figure::fig3a(out, e)?;

    let sat_trials = e.points.iter().filter(|p| p.saturated_samples > 0).count();
    let worst_ideal = e
        .ideal_points
        .iter()
        .map(|p| {
            ((p.v_ce - hill_velocity(p.f_ce, tf0, ta, tb)) / hill_velocity(p.f_ce, tf0, ta, tb))
                .abs()
        })
        .fold(0.0f64, f64::max);
    let mut md = String::new();
    writeln!(md, "## E3: quick release on the motor-disc rig (Fig. 3a)\n")?;
    writeln!(
        md,
        "19 external forces (0 to 90 % of F_max in 5 % steps) x 10 seeded repetitions, activation 1, the CE end held \
         until t_QR = {T_QR} s, F_CE (load cell) and v_CE (least-squares slope of the y2 encoder over the last 20 ms) \
         read at t_eval = {T_EVAL} s. Rig: `hill_physics::rig` with the defaults of `RigParams::default_hardware` \
         (the `motor_disc_rig` FMU's start values). Fit: least squares of the velocity residuals of \
         (F + A) v = -B (F0 - F), started from the linearized problem and refined by Levenberg-Marquardt; \
         R^2 = 1 - SS_res/SS_tot of v.\n"
    )?;
    writeln!(md, "| curve | A (N) | B (m/s) | F0 (N) | R^2 |")?;
    writeln!(md, "|---|---|---|---|---|")?;
    writeln!(md, "| rig, fit of 190 points | {:.3} ({:+.1} %) | {:.4} ({:+.1} %) | {:.3} ({:+.1} %) | {:.4} |", f.a, 100.0 * rel(f.a, ta), f.b, 100.0 * rel(f.b, tb), f.f0, 100.0 * rel(f.f0, tf0), f.r2)?;
    writeln!(
        md,
        "| paper, fit of the rig data | - | - | - | {PAPER_R2} |"
    )?;
    writeln!(
        md,
        "| ideal rig (no imperfections), fit | {:.5} | {:.6} | {:.5} | {:.8} |",
        g.a, g.b, g.f0, g.r2
    )?;
    writeln!(
        md,
        "| theory (A.6) of the controller's law | {ta:.3} | {tb:.4} | {tf0:.3} | |"
    )?;
    writeln!(
        md,
        "| rat gastrocnemius (Table 1) | {RAT_A} | {RAT_B} | {RAT_F_MAX} | |\n"
    )?;
    writeln!(
        md,
        "The controller runs the law with the rat gastrocnemius parameters (the paper does not give the rig's \
         R_PDE, D_PDE,max), so theory and rat curve coincide here. Ideal rig: largest relative deviation of v_CE from \
         the theory hyperbola {worst_ideal:.1e}. The hardware fit's RMS velocity residual is {:.2} mm/s. Trials with a \
         torque command limited to T_max = {} N m (only in the release transient): {sat_trials} of 190.\n",
        1e3 * f.rms, hw.t_max
    )?;
    // Causes of the scatter: the same 190 trials with one imperfection removed at a time.
    let mut ablation = Csv::new(&["variant", "A_N", "B_m_per_s", "F0_N", "R2", "rms_v_m_per_s"]);
    writeln!(md, "R^2 reached: **{:.4}** against the paper's {PAPER_R2}. Causes of the scatter in the model: the same \
         190 trials with one imperfection removed at a time (`e3_scatter_causes.csv`):\n", f.r2)?;
    writeln!(
        md,
        "| variant | A (N) | B (m/s) | F0 (N) | R^2 | RMS of v residuals (mm/s) |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|")?;
    let mut largest = ("", f64::INFINITY);
    for (name, p, pts) in &e.variants {
        let (name, p) = (*name, *p);
        let v =
            fit_hyperbola(&fv(pts)).ok_or_else(|| anyhow!("E3: fit of variant {name} failed"))?;
        if !p.ideal && p != hw && v.rms < largest.1 {
            largest = (name, v.rms);
        }
        ablation.row(&[
            name.into(),
            format!("{:.5}", v.a),
            format!("{:.6}", v.b),
            format!("{:.5}", v.f0),
            format!("{:.6}", v.r2),
            format!("{:.3e}", v.rms),
        ]);
        writeln!(
            md,
            "| {name} | {:.3} | {:.4} | {:.3} | {:.5} | {:.3} |",
            v.a,
            v.b,
            v.f0,
            v.r2,
            1e3 * v.rms
        )?;
    }
    write_atomic(out, "e3_scatter_causes.csv", &ablation.into_bytes())?;
    writeln!(
        md,
        "\nThe largest single cause with these defaults: removing it ({}) lowers the RMS residual from {:.3} to \
         {:.3} mm/s. A force error dF moves a point off the curve by (dv/dF) dF, and |dv/dF| = B (F0 + A)/(F + A)^2 \
         is largest at low forces, so the load-cell noise weighs most there. \
         Mechanisms: the y2 encoder (15.7 um per count at 20000 counts/rev) quantizes the 20-ms velocity slope, \
         which weighs most at high forces where v is a few mm/s; the controller's v_AE is a 2-ms backward difference \
         of the quantized y1 encoder, so the PDE command d_PDE v_AE jumps by d_PDE x 7.9 mm/s (0.5-3 N) from sample \
         to sample and the disc inertia turns this into velocity ripple; the load cell adds noise and an offset to \
         F_CE; the seeded variation of motor torque, friction and load force moves each trial's operating point \
         (friction lowers the effective F0 by f_coulomb and adds b_disc to the damping). The model's R^2 is above \
         the paper's: the real rig had more scatter than these plausible defaults produce (cogging torque, rope and \
         spring damping, the velocity derivation of the recorded traces are not modelled).\n",
        largest.0,
        1e3 * f.rms,
        1e3 * largest.1
    )?;
    write_atomic(out, "e3_quick_release.md", md.as_bytes())?;
    Ok(md)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b) / b
}
