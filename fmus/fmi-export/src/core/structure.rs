//! The ModelStructure of the modelDescription (FMI 2.0, section 2.2.8): which knowns each output
//! depends on, generated from the variable table's [`VarDef::depends`] declarations.
//!
//! - `<Outputs>`: per output its direct feedthrough at a communication point, i.e. the inputs
//!   whose set changes the output before the next fmi2DoStep (the knowns of a co-simulation
//!   output are the inputs; the states move only in a step). `dependencies=""` says: none, so an
//!   importer may close a loop through the output without an algebraic loop. The kind is
//!   `"fixed"` for the inputs declared with [`VarDef::depends_linearly`] (y = p u + ..., p made of
//!   fixed parameters; a constant factor is a special case of it) and `"dependent"` (no
//!   particular structure) for all others.
//! - `<InitialUnknowns>`: every output and calculated parameter, in table order. Their knowns in
//!   Initialization Mode are the inputs and the parameters (`initial="exact"`). An output depends
//!   on its direct-feedthrough inputs, on [`FmuModel::INITIAL_STATE_INPUTS`] (the inputs from which
//!   `initialize` computes the initial state, e.g. the muscle's equilibrium from `u` and `l_MTC`)
//!   and on every parameter: initialization reads them all, and the list claims no finer
//!   structure than that (a superset is safe; only the inputs matter for loops between FMUs).
//!   FMI 2.0 allows only `"dependent"` and `"constant"` here, so every kind is `"dependent"`.
//!
//! An output without a declaration gets no `dependencies` attribute: FMI's default, "depends on
//! every known".
//!
//! Model Exchange ([`me_outputs`], [`me_derivatives`], [`me_initial_unknowns`], written by both
//! versions): the ModelStructure is shared by both interfaces (FMI 2.0, section 2.2.8). Its knowns are the
//! inputs and, for Model Exchange, the continuous states: for an FMU with Model Exchange every
//! output's `<Outputs>` dependencies therefore name the states as well (all of them, kind
//! `dependent`: a superset is safe), beside the inputs of its direct feedthrough
//! ([`outputs`]); a co-simulation importer looks only at the inputs among them. The
//! derivative variables that are no outputs (`der(...)`, causality local) are `<InitialUnknowns>`
//! too, depending on every input and parameter. A model with analytic partial derivatives
//! ([`FmuModel::PARTIALS`], [`crate::core::derivatives`]) declares their non-zero pattern, and
//! the states among an output's or a derivative's dependencies (and a derivative's Real inputs)
//! are then exactly those of its row: the ModelStructure is the sparsity of the Jacobian that
//! fmi2GetDirectionalDerivative returns. The parameters of a row (the muscle's F_max, l_CE_opt,
//! l_SEE0) are knowns of FMI 3.0's `<Output>` and `<ContinuousStateDerivative>` only (the
//! `parameters` flag of [`me_outputs`] and [`me_derivatives`]); FMI 2.0's knowns there are the
//! states and inputs. Other parameters are listed nowhere outside the InitialUnknowns, as in the
//! Modelica Reference FMUs: the FMUs give no derivatives by them.

use crate::core::model::FmuModel;
use crate::core::vars::{Causality, Kind, VarDef};

/// One `<Unknown>` of the ModelStructure: its 1-based ScalarVariable index and, when declared,
/// its knowns as (1-based index, dependenciesKind), ordered by index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Unknown {
    /// The 1-based index of the variable (FMI 3.0: its value reference + 1).
    pub index: usize,
    /// Its knowns as (1-based index, dependenciesKind); `None`: not declared.
    pub dependencies: Option<Vec<(usize, &'static str)>>,
}

impl Unknown {
    /// The attributes as the XML writes them (with a leading space), or "" when undeclared.
    pub fn attributes(&self) -> String {
        let Some(deps) = &self.dependencies else {
            return String::new();
        };
        let list =
            |f: &dyn Fn(&(usize, &str)) -> String| deps.iter().map(f).collect::<Vec<_>>().join(" ");
        format!(
            r#" dependencies="{}" dependenciesKind="{}""#,
            list(&|d| d.0.to_string()),
            list(&|d| d.1.to_string())
        )
    }
}

/// The 1-based index of the variable `name` in `table`.
fn table_index(table: &[VarDef], name: &str) -> Option<usize> {
    table.iter().position(|d| d.name == name).map(|i| i + 1)
}

/// The declared direct-feedthrough inputs of `d` as (index, kind), ordered by index; `None` when
/// undeclared. Names that are not in the table are left out ([`problems`] reports them).
fn direct(table: &[VarDef], d: &VarDef) -> Option<Vec<(usize, &'static str)>> {
    let dependent = d.depends?.iter().map(|n| (n, "dependent"));
    let linear = d.depends_linearly.iter().map(|n| (n, "fixed"));
    let mut deps: Vec<(usize, &'static str)> = dependent
        .chain(linear)
        .filter_map(|(n, kind)| table_index(table, n).map(|i| (i, kind)))
        .collect();
    deps.sort_unstable();
    deps.dedup_by_key(|d| d.0);
    Some(deps)
}

/// The `<Outputs>` of model `M`.
pub fn outputs<M: FmuModel>() -> Vec<Unknown> {
    let table = M::VARIABLES;
    table
        .iter()
        .enumerate()
        .filter(|(_, d)| d.causality == Causality::Output)
        .map(|(i, d)| Unknown {
            index: i + 1,
            dependencies: direct(table, d),
        })
        .collect()
}

/// The `<InitialUnknowns>` of model `M`.
pub fn initial_unknowns<M: FmuModel>() -> Vec<Unknown> {
    let table = M::VARIABLES;
    let state_inputs: Vec<usize> = M::INITIAL_STATE_INPUTS
        .iter()
        .filter_map(|n| table_index(table, n))
        .collect();
    let parameters = table
        .iter()
        .enumerate()
        .filter(|(_, d)| d.causality == Causality::Parameter)
        .map(|(i, _)| i + 1);
    table
        .iter()
        .enumerate()
        .filter(|(_, d)| {
            matches!(
                d.causality,
                Causality::Output | Causality::CalculatedParameter
            )
        })
        .map(|(i, d)| {
            let knowns = if d.causality == Causality::CalculatedParameter {
                Some(Vec::new())
            } else {
                direct(table, d).map(|v| {
                    let mut k: Vec<usize> = v.into_iter().map(|(i, _)| i).collect();
                    k.extend(&state_inputs);
                    k
                })
            };
            let dependencies = knowns.map(|mut k| {
                k.extend(parameters.clone());
                k.sort_unstable();
                k.dedup();
                k.into_iter().map(|i| (i, "dependent")).collect()
            });
            Unknown {
                index: i + 1,
                dependencies,
            }
        })
        .collect()
}

/// The problems of the declarations of `M`: a declaration on a variable that is no output, a name
/// that is no input of the table, a linear dependency between variables that are not both Real
/// (FMI allows the factor kinds for Real variables only), an input in both lists.
pub fn problems<M: FmuModel>() -> Vec<String> {
    let table = M::VARIABLES;
    let mut p = Vec::new();
    let input = |n: &str| {
        table
            .iter()
            .find(|d| d.name == n && d.causality == Causality::Input)
    };
    for d in table {
        let declared = d.depends.is_some() || !d.depends_linearly.is_empty();
        if declared && d.causality != Causality::Output {
            p.push(format!("{}: dependencies declared on a non-output", d.name));
        }
        let dependent = d.depends.unwrap_or(&[]);
        for n in dependent.iter().chain(d.depends_linearly) {
            if input(n).is_none() {
                p.push(format!("{}: depends on {n}, which is no input", d.name));
            }
        }
        for n in d.depends_linearly {
            if dependent.contains(n) {
                p.push(format!("{}: {n} declared twice", d.name));
            }
            let real = |d: &VarDef| matches!(d.kind, Kind::Real { .. });
            if !real(d) || input(n).is_some_and(|i| !real(i)) {
                p.push(format!(
                    "{}: linear dependency on {n} needs two Real variables",
                    d.name
                ));
            }
        }
    }
    for n in M::INITIAL_STATE_INPUTS {
        if input(n).is_none() {
            p.push(format!("INITIAL_STATE_INPUTS names {n}, which is no input"));
        }
    }
    p
}

/// The 1-based index of the variable `name` of model `M`.
pub fn index_of<M: FmuModel>(name: &str) -> Option<usize> {
    M::VARIABLES
        .iter()
        .position(|d| d.name == name)
        .map(|i| i + 1)
}

/// The 1-based indices of the states, ordered.
fn state_indices<M: FmuModel>() -> Vec<usize> {
    let mut v: Vec<usize> = M::MODEL_EXCHANGE
        .map_or(&[][..], |s| s.states)
        .iter()
        .filter_map(|s| index_of::<M>(s.state))
        .collect();
    v.sort_unstable();
    v
}

/// Merge `extra` (kind `dependent`) into declared dependencies, ordered by index.
fn merged(
    deps: Option<Vec<(usize, &'static str)>>,
    extra: &[usize],
) -> Option<Vec<(usize, &'static str)>> {
    let mut d = deps?;
    for &i in extra {
        if !d.iter().any(|x| x.0 == i) {
            d.push((i, "dependent"));
        }
    }
    d.sort_unstable();
    Some(d)
}

/// The row of the unknown `name` in the model's partial derivatives
/// ([`FmuModel::PARTIALS`]): the knowns its partials may be non-zero by.
fn pattern<M: FmuModel>(name: &str) -> Option<&'static [&'static str]> {
    let p = M::PARTIALS?;
    p.unknowns.iter().find(|u| u.0 == name).map(|u| u.1)
}

/// The states the unknown `name` depends on: those of its row of the partial derivatives
/// ([`pattern`]), or, for a model without them, every state.
fn states_of<M: FmuModel>(name: &str) -> Vec<usize> {
    let all = state_indices::<M>();
    let Some(row) = pattern::<M>(name) else {
        return all;
    };
    let spec = M::MODEL_EXCHANGE.map_or(&[][..], |s| s.states);
    spec.iter()
        .filter(|s| row.contains(&s.state))
        .filter_map(|s| index_of::<M>(s.state))
        .collect()
}

/// The parameters among the knowns of the row of the unknown `name` ([`pattern`]), as 1-based
/// indices: knowns of FMI 3.0's Outputs and ContinuousStateDerivatives.
fn parameters_of<M: FmuModel>(name: &str) -> Vec<usize> {
    pattern::<M>(name)
        .unwrap_or(&[])
        .iter()
        .filter_map(|k| index_of::<M>(k))
        .filter(|&i| M::VARIABLES[i - 1].causality == Causality::Parameter)
        .collect()
}

/// The `<Outputs>`: [`outputs`] with the states added for Model Exchange (those of the output's
/// non-zero partials for a model with [`FmuModel::PARTIALS`], every state otherwise), and with
/// `parameters` (FMI 3.0) the parameters of its row.
pub fn me_outputs<M: FmuModel>(parameters: bool) -> Vec<Unknown> {
    outputs::<M>()
        .into_iter()
        .map(|u| {
            let name = M::VARIABLES[u.index - 1].name;
            let mut extra = states_of::<M>(name);
            if parameters {
                extra.extend(parameters_of::<M>(name));
            }
            Unknown {
                index: u.index,
                dependencies: merged(u.dependencies, &extra),
            }
        })
        .collect()
}

/// The `<Derivatives>`: per state its derivative variable, depending on every state and on the
/// declared [`crate::core::me_spec::MeSpec::derivative_inputs`] (with partial derivatives: those
/// of its row), and with `parameters` (FMI 3.0) on the parameters of its row.
pub fn me_derivatives<M: FmuModel>(parameters: bool) -> Vec<Unknown> {
    let Some(spec) = M::MODEL_EXCHANGE else {
        return Vec::new();
    };
    let mut knowns = state_indices::<M>();
    knowns.extend(
        spec.derivative_inputs
            .iter()
            .filter_map(|n| index_of::<M>(n)),
    );
    knowns.sort_unstable();
    knowns.dedup();
    spec.states
        .iter()
        .filter_map(|s| index_of::<M>(s.derivative).map(|i| (i, s.derivative)))
        .map(|(index, name)| {
            // With partial derivatives: the Real knowns of its row, and its non-Real inputs.
            let mut mine: Vec<usize> = match pattern::<M>(name) {
                Some(row) => knowns
                    .iter()
                    .copied()
                    .filter(|&k| {
                        let d = &M::VARIABLES[k - 1];
                        row.contains(&d.name) || !matches!(d.kind, Kind::Real { .. })
                    })
                    .collect(),
                None => knowns.clone(),
            };
            if parameters {
                mine.extend(parameters_of::<M>(name));
                mine.sort_unstable();
            }
            Unknown {
                index,
                dependencies: Some(mine.iter().map(|&k| (k, "dependent")).collect()),
            }
        })
        .collect()
}

/// The `<InitialUnknowns>`: [`initial_unknowns`] and the derivative variables
/// that are not outputs, ordered by index.
pub fn me_initial_unknowns<M: FmuModel>() -> Vec<Unknown> {
    let mut list = initial_unknowns::<M>();
    let Some(spec) = M::MODEL_EXCHANGE else {
        return list;
    };
    let knowns: Vec<(usize, &'static str)> = M::VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, d)| matches!(d.causality, Causality::Input | Causality::Parameter))
        .map(|(i, _)| (i + 1, "dependent"))
        .collect();
    for s in spec.states {
        let Some(i) = index_of::<M>(s.derivative) else {
            continue;
        };
        if M::VARIABLES[i - 1].causality == Causality::Local && !list.iter().any(|u| u.index == i) {
            list.push(Unknown {
                index: i,
                dependencies: Some(knowns.clone()),
            });
        }
    }
    list.sort_by_key(|u| u.index);
    list
}

/// The problems of the Model Exchange declaration: states and derivatives that are no Real
/// variables of the table, a derivative that is an input or parameter, a nominal <= 0.
pub fn me_problems<M: FmuModel>() -> Vec<String> {
    let Some(spec) = M::MODEL_EXCHANGE else {
        return Vec::new();
    };
    let mut p = Vec::new();
    let real = |n: &str| {
        M::VARIABLES
            .iter()
            .find(|d| d.name == n && matches!(d.kind, Kind::Real { .. }))
    };
    for s in spec.states {
        for n in [s.state, s.derivative] {
            match real(n) {
                None => p.push(format!("Model Exchange: {n} is no Real variable")),
                Some(d) if matches!(d.causality, Causality::Input | Causality::Parameter) => {
                    p.push(format!("Model Exchange: {n} is an input or parameter"))
                }
                _ => {}
            }
        }
        if !(s.nominal > 0.0 && s.nominal.is_finite()) {
            p.push(format!(
                "Model Exchange: nominal of {} must be > 0",
                s.state
            ));
        }
    }
    for z in spec.event_indicators {
        if M::VARIABLES.iter().any(|d| d.name == z.name) || z.name == "time" {
            p.push(format!(
                "Model Exchange: event indicator {} has the name of a variable",
                z.name
            ));
        }
    }
    for n in spec.derivative_inputs {
        if !M::VARIABLES
            .iter()
            .any(|d| d.name == *n && d.causality == Causality::Input)
        {
            p.push(format!("Model Exchange: derivative input {n} is no input"));
        }
    }
    p
}

/// The problems of the partial derivatives ([`FmuModel::PARTIALS`]) against the table: a known
/// that is no state, Real input or Real parameter, a Real input that is no known, a derivative or Real output without a row, an unknown that is
/// neither, an output whose row's inputs differ from its declared direct feedthrough (the Real
/// inputs of [`VarDef::depends`] and [`VarDef::depends_linearly`]), a derivative whose row has an
/// input that is no derivative input.
pub fn partials_problems<M: FmuModel>() -> Vec<String> {
    let Some(parts) = M::PARTIALS else {
        return Vec::new();
    };
    let mut p = parts.problems();
    let spec = M::MODEL_EXCHANGE.map_or(&[][..], |s| s.states);
    let real_input = |n: &str| {
        M::VARIABLES.iter().any(|d| {
            d.name == n && d.causality == Causality::Input && matches!(d.kind, Kind::Real { .. })
        })
    };
    let real_parameter = |n: &str| {
        M::VARIABLES.iter().any(|d| {
            d.name == n
                && d.causality == Causality::Parameter
                && matches!(d.kind, Kind::Real { .. })
        })
    };
    for k in parts.knowns {
        if !spec.iter().any(|s| s.state == *k) && !real_input(k) && !real_parameter(k) {
            p.push(format!(
                "partials: known {k} is no state, Real input or Real parameter"
            ));
        }
    }
    for d in M::VARIABLES {
        if real_input(d.name) && parts.col(d.name).is_none() {
            p.push(format!("partials: Real input {} is no known", d.name));
        }
    }
    let is_derivative = |n: &str| spec.iter().any(|s| s.derivative == n);
    for d in M::VARIABLES {
        let real_output = d.causality == Causality::Output && matches!(d.kind, Kind::Real { .. });
        if (real_output || is_derivative(d.name)) && parts.row(d.name).is_none() {
            p.push(format!("partials: {} has no row", d.name));
        }
        let Some(row) = pattern::<M>(d.name) else {
            continue;
        };
        let inputs = |l: &mut dyn Iterator<Item = &&'static str>| {
            let mut v: Vec<&'static str> = l.copied().filter(|n| real_input(n)).collect();
            v.sort_unstable();
            v
        };
        if d.causality == Causality::Output {
            let declared = inputs(&mut d.depends.unwrap_or(&[]).iter().chain(d.depends_linearly));
            if inputs(&mut row.iter()) != declared {
                p.push(format!(
                    "partials: the inputs of {}'s row differ from its direct feedthrough {declared:?}",
                    d.name
                ));
            }
        } else if is_derivative(d.name) {
            let allowed = M::MODEL_EXCHANGE.map_or(&[][..], |s| s.derivative_inputs);
            if inputs(&mut row.iter()).iter().any(|n| !allowed.contains(n)) {
                p.push(format!(
                    "partials: {}'s row has an input that is no derivative input",
                    d.name
                ));
            }
        } else {
            p.push(format!(
                "partials: {} is neither a derivative nor an output",
                d.name
            ));
        }
    }
    for (n, _) in parts.unknowns {
        if !M::VARIABLES.iter().any(|d| d.name == *n) {
            p.push(format!("partials: unknown {n} is no variable"));
        }
    }
    p.extend(initial_partials_problems::<M>());
    p
}

/// The problems of [`FmuModel::INITIAL_PARTIALS`]: a known that is no Real input or Real
/// parameter (the knowns of Initialization Mode), an unknown that is no Real InitialUnknown.
fn initial_partials_problems<M: FmuModel>() -> Vec<String> {
    let Some(parts) = M::INITIAL_PARTIALS else {
        return Vec::new();
    };
    let mut p = parts.problems();
    let real = |n: &str, ok: &dyn Fn(&VarDef) -> bool| {
        M::VARIABLES
            .iter()
            .any(|d| d.name == n && matches!(d.kind, Kind::Real { .. }) && ok(d))
    };
    for k in parts.knowns {
        if !real(k, &|d| {
            matches!(d.causality, Causality::Input | Causality::Parameter)
        }) {
            p.push(format!(
                "initial partials: known {k} is no Real input or parameter"
            ));
        }
    }
    let initial: Vec<usize> = me_initial_unknowns::<M>().iter().map(|u| u.index).collect();
    for (n, _) in parts.unknowns {
        if !index_of::<M>(n).is_some_and(|i| initial.contains(&i)) || !real(n, &|_| true) {
            p.push(format!(
                "initial partials: unknown {n} is no Real InitialUnknown"
            ));
        }
    }
    p
}
