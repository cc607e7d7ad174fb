//! The muscle FMU's characteristic curves, produced through the FMU (docs/models/muscle.md): the
//! `muscle` FMU is loaded by the master's loader ([`Prepared`]) into a one-instance experiment
//! built here; every sample is one instantiation with `init_equilibrium = false`, the state
//! (`l_CE_start`, `gamma_start`) and the inputs (`l_MTC`, `v_MTC = 0`) set, and the outputs read
//! at the start time, after fmi2ExitInitializationMode. Figure `muscle_characteristics.png` /
//! `.svg` and the samples `muscle_characteristics.csv`:
//!
//! - CE force-length F_isom(l_CE) (Haeufle 2014 (3)) and PEE force-length F_PEE(l_CE) / F_max,
//!   at l_MTC = l_CE + l_SEE,0 (slack tendon);
//! - CE force-velocity at three activations: l_CE = l_CE,opt, l_MTC swept so that the tendon
//!   force runs from 0 to above the eccentric limit; F_CE = F_SEE + F_SDE - F_PEE at the v_CE the
//!   FMU solves for (concentric and eccentric branch, the kink at v_CE = 0), shown up to
//!   [`FV_V_MAX`];
//! - SEE force-extension F_SEE(l_SEE) / F_max over the relative stretch (l_SEE - l_SEE,0) / l_SEE,0;
//! - Hatze activation q(gamma, l_CE) for five CE lengths.
//!
//! The FMU's default parameters (Table 2 of the paper, Haeufle 2014).

use crate::master::experiment::{Algorithm, Experiment};
use crate::master::{Loaded, Prepared, Value};
use crate::output::{write_atomic, Csv};
use crate::plot::{self, Layout, Plot, Style, Trace, TAB10};
use anyhow::{anyhow, Result};
use hill_physics::muscle::MuscleParams;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The outputs read per sample, in this order.
pub const OUTPUTS: [&str; 8] = [
    "l_CE", "gamma", "q", "v_CE", "F_CE", "F_PEE", "F_SEE", "F_isom",
];

/// One sample: which curve, the values set, the outputs read ([`OUTPUTS`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub curve: String,
    pub l_mtc: f64,
    pub outputs: [f64; 8],
}

impl Sample {
    pub fn get(&self, name: &str) -> f64 {
        OUTPUTS
            .iter()
            .position(|n| *n == name)
            .map_or(f64::NAN, |j| self.outputs[j])
    }
}

/// The activations (gamma_start) of the force-velocity curves and the CE lengths (relative to
/// l_CE,opt) of the Hatze curves.
pub const FV_GAMMAS: [f64; 3] = [0.05, 0.15, 1.0];
pub const Q_LENGTHS: [f64; 5] = [0.6, 0.8, 1.0, 1.2, 1.4];
/// The force-velocity panel shows lengthening up to this v_CE / l_CE,opt (1/s): near the
/// eccentric limit F_ecc q F_isom F_max the velocity that balances the tendon grows without bound.
pub const FV_V_MAX: f64 = 2.0;

fn experiment() -> Experiment {
    Experiment {
        name: "muscle_characteristics".into(),
        description: "The muscle FMU's characteristic curves (src/experiments/muscle_curves.rs)"
            .into(),
        fmus: BTreeMap::from([("m".to_string(), "muscle".into())]),
        order: Vec::new(),
        start_values: BTreeMap::from([
            ("m.init_equilibrium".to_string(), Value::Bool(false)),
            ("m.gamma_start_is_u".to_string(), Value::Bool(false)),
            ("m.v_MTC".to_string(), Value::Number(0.0)),
        ]),
        connections: Vec::new(),
        algorithm: Algorithm::default(),
        start: 0.0,
        stop: 1e-9,
        step: 1e-9,
        record: OUTPUTS.iter().map(|o| format!("m.{o}")).collect(),
        events: Vec::new(),
        cases: Vec::new(),
        sweep: BTreeMap::new(),
        evaluate_at: None,
        variable_step: None,
    }
}

/// The samples: (curve, l_CE, gamma, l_MTC) per run.
fn plan(p: &MuscleParams) -> Vec<(String, f64, f64, f64)> {
    let (lo, ls) = (p.l_ce_opt, p.l_see0);
    let mut v = Vec::new();
    for k in 0..=70 {
        let x = 0.4 + 0.02 * k as f64;
        v.push(("force_length".to_string(), x * lo, 1.0, x * lo + ls));
    }
    for &g in &FV_GAMMAS {
        for k in 0..=120 {
            let stretch = 0.25 * (k as f64 / 120.0).powi(2);
            v.push((
                format!("force_velocity gamma={g}"),
                lo,
                g,
                lo + ls * (1.0 + stretch),
            ));
        }
    }
    for &x in &Q_LENGTHS {
        for k in 0..=60 {
            let g = (k as f64 / 60.0).powi(2);
            v.push((format!("hatze l_CE={x}"), x * lo, g, x * lo + ls));
        }
    }
    v
}

/// Run every sample through the FMU in `fmu_dir`.
pub fn samples(fmu_dir: &Path) -> Result<Vec<Sample>> {
    let exp = experiment();
    let text = serde_json::to_string_pretty(&exp)?;
    let loaded = Loaded {
        exp,
        path: PathBuf::from("<muscle characteristics>"),
        text,
        fmi_default: crate::master::default_fmi_version()?,
    };
    let prep = Prepared::new(loaded, fmu_dir)?;
    let p = MuscleParams::default();
    let mut out = Vec::new();
    for (curve, l_ce, gamma, l_mtc) in plan(&p) {
        let set = BTreeMap::from([
            ("m.l_CE_start".to_string(), Value::Number(l_ce)),
            ("m.gamma_start".to_string(), Value::Number(gamma)),
            ("m.u".to_string(), Value::Number(gamma)),
            ("m.l_MTC".to_string(), Value::Number(l_mtc)),
        ]);
        let r = prep.run(&set)?;
        let row = r
            .rows
            .get(0)
            .ok_or_else(|| anyhow!("{curve}: no outputs at the start"))?;
        let mut outputs = [f64::NAN; 8];
        outputs.copy_from_slice(&row[..8]);
        out.push(Sample {
            curve,
            l_mtc,
            outputs,
        });
    }
    Ok(out)
}

/// Write `muscle_characteristics.csv` and the figure into `out`.
pub fn run(fmu_dir: &Path, out: &Path) -> Result<()> {
    let s = samples(fmu_dir)?;
    let mut csv = Csv::new(&[
        "curve",
        "l_MTC_m",
        "l_CE_m",
        "gamma",
        "q",
        "v_CE_m_per_s",
        "F_CE_N",
        "F_PEE_N",
        "F_SEE_N",
        "F_isom",
    ]);
    for x in &s {
        let mut row = vec![x.curve.clone(), format!("{}", x.l_mtc)];
        row.extend(x.outputs.iter().map(|v| format!("{v}")));
        csv.row(&row);
    }
    write_atomic(out, "muscle_characteristics.csv", &csv.into_bytes())?;
    let p = MuscleParams::default();
    let plots = plots(&s, &p);
    let layout = Layout {
        title: format!(
            "Muscle FMU characteristics (through the FMU): l_CE,opt {} m, F_max {} N, l_SEE,0 {} m, \
             A_rel,0 {}, B_rel,0 {} 1/s, F_ecc {}, S_ecc {}, L_PEE,0 {}, Hatze m {} 1/s",
            p.l_ce_opt, p.f_max, p.l_see0, p.a_rel0, p.b_rel0, p.f_ecc, p.s_ecc, p.l_pee0_rel,
            p.hatze_m
        ),
        rows: 2,
        cols: 2,
        panel: (1000, 620),
        legend_width: 250,
    };
    plot::write(out, "muscle_characteristics", &layout, &plots)
}

/// The four panels of the figure.
fn plots(s: &[Sample], p: &MuscleParams) -> Vec<Plot> {
    fn of<'a>(s: &'a [Sample], c: &'a str) -> impl Iterator<Item = &'a Sample> + 'a {
        s.iter().filter(move |x| x.curve == c)
    }
    let line = |label: String, xy: Vec<(f64, f64)>, k: usize, style: Style| Trace {
        label,
        xy,
        color: TAB10[k % TAB10.len()],
        style,
    };
    let fl = vec![
        line(
            "CE: F_isom(l_CE)".into(),
            of(s, "force_length")
                .map(|x| (x.get("l_CE") / p.l_ce_opt, x.get("F_isom")))
                .collect(),
            0,
            Style::Solid(2),
        ),
        line(
            "PEE: F_PEE / F_max".into(),
            of(s, "force_length")
                .map(|x| (x.get("l_CE") / p.l_ce_opt, x.get("F_PEE") / p.f_max))
                .collect(),
            1,
            Style::Dashed(2),
        ),
    ];
    let fv = FV_GAMMAS
        .iter()
        .enumerate()
        .map(|(k, g)| {
            let c = format!("force_velocity gamma={g}");
            let q = of(s, &c).next().map_or(f64::NAN, |x| x.get("q"));
            let mut xy: Vec<(f64, f64)> = of(s, &c)
                .map(|x| (x.get("v_CE") / p.l_ce_opt, x.get("F_CE") / p.f_max))
                .filter(|&(v, _)| v <= FV_V_MAX)
                .collect();
            xy.sort_by(|a, b| a.0.total_cmp(&b.0));
            line(format!("q = {q:.3} (gamma {g})"), xy, k, Style::Solid(2))
        })
        .collect();
    let see = vec![line(
        "SEE: F_SEE / F_max".into(),
        of(s, "force_velocity gamma=1")
            .map(|x| {
                let l_see = x.l_mtc - x.get("l_CE");
                ((l_see - p.l_see0) / p.l_see0, x.get("F_SEE") / p.f_max)
            })
            .collect(),
        2,
        Style::Solid(2),
    )];
    let hatze = Q_LENGTHS
        .iter()
        .enumerate()
        .map(|(k, x)| {
            let c = format!("hatze l_CE={x}");
            line(
                format!("l_CE = {x} l_CE,opt"),
                of(s, &c).map(|y| (y.get("gamma"), y.get("q"))).collect(),
                k,
                Style::Solid(2),
            )
        })
        .collect();
    vec![
        Plot {
            title: "force-length: CE (isometric, relative) and PEE".into(),
            x_label: "l_CE / l_CE,opt [1]".into(),
            y_label: "force / F_max [1]".into(),
            traces: fl,
            ..Plot::default()
        },
        Plot {
            title: format!(
                "CE force-velocity at l_CE,opt (v > 0: lengthening, shown to {FV_V_MAX} l_opt/s)"
            ),
            x_label: "v_CE / l_CE,opt [1/s]".into(),
            y_label: "F_CE / F_max [1]".into(),
            traces: fv,
            ..Plot::default()
        },
        Plot {
            title: format!(
                "SEE force-extension (slack length l_SEE,0 = {} m)",
                p.l_see0
            ),
            x_label: "(l_SEE - l_SEE,0) / l_SEE,0 [1]".into(),
            y_label: "F_SEE / F_max [1]".into(),
            traces: see,
            ..Plot::default()
        },
        Plot {
            title: "Hatze activation q(gamma, l_CE)".into(),
            x_label: "gamma (normalized Ca2+ concentration) [1]".into(),
            y_label: "q [1]".into(),
            traces: hatze,
            ..Plot::default()
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use hill_physics::muscle::f_ce;

    fn close(a: f64, b: f64, what: &str) {
        assert!(
            (a - b).abs() <= 1e-9 * (1.0 + b.abs()),
            "{what}: FMU {a}, reference {b}"
        );
    }

    /// Every sample read through the FMU against the laws written out here from the parameters
    /// (F_isom, F_PEE, F_SEE, Hatze q: Haeufle 2014 as in docs/models/muscle.md) and against the
    /// physics' F_CE(l_CE, v_CE, q) at the v_CE the FMU solved.
    #[test]
    fn fmu_curves_match_the_laws() {
        let s = samples(&crate::master::default_fmu_dir()).unwrap_or_else(|e| panic!("{e:#}"));
        let p = MuscleParams::default();
        let vp = p.validate().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.len(), plan(&p).len());
        let f_isom = |l: f64| {
            let x = l / p.l_ce_opt - 1.0;
            let (w, nu) = if x >= 0.0 {
                (p.dw_des, p.nu_des)
            } else {
                (p.dw_asc, p.nu_asc)
            };
            (-(x / w).abs().powf(nu)).exp()
        };
        let l_pee0 = p.l_pee0_rel * p.l_ce_opt;
        let k_pee =
            p.f_pee * p.f_max / (p.l_ce_opt * (p.dw_des + 1.0 - p.l_pee0_rel)).powf(p.nu_pee);
        let f_pee = |l: f64| {
            if l >= l_pee0 {
                k_pee * (l - l_pee0).powf(p.nu_pee)
            } else {
                0.0
            }
        };
        let l_nll = (1.0 + p.du_see_nll) * p.l_see0;
        let nu_see = p.du_see_nll / p.du_see_l;
        let f_see = |l: f64| {
            if l <= p.l_see0 {
                0.0
            } else if l < l_nll {
                p.df_see0 / (p.du_see_nll * p.l_see0).powf(nu_see) * (l - p.l_see0).powf(nu_see)
            } else {
                p.df_see0 + p.df_see0 / (p.du_see_l * p.l_see0) * (l - l_nll)
            }
        };
        let q = |g: f64, l: f64| {
            let lr = l / p.l_ce_opt;
            let rho = p.hatze_c * p.hatze_eta * (p.hatze_k - 1.0) / (p.hatze_k - lr) * lr;
            let rg = (rho * g).powf(p.hatze_nu);
            (p.hatze_q0 + rg) / (1.0 + rg)
        };
        for (x, (curve, l_ce, gamma, l_mtc)) in s.iter().zip(plan(&p)) {
            assert_eq!(x.curve, curve);
            close(x.get("l_CE"), l_ce, "l_CE");
            close(x.get("gamma"), gamma, "gamma");
            close(x.get("F_isom"), f_isom(l_ce), "F_isom");
            close(x.get("F_PEE"), f_pee(l_ce), "F_PEE");
            close(x.get("F_SEE"), f_see(l_mtc - l_ce), "F_SEE");
            close(x.get("q"), q(gamma, l_ce), "q");
            close(
                x.get("F_CE"),
                f_ce(&vp, l_ce, x.get("v_CE"), x.get("q")),
                "F_CE",
            );
        }
        // The force-velocity samples cover both branches at every activation.
        for g in FV_GAMMAS {
            let c = format!("force_velocity gamma={g}");
            let v: Vec<f64> = s
                .iter()
                .filter(|x| x.curve == c)
                .map(|x| x.get("v_CE"))
                .collect();
            assert!(
                v.iter().any(|&x| x < -1e-3) && v.iter().any(|&x| x > 1e-3),
                "{c}"
            );
        }
    }
}
