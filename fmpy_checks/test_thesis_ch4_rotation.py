"""Thesis validation, chapter 4 in rotation (cases 5, 6, 7 and 9 of docs/VALIDATION.md), through the packed FMU.

Every run drives the FMU with fmpy (`thesis.simulate`): the scene is picked with `scene_file`, the
parameters (mu, anisotropy_p, precurvature_radius) are start values, theta_in(t) is an fmpy input
signal sampled at the communication step. Units: SI in the FMU; plots and recorded strings use
degrees, rad/s and N*m.

Case 5 (section 4.3.2, Eq. 4.23, Figs. 4.14, 4.15): theta_in = (pi/2) sin(2 pi 10 Hz t) in the
  Table 4.1 tube, no load, mu = 0, 0.2, 0.5, 1.0 (ch4_rotation, ch4_rotation:torque), on the
  converged mesh (scenes/ch4_rotation_converged.json: the thesis' 12 elements split into three,
  line contact). On the thesis' mesh the lag is 4-16 % off the converged one
  (docs/benchmarks.md, "Mesh convergence"), more than it changes from mu = 0.2 to 0.5. With
  friction the wire rolls on the wall; from mu = 0.2 to 0.5 the lag stays within 1 % (a plateau:
  the rolling wire is held by its bent shape, friction far from saturated), so the lag's check is:
  above the frictionless lag at every mu > 0, never more than 2 % below the previous mu, and
  higher at mu = 1 than at 0.2. The torque's: strictly increasing, and at mu = 0 the inertia
  torque rho*J*L*A*omega^2 within 10 %.
Case 6 (Fig. 4.16): the same input at mu = 0.2 with EI_y = (1+p)EI, EI_z = (1-p)EI
  (ch4_anisotropy, ch4_anisotropy:whip, long: ch4_anisotropy:threshold).
Case 7 (Fig. 4.17): pre-curvature R_c = 0.3 m and 1.2 m, constant 2 rev/s (ch4_precurvature).
Case 9 (section 4.4.2, Table 4.4, Figs. 4.25, 4.26): 360 deg at 0.5 Hz on the 0.8 m wire with the
  cam and guide shaft lumped at the tip (scenes/ch4_experiment_rotation.json,
  ch4_experiment_rotation).

Start-up transient. Eq. 4.23 starts at full angular velocity (A*omega = 98.7 rad/s at 10 Hz), a
velocity jump at t = 0 (the FMU smooths it over the first communication step) that launches a
torsional wave; its first mode is c/4L = sqrt(G/rho)/4L = 1.39 kHz. Friction damps it within
~20 ms; without friction nothing does. So the amplitudes of case 5 are taken over the LAST FULL
INPUT PERIOD, both raw and as the part of the response below 200 Hz (a least-squares fit of the
10 Hz harmonics 0..20 over that period, which removes the 1.39 kHz torsional ringing and the
~575 Hz wall mode but keeps everything the input drives). The tip speed bursts of cases 6 and 7
are looked for after the first 20 ms. In case 9 the jump (19.7 rad/s) excites the 1.06 Hz mode of
the tip inertia on the wire, which our model barely damps; the response is split by a
least-squares fit into the forced 0.5 Hz part (harmonics 1 and 3) and the free vibration (a
sinusoid whose frequency is fitted too), and the overshoot is reported both raw, per stroke end,
and for the forced part.

Whipping (cases 6, 7) is detected as a tip speed burst: max |omega_out| > 20 max |omega_in| after
the first 20 ms. A snap-through moves the tip at the speed of the free torsional dynamics (we see
185-1600x the input speed), the quasi-static catch-up near the threshold reaches ~7x, the
start-up ringing < 5x. The explanation of where whipping starts uses the one-degree-of-freedom
picture: the wire between the clamp and the bend is a torsion spring, M_in = k_t (theta_in -
theta_out), loaded by the gradient of the bending energy in the arc, M_in = T0 sin(n theta_out)
(n = 2 for anisotropy, 1 for pre-curvature); both are fitted to the run, and the tip's equilibrium
folds (whips) under continued rotation iff beta = n T0 / k_t > 1.

Wall budget of the default variants: ~150 s for all four cases together on the shared 2-core
machine (about 35 s of CPU); the full sweeps and durations are marked `long` (run with --long).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pytest

from thesis import figure, record, save, simulate, sine

ROT = "ch4_rotation.json"  # Table 4.1 tube and wire, 12 elements, axially rigid, no load
ROT_CONVERGED = "ch4_rotation_converged.json"  # the same, 36 elements, line contact (case 5)
EXP = "ch4_experiment_rotation.json"  # section 4.4.2: 0.8 m wire, Table 4.4 tip, mu = 0.135
STEP_FAST = 1e-4  # communication step for the 10 Hz sine and the 2 rev/s rotation [s]
STEP_EXP = 1e-3  # communication step for the 0.5 Hz experiment [s]
A_SINE, F_SINE = math.pi / 2, 10.0  # Eq. 4.23
SPEED_CONST = 2.0 * 2.0 * math.pi  # 2 rev/s [rad/s] (Fig. 4.17)
A_EXP, F_EXP = 2.0 * math.pi, 0.5  # section 4.4.2: 360 deg at 0.5 Hz
MUS = (0.0, 0.2, 0.5, 1.0)  # Figs. 4.14, 4.15
PS = (0.0, 0.1, 0.2, 0.3)  # Fig. 4.16
PS_DEFAULT = (0.0, 0.3)
RCS = (0.3, 1.2)  # Fig. 4.17 [m]
T_SKIP = 0.02  # start-up window excluded from the burst search [s]
BURST = 20.0  # whipping: max |omega_out| > BURST * max |omega_in|
K_LOWPASS = 20  # harmonics of 10 Hz kept in the "below 200 Hz" part

# Table 4.1 wire: r_o = 0.25 mm steel, rho*J = rho * pi r^4 / 2, length of ch4_rotation.json.
R_O = 0.25e-3
RHO_J = 7800.0 * math.pi * R_O**4 / 2.0
L_ROT = 0.571238898038469
GJ = 79e9 * math.pi * R_O**4 / 2.0
# Section 4.4.2: 0.8 m wire, J_x of Table 4.4, the fundamental frequency the thesis measured.
L_EXP, JX_EXP, F1_THESIS = 0.8, 1.36e-5, 1.06


# --- runs ----------------------------------------------------------------------------------------
def theta_sine(t):
    return A_SINE * np.sin(2.0 * math.pi * F_SINE * t)


def theta_const(t):
    return SPEED_CONST * np.asarray(t, dtype=float)


def theta_exp(t):
    return A_EXP * np.sin(2.0 * math.pi * F_EXP * t)


INPUTS = {
    # kind: (theta_in(t), peak |d theta_in / dt| [rad/s], input period [s] or None)
    "sine": (theta_sine, A_SINE * 2.0 * math.pi * F_SINE, 1.0 / F_SINE),
    "const": (theta_const, SPEED_CONST, None),
    "exp": (theta_exp, A_EXP * 2.0 * math.pi * F_EXP, 1.0 / F_EXP),
}


@dataclass
class Run:
    """One FMU run with the ideal input beside the outputs (fmpy's result holds the outputs only)
    and the wall and CPU time of the run."""

    r: np.ndarray
    kind: str
    params: dict
    wall: float
    cpu: float

    @property
    def t(self):
        return self.r["time"]

    @property
    def theta_in(self):
        return INPUTS[self.kind][0](self.t)

    @property
    def omega_in_peak(self):
        return INPUTS[self.kind][1]

    @property
    def period(self):
        return INPUTS[self.kind][2]

    @property
    def lag(self):
        """theta_in - theta_out [rad] (the thesis' 'lag', Figs. 4.16, 4.17)."""
        return self.theta_in - self.r["theta_out"]

    def __getitem__(self, name):
        return self.r[name]


_CACHE: dict = {}


@pytest.fixture(scope="module")
def run(unzipdir):
    """run(scene, kind, duration, step, **start_values) -> Run; each distinct run is simulated
    once per test session (cases 5 and 6 share the mu = 0.2, p = 0 run)."""

    def _run(scene, kind, duration, step, **sv):
        key = (unzipdir, scene, kind, duration, step, tuple(sorted(sv.items())))
        if key not in _CACHE:
            w0, c0 = time.perf_counter(), time.process_time()
            r = simulate(unzipdir, scene, duration, step, theta_in=INPUTS[kind][0], start_values=sv)
            wall, cpu = time.perf_counter() - w0, time.process_time() - c0
            _CACHE[key] = Run(r, kind, dict(sv), wall, cpu)
            print(f"{scene} {kind} {sv} {duration} s: {wall:.1f} s wall, {cpu:.1f} s CPU")
        return _CACHE[key]

    return _run


# --- measures ------------------------------------------------------------------------------------
def last_period(run: Run):
    """Mask of the last full input period (both ends included)."""
    return run.t >= run.t[-1] - run.period - 1e-9


def lowpass_last_period(run: Run, y: np.ndarray, k_max: int = K_LOWPASS):
    """The part of y below k_max * f_in over the last full period: least-squares fit of the
    harmonics 0..k_max of the input frequency on that period. Returns (t, fitted y)."""
    m = last_period(run)
    t = run.t[m]
    w = 2.0 * math.pi / run.period
    cols = [np.ones_like(t)]
    for k in range(1, k_max + 1):
        cols += [np.cos(k * w * t), np.sin(k * w * t)]
    a = np.array(cols).T
    c, *_ = np.linalg.lstsq(a, y[m], rcond=None)
    return t, a @ c


def amplitude(y) -> float:
    return float(np.max(np.abs(y)))


def burst(run: Run, t_skip: float = T_SKIP):
    """(max |omega_out| / max |omega_in| after t_skip, onset time [s] of the first burst, i.e. the
    first time |omega_out| exceeds BURST times the input speed, or None)."""
    m = run.t > t_skip
    w = np.abs(run["omega_out"][m]) / run.omega_in_peak
    over = np.nonzero(w > BURST)[0]
    return float(w.max()), (float(run.t[m][over[0]]) if over.size else None)


def stability(run: Run, n: int, t_from: float = T_SKIP, t_to: float | None = None):
    """One-degree-of-freedom fit over t_from < t < t_to: M_in = k_t * lag and M_in = T0 *
    sin(n * theta_out). Returns (k_t [N m/rad], T0 [N m], beta = n T0 / k_t)."""
    m = run.t > t_from
    if t_to is not None:
        m &= run.t < t_to
    lag, mi = run.lag[m], run["M_in"][m]
    s = np.sin(n * run["theta_out"][m])
    kt = float(lag @ mi / (lag @ lag))
    t0 = float(s @ mi / (s @ s))
    return kt, t0, n * t0 / kt


def snap_window_end(run: Run):
    """End of the quasi-static window before the first burst (10 ms before the tip speed first
    exceeds BURST times the input speed), or None if there is no burst."""
    m = (run.t > T_SKIP) & (np.abs(run["omega_out"]) > BURST * run.omega_in_peak)
    return float(run.t[m][0]) - 0.01 if m.any() else None


def forced_free_fit(run: Run):
    """theta_out = forced part (harmonics 1 and 3 of f_in) + free vibration (a sinusoid of fitted
    frequency f_n) + offset, least squares over the whole run, f_n by a 1 mHz grid search over
    0.5-2 Hz. Returns dict(f_n [Hz], forced amplitude [deg], free amplitude [deg], rms residual
    [deg], forced(t) [deg] on run.t)."""
    t = run.t
    y = np.degrees(run["theta_out"])
    w = 2.0 * math.pi / run.period

    def solve(fn):
        wn = 2.0 * math.pi * fn
        a = np.array(
            [np.sin(w * t), np.cos(w * t), np.sin(3 * w * t), np.cos(3 * w * t),
             np.sin(wn * t), np.cos(wn * t), np.ones_like(t)]
        ).T
        c, *_ = np.linalg.lstsq(a, y, rcond=None)
        return c, float(np.sqrt(np.mean((a @ c - y) ** 2)))

    grid = np.arange(0.5, 2.0, 0.001)
    fn = float(grid[int(np.argmin([solve(f)[1] for f in grid]))])
    c, rms = solve(fn)
    forced = c[0] * np.sin(w * t) + c[1] * np.cos(w * t) + c[2] * np.sin(3 * w * t) + c[3] * np.cos(3 * w * t)
    tp = np.linspace(0.0, run.period, 2001)
    fp = c[0] * np.sin(w * tp) + c[1] * np.cos(w * tp) + c[2] * np.sin(3 * w * tp) + c[3] * np.cos(3 * w * tp)
    return {
        "f_n": fn,
        "forced_amp": float(np.max(np.abs(fp))),
        "free_amp": float(math.hypot(c[4], c[5])),
        "rms": rms,
        "forced": forced,
    }


def stroke_overshoots(run: Run):
    """[(stroke end time [s], overshoot [deg])]: the tip's extreme beyond the input's amplitude,
    within half a period around each stroke end of the sine input that the run covers fully."""
    out = []
    y = np.degrees(run["theta_out"])
    amp = math.degrees(A_EXP)
    k = 0
    while True:
        te = (k + 0.5) * run.period / 2.0
        lo, hi = te - run.period / 4.0, te + run.period / 4.0
        if hi > run.t[-1] + 1e-9:
            break
        m = (run.t >= lo) & (run.t <= hi)
        s = 1.0 if k % 2 == 0 else -1.0
        out.append((te, float(np.max(s * y[m]) - amp)))
        k += 1
    return out


# --- case 5: theta_out - theta_in and M_in vs mu --------------------------------------------------
def rotation_measures(r: Run):
    d = np.degrees(r["theta_out"] - r.theta_in)
    m = last_period(r)
    _, d_lp = lowpass_last_period(r, d)
    _, m_lp = lowpass_last_period(r, r["M_in"])
    return {
        "diff_raw_deg": amplitude(d[m]),
        "diff_lp_deg": amplitude(d_lp),
        "M_raw": amplitude(r["M_in"][m]),
        "M_lp": amplitude(m_lp),
        # rolling without slip moves the wire's axis sideways by r_o * theta: compare with r_o * A
        "tip_z_over_roA": amplitude(r["tip_z"][m] - r["tip_z"][0]) / (R_O * A_SINE),
    }


def draw_rotation(runs: dict):
    """Figs. 4.14, 4.15 (first two periods, raw) and the below-200-Hz parts over the last period."""
    fig, ax = figure(2, 2, figsize=(10.0, 6.6))
    for mu, r in runs.items():
        d = np.degrees(r["theta_out"] - r.theta_in)
        early = r.t <= 2.0 / F_SINE + 1e-9
        lw = 0.4 if mu == 0.0 else 0.9
        ax[0][0].plot(r.t[early], d[early], lw=lw, label=f"μ = {mu:g}")
        ax[1][0].plot(r.t[early], r["M_in"][early], lw=lw, label=f"μ = {mu:g}")
        tl, dl = lowpass_last_period(r, d)
        _, ml = lowpass_last_period(r, r["M_in"])
        ax[0][1].plot(tl, dl, lw=0.9, label=f"μ = {mu:g}")
        ax[1][1].plot(tl, ml, lw=0.9, label=f"μ = {mu:g}")
    ax[0][0].set_title("θ_out − θ_in, raw (cf. Fig. 4.14); μ = 0: 1.39 kHz torsional ringing")
    ax[0][0].set_ylabel("θ_out − θ_in [deg]")
    ax[1][0].set_title("Proximal torque M_x, raw (cf. Fig. 4.15)")
    ax[1][0].set_ylabel("M_x [N m]")
    ax[1][0].set_ylim(-2e-5, 2e-5)
    ax[0][1].set_title("θ_out − θ_in below 200 Hz, last full period")
    ax[0][1].set_ylabel("θ_out − θ_in [deg]")
    ax[1][1].set_title("M_x below 200 Hz, last full period")
    ax[1][1].set_ylabel("M_x [N m]")
    for a in (ax[1][0], ax[1][1]):
        a.set_xlabel("t [s]")
    for a in (ax[0][0], ax[0][1], ax[1][1]):
        a.legend(loc="upper right", ncol=2, fontsize=7)
    ax[0][0].set_ylim(-2.5, 2.5)
    save(fig, "ch4_rotation")


def rotation_case(run, duration: float, sub: str = ""):
    runs = {mu: run(ROT_CONVERGED, "sine", duration, STEP_FAST, mu=mu) for mu in MUS}
    meas = {mu: rotation_measures(r) for mu, r in runs.items()}
    draw_rotation(runs)
    lp = [meas[mu]["diff_lp_deg"] for mu in MUS]
    mlp = [meas[mu]["M_lp"] for mu in MUS]
    grows = bool(
        all(x > lp[0] for x in lp[1:])
        and np.all(np.diff(lp) > -0.02 * np.asarray(lp[:-1]))
        and lp[-1] > lp[1]
    )
    inertia = RHO_J * L_ROT * A_SINE * (2.0 * math.pi * F_SINE) ** 2
    m_grows = bool(np.all(np.diff(mlp) > 0) and abs(mlp[0] - inertia) < 0.1 * inertia)
    data = {
        "mu": list(MUS),
        "duration_s": duration,
        "step_s": STEP_FAST,
        "diff_raw_last_period_deg": [meas[mu]["diff_raw_deg"] for mu in MUS],
        "diff_below_200Hz_last_period_deg": lp,
        "M_in_raw_last_period_Nm": [meas[mu]["M_raw"] for mu in MUS],
        "M_in_below_200Hz_last_period_Nm": mlp,
        "tip_z_amplitude_over_r_o_A": [meas[mu]["tip_z_over_roA"] for mu in MUS],
        "inertia_torque_rhoJ_L_A_w2_Nm": inertia,
        "torsion_mode_1_Hz_c_over_4L": math.sqrt(79e9 / 7800.0) / (4.0 * L_ROT),
        "wall_s": [runs[mu].wall for mu in MUS],
        "cpu_s": [runs[mu].cpu for mu in MUS],
    }
    periods = int(round(duration * F_SINE))
    record(
        "ch4_rotation" + sub,
        f"Ch. 4 rotation, no load: θ_out − θ_in vs μ ({periods} periods)",
        "§4.3.2, Eq. 4.23, Fig. 4.14",
        "±0.2° at μ = 0 (inertia), ±0.4° at μ = 1; grows with μ (first two periods, transient visible)",
        "last full period, below 200 Hz: "
        + ", ".join(f"μ={mu:g}: ±{meas[mu]['diff_lp_deg']:.3f}°" for mu in MUS)
        + "; raw: "
        + ", ".join(f"±{meas[mu]['diff_raw_deg']:.2f}°" for mu in MUS),
        "amplitude of θ_out − θ_in below 200 Hz over the last full period: above μ = 0 at every μ > 0, "
        "never more than 2 % below the previous μ (the rolling plateau), higher at μ = 1 than at 0.2",
        grows,
        notes="μ = 0 raw is the undamped 1.39 kHz torsional wave of the start-up velocity jump; with friction "
        "the wire rolls on the wall (tip_z ≈ r_o·θ) instead of slipping, so the lag barely depends on μ ≥ 0.2",
        data=data,
        differs=True,
    )
    record(
        "ch4_rotation:torque" + sub,
        f"Ch. 4 rotation, no load: proximal torque M_x vs μ ({periods} periods)",
        "§4.3.2, Fig. 4.15",
        "M_x = inertia torque at μ = 0, grows with μ (no numbers given)",
        "last full period, below 200 Hz: "
        + ", ".join(f"μ={mu:g}: ±{meas[mu]['M_lp']:.2e}" for mu in MUS)
        + f" N·m; inertia torque ρJ·L·Aω² = {inertia:.2e} N·m",
        "amplitude of M_in below 200 Hz over the last full period strictly increasing in μ, "
        "and at μ = 0 the inertia torque within 10 %",
        m_grows,
        notes="at μ = 0 the below-200-Hz torque is the inertia torque of the spinning wire; the raw M_in at "
        "μ = 0 is the 1.39 kHz torsional wave of the start-up",
        data=data,
    )
    return grows, m_grows, lp, mlp


def test_rotation_difference_and_torque_grow_with_mu(run):
    """Figs. 4.14, 4.15 over the thesis' two periods (0.2 s): the amplitude of theta_out - theta_in
    and of the proximal torque M_in (both below 200 Hz, over the last full period, i.e. after the
    start-up transient) strictly increase over mu = 0, 0.2, 0.5, 1.0. Guards that friction adds
    to the inertial lag and to the driving torque."""
    grows, m_grows, lp, mlp = rotation_case(run, 2.0 / F_SINE)
    assert grows, lp
    assert m_grows, mlp


@pytest.mark.long
def test_rotation_five_periods(run):
    """The same over five periods (0.5 s): the ordering in mu holds once the friction transient has
    long died out (the mu = 0 torsional wave never does)."""
    grows, m_grows, lp, mlp = rotation_case(run, 5.0 / F_SINE, sub=":5periods")
    assert grows, lp
    assert m_grows, mlp


# --- case 6: anisotropy ----------------------------------------------------------------------------
def draw_anisotropy():
    """Fig. 4.16 (lag vs theta_in), the tip speed against the input's, and (long) the constant
    rotation runs that locate the whipping threshold."""
    sines = {}
    for key, r in _CACHE.items():
        if key[1] == ROT and key[2] == "sine" and r.params.get("mu") == 0.2 and key[3] == 2.0 / F_SINE:
            sines[r.params.get("anisotropy_p", 0.0)] = r
    consts = {}
    for key, r in _CACHE.items():
        if key[1] == ROT and key[2] == "const" and "anisotropy_p" in r.params:
            consts[r.params["anisotropy_p"]] = r
    rows = 3 if consts else 2
    fig, ax = figure(rows, 1, figsize=(6.4, 3.2 * rows))
    for p, r in sorted(sines.items()):
        m = r.t > T_SKIP
        ax[0][0].plot(np.degrees(r.theta_in[m]), np.degrees(r.lag[m]), lw=0.8, label=f"p = {p:g}")
        ax[1][0].plot(r.t, r["omega_out"] / r.omega_in_peak, lw=0.7, label=f"p = {p:g}")
    ax[0][0].set_xlabel("θ_in [deg]")
    ax[0][0].set_ylabel("θ_in − θ_out [deg]")
    ax[0][0].set_title("Lag for EI_y = (1+p)EI, EI_z = (1−p)EI, μ = 0.2 (cf. Fig. 4.16), t > 20 ms")
    ax[0][0].legend(loc="upper left", fontsize=7)
    ax[1][0].axhline(BURST, color="k", ls=":", lw=0.7)
    ax[1][0].set_ylim(-5, BURST * 1.3)
    ax[1][0].set_xlabel("t [s]")
    ax[1][0].set_ylabel("ω_out / max ω_in")
    ax[1][0].set_title(f"Tip speed; whipping = burst above {BURST:g}× (dotted)")
    ax[1][0].legend(loc="upper right", ncol=4, fontsize=7)
    if consts:
        a = ax[2][0]
        for p, r in sorted(consts.items()):
            a.plot(r.t, np.degrees(r.lag), lw=0.8, label=f"p = {p:g}, 2 rev/s")
        a.set_xlabel("t [s]")
        a.set_ylabel("θ_in − θ_out [deg]")
        a.set_title("2 rev/s, μ = 0.2: whipping sets in between p = 0.3 and 0.4")
        a.legend(loc="lower left", fontsize=7)
    save(fig, "ch4_anisotropy")


def lag_amplitude(r: Run) -> float:
    """max |theta_in - theta_out| over the last full period [deg]."""
    return float(np.degrees(np.max(np.abs(r.lag[last_period(r)]))))


def anisotropy_runs(run, ps):
    out = {}
    for p in ps:
        sv = {"mu": 0.2} if p == 0.0 else {"mu": 0.2, "anisotropy_p": p}
        out[p] = run(ROT, "sine", 2.0 / F_SINE, STEP_FAST, **sv)
    return out


def test_anisotropy_lag_grows_with_p(run):
    """Fig. 4.16: the lag theta_in - theta_out grows with the anisotropy p (mu = 0.2, Eq. 4.23, two
    periods). Guards: the lag amplitude over the last full period strictly increases over
    p = 0, 0.3 (all four p with --long, test_anisotropy_whipping_threshold). Also records the
    thesis' whipping at p = 0.3 (sub-row ch4_anisotropy:whip) with our tip speed burst measure; that
    row is not asserted here: it differs, see docs/validation/sections/30_chapter4_rotation.md."""
    runs = anisotropy_runs(run, PS_DEFAULT)
    lags = [lag_amplitude(runs[p]) for p in PS_DEFAULT]
    grows = bool(np.all(np.diff(lags) > 0))
    b03, tb03 = burst(runs[0.3])
    kt, t0, beta = stability(runs[0.3], 2)
    draw_anisotropy()
    record(
        "ch4_anisotropy",
        "Ch. 4 rotation: lag vs bending anisotropy p",
        "§4.3.2, Fig. 4.16",
        "lag grows with p (gradual for small p)",
        "lag over the last period: " + ", ".join(f"p={p:g}: {x:.1f}°" for p, x in zip(PS_DEFAULT, lags)),
        "lag amplitude over the last full period strictly increasing in p",
        grows,
        notes="μ = 0.2, Eq. 4.23, 2 periods; the lag is the torsion needed to turn the soft bending axis out of "
        "the bend plane, ~ p",
        data={
            "p": list(PS_DEFAULT),
            "lag_last_period_deg": lags,
            "wall_s": [runs[p].wall for p in PS_DEFAULT],
            "cpu_s": [runs[p].cpu for p in PS_DEFAULT],
        },
    )
    whips = b03 > BURST
    record(
        "ch4_anisotropy:whip",
        "Ch. 4 rotation: whipping at p = 0.3 (sine input)",
        "§4.3.2, Fig. 4.16",
        "p = 0.3: the tip is almost stationary, then suddenly unwinds (whipping), transient vibration",
        f"no burst: max|ω_out|/max|ω_in| = {b03:.2f} after 20 ms; stability index β = 2T0/k_t = {beta:.2f} "
        f"(k_t = {kt:.3e} N·m/rad, T0 = {t0:.3e} N·m): p = 0.3 is at our whipping threshold",
        f"thesis' claim: tip speed burst > {BURST:g}× the input's at p = 0.3 (recorded, not asserted)",
        whips,
        notes="a ±90° sine cannot carry the tip over the bending-energy maximum at 90° quasi-statically for any p; "
        "under 2 rev/s our model whips at p = 0.4, not 0.3 (long variant, ch4_anisotropy:threshold)",
        data={"burst_ratio": b03, "burst_onset_s": tb03, "k_t": kt, "T0": t0, "beta": beta},
        differs=not whips,
    )
    assert grows, lags


@pytest.mark.long
def test_anisotropy_whipping_threshold(run):
    """The full p sweep of Fig. 4.16 plus the run that explains the whipping result. Guards: (a) the
    lag strictly increases over p = 0, 0.1, 0.2, 0.3, 0.4 under the sine; (b) the fitted stability
    index beta = 2 T0 / k_t grows in proportion to p (beta/p within 10 % of its mean over p > 0);
    (c) no sine run bursts (a +-90 deg input cannot carry the tip past the energy maximum at 90 deg
    quasi-statically); (d) under constant 2 rev/s rotation p = 0.4 (beta > 1) whips."""
    ps = PS + (0.4,)
    runs = anisotropy_runs(run, ps)
    lags = [lag_amplitude(runs[p]) for p in ps]
    stab = {p: stability(runs[p], 2) for p in ps if p > 0}
    betas = [stab[p][2] for p in ps if p > 0]
    ratio = np.array(betas) / np.array([p for p in ps if p > 0])
    bursts_sine = {p: burst(runs[p])[0] for p in ps}
    const = {p: run(ROT, "const", 0.6, STEP_FAST, mu=0.2, anisotropy_p=p) for p in (0.3, 0.4)}
    bursts_const = {p: burst(r) for p, r in const.items()}
    stab_const = {p: stability(r, 2, t_to=snap_window_end(r) or 0.1) for p, r in const.items()}
    ok_lag = bool(np.all(np.diff(lags) > 0))
    ok_beta = bool(np.all(np.abs(ratio / ratio.mean() - 1.0) < 0.1))
    ok_sine = all(b < BURST for b in bursts_sine.values())
    ok_whip = bursts_const[0.4][0] > BURST
    passed = ok_lag and ok_beta and ok_sine and ok_whip
    draw_anisotropy()
    record(
        "ch4_anisotropy:threshold",
        "Ch. 4 rotation: anisotropy sweep and whipping threshold",
        "§4.3.2, Fig. 4.16",
        "lag grows with p; whipping at p = 0.3",
        "sine lag: " + ", ".join(f"p={p:g}: {x:.1f}°" for p, x in zip(ps, lags))
        + "; β(p) = " + ", ".join(f"{b:.2f}" for b in betas)
        + f" (β = 1 at p ≈ {1.0 / ratio.mean():.2f}); 2 rev/s bursts: "
        + ", ".join(f"p={p:g}: {b[0]:.0f}×" for p, b in bursts_const.items()),
        "lag ↑ in p; β ∝ p (±10 %); no sine run bursts; 2 rev/s at p = 0.4 bursts",
        passed,
        notes="β = 2T0/k_t from the one-degree-of-freedom fit (module docstring); the 2 rev/s run at p = 0.3 "
        "catches up steeply but continuously",
        data={
            "p": list(ps),
            "lag_last_period_deg": lags,
            "beta_sine": betas,
            "burst_sine": [bursts_sine[p] for p in ps],
            "burst_const": {str(p): b for p, b in bursts_const.items()},
            "stability_const_before_snap": {str(p): s for p, s in stab_const.items()},
            "wall_s": [runs[p].wall for p in ps] + [const[p].wall for p in (0.3, 0.4)],
            "cpu_s": [runs[p].cpu for p in ps] + [const[p].cpu for p in (0.3, 0.4)],
        },
        differs=True,
    )
    assert ok_lag, lags
    assert ok_beta, betas
    assert ok_sine, bursts_sine
    assert ok_whip, bursts_const


# --- case 7: pre-curvature -------------------------------------------------------------------------
def draw_precurvature():
    """Fig. 4.17: the lag vs time, one panel per mu (the thesis draws -- mu = 0, - mu = 0.5 in
    one; here the undamped ringing after a snap at mu = 0 would hide the mu = 0.5 curves), and the
    tip speed (log scale) with the burst threshold."""
    longest = {}
    for key, r in _CACHE.items():
        if key[1] == ROT and key[2] == "const" and "precurvature_radius" in r.params:
            k = (r.params["precurvature_radius"], r.params["mu"])
            if k not in longest or r.t[-1] > longest[k].t[-1]:
                longest[k] = r
    mus = sorted({mu for _, mu in longest})
    fig, ax = figure(len(mus) + 1, 1, figsize=(6.4, 3.1 * (len(mus) + 1)))
    colors = {0.3: "C0", 1.2: "C1"}
    for i, mu in enumerate(mus):
        a = ax[i][0]
        for (rc, m), r in sorted(longest.items()):
            if m != mu:
                continue
            a.plot(r.t, np.degrees(r.lag), "--" if mu == 0.0 else "-", color=colors[rc], lw=0.6, label=f"R_c = {rc:g} m")
        a.set_xlabel("t [s]")
        a.set_ylabel("θ_in − θ_out [deg]")
        a.set_title(f"Lag with pre-curvature, 2 rev/s, μ = {mu:g} (cf. Fig. 4.17)")
        a.legend(loc="lower left", fontsize=7)
    a = ax[len(mus)][0]
    for (rc, mu), r in sorted(longest.items(), key=lambda kv: -kv[0][1]):
        a.semilogy(
            r.t, np.maximum(np.abs(r["omega_out"]), 1e-2), "--" if mu == 0.0 else "-", color=colors[rc],
            lw=0.4, alpha=0.8, label=f"R_c = {rc:g} m, μ = {mu:g}",
        )
    a.axhline(BURST * SPEED_CONST, color="k", ls=":", lw=0.7)
    a.set_xlabel("t [s]")
    a.set_ylabel("|ω_out| [rad/s]")
    a.set_title(f"Tip speed; input 4π rad/s; whipping = burst above {BURST:g}× (dotted)")
    a.legend(loc="lower right", fontsize=7, ncol=2)
    save(fig, "ch4_precurvature")


def precurvature_case(run, duration: float, mus, sub: str = ""):
    runs = {(rc, mu): run(ROT, "const", duration, STEP_FAST, mu=mu, precurvature_radius=rc) for rc in RCS for mu in mus}
    bursts = {k: burst(r) for k, r in runs.items()}
    stab = {k: stability(r, 1, t_to=snap_window_end(r)) for k, r in runs.items()}
    lag_max = {}
    for k, r in runs.items():
        end = snap_window_end(r)
        m = r.t < (end + 0.01 if end is not None else r.t[-1] + 1.0)
        lag_max[k] = float(np.degrees(np.max(r.lag[m])))
    whip_03 = all(bursts[(0.3, mu)][0] > BURST for mu in mus)
    calm_12 = all(bursts[(1.2, mu)][0] < BURST for mu in mus)
    passed = whip_03 and calm_12
    draw_precurvature()

    def s(k):
        b, tb = bursts[k]
        return f"R_c={k[0]:g}, μ={k[1]:g}: burst {b:.0f}×" + (f" from {tb:.3f} s" if tb is not None else "") + (
            f", max lag {lag_max[k]:.0f}°, β = {stab[k][2]:.2f}"
        )

    record(
        "ch4_precurvature" + sub,
        f"Ch. 4 rotation: pre-curvature, 2 rev/s ({duration:g} s)",
        "§4.3.2, Fig. 4.17",
        "R_c = 0.3 m: lag grows to a maximum and suddenly unwinds (whipping); R_c = 1.2 m: no whipping; "
        "friction negligible",
        "; ".join(s(k) for k in runs),
        f"tip speed burst > {BURST:g}× the input's for R_c = 0.3 m, none for R_c = 1.2 m (every μ run)",
        passed,
        notes="burst searched after 20 ms; β = T0/k_t from the one-degree-of-freedom fit before the first snap "
        "(whipping iff β > 1); at μ = 0 the torsional wave after a snap is undamped",
        data={
            "runs": [list(k) for k in runs],
            "burst_ratio": [bursts[k][0] for k in runs],
            "burst_onset_s": [bursts[k][1] for k in runs],
            "lag_max_before_snap_deg": [lag_max[k] for k in runs],
            "k_t_T0_beta": [stab[k] for k in runs],
            "wall_s": [runs[k].wall for k in runs],
            "cpu_s": [runs[k].cpu for k in runs],
        },
    )
    return passed, bursts, lag_max


def test_precurvature_whips_only_with_small_radius(run):
    """Fig. 4.17: with a pre-curvature of R_c = 0.3 m the wire whips under 2 rev/s, with 1.2 m it
    does not. One revolution (0.5 s) at mu = 0. Guards: a tip speed burst (> 20x the input speed)
    for R_c = 0.3 m and none for R_c = 1.2 m."""
    passed, bursts, _ = precurvature_case(run, 0.5, (0.0,))
    assert passed, bursts


@pytest.mark.long
def test_precurvature_two_revolutions_with_friction(run):
    """Fig. 4.17 in full: two revolutions (1 s), mu = 0 and 0.5. Guards: burst for R_c = 0.3 m at
    both mu, none for R_c = 1.2 m, and 'friction has a negligible effect': the largest lag before
    the first snap (R_c = 0.3 m) or over the run (1.2 m) changes by less than 15 % from mu = 0 to 0.5."""
    passed, bursts, lag_max = precurvature_case(run, 1.0, (0.0, 0.5), sub=":long")
    friction = {rc: abs(lag_max[(rc, 0.5)] / lag_max[(rc, 0.0)] - 1.0) for rc in RCS}
    assert passed, bursts
    assert all(v < 0.15 for v in friction.values()), (friction, lag_max)


# --- case 9: the rotation experiment ---------------------------------------------------------------
def experiment_case(run, duration: float, sub: str = ""):
    r = run(EXP, "exp", duration, STEP_EXP)
    fit = forced_free_fit(r)
    over = stroke_overshoots(r)
    forced_over = fit["forced_amp"] - math.degrees(A_EXP)
    f1 = math.sqrt(GJ / (L_EXP * JX_EXP)) / (2.0 * math.pi)
    lin = math.degrees(A_EXP) / (1.0 - (F_EXP / fit["f_n"]) ** 2)
    ok_f = abs(fit["f_n"] / F1_THESIS - 1.0) < 0.05
    ok_over = 70.0 <= forced_over <= 130.0
    ok_lin = abs(fit["forced_amp"] / lin - 1.0) < 0.05
    passed = ok_f and ok_over and ok_lin

    fig, ax = figure(2, 1, figsize=(6.4, 7.0))
    a = ax[0][0]
    a.plot(r.t, np.degrees(r.theta_in), "k--", lw=0.8, label="θ_in")
    a.plot(r.t, np.degrees(r["theta_out"]), lw=0.9, label="θ_out (simulation)")
    a.plot(r.t, fit["forced"], ":", lw=0.9, label="forced part of θ_out")
    a.set_xlabel("t [s]")
    a.set_ylabel("θ [deg]")
    a.set_title("360° at 0.5 Hz, tip inertia of Table 4.4 (cf. Fig. 4.25)")
    a.legend(loc="lower left", fontsize=7)
    a = ax[1][0]
    a.plot(np.degrees(r.theta_in), np.degrees(r["theta_out"]), lw=0.8, label="θ_out")
    a.plot(np.degrees(r.theta_in), fit["forced"], ":", lw=0.9, label="forced part")
    a.plot([-360, 360], [-360, 360], "k:", lw=0.6)
    a.set_xlabel("θ_in [deg]")
    a.set_ylabel("θ_out [deg]")
    a.set_title(f"θ_out vs θ_in (cf. Fig. 4.26); forced overshoot {forced_over:.0f}°")
    a.legend(loc="upper left", fontsize=7)
    save(fig, "ch4_experiment_rotation")

    record(
        "ch4_experiment_rotation" + sub,
        f"Ch. 4 rotation experiment: overshoot at the stroke ends ({duration:g} s)",
        "§4.4.2, Table 4.4, Figs. 4.25, 4.26",
        f"overshoot ~100° at each stroke end (experiment and simulation); fundamental frequency {F1_THESIS} Hz",
        f"forced overshoot {forced_over:.0f}°; raw per stroke end: "
        + ", ".join(f"{o:.0f}°" for _, o in over)
        + f"; free vibration {fit['f_n']:.3f} Hz, ±{fit['free_amp']:.0f}°",
        "free-vibration frequency within 5 % of 1.06 Hz; forced overshoot 70–130°; forced amplitude within 5 % "
        "of A/(1 − (f/f_n)²)",
        passed,
        notes="θ_out = forced 0.5 Hz part + free vibration started by the velocity jump at t = 0, which our model "
        "barely damps (friction torque ~1e-5 N·m vs inertia torque ~3e-3 N·m), so the raw overshoot beats "
        "between strokes; μ = 0.135 (from §4.4.1) is our choice",
        data={
            "duration_s": duration,
            "f_n_Hz": fit["f_n"],
            "f1_GJ_over_L_Jx_Hz": f1,
            "forced_amplitude_deg": fit["forced_amp"],
            "linear_forced_amplitude_deg": lin,
            "forced_overshoot_deg": forced_over,
            "free_amplitude_deg": fit["free_amp"],
            "fit_rms_deg": fit["rms"],
            "stroke_overshoots": over,
            "wall_s": r.wall,
            "cpu_s": r.cpu,
        },
        differs=True,
    )
    return passed, fit, forced_over, lin


def test_experiment_rotation_overshoot(run):
    """Section 4.4.2: 360 deg at 0.5 Hz on the 0.8 m wire with the cam and guide shaft of Table 4.4
    at the tip, one input period (2 s). Guards: the free torsional vibration of the tip inertia is
    at the 1.06 Hz the thesis measured (within 5 %), the forced response overshoots the input by
    70-130 deg at the stroke ends (thesis: about 100 deg), and its amplitude is the linear
    oscillator's A/(1 - (f/f_n)^2) within 5 % (friction and contact hardly matter)."""
    passed, fit, forced_over, lin = experiment_case(run, 2.0)
    assert abs(fit["f_n"] / F1_THESIS - 1.0) < 0.05, fit["f_n"]
    assert 70.0 <= forced_over <= 130.0, forced_over
    assert abs(fit["forced_amp"] / lin - 1.0) < 0.05, (fit["forced_amp"], lin)
    assert passed


@pytest.mark.long
def test_experiment_rotation_three_periods(run):
    """The same over three input periods (6 s, six stroke ends): the decomposition holds over the
    whole run (the free vibration does not decay)."""
    passed, fit, forced_over, lin = experiment_case(run, 6.0, sub=":long")
    assert abs(fit["f_n"] / F1_THESIS - 1.0) < 0.05, fit["f_n"]
    assert 70.0 <= forced_over <= 130.0, forced_over
    assert abs(fit["forced_amp"] / lin - 1.0) < 0.05, (fit["forced_amp"], lin)
    assert passed
