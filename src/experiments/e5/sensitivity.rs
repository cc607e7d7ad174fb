//! Sensitivity of the claims to the muscle (E5): one parameter at a time changed by -20 % and
//! +20 % (tendon stiffness: dU_SEE,nll and dU_SEE,l both divided by the factor, which scales the
//! SEE stiffness by it and keeps its shape), the stance recalibrated by the E5 rule (r = 0.05 m, u0
//! for K = 1.25 m g h, stim_gain for equal static loop gains), the nine muscle loops run in-process
//! for 60 s, and the critical delays of the paper's muscle P and PID gains from the linearization.
//! The torque generator does not depend on the muscle. Outputs `e5_sensitivity.csv` and the
//! tornado figure `fig_sensitivity` (critical delays per parameter).

use super::super::claims::{self, Verdicts};
use super::calgrid::{muscle_sides, MuscleSide, TorqueSide};
use crate::output::{write_atomic, Csv};
use crate::plot::{self, Layout, Plot, Style, Trace, TAB10};
use crate::stance::{self, Calibration};
use anyhow::Result;
use hill_physics::muscle::MuscleParams;
use hill_physics::pendulum::PendulumParams;
use std::fmt::Write;
use std::path::Path;

/// The relative change of every parameter.
pub const CHANGE: f64 = 0.2;

/// How a factor applies to the muscle parameters.
pub type Apply = fn(&mut MuscleParams, f64);

/// The varied parameters: name and how a factor applies to the defaults.
pub const PARAMETERS: [(&str, Apply); 9] = [
    ("F_max", |p, f| p.f_max *= f),
    ("l_CE,opt", |p, f| p.l_ce_opt *= f),
    ("tendon stiffness", |p, f| {
        p.du_see_nll /= f;
        p.du_see_l /= f;
    }),
    ("serial damping D_SE", |p, f| p.d_se *= f),
    ("Hatze m", |p, f| p.hatze_m *= f),
    ("Hatze eta", |p, f| p.hatze_eta *= f),
    ("Hatze k", |p, f| p.hatze_k *= f),
    ("F_ecc", |p, f| p.f_ecc *= f),
    ("S_ecc", |p, f| p.s_ecc *= f),
];

/// One variant: the parameter (None: the defaults), the factor, its calibration and results.
#[derive(Debug, Clone)]
pub struct Variant {
    pub parameter: Option<usize>,
    pub factor: f64,
    pub cal: Option<Calibration>,
    pub side: Option<MuscleSide>,
    pub verdicts: Option<Verdicts>,
}

/// Run the study against the torque side `t`; writes the CSV and the figure; the report's section.
pub fn run(out: &Path, t: &TorqueSide) -> Result<(String, Vec<Variant>)> {
    let pend = PendulumParams::default();
    let mut specs: Vec<(Option<usize>, f64, MuscleParams)> =
        vec![(None, 1.0, MuscleParams::default())];
    for (k, (_, apply)) in PARAMETERS.iter().enumerate() {
        for f in [1.0 - CHANGE, 1.0 + CHANGE] {
            let mut p = MuscleParams::default();
            apply(&mut p, f);
            specs.push((Some(k), f, p));
        }
    }
    // A variant the rule cannot calibrate (or whose parameters are invalid) is reported as such.
    let cals: Vec<Option<Calibration>> = specs
        .iter()
        .map(|(_, _, p)| stance::calibrate(p, &pend, stance::K_E5).ok())
        .collect();
    let jobs: Vec<_> = specs
        .iter()
        .zip(&cals)
        .filter_map(|((_, _, p), c)| c.map(|c| (c, *p, true)))
        .collect();
    let mut sides = muscle_sides(&jobs)?.into_iter();
    let mut variants = Vec::new();
    for ((parameter, factor, _), cal) in specs.into_iter().zip(cals) {
        let side = cal.and_then(|_| sides.next());
        let verdicts = side
            .as_ref()
            .map(|s| claims::decide(&s.study(t), Some(&s.delay(t)), None));
        variants.push(Variant {
            parameter,
            factor,
            cal,
            side,
            verdicts,
        });
    }
    let csv = table(&variants);
    write_atomic(out, "e5_sensitivity.csv", &csv.into_bytes())?;
    tornado(out, &variants)?;
    Ok((section(&variants), variants))
}

fn name(v: &Variant) -> String {
    v.parameter
        .map_or("defaults (Table 2)".into(), |k| PARAMETERS[k].0.to_string())
}

fn crit(x: Option<f64>) -> String {
    x.map_or("none".into(), |d| format!("{d:.4}"))
}

fn table(vs: &[Variant]) -> Csv {
    let mut csv = Csv::new(&[
        "parameter",
        "factor",
        "u0",
        "l_MTC0_m",
        "stim_gain",
        "muscle_p_critical_delay_s",
        "muscle_pid_critical_delay_s",
        "muscle_p_stable_share_at_0.1s",
        "claim3_paper",
        "claim3_strict",
        "claim4_paper",
        "claim4_strict",
        "claim4_delay_paper",
        "claim4_delay_strict",
        "claim5_paper_at_the_gains",
        "claim5_strict",
    ]);
    for v in vs {
        let mut row = vec![name(v), format!("{:.2}", v.factor)];
        match (&v.cal, &v.side, &v.verdicts) {
            (Some(c), Some(s), Some(d)) => {
                let dl = d.c4_delay.unwrap_or(claims::Verdict {
                    paper: false,
                    strict: false,
                });
                row.extend([
                    format!("{:.6}", c.u0),
                    format!("{:.6}", c.l_mtc0),
                    format!("{:.6}", c.stim_gain),
                    crit(s.p_critical),
                    crit(s.pid_critical),
                    format!("{:.4}", s.p_share),
                    d.c3.paper.to_string(),
                    d.c3.strict.to_string(),
                    d.c4.paper.to_string(),
                    d.c4.strict.to_string(),
                    dl.paper.to_string(),
                    dl.strict.to_string(),
                    d.c5.paper.to_string(),
                    d.c5.strict.to_string(),
                ]);
            }
            _ => row.extend((0..14).map(|_| "not calibrated".to_string())),
        }
        csv.row(&row);
    }
    csv
}

/// Which verdicts differ from the defaults' (names of the claims).
fn changed(base: &Verdicts, v: &Verdicts) -> Vec<String> {
    let mut out = Vec::new();
    let mut cmp = |n: &str, a: claims::Verdict, b: claims::Verdict| {
        if a.paper != b.paper {
            out.push(format!(
                "{n} paper {}",
                if b.paper { "holds" } else { "fails" }
            ));
        }
        if a.strict != b.strict {
            out.push(format!(
                "{n} strict {}",
                if b.strict { "holds" } else { "fails" }
            ));
        }
    };
    cmp("3", base.c3, v.c3);
    cmp("4", base.c4, v.c4);
    if let (Some(a), Some(b)) = (base.c4_delay, v.c4_delay) {
        cmp("4 delay", a, b);
    }
    cmp("5", base.c5, v.c5);
    out
}

fn section(vs: &[Variant]) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## Sensitivity to the muscle parameters\n\n\
         One parameter at a time by -20 % and +20 % (tendon stiffness: dU_SEE,nll and dU_SEE,l \
         divided by the factor), the stance recalibrated by the E5 rule (r = 0.05 m, u0 for \
         K = 1.25 m g h, equal static loop gains), the nine muscle loops 60 s in-process; claim 5 \
         at the paper's gains (the gain search is made at the defaults only). CSV \
         `e5_sensitivity.csv`, figure `fig_sensitivity.png`.\n\n\
         ![sensitivity](fig_sensitivity.png)\n\n\
         | parameter | factor | u0 | muscle P crit. delay [s] | PID crit. delay [s] | verdicts that change |\n\
         |---|---|---|---|---|---|"
    );
    let base = vs.first().and_then(|v| v.verdicts);
    for v in vs {
        let ch = match (base, v.verdicts) {
            (Some(b), Some(x)) => {
                let c = changed(&b, &x);
                if c.is_empty() {
                    "none".into()
                } else {
                    c.join(", ")
                }
            }
            _ => "not calibrated: no u0 <= 0.99 gives K = 1.25 m g h at r = 0.05 m".into(),
        };
        let _ = writeln!(
            md,
            "| {} | {:.1} | {} | {} | {} | {ch} |",
            name(v),
            v.factor,
            v.cal.map_or("-".into(), |c| format!("{:.4}", c.u0)),
            v.side.as_ref().map_or("-".into(), |s| crit(s.p_critical)),
            v.side.as_ref().map_or("-".into(), |s| crit(s.pid_critical)),
        );
    }
    md.push_str(
        "\nHatze's eta scales the activation's length factor as u0 does, so the recalibration \
         absorbs it (u0 changes by 1 / factor, the loop does not). The serial damping and the \
         eccentric parameters do not enter the static calibration (u0 stays); the critical delays \
         are those of the worst branch of the force-velocity kink, so a parameter of the other \
         branch can leave them unchanged.\n",
    );
    md
}

/// The tornado figure: per parameter the critical delay of the paper's muscle P (left) and PID
/// (right) gains at -20 % and +20 %, as a bar between them, the defaults' value as a line.
fn tornado(out: &Path, vs: &[Variant]) -> Result<()> {
    let panel = |title: &str, get: fn(&MuscleSide) -> Option<f64>| {
        let base = vs.first().and_then(|v| v.side.as_ref()).and_then(get);
        let mut traces = Vec::new();
        let mut hi: f64 = base.unwrap_or(0.0);
        for (k, (pname, _)) in PARAMETERS.iter().enumerate() {
            let at = |f: f64| {
                vs.iter()
                    .find(|v| v.parameter == Some(k) && (v.factor - f).abs() < 1e-9)
                    .and_then(|v| v.side.as_ref())
                    .and_then(get)
            };
            let (lo_v, hi_v) = (at(1.0 - CHANGE), at(1.0 + CHANGE));
            let y = (PARAMETERS.len() - k) as f64;
            let mut xy = Vec::new();
            for x in [lo_v, base, hi_v].into_iter().flatten() {
                xy.push((x, y));
                hi = hi.max(x);
            }
            xy.sort_by(|a, b| a.0.total_cmp(&b.0));
            traces.push(Trace {
                label: format!(
                    "{} {pname}: -20 % {}, +20 % {}",
                    PARAMETERS.len() - k,
                    crit(lo_v),
                    crit(hi_v)
                ),
                xy,
                color: TAB10[k % TAB10.len()],
                style: Style::Solid(10),
            });
        }
        if let Some(b) = base {
            traces.push(Trace {
                label: format!("defaults {}", crit(Some(b))),
                xy: vec![(b, 0.3), (b, PARAMETERS.len() as f64 + 0.7)],
                color: plot::TAB10[7],
                style: Style::Dashed(2),
            });
        }
        Plot {
            title: title.into(),
            x_label: "critical delay of the paper's gains [s]".into(),
            y_label: "parameter (numbered in the legend)".into(),
            traces,
            x_range: Some((0.0, (1.1 * hi).max(0.01))),
            y_range: Some((0.0, PARAMETERS.len() as f64 + 1.0)),
        }
    };
    let panels = [
        panel("muscle P (Kp 1)", |s| s.p_critical),
        panel("muscle PID (1 / 0.3 / 0.3)", |s| s.pid_critical),
    ];
    let layout = Layout {
        rows: 1,
        cols: 2,
        panel: (640 + 380, 520),
        legend_width: 380,
        title: "Sensitivity: one muscle parameter at -20 % / +20 %, recalibrated (r 0.05 m, K 1.25 m g h)"
            .into(),
    };
    plot::write(out, "fig_sensitivity", &layout, &panels)
}
