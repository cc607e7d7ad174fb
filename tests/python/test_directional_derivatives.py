"""The directional derivatives through fmpy's own wrappers (a second importer besides the
C-ABI tests of tests/directional_derivatives.rs): fmpy's FMU2Model.getDirectionalDerivative
against central differences of fmi2GetDerivatives in Model Exchange, and fmpy's
FMU3Model.getAdjointDerivative against the transpose of FMU3Model.getDirectionalDerivative.
docs/derivatives.md."""
import ctypes
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model
from fmpy.fmi3 import FMU3Model

from conftest import FMU_DIR, fmu_path

# (states, inputs as (name, value)) of a point away from the force-velocity kink.
POINTS = {
    "muscle": ([0.095, 0.8], [("u", 0.3), ("l_MTC", 0.335), ("v_MTC", -0.1)]),
    "contractile_element": ([0.1, 0.203], [("activation", 0.7), ("F_ext", 6.0)]),
    "pendulum": ([0.1, -0.4], [("tau", 3.0), ("F_flexor", 120.0), ("F_extensor", 80.0)]),
}


def ptr(a):
    """A float64 array as the double* fmpy's vector functions pass on."""
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def set_x(fmu, x):
    x = np.ascontiguousarray(x, dtype=float)
    fmu.setContinuousStates(ptr(x), len(x))


def get_dx(fmu, n):
    dx = np.zeros(n)
    fmu.getDerivatives(ptr(dx), n)
    return dx


def open_me(cls, path, md):
    fmu = cls(guid=md.guid if cls is FMU2Model else md.instantiationToken,
              unzipDirectory=extract(str(path)),
              modelIdentifier=md.modelExchange.modelIdentifier, instanceName="dd")
    fmu.instantiate()
    if cls is FMU2Model:
        fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    if cls is FMU2Model:
        fmu.newDiscreteStates()
    else:
        fmu.updateDiscreteStates()
    fmu.enterContinuousTimeMode()
    return fmu


@pytest.mark.parametrize("model_id", sorted(POINTS))
def test_fmpy_fmi2_directional_derivative_matches_central_differences(model_id):
    path = fmu_path(model_id)
    md = read_model_description(str(path))
    assert md.modelExchange.providesDirectionalDerivative
    vr = {v.name: v.valueReference for v in md.modelVariables}
    states = [d.variable.derivative for d in md.derivatives]
    derivs = [d.variable for d in md.derivatives]
    x0, inputs = POINTS[model_id]
    fmu = open_me(FMU2Model, path, md)
    try:
        set_x(fmu, x0)
        for name, value in inputs:
            fmu.setReal([vr[name]], [value])
        unknowns = [d.valueReference for d in derivs]
        knowns = [s.valueReference for s in states] + [vr[n] for n, _ in inputs]
        base = np.array(x0 + [v for _, v in inputs], dtype=float)
        worst = 0.0
        for k, known in enumerate(knowns):
            seed = [0.0] * len(knowns)
            seed[k] = 1.0
            an = np.array(fmu.getDirectionalDerivative(unknowns, knowns, seed))

            def f(value):
                x = base.copy()
                x[k] = value
                set_x(fmu, x[:len(x0)])
                for j, (name, _) in enumerate(inputs):
                    fmu.setReal([vr[name]], [x[len(x0) + j]])
                return get_dx(fmu, len(x0))

            h = 1e-4 * max(abs(base[k]), 1e-3)
            d1 = (f(base[k] + h) - f(base[k] - h)) / (2 * h)
            d2 = (f(base[k] + h / 2) - f(base[k] - h / 2)) / h
            fd = (4 * d2 - d1) / 3
            f(base[k])
            rel = np.abs(an - fd) / np.maximum(np.maximum(np.abs(an), np.abs(fd)), 1e-6)
            assert rel.max() <= 1e-6, (model_id, known, an, fd)
            worst = max(worst, rel.max())
        print(f"{model_id}: fmpy fmi2GetDirectionalDerivative vs central differences, max rel {worst:.1e}")
    finally:
        fmu.terminate()
        fmu.freeInstance()


@pytest.mark.parametrize("model_id", sorted(POINTS))
def test_fmpy_fmi3_adjoint_is_the_transpose(model_id):
    path = FMU_DIR / "fmi3" / f"{model_id}.fmu"
    md = read_model_description(str(path))
    # fmpy 0.3.32 reads FMI 3.0's providesDirectionalDerivatives under FMI 2.0's name (singular),
    # so the flags are read from the XML itself.
    with zipfile.ZipFile(path) as z:
        xml = z.read("modelDescription.xml").decode()
    me = xml[xml.index("<ModelExchange"):].split(">", 1)[0]
    assert 'providesDirectionalDerivatives="true"' in me
    assert 'providesAdjointDerivatives="true"' in me
    vr = {v.name: v.valueReference for v in md.modelVariables}
    x0, inputs = POINTS[model_id]
    unknowns = [u.variable.valueReference for u in md.outputs + md.derivatives
                if u.variable.type == "Float64"]
    unknowns = list(dict.fromkeys(unknowns))
    knowns = [d.variable.derivative.valueReference for d in md.derivatives] + [vr[n] for n, _ in inputs]
    fmu = open_me(FMU3Model, path, md)
    try:
        set_x(fmu, x0)
        for name, value in inputs:
            fmu.setFloat64([vr[name]], [value])
        cols = [fmu.getDirectionalDerivative(unknowns, knowns, list(np.eye(len(knowns))[k]))
                for k in range(len(knowns))]
        jac = np.array(cols).T
        # fmpy's nSensitivity defaults to len(unknowns), the forward length; the adjoint's
        # sensitivity has one entry per known (the FMU refuses the default, naming both).
        rows = [fmu.getAdjointDerivative(unknowns, knowns, list(np.eye(len(unknowns))[r]),
                                         nSensitivity=len(knowns))
                for r in range(len(unknowns))]
        assert np.array_equal(np.array(rows), jac)
        assert np.abs(jac).max() > 0
        zero = fmu.getAdjointDerivative(unknowns, knowns, [0.0] * len(unknowns),
                                        nSensitivity=len(knowns))
        assert all(z == 0.0 for z in zero)
    finally:
        fmu.terminate()
        fmu.freeInstance()


MUSCLE_PARAMETERS = ["F_max", "l_CE_opt", "l_SEE0"]


def test_fmpy_fmi3_cosimulation_derivatives_by_the_muscle_parameters():
    """FMI 3.0 co-simulation through fmpy's FMU3Slave: the outputs' derivatives by F_max,
    l_CE_opt and l_SEE0 at the start against central differences between instances whose
    parameter was set apart. The start state is given (init_equilibrium = false: l_CE_start,
    gamma_start), so it does not move with the parameters and the difference is the partial at
    fixed states and inputs that the FMU returns."""
    from fmpy.fmi3 import FMU3Slave
    path = FMU_DIR / "fmi3" / "muscle.fmu"
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(str(path))
    start = [("l_CE_start", 0.095), ("gamma_start", 0.8), ("u", 0.3), ("l_MTC", 0.335),
             ("v_MTC", -0.1)]
    outputs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Float64"]
    unknowns = [v.valueReference for v in outputs]
    knowns = [vr[n] for n in MUSCLE_PARAMETERS]

    def opened(changes):
        fmu = FMU3Slave(guid=md.instantiationToken, unzipDirectory=unzipped,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="p")
        fmu.instantiate()
        fmu.enterInitializationMode(startTime=0.0)
        fmu.setBoolean([vr["init_equilibrium"]], [False])
        for name, value in start + changes:
            fmu.setFloat64([vr[name]], [value])
        fmu.exitInitializationMode()
        return fmu

    def closed(fmu):
        fmu.terminate()
        fmu.freeInstance()

    fmu = opened([])
    try:
        base = fmu.getFloat64(knowns)
        jac = np.array([fmu.getDirectionalDerivative(unknowns, knowns, list(np.eye(3)[k]))
                        for k in range(3)]).T
        rows = np.array([fmu.getAdjointDerivative(unknowns, knowns,
                                                  list(np.eye(len(unknowns))[r]),
                                                  nSensitivity=3)
                         for r in range(len(unknowns))])
        assert np.array_equal(rows, jac)
    finally:
        closed(fmu)

    def values(name, value):
        f = opened([(name, value)])
        try:
            return np.array(f.getFloat64(unknowns))
        finally:
            closed(f)

    worst = 0.0
    for k, name in enumerate(MUSCLE_PARAMETERS):
        h = 1e-4 * base[k]
        d1 = (values(name, base[k] + h) - values(name, base[k] - h)) / (2 * h)
        d2 = (values(name, base[k] + h / 2) - values(name, base[k] - h / 2)) / h
        fd = (4 * d2 - d1) / 3
        an = jac[:, k]
        rel = np.abs(an - fd) / np.maximum(np.maximum(np.abs(an), np.abs(fd)), 1e-6)
        assert rel.max() <= 1e-6, (name, an, fd)
        assert np.abs(an).max() > 0, name
        worst = max(worst, rel.max())
    print(f"muscle FMI 3.0 co-simulation: derivatives by {MUSCLE_PARAMETERS} vs central "
          f"differences, max rel {worst:.1e}")
