"""Shared fixtures of the fmpy checks: the packed FMU (built on demand), its model description,
a `simulate` helper that drives the proximal translation with a sine, and the cached default run.

The FMU is `$INSTRUMENT_IN_TUBE_FMU` if set, else `<target>/fmu/InstrumentInTube.fmu` with
`<target>` = `$CARGO_TARGET_DIR` or `./target`. When it is missing it is built with
`cargo run --release --bin package-fmu` (scripts/test_all.sh packages it before running pytest).
"""

import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]

# The default scene (scenes/ch4_translation.json) driven as in the README: 20 mm at 1 Hz, 2 s.
DEFAULT_AMPLITUDE = 0.02
DEFAULT_FREQUENCY = 1.0
DEFAULT_DURATION = 2.0
DEFAULT_STEP = 1e-3


def _target_dir() -> Path:
    t = os.environ.get("CARGO_TARGET_DIR")
    if t:
        p = Path(t)
        return p if p.is_absolute() else (ROOT / p)
    return ROOT / "target"


@pytest.fixture(scope="session")
def fmu_path() -> Path:
    override = os.environ.get("INSTRUMENT_IN_TUBE_FMU")
    if override:
        path = Path(override)
        if not path.is_file():
            pytest.fail(f"INSTRUMENT_IN_TUBE_FMU={override} does not exist")
        return path
    path = _target_dir() / "fmu" / "InstrumentInTube.fmu"
    if not path.is_file():
        cmd = ["cargo", "run", "--release", "--bin", "package-fmu"]
        proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        if proc.returncode != 0 or not path.is_file():
            pytest.fail(
                f"{' '.join(cmd)} failed ({proc.returncode}); {path} missing\n"
                f"{proc.stdout}\n{proc.stderr}"
            )
    return path


@pytest.fixture(scope="session")
def unzipdir(fmu_path, tmp_path_factory) -> str:
    """The FMU extracted once, so that each simulation does not unpack it again."""
    from fmpy import extract

    return extract(str(fmu_path), unzipdir=str(tmp_path_factory.mktemp("fmu")))


@pytest.fixture(scope="session")
def model_description(fmu_path):
    from fmpy import read_model_description

    return read_model_description(str(fmu_path))


@pytest.fixture(scope="session")
def start(model_description):
    """Start values of the parameters, as floats (strings stay strings)."""
    out = {}
    for v in model_description.modelVariables:
        if v.causality == "parameter":
            out[v.name] = float(v.start) if v.type == "Real" else v.start
    return out


def sine_input(amplitude: float, frequency: float, duration: float, dt: float = 1e-3):
    """An fmpy input signal: x_in = A sin(2 pi f t) sampled every dt (linear in between),
    theta_in = 0."""
    n = int(round(duration / dt))
    t = np.linspace(0.0, n * dt, n + 1)
    sig = np.zeros(t.size, dtype=[("time", np.double), ("x_in", np.double), ("theta_in", np.double)])
    sig["time"] = t
    sig["x_in"] = amplitude * np.sin(2.0 * math.pi * frequency * t)
    return sig


def sine_velocity(amplitude: float, frequency: float, t):
    return amplitude * 2.0 * math.pi * frequency * np.cos(2.0 * math.pi * frequency * t)


@pytest.fixture(scope="session")
def simulate(unzipdir):
    """simulate(amplitude, frequency, duration, step, **kwargs) -> fmpy result (structured array)
    with every output recorded at each communication point. fmpy sets the sampled sine without
    derivatives, so the FMU extrapolates it (`input_interpolation = extrapolate`, 2) unless
    `start_values` says otherwise; with the default `hold` a sampled sine is a staircase."""
    from fmpy import simulate_fmu

    def run(amplitude, frequency, duration, step, start_values=None, set_input_derivatives=False):
        return simulate_fmu(
            unzipdir,
            fmi_type="CoSimulation",
            start_time=0.0,
            stop_time=duration,
            output_interval=step,
            input=sine_input(amplitude, frequency, duration),
            start_values={"input_interpolation": 2, **(start_values or {})},
            set_input_derivatives=set_input_derivatives,
        )

    return run


@pytest.fixture(scope="session")
def default_run(simulate):
    """The default scene, 20 mm at 1 Hz for 2 s with a 1 ms communication step."""
    return simulate(DEFAULT_AMPLITUDE, DEFAULT_FREQUENCY, DEFAULT_DURATION, DEFAULT_STEP)


def steady_sliding(t, amplitude, frequency, t_min=0.5):
    """Mask of steady sliding: |dx_in/dt| above half its peak, after t_min."""
    v = sine_velocity(amplitude, frequency, t)
    peak = amplitude * 2.0 * math.pi * frequency
    return (t > t_min) & (np.abs(v) > 0.5 * peak), v


@pytest.fixture(scope="session")
def simulate_with_derivatives(unzipdir, model_description):
    """A minimal co-simulation master (fmpy's FMU2Slave) that sets x_in and its first and second
    time derivatives (fmi2SetRealInputDerivatives, orders 1 and 2) at every communication point.
    fmpy's own simulate_fmu(set_input_derivatives=True) cannot be used here: fmpy 0.3.32 sizes its
    derivative buffer for nine inputs and fails for two. Returns the outputs at each point as a
    structured array like simulate_fmu's."""
    from fmpy.fmi2 import FMU2Slave

    md = model_description
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    reals = [v for v in outputs if v.type == "Real"]
    ints = [v for v in outputs if v.type == "Integer"]
    dtype = [("time", np.double)] + [(v.name, np.double) for v in reals] + [(v.name, np.int32) for v in ints]

    def run(amplitude, frequency, duration, step):
        w = 2.0 * math.pi * frequency
        fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName="derivatives",
        )
        fmu.instantiate()
        rows = []

        def sample(t):
            rows.append(
                (t,
                 *fmu.getReal([v.valueReference for v in reals]),
                 *fmu.getInteger([v.valueReference for v in ints]))
            )

        try:
            fmu.setupExperiment(startTime=0.0, stopTime=duration)
            fmu.enterInitializationMode()
            fmu.setReal([vr["x_in"], vr["theta_in"]], [0.0, 0.0])
            fmu.exitInitializationMode()
            sample(0.0)
            n = int(round(duration / step))
            for k in range(n):
                t = k * step
                x = amplitude * math.sin(w * t)
                xd = amplitude * w * math.cos(w * t)
                xdd = -amplitude * w * w * math.sin(w * t)
                fmu.setReal([vr["x_in"], vr["theta_in"]], [x, 0.0])
                fmu.setRealInputDerivatives(
                    [vr["x_in"], vr["x_in"], vr["theta_in"], vr["theta_in"]], [1, 2, 1, 2], [xd, xdd, 0.0, 0.0]
                )
                fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
                sample((k + 1) * step)
            fmu.terminate()
        finally:
            fmu.freeInstance()
        return np.array(rows, dtype=dtype)

    return run


# --- long validation variants: skipped unless pytest runs with --long -----------------
def pytest_addoption(parser):
    parser.addoption(
        "--long",
        action="store_true",
        default=False,
        help="also run the long validation variants (scripts/validate_full.sh)",
    )


def pytest_configure(config):
    config.addinivalue_line("markers", "long: long validation variant, run only with --long")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--long"):
        return
    skip = pytest.mark.skip(reason="long variant: run with --long (scripts/validate_full.sh)")
    for item in items:
        if "long" in item.keywords:
            item.add_marker(skip)


_CHILD = textwrap.dedent(
    """
    import json
    import sys
    from fmpy import simulate_fmu

    messages = []

    def logger(env, instance, status, category, message):
        messages.append(message.decode(errors="replace") if message else "")

    try:
        simulate_fmu(sys.argv[1], stop_time=0.01, output_interval=1e-3,
                     start_values=json.loads(sys.argv[2]), logger=logger, debug_logging=True)
        print("NO-ERROR")
    except Exception as e:
        print("RAISED", type(e).__name__, e)
    for m in messages:
        print("LOG", m)
    """
)


def error_in_child(unzipdir, start_values):
    """Runs the FMU with `start_values` (the scene file among them, if any) for 10 ms in a child
    Python process, so that a crash fails the test instead of taking pytest down; asserts that the
    child survived and that fmpy raised. Returns (stdout, the FMI log lines)."""
    import json

    proc = subprocess.run(
        [sys.executable, "-c", _CHILD, unzipdir, json.dumps(start_values)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    out = proc.stdout
    assert proc.returncode == 0, f"the host process died ({proc.returncode}):\n{out}\n{proc.stderr}"
    assert "RAISED" in out and "NO-ERROR" not in out, out
    return out, [line for line in out.splitlines() if line.startswith("LOG")]
