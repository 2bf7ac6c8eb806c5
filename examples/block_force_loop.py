"""Model-based control on the transfer block: the PI force loop of force_loop.py tuned on the
block (`model = transfer_block`) and run unchanged on the full model.

The plant is identified on the block as force_loop.py identifies it (ΔF_in/v = G + K·t over slow
ramps), the gains chosen from the identified model (Kp = 0.2/(G + K·h), Ki a third of the unit-delay
model's stability bound), and the same loop, tracking F_0 + 1 N·sin(2π·1 Hz·t), run on both
models; the tracking error of each is reported.

Run from anywhere: `python examples/block_force_loop.py [--duration 2] [--out DIR]`; writes
block_force_loop.png and block_force_loop.json to DIR."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import arguments, report  # noqa: E402
from force_loop import H, identify, ki_bound, loop, rms_after  # noqa: E402

BLOCK = {"model": 2}


def main():
    a = arguments(__doc__.splitlines()[0], 2.0)
    G, K, f0 = identify(start_values=BLOCK)
    kp = 0.2 / (G + K * H)
    bound = ki_bound(G, K, kp)
    ki = bound / 3.0
    runs = {}
    for name, sv in (("transfer_block", BLOCK), ("full", {})):
        t, ref, force, xs = loop(kp, ki, a.duration, f0, name=name, start_values=sv)
        runs[name] = (t, ref, force, rms_after(t, ref, force))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    t, ref, _, _ = runs["full"]
    ax.plot(t, ref, "k--", label="F_ref")
    for name, (t, _, force, rms) in runs.items():
        ax.plot(t, force, label=f"F_in, {name} (RMS error {rms:.4f} N)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("force [N]")
    ax.legend(fontsize=8)
    ax.set_title(f"PI tuned on the block: G = {G:.0f} N·s/m, K = {K:.0f} N/m, Kp = {kp:.3g}, Ki = {ki:.3g}",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(a.out / "block_force_loop.png", dpi=110)
    report(a.out, "block_force_loop", {
        "block_damping_G_N_s_per_m": round(G, 1),
        "block_stiffness_K_N_per_m": round(K, 1),
        "preload_N": round(f0, 4),
        "kp_m_per_N_s": kp,
        "ki_m_per_N_s2": ki,
        "rms_error_N": {name: round(r[3], 5) for name, r in runs.items()},
        "plot": str(a.out / "block_force_loop.png"),
    })


if __name__ == "__main__":
    main()
