//! One monolithic run ([`Monolithic::run`]): the instances, the initialization (as the
//! co-simulation master initializes, then the first event iteration), the right-hand side
//! over the Model Exchange FMUs, the integration between output points with state and time
//! events, and the sampled co-simulation FMUs stepped at the points.

use super::super::experiment::{split, Algorithm, Value};
use super::super::fmu::{VarInfo, VarType};
use super::super::sim::{Rows, RunResult};
use super::super::slave::{FmiError, Slave, StepEnd};
use super::dopri::Dopri;
use super::{Hold, Kind, Monolithic};
use anyhow::{anyhow, bail, Context, Result};
use fmi::fmi2::instance::{Common, InstanceME, ModelExchange};
use fmi::fmi2::Fmi2Error;
use fmi::EventFlags;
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

/// Located state events are bracketed to this width (s).
const EVENT_TOL: f64 = 1e-12;
/// Event iterations at one time instant before the run is refused.
const MAX_ITERATIONS: usize = 100;

enum Inst {
    Me(InstanceME),
    Cs(Slave),
}

/// Why a right-hand side failed: an FMU discarded the state (the step is retried smaller), or
/// an error.
enum Fail {
    Discard,
    Error(anyhow::Error),
}

impl From<anyhow::Error> for Fail {
    fn from(e: anyhow::Error) -> Self {
        Fail::Error(e)
    }
}

fn me_err(name: &str, call: &str, t: f64, e: Fmi2Error) -> anyhow::Error {
    anyhow!("{name}: {call} at t = {t} returned {}", FmiError::V2(e))
}

/// The instances of one run and its buffers.
struct Run<'a> {
    m: &'a Monolithic,
    insts: Vec<Inst>,
    /// One value per connection (the last value moved through it).
    conn: Vec<f64>,
    /// Per entry of `cs_to_me`: the hold's values at the ends of [t_lo, t_hi].
    lo: Vec<f64>,
    hi: Vec<f64>,
    t_lo: f64,
    t_hi: f64,
    /// Per entry of `cs_to_me`: the value at the previous output point (Jacobi).
    prev: Vec<f64>,
    /// Event indicators at the current point and at the end of the last stage.
    z: Vec<f64>,
    z_new: Vec<f64>,
    /// Per instance: its last nextEventTime.
    next_te: Vec<Option<f64>>,
    stats: Stats,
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
    fn start(m: &'a Monolithic, point: &BTreeMap<String, Value>) -> Result<Self> {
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
                    Inst::Me(i)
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

    /// Set `instance.variable` = `v` (a start value).
    fn apply(&mut self, r: &str, v: &Value) -> Result<()> {
        let (i, var) = split(r).ok_or_else(|| anyhow!("bad reference {r}"))?;
        let k = self
            .m
            .names
            .iter()
            .position(|n| n == i)
            .ok_or_else(|| anyhow!("unknown instance {i}"))?;
        let info = self.m.infos[k]
            .vars
            .get(var)
            .ok_or_else(|| anyhow!("no variable {r}"))?
            .clone();
        let x = match (info.ty, v) {
            (VarType::Real | VarType::Integer, Value::Number(x)) => *x,
            (VarType::Boolean, Value::Bool(b)) => f64::from(u8::from(*b)),
            _ => bail!("type mismatch setting {r}"),
        };
        set_var(&mut self.insts[k], &info, x)
            .map_err(|e| anyhow!("{r} = {v} was refused by the FMU ({e})"))
    }

    /// Get the sources of the connections out of instance `k` into the connection buffer.
    fn get_outputs(&mut self, k: usize, t: f64) -> Result<()> {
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
    fn set_inputs(&mut self, k: usize, t: f64) -> Result<()> {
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

    /// The event iteration at `t` (Event Mode): fmi2NewDiscreteStates of every Model Exchange
    /// FMU, with the connections among them re-evaluated before each round, until none needs
    /// another; records each FMU's nextEventTime. Returns the reason when one ends the run.
    fn iterate(&mut self, t: f64) -> Result<Option<String>> {
        for _ in 0..MAX_ITERATIONS {
            self.connect_me(t, true).map_err(fail_to_anyhow)?;
            let mut more = false;
            for (k, inst) in self.insts.iter_mut().enumerate() {
                let Inst::Me(i) = inst else { continue };
                let mut flags = EventFlags::default();
                i.new_discrete_states(&mut flags)
                    .map_err(|e| me_err(&self.m.names[k], "fmi2NewDiscreteStates", t, e))?;
                self.next_te[k] = flags.next_event_time;
                if flags.terminate_simulation {
                    return Ok(Some(format!(
                        "{} terminated the simulation (fmi2NewDiscreteStates: \
                         terminateSimulation = true) at t = {t}",
                        self.m.names[k]
                    )));
                }
                more |= flags.discrete_states_need_update;
            }
            if !more {
                return Ok(None);
            }
        }
        bail!("the event iteration at t = {t} did not settle in {MAX_ITERATIONS} rounds")
    }

    fn continuous_time_mode(&mut self, t: f64) -> Result<()> {
        for (k, inst) in self.insts.iter_mut().enumerate() {
            if let Inst::Me(i) = inst {
                i.enter_continuous_time_mode()
                    .map_err(|e| me_err(&self.m.names[k], "fmi2EnterContinuousTimeMode", t, e))?;
            }
        }
        Ok(())
    }

    /// An event at `t` (the FMUs' time and states set there): Event Mode, the iteration, then
    /// Continuous-Time Mode and the states (which the event may have changed) into `y`.
    fn event(&mut self, t: f64, y: &mut [f64]) -> Result<Option<String>> {
        for (k, inst) in self.insts.iter_mut().enumerate() {
            if let Inst::Me(i) = inst {
                i.enter_event_mode()
                    .map_err(|e| me_err(&self.m.names[k], "fmi2EnterEventMode", t, e))?;
            }
        }
        if let Some(why) = self.iterate(t)? {
            return Ok(Some(why));
        }
        self.continuous_time_mode(t)?;
        self.states(t, y)?;
        Ok(None)
    }

    /// The continuous states of every Model Exchange FMU into `y`.
    fn states(&mut self, t: f64, y: &mut [f64]) -> Result<()> {
        for (k, kind) in self.m.kinds.iter().enumerate() {
            if let (Kind::Me { desc, offset, .. }, Inst::Me(i)) = (kind, &mut self.insts[k]) {
                i.get_continuous_states(&mut y[*offset..*offset + desc.n_states])
                    .map_err(|e| me_err(&self.m.names[k], "fmi2GetContinuousStates", t, e))?;
            }
        }
        Ok(())
    }

    /// atol times each state's nominal.
    fn atol(&mut self, t: f64) -> Result<Vec<f64>> {
        let mut nominal = vec![1.0; self.m.n_x];
        for (k, kind) in self.m.kinds.iter().enumerate() {
            if let (Kind::Me { desc, offset, .. }, Inst::Me(i)) = (kind, &mut self.insts[k]) {
                i.get_nominals_of_continuous_states(&mut nominal[*offset..*offset + desc.n_states])
                    .map_err(|e| {
                        me_err(&self.m.names[k], "fmi2GetNominalsOfContinuousStates", t, e)
                    })?;
            }
        }
        Ok(nominal.iter().map(|n| self.m.opts.atol * n.abs()).collect())
    }

    /// The connections among the Model Exchange FMUs, in dependency order (their inputs from
    /// the sampled FMUs set already): all, or (`all` false) those the derivatives depend on.
    fn connect_me(&mut self, t: f64, all: bool) -> Result<(), Fail> {
        let order = if all {
            &self.m.rhs_order
        } else {
            &self.m.rhs_live
        };
        for &j in order {
            let c = &self.m.conns[j];
            let mut x = [0.0];
            if let Inst::Me(i) = &mut self.insts[c.from.0] {
                i.get_real(&[c.from.1.vr], &mut x)
                    .map_err(|e| discard_or(e, &self.m.names[c.from.0], "fmi2GetReal", t))?;
            }
            self.conn[j] = x[0];
            if let Inst::Me(i) = &mut self.insts[c.to.0] {
                i.set_real(&[c.to.1.vr], &x)
                    .map_err(|e| discard_or(e, &self.m.names[c.to.0], "fmi2SetReal", t))?;
            }
        }
        Ok(())
    }

    /// Set time, states and inputs of every Model Exchange FMU at (t, y) (`all`: every
    /// connection among them, else those the derivatives depend on).
    fn set_point(&mut self, t: f64, y: &[f64], all: bool) -> Result<(), Fail> {
        for (k, kind) in self.m.kinds.iter().enumerate() {
            if let (Kind::Me { desc, offset, .. }, Inst::Me(i)) = (kind, &mut self.insts[k]) {
                let name = &self.m.names[k];
                i.set_time(t)
                    .map_err(|e| discard_or(e, name, "fmi2SetTime", t))?;
                i.set_continuous_states(&y[*offset..*offset + desc.n_states])
                    .map_err(|e| discard_or(e, name, "fmi2SetContinuousStates", t))?;
            }
        }
        let span = self.t_hi - self.t_lo;
        let s = if span > 0.0 {
            (t - self.t_lo) / span
        } else {
            1.0
        };
        for (e, &j) in self.m.cs_to_me.iter().enumerate() {
            let x = match self.m.opts.hold {
                Hold::Linear => self.lo[e] + (self.hi[e] - self.lo[e]) * s,
                Hold::Constant => self.hi[e],
            };
            let c = &self.m.conns[j];
            if let Inst::Me(i) = &mut self.insts[c.to.0] {
                i.set_real(&[c.to.1.vr], &[x])
                    .map_err(|e| discard_or(e, &self.m.names[c.to.0], "fmi2SetReal", t))?;
            }
        }
        self.connect_me(t, all)
    }

    /// The right-hand side f(t, y) into `dy`; with `want_z` also the event indicators into
    /// `z_new` (every connection moved, so that the indicators and outputs are current).
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64], want_z: bool) -> Result<(), Fail> {
        self.stats.rhs += 1;
        self.set_point(t, y, want_z)?;
        for (k, kind) in self.m.kinds.iter().enumerate() {
            if let (Kind::Me { desc, offset, .. }, Inst::Me(i)) = (kind, &mut self.insts[k]) {
                i.get_derivatives(&mut dy[*offset..*offset + desc.n_states])
                    .map_err(|e| discard_or(e, &self.m.names[k], "fmi2GetDerivatives", t))?;
            }
        }
        if want_z {
            self.indicators(t)?;
        }
        Ok(())
    }

    /// The event indicators of every Model Exchange FMU (at the point set last) into `z_new`.
    fn indicators(&mut self, t: f64) -> Result<(), Fail> {
        let mut at = 0;
        for (k, kind) in self.m.kinds.iter().enumerate() {
            if let (Kind::Me { desc, .. }, Inst::Me(i)) = (kind, &mut self.insts[k]) {
                let n = desc.n_indicators;
                if n > 0 {
                    let ok = i
                        .get_event_indicators(&mut self.z_new[at..at + n])
                        .map_err(|e| {
                            discard_or(e, &self.m.names[k], "fmi2GetEventIndicators", t)
                        })?;
                    if !ok {
                        return Err(Fail::Discard);
                    }
                }
                at += n;
            }
        }
        Ok(())
    }

    /// The earliest time event of the FMUs.
    fn next_time_event(&self) -> f64 {
        self.next_te
            .iter()
            .flatten()
            .fold(f64::INFINITY, |a, &b| a.min(b))
    }

    /// Step the sampled FMUs from `t` over `h` (inputs from the connection buffer; Gauss-Seidel
    /// among themselves, or Jacobi), their outputs into the buffer, and the hold of their
    /// values into the ODE over [t, t + h]. Returns the reason when one ended the run.
    fn step_sampled(&mut self, t: f64, h: f64) -> Result<Option<String>> {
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
    fn record(&mut self, rows: &mut Rows, t: f64) -> Result<()> {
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
    fn point(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<()> {
        self.rhs(t, y, dy, true).map_err(fail_to_anyhow)?;
        for (j, c) in self.m.conns.iter().enumerate() {
            if matches!(self.insts[c.from.0], Inst::Me(_)) && !self.m.rhs_order.contains(&j) {
                self.conn[j] = get_var(&mut self.insts[c.from.0], &c.from.1)
                    .map_err(|e| anyhow!("getting {} at t = {t}: {e}", c.from.1.name))?;
            }
        }
        Ok(())
    }

    /// Apply scheduled input changes at the output point `t` (the FMUs at (t, y)): when one
    /// sets a variable of a Model Exchange FMU, in Event Mode with an event iteration after it
    /// (the states, which it may change, back into `y`). Returns the reason when an FMU ended
    /// the run.
    fn scheduled(
        &mut self,
        t: f64,
        events: &[super::super::experiment::Event],
        y: &mut [f64],
    ) -> Result<Option<String>> {
        let m = self.m;
        let into_me = events.iter().flat_map(|e| e.set.keys()).any(|r| {
            split(r)
                .and_then(|(i, _)| m.names.iter().position(|n| n == i))
                .is_some_and(|k| matches!(m.kinds[k], Kind::Me { .. }))
        });
        if into_me {
            for (k, inst) in self.insts.iter_mut().enumerate() {
                if let Inst::Me(i) = inst {
                    i.enter_event_mode()
                        .map_err(|e| me_err(&m.names[k], "fmi2EnterEventMode", t, e))?;
                }
            }
        }
        for e in events {
            for (r, v) in &e.set {
                self.apply(r, v)
                    .with_context(|| format!("event at t = {}", e.time))?;
            }
        }
        if into_me {
            if let Some(why) = self.iterate(t)? {
                return Ok(Some(why));
            }
            self.continuous_time_mode(t)?;
            self.states(t, y)?;
        }
        Ok(None)
    }

    /// The whole run: per output interval the sampled FMUs, then the ODE with its events.
    fn integrate_all(&mut self, t0: f64, h: f64, stop: f64, n_steps: usize) -> Result<RunResult> {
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

    /// Integrate the ODE from `t` to `t_end` (the hold of the sampled FMUs set): error-controlled
    /// steps, each ending at or before the next time event; state events located inside
    /// accepted steps. Returns the time and reason when an FMU ended the run.
    fn interval(
        &mut self,
        dopri: &mut Dopri,
        t: f64,
        t_end: f64,
        y: &mut [f64],
        atol: &[f64],
        h_guess: &mut f64,
    ) -> Result<Option<(f64, String)>> {
        let mut tc = t;
        self.rhs(tc, y, dopri.k0_mut(), true)
            .map_err(fail_to_anyhow)?;
        self.z.copy_from_slice(&self.z_new);
        let rtol = self.m.opts.rtol;
        let mut xm = vec![0.0; y.len()];
        let mut scratch = vec![0.0; y.len()];
        let mut tries = 0usize;
        while tc < t_end {
            tries += 1;
            if tries > 1_000_000 {
                bail!("the monolithic solver needed more than 10^6 steps from t = {t}");
            }
            let te = self.next_time_event();
            if te <= tc {
                // A time event due now (or one an FMU set in the past): handle it here.
                self.stats.time_events.push(tc);
                self.rhs(tc, y, dopri.k0_mut(), true)
                    .map_err(fail_to_anyhow)?;
                if let Some(why) = self.event(tc, y)? {
                    return Ok(Some((tc, why)));
                }
                self.rhs(tc, y, dopri.k0_mut(), true)
                    .map_err(fail_to_anyhow)?;
                self.z.copy_from_slice(&self.z_new);
                continue;
            }
            let target = t_end.min(te);
            let mut hh = h_guess.min(target - tc);
            let clipped = tc + hh >= target - 1e-14 * target.abs().max(1.0);
            let t1 = if clipped {
                hh = target - tc;
                target
            } else {
                tc + hh
            };
            self.stats.steps += 1;
            let res = {
                let this = &mut *self;
                let mut f =
                    |ts: f64, ys: &[f64], dy: &mut [f64], last: bool| this.rhs(ts, ys, dy, last);
                dopri.step(&mut f, tc, t1, y, hh, atol, rtol)
            };
            let err = match res {
                Ok(e) => e,
                Err(Fail::Discard) => {
                    self.stats.rejected += 1;
                    *h_guess = hh * 0.1;
                    if *h_guess < 1e-15 {
                        bail!(
                            "the step size underflowed at t = {tc} (the FMUs discard every state)"
                        );
                    }
                    continue;
                }
                Err(Fail::Error(e)) => return Err(e),
            };
            let factor = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            if err > 1.0 {
                self.stats.rejected += 1;
                *h_guess = hh * factor.min(0.9);
                continue;
            }
            if crossed(&self.z, &self.z_new) {
                // Bisection on the dense output for the earliest sign change.
                let (mut a, mut b) = (0.0, 1.0);
                while (b - a) * hh > EVENT_TOL {
                    let mid = 0.5 * (a + b);
                    dopri.dense(y, hh, mid, &mut xm);
                    self.rhs(tc + mid * hh, &xm, &mut scratch, true)
                        .map_err(fail_to_anyhow)?;
                    if crossed(&self.z, &self.z_new) {
                        b = mid;
                    } else {
                        a = mid;
                    }
                }
                let ts = if b == 1.0 { t1 } else { tc + b * hh };
                dopri.dense(y, hh, b, &mut xm);
                self.rhs(ts, &xm, &mut scratch, true)
                    .map_err(fail_to_anyhow)?;
                y.copy_from_slice(&xm);
                self.stats.state_events.push(ts);
                if self.m.opts.trace_steps {
                    self.stats.step_ends.push(ts);
                }
                if let Some(why) = self.event(ts, y)? {
                    return Ok(Some((ts, why)));
                }
                tc = ts;
                self.rhs(tc, y, dopri.k0_mut(), true)
                    .map_err(fail_to_anyhow)?;
                self.z.copy_from_slice(&self.z_new);
                continue;
            }
            let asked = self.completed_step(t1)?;
            tc = t1;
            y.copy_from_slice(&dopri.y_new);
            self.z.copy_from_slice(&self.z_new);
            dopri.fsal();
            if self.m.opts.trace_steps {
                self.stats.step_ends.push(tc);
            }
            *h_guess = if clipped {
                h_guess.max(hh * factor)
            } else {
                hh * factor
            };
            if let Some(why) = asked.terminate {
                return Ok(Some((tc, why)));
            }
            if tc == te || asked.enter_event_mode {
                if tc == te {
                    self.stats.time_events.push(tc);
                }
                // The FMUs are at the step's end already (its last stage).
                if let Some(why) = self.event(tc, y)? {
                    return Ok(Some((tc, why)));
                }
                self.rhs(tc, y, dopri.k0_mut(), true)
                    .map_err(fail_to_anyhow)?;
                self.z.copy_from_slice(&self.z_new);
            }
        }
        Ok(None)
    }

    /// fmi2CompletedIntegratorStep of every Model Exchange FMU after an accepted step: whether
    /// one asks for Event Mode, or ends the run.
    fn completed_step(&mut self, t: f64) -> Result<Asked> {
        let mut asked = Asked::default();
        for (k, inst) in self.insts.iter_mut().enumerate() {
            if let Inst::Me(i) = inst {
                let (mut enter, mut term) = (false, false);
                i.completed_integrator_step(true, &mut enter, &mut term)
                    .map_err(|e| me_err(&self.m.names[k], "fmi2CompletedIntegratorStep", t, e))?;
                asked.enter_event_mode |= enter;
                if term && asked.terminate.is_none() {
                    asked.terminate = Some(format!(
                        "{} terminated the simulation (fmi2CompletedIntegratorStep: \
                         terminateSimulation = true) at t = {t}",
                        self.m.names[k]
                    ));
                }
            }
        }
        Ok(asked)
    }
}

/// What fmi2CompletedIntegratorStep asked for.
#[derive(Default)]
struct Asked {
    enter_event_mode: bool,
    terminate: Option<String>,
}

/// Whether an event indicator changed sign from `z0` to `z1` (from non-zero to zero counts).
fn crossed(z0: &[f64], z1: &[f64]) -> bool {
    z0.iter()
        .zip(z1)
        .any(|(&a, &b)| (a > 0.0 && b <= 0.0) || (a < 0.0 && b >= 0.0))
}

fn discard_or(e: Fmi2Error, name: &str, call: &str, t: f64) -> Fail {
    match e {
        Fmi2Error::Discard => Fail::Discard,
        e => Fail::Error(me_err(name, call, t, e)),
    }
}

fn fail_to_anyhow(f: Fail) -> anyhow::Error {
    match f {
        Fail::Discard => anyhow!("an FMU discarded the state at an output point or event"),
        Fail::Error(e) => e,
    }
}

/// A value of either kind of instance, as f64 (Booleans 0 / 1).
fn get_var(inst: &mut Inst, v: &VarInfo) -> std::result::Result<f64, FmiError> {
    match inst {
        Inst::Me(i) => {
            let vr = [v.vr];
            match v.ty {
                VarType::Real => {
                    let mut x = [0.0];
                    i.get_real(&vr, &mut x).map_err(FmiError::V2)?;
                    Ok(x[0])
                }
                VarType::Integer => {
                    let mut x = [0];
                    i.get_integer(&vr, &mut x).map_err(FmiError::V2)?;
                    Ok(f64::from(x[0]))
                }
                _ => {
                    let mut x = [0];
                    i.get_boolean(&vr, &mut x).map_err(FmiError::V2)?;
                    Ok(f64::from(x[0]))
                }
            }
        }
        Inst::Cs(s) => {
            let vr = [v.vr];
            match v.ty {
                VarType::Real => {
                    let mut x = [0.0];
                    s.get_real(&vr, &mut x)?;
                    Ok(x[0])
                }
                VarType::Integer => {
                    let mut x = [0];
                    s.get_integer(&vr, &mut x)?;
                    Ok(f64::from(x[0]))
                }
                _ => {
                    let mut x = [0];
                    s.get_boolean(&vr, &mut x)?;
                    Ok(f64::from(x[0]))
                }
            }
        }
    }
}

/// Set a value of either kind of instance from f64 (Integers truncated, Booleans non-zero).
fn set_var(inst: &mut Inst, v: &VarInfo, x: f64) -> std::result::Result<(), FmiError> {
    let vr = [v.vr];
    match (inst, v.ty) {
        (Inst::Me(i), VarType::Real) => i.set_real(&vr, &[x]).map(|_| ()).map_err(FmiError::V2),
        (Inst::Me(i), VarType::Integer) => i
            .set_integer(&vr, &[x as i32])
            .map(|_| ())
            .map_err(FmiError::V2),
        (Inst::Me(i), _) => i
            .set_boolean(&vr, &[i32::from(x != 0.0)])
            .map(|_| ())
            .map_err(FmiError::V2),
        (Inst::Cs(s), VarType::Real) => s.set_real(&vr, &[x]),
        (Inst::Cs(s), VarType::Integer) => s.set_integer(&vr, &[x as i32]),
        (Inst::Cs(s), _) => s.set_boolean(&vr, &[i32::from(x != 0.0)]),
    }
}
