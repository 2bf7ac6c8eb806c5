"""The PI force loop of force_loop.py through another master: libcosim (`libcosimpy`, the Open
Simulation Platform's co-simulation library). libcosim sets input values only (no input
derivatives), so the controller's speed command becomes a new x_in at every 1 ms step; with the
FMU's default `input_interpolation = hold` the proximal end joins each new value with the 1 ms
blend of `input_smoothing`, a staircase smoothed and delayed by about half a step plus 2 ms. The
plant identification and the gains are those of force_loop.py (identified through fmpy, a third
of the model's stability bound); the extra delay of the staircase costs some tracking accuracy.

Run from anywhere: `python examples/libcosim_force_loop.py [--duration 2] [--out DIR]`; writes
libcosim_force_loop.png and libcosim_force_loop.json to DIR."""

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import arguments, fmu_path, report  # noqa: E402
from force_loop import H, identify, ki_bound  # noqa: E402


def main():
    from fmpy import read_model_description
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    a = arguments(__doc__.splitlines()[0], 2.0)
    path = fmu_path()
    vr = {v.name: v.valueReference for v in read_model_description(str(path)).modelVariables}
    execution = CosimExecution.from_step_size(step_size=int(round(H * 1e9)))  # ns
    slave = execution.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(path), instance_name="wire"))
    inputs = CosimManipulator.create_override()
    execution.add_manipulator(manipulator=inputs)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    assert execution.step(), "first step"  # initialises and takes the first 1 ms with x_in = 0
    f0 = observer.last_real_values(slave, [vr["F_in"]])[0]
    G, K, _ = identify()
    kp = 0.2 / (G + K * H)
    ki = ki_bound(G, K, kp) / 3.0
    n = int(round(a.duration / H))
    t, ref, force = [], [], []
    x, v, e_prev = 0.0, 0.0, 0.0
    for k in range(1, n):
        tk = k * H
        e = f0 + math.sin(2 * math.pi * tk) - observer.last_real_values(slave, [vr["F_in"]])[0]
        v += -kp * (e - e_prev) - ki * H * e
        e_prev = e
        x += v * H
        inputs.slave_real_values(slave, [vr["x_in"]], [x])
        assert execution.step(), f"libcosim step {k} failed"
        t.append(tk + H)
        ref.append(f0 + math.sin(2 * math.pi * (tk + H)))
        force.append(observer.last_real_values(slave, [vr["F_in"]])[0])
    tail = [i for i, tk in enumerate(t) if tk > 0.5]
    rms = math.sqrt(sum((force[i] - ref[i]) ** 2 for i in tail) / len(tail))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(t, ref, "k--", label="F_ref")
    ax.plot(t, force, label="F_in (libcosim)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("force [N]")
    ax.legend()
    ax.set_title(f"PI force loop through libcosim, 1 ms steps: RMS error {rms:.4f} N")
    fig.tight_layout()
    fig.savefig(a.out / "libcosim_force_loop.png", dpi=110)
    report(a.out, "libcosim_force_loop", {
        "preload_N": round(f0, 4),
        "kp_m_per_N_s": kp,
        "ki_m_per_N_s2": ki,
        "rms_error_N": round(rms, 5),
        "plot": str(a.out / "libcosim_force_loop.png"),
    })


if __name__ == "__main__":
    main()
