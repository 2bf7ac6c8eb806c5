"""Shared helpers of the thesis validation suite (fmpy_checks/test_thesis_*.py).

Every case drives the packed FMU through fmpy exactly as a user's test would: the scene is chosen
with the `scene_file` parameter (a file in the FMU's resources/, i.e. scenes/), parameters are fmpy
start values, the proximal motion is an fmpy input signal. Each case then

- asserts its check,
- draws a PNG in the style of the thesis figure to `docs/validation/<case>.png`, and
- records one row for docs/VALIDATION.md in `docs/validation/results/<case>.json`
  (`scripts/validation_report.py` turns the rows into the table).

The output directory is `$VALIDATION_OUT` if set (tests of the suite itself), else docs/validation.
The record is written *before* the assertion, so that a failing case still leaves its numbers.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def out_dir() -> Path:
    d = Path(os.environ.get("VALIDATION_OUT", ROOT / "docs" / "validation"))
    (d / "results").mkdir(parents=True, exist_ok=True)
    return d


def input_signal(duration: float, dt: float, x_in: Callable | None = None, theta_in: Callable | None = None):
    """An fmpy input signal sampled every `dt` on [0, duration] (fmpy interpolates linearly in
    between and sets the value at each communication point; `simulate` has the FMU extrapolate
    the sampled values, `input_interpolation = extrapolate`).
    `x_in(t)` [m] and `theta_in(t)` [rad] take a numpy array of times."""
    n = int(round(duration / dt))
    t = np.linspace(0.0, n * dt, n + 1)
    sig = np.zeros(t.size, dtype=[("time", np.double), ("x_in", np.double), ("theta_in", np.double)])
    sig["time"] = t
    if x_in is not None:
        sig["x_in"] = x_in(t)
    if theta_in is not None:
        sig["theta_in"] = theta_in(t)
    return sig


def simulate(
    unzipdir: str,
    scene: str,
    duration: float,
    step: float,
    x_in: Callable | None = None,
    theta_in: Callable | None = None,
    start_values: dict | None = None,
    input_dt: float | None = None,
    output: Sequence[str] | None = None,
):
    """Runs the FMU with `scene_file = scene` (a file name in resources/) for `duration` seconds
    with communication step `step`; returns fmpy's structured result (a row per communication
    point). The thesis' inputs are smooth profiles that fmpy samples without derivatives, so the
    FMU extrapolates them from the last set values (`input_interpolation = extrapolate`, 2)
    unless `start_values` says otherwise."""
    from fmpy import simulate_fmu

    sv = {"scene_file": scene, "input_interpolation": 2}
    sv.update(start_values or {})
    return simulate_fmu(
        unzipdir,
        fmi_type="CoSimulation",
        start_time=0.0,
        stop_time=duration,
        output_interval=step,
        input=input_signal(duration, input_dt or step, x_in, theta_in),
        start_values=sv,
        output=list(output) if output else None,
    )


def sine(amplitude: float, frequency: float, t0: float = 0.0):
    """A sin(2 pi f (t - t0)) for t >= t0, 0 before."""
    w = 2.0 * math.pi * frequency
    return lambda t: np.where(t >= t0, amplitude * np.sin(w * (t - t0)), 0.0)


def record(
    case: str,
    title: str,
    thesis_ref: str,
    thesis_value: str,
    ours: str,
    check: str,
    passed: bool,
    notes: str = "",
    data: dict | None = None,
    differs: bool = False,
) -> None:
    """Writes the VALIDATION.md row of one case (or one sub-case: `case` may be `ch4_capstan_ei`).
    `data` holds the numbers behind `ours` (floats, lists) for anyone re-checking; `differs` marks a
    case whose number is not the thesis' one (then the chapter's section says why)."""
    row = {
        "case": case,
        "title": title,
        "thesis_ref": thesis_ref,
        "thesis_value": thesis_value,
        "ours": ours,
        "check": check,
        "passed": bool(passed),
        "notes": notes,
        "differs": bool(differs),
        "plot": f"validation/{case.split(':')[0]}.png",
        "data": data or {},
    }
    path = out_dir() / "results" / f"{case.replace(':', '__')}.json"
    path.write_text(json.dumps(row, indent=1, default=float) + "\n")


def figure(nrows: int = 1, ncols: int = 1, **kw):
    """A matplotlib figure in a plain, thesis-like style (serif, inward ticks, grid off)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update(
        {
            "font.family": "serif",
            "font.size": 9,
            "xtick.direction": "in",
            "ytick.direction": "in",
            "axes.grid": False,
            "legend.frameon": False,
        }
    )
    kw.setdefault("figsize", (6.0, 3.6 * nrows))
    return plt.subplots(nrows, ncols, squeeze=False, **kw)


def save(fig, case: str) -> Path:
    path = out_dir() / f"{case}.png"
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


def loop_width(x_in: np.ndarray, x_out: np.ndarray, mask: np.ndarray | None = None) -> float:
    """Width of a hysteresis loop x_out(x_in): the largest difference, over the last full cycle,
    between the x_out of the two branches at the same x_in (backlash, as the thesis reads it off
    Figs. 2.16 and 4.8 at x_in = 0 — here the maximum over x_in of the branch gap)."""
    if mask is not None:
        x_in, x_out = x_in[mask], x_out[mask]
    dx = np.gradient(x_in)
    up, down = dx > 0, dx < 0
    if up.sum() < 3 or down.sum() < 3:
        return float("nan")
    grid = np.linspace(max(x_in[up].min(), x_in[down].min()), min(x_in[up].max(), x_in[down].max()), 201)
    iu, idn = np.argsort(x_in[up]), np.argsort(x_in[down])
    yu = np.interp(grid, x_in[up][iu], x_out[up][iu])
    yd = np.interp(grid, x_in[down][idn], x_out[down][idn])
    return float(np.max(np.abs(yu - yd)))


def gap_at(x_in: np.ndarray, x_out: np.ndarray, at: float = 0.0, mask: np.ndarray | None = None) -> float:
    """Branch gap of a loop x_out(x_in) at x_in = `at` (the thesis' backlash at x_in = 0)."""
    if mask is not None:
        x_in, x_out = x_in[mask], x_out[mask]
    dx = np.gradient(x_in)
    vals = []
    for sel in (dx > 0, dx < 0):
        xs, ys = x_in[sel], x_out[sel]
        o = np.argsort(xs)
        vals.append(np.interp(at, xs[o], ys[o]))
    return float(abs(vals[0] - vals[1]))
