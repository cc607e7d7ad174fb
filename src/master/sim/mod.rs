//! The co-simulation: instances, resolved connections, Jacobi or Gauss-Seidel stepping.
//!
//! Everything is resolved once before the first step: value references, types, units and
//! causalities are checked; per instance the values to get and to set are grouped into one batch
//! per type, so each communication step moves all coupled values with one get and one set call
//! per instance and type, and allocates nothing (the traces go into one flat buffer reserved for
//! the whole run). [`Prepared::run`] takes `&self`: one `Prepared` can run points on several
//! threads at once, each run with its own instances.
//!
//! - [`batch`]: the per-instance, per-type batches of values moved in one FMI call;
//! - [`rows`]: the recorded traces ([`Rows`], [`RunResult`]);
//! - [`probe`]: the timing of the FMI calls for `hill bench` ([`Profile`]);
//! - [`prepare`]: [`Prepared::new`] (checks, stepping order, import) and [`Prepared::points`];
//! - [`step`]: initialization, one communication step, events, recording;
//! - [`fixed`] and [`variable`]: fixed steps, and error-controlled steps with rollback.

mod batch;
mod fixed;
mod prepare;
pub(super) use prepare::resolve;
mod probe;
mod rows;
mod step;
mod variable;

pub use probe::Profile;
pub use rows::{Rows, RowsIter, RunResult};

use super::experiment::Loaded;
use super::fmu::FmuInfo;
use super::slave::{FmiError, Import};
use anyhow::anyhow;
use batch::Batch;

/// An experiment resolved against its FMUs, ready to run any number of times.
pub struct Prepared {
    pub loaded: Loaded,
    /// Instance names in stepping order (Gauss-Seidel: connection-graph order).
    pub order: Vec<String>,
    infos: Vec<FmuInfo>,
    imports: Vec<Import>,
    /// Per instance: the outputs feeding connections (into the connection buffer).
    outs: Vec<Batch>,
    /// Per instance: the inputs fed by connections (from the connection buffer).
    ins: Vec<Batch>,
    n_conn: usize,
    /// Per instance: the recorded variables (into the record buffer).
    recs: Vec<Batch>,
    /// Recorded variables that are connection sources: (record index, connection slot). After a
    /// completed communication step their values are in the connection buffer already.
    rec_from_conn: Vec<(usize, usize)>,
    /// Per instance: the other recorded variables (got from the FMU).
    recs_rest: Vec<Batch>,
    pub record_names: Vec<String>,
    /// Length of the longest batch (the conversion buffers of a run).
    scratch_len: usize,
}

/// The FMI status an FMU returned, by its FMI name (`fmi2Error`, `fmi3Discard`, ...).
fn status_name(e: &FmiError) -> String {
    e.to_string()
}

fn status_msg(inst: &str, what: &str, t: f64, e: &FmiError) -> anyhow::Error {
    anyhow!("{inst}: {what} at t = {t} returned {}", status_name(e))
}

/// How one communication step ended.
enum Step {
    Done,
    /// An FMU ended the simulation after completing its step.
    Terminated(String),
    /// An FMU could not complete its step.
    Discarded(String),
}
