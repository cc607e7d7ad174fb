#!/usr/bin/env python3
"""E6 (beyond the paper): stability maps of the stance task from large sweeps.

    .venv/bin/python scripts/e6.py files                  # (re)write experiments/e6_*.json from e5_*.json
    .venv/bin/python scripts/e6.py run [--master rust|dask] [--workers 2] [--scheduler ADDR] [--engine fmpy|hill]
    .venv/bin/python scripts/e6.py maps [--results results/e6]   # heat maps + the claims' regions
    .venv/bin/python scripts/e6.py bench [--points 0-599]        # 1 vs 2 workers, Rust and Dask

The three sweeps (each point one co-simulation with the FMUs, 1 ms Gauss-Seidel and 60 s as in
E5: a transient of 30 s and then three periods of the 0.1 Hz sine for the windows of the stance
outcome; the 20 s runs of before read the 0.1 Hz maps on windows of half a period):

- `e6_arm_cocontraction.json` (muscle pair): moment arm r_moment 0.02..0.12 m x co-contraction
  u0 0.02..0.50, for no feedback / P / PID (the paper's muscle gains) x the three perturbations.
  The geometry l_MTC0 and stim_gain stay at the E5 calibration (so u0 changes the muscles' force
  and stiffness at a fixed upright length, and the loop gain of P / PID with them).
- `e6_gains_torque.json`, `e6_gains_muscles.json`: Kp x Kd of the PID controller for each
  actuator, Ki = 0 (PD; its Kd = 0 row is the P controller) and Ki = the paper's value (torque 50,
  muscle 0.3), x the three perturbations. The grids are aligned through stim_gain (E5: muscle
  Kp = 1 has the static torque gain of torque Kp = 500 N m/rad): torque Kp 0..2000 N m/rad in
  steps of 50 and Kd 0..1000 N m s/rad in steps of 25, muscle Kp 0..4, Kd 0..2 in steps of 0.1
  and 0.05; the paper's gains (torque 500 / 500, muscle 1 / 0.3) are grid points.

Each point's status is the stance outcome upright / swaying / growing / toppled / failed
(src/outcome.rs, mirrored by scripts/outcome.py): toppled when the pendulum FMU ends the run at
|theta| = 30 deg; of the runs that reach 60 s, growing when the residual |beta(t) - beta(t - T)|
(T the forcing period, 1 s or 10 s) grows by more than 5 % from the window 40-50 s to 50-60 s,
else upright when the peak |beta| of the last 10 s is within the sway limit of 5 deg, swaying
beyond (an entrained or bounded oscillation, or a lean). The gain maps carry the linear stability boundary of
`hill e6-theory` (results/e6/e6_linear_<actuator>.csv; run by `maps` when missing) and
`e6_agreement.md` counts the cells where simulation and theory agree.
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
ROOT = HERE.parent
EXP = ROOT / "experiments"
STOP = 60.0  # s: outcome.LONG_STOP (src/outcome.rs)
PERTS = [(1, "ramp"), (2, "1 Hz"), (3, "0.1 Hz")]
MODES = [(0, "none"), (1, "P"), (2, "PID")]
PAPER = {"torque": (500.0, 50.0, 500.0), "muscles": (1.0, 0.3, 0.3)}
FILES = ["e6_arm_cocontraction", "e6_gains_torque", "e6_gains_muscles"]


def base(actuator: str) -> dict:
    e = json.loads((EXP / f"e5_{actuator}.json").read_text())
    e["stop"] = STOP
    e["record"] = ["pendulum.beta"]
    e["cases"], e["sweep"], e["events"] = [], {}, []
    return e


def experiment_files() -> dict[str, dict]:
    out = {}
    e = base("muscles")
    kp, ki, kd = PAPER["muscles"]
    e["name"] = "e6_arm_cocontraction"
    e["description"] = ("E6: moment arm x co-contraction of the muscle pair, no feedback / P / PID (paper gains) x "
                        f"ramp / 1 Hz / 0.1 Hz, {STOP:g} s; l_MTC0 and stim_gain as calibrated for E5.")
    e["cases"] = [{"name": f"{m} | {p}", "set": {"ctrl.controller": float(mc), "ctrl.Kp": kp, "ctrl.Ki": ki,
                                                 "ctrl.Kd": kd, "pendulum.perturbation": float(pc)}}
                  for mc, m in MODES for pc, p in PERTS]
    e["sweep"] = {"pendulum.r_moment": [round(0.02 + 0.005 * i, 6) for i in range(21)],
                  "ctrl.u0": [round(0.02 * (i + 1), 6) for i in range(25)]}
    out[e["name"]] = e
    for act, (kp_step, kd_step) in (("torque", (50.0, 25.0)), ("muscles", (0.1, 0.05))):
        e = base(act)
        kp, ki, kd = PAPER[act]
        e["name"] = f"e6_gains_{act}"
        e["description"] = (f"E6: Kp x Kd of the {act} PID controller, Ki = 0 (PD; Kd = 0 is P) and Ki = {ki} (paper), "
                            f"x ramp / 1 Hz / 0.1 Hz, {STOP:g} s; E5 calibration.")
        e["cases"] = [{"name": f"{'PD' if k == 0 else 'PID'} | {p}",
                       "set": {"ctrl.controller": 2.0, "ctrl.Ki": k, "pendulum.perturbation": float(pc)}}
                      for k in (0.0, ki) for pc, p in PERTS]
        e["sweep"] = {"ctrl.Kp": [round(kp_step * i, 10) for i in range(41)],
                      "ctrl.Kd": [round(kd_step * i, 10) for i in range(41)]}
        out[e["name"]] = e
    return out


def cmd_files(_a):
    for name, e in experiment_files().items():
        p = EXP / f"{name}.json"
        p.write_text(json.dumps(e, indent=2) + "\n")
        n = len(e["cases"]) * math.prod(len(v) for v in e["sweep"].values())
        print(f"wrote {p} ({n} points)")


def cmd_run(a):
    out = pathlib.Path(a.results)
    out.mkdir(parents=True, exist_ok=True)
    timings = []
    for name in a.only or FILES:
        f = EXP / f"{name}.json"
        t0 = time.perf_counter()
        if a.master == "rust":
            cmd = [str(ROOT / "target/release/hill"), "sweep", str(f), "--out", str(out / f"{name}.csv"),
                   "--threads", str(a.workers)]
            print(" ".join(cmd), flush=True)
            subprocess.run(cmd, check=True)
        else:
            import sweep
            s = sweep.run_sweep(f, out / f"{name}.csv", a.scheduler, a.workers, a.engine)
            print(s)
        timings.append((name, a.master, a.workers, time.perf_counter() - t0))
    for t in timings:
        print("%s: %s master, %d workers, %.1f s" % t)


def cmd_bench(a):
    """Wall time of the same points with 1 and 2 workers (best of `--repeat`, the machine is
    shared), for the Rust threads and the Dask workers."""
    import os
    import tempfile
    import sweep
    f = EXP / f"{a.file}.json"
    lines = [f"## E6 sweep timing: {a.file}, points {a.points}\n", "| master | workers | wall [s] (best of %d) | all runs [s] | speed-up |" % a.repeat,
             "|---|---|---|---|---|"]
    only = sweep.parse_ranges(a.points)
    for master in a.masters:
        best = {}
        for w in (1, 2):
            runs = []
            for _ in range(a.repeat):
                with tempfile.TemporaryDirectory() as d:
                    out = pathlib.Path(d) / "b.csv"
                    t0 = time.perf_counter()
                    if master == "rust":
                        subprocess.run([str(ROOT / "target/release/hill"), "sweep", str(f), "--out", str(out), "--threads", str(w),
                                        "--points", a.points], check=True, capture_output=True)
                    else:
                        sweep.run_sweep(f, out, workers=w, engine="fmpy", only=only, progress=False)
                    runs.append(time.perf_counter() - t0)
            best[w] = min(runs)
            lines.append(f"| {master} | {w} | {best[w]:.1f} | {', '.join(f'{x:.1f}' for x in runs)} | "
                         f"{'' if w == 1 else f'{best[1] / best[2]:.2f}'} |")
            print(lines[-1], flush=True)
    lines.append(f"\nLoad average after the runs: {os.getloadavg()[0]:.1f} (2 cores, shared with other users).")
    out = pathlib.Path(a.results)
    out.mkdir(parents=True, exist_ok=True)
    (out / f"e6_timing_{a.file}_{'_'.join(a.masters)}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


# -- maps and claims ---------------------------------------------------------------------------

def load(results: pathlib.Path, name: str):
    import sweep
    f = results / f"{name}.csv"
    if not f.exists():
        return None
    _, rows = sweep.read_results(f)
    return rows


def better(a, b) -> bool:
    """Actuator result a did better than b: a standing loop (upright or swaying) beats a growing or
    toppled one; of two standing loops the one with the smaller peak |beta|. A growing or toppled
    loop is never better (issue: toppling later is not better)."""
    (sa, _, pa), (sb, _, pb) = a, b
    if sa in STANDS and sb in ("growing", "toppled"):
        return True
    if sa in STANDS and sb in STANDS:
        return pa < pb
    return False


def outcome(row):
    return (row["status"], float(row["t_end"]), float(row["peak_abs_pendulum.beta"]))


UPRIGHT = ("upright", "swaying", "growing")  # standing at the end of the run
STANDS = ("upright", "swaying")


def linear_grids(out, act, plane, xs, ys):
    """{name: (Z, style)} from e6_linear_<act>.csv for one plane: the worst-branch abscissa, and
    for the muscles also the concentric and the eccentric one."""
    import csv as _csv
    import numpy as np
    f = out / f"e6_linear_{act}.csv"
    if not f.exists():
        return {}
    cols = {"linear": ("abscissa_per_s", {"lw": 1.8})}
    if act == "muscles":
        cols["concentric"] = ("abscissa_concentric", {"lw": 1.0, "ls": "dashed"})
        cols["eccentric"] = ("abscissa_eccentric", {"lw": 1.0, "ls": "dotted"})
    Z = {n: np.full((len(ys), len(xs)), np.nan) for n in cols}
    xi = {x: j for j, x in enumerate(xs)}
    yi = {y: i for i, y in enumerate(ys)}
    for r in _csv.DictReader(open(f)):
        if r["plane"] != plane:
            continue
        j, i = xi.get(float(r["Kp"])), yi.get(float(r["Kd"]))
        if i is None or j is None:
            continue
        for n, (c, _) in cols.items():
            Z[n][i, j] = float(r[c])
    return {n: (Z[n], cols[n][1]) for n in cols}


def linear_arm(out, mode, xs, ys):
    """{"linear": (Z, style)} from e6_linear_arm.csv (columns mode, r_moment, u0, abscissa_per_s:
    the worst-branch rightmost root of the muscle loop at each (r, u0), l_MTC0 fixed) for one
    controller; {} when the file is missing."""
    import csv as _csv
    import numpy as np
    f = out / "e6_linear_arm.csv"
    if not f.exists():
        return {}
    Z = np.full((len(ys), len(xs)), np.nan)
    xi = {x: j for j, x in enumerate(xs)}
    yi = {y: i for i, y in enumerate(ys)}
    for r in _csv.DictReader(open(f)):
        j, i = xi.get(float(r["r_moment"])), yi.get(float(r["u0"]))
        if r["mode"] == mode and i is not None and j is not None:
            Z[i, j] = float(r["abscissa_per_s"])
    return {"linear": (Z, {"lw": 1.8})}


def grid_of(rows, case, xvar, yvar):
    g = {}
    for r in rows.values():
        if r["case"] == case:
            g[(float(r[xvar]), float(r[yvar]))] = outcome(r)
    xs = sorted({k[0] for k in g})
    ys = sorted({k[1] for k in g})
    return xs, ys, g


def cmd_maps(a):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from e6_draw import heat, legend, save, suptitle
    out = pathlib.Path(a.results)
    exp = {n: json.loads((EXP / f"{n}.json").read_text()) for n in FILES}
    sv = exp["e6_gains_muscles"]["start_values"]
    calib = (f"delay {sv['ctrl.delay']:g} s, r = {sv['pendulum.r_moment']:g} m, u0 = {sv['ctrl.u0']:g}, "
             f"stim_gain = {sv['ctrl.stim_gain']:.4f}, l_MTC0 = {sv['pendulum.l_MTC0']:.4f} m")
    md = ["## E6: stability maps (beyond the paper)\n",
          f"Each point is one {STOP:g}-s co-simulation through the FMUs (1 ms Gauss-Seidel, {calib}), classified "
          "(src/outcome.rs) growing (the residual |beta(t) - beta(t - T)|, T = the forcing period, grows by more than "
          "5 % from 40-50 s to 50-60 s), upright (else, and the peak |beta| of 50-60 s within 5 deg), swaying "
          "(beyond 5 deg), toppled (|theta| reached 30 deg) or failed. Colour: peak |beta| in deg (log scale) of the "
          "upright and swaying cells (viridis) and of the growing ones "
          "(orange-red, marked x), grey: toppled, black: failed. Black lines on the gain maps: the linear stability "
          "boundary at the upright (`hill e6-theory`; muscles: solid = every branch of the force-velocity kink "
          "stable, dashed / dotted = both concentric / both eccentric). Stars: the paper's gains / the E5 "
          "calibration.\n"]
    agreement = out / "e6_agreement.md"
    sims = [out / f"{n}.csv" for n in ("e6_gains_torque", "e6_gains_muscles") if (out / f"{n}.csv").exists()]
    if sims and (not agreement.exists() or agreement.stat().st_mtime < max(f.stat().st_mtime for f in sims)):
        subprocess.run([str(ROOT / "target/release/hill"), "e6-theory", "--results", str(out)], check=True,
                       capture_output=True)
    arm = load(out, "e6_arm_cocontraction")
    if arm:
        fig, axes = plt.subplots(3, 3, figsize=(16, 13.5), constrained_layout=True)
        region = {}
        for i, (_, m) in enumerate(MODES):
            for j, (_, p) in enumerate(PERTS):
                xs, ys, g = grid_of(arm, f"{m} | {p}", "pendulum.r_moment", "ctrl.u0")
                lin = linear_arm(out, m, xs, ys)
                heat(axes[i][j], xs, ys, g, f"{m}{'' if m == 'none' else ' (paper gains)'}, {p}", "moment arm r [m]",
                     "co-contraction u0 [1]", [(sv["pendulum.r_moment"], sv["ctrl.u0"], "E5")], lin)
                region[(m, p)] = g
        suptitle(fig, f"E6: moment arm x co-contraction of the muscle pair; rows: controller, columns: perturbation\n"
                      f"l_MTC0 fixed at the E5 calibration's {sv['pendulum.l_MTC0']:.4f} m for every (r, u0) "
                      f"(the calibration grid sets its own), stim_gain {sv['ctrl.stim_gain']:.4f}, delay "
                      f"{sv['ctrl.delay']:g} s")
        legend(fig, linear_names=("linear",) if (out / "e6_linear_arm.csv").exists() else (),
               star="E5 calibration")
        save(fig, out, "e6_arm_cocontraction")
        plt.close(fig)
        # Claim 3: without feedback the muscle-driven pendulum does not topple (all perturbations).
        keys = sorted(region[("none", "ramp")])
        ok = [k for k in keys if all(region[("none", p)].get(k, ("x",))[0] in UPRIGHT for _, p in PERTS)]
        ok_s = [k for k in keys if all(region[("none", p)].get(k, ("x",))[0] == "upright" for _, p in PERTS)]
        md.append(f"**Claim 3** (no feedback, the muscles do not topple, all three perturbations) holds at "
                  f"{len(ok)} of {len(keys)} (r, u0) points (standing at {STOP:g} s); the loop is upright (within 5 deg) in "
                  f"all three at {len(ok_s)}. Co-contraction values u0 that keep it upright in all three perturbations, per moment "
                  f"arm (no feedback; and with the paper's P and PID muscle gains):\n")
        md.append("| r [m] | u0 upright, no feedback | P | PID |")
        md.append("|---|---|---|---|")
        for r in sorted({k[0] for k in keys}):
            us = sorted(k[1] for k in keys if k[0] == r)
            cells = []
            for m in ("none", "P", "PID"):
                up = [u for u in us if all(region[(m, p)].get((r, u), ("x",))[0] == "upright" for _, p in PERTS)]
                cells.append(ranges(up, us))
            md.append(f"| {r:g} | " + " | ".join(cells) + " |")
        md.append("")
    gains = {act: load(out, f"e6_gains_{act}") for act in ("torque", "muscles")}
    for act, rows in gains.items():
        if not rows:
            continue
        fig, axes = plt.subplots(2, 3, figsize=(16, 10.5), constrained_layout=True)
        kp, ki, kd = PAPER[act]
        xu, yu = ("N m/rad", "N m s/rad") if act == "torque" else ("1/rad", "s/rad")
        names = ()
        for i, plane in enumerate(("PD", "PID")):
            for j, (_, p) in enumerate(PERTS):
                xs, ys, g = grid_of(rows, f"{plane} | {p}", "ctrl.Kp", "ctrl.Kd")
                marks = [(kp, 0.0, "P (paper)")] if plane == "PD" else [(kp, kd, "PID (paper)")]
                lin = linear_grids(out, act, plane, xs, ys)
                names = tuple(lin) or names
                heat(axes[i][j], xs, ys, g, f"{plane} (Ki = {0 if plane == 'PD' else ki:g}), {p}",
                     f"Kp [{xu}]", f"Kd [{yu}]", marks, lin)
        what = (f"torque generator, delay {sv['ctrl.delay']:g} s" if act == "torque"
                else f"muscle pair\n{calib}")
        suptitle(fig, f"E6: Kp x Kd of the {what}; rows: PD / PID plane, columns: perturbation")
        legend(fig, linear_names=names)
        save(fig, out, f"e6_gains_{act}")
        plt.close(fig)
    if (out / "e6_agreement.md").exists():
        md.append((out / "e6_agreement.md").read_text())
    if gains["torque"] and gains["muscles"]:
        md += claims_4_5(out, gains, plt)
    (out / "e6_maps.md").write_text("\n".join(md) + "\n")
    print("\n".join(md))


def claims_4_5(out, gains, plt):
    """Compare the actuators cell by cell at equivalent gains (muscle gain x 500 = torque gain)."""
    import numpy as np
    from e6_draw import FONT, half_cell, save, style
    md = []
    idx = {}
    for act, rows in gains.items():
        for r in rows.values():
            plane, p = r["case"].split(" | ")
            scale = 1.0 if act == "torque" else 500.0
            key = (plane, p, round(float(r["ctrl.Kp"]) * scale, 6), round(float(r["ctrl.Kd"]) * scale, 6))
            idx.setdefault(key, {})[act] = outcome(r)
    fig, axes = plt.subplots(1, 2, figsize=(14, 6), constrained_layout=True)
    for ax, plane in zip(axes, ("PD", "PID")):
        keys = sorted({(k[2], k[3]) for k in idx if k[0] == plane})
        kps = sorted({k[0] for k in keys})
        kds = sorted({k[1] for k in keys})
        if not keys:
            ax.set_title(f"{plane}: no cell has both actuators yet", fontsize=FONT["panel"])
            continue
        Z = np.full((len(kds), len(kps)), np.nan)
        for (x, y) in keys:
            o = [idx.get((plane, p, x, y), {}) for _, p in PERTS]
            if any(len(d) < 2 for d in o):
                continue
            m_all = all(better(d["muscles"], d["torque"]) for d in o)
            t_all = all(better(d["torque"], d["muscles"]) for d in o)
            Z[kds.index(y), kps.index(x)] = 2 if m_all else (0 if t_all else 1)
        dx, dy = half_cell(kps), half_cell(kds)
        import matplotlib.colors as mcolors
        ax.imshow(Z, origin="lower", aspect="auto", extent=[kps[0] - dx, kps[-1] + dx, kds[0] - dy, kds[-1] + dy],
                  cmap=mcolors.ListedColormap(["tab:blue", "0.85", "tab:orange"]), vmin=-0.5, vmax=2.5, interpolation="nearest")
        if plane == "PD":
            ax.plot([500], [0], "k*", ms=12)
            ax.annotate("P (paper)", (500, 0), xytext=(4, 6), textcoords="offset points", fontsize=FONT["note"])
        else:
            ax.plot([500], [500], "k*", ms=12)
            ax.annotate("torque PID (paper)", (500, 500), xytext=(4, 6), textcoords="offset points",
                        fontsize=FONT["note"])
            ax.plot([500], [150], "kP", ms=9)
            ax.annotate("muscle PID (paper)", (500, 150), xytext=(4, -14), textcoords="offset points",
                        fontsize=FONT["note"])
        style(ax, f"{plane}: orange muscles better, blue torque better\n(all 3 perturbations), grey mixed",
              "Kp, torque-equivalent [N m/rad] (muscle Kp x 500)", "Kd, torque-equivalent [N m s/rad]")
        def bbox(code):
            ii, jj = np.nonzero(Z == code)
            keep = (ii > 0) | (jj > 0)  # Kp = Kd = 0: the torque generator idles on its unstable equilibrium
            ii, jj = ii[keep], jj[keep]
            if len(ii) == 0:
                return "nowhere"
            return f"Kp {kps[jj.min()]:g}-{kps[jj.max()]:g}, Kd {kds[ii.min()]:g}-{kds[ii.max()]:g}"
        n = np.sum(~np.isnan(Z))
        frac_m = np.nansum(Z == 2) / n if n else float("nan")
        frac_t = np.nansum(Z == 0) / n if n else float("nan")
        if plane == "PD":
            row0 = [x for x in kps if all(better(idx[(plane, p, x, 0.0)]["muscles"], idx[(plane, p, x, 0.0)]["torque"])
                                          for _, p in PERTS if (plane, p, x, 0.0) in idx and len(idx[(plane, p, x, 0.0)]) == 2)]
            md.append(f"**Claim 4** (P: the muscles do better than the torque generator for all three perturbations), strictly "
                      f"(a growing or toppled loop is never better; the report's paper-sense verdict compares the time "
                      f"upright first): on the "
                      f"P line (Kd = 0, Ki = 0) it holds for torque-equivalent Kp in {ranges(row0, kps)} N m/rad "
                      f"(paper: 500, i.e. muscle Kp = 1: {'holds' if 500.0 in row0 else 'does not hold'}). Over the whole PD "
                      f"plane the muscles do better in {100 * frac_m:.0f} % of the cells, the torque generator in {100 * frac_t:.0f} % "
                      f"(within {bbox(0)}: where its PD loop is stable with margin; muscles: the rest, where the torque "
                      f"generator topples).\n")
        else:
            d = [idx.get((plane, p, 500.0, 500.0), {}) for _, p in PERTS]
            dm = [idx.get((plane, p, 500.0, 150.0), {}) for _, p in PERTS]
            paper_t = all(len(x) == 2 for x in d) and all(
                better(x["torque"], y["muscles"]) for x, y in zip(d, dm) if "torque" in x and "muscles" in y)
            md.append(f"**Claim 5** (PID: the torque generator does better), strictly as claim 4, at equal torque-equivalent Kp and Kd with "
                      f"each actuator's paper Ki (torque 50, muscle 0.3 = 150 torque-equivalent): the torque generator "
                      f"does better for all three perturbations in {100 * frac_t:.0f} % of the cells (within {bbox(0)}), "
                      f"the muscles in {100 * frac_m:.0f} %. At the paper's gains (torque 500/50/500 against muscle 1/0.3/0.3): "
                      f"{'holds' if paper_t else 'does not hold'}.\n")
    save(fig, out, "e6_claims_4_5")
    plt.close(fig)
    return md


def ranges(vals, grid) -> str:
    """Contiguous runs of grid values, e.g. '100-450, 600'."""
    if not vals:
        return "no value"
    s = set(vals)
    runs, cur = [], []
    for g in grid:
        if g in s:
            cur.append(g)
        elif cur:
            runs.append(cur)
            cur = []
    if cur:
        runs.append(cur)
    return ", ".join(f"{r[0]:g}" if len(r) == 1 else f"{r[0]:g}-{r[-1]:g}" for r in runs)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("files").set_defaults(fn=cmd_files)
    r = sub.add_parser("run")
    r.add_argument("--master", choices=["rust", "dask"], default="rust")
    r.add_argument("--workers", type=int, default=2)
    r.add_argument("--scheduler")
    r.add_argument("--engine", choices=["fmpy", "hill"], default="fmpy")
    r.add_argument("--results", default=str(ROOT / "results" / "e6"))
    r.add_argument("--only", nargs="*", choices=FILES)
    r.set_defaults(fn=cmd_run)
    b = sub.add_parser("bench")
    b.add_argument("--file", default="e6_gains_muscles", choices=FILES)
    b.add_argument("--points", default="0-599")
    b.add_argument("--repeat", type=int, default=3)
    b.add_argument("--masters", nargs="*", default=["rust", "dask"], choices=["rust", "dask"])
    b.add_argument("--results", default=str(ROOT / "results" / "e6"))
    b.set_defaults(fn=cmd_bench)
    m = sub.add_parser("maps")
    m.add_argument("--results", default=str(ROOT / "results" / "e6"))
    m.set_defaults(fn=cmd_maps)
    a = ap.parse_args(argv)
    a.fn(a)


if __name__ == "__main__":
    main()
