"""The stance outcome of one run: a line-by-line mirror of src/outcome.rs (the one definition; its
module doc gives the reasons). Used by scripts/sweep.py (E6, Dask) and scripts/reproduce_fmpy.py
(E5 through fmpy); tests/python/test_e6_sweep.py checks that it gives the statuses of Rust on the
shared traces of tests/data/sweep_status_traces.csv.

- toppled: the run ended early at the topple angle; failed: an error, or too short to classify.
- The windows: the last W and the W before it, W = whole forcing periods T within
  min(10 s, run / 4) (T = 10 s for the 0.1 Hz sine, else 1 s); the residual
  d(t) = beta(t) - beta(t - T); early / late = its peaks over the windows.
- growing if late > FLOOR and late > GROWTH * early; else upright if the late window's peak |beta|
  is at most SWAY_LIMIT (5 deg), else swaying.
"""
from __future__ import annotations

import math

SWAY_LIMIT = 5.0 * math.pi / 180.0  # rad
LONG_STOP = 60.0  # s
WINDOW = 10.0  # s
FLOOR = 1e-9  # rad
GROWTH = 1.05
STATUSES = ("upright", "swaying", "growing", "toppled", "failed")
STANDS = ("upright", "swaying")  # the pendulum stands at the end of the run (Status::stands)
NAN = float("nan")

# Pendulum perturbation codes (P2): 0 none, 1 ramp, 2 1 Hz, 3 0.1 Hz.
PERIOD = {3: 10.0}
FREQUENCY = {2: 1.0, 3: 0.1}


def forcing_code(x) -> int:
    """The perturbation code of a pendulum.perturbation value (another value: 0, none)."""
    try:
        x = float(x)
    except (TypeError, ValueError):
        return 0
    return int(x) if x in (0.0, 1.0, 2.0, 3.0) else 0


def _round(x: float) -> int:
    """Rust's f64::round for x >= 0 (half away from zero)."""
    return math.floor(x + 0.5)


def period(code: int) -> float:
    return PERIOD.get(code, 1.0)


def windows(n: int, step: float, per: float):
    """(lag m, width w, whole periods) in samples, or None when the run is too short."""
    if n < 2 or not step > 0.0:
        return None
    span = (n - 1) * step
    m = _round(per / step)
    k = math.floor(min(WINDOW, span / 4.0) / per + 1e-9)
    if k >= 1:
        w, whole = _round(k * per / step), True
    else:
        w = math.floor(span / 4.0 / step)
        m, whole = min(m, w), False
    return (m, w, whole) if m >= 1 and w >= 1 and n > 2 * w + m else None


def decide(early: float, late: float, late_peak: float) -> str:
    if not (math.isfinite(early) and math.isfinite(late) and math.isfinite(late_peak)):
        return "failed"
    if late > FLOOR and late > GROWTH * early:
        return "growing"
    return "upright" if late_peak <= SWAY_LIMIT else "swaying"


def steady(beta, start: float, step: float, frm: int, freq: float):
    """(amplitude, phase) of beta ~ R sin(omega t + phase) over beta[frm:] (rad)."""
    omega = 2.0 * math.pi * freq
    a = b = 0.0
    for k in range(frm, len(beta)):
        t = start + k * step
        a += beta[k] * math.sin(omega * t)
        b += beta[k] * math.cos(omega * t)
    w = len(beta) - frm
    a, b = 2.0 * a / w, 2.0 * b / w
    return math.hypot(a, b), math.atan2(b, a)


def classify(beta, start: float, step: float, code: int, end: str = "reached", t_end: float = NAN) -> dict:
    """The status and measures of a run (as `classify` of src/outcome.rs). end: 'reached',
    'toppled' (at t_end) or 'failed'."""
    n = len(beta)
    peak = max((abs(b) for b in beta if not math.isnan(b)), default=0.0)
    length = (n - 1) * step if n >= 1 else 0.0
    time_upright = {"reached": start + length, "toppled": t_end}.get(end, NAN)
    time_within_limit = time_upright
    for k, b in enumerate(beta):
        if math.isnan(b) or abs(b) > SWAY_LIMIT:
            time_within_limit = start + k * step
            break
    out = dict(status="failed", time_upright=time_upright, time_within_limit=time_within_limit, peak=peak,
               late_peak=NAN, early=NAN, late=NAN, rate=NAN, steady=None, toppled_at=None, whole_periods=False)
    if end == "failed":
        return out
    if end == "toppled":
        out.update(status="toppled", toppled_at=t_end)
        return out
    win = windows(n, step, period(code))
    if win is None:
        return out
    if not all(math.isfinite(b) for b in beta):
        return out
    m, w, whole = win

    def residual_peak(a, b):
        p = 0.0
        for k in range(a, b):
            d = abs(beta[k] - beta[k - m])
            if d > p:
                p = d
        return p
    out["early"] = residual_peak(n - 2 * w, n - w)
    out["late"] = residual_peak(n - w, n)
    out["late_peak"] = max(abs(b) for b in beta[n - w:])
    out["whole_periods"] = whole
    if not (out["early"] <= FLOOR and out["late"] <= FLOOR):
        out["rate"] = math.log(max(out["late"], FLOOR * 1e-3) / max(out["early"], FLOOR * 1e-3)) / (w * step)
    if code in FREQUENCY and whole:
        out["steady"] = steady(beta, start, step, n - w, FREQUENCY[code])
    out["status"] = decide(out["early"], out["late"], out["late_peak"])
    return out


def classify_times(t, beta, toppled_at, code: int) -> dict:
    """classify of a run sampled at the uniform times t (as `classify_times` of src/outcome.rs)."""
    n = min(len(t), len(beta))
    step = (t[n - 1] - t[0]) / (n - 1) if n >= 2 else NAN
    start = t[0] if n else 0.0
    if toppled_at is None:
        return classify(list(beta[:n]), start, step, code)
    return classify(list(beta[:n]), start, step, code, "toppled", toppled_at)
