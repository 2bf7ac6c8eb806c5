#!/usr/bin/env python3
"""Draws the work-precision diagram of the benchmark (benches/work_precision.rs) from its CSV.

One log-log panel per scene: time of the run (CPU time of the integration, s; projected to the
whole duration for runs stopped by the wall-time budget, drawn as open markers) against its error
(the scene's target metric against the rtol 1e-9 reference on the same mesh), implicit and explicit
method, one line per variant; a dotted horizontal line marks real time (the scene's duration) and a
dashed vertical line the discretisation error of the shipped mesh (the "fine mesh" row of the CSV
carries the error of the reference against the 4x finer mesh). A last panel shows the free-falling
wire: tip error [m] against time for 1 s, ours (per mesh and tolerance) beside the peer codes.

Usage: plot_benchmarks.py [CSV] [PNG]   (defaults: docs/benchmarks.csv, docs/benchmarks.png)
"""

import csv
import math
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def num(row, key):
    """The CSV field as a float, or NaN when empty."""
    v = row.get(key, "")
    return float(v) if v not in ("", None) else math.nan


def finite_pos(*xs):
    """True when every value is a finite positive number (plottable on log axes)."""
    return all(math.isfinite(x) and x > 0 for x in xs)


def load(path):
    """Rows of the benchmark CSV as dicts."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def scene_panel(ax, key, rows):
    """Work-precision panel of one scene: CPU time vs target-metric error per method and variant."""
    groups = defaultdict(list)
    duration = None
    for r in rows:
        if r["role"] != "sweep":
            continue
        duration = num(r, "duration_s")
        groups[(r["variant"], r["method"])].append(r)
    markers = {"implicit": "o", "explicit": "s"}
    colors = {"shipped": "tab:blue", "elastic": "tab:orange"}
    for (variant, method), rs in sorted(groups.items()):
        pts = []
        for r in rs:
            err = num(r, "err_target")
            t = num(r, "projected_cpu_s")
            if finite_pos(err, t):
                pts.append((err, t, r["status"] == "ok", num(r, "rtol")))
        if not pts:
            continue
        pts.sort(key=lambda p: p[3], reverse=True)
        color = colors.get(variant, "tab:gray")
        ax.plot([p[0] for p in pts], [p[1] for p in pts], color=color, alpha=0.5,
                linestyle="-" if method == "implicit" else "--")
        for err, t, ok, rtol in pts:
            ax.plot(err, t, markers[method], color=color, markerfacecolor=color if ok else "none",
                    markersize=6)
            ax.annotate(f"{rtol:.0e}", (err, t), fontsize=6, xytext=(3, 3), textcoords="offset points")
        ax.plot([], [], markers[method], color=color, linestyle="-" if method == "implicit" else "--",
                label=f"{variant}, {method}")
    for r in rows:
        disc = num(r, "err_target")
        if r["role"] == "fine mesh" and finite_pos(disc):
            ax.axvline(disc, color="tab:green", linestyle="--", linewidth=1,
                       label=f"discretisation error, {r['variant']} mesh")
    if duration:
        ax.axhline(duration, color="k", linestyle=":", linewidth=1, label=f"real time ({duration:g} s)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_title(key, fontsize=10)
    ax.set_xlabel("error (target metric) vs rtol 1e-9 reference")
    ax.set_ylabel("CPU time [s] (open: projected, over budget)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def free_wire_panel(ax, rows):
    """Free-falling wire: tip error [m] against time for 1 s simulated, ours and the peers."""
    for r in rows:
        err = num(r, "tip_err_m")
        if r["section"] == "free_wire" and r["role"] == "sweep":
            t = num(r, "projected_cpu_s")
            if finite_pos(err, t):
                ax.plot(err, t, "o" if r["method"] == "implicit" else "s", color="tab:blue")
                ax.annotate(f"n={r['elements']} {float(r['rtol']):.0e}", (err, t), fontsize=6,
                            xytext=(3, 3), textcoords="offset points")
        elif r["section"] == "free_wire_peer":
            t = num(r, "wall_s")
            if finite_pos(err, t):
                ax.plot(err, t, "^", color="tab:red")
                ax.annotate(r["variant"], (err, t), fontsize=7, xytext=(3, -9), textcoords="offset points")
    ax.plot([], [], "o", color="tab:blue", label="ours (CPU time)")
    ax.plot([], [], "^", color="tab:red", label="peers (wall time, n = 40)")
    ax.axhline(0.1, color="k", linestyle=":", linewidth=1, label="10x real time")
    ax.axvline(1e-3, color="k", linestyle="--", linewidth=1, label="1 mm")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_title("free wire under gravity, 1 s", fontsize=10)
    ax.set_xlabel("tip error at t = 1 s [m] vs (0.7145, -0.3402) m")
    ax.set_ylabel("time for 1 s simulated [s]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def main(argv):
    """Reads the CSV, draws one panel per scene plus the free-wire panel, writes the PNG."""
    csv_path = Path(argv[1]) if len(argv) > 1 else ROOT / "docs" / "benchmarks.csv"
    png_path = Path(argv[2]) if len(argv) > 2 else csv_path.with_suffix(".png")
    rows = load(csv_path)
    scenes = defaultdict(list)
    for r in rows:
        if r["section"] == "work_precision":
            scenes[r["scene"]].append(r)
    has_free = any(r["section"].startswith("free_wire") for r in rows)
    n = len(scenes) + (1 if has_free else 0)
    if n == 0:
        print(f"{csv_path}: nothing to plot", file=sys.stderr)
        return 1
    cols = 2 if n > 1 else 1
    nrows = (n + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(6.5 * cols, 4.8 * nrows), squeeze=False)
    flat = [a for row in axes for a in row]
    for ax, (key, rs) in zip(flat, scenes.items()):
        scene_panel(ax, key, rs)
    if has_free:
        free_wire_panel(flat[len(scenes)], rows)
    for ax in flat[n:]:
        ax.axis("off")
    fig.suptitle("Work-precision: CPU time of the integration vs error (release build, one core)", fontsize=11)
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)
    print(f"wrote {png_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
