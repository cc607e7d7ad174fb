//! Error-controlled communication steps with rollback (`variable_step` in the experiment file).

use super::super::experiment::{Value, VariableStep};
use super::super::slave::{Slave, State};
use super::batch::Scratch;
use super::probe::NoProbe;
use super::rows::{Rows, RunResult};
use super::{status_msg, Prepared, Step};
use anyhow::Result;
use std::collections::BTreeMap;

impl Prepared {
    /// Error-controlled communication steps with rollback (step doubling): from every accepted
    /// point the FMU states are saved (fmi2GetFMUstate / fmi3GetFMUState), one step of size H and, from the restored
    /// states, two steps of H/2 are taken; the largest difference of the coupled values, scaled
    /// by `tolerance` (max(1, |value|)), decides. Accepted: the two half steps stand and H grows;
    /// rejected: the states are restored and H shrinks (never below `min_step`, at which a step is
    /// accepted with a logged warning). Steps end exactly on event times and the stop time.
    pub(super) fn run_variable(
        &self,
        point: &BTreeMap<String, Value>,
        vs: VariableStep,
    ) -> Result<RunResult> {
        let exp = &self.loaded.exp;
        let tmp = &mut Scratch::new(self.scratch_len);
        let (mut insts, mut conn) = self.start(point, tmp)?;
        let mut saved = Vec::with_capacity(insts.len());
        for (k, inst) in insts.iter_mut().enumerate() {
            saved.push(inst.get_state().map_err(|e| {
                status_msg(
                    &self.order[k],
                    &format!(
                        "{} (variable steps need canGetAndSetFMUstate)",
                        e.call("GetFMUstate")
                    ),
                    exp.start,
                    &e,
                )
            })?);
        }
        let mut rec = vec![0.0; self.record_names.len()];
        let mut times = vec![exp.start];
        let mut rows = Rows::with_capacity(self.record_names.len(), 1024);
        self.record(
            &mut insts,
            &mut rec,
            &mut rows,
            exp.start,
            tmp,
            &mut NoProbe,
        )?;
        let mut events = exp.events.clone();
        events.sort_by(|a, b| a.time.total_cmp(&b.time));
        let mut next_event = 0usize;
        let (mut t, mut h) = (exp.start, exp.step.clamp(vs.min_step, vs.max_step));
        let mut ended_early = None;
        let mut full = conn.clone();
        let restore =
            |insts: &mut [Slave], saved: &[State], order: &[String], t: f64| -> Result<()> {
                for (k, inst) in insts.iter_mut().enumerate() {
                    inst.set_state(&saved[k])
                        .map_err(|e| status_msg(&order[k], &e.call("SetFMUstate"), t, &e))?;
                }
                Ok(())
            };
        let tiny = 1e-12 * (exp.stop - exp.start).abs().max(1.0);
        while t < exp.stop - tiny {
            self.apply_events(&mut insts, &events, &mut next_event, t, tiny)?;
            // Save the states at t (after the events), and the coupled values.
            for (k, inst) in insts.iter_mut().enumerate() {
                inst.update_state(&saved[k])
                    .map_err(|e| status_msg(&self.order[k], &e.call("GetFMUstate"), t, &e))?;
            }
            let conn_t = conn.clone();
            let next_stop = events
                .get(next_event)
                .map_or(exp.stop, |e| e.time.min(exp.stop));
            let mut h_try = h.min(next_stop - t);
            loop {
                full.copy_from_slice(&conn_t);
                let one = self.macro_step(&mut insts, &mut full, t, h_try, tmp, &mut NoProbe)?;
                restore(&mut insts, &saved, &self.order, t)?;
                conn.copy_from_slice(&conn_t);
                let first =
                    self.macro_step(&mut insts, &mut conn, t, 0.5 * h_try, tmp, &mut NoProbe)?;
                let second = if matches!(first, Step::Done) {
                    self.macro_step(
                        &mut insts,
                        &mut conn,
                        t + 0.5 * h_try,
                        0.5 * h_try,
                        tmp,
                        &mut NoProbe,
                    )?
                } else {
                    first
                };
                let err = full
                    .iter()
                    .zip(&conn)
                    .map(|(a, b)| (a - b).abs() / (vs.tolerance * b.abs().max(1.0)))
                    .fold(0.0, f64::max);
                let ended = !matches!(one, Step::Done) || !matches!(second, Step::Done);
                if err <= 1.0 || h_try <= vs.min_step * (1.0 + 1e-12) || ended {
                    if err > 1.0 && !ended {
                        log::warn!("variable step: error {err:.3} x tolerance at the minimal step {h_try} s, t = {t} s; accepted");
                    }
                    match second {
                        Step::Done => {
                            t += h_try;
                            times.push(t);
                            self.record(&mut insts, &mut rec, &mut rows, t, tmp, &mut NoProbe)?;
                        }
                        Step::Terminated(reason) => {
                            times.push(t + h_try);
                            self.record(
                                &mut insts,
                                &mut rec,
                                &mut rows,
                                t + h_try,
                                tmp,
                                &mut NoProbe,
                            )?;
                            ended_early = Some((t + h_try, reason));
                        }
                        Step::Discarded(reason) => ended_early = Some((t, reason)),
                    }
                    // First-order coupling: the local error estimate grows like h^2.
                    let grow = if err > 0.0 {
                        (0.9 / err.sqrt()).clamp(0.2, 2.0)
                    } else {
                        2.0
                    };
                    h = (h_try * grow).clamp(vs.min_step, vs.max_step);
                    break;
                }
                restore(&mut insts, &saved, &self.order, t)?;
                conn.copy_from_slice(&conn_t);
                h_try = (h_try * (0.9 / err.sqrt()).clamp(0.1, 0.9)).max(vs.min_step);
            }
            if ended_early.is_some() {
                break;
            }
        }
        for inst in insts.iter_mut() {
            let _ = inst.terminate();
        }
        Ok(RunResult {
            names: self.record_names.clone(),
            times,
            rows,
            ended_early,
        })
    }
}
