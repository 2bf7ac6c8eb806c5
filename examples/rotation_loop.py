"""Closed-loop tip-angle control through fmpy's FMU2Slave: a velocity-form PI controller commands
the proximal rotation theta_in so that the tip angle theta_out follows a reference, at 1 ms
communication steps, with the FMU in its quasi-static mode.

The rotation of the default scene is far below its lowest natural frequency (228 Hz), so the
example sets `quasi_static = auto` and declares `input_bandwidth = 2` Hz: the FMU picks the
quasi-static mode at initialisation (f_input ≤ f1/10), about 80× faster than the dynamic one
and within 1 % of it (tests/fmu_quasi_static.rs); the dynamic mode of this rotation runs at
about 0.07× real time.

The plant, seen from the controller: once the wire has wound up against the wall friction, the
tip turns with the proximal end, dθ_out/dθ_in ≈ 1 (measured below), behind a friction lag. The
controller sets θ_in,k+1 = θ_in,k + Kp·(e_k − e_{k−1}) + Ki·h·e_k with e = θ_ref − θ_out and passes
the increment's rate as the input derivative. With a unit gain and the one-step delay of the
loop, the error obeys e_{k+1} = (1 − a − b)·e_k + a·e_{k−1}, a = g·Kp, b = g·Ki·h (g the plant
gain): stable for 0 ≤ a < 1, 0 < b < 2(1 − a). The example uses a = 0.2, b = 0.3.

Run from anywhere: `python examples/rotation_loop.py [--duration 2] [--out DIR]`; writes
rotation_loop.png and rotation_loop.json to DIR."""

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import Plant, arguments, report  # noqa: E402

H = 1e-3
QUASI_STATIC = {"quasi_static": 1, "input_bandwidth": 2.0}  # 1 = auto (Enumeration Fidelity)


def plant_gain(rate=1.0, duration=0.4) -> float:
    """dθ_out/dθ_in over the second half of a ramp of `rate` rad/s (after the wind-up)."""
    p = Plant(H, QUASI_STATIC, name="gain")
    theta, rows = 0.0, []
    for _ in range(int(duration / H)):
        y = p.step(theta_in=theta, dtheta_in=rate)
        theta += rate * H
        rows.append((theta, y["theta_out"]))
    p.close()
    (a0, b0), (a1, b1) = rows[len(rows) // 2], rows[-1]
    return (b1 - b0) / (a1 - a0)


def main():
    a = arguments(__doc__.splitlines()[0], 2.0)
    g = plant_gain()
    kp, ki = 0.2 / g, 0.3 / (g * H)
    p = Plant(H, QUASI_STATIC, name="rotation_loop")
    n = int(round(a.duration / H))
    amp, freq = math.pi / 2, 0.5
    t, ref, out, cmd = [], [], [], []
    theta, e_prev = 0.0, 0.0
    for k in range(n):
        tk = k * H
        e = amp * math.sin(2 * math.pi * freq * tk) - p.y["theta_out"]
        step = kp * (e - e_prev) + ki * H * e
        e_prev = e
        y = p.step(theta_in=theta, dtheta_in=step / H)
        theta += step
        t.append(tk + H)
        ref.append(amp * math.sin(2 * math.pi * freq * (tk + H)))
        out.append(y["theta_out"])
        cmd.append(theta)
    p.close()
    tail = [i for i, tk in enumerate(t) if tk > 0.5]
    rms = math.sqrt(sum((out[i] - ref[i]) ** 2 for i in tail) / len(tail))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, ref, "k--", label="θ_ref")
    ax.plot(t, out, label="θ_out (tip)")
    ax.plot(t, cmd, label="θ_in (command)", alpha=0.7)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("angle [rad]")
    ax.legend()
    ax.set_title(f"PI tip-angle loop, quasi-static, 1 ms steps: gain {g:.3f}, RMS error {rms:.4f} rad")
    fig.tight_layout()
    fig.savefig(a.out / "rotation_loop.png", dpi=110)
    report(a.out, "rotation_loop", {
        "plant_gain_rad_per_rad": round(g, 4),
        "kp": kp,
        "ki_per_s": ki,
        "stable_kp_below": 1 / g,
        "stable_ki_below_at_this_kp": 2 * (1 - g * kp) / (g * H),
        "rms_error_rad": round(rms, 5),
        "peak_command_over_reference": round(max(abs(c) for c in cmd) / amp, 4),
        "plot": str(a.out / "rotation_loop.png"),
    })


if __name__ == "__main__":
    main()
