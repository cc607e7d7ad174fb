//! The exact step of the rig's plant over a sample interval where its equations are linear.
//!
//! Between two samples the motor command is held (zero-order hold), so the plant of
//! [`super`] is y' = f(y) with two nonlinear terms only: the smoothed Coulomb friction
//! f_coulomb tanh(y1' / v_coulomb) and the rope's max(0, l_SE - l_SE0). With v_coulomb = 1 mm/s the
//! friction is the stiff term: near y1' = 0 it changes by its full size over a few mm/s, and an
//! explicit Runge-Kutta scheme needs many substeps per 1 ms sample to resolve it to 1e-10. But
//! wherever |y1'| >= [`V_SAT`] v_coulomb the tanh is +-1 to the last bit of a double, and wherever the
//! rope is taut its force is linear; then the plant is y' = A y + c with constant A and c over the
//! sample, whose solution is exact:
//!
//!   y(t + tau) = e^(tau A) y(t) + (int_0^tau e^(s A) ds) c.
//!
//! [`Cache`] holds the two matrices per regime (held, released with a load mass, released massless)
//! for the quarter sample, computed once (matrix exponential of the augmented matrix, balanced,
//! scaling and squaring with a Taylor series to double precision). [`Cache::step`] applies the
//! quarter map four times and checks the regime at the start and at every quarter point with a
//! margin (the tanh stays saturated and the rope taut in between: see [`V_SAT`], [`STRETCH_MIN`]);
//! if a check fails it returns `None` and the caller integrates the sample with the error-controlled
//! Dormand-Prince substeps, as everywhere else. The exact step is as accurate as rounding allows,
//! so it is at least as accurate as the substeps at rtol 1e-10 it replaces.

use super::{Rig, RigInputs};

/// The friction counts as saturated at |y1'| >= V_SAT v_coulomb at the start and at every quarter
/// point: tanh(x) rounds to 1 for x > 19.1 (1 - tanh(x) = 2 e^(-2x) < 2^-54), and between two quarter
/// points (0.25 ms) |y1'| cannot dip by more than a small fraction of v_coulomb below the straight
/// line between them (|y1'''| <= k_SE |l_SE'| / m_disc, about 6000 m/s^3, gives 5e-5 m/s).
pub const V_SAT: f64 = 20.0;

/// The rope counts as taut at l_SE - l_SE0 >= STRETCH_MIN (m) at every quarter point: its
/// stretch cannot dip by more than 2e-5 m between two of them (|l_SE''| <= about 2100 m/s^2 with the
/// load mass of 0.02 kg).
pub const STRETCH_MIN: f64 = 1e-4;

/// The linear regime of a sample interval.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Regime {
    /// The CE end held (y2, y2' constant).
    Held,
    /// Released, with the load mass.
    Mass,
    /// Released, massless end (F_SE = F_load; y2' = y1').
    Massless,
}

/// The quarter-sample maps of one regime and parameter set: y -> e y + p c.
#[derive(Debug, Clone)]
struct Entry {
    key: [u64; 8],
    e: [[f64; 4]; 4],
    p: [[f64; 4]; 4],
}

/// The matrices of the exact step, per regime and parameter set (a few entries per rig). Not part
/// of the rig's state: it is not serialized and two caches always compare equal.
#[derive(Debug, Clone, Default)]
pub struct Cache {
    entries: Vec<Entry>,
}

impl PartialEq for Cache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

type M8 = [[f64; 8]; 8];

fn mul8(a: &M8, b: &M8) -> M8 {
    let mut c = [[0.0; 8]; 8];
    for i in 0..8 {
        for k in 0..8 {
            let aik = a[i][k];
            if aik != 0.0 {
                for j in 0..8 {
                    c[i][j] += aik * b[k][j];
                }
            }
        }
    }
    c
}

/// e^M for a small 8x8 matrix: scaling to ||M / 2^s||_1 <= 1/4, Taylor series until its terms
/// no longer change the sum, then s squarings.
fn expm8(m: &M8) -> M8 {
    let norm = (0..8)
        .map(|j| (0..8).map(|i| m[i][j].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let mut s = 0;
    let mut scale = 1.0;
    while norm * scale > 0.25 && s < 60 {
        scale *= 0.5;
        s += 1;
    }
    let mut a = *m;
    for row in a.iter_mut() {
        for x in row.iter_mut() {
            *x *= scale;
        }
    }
    let mut sum = [[0.0; 8]; 8];
    let mut term = [[0.0; 8]; 8];
    for i in 0..8 {
        sum[i][i] = 1.0;
        term[i][i] = 1.0;
    }
    for n in 1..30 {
        term = mul8(&term, &a);
        let inv = 1.0 / n as f64;
        let mut changed = false;
        for i in 0..8 {
            for j in 0..8 {
                term[i][j] *= inv;
                let new = sum[i][j] + term[i][j];
                changed |= new != sum[i][j];
                sum[i][j] = new;
            }
        }
        if !changed {
            break;
        }
    }
    for _ in 0..s {
        sum = mul8(&sum, &sum);
    }
    sum
}

/// The matrix A of y' = A y + c in `regime` (state y1, y1', y2, y2'), with the disc's linear
/// damping `b` (N s/m, friction factor included).
fn system(rig: &Rig, regime: Regime, b: f64) -> [[f64; 4]; 4] {
    let p = &rig.p;
    let m = p.m_disc();
    let mut a = [[0.0; 4]; 4];
    a[0][1] = 1.0;
    a[1][1] = -b / m;
    match regime {
        Regime::Held => {
            a[1][0] = -p.k_se / m;
            a[1][2] = p.k_se / m;
        }
        Regime::Mass => {
            a[1][0] = -p.k_se / m;
            a[1][2] = p.k_se / m;
            a[2][3] = 1.0;
            a[3][0] = p.k_se / p.m_load;
            a[3][2] = -p.k_se / p.m_load;
            a[3][3] = -p.c_load / p.m_load;
        }
        Regime::Massless => {
            a[2][1] = 1.0;
        }
    }
    a
}

/// e^(tau A) and int_0^tau e^(s A) ds, from the exponential of the augmented matrix
/// [[B, I], [0, 0]] with B = D tau A D^-1 balanced by D = diag(1, tau, 1, tau) (velocities in
/// length per tau, so that B's entries are of order one).
fn quarter_maps(a: &[[f64; 4]; 4], tau: f64) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    let d = [1.0, tau, 1.0, tau];
    let mut m = [[0.0; 8]; 8];
    for i in 0..4 {
        for j in 0..4 {
            m[i][j] = d[i] * a[i][j] * tau / d[j];
        }
        m[i][4 + i] = 1.0;
    }
    let x = expm8(&m);
    let (mut e, mut p) = ([[0.0; 4]; 4], [[0.0; 4]; 4]);
    for i in 0..4 {
        for j in 0..4 {
            // Back to physical units: E = D^-1 F D, P = D^-1 G D tau.
            e[i][j] = x[i][j] * d[j] / d[i];
            p[i][j] = x[i][4 + j] * d[j] / d[i] * tau;
        }
    }
    (e, p)
}

impl Cache {
    /// The plant state after `span` seconds with the held command, if the plant is linear over
    /// the whole interval (module doc); `None` otherwise (nothing changed).
    pub fn step(&mut self, rig: &Rig, u: &RigInputs, span: f64) -> Option<[f64; 4]> {
        let p = &rig.p;
        if p.ideal || !(span > 0.0 && span.is_finite()) {
            return None;
        }
        let regime = match (rig.released, p.m_load <= 0.0) {
            (false, _) => Regime::Held,
            (true, false) => Regime::Mass,
            (true, true) => Regime::Massless,
        };
        let ff = rig.draw.friction_factor;
        let b = ff * p.b_disc;
        let fc = ff * p.f_coulomb;
        let y0 = rig.y;
        // Sign of the saturated friction (0: no Coulomb friction).
        let s = if fc == 0.0 {
            0.0
        } else if y0[1] >= V_SAT * p.v_coulomb {
            1.0
        } else if y0[1] <= -V_SAT * p.v_coulomb {
            -1.0
        } else {
            return None;
        };
        let ok = |y: &[f64; 4]| {
            let friction = s == 0.0 || s * y[1] >= V_SAT * p.v_coulomb;
            let taut = regime == Regime::Massless || y[2] - y[0] - p.l_se0 >= STRETCH_MIN;
            friction && taut
        };
        if !ok(&y0) {
            return None;
        }
        let tau = 0.25 * span;
        let key = [
            regime as u64,
            tau.to_bits(),
            p.k_se.to_bits(),
            p.m_disc().to_bits(),
            b.to_bits(),
            p.m_load.to_bits(),
            p.c_load.to_bits(),
            0,
        ];
        let k = match self.entries.iter().position(|x| x.key == key) {
            Some(k) => k,
            None => {
                let (e, pm) = quarter_maps(&system(rig, regime, b), tau);
                self.entries.push(Entry { key, e, p: pm });
                self.entries.len() - 1
            }
        };
        let entry = &self.entries[k];
        let m = p.m_disc();
        let f_motor = (1.0 + rig.draw.torque_gain) * rig.s.f_cmd;
        let f_load = rig.f_load(u);
        let mut c = [0.0; 4];
        match regime {
            Regime::Held => c[1] = (-p.k_se * p.l_se0 - f_motor - fc * s) / m,
            Regime::Mass => {
                c[1] = (-p.k_se * p.l_se0 - f_motor - fc * s) / m;
                c[3] = (f_load + p.k_se * p.l_se0) / p.m_load;
            }
            Regime::Massless => c[1] = (f_load - f_motor - fc * s) / m,
        }
        let mut y = y0;
        for _ in 0..4 {
            let mut next = [0.0; 4];
            for (i, out) in next.iter_mut().enumerate() {
                let mut acc = 0.0;
                for j in 0..4 {
                    acc += entry.e[i][j] * y[j] + entry.p[i][j] * c[j];
                }
                *out = acc;
            }
            if !ok(&next) || next.iter().any(|v| !v.is_finite()) {
                return None;
            }
            y = next;
        }
        Some(y)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::panic)] // a failed unwrap is a failed test
mod tests {
    use super::*;
    use crate::ode::{self, Tolerance};
    use crate::rig::RigParams;

    /// Each regime (held, released with and without the load mass): the exact sample agrees with
    /// Dormand-Prince at rtol 1e-14 to 1e-14 m and 1e-12 m/s.
    #[test]
    fn exact_sample_equals_a_tight_reference() {
        let tight = Tolerance {
            rtol: 1e-14,
            atol: 1e-16,
            max_steps: 10_000_000,
        };
        for (m_load, f_ext, t_at) in [(0.02, 2.0, 0.05), (0.02, 2.0, 3.02), (0.0, 2.0, 3.02)] {
            let p = RigParams {
                m_load,
                ..RigParams::default_hardware()
            };
            let u = RigInputs { q: 1.0, f_ext };
            let mut rig = Rig::new(p, 0.0, &u).unwrap();
            let mut exact_samples = 0;
            let n = (t_at / p.dt_sample).round() as usize;
            for k in 0..n + 20 {
                let mut cache = Cache::default();
                if k >= n {
                    if let Some(y) = cache.step(&rig, &u, p.dt_sample) {
                        let mut yr = rig.y;
                        let mut h = p.dt_sample;
                        let this = &rig;
                        let mut f =
                            |_t: f64, y: &[f64; 4], d: &mut [f64; 4]| this.derivative(y, &u, d);
                        ode::integrate_adaptive(&mut f, 0.0, p.dt_sample, &mut yr, &tight, &mut h)
                            .unwrap();
                        if rig.released && rig.massless_end() {
                            yr[2] = y[2];
                        }
                        for i in 0..4 {
                            let scale = if i % 2 == 0 { 1e-14 } else { 1e-12 };
                            assert!(
                                (y[i] - yr[i]).abs() < scale,
                                "m_load {m_load}, t {}: component {i}: {} vs {}",
                                rig.t,
                                y[i],
                                yr[i]
                            );
                        }
                        exact_samples += 1;
                    }
                }
                rig.step(&u, p.dt_sample, &crate::rig::TOLERANCE).unwrap();
            }
            assert!(
                exact_samples > 10,
                "m_load {m_load} at {t_at}: {exact_samples}"
            );
        }
    }
}
