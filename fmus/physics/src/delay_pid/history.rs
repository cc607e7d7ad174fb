//! The delay line's memory: a fixed-capacity ring buffer of the measurement samples of every
//! communication point and the piecewise-linear interpolant x^ through them (value, slope and
//! exact integral), held at the first value before the first sample and at the newest after the
//! newest (section 2.5 of the paper: the physiological delay Delta t = 0.1 s).

use serde::{Deserialize, Serialize};

/// Default capacity of the history: 2^16 samples, i.e. 65.5 s of history at 1 ms steps, 6.5 s at
/// 0.1 ms. Only the samples inside the delay window are kept (about delay / h + 2), so the default
/// is far above the paper's 0.1 s at 1 ms (102 samples).
pub const DEFAULT_HISTORY_CAPACITY: usize = 1 << 16;
/// Largest accepted history capacity (2^22 samples, 64 MiB).
pub const MAX_HISTORY_CAPACITY: usize = 1 << 22;

/// Relative distance (to the segment length) within which a query time counts as lying on a
/// sample time when the slope is chosen; absorbs round-off in t - delay.
const SNAP: f64 = 1e-6;
/// One stored measurement.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Sample {
    /// Communication time (s).
    pub t: f64,
    /// Measured value.
    pub x: f64,
}

/// Serialized form of a [`History`]: the capacity and the live samples, oldest first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HistoryRepr {
    /// The number of samples the history holds.
    pub capacity: usize,
    /// The live samples, oldest first.
    pub samples: Vec<Sample>,
}

/// Fixed-capacity ring buffer of samples with strictly increasing times, and the interpolant x^.
/// The buffer is allocated once (at construction or deserialization); pushing never allocates,
/// and `clone_from` (FMU state capture and restore) copies only the live samples into the
/// existing buffer.
#[derive(Debug, Serialize, Deserialize)]
#[serde(try_from = "HistoryRepr", into = "HistoryRepr")]
pub struct History {
    buf: Vec<Sample>,
    head: usize,
    len: usize,
}

impl Clone for History {
    fn clone(&self) -> Self {
        Self {
            buf: self.buf.clone(),
            head: self.head,
            len: self.len,
        }
    }

    /// With equal capacities: copies the live samples to the same slots, without allocating (the
    /// other slots are not part of the history). Otherwise a full copy.
    fn clone_from(&mut self, source: &Self) {
        let cap = self.buf.len();
        if cap != source.buf.len() {
            self.buf.clone_from(&source.buf);
        } else {
            let (h, n) = (source.head, source.len);
            let first = n.min(cap - h);
            self.buf[h..h + first].copy_from_slice(&source.buf[h..h + first]);
            self.buf[..n - first].copy_from_slice(&source.buf[..n - first]);
        }
        self.head = source.head;
        self.len = source.len;
    }
}

impl PartialEq for History {
    fn eq(&self, other: &Self) -> bool {
        self.capacity() == other.capacity()
            && self.len == other.len
            && (0..self.len).all(|i| self.get(i) == other.get(i))
    }
}

impl From<History> for HistoryRepr {
    fn from(h: History) -> Self {
        Self {
            capacity: h.capacity(),
            samples: (0..h.len).map(|i| h.get(i)).collect(),
        }
    }
}

impl TryFrom<HistoryRepr> for History {
    type Error = String;
    fn try_from(r: HistoryRepr) -> Result<Self, String> {
        if !(3..=MAX_HISTORY_CAPACITY).contains(&r.capacity) {
            return Err(format!(
                "history capacity {} must lie in 3..={MAX_HISTORY_CAPACITY}",
                r.capacity
            ));
        }
        if r.samples.is_empty() || r.samples.len() > r.capacity {
            return Err(format!(
                "history holds {} samples, needs 1..={}",
                r.samples.len(),
                r.capacity
            ));
        }
        if r.samples
            .iter()
            .any(|s| !(s.t.is_finite() && s.x.is_finite()))
            || r.samples.windows(2).any(|w| w[1].t <= w[0].t)
        {
            return Err(
                "history samples must be finite with strictly increasing times".to_string(),
            );
        }
        let mut buf = vec![Sample::default(); r.capacity];
        buf[..r.samples.len()].copy_from_slice(&r.samples);
        Ok(Self {
            buf,
            head: 0,
            len: r.samples.len(),
        })
    }
}

impl History {
    /// A history of `capacity` (>= 3) samples holding the initial sample (t0, x0).
    pub fn new(capacity: usize, t0: f64, x0: f64) -> Self {
        let mut buf = vec![Sample::default(); capacity.max(3)];
        buf[0] = Sample { t: t0, x: x0 };
        Self {
            buf,
            head: 0,
            len: 1,
        }
    }

    /// The number of samples the history holds.
    pub fn capacity(&self) -> usize {
        self.buf.len()
    }

    /// Number of live samples.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Never true: a history always holds at least its initial sample.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The `i`-th live sample, oldest first (`i < len`).
    pub fn get(&self, i: usize) -> Sample {
        self.buf[(self.head + i) % self.buf.len()]
    }

    /// The newest sample.
    pub fn last(&self) -> Sample {
        self.get(self.len - 1)
    }

    /// Append (t, x), dropping the samples no query at times >= `t_keep` can need (the interpolant
    /// on [t_keep, inf) and the slope of the segment ending at t_keep stay available). `t` equal to
    /// the newest sample time replaces its value; an earlier `t` is an error. Leaves the history
    /// unchanged on error.
    pub fn push(&mut self, t: f64, x: f64, t_keep: f64) -> Result<(), String> {
        let last = self.last();
        if t == last.t {
            let i = (self.head + self.len - 1) % self.buf.len();
            self.buf[i].x = x;
            return Ok(());
        }
        if t < last.t {
            return Err(format!(
                "time t = {t} s is before the newest stored sample time {} s",
                last.t
            ));
        }
        let n_after = self.len + 1;
        let time_at = |j: usize| if j < self.len { self.get(j).t } else { t };
        let mut drop = 0;
        while n_after - drop >= 3 && time_at(drop + 2) <= t_keep {
            drop += 1;
        }
        if n_after - drop > self.buf.len() {
            return Err(format!(
                "the history needs more than history_capacity = {} samples to reach back to t = {t_keep} s \
                 (oldest kept sample at {} s)",
                self.buf.len(),
                self.get(0).t
            ));
        }
        let cap = self.buf.len();
        self.head = (self.head + drop) % cap;
        self.len -= drop;
        self.buf[(self.head + self.len) % cap] = Sample { t, x };
        self.len += 1;
        Ok(())
    }

    /// Index k of the segment [t_k, t_k+1] with t_k < tq <= t_k+1, clamped to 0..=len-2
    /// (requires len >= 2).
    fn segment(&self, tq: f64) -> usize {
        // Binary search for the number of samples with t < tq.
        let (mut lo, mut hi) = (0usize, self.len);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if self.get(mid).t < tq {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo.saturating_sub(1).min(self.len - 2)
    }

    /// x^(tq): linear interpolation, first value before the first sample, newest after the newest.
    pub fn value(&self, tq: f64) -> f64 {
        let first = self.get(0);
        let last = self.last();
        if self.len < 2 || tq <= first.t {
            return first.x;
        }
        if tq >= last.t {
            return last.x;
        }
        let k = self.segment(tq);
        let (a, b) = (self.get(k), self.get(k + 1));
        a.x + (b.x - a.x) * ((tq - a.t) / (b.t - a.t))
    }

    /// dx^/dt at tq, from the left: the slope of the segment ending at or containing tq (a query
    /// within SNAP segment lengths after a sample time counts as on it); 0 outside the samples.
    pub fn slope(&self, tq: f64) -> f64 {
        if self.len < 2 || tq <= self.get(0).t || tq > self.last().t {
            return 0.0;
        }
        let mut k = self.segment(tq);
        let (a, b) = (self.get(k), self.get(k + 1));
        if tq - a.t <= SNAP * (b.t - a.t) {
            if k == 0 {
                return 0.0; // on the first sample: the constant extension before it
            }
            k -= 1;
        }
        let (a, b) = (self.get(k), self.get(k + 1));
        (b.x - a.x) / (b.t - a.t)
    }

    /// Integral of x^ over [ta, tb] (exact for the piecewise-linear interpolant and its constant
    /// extensions); 0 if tb <= ta.
    pub fn integral(&self, ta: f64, tb: f64) -> f64 {
        if ta.is_nan() || tb.is_nan() || tb <= ta {
            return 0.0;
        }
        let first = self.get(0);
        let last = self.last();
        let mut acc = 0.0;
        if ta < first.t {
            acc += (tb.min(first.t) - ta) * first.x;
        }
        if tb > last.t {
            acc += (tb - ta.max(last.t)) * last.x;
        }
        let (lo, hi) = (ta.max(first.t), tb.min(last.t));
        if self.len >= 2 && hi > lo {
            let mut k = self.segment(lo);
            let mut s = lo;
            while s < hi && k + 1 < self.len {
                let (a, b) = (self.get(k), self.get(k + 1));
                let e = hi.min(b.t);
                if e > s {
                    let xs = a.x + (b.x - a.x) * ((s - a.t) / (b.t - a.t));
                    let xe = a.x + (b.x - a.x) * ((e - a.t) / (b.t - a.t));
                    acc += 0.5 * (e - s) * (xs + xe);
                }
                s = e;
                k += 1;
            }
        }
        acc
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clone_from_copies_the_live_samples_into_the_same_buffer() {
        let mut a = History::new(8, 0.0, 1.0);
        for k in 1..20 {
            a.push(k as f64, (k * k) as f64, k as f64 - 3.5)
                .unwrap_or_else(|e| panic!("{e}"));
        }
        let mut b = History::new(8, 5.0, -1.0);
        let ptr = b.buf.as_ptr();
        b.clone_from(&a);
        assert_eq!(b, a);
        assert_eq!(b.buf.as_ptr(), ptr, "no reallocation");
        assert_eq!(
            (0..a.len()).map(|i| a.get(i)).collect::<Vec<_>>(),
            (0..b.len()).map(|i| b.get(i)).collect::<Vec<_>>()
        );
        // Different capacity: a full copy.
        let mut c = History::new(3, 0.0, 0.0);
        c.clone_from(&a);
        assert_eq!(c, a);
    }
}
