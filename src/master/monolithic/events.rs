//! The events of a monolithic run: the event iteration (fmi2NewDiscreteStates) in Event Mode,
//! the mode changes, the file's scheduled input changes, and what fmi2CompletedIntegratorStep
//! asks for.

use super::super::experiment::{split, Event};
use super::access::{fail_to_anyhow, me_err, Inst};
use super::run::Run;
use super::Kind;
use anyhow::{bail, Context, Result};
use fmi::fmi2::instance::ModelExchange;
use fmi::EventFlags;

/// Event iterations at one time instant before the run is refused.
const MAX_ITERATIONS: usize = 100;

impl Run<'_> {
    /// The event iteration at `t` (Event Mode): fmi2NewDiscreteStates of every Model Exchange
    /// FMU, with the connections among them re-evaluated before each round, until none needs
    /// another; records each FMU's nextEventTime. Returns the reason when one ends the run.
    pub(super) fn iterate(&mut self, t: f64) -> Result<Option<String>> {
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

    pub(super) fn continuous_time_mode(&mut self, t: f64) -> Result<()> {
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
    pub(super) fn event(&mut self, t: f64, y: &mut [f64]) -> Result<Option<String>> {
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

    /// Apply scheduled input changes at the output point `t` (the FMUs at (t, y)): when one
    /// sets a variable of a Model Exchange FMU, in Event Mode with an event iteration after it
    /// (the states, which it may change, back into `y`). Returns the reason when an FMU ended
    /// the run.
    pub(super) fn scheduled(
        &mut self,
        t: f64,
        events: &[Event],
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

    /// fmi2CompletedIntegratorStep of every Model Exchange FMU after an accepted step: whether
    /// one asks for Event Mode, or ends the run.
    pub(super) fn completed_step(&mut self, t: f64) -> Result<Asked> {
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
pub(super) struct Asked {
    pub(super) enter_event_mode: bool,
    pub(super) terminate: Option<String>,
}

/// Whether an event indicator changed sign from `z0` to `z1` (from non-zero to zero counts).
pub(super) fn crossed(z0: &[f64], z1: &[f64]) -> bool {
    z0.iter()
        .zip(z1)
        .any(|(&a, &b)| (a > 0.0 && b <= 0.0) || (a < 0.0 && b >= 0.0))
}
