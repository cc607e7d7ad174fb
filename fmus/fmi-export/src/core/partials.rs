//! What a model declares of its analytic partial derivatives ([`Partials`],
//! `FmuModel::PARTIALS`): the unknowns (the state derivatives and the Real outputs) with, per
//! unknown, the knowns (the continuous states and the Real inputs) of its structurally non-zero
//! partials. A leaf: the model trait, the ModelStructure writer and the derivative functions
//! ([`crate::core::derivatives`]) read it.

/// A model's analytic partial derivatives: the rows (unknowns) with the knowns of their
/// structurally non-zero entries, and the columns (knowns).
#[derive(Debug, Clone, Copy)]
pub struct Partials {
    /// Per unknown (a state derivative or a Real output, by variable name): the knowns its
    /// partial derivatives may be non-zero by. The row order of [`FmuModel::partials`].
    pub unknowns: &'static [(&'static str, &'static [&'static str])],
    /// The knowns (the continuous states, by the names of their variables, and the Real
    /// inputs). The column order of [`FmuModel::partials`].
    pub knowns: &'static [&'static str],
}

impl Partials {
    /// The row of the unknown `name`.
    pub fn row(&self, name: &str) -> Option<usize> {
        self.unknowns.iter().position(|(n, _)| *n == name)
    }

    /// The column of the known `name`.
    pub fn col(&self, name: &str) -> Option<usize> {
        self.knowns.iter().position(|n| *n == name)
    }

    /// The problems of the declaration: a name twice, a pattern entry that is no known.
    pub fn problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        for (i, (n, deps)) in self.unknowns.iter().enumerate() {
            if self.row(n) != Some(i) {
                p.push(format!("partials: unknown {n} listed twice"));
            }
            for k in *deps {
                if self.col(k).is_none() {
                    p.push(format!("partials: {n} depends on {k}, which is no known"));
                }
            }
        }
        for (j, k) in self.knowns.iter().enumerate() {
            if self.col(k) != Some(j) {
                p.push(format!("partials: known {k} listed twice"));
            }
        }
        p
    }
}
