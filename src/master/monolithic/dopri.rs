//! The Dormand-Prince 5(4) step of the monolithic mode on a state vector of any length, with
//! its embedded error estimate and its 4th-order continuous extension (Hairer, Norsett and
//! Wanner, Solving ODEs I, section II.6, the dense output of DOPRI5), used to locate state
//! events inside an accepted step. The tableau is `hill_physics::ode`'s, the one the models'
//! integrators use.

// The loops index the tableau and the stages by stage and component, as the formulas do.
#![allow(clippy::needless_range_loop)]

use hill_physics::ode::{A, B4, B5, C};

/// The coefficients of the continuous extension.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// The stages of one step and its result.
pub(super) struct Dopri {
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    /// The 5th-order solution at the end of the last step.
    pub y_new: Vec<f64>,
}

impl Dopri {
    pub fn new(n: usize) -> Self {
        Self {
            k: std::array::from_fn(|_| vec![0.0; n]),
            tmp: vec![0.0; n],
            y_new: vec![0.0; n],
        }
    }

    /// The first stage f(t, y): to be filled before [`Dopri::step`].
    pub fn k0_mut(&mut self) -> &mut [f64] {
        &mut self.k[0]
    }

    /// One step of size `h` from `(t, y)` with `k0` = f(t, y) already set: the stages, the
    /// solution [`Dopri::y_new`], and the RMS norm of the error estimate scaled by
    /// atol_i + rtol max(|y_i|, |y_new,i|) (accept at <= 1). `f(t, y, dy, last)`: `last` is
    /// the evaluation at the step's end (the FSAL stage, at y_new). The stages at the step's end
    /// (c = 1) are evaluated at `t1` (= t + h, given exactly so that a step clipped to an event
    /// time ends on it bit for bit).
    #[allow(clippy::too_many_arguments)]
    pub fn step<Er>(
        &mut self,
        f: &mut impl FnMut(f64, &[f64], &mut [f64], bool) -> Result<(), Er>,
        t: f64,
        t1: f64,
        y: &[f64],
        h: f64,
        atol: &[f64],
        rtol: f64,
    ) -> Result<f64, Er> {
        let n = y.len();
        for s in 1..7 {
            for i in 0..n {
                let mut acc = y[i];
                for j in 0..s {
                    acc += h * A[s][j] * self.k[j][i];
                }
                self.tmp[i] = acc;
            }
            if s == 6 {
                self.y_new.copy_from_slice(&self.tmp);
            }
            let (done, rest) = self.k.split_at_mut(s);
            let _ = done;
            let ts = if s >= 5 { t1 } else { t + C[s] * h };
            f(ts, &self.tmp, &mut rest[0], s == 6)?;
        }
        let mut sum = 0.0;
        for i in 0..n {
            let mut e = 0.0;
            for s in 0..7 {
                e += h * (B5[s] - B4[s]) * self.k[s][i];
            }
            let sc = atol[i] + rtol * y[i].abs().max(self.y_new[i].abs());
            sum += (e / sc) * (e / sc);
        }
        Ok(if n == 0 { 0.0 } else { (sum / n as f64).sqrt() })
    }

    /// The state at `t + theta h` inside the last step from `y` (0 <= theta <= 1), before
    /// [`Dopri::fsal`].
    pub fn dense(&self, y: &[f64], h: f64, theta: f64, out: &mut [f64]) {
        let t1 = 1.0 - theta;
        for (i, o) in out.iter_mut().enumerate() {
            let ydiff = self.y_new[i] - y[i];
            let bspl = h * self.k[0][i] - ydiff;
            let r4 = ydiff - h * self.k[6][i] - bspl;
            let mut r5 = 0.0;
            for s in 0..7 {
                r5 += D[s] * self.k[s][i];
            }
            r5 *= h;
            *o = y[i] + theta * (ydiff + t1 * (bspl + theta * (r4 + t1 * r5)));
        }
    }

    /// After an accepted step: its last stage is the first of the next (FSAL).
    pub fn fsal(&mut self) {
        let (first, rest) = self.k.split_at_mut(6);
        first[0].copy_from_slice(&rest[0]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = y: one step of 0.1 is 5th-order accurate; the dense output is 4th-order accurate
    /// inside the step and exact at both ends.
    #[test]
    fn exponential_step_and_dense_output() {
        let mut d = Dopri::new(1);
        let mut f = |_t: f64, y: &[f64], dy: &mut [f64], _l: bool| -> Result<(), ()> {
            dy[0] = y[0];
            Ok(())
        };
        let y = [1.0];
        d.k0_mut()[0] = 1.0;
        let h = 0.1;
        let err = d.step(&mut f, 0.0, h, &y, h, &[1e-12], 1e-10);
        assert!(matches!(err, Ok(e) if e > 0.0));
        assert!((d.y_new[0] - h.exp()).abs() < 1e-9);
        let mut out = [0.0];
        for theta in [0.0, 0.25, 0.5, 0.9, 1.0] {
            d.dense(&y, h, theta, &mut out);
            assert!(
                (out[0] - (theta * h).exp()).abs() < 1e-8,
                "{theta}: {}",
                out[0]
            );
        }
        d.dense(&y, h, 1.0, &mut out);
        assert!((out[0] - d.y_new[0]).abs() < 1e-15);
    }
}
