//! A dense Jacobian of a model's unknowns (its state derivatives and outputs) by its knowns (its
//! continuous states and inputs), labelled with the FMU's variable names: what the models'
//! analytic partials produce and what fmi2GetDirectionalDerivative and
//! fmi3GetDirectionalDerivative / fmi3GetAdjointDerivative contract with a seed.

/// d unknown / d known, row-major: `d[i][j]` = d `rows[i]` / d `cols[j]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Jacobian<const R: usize, const C: usize> {
    /// The unknowns' variable names (derivatives and outputs), one per row.
    pub rows: [&'static str; R],
    /// The knowns' variable names (states and inputs), one per column.
    pub cols: [&'static str; C],
    /// The partial derivatives, row-major.
    pub d: [[f64; C]; R],
}

impl<const R: usize, const C: usize> Jacobian<R, C> {
    /// All zeros.
    pub fn zeros(rows: [&'static str; R], cols: [&'static str; C]) -> Self {
        Self {
            rows,
            cols,
            d: [[0.0; C]; R],
        }
    }

    /// d `row` / d `col` by name (None for an unknown name).
    pub fn get(&self, row: &str, col: &str) -> Option<f64> {
        let i = self.rows.iter().position(|r| *r == row)?;
        let j = self.cols.iter().position(|c| *c == col)?;
        Some(self.d[i][j])
    }

    /// The row of `row` by name, mutable (for the model that fills it).
    pub fn row_mut(&mut self, row: &str) -> Option<&mut [f64; C]> {
        let i = self.rows.iter().position(|r| *r == row)?;
        Some(&mut self.d[i])
    }

    /// The directional derivative J seed (`seed` by the columns, the result by the rows), as
    /// fmi2GetDirectionalDerivative forms it for the unknowns and knowns it is given.
    pub fn forward(&self, seed: &[f64; C]) -> [f64; R] {
        let mut out = [0.0; R];
        for (o, row) in out.iter_mut().zip(&self.d) {
            *o = row.iter().zip(seed).map(|(a, b)| a * b).sum();
        }
        out
    }

    /// The adjoint derivative seed^T J (`seed` by the rows, the result by the columns), as
    /// fmi3GetAdjointDerivative forms it.
    pub fn adjoint(&self, seed: &[f64; R]) -> [f64; C] {
        let mut out = [0.0; C];
        for (row, s) in self.d.iter().zip(seed) {
            for (o, a) in out.iter_mut().zip(row) {
                *o += s * a;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// forward is J s, adjoint is s^T J (the transpose), a zero seed gives zeros; against the
    /// products written out by hand.
    #[test]
    fn forward_and_adjoint_are_j_and_its_transpose() {
        let mut j = Jacobian::zeros(["a", "b"], ["x", "y", "z"]);
        j.d = [[1.0, 2.0, 3.0], [-4.0, 0.5, 0.0]];
        assert_eq!(j.forward(&[1.0, 0.0, 2.0]), [7.0, -4.0]);
        assert_eq!(j.adjoint(&[2.0, 1.0]), [-2.0, 4.5, 6.0]);
        assert_eq!(j.forward(&[0.0; 3]), [0.0; 2]);
        assert_eq!(j.adjoint(&[0.0; 2]), [0.0; 3]);
        assert_eq!(j.get("b", "y"), Some(0.5));
        assert_eq!(j.get("c", "y"), None);
        if let Some(r) = j.row_mut("a") {
            r[0] = 9.0;
        }
        assert_eq!(j.get("a", "x"), Some(9.0));
    }
}
