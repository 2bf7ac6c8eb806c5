"""Plots of each metric against the swept parameters, written next to results.parquet as
`<metric>.png`: a line for one parameter; a heat map for two on a grid (one panel per value of a
third, the further ones held at their first value); a scatter per parameter for Latin-hypercube
and list studies. Failed cases are left out (blank cells)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

NOT_METRICS = {"case_id", "case_index", "status", "message", "wall_time", "cpu_time", "pid", "capstan_strokes"}


def metric_columns(study, table) -> list[str]:
    return [c for c in table.column_names if c not in NOT_METRICS and c not in study.params]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_study(study, table, out: Path) -> list[Path]:
    plt = _plt()
    rows = table.to_pylist()
    ok = [r for r in rows if r["status"] == "ok"]
    paths = []
    for m in metric_columns(study, table):
        fig = _plot_metric(plt, study, ok, m)
        if fig is None:
            continue
        p = Path(out) / f"{m}.png"
        fig.suptitle(f"{study.name}: {m}", fontsize=10)
        fig.savefig(p, dpi=100)
        plt.close(fig)
        paths.append(p)
    if "zeta" in table.column_names and "input.vc_over_va" in study.params:
        paths.append(_zeta_against_eq_5_14(plt, study, ok, Path(out)))
    return paths


def _zeta_against_eq_5_14(plt, study, ok, out: Path) -> Path:
    """zeta over v_c/v_a, a line per value of the other swept parameter(s), with Eq. 5.14."""
    x = "input.vc_over_va"
    others = [p for p in study.params if p != x]
    fig, ax = plt.subplots(figsize=(5.5, 3.8), layout="constrained")
    groups: dict[tuple, list] = {}
    for r in ok:
        groups.setdefault(tuple(r[p] for p in others), []).append(r)
    for key, rs in sorted(groups.items()):
        rs.sort(key=lambda r: r[x])
        label = ", ".join(f"{p} = {v:.3g}" for p, v in zip(others, key)) or "simulated"
        ax.plot([r[x] for r in rs], [_val(r, "zeta") for r in rs], "o-", ms=4, label=label)
    xs = np.linspace(0.0, max(c[x] for c in study.cases), 200)
    ax.plot(xs, 1.0 / np.sqrt(1.0 + xs**2), "k--", label="Eq. 5.14: 1/sqrt(1 + (v_c/v_a)^2)")
    ax.set_xlabel("v_c / v_a")
    ax.set_ylabel("|zeta| (mean over the steady strokes)")
    ax.legend(fontsize=7)
    fig.suptitle(f"{study.name}: zeta against Eq. 5.14", fontsize=10)
    p = out / "zeta_against_eq_5_14.png"
    fig.savefig(p, dpi=100)
    plt.close(fig)
    return p


def _val(r, m):
    v = r.get(m)
    return math.nan if v is None else float(v)


def _plot_metric(plt, study, ok, m):
    ps = study.params
    if not ok:
        return None
    if study.method != "grid" or len(ps) == 1:
        if len(ps) == 1:
            fig, ax = plt.subplots(figsize=(5, 3.5), layout="constrained")
            pts = sorted((r[ps[0]], _val(r, m)) for r in ok)
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-" if study.method == "grid" else "o")
            ax.set_xlabel(ps[0])
            ax.set_ylabel(m)
            return fig
        fig, axs = plt.subplots(1, len(ps), figsize=(3.5 * len(ps), 3.2), squeeze=False,
                                layout="constrained")
        for ax, p in zip(axs[0], ps):
            ax.plot([r[p] for r in ok], [_val(r, m) for r in ok], "o", ms=3)
            ax.set_xlabel(p)
            ax.set_ylabel(m)
        return fig
    x, y = ps[0], ps[1]
    xs = sorted({r[x] for r in ok} | {c[x] for c in study.cases})
    ys = sorted({c[y] for c in study.cases})
    facet = ps[2] if len(ps) > 2 else None
    fvals = sorted({c[facet] for c in study.cases}) if facet else [None]
    rest = {p: min(c[p] for c in study.cases) for p in ps[3:]}
    fig, axs = plt.subplots(1, len(fvals), figsize=(3.6 * len(fvals) + 1.0, 3.4), squeeze=False,
                            layout="constrained")
    vals = [_val(r, m) for r in ok]
    finite = [v for v in vals if math.isfinite(v)]
    # The colour scale spans the 10th-90th percentile, so that a few outliers do not flatten the
    # surface; the values are printed in the cells either way.
    if len(finite) >= 10:
        vmin, vmax = (float(v) for v in np.percentile(finite, [10, 90]))
    else:
        vmin, vmax = (min(finite), max(finite)) if finite else (0.0, 1.0)
    if vmax <= vmin:
        vmax = vmin + 1e-12
    im = None
    for ax, fv in zip(axs[0], fvals):
        z = np.full((len(ys), len(xs)), np.nan)
        for r in ok:
            if facet and r[facet] != fv:
                continue
            if any(r[p] != v for p, v in rest.items()):
                continue
            z[ys.index(r[y]), xs.index(r[x])] = _val(r, m)
        im = ax.imshow(z, origin="lower", aspect="auto", vmin=vmin, vmax=vmax, cmap="viridis",
                       extent=None)
        ax.set_xticks(range(len(xs)), [f"{v:.3g}" for v in xs], fontsize=7)
        ax.set_yticks(range(len(ys)), [f"{v:.3g}" for v in ys], fontsize=7)
        for (j, i), v in np.ndenumerate(z):
            if math.isfinite(v):
                light = (v - vmin) / (vmax - vmin) > 0.6  # viridis is light at the top
                ax.text(i, j, f"{v:.3g}", ha="center", va="center", fontsize=6,
                        color="k" if light else "w")
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        if facet:
            ax.set_title(f"{facet} = {fv:.3g}", fontsize=8)
    fig.colorbar(im, ax=axs[0].tolist(), label=m, extend="both" if len(finite) >= 10 else "neither")
    return fig
