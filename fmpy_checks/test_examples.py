"""The examples of examples/ run as a user runs them: each script from a directory outside the
repository (they find the FMU through INSTRUMENT_IN_TUBE_FMU, as here, or the repository's
target/), shortened with --duration, writing its plot and summary to a temporary folder. Each
must exit with 0, draw its plot and meet its figure: the force loops track a 1 N, 1 Hz sine
within 0.02 N RMS, the rotation loop a π/2, 0.5 Hz sine within 0.05 rad RMS (in the quasi-static
mode the FMU picks from the declared input bandwidth, so the run takes seconds)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run_example(name, fmu_path, tmp_path, duration):
    out = tmp_path / "out"
    env = dict(os.environ, INSTRUMENT_IN_TUBE_FMU=str(fmu_path), MPLBACKEND="Agg")
    proc = subprocess.run(
        [sys.executable, str(ROOT / "examples" / f"{name}.py"), "--duration", str(duration), "--out", str(out)],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode == 0, f"{name}: exit {proc.returncode}\n{proc.stdout}\n{proc.stderr[-3000:]}"
    assert (out / f"{name}.png").stat().st_size > 10_000
    summary = json.loads((out / f"{name}.json").read_text())
    print(f"{name}: {summary}")
    return summary


def test_force_loop(fmu_path, tmp_path):
    s = run_example("force_loop", fmu_path, tmp_path, 1.5)
    assert s["rms_error_N"] < 0.02
    assert 0 < s["stable_ki_below_at_this_kp_model"] <= s["stable_ki_measured_up_to"]
    assert s["unstable_ki_measured_from"] is not None


def test_rotation_loop(fmu_path, tmp_path):
    s = run_example("rotation_loop", fmu_path, tmp_path, 1.5)
    assert 0.8 < s["plant_gain_rad_per_rad"] < 1.1
    assert s["rms_error_rad"] < 0.05


def test_libcosim_force_loop(fmu_path, tmp_path):
    pytest.importorskip("libcosimpy")
    s = run_example("libcosim_force_loop", fmu_path, tmp_path, 1.0)
    assert s["rms_error_N"] < 0.02


def test_block_force_loop(fmu_path, tmp_path):
    """The PI loop tuned on the transfer block tracks the 1 N sine on both models."""
    s = run_example("block_force_loop", fmu_path, tmp_path, 1.5)
    assert s["rms_error_N"]["transfer_block"] < 0.1, s
    assert s["rms_error_N"]["full"] < 0.1, s
