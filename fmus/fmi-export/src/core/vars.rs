//! The variable table: the one source of truth for an FMU's variables. The modelDescription.xml,
//! the start/reset values and the set-time checks are all derived from it.

use serde::{Deserialize, Serialize};

/// The causality of a variable (FMI 2.0, section 2.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// A parameter: set before initialization (or, tunable, between steps).
    Parameter,
    /// Computed from the parameters at initialization.
    CalculatedParameter,
    /// An input: set by the importer.
    Input,
    /// An output: computed by the FMU.
    Output,
    /// Neither: internal, shown for inspection.
    Local,
}

/// The variability of a variable (FMI 2.0, section 2.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Fixed after initialization.
    Fixed,
    /// Changes only between steps (or at events).
    Tunable,
    /// Changes only at communication points (or events).
    Discrete,
    /// May change continuously in time.
    Continuous,
}

/// The type of a variable with its start value (for the types that have one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// A Real (FMI 3.0: Float64).
    Real {
        /// The start value.
        start: f64,
        /// The lower bound, if any.
        min: Option<f64>,
        /// The upper bound, if any.
        max: Option<f64>,
    },
    /// An Integer (FMI 3.0: Int32).
    Integer {
        /// The start value.
        start: i32,
        /// The lower bound, if any.
        min: Option<i32>,
        /// The upper bound, if any.
        max: Option<i32>,
    },
    /// A Boolean.
    Boolean {
        /// The start value.
        start: bool,
    },
}

/// One row of the variable table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VarDef {
    /// The variable's name in the modelDescription.
    pub name: &'static str,
    /// Value reference: the row of the variable in the table, 0, 1, 2, ..., so unique across all
    /// types, as FMI 3.0 requires (FMI 2.0 allows it) and the same in both versions'
    /// modelDescriptions ([`numbered`] assigns them, [`check_table`] checks them).
    pub vr: u32,
    /// The position in its type's vector of [`Values`]: per type 0, 1, 2, ... in table order.
    pub index: u32,
    /// The type, start value and range.
    pub kind: Kind,
    /// The causality.
    pub causality: Causality,
    /// The variability.
    pub variability: Variability,
    /// The unit (a name of the UnitDefinitions), if any.
    pub unit: Option<&'static str>,
    /// The display unit, if any.
    pub display_unit: Option<&'static str>,
    /// The description in the modelDescription.
    pub description: &'static str,
    /// For an output: the inputs it depends on directly at a communication point (its direct
    /// feedthrough), by name: the `dependencies` of its `<Unknown>` in the ModelStructure
    /// ([`crate::xml`]). `Some(&[])`: no direct feedthrough (`dependencies=""`); `None`: not
    /// declared, so the XML omits the attribute and importers assume that the output depends on
    /// every input. Set with [`VarDef::depends`] and [`VarDef::depends_linearly`].
    pub depends: Option<&'static [&'static str]>,
    /// The inputs of [`VarDef::depends`]'s kind that enter the output linearly, with a factor made
    /// of fixed parameters only (`dependenciesKind="fixed"`); the others are `"dependent"`.
    pub depends_linearly: &'static [&'static str],
}

impl VarDef {
    /// A Real variable. Parameters are fixed, inputs and outputs continuous.
    pub const fn real(
        name: &'static str,
        causality: Causality,
        unit: &'static str,
        start: f64,
        description: &'static str,
    ) -> Self {
        let variability = match causality {
            Causality::Parameter | Causality::CalculatedParameter => Variability::Fixed,
            _ => Variability::Continuous,
        };
        let unit = if unit.is_empty() { None } else { Some(unit) };
        Self {
            name,
            vr: 0,
            index: 0,
            kind: Kind::Real {
                start,
                min: None,
                max: None,
            },
            causality,
            variability,
            unit,
            display_unit: None,
            description,
            depends: None,
            depends_linearly: &[],
        }
    }

    /// An Integer variable (parameters: fixed; others: discrete).
    pub const fn integer(
        name: &'static str,
        causality: Causality,
        start: i32,
        min: i32,
        max: i32,
        description: &'static str,
    ) -> Self {
        let variability = match causality {
            Causality::Parameter | Causality::CalculatedParameter => Variability::Fixed,
            _ => Variability::Discrete,
        };
        Self {
            name,
            vr: 0,
            index: 0,
            kind: Kind::Integer {
                start,
                min: Some(min),
                max: Some(max),
            },
            causality,
            variability,
            unit: None,
            display_unit: None,
            description,
            depends: None,
            depends_linearly: &[],
        }
    }

    /// A Boolean variable (parameters: fixed; others: discrete).
    pub const fn boolean(
        name: &'static str,
        causality: Causality,
        start: bool,
        description: &'static str,
    ) -> Self {
        let variability = match causality {
            Causality::Parameter | Causality::CalculatedParameter => Variability::Fixed,
            _ => Variability::Discrete,
        };
        Self {
            name,
            vr: 0,
            index: 0,
            kind: Kind::Boolean { start },
            causality,
            variability,
            unit: None,
            display_unit: None,
            description,
            depends: None,
            depends_linearly: &[],
        }
    }

    /// Limit a Real to `[min, max]` (either may be infinite for "no bound").
    pub const fn range(mut self, min: f64, max: f64) -> Self {
        if let Kind::Real { start, .. } = self.kind {
            let min = if min == f64::NEG_INFINITY {
                None
            } else {
                Some(min)
            };
            let max = if max == f64::INFINITY {
                None
            } else {
                Some(max)
            };
            self.kind = Kind::Real { start, min, max };
        }
        self
    }

    /// Make a parameter tunable (settable between steps).
    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// Make a variable discrete.
    pub const fn discrete(mut self) -> Self {
        self.variability = Variability::Discrete;
        self
    }

    /// Give a Real a display unit.
    pub const fn display(mut self, display_unit: &'static str) -> Self {
        self.display_unit = Some(display_unit);
        self
    }

    /// Declare the inputs an output depends on directly (direct feedthrough: a set of one of them
    /// changes the output at the same communication point, before any step), with no particular
    /// structure (`dependenciesKind="dependent"`). `&[]`: no direct feedthrough. What the
    /// ModelStructure makes of it is described at [`crate::structure`].
    pub const fn depends(mut self, inputs: &'static [&'static str]) -> Self {
        self.depends = Some(inputs);
        self
    }

    /// Declare inputs an output depends on directly and linearly, `y = p u + ...` with a factor
    /// `p` that only fixed parameters determine (`dependenciesKind="fixed"`); they add to those of
    /// [`VarDef::depends`].
    pub const fn depends_linearly(mut self, inputs: &'static [&'static str]) -> Self {
        if self.depends.is_none() {
            self.depends = Some(&[]);
        }
        self.depends_linearly = inputs;
        self
    }

    /// The FMI 2.0 `initial` attribute this variable gets in the modelDescription.
    pub fn initial(&self) -> Option<&'static str> {
        match (self.causality, self.variability) {
            (Causality::Parameter, _) => Some("exact"),
            (Causality::Input, _) => None,
            (Causality::CalculatedParameter, _) => Some("calculated"),
            (Causality::Output, _) => Some("calculated"),
            (Causality::Local, Variability::Constant) => Some("exact"),
            (Causality::Local, _) => Some("calculated"),
        }
    }

    /// Whether the XML carries a start value (inputs and parameters must; calculated ones must not).
    pub fn has_start(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input)
            || self.variability == Variability::Constant
    }
}

/// The current values of all variables, one vector per type, indexed by value reference.
#[derive(Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Values {
    /// The Real values, in table order.
    pub real: Vec<f64>,
    /// The Integer values, in table order.
    pub integer: Vec<i32>,
    /// The Boolean values, in table order.
    pub boolean: Vec<bool>,
}

impl Values {
    /// The start values of a table.
    pub fn start(table: &[VarDef]) -> Self {
        let mut v = Values::default();
        for d in table {
            match d.kind {
                Kind::Real { start, .. } => v.real.push(start),
                Kind::Integer { start, .. } => v.integer.push(start),
                Kind::Boolean { start } => v.boolean.push(start),
            }
        }
        v
    }
}

impl Clone for Values {
    fn clone(&self) -> Self {
        Self {
            real: self.real.clone(),
            integer: self.integer.clone(),
            boolean: self.boolean.clone(),
        }
    }

    /// Overwrite with the values of `other` without reallocating.
    fn clone_from(&mut self, other: &Values) {
        self.real.clone_from(&other.real);
        self.integer.clone_from(&other.integer);
        self.boolean.clone_from(&other.boolean);
    }
}

/// Type tags for lookups.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ty {
    /// Real (Float64).
    Real,
    /// Integer (Int32).
    Integer,
    /// Boolean.
    Boolean,
}

impl Kind {
    /// The type tag.
    pub fn ty(&self) -> Ty {
        match self {
            Kind::Real { .. } => Ty::Real,
            Kind::Integer { .. } => Ty::Integer,
            Kind::Boolean { .. } => Ty::Boolean,
        }
    }
}

/// The variable of `table` with value reference `vr`, if it has type `ty`; otherwise why not,
/// for the message (`type_name` names the types as the FMI version does).
pub fn lookup(
    table: &[VarDef],
    vr: u32,
    ty: Ty,
    type_name: fn(Ty) -> &'static str,
) -> Result<&VarDef, String> {
    match table.get(vr as usize) {
        Some(d) if d.kind.ty() == ty => Ok(d),
        Some(d) => Err(format!(
            "value reference {vr} is {}, a {} variable, not a {} one",
            d.name,
            type_name(d.kind.ty()),
            type_name(ty)
        )),
        None => Err(format!(
            "unknown value reference {vr} (the FMU has value references 0 to {})",
            table.len().saturating_sub(1)
        )),
    }
}

/// The table with its value references (the row, 0, 1, 2, ...) and its per-type positions in
/// [`Values`] (per type 0, 1, 2, ... in table order) assigned: what [`crate::variables!`] builds
/// its tables with.
pub const fn numbered<const N: usize>(mut rows: [VarDef; N]) -> [VarDef; N] {
    let mut next = [0u32; 3];
    let mut i = 0;
    while i < N {
        let slot = match rows[i].kind {
            Kind::Real { .. } => 0,
            Kind::Integer { .. } => 1,
            Kind::Boolean { .. } => 2,
        };
        rows[i].vr = i as u32;
        rows[i].index = next[slot];
        next[slot] += 1;
        i += 1;
    }
    rows
}

/// The variable table of a model and one constant per variable, its position in its type's
/// vector of [`Values`] (`v.real[F_CE]`). Each row names the constant and calls a [`VarDef`]
/// constructor without the value reference, which is the row ([`numbered`]; the row is also the
/// order of the XML's variables); the positions are numbered per type in table order.
///
/// ```
/// use fmi_export::{Causality::*, VarDef};
/// fmi_export::variables! {
///     U = real("u", Input, "1", 0.0, "Stimulation").range(0.0, 1.0);
///     Y = real("y", Output, "1", 0.0, "Response");
///     ON = boolean("on", Parameter, true, "Switch");
///     GAIN = real("gain", Parameter, "1", 2.0, "Gain").tunable();
/// }
/// assert_eq!((U, Y, GAIN, ON), (0, 1, 2, 0));
/// assert_eq!(VARIABLES[3].name, "gain");
/// assert_eq!((VARIABLES[3].vr, VARIABLES[3].index), (3, 2));
/// ```
#[macro_export]
macro_rules! variables {
    ($($(#[$attr:meta])* $name:ident = $ctor:ident ( $($arg:tt)* ) $(. $m:ident ( $($marg:tt)* ))* ;)*) => {
        /// The variable table (the single source of truth of the modelDescription.xml).
        const VARIABLES: &[$crate::VarDef] = &$crate::vars::numbered([
            $($crate::VarDef::$ctor($($arg)*) $(.$m($($marg)*))*,)*
        ]);
        /// The row of each variable in [`VARIABLES`].
        #[allow(non_camel_case_types, dead_code, clippy::upper_case_acronyms)]
        enum __VariableRow {
            $($name,)*
        }
        $(
            $(#[$attr])*
            const $name: usize = VARIABLES[__VariableRow::$name as usize].index as usize;
        )*
    };
}

/// Check a table: value references the rows (so unique across types), positions contiguous per
/// type in table order, unique names, start values within their ranges, calculated variables
/// without meaningful start. Returns the problems.
pub fn check_table(table: &[VarDef]) -> Vec<String> {
    let mut problems = Vec::new();
    let mut next = [0u32; 3];
    let mut names = std::collections::HashSet::new();
    for (row, d) in table.iter().enumerate() {
        let slot = match d.kind.ty() {
            Ty::Real => 0,
            Ty::Integer => 1,
            Ty::Boolean => 2,
        };
        if d.vr as usize != row {
            problems.push(format!(
                "{}: value reference {} but {row} (its row) expected",
                d.name, d.vr
            ));
        }
        if d.index != next[slot] {
            problems.push(format!(
                "{}: position {} but {} expected",
                d.name, d.index, next[slot]
            ));
        }
        next[slot] = d.index.wrapping_add(1);
        if !names.insert(d.name) {
            problems.push(format!("{}: duplicate name", d.name));
        }
        match d.kind {
            Kind::Real { start, min, max } => {
                if !start.is_finite() {
                    problems.push(format!("{}: non-finite start {start}", d.name));
                }
                if min.is_some_and(|m| start < m) || max.is_some_and(|m| start > m) {
                    problems.push(format!(
                        "{}: start {start} outside [{min:?}, {max:?}]",
                        d.name
                    ));
                }
            }
            Kind::Integer { start, min, max } => {
                if min.is_some_and(|m| start < m) || max.is_some_and(|m| start > m) {
                    problems.push(format!(
                        "{}: start {start} outside [{min:?}, {max:?}]",
                        d.name
                    ));
                }
            }
            Kind::Boolean { .. } => {}
        }
        if d.causality == Causality::Input && d.variability == Variability::Fixed {
            problems.push(format!("{}: an input cannot be fixed", d.name));
        }
    }
    problems
}
