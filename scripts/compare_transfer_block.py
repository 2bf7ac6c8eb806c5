"""The transfer block against the full model on the held-out studies
(studies/transfer_block_heldout_*_{full,block}.toml, cases paired by case_index): per case and as
the worst case, F_in relative RMS, x_out RMS and largest difference (translation), M_in relative RMS
and theta_out's largest difference (rotation), zeta (combined). Prints a Markdown table
(docs/transfer_block.md, *Held-out accuracy*).

    python scripts/compare_transfer_block.py out/transfer_block_heldout   # the prefix of the six dirs
    python scripts/compare_transfer_block.py out/transfer_block_fit --inputs combined   # zeta on the fit set
    python scripts/compare_transfer_block.py out/transfer_block_heldout --reference converged   # against
        # the full model on the converged mesh (studies/transfer_block_heldout_*_converged.toml)
"""

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fit_transfer_block import cases  # noqa: E402

T_MIN = {"translation": 0.5, "rotation": 0.25, "combined": 0.25}


def rel_rms(a, b):
    return math.sqrt(np.mean((a - b) ** 2) / np.mean(b ** 2))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("prefix")
    ap.add_argument("--inputs", nargs="+", choices=list(T_MIN), default=list(T_MIN),
                    help="the inputs compared (the dirs PREFIX_<input>_{full,block})")
    ap.add_argument("--reference", default="full",
                    help="the full model's dirs PREFIX_<input>_<REFERENCE> (default full; converged: "
                         "the 48-element line-contact mesh)")
    a = ap.parse_args()
    print("| input | case | R [m] | θ [rad] | r_a [mm] | E [GPa] | μ | e₀ [mm] | F_in RMS | x_out RMS [mm] | x_out max [mm] | M_in RMS | θ_out max [rad] | ζ full | ζ block |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    worst = {}
    for axis in a.inputs:
        full = cases(Path(f"{a.prefix}_{axis}_{a.reference}"))
        block = cases(Path(f"{a.prefix}_{axis}_block"))
        for k in sorted(set(full) & set(block)):
            (p, f), (pb, b) = full[k], block[k]
            m = f["time"] > T_MIN[axis]
            row = {}
            if axis in ("translation", "combined"):
                row["F_in RMS"] = rel_rms(b["F_in"][m], f["F_in"][m])
            if axis == "translation":
                d = b["x_out"][m] - f["x_out"][m]
                row["x_out RMS"] = math.sqrt(np.mean(d ** 2)) * 1e3
                row["x_out max"] = np.abs(d).max() * 1e3
            if axis == "rotation":
                row["M_in RMS"] = rel_rms(b["M_in"][m], f["M_in"][m])
                row["θ_out max"] = np.abs(b["theta_out"][m] - f["theta_out"][m]).max()
            if axis == "combined":
                row["ζ full"], row["ζ block"] = p["zeta"], pb["zeta"]
                row["ζ diff"] = abs(p["zeta"] - pb["zeta"])
            for n, v in row.items():
                if n not in ("ζ full", "ζ block"):
                    lo, hi = worst.get((axis, n), (math.inf, 0.0))
                    worst[(axis, n)] = (min(lo, v), max(hi, v))

            def cell(n, pct=False):
                if n not in row:
                    return "–"
                return f"{100 * row[n]:.2f} %" if pct else f"{row[n]:.3f}"

            print(f"| {axis} | {k} | {p['bend_radius']:.3f} | {p['bend_angle']:.3f} | {1e3 * p['tube_inner_radius']:.2f} "
                  f"| {p['E'] / 1e9:.0f} | {p['mu']:.3f} | {1e3 * p['spring_extension']:.1f} | {cell('F_in RMS', True)} "
                  f"| {cell('x_out RMS')} | {cell('x_out max')} | {cell('M_in RMS', True)} | {cell('θ_out max')} "
                  f"| {cell('ζ full')} | {cell('ζ block')} |")
        missing = (set(full) ^ set(block))
        if missing:
            print(f"\n(cases not in both: {sorted(missing)})\n")
    print()
    print("| measure | worst case | range over the cases |")
    print("|---|---:|---:|")
    for (axis, n), (lo, hi) in worst.items():
        unit = " [mm]" if "x_out" in n else " [rad]" if "θ" in n else ""
        if "RMS" in n and "x_out" not in n:
            print(f"| {axis}: {n} | {100 * hi:.2f} % | {100 * lo:.2f}–{100 * hi:.2f} % |")
        else:
            print(f"| {axis}: {n}{unit} | {hi:.4f} | {lo:.4f}–{hi:.4f} |")


if __name__ == "__main__":
    main()
