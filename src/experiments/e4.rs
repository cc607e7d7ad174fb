//! E4, Fig. 3b: force-velocity curves of the six Table 1 muscles from the CE model. Each point is a
//! co-simulated quick release of the `contractile_element` FMU (kinematic gearing, kappa_v = 0,
//! parameters from (A.6)), on top of the analytic hyperbola (A.5) with the muscle's A and B.

use crate::experiments::e1::TABLE1;
use crate::master::{Loaded, Prepared, Value};
use crate::output::{write_atomic, Csv};
use crate::plot::{self, Layout, Plot, Style, Trace, COLORS};
use anyhow::{anyhow, Result};
use hill_physics::ce::hill_velocity;
use std::fmt::Write;
use std::path::Path;

/// One simulated point.
#[derive(Debug, Clone)]
pub struct Point {
    pub muscle: &'static str,
    pub f_ext: f64,
    pub f_ce: f64,
    pub v_ce: f64,
    pub v_theory: f64,
}

pub fn simulate(file: &Path, fmu_dir: &Path) -> Result<Vec<Point>> {
    let loaded = Loaded::from_file(file)?;
    let t_eval = loaded.exp.evaluate_at.unwrap_or(loaded.exp.stop);
    let prep = Prepared::new(loaded, fmu_dir)?;
    let (j_f, j_v) = (
        prep.record_names
            .iter()
            .position(|n| n == "ce.F_CE")
            .ok_or_else(|| anyhow!("ce.F_CE not recorded"))?,
        prep.record_names
            .iter()
            .position(|n| n == "ce.v_CE")
            .ok_or_else(|| anyhow!("ce.v_CE not recorded"))?,
    );
    let mut out = Vec::new();
    for (case, set) in prep.points() {
        let muscle = TABLE1
            .iter()
            .find(|m| case.starts_with(m.name))
            .ok_or_else(|| anyhow!("case \"{case}\" names no Table 1 muscle"))?;
        let f_ext = match set.get("ce.F_ext") {
            Some(Value::Number(x)) => *x,
            _ => return Err(anyhow!("case \"{case}\" sets no ce.F_ext")),
        };
        let r = prep.run(&set)?;
        let row = r
            .row_at(t_eval)
            .ok_or_else(|| anyhow!("no result at {t_eval}"))?;
        out.push(Point {
            muscle: muscle.name,
            f_ext,
            f_ce: row[j_f],
            v_ce: row[j_v],
            v_theory: hill_velocity(row[j_f], muscle.f_max, muscle.a, muscle.b),
        });
    }
    Ok(out)
}

/// Largest relative deviation of the simulated velocities from the hyperbola (A.5).
pub fn max_rel_dev(points: &[Point]) -> f64 {
    points
        .iter()
        .filter(|p| p.v_theory.abs() > 0.0)
        .map(|p| ((p.v_ce - p.v_theory) / p.v_theory).abs())
        .fold(0.0, f64::max)
}

/// Run E4 and write its outputs; returns the Markdown and the simulated points.
pub fn run(file: &Path, fmu_dir: &Path, out: &Path) -> Result<(String, Vec<Point>)> {
    let points = simulate(file, fmu_dir)?;
    let mut csv = Csv::new(&[
        "muscle",
        "F_ext_N",
        "F_CE_N",
        "v_CE_m_per_s",
        "v_hyperbola_m_per_s",
        "rel_dev",
    ]);
    for p in &points {
        let dev = if p.v_theory != 0.0 {
            (p.v_ce - p.v_theory) / p.v_theory
        } else {
            p.v_ce
        };
        csv.row(&[
            p.muscle.into(),
            p.f_ext.to_string(),
            p.f_ce.to_string(),
            p.v_ce.to_string(),
            p.v_theory.to_string(),
            format!("{dev:.3e}"),
        ]);
    }
    write_atomic(out, "e4_fv_six_muscles.csv", &csv.into_bytes())?;
    let mut panels = Vec::new();
    for (i, m) in TABLE1.iter().enumerate() {
        let v_max = m.b * m.f_max / m.a;
        let curve: Vec<(f64, f64)> = (0..=100)
            .map(|k| {
                let f = m.f_max * k as f64 / 100.0;
                (-hill_velocity(f, m.f_max, m.a, m.b), f)
            })
            .collect();
        let sims: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.muscle == m.name)
            .map(|p| (-p.v_ce, p.f_ce))
            .collect();
        panels.push(Plot {
            title: format!("{} (v_max {:.3} m/s)", m.name, v_max),
            x_label: "shortening velocity -v_CE [m/s]".into(),
            y_label: "F_CE [N]".into(),
            traces: vec![
                Trace {
                    label: "hyperbola (A.5)".into(),
                    xy: curve,
                    color: COLORS[i],
                    style: Style::Solid(2),
                },
                Trace {
                    label: "CE FMU quick release".into(),
                    xy: sims,
                    color: BLACK_RGB,
                    style: Style::Crosses(5),
                },
            ],
            ..Plot::default()
        });
    }
    let layout = Layout {
        title: "Fig. 3b: force-velocity of the six Table 1 muscles, hyperbola (A.5) with A, B of Table 1 \
                and the CE FMU's quick releases (kappa_v = 0)"
            .into(),
        rows: 2,
        cols: 3,
        panel: (760, 480),
        legend_width: 230,
    };
    plot::write(out, "fig3b_fv_six_muscles", &layout, &panels)?;
    super::figures::fig3b_normalized(out)?;
    let dev = max_rel_dev(&points);
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## E4: Fig. 3b, F-v curves of the six Table 1 muscles\n"
    );
    let _ = writeln!(
        md,
        "{} quick releases of the `contractile_element` FMU (kinematic gearing, kappa_v = 0, R_PDE and D_PDE,max from (A.6)), \
         co-simulated at 1 ms and evaluated 0.1 s after release. Largest relative deviation of v_CE from Hill's hyperbola (A.5): \
         {dev:.2e}. Figure: `fig3b_fv_six_muscles.png` / `.svg`; points: `e4_fv_six_muscles.csv`.",
        points.len()
    );
    write_atomic(out, "e4_fv_six_muscles.md", md.as_bytes())?;
    Ok((md, points))
}

const BLACK_RGB: plotters::style::RGBColor = plotters::style::RGBColor(0, 0, 0);

#[cfg(test)]
mod tests {
    use super::*;

    /// The case values in the committed experiment file are (A.6) of Table 1, and the loads are
    /// 0, 0.1, ..., 0.9 F_max of each muscle.
    #[test]
    fn experiment_file_cases_follow_a6() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/e4_fv_six_muscles.json");
        let l = Loaded::from_file(&path).unwrap_or_else(|e| unreachable!("{e}"));
        assert_eq!(l.exp.cases.len(), 60);
        for m in TABLE1 {
            let (r, d) = hill_physics::ce::from_hill_params(m.a, m.b, m.f_max);
            let cases: Vec<_> = l
                .exp
                .cases
                .iter()
                .filter(|c| c.name.starts_with(m.name))
                .collect();
            assert_eq!(cases.len(), 10, "{}", m.name);
            for (i, c) in cases.iter().enumerate() {
                let num = |k: &str| match c.set.get(k) {
                    Some(Value::Number(x)) => *x,
                    _ => f64::NAN,
                };
                assert!((num("ce.R_PDE") - r).abs() < 1e-15);
                assert!((num("ce.D_PDE_max") - d).abs() < 1e-9 * d);
                assert_eq!(num("ce.F_AE_max"), m.f_max);
                assert!((num("ce.F_ext") - i as f64 / 10.0 * m.f_max).abs() < 1e-12);
            }
        }
    }
}
