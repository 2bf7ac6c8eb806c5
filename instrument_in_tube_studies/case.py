"""One case of a study: the input profile, the FMU run through fmpy, and the derived metrics.

`run_case` is what a Dask worker executes (and what a sequential loop runs). It never raises for a
failing FMU call: the case comes back with status "failed" and the FMU's message (fmpy's
exception and the FMU's log lines of status Error, Fatal or Discard), so that one bad case does not
stop the study.

The FMU is loaded once per process and thread, not once per case: the model description is read
once per extracted FMU, the shared library is loaded and the instance created (fmpy's `FMU2Slave`)
on the thread's first case, and every further case starts from `fmi2Reset`, which returns the
instance to its freshly instantiated state. A case that fails frees its instance (the next one
instantiates anew). The communication loop is `simulate`: the calls of fmpy's `simulate_fmu` for a
co-simulation (the same order, tolerance, stop time and step sizes), without its generic input
interpolation and recorder.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import tempfile
import threading
import time
import traceback
from pathlib import Path
from typing import Any

import numpy as np

_UNZIPPED: dict[tuple, str] = {}


def unzipped(fmu: str) -> str:
    """The FMU extracted once per FMU file (its path, size and modification time), into
    `<tmp>/instrument_in_tube_studies/<key>/`, shared by the worker processes and the runs of a
    machine (extracted to a private directory, then renamed into place: a directory is complete)."""
    from fmpy import extract

    st = os.stat(fmu)
    key = (str(fmu), st.st_mtime_ns, st.st_size)
    if key not in _UNZIPPED:
        h = hashlib.sha1(repr(key).encode()).hexdigest()[:16]
        base = Path(tempfile.gettempdir()) / "instrument_in_tube_studies"
        target = base / h
        if not (target / "modelDescription.xml").is_file():
            base.mkdir(parents=True, exist_ok=True)
            d = tempfile.mkdtemp(prefix=f".{h}.", dir=base)
            extract(str(fmu), unzipdir=d)
            try:
                os.rename(d, target)
            except OSError:  # another process was first
                shutil.rmtree(d, ignore_errors=True)
        _UNZIPPED[key] = str(target)
    return _UNZIPPED[key]


# --- the FMU, loaded once per process and thread ----------------------------------------------


class ModelInfo:
    """What a case needs of the model description, read once per extracted FMU."""

    def __init__(self, unzipdir: str):
        from fmpy import read_model_description

        self.md = read_model_description(unzipdir)
        self.defaults = {v.name: float(v.start) for v in self.md.modelVariables
                         if v.causality == "parameter" and v.type == "Real"}
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        ex = self.md.defaultExperiment
        self.tolerance = float(ex.tolerance) if ex is not None and ex.tolerance is not None else None


_MODELS: dict[str, ModelInfo] = {}
_SCENES: dict[tuple, dict] = {}
_LOCAL = threading.local()  # .slaves: {unzipdir: Slave} of this thread


def model_info(unzipdir: str) -> ModelInfo:
    if unzipdir not in _MODELS:
        _MODELS[unzipdir] = ModelInfo(unzipdir)
    return _MODELS[unzipdir]


class Slave:
    """One FMU instance (fmpy's FMU2Slave) reused across the cases of a thread: fmi2Reset between
    cases. `messages` collects the FMU's log lines of status Discard, Error, Fatal of the case."""

    def __init__(self, unzipdir: str, info: ModelInfo):
        from fmpy.simulation import instantiate_fmu

        self.messages: list[str] = []
        self.fmu = instantiate_fmu(unzipdir, info.md, "CoSimulation", logger=self._log)
        self.used = False

    def _log(self, component, instance, status, category, message):
        if status >= 2:  # fmi2Discard, fmi2Error, fmi2Fatal
            self.messages.append(message.decode(errors="replace") if isinstance(message, bytes) else str(message))

    def free(self) -> None:
        try:
            self.fmu.freeInstance()
        except Exception:  # noqa: BLE001 - an instance in fmi2Fatal may refuse; it is dropped anyway
            pass


def _slave(unzipdir: str, info: ModelInfo) -> Slave:
    slaves = getattr(_LOCAL, "slaves", None)
    if slaves is None:
        slaves = _LOCAL.slaves = {}
    if unzipdir not in slaves:
        slaves[unzipdir] = Slave(unzipdir, info)
    return slaves[unzipdir]


def _drop_slave(unzipdir: str) -> None:
    s = getattr(_LOCAL, "slaves", {}).pop(unzipdir, None)
    if s is not None:
        s.free()


def simulate(unzipdir: str, n: int, step: float, x_in: np.ndarray, theta_in: np.ndarray,
             start_values: dict, outputs: list[str], messages: list[str]) -> dict[str, np.ndarray]:
    """n communication steps of `step` from t = 0 with the inputs x_in[k], theta_in[k] set at
    t_k = k*step (k = 0..n); returns {"time", *outputs} at the n + 1 communication points. The
    calls are those of fmpy's simulate_fmu for a co-simulation FMU: setupExperiment with the
    default experiment's tolerance and the stop time, the start values (fmpy's apply_start_values,
    before and in initialization mode), the inputs at t = 0, exitInitializationMode, then per step
    the inputs and fmi2DoStep(t_k, t_{k+1} - t_k). The FMU's log lines of status >= Discard are
    appended to `messages`. Raises fmpy's FMICallException for a call that fails."""
    from fmpy.fmi2 import fmi2Real, fmi2True, fmi2ValueReference
    from fmpy.simulation import apply_start_values, settable_in_initialization_mode, settable_in_instantiated

    info = model_info(unzipdir)
    slave = _slave(unzipdir, info)
    if slave.used:
        try:
            slave.fmu.reset()
        except Exception:  # noqa: BLE001 - an instance that cannot reset is replaced
            _drop_slave(unzipdir)
            slave = _slave(unzipdir, info)
    slave.used = True
    slave.messages = messages
    fmu = slave.fmu
    done = False
    try:
        stop = n * step
        fmu.setupExperiment(tolerance=info.tolerance, startTime=0.0, stopTime=stop)
        rest = apply_start_values(fmu, info.md, start_values, settable=settable_in_instantiated)
        fmu.enterInitializationMode()
        rest = apply_start_values(fmu, info.md, rest, settable=settable_in_initialization_mode)
        c = fmu.component
        set_real, get_real, do_step = fmu.fmi2SetReal, fmu.fmi2GetReal, fmu.fmi2DoStep
        vin = (fmi2ValueReference * 2)(info.vr["x_in"], info.vr["theta_in"])
        uin = (fmi2Real * 2)()
        m = len(outputs)
        vout = (fmi2ValueReference * m)(*[info.vr[k] for k in outputs])
        uout = (fmi2Real * m)()
        row = np.ctypeslib.as_array(uout) if m else np.empty(0)
        rows = np.empty((n + 1, m))
        xs, ths = np.asarray(x_in, dtype=float).tolist(), np.asarray(theta_in, dtype=float).tolist()
        uin[0], uin[1] = xs[0], ths[0]
        set_real(c, vin, 2, uin)
        fmu.exitInitializationMode()
        if rest:
            raise Exception("The start values for the following variables could not be set: "
                            + ", ".join(rest.keys()))
        if m:
            get_real(c, vout, m, uout)
        rows[0] = row
        t = 0.0
        for k in range(n):
            t1 = (k + 1) * step
            uin[0], uin[1] = xs[k], ths[k]
            set_real(c, vin, 2, uin)
            do_step(c, t, t1 - t, fmi2True)
            if m:
                get_real(c, vout, m, uout)
            rows[k + 1] = row
            t = t1
        fmu.terminate()
        done = True
    finally:
        slave.messages = []
        if not done:  # a failed case: a fresh instance for the next one
            _drop_slave(unzipdir)
    res = {"time": np.arange(n + 1) * step}
    for j, k in enumerate(outputs):
        res[k] = rows[:, j]
    return res


# --- the input profiles of the thesis ---------------------------------------------------------


def triangle(t: np.ndarray, speed: float, half_period: float, first: str):
    """Constant speed with a reversal every half_period: position and velocity."""
    s = 1.0 if first == "push" else -1.0
    k = np.floor(t / half_period)
    tau = t - k * half_period
    up = (k.astype(int) % 2) == 0
    x = s * speed * np.where(up, tau, half_period - tau)
    v = s * speed * np.where(up, 1.0, -1.0)
    return x, v


def omega_of(inp: dict, wire_diameter: float) -> float:
    if "omega" in inp:
        return float(inp["omega"])
    return float(inp["vc_over_va"]) * inp["speed"] / (0.5 * wire_diameter)


def profile(inp: dict, t: np.ndarray, wire_diameter: float):
    """(x_in, theta_in, v_in, omega_in) at the times t."""
    zero = np.zeros_like(t)
    shape = inp["shape"]
    if shape == "sine":
        w = 2.0 * math.pi * inp["frequency"]
        p, v = inp["amplitude"] * np.sin(w * t), inp["amplitude"] * w * np.cos(w * t)
        return (p, zero, v, zero) if inp["axis"] == "translation" else (zero, p, zero, v)
    if shape == "constant_speed":
        p, v = triangle(t, inp["speed"], inp["half_period"], inp["first"])
        return (p, zero, v, zero) if inp["axis"] == "translation" else (zero, p, zero, v)
    x, v = triangle(t, inp["speed"], inp["half_period"], inp["first"])
    om = omega_of(inp, wire_diameter)
    r = inp["ramp"]
    if r > 0:
        th = np.where(t < r, om * (0.5 * t - r / (2 * math.pi) * np.sin(math.pi * t / r)), om * (t - 0.5 * r))
        w = np.where(t < r, om * 0.5 * (1 - np.cos(math.pi * t / r)), om)
    else:
        th, w = om * t, np.full_like(t, om)
    return x, th, v, w


def steady_mask(inp: dict, t: np.ndarray, t_min: float) -> np.ndarray:
    """Steady sliding: after t_min, and |v| above half its peak (sine) or past the first quarter
    of each stroke (constant speed, after the reversal's transient)."""
    m = t > t_min
    if inp["shape"] == "sine":
        w = 2.0 * math.pi * inp["frequency"]
        return m & (np.abs(np.cos(w * t)) > 0.5)
    tau = np.mod(t, inp["half_period"])
    return m & (tau > 0.25 * inp["half_period"])


def strokes(v: np.ndarray, mask: np.ndarray):
    """Runs of constant direction of v inside mask: a list of (index array, sign)."""
    out, cur, sgn = [], [], 0
    for i in range(v.size):
        s = int(np.sign(v[i])) if mask[i] else 0
        if s != sgn or s == 0:
            if cur and sgn != 0:
                out.append((np.array(cur), sgn))
            cur, sgn = ([i], s) if s != 0 else ([], 0)
        else:
            cur.append(i)
    if cur and sgn != 0:
        out.append((np.array(cur), sgn))
    return out


# --- metrics -----------------------------------------------------------------------------------


def capstan_deviation(F_in, F_out, v_in, mask, mu, wrap) -> dict[str, float]:
    """Deviation from the capstan equation per stroke, in the thesis' format (Table 4.2):
    d = (mu*theta - s*ln(F_in/F_out)) / (mu*theta) * 100 %, s = +1 retracting (v_in < 0), -1
    pushing; the mean of d over each stroke's steady part, then the mean over the strokes of each
    direction."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ln = np.log(F_in / F_out)
    mt = mu * wrap
    res = {"retract": [], "push": []}
    for idx, sgn in strokes(v_in, mask & np.isfinite(ln)):
        s = 1.0 if sgn < 0 else -1.0
        d = (mt - s * ln[idx]) / mt * 100.0
        res["retract" if sgn < 0 else "push"].append(float(np.mean(d)))
    return {
        "capstan_deviation_retract": float(np.mean(res["retract"])) if res["retract"] else math.nan,
        "capstan_deviation_push": float(np.mean(res["push"])) if res["push"] else math.nan,
        "capstan_strokes": float(len(res["retract"]) + len(res["push"])),
    }


def backlash(x_in, x_out, t, t_min) -> float:
    """The branch gap of the loop x_out(x_in) at x_in = 0 (the thesis reads the backlash there,
    Figs. 2.16, 4.8), after t_min; when 0 is not inside both branches' ranges (a stroke from 0 to
    one side), at the middle of their common range; NaN when the input did not move both ways."""
    m = t > t_min
    x_in, x_out = x_in[m], x_out[m]
    if x_in.size < 3:
        return math.nan
    dx = np.gradient(x_in)
    up, down = dx > 0, dx < 0
    if up.sum() < 2 or down.sum() < 2:
        return math.nan
    lo = max(x_in[up].min(), x_in[down].min())
    hi = min(x_in[up].max(), x_in[down].max())
    if not lo < hi:
        return math.nan
    at = 0.0 if lo < 0.0 < hi else 0.5 * (lo + hi)
    vals = []
    for sel in (up, down):
        xs, ys = x_in[sel], x_out[sel]
        o = np.argsort(xs)
        vals.append(np.interp(at, xs[o], ys[o]))
    return float(abs(vals[0] - vals[1]))


def lag_amplitude(theta_in, theta_out, t, t_min) -> float:
    """Half the peak-to-peak of the rotation lag theta_in - theta_out after t_min [rad]."""
    lag = (theta_in - theta_out)[t > t_min]
    return float(0.5 * (lag.max() - lag.min())) if lag.size else math.nan


def zeta(F_in, F_out, v_in, mask, mu, wrap, vc_over_va) -> dict[str, float]:
    """zeta = ln(F_in/F_out) / (mu*theta) of the combined motion (Eq. 5.11 with the thesis'
    normalisation; + retracting), its mean |zeta| in the steady part of the strokes, and
    Eq. 5.14's 1/sqrt(1 + (v_c/v_a)^2)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.log(F_in / F_out) / (mu * wrap)
    m = mask & np.isfinite(z) & (v_in != 0)
    return {
        "zeta": float(np.mean(np.abs(z[m]))) if m.any() else math.nan,
        "zeta_retract": float(np.mean(z[m & (v_in < 0)])) if (m & (v_in < 0)).any() else math.nan,
        "zeta_push": float(-np.mean(z[m & (v_in > 0)])) if (m & (v_in > 0)).any() else math.nan,
        "zeta_eq_5_14": 1.0 / math.sqrt(1.0 + vc_over_va ** 2),
    }


# --- one case ----------------------------------------------------------------------------------


def _scene_json(unzipdir: str, scene: str) -> dict:
    """The scene file of the case as a dict (read once per file and modification time; {} when it
    cannot be read: the FMU reports that)."""
    name = scene or "default_scene.json"
    p = Path(name) if Path(name).is_absolute() else Path(unzipdir) / "resources" / name
    try:
        key = (str(p), os.stat(p).st_mtime_ns)
        if key not in _SCENES:
            _SCENES[key] = json.loads(p.read_text())
        return _SCENES[key]
    except (OSError, ValueError):
        return {}


def effective(name: str, case_params: dict, cfg: dict, scene: dict, defaults: dict) -> float:
    """A parameter's value in a case: swept, else fixed in the study, else the scene's, else the
    FMU's start value (the scene's is what the FMU uses when the master does not set it)."""
    if name in case_params:
        return case_params[name]
    if name in cfg["start_values"]:
        return cfg["start_values"][name]
    if name == "mu" and "mu" in scene.get("contact", {}):
        return float(scene["contact"]["mu"])
    if name == "wire_diameter" and "diameter" in scene.get("wire", {}):
        return float(scene["wire"]["diameter"])
    if name == "bend_angle":
        arcs = [s["angle"] for s in scene.get("tube", {}).get("segments", []) if s.get("type") == "arc"]
        if arcs:
            return float(sum(abs(a) for a in arcs))
    return float(defaults[name])


def run_case(fmu: str, cfg: dict, case: dict) -> dict[str, Any]:
    """Runs one case; returns {"status", "message", "wall_time", "cpu_time", "pid", metrics...,
    "series": {name: float64 array}}."""
    t0, c0 = time.perf_counter(), time.thread_time()
    messages: list[str] = []
    try:
        unzipdir = unzipped(fmu)
        info = model_info(unzipdir)
        defaults = info.defaults
        params = {k: v for k, v in case.items() if not k.startswith("input.")}
        inp = dict(cfg["input"])
        for k, v in case.items():
            if k.startswith("input."):
                inp[k[6:]] = v
                if k[6:] in ("omega", "vc_over_va"):
                    inp.pop("vc_over_va" if k[6:] == "omega" else "omega", None)
        scene = _scene_json(unzipdir, cfg["scene"])
        d_w = effective("wire_diameter", params, cfg, scene, defaults)

        step, stop = cfg["step"], cfg["stop_time"]
        n = int(round(stop / step))
        # The input at the communication points, set before each step (the FMU continues it over
        # the step, below).
        t = np.arange(n + 1) * step
        x_in, th_in, _, _ = profile(inp, t, d_w)

        needed = set(cfg["keep"])
        ms = cfg["metrics"]
        if "capstan_deviation" in ms or "zeta" in ms:
            needed |= {"F_in", "F_out"}
        if "backlash" in ms:
            needed |= {"x_out"}
        if "lag_amplitude" in ms:
            needed |= {"theta_out"}
        if "energy_dissipated" in ms:
            needed |= {"friction_energy"}

        sv = dict(cfg["start_values"])
        # The profiles reach the FMU as samples without derivatives: `extrapolate` (2) continues
        # them smoothly over each step instead of holding every sample (the FMU's default `hold`,
        # meant for a controller's held inputs, would make a staircase of a sine).
        sv["input_interpolation"] = 2
        sv.update(params)
        if cfg["scene"]:
            sv["scene_file"] = cfg["scene"]
        r = simulate(unzipdir, n, step, x_in, th_in, sv, sorted(needed), messages)
        # The velocity at the middle of the step ending at t: a reversal at a communication point
        # belongs to the new stroke only from the next sample on.
        _, _, v_in, _ = profile(inp, np.maximum(t - 0.5 * step, 0.0), d_w)
        mask = steady_mask(inp, t, cfg["t_min"])
        out: dict[str, Any] = {}
        mu = effective("mu", params, cfg, scene, defaults)
        wrap = cfg["wrap_angle"] or effective("bend_angle", params, cfg, scene, defaults)
        if "capstan_deviation" in ms:
            out.update(capstan_deviation(r["F_in"], r["F_out"], v_in, mask, mu, wrap))
        if "backlash" in ms:
            out["backlash"] = backlash(x_in, r["x_out"], t, cfg["t_min"])
        if "lag_amplitude" in ms:
            out["lag_amplitude"] = lag_amplitude(th_in, r["theta_out"], t, cfg["t_min"])
        if "zeta" in ms:
            vc = abs(omega_of(inp, d_w)) * 0.5 * d_w / inp["speed"]
            out.update(zeta(r["F_in"], r["F_out"], v_in, mask, mu, wrap, vc))
        if "energy_dissipated" in ms:
            out["energy_dissipated"] = float(r["friction_energy"][-1] - r["friction_energy"][0])
        series = {"time": t, "x_in": np.asarray(x_in, dtype=float), "theta_in": np.asarray(th_in, dtype=float)}
        for k in cfg["keep"]:
            series[k] = np.asarray(r[k], dtype=float)
        out.update(status="ok", message="", series=series)
    except Exception as e:  # noqa: BLE001 - a failing case is a result, not a crash
        text = f"{type(e).__name__}: {e}"
        if messages:
            text += " | FMU: " + " | ".join(messages[-3:])
        elif not str(e):
            text += " " + traceback.format_exc(limit=2)
        out = {"status": "failed", "message": text, "series": None}
    out["wall_time"] = time.perf_counter() - t0
    out["cpu_time"] = time.thread_time() - c0  # CPU of this thread: wall_time / cpu_time > 1 = a shared core
    out["pid"] = os.getpid()
    return out
