//! The linearization of an experiment at its initial point through the FMUs' directional
//! derivatives ([`Monolithic::linearize`]): the Jacobian of the coupled ODE of the Model Exchange
//! FMUs with the sampled FMUs' outputs held, the columns by which each sampled output enters it,
//! and the rows by which each sampled input reads it. The stability analysis of a loop of FMUs
//! (`hill stability <file>`, `crate::stability::fmi_loop`) closes the loop through a
//! sampled controller with these.
//!
//! Each Model Exchange FMU's partial derivatives come from fmi2GetDirectionalDerivative, one
//! entry per call (one unknown, one known, seed 1: the `fmi` crate 0.8 asserts that the known
//! and the unknown lists have the same length), with the FMU at the point: time, states and
//! every input set as a right-hand side sets them. The coupled Jacobian is their chain rule
//! along the connections, in the right-hand side's evaluation order (an output after the
//! connections into the inputs it depends on; the monolithic mode refuses algebraic loops), so
//! it is exact to the FMUs' own partials.
//!
//! A point on a switching surface (an event indicator within [`KINK_TOL`] of zero: the muscle's
//! force-velocity kink v_CE = 0 at the upright) has a one-sided Jacobian per side. Each such
//! indicator's side is chosen by moving its FMU's states along the indicator's gradient (its
//! central difference over the FMU's states: a direction only) until the indicator is
//! +-[`SIDE_SHIFT`] (in its units), and the Jacobian is taken there, once per combination of
//! sides ([`Side`]).

use super::access::{fail_to_anyhow, get_var, me_err, Inst};
use super::run::Run;
use super::{Kind, Monolithic};
use crate::master::experiment::Value;
use anyhow::{anyhow, bail, Result};
use fmi::fmi2::instance::Common;
use nalgebra::{DMatrix, DVector};
use std::collections::BTreeMap;

/// A connection between a sampled FMU and the ODE, with its linear effect.
#[derive(Debug, Clone, PartialEq)]
pub struct Port {
    /// `instance.variable` at the connection's ends.
    pub from: String,
    pub to: String,
    /// For a sampled output into the ODE: d x' / d(the output), a column of length n_x. For an
    /// ODE output into a sampled input: d(the output) / d x, a row of length n_x.
    pub gain: DVector<f64>,
}

/// An event indicator within [`KINK_TOL`] of zero at the point counts as a switching surface
/// through it (units of the indicator: m/s for the muscle's v_CE).
pub const KINK_TOL: f64 = 1e-10;

/// How far off a switching surface a side's Jacobian is taken: the indicator's value there is
/// +-this (the E5 muscle loops: the roots within 1e-9 relative of the one-sided ones).
pub const SIDE_SHIFT: f64 = 1e-11;

/// At most this many switching surfaces through the point (2^n side combinations).
pub const MAX_KINKS: usize = 4;

/// The coupled Model Exchange FMUs linearized at a point on one side of its switching
/// surfaces: x' = f(x, w) ~ f0 + a (x - x0) + sum over `inputs` of gain (w - w0), with w the
/// sampled FMUs' outputs, and the sampled FMUs' inputs y ~ y0 + gain^T (x - x0) (`outputs`).
#[derive(Debug, Clone, PartialEq)]
pub struct Side {
    /// Per switching surface through the point (`instance z<k>`, k the 1-based indicator
    /// number), the sign of the indicator on this side; empty when none passes the point.
    pub signs: Vec<(String, f64)>,
    /// d x' / d x (n_x x n_x).
    pub a: DMatrix<f64>,
    /// The connections from the sampled FMUs into the ODE.
    pub inputs: Vec<Port>,
    /// The connections from the ODE into the sampled FMUs.
    pub outputs: Vec<Port>,
}

/// The linearization of the coupled Model Exchange FMUs at a point.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// The time of the point (the experiment's start).
    pub t: f64,
    /// `instance.state` of each entry of the state vector.
    pub states: Vec<String>,
    /// The states x0 at the point, and the derivatives f0 there (zero at an equilibrium).
    pub x: Vec<f64>,
    pub f: Vec<f64>,
    /// One per combination of sides of the switching surfaces through the point (one when none
    /// passes it).
    pub sides: Vec<Side>,
    /// The values of the variables asked for (`instance.variable`), at the point.
    pub values: BTreeMap<String, f64>,
}

/// A switching surface through the point: its name, the indicator's value at the point and the
/// state shift that changes it by 1 (to first order).
struct Kink {
    name: String,
    z0: f64,
    direction: Vec<f64>,
}

/// One Model Exchange FMU's partial derivatives at the point: rows (its derivatives, then the
/// sources of its outgoing connections), columns (its states, then the targets of its incoming
/// connections).
struct Local {
    rows: Vec<u32>,
    cols: Vec<u32>,
    /// The connections whose source is each output row, and whose target is each input column.
    out_conns: Vec<usize>,
    in_conns: Vec<usize>,
    j: DMatrix<f64>,
}

impl Monolithic {
    /// Initialize the run of `point` (as [`Monolithic::run`] does), and linearize there, reading
    /// the variables `read` too. Fails, naming it, when a Model Exchange FMU does not provide
    /// directional derivatives, or a call fails.
    pub fn linearize(
        &self,
        point: &BTreeMap<String, Value>,
        read: &[String],
    ) -> Result<Linearization> {
        for (k, kind) in self.kinds.iter().enumerate() {
            if let Kind::Me { desc, .. } = kind {
                if !desc.directional {
                    bail!(
                        "instance \"{}\": FMU {} does not provide directional derivatives \
                         (providesDirectionalDerivative is not true), so it cannot be linearized \
                         through FMI",
                        self.names[k],
                        self.infos[k].path.display()
                    );
                }
            }
        }
        let t = self.loaded.exp.start;
        let mut r = Run::start(self, point)?;
        let result = r.linearize(t, read);
        for inst in &mut r.insts {
            let _ = match inst {
                Inst::Me(i) => i.terminate().map(|_| ()).map_err(|e| anyhow!("{e}")),
                Inst::Cs(s) => s.terminate().map_err(|e| anyhow!("{e}")),
            };
        }
        result
    }

    fn reference(&self, conn: usize, to: bool) -> String {
        let c = &self.conns[conn];
        let (k, v) = if to { &c.to } else { &c.from };
        format!("{}.{}", self.names[*k], v.name)
    }
}

impl Run<'_> {
    fn linearize(&mut self, t: f64, read: &[String]) -> Result<Linearization> {
        let m = self.m;
        let mut x = vec![0.0; m.n_x];
        self.states(t, &mut x)?;
        let mut f = vec![0.0; m.n_x];
        self.rhs(t, &x, &mut f, true).map_err(fail_to_anyhow)?;
        let z0 = self.z_new.clone();
        let mut values = BTreeMap::new();
        for name in read {
            values.insert(name.clone(), self.read(name, t)?);
        }
        let kinks = self.kinks(t, &x, &z0)?;
        if kinks.len() > MAX_KINKS {
            bail!(
                "{} event indicators are zero at the start (at most {MAX_KINKS} switching \
                 surfaces through the point are linearized side by side)",
                kinks.len()
            );
        }
        let mut sides = Vec::new();
        for combo in 0..1usize << kinks.len() {
            let mut xs = x.clone();
            let mut signs = Vec::new();
            for (b, kink) in kinks.iter().enumerate() {
                let sign = if combo >> b & 1 == 0 { -1.0 } else { 1.0 };
                let dz = sign * SIDE_SHIFT - kink.z0;
                for (xi, d) in xs.iter_mut().zip(&kink.direction) {
                    *xi += dz * d;
                }
                signs.push((kink.name.clone(), sign));
            }
            let (a, inputs, outputs) = self.jacobian_at(t, &xs)?;
            sides.push(Side {
                signs,
                a,
                inputs,
                outputs,
            });
        }
        let mut states = Vec::new();
        for (k, kind) in m.kinds.iter().enumerate() {
            if let Kind::Me { desc, .. } = kind {
                for (s, _) in &desc.states {
                    states.push(format!("{}.{s}", m.names[k]));
                }
            }
        }
        Ok(Linearization {
            t,
            states,
            x,
            f,
            sides,
            values,
        })
    }

    /// The event indicators at (t, x).
    fn indicators_at(&mut self, t: f64, x: &[f64]) -> Result<Vec<f64>> {
        let mut f = vec![0.0; x.len()];
        self.rhs(t, x, &mut f, true).map_err(fail_to_anyhow)?;
        Ok(self.z_new.clone())
    }

    /// The switching surfaces through (t, x), where the event indicators are `z0`: those within
    /// [`KINK_TOL`] of zero, each with its value and the state shift (over its FMU's states) that
    /// moves it by 1.
    fn kinks(&mut self, t: f64, x: &[f64], z0: &[f64]) -> Result<Vec<Kink>> {
        let m = self.m;
        let mut kinks = Vec::new();
        let mut at = 0;
        for (k, kind) in m.kinds.iter().enumerate() {
            let Kind::Me { desc, offset, .. } = kind else {
                continue;
            };
            for i in 0..desc.n_indicators {
                if z0[at + i].abs() > KINK_TOL {
                    continue;
                }
                // The indicator's gradient over the FMU's own states (central differences).
                let mut g = vec![0.0; x.len()];
                for s in *offset..*offset + desc.states.len() {
                    let h = 1e-6 * x[s].abs().max(1e-3);
                    let mut xp = x.to_vec();
                    xp[s] += h;
                    let zp = self.indicators_at(t, &xp)?[at + i];
                    xp[s] -= 2.0 * h;
                    let zm = self.indicators_at(t, &xp)?[at + i];
                    g[s] = (zp - zm) / (2.0 * h);
                }
                let g2: f64 = g.iter().map(|v| v * v).sum();
                if !(g2 > 0.0 && g2.is_finite()) {
                    bail!(
                        "{}: event indicator {} is zero at the start and does not move with \
                         the FMU's states",
                        m.names[k],
                        i + 1
                    );
                }
                kinks.push(Kink {
                    name: format!("{} z{}", m.names[k], i + 1),
                    z0: z0[at + i],
                    direction: g.iter().map(|v| v / g2).collect(),
                });
            }
            at += desc.n_indicators;
        }
        Ok(kinks)
    }

    /// The Jacobian, input columns and output rows with the FMUs at (t, x).
    #[allow(clippy::type_complexity)]
    fn jacobian_at(&mut self, t: f64, x: &[f64]) -> Result<(DMatrix<f64>, Vec<Port>, Vec<Port>)> {
        let m = self.m;
        // The FMUs evaluate at the point themselves when asked for their partials.
        self.set_point(t, x, true).map_err(fail_to_anyhow)?;
        let mut locals: Vec<Option<Local>> = Vec::new();
        for k in 0..m.kinds.len() {
            locals.push(self.local(k, t)?);
        }
        let offset = |k: usize| match &m.kinds[k] {
            Kind::Me { offset, .. } => *offset,
            Kind::Cs(_) => 0,
        };
        // The effect of a seed (dx over the states, dw over the sampled outputs into the ODE):
        // the change of every connection's value, then of the derivatives.
        let propagate = |dx: &[f64], dw: &[f64]| -> (Vec<f64>, Vec<f64>) {
            let mut dc = vec![0.0; m.conns.len()];
            for (e, &j) in m.cs_to_me.iter().enumerate() {
                dc[j] = dw[e];
            }
            let row = |k: usize, r: usize, dc: &[f64]| -> f64 {
                let Some(l) = &locals[k] else { return 0.0 };
                let n_s = l.cols.len() - l.in_conns.len();
                let mut s = 0.0;
                for c in 0..n_s {
                    s += l.j[(r, c)] * dx[offset(k) + c];
                }
                for (i, &j) in l.in_conns.iter().enumerate() {
                    s += l.j[(r, n_s + i)] * dc[j];
                }
                s
            };
            let out_row = |k: usize, j: usize| -> Option<usize> {
                let l = locals[k].as_ref()?;
                let n_d = l.rows.len() - l.out_conns.len();
                l.out_conns.iter().position(|&o| o == j).map(|p| n_d + p)
            };
            for &j in &m.rhs_order {
                let k = m.conns[j].from.0;
                if let Some(r) = out_row(k, j) {
                    dc[j] = row(k, r, &dc);
                }
            }
            for j in 0..m.conns.len() {
                let k = m.conns[j].from.0;
                if !m.rhs_order.contains(&j) {
                    if let Some(r) = out_row(k, j) {
                        dc[j] = row(k, r, &dc);
                    }
                }
            }
            let mut dxdot = vec![0.0; m.n_x];
            for (k, l) in locals.iter().enumerate() {
                if let Some(l) = l {
                    let n_d = l.rows.len() - l.out_conns.len();
                    for r in 0..n_d {
                        dxdot[offset(k) + r] = row(k, r, &dc);
                    }
                }
            }
            (dc, dxdot)
        };
        let n_w = m.cs_to_me.len();
        let to_cs: Vec<usize> = (0..m.conns.len())
            .filter(|&j| {
                matches!(m.kinds[m.conns[j].from.0], Kind::Me { .. })
                    && matches!(m.kinds[m.conns[j].to.0], Kind::Cs(_))
            })
            .collect();
        let mut a = DMatrix::<f64>::zeros(m.n_x, m.n_x);
        let mut rows = vec![DVector::<f64>::zeros(m.n_x); to_cs.len()];
        for c in 0..m.n_x {
            let mut dx = vec![0.0; m.n_x];
            dx[c] = 1.0;
            let (dc, dxdot) = propagate(&dx, &vec![0.0; n_w]);
            a.set_column(c, &DVector::from_vec(dxdot));
            for (o, &j) in to_cs.iter().enumerate() {
                rows[o][c] = dc[j];
            }
        }
        let mut inputs = Vec::new();
        for (e, &j) in m.cs_to_me.iter().enumerate() {
            let mut dw = vec![0.0; n_w];
            dw[e] = 1.0;
            let (dc, dxdot) = propagate(&vec![0.0; m.n_x], &dw);
            if let Some(o) = to_cs.iter().position(|&jo| dc[jo] != 0.0) {
                bail!(
                    "{} reaches {} without a state in between (a direct feedthrough through \
                     the Model Exchange FMUs): the loop through the sampled FMUs is algebraic",
                    m.reference(j, false),
                    m.reference(to_cs[o], true)
                );
            }
            inputs.push(Port {
                from: m.reference(j, false),
                to: m.reference(j, true),
                gain: DVector::from_vec(dxdot),
            });
        }
        let outputs = to_cs
            .iter()
            .zip(rows)
            .map(|(&j, gain)| Port {
                from: m.reference(j, false),
                to: m.reference(j, true),
                gain,
            })
            .collect();
        Ok((a, inputs, outputs))
    }

    /// The partial derivatives of Model Exchange instance `k` at the point set (`None` for a
    /// sampled instance).
    fn local(&mut self, k: usize, t: f64) -> Result<Option<Local>> {
        let m = self.m;
        let Kind::Me { desc, .. } = &m.kinds[k] else {
            return Ok(None);
        };
        let Inst::Me(inst) = &mut self.insts[k] else {
            return Ok(None);
        };
        let out_conns: Vec<usize> = (0..m.conns.len())
            .filter(|&j| m.conns[j].from.0 == k)
            .collect();
        let in_conns: Vec<usize> = (0..m.conns.len())
            .filter(|&j| m.conns[j].to.0 == k)
            .collect();
        let rows: Vec<u32> = desc
            .derivatives
            .iter()
            .copied()
            .chain(out_conns.iter().map(|&j| m.conns[j].from.1.vr))
            .collect();
        let cols: Vec<u32> = desc
            .states
            .iter()
            .map(|s| s.1)
            .chain(in_conns.iter().map(|&j| m.conns[j].to.1.vr))
            .collect();
        let mut j = DMatrix::<f64>::zeros(rows.len(), cols.len());
        for (r, &z) in rows.iter().enumerate() {
            for (c, &v) in cols.iter().enumerate() {
                let mut d = [0.0];
                inst.get_directional_derivative(&[z], &[v], &[1.0], &mut d)
                    .map_err(|e| {
                        me_err(&m.names[k], "fmi2GetDirectionalDerivative", t, e)
                            .context(format!("unknown {z}, known {v}"))
                    })?;
                j[(r, c)] = d[0];
            }
        }
        Ok(Some(Local {
            rows,
            cols,
            out_conns,
            in_conns,
            j,
        }))
    }

    /// The value of `instance.variable` at the point.
    fn read(&mut self, name: &str, t: f64) -> Result<f64> {
        let (k, info) = self.var(name)?;
        get_var(&mut self.insts[k], &info).map_err(|e| anyhow!("getting {name} at t = {t}: {e}"))
    }
}
