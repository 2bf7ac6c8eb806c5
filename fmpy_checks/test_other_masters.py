"""The FMU under two more FMI 2.0 masters, both from PyPI: libcosim (`libcosimpy`, the Open
Simulation Platform's co-simulation library, which loads FMUs through FMI Library) and FMI++
(`fmipp`). Each drives the default scene with x_in = 20 mm·sin(2π·1 Hz·t), 1 ms communication steps
for 2 s (the sine's value at each communication point, set before the step, with the FMU's
default `input_interpolation = hold`, which neither master is asked to change: libcosim 0.0.6 lists
no Enumeration variable), as fmpy's FMU2Slave does the same; every Real output must agree
with fmpy's within 1e-3 of its scale, max(1, max |fmpy|) in SI units.

They need not agree bit for bit: each master computes the communication points its own way
(libcosim counts time in nanoseconds), and the last bits of the step sizes differ.

FMI++ passes a tolerance of its own to `fmi2SetupExperiment`, tighter than fmpy's (none: the
scene's rtol 1e-4), and the master's tolerance sets the integrator's rtol and the absolute
tolerances with it; the two runs would then differ by the default tolerance's own error (1.1e-3 of
max_bending_stress's scale). The FMI++ run therefore sets the `rtol` parameter to 1e-4, which the
master's tolerance does not override, so that both masters ask for the same accuracy.
FMI++ 2.1 is built from its PyPI sdist by scripts/install_fmipp.sh (scripts/setup.sh runs it)."""

import math

import numpy as np
import pytest

from conftest import DEFAULT_AMPLITUDE, DEFAULT_DURATION, DEFAULT_FREQUENCY, DEFAULT_STEP

TOLERANCE = 1e-3
N_STEPS = int(round(DEFAULT_DURATION / DEFAULT_STEP))


def x_in(k):
    """The README's sine, 20 mm at 1 Hz, at the communication point k."""
    return DEFAULT_AMPLITUDE * math.sin(2.0 * math.pi * DEFAULT_FREQUENCY * k * DEFAULT_STEP)


@pytest.fixture(scope="module")
def fmpy_run(unzipdir, model_description, real_outputs):
    """fmpy's FMU2Slave with the same inputs: the outputs after each step."""
    from fmpy.fmi2 import FMU2Slave

    md = model_description
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="fmpy")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0, stopTime=DEFAULT_DURATION)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    rows = []
    for k in range(N_STEPS):
        fmu.setReal([vr["x_in"]], [x_in(k)])
        fmu.doStep(currentCommunicationPoint=k * DEFAULT_STEP, communicationStepSize=DEFAULT_STEP)
        rows.append(fmu.getReal([v.valueReference for v in real_outputs]))
    fmu.terminate()
    fmu.freeInstance()
    rows = np.asarray(rows)
    return {v.name: rows[:, j] for j, v in enumerate(real_outputs)}


@pytest.fixture(scope="module")
def real_outputs(model_description):
    return [v for v in model_description.modelVariables if v.causality == "output" and v.type == "Real"]


def compare(rows, fmpy_run, real_outputs, master):
    rows = np.asarray(rows)
    assert rows.shape == (N_STEPS, len(real_outputs))
    worst = (0.0, "")
    for j, v in enumerate(real_outputs):
        ref = fmpy_run[v.name]
        assert ref.size == N_STEPS
        scale = max(1.0, float(np.abs(ref).max()))
        dev = float(np.abs(rows[:, j] - ref).max()) / scale
        worst = max(worst, (dev, v.name))
        assert dev <= TOLERANCE, f"{master}: {v.name} differs from fmpy by {dev:.2e} of its scale"
    print(f"{master}: largest deviation from fmpy {worst[0]:.2e} of the scale ({worst[1]})")


def test_libcosim_agrees_with_fmpy(fmu_path, fmpy_run, real_outputs):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    execution = CosimExecution.from_step_size(step_size=int(round(DEFAULT_STEP * 1e9)))  # ns
    slave = execution.add_local_slave(
        local_slave=CosimLocalSlave(fmu_path=str(fmu_path), instance_name="wire")
    )
    inputs = CosimManipulator.create_override()
    execution.add_manipulator(manipulator=inputs)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    vr_x_in = 1  # x_in (src/fmi/variables.rs)
    vrs = [v.valueReference for v in real_outputs]
    rows = []
    for k in range(N_STEPS):
        inputs.slave_real_values(slave, [vr_x_in], [x_in(k)])
        assert execution.step(), f"libcosim step {k} failed"
        rows.append(observer.last_real_values(slave, vrs))
    compare(rows, fmpy_run, real_outputs, "libcosim")


def test_fmipp_agrees_with_fmpy(fmu_path, fmpy_run, real_outputs, tmp_path):
    import fmipp

    uri = fmipp.extractFMU(str(fmu_path), str(tmp_path))
    fmu = fmipp.FMUCoSimulationV2(uri, "InstrumentInTube", False, 1e-9)
    assert fmu.instantiate("fmipp", 0.0, False, False) == fmipp.statusOK
    # The same accuracy as fmpy's run, whatever tolerance FMI++ passes (module docstring).
    assert fmu.setRealValue("rtol", 1e-4) == fmipp.statusOK
    assert fmu.initialize(0.0, True, DEFAULT_DURATION) == fmipp.statusOK
    rows = []
    for k in range(N_STEPS):
        fmu.setRealValue("x_in", x_in(k))
        assert fmu.doStep(k * DEFAULT_STEP, DEFAULT_STEP, True) == fmipp.statusOK, f"FMI++ step {k}"
        rows.append([fmu.getRealValue(v.name) for v in real_outputs])
    compare(rows, fmpy_run, real_outputs, "FMI++")
