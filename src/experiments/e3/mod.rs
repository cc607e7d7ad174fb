//! E3, Fig. 3a: quick releases on the motor-disc rig. 19 external forces x 10 repetitions, the
//! CE end held until t_QR = 3 s, F_CE and v_CE read at t_eval = 3.5 s as the rig measures them
//! (load cell; least-squares slope of the y2 encoder over 20 ms). Then a least-squares fit of
//! Hill's hyperbola (A.5) (F + A) v = -B (F0 - F) for (A, B, F0) with R^2, beside the theory
//! curve of the controller's law ((A.6)) and the rat gastrocnemius curve of Table 1.
//!
//! The experiment calls the physics of [`hill_physics::rig`] directly (the same code the
//! `motor_disc_rig` FMU runs; `tests/fmi_import_motor_disc_rig.rs` checks that the packaged FMU gives
//! the same numbers).

pub mod figure;
pub mod report;

use anyhow::{anyhow, Result};
use hill_physics::rig::{quick_release, Rig, RigInputs, RigParams};

/// Rat gastrocnemius, Table 1.
pub const RAT_A: f64 = 2.68;
pub const RAT_B: f64 = 0.042;
pub const RAT_F_MAX: f64 = 13.4;
/// The protocol of section 2.3.
pub const T_QR: f64 = 3.0;
pub const T_EVAL: f64 = 3.5;
pub const N_FORCES: usize = 19;
pub const N_REPS: usize = 10;
/// R^2 of the paper's hyperbola fit (Fig. 3a).
pub const PAPER_R2: f64 = 0.97;

/// External force number `i` (0..19): 0 to 90 % of F_max in steps of 5 %.
pub fn f_ext(i: usize, f_max: f64) -> f64 {
    0.05 * i as f64 * f_max
}

/// Seed of trial (`i`, `rep`): 10000 + 100 i + rep (SplitMix64 scrambles it).
pub fn seed(i: usize, rep: usize) -> u64 {
    10_000 + 100 * i as u64 + rep as u64
}

/// One quick-release trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    pub i: usize,
    pub rep: usize,
    pub seed: u64,
    pub f_ext: f64,
    /// Load cell at t_eval (N).
    pub f_ce: f64,
    /// Measured CE velocity at t_eval (m/s, negative = shortening).
    pub v_ce: f64,
    /// Samples with a limited torque during the trial.
    pub saturated_samples: u64,
}

/// The (force index, repetition) of every trial, in the order of [`points`].
fn trial_ids() -> Vec<(usize, usize)> {
    (0..N_FORCES)
        .flat_map(|i| (0..N_REPS).map(move |rep| (i, rep)))
        .collect()
}

/// Trial (`i`, `rep`) with the rig parameters `base` (seed and t_QR set for the trial).
fn trial(base: &RigParams, i: usize, rep: usize) -> Result<Point> {
    let p = RigParams {
        seed: seed(i, rep),
        t_qr: T_QR,
        ..*base
    };
    let f = f_ext(i, base.law.f_ae_max);
    let (s, sat) = quick_release(p, 1.0, f, T_EVAL)
        .map_err(|e| anyhow!("E3 trial F_ext = {f} N, rep {rep}: {e}"))?;
    Ok(Point {
        i,
        rep,
        seed: p.seed,
        f_ext: f,
        f_ce: s.f_ce,
        v_ce: s.v_ce,
        saturated_samples: sat,
    })
}

/// Whether `p` differs from `base` only in parameters that act after the release (the load mass
/// `m_load` and damping `c_load`: before it the CE end is held, and neither enters the rig's
/// equations, samples or random draws). Such a variant shares the first T_QR seconds of each
/// trial with `base`.
fn post_release_variant(base: &RigParams, p: &RigParams) -> bool {
    p != base
        && RigParams {
            m_load: base.m_load,
            c_load: base.c_load,
            ..*p
        } == *base
}

/// Trial (`i`, `rep`) with `base` and, continued from the same run at the release, with each of
/// the post-release variants `forks` ([`post_release_variant`]). The same numbers as [`trial`]
/// for each parameter set: [`quick_release`]'s stepping, with the rig cloned right before the
/// step that releases it.
fn trial_forked(
    base: &RigParams,
    forks: &[RigParams],
    i: usize,
    rep: usize,
) -> Result<(Point, Vec<Point>)> {
    let p = RigParams {
        seed: seed(i, rep),
        t_qr: T_QR,
        ..*base
    };
    let f = f_ext(i, base.law.f_ae_max);
    let err = |e: String| anyhow!("E3 trial F_ext = {f} N, rep {rep}: {e}");
    let u = RigInputs { q: 1.0, f_ext: f };
    let n = (T_EVAL / p.dt_sample).round() as u64;
    let tol = hill_physics::rig::TOLERANCE;
    let run = |rig: &mut Rig, from: u64| -> Result<()> {
        for _ in from..n {
            rig.step(&u, p.dt_sample, &tol)
                .map_err(|e| err(format!("rig integration failed: {e}")))?;
        }
        Ok(())
    };
    let mut rig = Rig::new(p, 0.0, &u).map_err(err)?;
    let mut fork: Option<(u64, Rig)> = None;
    for k in 0..n {
        if !forks.is_empty() && !rig.released && rig.t + 2.0 * p.dt_sample >= p.t_qr {
            fork = Some((k, rig.clone()));
        }
        rig.step(&u, p.dt_sample, &tol)
            .map_err(|e| err(format!("rig integration failed: {e}")))?;
    }
    let point = |r: &Rig, seed: u64| Point {
        i,
        rep,
        seed,
        f_ext: f,
        f_ce: r.s.f_ce,
        v_ce: r.s.v_ce,
        saturated_samples: r.saturated_samples,
    };
    let mut out = Vec::with_capacity(forks.len());
    for pf in forks {
        match (&fork, rig.released) {
            (Some((k, snapshot)), true) => {
                let mut r = snapshot.clone();
                r.p = RigParams {
                    seed: p.seed,
                    t_qr: T_QR,
                    ..*pf
                };
                run(&mut r, *k)?;
                out.push(point(&r, p.seed));
            }
            // Released at the start or never: nothing to share.
            _ => out.push(trial(pf, i, rep)?),
        }
    }
    Ok((point(&rig, p.seed), out))
}

/// Run the 19 x 10 trials with the rig parameters `base` (seed and t_QR set per trial), on all
/// cores ([`crate::par`]).
pub fn points(base: &RigParams) -> Result<Vec<Point>> {
    crate::par::map(&trial_ids(), |&(i, rep)| trial(base, i, rep))
        .into_iter()
        .collect()
}

/// A fitted hyperbola (A.5) with its coefficient of determination.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fit {
    pub a: f64,
    pub b: f64,
    pub f0: f64,
    /// R^2 = 1 - SS_res / SS_tot of the velocities.
    pub r2: f64,
    /// RMS velocity residual (m/s).
    pub rms: f64,
    pub iterations: usize,
}

/// Solve the 3x3 system `m x = r` by Gaussian elimination with partial pivoting.
fn solve3(mut m: [[f64; 3]; 3], mut r: [f64; 3]) -> Option<[f64; 3]> {
    for c in 0..3 {
        let piv = (c..3).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))?;
        if m[piv][c].abs() < 1e-300 {
            return None;
        }
        m.swap(c, piv);
        r.swap(c, piv);
        for row in c + 1..3 {
            let f = m[row][c] / m[c][c];
            let pivot_row = m[c];
            for (x, p) in m[row].iter_mut().zip(pivot_row).skip(c) {
                *x -= f * p;
            }
            r[row] -= f * r[c];
        }
    }
    let mut x = [0.0; 3];
    for c in (0..3).rev() {
        let mut acc = r[c];
        for k in c + 1..3 {
            acc -= m[c][k] * x[k];
        }
        x[c] = acc / m[c][c];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Least-squares fit of v = -B (F0 - F) / (F + A) to points (F, v).
///
/// Start: the linearized form F v = -A v + B F - B F0 is linear in (A, B, C = B F0); its
/// least-squares solution starts a Levenberg-Marquardt refinement of the velocity residuals
/// r_i = v_i - v(F_i; A, B, F0) (normal equations with the 3x3 solve above).
pub fn fit_hyperbola(fv: &[(f64, f64)]) -> Option<Fit> {
    if fv.len() < 4 {
        return None;
    }
    // Linearized start.
    let mut m = [[0.0; 3]; 3];
    let mut r = [0.0; 3];
    for &(f, v) in fv {
        let row = [-v, f, -1.0];
        for j in 0..3 {
            for k in 0..3 {
                m[j][k] += row[j] * row[k];
            }
            r[j] += row[j] * f * v;
        }
    }
    let x = solve3(m, r)?;
    let mut p = [x[0], x[1], x[2] / x[1]];
    let model = |p: &[f64; 3], f: f64| -p[1] * (p[2] - f) / (f + p[0]);
    let ssr = |p: &[f64; 3]| {
        fv.iter()
            .map(|&(f, v)| (v - model(p, f)).powi(2))
            .sum::<f64>()
    };
    let mut cost = ssr(&p);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    for _ in 0..200 {
        iterations += 1;
        let mut jtj = [[0.0; 3]; 3];
        let mut jtr = [0.0; 3];
        for &(f, v) in fv {
            let den = f + p[0];
            // Partial derivatives of the model with respect to A, B, F0.
            let j = [
                p[1] * (p[2] - f) / (den * den),
                -(p[2] - f) / den,
                -p[1] / den,
            ];
            let res = v - model(&p, f);
            for a in 0..3 {
                for b in 0..3 {
                    jtj[a][b] += j[a] * j[b];
                }
                jtr[a] += j[a] * res;
            }
        }
        let mut improved = false;
        for _ in 0..30 {
            let mut aug = jtj;
            for (d, row) in aug.iter_mut().enumerate() {
                row[d] += lambda * jtj[d][d];
            }
            let Some(dp) = solve3(aug, jtr) else {
                lambda *= 10.0;
                continue;
            };
            let trial = [p[0] + dp[0], p[1] + dp[1], p[2] + dp[2]];
            let c = ssr(&trial);
            if c.is_finite() && c <= cost {
                let rel_change = (cost - c) / cost.max(1e-300);
                p = trial;
                cost = c;
                lambda = (lambda * 0.3).max(1e-12);
                improved = rel_change > 1e-15;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    let mean_v = fv.iter().map(|&(_, v)| v).sum::<f64>() / fv.len() as f64;
    let sst = fv.iter().map(|&(_, v)| (v - mean_v).powi(2)).sum::<f64>();
    Some(Fit {
        a: p[0],
        b: p[1],
        f0: p[2],
        r2: 1.0 - cost / sst,
        rms: (cost / fv.len() as f64).sqrt(),
        iterations,
    })
}

/// The E3 result: hardware points, their fit, the ideal rig's fit, the theory values.
pub struct E3 {
    pub points: Vec<Point>,
    pub fit: Fit,
    pub ideal_points: Vec<Point>,
    pub ideal_fit: Fit,
    /// Theory (A.6) from the controller's law: A, B, F0 = F_AE(q = 1).
    pub theory: (f64, f64, f64),
    /// The 190 trials of every variant of [`scatter_variants`] (name, parameters, points).
    pub variants: Vec<(&'static str, RigParams, Vec<Point>)>,
}

fn fv(points: &[Point]) -> Vec<(f64, f64)> {
    points.iter().map(|p| (p.f_ce, p.v_ce)).collect()
}

/// The hardware trials, the ideal rig's and those of every scatter variant, all in one parallel
/// pass. Each distinct parameter set runs once: the variants equal to the hardware or the ideal rig
/// reuse their points, and the post-release variants continue the hardware trials from the release
/// ([`trial_forked`]). The numbers are those of [`points`] for every set.
pub fn compute(hardware: &RigParams) -> Result<E3> {
    let hw = *hardware;
    let ideal = RigParams { ideal: true, ..hw };
    let variants = scatter_variants(&hw);
    let forks: Vec<RigParams> = variants
        .iter()
        .map(|v| v.1)
        .filter(|p| post_release_variant(&hw, p))
        .collect();
    let mut own = vec![ideal];
    for (_, p) in &variants {
        if *p != hw && !post_release_variant(&hw, p) && !own.contains(p) {
            own.push(*p);
        }
    }
    let ids = trial_ids();
    // Group 0: the hardware with its forks; group g >= 1: own[g - 1].
    let jobs: Vec<(usize, usize, usize)> = (0..=own.len())
        .flat_map(|g| ids.iter().map(move |&(i, rep)| (g, i, rep)))
        .collect();
    let done = crate::par::map(&jobs, |&(g, i, rep)| -> Result<Vec<Point>> {
        if g == 0 {
            let (a, b) = trial_forked(&hw, &forks, i, rep)?;
            Ok(std::iter::once(a).chain(b).collect())
        } else {
            Ok(vec![trial(&own[g - 1], i, rep)?])
        }
    });
    let done: Vec<Vec<Point>> = done.into_iter().collect::<Result<_>>()?;
    let per = ids.len();
    let column = |g: usize, j: usize| -> Vec<Point> {
        done[g * per..(g + 1) * per].iter().map(|v| v[j]).collect()
    };
    let points_of = |p: &RigParams| -> Vec<Point> {
        if *p == hw {
            column(0, 0)
        } else if let Some(f) = forks.iter().position(|q| q == p) {
            column(0, 1 + f)
        } else {
            let g = own.iter().position(|q| q == p).map_or(0, |g| g + 1);
            column(g, 0)
        }
    };
    let points = points_of(&hw);
    let fit = fit_hyperbola(&fv(&points)).ok_or_else(|| anyhow!("E3: the hyperbola fit failed"))?;
    let ideal_points = points_of(&ideal);
    let ideal_fit = fit_hyperbola(&fv(&ideal_points))
        .ok_or_else(|| anyhow!("E3: the fit of the ideal rig failed"))?;
    let variants = variants
        .into_iter()
        .map(|(name, p)| (name, p, points_of(&p)))
        .collect();
    let law = hardware.law;
    Ok(E3 {
        points,
        fit,
        ideal_points,
        ideal_fit,
        theory: (law.hill_a(), law.hill_b(0.0), law.f_ae(1.0)),
        variants,
    })
}

/// The hardware defaults with one imperfection removed at a time (and all of them).
pub fn scatter_variants(hw: &RigParams) -> Vec<(&'static str, RigParams)> {
    use hill_physics::rig::Variation;
    vec![
        ("all imperfections (defaults)", *hw),
        (
            "exact encoders (no quantization)",
            RigParams {
                counts_per_rev: 0.0,
                ..*hw
            },
        ),
        (
            "exact load cell (no noise, no offset)",
            RigParams {
                sigma_cell: 0.0,
                variation: Variation {
                    cell_offset: 0.0,
                    ..hw.variation
                },
                ..*hw
            },
        ),
        (
            "no trial-to-trial variation",
            RigParams {
                variation: Variation::NONE,
                ..*hw
            },
        ),
        (
            "no disc friction",
            RigParams {
                f_coulomb: 0.0,
                b_disc: 0.0,
                ..*hw
            },
        ),
        ("massless load end", RigParams { m_load: 0.0, ..*hw }),
        ("ideal rig", RigParams { ideal: true, ..*hw }),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use hill_physics::ce::hill_velocity;

    fn rel_abs(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn fit_recovers_a_known_hyperbola() {
        // Points generated from (A.5) with known parameters, slightly perturbed by a fixed pattern.
        let (a, b, f0) = (2.0, 0.05, 12.0);
        let pts: Vec<(f64, f64)> = (0..40)
            .map(|k| {
                let f = 0.3 * k as f64;
                let wiggle = 1e-5 * ((k * 7919 % 13) as f64 - 6.0);
                (f, hill_velocity(f, f0, a, b) + wiggle)
            })
            .collect();
        let fit = fit_hyperbola(&pts).unwrap_or_else(|| panic!("fit failed"));
        assert!(rel_abs(fit.a, a) < 2e-3, "{fit:?}");
        assert!(rel_abs(fit.b, b) < 2e-3, "{fit:?}");
        assert!(rel_abs(fit.f0, f0) < 1e-3, "{fit:?}");
        assert!(fit.r2 > 0.9999);
        // Exact points: exact parameters.
        let exact: Vec<(f64, f64)> = (0..19)
            .map(|k| {
                (
                    0.67 * k as f64,
                    hill_velocity(0.67 * k as f64, 13.4, 2.68, 0.042),
                )
            })
            .collect();
        let fit = fit_hyperbola(&exact).unwrap_or_else(|| panic!("fit failed"));
        assert!(
            rel_abs(fit.a, 2.68) < 1e-9
                && rel_abs(fit.b, 0.042) < 1e-9
                && rel_abs(fit.f0, 13.4) < 1e-9,
            "{fit:?}"
        );
    }

    #[test]
    fn ideal_rig_lies_on_the_theory_hyperbola_and_hardware_fit_is_close() {
        let e = compute(&RigParams::default_hardware()).unwrap_or_else(|e| panic!("{e}"));
        // Theory (A.6) for the rat gastrocnemius law.
        let (a, b, f0) = (RAT_A, RAT_B, RAT_F_MAX);
        for p in &e.ideal_points {
            let v = hill_velocity(p.f_ce, f0, a, b);
            assert!(
                rel_abs(p.v_ce, v) < 1e-3,
                "ideal F {} v {} vs {v}",
                p.f_ce,
                p.v_ce
            );
            assert!((p.f_ce - p.f_ext).abs() < 1e-3 * f0);
        }
        assert!(
            rel_abs(e.ideal_fit.a, a) < 1e-3
                && rel_abs(e.ideal_fit.b, b) < 1e-3
                && rel_abs(e.ideal_fit.f0, f0) < 1e-3,
            "{:?}",
            e.ideal_fit
        );
        // Hardware imperfections on: A and B within 10 % of theory.
        assert!(rel_abs(e.fit.a, a) < 0.10, "A {} vs {a}", e.fit.a);
        assert!(rel_abs(e.fit.b, b) < 0.10, "B {} vs {b}", e.fit.b);
        assert!(e.fit.r2 > 0.9 && e.fit.r2 < 1.0, "{:?}", e.fit);
        assert_eq!(e.points.len(), 190);
    }

    #[test]
    fn points_of_one_seed_are_bit_reproducible() {
        let base = RigParams::default_hardware();
        let one = |i: usize, rep: usize| {
            let p = RigParams {
                seed: seed(i, rep),
                t_qr: T_QR,
                ..base
            };
            quick_release(p, 1.0, f_ext(i, 13.4), T_EVAL)
                .unwrap_or_else(|e| panic!("{e}"))
                .0
        };
        let (a, b) = (one(7, 3), one(7, 3));
        assert_eq!(a.f_ce.to_bits(), b.f_ce.to_bits());
        assert_eq!(a.v_ce.to_bits(), b.v_ce.to_bits());
        assert_eq!(a, b);
        let c = one(7, 4);
        assert_ne!(
            a.f_ce.to_bits(),
            c.f_ce.to_bits(),
            "another repetition differs"
        );
    }
}
