//! Fixed communication steps: [`Prepared::run`] and the timed [`Prepared::run_profiled`].

use super::super::experiment::Value;
use super::batch::Scratch;
use super::probe::{NoProbe, Probe, Profile};
use super::rows::{Rows, RunResult};
use super::{Prepared, Step};
use anyhow::{bail, Result};
use std::collections::BTreeMap;
use std::time::Duration;

impl Prepared {
    /// Run once with extra start values `point` (applied after the file's start values): fixed
    /// steps, or error-controlled steps with rollback when the file asks for `variable_step`.
    pub fn run(&self, point: &BTreeMap<String, Value>) -> Result<RunResult> {
        if let Some(vs) = self.loaded.exp.variable_step {
            return self.run_variable(point, vs);
        }
        self.run_fixed(point, &mut NoProbe)
    }

    /// [`Prepared::run`] (fixed steps only) with the wall time of the FMI calls of the stepping
    /// loop measured per instance (for `hill bench`): every call, or with `all_calls` false only
    /// the `fmi2DoStep` calls (fewer timer reads in the loop). The results are those of `run`.
    pub fn run_profiled(
        &self,
        point: &BTreeMap<String, Value>,
        all_calls: bool,
    ) -> Result<(RunResult, Profile)> {
        if self.loaded.exp.variable_step.is_some() {
            bail!("run_profiled times fixed-step runs only");
        }
        let n = self.order.len();
        let zero = vec![Duration::ZERO; n];
        let mut p = Profile {
            names: self.order.clone(),
            set: zero.clone(),
            step: zero.clone(),
            get: zero.clone(),
            record: zero,
            steps: vec![0; n],
            sets: vec![0; n],
            gets: vec![0; n],
            records: vec![0; n],
            all_calls,
        };
        let r = self.run_fixed(point, &mut p)?;
        Ok((r, p))
    }

    fn run_fixed(
        &self,
        point: &BTreeMap<String, Value>,
        probe: &mut impl Probe,
    ) -> Result<RunResult> {
        let exp = &self.loaded.exp;
        let (t0, h) = (exp.start, exp.step);
        let n_steps = ((exp.stop - t0) / h - 1e-9).ceil().max(0.0) as usize;
        let tmp = &mut Scratch::new(self.scratch_len);
        let (mut insts, mut conn) = self.start(point, tmp)?;
        let mut times = Vec::with_capacity(n_steps + 1);
        let mut rows = Rows::with_capacity(self.record_names.len(), n_steps + 1);
        let mut rec = vec![0.0; self.record_names.len()];
        times.push(t0);
        self.record_coupled(&mut insts, &conn, &mut rec, &mut rows, t0, tmp, probe)?;
        let mut ended_early = None;
        let mut next_event = 0usize;
        let mut events = exp.events.clone();
        events.sort_by(|a, b| a.time.total_cmp(&b.time));
        for n in 0..n_steps {
            let t = t0 + n as f64 * h;
            self.apply_events(&mut insts, &events, &mut next_event, t, 1e-9 * h)?;
            let h_n = if n + 1 == n_steps { exp.stop - t } else { h };
            match self.macro_step(&mut insts, &mut conn, t, h_n, tmp, probe)? {
                Step::Done => {}
                Step::Terminated(reason) => {
                    // The terminated FMU completed its step; record the values it reached.
                    times.push(t + h_n);
                    self.record(&mut insts, &mut rec, &mut rows, t + h_n, tmp, probe)?;
                    ended_early = Some((t + h_n, reason));
                    break;
                }
                Step::Discarded(reason) => {
                    ended_early = Some((t, reason));
                    break;
                }
            }
            times.push(t + h_n);
            self.record_coupled(&mut insts, &conn, &mut rec, &mut rows, t + h_n, tmp, probe)?;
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
