#!/usr/bin/env python3
"""E1-E5 through fmpy: the same experiment files and protocols as the Rust master (`hill e1` ...
`hill e5`), the co-simulations run by the fixed-step master of scripts/cosim.py on fmpy's
FMU2Slave, the figures drawn with matplotlib, everything into one folder (default results/fmpy).

    .venv/bin/python scripts/reproduce_fmpy.py all [--out results/fmpy]
    .venv/bin/python scripts/reproduce_fmpy.py e4          # or e1, e2, e3, e5

- E1 (Table 1): (A.6) in numpy beside the published values (no FMU involved, as in `hill e1`).
- E2 (isometric) and E3 (Fig. 3a): the packaged motor_disc_rig FMU at 1 ms communication steps
  (= its 1 kHz sampling), the seeds of src/experiments/e2.rs and e3/mod.rs.
- E4 (Fig. 3b): experiments/e4_fv_six_muscles.json, read at its evaluate_at.
- E5 (Fig. 4): experiments/e5_torque.json and e5_muscles.json run to 60 s (outcome.LONG_STOP, as
  `hill e5`), the table of the first 20 s, the stance outcome of each 60 s run (scripts/outcome.py,
  the mirror of src/outcome.rs) in e5_status.csv, and the 3 x 3 figure; claims 3-5 decided by
  scripts/claims.py, the same rules as the Rust report (src/experiments/claims.rs).
When the Rust master's results (results/e2_isometric.csv, e3_fv_points.csv, e5_table.csv) exist,
each step prints the largest difference to them.
"""
from __future__ import annotations

import argparse
import csv
import math
import pathlib
import shutil
import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import claims  # noqa: E402
import cosim  # noqa: E402
import outcome  # noqa: E402

ROOT = HERE.parent
EXP = ROOT / "experiments"
RUST_RESULTS = ROOT / "results"

# Table 1: name, A (N), B (m/s), F_max (N), l_CE,opt (m), R_PDE published, (1 - kappa_v) D_PDE published.
TABLE1 = [
    ("Piglet gastrocnemius", 3.0, 0.015, 30.0, 0.015, 0.003, 2200.0),
    ("Cat soleus", 4.8, 0.042, 21.0, 0.033, 0.011, 620.0),
    ("Cat tenuissimus", 0.05, 0.057, 0.18, 0.032, 0.600, 4.0),
    ("Rat gastrocnemius", 2.68, 0.042, 13.4, 0.013, 0.167, 386.0),
    ("Rat tibialis anterior", 4.3, 0.053, 4.3, 0.027, 0.076, 162.0),
    ("Frog sartorius", 0.18, 0.012, 0.67, 0.031, 0.287, 72.0),
]
COLORS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]


def plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as p
    return p


def save(fig, out, stem):
    for ext in ("png", "svg"):
        fig.savefig(out / f"{stem}.{ext}", dpi=130)
    plt().close(fig)


def write_csv(path, header, rows):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)


def hill_velocity(f, f0, a, b):
    """(A.5): v = -B (F0 - F) / (F + A)."""
    return -b * (f0 - f) / (f + a)


# -- E1 -------------------------------------------------------------------------------------------

def e1(out):
    rows, md = [], ["## E1 (fmpy script): Table 1 from (A.6)\n",
                    "| muscle | R_PDE (A.6) | published | dev | (1-kv) D (A.6) [Ns/m] | published | dev |", "|---|---|---|---|---|---|---|"]
    disagree = 0
    for name, a, b, fmax, lopt, r_pub, d_pub in TABLE1:
        r = a / (a + fmax)
        d = fmax / ((1 - r) * b)
        agrees = abs(r_pub - r) <= 0.0005 + 1e-12
        disagree += not agrees
        rows.append([name, a, b, fmax, lopt, f"{r:.6f}", r_pub, f"{(r_pub - r) / r:.4f}", f"{d:.3f}", d_pub, f"{(d_pub - d) / d:.4f}", agrees])
        md.append(f"| {name} | {r:.4f} | {r_pub} | {100 * (r_pub - r) / r:+.1f} % | {d:.1f} | {d_pub} | {100 * (d_pub - d) / d:+.1f} % |")
    write_csv(out / "e1_table1.csv", ["muscle", "A_N", "B_m_per_s", "F_max_N", "l_CE_opt_m", "R_PDE_computed", "R_PDE_published",
                                      "R_PDE_rel_dev", "D_eff_computed_Ns_per_m", "D_eff_published_Ns_per_m", "D_eff_rel_dev",
                                      "R_PDE_published_follows_from_A6"], rows)
    md.append(f"\nThe published R_PDE does not follow from (A.6) for {disagree} of 6 rows.\n")
    (out / "e1_table1.md").write_text("\n".join(md) + "\n")
    return "\n".join(md)


# -- the rig FMU (E2, E3) ------------------------------------------------------------------------

class Rig:
    def __init__(self):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave
        path = ROOT / "target" / "fmu" / "motor_disc_rig.fmu"
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.unzip = extract(str(path))
        self.s = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip, modelIdentifier="motor_disc_rig", instanceName="rig")
        self.s.instantiate()

    def trial(self, seed, activation, f_ext, t_qr, n_steps, h=1e-3, trace=()):
        s, vr = self.s, self.vr
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.setReal([vr["activation"], vr["F_ext"], vr["t_QR"]], [activation, f_ext, t_qr])
        s.setInteger([vr["seed"]], [seed])
        s.exitInitializationMode()
        tv = [vr[n] for n in trace]
        rows = [[0.0] + s.getReal(tv)] if tv else []
        for n in range(n_steps):
            s.doStep(currentCommunicationPoint=n * h, communicationStepSize=h)
            if tv:
                rows.append([(n + 1) * h] + s.getReal(tv))
        f, v = s.getReal([vr["F_CE"], vr["v_CE"]])
        s.reset()
        return f, v, rows

    def close(self):
        self.s.freeInstance()  # after fmi2Reset: instantiated, nothing to terminate
        shutil.rmtree(self.unzip, ignore_errors=True)


def e2(out):
    """Isometric: activation 1, CE end held for 3 s (t_QR beyond the end), seeds 20000 + rep;
    t_isom = first time y1 reaches its lowest reading of the hold, F_CE,max = mean load cell over
    the 100 ms after it (src/experiments/e2.rs)."""
    rig = Rig()
    trials, first = [], None
    for rep in range(10):
        _, _, rows = rig.trial(20000 + rep, 1.0, 0.0, 1e6, 3000, trace=("y1", "F_CE", "v_AE"))
        y1 = np.array([r[1] for r in rows])
        i = int(np.argmin(y1))  # first index of the minimum
        f_max = float(np.mean([r[2] for r in rows[i:i + 101]]))
        trials.append((rep, 20000 + rep, rows[i][0], f_max))
        first = first or rows
    rig.close()
    write_csv(out / "e2_isometric.csv", ["repetition", "seed", "t_isom_s", "F_CE_max_N"],
              [[r, s, f"{t:.3f}", f"{f:.4f}"] for r, s, t, f in trials])
    write_csv(out / "e2_isometric_trace.csv", ["t_s", "y1_m", "F_CE_N", "v_AE_m_per_s"], first)
    t = np.array([x[2] for x in trials])
    f = np.array([x[3] for x in trials])
    p = plt()
    fig, ax = p.subplots(figsize=(6, 4), constrained_layout=True)
    ax.plot([r[0] for r in first], [r[2] for r in first], lw=0.8, label="load cell F_CE (seed 20000)")
    ax.axvline(trials[0][2], color="k", ls=":", label=f"t_isom = {trials[0][2]:.3f} s")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("F_CE [N]")
    ax.legend()
    save(fig, out, "e2_isometric")
    md = (f"## E2 (fmpy script): isometric contraction on the rig FMU\n\nt_isom {t.mean():.3f} +- {t.std(ddof=1):.3f} s, "
          f"F_CE,max {f.mean():.3f} +- {f.std(ddof=1):.3f} N (10 seeds).\n")
    rust = RUST_RESULTS / "e2_isometric.csv"
    if rust.exists():
        with open(rust) as fh:
            rr = list(csv.DictReader(fh))
        dt = max(abs(float(a["t_isom_s"]) - b[2]) for a, b in zip(rr, trials))
        df = max(abs(float(a["F_CE_max_N"]) - b[3]) for a, b in zip(rr, trials))
        md += f"\nLargest difference to the Rust master's {rust.name}: t_isom {dt:.1e} s, F_CE,max {df:.1e} N (CSV rounding 5e-4 s, 5e-5 N).\n"
    (out / "e2_isometric.md").write_text(md)
    return md


def fit_hyperbola(F, V):
    """Least squares of the velocity residuals of (F + A) v = -B (F0 - F): linearized start, then
    Gauss-Newton; returns A, B, F0, R^2 (scripts/e3_fmpy.py uses it too)."""
    a, b, c = np.linalg.lstsq(np.column_stack([-V, F, -np.ones_like(F)]), F * V, rcond=None)[0]
    p = np.array([a, b, c / b])
    for _ in range(50):
        den = F + p[0]
        model = -p[1] * (p[2] - F) / den
        J = np.column_stack([p[1] * (p[2] - F) / den**2, -(p[2] - F) / den, -p[1] / den])
        step = np.linalg.lstsq(J, V - model, rcond=None)[0]
        p += step
        if np.all(np.abs(step) <= 1e-14 * np.abs(p)):
            break
    res = V - (-p[1] * (p[2] - F) / (F + p[0]))
    r2 = 1 - np.sum(res**2) / np.sum((V - V.mean()) ** 2)
    return p[0], p[1], p[2], r2


def e3(out):
    """Fig. 3a: 19 forces (0..90 % F_max) x 10 seeds (10000 + 100 i + rep), release at 3 s, read at 3.5 s."""
    rig = Rig()
    pts = []
    for i in range(19):
        for rep in range(10):
            f, v, _ = rig.trial(10000 + 100 * i + rep, 1.0, 0.05 * i * 13.4, 3.0, 3500)
            pts.append((i, rep, 10000 + 100 * i + rep, 0.05 * i * 13.4, f, v))
    rig.close()
    F = np.array([p[4] for p in pts])
    V = np.array([p[5] for p in pts])
    A, B, F0, r2 = fit_hyperbola(F, V)
    write_csv(out / "e3_fv_points.csv", ["force_index", "repetition", "seed", "F_ext_N", "F_CE_N", "v_CE_m_per_s"],
              [[i, r, s, f"{fe:.4f}", repr(f), repr(v)] for i, r, s, fe, f, v in pts])
    write_csv(out / "e3_fit.csv", ["curve", "A_N", "B_m_per_s", "F0_N", "R2"],
              [["fit", A, B, F0, r2], ["rat gastrocnemius (Table 1) = theory", 2.68, 0.042, 13.4, ""]])
    p = plt()
    fig, ax = p.subplots(figsize=(6.5, 4.5), constrained_layout=True)
    ff = np.linspace(0, 13.4, 200)
    ax.plot(-V, F, "x", ms=4, color=COLORS[0], label="rig FMU, 19 forces x 10 trials")
    ax.plot(-hill_velocity(ff, F0, A, B), ff, color=COLORS[1], label=f"fit (R^2 = {r2:.4f})")
    ax.plot(-hill_velocity(ff, 13.4, 2.68, 0.042), ff, "--", color=COLORS[2], label="theory (A.6) = rat gastrocnemius")
    ax.set_xlabel("shortening velocity -v_CE [m/s]")
    ax.set_ylabel("F_CE [N]")
    ax.set_title("E3 / Fig. 3a through fmpy")
    ax.legend()
    save(fig, out, "e3_fig3a")
    md = (f"## E3 (fmpy script): quick release on the rig FMU (Fig. 3a)\n\nFit of 190 points: A = {A:.3f} N, B = {B:.4f} m/s, "
          f"F0 = {F0:.3f} N, R^2 = {r2:.4f} (paper 0.97; theory 2.68 / 0.042 / 13.4).\n")
    rust = RUST_RESULTS / "e3_fv_points.csv"
    if rust.exists():
        with open(rust) as fh:
            rows = {(int(r["force_index"]), int(r["repetition"])): r for r in csv.DictReader(fh)}
        df = max(abs(float(rows[(i, k)]["F_CE_N"]) - f) for i, k, _, _, f, _ in pts)
        dv = max(abs(float(rows[(i, k)]["v_CE_m_per_s"]) - v) for i, k, _, _, _, v in pts)
        md += f"\nLargest difference to the Rust master's points: F_CE {df:.1e} N, v_CE {dv:.1e} m/s (its CSV rounding: 5e-7 N, 5e-8 m/s).\n"
    (out / "e3_quick_release.md").write_text(md)
    return md


# -- E4 -------------------------------------------------------------------------------------------

def e4(out, file=EXP / "e4_fv_six_muscles.json"):
    with cosim.Prepared(file) as prep:
        t_eval = prep.exp["evaluate_at"] if prep.exp["evaluate_at"] is not None else prep.exp["stop"]
        jf, jv = prep.record_names.index("ce.F_CE"), prep.record_names.index("ce.v_CE")
        pts = []
        for case, s in prep.points():
            m = next(m for m in TABLE1 if case.startswith(m[0]))
            r = prep.run(s)
            k = int(np.argmin([abs(t - t_eval) for t in r.times]))
            f, v = r.rows[k][jf], r.rows[k][jv]
            pts.append((m, s["ce.F_ext"], f, v, hill_velocity(f, m[3], m[1], m[2])))
    write_csv(out / "e4_fv_six_muscles.csv", ["muscle", "F_ext_N", "F_CE_N", "v_CE_m_per_s", "v_hyperbola_m_per_s", "rel_dev"],
              [[m[0], fe, repr(f), repr(v), repr(vt), f"{((v - vt) / vt if vt else v):.3e}"] for m, fe, f, v, vt in pts])
    p = plt()
    fig, axes = p.subplots(2, 3, figsize=(13, 7.5), constrained_layout=True)
    for i, m in enumerate(TABLE1):
        ax = axes.flat[i]
        ff = np.linspace(0, m[3], 101)
        ax.plot(-hill_velocity(ff, m[3], m[1], m[2]), ff, color=COLORS[i], label="hyperbola (A.5)")
        sim = [(-v, f) for mm, _, f, v, _ in pts if mm is m]
        ax.plot([x for x, _ in sim], [y for _, y in sim], "ko", ms=3.5, label="CE FMU quick release (fmpy)")
        ax.set_title(f"{m[0]} (v_max {m[2] * m[3] / m[1]:.3f} m/s)", fontsize=9)
        ax.set_xlabel("shortening velocity -v_CE [m/s]", fontsize=8)
        ax.set_ylabel("F_CE [N]", fontsize=8)
        ax.legend(fontsize=7)
    save(fig, out, "fig3b_fv_six_muscles")
    dev = max(abs((v - vt) / vt) for _, _, _, v, vt in pts if vt)
    md = (f"## E4 (fmpy script): Fig. 3b\n\n{len(pts)} quick releases of the contractile_element FMU through fmpy; largest "
          f"relative deviation of v_CE from Hill's hyperbola (A.5): {dev:.2e}.\n")
    (out / "e4_fv_six_muscles.md").write_text(md)
    return md


# -- E5 -------------------------------------------------------------------------------------------

STOOD = outcome.STANDS  # the statuses that count as "stood" (claims.Run.stood): upright, swaying


def _rust_csv(name):
    path = RUST_RESULTS / name
    if not path.exists():
        return None
    with open(path) as fh:
        return list(csv.DictReader(fh))


def rust_inputs():
    """What the fmpy runs cannot give and the Rust results hold: per case the linear verdict and
    the 60 s status (e5_status.csv), the delay part (e5_delay_critical.csv, e5_delay_sweep.csv)
    and claim 5's gain search (e5_claim5_search.csv); None where a file is missing."""
    status = _rust_csv("e5_status.csv")
    status = None if status is None else {(r["actuator"], r["controller"], r["perturbation"]): r for r in status}
    delay = None
    crit, sweep = _rust_csv("e5_delay_critical.csv"), _rust_csv("e5_delay_sweep.csv")
    if crit and sweep:
        def c(act):
            v = next(r for r in crit if r["actuator"] == act and r["controller"] == "P")["paper_gains_critical_delay_s"]
            return None if v == "none" else float(v)

        def share(act):
            return next(float(r["stable_fraction"]) for r in sweep if r["actuator"] == act and r["controller"] == "P"
                        and abs(float(r["delay_s"]) - 0.1) < 1e-9)
        delay = dict(muscles_critical=c("Muscles"), torque_critical=c("Torque"), muscles_share=share("Muscles"),
                     torque_share=share("Torque"), delay=0.1)
    search = None
    rows = _rust_csv("e5_claim5_search.csv")
    if rows:
        cells = {}
        for r in rows:
            cell = cells.setdefault((r["kp_torque_equivalent"], r["kd_torque_equivalent"]), {"muscles": [], "torque": []})

            def run(st, top, peak):
                return claims.Run(float(top) if top else None, 0.0, math.radians(float(peak)), st in STOOD, False)
            cell["torque"].append(run(r["torque_status"], r["torque_toppled_at_s"], r["torque_peak_abs_beta_60s_deg"]))
            if r["muscles_status"] != "not simulated":
                cell["muscles"].append(run(r["muscles_status"], r["muscles_toppled_at_s"],
                                           r["muscles_peak_abs_beta_60s_deg"]))
        search = claims.gain_search(list(cells.values()))
    return status, delay, search


E5_TABLE_STOP = 20.0  # s: the table covers the first 20 s of the runs, as `hill e5`'s e5_table.csv


def e5(out, stop=None):
    """Fig. 4 through fmpy: the 18 cases for outcome.LONG_STOP s (the files say 20 s); the status
    of each run by scripts/outcome.py, the verdicts by scripts/claims.py, the same rules as the Rust
    report (src/experiments/claims.rs)."""
    stop = stop or outcome.LONG_STOP
    res, full = {}, {}
    for act, label in (("torque", "Torque"), ("muscles", "Muscles")):
        exp = cosim.load_experiment(EXP / f"e5_{act}.json")
        exp["stop"] = stop
        with cosim.Prepared(exp) as prep:
            for case, s in prep.points():
                r = prep.run(s)
                t, beta = np.array(r.times), np.array(r.column("pendulum.beta"))
                mode, pert = case.split(" | ")
                top = r.ended_early[0] if r.ended_early else None
                full[(label, mode, pert)] = (t, beta, top, outcome.forcing_code(s.get("pendulum.perturbation", 0.0)))
                n = int(np.searchsorted(t, min(E5_TABLE_STOP, exp["stop"]) + 1e-9))
                res[(label, mode, pert)] = (t[:n], beta[:n], top if top is not None and top <= E5_TABLE_STOP else None)
    status_rows = []
    for (act, mode, pert), (t, b, top, code) in full.items():
        m = outcome.classify_times(list(t), list(b), top, code)
        amp, ph = m["steady"] if m["steady"] else (math.nan, math.nan)
        status_rows.append([act, mode, pert, m["status"], f"{m['time_upright']:.3f}", f"{math.degrees(m['peak']):.6f}",
                            f"{math.degrees(m['late_peak']):.6f}", f"{math.degrees(amp):.6f}", f"{math.degrees(ph):.3f}"])
    write_csv(out / "e5_status.csv", ["actuator", "controller", "perturbation", "status", "time_upright_s",
                                      "peak_abs_beta_deg", "late_peak_abs_beta_deg", "steady_amplitude_deg",
                                      "steady_phase_deg"], status_rows)
    (out / "e5_traces").mkdir(exist_ok=True)
    rows, md = [], ["## E5 (fmpy script): Fig. 4\n",
                    f"| actuator | controller | perturbation | toppled at [s] ({stop:g} s run) | peak abs beta, 0-20 s [deg] | RMS beta, 0-20 s [deg] |",
                    "|---|---|---|---|---|---|"]
    for (act, mode, pert), (t, b, top) in res.items():
        stem = f"e5_{act}_{mode}_{pert.replace(' ', '').replace('.', '')}".lower()
        first = t <= claims.FIG_HORIZON + 1e-9
        write_csv(out / "e5_traces" / f"{stem}.csv", ["time_s", "beta_rad"], zip(t[first], b[first]))
        peak, rms = np.degrees(np.abs(b[first]).max()), np.degrees(np.sqrt(np.mean(b[first] ** 2)))
        top20 = "-" if top is None or top > claims.FIG_HORIZON else f"{top:.3f}"
        rows.append([act, mode, pert, top20, f"{peak:.6f}", f"{rms:.6f}"])
        top_run = full[(act, mode, pert)][2]
        md.append(f"| {act} | {mode} | {pert} | {'-' if top_run is None else f'{top_run:.3f}'} | {peak:.3f} | {rms:.3f} |")
    write_csv(out / "e5_table.csv", ["actuator", "controller", "perturbation", "toppled_at_s", "peak_abs_beta_deg", "rms_beta_deg"], rows)
    perts = ["ramp", "1 Hz", "0.1 Hz"]
    md += ["", "Stance outcome of the 60 s runs (e5_status.csv; scripts/outcome.py): "
           + ", ".join(f"{a} {m} {p}: {st}" for a, m, p, st, *_ in status_rows)]
    stood = {(a, m, p): st in STOOD for a, m, p, st, *_ in status_rows}
    status, delay, search = rust_inputs()

    def run(act, mode, pert):
        t, b, top, _ = full[(act, mode, pert)]
        st = status.get((act, mode, pert)) if status else None
        lin = st is not None and st["linear_stable"] == "true"
        return claims.Run.from_trace(list(t), list(b), top, stood[(act, mode, pert)], lin)
    study = {"muscles_none": [run("Muscles", "none", p) for p in perts],
             "muscles_p": [run("Muscles", "P", p) for p in perts], "torque_p": [run("Torque", "P", p) for p in perts],
             "muscles_pid": [run("Muscles", "PID", p) for p in perts], "torque_pid": [run("Torque", "PID", p) for p in perts]}
    v = claims.decide(study, delay, search)
    yes = lambda c: "holds" if c else "does not hold"  # noqa: E731
    strict = "" if status else " (strict verdicts need the Rust results' linear verdicts, e5_status.csv: not found, so none is stable)"
    d = v["c4_delay"]
    md += ["", f"Verdicts by scripts/claims.py (paper's sense / strict){strict}:",
           f"- Claim 3: {yes(v['c3']['paper'])} / {yes(v['c3']['strict'])}",
           f"- Claim 4: {yes(v['c4']['paper'])} / {yes(v['c4']['strict'])} (over 20 s {yes(v['c4_fig'])}, over 60 s {yes(v['c4_long'])})",
           "- Claim 4, delay: " + ("not decided (no Rust e5_delay_*.csv)" if d is None else f"{yes(d['paper'])} / {yes(d['strict'])}"),
           f"- Claim 5: {yes(v['c5']['paper'])} / {yes(v['c5']['strict'])}"
           + ("" if search else " (paper's sense at the paper's gains: no Rust e5_claim5_search.csv)")]
    rust = RUST_RESULTS / "e5_table.csv"
    if rust.exists():
        with open(rust) as fh:
            rr = list(csv.DictReader(fh))
        dd = 0.0
        for r in rr:
            mine = next(x for x in rows if x[0] == r["actuator"] and x[1] == r["controller"] and x[2] == r["perturbation"])
            dd = max(dd, abs(float(r["peak_abs_beta_deg"]) - float(mine[4])))
            assert (r["toppled_at_s"] in ("", "-")) == (mine[3] == "-"), (r, mine)
        md.append(f"\nLargest difference of the 20 s peak |beta| to the Rust master's {rust.name}: {dd:.1e} deg (its 6-decimal rounding: 5e-7).")
    p = plt()
    fig, axes = p.subplots(3, 3, figsize=(13, 9.5), constrained_layout=True, sharex=True)
    for i, mode in enumerate(["none", "P", "PID"]):
        for j, pert in enumerate(perts):
            ax = axes[i][j]
            for k, act in enumerate(["Torque", "Muscles"]):
                t, b, top = res[(act, mode, pert)]
                ax.plot(t[::10], np.degrees(b[::10]), color=COLORS[k], lw=1,
                        label=act + ("" if top is None else f" (toppled {top:.2f} s)"))
            ax.set_title(f"{mode} / {pert}", fontsize=9)
            ax.set_ylabel("beta [deg]", fontsize=8)
            ax.legend(fontsize=7)
            if i == 2:
                ax.set_xlabel("t [s]", fontsize=8)
    save(fig, out, "fig4_beta_grid")
    text = "\n".join(md) + "\n"
    (out / "e5_fig4.md").write_text(text)
    return text


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("what", choices=["all", "e1", "e2", "e3", "e4", "e5"])
    ap.add_argument("--out", default=str(ROOT / "results" / "fmpy"))
    a = ap.parse_args(argv)
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    steps = {"e1": e1, "e2": e2, "e3": e3, "e4": e4, "e5": e5}
    md = []
    for name in (steps if a.what == "all" else [a.what]):
        text = steps[name](out)
        print(text)
        md.append(text)
    if a.what == "all":
        (out / "report.md").write_text("# Reproduction through fmpy\n\n" + "\n".join(md))


if __name__ == "__main__":
    main()
