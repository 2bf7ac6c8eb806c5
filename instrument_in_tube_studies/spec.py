"""The study file (TOML): loading, validation, and the cases it defines.

Every field is checked; a problem raises `StudyError` whose message starts with the field's dotted
name (`parameters.grid.bend_radius: ...`). The format is described in docs/studies.md.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]

INPUT_SHAPES = ("sine", "constant_speed", "combined")
METRICS = ("capstan_deviation", "backlash", "lag_amplitude", "zeta", "energy_dissipated")
METHODS = ("grid", "list", "lhs")


class StudyError(ValueError):
    """A malformed study file; the message names the field."""


def default_fmu() -> Path:
    """The packed FMU: `$INSTRUMENT_IN_TUBE_FMU`, else `<target>/fmu/InstrumentInTube.fmu` with
    `<target>` = `$CARGO_TARGET_DIR` or the repository's `target/` (where package-fmu writes it)."""
    env = os.environ.get("INSTRUMENT_IN_TUBE_FMU")
    if env:
        return Path(env)
    t = os.environ.get("CARGO_TARGET_DIR")
    target = Path(t) if t else ROOT / "target"
    if not target.is_absolute():
        target = ROOT / target
    return target / "fmu" / "InstrumentInTube.fmu"


# --- small typed readers: each names the field it reads ---------------------------------------


def _table(d: dict, key: str, where: str, required: bool = False) -> dict:
    if key not in d:
        if required:
            raise StudyError(f"{where}{key}: missing (a table is required)")
        return {}
    v = d[key]
    if not isinstance(v, dict):
        raise StudyError(f"{where}{key}: expected a table, got {type(v).__name__}")
    return v


def _known(d: dict, allowed: tuple[str, ...], where: str) -> None:
    for k in d:
        if k not in allowed:
            raise StudyError(
                f"{where}{k}: unknown field (allowed in {where.rstrip('.') or 'the top level'}: "
                f"{', '.join(allowed)})"
            )


def _num(d: dict, key: str, where: str, default: Any = None, positive: bool = False,
         nonneg: bool = False, integer: bool = False) -> Any:
    if key not in d:
        if default is None:
            raise StudyError(f"{where}{key}: missing (a number is required)")
        return default
    v = d[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise StudyError(f"{where}{key}: expected a number, got {type(v).__name__} {v!r}")
    if integer and not isinstance(v, int):
        raise StudyError(f"{where}{key}: expected an integer, got {v!r}")
    if not math.isfinite(v):
        raise StudyError(f"{where}{key}: must be finite, got {v!r}")
    if positive and v <= 0:
        raise StudyError(f"{where}{key}: must be > 0, got {v!r}")
    if nonneg and v < 0:
        raise StudyError(f"{where}{key}: must be >= 0, got {v!r}")
    return v


def _str(d: dict, key: str, where: str, default: str | None = None,
         choices: tuple[str, ...] | None = None) -> str:
    if key not in d:
        if default is None:
            raise StudyError(f"{where}{key}: missing (a string is required)")
        return default
    v = d[key]
    if not isinstance(v, str):
        raise StudyError(f"{where}{key}: expected a string, got {type(v).__name__} {v!r}")
    if choices is not None and v not in choices:
        raise StudyError(f"{where}{key}: {v!r} is not one of {', '.join(choices)}")
    return v


def _str_list(d: dict, key: str, where: str, choices: tuple[str, ...] | None = None) -> list[str]:
    v = d.get(key, [])
    if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
        raise StudyError(f"{where}{key}: expected a list of strings, got {v!r}")
    if choices is not None:
        for x in v:
            if x not in choices:
                raise StudyError(f"{where}{key}: {x!r} is not one of {', '.join(choices)}")
    if len(set(v)) != len(v):
        raise StudyError(f"{where}{key}: listed twice: {v!r}")
    return v


# --- the study ---------------------------------------------------------------------------------

INPUT_FIELDS = {
    "sine": ("shape", "axis", "amplitude", "frequency"),
    "constant_speed": ("shape", "axis", "speed", "half_period", "first"),
    "combined": ("shape", "speed", "half_period", "first", "omega", "vc_over_va", "ramp"),
}


@dataclass
class Study:
    name: str
    description: str
    path: Path  # the study file
    fmu: Path
    scene: str
    start_values: dict[str, Any]
    stop_time: float
    step: float
    t_min: float
    input: dict[str, Any]
    method: str
    params: list[str]  # swept names: FMU parameters or input.<field>
    cases: list[dict[str, float]]
    keep: list[str]
    metrics: list[str]
    wrap_angle: float | None
    retries: int = 2
    extra: dict = field(default_factory=dict)

    def case_config(self) -> dict:
        """What every case shares (sent to the worker with each case)."""
        return {
            "scene": self.scene,
            "start_values": self.start_values,
            "stop_time": self.stop_time,
            "step": self.step,
            "t_min": self.t_min,
            "input": self.input,
            "keep": self.keep,
            "metrics": self.metrics,
            "wrap_angle": self.wrap_angle,
        }

    def case_id(self, case: dict) -> str:
        """A stable id of a case: a hash of its parameters and of everything the cases share, so
        that a rerun finds its finished cases and an edited study does not reuse stale ones."""
        blob = json.dumps({"case": case, "config": self.case_config()}, sort_keys=True, default=str)
        return hashlib.sha1(blob.encode()).hexdigest()[:16]


def _values(v: Any, where: str) -> list[float]:
    """A grid axis: a non-empty list of numbers, or {start, stop, num} (linear)."""
    if isinstance(v, dict):
        _known(v, ("start", "stop", "num"), where + ".")
        a = _num(v, "start", where + ".")
        b = _num(v, "stop", where + ".")
        n = _num(v, "num", where + ".", integer=True, positive=True)
        return [a + (b - a) * i / (n - 1) for i in range(n)] if n > 1 else [float(a)]
    if not isinstance(v, list):
        raise StudyError(f"{where}: expected a list of numbers or {{start, stop, num}}, got {v!r}")
    if not v:
        raise StudyError(f"{where}: empty (give at least one value)")
    for x in v:
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise StudyError(f"{where}: expected finite numbers, got {x!r}")
    if len(set(v)) != len(v):
        raise StudyError(f"{where}: a value is listed twice: {v!r}")
    return [float(x) for x in v]


def _flatten_input(d: dict) -> dict:
    """TOML reads an unquoted `input.speed = ...` as a table `input = {speed = ...}`: both spellings
    name the input field "input.speed"."""
    out = {}
    for k, v in d.items():
        if k == "input" and isinstance(v, dict):
            out.update({f"input.{f}": x for f, x in v.items()})
        else:
            out[k] = v
    return out


def _lhs(n: int, ranges: dict[str, tuple[float, float]], seed: int) -> list[dict[str, float]]:
    """Latin hypercube: each range cut into n strata, one sample per stratum, strata shuffled
    independently per parameter (numpy's seeded generator)."""
    import numpy as np

    rng = np.random.default_rng(seed)
    cols = {}
    for name, (lo, hi) in ranges.items():
        u = (rng.permutation(n) + rng.random(n)) / n
        cols[name] = lo + (hi - lo) * u
    return [{k: float(cols[k][i]) for k in ranges} for i in range(n)]


def _check_param_name(name: str, where: str, fmu_params: dict[str, Any] | None, shape: str) -> None:
    if name.startswith("input."):
        f = name[len("input."):]
        allowed = [x for x in INPUT_FIELDS[shape] if x not in ("shape", "axis", "first")]
        if f not in allowed:
            raise StudyError(f"{where}: {name!r}: the {shape} input has no numeric field {f!r} "
                             f"(sweepable: {', '.join('input.' + a for a in allowed)})")
        return
    if fmu_params is not None:
        if name not in fmu_params or name == "scene_file":
            raise StudyError(f"{where}: {name!r} is not a Real parameter of the FMU "
                             f"(parameters: {', '.join(k for k in fmu_params if k != 'scene_file')})")


def fmu_parameters(fmu: Path) -> dict[str, Any]:
    """The FMU's parameters and their start values (from its modelDescription.xml)."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu))
    return {v.name: (float(v.start) if v.type == "Real" else v.start)
            for v in md.modelVariables if v.causality == "parameter"}


def _input(d: dict) -> dict[str, Any]:
    w = "input."
    shape = _str(d, "shape", w, choices=INPUT_SHAPES)
    _known(d, INPUT_FIELDS[shape], w)
    out: dict[str, Any] = {"shape": shape}
    if shape == "sine":
        out["axis"] = _str(d, "axis", w, "translation", ("translation", "rotation"))
        out["amplitude"] = _num(d, "amplitude", w, positive=True)
        out["frequency"] = _num(d, "frequency", w, positive=True)
    else:
        if shape == "constant_speed":
            out["axis"] = _str(d, "axis", w, "translation", ("translation", "rotation"))
        out["speed"] = _num(d, "speed", w, positive=True)
        out["half_period"] = _num(d, "half_period", w, positive=True)
        out["first"] = _str(d, "first", w, "push", ("push", "retract"))
    if shape == "combined":
        if ("omega" in d) == ("vc_over_va" in d):
            raise StudyError("input.omega: give exactly one of input.omega [rad/s] and "
                             "input.vc_over_va (the rotation's v_c = omega d_w / 2 over v_a)")
        if "omega" in d:
            out["omega"] = _num(d, "omega", w)
        else:
            out["vc_over_va"] = _num(d, "vc_over_va", w, nonneg=True)
        out["ramp"] = _num(d, "ramp", w, 0.0, nonneg=True)
    return out


TOP = ("study", "fmu", "simulation", "input", "parameters", "outputs", "execution")


def load(path: str | Path, check_fmu: bool = True) -> Study:
    """Reads and validates a study file. With `check_fmu`, the FMU must exist and the swept and
    fixed parameters must be parameters of it."""
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise StudyError(f"{path}: no such study file") from None
    except tomllib.TOMLDecodeError as e:
        raise StudyError(f"{path}: not valid TOML: {e}") from None
    return from_dict(raw, path, check_fmu)


def from_dict(raw: dict, path: Path = Path("<study>"), check_fmu: bool = True) -> Study:
    _known(raw, TOP, "")
    st = _table(raw, "study", "")
    _known(st, ("name", "description"), "study.")
    name = _str(st, "name", "study.", path.stem)
    description = _str(st, "description", "study.", "")

    fm = _table(raw, "fmu", "")
    _known(fm, ("path", "scene", "start_values"), "fmu.")
    p = _str(fm, "path", "fmu.", "")
    fmu = default_fmu() if p == "" else (Path(p) if Path(p).is_absolute() else (path.parent / p))
    scene = _str(fm, "scene", "fmu.", "")
    sv = _table(fm, "start_values", "fmu.")
    fmu_params = None
    if check_fmu:
        if not fmu.is_file():
            raise StudyError(f"fmu.path: the FMU {fmu} does not exist (build it with "
                             f"`cargo run --release --bin package-fmu`)")
        fmu_params = fmu_parameters(fmu)
    for k, v in sv.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise StudyError(f"fmu.start_values.{k}: expected a finite number, got {v!r}")
        if fmu_params is not None and (k not in fmu_params or k == "scene_file"):
            raise StudyError(f"fmu.start_values.{k}: not a Real parameter of the FMU")
    # An Enumeration or Integer parameter (e.g. `model`, `quasi_static`) goes to fmi2SetInteger:
    # it stays an integer; everything else is a Real.
    start_values = {k: (int(v) if fmu_params is not None and isinstance(fmu_params.get(k), str)
                        and float(v).is_integer() else float(v)) for k, v in sv.items()}

    sim = _table(raw, "simulation", "", required=True)
    _known(sim, ("stop_time", "step", "t_min"), "simulation.")
    stop_time = _num(sim, "stop_time", "simulation.", positive=True)
    step = _num(sim, "step", "simulation.", positive=True)
    if step > stop_time:
        raise StudyError(f"simulation.step: {step} is longer than simulation.stop_time {stop_time}")
    t_min = _num(sim, "t_min", "simulation.", 0.0, nonneg=True)
    if t_min >= stop_time:
        raise StudyError(f"simulation.t_min: {t_min} leaves nothing before stop_time {stop_time}")

    inp = _input(_table(raw, "input", "", required=True))

    pa = _table(raw, "parameters", "", required=True)
    method = _str(pa, "method", "parameters.", choices=METHODS)
    if method == "grid":
        _known(pa, ("method", "grid"), "parameters.")
        g = _flatten_input(_table(pa, "grid", "parameters.", required=True))
        if not g:
            raise StudyError("parameters.grid: empty (give at least one parameter and its values)")
        axes = {}
        for k, v in g.items():
            _check_param_name(k, f"parameters.grid.{k}", fmu_params, inp["shape"])
            axes[k] = _values(v, f"parameters.grid.{k}")
        params = list(axes)
        cases = [{}]
        for k in params:
            cases = [dict(c, **{k: x}) for c in cases for x in axes[k]]
    elif method == "list":
        _known(pa, ("method", "cases"), "parameters.")
        lst = pa.get("cases")
        if not isinstance(lst, list) or not lst or not all(isinstance(c, dict) for c in lst):
            raise StudyError("parameters.cases: expected a non-empty array of tables "
                             "([[parameters.cases]])")
        lst = [_flatten_input(c) for c in lst]
        params = list(lst[0])
        if not params:
            raise StudyError("parameters.cases[0]: empty (give at least one parameter)")
        cases = []
        for i, c in enumerate(lst):
            if set(c) != set(params):
                raise StudyError(f"parameters.cases[{i}]: sets {sorted(c)}, case 0 sets {sorted(params)}")
            for k, v in c.items():
                _check_param_name(k, f"parameters.cases[{i}].{k}", fmu_params, inp["shape"])
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    raise StudyError(f"parameters.cases[{i}].{k}: expected a finite number, got {v!r}")
            cases.append({k: float(c[k]) for k in params})
    else:
        _known(pa, ("method", "samples", "seed", "ranges"), "parameters.")
        n = _num(pa, "samples", "parameters.", integer=True, positive=True)
        seed = _num(pa, "seed", "parameters.", integer=True, nonneg=True)
        r = _flatten_input(_table(pa, "ranges", "parameters.", required=True))
        if not r:
            raise StudyError("parameters.ranges: empty (give at least one parameter and [low, high])")
        ranges = {}
        for k, v in r.items():
            w = f"parameters.ranges.{k}"
            _check_param_name(k, w, fmu_params, inp["shape"])
            if (not isinstance(v, list) or len(v) != 2
                    or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
                    or not all(math.isfinite(x) for x in v) or not v[0] < v[1]):
                raise StudyError(f"{w}: expected [low, high] with low < high, got {v!r}")
            ranges[k] = (float(v[0]), float(v[1]))
        params = list(ranges)
        cases = _lhs(n, ranges, seed)
    for k in params:
        if k in start_values:
            raise StudyError(f"fmu.start_values.{k}: also swept in parameters (set it in one place)")
        if k in ("input.omega", "input.vc_over_va") and k[6:] not in inp:
            raise StudyError(f"parameters: {k!r} swept, but the input gives "
                             f"{'input.vc_over_va' if k == 'input.omega' else 'input.omega'}: "
                             f"set that one instead, or sweep it")

    out = _table(raw, "outputs", "")
    _known(out, ("keep", "metrics", "wrap_angle"), "outputs.")
    keep = _str_list(out, "keep", "outputs.")
    metrics = _str_list(out, "metrics", "outputs.", METRICS)
    wrap = out.get("wrap_angle")
    if wrap is not None:
        wrap = _num(out, "wrap_angle", "outputs.", positive=True)
    if "zeta" in metrics and inp["shape"] != "combined":
        raise StudyError("outputs.metrics: 'zeta' needs input.shape = \"combined\"")
    if "lag_amplitude" in metrics and inp["shape"] == "sine" and inp["axis"] == "translation":
        raise StudyError("outputs.metrics: 'lag_amplitude' (theta_in - theta_out) needs a rotation input")
    if check_fmu:
        from fmpy import read_model_description

        outs = {v.name for v in read_model_description(str(fmu)).modelVariables
                if v.causality == "output"}
        for k in keep:
            if k not in outs:
                raise StudyError(f"outputs.keep: {k!r} is not an output of the FMU "
                                 f"(outputs: {', '.join(sorted(outs))})")

    ex = _table(raw, "execution", "")
    _known(ex, ("retries",), "execution.")
    retries = _num(ex, "retries", "execution.", 2, nonneg=True, integer=True)

    return Study(name=name, description=description, path=path, fmu=fmu, scene=scene,
                 start_values=start_values, stop_time=float(stop_time), step=float(step),
                 t_min=float(t_min), input=inp, method=method, params=params, cases=cases,
                 keep=keep, metrics=metrics, wrap_angle=wrap, retries=retries)
