"""The packaged FMUs under libcosim, the Open Simulation Platform's C++ co-simulation engine (PyPI
package libcosimpy, a ctypes wrapper around its C API libcosimc), a fourth importer besides the
`fmi` crate, fmpy and ecos.

libcosim keeps time in integer nanoseconds: the communication point of step n is
t_n = (n * step_ns) / 1e9 in double and its step size is t_{n+1} - t_n (cosim::to_double_duration),
while our masters use t0 + n h and the fixed h. For h = 1 ms these first differ at t = 0.008 s
(libcosim's step from there is 1e-3 - 8.7e-19 s). So:

1. every FMU runs a short driven case (inputs changed at every step through libcosim's override
   manipulator) and must agree bit for bit with the same single-FMU run through fmpy made at
   libcosim's own time points and step sizes;
2. an E5 case (e5_muscles "PID | ramp": pendulum, delay_pid and two muscles, a_MTC_* included) runs
   under libcosim's fixed-step algorithm (all FMUs step, then the outputs move: a Jacobi scheme) and
   under `hill run` with "algorithm": "jacobi". With the file's step of 1 ms the traces are
   bit-identical up to t = 0.008 s and then differ by rounding only (measured: 2.6e-15 rad on a
   peak of 0.017 rad); with a step of 1/512 s (1953125 ns, so that n h, n step_ns / 1e9 and every
   difference of them are exact in both masters) they are bit-identical over the whole 20 s.

libcosimpy 0.0.6 requires CPython >= 3.11, < 3.15, and its wheels (which bundle libcosimc.so) are for
manylinux_2_28 x86_64 (glibc >= 2.28) and win_amd64 only, no macOS or aarch64: requirements.txt
installs it there only, and elsewhere this module is skipped.
"""
import csv
import json
import math
import pathlib
import subprocess

import pytest

try:
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
except Exception as e:  # no wheel for this platform (see above)
    pytest.skip(f"libcosimpy cannot be imported ({e}): its wheels are for Linux x86_64 (glibc >= "
                "2.28) and Windows x64, CPython 3.11-3.14", allow_module_level=True)

from conftest import fmu_path  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
HILL = ROOT / "target" / "release" / "hill"
STEP_NS = 1_000_000  # 1 ms, the step of every experiment file
DYADIC_STEP_NS = 1_953_125  # 2**-9 s: exact in binary and in nanoseconds

log_output_level(CosimLogLevel.ERROR)  # the muscles' numerical-event warnings are expected


def lc_time(n, step_ns):
    """libcosim's communication point n as the FMU sees it (duration_cast to double seconds)."""
    return (n * step_ns) / 1e9


class Libcosim:
    """A libcosim execution with fixed steps of step_ns: instances, start values, connections,
    a last-value observer and an override manipulator, variables by "instance.name"."""

    def __init__(self, fmus, step_ns):
        self.ex = CosimExecution.from_step_size(step_ns)
        self.step_ns, self.n = step_ns, 0
        self.index, self.vars = {}, {}
        for name, model_id in fmus.items():
            i = self.ex.add_local_slave(CosimLocalSlave(str(fmu_path(model_id)), name))
            assert i >= 0, f"libcosim refused {model_id}.fmu"
            self.index[name] = i
            self.vars[name] = {v.name.decode(): (v.reference, CosimVariableType(v.type))
                               for v in self.ex.slave_variables(i)}
        self.obs = CosimObserver.create_last_value()
        assert self.ex.add_observer(self.obs)
        self.man = CosimManipulator.create_override()
        assert self.ex.add_manipulator(self.man)

    def var(self, ref):
        inst, name = ref.split(".", 1)
        return self.index[inst], *self.vars[inst][name]

    def initial(self, values):
        for ref, x in values.items():
            i, vr, ty = self.var(ref)
            ok = {CosimVariableType.REAL: lambda: self.ex.real_initial_value(i, vr, float(x)),
                  CosimVariableType.INTEGER: lambda: self.ex.integer_initial_value(i, vr, int(x)),
                  CosimVariableType.BOOLEAN: lambda: self.ex.boolean_initial_value(i, vr, bool(x))}[ty]()
            assert ok, f"libcosim refused the initial value {ref} = {x}"

    def connect(self, connections):
        for c in connections:
            (i, o, _), (j, v, _) = self.var(c["from"]), self.var(c["to"])
            assert self.ex.connect_real_variables(i, o, j, v) == 0, c

    def drive(self, values):
        """Override real inputs from the next step on (applied before that step's fmi2DoStep)."""
        for ref, x in values.items():
            i, vr, _ = self.var(ref)
            assert self.man.slave_real_values(i, [vr], [float(x)])

    def step(self):
        ok = self.ex.step()
        self.n += 1
        status = self.ex.status()
        assert ok, f"libcosim step {self.n} failed: {status}"
        assert status.current_time == self.n * self.step_ns

    def get(self, ref):
        i, vr, ty = self.var(ref)
        if ty == CosimVariableType.REAL:
            return self.obs.last_real_values(i, [vr])[0]
        if ty == CosimVariableType.INTEGER:
            return self.obs.last_integer_values(i, [vr])[0]
        return self.obs.last_boolean_values(i, [vr])[0]


# ------------------------------------------------------------------------------------------------
# 1. Every FMU alone, driven, against fmpy at libcosim's time points.
# ------------------------------------------------------------------------------------------------

def ramp(t, t1):
    return min(1.0, t / t1)


L0, A_L, W_L = 0.3465, 0.005, 4 * math.pi  # muscle path: the former E5 l_MTC0 (r 0.08 m), a 2 Hz sine

SINGLE = {
    # model id: (start values, driven real inputs as a function of t, recorded outputs, steps)
    "contractile_element": (
        {"m_load": 0.05, "clamped": False},
        lambda t: {"activation": ramp(t, 0.05), "F_ext": 5.0 + math.sin(20 * t)},
        ["F_CE", "v_CE", "l_CE", "l_AE", "F_PDE"], 300),
    "muscle": (
        {"interpolate_u": True},
        lambda t: {"u": 0.05 + 0.5 * ramp(t, 0.1), "l_MTC": L0 + A_L * math.sin(W_L * t),
                   "v_MTC": A_L * W_L * math.cos(W_L * t), "a_MTC": -A_L * W_L ** 2 * math.sin(W_L * t)},
        ["F_MTC", "l_CE", "v_CE", "q", "F_SEE", "numerical_events"], 300),
    "pendulum": (
        {"theta_start": 0.05, "perturbation": 1, "interpolate_inputs": True},
        lambda t: {"tau": 5.0 * math.sin(2 * math.pi * t)},
        ["theta", "omega", "alpha", "beta", "beta_dot", "a_MTC_flexor", "toppled"], 500),
    "delay_pid": (
        {"controller": 2, "Kp": 1.0, "Ki": 0.3, "Kd": 0.3, "delay": 0.1, "u0": 0.06, "stim_gain": 0.136},
        lambda t: {"measurement": 0.1 * math.sin(4 * math.pi * t)},
        ["tau", "u_flexor", "u_extensor", "delayed_measurement", "error_integral", "control"], 300),
    "motor_disc_rig": (
        {"t_QR": 0.2, "seed": 7},
        lambda t: {"activation": ramp(t, 0.05), "F_ext": 5.0},
        ["y1", "y2", "F_CE", "l_CE", "F_SE", "saturated_samples", "released"], 400),
}


def moves(col):
    return any(x != col[0] for x in col)


@pytest.mark.parametrize("model_id", list(SINGLE))
def test_every_fmu_under_libcosim_equals_fmpy_to_the_bit(slave, tmp_path, monkeypatch, model_id):
    monkeypatch.setenv("TMPDIR", str(tmp_path))  # libcosim unpacks the FMU under the temp dir
    start, inputs, record, n = SINGLE[model_id]
    lc = Libcosim({"m": model_id}, STEP_NS)
    lc.initial({f"m.{k}": v for k, v in {**start, **inputs(0.0)}.items()})
    got = []
    for k in range(n):
        lc.drive({f"m.{k2}": v for k2, v in inputs(lc_time(k, STEP_NS)).items()})
        lc.step()
        got.append([lc.get(f"m.{r}") for r in record])

    # The same calls through fmpy: start values and the inputs at t0 in initialization mode, then
    # per step the inputs, fmi2DoStep(t_n, t_{n+1} - t_n) with libcosim's t_n, the outputs.
    s = slave(model_id).start(**start, **inputs(0.0))
    want = []
    for k in range(n):
        t, t1 = lc_time(k, STEP_NS), lc_time(k + 1, STEP_NS)
        s.set(**inputs(t))
        s.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t1 - t)  # raises on an error
        want.append([s.get(r) for r in record])
    assert not s.errors(), s.errors()

    for j, r in enumerate(record):
        col = [row[j] for row in got]
        assert all(math.isfinite(x) for x in col), r
        assert moves(col) or r in ("numerical_events", "saturated_samples", "toppled"), f"{r} did not move"
        for k, (a, b) in enumerate(zip(col, (row[j] for row in want))):
            assert a == b, f"{model_id}.{r} after step {k + 1}: libcosim {a!r}, fmpy {b!r}"


# ------------------------------------------------------------------------------------------------
# 2. An E5 case under libcosim's fixed-step (Jacobi) algorithm and under our Jacobi master.
# ------------------------------------------------------------------------------------------------

E5, E5_CASE = "e5_muscles", "PID | ramp"


def e5_file(tmp_path, step):
    exp = json.loads((ROOT / "experiments" / f"{E5}.json").read_text())
    exp["cases"] = [c for c in exp["cases"] if c["name"] == E5_CASE]
    assert len(exp["cases"]) == 1 and not exp.get("events")
    exp["algorithm"], exp["step"] = "jacobi", step
    path = tmp_path / f"{E5}_jacobi_{step}.json"
    path.write_text(json.dumps(exp, indent=1))
    return exp, path


def hill_rows(path, out):
    if not HILL.exists():
        pytest.fail(f"{HILL} is missing: run `cargo build --release` first")
    r = subprocess.run([str(HILL), "run", str(path), "--out", str(out)], cwd=ROOT,
                       capture_output=True, text=True)
    assert r.returncode == 0, f"hill run failed:\n{r.stdout}\n{r.stderr}"
    [f] = list(pathlib.Path(out).glob("*.csv"))
    with open(f) as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


def libcosim_e5(exp, step_ns):
    """The experiment file's instances, start values, case values and connections in libcosim;
    the recorded variables after every step (libcosim initializes inside the first step, so there
    is no row at t0)."""
    lc = Libcosim({name: exp["fmus"][name] for name in exp["order"]}, step_ns)
    lc.initial({**exp["start_values"], **exp["cases"][0]["set"]})
    lc.connect(exp["connections"])
    n = round((exp["stop"] - exp["start"]) * 1e9 / step_ns)
    rows = []
    for _ in range(n):
        lc.step()
        rows.append({r: lc.get(r) for r in exp["record"]})
    return rows


@pytest.mark.parametrize("step_ns", [STEP_NS, DYADIC_STEP_NS], ids=["1 ms", "1/512 s"])
def test_e5_under_libcosim_equals_our_jacobi_master(tmp_path, monkeypatch, step_ns):
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    exp, path = e5_file(tmp_path, step_ns / 1e9)
    ours = hill_rows(path, tmp_path / "hill")
    lc = libcosim_e5(exp, step_ns)
    n = len(lc)
    assert len(ours) == n + 1
    h = exp["step"]
    times = [float(r["time"]) for r in ours[1:]]
    assert max(abs(a - lc_time(k + 1, step_ns)) for k, a in enumerate(times)) < 1e-9

    beta_ours = [float(r["pendulum.beta"]) for r in ours[1:]]
    beta_lc = [r["pendulum.beta"] for r in lc]
    peak = max(abs(b) for b in beta_ours)
    assert max(beta_ours) - min(beta_ours) > 0.5 * peak > 1e-3, "beta did not move"
    assert all(math.isfinite(b) for b in beta_lc)

    # Where our (t, h) first differs from libcosim's (t_n, t_{n+1} - t_n); the last step of our
    # master ends at stop exactly (h = stop - t).
    ours_th = [(k * h, h if k + 1 < n else exp["stop"] - k * h) for k in range(n)]
    lc_th = [(lc_time(k, step_ns), lc_time(k + 1, step_ns) - lc_time(k, step_ns)) for k in range(n)]
    first = next((k for k in range(n) if ours_th[k] != lc_th[k]), n)

    worst = {}
    for var in exp["record"]:
        a = [float(r[var]) for r in ours[1:]]
        b = [r[var] for r in lc]
        assert a[:first] == b[:first], f"{var} differs before the time grids do (step {first})"
        worst[var] = max(abs(x - y) / max(1.0, abs(x)) for x, y in zip(a, b))
    d_beta = max(abs(x - y) for x, y in zip(beta_ours, beta_lc))
    grids = "identical" if first == n else f"first differ at step {first} (t = {lc_time(first, step_ns)})"
    print(f"\n{E5} {E5_CASE!r}, step {step_ns} ns, {n} steps: time grids {grids}; "
          f"max |libcosim - ours| beta {d_beta:.3g} rad (peak {peak:.3g}); all recorded (relative): "
          + ", ".join(f"{v} {d:.2g}" for v, d in worst.items()))
    if first == n:
        # Same FMI calls with the same arguments in the same order per FMU: the same bits.
        assert beta_lc == beta_ours
        assert all(d == 0.0 for d in worst.values()), worst
    else:
        # Only the last bits of t and h differ (8.7e-19 s at 1 ms): rounding, not coupling.
        assert d_beta < 1e-12 * peak, f"libcosim and our Jacobi master differ by {d_beta} rad"
        assert all(d < 1e-12 for d in worst.values()), worst
