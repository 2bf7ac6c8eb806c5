"""(c) The six load cells reproduce the platform wrench through the matrix A of Eq. 3.2, and
(d) in quasi-static sliding the wrench of the wire on the tube equals the sum of the wrenches
applied to the wire at its two ends (the way the thesis measured F_in and F_out)."""

import numpy as np

from conftest import sine_input


def matrix_a(a, b):
    """Eq. 3.2: [Fx, Fy, Fz, Mx, My, Mz] = A [F1 .. F6]."""
    return np.array(
        [
            [0, 0, 0, -1, -1, 0],
            [0, 0, 0, 0, 0, -1],
            [1, 1, 1, 0, 0, 0],
            [0, b, -b, 0, 0, 0],
            [-a, a, a, 0, 0, 0],
            [0, 0, 0, b, -b, 0],
        ],
        dtype=float,
    )


def vec(r, prefix):
    return np.stack([r[prefix + "_x"], r[prefix + "_y"], r[prefix + "_z"]], axis=1)


def cells(r):
    return np.stack([r[f"F_cell_{i}"] for i in range(1, 7)], axis=1)


def wrench(r):
    return np.concatenate([vec(r, "F_platform"), vec(r, "M_platform")], axis=1)


def cell_error(r, a, b):
    w = wrench(r)
    back = cells(r) @ matrix_a(a, b).T
    return np.linalg.norm(back - w, axis=1) / np.maximum(np.linalg.norm(w, axis=1), 1e-300)


def test_load_cells_reproduce_the_platform_wrench(default_run, start):
    err = cell_error(default_run, start["platform_a"], start["platform_b"])
    print(f"load cells: max relative error {err.max():.3e}")
    assert np.all(np.linalg.norm(wrench(default_run), axis=1) > 0)
    assert err.max() <= 1e-9


def test_load_cells_follow_the_platform_parameters(simulate, default_run):
    a, b = 0.08, 0.12
    r = simulate(0.02, 1.0, 0.2, 1e-3, start_values={"platform_a": a, "platform_b": b})
    err = cell_error(r, a, b)
    print(f"load cells (a = {a}, b = {b}): max relative error {err.max():.3e}")
    assert err.max() <= 1e-9
    # The wrench does not depend on the platform dimensions; the cell forces do.
    n = len(r)
    assert np.allclose(wrench(r), wrench(default_run[:n]), rtol=1e-12, atol=1e-15)
    assert not np.allclose(cells(r), cells(default_run[:n]), rtol=1e-3)


def test_quasi_static_wrench_balance(simulate, start):
    amplitude, frequency, duration = 2e-3, 0.2, 5.0
    r = simulate(amplitude, frequency, duration, 1e-3)
    phi = start["bend_angle"]
    # Exit tangent of the default single-bend tube (arc toward +Y from the +X entry): +Y at 90 deg.
    t_exit = np.array([np.cos(phi), np.sin(phi), 0.0])
    assert np.allclose(t_exit, [0.0, 1.0, 0.0], atol=1e-12)
    # Forces on the wire: the actuator's F_prox at the proximal end, the tip spring's F_out along
    # +t_exit at the tip, and the tube's -F_platform. Quasi-statically they sum to zero.
    f_prox, m_prox = vec(r, "F_prox"), vec(r, "M_prox")
    f_pl, m_pl = vec(r, "F_platform"), vec(r, "M_platform")
    f_tip = r["F_out"][:, None] * t_exit
    tip = np.stack([r["tip_x"], r["tip_y"], r["tip_z"]], axis=1)
    # The proximal end starts at the platform origin (the tube entry) and moves along +X by x_in.
    x_in = sine_input(amplitude, frequency, duration)["x_in"]
    assert len(x_in) == len(r)
    r_prox = np.stack([x_in, np.zeros_like(x_in), np.zeros_like(x_in)], axis=1)
    res_f = f_prox + f_tip - f_pl
    res_m = m_prox + np.cross(r_prox, f_prox) + np.cross(tip, f_tip) - m_pl
    err_f = np.linalg.norm(res_f, axis=1) / np.linalg.norm(f_pl, axis=1)
    err_m = np.linalg.norm(res_m, axis=1) / np.linalg.norm(m_pl, axis=1)
    print(
        f"wrench balance: force max {err_f.max():.2e} (median {np.median(err_f):.1e}), "
        f"moment max {err_m.max():.2e} (median {np.median(err_m):.1e})"
    )
    # Quasi-static balance at (almost) every sample; a slip event is a dynamic one (the tip speed
    # dips for one sample: the wire's inertia, which this balance leaves out), so single samples
    # may exceed 1 % (measured: one sample of 5001 at 1.3 %, t = 0.095 s) but none 5 %.
    assert np.quantile(err_f, 0.999) <= 0.01, r["time"][err_f.argmax()]
    assert np.quantile(err_m, 0.999) <= 0.01, r["time"][err_m.argmax()]
    assert err_f.max() <= 0.05 and err_m.max() <= 0.05, (err_f.max(), err_m.max())
    # The slide reverses: the platform sees both friction directions.
    assert r["F_in"].max() - r["F_in"].min() > 1.0
