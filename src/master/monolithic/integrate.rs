//! The ODE of a monolithic run: the right-hand side over the Model Exchange FMUs (time, states,
//! inputs in dependency order, fmi2GetDerivatives), their event indicators, and the
//! error-controlled integration of one output interval with its state and time events.

use super::access::{discard_or, fail_to_anyhow, me_err, Fail, Inst};
use super::dopri::Dopri;
use super::events::crossed;
use super::run::Run;
use super::{Hold, Kind};
use anyhow::{bail, Result};
use fmi::fmi2::instance::{Common, ModelExchange};

/// Located state events are bracketed to this width (s).
const EVENT_TOL: f64 = 1e-12;

impl Run<'_> {
    /// The continuous states of every Model Exchange FMU into `y`.
    pub(super) fn states(&mut self, t: f64, y: &mut [f64]) -> Result<()> {
        for (k, kind) in self.m.kinds.iter().enumerate() {
            if let (Kind::Me { desc, offset, .. }, Inst::Me(i)) = (kind, &mut self.insts[k]) {
                i.get_continuous_states(&mut y[*offset..*offset + desc.states.len()])
                    .map_err(|e| me_err(&self.m.names[k], "fmi2GetContinuousStates", t, e))?;
            }
        }
        Ok(())
    }

    /// atol times each state's nominal.
    pub(super) fn atol(&mut self, t: f64) -> Result<Vec<f64>> {
        let mut nominal = vec![1.0; self.m.n_x];
        for (k, kind) in self.m.kinds.iter().enumerate() {
            if let (Kind::Me { desc, offset, .. }, Inst::Me(i)) = (kind, &mut self.insts[k]) {
                i.get_nominals_of_continuous_states(
                    &mut nominal[*offset..*offset + desc.states.len()],
                )
                .map_err(|e| me_err(&self.m.names[k], "fmi2GetNominalsOfContinuousStates", t, e))?;
            }
        }
        Ok(nominal.iter().map(|n| self.m.opts.atol * n.abs()).collect())
    }

    /// The connections among the Model Exchange FMUs, in dependency order (their inputs from
    /// the sampled FMUs set already): all, or (`all` false) those the derivatives depend on.
    pub(super) fn connect_me(&mut self, t: f64, all: bool) -> Result<(), Fail> {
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
    pub(super) fn set_point(&mut self, t: f64, y: &[f64], all: bool) -> Result<(), Fail> {
        for (k, kind) in self.m.kinds.iter().enumerate() {
            if let (Kind::Me { desc, offset, .. }, Inst::Me(i)) = (kind, &mut self.insts[k]) {
                let name = &self.m.names[k];
                i.set_time(t)
                    .map_err(|e| discard_or(e, name, "fmi2SetTime", t))?;
                i.set_continuous_states(&y[*offset..*offset + desc.states.len()])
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
    pub(super) fn rhs(
        &mut self,
        t: f64,
        y: &[f64],
        dy: &mut [f64],
        want_z: bool,
    ) -> Result<(), Fail> {
        self.stats.rhs += 1;
        self.set_point(t, y, want_z)?;
        for (k, kind) in self.m.kinds.iter().enumerate() {
            if let (Kind::Me { desc, offset, .. }, Inst::Me(i)) = (kind, &mut self.insts[k]) {
                i.get_derivatives(&mut dy[*offset..*offset + desc.states.len()])
                    .map_err(|e| discard_or(e, &self.m.names[k], "fmi2GetDerivatives", t))?;
            }
        }
        if want_z {
            self.indicators(t)?;
        }
        Ok(())
    }

    /// The event indicators of every Model Exchange FMU (at the point set last) into `z_new`.
    pub(super) fn indicators(&mut self, t: f64) -> Result<(), Fail> {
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
    pub(super) fn next_time_event(&self) -> f64 {
        self.next_te
            .iter()
            .flatten()
            .fold(f64::INFINITY, |a, &b| a.min(b))
    }

    /// Integrate the ODE from `t` to `t_end` (the hold of the sampled FMUs set): error-controlled
    /// steps, each ending at or before the next time event; state events located inside
    /// accepted steps. Returns the time and reason when an FMU ended the run.
    pub(super) fn interval(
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
}
