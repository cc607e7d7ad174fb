//! [`Prepared::new`]: open every FMU ([`open_fmus`]), resolve and check every reference of the experiment file
//! (causality, type, unit), order the instances for Gauss-Seidel, import the binaries; and
//! [`Prepared::points`], the runs of the file.

use super::super::experiment::{split, Loaded, Value};
use super::super::fmu::{FmuInfo, VarInfo, VarType};
use super::super::open::{open_fmus, Opened};
use super::super::slave::Import;
use super::batch::{renumber, Batch};
use super::Prepared;
use anyhow::{bail, Result};
use std::collections::BTreeMap;
use std::path::Path;

impl Prepared {
    /// Open every FMU, resolve and check all references of the experiment (before anything runs).
    pub fn new(loaded: Loaded, fmu_dir: &Path) -> Result<Self> {
        let exp = &loaded.exp;
        // Instances in declaration order (for Gauss-Seidel tie-breaks).
        let Opened { names, infos } = open_fmus(&loaded, fmu_dir)?;
        let var = |r: &str| resolve(&loaded, &names, &infos, r);
        // Connections: output -> input, same type, same unit.
        let mut graph: Vec<Vec<usize>> = vec![Vec::new(); names.len()];
        let mut outs = vec![Batch::default(); names.len()];
        let mut ins = vec![Batch::default(); names.len()];
        for (slot, c) in exp.connections.iter().enumerate() {
            let (si, sv) = var(&c.from)?;
            let (di, dv) = var(&c.to)?;
            if sv.causality != "output" {
                bail!(loaded.err(
                    &c.from,
                    format!(
                        "connection source \"{}\" has causality {}, not output",
                        c.from, sv.causality
                    )
                ));
            }
            if dv.causality != "input" {
                bail!(loaded.err(
                    &c.to,
                    format!(
                        "connection target \"{}\" has causality {}, not input",
                        c.to, dv.causality
                    )
                ));
            }
            if sv.ty != dv.ty {
                bail!(loaded.err(
                    &c.to,
                    format!(
                        "type mismatch: \"{}\" is {} but \"{}\" is {}",
                        c.from, sv.ty, c.to, dv.ty
                    )
                ));
            }
            if sv.unit.is_some() && dv.unit.is_some() && sv.unit != dv.unit {
                bail!(loaded.err(
                    &c.to,
                    format!(
                        "unit mismatch: \"{}\" is in {} but \"{}\" is in {}",
                        c.from,
                        sv.unit.as_deref().unwrap_or_default(),
                        c.to,
                        dv.unit.as_deref().unwrap_or_default()
                    )
                ));
            }
            if exp.connections[..slot].iter().any(|p| p.to == c.to) {
                bail!(loaded.err(&c.to, format!("input \"{}\" is connected twice", c.to)));
            }
            outs[si].push(sv.ty, sv.vr, slot);
            ins[di].push(dv.ty, dv.vr, slot);
            if si != di && !graph[si].contains(&di) {
                graph[si].push(di);
            }
        }
        // Start values, events, cases and sweeps must name settable variables of the right type.
        let settable = |r: &str, v: &Value| -> Result<()> {
            let (_, info) = var(r)?;
            if !matches!(info.causality.as_str(), "parameter" | "input") {
                bail!(loaded.err(
                    r,
                    format!("\"{r}\" has causality {} and cannot be set", info.causality)
                ));
            }
            match (info.ty, v) {
                (VarType::Boolean, Value::Bool(_)) | (VarType::Real, Value::Number(_)) => Ok(()),
                (VarType::Integer, Value::Number(x)) if x.fract() == 0.0 => Ok(()),
                _ => bail!(loaded.err(
                    r,
                    format!("type mismatch: \"{r}\" is {}, the file gives {v}", info.ty)
                )),
            }
        };
        for (r, v) in exp
            .start_values
            .iter()
            .chain(exp.events.iter().flat_map(|e| e.set.iter()))
            .chain(exp.cases.iter().flat_map(|c| c.set.iter()))
        {
            settable(r, v)?;
        }
        for (r, vs) in &exp.sweep {
            for v in vs {
                settable(r, v)?;
            }
        }
        let mut recs = vec![Batch::default(); names.len()];
        let mut recs_rest = vec![Batch::default(); names.len()];
        let mut rec_from_conn = Vec::new();
        for (j, r) in exp.record.iter().enumerate() {
            let (k, info) = var(r)?;
            recs[k].push(info.ty, info.vr, j);
            match exp.connections.iter().position(|c| c.from == *r) {
                Some(slot) => rec_from_conn.push((j, slot)),
                None => recs_rest[k].push(info.ty, info.vr, j),
            }
        }
        let order_idx = stepping_order(&graph);
        let imports = import_all(&infos)?;
        let permute =
            |v: Vec<Batch>| -> Vec<Batch> { order_idx.iter().map(|&k| v[k].clone()).collect() };
        let scratch_len = outs
            .iter()
            .chain(&ins)
            .chain(&recs)
            .map(Batch::len)
            .max()
            .unwrap_or(0);
        // The connection buffer numbered by source: each instance's outputs consecutive.
        let (mut outs, mut ins) = (permute(outs), permute(ins));
        let new = renumber(&outs, exp.connections.len());
        for b in outs.iter_mut().chain(ins.iter_mut()) {
            b.map_slots(&new);
        }
        for (_, slot) in &mut rec_from_conn {
            *slot = new[*slot];
        }
        Ok(Self {
            scratch_len,
            order: order_idx.iter().map(|&k| names[k].clone()).collect(),
            infos: order_idx.iter().map(|&k| infos[k].clone()).collect(),
            imports: {
                let mut slots: Vec<Option<Import>> = imports.into_iter().map(Some).collect();
                order_idx.iter().filter_map(|&k| slots[k].take()).collect()
            },
            outs,
            ins,
            recs: permute(recs),
            recs_rest: permute(recs_rest),
            rec_from_conn,
            n_conn: exp.connections.len(),
            record_names: exp.record.clone(),
            loaded,
        })
    }

    /// Every run of the experiment: cases (or one unnamed case) times the sweep's cartesian
    /// product ([`super::super::Experiment::points`]).
    pub fn points(&self) -> Vec<(String, BTreeMap<String, Value>)> {
        self.loaded.exp.points()
    }
}

/// The instance index and the variable of the reference `r` ("instance.variable") among the
/// instances `names` with their FMUs `infos`: an error naming the line of the file for a
/// malformed reference, an unknown instance or variable, or a String variable.
pub(in crate::master) fn resolve(
    loaded: &Loaded,
    names: &[String],
    infos: &[FmuInfo],
    r: &str,
) -> Result<(usize, VarInfo)> {
    let (i, v) =
        split(r).ok_or_else(|| loaded.err(r, format!("\"{r}\" is not instance.variable")))?;
    let k = names
        .iter()
        .position(|m| m == i)
        .ok_or_else(|| loaded.err(r, format!("unknown FMU instance \"{i}\"")))?;
    let info = infos[k].vars.get(v).cloned().ok_or_else(|| {
        loaded.err(
            r,
            format!(
                "FMU {} (instance \"{i}\") has no variable \"{v}\"",
                infos[k].model_identifier
            ),
        )
    })?;
    if info.ty == VarType::String {
        bail!(loaded.err(
            r,
            format!("\"{r}\" is a String variable; only Real, Integer and Boolean are supported")
        ));
    }
    Ok((k, info))
}

/// Gauss-Seidel order of the instances (indices into declaration order): Kahn's algorithm on the
/// connection graph (`graph[k]`: the instances fed by `k`); when a cycle blocks it (feedback
/// loops), the earliest-declared remaining instance goes next.
fn stepping_order(graph: &[Vec<usize>]) -> Vec<usize> {
    let n = graph.len();
    let mut indeg = vec![0usize; n];
    for outs in graph {
        for &d in outs {
            indeg[d] += 1;
        }
    }
    let mut done = vec![false; n];
    let mut order = Vec::new();
    while order.len() < n {
        let next = (0..n)
            .find(|&k| !done[k] && indeg[k] == 0)
            .or_else(|| (0..n).find(|&k| !done[k]));
        let Some(k) = next else { break };
        done[k] = true;
        order.push(k);
        for &d in &graph[k] {
            indeg[d] = indeg[d].saturating_sub(1);
        }
    }
    order
}

/// Import every FMU and load its binary once, so that a missing or broken binary or a refused
/// GUID / instantiationToken is reported before anything runs.
fn import_all(infos: &[FmuInfo]) -> Result<Vec<Import>> {
    infos.iter().map(Import::open).collect()
}
