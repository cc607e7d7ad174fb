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
PEAK_NORM = (0.05, 30.0)  # deg, log colour scale of the peak |beta| (30 deg: the topple angle)


def half_cell(v) -> float:
    """Half the spacing of a sorted grid axis, for the image extent; 0.5 on an axis of one value
    (a partial map of one row or column)."""
    return (v[1] - v[0]) / 2 if len(v) > 1 else 0.5


def heat(ax, xs, ys, grid, title, xlabel, ylabel, marks=(), linear=None):
    """grid[(x, y)] = (status, t_end, peak). Colour: peak |beta| (deg, log) of the upright and swaying cells
    (viridis) and of the growing ones (orange-red, marked x), grey where toppled, black where failed.
    `linear`: {name: (Z, style)} with Z[i, j] the rightmost real part at (xs[j], ys[i]); its zero
    contour (the linear stability boundary) is drawn over the cells."""
    import matplotlib.colors as mcolors
    import numpy as np
    if not xs or not ys:
        ax.set_title(f"{title} (no results yet)", fontsize=9)
        return None
    S = np.full((len(ys), len(xs)), np.nan)
    G = np.full((len(ys), len(xs)), np.nan)
    T = np.zeros((len(ys), len(xs)))
    for i, y in enumerate(ys):
        for j, x in enumerate(xs):
            st, t, p = grid.get((x, y), ("missing", 0, 0))
            if st in STANDS:
                S[i, j] = max(math.degrees(p), PEAK_NORM[0])
            elif st == "growing":
                G[i, j] = max(math.degrees(p), PEAK_NORM[0])
            T[i, j] = {"upright": 0, "swaying": 0, "growing": 0, "toppled": 1, "failed": 2}.get(st, 3)
    dx, dy = half_cell(xs), half_cell(ys)
    ext = [xs[0] - dx, xs[-1] + dx, ys[0] - dy, ys[-1] + dy]
    cat = mcolors.ListedColormap(["white", "0.6", "black", "white"])
    ax.imshow(T, origin="lower", extent=ext, aspect="auto", cmap=cat, vmin=-0.5, vmax=3.5, interpolation="nearest")
    norm = mcolors.LogNorm(*PEAK_NORM)
    im_s = ax.imshow(S, origin="lower", extent=ext, aspect="auto", cmap="viridis", norm=norm, interpolation="nearest")
    im_g = ax.imshow(G, origin="lower", extent=ext, aspect="auto", cmap="OrRd", norm=norm, interpolation="nearest")
    gi, gj = np.nonzero(~np.isnan(G))
    if len(gi):  # hatch the growing cells, so they read as such also in greyscale
        ax.scatter([xs[j] for j in gj], [ys[i] for i in gi], marker="x", s=4, c="k", linewidths=0.4)
    for name, (Z, style) in (linear or {}).items():
        if np.nanmin(Z) < 0 < np.nanmax(Z):
            ax.contour(xs, ys, Z, levels=[0.0], colors="k", linewidths=style.get("lw", 1.6),
                       linestyles=style.get("ls", "solid"))
    for (x, y, label) in marks:
        ax.plot([x], [y], marker="*", ms=13, mec="white", mfc="tab:red", ls="")
        ax.annotate(label, (x, y), xytext=(4, 4), textcoords="offset points", color="tab:red", fontsize=7)
    ax.set_title(title, fontsize=9)
    ax.set_xlabel(xlabel, fontsize=8)
    ax.set_ylabel(ylabel, fontsize=8)
    ax.tick_params(labelsize=7)
    return im_s, im_g


def legend_and_bars(fig, axes, ims, linear_names=()):
    """The two colour bars (standing / growing peak |beta|) and a legend of the categories and the
    linear boundaries, outside the panels."""
    import matplotlib.lines as mlines
    import matplotlib.patches as mpatches
    if ims is None:
        return
    im_s, im_g = ims
    fig.colorbar(im_s, ax=axes, shrink=0.45, pad=0.01, label="peak |beta| [deg], upright / swaying")
    fig.colorbar(im_g, ax=axes, shrink=0.45, pad=0.01, label="peak |beta| [deg], growing (x)")
    handles = [mpatches.Patch(color="0.6", label=f"toppled (|theta| = 30 deg before {STOP:g} s)"),
               mpatches.Patch(color="black", label="failed"),
               mpatches.Patch(facecolor=im_g.cmap(0.6), label="growing: residual grows > 5 % per 10 s (x)")]
    styles = {"linear": ("solid", "linear stability boundary (Re s = 0)"),
              "concentric": ("dashed", "boundary, both muscles concentric"),
              "eccentric": ("dotted", "boundary, both muscles eccentric")}
    for n in linear_names:
        ls, lab = styles[n]
        handles.append(mlines.Line2D([], [], color="k", ls=ls, label=lab))
    handles.append(mlines.Line2D([], [], color="tab:red", marker="*", ls="", label="paper's gains / E5 calibration"))
    fig.legend(handles=handles, loc="outside lower center", ncol=min(len(handles), 4), fontsize=8, frameon=False)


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


def grid_of(rows, case, xvar, yvar):
    g = {}
    for r in rows.values():
        if r["case"] == case:
            g[(float(r[xvar]), float(r[yvar]))] = outcome(r)
    xs = sorted({k[0] for k in g})
    ys = sorted({k[1] for k in g})
    return xs, ys, g


def save(fig, out, stem):
    for ext in ("png", "svg"):
        fig.savefig(out / f"{stem}.{ext}", dpi=130, bbox_inches="tight")


def cmd_maps(a):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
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
        fig, axes = plt.subplots(3, 3, figsize=(15, 12), constrained_layout=True)
        region, ims = {}, None
        for i, (_, m) in enumerate(MODES):
            for j, (_, p) in enumerate(PERTS):
                xs, ys, g = grid_of(arm, f"{m} | {p}", "pendulum.r_moment", "ctrl.u0")
                ims = heat(axes[i][j], xs, ys, g, f"muscles, {m}{'' if m == 'none' else ' (paper gains)'} / {p}", "moment arm r [m]",
                           "co-contraction u0 [1]", [(0.08, 0.06, "E5")]) or ims
                region[(m, p)] = g
        fig.suptitle(f"E6: moment arm x co-contraction, muscle pair, delay {sv['ctrl.delay']:g} s, "
                     f"stim_gain {sv['ctrl.stim_gain']:.4f}, l_MTC0 {sv['pendulum.l_MTC0']:.4f} m", fontsize=11)
        legend_and_bars(fig, axes, ims)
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
        fig, axes = plt.subplots(2, 3, figsize=(16, 9.5), constrained_layout=True)
        kp, ki, kd = PAPER[act]
        xu, yu = ("N m/rad", "N m s/rad") if act == "torque" else ("1/rad", "s/rad")
        ims, names = None, ()
        for i, plane in enumerate(("PD", "PID")):
            for j, (_, p) in enumerate(PERTS):
                xs, ys, g = grid_of(rows, f"{plane} | {p}", "ctrl.Kp", "ctrl.Kd")
                marks = [(kp, 0.0, "P (paper)")] if plane == "PD" else [(kp, kd, "PID (paper)")]
                lin = linear_grids(out, act, plane, xs, ys)
                names = tuple(lin) or names
                ims = heat(axes[i][j], xs, ys, g, f"{act}, {plane} (Ki = {0 if plane == 'PD' else ki:g}) / {p}",
                           f"Kp [{xu}]", f"Kd [{yu}]", marks, lin) or ims
        what = f"torque generator, delay {sv['ctrl.delay']:g} s" if act == "torque" else f"muscle pair ({calib})"
        fig.suptitle(f"E6: Kp x Kd, {what}, {STOP:g} s runs", fontsize=11)
        legend_and_bars(fig, axes, ims, names)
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
    md = []
    idx = {}
    for act, rows in gains.items():
        for r in rows.values():
            plane, p = r["case"].split(" | ")
            scale = 1.0 if act == "torque" else 500.0
            key = (plane, p, round(float(r["ctrl.Kp"]) * scale, 6), round(float(r["ctrl.Kd"]) * scale, 6))
            idx.setdefault(key, {})[act] = outcome(r)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), constrained_layout=True)
    for ax, plane in zip(axes, ("PD", "PID")):
        keys = sorted({(k[2], k[3]) for k in idx if k[0] == plane})
        kps = sorted({k[0] for k in keys})
        kds = sorted({k[1] for k in keys})
        if not keys:
            ax.set_title(f"{plane}: no cell has both actuators yet", fontsize=8)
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
            ax.annotate("P (paper)", (500, 0), xytext=(4, 6), textcoords="offset points", fontsize=8)
        else:
            ax.plot([500], [500], "k*", ms=12)
            ax.annotate("torque PID (paper)", (500, 500), xytext=(4, 6), textcoords="offset points", fontsize=8)
            ax.plot([500], [150], "kP", ms=9)
            ax.annotate("muscle PID (paper)", (500, 150), xytext=(4, -12), textcoords="offset points", fontsize=8)
        ax.set_title(f"{plane}: orange muscles better, blue torque better (all 3 perturbations), grey mixed", fontsize=8)
        ax.set_xlabel("Kp, torque-equivalent [N m/rad] (muscle Kp x 500)", fontsize=8)
        ax.set_ylabel("Kd, torque-equivalent [N m s/rad]", fontsize=8)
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
            md.append(f"**Claim 4** (P: the muscles do better than the torque generator for all three perturbations): on the "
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
            md.append(f"**Claim 5** (PID: the torque generator does better), at equal torque-equivalent Kp and Kd with "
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
