//! The default experiment of an FMU, run in-process through its [`FmuModel`] (the code the FMU's
//! fmi2DoStep calls): start values, the DefaultExperiment's stop time and step size from t = 0,
//! no input set; what `fmpy.simulate_fmu(path)` with no other argument shows. Its trace is the
//! figure of the FMU's documentation.

use crate::core::log::NullLog;
use crate::core::model::{FmuModel, ModelError, StepOutcome};
use crate::core::vars::{Causality, Kind, Values};

/// The traces of a default experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct DefaultRun {
    /// Communication points, from 0 to the stop time (or to the step at which the model ended
    /// the simulation, e.g. a toppled pendulum).
    pub time: Vec<f64>,
    /// (name, values at `time`) of each output of [`FmuModel::DOC_OUTPUTS`].
    pub outputs: Vec<(String, Vec<f64>)>,
    /// The message of a model that ended the simulation, if it did.
    pub terminated: Option<String>,
}

/// The Real variables to trace: `DOC_OUTPUTS`, or the first four Real outputs; with their
/// positions in [`Values::real`] (table order within the type).
fn traced<M: FmuModel>() -> Result<Vec<(&'static str, usize)>, String> {
    let reals = M::VARIABLES
        .iter()
        .filter(|d| matches!(d.kind, Kind::Real { .. }))
        .enumerate();
    if M::DOC_OUTPUTS.is_empty() {
        return Ok(reals
            .filter(|(_, d)| d.causality == Causality::Output)
            .take(4)
            .map(|(k, d)| (d.name, k))
            .collect());
    }
    M::DOC_OUTPUTS
        .iter()
        .map(|&name| {
            reals
                .clone()
                .find(|(_, d)| d.name == name)
                .map(|(k, d)| (d.name, k))
                .ok_or_else(|| format!("DOC_OUTPUTS names {name}, which is no Real variable"))
        })
        .collect()
}

fn message(e: ModelError) -> String {
    match e {
        ModelError::Error(s) | ModelError::Discard(s) => s,
    }
}

/// Run the default experiment of `M`.
pub fn run<M: FmuModel>() -> Result<DefaultRun, String> {
    let traced = traced::<M>()?;
    let mut v = Values::start(M::VARIABLES);
    let mut m = M::new();
    let mut log = NullLog;
    let (stop, h) = (M::DEFAULT_STOP_TIME, M::DEFAULT_STEP_SIZE);
    m.initialize(&mut v, 0.0, &mut log)
        .map_err(|e| format!("initialization failed: {}", message(e)))?;
    let mut time = vec![0.0];
    let mut outputs: Vec<(String, Vec<f64>)> = traced
        .iter()
        .map(|&(name, k)| (name.to_string(), vec![v.real[k]]))
        .collect();
    let mut terminated = None;
    let n = (stop / h).round() as usize;
    for k in 0..n {
        let t = k as f64 * h;
        let outcome = m
            .do_step(&mut v, t, h, &mut log)
            .map_err(|e| format!("the step from t = {t} s failed: {}", message(e)))?;
        time.push((k + 1) as f64 * h);
        for ((_, y), &(_, slot)) in outputs.iter_mut().zip(&traced) {
            y.push(v.real[slot]);
        }
        if let StepOutcome::Terminate(why) = outcome {
            terminated = Some(why);
            break;
        }
    }
    Ok(DefaultRun {
        time,
        outputs,
        terminated,
    })
}
