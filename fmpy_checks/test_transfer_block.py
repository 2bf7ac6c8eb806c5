"""The transfer block (`model = transfer_block`) through fmpy, like the full model's checks: the
`model` Enumeration in the validated model description, a run against the full model on the
default scene, rollback with fmi2GetFMUstate/fmi2SetFMUstate and a serialized state set into a
fresh instance (bit for bit), and bad parameters as error statuses with the reason, the host
surviving."""

import math
import sys

import numpy as np
import pytest

from conftest import error_in_child, steady_sliding

BLOCK = 2  # the `transfer_block` item of the Enumeration Model


def test_model_is_an_enumeration_with_full_as_default(model_description):
    md = model_description
    v = next(v for v in md.modelVariables if v.name == "model")
    assert v.type == "Enumeration" and v.causality == "parameter" and v.start == "1"
    t = next(t for t in md.typeDefinitions if t.name == v.declaredType.name)
    assert [i.name for i in t.items] == ["full", "transfer_block"]
    names = {v.name for v in md.modelVariables if v.causality == "output"}
    assert {"whip_flag", "stability_index"} <= names


def test_block_matches_the_full_model_on_the_default_scene(simulate):
    full = simulate(0.02, 1.0, 2.0, 1e-3, start_values={"quasi_static": 2})
    block = simulate(0.02, 1.0, 2.0, 1e-3, start_values={"model": BLOCK})
    t = block["time"]
    m = t > 0.5
    rms = math.sqrt(np.mean((block["F_in"][m] - full["F_in"][m]) ** 2) / np.mean(full["F_in"][m] ** 2))
    dx = math.sqrt(np.mean((block["x_out"][m] - full["x_out"][m]) ** 2))
    assert rms < 0.03, f"F_in RMS {100 * rms:.2f} %"
    assert dx < 1e-4, f"x_out RMS {dx} m"
    # The capstan in steady sliding (README: +0.3026 retracting, -0.3065 pushing for the full model).
    s, v = steady_sliding(t, 0.02, 1.0)
    ln = np.log(block["F_in"] / block["F_out"])
    for sign in (+1, -1):
        sel = s & (np.sign(-v) == sign)
        assert abs(np.mean(ln[sel]) - sign * 0.2 * math.pi / 2) < 0.1 * 0.2 * math.pi / 2
    for name in block.dtype.names:
        assert np.all(np.isfinite(block[name])), name


def _slave(unzipdir, md, name="tb"):
    from fmpy.fmi2 import FMU2Slave

    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=name)
    fmu.instantiate()
    return fmu


def test_rollback_and_a_serialized_state_continue_bit_for_bit(unzipdir, model_description):
    md = model_description
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = _slave(unzipdir, md)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setInteger([vr["model"]], [BLOCK])
    fmu.exitInitializationMode()
    h = 1e-3

    def run(f, k0, n):
        out = []
        for k in range(k0, k0 + n):
            t = k * h
            f.setReal([vr["x_in"], vr["theta_in"]], [0.01 * math.sin(2 * math.pi * t), 4.0 * t])
            f.doStep(t, h)
            out.append(f.getReal([vr["F_in"], vr["M_in"], vr["x_out"], vr["theta_out"]]))
        return out

    run(fmu, 0, 300)
    state = fmu.getFMUstate()
    data = fmu.serializeFMUstate(state)
    first = run(fmu, 300, 200)
    fmu.setFMUstate(state)
    assert run(fmu, 300, 200) == first
    other = _slave(unzipdir, md, "fresh")
    other.setFMUstate(other.deSerializeFMUstate(data))
    assert other.getInteger([vr["model"]]) == [BLOCK]
    assert run(other, 300, 200) == first
    for f in (fmu, other):
        f.terminate()
        f.freeInstance()


@pytest.mark.parametrize(
    "key, value, needle",
    [
        ("mu", "-0.1", "mu"),
        ("model", "3", "is not an item of Model"),
        ("scene_file", "free_wire_gravity.json", "needs a tube"),
    ],
)
def test_bad_parameters_are_errors_with_the_reason(unzipdir, key, value, needle):
    start = {"model": 2, key: value if key == "scene_file" else float(value)}
    out, logs = error_in_child(unzipdir, start)
    assert any(needle in line for line in logs), out


def test_identification_studies_pass_the_model_as_an_enumeration(fmu_path, monkeypatch):
    """The studies' `fmu.start_values` keep an Enumeration (model, quasi_static) an integer for
    fmi2SetInteger; a Real stays a float."""
    from conftest import ROOT
    from instrument_in_tube_studies.spec import load

    monkeypatch.setenv("INSTRUMENT_IN_TUBE_FMU", str(fmu_path))
    block = load(ROOT / "studies" / "transfer_block_heldout_translation_block.toml")
    full = load(ROOT / "studies" / "transfer_block_heldout_translation_full.toml")
    assert block.start_values == {"model": 2} and isinstance(block.start_values["model"], int)
    assert full.start_values == {"quasi_static": 2} and isinstance(full.start_values["quasi_static"], int)
    assert block.cases == full.cases  # the same hypercube: the cases pair


def test_the_fit_recovers_a_known_capstan(tmp_path):
    """scripts/fit_transfer_block.py's per-case fit on synthetic series with a known wrap factor,
    compliance and rolling stiffness gives them back."""
    sys.path.insert(0, str(__import__("conftest").ROOT / "scripts"))
    from fit_transfer_block import R_O, K_WALL, fit_case

    p = {"bend_radius": 0.3, "bend_angle": 1.2, "mu": 0.2, "tube_inner_radius": 2.0e-3, "E": 2e11,
         "spring_extension": 0.06}
    t = np.linspace(0.0, 2.0, 2001)
    xin = 0.02 * np.sin(2 * np.pi * t)
    v = np.gradient(xin, t)
    wrap, compliance, k_r = 0.95, 1.1, 2.0e-4
    a = np.where(v >= 0, -1.0, 1.0) * 0.2 * 1.2 * wrap  # sliding throughout
    fout = 7.0 - 120.0 * xin
    fin = fout * np.exp(a)
    mean_t = fout * np.expm1(a) / a
    c = compliance * 1.2 / (0.3 * K_WALL)
    xout = xin + c * (mean_t - mean_t[0])
    fin[0] = fout[0]
    th_out = 1.5 * np.sin(4 * np.pi * t[:1001])
    rot = {"time": t[:1001], "theta_out": th_out, "M_in": k_r * th_out, "F_out": np.full(1001, 7.0)}
    tr = {"time": t, "x_in": xin, "x_out": xout, "F_in": fin, "F_out": fout}
    point, corr = fit_case(p, tr, rot)
    assert abs(corr["wrap"] - wrap) < 0.01
    assert abs(corr["compliance"] - compliance) < 0.01
    expected_rolling = (R_O ** 2 * 7.0 * 1.2 / (2.0e-3 - R_O)) / k_r
    assert abs(corr["rolling"] / expected_rolling - 1) < 1e-6
    assert point["preload"] == pytest.approx(120.0 * 0.06)
