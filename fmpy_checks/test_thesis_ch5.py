"""Thesis validation, chapter 5 (combined rotation + translation; cases 10 and 11 of docs/VALIDATION.md), through
the packed FMU.

Every run drives the FMU with fmpy (`thesis.simulate`): scene `ch5_combined.json` (Tables 5.1, 5.2: SS
wire of 0.8 mm, mu = 0.157, k_sp = 198.3 N/m at 12.5 mm, tip mass and inertia, 130 mm and 200 mm
straights), parameters as start values, x_in(t) and theta_in(t) as fmpy input signals sampled at the
1 ms communication step (the scene's own `inputs` block is not used by the FMU). SI inside; the plots
and the recorded strings use mm, mm/s, rad/s.

The ratio zeta (Eq. 5.11) is ln(F_in/F_out) of the combined motion divided by |ln(F_in/F_out)| of the
same translation without rotation. As in tests/engine_transmission.rs and notes section 4, the
denominator is measured, not mu*alpha: it comes from a translation-only run with the *same* x_in(t),
per stroke (mean |ln| over the stroke's steady part), so that the clamp tilt and bending effects of the
capstan cancel. The thesis divides by mu*alpha; that normalisation is reported beside ours. Sign: with
F_in tension positive, ln(F_in/F_out) > 0 while retracting and < 0 while pushing, so zeta is positive
while retracting; Eq. 5.14 becomes zeta = -sign(v_a) / sqrt(1 + (v_c/v_a)^2), v_c = theta_dot * d_w / 2.

Case 10 (section 5.3.1, Figs. 5.9-5.11): v_a = 5 mm/s reversing every 1 s (pushing first),
theta_in = A cos(2 pi f (t - 1.75)) - A from t = 1.75 s (Eq. 5.15), f = 1 Hz, 6 s; the last cycle
(4-6 s) is analysed. Default: A = 0, pi, 3 pi (and 3 pi with tip_Jx = 0, which separates the tip
attachment's torsional dynamics from the quasi-static Eq. 5.14); long: all five (0, 0.5 pi, pi,
2 pi, 3 pi), each also with tip_Jx = 0.

Case 11 (section 5.3.2, Tables 5.3, 5.4): the experiments, which the thesis did not simulate.
Their speeds (0.25-1 mm/s) are 5-20 times slower than the thesis' own simulation (5 mm/s). At those
speeds the Table 5.1 regularisation c_v = 2e3 s/m is far from Coulomb (c_v v_a = 0.5 at 0.25 mm/s:
tanh = 0.46) and the engine needs 5-60 s of wall time per simulated second (rejected steps in the
slowly sliding, rotating contacts; see the chapter's section). So every row is simulated *time-scaled*:
translation and rotation speeds multiplied by k (the stroke and rotation periods divided by k) with
k = 5 mm/s / v_in for Table 5.3 and k = 0.5 Hz / f for Table 5.4. Scaling keeps v_c/v_a (hence
Eq. 5.14) and the 5 mm stroke of every experiment, and puts c_v v_a at 2.5-10 (the thesis' own
simulation: 10); it changes only inertial effects. Those matter for a sinusoidal rotation: the tip
attachment's J_x on the wire's torsional stiffness GJ/L is a 2.7 Hz mode, so Table 5.4 is scaled to
0.5 Hz, not to case 10's 1 Hz (where the tip's rotation overshoots the input's by 40-55 %). The long
variant `real_speed` checks the scaling by running rows at the real speeds.

Table 5.3 (constant omega): the rotation speed ramps up smoothly (raised cosine in velocity) during
the first push stroke, because a velocity step leaves the tip inertia's torsional mode (2.7 Hz)
ringing undamped between 0 and 2 omega; zeta is read in the next retraction and push strokes. The
rotation is not reversed within a stroke (the experiments reverse it every 5 or 10 s; the thesis blames
those reversals for its rms). Table 5.4 (sinusoidal): Eq. 5.15 from t = 0 with the experiment's
stroke and period; |zeta| of each stroke is fitted with the Fourier series of Eq. 5.20 (n = 2 for
f = 0.1 Hz, n = 3 for f = 0.2 Hz, as the thesis), min, max, delta zeta = max - min and the lag of the
fit's maxima behind the analytic ones, delta t / T (negative: the response lags).

Default wall time about 60-110 s on the shared 2-core machine (budget 150 s); the `long` variants
(about 7 minutes for the whole file) run with `--long`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pytest

from thesis import figure, record, save, simulate

SCENE = "ch5_combined.json"
STEP = 1e-3  # communication step [s]; 2 and 5 ms steps were slower (kinked inputs, rejected steps)
R_O = 0.4e-3  # wire radius d_w / 2 [m]
MU = 0.157
ALPHA = math.pi / 2
MU_ALPHA = MU * ALPHA
C_V = 2.0e3  # Table 5.1 [s/m]
V_A = 5e-3  # case 10 axial speed and the speed every time-scaled experiment row runs at [m/s]
F_ROT = 1.0  # case 10 rotation frequency [Hz]
T_ROT0 = 1.75  # case 10 rotation start [s]
AMPLITUDES = (0.0, 0.5 * math.pi, math.pi, 2 * math.pi, 3 * math.pi)
AMPLITUDES_DEFAULT = (0.0, math.pi, 3 * math.pi)
SETTLE_MIN = 0.3  # [s] excluded after a translation reversal (axial ringing of the tip mass)
TAKE_UP = 0.25e-3  # [m] of input travel excluded after a reversal (backlash take-up)
FIT_SKIP = 0.1  # fraction of a stroke left out of the Fourier fit after its reversal

# Table 5.3: v_in [mm/s], omega_in [rad/s], analytic cos(phi), measured mean, measured rms.
TABLE_5_3 = [
    (0.25, 0.0, 1.0, 1.0, 0.15),
    (0.25, math.pi / 3, 0.51, 0.71, 0.24),
    (0.25, math.pi / 2, 0.37, 0.51, 0.24),
    (0.5, 0.0, 1.0, 1.0, 0.14),
    (0.5, math.pi / 2, 0.62, 0.48, 0.13),
    (0.5, math.pi, 0.37, 0.36, 0.14),
    (1.0, 0.0, 1.0, 1.0, 0.11),
    (1.0, math.pi / 2, 0.85, 0.95, 0.20),
    (1.0, math.pi, 0.62, 0.70, 0.18),
]

# Table 5.4, as we reconstruct it from the garbled table of the text we have (14 experimental rows
# for 12 analytic ones; the grouping below is the one that reproduces every percentage the text
# quotes: 78/75 %, 63/63 %, 95/85 %, 73/67 %). Per row: v_in [mm/s], A [rad], f [Hz], translation
# stroke [s], harmonics n of Eq. 5.20, analytic min, and per direction the measured
# (max, min, delta zeta, delta t / T) of each recorded cycle.
TABLE_5_4 = [
    dict(v=0.25, A=2 * math.pi, f=0.1, stroke=20.0, n=2, an_min=0.16,
         exp={"forward": [(0.99, 0.21, 0.78, -0.04)], "reverse": [(0.90, 0.15, 0.75, -0.05)]}),
    dict(v=0.5, A=2 * math.pi, f=0.1, stroke=10.0, n=2, an_min=0.30,
         exp={"forward": [(1.04, 0.44, 0.60, -0.05), (1.08, 0.42, 0.66, -0.05)],
              "reverse": [(0.99, 0.35, 0.64, -0.06), (0.98, 0.36, 0.62, -0.06)]}),
    dict(v=0.5, A=3 * math.pi, f=0.2, stroke=10.0, n=3, an_min=0.11,
         exp={"forward": [(1.14, 0.19, 0.95, -0.04), (1.14, 0.20, 0.94, -0.04)],
              "reverse": [(0.99, 0.15, 0.84, -0.05), (0.99, 0.14, 0.85, -0.05)]}),
    dict(v=1.0, A=3 * math.pi, f=0.2, stroke=5.0, n=3, an_min=0.21,
         exp={"forward": [(1.03, 0.32, 0.71, -0.03), (1.09, 0.33, 0.76, -0.03)],
              "reverse": [(0.94, 0.26, 0.68, -0.05), (0.94, 0.27, 0.67, -0.05)]}),
]
TABLE_5_4_DEFAULT = (1, 3)  # the rows whose time-scaled run is at 2.5 mm/s (one shared reference run)
F_SCALED = 0.5  # [Hz] rotation frequency of the time-scaled Table 5.4 runs


# --- inputs ----------------------------------------------------------------------------------------
def triangle(v: float, stroke: float):
    """x_in of the experiments and of Fig. 5.3: constant speed v, pushing first, reversing every
    `stroke` seconds (a triangle between 0 and v * stroke)."""

    def x(t):
        ph = np.mod(t, 2.0 * stroke)
        return v * np.where(ph < stroke, ph, 2.0 * stroke - ph)

    return x


def axial_speed(t, v: float, stroke: float):
    """Signed input speed of `triangle` (+ pushing)."""
    return np.where(np.mod(t, 2.0 * stroke) < stroke, v, -v)


def eq_5_15(A: float, f: float, t0: float = 0.0):
    """theta_in = A cos(2 pi f (t - t0)) - A for t >= t0, 0 before (Eq. 5.15)."""
    w = 2.0 * math.pi * f
    return lambda t: np.where(t >= t0, A * np.cos(w * (t - t0)) - A, 0.0)


def eq_5_16(t, A: float, f: float, t0: float = 0.0):
    """theta_dot_in of Eq. 5.15 (Eq. 5.16)."""
    w = 2.0 * math.pi * f
    return np.where(t >= t0, -w * A * np.sin(w * (t - t0)), 0.0)


def ramped_rotation(omega: float, t_ramp: float):
    """Constant rotation speed omega reached smoothly over t_ramp: theta_dot = omega (u - sin(2 pi u) /
    (2 pi)), u = t / t_ramp, whose acceleration omega (1 - cos(2 pi u)) / t_ramp is zero at both ends;
    theta_dot = omega after t_ramp. Returns theta_in(t)."""

    def th(t):
        u = np.clip(t / t_ramp, 0.0, 1.0)
        ramp = omega * t_ramp * (u**2 / 2.0 + (np.cos(2.0 * math.pi * u) - 1.0) / (4.0 * math.pi**2))
        return np.where(t < t_ramp, ramp, omega * t_ramp / 2.0 + omega * (t - t_ramp))

    return th


def zeta_eq_5_14(v_a, v_c):
    """Eq. 5.14 with our sign (+ retracting): -sign(v_a) / sqrt(1 + (v_c / v_a)^2)."""
    return -np.sign(v_a) / np.sqrt(1.0 + (np.asarray(v_c) / v_a) ** 2)


# --- runs ------------------------------------------------------------------------------------------
@dataclass
class Run:
    """One FMU run with the wall time it took."""

    r: np.ndarray
    wall: float

    @property
    def t(self):
        return self.r["time"]

    @property
    def ln(self):
        f_in, f_out = self.r["F_in"], self.r["F_out"]
        assert np.all(f_in > 0.0) and np.all(f_out > 0.0), "the wire must stay in tension (Eq. 5.11 needs ln)"
        return np.log(f_in / f_out)

    def __getitem__(self, name):
        return self.r[name]


_CACHE: dict = {}
_RESULTS: dict = {}  # what each test measured, for the figures drawn from several tests


@pytest.fixture(scope="module")
def run(unzipdir):
    """run(key, duration, x_in, theta_in=None, **start_values) -> Run, simulated once per session."""

    def _run(key, duration, x_in, theta_in=None, **sv):
        k = (unzipdir, key, duration, tuple(sorted(sv.items())))
        if k not in _CACHE:
            t0 = time.perf_counter()
            r = simulate(unzipdir, SCENE, duration, STEP, x_in=x_in, theta_in=theta_in, start_values=sv)
            _CACHE[k] = Run(r, time.perf_counter() - t0)
            print(f"{SCENE} {key} {duration} s {sv}: {_CACHE[k].wall:.1f} s wall")
        return _CACHE[k]

    return _run


def translation_run(run, v: float, stroke: float, duration: float, **sv) -> Run:
    return run(("translation", v, stroke), duration, triangle(v, stroke), None, **sv)


def case10_run(run, A: float, **sv) -> Run:
    """Case 10 with amplitude A (A = 0: the translation-only reference); `sv` overrides parameters
    (tip_Jx = 0 for the run without the attachment's torsional inertia)."""
    if A == 0.0 and not sv:
        return translation_run(run, V_A, 1.0, 6.0)
    return run(("case10", A), 6.0, triangle(V_A, 1.0), eq_5_15(A, F_ROT, T_ROT0), **sv)


# --- measures --------------------------------------------------------------------------------------
def settle(v: float) -> float:
    """Time excluded after a reversal: the axial ringing, or the backlash take-up at low speed."""
    return max(SETTLE_MIN, TAKE_UP / v)


def window(t, a: float, b: float):
    return (t >= a - 1e-9) & (t <= b + 1e-9)


def stroke_reference(ref: Run, v: float, stroke: float, k: int) -> float:
    """|ln(F_in/F_out)| of the translation-only run over the steady part of stroke k."""
    m = window(ref.t, k * stroke + settle(v), (k + 1) * stroke)
    return float(np.abs(ref.ln[m]).mean())


def zeta_series(comb: Run, ref: Run, v: float, stroke: float):
    """zeta(t) = ln_comb(t) / D_k, D_k = stroke_reference of the stroke containing t."""
    t = comb.t
    k = np.minimum(np.floor(t / stroke + 1e-9).astype(int), int(round(t[-1] / stroke)) - 1)
    d = np.array([stroke_reference(ref, v, stroke, i) for i in range(int(k.max()) + 1)])
    return comb.ln / d[k]


def case10_measures(comb: Run, ref: Run, A: float):
    """Per stroke of the last cycle (push 4-5 s, retract 5-6 s): the minimum |zeta| around the
    mid-stroke peak of v_c (t_s + 0.3 .. t_s + 0.7) against Eq. 5.14's with the input's rotation rate
    and with the tip's (omega_out, which the attachment's torsional inertia makes overshoot the
    input), the peak tip rate over the input's, the mean |zeta| of the steady
    part against the analytic mean, the lag of the response (the shift of Eq. 5.14's curve that fits
    best, within +-0.1 s) and the RMS difference with and without that shift; the same minimum with
    the thesis' normalisation mu*alpha."""
    t = comb.t
    z = zeta_series(comb, ref, V_A, 1.0)
    v_a = axial_speed(t, V_A, 1.0)
    out = {}
    for name, ts in (("push", 4.0), ("retract", 5.0)):
        mid = window(t, ts + 0.3, ts + 0.7)
        steady = window(t, ts + 0.1, ts + 1.0 - 1e-3)
        za = np.abs(zeta_eq_5_14(v_a, eq_5_16(t, A, F_ROT, T_ROT0) * R_O))
        shifts = np.arange(-0.1, 0.1001, 0.002)
        rms = []
        for s in shifts:
            zs = np.abs(zeta_eq_5_14(v_a[steady], eq_5_16(t[steady] - s, A, F_ROT, T_ROT0) * R_O))
            rms.append(float(np.sqrt(np.mean((np.abs(z[steady]) - zs) ** 2))))
        ib = int(np.argmin(rms))
        z_tip = np.abs(zeta_eq_5_14(v_a, comb["omega_out"] * R_O))
        out[name] = {
            "zeta_min": float(np.abs(z[mid]).min()),
            "zeta_min_eq_5_14": float(za[mid].min()),
            "zeta_min_eq_5_14_tip_rate": float(z_tip[mid].min()),
            "tip_rate_peak_over_input": float(np.abs(comb["omega_out"][mid]).max() / (2.0 * math.pi * F_ROT * A)),
            "zeta_min_mu_alpha": float(np.abs(comb.ln[mid]).min() / MU_ALPHA),
            "zeta_mean": float(np.abs(z[steady]).mean()),
            "zeta_mean_eq_5_14": float(za[steady].mean()),
            "lag_s": float(shifts[ib]),
            "rms_shifted": rms[ib],
            "rms_unshifted": rms[int(np.argmin(np.abs(shifts)))],
            "ln_over_mu_alpha_mean": float(np.abs(comb.ln[steady]).mean() / MU_ALPHA),
        }
    return out


def fourier_fit(t, y, f: float, n: int):
    """Least-squares fit of Eq. 5.20, a0 + sum_i a_i cos(i w t) + b_i sin(i w t), i = 1..n, w = 2 pi f
    (the thesis writes cos(n w t), evidently meaning i). Returns a callable."""
    w = 2.0 * math.pi * f

    def basis(tt):
        cols = [np.ones_like(tt)]
        for i in range(1, n + 1):
            cols += [np.cos(i * w * tt), np.sin(i * w * tt)]
        return np.column_stack(cols)

    c, *_ = np.linalg.lstsq(basis(t), y, rcond=None)
    return lambda tt: basis(np.asarray(tt, dtype=float)) @ c


def stroke_fit(t, zabs, za, ts: float, stroke: float, f: float, n: int):
    """The thesis' Table 5.4 reading of one stroke [ts, ts + stroke]: Fourier fits (Eq. 5.20) of the
    simulated |zeta| and, with the same basis and samples, of the analytic |zeta|; their max, min and
    delta zeta, the raw analytic min, and the lag delta t / T: for every interior maximum of the
    analytic |zeta| (v_c = 0), the time of the analytic maximum minus that of the fit's maximum within
    a quarter period of it (negative: the response lags), averaged."""
    a, b = ts + FIT_SKIP * stroke, ts + stroke
    m = window(t, a, b - 1e-3)
    fs, fa = fourier_fit(t[m], zabs[m], f, n), fourier_fit(t[m], za[m], f, n)
    g = np.linspace(a, b, 4001)
    ys, ya = fs(g), fa(g)
    T = 1.0 / f
    lags = []
    for j in range(1, int(round(2 * (b - ts) * f)) + 1):
        tm = ts + j * T / 2.0
        if not (a + 0.05 * T < tm < b - 0.05 * T):
            continue
        near = np.abs(g - tm) <= T / 4.0
        lags.append((tm - g[near][int(np.argmax(ys[near]))]) / T)
    return {
        "fit_max": float(ys.max()),
        "fit_min": float(ys.min()),
        "delta_zeta": float(ys.max() - ys.min()),
        "an_fit_min": float(ya.min()),
        "an_fit_delta": float(ya.max() - ya.min()),
        "an_min": float(za[m].min()),
        "lag_T": float(np.mean(lags)) if lags else float("nan"),
        "raw_min": float(zabs[m].min()),
    }


def table_5_4_measures(comb: Run, ref: Run, v: float, A: float, f: float, stroke: float, n: int,
                       c_v: float = C_V, regularised: bool = False):
    """stroke_fit of every stroke of a Table 5.4 run (v, A, f, stroke: the simulated ones, i.e.
    scaled). With `regularised`, the analytic |zeta| includes the regularisation of Eq. 4.17:
    cos(phi) tanh(c_v v_t) / tanh(c_v v_a), v_t = sqrt(v_a^2 + v_c^2) (same reading)."""
    t = comb.t
    zabs = np.abs(zeta_series(comb, ref, v, stroke))
    vc = np.abs(eq_5_16(t, A, f)) * R_O
    za = 1.0 / np.sqrt(1.0 + (vc / v) ** 2)
    if regularised:
        za = za * np.tanh(c_v * np.hypot(v, vc)) / np.tanh(c_v * v)
    out = {}
    for k in range(int(round(t[-1] / stroke))):
        out[f"{'forward' if k % 2 == 0 else 'reverse'} {k // 2 + 1}"] = stroke_fit(t, zabs, za, k * stroke, stroke, f, n)
    return out, zabs, za


def table_5_3_scaled(run, v_in: float, omega: float):
    """The time-scaled Table 5.3 run of a row (v_in, omega) [m/s, rad/s]: k = V_A / v_in, so 5 mm/s and
    k omega, 1 s strokes; the rotation ramps up over the first push stroke. Rows with the same
    v_c / v_a are the same run. Returns (run, ratio v_c / v_a)."""
    ratio = omega * R_O / v_in
    w = ratio * V_A / R_O
    key = ("table_5_3", round(ratio, 6))
    return run(key, 3.0, triangle(V_A, 1.0), ramped_rotation(w, 1.0)), ratio


def table_5_3_zeta(comb: Run, ref: Run, v: float, windows):
    """zeta per window (name, a, b): mean ln_comb / |mean ln_trans| (the engine test's method), and
    the rms of zeta(t) = ln_comb(t) / |mean ln_trans| about it."""
    out = {}
    for name, a, b in windows:
        m = window(comb.t, a, b)
        d = abs(float(ref.ln[window(ref.t, a, b)].mean()))
        z = comb.ln[m] / d
        out[name] = (float(z.mean()), float(z.std()))
    return out


def reg_factor(v_a: float, v_c: float, c_v: float = C_V) -> float:
    """tanh(c_v v_t) / tanh(c_v v_a): how much the regularised friction of Eq. 4.17 raises zeta above
    cos(phi) in quasi-static sliding (1 when both are saturated)."""
    return math.tanh(c_v * math.hypot(v_a, v_c)) / math.tanh(c_v * v_a)


# --- case 10: zeta against the amplitude (Figs. 5.9-5.11) -------------------------------------------
def draw_case10(runs, runs_j0, ref, measures, a_fig):
    """Fig. 5.9 (forces), Fig. 5.10 (zeta(t) with Eq. 5.14 dashed) for A = a_fig, Fig. 5.11 (|zeta|
    against x_in over 4-6 s for every amplitude; thin grey: the same without the tip's J_x)."""
    fig, ax = figure(3, 1, figsize=(6.4, 10.0))
    t = ref.t
    a = ax[0][0]
    comb = runs[a_fig]
    a.plot(t, ref["F_in"], color="0.55", lw=0.8, label="$F_{in}$, no rotation")
    a.plot(t, ref["F_out"], color="0.55", lw=0.8, ls="--", label="$F_{out}$, no rotation")
    a.plot(t, comb["F_in"], color="C0", lw=0.8, label=f"$F_{{in}}$, A = {a_fig / math.pi:g}π")
    a.plot(t, comb["F_out"], color="C1", lw=0.8, ls="--", label=f"$F_{{out}}$, A = {a_fig / math.pi:g}π")
    a.set_xlabel("t [s]")
    a.set_ylabel("force [N]")
    a.set_title("Input and output force (cf. thesis Fig. 5.9)")
    a.legend(loc="upper right", ncol=2, fontsize=7)
    a = ax[1][0]
    z0 = ref.ln / MU_ALPHA
    z = zeta_series(comb, ref, V_A, 1.0)
    za = zeta_eq_5_14(axial_speed(t, V_A, 1.0), eq_5_16(t, a_fig, F_ROT, T_ROT0) * R_O)
    a.plot(t, z0, color="0.55", lw=0.8, label="no rotation (ln / μα)")
    a.plot(t, z, color="C0", lw=0.8, label=f"A = {a_fig / math.pi:g}π")
    a.plot(t, za, "k--", lw=0.9, label="Eq. 5.14")
    a.set_ylim(-1.3, 1.3)
    a.set_xlabel("t [s]")
    a.set_ylabel("ζ (+ retracting)")
    a.set_title("ζ with and without rotation, f = 1 Hz from t = 1.75 s (cf. Fig. 5.10)")
    a.legend(loc="lower left", ncol=3, fontsize=7)
    a = ax[2][0]
    m = t >= 4.0 - 1e-9
    x_in = 1e3 * triangle(V_A, 1.0)(t)
    for i, (A, r) in enumerate(sorted(runs.items())):
        zz = np.abs(r.ln / MU_ALPHA) if A == 0.0 else np.abs(zeta_series(r, ref, V_A, 1.0))
        a.plot(x_in[m], zz[m], lw=0.8, color=f"C{i}", label=f"A = {A / math.pi:g}π" if A > 0 else "A = 0 (ln / μα)")
        if A > 0:
            mm = measures[A]
            a.axhline(mm["push"]["zeta_min_eq_5_14"], color=f"C{i}", lw=0.6, ls=":")
        if A in runs_j0:
            zj = np.abs(zeta_series(runs_j0[A], ref, V_A, 1.0))
            a.plot(x_in[m], zj[m], lw=0.5, color="0.5", label="same A, tip $J_x$ = 0" if A == max(runs_j0) else None)
    a.set_ylim(0.0, 1.3)
    a.set_xlabel("$x_{in}$ [mm] (4 ≤ t ≤ 6 s)")
    a.set_ylabel("|ζ|")
    a.set_title("|ζ| for several amplitudes, dotted: minimum of Eq. 5.14 (cf. Fig. 5.11)")
    a.legend(loc="upper right", ncol=3, fontsize=6)
    save(fig, "ch5_zeta_amplitude")


def check_case10(run, amplitudes, no_jx, case, title_suffix="", a_fig=3 * math.pi):
    """Runs case 10 for `amplitudes` with the Table 5.2 attachment, and for `no_jx` without its
    torsional inertia (tip_Jx = 0); records the row `case` and returns the failures."""
    ref = case10_run(run, 0.0)
    runs = {A: case10_run(run, A) for A in amplitudes}
    runs_j0 = {A: case10_run(run, A, tip_Jx=0.0) for A in no_jx}
    meas = {A: case10_measures(runs[A], ref, A) for A in amplitudes if A > 0}
    meas_j0 = {A: case10_measures(runs_j0[A], ref, A) for A in no_jx}
    # A = 0: the thesis' normalisation (our own denominator would make zeta = 1 by construction).
    m_push, m_ret = window(ref.t, 4.1, 5.0 - 1e-3), window(ref.t, 5.1, 6.0 - 1e-3)
    zeta0 = (float(np.abs(ref.ln[m_push]).mean() / MU_ALPHA), float(np.abs(ref.ln[m_ret]).mean() / MU_ALPHA))
    failures = []
    if not all(0.9 <= z <= 1.1 for z in zeta0):
        failures.append(f"A = 0: |ln|/(mu alpha) push/retract {zeta0} outside 1 +- 0.1")
    pos = [A for A in sorted(amplitudes) if A > 0]
    for A in pos:
        for s in ("push", "retract"):
            m = meas[A][s]
            if not (m["zeta_min_eq_5_14_tip_rate"] - 0.03 <= m["zeta_min"] <= m["zeta_min_eq_5_14"] + 0.03):
                failures.append(f"A = {A / math.pi:g} pi {s}: zeta_min {m['zeta_min']:.3f} outside [Eq. 5.14 at the tip "
                                f"rate {m['zeta_min_eq_5_14_tip_rate']:.3f}, at the input rate {m['zeta_min_eq_5_14']:.3f}] +- 0.03")
    for A in no_jx:
        for s in ("push", "retract"):
            m = meas_j0[A][s]
            if abs(m["zeta_min"] - m["zeta_min_eq_5_14"]) > 0.05:
                failures.append(f"A = {A / math.pi:g} pi, tip_Jx = 0, {s}: zeta_min {m['zeta_min']:.3f} vs Eq. 5.14 {m['zeta_min_eq_5_14']:.3f}")
    for s in ("push", "retract"):
        mins = [meas[A][s]["zeta_min"] for A in pos]
        if not all(x > y for x, y in zip(mins, mins[1:])):
            failures.append(f"{s}: zeta_min not decreasing with A: {mins}")
    if 3 * math.pi in meas and not all(meas[3 * math.pi][s]["zeta_min"] <= 0.25 for s in ("push", "retract")):
        failures.append("A = 3 pi: zeta does not fall to 0.2 (<= 0.25)")
    # The thesis calls its simulated minimum "in agreement with the analytical result"; ours is not,
    # by more than 0.03, with the Table 5.2 attachment (see the chapter's section).
    differs = any(abs(meas[A][s]["zeta_min"] - meas[A][s]["zeta_min_eq_5_14"]) > 0.03 for A in pos for s in ("push", "retract"))
    draw_case10(runs, runs_j0, ref, meas, a_fig if a_fig in runs else max(runs))

    def fmt(A, mm, tag=""):
        return (f"A={A / math.pi:g}π{tag}: min {mm['push']['zeta_min']:.3f}/{mm['retract']['zeta_min']:.3f} "
                f"(Eq. 5.14 {mm['push']['zeta_min_eq_5_14']:.3f}, at the tip rate "
                f"{mm['push']['zeta_min_eq_5_14_tip_rate']:.3f}/{mm['retract']['zeta_min_eq_5_14_tip_rate']:.3f})")

    red = {A: 100.0 * (1.0 - 0.5 * (meas[A]["push"]["zeta_min"] + meas[A]["retract"]["zeta_min"])) for A in pos}
    record(
        case,
        "Ch. 5 combined motion: ζ against the rotation amplitude" + title_suffix,
        "§5.3.1, Eqs. 5.11, 5.14, 5.15, Figs. 5.9–5.11",
        "ζ follows Eq. 5.14; at A = 3π it falls from 1.0 to 0.2 (80 % reduction), 'in agreement with the "
        "analytical result'; ζ stays 1.0 for A = 0",
        f"A=0: |ln|/μα {zeta0[0]:.3f}/{zeta0[1]:.3f}; " + "; ".join(fmt(A, meas[A]) for A in pos)
        + (f"; reduction at 3π {red[3 * math.pi]:.0f} %" if 3 * math.pi in red else "")
        + "; " + "; ".join(fmt(A, meas_j0[A], ", J_x=0") for A in no_jx),
        "A = 0: |ln|/μα within 1 ± 0.1; each A > 0 and stroke: min ζ between Eq. 5.14 at the tip's and at the "
        "input's rotation rate (± 0.03), decreasing in A, ≤ 0.25 at 3π; with tip_Jx = 0 within 0.05 of Eq. 5.14",
        not failures,
        notes="push/retract strokes 4–5 s / 5–6 s, values push/retract; ζ = ln/|ln| of the A = 0 run (per stroke); "
        "min ζ over t_s + 0.3…0.7 s (the v_c peak); differs: the tip attachment's torsional inertia (2.7 Hz "
        "mode) makes the wire rotate faster than the input, so ζ dips below Eq. 5.14",
        data={
            "amplitudes_rad": list(amplitudes),
            "zeta0_mu_alpha_push_retract": zeta0,
            "measures": {f"{A / math.pi:g}pi": meas[A] for A in pos},
            "measures_tip_Jx_0": {f"{A / math.pi:g}pi": meas_j0[A] for A in no_jx},
            "reduction_percent": {f"{A / math.pi:g}pi": red[A] for A in pos},
            "wall_s": {f"{A / math.pi:g}pi": (runs[A].wall if A > 0 else ref.wall) for A in amplitudes},
            "wall_s_tip_Jx_0": {f"{A / math.pi:g}pi": runs_j0[A].wall for A in no_jx},
        },
        differs=differs,
    )
    return failures, meas


def test_zeta_against_amplitude(run):
    """Case 10, default amplitudes A = 0, pi, 3 pi, and 3 pi without the attachment's torsional
    inertia. Guards: without rotation |ln(F_in/F_out)|/(mu alpha) stays within 1 +- 0.1 (the thesis:
    zeta stays 1.0). With rotation, in every stroke of the last cycle, zeta's minimum at the v_c peak
    lies between Eq. 5.14 evaluated with the tip's rotation rate (which overshoots the input's: the
    tip inertia J_x on the wire's torsional stiffness is a 2.7 Hz mode) and with the input's, within
    0.03; it decreases with A and at A = 3 pi is at most 0.25 (the thesis: 0.2, an 80 % reduction).
    With tip_Jx = 0 the minimum is within 0.05 of Eq. 5.14's (the quasi-static claim itself). The row
    is marked as differing when a minimum with the Table 5.2 attachment is more than 0.03 off
    Eq. 5.14's, which the thesis calls agreement."""
    failures, _ = check_case10(run, AMPLITUDES_DEFAULT, (3 * math.pi,), "ch5_zeta_amplitude")
    assert not failures, failures


@pytest.mark.long
def test_zeta_against_amplitude_all_long(run):
    """Case 10 with all five amplitudes of Fig. 5.11 (0, 0.5 pi, pi, 2 pi, 3 pi), each also with
    tip_Jx = 0; the same guards; Figs. 5.9 and 5.10 redrawn for A = 2 pi as in the thesis."""
    failures, _ = check_case10(run, AMPLITUDES, AMPLITUDES[1:], "ch5_zeta_amplitude:all", " (all five, long)",
                               a_fig=2 * math.pi)
    assert not failures, failures


# --- case 11: the experiments (Tables 5.3, 5.4) ----------------------------------------------------
def draw_experiments():
    """Panel 1: Table 5.3, zeta against v_c / v_a (Eq. 5.14, time-scaled simulation, measured with
    its rms). Panel 2: |zeta| of the Table 5.4 rows simulated so far against x_in, fitted (Eq. 5.20)
    and analytic (cf. Figs. 5.14, 5.16, 5.18, 5.20). Panel 3: delta zeta per row and direction."""
    fig, ax = figure(3, 1, figsize=(6.4, 11.0))
    a = ax[0][0]
    rr = np.linspace(0.0, 3.0, 301)
    a.plot(rr, 1.0 / np.sqrt(1.0 + rr**2), "k--", lw=0.9, label="Eq. 5.14, cos φ")
    t53 = _RESULTS.get("table_5_3")
    if t53:
        for i, row in enumerate(t53["rows"]):
            lab = i == 0
            a.plot(row["ratio"], row["sim"]["retract"][0], "o", color="C0", ms=5, label="simulated, retraction" if lab else None)
            a.plot(row["ratio"], -row["sim"]["push"][0], "s", mfc="none", color="C0", ms=6, label="simulated, push-in (−ζ)" if lab else None)
            a.errorbar(row["ratio"] + 0.03, row["measured"], yerr=row["rms"], fmt="^", color="C3", ms=5, capsize=2,
                       label="measured (thesis), ± rms" if lab else None)
            if row["omega"] > 0:
                a.annotate(f"{row['v_in']:g} mm/s", (row["ratio"] + 0.06, row["measured"]), fontsize=6, color="C3")
        for rt in t53.get("real_speed", []):
            a.plot(rt["ratio"], rt["zeta"], "D", color="C2", ms=5, label=f"real speed, c_v = {C_V:g}: {rt['v_in']:g} mm/s")
    a.set_xlabel("$v_c/v_a$")
    a.set_ylabel("ζ")
    a.set_ylim(0.0, 1.15)
    a.set_title("Constant translation with constant rotation (cf. Table 5.3, Fig. 5.12)")
    a.legend(loc="upper right", fontsize=7)
    a = ax[1][0]
    a2 = ax[2][0]
    t54 = _RESULTS.get("table_5_4", {})
    labels, width = [], 0.2
    for j, (i, res) in enumerate(sorted(t54.items())):
        row = TABLE_5_4[i]
        t, zabs, za, stroke, fits = res["t"], res["zabs"], res["za"], res["stroke"], res["fits"]
        x_in = 1e3 * triangle(res["v"], stroke)(t)
        fw = window(t, FIT_SKIP * stroke, stroke - 1e-3)
        a.plot(x_in[fw], zabs[fw] + j, lw=0.6, color=f"C{j}",
               label=f"{row['v']:g} mm/s, {row['A'] / math.pi:g}π, {row['f']:g} Hz (+{j})")
        a.plot(x_in[fw], za[fw] + j, "k--", lw=0.6)
        fit = fourier_fit(t[fw], zabs[fw], res["f"], row["n"])
        a.plot(x_in[fw], fit(t[fw]) + j, color="k", lw=1.0)
        for d_i, d in enumerate(("forward", "reverse")):
            sim = fits[f"{d} 1"]
            meas = np.mean([e[2] for e in row["exp"][d]])
            x = len(labels)
            a2.bar(x - width, 1.0 - row["an_min"], width, color="0.7", label="analytic 1 − min" if x == 0 else None)
            a2.bar(x, sim["delta_zeta"], width, color="C0", label="simulated (fit)" if x == 0 else None)
            a2.bar(x + width, meas, width, color="C3", label="measured (thesis, fit)" if x == 0 else None)
            labels.append(f"{row['v']:g}/{row['A'] / math.pi:g}π/{row['f']:g}\n{d[0].upper()}")
    a.set_xlabel("$x_{in}$ [mm] (first push-in stroke; time-scaled run)")
    a.set_ylabel("|ζ| (offset per row)")
    a.set_title("Sinusoidal rotation: |ζ|, its Eq. 5.20 fit (black), Eq. 5.14 (dashed)")
    if t54:
        a.legend(loc="upper right", fontsize=6)
    a2.set_xticks(range(len(labels)))
    a2.set_xticklabels(labels, fontsize=6)
    a2.set_ylabel("Δζ = max − min")
    a2.set_title("Reduction of ζ per stroke (cf. Table 5.4); v_in [mm/s] / A / f [Hz], F/R")
    if t54:
        a2.legend(loc="upper left", fontsize=7, ncol=3)
    save(fig, "ch5_experiments")


def test_table_5_3_constant_rotation(run):
    """Case 11, Table 5.3: every row simulated time-scaled (5 mm/s, k omega; the four distinct
    velocity ratios cover the six rows with rotation; the three omega = 0 rows are zeta = 1 by
    definition). Guards: in the steady retraction (1.3-2 s) and push (2.3-3 s) strokes, zeta is within
    0.05 of +cos(phi) and -cos(phi) (Eq. 5.14 with its sign), and |zeta| decreases with v_c / v_a. The
    row is marked as differing from the thesis when a simulated |zeta| is more than 0.05 from the
    measured mean (the data say which of those are also beyond the measured rms)."""
    ref = translation_run(run, V_A, 1.0, 6.0)
    windows = (("retract", 1.0 + SETTLE_MIN, 2.0), ("push", 2.0 + SETTLE_MIN, 3.0))
    rows, failures, walls = [], [], {}
    for v_in, omega, an, meas, rms in TABLE_5_3:
        v = v_in * 1e-3
        if omega == 0.0:
            rows.append(dict(v_in=v_in, omega=omega, ratio=0.0, cos_phi=1.0, thesis_cos_phi=an, measured=meas, rms=rms,
                             sim={"retract": (1.0, 0.0), "push": (-1.0, 0.0)}, k=V_A / v, definition=True))
            continue
        comb, ratio = table_5_3_scaled(run, v, omega)
        walls[f"{ratio:.4f}"] = comb.wall
        z = table_5_3_zeta(comb, ref, V_A, windows)
        cos_phi = 1.0 / math.sqrt(1.0 + ratio**2)
        rows.append(dict(v_in=v_in, omega=omega, ratio=ratio, cos_phi=cos_phi, thesis_cos_phi=an, measured=meas, rms=rms,
                         sim=z, k=V_A / v))
        for s, sign in (("retract", 1.0), ("push", -1.0)):
            if abs(sign * z[s][0] - cos_phi) > 0.05:
                failures.append(f"v_in {v_in} omega {omega:.3f}: {s} zeta {z[s][0]:+.3f} vs {sign * cos_phi:+.3f}")
    by_ratio = sorted({(r["ratio"], r["sim"]["retract"][0], -r["sim"]["push"][0]) for r in rows if not r.get("definition")})
    for (r1, a1, b1), (r2, a2, b2) in zip(by_ratio, by_ratio[1:]):
        if not (a2 < a1 and b2 < b1):
            failures.append(f"zeta not decreasing from v_c/v_a {r1:.3f} to {r2:.3f}")
    # Differs: a simulated |zeta| more than the check's 0.05 away from the measured mean (the measured
    # rms is the scatter of zeta(t) in time, not the uncertainty of the mean).
    for r in rows:
        r["beyond_rms"] = abs(0.5 * (r["sim"]["retract"][0] - r["sim"]["push"][0]) - r["measured"]) > r["rms"]
    differs_rows = [r for r in rows if not r.get("definition")
                    and abs(0.5 * (r["sim"]["retract"][0] - r["sim"]["push"][0]) - r["measured"]) > 0.05]
    _RESULTS.setdefault("table_5_3", {})["rows"] = rows
    draw_experiments()

    def fmt(r):
        if r.get("definition"):
            return f"{r['v_in']:g} mm/s, ω=0: 1 (definition)"
        return (f"{r['v_in']:g} mm/s, ω={r['omega'] / math.pi:.3g}π: sim {r['sim']['retract'][0]:+.3f}/{r['sim']['push'][0]:+.3f}, "
                f"cos φ {r['cos_phi']:.3f}, measured {r['measured']:.2f}±{r['rms']:.2f}")

    record(
        "ch5_experiments",
        "Ch. 5 experiments, constant translation + constant rotation (time-scaled)",
        "§5.3.2, Table 5.3, Fig. 5.12",
        "measured ζ 0.71/0.51 (0.25 mm/s), 0.48/0.36 (0.5), 0.95/0.70 (1.0) vs cos φ 0.51/0.37, 0.62/0.37, 0.85/0.62",
        "; ".join(fmt(r) for r in rows),
        "each row with rotation, both strokes: |ζ − cos φ| ≤ 0.05; ζ decreasing in v_c/v_a",
        not failures,
        notes="time-scaled to 5 mm/s (k = 5/v_in), c_v = 2e3; rotation ramped over the first push stroke, not "
        "reversed; ζ = mean ln / |mean ln| of the translation-only run over 1.3–2 s (retraction) and 2.3–3 s "
        "(push); sim values retraction/push; differs from the measured mean by > 0.05: "
        + (", ".join(f"{r['v_in']:g} mm/s ω={r['omega'] / math.pi:.3g}π" + (" (beyond its rms)" if r["beyond_rms"] else "")
                     for r in differs_rows) or "none"),
        data={"rows": rows, "wall_s": walls, "reference_wall_s": ref.wall},
        differs=bool(differs_rows),
    )
    assert not failures, failures


def table_5_4_scaled(run, i: int):
    """The time-scaled run of Table 5.4 row i: k = F_SCALED / f, so f = 0.5 Hz, v = k v_in, stroke / k;
    one cycle (a push-in and a retraction stroke). Returns (combined, reference, v, stroke, f)."""
    row = TABLE_5_4[i]
    k = F_SCALED / row["f"]
    v, stroke = k * row["v"] * 1e-3, row["stroke"] / k
    comb = run(("table_5_4", i), 2.0 * stroke, triangle(v, stroke), eq_5_15(row["A"], F_SCALED))
    ref = translation_run(run, v, stroke, 2.0 * stroke)
    return comb, ref, v, stroke, F_SCALED


def check_table_5_4(run, rows, case, title):
    """Simulates the Table 5.4 rows `rows` time-scaled, records `case`, returns the failures.
    Guards per row and stroke: the fitted min within 0.05 of the analytic curve's fitted the same way
    (same basis, same samples), the raw min within 0.05 of Eq. 5.14's, and the response lags
    (-0.15 < dt/T < 0). Marked as differing when a fitted min is more than 0.05 off the measured."""
    failures, out, walls = [], {}, {}
    for i in rows:
        row = TABLE_5_4[i]
        comb, ref, v, stroke, f = table_5_4_scaled(run, i)
        fits, zabs, za = table_5_4_measures(comb, ref, v, row["A"], f, stroke, row["n"])
        walls[str(i)] = comb.wall
        _RESULTS.setdefault("table_5_4", {})[i] = dict(t=comb.t, zabs=zabs, za=za, stroke=stroke, v=v, f=f, fits=fits)
        out[i] = fits
        for s, m in fits.items():
            tag = f"{row['v']:g} mm/s {row['A'] / math.pi:g}pi {row['f']:g} Hz {s}"
            if abs(m["fit_min"] - m["an_fit_min"]) > 0.05:
                failures.append(f"{tag}: fit min {m['fit_min']:.3f} vs analytic fit {m['an_fit_min']:.3f}")
            if abs(m["raw_min"] - m["an_min"]) > 0.05:
                failures.append(f"{tag}: raw min {m['raw_min']:.3f} vs Eq. 5.14 {m['an_min']:.3f}")
            if not (-0.15 < m["lag_T"] < 0.0):
                failures.append(f"{tag}: lag dt/T {m['lag_T']:.3f} not in (-0.15, 0)")
    draw_experiments()

    def fmt(i):
        row = TABLE_5_4[i]
        parts = []
        for d in ("forward", "reverse"):
            m = out[i][f"{d} 1"]
            e = row["exp"][d]
            parts.append(
                f"{d[0].upper()}: fit min {m['fit_min']:.2f} (raw {m['raw_min']:.2f}) max {m['fit_max']:.2f} Δζ {m['delta_zeta']:.2f} δt/T {m['lag_T']:+.2f} "
                f"[analytic min {row['an_min']:.2f}, fit {m['an_fit_min']:.2f}; measured min "
                f"{'/'.join(f'{x[1]:.2f}' for x in e)} Δζ {'/'.join(f'{x[2]:.2f}' for x in e)}]"
            )
        return f"{row['v']:g} mm/s {row['A'] / math.pi:g}π {row['f']:g} Hz: " + ", ".join(parts)

    min_gap = max(abs(out[i][f"{d} 1"]["fit_min"] - np.mean([x[1] for x in TABLE_5_4[i]["exp"][d]]))
                  for i in rows for d in ("forward", "reverse"))
    record(
        case,
        title,
        "§5.3.2, Table 5.4, Figs. 5.13–5.20",
        "analytic min 0.16, 0.30, 0.11, 0.21; measured Δζ 0.78/0.75, 0.63/0.63, 0.95/0.85, 0.73/0.67; δt/T −0.03…−0.06",
        "; ".join(fmt(i) for i in rows),
        "each stroke: fit min within 0.05 of the analytic curve fitted alike, raw min within 0.05 of Eq. 5.14's; −0.15 < δt/T < 0",
        not failures,
        notes="time-scaled to f = 0.5 Hz (k = 0.5 Hz/f), c_v = 2e3; Eq. 5.20 fit (n = 2 for 0.1 Hz, 3 for 0.2 Hz) of |ζ| "
        "over each stroke but its first 10 %; F = push-in, R = retraction (our reading); "
        f"largest |fit min − measured min| {min_gap:.2f}",
        data={"rows": {str(i): {"row": {k: v for k, v in TABLE_5_4[i].items()}, "fits": out[i]} for i in rows},
              "wall_s": walls},
        differs=min_gap > 0.05,
    )
    return failures


def test_table_5_4_sinusoidal_rotation(run):
    """Case 11, Table 5.4, the two rows whose time-scaled run is at 2.5 mm/s (0.5 mm/s, 2 pi, 0.1 Hz
    and 1.0 mm/s, 3 pi, 0.2 Hz), one cycle each. Guards: see check_table_5_4."""
    failures = check_table_5_4(run, TABLE_5_4_DEFAULT, "ch5_experiments:table_5_4",
                               "Ch. 5 experiments, constant translation + sinusoidal rotation (time-scaled)")
    assert not failures, failures


@pytest.mark.long
def test_table_5_4_all_rows_long(run):
    """Case 11, Table 5.4, all four rows (the 0.25 mm/s, 0.1 Hz and 0.5 mm/s, 0.2 Hz rows scale to
    1.25 mm/s with 4 s strokes). Same guards."""
    failures = check_table_5_4(run, range(len(TABLE_5_4)), "ch5_experiments:table_5_4_all",
                               "Ch. 5 experiments, Table 5.4, all rows (time-scaled, long)")
    assert not failures, failures


@pytest.mark.long
def test_real_speed_long(run):
    """Case 11 at the experiments' real speeds with Table 5.1's c_v = 2e3 s/m (several minutes): checks
    what the time scaling assumes. (a) Table 5.4 row 1.0 mm/s, 3 pi, 0.2 Hz, one cycle (10 s): fitted
    min, raw min and delta zeta within 0.05 of the time-scaled run's. (b) Table 5.3 rows 1.0 mm/s, pi rad/s
    and 0.25 mm/s, pi/2 rad/s, one push stroke with the rotation ramped over 1 s: zeta within 0.05 of
    the regularised quasi-static prediction cos(phi) tanh(c_v v_t) / tanh(c_v v_a), which at
    0.25 mm/s is far above cos(phi): the Table 5.1 c_v is not Coulomb at the experiments' speeds."""
    failures, res = [], {}
    # (a) sinusoidal row at real speed.
    i = 3
    row = TABLE_5_4[i]
    v, stroke = row["v"] * 1e-3, row["stroke"]
    comb = run(("real", "table_5_4", i), 2.0 * stroke, triangle(v, stroke), eq_5_15(row["A"], row["f"]))
    ref = translation_run(run, v, stroke, 2.0 * stroke)
    fits, _, _ = table_5_4_measures(comb, ref, v, row["A"], row["f"], stroke, row["n"], regularised=False)
    sc, sref, sv, sstroke, sf = table_5_4_scaled(run, i)
    sfits, _, _ = table_5_4_measures(sc, sref, sv, row["A"], sf, sstroke, row["n"])
    for s in fits:
        for q in ("fit_min", "raw_min", "delta_zeta"):
            if abs(fits[s][q] - sfits[s][q]) > 0.05:
                failures.append(f"table 5.4 row {i} {s} {q}: real {fits[s][q]:.3f} vs scaled {sfits[s][q]:.3f}")
    res["table_5_4"] = {"real": fits, "scaled": sfits, "wall_s": comb.wall}
    # (b) constant rotation at real speed, one push stroke.
    rt = []
    # (v_in [mm/s], omega [rad/s], stroke [s], duration [s], reference duration [s]: the 1 mm/s one
    # is the 10 s translation-only run of (a), which has the same x_in).
    for v_in, omega, stroke_b, dur, dur_ref in ((1.0, math.pi, 5.0, 5.0, 10.0), (0.25, math.pi / 2, 20.0, 3.0, 3.0)):
        v = v_in * 1e-3
        c = run(("real", "table_5_3", v_in, omega), dur, triangle(v, stroke_b), ramped_rotation(omega, 1.0))
        r0 = translation_run(run, v, stroke_b, dur_ref)
        a = max(2.0, 1.0 + settle(v))
        z = table_5_3_zeta(c, r0, v, (("push", a, dur),))["push"]
        z = (-z[0], z[1])  # push-in: zeta < 0, compared by magnitude
        ratio = omega * R_O / v
        cos_phi = 1.0 / math.sqrt(1.0 + ratio**2)
        pred = cos_phi * reg_factor(v, omega * R_O)
        ln_trans = float(np.abs(r0.ln[window(r0.t, a, dur)]).mean())
        rt.append(dict(v_in=v_in, omega=omega, ratio=ratio, zeta=z[0], rms=z[1], cos_phi=cos_phi, regularised=pred,
                       ln_trans_over_mu_alpha=ln_trans / MU_ALPHA, tanh_cv_va=math.tanh(C_V * v), wall_s=c.wall,
                       window=(a, dur)))
        if abs(z[0] - pred) > 0.05:
            failures.append(f"real speed {v_in} mm/s omega {omega:.3f}: zeta {z[0]:.3f} vs regularised {pred:.3f}")
    res["table_5_3"] = rt
    measured = {(r[0], round(r[1], 6)): (r[3], r[4]) for r in TABLE_5_3}
    differs = any(abs(r["zeta"] - measured[(r["v_in"], round(r["omega"], 6))][0]) > 0.05 for r in rt)
    _RESULTS.setdefault("table_5_3", {})["real_speed"] = rt
    if _RESULTS["table_5_3"].get("rows"):
        draw_experiments()
    record(
        "ch5_experiments:real_speed",
        "Ch. 5 experiments at the real speeds, Table 5.1 c_v (long)",
        "§5.3.2, Tables 5.3, 5.4; Table 5.1 (c_v)",
        "measured ζ 0.70 (1.0 mm/s, π rad/s), 0.51 (0.25 mm/s, π/2 rad/s); Table 5.4 row 1.0 mm/s 3π 0.2 Hz Δζ 0.73/0.67",
        "; ".join(f"{r['v_in']:g} mm/s ω={r['omega'] / math.pi:.3g}π: ζ {r['zeta']:.3f} (cos φ {r['cos_phi']:.3f}, "
                  f"regularised {r['regularised']:.3f}; |ln_trans|/μα {r['ln_trans_over_mu_alpha']:.3f})" for r in rt)
        + "; Table 5.4 1.0 mm/s 3π 0.2 Hz real/scaled: "
        + ", ".join(f"{s} min {fits[s]['fit_min']:.2f}/{sfits[s]['fit_min']:.2f} Δζ {fits[s]['delta_zeta']:.2f}/{sfits[s]['delta_zeta']:.2f} "
                    f"δt/T {fits[s]['lag_T']:+.3f}/{sfits[s]['lag_T']:+.3f}" for s in fits),
        "real-speed sinusoidal row within 0.05 of the time-scaled one (fit min, Δζ); constant-rotation rows within 0.05 "
        "of cos φ·tanh(c_v v_t)/tanh(c_v v_a)",
        not failures,
        notes="c_v = 2e3 s/m (Table 5.1) makes the friction viscous-like below ~1 mm/s: the time-scaled rows of the "
        "default test are the Coulomb-like reading of the experiments",
        data=res,
        differs=differs,  # a |zeta| more than 0.05 from the measured mean, as in Table 5.3's row
    )
    assert not failures, failures
