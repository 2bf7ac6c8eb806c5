"""Closed-loop proximal force control through fmpy's FMU2Slave: a velocity-form PI controller
commands the insertion speed so that F_in follows a reference, at 1 ms communication steps.

The plant, seen from the controller. Near rest the wire neither slides freely nor sticks: the
regularised friction (μF_n·tanh(c_v·v)) and the wall's elastic grip make F_in respond to the
proximal speed v = ẋ_in like a damper in parallel with a spring, F_in ≈ F_0 − G·v − K·x_in. The
example identifies G [N·s/m] and K [N/m] from a 50 ms ramp of ±0.05 mm/s from rest (on the
default scene about 250 N·s/m and 1e4 N/m; the slope ΔF_in/Δv grows from 300 N·s/m after 5 ms to
about 1400 after 0.2 s, towards μ·c_v·ΣF_n ≈ 2000 N·s/m in steady creep). The controller
sets v_k = v_{k−1} − Kp·(e_k − e_{k−1}) − Ki·h·e_k with e = F_ref − F_in (pulling raises the
tension) and passes v as the input derivative of x_in (fmi2SetRealInputDerivatives), so the
proximal end moves as a ramp within each step. With the identified model the error's
characteristic polynomial is z(z − 1)² + ((G + K·h)z − G)·((Kp + Ki·h)z − Kp); the example computes
the range of Ki that keeps its roots inside the unit circle at the chosen Kp, runs the loop at a
third of that bound, and measures the actual limit by a sweep through the FMU: the model's bound is
conservative (the loop stays stable up to 4× it and oscillates by 0.2 N from 8× it on the default
scene, the grip softening as the force changes).

A position-form PI (x_in = Kp·e + Ki·∫e) differentiates its own output through the damper (a
loop gain of G·Kp/h per step) and goes unstable within a few steps unless Kp ≪ h/G.

Regularised friction creeps under a held force: with F_in held, x_in keeps moving slowly (the
integral term supplies the creep speed).

Run from anywhere: `python examples/force_loop.py [--duration 4] [--out DIR]` (after
`cargo run --release --bin package-fmu`); writes force_loop.png and force_loop.json to DIR."""

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import Plant, arguments, report  # noqa: E402

H = 1e-3


def identify(v=5e-5, duration=0.05, start_values=None) -> tuple[float, float, float]:
    """(G [N·s/m], K [N/m], F_0 [N]): least squares of ΔF_in/v = G + K·t over ramps of ±v from rest
    (the first 5 ms, where the proximal end joins the ramp, left out); `start_values` go to the
    FMU (e.g. {"model": 2} for the transfer block)."""
    import numpy as np

    f, f0 = {}, 0.0
    for sign in (1, -1):
        p = Plant(H, start_values, name=f"identify{sign}")
        f0 = p.y["F_in"]
        x, rows = 0.0, []
        for _ in range(int(duration / H)):
            x += sign * v * H
            rows.append(p.step(x_in=x, dx_in=sign * v)["F_in"])
        f[sign] = np.array(rows)
        p.close()
    t = H * np.arange(1, f[1].size + 1)
    slope = (f[-1] - f[1]) / (2 * v)
    keep = t > 0.005
    K, G = np.polyfit(t[keep], slope[keep], 1)
    return float(G), float(K), f0


def spectral_radius(G, K, kp, ki) -> float:
    import numpy as np

    a, b = G + K * H, kp + ki * H
    # z(z − 1)² + (a z − G)(b z − kp)
    poly = [1.0, -2.0 + a * b, 1.0 - a * kp - G * b, G * kp]
    return float(max(abs(np.roots(poly))))


def ki_bound(G, K, kp) -> float:
    lo, hi = 0.0, 1.0
    while spectral_radius(G, K, kp, hi) < 1.0:
        hi *= 2.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if spectral_radius(G, K, kp, mid) < 1.0 else (lo, mid)
    return lo


def loop(kp, ki, duration, f0, amplitude=1.0, name="force_loop", start_values=None):
    """The closed loop tracking F_0 + amplitude·sin(2π·1 Hz·t); returns (t, F_ref, F_in, x_in)."""
    p = Plant(H, start_values, name=name)
    n = int(round(duration / H))
    t, ref, force, xs = [], [], [], []
    x, v, e_prev = 0.0, 0.0, 0.0
    for k in range(n):
        tk = k * H
        e = f0 + amplitude * math.sin(2 * math.pi * tk) - p.y["F_in"]
        v += -kp * (e - e_prev) - ki * H * e
        e_prev = e
        y = p.step(x_in=x, dx_in=v)
        x += v * H
        t.append(tk + H)
        ref.append(f0 + amplitude * math.sin(2 * math.pi * (tk + H)))
        force.append(y["F_in"])
        xs.append(x)
        if not math.isfinite(y["F_in"]) or abs(y["F_in"] - f0) > 50.0:
            break
    p.close()
    return t, ref, force, xs


def rms_after(t, ref, force, t0=0.5) -> float:
    tail = [i for i, tk in enumerate(t) if tk > t0]
    return math.sqrt(sum((force[i] - ref[i]) ** 2 for i in tail) / max(1, len(tail)))


def main():
    a = arguments(__doc__.splitlines()[0], 4.0)
    G, K, f0 = identify()
    kp = 0.2 / (G + K * H)
    bound = ki_bound(G, K, kp)
    ki = bound / 3.0
    t, ref, force, xs = loop(kp, ki, a.duration, f0)
    rms = rms_after(t, ref, force)
    # The bound against the FMU: 0.3 s runs at multiples of it; a loop is counted stable when its
    # RMS error after 0.15 s stays below 0.02 N (beyond the bound it oscillates by 0.1-1 N,
    # bounded by the friction's saturation; such runs are slow, the friction switching).
    sweep = {}
    for m in (1, 4, 8):
        ts, rs, fs, _ = loop(kp, m * bound, 0.3, f0, name=f"sweep{m}")
        sweep[m] = rms_after(ts, rs, fs, 0.15)
    stable = [m for m, e in sweep.items() if e < 0.02]
    unstable = [m for m, e in sweep.items() if e >= 0.02]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    ax[0].plot(t, ref, "k--", label="F_ref")
    ax[0].plot(t, force, label="F_in")
    ax[0].set_ylabel("force [N]")
    ax[0].legend()
    ax[0].set_title(f"PI force loop, 1 ms steps: G = {G:.0f} N·s/m, K = {K:.0f} N/m, RMS error {rms:.4f} N",
                    fontsize=9)
    ax[1].plot(t, [1e3 * xi for xi in xs])
    ax[1].set_ylabel("x_in [mm]")
    ax[1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(a.out / "force_loop.png", dpi=110)
    report(a.out, "force_loop", {
        "damping_G_N_s_per_m": round(G, 1),
        "stiffness_K_N_per_m": round(K, 1),
        "preload_N": round(f0, 4),
        "kp_m_per_N_s": kp,
        "ki_m_per_N_s2": ki,
        "stable_ki_below_at_this_kp_model": bound,
        "rms_error_N": round(rms, 5),
        "sweep_rms_error_N_by_multiple_of_the_bound": {m: round(e, 4) for m, e in sweep.items()},
        "stable_ki_measured_up_to": max(stable, default=0) * bound,
        "unstable_ki_measured_from": min(unstable) * bound if unstable else None,
        "plot": str(a.out / "force_loop.png"),
    })


if __name__ == "__main__":
    main()
