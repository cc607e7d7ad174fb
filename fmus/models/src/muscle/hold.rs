//! The muscle FMU's hold of the MTC kinematics between communication points (docs/models/muscle.md
//! (M14)).

use hill_physics::muscle::MuscleInputs;
use serde::{Deserialize, Serialize};

/// The hold of the MTC kinematics from the last communication point `t_ref` at which an input
/// changed: l_MTC(t) = `l_ref` + `v_ref` (t - t_ref) + `a` (t - t_ref)^2 / 2 and
/// v_MTC(t) = `v_ref` + `a` (t - t_ref). With a = 0 (the default of `a_MTC`) v_MTC is held and
/// l_MTC moves linearly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(super) struct Hold {
    /// The l_MTC, v_MTC and a_MTC values last seen in the input variables.
    pub(super) seen_l: f64,
    pub(super) seen_v: f64,
    pub(super) seen_a: f64,
    /// l_MTC and v_MTC at `t_ref` (s).
    pub(super) l_ref: f64,
    pub(super) v_ref: f64,
    pub(super) t_ref: f64,
}

impl Hold {
    pub(super) fn new(l: f64, v: f64, a: f64, t: f64) -> Self {
        Self {
            seen_l: l,
            seen_v: v,
            seen_a: a,
            l_ref: l,
            v_ref: v,
            t_ref: t,
        }
    }

    /// The kinematics at `t` with stimulation `u`: [`MuscleInputs::advanced_accel`] from `t_ref`.
    pub(super) fn at(&self, u: f64, t: f64) -> MuscleInputs {
        MuscleInputs {
            u,
            l_mtc: self.l_ref,
            v_mtc: self.v_ref,
        }
        .advanced_accel(t - self.t_ref, self.seen_a)
    }

    fn l_at(&self, t: f64) -> f64 {
        self.at(0.0, t).l_mtc
    }

    fn v_at(&self, t: f64) -> f64 {
        self.at(0.0, t).v_mtc
    }

    /// Take the input variables at communication point `t`: a new l_MTC restarts the hold from
    /// it (with v_MTC as set); a new v_MTC alone restarts it from the current extrapolated l_MTC;
    /// a new a_MTC alone restarts it from the current extrapolated l_MTC and v_MTC.
    pub(super) fn update(&mut self, l: f64, v: f64, a: f64, t: f64) {
        if l.to_bits() != self.seen_l.to_bits() {
            self.l_ref = l;
            self.v_ref = v;
            self.t_ref = t;
        } else if v.to_bits() != self.seen_v.to_bits() {
            self.l_ref = self.l_at(t);
            self.v_ref = v;
            self.t_ref = t;
        } else if a.to_bits() != self.seen_a.to_bits() {
            self.l_ref = self.l_at(t);
            self.v_ref = self.v_at(t);
            self.t_ref = t;
        }
        self.seen_l = l;
        self.seen_v = v;
        self.seen_a = a;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hold_follows_the_last_set_inputs() {
        let mut h = Hold::new(0.3, 0.1, 0.0, 0.0);
        assert_eq!(h.l_at(0.5), 0.35);
        h.update(0.3, 0.1, 0.0, 0.5); // nothing new: keeps extrapolating
        assert_eq!(h.l_at(1.0), 0.4);
        assert_eq!(h.v_at(1.0), 0.1);
        h.update(0.3, -0.2, 0.0, 1.0); // only v_MTC: continues from l(1.0) = 0.4
        assert!((h.l_at(1.5) - 0.3).abs() < 1e-15);
        h.update(0.32, -0.2, 0.0, 1.5); // a new l_MTC restarts the hold
        assert_eq!(h.l_at(1.5), 0.32);
    }

    /// With a_MTC the hold is the Taylor polynomial l + v dt + a dt^2 / 2, v + a dt; a new a_MTC
    /// alone continues l and v from their extrapolated values.
    #[test]
    fn hold_with_acceleration_is_second_order() {
        let mut h = Hold::new(0.3, 0.1, 2.0, 0.0);
        assert!((h.l_at(0.5) - (0.3 + 0.05 + 0.25)).abs() < 1e-15);
        assert!((h.v_at(0.5) - 1.1).abs() < 1e-15);
        h.update(0.3, 0.1, -4.0, 0.5); // only a_MTC: from l(0.5) = 0.6, v(0.5) = 1.1
        assert!((h.l_at(1.0) - (0.6 + 0.55 - 0.5)).abs() < 1e-15);
        assert!((h.v_at(1.0) - (1.1 - 2.0)).abs() < 1e-15);
        h.update(0.31, 0.0, -4.0, 1.0); // new l_MTC and v_MTC restart it, a_MTC stays
        assert_eq!((h.l_at(1.0), h.v_at(1.0)), (0.31, 0.0));
        assert!((h.v_at(1.25) + 1.0).abs() < 1e-15);
    }
}
