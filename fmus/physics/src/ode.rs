//! Explicit Runge-Kutta integrators shared by every model.
//!
//! The paper integrated with Simulink's ODE5 (Dormand-Prince, fixed 1 ms steps). [`dopri5_step`]
//! is exactly that scheme; [`integrate_adaptive`] wraps the same tableau with its embedded
//! 4th-order error estimate for error-controlled substeps inside one communication step.
//! All functions work on fixed-size arrays, so no step allocates.

/// Right-hand side `f(t, y, dydt)`.
pub trait Rhs<const N: usize> {
    /// Write dy/dt at (t, y) into `dydt`.
    fn eval(&mut self, t: f64, y: &[f64; N], dydt: &mut [f64; N]);
}

impl<const N: usize, F: FnMut(f64, &[f64; N], &mut [f64; N])> Rhs<N> for F {
    fn eval(&mut self, t: f64, y: &[f64; N], dydt: &mut [f64; N]) {
        self(t, y, dydt)
    }
}

// Dormand-Prince 5(4) tableau (public: the master's monolithic mode steps the same scheme on
// state vectors of any length, `src/master/monolithic/dopri.rs`).
/// The nodes c of the Dormand-Prince 5(4) tableau.
pub const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
/// The coefficients a of the Dormand-Prince 5(4) tableau (row s: stage s).
pub const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order weights (equal to the last row of A: the FSAL property).
pub const B5: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
/// 4th-order embedded weights.
pub const B4: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// One Dormand-Prince step of size `h` from `(t, y)`: `y` becomes the 5th-order solution at `t + h`.
/// Returns the embedded error estimate `y5 - y4` per component.
pub fn dopri5_step<const N: usize>(
    f: &mut impl Rhs<N>,
    t: f64,
    y: &mut [f64; N],
    h: f64,
) -> [f64; N] {
    let mut k = [[0.0; N]; 7];
    let mut tmp = [0.0; N];
    f.eval(t, y, &mut k[0]);
    dopri5_from_k0(f, t, y, h, &mut k, &mut tmp)
}

/// The step of [`dopri5_step`] with the first stage `k[0] = f(t, y)` already in `k`. On return
/// `k` holds all seven stages and `tmp` the argument of the last one (y + h sum A[6][j] k[j],
/// which equals the new `y` up to the sign of zeros: the FSAL point).
fn dopri5_from_k0<const N: usize>(
    f: &mut impl Rhs<N>,
    t: f64,
    y: &mut [f64; N],
    h: f64,
    k: &mut [[f64; N]; 7],
    tmp: &mut [f64; N],
) -> [f64; N] {
    for s in 1..7 {
        for i in 0..N {
            let mut acc = y[i];
            for j in 0..s {
                acc += h * A[s][j] * k[j][i];
            }
            tmp[i] = acc;
        }
        let (done, rest) = k.split_at_mut(s);
        let _ = done;
        f.eval(t + C[s] * h, tmp, &mut rest[0]);
    }
    let mut err = [0.0; N];
    for i in 0..N {
        let mut y5 = y[i];
        let mut e = 0.0;
        for s in 0..7 {
            y5 += h * B5[s] * k[s][i];
            e += h * (B5[s] - B4[s]) * k[s][i];
        }
        y[i] = y5;
        err[i] = e;
    }
    err
}

/// Settings of the error-controlled integration.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tolerance {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Upper bound on substeps per call; exceeding it is reported as an error.
    pub max_steps: usize,
}

impl Default for Tolerance {
    fn default() -> Self {
        Self {
            rtol: 1e-10,
            atol: 1e-12,
            max_steps: 100_000,
        }
    }
}

/// Why an integration did not reach its end time.
#[derive(Debug, Clone, PartialEq)]
pub enum OdeError {
    /// The right-hand side returned a non-finite value at this time.
    NonFinite {
        /// The time.
        t: f64,
    },
    /// More than `max_steps` substeps were needed.
    TooManySteps {
        /// The time reached.
        t: f64,
    },
}

impl std::fmt::Display for OdeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OdeError::NonFinite { t } => write!(f, "non-finite state or derivative at t = {t}"),
            OdeError::TooManySteps { t } => write!(
                f,
                "step-size control needed too many substeps (stopped at t = {t})"
            ),
        }
    }
}

/// Integrate from `t0` to `t1` with error-controlled Dormand-Prince substeps. `h_guess` carries the
/// last accepted substep size between calls (pass `t1 - t0` the first time); it is updated.
/// Every stage of every substep (rejected ones included) evaluates `f`, so a right-hand side
/// with side effects (counting events, recording a failure) sees them all.
pub fn integrate_adaptive<const N: usize>(
    f: &mut impl Rhs<N>,
    t0: f64,
    t1: f64,
    y: &mut [f64; N],
    tol: &Tolerance,
    h_guess: &mut f64,
) -> Result<usize, OdeError> {
    step_controller::<N, false>(f, t0, t1, y, tol, h_guess)
}

/// [`integrate_adaptive`] for a right-hand side that is a pure function of `(t, y)` (no side
/// effects, same result for the same arguments): the same substeps, step sizes and results bit
/// for bit, with fewer evaluations. The first stage of a rejected substep is kept for the retry
/// from the same point, and after an accepted substep the last stage is the next first stage
/// (Dormand-Prince is FSAL) whenever its time and state equal the new point bit for bit.
pub fn integrate_adaptive_pure<const N: usize>(
    f: &mut impl Rhs<N>,
    t0: f64,
    t1: f64,
    y: &mut [f64; N],
    tol: &Tolerance,
    h_guess: &mut f64,
) -> Result<usize, OdeError> {
    step_controller::<N, true>(f, t0, t1, y, tol, h_guess)
}

/// The step-size controller of both integrators: the RMS error norm of the embedded estimate
/// scaled by atol + rtol max(|y|, |y_new|), acceptance at norm <= 1, the new step
/// h 0.9 norm^(-1/5) clamped to [0.2, 5] after an accepted and to [0.1, 0.9] after a rejected
/// substep, h / 10 after a non-finite one. `REUSE`: whether the first stage may be taken from
/// the previous evaluation (the retry of a rejected substep, FSAL after an accepted one); only
/// for pure right-hand sides. The results do not depend on `REUSE`.
fn step_controller<const N: usize, const REUSE: bool>(
    f: &mut impl Rhs<N>,
    t0: f64,
    t1: f64,
    y: &mut [f64; N],
    tol: &Tolerance,
    h_guess: &mut f64,
) -> Result<usize, OdeError> {
    let span = t1 - t0;
    if span <= 0.0 {
        return Ok(0);
    }
    let mut t = t0;
    let mut h = if h_guess.is_finite() && *h_guess > 0.0 {
        h_guess.min(span)
    } else {
        span
    };
    let mut steps = 0usize;
    let mut k = [[0.0; N]; 7];
    let mut tmp = [0.0; N];
    // Whether k[0] = f(t, y) for the current (t, y) (only ever true with REUSE).
    let mut k0_valid = false;
    while t < t1 {
        if steps >= tol.max_steps {
            return Err(OdeError::TooManySteps { t });
        }
        steps += 1;
        let last = t + h >= t1 - 1e-15 * t1.abs().max(1.0);
        let h_try = if last { t1 - t } else { h };
        let mut y_new = *y;
        if !k0_valid {
            f.eval(t, y, &mut k[0]);
            k0_valid = REUSE;
        }
        let err = dopri5_from_k0(f, t, &mut y_new, h_try, &mut k, &mut tmp);
        let mut norm = 0.0f64;
        for i in 0..N {
            let sc = tol.atol + tol.rtol * y[i].abs().max(y_new[i].abs());
            let r = err[i] / sc;
            norm += r * r;
        }
        let norm = (norm / N.max(1) as f64).sqrt();
        if !norm.is_finite() || y_new.iter().any(|v| !v.is_finite()) {
            // Retry smaller; a genuinely non-finite RHS shows up as a collapsing step.
            h = h_try * 0.1;
            if h < 1e-14 * span.max(1e-300) {
                return Err(OdeError::NonFinite { t });
            }
            continue;
        }
        if norm <= 1.0 {
            let t_last_stage = t + C[6] * h_try;
            t = if last { t1 } else { t + h_try };
            *y = y_new;
            if REUSE {
                let same = t_last_stage.to_bits() == t.to_bits()
                    && (0..N).all(|i| tmp[i].to_bits() == y[i].to_bits());
                if same {
                    k[0] = k[6];
                } else {
                    k0_valid = false;
                }
            }
            // The next substep's size; after the last substep of the call it is not used (the
            // loop ends and `h_guess` keeps the last full substep), so it is not computed.
            if !last {
                let fac = if norm == 0.0 {
                    5.0
                } else {
                    (0.9 * libm::pow(norm, -0.2)).clamp(0.2, 5.0)
                };
                h = h_try * fac;
                *h_guess = h;
            }
        } else {
            h = h_try * (0.9 * libm::pow(norm, -0.2)).clamp(0.1, 0.9);
        }
    }
    Ok(steps)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_step_is_fifth_order() {
        // y' = -y, y(0) = 1: the error of one step of size h scales with h^6.
        let mut f = |_t: f64, y: &[f64; 1], d: &mut [f64; 1]| d[0] = -y[0];
        let mut err = |h: f64| {
            let mut y = [1.0];
            dopri5_step(&mut f, 0.0, &mut y, h);
            (y[0] - (-h).exp()).abs()
        };
        let ratio = err(0.1) / err(0.05);
        assert!(
            (ratio.log2() - 6.0).abs() < 0.3,
            "local order {}",
            ratio.log2()
        );
    }

    #[test]
    fn pure_variant_takes_the_same_steps_with_fewer_evaluations() {
        // A stiff-ish, time-dependent problem with rejections: results must be bit-identical.
        let run = |pure: bool| {
            let mut evals = 0usize;
            let mut f = |t: f64, y: &[f64; 2], d: &mut [f64; 2]| {
                evals += 1;
                d[0] = y[1];
                d[1] = -400.0 * y[0] - 2.0 * y[1] + (30.0 * t).sin() + (y[0] / 1e-3).tanh();
            };
            let (mut y, mut h, tol) = ([1.0, 0.0], 1.0, Tolerance::default());
            let mut steps = 0;
            for k in 0..50 {
                let (a, b) = (k as f64 * 0.01, (k + 1) as f64 * 0.01);
                steps += if pure {
                    integrate_adaptive_pure(&mut f, a, b, &mut y, &tol, &mut h)
                } else {
                    integrate_adaptive(&mut f, a, b, &mut y, &tol, &mut h)
                }
                .unwrap_or(0);
            }
            (y.map(f64::to_bits), h.to_bits(), steps, evals)
        };
        let (a, b) = (run(false), run(true));
        assert_eq!((a.0, a.1, a.2), (b.0, b.1, b.2));
        assert!(b.3 < a.3, "evaluations {} vs {}", b.3, a.3);
    }

    #[test]
    fn adaptive_reaches_tolerance() {
        // Harmonic oscillator over 10 periods against the analytic solution.
        let mut f = |_t: f64, y: &[f64; 2], d: &mut [f64; 2]| {
            d[0] = y[1];
            d[1] = -y[0];
        };
        let mut y = [1.0, 0.0];
        let mut h = 1.0;
        let t1 = 20.0 * std::f64::consts::PI;
        integrate_adaptive(&mut f, 0.0, t1, &mut y, &Tolerance::default(), &mut h).ok();
        assert!((y[0] - 1.0).abs() < 1e-8, "{}", y[0]);
        assert!(y[1].abs() < 1e-8, "{}", y[1]);
    }
}
