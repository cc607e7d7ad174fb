//! One monolithic run ([`Monolithic::run`]): the instances, the initialization (as the
//! co-simulation master initializes, then the first event iteration), the output points with
//! the file's scheduled input changes, and the sampled co-simulation FMUs stepped at the points;
//! between the points [`super::integrate`].

use super::super::experiment::{Algorithm, Value};
use super::super::fmu::{VarInfo, VarType};
use super::super::sim::{resolve, Rows, RunResult};
use super::super::slave::{FmiError, StepEnd};
use super::access::{fail_to_anyhow, get_var, me_err, set_var, Inst};
use super::dopri::Dopri;
use super::{Kind, Monolithic};
use anyhow::{anyhow, bail, Context, Result};
use fmi::fmi2::instance::Common;
use std::collections::BTreeMap;

/// Counts of one run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    /// Steps tried, and of them the rejected ones (error too large, or fmi2Discard).
    pub steps: usize,
    pub rejected: usize,
    /// Right-hand side evaluations (event location included).
    pub rhs: usize,
    /// Times of the located state events and of the handled time events.
    pub state_events: Vec<f64>,
    pub time_events: Vec<f64>,
    /// End time of every accepted step (only with [`super::Options::trace_steps`]).
    pub step_ends: Vec<f64>,
}

/// The instances of one run and its buffers.
pub(super) struct Run<'a> {
    pub(super) m: &'a Monolithic,
    pub(super) insts: Vec<Inst>,
    /// One value per connection (the last value moved through it).
    pub(super) conn: Vec<f64>,
    /// Per entry of `cs_to_me`: the hold's values at the ends of [t_lo, t_hi].
    pub(super) lo: Vec<f64>,
    pub(super) hi: Vec<f64>,
    pub(super) t_lo: f64,
    pub(super) t_hi: f64,
    /// Per entry of `cs_to_me`: the value at the previous output point (Jacobi).
    pub(super) prev: Vec<f64>,
    /// Event indicators at the current point and at the end of the last stage.
    pub(super) z: Vec<f64>,
    pub(super) z_new: Vec<f64>,
    /// Per instance: its last nextEventTime.
    pub(super) next_te: Vec<Option<f64>>,
    pub(super) stats: Stats,
}

impl Monolithic {
    /// Run once with extra start values `point` (after the file's start values).
    pub fn run(&self, point: &BTreeMap<String, Value>) -> Result<RunResult> {
        self.run_with_stats(point).map(|r| r.0)
    }

    /// [`Monolithic::run`] with the solver's counts.
    pub fn run_with_stats(&self, point: &BTreeMap<String, Value>) -> Result<(RunResult, Stats)> {
        let exp = &self.loaded.exp;
        let (t0, h, stop) = (exp.start, exp.step, exp.stop);
        let n_steps = ((stop - t0) / h - 1e-9).ceil().max(0.0) as usize;
        let mut r = Run::start(self, point)?;
        let result = r.integrate_all(t0, h, stop, n_steps);
        for inst in &mut r.insts {
            let _ = match inst {
                Inst::Me(i) => i.terminate().map(|_| ()).map_err(FmiError::V2),
                Inst::Cs(s) => s.terminate(),
            };
        }
        Ok((result?, r.stats))
    }
}
impl<'a> Run<'a> {
    /// Instantiate, apply the start values and `point`, initialize with the coupled values
    /// propagated (the co-simulation master's sequence), exit initialization, settle the first
    /// event iteration and enter Continuous-Time Mode.
    pub(super) fn start(m: &'a Monolithic, point: &BTreeMap<String, Value>) -> Result<Self> {
        let exp = &m.loaded.exp;
        let (t0, stop) = (exp.start, exp.stop);
        let mut insts = Vec::new();
        for (k, kind) in m.kinds.iter().enumerate() {
            let name = &m.names[k];
            insts.push(match kind {
                Kind::Me { import, .. } => {
                    let mut i = import
                        .instantiate_me(name, false, false)
                        .map_err(|e| anyhow!("instantiating {name} for Model Exchange: {e}"))?;
                    i.setup_experiment(None, t0, Some(stop))
                        .map_err(|e| me_err(name, "fmi2SetupExperiment", t0, e))?;
                    i.enter_initialization_mode()
                        .map_err(|e| me_err(name, "fmi2EnterInitializationMode", t0, e))?;
                    Inst::Me(Box::new(i))
                }
                Kind::Cs(import) => {
                    let mut s = import
                        .instantiate(name)
                        .map_err(|e| anyhow!("instantiating {name}: {e}"))?;
                    s.enter_initialization(t0, stop)
                        .map_err(|(call, e)| anyhow!("{name}: {call} at t = {t0} returned {e}"))?;
                    Inst::Cs(s)
                }
            });
        }
        let n_cs = m.cs_to_me.len();
        let mut r = Run {
            m,
            insts,
            conn: vec![0.0; m.conns.len()],
            lo: vec![0.0; n_cs],
            hi: vec![0.0; n_cs],
            t_lo: t0,
            t_hi: t0 + exp.step,
            prev: vec![0.0; n_cs],
            z: vec![0.0; m.n_z],
            z_new: vec![0.0; m.n_z],
            next_te: vec![None; m.names.len()],
            stats: Stats::default(),
        };
        for set in [&exp.start_values, point] {
            for (name, v) in set {
                r.apply(name, v).context("start values")?;
            }
        }
        // As the co-simulation master: every output, then per instance its inputs and outputs,
        // then every input once more.
        let n = m.names.len();
        for k in 0..n {
            r.get_outputs(k, t0)?;
        }
        for k in 0..n {
            r.set_inputs(k, t0)?;
            r.get_outputs(k, t0)?;
        }
        for k in 0..n {
            r.set_inputs(k, t0)?;
        }
        for (k, inst) in r.insts.iter_mut().enumerate() {
            let name = &m.names[k];
            match inst {
                Inst::Me(i) => i
                    .exit_initialization_mode()
                    .map(|_| ())
                    .map_err(|e| me_err(name, "fmi2ExitInitializationMode", t0, e))?,
                Inst::Cs(s) => s.exit_initialization().map_err(|e| {
                    anyhow!(
                        "{name}: {} at t = {t0} returned {e}",
                        e.call("ExitInitializationMode")
                    )
                })?,
            }
        }
        if let Some(why) = r.iterate(t0)? {
            bail!("the simulation ended at its initialization: {why}");
        }
        r.continuous_time_mode(t0)?;
        for k in 0..n {
            r.get_outputs(k, t0)?;
        }
        for (e, &j) in m.cs_to_me.iter().enumerate() {
            (r.lo[e], r.hi[e], r.prev[e]) = (r.conn[j], r.conn[j], r.conn[j]);
        }
        Ok(r)
    }

    /// The instance and the variable of the reference `instance.variable` ([`resolve`]).
    pub(super) fn var(&self, r: &str) -> Result<(usize, VarInfo)> {
        resolve(&self.m.loaded, &self.m.names, &self.m.infos, r)
    }

    /// Set `instance.variable` = `v` (a start value).
    pub(super) fn apply(&mut self, r: &str, v: &Value) -> Result<()> {
        let (k, info) = self.var(r)?;
        let x = match (info.ty, v) {
            (VarType::Real | VarType::Integer, Value::Number(x)) => *x,
            (VarType::Boolean, Value::Bool(b)) => f64::from(u8::from(*b)),
            _ => bail!("type mismatch setting {r}"),
        };
        set_var(&mut self.insts[k], &info, x)
            .map_err(|e| anyhow!("{r} = {v} was refused by the FMU ({e})"))
    }

    /// Get the sources of the connections out of instance `k` into the connection buffer.
    pub(super) fn get_outputs(&mut self, k: usize, t: f64) -> Result<()> {
        for (j, c) in self.m.conns.iter().enumerate() {
            if c.from.0 == k {
                self.conn[j] = get_var(&mut self.insts[k], &c.from.1).map_err(|e| {
                    anyhow!(
                        "{}: getting {} at t = {t}: {e}",
                        self.m.names[k],
                        c.from.1.name
                    )
                })?;
            }
        }
        Ok(())
    }

    /// Set the inputs of instance `k` from the connection buffer.
    pub(super) fn set_inputs(&mut self, k: usize, t: f64) -> Result<()> {
        for (j, c) in self.m.conns.iter().enumerate() {
            if c.to.0 == k {
                set_var(&mut self.insts[k], &c.to.1, self.conn[j]).map_err(|e| {
                    anyhow!(
                        "{}: setting {} at t = {t}: {e}",
                        self.m.names[k],
                        c.to.1.name
                    )
                })?;
            }
        }
        Ok(())
    }

    /// Step the sampled FMUs from `t` over `h` (inputs from the connection buffer; Gauss-Seidel
    /// among themselves, or Jacobi), their outputs into the buffer, and the hold of their
    /// values into the ODE over [t, t + h]. Returns the reason when one ended the run.
    pub(super) fn step_sampled(&mut self, t: f64, h: f64) -> Result<Option<String>> {
        let jacobi = self.m.loaded.exp.algorithm == Algorithm::Jacobi;
        let before: Vec<f64> = self.m.cs_to_me.iter().map(|&j| self.conn[j]).collect();
        let cs: Vec<usize> = (0..self.insts.len())
            .filter(|&k| matches!(self.insts[k], Inst::Cs(_)))
            .collect();
        if jacobi {
            for &k in &cs {
                self.set_inputs(k, t)?;
            }
        }
        for &k in &cs {
            if !jacobi {
                self.set_inputs(k, t)?;
            }
            let name = &self.m.names[k];
            if let Inst::Cs(s) = &mut self.insts[k] {
                match s.do_step(t, h, true) {
                    Ok(StepEnd::Done) => {}
                    Ok(StepEnd::Terminated) => {
                        return Ok(Some(format!(
                            "{name} terminated the simulation ({}DoStep: terminated = true)",
                            s.version().prefix()
                        )))
                    }
                    Ok(StepEnd::Discarded) => {
                        bail!("{name} discarded the step from t = {t} (the monolithic mode cannot retry a sampled FMU)")
                    }
                    Err(e) => bail!("{name}: {} at t = {t} returned {e}", e.call("DoStep")),
                }
            }
            if !jacobi {
                self.get_outputs(k, t + h)?;
            }
        }
        if jacobi {
            for &k in &cs {
                self.get_outputs(k, t + h)?;
            }
        }
        for (e, &j) in self.m.cs_to_me.iter().enumerate() {
            (self.lo[e], self.hi[e]) = if jacobi {
                (self.prev[e], before[e])
            } else {
                (before[e], self.conn[j])
            };
            self.prev[e] = before[e];
        }
        (self.t_lo, self.t_hi) = (t, t + h);
        Ok(None)
    }

    /// Get the recorded variables and append them to `rows`.
    pub(super) fn record(&mut self, rows: &mut Rows, t: f64) -> Result<()> {
        let mut rec = Vec::with_capacity(self.m.records.len());
        for (k, info) in &self.m.records {
            rec.push(
                get_var(&mut self.insts[*k], info)
                    .map_err(|e| anyhow!("recording {} at t = {t}: {e}", info.name))?,
            );
        }
        rows.push(&rec);
        Ok(())
    }

    /// Evaluate at an output point (outputs current for recording and for the sampled FMUs).
    pub(super) fn point(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<()> {
        self.rhs(t, y, dy, true).map_err(fail_to_anyhow)?;
        for (j, c) in self.m.conns.iter().enumerate() {
            if matches!(self.insts[c.from.0], Inst::Me(_)) && !self.m.rhs_order.contains(&j) {
                self.conn[j] = get_var(&mut self.insts[c.from.0], &c.from.1)
                    .map_err(|e| anyhow!("getting {} at t = {t}: {e}", c.from.1.name))?;
            }
        }
        Ok(())
    }

    /// The whole run: per output interval the sampled FMUs, then the ODE with its events.
    pub(super) fn integrate_all(
        &mut self,
        t0: f64,
        h: f64,
        stop: f64,
        n_steps: usize,
    ) -> Result<RunResult> {
        let m = self.m;
        let mut y = vec![0.0; m.n_x];
        self.states(t0, &mut y)?;
        let atol = self.atol(t0)?;
        let mut dopri = Dopri::new(m.n_x);
        let mut times = Vec::with_capacity(n_steps + 1);
        let mut rows = Rows::with_capacity(m.records.len(), n_steps + 1);
        let mut scratch = vec![0.0; m.n_x];
        self.point(t0, &y, &mut scratch)?;
        times.push(t0);
        self.record(&mut rows, t0)?;
        let mut ended_early = None;
        let mut h_guess = h;
        let mut events = m.loaded.exp.events.clone();
        events.sort_by(|a, b| a.time.total_cmp(&b.time));
        let mut next_event = 0;
        for n in 0..n_steps {
            let t = t0 + n as f64 * h;
            let t_end = if n + 1 == n_steps {
                stop
            } else {
                t0 + (n + 1) as f64 * h
            };
            // The scheduled input changes due at t (the co-simulation master's tolerance).
            let first = next_event;
            while next_event < events.len() && events[next_event].time <= t + 1e-9 * h {
                next_event += 1;
            }
            if next_event > first {
                if let Some(why) = self.scheduled(t, &events[first..next_event], &mut y)? {
                    ended_early = Some((t, why));
                    break;
                }
                self.point(t, &y, &mut scratch)?;
            }
            if let Some(why) = self.step_sampled(t, t_end - t)? {
                ended_early = Some((t, why));
                break;
            }
            match self.interval(&mut dopri, t, t_end, &mut y, &atol, &mut h_guess)? {
                None => {
                    self.point(t_end, &y, &mut scratch)?;
                    times.push(t_end);
                    self.record(&mut rows, t_end)?;
                }
                Some((te, why)) => {
                    times.push(te);
                    self.record(&mut rows, te)?;
                    ended_early = Some((te, why));
                    break;
                }
            }
        }
        Ok(RunResult {
            names: m.record_names.clone(),
            times,
            rows,
            ended_early,
        })
    }
}
