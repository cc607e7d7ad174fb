"""Model Exchange of contractile_element, muscle and pendulum through fmpy: CVODE (fmpy's
`simulate_fmu(..., fmi_type='ModelExchange')`) integrates the FMU's derivatives, and each driven
case agrees with the co-simulation run of the same FMU (its own error-controlled substeps) within
the stated tolerances. The inputs are tables at the co-simulation step: fmpy interpolates them
linearly for Model Exchange (with a time event where one jumps) and sets the value at each
communication point for co-simulation, where the FMU holds it over the step (the muscle's l_MTC
moves with v_MTC). The differences are those of the input holds, O(h) with h = 0.1 ms, and of
CVODE's tolerance (relative 1e-8); README.md gives the measured values."""
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from conftest import fmu_path

H = 1e-4  # co-simulation step and input table spacing (s)
RTOL = 1e-8  # CVODE's relative tolerance
# The stated tolerances: max |ME - CS| relative to the output's largest magnitude.
TOL = {"pendulum": 5e-3, "topple": 1e-3, "muscle": 1e-3, "ce_l_CE": 2e-4, "ce_v_CE": 3e-3}


def table(names_types, t, columns):
    dtype = [("time", np.float64)] + [(n, ty) for n, ty in names_types]
    out = np.zeros(len(t), dtype=dtype)
    out["time"] = t
    for (n, _), c in zip(names_types, columns):
        out[n] = c
    return out


def both(model_id, outputs, stop, start_values=None, inputs=None):
    """The Model Exchange (CVODE) and the co-simulation run, on the co-simulation's time grid."""
    path = str(fmu_path(model_id))
    common = dict(stop_time=stop, output=outputs, start_values=start_values or {}, input=inputs,
                  output_interval=H)
    me = simulate_fmu(path, fmi_type="ModelExchange", solver="CVode",
                      relative_tolerance=RTOL, **common)
    cs = simulate_fmu(path, fmi_type="CoSimulation", step_size=H, **common)
    return me, cs


def worst(me, cs, name, t_from=0.0):
    """max |ME - CS| of output `name` over the co-simulation's points at t >= t_from (ME
    interpolated linearly onto them) and the output's largest magnitude."""
    keep = (cs["time"] >= t_from) & (cs["time"] <= me["time"][-1])
    a = np.interp(cs["time"][keep], me["time"], me[name])
    return float(np.max(np.abs(a - cs[name][keep]))), float(np.max(np.abs(cs[name][keep])))


def test_both_interfaces_are_declared():
    for model_id, n_states, n_events in [("contractile_element", 2, 1), ("muscle", 2, 5),
                                         ("pendulum", 2, 1)]:
        md = read_model_description(str(fmu_path(model_id)))
        assert md.modelExchange is not None and md.coSimulation is not None, model_id
        assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == model_id
        assert len(md.derivatives) == n_states, model_id
        assert md.numberOfEventIndicators == n_events, model_id
    for model_id in ["delay_pid", "motor_disc_rig"]:
        md = read_model_description(str(fmu_path(model_id)))
        assert md.modelExchange is None, model_id


def test_pendulum_driven_by_a_torque():
    t = np.arange(0.0, 1.0 + H / 2, H)
    u = table([("tau", np.float64)], t, [5.0 * np.sin(2 * np.pi * t)])
    me, cs = both("pendulum", ["theta", "omega"], 1.0, {"theta_start": 0.0}, u)
    d_theta, m_theta = worst(me, cs, "theta")
    d_omega, m_omega = worst(me, cs, "omega")
    print(f"pendulum: theta {d_theta:.3e} of {m_theta:.3e} rad, omega {d_omega:.3e} of {m_omega:.3e} rad/s")
    assert d_theta < TOL["pendulum"] * m_theta
    assert d_omega < TOL["pendulum"] * m_omega


def test_pendulum_topple_is_a_located_state_event():
    me, cs = both("pendulum", ["theta", "toppled"], 2.0)
    # Co-simulation ends at the end of the step that passes 30 deg; Model Exchange at the event.
    t_me, t_cs = me["time"][-1], cs["time"][-1]
    print(f"pendulum topple: ME t = {t_me:.9f} s, CS t = {t_cs:.4f} s")
    assert me["toppled"][-1] and cs["toppled"][-1]
    print(f"theta at the ME end {me['theta'][-1]!r}, 30 deg = {np.radians(30.0)!r}")
    assert abs(me["theta"][-1] - np.radians(30.0)) < 1e-5
    assert 0.0 <= t_cs - t_me <= H + 1e-12
    d, m = worst(me, cs, "theta")
    print(f"pendulum topple: theta {d:.3e} of {m:.3e} rad")
    assert d < TOL["topple"] * m, d


def test_muscle_driven_by_stimulation_and_length():
    t = np.arange(0.0, 1.0 + H / 2, H)
    w = 2 * np.pi
    u = table([("u", np.float64), ("l_MTC", np.float64), ("v_MTC", np.float64)], t,
              [0.5 + 0.4 * np.sin(2 * w * t), 0.34 + 0.01 * np.sin(w * t), 0.01 * w * np.cos(w * t)])
    me, cs = both("muscle", ["F_MTC", "l_CE", "gamma"], 1.0, {}, u)
    for name, rel in [("F_MTC", TOL["muscle"]), ("l_CE", TOL["muscle"]), ("gamma", TOL["muscle"])]:
        d, m = worst(me, cs, name)
        print(f"muscle: {name} {d:.3e} of {m:.3e}")
        assert d < rel * m, (name, d, m)


def test_contractile_element_under_changing_activation():
    # Released from the start (clamped = false): fmpy sets every input in Continuous-Time Mode
    # too, which FMI 2.0 allows for continuous inputs only, so the Boolean `clamped` is no
    # table input here (tests/me_conformance.rs sets it in Event Mode).
    t = np.arange(0.0, 1.0 + H / 2, H)
    u = table([("activation", np.float64)], t, [0.6 + 0.4 * np.sin(2 * np.pi * t)])
    me, cs = both("contractile_element", ["l_CE", "F_CE", "v_CE"], 1.0, {}, u)
    # From the first step on: the co-simulation's outputs at t = 0 are those before the massless
    # end takes its length for F_ext (at the first step), Model Exchange's after the event
    # iteration at t = 0.
    for name, rel in [("l_CE", TOL["ce_l_CE"]), ("v_CE", TOL["ce_v_CE"])]:
        d, m = worst(me, cs, name, t_from=H)
        print(f"contractile_element: {name} {d:.3e} of {m:.3e}")
        assert d < rel * m, (name, d, m)
