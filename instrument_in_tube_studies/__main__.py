"""Command line: `python -m instrument_in_tube_studies run STUDY.toml --out DIR [--scheduler ADDRESS]`."""

from __future__ import annotations

import argparse
import sys

from .spec import StudyError, load


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m instrument_in_tube_studies",
                                 description="Parameter studies of the InstrumentInTube FMU on Dask")
    sub = ap.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a study (skips the cases DIR already has)")
    run.add_argument("study", help="the study file (TOML)")
    run.add_argument("--out", required=True, help="output directory (results.parquet, plots, cases/)")
    run.add_argument("--scheduler", default=None,
                     help="address of an existing Dask scheduler (default: a LocalCluster, one worker per core)")
    run.add_argument("--workers", type=int, default=None, help="workers of the LocalCluster (default: cores)")
    run.add_argument("--retry-failed", action="store_true", help="run the failed cases again")
    run.add_argument("--no-plots", action="store_true", help="write the table only")
    chk = sub.add_parser("check", help="validate a study file and print its cases")
    chk.add_argument("study")
    a = ap.parse_args(argv)
    try:
        study = load(a.study)
    except StudyError as e:
        print(f"{a.study}: {e}", file=sys.stderr)
        return 2
    if a.command == "check":
        print(f"{study.name}: {len(study.cases)} cases over {', '.join(study.params)}; FMU {study.fmu}")
        return 0
    from .runner import run_study

    s = run_study(study, a.out, scheduler=a.scheduler, n_workers=a.workers,
                  retry_failed=a.retry_failed, plots=not a.no_plots)
    print(f"{study.name}: {s['cases']} cases, {s['submitted']} run, {s['skipped']} already done, "
          f"{s['failed']} of them failed ({s['failed_in_table']} failed in the table), {s['wall_time']:.1f} s -> {a.out}/results.parquet")
    return 0


if __name__ == "__main__":
    sys.exit(main())
