"""Model Exchange that any integrator can drive, and consistent outputs from the start
(docs/model-exchange-robustness.md).

1. The importer robustness matrix: fmpy's CVODE at relative tolerances 1e-3 to 1e-8 and fmpy's
   forward Euler integrate the FMI 2.0 and FMI 3.0 Model Exchange interfaces of the muscle, the
   contractile element and the pendulum on driven cases that push the states to their bounds
   (stimulation steps 0 <-> 1 that drive gamma onto 0 and 1, fast l_MTC ramps that slacken and
   stretch the tendon, releases against loads up to 1.5 F_max, the pendulum's fall to its topple
   angle). fmpy's CVODE callback swallows the exception of a failed fmi2GetDerivatives and goes on
   with whatever the derivative buffer holds, so every FMI call of the instance is wrapped here and
   any status above fmi2Warning (Discard, Error) fails the test, as does any error message the FMU
   logs. Each run is compared with the FMU's own co-simulation (0.1 ms steps, the same input
   tables) within the tolerance stated per solver (TOL).
2. Consistent start: for every FMU, FMI version and interface, the outputs right after
   ExitInitializationMode equal the limit of the first step (a step of 1e-9 s changes no Real
   output by more than 1e-6 relative to max(|y|, the output's scale)), and the co-simulation and
   Model Exchange outputs agree at t0.
"""
import os
import pathlib
import shutil
from ctypes import c_double

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.simulation import instantiate_fmu

from conftest import FMU_DIR

H = 1e-4  # co-simulation step and input table spacing (s)
OUT = 1e-3  # output interval of the Model Exchange runs (s)
RTOLS = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8]
SOLVERS = [("CVode", r) for r in RTOLS] + [("Euler", None)]
EULER_STEP = 1e-4


# HILL_ME_FMU_DIR: another FMU folder (e.g. of an older build) to run the matrix against.
DIR = pathlib.Path(os.environ.get("HILL_ME_FMU_DIR", FMU_DIR))


def fmu_file(model_id, version):
    path = DIR / ("" if version == "2.0" else "fmi3") / f"{model_id}.fmu"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `cargo xtask package` first")
    return path


def table(t, **columns):
    out = np.zeros(len(t), dtype=[("time", np.float64)] + [(n, np.float64) for n in columns])
    out["time"] = t
    for n, c in columns.items():
        out[n] = c
    return out


def steps(t, times, values):
    """A piecewise-constant signal: values[i] from times[i] on (the table holds its jumps as two
    rows at the same time, which fmpy treats as a time event)."""
    y = np.full(len(t), values[0], dtype=float)
    for t0, v in zip(times, values):
        y[t >= t0 - 1e-12] = v
    return y


def with_jumps(tab, jump_times):
    """Insert a second row at each jump time: the value before the jump, then after (fmpy reads
    a repeated time as a discontinuity). Rows of `tab` at the jump times hold the values after."""
    rows = []
    for r in tab:
        t = r["time"]
        if any(abs(t - tj) < 1e-12 for tj in jump_times) and rows:
            before = rows[-1].copy()
            before["time"] = t
            rows.append(before)
        rows.append(r.copy())
    return np.array(rows, dtype=tab.dtype)


def muscle_stim_steps():
    t = np.round(np.arange(0.0, 1.0 + H / 2, H), 12)
    jumps = [0.2, 0.4, 0.6, 0.8]
    u = steps(t, [0.0] + jumps, [1.0, 0.0, 1.0, 0.0, 1.0])
    return dict(model="muscle", stop=1.0, start={"gamma_start": 0.01}, jumps=jumps,
                input=with_jumps(table(t, u=u), jumps), compare=["l_CE", "gamma", "F_SEE"])


def muscle_fast_ramps():
    # l_MTC: triangle 0.34 m -> 0.30 m (0.4 m/s: the tendon goes slack) -> 0.37 m (0.7 m/s) ->
    # 0.34 m, at full stimulation; v_MTC is its slope (steps at the corners).
    t = np.round(np.arange(0.0, 0.6 + H / 2, H), 12)
    corners = [0.0, 0.1, 0.2, 0.3, 0.6]
    lengths = [0.34, 0.30, 0.37, 0.34, 0.34]
    l = np.interp(t, corners, lengths)
    slopes = [(lengths[i + 1] - lengths[i]) / (corners[i + 1] - corners[i]) for i in range(4)]
    v = steps(t, corners[:4], slopes)
    jumps = corners[1:4]
    return dict(model="muscle", stop=0.6, start={"gamma_start_is_u": True}, jumps=jumps,
                input=with_jumps(table(t, u=np.ones_like(t), l_MTC=l, v_MTC=v), jumps),
                compare=["l_CE", "gamma", "F_SEE"])


def ce_release_against_loads():
    # Released from the start at full activation; F_ext steps 5 N -> 13 N (0.97 F_max: almost
    # isometric) -> 20 N (1.5 F_max: the CE is pulled longer) -> 2 N, and the activation steps
    # 1 -> 0 -> 1 (an inactive CE lengthens on the PDE alone).
    t = np.round(np.arange(0.0, 1.0 + H / 2, H), 12)
    f_jumps = [0.25, 0.5, 0.75]
    a_jumps = [0.4, 0.6]
    f = steps(t, [0.0] + f_jumps, [5.0, 13.0, 20.0, 2.0])
    a = steps(t, [0.0] + a_jumps, [1.0, 0.0, 1.0])
    jumps = sorted(f_jumps + a_jumps)
    return dict(model="contractile_element", stop=1.0, start={}, jumps=jumps,
                input=with_jumps(table(t, activation=a, F_ext=f), jumps),
                compare=["l_AE", "l_CE"])


def pendulum_fall():
    # The default lean of 1 deg, falling to the topple angle 30 deg (t = 1.276 s), pushed by a
    # torque step of 50 N m at 0.5 s.
    t = np.round(np.arange(0.0, 2.0 + H / 2, H), 12)
    jumps = [0.5]
    return dict(model="pendulum", stop=2.0, start={}, jumps=jumps,
                input=with_jumps(table(t, tau=steps(t, [0.0, 0.5], [0.0, 50.0])), jumps),
                compare=["theta", "omega"])


CASES = {
    "muscle_stim_steps": muscle_stim_steps,
    "muscle_fast_ramps": muscle_fast_ramps,
    "ce_release_against_loads": ce_release_against_loads,
    "pendulum_fall": pendulum_fall,
}

# The stated tolerance per solver: max |ME - CS| relative to the output's largest magnitude, at
# the co-simulation's points not within 2 ms after an input jump or before the ME run's end;
# about twice the largest measured over the cases (docs/model-exchange-robustness.md; the tendon
# force F_SEE of the fast ramps, stiff at 6e5 N/m, is the most sensitive). fmpy's CVODE converges
# to the reference as its tolerance shrinks; forward Euler at 0.1 ms is first order.
TOL = {1e-3: 0.3, 1e-4: 0.1, 1e-5: 1.5e-2, 1e-6: 4e-3, 1e-7: 1.5e-3, 1e-8: 5e-4, None: 2.5e-2}
# The topple time of the pendulum: Model Exchange's located crossing against the end of the
# co-simulation step that passes the angle (CVODE at rtol 1e-3: 2.8 ms apart).
TOPPLE_TOL = 5e-3


class Watched:
    """An fmpy Model Exchange instance whose every FMI call is watched: a status above Warning
    raises in fmpy's `_call`, which fmpy's CVODE callback swallows; the wrapper records it first,
    and the logger records the FMU's messages of status Discard and above."""

    def __init__(self, path, md, unzipdir, fmi_type):
        self.failures = []

        def logger(*args):
            status, message = args[-3], args[-1]
            if int(status) >= 2:
                self.failures.append(("log", int(status), bytes(message).decode(errors="replace")))

        self.fmu = instantiate_fmu(unzipdir, md, fmi_type, logger=logger)
        self._logger = logger
        orig = self.fmu._call

        def call(fname, *args):
            try:
                return orig(fname, *args)
            except Exception as e:  # recorded, then raised as fmpy would
                self.failures.append((fname, repr(e)))
                raise

        self.fmu._call = call


_MD = {}


def prepared(model_id, version):
    key = (model_id, version)
    if key not in _MD:
        path = str(fmu_file(model_id, version))
        _MD[key] = (path, read_model_description(path), extract(path))
    return _MD[key]


@pytest.fixture(scope="module", autouse=True)
def _cleanup():
    yield
    for _, _, d in _MD.values():
        shutil.rmtree(d, ignore_errors=True)


def run(case, version, fmi_type, solver=None, rtol=None):
    path, md, unzipdir = prepared(case["model"], version)
    w = Watched(path, md, unzipdir, fmi_type)
    kw = dict(stop_time=case["stop"], start_values=case["start"], input=case["input"],
              output=case["compare"], fmu_instance=w.fmu, model_description=md)
    try:
        if fmi_type == "CoSimulation":
            r = simulate_fmu(unzipdir, fmi_type=fmi_type, step_size=H, output_interval=H, **kw)
        elif solver == "Euler":
            r = simulate_fmu(unzipdir, fmi_type=fmi_type, solver="Euler", step_size=EULER_STEP,
                             output_interval=OUT, record_events=False, **kw)
        else:
            r = simulate_fmu(unzipdir, fmi_type=fmi_type, solver="CVode", relative_tolerance=rtol,
                             output_interval=OUT, record_events=False, **kw)
    finally:
        w.fmu.freeInstance()
    return r, w.failures


_CS = {}


def reference(name):
    """The FMI 2.0 co-simulation run of a case (FMI 3.0's outputs are bit-identical to it,
    tests/fmi3_api.rs)."""
    if name not in _CS:
        r, failures = run(CASES[name](), "2.0", "CoSimulation")
        # The pendulum ends the run with Discard + terminated at the topple (FMI 2.0): expected.
        failures = [f for f in failures if "DoStep" not in f[0]]
        assert not failures, failures
        _CS[name] = r
    return _CS[name]


def deviation(me, cs, case, name):
    t_end = me["time"][-1]
    keep = (cs["time"] <= t_end - 2e-3 + 1e-12) & (cs["time"] >= 0.0)
    for tj in case["jumps"]:
        keep &= ~((cs["time"] >= tj - 1e-12) & (cs["time"] < tj + 2e-3))
    # The ME points lie on the CS grid (output interval 1 ms = 10 CS steps).
    idx = np.searchsorted(cs["time"], me["time"] - 1e-12)
    on_grid = np.isin(np.arange(len(cs)), idx[idx < len(cs)]) & keep
    me_at = dict(zip(np.round(me["time"], 9), me[name]))
    t_cmp = cs["time"][on_grid]
    a = np.array([me_at[np.round(t, 9)] for t in t_cmp])
    d = float(np.max(np.abs(a - cs[name][on_grid])))
    return d, float(np.max(np.abs(cs[name][keep])))


# FMI 2.0 with every solver; FMI 3.0 (the same Model Exchange core behind thin wrappers) with the
# extremes and the middle, to keep the run time at about a minute.
MATRIX = [(c, "2.0", s, r) for c in CASES for s, r in SOLVERS] + \
    [(c, "3.0", s, r) for c in CASES for s, r in SOLVERS if r in (1e-3, 1e-6, 1e-8, None)]


@pytest.mark.parametrize("name,version,solver,rtol", MATRIX,
                         ids=[f"{c}-fmi{v[0]}-{s}{'' if r is None else f'{r:.0e}'}"
                              for c, v, s, r in MATRIX])
def test_importer_matrix(name, version, solver, rtol):
    case = CASES[name]()
    me, failures = run(case, version, "ModelExchange", solver, rtol)
    assert not failures, f"{len(failures)} failed calls, first {failures[:3]}"
    cs = reference(name)
    if case["model"] == "pendulum":
        # Both end at the topple: Model Exchange at the located crossing, CS after the step.
        assert me["time"][-1] < case["stop"] - 0.5
        assert abs(cs["time"][-1] - me["time"][-1]) < TOPPLE_TOL, (me["time"][-1], cs["time"][-1])
    else:
        assert abs(me["time"][-1] - case["stop"]) < 1e-9
    tol = TOL[rtol]
    for n in case["compare"]:
        d, m = deviation(me, cs, case, n)
        print(f"{name} FMI {version} {solver} {rtol}: {n} {d:.3e} of {m:.3e} ({d / m:.2e})")
        assert d <= tol * m, (n, d, m, d / m)


# --- consistent outputs from the start ---------------------------------------------------------

ALL = ["contractile_element", "muscle", "pendulum", "delay_pid", "motor_disc_rig"]
H_START = 1e-9  # the "first step as h -> 0"
# A step of H_START changes no Real output by more than 1e-6 max(|y|, 1) (in the output's SI
# unit: a rate up to 1000 units/s passes). Start values that put each model in motion at t0 (the default experiments where they do).
START = {"delay_pid": {"measurement": 0.01, "Kp": 2.0}}


def _outputs(md):
    return [v for v in md.modelVariables
            if v.causality == "output" and v.type in ("Real", "Float64")]


def _instance(model_id, version, fmi_type):
    path, md, unzipdir = prepared(model_id, version)
    w = Watched(path, md, unzipdir, fmi_type)
    return md, w


def _set_start(fmu, md, version, values):
    by_name = {v.name: v for v in md.modelVariables}
    for name, value in values.items():
        vr = [by_name[name].valueReference]
        if version == "2.0":
            fmu.setReal(vr, [float(value)])
        else:
            fmu.setFloat64(vr, [float(value)])


def _get(fmu, version, vrs):
    return np.array(fmu.getReal(vrs) if version == "2.0" else fmu.getFloat64(vrs))


def start_and_first_step(model_id, version, fmi_type):
    """The Real outputs after ExitInitializationMode and after a first step of H_START (ME: the
    event iteration at t0, then one explicit Euler step of the states to t0 + H_START)."""
    md, w = _instance(model_id, version, fmi_type)
    fmu = w.fmu
    vrs = [v.valueReference for v in _outputs(md)]
    try:
        if version == "2.0":
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
        else:
            fmu.enterInitializationMode(startTime=0.0)
        _set_start(fmu, md, version, START.get(model_id, {}))
        fmu.exitInitializationMode()
        y0 = _get(fmu, version, vrs)
        if fmi_type == "CoSimulation":
            fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=H_START)
        else:
            update = fmu.newDiscreteStates if version == "2.0" else fmu.updateDiscreteStates
            while True:
                info = update()
                if not info[0] or info[1]:
                    break
            fmu.enterContinuousTimeMode()
            nx = md.numberOfContinuousStates
            x, dx = (c_double * nx)(), (c_double * nx)()
            fmu.getContinuousStates(x, nx)
            if version == "2.0":
                fmu.getDerivatives(dx, nx)
            else:
                fmu.getContinuousStateDerivatives(dx, nx)
            fmu.setTime(H_START)
            fmu.setContinuousStates((c_double * nx)(*(np.array(x) + H_START * np.array(dx))), nx)
        y1 = _get(fmu, version, vrs)
    finally:
        fmu.freeInstance()
    assert not w.failures, w.failures
    return [v.name for v in _outputs(md)], y0, y1


CONSISTENCY = [(m, v, t) for m in ALL for v in ["2.0", "3.0"]
               for t in (["CoSimulation", "ModelExchange"]
                         if m in ("contractile_element", "muscle", "pendulum") else ["CoSimulation"])]


@pytest.mark.parametrize("model_id,version,fmi_type", CONSISTENCY,
                         ids=[f"{m}-fmi{v[0]}-{'CS' if t == 'CoSimulation' else 'ME'}"
                              for m, v, t in CONSISTENCY])
def test_outputs_at_t0_are_the_limit_of_the_first_step(model_id, version, fmi_type):
    names, y0, y1 = start_and_first_step(model_id, version, fmi_type)
    bad = [(n, a, b) for n, a, b in zip(names, y0, y1)
           if not abs(b - a) <= 1e-6 * max(abs(a), abs(b), 1.0)]
    assert not bad, bad


@pytest.mark.parametrize("model_id,version", [(m, v) for m in ["contractile_element", "muscle", "pendulum"]
                                              for v in ["2.0", "3.0"]])
def test_co_simulation_and_model_exchange_agree_at_t0(model_id, version):
    names, cs, _ = start_and_first_step(model_id, version, "CoSimulation")
    _, me, _ = start_and_first_step(model_id, version, "ModelExchange")
    bad = [(n, a, b) for n, a, b in zip(names, cs, me)
           if not abs(b - a) <= 1e-12 * max(abs(a), abs(b)) + 1e-15]
    assert not bad, bad


# --- the same cases through the Rust master's monolithic mode ----------------------------------

import json  # noqa: E402
import subprocess  # noqa: E402

from conftest import ROOT  # noqa: E402

MONO_RTOL = 1e-4
# max |monolithic - co-simulation| relative to the output's largest magnitude (both runs hold
# the inputs piecewise constant, the events at the same points; the difference is the solver's
# tolerance, and for the pendulum the located topple against the end of the step).
MONO_TOL = 1e-3


def _events(times_values):
    return [{"time": t, "set": s} for t, s in times_values]


MONO_CASES = {
    "muscle_stim_steps": dict(
        fmus={"m": "muscle"}, start_values={"m.u": 1.0, "m.gamma_start": 0.01}, stop=1.0,
        events=_events([(0.2, {"m.u": 0.0}), (0.4, {"m.u": 1.0}), (0.6, {"m.u": 0.0}),
                        (0.8, {"m.u": 1.0})]),
        record=["m.l_CE", "m.gamma", "m.F_SEE"]),
    # Fully stimulated from gamma = 1 (gamma_start_is_u): the solver's trial states cross 1;
    # l_MTC jumps (the fastest ramp) slacken the tendon and stretch it again.
    "muscle_length_jumps": dict(
        fmus={"m": "muscle"}, start_values={"m.u": 1.0, "m.gamma_start_is_u": True}, stop=0.6,
        # (no v_MTC: the co-simulation moves l_MTC with it between points, Model Exchange does
        # not, so the two would run different inputs)
        events=_events([(0.1, {"m.l_MTC": 0.31}), (0.2, {"m.l_MTC": 0.37}),
                        (0.4, {"m.l_MTC": 0.34})]),
        record=["m.l_CE", "m.gamma", "m.F_SEE"]),
    "ce_release_against_loads": dict(
        fmus={"ce": "contractile_element"},
        start_values={"ce.activation": 1.0, "ce.clamped": True, "ce.F_ext": 5.0}, stop=1.0,
        events=_events([(0.1, {"ce.clamped": False}), (0.25, {"ce.F_ext": 13.0}),
                        (0.4, {"ce.activation": 0.0}), (0.5, {"ce.F_ext": 20.0}),
                        (0.6, {"ce.activation": 1.0}), (0.75, {"ce.F_ext": 2.0})]),
        record=["ce.l_AE", "ce.l_CE"]),
    "pendulum_fall": dict(
        fmus={"p": "pendulum"}, start_values={}, stop=2.0,
        events=_events([(0.5, {"p.tau": 50.0})]), record=["p.theta", "p.omega"]),
}


def _hill():
    exe = os.environ.get("HILL_BIN")
    if exe:
        return pathlib.Path(exe)
    subprocess.run(["cargo", "build", "--release", "--quiet", "--bin", "hill"], cwd=ROOT, check=True)
    return ROOT / "target" / "release" / "hill"


def _read(path):
    lines = [ln for ln in path.read_text().splitlines() if not ln.startswith("#")]
    names = lines[0].split(",")
    data = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])
    return {n: data[:, i] for i, n in enumerate(names)}


def _hill_run(tmp_path, name, monolithic):
    c = MONO_CASES[name]
    spec = {"name": name, "fmus": c["fmus"], "start_values": c["start_values"],
            "events": c["events"], "start": 0.0, "stop": c["stop"], "step": 1e-3,
            "record": c["record"]}
    f = tmp_path / f"{name}.json"
    f.write_text(json.dumps(spec))
    out = tmp_path / ("mono" if monolithic else "cs")
    cmd = [str(_hill()), "--fmu-dir", str(DIR), "run", str(f), "--out", str(out)]
    if monolithic:
        cmd += ["--monolithic", "--rtol", str(MONO_RTOL)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "iscard" not in p.stderr and "rror" not in p.stderr, p.stderr
    return _read(pathlib.Path(p.stdout.split()[0]))


@pytest.mark.parametrize("name", list(MONO_CASES))
def test_monolithic_mode_drives_the_cases(tmp_path, name):
    cs = _hill_run(tmp_path, name, False)
    mono = _hill_run(tmp_path, name, True)
    n = min(len(cs["time"]), len(mono["time"]))
    keep = np.arange(n)
    if name == "pendulum_fall":
        # Both end at the topple (the monolithic run at the located crossing, its last row).
        assert abs(cs["time"][-1] - mono["time"][-1]) < 2e-3
        keep = keep[:-1]
    assert np.allclose(cs["time"][keep], mono["time"][keep], atol=1e-9)
    for col in MONO_CASES[name]["record"]:
        d = float(np.max(np.abs(cs[col][keep] - mono[col][keep])))
        m = float(np.max(np.abs(cs[col][keep])))
        print(f"monolithic {name}: {col} {d:.3e} of {m:.3e} ({d / m:.2e})")
        assert d <= MONO_TOL * m, (col, d, m)
