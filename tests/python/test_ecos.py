"""The SSP export run by an independent master: `hill ssp` writes an E5 case as an SSP 1.0 package,
the C++ co-simulation engine ecos (PyPI package ecospy) runs it, and its pendulum.beta at every
communication point must agree with the Rust master's CSV (`hill run`).

ecos' only algorithm is a fixed-step Jacobi scheme (every instance sets its inputs, steps from t
to t + h and reads its outputs, the instances in parallel; the connections move the values after
all have stepped), so the Rust master runs a copy of the experiment file with
"algorithm": "jacobi". The two then make the same FMI calls with the same values, and the traces
agree to rounding (ecos accumulates t += h, we use t0 + n h). The Gauss-Seidel trace of the
original file is compared as well, for the record (that is a coupling error, not a bug).

ecos reports no FMU errors (a refused set or a failed doStep goes unnoticed), so the test checks
values: the parameters arrived, the traces are finite and move, and they agree.
"""
import csv
import json
import math
import pathlib
import subprocess
import xml.etree.ElementTree as ET
import zipfile

import pytest

try:
    from ecospy import EcosSimulation
except Exception as e:  # the wheel's libecosc.so needs libtbb12 (scripts/setup.sh installs it)
    pytest.skip(f"ecospy cannot be imported ({e}); run scripts/setup.sh (pip ecospy, apt libtbb12)",
                allow_module_level=True)

ROOT = pathlib.Path(__file__).resolve().parents[2]
HILL = ROOT / "target" / "release" / "hill"
PARAMETER_SET = "start_values"  # hill_cosim::ssp::PARAMETER_SET
SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
SSC = "{http://ssp-standard.org/SSP1/SystemStructureCommon}"


def hill(*args):
    if not HILL.exists():
        pytest.fail(f"{HILL} is missing: run `cargo build --release` first")
    r = subprocess.run([str(HILL), *map(str, args)], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, f"hill {' '.join(map(str, args))} failed:\n{r.stdout}\n{r.stderr}"
    return r.stdout


def one_case(name, case, algorithm, path):
    exp = json.loads((ROOT / "experiments" / f"{name}.json").read_text())
    if case is not None:
        exp["cases"] = [c for c in exp["cases"] if c["name"] == case]
        assert len(exp["cases"]) == 1, case
    assert not exp.get("events"), "ecos cannot run timed events"
    exp["algorithm"] = algorithm
    path.write_text(json.dumps(exp, indent=1))
    return exp


def master_trace(file, out, var):
    hill("run", file, "--out", out)
    [csv_file] = list(pathlib.Path(out).glob("*.csv"))
    with open(csv_file) as f:
        rows = list(csv.DictReader(f))
    return [float(r["time"]) for r in rows], [float(r[var]) for r in rows]


def ecos_trace(ssp, var, checks):
    """Run the package in ecos with the start time, stop time and step size it carries."""
    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    assert root.get("version") == "1.0"
    de = root.find(f"{SSD}DefaultExperiment")
    start, stop = float(de.get("startTime")), float(de.get("stopTime"))
    ann = de.find(f"{SSD}Annotations/{SSC}Annotation")
    step = float(list(ann)[0].get("stepSize"))
    n = round((stop - start) / step)
    ident = var.replace(".", "::", 1)
    with EcosSimulation(ssp_path=str(ssp), step_size=step) as sim:
        assert sim.init(start, PARAMETER_SET)
        for ref, want in checks.items():  # the parameter set arrived (ecos would not say)
            i = ref.replace(".", "::", 1)
            got = sim.get_bool(i) if isinstance(want, bool) else sim.get_real(i) if isinstance(want, float) else sim.get_integer(i)
            assert got == want, f"ecos: {ref} = {got}, the SSP sets {want}"
        times, values = [sim.get_time()], [sim.get_real(ident)]
        for _ in range(n):
            sim.step()
            times.append(sim.get_time())
            values.append(sim.get_real(ident))
        sim.terminate()
    return times, values


CASES = [
    ("e5_torque", "PID | ramp", "pendulum.beta", {"ctrl.controller": 2, "ctrl.delay": 0.1, "pendulum.perturbation": 1,
                                 "pendulum.interpolate_inputs": True}),
    ("e5_muscles", "PID | ramp", "pendulum.beta", {"ctrl.controller": 2, "ctrl.Kp": 1.0, "flexor.interpolate_u": True,
                                  "pendulum.r_moment": 0.05}),
    # The other two FMUs, so that every FMU of the project runs under ecos with asserted values.
    ("ce_isotonic_load_mass", None, "ce.l_CE", {"ce.m_load": 0.05, "ce.F_ext": 5.0, "ce.clamped": False}),
    ("rig_quick_release", None, "rig.y2", {"rig.t_QR": 0.5, "rig.F_ext": 5.0}),
]


@pytest.mark.parametrize("name,case,var,checks", CASES, ids=[f"{n} {c}" for n, c, _, _ in CASES])
def test_ecos_runs_the_exported_ssp_like_our_jacobi_master(tmp_path, monkeypatch, name, case, var, checks):
    # ecos unpacks the package under the temporary directory and leaves it there: keep it in tmp_path.
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    jac = tmp_path / f"{name}_jacobi.json"
    exp = one_case(name, case, "jacobi", jac)
    gs = tmp_path / f"{name}_gs.json"
    one_case(name, case, "gauss-seidel", gs)

    ssp = tmp_path / f"{name}.ssp"
    hill("ssp", jac, "--case", 0, "--out", ssp)
    t_e, b_e = ecos_trace(ssp, var, checks)
    t_j, b_j = master_trace(jac, tmp_path / "jacobi", var)
    t_g, b_g = master_trace(gs, tmp_path / "gs", var)

    n = round((exp["stop"] - exp["start"]) / exp["step"])
    assert len(b_e) == len(b_j) == len(b_g) == n + 1
    assert max(abs(a - b) for a, b in zip(t_e, t_j)) < 1e-9
    assert all(math.isfinite(b) for b in b_e)
    peak = max(abs(b) for b in b_j)
    assert max(b_j) - min(b_j) > 1e-3 * peak, f"{var} did not move: {min(b_j)} .. {max(b_j)}"
    d_jac = max(abs(a - b) for a, b in zip(b_e, b_j))
    d_gs = max(abs(a - b) for a, b in zip(b_e, b_g))
    print(f"\n{name} {case!r}: peak |{var}| {peak:.6g}; max |ecos - ours|: "
          f"Jacobi {d_jac:.3g} ({100 * d_jac / peak:.3g} % of peak), "
          f"Gauss-Seidel {d_gs:.3g} ({100 * d_gs / peak:.3g} % of peak)")
    # The coupling tolerance of the project (1 % of the peak) ...
    assert d_jac < 0.01 * peak
    # ... and, since both masters run the same Jacobi scheme, agreement to rounding.
    assert d_jac < 1e-9 * peak, f"ecos and our Jacobi master differ by {d_jac} rad: not the same scheme?"
