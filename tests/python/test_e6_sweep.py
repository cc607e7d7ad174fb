"""E6 sweeps on small grids: the Dask sweep (scripts/sweep.py, fmpy master on a LocalCluster) and
the local Rust sweep (`hill sweep`, threads) classify every point the same; a point with a bad
parameter is reported failed with its error while the rest completes; an interrupted sweep
restarted on its results file computes only the points that are missing (the interrupts are
deterministic: a sweep point waits on a file the test creates). The stance outcome
(upright / swaying / growing / toppled / failed, src/outcome.rs, mirrored by scripts/outcome.py)
gives the same status in Rust and in Python on the same synthetic traces
(tests/data/sweep_status_traces.csv, also read by the Rust unit test) and on the same results
files (resume recomputes it, and converts the older files)."""
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import outcome  # noqa: E402
import sweep  # noqa: E402

from test_cross_master import hill  # noqa: E402,F401  (the fixture that builds the binary)


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def small(tmp_path, name, actuator, stop, sweep_vars, cases=None):
    exp = json.loads((ROOT / "experiments" / f"e6_gains_{actuator}.json").read_text())
    exp["stop"] = stop
    if cases is not None:
        exp["cases"] = [exp["cases"][k] for k in cases]
    exp["sweep"] = sweep_vars
    p = tmp_path / f"{name}.json"
    p.write_text(json.dumps(exp, indent=1))
    return p


def rust_sweep(hill, file, out, *extra):
    p = subprocess.run([str(hill), "sweep", str(file), "--out", str(out), *extra], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return p.stdout


def rows(path):
    _, r = sweep.read_results(path)
    return r


def test_dask_and_local_sweeps_classify_alike(hill, client, tmp_path):
    # Torque: 3 x 3 gains x 3 perturbations (PD plane) over 3 s, where some points topple; muscles:
    # 2 x 2 gains x 2 perturbations (PID plane).
    files = [small(tmp_path, "t", "torque", 3.0, {"ctrl.Kp": [0.0, 500.0, 1500.0], "ctrl.Kd": [0.0, 250.0, 500.0]}, [0, 1, 2]),
             small(tmp_path, "m", "muscles", 2.0, {"ctrl.Kp": [1.0, 4.0], "ctrl.Kd": [0.0, 0.3]}, [3, 5])]
    seen = set()
    for f in files:
        d = sweep.run_sweep(f, tmp_path / f"{f.stem}_dask.csv", client=client, progress=False)
        assert d["computed"] == d["total"] and d["failed"] == 0
        rust_sweep(hill, f, tmp_path / f"{f.stem}_rust.csv", "--threads", "2")
        a, b = rows(tmp_path / f"{f.stem}_dask.csv"), rows(tmp_path / f"{f.stem}_rust.csv")
        assert sorted(a) == sorted(b) == list(range(d["total"]))
        for k in a:
            assert a[k]["status"] == b[k]["status"], (k, a[k], b[k])
            pa, pb = float(a[k]["peak_abs_pendulum.beta"]), float(b[k]["peak_abs_pendulum.beta"])
            assert abs(pa - pb) <= 1e-9 * max(1.0, pb), (k, pa, pb)
            assert float(a[k]["t_end"]) == float(b[k]["t_end"])
            seen.add(a[k]["status"])
    assert "toppled" in seen and seen & {"upright", "swaying", "growing"}, "the grid should contain both classes"


def test_a_bad_point_fails_alone(hill, client, tmp_path):
    # u0 = 1.5 is outside the controller's range [0, 1]: the FMU refuses it at fmi2SetReal.
    f = small(tmp_path, "bad", "muscles", 1.0, {"ctrl.u0": [0.06, 1.5, 0.1]}, [3, 4])
    d = sweep.run_sweep(f, tmp_path / "bad_dask.csv", client=client, progress=False)
    rust_sweep(hill, f, tmp_path / "bad_rust.csv", "--threads", "2")
    assert d["total"] == 6 and d["computed"] == 6 and d["failed"] == 2
    for path in (tmp_path / "bad_dask.csv", tmp_path / "bad_rust.csv"):
        r = rows(path)
        assert sorted(r) == list(range(6))
        for k, row in r.items():
            if row["ctrl.u0"] == "1.5":
                assert row["status"] == "failed"
                assert "u0" in row["error"] and "1.5" in row["error"] and "refused" in row["error"], row["error"]
            else:
                assert row["status"] in ("upright", "swaying", "growing") and row["error"] == "", row


def wait_for(path, proc, n_lines=None, timeout=300):
    """Wait until `path` exists (and has n_lines results lines), failing if `proc` ends first. The
    timeout only bounds a broken run; the interrupts below do not depend on it."""
    t0 = time.time()
    while time.time() - t0 < timeout:
        if path.exists() and (n_lines is None or len(path.read_text().splitlines()) >= n_lines + 1):
            return
        if proc.poll() is not None:
            pytest.fail(f"the sweep ended before it could be interrupted: {proc.stderr.read()}")
        time.sleep(0.05)
    pytest.fail(f"the sweep did not reach {path}")


def check_resume(out, before, total, summary):
    after = out.read_text()
    assert after.startswith(before), "the points done before the interruption were rewritten"
    n_before = len(before.splitlines()) - 1
    idx = [int(line.split(",")[0]) for line in after.splitlines()[1:]]
    assert sorted(idx) == list(range(total)), "every point exactly once"
    assert f"{n_before} skipped (already done), {total - n_before} computed" in summary, summary


GATE_FROM = 4  # the points from this index on wait for the gate file


def gated_env(tmp_path):
    gate = tmp_path / "gate"
    return gate, {**os.environ, "HILL_SWEEP_GATE": str(gate), "HILL_SWEEP_GATE_FROM": str(GATE_FROM)}


def test_rust_sweep_resumes_after_a_kill(hill, tmp_path):
    f = small(tmp_path, "r", "muscles", 2.0, {"ctrl.Kp": [0.25 * i for i in range(20)], "ctrl.Kd": [0.0, 0.3]}, [3, 4])
    out = tmp_path / "r.csv"
    gate, env = gated_env(tmp_path)
    proc = subprocess.Popen([str(hill), "sweep", str(f), "--out", str(out), "--threads", "1"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    # One thread runs the points in order: 0-3 are written, point 4 waits for the gate.
    wait_for(pathlib.Path(str(gate) + ".waiting"), proc)
    wait_for(out, proc, GATE_FROM)
    proc.kill()
    proc.wait()
    before = out.read_text()
    n_before = len(before.splitlines()) - 1
    assert n_before == GATE_FROM, before
    # A line cut by the kill in the middle of a write is dropped on restart.
    with open(out, "a") as fh:
        fh.write("79,\"PID | 1 Hz\",0.3,4.75,upri")
    summary = rust_sweep(hill, f, out, "--threads", "2")
    check_resume(out, before, 80, summary)


def test_dask_sweep_resumes_after_an_interrupt(hill, tmp_path):
    f = small(tmp_path, "d", "muscles", 2.0, {"ctrl.Kp": [0.5 * i for i in range(8)], "ctrl.Kd": [0.0, 0.3]}, [3])
    out = tmp_path / "d.csv"
    gate, env = gated_env(tmp_path)
    cmd = [sys.executable, str(ROOT / "scripts" / "sweep.py"), str(f), "--out", str(out), "--workers", "1", "--chunk", "1"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            env=env)
    try:
        # One worker thread, tasks in submission order: 0-3 are written, point 4 waits for the gate.
        wait_for(pathlib.Path(str(gate) + ".waiting"), proc)
        wait_for(out, proc, GATE_FROM)
        proc.send_signal(signal.SIGINT)  # Ctrl-C: the client stops and shuts its LocalCluster down
        proc.wait(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    before = out.read_text()
    before = before[:before.rfind("\n") + 1]
    n_before = len(before.splitlines()) - 1
    assert n_before == GATE_FROM, before
    gate.touch()
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
    assert p.returncode == 0, p.stderr
    check_resume(out, before, 16, p.stdout)
    # and the Rust master resumes the Dask sweep's file: nothing left to do
    assert "16 skipped (already done), 0 computed" in rust_sweep(hill, f, out)


def test_resume_refuses_another_sweeps_file(hill, tmp_path):
    f = small(tmp_path, "x", "muscles", 0.2, {"ctrl.Kp": [1.0, 2.0]}, [3])
    g = small(tmp_path, "y", "muscles", 0.2, {"ctrl.Kp": [1.0, 3.0]}, [3])
    out = tmp_path / "x.csv"
    rust_sweep(hill, f, out)
    p = subprocess.run([str(hill), "sweep", str(g), "--out", str(out)], capture_output=True, text=True)
    assert p.returncode != 0 and "another sweep" in p.stderr
    with pytest.raises(Exception, match="another sweep"):
        sweep.run_sweep(g, out, workers=1, progress=False)
    # same points, other stop time: refused through the stored copy of the experiment file
    h = small(tmp_path, "x", "muscles", 0.3, {"ctrl.Kp": [1.0, 2.0]}, [3])
    p = subprocess.run([str(hill), "sweep", str(h), "--out", str(out)], capture_output=True, text=True)
    assert p.returncode != 0 and "another experiment" in p.stderr
    with pytest.raises(Exception, match="another experiment"):
        sweep.run_sweep(h, out, workers=1, progress=False)


# -- the status test on shared traces and files ---------------------------------------------------

TRACES = ROOT / "tests" / "data" / "sweep_status_traces.csv"
STEP, STOP = 0.05, 60.0
CODES = {"1Hz": 2, "0.1Hz": 3}  # the forcing named by a case's last word; otherwise the ramp (1)


def trace_cases():
    """Synthetic beta traces (rad) named <expected status>_<what>_<forcing>: forced responses with
    decaying, growing or bounded free oscillations at 0.53 Hz, entrained sines, a lean, clipped limit
    cycles, a fall that topples (NaN after the topple time)."""
    deg = math.radians
    forced = lambda t: deg(0.5) * math.sin(2 * math.pi * t + 0.3)  # noqa: E731
    free = lambda t, s, a=deg(2.0): a * math.exp(s * t) * math.sin(2 * math.pi * 0.53 * t)  # noqa: E731
    clipped = lambda t, a: max(-deg(a), min(deg(a), deg(2 * a) * math.sin(2 * math.pi * 0.53 * t)))  # noqa: E731
    fall = lambda t: 0.01 * math.exp(0.5 * t)  # noqa: E731
    return {
        "upright_decaying_2deg_1Hz": lambda t: forced(t) + free(t, -0.05),
        "upright_slow_decay_1Hz": lambda t: forced(t) + free(t, -0.01),
        "upright_ramp_offset": lambda t: deg(1.0) * min(t, 1.0) + deg(0.5) * math.exp(-2.0 * t),
        "upright_forced_0.1Hz": lambda t: deg(3.0) * math.sin(0.2 * math.pi * t) + free(t, -0.2),
        "upright_bounded_3deg": lambda t: clipped(t, 3.0),
        "swaying_entrained_20deg_1Hz": lambda t: deg(20.0) * math.sin(2 * math.pi * t + 0.4),
        "swaying_entrained_20deg_0.1Hz": lambda t: deg(20.0) * math.sin(0.2 * math.pi * t + 0.4),
        "swaying_lean_9deg": lambda t: deg(9.0) * (1.0 - math.exp(-0.5 * t)),
        "swaying_bounded_12deg": lambda t: clipped(t, 12.0),
        "growing_growing_1Hz": lambda t: forced(t) + free(t, 0.05, deg(0.1)),
        "growing_slow_0.1Hz": lambda t: deg(1.0) * math.sin(0.2 * math.pi * t) + free(t, 0.02, deg(0.5)),
        "toppled_fall": lambda t: fall(t) if fall(t) < 0.5236 else float("nan"),
    }


def write_traces(path):
    cases = trace_cases()
    lines = [",".join(["time", *cases])]
    for k in range(round(STOP / STEP) + 1):
        t = k * STEP
        vals = [f(t) for f in cases.values()]
        lines.append(",".join([f"{t:.2f}"] + ["NaN" if math.isnan(v) else f"{v:.9e}" for v in vals]))
    path.write_text("\n".join(lines) + "\n")


def code_of(name):
    return CODES.get(name.rsplit("_", 1)[-1], 1)


def test_status_of_the_shared_traces(tmp_path):
    write_traces(tmp_path / "t.csv")
    assert (tmp_path / "t.csv").read_text() == TRACES.read_text(), "tests/data/sweep_status_traces.csv is stale"
    lines = TRACES.read_text().splitlines()
    head = lines[0].split(",")
    cols = list(zip(*[[float(c) for c in line.split(",")] for line in lines[1:]]))
    t = cols[0]
    for name, col in zip(head[1:], cols[1:]):
        want = name.split("_")[0]
        k = next((i for i, v in enumerate(col) if math.isnan(v)), len(col))
        m = outcome.classify_times(t[:k], col[:k], t[k - 1] if k < len(col) else None, code_of(name))
        assert m["status"] == want, (name, m)
    assert {n.split("_")[0] for n in head[1:]} == set(outcome.STATUSES) - {"failed"}


def test_python_statuses_on_constructed_traces():
    """The cases the issue names, built here (independent of the shared file): an entrained 20 deg
    sine sways, a 9 deg lean sways, a decaying 2 deg sway is upright; growing and toppled runs; the
    steady sway of a sine is its amplitude and phase."""
    deg, step = math.radians, 1e-3
    ts = [k * step for k in range(60001)]
    m = outcome.classify([deg(20.0) * math.sin(2 * math.pi * t + 0.4) for t in ts], 0.0, step, 2)
    assert m["status"] == "swaying" and abs(m["steady"][0] - deg(20.0)) < 1e-9 and abs(m["steady"][1] - 0.4) < 1e-9
    assert outcome.classify([deg(9.0) * (1 - math.exp(-0.5 * t)) for t in ts], 0.0, step, 1)["status"] == "swaying"
    sway = [deg(2.0) * math.exp(-0.05 * t) * math.sin(2 * math.pi * 0.53 * t) for t in ts]
    assert outcome.classify(sway, 0.0, step, 2)["status"] == "upright"
    grow = [deg(0.5) * math.exp(0.02 * t) * math.sin(2 * math.pi * 0.53 * t) for t in ts]
    assert outcome.classify(grow, 0.0, step, 2)["status"] == "growing"
    fall = [0.01 * math.exp(0.5 * t) for t in ts[:7501]]
    m = outcome.classify(fall, 0.0, step, 1, "toppled", 7.5)
    assert m["status"] == "toppled" and m["time_upright"] == 7.5
    assert outcome.classify([0.0, 0.1], 0.0, step, 1)["status"] == "failed"
    assert outcome.windows(60001, step, 1.0) == (1000, 10000, True)
    assert outcome.windows(60001, step, 10.0) == (10000, 10000, True)


def test_resume_recomputes_the_status_alike(hill, tmp_path):
    # 3 s torque runs: Kp = 0 topples, the others stand or grow.
    f = small(tmp_path, "s", "torque", 3.0, {"ctrl.Kp": [0.0, 500.0, 1500.0], "ctrl.Kd": [0.0, 300.0]}, [0, 1])
    ref = tmp_path / "ref.csv"
    rust_sweep(hill, f, ref, "--threads", "2")
    text = ref.read_text()
    rows_ref = rows(ref)
    assert {r["status"] for r in rows_ref.values()} >= {"toppled"}
    n = len(rows_ref)
    # (1) statuses that disagree with the measure columns are recomputed by either master.
    flip = {"upright": "growing", "growing": "upright", "swaying": "growing"}
    head, *body = text.splitlines()
    s_col = head.split(",").index("status")
    def tamper(line):
        c = sweep.parse_csv_line(line)
        c[s_col] = flip.get(c[s_col], c[s_col])
        return ",".join(sweep.quote(x) for x in c)
    tampered = "\n".join([head] + [tamper(x) for x in body]) + "\n"
    assert tampered != text
    for master in ("rust", "dask"):
        out = tmp_path / f"t_{master}.csv"
        out.write_text(tampered)
        sweep.experiment_copy(out).write_text(f.read_text())
        if master == "rust":
            assert f"{n} skipped (already done), 0 computed" in rust_sweep(hill, f, out)
        else:
            assert sweep.run_sweep(f, out, workers=1, progress=False)["computed"] == 0
        assert out.read_text() == text, master
    # (2) an older file (status upright, no measure columns): its upright points run again.
    legacy_cols = [i for i, h in enumerate(head.split(",")) if h not in sweep.MEASURE_COLUMNS]
    assert len(legacy_cols) == len(head.split(",")) - len(sweep.MEASURE_COLUMNS)
    def legacy(line):
        c = sweep.parse_csv_line(line)
        c[s_col] = "upright" if c[s_col] in ("upright", "swaying", "growing") else c[s_col]
        return ",".join(sweep.quote(c[i]) for i in legacy_cols)
    old = "\n".join([legacy(head)] + [legacy(x) for x in body]) + "\n"
    n_up = sum(r["status"] in ("upright", "swaying", "growing") for r in rows_ref.values())
    out = tmp_path / "old_rust.csv"
    out.write_text(old)
    sweep.experiment_copy(out).write_text(f.read_text())
    assert f"{n - n_up} skipped (already done), {n_up} computed" in rust_sweep(hill, f, out)
    # The kept toppled lines lose their time within the limit (the older files lack it).
    strip = lambda r: {k: {c: v for c, v in x.items() if c != "time_within_limit"} for k, x in r.items()}  # noqa: E731
    assert strip(rows(out)) == strip(rows_ref)
    out = tmp_path / "old_dask.csv"
    out.write_text(old)
    sweep.experiment_copy(out).write_text(f.read_text())
    d = sweep.run_sweep(f, out, workers=1, progress=False)
    assert d["computed"] == n_up
    got = rows(out)
    assert {k: r["status"] for k, r in got.items()} == {k: r["status"] for k, r in rows_ref.items()}


def test_maps_draw_a_partial_map_of_one_row(hill, tmp_path):
    # An interrupted E6 run leaves partial maps: here one Kp value (one column) and one Kd value
    # (one row) per actuator. `e6.py maps` draws them and writes e6_maps.md instead of failing.
    out = tmp_path / "e6"
    out.mkdir()
    for act, kp in (("torque", [500.0]), ("muscles", [1.0])):
        f = small(tmp_path, f"one_{act}", act, 0.3, {"ctrl.Kp": kp, "ctrl.Kd": [0.0]})
        rust_sweep(hill, f, out / f"e6_gains_{act}.csv", "--threads", "2")
    # A current agreement file, so that `maps` does not run `hill e6-theory` on the full grids (1 min).
    (out / "e6_agreement.md").write_text("(linear analysis not run in this test)\n")
    p = subprocess.run([sys.executable, str(ROOT / "scripts" / "e6.py"), "maps", "--results", str(out)],
                       capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"})
    assert p.returncode == 0, p.stderr
    for stem in ("e6_gains_torque", "e6_gains_muscles", "e6_claims_4_5"):
        assert (out / f"{stem}.png").stat().st_size > 10_000, stem
    md = (out / "e6_maps.md").read_text()
    assert "**Claim 4**" in md and "**Claim 5**" in md
