//! The text of `report.md` around the experiments' own sections ([`super::report`]): the summary,
//! the assumptions, the claims table, the calibrations, E6, the numerics, the index of files, and
//! the wrapping of prose lines.

use super::claims::{Delay, GainSearch, Study, Verdict, Verdicts, FIG_HORIZON, LONG_HORIZON};
use super::e5::calgrid::{shares, Member, K_LEVELS, R_FAMILY, U0_ADMISSIBLE};
use super::e5::delay::critical_text;
use super::e5::Claims;
use crate::stance::{Calibration, K_E5, K_MEASURED, R_ANATOMY};
use anyhow::Result;
use std::fmt::Write;
use std::path::Path;

/// What the report's head needs.
pub struct Facts<'a> {
    pub c1_dev: f64,
    pub c1_points: usize,
    /// Fitted A and its relative deviation from theory; B likewise; F0 and R^2.
    pub c2_a: (f64, f64),
    pub c2_b: (f64, f64),
    pub c2_f0_r2: (f64, f64),
    pub cal: Calibration,
    pub verdicts: Verdicts,
    pub study: &'a Study,
    pub delay: Delay,
    pub search: GainSearch,
    pub members: &'a [Member],
    pub unreachable: &'a [super::e5::calgrid::Unreachable],
    pub claims20: Claims,
}

/// The paper's claims in its words (each once in the report).
pub const CLAIMS: [&str; 5] = [
    "\"The F-v curve of the presented functional artificial muscle shows a very good match with \
     both the prediction from theory\" (the CE's hyperbola (A.5), kappa_v = 0)",
    "... \"and biological experiments\"; \"a hyperbola fit of the artificial muscle data results in \
     R^2 = .97\" (Fig. 3a, the rig)",
    "\"The muscle-driven model did not topple, not even without feedback\"",
    "\"When using the simple P controller the muscle-driven model performed better during all \
     perturbations and was able to cope better with the feedback delay of 0.1 s\"",
    "\"Using the PID controller solutions were only found, where the direct torque controller \
     performed better\"",
];

fn word(b: bool) -> &'static str {
    if b {
        "holds"
    } else {
        "does not hold"
    }
}

fn bold(b: bool) -> String {
    format!("**{}**", word(b))
}

fn deg(x: f64) -> String {
    format!("{:.2}", x.to_degrees())
}

/// The measured-stiffness members at the E5 moment arm (equal static loop gains).
fn measured<'a>(f: &'a Facts) -> Vec<&'a Member> {
    K_MEASURED
        .iter()
        .filter_map(|&k| {
            f.members.iter().find(|m| {
                !m.literal
                    && (m.k_rel - k).abs() < 1e-12
                    && (m.cal.r_moment - R_ANATOMY).abs() < 1e-12
            })
        })
        .collect()
}

fn outcome(r: &super::claims::Run) -> String {
    match r.toppled_at {
        Some(t) => format!("toppled at {t:.1} s"),
        None => format!("up for 60 s, peak {} deg", deg(r.peak_long)),
    }
}

/// Title, summary, assumptions and the claims table.
pub fn head(f: &Facts, admissible: &[&Member]) -> String {
    let v = &f.verdicts;
    let c = &f.cal;
    let meas = measured(f);
    let d = v.c4_delay.unwrap_or(Verdict {
        paper: false,
        strict: false,
    });
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Reproduction of Schmitt et al. 2013 (Comput. Math. Methods Med. 2013, 570878)\n\n\
         Produced by `bash scripts/reproduce.sh` (`hill reproduce`); every number below is \
         computed in this run.\n\n## Summary\n"
    );
    let meas_c3: Vec<String> = meas
        .iter()
        .map(|m| format!("{} m g h {}", m.k_rel, word(m.verdicts.c3.paper)))
        .collect();
    let equal: Vec<&Member> = admissible.iter().copied().filter(|m| !m.literal).collect();
    let literal: Vec<&Member> = admissible.iter().copied().filter(|m| m.literal).collect();
    let sh = |g: fn(&Verdicts) -> Option<Verdict>| {
        format!(
            "{} (literal gains {})",
            shares(&equal, g),
            shares(&literal, g)
        )
    };
    let lines = [
        format!(
            "At the E5 calibration (r = {} m, the human Achilles tendon's moment arm; u0 = {:.4} for \
             an intrinsic stiffness K = {} m g h; equal static loop gains), paper's sense / strict:",
            c.r_moment, c.u0, K_E5
        ),
        format!(
            "- Claim 1 {}, claim 2 {}: they verify the implementation (CE hyperbola, simulated rig).",
            word(f.c1_dev < 1e-9),
            word(f.c2_a.1.abs() < 0.1 && f.c2_b.1.abs() < 0.1)
        ),
        format!(
            "- Claim 3 {} / {}, by the calibration's condition K > m g h; at the measured human \
             stiffness ({}) feedback must hold the stance.",
            word(v.c3.paper),
            word(v.c3.strict),
            meas_c3.join(", ")
        ),
        format!(
            "- Claim 4 (P) {} / {}: over {FIG_HORIZON} s {}, over {LONG_HORIZON} s {} (time upright, \
             then peak sway); strictly both P loops are judged by stability.",
            word(v.c4.paper),
            word(v.c4.strict),
            word(v.c4_fig),
            word(v.c4_long)
        ),
        format!(
            "- Claim 4, the delay: {} / {} (critical delay of the paper's P gains: muscles {} s, \
             torque {}; stable P gains at 0.1 s: {:.0} % / {:.0} %).",
            word(d.paper),
            word(d.strict),
            critical_text(f.delay.muscles_critical),
            critical_text(f.delay.torque_critical),
            100.0 * f.delay.muscles_share,
            100.0 * f.delay.torque_share
        ),
        format!(
            "- Claim 5 (PID) {} / {}: of {} gain cells where both stand the muscles sway less in {} \
             (torque better {}, mixed {}); at the paper's gains alone, graded: {}.",
            word(v.c5.paper),
            word(v.c5.strict),
            f.search.both_stand,
            f.search.muscles_better,
            f.search.torque_better,
            f.search.mixed,
            word(super::claims::decide(f.study, Some(&f.delay), None).c5.paper)
        ),
        format!(
            "Over the {} admissible calibrations, equal static loop gains (paper / strict holds \
             in ... of them): claim 3 {}, claim 4 {}, its delay part {}, claim 5 at the paper's \
             gains {}.",
            equal.len(),
            sh(|v| Some(v.c3)),
            sh(|v| Some(v.c4)),
            sh(|v| v.c4_delay),
            sh(|v| Some(v.c5))
        ),
    ];
    for l in lines {
        let _ = writeln!(md, "{l}");
    }
    let _ = writeln!(
        md,
        "\n## Assumptions, and what this reproduction cannot test\n\n\
         - Claims 1 and 2 verify the implementation: the CE model is simulated against its own \
         closed form (A.5), and the rig of section 2.3 is a simulation (`motor_disc_rig`), so the \
         hardware claim (the real prototype's F-v points and R^2 = 0.97) is not tested.\n\
         - The paper does not give the length of Fig. 4; {FIG_HORIZON} s (two periods of the 0.1 Hz \
         sine) stands for it, beside {LONG_HORIZON} s. A loop has toppled when |theta| reaches \
         30 deg.\n\
         - The paper gives neither the moment arm r, the upright muscle length l_MTC0, the \
         co-contraction u0 nor how the controller output maps to stimulation. Here r = {R_ANATOMY} \
         m (the human Achilles tendon's moment arm: 4.3-5.6 cm at rest, Maganaris et al. 2000; \
         47.9 +- 4.5 mm at neutral, Wolfram et al. 2018), u0 gives the intrinsic stiffness \
         K = {K_E5} m g h that claim 3 presupposes (with a 25 % margin), and the muscle gains get \
         the static loop gain of the torque gains (equal static loop gains); the paper's literal \
         gains (stimulation per rad) are the second mapping.\n\
         - Human intrinsic ankle stiffness is below m g h: 0.64 m g h (Casadio et al. 2005) and \
         0.91 +- 0.23 m g h (Loram and Lakie 2002). The E5 muscles are {:.1} and {:.1} times \
         stiffer; the claims are also shown at these two values.\n\
         - \"Performed better\" (paper's sense): stayed up longer, or as long and swayed less \
         (peak |beta|). Strictly: by stability (the linearized loop's rightmost root has Re < 0 \
         and the 60 s run stands, `upright` or `swaying`), a loop that is not stable is never \
         better.\n",
        K_E5 / K_MEASURED[0],
        K_E5 / K_MEASURED[1]
    );
    let _ = writeln!(md, "## The paper's claims\n");
    for (k, text) in CLAIMS.iter().enumerate() {
        let _ = writeln!(md, "{}. {text}", k + 1);
    }
    md.push('\n');
    md.push_str(&claims_table(f, admissible, &meas));
    md
}

fn claims_table(f: &Facts, admissible: &[&Member], meas: &[&Member]) -> String {
    let v = &f.verdicts;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "| claim | sense | criterion | E5 calibration | admissible calibrations, equal static loop gains: holds in | the same, literal gains: holds in | at 0.64 / 0.91 m g h |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|");
    let c1 = f.c1_dev < 1e-9;
    let c2 = f.c2_a.1.abs() < 0.1 && f.c2_b.1.abs() < 0.1;
    let _ = writeln!(
        md,
        "| 1 | implementation | E4: max. relative deviation of {} simulated v_CE from (A.5) below 1e-9 (kappa_v = 0 only) | {} ({:.1e}) | - | - | - |",
        f.c1_points,
        bold(c1),
        f.c1_dev
    );
    let _ = writeln!(
        md,
        "| 2 | implementation | E3: fitted A and B within 10 % of theory (F0, R^2 reported) | {} (A {:.3} N {:+.1} %, B {:.4} m/s {:+.1} %, R^2 {:.4}) | - | - | - |",
        bold(c2),
        f.c2_a.0,
        100.0 * f.c2_a.1,
        f.c2_b.0,
        100.0 * f.c2_b.1,
        f.c2_f0_r2.1
    );
    let count = |g: &dyn Fn(&Verdicts) -> Option<bool>, literal: bool| {
        let x: Vec<bool> = admissible
            .iter()
            .filter(|m| m.literal == literal)
            .filter_map(|m| g(&m.verdicts))
            .collect();
        format!("{} of {}", x.iter().filter(|b| **b).count(), x.len())
    };
    let at_meas = |g: &dyn Fn(&Verdicts) -> Option<bool>| {
        let x: Vec<String> = meas
            .iter()
            .map(|m| g(&m.verdicts).map_or("-".into(), |b| word(b).to_string()))
            .collect();
        x.join(" / ")
    };
    type Get = fn(&Verdicts) -> Option<bool>;
    let rows: [(&str, &str, String, Option<bool>, Get); 8] = [
        ("3", "paper", format!("the muscle pair without feedback stays up for {LONG_HORIZON} s under all three perturbations"), Some(v.c3.paper), |v| Some(v.c3.paper)),
        ("3", "strict", "the muscle pair without feedback is stable (Re < 0 and its run stands) under all three".into(), Some(v.c3.strict), |v| Some(v.c3.strict)),
        ("4", "paper", format!("with P the muscles stay up longer, or as long with a smaller peak, under all three, over {FIG_HORIZON} s and over {LONG_HORIZON} s"), Some(v.c4.paper), |v| Some(v.c4.paper)),
        ("4", "strict", "with P the muscle loop is stable and the torque loop not, or both stable with the smaller peak, under all three".into(), Some(v.c4.strict), |v| Some(v.c4.strict)),
        ("4 (delay)", "paper", "the paper's muscle P gains have the larger critical delay and the muscles the larger share of stable P gains at 0.1 s".into(), v.c4_delay.map(|d| d.paper), |v| v.c4_delay.map(|d| d.paper)),
        ("4 (delay)", "strict", "the paper's muscle P loop is stable at 0.1 s and the torque P loop is not".into(), v.c4_delay.map(|d| d.strict), |v| v.c4_delay.map(|d| d.strict)),
        ("5", "paper", "no cell of the PID gain plane where both stand (upright or swaying at 60 s, all three) has the muscles with the smaller peak under all three (calibrations: at the paper's gains, graded)".into(), Some(v.c5.paper), |v| Some(v.c5.paper)),
        ("5", "strict", "with the paper's PID gains the torque loop is stable and the muscle loop not, or both stable with the torque's smaller peak, under all three".into(), Some(v.c5.strict), |v| Some(v.c5.strict)),
    ];
    for (claim, sense, criterion, at_e5, get) in rows {
        let _ = writeln!(
            md,
            "| {claim} | {sense} | {criterion} | {} | {} | {} | {} |",
            at_e5.map_or("-".into(), bold),
            count(&get, false),
            count(&get, true),
            at_meas(&get)
        );
    }
    let at_r: Vec<f64> = admissible
        .iter()
        .filter(|m| !m.literal && (m.cal.r_moment - f.cal.r_moment).abs() < 1e-12)
        .map(|m| m.k_rel)
        .collect();
    let edge = if at_r.iter().all(|k| *k <= K_E5) {
        format!(
            "at r = {} m it is the stiffest admissible level that a u0 reaches",
            f.cal.r_moment
        )
    } else {
        format!("at r = {} m it is interior", f.cal.r_moment)
    };
    let _ = writeln!(
        md,
        "\nAdmissible: r in {R_FAMILY:?} m x K in {:?} m g h above gravity with u0 <= {U0_ADMISSIBLE}, \
         each with both gain mappings (`e5_calibration_grid.csv`); at r = {} m the admissible levels \
         are K = {at_r:?} m g h. The E5 point's r is interior to the moment arms; its K = {K_E5} m g h: \
         {edge}. The 20 s rule of the first reproduction gave claims 3 / 4 / 5: {} / {} / {} \
         (appendix).\n",
        K_LEVELS.iter().filter(|k| **k > 1.0).collect::<Vec<_>>(),
        f.cal.r_moment,
        word(f.claims20.c3),
        word(f.claims20.c4),
        word(f.claims20.c5)
    );
    md
}

/// The numbers behind the E5 verdicts.
pub fn claim_details(f: &Facts, search_md: &str) -> String {
    let s = f.study;
    let mut md = String::new();
    let _ = writeln!(md, "### The claims at the E5 calibration\n");
    let pert = ["ramp", "1 Hz", "0.1 Hz"];
    let _ = writeln!(
        md,
        "| perturbation | muscles none | muscles P | torque P | muscles PID | torque PID |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    for (k, p) in pert.iter().enumerate() {
        let g = |v: &Vec<super::claims::Run>| v.get(k).map_or("-".into(), outcome);
        let _ = writeln!(
            md,
            "| {p} | {} | {} | {} | {} | {} |",
            g(&s.muscles_none),
            g(&s.muscles_p),
            g(&s.torque_p),
            g(&s.muscles_pid),
            g(&s.torque_pid)
        );
    }
    let _ = writeln!(
        md,
        "\nPeak sway over the first {FIG_HORIZON} s (the horizon standing for Fig. 4): muscles P {}, \
         torque P {} deg.\n\n{search_md}",
        s.muscles_p
            .iter()
            .map(|r| deg(r.peak_fig))
            .collect::<Vec<_>>()
            .join(" / "),
        s.torque_p
            .iter()
            .map(|r| deg(r.peak_fig))
            .collect::<Vec<_>>()
            .join(" / ")
    );
    md
}

/// The calibrations section.
pub fn calibrations(f: &Facts, table: &str) -> String {
    let mut md = String::new();
    let list = |above: bool| -> String {
        let v: Vec<String> = f
            .unreachable
            .iter()
            .filter(|u| u.2.is_some() == above)
            .map(|(r, k, got)| match got {
                Some(g) => format!("r {r} K {k} (K {g:.2} at the least u0)"),
                None => format!("r {r} K {k}"),
            })
            .collect();
        if v.is_empty() {
            "none".into()
        } else {
            v.join(", ")
        }
    };
    let _ = writeln!(
        md,
        "## The claims over the calibrations and both gain mappings\n\n\
         Moment arm r x intrinsic stiffness K (u0 bisected so that the static joint stiffness (S2) \
         is K, the CE in the upright at the first of x0 = 0, -0.1, -0.2, -0.3 that reaches it, \
         `src/experiments/e5/calgrid.rs`), each with equal static loop gains and with the paper's \
         literal gains (stim_gain = 1). Muscle loops 60 s in-process (the FMUs' coupling), the \
         torque generator's runs are E5's. Not reachable with u0 <= {}: {}. Exceeded already at \
         the least u0 = {} (so not calibrated to that level, and left out): {}. Each verdict cell: \
         paper's sense / strict.\n\n{table}",
        crate::stance::U0_RANGE.1,
        list(false),
        crate::stance::U0_RANGE.0,
        list(true)
    );
    md.push('\n');
    md
}

/// The E6 section: the agreement file and the maps, when `hill reproduce` found them.
pub fn e6(out: &Path) -> String {
    let mut md = String::new();
    if let Some(s) = crate::stability::e6agree::report_section(out) {
        md.push_str(&s);
        md.push('\n');
        for f in [
            "e6_gains_torque",
            "e6_gains_muscles",
            "e6_arm_cocontraction",
            "e6_claims_4_5",
        ] {
            if out.join("e6").join(format!("{f}.png")).exists() {
                let _ = writeln!(md, "![{f}](e6/{f}.png)\n");
            }
        }
    } else {
        md.push_str("## E6: stability maps\n\nNot run into this folder (`results/e6/`).\n\n");
    }
    md
}

/// The appendix on the numerics.
pub const NUMERICS: &str = "## Numerics\n\n\
- Co-simulation: 1 ms communication steps, Gauss-Seidel (controller, muscles, pendulum), inputs \
interpolated; the monolithic reference integrates the coupled ODE with fixed 0.25 ms \
Dormand-Prince steps (coupling error above).\n\
- In-process runs (calibrations, sensitivity, gain search): the same physics stepped as the FMUs \
step it (`stance::in_process`).\n\
- Linear stability: Chebyshev collocation of the delay equation's generator (N = 16 at the \
paper's gains, N = 12 in the sweeps), Newton-refined roots; the muscle pair on every branch \
combination of the force-velocity kink.\n\
- Critical delays: bisected to 1e-5 s between the sweep's delays 0, 0.025, ..., 0.3 s; a value \
at 0.3 s is censored (the loop is stable at the sweep's edge).\n\n";

/// The files of a results folder, by name or stem, with one line each (the first key a name starts
/// with describes it).
pub const DESCRIBED: [(&str, &str); 36] = [
    ("report.md", "this report"),
    (
        "e1_table1",
        "E1: Table 1, R_PDE and (1 - kappa_v) D_PDE from A and B",
    ),
    ("e2_isometric.csv", "E2: t_isom and F_CE,max per trial"),
    ("e2_isometric_trace.csv", "E2: the first trial's samples"),
    ("e2_isometric.md", "E2 section"),
    ("e3_fv_points.csv", "E3: the 190 rig F-v points"),
    ("e3_fit.csv", "E3: the hyperbola fits"),
    (
        "e3_scatter_causes.csv",
        "E3: the ablation of the rig's imperfections",
    ),
    ("e3_fig3a", "E3: Fig. 3a"),
    ("e3_quick_release.md", "E3 section"),
    ("e4_fv_six_muscles", "E4: the six muscles' quick releases"),
    ("fig3b_fv_six_muscles", "E4: Fig. 3b"),
    ("fig3b_normalized", "E4: the six hyperbolas normalized"),
    (
        "muscle_characteristics",
        "the muscle FMU's characteristic curves",
    ),
    ("e5_table.csv", "E5: first 20 s per case, coupling errors"),
    (
        "e5_traces",
        "E5: beta of co-simulation and reference per case (20 s)",
    ),
    (
        "e5_status.csv",
        "E5: linear verdict and 60 s status per case",
    ),
    ("e5_fig4.md", "E5 section"),
    (
        "fig4_beta_grid",
        "E5: Fig. 4, beta and alpha in the paper's 3 x 3 grid",
    ),
    (
        "fig4_torque_stim",
        "E5: joint torque and stimulations of the Fig. 4 runs",
    ),
    (
        "fig4_1hz_zoom",
        "E5: the 1 Hz runs over their first and last 5 s",
    ),
    (
        "e5_calibration_grid.csv",
        "E5: the claims per calibration and mapping",
    ),
    ("e5_claim5_search.csv", "E5: claim 5's PID gain plane"),
    (
        "e5_sensitivity.csv",
        "E5: the claims per muscle parameter change",
    ),
    ("fig_sensitivity", "E5: tornado of the critical delays"),
    (
        "e5_delay_sweep.csv",
        "E5: stable gain shares over the delay",
    ),
    (
        "e5_delay_critical.csv",
        "E5: critical delays (censored at 0.3 s)",
    ),
    ("fig5_delay_sweep", "E5: the delay sweep"),
    ("e5_monolithic", "E5: the FMUs' monolithic runs"),
    (
        "stability_paper_gains.md",
        "the linear verdicts at the paper's gains",
    ),
    ("e6", "E6: stability maps (scripts/e6.py)"),
    ("fmpy", "the fmpy reproduction (scripts/reproduce_fmpy.py)"),
    (
        "e5_robustness.csv",
        "stale: the former 20 s robustness study",
    ),
    ("e4_", "E4"),
    ("e5_", "E5"),
    ("fig", "a figure"),
];

/// The index of the files in `out` ([`DESCRIBED`]): one line per file (top level; folders as one
/// line).
pub fn index(out: &Path) -> Result<String> {
    let mut names: Vec<String> = std::fs::read_dir(out)?
        .filter_map(|e| e.ok())
        .map(|e| {
            let n = e.file_name().to_string_lossy().to_string();
            if e.path().is_dir() {
                format!("{n}/")
            } else {
                n
            }
        })
        .filter(|n| !n.starts_with('.'))
        .collect();
    if !names.iter().any(|n| n == "report.md") {
        names.push("report.md".into());
    }
    names.sort();
    let mut md = String::from("## Index of the files in this folder\n\n");
    for n in &names {
        let what = DESCRIBED
            .iter()
            .find(|(k, _)| n.starts_with(k))
            .map_or("(not described)", |(_, w)| w);
        let _ = writeln!(md, "- `{n}`: {what}");
    }
    Ok(md)
}

/// Wrap prose lines longer than `width` at spaces (tables, headings, images and code stay);
/// list items continue indented.
pub fn wrap(md: &str, width: usize) -> String {
    let mut out = String::with_capacity(md.len() + md.len() / 50);
    let mut code = false;
    for line in md.lines() {
        if line.starts_with("```") {
            code = !code;
        }
        let keep = code
            || line.len() <= width
            || line.starts_with('|')
            || line.starts_with('#')
            || line.starts_with("![");
        if keep {
            out.push_str(line);
            out.push('\n');
            continue;
        }
        let lead = line.len() - line.trim_start().len();
        let t = line.trim_start();
        let marker = if t.starts_with("- ") {
            2
        } else {
            t.find(". ")
                .filter(|&i| i <= 3 && t[..i].chars().all(|c| c.is_ascii_digit()))
                .map_or(0, |i| i + 2)
        };
        let indent = " ".repeat(lead + marker);
        let mut cur = String::from(&line[..lead]);
        let mut empty = true;
        for w in t.split(' ').filter(|w| !w.is_empty()) {
            if !empty && cur.len() + 1 + w.len() > width {
                out.push_str(&cur);
                out.push('\n');
                cur = indent.clone();
                empty = true;
            }
            if !empty {
                cur.push(' ');
            }
            cur.push_str(w);
            empty = false;
        }
        out.push_str(cur.trim_end());
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::wrap;

    #[test]
    fn prose_is_wrapped_and_tables_stay() {
        let long = "word ".repeat(50);
        let table = format!("| {} |", "x".repeat(150));
        let md = format!("- {long}\n{table}\n# {long}\n");
        let w = wrap(&md, 100);
        for l in w
            .lines()
            .filter(|l| !l.starts_with('|') && !l.starts_with('#'))
        {
            assert!(l.len() <= 100, "{l}");
        }
        assert!(w.contains(&table));
        assert!(w.lines().nth(1).is_some_and(|l| l.starts_with("  word")));
        assert_eq!(w.split_whitespace().filter(|x| *x == "word").count(), 100);
    }
}
