#!/usr/bin/env python3
"""Parameter sweeps on Dask (E6): every point of an experiment file (cases x the cartesian product
of its "sweep", in the order of the Rust master's `Prepared::points`) is one co-simulation.

    .venv/bin/python scripts/sweep.py FILE [--out results/e6/<name>.csv] [--workers 2]
                                           [--scheduler tcp://host:8786] [--engine fmpy|hill]

- Cluster: an in-process `dask.distributed.LocalCluster` (`--workers` processes, one thread each)
  by default, or the existing cluster at `--scheduler`. The scripts `cosim.py` and `sweep.py` are
  sent to the workers with `Client.upload_file`, and the FMU archives travel with the tasks, so the
  workers need only the Python packages of requirements.txt (fmpy, numpy, dask, distributed).
- Engines: `fmpy` (default) runs each point with the Python master of `scripts/cosim.py` on
  fmpy's FMU2Slave; `hill` makes each task call `hill sweep --points ...` (the Rust master;
  the workers then need the `hill` binary and the FMUs at the same paths, e.g. a local cluster).
- Results: one CSV line per point, appended as soon as its task returns (the same file format as
  `hill sweep`, see src/sweep/mod.rs): index, case, the sweep variables, status, t_end,
  peak |metric|, peak_late, residual_early, residual_late, steady_amplitude, steady_phase,
  time_within_limit, error. The status is the stance outcome of `outcome.py`, a line-by-line
  mirror of src/outcome.rs (the one definition; see its doc): toppled (the pendulum FMU ended the
  run), failed (an error, or too short), else growing when the residual beta(t) - beta(t - T)
  (T the forcing period) grows by more than 5 % from the window before the last 10 s (whole
  forcing periods) to the last 10 s, upright when the peak |beta| of the last window is within
  5 deg, swaying beyond. A point that fails (e.g. a parameter the FMU refuses) is reported
  `failed` with its error and the sweep goes on; a task lost with its worker marks its points
  failed. A restarted sweep reads the file and skips the points already in it (resume);
  resuming recomputes every upright / swaying / growing line's status from its columns, and
  converts a file of an older format (`upright` without drift columns, or `settled` / `growing`
  with them: their toppled and failed lines are kept, the other points run again);
  `--retry-failed` recomputes the failed ones. A copy of the experiment file is kept as
  `<out>.experiment.json`, and resuming with a changed file is refused.
- Ctrl-C stops the sweep: the cluster is closed, and the process ends within SHUTDOWN_GRACE
  (30 s) even when a worker does not close (one blocked in a point); the lines written stay (each
  is flushed when written) and a rerun resumes. Exit code 130.
- Test hook: with HILL_SWEEP_GATE=<path> in the environment, the fmpy engine waits before each
  point whose index is at least HILL_SWEEP_GATE_FROM until the file <path> exists, and marks
  that it waits by creating <path>.waiting (the interrupt test of tests/python/test_e6_sweep.py
  uses it to interrupt a sweep at a known point).
"""
from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import tempfile
import threading
import time

HERE = pathlib.Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import cosim  # noqa: E402
import outcome  # noqa: E402

ROOT = HERE.parent
HILL = ROOT / "target" / "release" / "hill"


# -- the file format (same as src/sweep.rs) -----------------------------------------------------

def quote(s: str) -> str:
    s = s.replace("\n", " ").replace("\r", " ")
    if any(c in s for c in ',"') or s.startswith(" ") or s.endswith(" ") or s == "":
        return '"' + s.replace('"', '""') + '"'
    return s


def parse_csv_line(line: str) -> list[str]:
    out, cur, quoted, i = [], [], False, 0
    while i < len(line):
        c = line[i]
        if quoted:
            if c == '"':
                if i + 1 < len(line) and line[i + 1] == '"':
                    cur.append('"')
                    i += 1
                else:
                    quoted = False
            else:
                cur.append(c)
        elif c == '"':
            quoted = True
        elif c == ",":
            out.append("".join(cur))
            cur = []
        else:
            cur.append(c)
        i += 1
    out.append("".join(cur))
    return out


def value_text(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    return cosim.fmt(float(v))


def header(sweep_vars, metric) -> list[str]:
    return ["index", "case", *sweep_vars, "status", "t_end", f"peak_abs_{metric}", *MEASURE_COLUMNS, "error"]


def legacy_headers(sweep_vars, metric) -> list[list[str]]:
    """The headers of the older files (no measure columns; without and with the drift columns),
    converted on resume."""
    base = [h for h in header(sweep_vars, metric) if h not in MEASURE_COLUMNS]
    return [base, base[:-1] + list(DRIFT_COLUMNS) + base[-1:]]


def csv_line(o: dict) -> str:
    d = o.get("measures", NO_MEASURES)
    cells = [str(o["index"]), quote(o["case"]), *[value_text(v) for v in o["values"]], o["status"],
             cosim.fmt(o["t_end"]), cosim.fmt(o["peak_abs"]), *[cosim.fmt(x) for x in d], quote(o["error"])]
    return ",".join(cells) + "\n"


# -- the status (outcome.py, mirror of src/outcome.rs) -------------------------------------------

NAN = float("nan")
STATUSES = outcome.STATUSES
MEASURE_COLUMNS = ("peak_late", "residual_early", "residual_late", "steady_amplitude", "steady_phase",
                   "time_within_limit")
NO_MEASURES = (NAN,) * 6
DRIFT_COLUMNS = ("drift_1s_early", "drift_1s_late", "drift_10s_early", "drift_10s_late")


def measure_cells(m: dict) -> tuple:
    """The measure columns of an outcome.classify result (as `measure_cells` of src/sweep/mod.rs)."""
    a, p = m["steady"] if m["steady"] is not None else (NAN, NAN)
    return m["late_peak"], m["early"], m["late"], a, p, m["time_within_limit"]


def forcing_code(point: dict) -> int:
    """The point's pendulum.perturbation code (0 when not set)."""
    return outcome.forcing_code(point.get("pendulum.perturbation", 0.0))


def read_results(path) -> tuple[list[str], dict[int, dict]]:
    """Header and rows of a results file (the last line of each index wins), as dicts."""
    lines = pathlib.Path(path).read_text().splitlines()
    if not lines:
        return [], {}
    head = parse_csv_line(lines[0])
    rows = {}
    for line in lines[1:]:
        cells = parse_csv_line(line)
        if len(cells) == len(head) and cells[0].isdigit():
            rows[int(cells[0])] = dict(zip(head, cells))
    return head, rows


def read_done(path: pathlib.Path, head: list, legacy: list[list], pts, sweep_vars, retry_failed=False) -> set[int]:
    """Indices already in the results file; a truncated last line (interrupted write) is cut off.
    Refuses a file of another sweep. Recomputes the status of every line from its columns and
    converts a file of the older format (as src/sweep/mod.rs); rewrites the file if a line changed."""
    done: set[int] = set()
    if not path.exists():
        return done
    data = path.read_bytes()
    if not data:
        return done
    keep = data.rfind(b"\n") + 1
    if keep < len(data):
        with open(path, "r+b") as fh:
            fh.truncate(keep)
        data = data[:keep]
    lines = data.decode().splitlines()
    if not lines:
        return done
    head_line = ",".join(quote(h) for h in head)
    legacy_width = None  # the width of an older format's lines, or None for the current one
    if lines[0] != head_line:
        for old in legacy:
            if lines[0] == ",".join(quote(h) for h in old):
                legacy_width = len(old)
                break
        else:
            raise cosim.CosimError(f"{path} has the header\n  {lines[0]}\nnot the one of this sweep\n  {head_line}\n"
                                   "(another sweep's results? use another --out)")
    rewritten, changed, s_col = [head_line], legacy_width is not None, 2 + len(sweep_vars)
    for ln, line in enumerate(lines[1:], start=2):
        cells = parse_csv_line(line)
        bad = cosim.CosimError(f"{path}:{ln}: not a results line of this sweep: {line}")
        try:
            k = int(cells[0])
            case, s = pts[k]
        except (ValueError, IndexError):
            raise bad from None
        if len(cells) != (legacy_width or len(head)) or cells[1] != case:
            raise bad
        for j, v in enumerate(sweep_vars):
            want = value_text(s[v]) if v in s else ""
            if cells[2 + j] != want:
                raise cosim.CosimError(f"{path}:{ln}: point {k} has {v} = {cells[2 + j]} in the file but {want} "
                                       "in the experiment (another sweep's results?)")
        if legacy_width is not None:
            if cells[s_col] not in ("toppled", "failed"):
                if cells[s_col] not in ("upright", "settled", "growing"):
                    raise bad
                done.discard(k)  # the older test: the point runs again (the measures need the trace)
                continue
            cells = cells[:s_col + 3] + ["NaN"] * len(MEASURE_COLUMNS) + cells[-1:]
        else:
            if cells[s_col] not in STATUSES:
                raise bad
            if cells[s_col] in ("upright", "swaying", "growing"):
                try:
                    num = [float(c) for c in cells[s_col + 3:s_col + 6]]
                except ValueError:
                    raise bad from None
                now = outcome.decide(num[1], num[2], num[0])
                if now != cells[s_col]:
                    cells[s_col] = now
                    changed = True
        rewritten.append(",".join(quote(c) for c in cells))
        if cells[s_col] == "failed" and retry_failed:
            done.discard(k)
        else:
            done.add(k)
    if changed:
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text("\n".join(rewritten) + "\n")
        tmp.replace(path)
    return done


def experiment_copy(out: pathlib.Path) -> pathlib.Path:
    return out.with_name(out.name + ".experiment.json")


def check_experiment_copy(out: pathlib.Path, file: pathlib.Path):
    """The first run keeps a copy of the experiment file beside the results (as `hill sweep`); a
    resume with a file of other content is refused."""
    copy = experiment_copy(out)
    text = file.read_text()
    if copy.exists():
        if json.loads(copy.read_text()) != json.loads(text):
            raise cosim.CosimError(f"{out} was computed from another experiment: {copy} differs from {file} "
                                   "(another sweep's results? use another --out)")
    else:
        tmp = copy.with_name(copy.name + ".tmp")
        tmp.write_text(text)
        tmp.replace(copy)


# -- the worker side ----------------------------------------------------------------------------

_CACHE: dict = {}


def _fmu_files(spec) -> dict:
    """Write the FMU archives of a task spec to this worker's temp dir once (by content hash)."""
    d = pathlib.Path(tempfile.gettempdir()) / f"hill-sweep-fmus-{os.getuid()}"
    d.mkdir(parents=True, exist_ok=True)
    paths = {}
    for inst, (digest, blob) in spec["fmu_blobs"].items():
        p = d / f"{digest}.fmu"
        if not p.exists():
            tmp = p.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_bytes(blob)
            tmp.replace(p)
        paths[inst] = str(p)
    return paths


def classify(r: cosim.RunResult, metric_col: int, start: float, stop: float, step: float, code: int = 0):
    """(status, t_end, peak |metric|, measures, error) of one run (as `classify` of src/sweep/mod.rs)."""
    values = [row[metric_col] for row in r.rows]
    if r.ended_early is None:
        end, t_end, err = "reached", stop, ""
    else:
        t_end, why = r.ended_early
        end, err = ("toppled", "") if "fmi2Terminated = true" in why else ("failed", why)
    m = outcome.classify(values, start, step, code, end, t_end)
    if m["status"] == "failed" and not err:
        err = f"the run of {len(values)} samples is too short to classify (or not finite)"
    return m["status"], t_end, m["peak"], measure_cells(m), err


def _prepared(spec):
    key = spec["key"]
    if key not in _CACHE:
        exp = dict(spec["exp"])
        exp["fmus"] = _fmu_files(spec)
        _CACHE.clear()  # one sweep per worker at a time
        _CACHE[key] = cosim.Prepared(cosim.normalize(exp, pathlib.Path(spec["path"])))
    return _CACHE[key]


def run_points_fmpy(spec, indices) -> list[str]:
    """Run points with the Python master; every point gives one CSV line (errors included)."""
    prep = _prepared(spec)
    pts = prep.points()
    metric_col = prep.record_names.index(spec["metric"])
    lines = []
    gate, gate_from = os.environ.get("HILL_SWEEP_GATE"), int(os.environ.get("HILL_SWEEP_GATE_FROM", "0"))
    for k in indices:
        if gate and k >= gate_from and not os.path.exists(gate):  # the test hook of the module doc
            pathlib.Path(gate + ".waiting").touch()
            while not os.path.exists(gate):
                time.sleep(0.01)
        case, s = pts[k]
        values = [s.get(v, float("nan")) for v in spec["sweep_vars"]]
        try:
            r = prep.run(s)
            status, t_end, peak, d, err = classify(r, metric_col, prep.exp.get("start", 0.0), prep.exp["stop"],
                                                   prep.exp["step"], forcing_code(s))
        except Exception as e:  # a failed point never stops the sweep
            status, t_end, peak, d, err = "failed", NAN, NAN, NO_MEASURES, f"{type(e).__name__}: {e}"
        lines.append(csv_line(dict(index=k, case=case, values=values, status=status, t_end=t_end,
                                   peak_abs=peak, measures=d, error=err)))
    return lines


def run_points_hill(spec, indices) -> list[str]:
    """Run points with the Rust master (`hill sweep --points`), one thread per task."""
    with tempfile.TemporaryDirectory() as d:
        out = pathlib.Path(d) / "part.csv"
        ranges = ",".join(str(k) for k in indices)
        cmd = [spec["hill"], "sweep", spec["path"], "--out", str(out), "--threads", "1", "--metric",
               spec["metric"], "--points", ranges]
        p = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "HILL_FMU_DIR": spec["fmu_dir"]})
        if p.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed: {p.stderr.strip()}")
        return out.read_text().splitlines(keepends=True)[1:]


# -- the client side ----------------------------------------------------------------------------

def make_spec(file, fmu_dir=None, metric=None, engine="fmpy"):
    file = pathlib.Path(file).resolve()
    exp = cosim.load_experiment(file)
    fmu_dir = pathlib.Path(fmu_dir) if fmu_dir else cosim.DEFAULT_FMU_DIR
    metric = metric or (exp["record"][0] if exp["record"] else None)
    if metric is None or metric not in exp["record"]:
        raise cosim.CosimError(f"metric {metric!r} is not a recorded variable of {file}")
    blobs = {}
    for inst, spec in exp["fmus"].items():
        p = pathlib.Path(spec) if spec.endswith(".fmu") else fmu_dir / f"{spec}.fmu"
        if spec.endswith(".fmu") and not p.is_absolute():
            p = file.parent / p
        blob = p.read_bytes()
        blobs[inst] = (hashlib.sha256(blob).hexdigest()[:16], blob)
    raw = {k: v for k, v in exp.items() if not k.startswith("_")}
    key = hashlib.sha256((json.dumps(raw, sort_keys=True) + "".join(d for d, _ in blobs.values())).encode()).hexdigest()
    return {"key": key, "exp": raw, "path": str(file), "fmu_blobs": blobs, "metric": metric,
            "sweep_vars": sorted(exp["sweep"]), "hill": str(HILL), "fmu_dir": str(fmu_dir.resolve()), "engine": engine}


def run_sweep(file, out=None, scheduler=None, workers=2, engine="fmpy", chunk=None, metric=None,
              only=None, retry_failed=False, fmu_dir=None, progress=True, client=None):
    """Run (or resume) a sweep on Dask; returns a summary dict."""
    from dask.distributed import Client, LocalCluster, as_completed

    t_start = time.perf_counter()
    spec = make_spec(file, fmu_dir, metric, engine)
    exp = cosim.normalize(dict(spec["exp"]), pathlib.Path(spec["path"]))
    pts = cosim.points(exp)
    out = pathlib.Path(out) if out else ROOT / "results" / "e6" / f"{exp['name']}.csv"
    out.parent.mkdir(parents=True, exist_ok=True)
    head, legacy = header(spec["sweep_vars"], spec["metric"]), legacy_headers(spec["sweep_vars"], spec["metric"])
    header_line = ",".join(quote(h) for h in head)
    wanted = list(range(len(pts))) if only is None else list(only)
    bad = [k for k in wanted if not 0 <= k < len(pts)]
    if bad:
        raise cosim.CosimError(f"point index {bad[0]} out of range (the sweep has {len(pts)} points)")
    check_experiment_copy(out, pathlib.Path(spec["path"]))
    done = read_done(out, head, legacy, pts, spec["sweep_vars"], retry_failed)
    todo = [k for k in wanted if k not in done]
    skipped = len(wanted) - len(todo)
    with open(out, "a") as fh:
        if fh.tell() == 0:
            fh.write(header_line + "\n")
    computed = failed = 0
    own_cluster = None
    n_workers = workers
    if todo:
        if client is None:
            if scheduler:
                client = Client(scheduler)
            else:
                os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(HERE), os.environ.get("PYTHONPATH")]))
                own_cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                           dashboard_address=None, silence_logs=40)
                client = Client(own_cluster)
        try:
            n_workers = len(client.scheduler_info()["workers"]) or workers
            if scheduler:
                # A remote cluster gets the two scripts; local workers import them from HERE (the
                # scheduler of an in-process cluster would re-import an uploaded module in this
                # process, from its scratch directory).
                for mod in ("cosim.py", "outcome.py", "sweep.py"):
                    client.upload_file(str(HERE / mod))
            size = chunk or max(1, min(20, len(todo) // (max(1, n_workers) * 16)))
            chunks = [todo[i:i + size] for i in range(0, len(todo), size)]
            fn = run_points_hill if engine == "hill" else run_points_fmpy
            spec_f = client.scatter([spec], broadcast=True)[0]
            futs = {client.submit(fn, spec_f, c, pure=False, retries=1): c for c in chunks}
            with open(out, "a") as fh:
                for fut in as_completed(futs):
                    c = futs[fut]
                    try:
                        lines = fut.result()
                    except Exception as e:  # the task died (worker lost, engine crashed)
                        lines = [csv_line(dict(index=k, case=pts[k][0],
                                               values=[pts[k][1].get(v, float("nan")) for v in spec["sweep_vars"]],
                                               status="failed", t_end=float("nan"), peak_abs=float("nan"),
                                               error=f"task failed: {type(e).__name__}: {e}")) for k in c]
                    for line in lines:
                        fh.write(line)
                        computed += 1
                        failed += parse_csv_line(line)[2 + len(spec["sweep_vars"])] == "failed"
                    fh.flush()
                    if progress:
                        print(f"\r{skipped + computed}/{len(wanted)} points", end="", file=sys.stderr, flush=True)
            if progress:
                print(file=sys.stderr)
        finally:
            if own_cluster is not None:
                client.close()
                own_cluster.close()
    seconds = time.perf_counter() - t_start
    return {"file": str(out), "total": len(wanted), "skipped": skipped, "computed": computed, "failed": failed,
            "seconds": seconds, "workers": n_workers, "engine": engine}


def parse_ranges(s: str) -> list[int]:
    out = []
    for part in filter(None, (p.strip() for p in s.split(","))):
        a, _, b = part.partition("-")
        out.extend(range(int(a), int(b) + 1) if b else [int(a)])
    return out


SHUTDOWN_GRACE = 30.0  # s: after Ctrl-C the cluster gets this long to close before the process exits


def _interrupted(signum, frame):
    """Ctrl-C: stop the sweep (KeyboardInterrupt: run_sweep closes its cluster) and make sure the
    process ends even when a worker does not close, e.g. one blocked in a point: each line of the
    results file was flushed when written, so exiting loses nothing."""
    timer = threading.Timer(SHUTDOWN_GRACE, lambda: os._exit(130))
    timer.daemon = True
    timer.start()
    raise KeyboardInterrupt


def main(argv=None):
    ap = argparse.ArgumentParser(description="Run an experiment file's sweep points on Dask (see the module doc).")
    ap.add_argument("file")
    ap.add_argument("--out", help="results CSV (default results/e6/<name>.csv)")
    ap.add_argument("--scheduler", help="address of an existing Dask scheduler (default: a LocalCluster)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 2, help="LocalCluster worker processes")
    ap.add_argument("--engine", choices=["fmpy", "hill"], default="fmpy")
    ap.add_argument("--chunk", type=int, help="points per task (default: automatic, at most 20)")
    ap.add_argument("--metric", help="recorded variable whose peak |value| is reported (default: the first)")
    ap.add_argument("--points", help="only these indices, e.g. 0-99,200")
    ap.add_argument("--retry-failed", action="store_true")
    ap.add_argument("--fmu-dir")
    a = ap.parse_args(argv)
    signal.signal(signal.SIGINT, _interrupted)
    try:
        s = run_sweep(a.file, a.out, a.scheduler, a.workers, a.engine, a.chunk, a.metric,
                      parse_ranges(a.points) if a.points else None, a.retry_failed, a.fmu_dir)
    except cosim.CosimError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted: the points written so far stay in the results file; a rerun resumes", file=sys.stderr)
        return 130
    print(f"{s['file']}: {s['total']} points, {s['skipped']} skipped (already done), {s['computed']} computed "
          f"({s['failed']} failed) on {s['workers']} Dask workers ({s['engine']}) in {s['seconds']:.2f} s")
    return 0


if __name__ == "__main__":
    import sweep as _module  # run the importable module, so Dask pickles its functions by reference
    sys.exit(_module.main())
