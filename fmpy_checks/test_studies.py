"""The parameter-study package (instrument_in_tube_studies/, docs/studies.md) on a LocalCluster of
two workers: the shipped smoke study through the command line, a rerun that recomputes nothing, a
study with one case the FMU refuses, malformed study files, and the metrics on synthetic signals.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from instrument_in_tube_studies import StudyError, case, load, run_study, spec

ROOT = Path(__file__).resolve().parents[1]

BASE = """
[study]
name = "{name}"
[fmu]
path = "{fmu}"
[simulation]
stop_time = 0.3
step = 0.01
t_min = 0.05
[input]
shape = "sine"
amplitude = 0.005
frequency = 4.0
[parameters]
{parameters}
[outputs]
keep = ["F_in"]
metrics = ["capstan_deviation", "backlash", "energy_dissipated"]
"""


def write_study(tmp_path: Path, fmu_path, parameters: str, name: str = "t", base: str = BASE) -> Path:
    p = tmp_path / f"{name}.toml"
    p.write_text(base.format(name=name, fmu=fmu_path, parameters=parameters))
    return p


@pytest.fixture(scope="module")
def client():
    from distributed import Client

    from instrument_in_tube_studies.runner import local_cluster

    cluster = local_cluster(2)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def _env(fmu_path):
    env = dict(os.environ, INSTRUMENT_IN_TUBE_FMU=str(fmu_path))
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def test_smoke_study_command_line(fmu_path, tmp_path):
    """studies/smoke.toml through `python -m instrument_in_tube_studies run` on its embedded
    LocalCluster of two workers: every case ok, one row per case, plausible metrics, plots."""
    out = tmp_path / "smoke"
    cmd = [sys.executable, "-m", "instrument_in_tube_studies", "run", str(ROOT / "studies" / "smoke.toml"),
           "--out", str(out), "--workers", "2"]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=_env(fmu_path), timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "16/16 cases" in proc.stderr  # the progress bar
    t = pq.read_table(out / "results.parquet").to_pylist()
    study = load(ROOT / "studies" / "smoke.toml")
    assert len(t) == len(study.cases) == 16
    assert len({r["case_id"] for r in t}) == 16
    assert all(r["status"] == "ok" for r in t), [r["message"] for r in t]
    assert len({r["pid"] for r in t}) == 2  # both workers ran cases
    for r in t:
        # the capstan within 15 % in both directions (docs/engine.md: the clamp tilt, a few %)
        assert abs(r["capstan_deviation_retract"]) < 15 and abs(r["capstan_deviation_push"]) < 15, r
        assert r["backlash"] > 0 and r["energy_dissipated"] > 0 and r["wall_time"] > 0
    # friction dissipates more with more friction, at every bend radius
    for R in (0.2, 0.3, 0.4, 0.5):
        e = [r["energy_dissipated"] for r in sorted(t, key=lambda r: r["mu"]) if r["bend_radius"] == R]
        assert all(b > a for a, b in zip(e, e[1:])), (R, e)
    for m in ("capstan_deviation_retract", "capstan_deviation_push", "backlash", "energy_dissipated"):
        assert (out / f"{m}.png").stat().st_size > 1000
    assert len(list((out / "series").glob("*.parquet"))) == 16
    s = pq.read_table(next((out / "series").glob("*.parquet")))
    assert set(s.column_names) >= {"time", "x_in", "F_in", "F_out", "x_out"} and s.num_rows == 51


def test_rerun_recomputes_nothing(fmu_path, tmp_path, client):
    p = write_study(tmp_path, fmu_path, 'method = "grid"\n[parameters.grid]\nmu = [0.1, 0.3]\nbend_radius = [0.2, 0.4]')
    study = load(p)
    out = tmp_path / "out"
    s1 = run_study(study, out, client=client, progress=False)
    assert (s1["submitted"], s1["skipped"], s1["failed"]) == (4, 0, 0)
    files = sorted((out / "cases").glob("*.parquet"))
    stamps = [f.stat().st_mtime_ns for f in files]
    first = pq.read_table(out / "results.parquet").to_pylist()
    s2 = run_study(load(p), out, client=client, progress=False)
    assert (s2["submitted"], s2["skipped"]) == (0, 4)
    assert [f.stat().st_mtime_ns for f in sorted((out / "cases").glob("*.parquet"))] == stamps
    assert pq.read_table(out / "results.parquet").to_pylist() == first
    # one more value: only the two new cases run, the table has all six once
    p.write_text(p.read_text().replace("mu = [0.1, 0.3]", "mu = [0.1, 0.3, 0.5]"))
    s3 = run_study(load(p), out, client=client, progress=False)
    assert (s3["submitted"], s3["skipped"]) == (2, 4)
    t = pq.read_table(out / "results.parquet").to_pylist()
    assert len(t) == 6 and len({r["case_id"] for r in t}) == 6
    assert [r["case_index"] for r in t] == list(range(6))


def test_interrupted_study_loses_nothing(fmu_path, tmp_path, client):
    """The client stops after two cases (an exception, as a Ctrl-C would): their files stay, and
    the rerun runs only the others."""
    p = write_study(tmp_path, fmu_path, 'method = "grid"\n[parameters.grid]\nmu = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]')
    out = tmp_path / "out"

    class Stop(Exception):
        pass

    def stop(done, _client):
        if done == 2:
            raise Stop

    with pytest.raises(Stop):
        run_study(load(p), out, client=client, on_result=stop, progress=False, plots=False)
    kept = {f.name: f.stat().st_mtime_ns for f in (out / "cases").glob("*.parquet")}
    assert len(kept) == 2
    s = run_study(load(p), out, client=client, progress=False, plots=False)
    assert (s["submitted"], s["skipped"], s["failed"]) == (4, 2, 0)
    assert {f.name: f.stat().st_mtime_ns for f in (out / "cases").glob("*.parquet") if f.name in kept} == kept
    t = pq.read_table(out / "results.parquet").to_pylist()
    assert len(t) == 6 and all(r["status"] == "ok" for r in t)


def test_failing_case_is_recorded_and_the_others_finish(fmu_path, tmp_path, client):
    """A wire thicker than the tube's bore: the FMU refuses it at fmi2ExitInitializationMode; that
    case is 'failed' with the FMU's message, the others are 'ok'."""
    p = write_study(tmp_path, fmu_path, 'method = "list"\n'
                    '[[parameters.cases]]\nwire_diameter = 5e-4\n'
                    '[[parameters.cases]]\nwire_diameter = 0.01\n'
                    '[[parameters.cases]]\nwire_diameter = 6e-4\n')
    out = tmp_path / "out"
    s = run_study(load(p), out, client=client, progress=False)
    assert s["failed"] == 1
    t = pq.read_table(out / "results.parquet").to_pylist()
    assert [r["status"] for r in t] == ["ok", "failed", "ok"]
    bad = t[1]
    assert "wire" in bad["message"].lower() and "FMU:" in bad["message"], bad["message"]
    assert bad["capstan_deviation_retract"] is None and math.isfinite(t[0]["capstan_deviation_retract"])
    # a rerun leaves the failed case alone; --retry-failed runs it (and only it) again
    assert run_study(load(p), out, client=client, progress=False, plots=False)["submitted"] == 0
    assert run_study(load(p), out, client=client, progress=False, plots=False, retry_failed=True)["submitted"] == 1


MALFORMED = [
    # (replace this, with this, the message starts with)
    ('[study]', '[study]\ncolour = "red"', "study.colour: unknown field"),
    ('[study]', 'speed = 3\n[study]', "speed: unknown field (allowed in the top level"),
    ('[simulation]', 'speed = 3\n[simulation]', "fmu.speed: unknown field"),
    ('stop_time = 0.3', 'stop_time = "0.3"', "simulation.stop_time: expected a number"),
    ('step = 0.01', 'step = -0.01', "simulation.step: must be > 0"),
    ('frequency = 4.0', 'frequency = 4.0\nphase = 1', "input.phase: unknown field"),
    ('shape = "sine"', 'shape = "square"', "input.shape: 'square' is not one of"),
    ('amplitude = 0.005', '', "input.amplitude: missing"),
    ('metrics = [', 'metrics = ["stiffness", ', "outputs.metrics: 'stiffness' is not one of"),
    ('keep = ["F_in"]', 'keep = ["F_inn"]', "outputs.keep: 'F_inn' is not an output"),
    ('keep = ["F_in"]', 'keep = "F_in"', "outputs.keep: expected a list of strings"),
]


@pytest.mark.parametrize("old,new,msg", MALFORMED)
def test_malformed_study_names_the_field(fmu_path, tmp_path, old, new, msg):
    p = write_study(tmp_path, fmu_path, 'method = "grid"\n[parameters.grid]\nmu = [0.1]')
    text = p.read_text()
    assert old in text
    p.write_text(text.replace(old, new, 1))
    with pytest.raises(StudyError) as e:
        load(p)
    assert str(e.value).startswith(msg), str(e.value)


MALFORMED_PARAMETERS = [
    ('method = "grid"\n[parameters.grid]\nmu = []', "parameters.grid.mu: empty"),
    ('method = "grid"\n[parameters.grid]', "parameters.grid: empty"),
    ('method = "grid"\n[parameters.grid]\nmu = [0.1, "x"]', "parameters.grid.mu: expected finite numbers"),
    ('method = "grid"\n[parameters.grid]\nbend_radiuss = [0.1]', "parameters.grid.bend_radiuss: 'bend_radiuss' is not a Real parameter"),
    ('method = "grid"\n[parameters.grid]\nmu = {start = 0.1, stop = 0.5}', "parameters.grid.mu.num: missing"),
    ('method = "grid"\n[parameters.grid]\ninput.phase = [1.0]', "parameters.grid.input.phase: 'input.phase': the sine input has no"),
    ('method = "grid"\n[parameters.grid]\n"input.phase" = [1.0]', "parameters.grid.input.phase: 'input.phase': the sine input has no"),
    ('method = "sobol"', "parameters.method: 'sobol' is not one of"),
    ('method = "lhs"\nsamples = 10\nseed = 1\n[parameters.ranges]\nmu = [0.5, 0.1]', "parameters.ranges.mu: expected [low, high]"),
    ('method = "lhs"\nsamples = 10.5\nseed = 1\n[parameters.ranges]\nmu = [0.1, 0.5]', "parameters.samples: expected an integer"),
    ('method = "list"\ncases = []', "parameters.cases: expected a non-empty array"),
    ('method = "list"\n[[parameters.cases]]\nmu = 0.1\n[[parameters.cases]]\nE = 1e9', "parameters.cases[1]: sets"),
]


@pytest.mark.parametrize("parameters,msg", MALFORMED_PARAMETERS)
def test_malformed_parameters_name_the_field(fmu_path, tmp_path, parameters, msg):
    p = write_study(tmp_path, fmu_path, parameters)
    with pytest.raises(StudyError) as e:
        load(p)
    assert str(e.value).startswith(msg), str(e.value)


def test_malformed_study_on_the_command_line(fmu_path, tmp_path):
    p = write_study(tmp_path, fmu_path, 'method = "grid"\n[parameters.grid]\nmu = []')
    proc = subprocess.run([sys.executable, "-m", "instrument_in_tube_studies", "run", str(p), "--out",
                           str(tmp_path / "o")], capture_output=True, text=True, env=_env(fmu_path))
    assert proc.returncode == 2 and "parameters.grid.mu: empty" in proc.stderr
    assert not (tmp_path / "o").exists()


def test_cases_of_each_method(fmu_path, tmp_path):
    g = load(write_study(tmp_path, fmu_path, 'method = "grid"\n[parameters.grid]\n'
                         'mu = {start = 0.1, stop = 0.3, num = 3}\nbend_radius = [0.2, 0.4]'))
    assert len(g.cases) == 6 and g.params == ["mu", "bend_radius"]
    # an input field, quoted or as a dotted key
    for key in ('"input.amplitude"', "input.amplitude"):
        a = load(write_study(tmp_path, fmu_path, f'method = "grid"\n[parameters.grid]\n{key} = [0.002, 0.004]'))
        assert a.params == ["input.amplitude"] and [c["input.amplitude"] for c in a.cases] == [0.002, 0.004]
    assert [c["mu"] for c in g.cases] == pytest.approx([0.1, 0.1, 0.2, 0.2, 0.3, 0.3])
    assert len({g.case_id(c) for c in g.cases}) == 6
    lhs = 'method = "lhs"\nsamples = 8\nseed = {seed}\n[parameters.ranges]\nmu = [0.1, 0.5]\nbend_radius = [0.2, 0.4]'
    a = load(write_study(tmp_path, fmu_path, lhs.format(seed=3), name="a"))
    b = load(write_study(tmp_path, fmu_path, lhs.format(seed=3), name="b"))
    c = load(write_study(tmp_path, fmu_path, lhs.format(seed=4), name="c"))
    assert a.cases == b.cases and a.cases != c.cases
    for k, (lo, hi) in (("mu", (0.1, 0.5)), ("bend_radius", (0.2, 0.4))):
        # one sample in each of the 8 strata of every range
        strata = sorted(int((x[k] - lo) / (hi - lo) * 8) for x in a.cases)
        assert strata == list(range(8))


def test_metrics_on_synthetic_signals():
    t = np.linspace(0.0, 2.0, 2001)
    inp = {"shape": "sine", "axis": "translation", "amplitude": 0.02, "frequency": 1.0}
    x, _, v, _ = case.profile(inp, t, 5e-4)
    mask = case.steady_mask(inp, t, 0.5)
    mu, wrap = 0.2, math.pi / 2
    # ln(F_in/F_out) = +0.96 mu theta retracting, -0.98 mu theta pushing: deviations 4 % and 2 %
    ln = np.where(v < 0, 0.96, -0.98) * mu * wrap
    d = case.capstan_deviation(np.exp(ln) * 7.2, np.full_like(t, 7.2), v, mask, mu, wrap)
    assert d["capstan_deviation_retract"] == pytest.approx(4.0)
    assert d["capstan_deviation_push"] == pytest.approx(2.0)
    # |v| above half its peak after 0.5 s: retract 0.5-0.67, push 0.83-1.17, retract 1.33-1.67, push 1.83-2
    assert d["capstan_strokes"] == 4
    # x_out lags x_in by 1 mm on each branch: a gap of 2 mm at x_in = 0
    x_out = x - 0.001 * np.sign(v)
    assert case.backlash(x, x_out, t, 0.5) == pytest.approx(0.002, rel=1e-6)
    lag = 0.3 * np.sin(2 * math.pi * t)
    assert case.lag_amplitude(lag + 1.0, np.full_like(t, 1.0), t, 0.5) == pytest.approx(0.3, rel=1e-3)
    # constant speed with reversals every 0.5 s, pushing first; zeta of Eq. 5.14 for v_c = v_a
    cs = {"shape": "combined", "speed": 0.005, "half_period": 0.5, "first": "push", "vc_over_va": 1.0, "ramp": 0.0}
    x, th, v, w = case.profile(cs, t, 8e-4)
    assert x.max() == pytest.approx(0.0025) and x.min() == pytest.approx(0.0)
    assert w[0] * 4e-4 == pytest.approx(0.005)
    m = case.steady_mask(cs, t, 0.2)
    ln = -np.sign(v) * mu * wrap / math.sqrt(2.0)
    z = case.zeta(np.exp(ln), np.ones_like(t), v, m, mu, wrap, 1.0)
    assert z["zeta"] == pytest.approx(1 / math.sqrt(2)) == z["zeta_eq_5_14"]
    assert z["zeta_retract"] == pytest.approx(z["zeta_push"])


def test_combined_input_without_rotation(fmu_path):
    """The combined profile (constant speed with reversals) through one FMU run, no rotation:
    zeta = |ln(F_in/F_out)|/(mu theta) is 1 less the capstan deviation (a few %, docs/engine.md),
    Eq. 5.14 gives 1, the rotation lag is 0 and the backlash (at the middle of the stroke) is
    positive."""
    s = spec.from_dict({
        "fmu": {"path": str(fmu_path)},
        "simulation": {"stop_time": 0.4, "step": 0.01, "t_min": 0.1},
        "input": {"shape": "combined", "speed": 0.02, "half_period": 0.2, "vc_over_va": 0.0},
        "parameters": {"method": "list", "cases": [{"mu": 0.2}]},
        "outputs": {"keep": ["theta_out"], "metrics": ["zeta", "lag_amplitude", "backlash"]},
    })
    r = case.run_case(str(fmu_path), s.case_config(), s.cases[0])
    assert r["status"] == "ok", r["message"]
    assert r["zeta_eq_5_14"] == 1.0 and 0.9 < r["zeta"] < 1.02, r
    assert r["lag_amplitude"] == pytest.approx(0.0, abs=1e-9)
    assert r["backlash"] > 0
    assert max(r["series"]["x_in"]) == pytest.approx(0.004) and min(r["series"]["x_in"]) == 0.0


def test_default_fmu_is_the_packed_one(monkeypatch):
    monkeypatch.delenv("INSTRUMENT_IN_TUBE_FMU", raising=False)
    monkeypatch.setenv("CARGO_TARGET_DIR", "/x/t")
    assert spec.default_fmu() == Path("/x/t/fmu/InstrumentInTube.fmu")
    monkeypatch.delenv("CARGO_TARGET_DIR")
    assert spec.default_fmu() == ROOT / "target" / "fmu" / "InstrumentInTube.fmu"


def test_reused_instance_runs_like_simulate_fmu(fmu_path):
    """A thread's FMU instance is reused across cases (fmi2Reset): a case gives the same result
    after other cases and after a failed one as in a fresh instance, and the communication loop
    (case.simulate) gives what fmpy's simulate_fmu gives for the same inputs, bit for bit."""
    from fmpy import simulate_fmu

    s = spec.from_dict({
        "fmu": {"path": str(fmu_path)},
        "simulation": {"stop_time": 0.1, "step": 0.001, "t_min": 0.02},
        "input": {"shape": "sine", "amplitude": 0.005, "frequency": 4.0},
        "parameters": {"method": "list", "cases": [{"mu": 0.2}]},
        "outputs": {"keep": ["F_in", "x_out"], "metrics": ["capstan_deviation", "backlash"]},
    })
    fmu, cfg = str(fmu_path), s.case_config()
    unzipdir = case.unzipped(fmu)
    case._drop_slave(unzipdir)  # a fresh instance in this thread
    first = case.run_case(fmu, cfg, {"mu": 0.2})
    assert case.run_case(fmu, cfg, {"mu": 0.4})["status"] == "ok"
    bad = case.run_case(fmu, cfg, {"wire_diameter": 0.01})
    assert bad["status"] == "failed" and "FMU:" in bad["message"], bad["message"]
    again = case.run_case(fmu, cfg, {"mu": 0.2})
    for r in (first, again):
        assert r["status"] == "ok", r["message"]
    for k in ("capstan_deviation_retract", "capstan_deviation_push", "backlash"):
        assert again[k] == first[k], k
    for k in ("F_in", "x_out"):
        assert np.array_equal(again["series"][k], first["series"][k]), k
    # simulate_fmu with the same inputs: sampled at the communication points, where its linear
    # interpolation returns the samples themselves
    t = first["series"]["time"]
    u = np.zeros(t.size, dtype=[("time", float), ("x_in", float), ("theta_in", float)])
    u["time"], u["x_in"] = t, first["series"]["x_in"]
    r = simulate_fmu(unzipdir, fmi_type="CoSimulation", start_time=0.0, stop_time=0.1, output_interval=0.001,
                     input=u, start_values={"input_interpolation": 2, "mu": 0.2}, output=["F_in", "x_out"])
    assert np.array_equal(r["time"], t)
    for k in ("F_in", "x_out"):
        assert np.array_equal(r[k], first["series"][k]), k
