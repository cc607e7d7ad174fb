//! How the simulated E6 gain maps agree with the linear chart ([`super::e6maps`]), cell by cell.
//!
//! - **Agreement** ([`agrees`]): a linearly unstable cell (marginal included) agrees when its
//!   simulated outcome ([`crate::outcome`]) is not `upright` (it sways, grows or topples: the
//!   upright is not an attracting rest); a linearly stable one when it neither grows nor topples
//!   (it is `upright`, or `swaying` when the forced response exceeds the sway limit). `failed`
//!   cells are counted apart (and as disagreeing in the share below). The share that counts is
//!   over the cells outside |Re s| < [`RE_BAND`] (a mode slower than 10 s, which the 60 s runs
//!   cannot tell from marginal); the goal is at least [`REQUIRED`] of them in every map.
//! - Each disagreement gets one reason ([`reason`]), tried in this order:
//!   1. `finite horizon`: |Re s| T < [`HORIZON_FACTOR`] (T the run's length, 5 / 60 s =
//!      0.083 1/s): the mode grows or decays by less than e^5 over the run.
//!   2. `not excited` (unstable, upright, late residual at [`crate::outcome::FLOOR`]): the run
//!      never leaves its forced trajectory; the foot perturbation does not act on the unstable
//!      mode (the torque loop without gains stays at theta = 0 with beta = -alpha for ever).
//!   3. `kink` (muscles, unstable, upright, some branch combination of the force-velocity kink
//!      stable): the loop switches between the branches; the worst-branch verdict is
//!      conservative.
//!   4. `bounded` (unstable, upright, the residual does not decay): the unstable mode grows into
//!      a limit cycle that the nonlinearity (stimulation clipped at 0, the anti-windup) bounds
//!      within the sway limit: not at rest, but standing within 5 deg.
//!   5. `nonlinearity` otherwise: the 1 deg perturbation drives the loop beyond its linear range
//!      (clipping, sin theta, the topple angle): a linearly stable loop grows or topples, or an
//!      unstable one comes to rest on a forced response within the limit.
//! - **Steady sway** of the linearly stable cells under the sines that stand: the simulated
//!   amplitude and phase of beta at the forcing frequency (late window) against the linear
//!   prediction |H| A, arg H ([`super::response`], A = 1 deg); the relative deviation of the
//!   amplitude and the deviation of the phase, per cell in `e6_sway_<actuator>.csv`.

use super::e6maps::{write_linear, Cell, Setup, MAPS};
use super::Options;
use super::Verdict;
use crate::master::Loaded;
use crate::outcome::{Status, FLOOR};
use crate::output::{write_atomic, Csv};
use crate::sweep;
use anyhow::{anyhow, Context, Result};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

/// |Re s| (1/s) below which a cell does not count in the agreement share (module doc).
pub const RE_BAND: f64 = 0.1;
/// The share of the cells outside [`RE_BAND`] that must agree in every map.
pub const REQUIRED: f64 = 0.98;
/// |Re s| T below which a difference counts as `finite horizon` (module doc).
pub const HORIZON_FACTOR: f64 = 5.0;
/// The reasons of [`reason`], in the order of the tables.
pub const REASONS: [&str; 5] = [
    "finite horizon",
    "not excited",
    "kink",
    "bounded",
    "nonlinearity",
];

/// Whether a cell agrees (module doc); `None` for a failed run.
pub fn agrees(stable: bool, status: Status) -> Option<bool> {
    match status {
        Status::Failed => None,
        s if stable => Some(!matches!(s, Status::Growing | Status::Toppled)),
        s => Some(s != Status::Upright),
    }
}

/// How a simulated cell ended (columns of the sweep's results file).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run {
    pub status: Status,
    /// Peak residuals over the early and the late window (rad).
    pub early: f64,
    pub late: f64,
}

/// The reason of a disagreement (module doc).
pub fn reason(c: &Cell, run: &Run, horizon: f64) -> &'static str {
    if c.abscissa.abs() * horizon < HORIZON_FACTOR {
        "finite horizon"
    } else if c.stable() || run.status != Status::Upright {
        "nonlinearity"
    } else if run.late <= FLOOR {
        "not excited"
    } else if c
        .branches
        .is_some_and(|b| b.iter().any(|&x| Verdict::of(x) == Verdict::Stable))
    {
        "kink"
    } else if run.late >= 0.99 * run.early {
        "bounded"
    } else {
        "nonlinearity"
    }
}

/// The counts of one map, plane and perturbation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Agreement {
    pub cells: usize,
    /// (linearly stable, status) -> cells.
    pub counts: BTreeMap<(bool, Status), usize>,
    /// Cells with |Re s| >= [`RE_BAND`], and how many of them agree.
    pub outside: usize,
    pub outside_agree: usize,
    /// Disagreements by reason (module doc).
    pub reasons: BTreeMap<&'static str, usize>,
    /// Linearly stable cells under a sine that stand: (relative amplitude deviation, phase
    /// deviation in deg) of the simulated steady sway from the linear prediction.
    pub sway: Vec<(f64, f64)>,
}

impl Agreement {
    pub fn count(&self, stable: bool, s: Status) -> usize {
        self.counts.get(&(stable, s)).copied().unwrap_or(0)
    }

    pub fn agree(&self) -> usize {
        Status::ALL
            .iter()
            .flat_map(|&s| [(true, s), (false, s)])
            .filter(|&(st, s)| agrees(st, s) == Some(true))
            .map(|(st, s)| self.count(st, s))
            .sum()
    }
}

/// One line of `e6_sway_<actuator>.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Sway {
    pub plane: String,
    pub perturbation: String,
    pub kp: f64,
    pub kd: f64,
    pub status: Status,
    pub abscissa: f64,
    /// Simulated and predicted amplitude (deg) and phase (deg, relative to the foot).
    pub sim: (f64, f64),
    pub linear: (f64, f64),
}

/// Per (plane, perturbation) the counts of one map.
pub type Counts = BTreeMap<(String, String), Agreement>;

/// Phase difference a - b wrapped to (-180, 180] deg.
fn wrap_deg(d: f64) -> f64 {
    let w = (d + 180.0).rem_euclid(360.0) - 180.0;
    if w == -180.0 {
        180.0
    } else {
        w
    }
}

/// Compare the simulated map `sim_csv` (written by `hill sweep`) with the linear cells: per
/// (plane, perturbation) the counts, and the steady-sway lines of the linearly stable cells under
/// the sines.
pub fn agreement(
    s: &Setup,
    cells: &[Cell],
    sim_csv: &Path,
    horizon: f64,
) -> Result<(Counts, Vec<Sway>)> {
    let key = |ki: f64, kp: f64, kd: f64| (ki.to_bits(), kp.to_bits(), kd.to_bits());
    let lin: BTreeMap<_, &Cell> = cells.iter().map(|c| (key(c.ki, c.kp, c.kd), c)).collect();
    let (head, rows) = sweep::read_results(sim_csv)?;
    let col = |n: &str| {
        head.iter()
            .position(|h| h == n)
            .ok_or_else(|| anyhow!("{}: no column {n} (an older file?)", sim_csv.display()))
    };
    let (c_case, c_kp, c_kd, c_st) = (
        col("case")?,
        col("ctrl.Kp")?,
        col("ctrl.Kd")?,
        col("status")?,
    );
    let (c_re, c_rl, c_amp, c_ph) = (
        col("residual_early")?,
        col("residual_late")?,
        col("steady_amplitude")?,
        col("steady_phase")?,
    );
    let mut out: BTreeMap<(String, String), Agreement> = BTreeMap::new();
    let mut sway = Vec::new();
    for cells_row in rows.values() {
        let get = |j: usize| cells_row.get(j).map(String::as_str).unwrap_or_default();
        let (plane, pert) = get(c_case)
            .split_once(" | ")
            .ok_or_else(|| anyhow!("case {} is not \"plane | perturbation\"", get(c_case)))?;
        let ki = s
            .planes
            .iter()
            .find(|p| p.0 == plane)
            .map(|p| p.1)
            .ok_or_else(|| anyhow!("no plane {plane}"))?;
        let num = |j: usize| get(j).parse::<f64>().with_context(|| get(j).to_string());
        let (kp, kd) = (num(c_kp)?, num(c_kd)?);
        let c = lin
            .get(&key(ki, kp, kd))
            .ok_or_else(|| anyhow!("no linear cell at Ki {ki}, Kp {kp}, Kd {kd}"))?;
        let status = Status::parse(get(c_st))
            .ok_or_else(|| anyhow!("status {} (an older file?)", get(c_st)))?;
        let a = out
            .entry((plane.to_string(), pert.to_string()))
            .or_default();
        a.cells += 1;
        *a.counts.entry((c.stable(), status)).or_default() += 1;
        let agree = agrees(c.stable(), status);
        if c.abscissa.abs() >= RE_BAND {
            a.outside += 1;
            a.outside_agree += usize::from(agree == Some(true));
        }
        if agree == Some(false) {
            let run = Run {
                status,
                early: num(c_re).unwrap_or(f64::NAN),
                late: num(c_rl).unwrap_or(f64::NAN),
            };
            *a.reasons.entry(reason(c, &run, horizon)).or_default() += 1;
        }
        let sine = match pert {
            "1 Hz" => Some(0),
            "0.1 Hz" => Some(1),
            _ => None,
        };
        if let (Some(k), true, true) = (sine, c.stable(), status.stands()) {
            let h = c.response[k];
            let sim = (
                num(c_amp).unwrap_or(f64::NAN).to_degrees(),
                num(c_ph).unwrap_or(f64::NAN).to_degrees(),
            );
            let linear = (h.norm(), h.arg().to_degrees());
            if sim.0.is_finite() && linear.0.is_finite() {
                a.sway
                    .push((sim.0 / linear.0 - 1.0, wrap_deg(sim.1 - linear.1)));
            }
            sway.push(Sway {
                plane: plane.to_string(),
                perturbation: pert.to_string(),
                kp,
                kd,
                status,
                abscissa: c.abscissa,
                sim,
                linear,
            });
        }
    }
    Ok((out, sway))
}

/// Write `e6_sway_<actuator>.csv` into `dir`.
pub fn write_sway(dir: &Path, actuator: &str, sway: &[Sway]) -> Result<()> {
    let mut csv = Csv::new(&[
        "plane",
        "perturbation",
        "Kp",
        "Kd",
        "status",
        "abscissa_per_s",
        "sim_amplitude_deg",
        "sim_phase_deg",
        "linear_amplitude_deg",
        "linear_phase_deg",
        "amplitude_deviation",
        "phase_deviation_deg",
    ]);
    for w in sway {
        csv.row(&[
            w.plane.clone(),
            w.perturbation.clone(),
            format!("{}", w.kp),
            format!("{}", w.kd),
            w.status.as_str().to_string(),
            format!("{:.6e}", w.abscissa),
            format!("{:.6}", w.sim.0),
            format!("{:.3}", w.sim.1),
            format!("{:.6}", w.linear.0),
            format!("{:.3}", w.linear.1),
            format!("{:.6}", w.sim.0 / w.linear.0 - 1.0),
            format!("{:.3}", wrap_deg(w.sim.1 - w.linear.1)),
        ]);
    }
    write_atomic(dir, &format!("e6_sway_{actuator}.csv"), &csv.into_bytes())?;
    Ok(())
}

/// The q-quantile (nearest rank) of `v` (sorted in place); NaN when empty.
fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    let k = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len());
    v[k - 1]
}

/// One simulated map: (actuator, file stem, run length, per (plane, perturbation) counts).
pub type MapRows<'a> = (
    &'a str,
    &'a str,
    f64,
    Option<BTreeMap<(String, String), Agreement>>,
);

fn pct(a: usize, b: usize) -> String {
    if b == 0 {
        "-".into()
    } else {
        format!("{:.1} %", 100.0 * a as f64 / b as f64)
    }
}

/// The Markdown of `e6_agreement.md` and the CSV `e6_agreement.csv` of the maps.
pub fn tables(maps: &[MapRows]) -> (String, Csv) {
    let mut head = vec![
        "map",
        "plane",
        "perturbation",
        "cells",
        "agree",
        "outside_band",
        "outside_band_agree",
    ];
    let names: Vec<String> = [true, false]
        .iter()
        .flat_map(|&st| {
            Status::ALL
                .iter()
                .map(move |s| format!("{}_{}", if st { "stable" } else { "unstable" }, s.as_str()))
        })
        .collect();
    head.extend(names.iter().map(String::as_str));
    let reasons: Vec<String> = REASONS.iter().map(|r| r.replace(' ', "_")).collect();
    head.extend(reasons.iter().map(String::as_str));
    head.extend([
        "sway_cells",
        "amplitude_deviation_median",
        "amplitude_deviation_p95",
        "amplitude_deviation_max",
        "phase_deviation_median_deg",
        "phase_deviation_max_deg",
    ]);
    let mut csv = Csv::new(&head);
    let mut md = String::new();
    let _ = writeln!(
        md,
        "## E6: simulated maps against the linear stability chart\n\n\
         Per cell of the Kp x Kd gain maps, the simulated stance outcome (`src/outcome.rs`: \
         upright / swaying / growing / toppled / failed, sway limit 5 deg, windows of whole \
         forcing periods at the end of the run) against the linear verdict at the upright \
         (rightmost characteristic root; muscles: stable only if the concentric, the eccentric \
         and the mixed branch combination of the force-velocity kink all are). A linearly \
         unstable cell agrees when it is not upright, a stable one when it neither grows nor \
         topples. The share that counts is over the cells outside |Re s| < {RE_BAND} 1/s \
         (goal: at least {:.0} % in every map). Reasons of the differences \
         (`src/stability/e6agree.rs`): finite horizon (|Re s| < 5 / T), not excited (the run \
         never leaves its forced trajectory), kink (some branch combination stable), bounded \
         (the unstable mode grows into a limit cycle that the stimulation clipping bounds \
         within 5 deg), nonlinearity (clipping, amplitude, topple angle).\n",
        100.0 * REQUIRED
    );
    let _ = writeln!(md, "| map | plane | perturbation | agree / cells | outside the band: agree / cells | stable: upright / swaying / growing / toppled | unstable: upright / swaying / growing / toppled | failed | reasons of the differences |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    let mut summary = String::new();
    let mut sway_md = String::new();
    for (act, stem, horizon, rows) in maps {
        let Some(rows) = rows else {
            let _ = writeln!(
                md,
                "| {act} | - | - | no simulated map ({stem}.csv) | | | | | |"
            );
            continue;
        };
        let (mut out, mut out_agree) = (0, 0);
        for ((plane, pert), a) in rows {
            out += a.outside;
            out_agree += a.outside_agree;
            let why: Vec<String> = REASONS
                .iter()
                .filter_map(|r| a.reasons.get(r).map(|n| format!("{r} {n}")))
                .collect();
            let four = |st: bool| {
                [
                    Status::Upright,
                    Status::Swaying,
                    Status::Growing,
                    Status::Toppled,
                ]
                .map(|s| a.count(st, s).to_string())
                .join(" / ")
            };
            let failed = a.count(true, Status::Failed) + a.count(false, Status::Failed);
            let _ = writeln!(
                md,
                "| {act} | {plane} | {pert} | {} / {} | {} / {} ({}) | {} | {} | {failed} | {} |",
                a.agree(),
                a.cells,
                a.outside_agree,
                a.outside,
                pct(a.outside_agree, a.outside),
                four(true),
                four(false),
                if why.is_empty() {
                    "-".to_string()
                } else {
                    why.join(", ")
                }
            );
            let mut amp: Vec<f64> = a.sway.iter().map(|x| x.0.abs()).collect();
            let mut ph: Vec<f64> = a.sway.iter().map(|x| x.1.abs()).collect();
            let q = [
                quantile(&mut amp, 0.5),
                quantile(&mut amp, 0.95),
                quantile(&mut amp, 1.0),
                quantile(&mut ph, 0.5),
                quantile(&mut ph, 1.0),
            ];
            let mut row = vec![
                act.to_string(),
                plane.clone(),
                pert.clone(),
                a.cells.to_string(),
                a.agree().to_string(),
                a.outside.to_string(),
                a.outside_agree.to_string(),
            ];
            for st in [true, false] {
                row.extend(Status::ALL.iter().map(|&s| a.count(st, s).to_string()));
            }
            row.extend(
                REASONS
                    .iter()
                    .map(|r| a.reasons.get(r).copied().unwrap_or(0).to_string()),
            );
            row.push(a.sway.len().to_string());
            row.extend(q.iter().map(|x| format!("{x:.6}")));
            csv.row(&row);
            if !a.sway.is_empty() {
                let _ = writeln!(
                    sway_md,
                    "| {act} | {plane} | {pert} | {} | {:.2} % / {:.2} % / {:.2} % | {:.2} / {:.2} |",
                    a.sway.len(),
                    100.0 * q[0],
                    100.0 * q[1],
                    100.0 * q[2],
                    q[3],
                    q[4]
                );
            }
        }
        let share = out_agree as f64 / out.max(1) as f64;
        let _ = writeln!(
            summary,
            "- {act} map ({horizon} s runs): {out_agree} of {out} cells outside |Re s| < {RE_BAND} agree ({}): {}.",
            pct(out_agree, out),
            if share >= REQUIRED { "at least 98 %" } else { "below 98 %" }
        );
    }
    if !summary.is_empty() {
        let _ = write!(md, "\n{summary}");
    }
    if !sway_md.is_empty() {
        let _ = writeln!(
            md,
            "\n### Steady sway of the linearly stable cells against the linear frequency response\n\n\
             Simulated: amplitude and phase of beta at the forcing frequency over the last 10 s \
             (whole periods); linear: |H(i omega)| 1 deg and arg H, H = beta / alpha of the \
             linearized loop (`src/stability/response.rs`; muscles: the mixed branch \
             combination). Per cell in `e6_sway_<map>.csv`. Cells that stand only.\n\n\
             | map | plane | sine | cells | amplitude deviation: median / 95 % / max | phase deviation [deg]: median / max |\n\
             |---|---|---|---|---|---|\n{sway_md}"
        );
    }
    (md, csv)
}

/// Compute the linear maps of both E6 gain maps (from `root/experiments`), compare them with the
/// simulated maps in `dir` (`e6_gains_<actuator>.csv`, where present), and write
/// `e6_linear_<actuator>.csv`, `e6_sway_<actuator>.csv`, `e6_agreement.csv` and
/// `e6_agreement.md` into `dir` (this module). Returns the Markdown.
pub fn run(root: &Path, dir: &Path, opt: &Options) -> Result<String> {
    let mut maps = Vec::new();
    for (act, stem) in MAPS {
        let file = root.join(format!("experiments/{stem}.json"));
        let s = Setup::from_file(&file)?;
        let cells = s.cells(opt)?;
        write_linear(dir, act, &s, &cells)?;
        let sim = dir.join(format!("{stem}.csv"));
        let horizon = Loaded::from_file(&file).map(|l| l.exp.stop - l.exp.start)?;
        let found = if sim.exists() {
            let (rows, sway) = agreement(&s, &cells, &sim, horizon)?;
            write_sway(dir, act, &sway)?;
            Some(rows)
        } else {
            None
        };
        maps.push((act, stem, horizon, found));
    }
    let (md, csv) = tables(&maps);
    write_atomic(dir, "e6_agreement.csv", &csv.into_bytes())?;
    write_atomic(dir, "e6_agreement.md", md.as_bytes())?;
    Ok(md)
}

/// The report's E6 section: `out/e6/e6_agreement.md` when E6 was run into `out` (`hill
/// e6-theory`), else nothing (then the report does not change).
pub fn report_section(out: &Path) -> Option<String> {
    std::fs::read_to_string(out.join("e6").join("e6_agreement.md")).ok()
}
