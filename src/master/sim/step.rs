//! The communication machinery both stepping modes share: start values and events, the
//! initialization with the coupled values propagated, one communication step of every FMU
//! (Jacobi or Gauss-Seidel), and the recording of a row.

use super::super::experiment::{split, Algorithm, Event, Value};
use super::super::fmu::{FmiVersion, VarType};
use super::super::slave::{Slave, StepEnd};
use super::batch::{Batch, Scratch};
use super::probe::{Call, Probe};
use super::rows::Rows;
use super::{status_msg, status_name, Prepared, Step};
use anyhow::{anyhow, bail, Context, Result};
use std::collections::BTreeMap;

impl Prepared {
    pub(super) fn set_value(&self, inst: &mut Slave, k: usize, var: &str, v: &Value) -> Result<()> {
        let info = self.infos[k]
            .vars
            .get(var)
            .ok_or_else(|| anyhow!("no variable {var}"))?;
        let r = match (info.ty, v) {
            (VarType::Real, Value::Number(x)) => inst.set_real(&[info.vr], &[*x]),
            (VarType::Integer, Value::Number(x)) => inst.set_integer(&[info.vr], &[*x as i32]),
            (VarType::Boolean, Value::Bool(b)) => inst.set_boolean(&[info.vr], &[i32::from(*b)]),
            _ => bail!("type mismatch setting {var}"),
        };
        r.map_err(|e| {
            anyhow!(
                "{}.{var} = {v} was refused by the FMU ({})",
                self.order[k],
                status_name(&e)
            )
        })
    }

    pub(super) fn apply(&self, insts: &mut [Slave], set: &BTreeMap<String, Value>) -> Result<()> {
        for (r, v) in set {
            let (i, var) = split(r).ok_or_else(|| anyhow!("bad reference {r}"))?;
            let k = self
                .order
                .iter()
                .position(|n| n == i)
                .ok_or_else(|| anyhow!("unknown instance {i}"))?;
            self.set_value(&mut insts[k], k, var, v)?;
        }
        Ok(())
    }

    /// Instantiate every FMU, apply the start values and `point`, and initialize with the coupled
    /// values propagated; returns the instances and the connection buffer at the start time.
    pub(super) fn start(
        &self,
        point: &BTreeMap<String, Value>,
        tmp: &mut Scratch,
    ) -> Result<(Vec<Slave>, Vec<f64>)> {
        let exp = &self.loaded.exp;
        let (t0, stop) = (exp.start, exp.stop);
        let mut insts = Vec::with_capacity(self.order.len());
        for (k, imp) in self.imports.iter().enumerate() {
            let inst = imp.instantiate(&self.order[k]).map_err(|e| {
                anyhow!(
                    "instantiating {} ({}): {e}",
                    self.order[k],
                    self.infos[k].path.display()
                )
            })?;
            insts.push(inst);
        }
        for (k, inst) in insts.iter_mut().enumerate() {
            inst.enter_initialization(t0, stop)
                .map_err(|(call, e)| status_msg(&self.order[k], &call, t0, &e))?;
        }
        self.apply(&mut insts, &exp.start_values)
            .context("start values")?;
        self.apply(&mut insts, point)
            .context("case / sweep values")?;
        let mut conn = vec![0.0; self.n_conn];
        // Propagate the coupled values during initialization: first every output as the start
        // values give it, then once more in stepping order with the inputs set from it.
        for (k, inst) in insts.iter_mut().enumerate() {
            self.outs[k]
                .get(inst, &mut conn, tmp)
                .map_err(|e| status_msg(&self.order[k], "getting outputs", t0, &e))?;
        }
        for (k, inst) in insts.iter_mut().enumerate() {
            self.ins[k]
                .set(inst, &conn, tmp)
                .map_err(|e| status_msg(&self.order[k], "setting inputs", t0, &e))?;
            self.outs[k]
                .get(inst, &mut conn, tmp)
                .map_err(|e| status_msg(&self.order[k], "getting outputs", t0, &e))?;
        }
        for (k, inst) in insts.iter_mut().enumerate() {
            self.ins[k]
                .set(inst, &conn, tmp)
                .map_err(|e| status_msg(&self.order[k], "setting inputs", t0, &e))?;
        }
        for (k, inst) in insts.iter_mut().enumerate() {
            inst.exit_initialization().map_err(|e| {
                status_msg(&self.order[k], &e.call("ExitInitializationMode"), t0, &e)
            })?;
        }
        for (k, inst) in insts.iter_mut().enumerate() {
            self.outs[k]
                .get(inst, &mut conn, tmp)
                .map_err(|e| status_msg(&self.order[k], "getting outputs", t0, &e))?;
        }
        Ok((insts, conn))
    }

    /// One communication step of every FMU from `t` to `t + h` (Jacobi or Gauss-Seidel).
    pub(super) fn macro_step(
        &self,
        insts: &mut [Slave],
        conn: &mut [f64],
        t: f64,
        h: f64,
        tmp: &mut Scratch,
        probe: &mut impl Probe,
    ) -> Result<Step> {
        let jacobi = self.loaded.exp.algorithm == Algorithm::Jacobi;
        if jacobi {
            for (k, inst) in insts.iter_mut().enumerate() {
                let p0 = probe.start(Call::Set);
                self.ins[k]
                    .set(inst, conn, tmp)
                    .map_err(|e| status_msg(&self.order[k], "setting inputs", t, &e))?;
                probe.stop(k, Call::Set, p0);
            }
        }
        for (k, inst) in insts.iter_mut().enumerate() {
            if !jacobi {
                let p0 = probe.start(Call::Set);
                self.ins[k]
                    .set(inst, conn, tmp)
                    .map_err(|e| status_msg(&self.order[k], "setting inputs", t, &e))?;
                probe.stop(k, Call::Set, p0);
            }
            let p0 = probe.start(Call::Step);
            let stepped = inst.do_step(t, h, true);
            probe.stop(k, Call::Step, p0);
            let v = inst.version();
            match stepped {
                Ok(StepEnd::Done) => {}
                Ok(StepEnd::Terminated) => {
                    return Ok(Step::Terminated(match v {
                        FmiVersion::V2 => format!(
                            "{} terminated the simulation (fmi2Discard, fmi2Terminated = true)",
                            self.order[k]
                        ),
                        FmiVersion::V3 => format!(
                            "{} terminated the simulation (fmi3DoStep: terminateSimulation = true)",
                            self.order[k]
                        ),
                    }));
                }
                Ok(StepEnd::Discarded) => {
                    return Ok(Step::Discarded(format!(
                        "{} discarded the step from t = {t} ({}Discard)",
                        self.order[k],
                        v.prefix()
                    )));
                }
                Err(e) => return Err(status_msg(&self.order[k], &e.call("DoStep"), t, &e)),
            }
            if !jacobi {
                let p0 = probe.start(Call::Get);
                self.outs[k]
                    .get(inst, conn, tmp)
                    .map_err(|e| status_msg(&self.order[k], "getting outputs", t + h, &e))?;
                probe.stop(k, Call::Get, p0);
            }
        }
        if jacobi {
            for (k, inst) in insts.iter_mut().enumerate() {
                let p0 = probe.start(Call::Get);
                self.outs[k]
                    .get(inst, conn, tmp)
                    .map_err(|e| status_msg(&self.order[k], "getting outputs", t + h, &e))?;
                probe.stop(k, Call::Get, p0);
            }
        }
        Ok(Step::Done)
    }

    /// [`Prepared::record`] after a completed communication step (or the initialization), when
    /// every coupled output is current in `conn`: the recorded coupled outputs come from there
    /// (the same values a get would return), only the others are got from the FMUs.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn record_coupled(
        &self,
        insts: &mut [Slave],
        conn: &[f64],
        rec: &mut [f64],
        rows: &mut Rows,
        t: f64,
        tmp: &mut Scratch,
        probe: &mut impl Probe,
    ) -> Result<()> {
        for &(j, slot) in &self.rec_from_conn {
            rec[j] = conn[slot];
        }
        Self::record_with(&self.recs_rest, insts, rec, rows, t, tmp, probe)
    }

    /// Get the recorded variables into `rec` and append them to `rows`.
    pub(super) fn record(
        &self,
        insts: &mut [Slave],
        rec: &mut [f64],
        rows: &mut Rows,
        t: f64,
        tmp: &mut Scratch,
        probe: &mut impl Probe,
    ) -> Result<()> {
        Self::record_with(&self.recs, insts, rec, rows, t, tmp, probe)
    }

    /// Get the variables of `batches` (one per FMU) into `rec` and append `rec` to `rows`.
    fn record_with(
        batches: &[Batch],
        insts: &mut [Slave],
        rec: &mut [f64],
        rows: &mut Rows,
        t: f64,
        tmp: &mut Scratch,
        probe: &mut impl Probe,
    ) -> Result<()> {
        for (k, (inst, batch)) in insts.iter_mut().zip(batches).enumerate() {
            let p0 = probe.start(Call::Record);
            batch
                .get(inst, rec, tmp)
                .map_err(|e| anyhow!("recording at t = {t}: {}", status_name(&e)))?;
            probe.stop(k, Call::Record, p0);
        }
        rows.push(rec);
        Ok(())
    }

    /// Apply the events due at `t` (those with time <= t within a tolerance).
    pub(super) fn apply_events(
        &self,
        insts: &mut [Slave],
        events: &[Event],
        next: &mut usize,
        t: f64,
        tol: f64,
    ) -> Result<()> {
        while *next < events.len() && events[*next].time <= t + tol {
            self.apply(insts, &events[*next].set)
                .with_context(|| format!("event at t = {}", events[*next].time))?;
            *next += 1;
        }
        Ok(())
    }
}
