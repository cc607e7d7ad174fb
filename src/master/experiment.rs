//! Experiment files (JSON): which FMUs (and with which FMI version), start values, connections,
//! step, stop time, recorded variables, scheduled input changes, and parameter sweeps. The same
//! files drive the fmpy scripts.

use super::fmu::FmiVersion;
use anyhow::{anyhow, bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Coupling scheme of the fixed-step master.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// All FMUs step from the outputs at t (inputs of every FMU set before any steps).
    Jacobi,
    /// FMUs step one after another in connection-graph order, each seeing the outputs at t + h of
    /// the FMUs before it.
    #[default]
    GaussSeidel,
}

/// A value in an experiment file: typed by the FMU variable it is given to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Value {
    Bool(bool),
    Number(f64),
}

/// As written in the file: `true`, `1.5`.
impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Bool(b) => write!(f, "{b}"),
            Value::Number(x) => write!(f, "{x}"),
        }
    }
}

/// A set of start values applied together (a named case of a study).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    pub name: String,
    #[serde(default)]
    pub set: BTreeMap<String, Value>,
}

/// Input changes at a given time (applied before the step that starts at or after `time`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Event {
    pub time: f64,
    pub set: BTreeMap<String, Value>,
}

/// An entry of `fmus`: the FMU (a model identifier or a `.fmu` path), as a plain string or as
/// `{"fmu": ..., "fmi_version": "3.0"}`. Without a version the instance uses the default of the
/// run (FMI 2.0, or what `hill --fmi` / `HILL_FMI_VERSION` says).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "an FMU: a model identifier or .fmu path, or {\"fmu\": <identifier or path>, \"fmi_version\": \"2.0\" or \"3.0\"}"
)]
pub enum FmuSpec {
    Fmu(String),
    Entry(FmuEntry),
}

/// The object form of an `fmus` entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuEntry {
    pub fmu: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fmi_version: Option<String>,
}

impl FmuSpec {
    /// The model identifier or `.fmu` path.
    pub fn fmu(&self) -> &str {
        match self {
            Self::Fmu(s) => s,
            Self::Entry(e) => &e.fmu,
        }
    }

    /// The FMI version the entry names, as written.
    pub fn fmi_version(&self) -> Option<&str> {
        match self {
            Self::Fmu(_) => None,
            Self::Entry(e) => e.fmi_version.as_deref(),
        }
    }
}

impl From<&str> for FmuSpec {
    fn from(s: &str) -> Self {
        Self::Fmu(s.to_string())
    }
}

impl From<String> for FmuSpec {
    fn from(s: String) -> Self {
        Self::Fmu(s)
    }
}

/// The model identifier or path.
impl std::fmt::Display for FmuSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.fmu())
    }
}

/// One connection `"instance.variable"` -> `"instance.variable"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Connection {
    pub from: String,
    pub to: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Instance name -> FMU: a model identifier (resolved to `<fmu dir>/<id>.fmu`, for FMI 3.0
    /// `<fmu dir>/fmi3/<id>.fmu`) or a path to a `.fmu` file (relative to the experiment file),
    /// optionally with its FMI version ([`FmuSpec`]).
    pub fmus: BTreeMap<String, FmuSpec>,
    /// Order of the instances for Gauss-Seidel tie-breaks (default: the keys of `fmus` sorted).
    #[serde(default)]
    pub order: Vec<String>,
    #[serde(default)]
    pub start_values: BTreeMap<String, Value>,
    #[serde(default)]
    pub connections: Vec<Connection>,
    #[serde(default)]
    pub algorithm: Algorithm,
    #[serde(default)]
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    /// `"instance.variable"` recorded at every communication point.
    #[serde(default)]
    pub record: Vec<String>,
    #[serde(default)]
    pub events: Vec<Event>,
    /// Named cases, each run separately (e.g. six muscles).
    #[serde(default)]
    pub cases: Vec<Case>,
    /// Cartesian sweep over single variables, run for every case.
    #[serde(default)]
    pub sweep: BTreeMap<String, Vec<Value>>,
    /// Record sweep results at this time (default: the stop time).
    #[serde(default)]
    pub evaluate_at: Option<f64>,
    /// Error-controlled communication steps with rollback through FMU states (`step` is then the
    /// first step). Absent: fixed steps.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variable_step: Option<VariableStep>,
}

impl Experiment {
    /// Every run of the experiment: cases (or one unnamed case) times the sweep's cartesian
    /// product, in this order (the co-simulation's [`super::Prepared::points`] and the monolithic
    /// mode both run these).
    pub fn points(&self) -> Vec<(String, BTreeMap<String, Value>)> {
        let mut points: Vec<(String, BTreeMap<String, Value>)> = if self.cases.is_empty() {
            vec![(String::new(), BTreeMap::new())]
        } else {
            self.cases
                .iter()
                .map(|c| (c.name.clone(), c.set.clone()))
                .collect()
        };
        for (var, values) in &self.sweep {
            let mut next = Vec::new();
            for (name, set) in &points {
                for v in values {
                    let mut s = set.clone();
                    s.insert(var.clone(), v.clone());
                    next.push((name.clone(), s));
                }
            }
            points = next;
        }
        points
    }
}

/// Settings of the variable-step master.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariableStep {
    /// Accepted difference of the coupled values between one step and two half steps, relative to
    /// max(1, |value|).
    pub tolerance: f64,
    pub min_step: f64,
    pub max_step: f64,
}

/// An experiment with where it came from, for error messages.
#[derive(Debug, Clone)]
pub struct Loaded {
    pub exp: Experiment,
    pub path: PathBuf,
    pub text: String,
    /// The FMI version of the instances whose entry names none ([`super::default_fmi_version`]
    /// when the file was loaded).
    pub fmi_default: FmiVersion,
}

impl Loaded {
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading experiment file {}", path.display()))?;
        let exp: Experiment = serde_json::from_str(&text)
            .map_err(|e| anyhow!("{}:{}:{}: {}", path.display(), e.line(), e.column(), e))?;
        let l = Loaded {
            exp,
            path: path.to_path_buf(),
            text,
            fmi_default: super::default_fmi_version()?,
        };
        l.check_basic()?;
        Ok(l)
    }

    /// Line (1-based) of the first occurrence of `"needle"` in the file, for messages.
    pub fn line_of(&self, needle: &str) -> usize {
        let quoted = format!("\"{needle}\"");
        self.text
            .find(&quoted)
            .map(|pos| self.text[..pos].matches('\n').count() + 1)
            .unwrap_or(1)
    }

    /// A located error: `file:line: message`.
    pub fn err(&self, needle: &str, msg: impl std::fmt::Display) -> anyhow::Error {
        anyhow!("{}:{}: {}", self.path.display(), self.line_of(needle), msg)
    }

    fn check_basic(&self) -> Result<()> {
        let e = &self.exp;
        if !(e.step.is_finite() && e.step > 0.0) {
            return Err(self.err("step", format!("step = {} must be finite and > 0", e.step)));
        }
        if !(e.stop.is_finite() && e.stop > e.start) {
            return Err(self.err(
                "stop",
                format!("stop = {} must be finite and > start = {}", e.stop, e.start),
            ));
        }
        if let Some(vs) = e.variable_step {
            if !(vs.tolerance > 0.0
                && vs.min_step > 0.0
                && vs.max_step >= vs.min_step
                && vs.max_step.is_finite())
            {
                return Err(self.err(
                    "variable_step",
                    format!(
                        "variable_step (tolerance {}, min_step {}, max_step {}) needs \
                         tolerance > 0 and 0 < min_step <= max_step",
                        vs.tolerance, vs.min_step, vs.max_step
                    ),
                ));
            }
        }
        if e.fmus.is_empty() {
            return Err(self.err("fmus", "no FMUs"));
        }
        for (inst, spec) in &e.fmus {
            if let Some(v) = spec.fmi_version() {
                if FmiVersion::parse(v).is_none() {
                    return Err(self.err(
                        v,
                        format!(
                            "instance \"{inst}\" (FMU {}): fmi_version \"{v}\" is not an FMI \
                             version this master imports; give \"2.0\" or \"3.0\"",
                            spec.fmu()
                        ),
                    ));
                }
            }
        }
        for name in &e.order {
            if !e.fmus.contains_key(name) {
                return Err(self.err(name, format!("order names an unknown instance \"{name}\"")));
            }
        }
        let all_refs = e
            .start_values
            .keys()
            .chain(e.record.iter())
            .chain(e.connections.iter().flat_map(|c| [&c.from, &c.to]))
            .chain(e.events.iter().flat_map(|ev| ev.set.keys()))
            .chain(e.cases.iter().flat_map(|c| c.set.keys()))
            .chain(e.sweep.keys());
        for r in all_refs {
            let (inst, var) = split(r).ok_or_else(|| {
                self.err(r, format!("\"{r}\" is not of the form instance.variable"))
            })?;
            if !e.fmus.contains_key(inst) {
                return Err(self.err(r, format!("unknown FMU instance \"{inst}\" in \"{r}\"")));
            }
            if var.is_empty() {
                bail!(self.err(r, format!("empty variable name in \"{r}\"")));
            }
        }
        Ok(())
    }

    /// The FMI version of an instance: its entry's, else [`Loaded::fmi_default`].
    pub fn fmi_version(&self, instance: &str) -> FmiVersion {
        self.exp
            .fmus
            .get(instance)
            .and_then(FmuSpec::fmi_version)
            .and_then(FmiVersion::parse)
            .unwrap_or(self.fmi_default)
    }

    /// The FMU file of an instance (a model identifier of an FMI 3.0 instance is looked up in
    /// the `fmi3` subfolder of `fmu_dir`, where `cargo xtask package` writes the FMI 3.0 FMUs).
    pub fn fmu_file(&self, instance: &str, fmu_dir: &Path) -> PathBuf {
        let spec = self.exp.fmus[instance].fmu();
        if spec.ends_with(".fmu") {
            let p = PathBuf::from(spec);
            if p.is_absolute() {
                p
            } else {
                self.path.parent().unwrap_or(Path::new(".")).join(p)
            }
        } else if self.fmi_version(instance) == FmiVersion::V3 {
            fmu_dir.join("fmi3").join(format!("{spec}.fmu"))
        } else {
            fmu_dir.join(format!("{spec}.fmu"))
        }
    }
}

/// Split `"instance.variable"` at the first dot.
pub fn split(r: &str) -> Option<(&str, &str)> {
    r.split_once('.')
}
