"""The claim logic of src/experiments/claims.rs, line by line, for scripts/reproduce_fmpy.py.

Claims 3-5 decided in the paper's sense (the graded comparison of Fig. 4: time upright, then peak
sway, over the figure's horizon of 20 s and over 60 s) and strictly (by stability: linearly stable
and stood in simulation). tests/python/test_claims.py decides the constructed cases of
tests/data/claims_cases.json with this module; the Rust tests decide the same file.
"""
from __future__ import annotations

from dataclasses import dataclass

FIG_HORIZON = 20.0
LONG_HORIZON = 60.0
SAME_TIME = 1e-9


@dataclass(frozen=True)
class Run:
    toppled_at: float | None
    peak_fig: float
    peak_long: float
    stood: bool
    linear_stable: bool

    @staticmethod
    def from_trace(t, beta, toppled_at, stood, linear_stable):
        def peak_to(h):
            return max((abs(b) for x, b in zip(t, beta) if x <= h + 1e-9), default=0.0)
        return Run(toppled_at, peak_to(FIG_HORIZON), peak_to(LONG_HORIZON), stood, linear_stable)

    def graded(self, horizon):
        time_upright = horizon if self.toppled_at is None else min(self.toppled_at, horizon)
        peak = self.peak_fig if horizon <= FIG_HORIZON else self.peak_long
        return time_upright, peak

    def up_for(self, horizon):
        return self.toppled_at is None or self.toppled_at >= horizon

    def stable(self):
        return self.linear_stable and self.stood


def better_graded(a, b, horizon):
    (ta, pa), (tb, pb) = a.graded(horizon), b.graded(horizon)
    if abs(ta - tb) > SAME_TIME:
        return ta > tb
    return pa < pb


def better_strict(a, b):
    return a.stable() and (not b.stable() or a.peak_long < b.peak_long)


def delay_paper(d):
    m = d["muscles_critical"] or 0.0
    t = d["torque_critical"] or 0.0
    return m > t and d["muscles_share"] > d["torque_share"]


def delay_strict(d):
    def stable_at(c):
        return c is not None and c >= d["delay"]
    return stable_at(d["muscles_critical"]) and not stable_at(d["torque_critical"])


def gain_search(cells):
    s = dict(cells=len(cells), both_stand=0, torque_better=0, muscles_better=0, mixed=0,
             only_muscles_stand=0, only_torque_stands=0)

    def stands(runs):
        return bool(runs) and all(r.stood for r in runs)
    for c in cells:
        m, t = stands(c["muscles"]), stands(c["torque"])
        if m and t:
            s["both_stand"] += 1
            pairs = list(zip(c["muscles"], c["torque"]))
            if all(tt.peak_long < mm.peak_long for mm, tt in pairs):
                s["torque_better"] += 1
            elif all(mm.peak_long < tt.peak_long for mm, tt in pairs):
                s["muscles_better"] += 1
            else:
                s["mixed"] += 1
        elif m:
            s["only_muscles_stand"] += 1
        elif t:
            s["only_torque_stands"] += 1
    return s


def _all_pairs(a, b, f):
    return bool(a) and len(a) == len(b) and all(f(x, y) for x, y in zip(a, b))


def decide(study, delay=None, search=None):
    """study: dict of lists of Run (muscles_none, muscles_p, torque_p, muscles_pid, torque_pid);
    delay: dict as claims::Delay or None; search: gain_search(...) or None. Returns the dict of
    claims::Verdicts."""
    mn = study["muscles_none"]
    c3 = dict(paper=bool(mn) and all(r.up_for(LONG_HORIZON) for r in mn),
              strict=bool(mn) and all(r.stable() for r in mn))
    mp, tp = study["muscles_p"], study["torque_p"]
    c4_fig = _all_pairs(mp, tp, lambda m, t: better_graded(m, t, FIG_HORIZON))
    c4_long = _all_pairs(mp, tp, lambda m, t: better_graded(m, t, LONG_HORIZON))
    c4 = dict(paper=c4_fig and c4_long, strict=_all_pairs(mp, tp, better_strict))
    c4_delay = None if delay is None else dict(paper=delay_paper(delay), strict=delay_strict(delay))
    mpid, tpid = study["muscles_pid"], study["torque_pid"]
    at_point = _all_pairs(tpid, mpid, lambda t, m: better_graded(t, m, FIG_HORIZON) and better_graded(t, m, LONG_HORIZON))
    c5 = dict(paper=at_point if search is None else search["muscles_better"] == 0,
              strict=_all_pairs(tpid, mpid, better_strict))
    return dict(c3=c3, c4=c4, c4_fig=c4_fig, c4_long=c4_long, c4_delay=c4_delay, c5=c5, c5_search=search)


def run_of(d):
    """A Run from its JSON form (tests/data/claims_cases.json)."""
    return Run(d["toppled_at"], d["peak_fig"], d["peak_long"], d["stood"], d["linear_stable"])


def study_of(d):
    return {k: [run_of(r) for r in v] for k, v in d.items()}
