"""(e) The communication step does not change the result of a smooth input: 10 ms steps give the
same F_in as 1 ms steps, within 1 % in steady sliding, when the FMU extrapolates the sampled sine
(`input_interpolation = extrapolate`, fmpy's simulate_fmu without derivatives) and when the master
passes the input derivatives (fmi2SetRealInputDerivatives, the default `hold` convention). With
`hold` and no derivatives a sampled sine is a staircase, delayed by half a step; tests/input_convention.rs
checks the held and tiny-step cases."""

import numpy as np
import pytest

from conftest import DEFAULT_AMPLITUDE, DEFAULT_DURATION, DEFAULT_FREQUENCY, steady_sliding

EXTRAPOLATE = {"input_interpolation": 2}


@pytest.mark.parametrize("derivatives", [False, True], ids=["extrapolated", "input-derivatives"])
def test_10ms_steps_match_1ms_steps(simulate, simulate_with_derivatives, derivatives):
    args = (DEFAULT_AMPLITUDE, DEFAULT_FREQUENCY, DEFAULT_DURATION)
    if derivatives:
        coarse = simulate_with_derivatives(*args, 1e-2)
        fine = simulate_with_derivatives(*args, 1e-3)
    else:
        coarse = simulate(*args, 1e-2, start_values=EXTRAPOLATE)
        fine = simulate(*args, 1e-3, start_values=EXTRAPOLATE)
    tc, tf = coarse["time"], fine["time"]
    idx = np.searchsorted(tf, tc - 1e-9)
    assert np.allclose(tf[idx], tc, atol=1e-9), "the 10 ms points are 1 ms points"
    mask, _ = steady_sliding(tc, DEFAULT_AMPLITUDE, DEFAULT_FREQUENCY)
    assert mask.sum() > 50
    f1 = fine["F_in"][idx][mask]
    f10 = coarse["F_in"][mask]
    rel = np.abs(f10 - f1) / np.abs(f1)
    print(f"1 ms vs 10 ms ({'derivatives' if derivatives else 'extrapolated'}): max |dF_in|/F_in = {rel.max():.2e}")
    assert rel.max() <= 0.01
