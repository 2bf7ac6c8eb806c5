"""Thesis validation, chapter 4 in translation (cases 3, 4 and 8 of docs/VALIDATION.md), through the packed FMU.

Every run drives the FMU with fmpy (`thesis.simulate`): the scene is picked with `scene_file`, the
parameters are start values, x_in(t) is an fmpy input signal sampled at the 1 ms communication step.
Units: SI in the FMU; the plots and the recorded strings use mm, mm/s and per cent.

Case 3 (section 4.3.1, Figs. 4.8-4.11): 20 mm, 1 Hz sine in the Table 4.1 tube.
  ch4_hysteresis      x_out(x_in) loops for mu = 0, 0.2, 0.5, 1.0 without load (Fig. 4.8)
  ch4_tip_velocity    v_out(t) for the same runs (Fig. 4.9): stick at the reversals, oscillation in
                      the push stroke
  ch4_backlash_spring with the tip spring (120 N/m, 60 mm): backlash and velocity (Figs. 4.10, 4.11)
Case 4 (Figs. 4.12, 4.13, Table 4.2): capstan deviation per stroke for EI, 1e-2 EI, 1e-6 EI (long),
  k_sp and 0.1 k_sp, on the thesis mesh and on a refined mesh, and its cause (ch4_capstan, sub-rows
  ch4_capstan:*), and the 0.5 m straight entry (ch4_capstan_long_entry).
Case 8 (section 4.4.1, Table 4.3, Figs. 4.22-4.24): the translation experiment, mu = 0.135
  (ch4_experiment_translation).

EI is varied through the Young's modulus E (EI = E*I). Every scene used here is axially rigid, so the
EA = E*A that changes with it has no effect; GJ = G*J does not depend on E; mass is unchanged. So only
the bending rigidity changes, as in Table 4.2.

Capstan deviation, in the thesis' format: per sample of the steady sliding window of a stroke
(|dx_in/dt| above half its peak, after the first half period), d = (mu*theta - s*ln(F_in/F_out)) /
(mu*theta) * 100 %, s = +1 retracting, -1 pushing; positive when the ratio falls short of the capstan
value. A stroke is reported as the range min-max of d (Table 4.2 gives ranges) and its mean.

The default run (7 tests, 12 FMU runs) takes 26 s of CPU, 65 s of wall time on the shared 2-core
machine under a load average of 10 (budget 90 s); the variants marked `long` (1e-6 EI: 3-6 minutes on
its own, parameter sweeps, more periods) run with `--long`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pytest

from thesis import figure, gap_at, loop_width, record, save, simulate, sine

STEP = 1e-3  # communication step [s]
A4, F4 = 0.02, 1.0  # section 4.3.1: x_in = 20 mm sin(2 pi 1 Hz t)
T_MIN = 0.5  # the capstan window starts after the first half period [s]
UNLOADED = "ch4_translation_unloaded.json"
LOADED = "ch4_translation.json"  # spring 120 N/m at 60 mm, mu = 0.2
LONG_ENTRY = "ch4_capstan_long_entry.json"
FINE_MESH = "ch4_capstan_fine_mesh.json"
EXPERIMENT = "ch4_experiment_translation.json"
MUS = (0.0, 0.2, 0.5, 1.0)  # Figs. 4.8, 4.9
E_STEEL = 200e9

# Table 4.2 (percentage deviation from the capstan equation): (retraction, push-in) ranges.
TABLE_4_2 = {
    "EI": ((3.1, 5.6), (1.7, 4.0)),
    "1e-2 EI": ((3.0, 5.1), (1.6, 3.8)),
    "1e-6 EI": ((3.0, 5.1), (1.6, 3.8)),
    "k_sp": ((3.1, 5.6), (1.7, 4.0)),
    "0.1 k_sp": ((2.4, 5.3), (1.2, 2.9)),
}


# --- runs ----------------------------------------------------------------------------------------
@dataclass
class Run:
    """One FMU run driven by x_in = amplitude sin(2 pi frequency t), with the ideal input beside
    the outputs (fmpy's result holds the outputs only) and the wall time of the run."""

    r: np.ndarray
    amplitude: float
    frequency: float
    mu: float
    wall: float

    @property
    def t(self):
        return self.r["time"]

    @property
    def w(self):
        return 2.0 * math.pi * self.frequency

    @property
    def x_in(self):
        return self.amplitude * np.sin(self.w * self.t)

    @property
    def v_in(self):
        return self.amplitude * self.w * np.cos(self.w * self.t)

    @property
    def v_peak(self):
        return self.amplitude * self.w

    def __getitem__(self, name):
        return self.r[name]


_CACHE: dict = {}


@pytest.fixture(scope="module")
def run(unzipdir):
    """run(scene, duration, amplitude=A4, frequency=F4, **start_values) -> Run; each distinct run
    is simulated once per test session (several cases read the same run)."""

    def _run(scene, duration, amplitude=A4, frequency=F4, **sv):
        key = (unzipdir, scene, duration, amplitude, frequency, tuple(sorted(sv.items())))
        if key not in _CACHE:
            t0 = time.perf_counter()
            r = simulate(unzipdir, scene, duration, STEP, x_in=sine(amplitude, frequency), start_values=sv)
            wall = time.perf_counter() - t0
            mu = sv.get("mu", 0.135 if scene == EXPERIMENT else 0.2)
            _CACHE[key] = Run(r, amplitude, frequency, mu, wall)
            print(f"{scene} {sv} {duration} s: {wall:.1f} s wall")
        return _CACHE[key]

    return _run


# --- measures ------------------------------------------------------------------------------------
def strokes(run: Run, t_min: float):
    """Masks of steady sliding (|v_in| > half its peak, t > t_min): (retracting, pushing)."""
    steady = (run.t > t_min) & (np.abs(run.v_in) > 0.5 * run.v_peak)
    return steady & (run.v_in < 0), steady & (run.v_in > 0)


def capstan(run: Run, t_min: float = T_MIN, theta: float = math.pi / 2):
    """Deviation from Eq. 4.22 per stroke: {'retract'|'push': (mean ln, mean d, min d, max d)} with d
    in per cent as in the module docstring."""
    mt = run.mu * theta
    ln = np.log(run["F_in"] / run["F_out"])
    out = {}
    for name, sel, s in (("retract", strokes(run, t_min)[0], 1.0), ("push", strokes(run, t_min)[1], -1.0)):
        d = 100.0 * (mt - s * ln[sel]) / mt
        out[name] = (float(ln[sel].mean()), float(d.mean()), float(d.min()), float(d.max()))
    return out


def force_turning(run: Run, t_min: float = T_MIN):
    """The capstan equation written with the angle phi_F through which the tube actually turns the
    wire's force, from the actuator's force F_prox (a vector, the full clamp force) to the spring force
    F_out along +Y. Per stroke, the means of
      phi_F [deg],
      e = (s ln(|F_prox|/F_out) - mu phi_F) / (mu phi_F) * 100   (how well the force-angle law holds),
    and the split of the capstan deviation d (module docstring) into three terms, d = G + P + Res:
      G = 100 (1 - phi_F / (pi/2))             the force is turned by less than pi/2 (clamp tilt),
      P = -100 s ln(F_in/|F_prox|) / (mu pi/2)  F_in is the axial component of the tilted clamp force,
      Res = -(phi_F / (pi/2)) e                 what the force-angle law leaves.
    Returns {stroke: (phi_F, e, G, P, Res)}."""
    fp = np.sqrt(run["F_prox_x"] ** 2 + run["F_prox_y"] ** 2 + run["F_prox_z"] ** 2)
    # The wire leaves the clamp along -F_prox/|F_prox|; the exit tangent is +Y.
    phi = np.arccos(np.clip(-run["F_prox_y"] / fp, -1.0, 1.0))
    ln = np.log(fp / run["F_out"])
    proj = np.log(run["F_in"] / fp)
    out = {}
    for name, sel, s in (("retract", strokes(run, t_min)[0], 1.0), ("push", strokes(run, t_min)[1], -1.0)):
        e = 100.0 * (s * ln[sel] - run.mu * phi[sel]) / (run.mu * phi[sel])
        g = 100.0 * (1.0 - phi[sel] / (math.pi / 2))
        pr = -100.0 * s * proj[sel] / (run.mu * math.pi / 2)
        res = -(phi[sel] / (math.pi / 2)) * e
        out[name] = (
            float(np.degrees(phi[sel]).mean()),
            float(e.mean()),
            float(g.mean()),
            float(pr.mean()),
            float(res.mean()),
        )
    return out


def deviation_by_speed(run: Run, t_min: float = T_MIN, theta: float = math.pi / 2):
    """Mean capstan deviation [%] per stroke in bins of |v_in|/v_peak (shows the reversals)."""
    mt = run.mu * theta
    ln = np.log(run["F_in"] / run["F_out"])
    speed = np.abs(run.v_in) / run.v_peak
    bins = [(0.05, 0.1), (0.1, 0.25), (0.25, 0.5), (0.5, 0.75), (0.75, 1.01)]
    out = []
    for lo, hi in bins:
        row = [lo, hi]
        for s, sel in ((1.0, run.v_in < 0), (-1.0, run.v_in > 0)):
            m = sel & (run.t > t_min) & (speed >= lo) & (speed < hi)
            row.append(float((100.0 * (mt - s * ln[m]) / mt).mean()))
        out.append(row)
    return out


def last_cycle(run: Run):
    """Mask of the last full input period (its first point, the same input as the last, left out)."""
    return run.t > run.t[-1] - 1.0 / run.frequency + 0.5 * STEP


def backlash(run: Run, mask=None):
    """(largest branch gap of x_out(x_in), branch gap at x_in = 0), both in mm, over `mask` (the
    last full period by default). The thesis does not say which one its 2.8 mm / 0.6 mm are."""
    m = last_cycle(run) if mask is None else mask
    return 1e3 * loop_width(run.x_in, run["x_out"], m), 1e3 * gap_at(run.x_in, run["x_out"], 0.0, m)


def reversal_times(run: Run, t_min: float):
    """Times of the input reversals (v_in = 0) in (t_min, end - 0.15 s)."""
    k = np.arange(0, int(2 * run.frequency * run.t[-1]) + 2)
    tr = (k + 0.5) / (2.0 * run.frequency)
    return [float(x) for x in tr if t_min < x < run.t[-1] - 0.15]


def stick_after_reversals(run: Run, t_min: float = T_MIN, window: float = 0.15):
    """Stick duration [ms] after each reversal: the longest stretch within `window` seconds after it
    where the tip is at rest, |v_out| < 5 % of the peak input speed. Returns
    [(reversal time, 'to retract'|'to push', ms)]."""
    out = []
    dt = run.t[1] - run.t[0]
    for tr in reversal_times(run, t_min):
        m = (run.t >= tr) & (run.t < tr + window)
        still = np.abs(run["v_out"][m]) < 0.05 * run.v_peak
        longest = cur = 0
        for s in still:
            cur = cur + 1 if s else 0
            longest = max(longest, cur)
        kind = "to retract" if run.v_in[np.searchsorted(run.t, tr + 0.05)] < 0 else "to push"
        out.append((tr, kind, 1e3 * longest * dt))
    return out


def oscillation(run: Run, t_min: float = T_MIN):
    """RMS of v_out - v_in over the steady window of each stroke, relative to the peak input speed:
    (retract, push)."""
    ret, push = strokes(run, t_min)
    e = run["v_out"] - run.v_in
    return (float(np.sqrt(np.mean(e[ret] ** 2)) / run.v_peak), float(np.sqrt(np.mean(e[push] ** 2)) / run.v_peak))


def fmt_range(d):
    return f"{d[2]:.1f}–{d[3]:.1f} (mean {d[1]:+.2f})"


# --- case 3: hysteresis, tip velocity, backlash with the spring ------------------------------------
def unloaded_runs(run, mus=MUS, duration=2.0):
    return {mu: run(UNLOADED, duration, mu=mu) for mu in mus}


def draw_hysteresis(runs, case="ch4_hysteresis"):
    fig, ax = figure(2, 1, figsize=(5.6, 7.4))
    a, b = ax[0][0], ax[1][0]
    for mu, r in runs.items():
        a.plot(1e3 * r.x_in, 1e3 * r["x_out"], lw=0.8, label=f"μ = {mu:g}")
        b.plot(1e3 * r.x_in, 1e3 * (r["x_out"] - r.x_in), lw=0.8, label=f"μ = {mu:g}")
    a.set_xlabel("$x_{in}$ [mm]")
    a.set_ylabel("$x_{out}$ [mm]")
    a.set_title("Motion hysteresis, no load (cf. Fig. 4.8), 0–2 s")
    a.legend(loc="upper left")
    b.set_xlabel("$x_{in}$ [mm]")
    b.set_ylabel("$x_{out} - x_{in}$ [mm]")
    b.set_title("The same loops as lag $x_{out} - x_{in}$")
    save(fig, case)


def draw_velocity(runs, case="ch4_tip_velocity"):
    fig, ax = figure(len(runs), 1, figsize=(6.0, 1.9 * len(runs)), sharex=True)
    for i, (mu, r) in enumerate(runs.items()):
        a = ax[i][0]
        a.plot(r.t, 1e3 * r.v_in, "k--", lw=0.8, label="$v_{in}$")
        a.plot(r.t, 1e3 * r["v_out"], lw=0.8, label="$v_{out}$")
        a.set_ylabel("v [mm/s]")
        a.text(0.01, 0.85, f"μ = {mu:g}", transform=a.transAxes)
        if i == 0:
            a.set_title("Tip velocity, no load (cf. thesis Fig. 4.9)")
            a.legend(loc="upper right", ncol=2)
    ax[-1][0].set_xlabel("t [s]")
    save(fig, case)


def test_hysteresis_grows_with_friction(run):
    """Fig. 4.8: without load the hysteresis of x_out(x_in) grows with mu (thesis: 'As the value of mu
    increases, the motion hysteresis also increases'), and in the retraction stroke the tip follows
    the input closely. Guards: the backlash (both measures, last full period) strictly increases
    over mu = 0, 0.2, 0.5, 1.0, and the retraction-stroke tracking error is below the push stroke's."""
    runs = unloaded_runs(run)
    b = {mu: backlash(r) for mu, r in runs.items()}
    osc = {mu: oscillation(r) for mu, r in runs.items()}
    widths = [b[mu][0] for mu in MUS]
    gaps = [b[mu][1] for mu in MUS]
    increasing = bool(np.all(np.diff(widths) > 0) and np.all(np.diff(gaps) > 0))
    follows = all(osc[mu][0] < osc[mu][1] for mu in MUS if mu > 0)
    passed = increasing and follows
    draw_hysteresis(runs)
    record(
        "ch4_hysteresis",
        "Ch. 4 translation, no load: hysteresis vs μ",
        "§4.3.1, Fig. 4.8",
        "hysteresis increases with μ (no numbers given for μ ≠ 0.2); the tip follows closely while retracting",
        "backlash max/at x_in=0 [mm]: " + ", ".join(f"μ={mu:g}: {b[mu][0]:.2f}/{b[mu][1]:.2f}" for mu in MUS),
        "backlash strictly increasing in μ (both measures); retraction tracking error < push's",
        passed,
        notes="20 mm 1 Hz, 2 s, last full period; backlash = largest branch gap of x_out(x_in) / gap at x_in = 0",
        data={
            "mu": list(MUS),
            "backlash_max_mm": widths,
            "backlash_at_0_mm": gaps,
            "rms_v_error_retract_push": [osc[mu] for mu in MUS],
            "wall_s": [runs[mu].wall for mu in MUS],
        },
    )
    assert increasing, (widths, gaps)
    assert follows, osc


def test_tip_velocity_stick_slip_and_push_oscillation(run):
    """Fig. 4.9: 'The stick-slip behavior is clearly evident at the end of the stroke when the velocity
    changes sign. Moreover, the motion is smoother in the retraction stroke while it is oscillatory in
    the other stroke.' Guards, for every mu > 0: the tip sticks (|v_out| < 5 % of the peak input
    speed) for at least 20 ms after every reversal, and the RMS of v_out - v_in in the push stroke is
    at least twice that of the retraction stroke; for mu = 0 the tip never sticks for 10 ms."""
    runs = unloaded_runs(run)
    stick = {mu: stick_after_reversals(r) for mu, r in runs.items()}
    osc = {mu: oscillation(r) for mu, r in runs.items()}
    ok_stick = all(min(s[2] for s in stick[mu]) >= 20.0 for mu in MUS if mu > 0)
    ok_free = max(s[2] for s in stick[0.0]) < 10.0
    ok_osc = all(osc[mu][1] >= 2.0 * osc[mu][0] for mu in MUS if mu > 0)
    passed = ok_stick and ok_free and ok_osc
    draw_velocity(runs)

    def stick_str(mu):
        to_r = [s[2] for s in stick[mu] if s[1] == "to retract"]
        to_p = [s[2] for s in stick[mu] if s[1] == "to push"]
        return f"{min(to_r):.0f}/{min(to_p):.0f}"

    record(
        "ch4_tip_velocity",
        "Ch. 4 translation, no load: tip velocity",
        "§4.3.1, Fig. 4.9",
        "stick-slip at each reversal; smooth retraction, oscillatory push stroke",
        "stick after reversal to retract/to push [ms]: "
        + ", ".join(f"μ={mu:g}: {stick_str(mu)}" for mu in MUS)
        + "; RMS(v_out−v_in)/v_peak retract/push: "
        + ", ".join(f"{osc[mu][0]:.2f}/{osc[mu][1]:.2f}" for mu in MUS),
        "μ > 0: stick ≥ 20 ms at every reversal, push RMS ≥ 2× retract RMS; μ = 0: no stick ≥ 10 ms",
        passed,
        notes="stick: longest stretch with |v_out| < 5 % of the peak input speed within 150 ms after v_in = 0; "
        "RMS over |v_in| > half its peak, t > 0.5 s. At μ = 0 both strokes oscillate alike (free-tip vibration).",
        data={
            "mu": list(MUS),
            "stick_ms": {str(mu): stick[mu] for mu in MUS},
            "rms_retract_push": {str(mu): osc[mu] for mu in MUS},
        },
    )
    assert ok_stick, stick
    assert ok_free, stick[0.0]
    assert ok_osc, osc


def test_spring_preload_reduces_backlash(run):
    """Figs. 4.10, 4.11: with the tip spring (k_sp = 120 N/m, 60 mm initial extension, mu = 0.2) the
    backlash drops (thesis: 2.8 mm -> 0.6 mm) and the push stroke no longer oscillates. Guards: the
    preloaded backlash is below 40 % of the unloaded one (both measures), and the push-stroke RMS of
    v_out - v_in with the spring is below half of the unloaded one."""
    free = run(UNLOADED, 2.0, mu=0.2)
    loaded = run(LOADED, 2.0)
    bf, bl = backlash(free), backlash(loaded)
    of, ol = oscillation(free), oscillation(loaded)
    ratio_max, ratio_0 = bl[0] / bf[0], bl[1] / bf[1]
    ok_backlash = ratio_max < 0.4 and ratio_0 < 0.4
    ok_smooth = ol[1] < 0.5 * of[1]
    passed = ok_backlash and ok_smooth

    fig, ax = figure(3, 1, figsize=(6.0, 9.6))
    a, b = ax[0][0], ax[1][0]
    for r, lab in ((free, "no load"), (loaded, "$k_{sp}$ = 120 N/m")):
        m = last_cycle(r)
        a.plot(1e3 * r.x_in[m], 1e3 * r["x_out"][m], lw=0.9, label=lab)
        b.plot(1e3 * r.x_in[m], 1e3 * (r["x_out"][m] - r.x_in[m]), lw=0.9, label=lab)
    a.set_xlabel("$x_{in}$ [mm]")
    a.set_ylabel("$x_{out}$ [mm]")
    a.set_title("Hysteresis with and without load, μ = 0.2 (cf. Fig. 4.10)")
    a.legend(loc="upper left")
    b.set_xlabel("$x_{in}$ [mm]")
    b.set_ylabel("$x_{out} - x_{in}$ [mm]")
    b.set_title(f"Lag over the last period: backlash {bf[0]:.2f} → {bl[0]:.2f} mm (thesis 2.8 → 0.6)")
    b.legend(loc="lower right")
    a = ax[2][0]
    a.plot(free.t, 1e3 * free.v_in, "k--", lw=0.8, label="$v_{in}$")
    a.plot(free.t, 1e3 * free["v_out"], lw=0.8, label="$v_{out}$, no load")
    a.plot(loaded.t, 1e3 * loaded["v_out"], lw=0.8, label="$v_{out}$, with spring")
    a.set_xlabel("t [s]")
    a.set_ylabel("v [mm/s]")
    a.set_title("Tip velocity with and without load (cf. Fig. 4.11)")
    a.legend(loc="lower left", ncol=3, fontsize=7)
    save(fig, "ch4_backlash_spring")

    record(
        "ch4_backlash_spring",
        "Ch. 4 translation: backlash with the tip spring",
        "§4.3.1, Figs. 4.10, 4.11",
        "backlash 2.8 mm → 0.6 mm (ratio 0.21) at μ = 0.2; no oscillation with the spring",
        f"largest branch gap {bf[0]:.2f} → {bl[0]:.2f} mm (ratio {ratio_max:.2f}); "
        f"gap at x_in = 0 {bf[1]:.2f} → {bl[1]:.2f} mm (ratio {ratio_0:.2f}); "
        f"push RMS(v_out−v_in)/v_peak {of[1]:.3f} → {ol[1]:.3f}",
        "preloaded backlash < 40 % of the unloaded one (both measures); push RMS halved at least",
        passed,
        notes="The thesis does not say where on the loop it reads the backlash; with the largest branch gap we "
        "are within 6–8 % of 2.8 and 0.6 mm, at x_in = 0 we are 32 % and 20 % lower (see the chapter-4 section).",
        data={
            "backlash_unloaded_mm": bf,
            "backlash_loaded_mm": bl,
            "ratio_max": ratio_max,
            "ratio_at_0": ratio_0,
            "rms_unloaded": of,
            "rms_loaded": ol,
            "stick_loaded_ms": stick_after_reversals(loaded),
            "wall_s": [free.wall, loaded.wall],
        },
    )
    assert ok_backlash, (bf, bl)
    assert ok_smooth, (of, ol)


# --- case 4: capstan -----------------------------------------------------------------------------
def capstan_variants(run, long: bool = False):
    """The Table 4.2 variants on the thesis mesh (ch4_translation) and, for EI and 1e-2 EI, on the
    refined mesh (ch4_capstan_fine_mesh). Keys: (label, mesh)."""
    v = {
        ("EI", "thesis"): run(LOADED, 2.0),
        ("1e-2 EI", "thesis"): run(LOADED, 2.0, E=1e-2 * E_STEEL),
        ("0.1 k_sp", "thesis"): run(LOADED, 2.0, spring_stiffness=12.0),
        ("EI", "fine"): run(FINE_MESH, 2.0),
        ("1e-2 EI", "fine"): run(FINE_MESH, 2.0, E=1e-2 * E_STEEL),
    }
    if long:
        v[("1e-6 EI", "thesis")] = run(LOADED, 2.0, E=1e-6 * E_STEEL)
    return v


def draw_capstan(variants, case="ch4_capstan"):
    from matplotlib.patches import Rectangle

    base = variants[("EI", "thesis")]
    mt = base.mu * math.pi / 2
    fig, ax = figure(3, 1, figsize=(6.2, 10.5))
    # (a) Fig. 4.12: F_in, F_out and F_cap against x_in (last period).
    a = ax[0][0]
    m = last_cycle(base)
    cap = base["F_out"] * np.exp(-np.sign(base.v_in) * mt)
    a.plot(1e3 * base.x_in[m], base["F_in"][m], lw=0.9, label="$F_{in}$")
    a.plot(1e3 * base.x_in[m], base["F_out"][m], lw=0.9, label="$F_{out}$")
    a.plot(1e3 * base.x_in[m], cap[m], "k--", lw=0.8, label="$F_{cap} = F_{out} e^{\\pm\\mu\\theta}$")
    a.set_xlabel("$x_{in}$ [mm]")
    a.set_ylabel("force [N]")
    a.set_title("Force transmission, μ = 0.2, $k_{sp}$ = 120 N/m (cf. Fig. 4.12)")
    a.legend(loc="upper right")
    # (b) Fig. 4.13: ln(F_in/F_out) against F_out, points in the steady windows, lines +-mu theta.
    a = ax[1][0]
    for (label, mesh), r in variants.items():
        ret, push = strokes(r, T_MIN)
        sel = ret | push
        ln = np.log(r["F_in"] / r["F_out"])
        a.plot(r["F_out"][sel], ln[sel], ".", ms=1.5, label=f"{label}, {mesh} mesh")
    lo, hi = a.get_xlim()
    a.hlines([mt, -mt], lo, hi, colors="k", lw=0.9, label="±μθ (Eq. 4.22)")
    a.set_xlabel("$F_{out}$ [N]")
    a.set_ylabel("ln($F_{in}/F_{out}$)")
    a.set_title("Capstan ratio in steady sliding (cf. Fig. 4.13), μθ = 0.2·π/2")
    a.legend(loc="center right", fontsize=7, markerscale=5)
    # (c) Table 4.2: deviation ranges per stroke, ours (bars) beside the thesis' (grey).
    a = ax[2][0]
    labels = list(variants)
    for i, key in enumerate(labels):
        c = capstan(variants[key])
        for j, stroke in enumerate(("retract", "push")):
            x = i + (0.2 if j else -0.2)
            th = TABLE_4_2[key[0]][j]
            a.add_patch(
                Rectangle((x - 0.08, th[0]), 0.16, th[1] - th[0], color="0.8", lw=0, label="thesis" if i == j == 0 else None)
            )
            _, mean, dmin, dmax = c[stroke]
            a.errorbar(
                [x], [mean], yerr=[[mean - dmin], [dmax - mean]], fmt="o" if j == 0 else "s",
                color="C0" if j == 0 else "C1", ms=3, capsize=2,
                label=("ours, retraction" if j == 0 else "ours, push-in") if i == 0 else None,
            )
    a.axhline(0.0, color="k", lw=0.5)
    a.set_xticks(range(len(labels)))
    a.set_xticklabels([f"{k[0]}\n{k[1]} mesh" for k in labels], fontsize=7)
    a.set_ylabel("deviation [%]")
    a.set_title("Deviation from the capstan equation per stroke (cf. Table 4.2)")
    a.legend(loc="upper right", fontsize=7)
    save(fig, case)


def table_row(key, c):
    (rr, pr) = TABLE_4_2[key[0]]
    return (
        f"retraction {fmt_range(c['retract'])} [thesis {rr[0]}–{rr[1]}], "
        f"push-in {fmt_range(c['push'])} [thesis {pr[0]}–{pr[1]}]"
    )


def in_range(mean, rng):
    return rng[0] <= mean <= rng[1]


def record_capstan_variants(variants):
    """One row per variant; returns {key: (passed, capstan dict)}."""
    out = {}
    ei = capstan(variants[("EI", "thesis")])
    for key, r in variants.items():
        c = capstan(r)
        rr, pr = TABLE_4_2[key[0]]
        within = in_range(c["retract"][1], rr) and in_range(c["push"][1], pr)
        capstan_holds = all(abs(c[s][1]) <= 6.0 for s in ("retract", "push"))
        signs = c["retract"][0] > 0 and c["push"][0] < 0
        if key == ("1e-2 EI", "thesis"):
            # Differs from the thesis (see the chapter-4 section); the check is the thesis' qualitative
            # statement (reducing EI does not increase the deviation) and the capstan within 6 %.
            no_increase = all(abs(c[s][1]) <= abs(ei[s][1]) + 0.3 for s in ("retract", "push"))
            passed = signs and capstan_holds and no_increase
            check = "mean |deviation| per stroke ≤ 6 % and not above the EI one (thesis: no increase)"
            differs = not within
        elif key == ("1e-6 EI", "thesis"):
            passed = signs and capstan_holds
            check = "mean |deviation| per stroke ≤ 6 % (the thesis' largest: 5.6 %)"
            differs = not within
        else:
            passed = signs and within
            check = "mean deviation of each stroke inside the thesis' range"
            differs = False
        sub = {
            ("EI", "thesis"): "ch4_capstan",
            ("1e-2 EI", "thesis"): "ch4_capstan:ei_1e-2",
            ("1e-6 EI", "thesis"): "ch4_capstan:ei_1e-6",
            ("0.1 k_sp", "thesis"): "ch4_capstan:ksp_0.1",
            ("EI", "fine"): "ch4_capstan:fine_mesh",
            ("1e-2 EI", "fine"): "ch4_capstan:fine_mesh_ei_1e-2",
        }[key]
        record(
            sub,
            f"Ch. 4 capstan, {key[0]}" + ("" if key[1] == "thesis" else ", refined mesh (40 elements)"),
            "§4.3.1, Figs. 4.12, 4.13, Table 4.2",
            f"retraction {rr[0]}–{rr[1]} %, push-in {pr[0]}–{pr[1]} %",
            table_row(key, c),
            check,
            passed,
            notes=(
                "deviation d = (μθ − |ln(F_in/F_out)|)/μθ per sample, |v_in| > half peak, t > 0.5 s; "
                "range min–max and mean; EI varied through E (axially rigid: EA irrelevant, GJ unchanged)"
                + ("; k_sp = 12 N/m at 60 mm" if key[0] == "0.1 k_sp" else "")
            ),
            data={"capstan": c, "force_turning": force_turning(r), "wall_s": r.wall},
            differs=differs,
        )
        out[key] = (passed, c)
    return out


def test_capstan_table_4_2(run):
    """Table 4.2 and Figs. 4.12, 4.13 on the thesis geometry (50 mm entry): the deviation of
    ln(F_in/F_out) from +-mu pi/2 per stroke, for EI, 1e-2 EI, k_sp, 0.1 k_sp on the thesis mesh and
    for EI, 1e-2 EI on a 40-element mesh. Guards: where our model agrees with the thesis (EI, 0.1 k_sp,
    and both EI on the refined mesh) the mean deviation of each stroke lies inside the thesis' range;
    on the thesis mesh at 1e-2 EI (differs from the thesis, see the section) the capstan still holds
    within 6 % and the deviation is not larger than at EI."""
    variants = capstan_variants(run)
    draw_capstan(variants)
    res = record_capstan_variants(variants)
    failed = {k: v[1] for k, v in res.items() if not v[0]}
    assert not failed, failed


def test_capstan_deviation_is_the_turning_of_the_force(run):
    """Where the deviation on the thesis geometry comes from (sub-row ch4_capstan:cause).
    (1) Clamp and clearance: the proximal end is clamped on the tube axis, 50 mm before the bend, so
    the wire crosses the clearance and the wall penetration to reach the inner wall, and the force it
    carries is turned by less than pi/2. Written with the angle phi_F between the clamp force F_prox
    and the spring force, ln(|F_prox|/F_out) = +-mu phi_F must hold within 1 % where
    ln(F_in/F_out) = +-mu pi/2 misses by more than 2 % (EI), and the 0.5 m entry must bring phi_F to
    within 0.5 deg of 90 deg. (2) Regularisation and reversal: within the steady window the deviation
    does not depend on the speed (spread of the bin means above half the peak speed < 1 percentage
    point: tanh(c_v v) = 1 there), while between 5 and 10 % of the peak speed, i.e. next to the
    reversals where the friction changes direction, it exceeds 10 %."""
    base = run(LOADED, 2.0)
    weak = run(LOADED, 2.0, spring_stiffness=12.0)
    longe = run(LONG_ENTRY, 2.0)
    ft = {"EI": force_turning(base), "0.1 k_sp": force_turning(weak), "long entry": force_turning(longe)}
    dev = {"EI": capstan(base), "0.1 k_sp": capstan(weak), "long entry": capstan(longe)}
    by_speed = deviation_by_speed(base)
    ok_turning = all(abs(ft[k][s][1]) < 1.0 for k in ("EI", "0.1 k_sp") for s in ("retract", "push"))
    ok_short = all(dev["EI"][s][1] > 2.0 for s in ("retract", "push"))
    ok_long = all(abs(ft["long entry"][s][0] - 90.0) < 0.5 for s in ("retract", "push"))
    steady_bins = [row for row in by_speed if row[0] >= 0.5]
    spread = max(
        max(r[i] for r in steady_bins) - min(r[i] for r in steady_bins) for i in (2, 3)
    )
    near_reversal = [row for row in by_speed if row[1] <= 0.1]
    ok_reversal = all(min(r[2], r[3]) > 10.0 for r in near_reversal)
    passed = ok_turning and ok_short and ok_long and spread < 1.0 and ok_reversal
    record(
        "ch4_capstan:cause",
        "Ch. 4 capstan: where the deviation comes from",
        "§4.3.1, Table 4.2 (the thesis gives no cause)",
        "deviation 1.7–5.6 %; 'EI hardly matters'",
        "angle through which the tube turns the force φ_F: "
        + ", ".join(
            f"{k} {ft[k]['retract'][0]:.2f}°/{ft[k]['push'][0]:.2f}° (ln|F_prox|/F_out vs μφ_F "
            f"{ft[k]['retract'][1]:+.2f}/{ft[k]['push'][1]:+.2f} %)"
            for k in ft
        )
        + "; thesis scene d = G + P + Res: "
        + ", ".join(
            f"{st} {dev['EI'][st][1]:.2f} = {ft['EI'][st][2]:.2f} {ft['EI'][st][3]:+.2f} {ft['EI'][st][4]:+.2f} %"
            for st in ("retract", "push")
        )
        + "; deviation by |v_in|/v_peak (retract/push): "
        + ", ".join(f"{r[0]:g}–{min(r[1], 1):g}: {r[2]:.1f}/{r[3]:.1f}" for r in by_speed),
        "ln(|F_prox|/F_out) = ±μφ_F within 1 % (EI, 0.1 k_sp); long entry φ_F within 0.5° of 90°; "
        "steady-window spread < 1 pt; > 10 % at 5–10 % of the peak speed",
        passed,
        notes="retract/push; φ_F = angle between −F_prox and the exit tangent +Y; G = 100(1 − φ_F/(π/2)) (force "
        "turned by less than π/2), P = projection of the tilted clamp force on the axis (F_in is its axial "
        "component), Res = what ln(|F_prox|/F_out) = ±μφ_F leaves",
        data={"force_turning": ft, "capstan": dev, "deviation_by_speed": by_speed},
    )
    assert ok_turning, ft
    assert ok_short, dev
    assert ok_long, ft["long entry"]
    assert spread < 1.0, by_speed
    assert ok_reversal, by_speed


def test_capstan_long_entry(run):
    """Eq. 4.22 with a 0.5 m straight entry (the clamp tilt made small): the mean deviation of each
    stroke below 1.5 % and every sample of the steady windows within 1.5 %."""
    r = run(LONG_ENTRY, 2.0)
    c = capstan(r)
    worst = max(max(abs(c[s][2]), abs(c[s][3])) for s in ("retract", "push"))
    passed = c["retract"][0] > 0 > c["push"][0] and worst < 1.5
    mt = r.mu * math.pi / 2
    fig, ax = figure(1, 1, figsize=(6.0, 3.8))
    a = ax[0][0]
    ret, push = strokes(r, T_MIN)
    ln = np.log(r["F_in"] / r["F_out"])
    base = run(LOADED, 2.0)
    bret, bpush = strokes(base, T_MIN)
    bln = np.log(base["F_in"] / base["F_out"])
    a.plot(base["F_out"][bret | bpush], bln[bret | bpush], ".", ms=1.5, color="0.6", label="50 mm entry (thesis)")
    a.plot(r["F_out"][ret | push], ln[ret | push], ".", ms=1.5, label="0.5 m entry")
    lo, hi = a.get_xlim()
    a.hlines([mt, -mt], lo, hi, colors="k", lw=0.9, label="±μθ")
    a.set_xlabel("$F_{out}$ [N]")
    a.set_ylabel("ln($F_{in}/F_{out}$)")
    a.set_title("Capstan ratio with a 0.5 m straight entry (cf. Fig. 4.13)")
    a.legend(loc="center right", markerscale=5)
    save(fig, "ch4_capstan_long_entry")
    record(
        "ch4_capstan_long_entry",
        "Ch. 4 capstan, 0.5 m straight entry",
        "Eq. 4.22 (scene not in the thesis)",
        f"ln(F_in/F_out) = ±μπ/2 = ±{mt:.4f}",
        f"retraction {c['retract'][0]:+.4f}: {fmt_range(c['retract'])} %, push-in {c['push'][0]:+.4f}: {fmt_range(c['push'])} %",
        "every steady-window sample within 1.5 % of ±μπ/2",
        passed,
        notes="ch4_capstan_long_entry.json, 20 mm 1 Hz, 2 s",
        data={"capstan": c, "worst_pct": worst, "wall_s": r.wall},
    )
    assert passed, c


# --- case 8: the section 4.4.1 experiment ---------------------------------------------------------
def experiment_run(run, duration=6.25):
    return run(EXPERIMENT, duration, amplitude=0.01, frequency=0.2)


def test_experiment_translation(run):
    """Section 4.4.1 (Table 4.3, Figs. 4.22-4.24): mu = 0.135, k_sp = 144.9 N/m at 46.5 mm, x_in = 10 mm
    sin(2 pi 0.2 Hz t), 0.8 m wire. Guards: |ln(F_in/F_out)| within 5 % of mu pi/2 = 0.212 in both
    strokes (steady windows after the first push), and the hysteresis of x_out(x_in) over the full
    period 1.25-6.25 s of the order of the measured 0.4 mm (between 0.2 and 0.8 mm)."""
    r = experiment_run(run)
    mt = r.mu * math.pi / 2
    t_min = 1.25  # after the first push stroke (the run starts at rest in static equilibrium)
    c = capstan(r, t_min=t_min)
    cyc = r.t >= t_min - 1e-9
    ln = np.log(r["F_in"] / r["F_out"])
    bias = float(ln[cyc].mean())  # Eq. 4.24: the mean over complete cycles
    hyst = backlash(r, cyc)
    # The experiment computes x_out from F_out (spring force k_sp (x0 - x_out)); so can we.
    x_from_f = (r["F_out"][0] - r["F_out"]) / 144.9
    x_from_f_err = float(np.abs(x_from_f - r["x_out"]).max())
    ok_ln = all(abs(c[s][1]) < 5.0 for s in ("retract", "push")) and c["retract"][0] > 0 > c["push"][0]
    ok_h = 0.2 <= hyst[0] <= 0.8
    passed = ok_ln and ok_h

    fig, ax = figure(3, 1, figsize=(6.0, 9.6))
    a = ax[0][0]
    a.plot(1e3 * r.x_in[cyc], ln[cyc], lw=0.9, label="simulation (FMU)")
    a.hlines([mt, -mt], -10, 10, colors="k", linestyles="--", lw=0.9, label="capstan ±μπ/2, μ = 0.135")
    a.set_xlabel("$x_{in}$ [mm]")
    a.set_ylabel("ln($F_{in}/F_{out}$)")
    a.set_title("Log force ratio, §4.4.1 experiment (cf. Fig. 4.24), 1.25–6.25 s")
    a.legend(loc="center")
    a = ax[1][0]
    a.plot(1e3 * r.x_in[cyc], 1e3 * r["x_out"][cyc], lw=0.9)
    a.set_xlabel("$x_{in}$ [mm]")
    a.set_ylabel("$x_{out}$ [mm]")
    a.set_title("Motion hysteresis (cf. Fig. 4.22)")
    a = ax[2][0]
    a.plot(1e3 * r.x_in[cyc], 1e3 * (r["x_out"][cyc] - r.x_in[cyc]), lw=0.9)
    a.set_xlabel("$x_{in}$ [mm]")
    a.set_ylabel("$x_{out} - x_{in}$ [mm]")
    a.set_title(f"Lag: hysteresis {hyst[0]:.2f} mm (measured in the thesis: about 0.4 mm)")
    save(fig, "ch4_experiment_translation")

    record(
        "ch4_experiment_translation",
        "Ch. 4 translation experiment: capstan ratio",
        "§4.4.1, Table 4.3, Fig. 4.24",
        f"|ln(F_in/F_out)| ≈ μπ/2 = {mt:.3f} in both strokes (simulation and experiment agree); measured bias δ = −0.01",
        f"retraction {c['retract'][0]:+.4f} ({c['retract'][1]:+.2f} %), push-in {c['push'][0]:+.4f} "
        f"({c['push'][1]:+.2f} %); bias δ = {bias:+.4f}",
        "|ln| within 5 % of μπ/2 in both strokes",
        ok_ln,
        notes="ch4_experiment_translation.json: the 130 mm entry / 199 mm exit split and r_a = 2 mm are our choices "
        "(the thesis gives neither for the glass tube); the experiment's bias is a force-measurement offset, not modelled",
        data={"capstan": c, "bias": bias, "force_turning": force_turning(r, t_min), "wall_s": r.wall},
    )
    record(
        "ch4_experiment_translation:hysteresis",
        "Ch. 4 translation experiment: hysteresis",
        "§4.4.1, Fig. 4.22",
        "about 0.4 mm (measured)",
        f"largest branch gap {hyst[0]:.2f} mm, at x_in = 0 {hyst[1]:.2f} mm",
        "largest branch gap between 0.2 and 0.8 mm ('of the order of 0.4 mm')",
        ok_h,
        notes=f"x_out over the period 1.25–6.25 s; x_out from F_out (as measured) differs from the tip "
        f"displacement by {x_from_f_err:.1e} m at most",
        data={"backlash_mm": hyst, "x_from_F_out_max_error_m": x_from_f_err},
    )
    assert ok_ln, c
    assert ok_h, hyst


# --- long variants (run with --long) -------------------------------------------------------------
MUS_LONG = (0.0, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0)


@pytest.mark.long
def test_hysteresis_sweep_long(run):
    """Fig. 4.8 over a finer mu sweep and four periods: the backlash (largest branch gap, last period)
    strictly increases with mu over mu = 0, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0, and for every mu > 0 the loop
    is periodic (last two periods within 5 % or 0.05 mm of each other), so that the 2 s default runs
    are not reading a start-up transient. At mu = 0 there is no friction hysteresis: the width is the
    free tip vibration, lightly damped and not in step with the input, so it is recorded, not checked
    for periodicity."""
    runs = unloaded_runs(run, MUS_LONG, duration=4.0)
    last = {mu: backlash(r)[0] for mu, r in runs.items()}
    prev = {mu: backlash(r, (r.t >= 2.0 - 1e-9) & (r.t <= 3.0 + 1e-9))[0] for mu, r in runs.items()}
    widths = [last[mu] for mu in MUS_LONG]
    increasing = bool(np.all(np.diff(widths) > 0))
    periodic = all(abs(last[mu] - prev[mu]) <= max(0.05 * last[mu], 0.05) for mu in MUS_LONG if mu > 0)
    passed = increasing and periodic
    record(
        "ch4_hysteresis:sweep",
        "Ch. 4 translation, no load: hysteresis vs μ, sweep (long)",
        "§4.3.1, Fig. 4.8",
        "hysteresis increases with μ",
        "largest branch gap [mm], period 4 (period 3): "
        + ", ".join(f"μ={mu:g}: {last[mu]:.2f} ({prev[mu]:.2f})" for mu in MUS_LONG),
        "strictly increasing in μ; for μ > 0 periods 3 and 4 within 5 % (or 0.05 mm)",
        passed,
        notes="20 mm 1 Hz, 4 s; at μ = 0 the width is the free tip vibration (not periodic with the input)",
        data={"mu": list(MUS_LONG), "last": widths, "previous": [prev[mu] for mu in MUS_LONG]},
    )
    assert increasing, widths
    assert periodic, (last, prev)


@pytest.mark.long
def test_capstan_bending_1e_6_long(run):
    """Table 4.2, 1e-6 EI on the thesis mesh (about 3 minutes: the nearly bending-free wire makes the
    implicit integrator step small). Guards: the capstan still holds within 6 % per stroke; the row is
    marked as differing when its mean is outside the thesis' range. Redraws ch4_capstan.png with the
    1e-6 EI points added."""
    variants = capstan_variants(run, long=True)
    draw_capstan(variants)
    res = record_capstan_variants({("1e-6 EI", "thesis"): variants[("1e-6 EI", "thesis")], ("EI", "thesis"): variants[("EI", "thesis")]})
    assert res[("1e-6 EI", "thesis")][0], res[("1e-6 EI", "thesis")][1]


def entry_sweep_runs(run):
    """ch4_translation with the `entry_length` parameter. The FMU re-meshes a reshaped tube into equal
    elements with l/R <= 0.15 (for the 50 mm entry: 13 elements of 43.9 mm instead of the thesis' 12),
    so the 0.05 m point is run again with that mesh rather than taken from the thesis mesh."""
    return {e: run(LOADED, 2.0, entry_length=e) for e in (0.05, 0.1, 0.2, 0.5)}


@pytest.mark.long
def test_capstan_causes_sweep_long(run):
    """The causes of the thesis-geometry deviation, one parameter at a time (sub-row
    ch4_capstan:sweep). Guards: (clamp tilt) the mean deviation of the two strokes falls with every
    lengthening of the straight entry 0.05 -> 0.1 -> 0.2 -> 0.5 m; (clearance and penetration) a
    smaller clearance (r_a = 0.5 mm) and a ten times stiffer wall each lower it; (regularisation)
    c_v ten times larger changes the steady-window deviation by less than 0.1 percentage point."""
    sweep = entry_sweep_runs(run)
    base = run(LOADED, 2.0)
    variants = {
        "r_a = 0.5 mm": run(LOADED, 2.0, tube_inner_radius=0.5e-3),
        "k = 2e5 N/m²": run(LOADED, 2.0, wall_stiffness=2.0e5),
        "c_v = 1e4 s/m": run(LOADED, 2.0, c_v=1.0e4),
    }

    def mean2(c):
        return 0.5 * (c["retract"][1] + c["push"][1])

    cs = {e: capstan(r) for e, r in sweep.items()}
    cv = {k: capstan(r) for k, r in variants.items()}
    cb = capstan(base)
    entries = sorted(cs)
    ok_entry = all(mean2(cs[a]) > mean2(cs[b]) for a, b in zip(entries, entries[1:]))
    ok_clear = mean2(cv["r_a = 0.5 mm"]) < mean2(cb) and mean2(cv["k = 2e5 N/m²"]) < mean2(cb)
    ok_reg = all(abs(cv["c_v = 1e4 s/m"][s][1] - cb[s][1]) < 0.1 for s in ("retract", "push"))
    passed = ok_entry and ok_clear and ok_reg

    # ch4_capstan_long_entry.png gets the sweep as a second panel.
    r = run(LONG_ENTRY, 2.0)
    mt = r.mu * math.pi / 2
    fig, ax = figure(2, 1, figsize=(6.0, 7.2))
    a = ax[0][0]
    for rr, lab, col in ((base, "50 mm entry (thesis)", "0.6"), (r, "0.5 m entry", "C0")):
        ret, push = strokes(rr, T_MIN)
        ln = np.log(rr["F_in"] / rr["F_out"])
        a.plot(rr["F_out"][ret | push], ln[ret | push], ".", ms=1.5, color=col, label=lab)
    lo, hi = a.get_xlim()
    a.hlines([mt, -mt], lo, hi, colors="k", lw=0.9, label="±μθ")
    a.set_xlabel("$F_{out}$ [N]")
    a.set_ylabel("ln($F_{in}/F_{out}$)")
    a.set_title("Capstan ratio with a 0.5 m straight entry (cf. Fig. 4.13)")
    a.legend(loc="center right", markerscale=5)
    a = ax[1][0]
    a.plot(entries, [cs[e]["retract"][1] for e in entries], "o-", label="retraction")
    a.plot(entries, [cs[e]["push"][1] for e in entries], "s-", label="push-in")
    a.axhline(0.0, color="k", lw=0.5)
    a.set_xscale("log")
    a.set_xlabel("straight entry length [m] (FMU parameter entry_length, re-meshed)")
    a.set_ylabel("mean deviation [%]")
    a.set_title("Capstan deviation against the entry length: the clamp tilt")
    a.legend()
    save(fig, "ch4_capstan_long_entry")

    record(
        "ch4_capstan:sweep",
        "Ch. 4 capstan: entry length, clearance, wall stiffness, c_v (long)",
        "§4.3.1, Table 4.2 (the thesis gives no cause)",
        "deviation 1.7–5.6 % on the thesis geometry",
        "mean deviation retract/push [%]: "
        + ", ".join(f"entry {e:g} m {cs[e]['retract'][1]:+.2f}/{cs[e]['push'][1]:+.2f}" for e in entries)
        + f"; thesis scene {cb['retract'][1]:+.2f}/{cb['push'][1]:+.2f}, "
        + ", ".join(f"{k} {c['retract'][1]:+.2f}/{c['push'][1]:+.2f}" for k, c in cv.items()),
        "falls with the entry length, with less clearance and a stiffer wall; c_v ×10 changes < 0.1 pt",
        passed,
        notes="entry sweep through the entry_length parameter (the FMU re-meshes with l/R ≤ 0.15)",
        data={
            "entry": {str(e): cs[e] for e in entries},
            "variants": cv,
            "base": cb,
            "force_turning": {**{f"entry {e}": force_turning(sweep[e]) for e in entries}, **{k: force_turning(v) for k, v in variants.items()}},
            "wall_s": {**{f"entry {e}": sweep[e].wall for e in entries}, **{k: v.wall for k, v in variants.items()}},
        },
    )
    assert ok_entry, cs
    assert ok_clear, (cb, cv)
    assert ok_reg, (cb, cv)


@pytest.mark.long
def test_experiment_two_periods_long(run):
    """Section 4.4.1 over two full periods (1.25-11.25 s): the second period repeats the first
    (capstan means within 0.5 percentage point, hysteresis within 5 %), so the default single period
    is representative."""
    r = experiment_run(run, duration=11.25)
    p1 = (r.t >= 1.25 - 1e-9) & (r.t <= 6.25 + 1e-9)
    p2 = r.t >= 6.25 - 1e-9
    c1 = capstan(Run(r.r[p1], r.amplitude, r.frequency, r.mu, r.wall), t_min=0.0)
    c2 = capstan(Run(r.r[p2], r.amplitude, r.frequency, r.mu, r.wall), t_min=0.0)
    h1, h2 = backlash(r, p1)[0], backlash(r, p2)[0]
    ok_c = all(abs(c1[s][1] - c2[s][1]) < 0.5 for s in ("retract", "push"))
    ok_h = abs(h1 - h2) <= 0.05 * h1
    passed = ok_c and ok_h
    record(
        "ch4_experiment_translation:two_periods",
        "Ch. 4 translation experiment, two periods (long)",
        "§4.4.1, Figs. 4.22, 4.24",
        "|ln| ≈ 0.212; hysteresis about 0.4 mm",
        f"period 1/2: retraction {c1['retract'][1]:+.2f}/{c2['retract'][1]:+.2f} %, push-in "
        f"{c1['push'][1]:+.2f}/{c2['push'][1]:+.2f} %; hysteresis {h1:.3f}/{h2:.3f} mm",
        "period 2 repeats period 1 (capstan within 0.5 pt, hysteresis within 5 %)",
        passed,
        data={"period1": c1, "period2": c2, "hysteresis_mm": [h1, h2], "wall_s": r.wall},
    )
    assert ok_c, (c1, c2)
    assert ok_h, (h1, h2)
