"""FMI 3.0 Model Exchange of contractile_element, muscle and pendulum through fmpy: CVODE
(`simulate_fmu(target/fmu/fmi3/<id>.fmu, fmi_type='ModelExchange')`, fmpy's FMU3Model) on the
driven cases of test_model_exchange.py, compared with the FMI 2.0 Model Exchange run of the same
FMU (the same binary and model code behind both: the derivatives and event indicators are
bit-identical, tests/fmi3_me.rs). The stated tolerance is 1e-12 of the output's largest
magnitude (fmpy drives both versions through the same CVODE loop); README.md gives the measured
differences."""
import numpy as np
from fmpy import read_model_description, simulate_fmu

from conftest import FMU_DIR, fmu_path
from test_model_exchange import H, RTOL, table

TOL = 1e-12  # max |FMI 3.0 - FMI 2.0| relative to the output's largest magnitude


def fmi3_path(model_id):
    fmu_path(model_id)  # fails with the hint when the FMUs are not built
    return str(FMU_DIR / "fmi3" / f"{model_id}.fmu")


def me_both(model_id, outputs, stop, start_values=None, inputs=None):
    """The FMI 3.0 and the FMI 2.0 Model Exchange (CVODE) runs."""
    common = dict(stop_time=stop, output=outputs, start_values=start_values or {}, input=inputs,
                  output_interval=H, fmi_type="ModelExchange", solver="CVode",
                  relative_tolerance=RTOL)
    return (simulate_fmu(fmi3_path(model_id), **common),
            simulate_fmu(str(fmu_path(model_id)), **common))


def compare(model_id, three, two, names):
    assert len(three) == len(two), model_id
    assert np.array_equal(three["time"], two["time"]), model_id
    for name in names:
        a, b = np.asarray(three[name], dtype=float), np.asarray(two[name], dtype=float)
        d, m = float(np.max(np.abs(a - b))), float(np.max(np.abs(b)))
        print(f"{model_id} FMI 3.0 vs FMI 2.0 ME: {name} max diff {d:.3e} of {m:.3e}")
        assert d <= TOL * max(m, 1e-300), (model_id, name, d, m)


def test_fmi3_declares_model_exchange():
    for model_id, n_states, n_events in [("contractile_element", 2, 1), ("muscle", 2, 5),
                                         ("pendulum", 2, 1)]:
        md = read_model_description(fmi3_path(model_id))
        assert md.fmiVersion == "3.0"
        assert md.modelExchange is not None and md.coSimulation is not None, model_id
        assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == model_id
        assert len(md.derivatives) == n_states, model_id
        assert len(md.eventIndicators) == n_events, model_id
    for model_id in ["delay_pid", "motor_disc_rig"]:
        assert read_model_description(fmi3_path(model_id)).modelExchange is None, model_id


def test_pendulum_driven_by_a_torque():
    t = np.arange(0.0, 1.0 + H / 2, H)
    u = table([("tau", np.float64)], t, [5.0 * np.sin(2 * np.pi * t)])
    three, two = me_both("pendulum", ["theta", "omega"], 1.0, {"theta_start": 0.0}, u)
    compare("pendulum", three, two, ["theta", "omega"])


def test_pendulum_topple_ends_both_at_the_located_event():
    three, two = me_both("pendulum", ["theta", "toppled"], 2.0)
    print(f"pendulum topple: FMI 3.0 t = {three['time'][-1]!r}, FMI 2.0 t = {two['time'][-1]!r}")
    assert three["toppled"][-1] and two["toppled"][-1]
    assert three["time"][-1] == two["time"][-1]
    compare("pendulum topple", three, two, ["theta"])


def test_muscle_driven_by_stimulation_and_length():
    t = np.arange(0.0, 1.0 + H / 2, H)
    w = 2 * np.pi
    u = table([("u", np.float64), ("l_MTC", np.float64), ("v_MTC", np.float64)], t,
              [0.5 + 0.4 * np.sin(2 * w * t), 0.34 + 0.01 * np.sin(w * t), 0.01 * w * np.cos(w * t)])
    three, two = me_both("muscle", ["F_MTC", "l_CE", "gamma"], 1.0, {}, u)
    compare("muscle", three, two, ["F_MTC", "l_CE", "gamma"])


def test_contractile_element_under_changing_activation():
    t = np.arange(0.0, 1.0 + H / 2, H)
    u = table([("activation", np.float64)], t, [0.6 + 0.4 * np.sin(2 * np.pi * t)])
    three, two = me_both("contractile_element", ["l_CE", "F_CE", "v_CE"], 1.0, {}, u)
    compare("contractile_element", three, two, ["l_CE", "F_CE", "v_CE"])
