"""Fits the transfer block's corrections (src/transfer_block/params.rs, `Corrections`) to
full-model runs of the identification studies and writes the table the FMU ships,
resources/transfer_block_table.json (docs/transfer_block.md).

    python scripts/fit_transfer_block.py out/transfer_block_fit_translation_full \
        out/transfer_block_fit_rotation_full [--out resources/transfer_block_table.json]

The two study directories are the results of studies/transfer_block_fit_{translation,rotation}_full.toml
(the same Latin hypercube, 48 points of seed 1, cases paired by case_index; a case the full model
fails is left out). Per case:
- wrap: the steady-sliding ln(F_in/F_out) over mu*theta, both directions averaged (the table
  interpolates it through the deficit angle (1 - wrap)*theta, src/transfer_block/table.rs);
- compliance: the least-squares slope of x_out - x_in over the mean tension of the bend,
  F_out*(e^a - 1)/a with a = ln(F_in/F_out), against theta/(R k);
- rolling: the factor on delta_c = mu (r_a - r_o) that minimises the block's M_in RMS against the
  full model's rotation run, the block simulated by the FMU itself (model = transfer_block, the
  point's corrections as a one-entry table in the extracted FMU's resources): a scan of 25
  values from 0.5 to 4 and a golden-section search about the best (the elements creep with the
  regularised friction, so the torque is no elastic secant); the secant estimate, the elastic
  rolling stiffness r_o^2 T theta/(r_a - r_o) over the least-squares slope of M_in against
  theta_out, is printed beside it;
- static_ratio: F_in/F_out at t = 0; presliding: 1 (not identified).
The wall stiffness k, the wire diameter and k_sp are the default scene's (the studies do not
sweep them)."""

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

ROTATION = {"shape": "sine", "axis": "rotation", "amplitude": math.pi / 2, "frequency": 2.0}
STEP, STOP, T_MIN_ROT = 1e-3, 1.0, 0.25

K_WALL = 2.0e4  # N/m^2, the default scene's wall stiffness
R_O = 0.25e-3  # m, the default scene's wire radius
K_SP = 120.0  # N/m, the default scene's tip spring


def cases(study_dir: Path):
    """(case_index -> (parameters, series)) of the study's finished cases."""
    rows = pq.read_table(study_dir / "results.parquet").to_pylist()
    out = {}
    for r in rows:
        if r["status"] != "ok":
            continue
        s = pq.read_table(study_dir / "series" / f"{r['case_id']}.parquet").to_pydict()
        out[r["case_index"]] = (r, {k: np.asarray(v) for k, v in s.items()})
    return out


def fit_case(p, tr, rot):
    R, th, mu = p["bend_radius"], p["bend_angle"], p["mu"]
    clearance = p["tube_inner_radius"] - R_O
    t, xin, xout, fin, fout = (tr[k] for k in ("time", "x_in", "x_out", "F_in", "F_out"))
    v = np.gradient(xin, t)
    steady = (t > 0.5) & (np.abs(v) > 0.5 * np.abs(v).max())
    a = np.log(fin / fout)
    wrap = 0.5 * (-a[steady & (v > 0)].mean() + a[steady & (v < 0)].mean()) / (mu * th)
    growth = np.where(np.abs(a) > 1e-8, np.expm1(a) / np.where(a == 0, 1, a), 1.0)
    mean_t = fout * growth
    sel = t > 0.5
    slope = np.linalg.lstsq(np.vstack([mean_t[sel], np.ones(sel.sum())]).T, (xout - xin)[sel], rcond=None)[0][0]
    compliance = slope / (th / (R * K_WALL))
    tr_, thout, m_in = rot["time"], rot["theta_out"], rot["M_in"]
    sel = tr_ > 0.25
    k_r = np.linalg.lstsq(np.vstack([thout[sel], np.ones(sel.sum())]).T, m_in[sel], rcond=None)[0][0]
    tension = rot["F_out"][0]
    rolling = (R_O ** 2 * tension * th / clearance) / k_r
    point = {
        "bend_radius": R,
        "bend_angle": th,
        "clearance": clearance,
        "ei": p["E"] * math.pi * R_O ** 4 / 4.0,
        "mu": mu,
        "preload": K_SP * p["spring_extension"],
    }
    corr = {
        "compliance": float(compliance),
        "presliding": 1.0,
        "rolling": float(rolling),
        "static_ratio": float(fin[0] / fout[0]),
        "wrap": float(wrap),
    }
    return point, corr


def block_m_in_error(unzipdir, p, point, corr, rot, rolling):
    """The block's M_in relative RMS against the full model's rotation run `rot` with the
    corrections `corr` but `rolling`."""
    from instrument_in_tube_studies.case import profile, simulate

    table = {"description": "one point of the rolling fit",
             "entries": [{"point": point, "corrections": dict(corr, rolling=float(rolling))}]}
    (Path(unzipdir) / "resources" / "transfer_block_table.json").write_text(json.dumps(table))
    n = int(round(STOP / STEP))
    t = np.arange(n + 1) * STEP
    x_in, th_in, _, _ = profile(ROTATION, t, 2 * R_O)
    sv = {"model": 2, "input_interpolation": 2}
    sv.update({k: p[k] for k in ("bend_radius", "bend_angle", "tube_inner_radius", "E", "mu",
                                 "spring_extension")})
    r = simulate(unzipdir, n, STEP, x_in, th_in, sv, ["M_in"], [])
    m_full = np.interp(r["time"], rot["time"], rot["M_in"])
    sel = r["time"] > T_MIN_ROT
    return math.sqrt(np.mean((r["M_in"][sel] - m_full[sel]) ** 2) / np.mean(m_full[sel] ** 2))


def fit_rolling(unzipdir, p, point, corr, rot):
    """The rolling factor minimising the block's M_in RMS (scan, then golden section)."""
    err = lambda r: block_m_in_error(unzipdir, p, point, corr, rot, r)  # noqa: E731
    grid = np.exp(np.linspace(math.log(0.5), math.log(4.0), 25))
    e = [err(r) for r in grid]
    i = int(np.argmin(e))
    lo, hi = math.log(grid[max(i - 1, 0)]), math.log(grid[min(i + 1, len(grid) - 1)])
    g = (math.sqrt(5) - 1) / 2
    a, b = hi - g * (hi - lo), lo + g * (hi - lo)
    fa, fb = err(math.exp(a)), err(math.exp(b))
    for _ in range(12):
        if fa < fb:
            hi, b, fb = b, a, fa
            a = hi - g * (hi - lo)
            fa = err(math.exp(a))
        else:
            lo, a, fa = a, b, fb
            b = lo + g * (hi - lo)
            fb = err(math.exp(b))
    best = min([(e[i], grid[i]), (fa, math.exp(a)), (fb, math.exp(b))])
    return best[1], best[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("translation", type=Path)
    ap.add_argument("rotation", type=Path)
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent.parent / "resources"
                    / "transfer_block_table.json")
    ap.add_argument("--fmu", type=Path, default=None,
                    help="the packed FMU whose block the rolling fit runs (default: the studies')")
    a = ap.parse_args()
    import tempfile

    from fmpy import extract
    from instrument_in_tube_studies.spec import default_fmu

    unzipdir = tempfile.mkdtemp(prefix="tb_fit_")
    extract(str(a.fmu or default_fmu()), unzipdir=unzipdir)
    tr, rot = cases(a.translation), cases(a.rotation)
    entries = []
    for k in sorted(set(tr) & set(rot)):
        point, corr = fit_case(tr[k][0], tr[k][1], rot[k][1])
        secant = corr["rolling"]
        corr["rolling"], e = fit_rolling(unzipdir, tr[k][0], point, corr, rot[k][1])
        print(f"case {k}: rolling {corr['rolling']:.4g} (M_in RMS {100 * e:.2f} %; secant {secant:.4g})")
        if not all(math.isfinite(v) and v > 0 for v in corr.values()):
            print(f"case {k}: skipped, a correction is not positive: {corr}")
            continue
        entries.append({"point": point, "corrections": corr})
        print(f"case {k}: " + ", ".join(f"{n} {v:.4g}" for n, v in corr.items()))
    table = {
        "description": f"fitted by scripts/fit_transfer_block.py to the full-model runs of {len(entries)} points of "
                       "studies/transfer_block_fit_{translation,rotation}_full.toml (quasi-static, "
                       "20 mm 1 Hz translation sine and pi/2 2 Hz rotation sine on the default scene "
                       "with the swept bend radius, wrap angle, clearance, E, mu and spring extension)",
        "entries": entries,
    }
    a.out.write_text(json.dumps(table, indent=1) + "\n")
    print(f"{len(entries)} entries -> {a.out}")


if __name__ == "__main__":
    main()
