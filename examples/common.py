"""Shared by the examples: where the packed FMU is, a thin plant wrapper around fmpy's FMU2Slave,
the command line (--duration, --out) and the summary each example prints and writes.

The FMU is `$INSTRUMENT_IN_TUBE_FMU` if set, else `<target>/fmu/InstrumentInTube.fmu` with
`<target>` = `$CARGO_TARGET_DIR` or the repository's `target/`; build it with
`cargo run --release --bin package-fmu` in the repository. Nothing depends on the current
directory, so the examples run from anywhere."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def fmu_path() -> Path:
    override = os.environ.get("INSTRUMENT_IN_TUBE_FMU")
    if override:
        path = Path(override).expanduser().resolve()
    else:
        target = os.environ.get("CARGO_TARGET_DIR")
        target = Path(target) if target else REPO / "target"
        if not target.is_absolute():
            target = REPO / target
        path = target / "fmu" / "InstrumentInTube.fmu"
    if not path.is_file():
        sys.exit(f"{path} not found: build it with `cargo run --release --bin package-fmu` in {REPO}, "
                 "or point INSTRUMENT_IN_TUBE_FMU at it")
    return path


def arguments(description: str, duration: float) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--duration", type=float, default=duration, help=f"simulated time [s] (default {duration})")
    p.add_argument("--out", type=Path, default=REPO / "out" / "examples",
                   help="folder for the plot and the summary (default: out/examples in the repository)")
    a = p.parse_args()
    a.out = a.out.expanduser().resolve()
    a.out.mkdir(parents=True, exist_ok=True)
    return a


def report(out: Path, name: str, summary: dict) -> None:
    """Prints the summary and writes it to `<out>/<name>.json`."""
    for k, v in summary.items():
        print(f"{k}: {v}")
    (out / f"{name}.json").write_text(json.dumps(summary, indent=1) + "\n")


class Plant:
    """The FMU as a controller sees it: `step(x_in=…, dx_in=…, theta_in=…, dtheta_in=…)` sets the
    inputs (and, when given, their first derivatives, so that the proximal end moves as a ramp
    within the step) and advances one communication step `h`; it returns the outputs as a dict."""

    def __init__(self, h: float, start_values: dict | None = None, name: str = "plant"):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        path = str(fmu_path())
        md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        self.outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.h, self.t = h, 0.0
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for k, v in (start_values or {}).items():
            if self.types[k] in ("Integer", "Enumeration"):
                self.fmu.setInteger([self.vr[k]], [int(v)])
            else:
                self.fmu.setReal([self.vr[k]], [float(v)])
        self.fmu.exitInitializationMode()
        self.y = self.read()

    def read(self) -> dict:
        return dict(zip(self.outputs, self.fmu.getReal([self.vr[n] for n in self.outputs])))

    def step(self, x_in=None, dx_in=None, theta_in=None, dtheta_in=None) -> dict:
        for name, value, rate in (("x_in", x_in, dx_in), ("theta_in", theta_in, dtheta_in)):
            if value is not None:
                self.fmu.setReal([self.vr[name]], [value])
            if rate is not None:
                self.fmu.setRealInputDerivatives([self.vr[name]], [1], [rate])
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=self.h)
        self.t += self.h
        self.y = self.read()
        return self.y

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
