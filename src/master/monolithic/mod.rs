//! The monolithic mode (`hill run <file> --monolithic`): the FMUs of an experiment file that
//! offer FMI 2.0 Model Exchange are integrated as one coupled ODE by one error-controlled
//! solver, with no communication step between them.
//!
//! - The state is the concatenation of the Model Exchange FMUs' continuous states; the
//!   right-hand side sets every FMU's time and states, sets the inputs fed by the other FMUs
//!   from their outputs at the same (t, x) in an order that respects the outputs' declared
//!   dependencies on the inputs (ModelStructure `<Outputs>`; a loop is refused), and gets
//!   fmi2GetDerivatives. The connections among these FMUs are exact in every stage.
//! - The solver is Dormand-Prince 5(4) with step-size control ([`dopri`]; rtol 1e-10,
//!   atol 1e-12 times each state's nominal by default), restarted at every output point (the
//!   experiment's `step`) and at every event.
//! - State events: after each accepted step the FMUs' event indicators (fmi2GetEventIndicators
//!   at the step's end) are compared with those at its start; a sign change is located by
//!   bisection on the step's dense output to 1e-12 s, the state is set there (past the
//!   crossing), and fmi2EnterEventMode / fmi2NewDiscreteStates (iterated while
//!   newDiscreteStatesNeeded) / fmi2EnterContinuousTimeMode follow. Time events: the earliest
//!   nextEventTime of the FMUs; a step never crosses it, it ends exactly on it. An FMU that
//!   sets terminateSimulation ends the run there, as a terminated co-simulation step ends a
//!   co-simulation run (`RunResult::ended_early`). The file's `events` (scheduled input
//!   changes) are applied at the output point where the co-simulation applies them (before the
//!   step from it): into a Model Exchange FMU in Event Mode (an event iteration follows, as
//!   for the CE's `clamped`), into a sampled FMU directly.
//! - The FMUs named in [`Options::sampled`] (co-simulation only, e.g. the `delay_pid`
//!   controller, whose transport delay has no Model Exchange form) are NOT part of the ODE:
//!   they are stepped with fmi2DoStep at the output points, as the co-simulation master steps
//!   them when they precede the other FMUs in the Gauss-Seidel order (E5: `ctrl` first): at
//!   each point t_n they get the ODE's outputs at t_n and step to t_n + h. Between the points
//!   their outputs reach the ODE as [`Hold::Linear`] (from their value at t_n to their value
//!   at t_n + h, which is what the E5 files' muscle `interpolate_u` and pendulum
//!   `interpolate_inputs` make the co-simulation FMUs do with them) or [`Hold::Constant`]
//!   (the value at t_n + h). With the Jacobi algorithm the values are one point older. So the
//!   controller is sampled at the output points, NOT integrated with an exact delay, and a
//!   monolithic run differs from the co-simulation run of the same file only by the coupling
//!   among the Model Exchange FMUs (and the solvers' tolerances). An FMU that offers no Model
//!   Exchange and is not sampled is an error naming it.
//!
//! [`describe`] reads the Model Exchange parts of the modelDescription, [`dopri`] is the
//! integrator; a run: [`run`] (instances, initialization, output points, sampled FMUs),
//! [`integrate`] (the right-hand side and the integration between points), [`events`] (the
//! event iteration and the mode changes), [`access`] (typed get / set on either kind of
//! instance); [`linearize`] linearizes the coupled ODE at the start through the FMUs'
//! directional derivatives.

mod access;
mod describe;
mod dopri;
mod events;
mod integrate;
mod linearize;
mod run;

pub use linearize::{Linearization, Port, Side};
pub use run::Stats;

use super::experiment::Loaded;
use super::fmi2;
use super::fmu::{FmiVersion, FmuInfo, VarInfo, VarType};
use super::open::{open_fmus, Opened};
use super::sim::resolve;
use super::slave::Import;
use anyhow::{bail, Result};
use describe::MeDesc;
use fmi::fmi2::import::Fmi2Import;
use std::path::Path;

/// How the outputs of a sampled co-simulation FMU reach the ODE between two output points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Hold {
    /// Linear from the value at the interval's start to the value at its end (first-order hold).
    #[default]
    Linear,
    /// The value at the interval's end (Gauss-Seidel) held over the interval.
    Constant,
}

/// Settings of a monolithic run.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Instances stepped as co-simulation at the output points instead of being part of the ODE.
    pub sampled: Vec<String>,
    pub rtol: f64,
    /// Absolute tolerance, per state times its nominal (fmi2GetNominalsOfContinuousStates).
    pub atol: f64,
    pub hold: Hold,
    /// Keep the end time of every accepted step in [`Stats::step_ends`] (for tests).
    pub trace_steps: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            sampled: Vec::new(),
            rtol: 1e-10,
            atol: 1e-12,
            hold: Hold::Linear,
            trace_steps: false,
        }
    }
}

/// One instance: part of the ODE (Model Exchange), or sampled (co-simulation).
enum Kind {
    Me {
        import: Box<Fmi2Import>,
        desc: MeDesc,
        /// Offset of its states in the ODE's state vector.
        offset: usize,
    },
    Cs(Import),
}

/// A resolved connection: (instance index, variable) at both ends.
#[derive(Debug, Clone)]
struct Conn {
    from: (usize, VarInfo),
    to: (usize, VarInfo),
}

/// An experiment resolved for the monolithic mode, ready to run any number of times (each run
/// with its own instances; `&self`, so runs may share it across threads).
pub struct Monolithic {
    pub loaded: Loaded,
    /// Instance names (the file's `order`, then the other instances by name).
    pub names: Vec<String>,
    infos: Vec<FmuInfo>,
    kinds: Vec<Kind>,
    n_x: usize,
    n_z: usize,
    conns: Vec<Conn>,
    /// The connections between Model Exchange FMUs, in the order a right-hand side evaluates
    /// them (each source output after the connections into the inputs it depends on).
    rhs_order: Vec<usize>,
    /// The part of `rhs_order` the derivatives depend on (the other connections, e.g. into an
    /// input no derivative and no connected output depends on, are moved only where the event
    /// indicators or the outputs are read: at the step's end, at points and events).
    rhs_live: Vec<usize>,
    /// Connections from a sampled FMU into a Model Exchange FMU (set from the hold).
    cs_to_me: Vec<usize>,
    records: Vec<(usize, VarInfo)>,
    pub record_names: Vec<String>,
    opts: Options,
}

impl Monolithic {
    /// Open every FMU and resolve the experiment for the monolithic mode. Fails, naming the
    /// instance and its FMU, when an instance not in `opts.sampled` offers no Model Exchange.
    pub fn new(loaded: Loaded, fmu_dir: &Path, opts: Options) -> Result<Self> {
        let exp = &loaded.exp;
        for s in &opts.sampled {
            if !exp.fmus.contains_key(s) {
                bail!("--sampled {s}: the experiment has no instance \"{s}\"");
            }
        }
        let Opened { names, infos } = open_fmus(&loaded, fmu_dir)?;
        let mut kinds = Vec::new();
        let (mut n_x, mut n_z) = (0, 0);
        for (n, info) in names.iter().zip(&infos) {
            let spec = exp.fmus[n].fmu();
            let kind = if opts.sampled.contains(n) {
                Kind::Cs(Import::open(info)?)
            } else {
                if info.version != FmiVersion::V2 {
                    bail!(loaded.err(
                        spec,
                        format!(
                            "instance \"{n}\" is run with FMI {}: the monolithic mode imports \
                             FMI 2.0 Model Exchange only (give its entry \"fmi_version\": \"2.0\", \
                             or --sampled {n})",
                            info.version
                        )
                    ));
                }
                let desc = match describe::describe(info)? {
                    Some(d) => d,
                    None => bail!(loaded.err(
                        spec,
                        format!(
                            "instance \"{n}\": FMU {} ({}) offers no FMI 2.0 Model Exchange, so \
                             the monolithic mode cannot integrate it in the ODE; step it as \
                             co-simulation at the output points with --sampled {n}",
                            info.model_identifier,
                            info.path.display()
                        )
                    )),
                };
                let import = Box::new(fmi2::unpack_me(info)?);
                let offset = n_x;
                n_x += desc.states.len();
                n_z += desc.n_indicators;
                Kind::Me {
                    import,
                    desc,
                    offset,
                }
            };
            kinds.push(kind);
        }
        let var = |r: &str| resolve(&loaded, &names, &infos, r);
        let is_me = |k: usize| matches!(kinds[k], Kind::Me { .. });
        let mut conns = Vec::new();
        for c in &exp.connections {
            let (from, to) = (var(&c.from)?, var(&c.to)?);
            if from.1.causality != "output" || to.1.causality != "input" {
                bail!(loaded.err(
                    &c.to,
                    format!("connection {} -> {}: not output -> input", c.from, c.to)
                ));
            }
            if let (Some(a), Some(b)) = (&from.1.unit, &to.1.unit) {
                if a != b {
                    bail!(loaded.err(
                        &c.to,
                        format!(
                            "unit mismatch: \"{}\" is in {a} but \"{}\" is in {b}",
                            c.from, c.to
                        )
                    ));
                }
            }
            if is_me(to.0) && (from.1.ty != VarType::Real || to.1.ty != VarType::Real) {
                bail!(loaded.err(
                    &c.to,
                    format!(
                        "connection {} -> {}: the monolithic mode moves only Real values into \
                         a Model Exchange FMU",
                        c.from, c.to
                    )
                ));
            }
            conns.push(Conn { from, to });
        }
        let rhs_order = rhs_order(&conns, &kinds, &names)?;
        let rhs_live = live(&rhs_order, &conns, &kinds);
        let cs_to_me = (0..conns.len())
            .filter(|&j| !is_me(conns[j].from.0) && is_me(conns[j].to.0))
            .collect();
        let records = exp
            .record
            .iter()
            .map(|r| var(r))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            names,
            infos,
            kinds,
            n_x,
            n_z,
            conns,
            rhs_order,
            rhs_live,
            cs_to_me,
            records,
            record_names: exp.record.clone(),
            opts,
            loaded,
        })
    }
}

/// The connections of `order` that the derivatives depend on: those into an input some
/// derivative of its FMU depends on, or into an input some output depends on that feeds such a
/// connection (to a fixed point), in the order of `order`.
fn live(order: &[usize], conns: &[Conn], kinds: &[Kind]) -> Vec<usize> {
    let desc = |k: usize| match &kinds[k] {
        Kind::Me { desc, .. } => Some(desc),
        Kind::Cs(_) => None,
    };
    let mut is_live: Vec<bool> = order
        .iter()
        .map(|&j| {
            let to = &conns[j].to;
            desc(to.0).is_some_and(|d| d.derivatives_depend(&to.1.name))
        })
        .collect();
    loop {
        let mut changed = false;
        for b in 0..order.len() {
            if is_live[b] {
                continue;
            }
            let to = &conns[order[b]].to;
            let feeds_live = (0..order.len()).any(|b2| {
                let from = &conns[order[b2]].from;
                is_live[b2]
                    && from.0 == to.0
                    && desc(to.0).is_some_and(|d| d.depends(&from.1.name, &to.1.name))
            });
            if feeds_live {
                is_live[b] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    order
        .iter()
        .zip(is_live)
        .filter_map(|(&j, l)| l.then_some(j))
        .collect()
}

/// The connections between Model Exchange FMUs in evaluation order: connection c2 (source
/// output y of FMU A) comes after every connection c1 into an input of A that y depends on
/// (Kahn's algorithm, ties in file order). A cycle is an algebraic loop, refused by name.
fn rhs_order(conns: &[Conn], kinds: &[Kind], names: &[String]) -> Result<Vec<usize>> {
    let me_desc = |k: usize| match &kinds[k] {
        Kind::Me { desc, .. } => Some(desc),
        Kind::Cs(_) => None,
    };
    let ids: Vec<usize> = (0..conns.len())
        .filter(|&j| me_desc(conns[j].from.0).is_some() && me_desc(conns[j].to.0).is_some())
        .collect();
    // before[b]: the connections that must precede ids[b].
    let before: Vec<Vec<usize>> = ids
        .iter()
        .map(|&j2| {
            let (a, out) = (&conns[j2].from.0, &conns[j2].from.1.name);
            (0..ids.len())
                .filter(|&b1| {
                    let c1 = &conns[ids[b1]];
                    c1.to.0 == *a && me_desc(*a).is_some_and(|d| d.depends(out, &c1.to.1.name))
                })
                .collect()
        })
        .collect();
    let mut done = vec![false; ids.len()];
    let mut order = Vec::new();
    while order.len() < ids.len() {
        let Some(b) = (0..ids.len()).find(|&b| !done[b] && before[b].iter().all(|&p| done[p]))
        else {
            let left: Vec<String> = (0..ids.len())
                .filter(|&b| !done[b])
                .map(|b| {
                    let c = &conns[ids[b]];
                    format!(
                        "{}.{} -> {}.{}",
                        names[c.from.0], c.from.1.name, names[c.to.0], c.to.1.name
                    )
                })
                .collect();
            bail!(
                "algebraic loop among the Model Exchange FMUs (outputs that depend on their \
                 own inputs through the connections): {}",
                left.join(", ")
            );
        };
        done[b] = true;
        order.push(ids[b]);
    }
    Ok(order)
}
