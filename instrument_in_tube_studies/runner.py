"""Runs a study on Dask (dask.distributed) and writes its results.

Each case is one task (`case.run_case`) in a worker process. The client writes each finished case
at once to `DIR/cases/<case_id>.parquet` (a one-row table, written to a temporary name and renamed,
so that a file is either complete or absent) and its kept outputs to `DIR/series/<case_id>.parquet`;
a rerun skips every case whose file exists, and an interrupted study loses only the cases that
were running. At the end the case files of the study are gathered into `DIR/results.parquet` (one
row per case, in the study's order) and the plots are drawn next to it.

Without a scheduler address the study runs on an embedded `LocalCluster` with one single-threaded
worker process per core, with the Dask settings of `CLUSTER_CONFIG`. A worker that dies (killed,
out of memory) loses its running case to the scheduler, which runs it again on another worker; as
results are keyed by case id, a case is written once whatever the number of attempts.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path
from typing import Callable

import pyarrow as pa
import pyarrow.parquet as pq

from .case import run_case
from .spec import Study

FIXED_COLUMNS = ("case_id", "case_index")


def case_file(out: Path, cid: str) -> Path:
    return out / "cases" / f"{cid}.parquet"


def _write_atomic(table: pa.Table, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)


def write_case(out: Path, study: Study, index: int, case: dict, result: dict) -> dict:
    """Writes the case's row (and its series) to its files; returns the row."""
    row = {"case_id": study.case_id(case), "case_index": index}
    row.update(case)
    for k, v in result.items():
        if k not in ("series",):
            row[k] = v
    series = result.get("series")
    if series:
        _write_atomic(pa.table(series), out / "series" / f"{row['case_id']}.parquet")
    _write_atomic(pa.Table.from_pylist([row]), case_file(out, row["case_id"]))
    return row


class Progress:
    """A one-line text progress bar on stderr."""

    def __init__(self, total: int, skipped: int, stream=sys.stderr):
        self.total, self.done, self.failed, self.stream = total, skipped, 0, stream
        self.t0 = time.perf_counter()
        self.show()

    def update(self, ok: bool) -> None:
        self.done += 1
        self.failed += 0 if ok else 1
        self.show()

    def show(self) -> None:
        n = 30
        k = int(n * self.done / self.total) if self.total else n
        el = time.perf_counter() - self.t0
        self.stream.write(f"\r[{'#' * k}{'.' * (n - k)}] {self.done}/{self.total} cases"
                          f" ({self.failed} failed) {el:6.1f} s")
        if self.done >= self.total:
            self.stream.write("\n")
        self.stream.flush()


# Dask settings of the embedded cluster. A case runs for a fraction of a second or more in a
# single-threaded worker process with a core of its own; Dask's defaults, made for many short tasks
# and for the dashboard, keep every process waking up and cost CPU time the cases would have
# (docs/benchmarks.md, "Parameter studies on Dask": on 2 cores, 74 ms of CPU per case of 0.24 s
# beside the cases with the defaults, 26 ms with these). A cluster started elsewhere (`--scheduler`) keeps its own settings;
# docs/studies.md gives the environment variables for `dask worker`.
CLUSTER_CONFIG = {
    # the statistical profiler samples the stacks of the worker's threads every 10 ms
    "distributed.worker.profile.enabled": False,
    # the event-loop health check of every scheduler, nanny and worker: every 20 ms
    "distributed.admin.tick.interval": "1s",
    # CPU, memory, network and disk samples for the dashboard: every 0.5 s
    "distributed.admin.system-monitor.interval": "5s",
    # the memory-limit checks (pause, spill, terminate) of workers and nannies: every 0.1 s
    "distributed.worker.memory.monitor-interval": "1s",
}


def local_cluster(n_workers: int | None = None):
    """A LocalCluster of `n_workers` (default: one per core) single-threaded worker processes,
    each under a nanny (which restarts a worker that dies), with CLUSTER_CONFIG (the nannies pass
    it to their worker processes)."""
    import dask
    from distributed import LocalCluster

    with dask.config.set(CLUSTER_CONFIG):
        return LocalCluster(n_workers=n_workers or os.cpu_count() or 1, threads_per_worker=1,
                            processes=True, dashboard_address=None)


def run_study(study: Study, out: str | Path, scheduler: str | None = None, client=None,
              n_workers: int | None = None, on_result: Callable | None = None,
              retry_failed: bool = False, progress: bool = True, plots: bool = True) -> dict:
    """Runs the cases of `study` that have no result in `out` yet; returns a summary
    {"cases", "submitted", "skipped", "failed", "wall_time"}. `client` (a distributed.Client)
    overrides `scheduler` (an address) and the embedded LocalCluster. `on_result(done, client)`
    is called after each case is written (tests use it to kill a worker mid-study)."""
    from distributed import Client, as_completed

    out = Path(out)
    (out / "cases").mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    ids = [study.case_id(c) for c in study.cases]
    todo = []
    for i, (cid, c) in enumerate(zip(ids, study.cases)):
        f = case_file(out, cid)
        if f.exists():
            if not retry_failed or pq.read_table(f, columns=["status"])["status"][0].as_py() == "ok":
                continue
        todo.append((i, c))
    skipped = len(study.cases) - len(todo)
    failed = 0
    rows: dict[str, dict] = {}  # the rows written by this run, by case id (gather reads the others)
    own_cluster = own_client = None
    if todo:
        if client is None:
            if scheduler:
                client = own_client = Client(scheduler)
            else:
                own_cluster = local_cluster(n_workers)
                client = own_client = Client(own_cluster)
        try:
            cfg = study.case_config()
            fmu = str(Path(study.fmu).resolve())
            futures = {}
            for i, c in todo:
                f = client.submit(run_case, fmu, cfg, c, key=f"case-{study.name}-{ids[i]}",
                                  pure=False, retries=study.retries)
                futures[f] = (i, c)
            bar = Progress(len(study.cases), skipped) if progress else None
            done = 0
            for f in as_completed(futures):
                i, c = futures.pop(f)
                try:
                    res = f.result()
                except Exception as e:  # noqa: BLE001 - e.g. the task failed on every worker
                    res = {"status": "failed", "message": f"task lost: {type(e).__name__}: {e}",
                           "wall_time": float("nan"), "cpu_time": float("nan"), "pid": -1}
                row = write_case(out, study, i, c, res)
                rows[row["case_id"]] = row
                done += 1
                failed += res["status"] != "ok"
                if bar:
                    bar.update(res["status"] == "ok")
                if on_result:
                    on_result(done, client)
        finally:
            if own_client is not None:
                own_client.close()
            if own_cluster is not None:
                own_cluster.close()
    table = gather(study, out, rows)
    if plots:
        from .plots import plot_study

        plot_study(study, table, out)
    return {"cases": len(study.cases), "submitted": len(todo), "skipped": skipped,
            "failed": failed, "failed_in_table": table["status"].to_pylist().count("failed"),
            "wall_time": time.perf_counter() - t0}


def gather(study: Study, out: Path, known: dict[str, dict] | None = None) -> pa.Table:
    """DIR/results.parquet from the case files of the study: one row per case of the study (a
    case file of another study in DIR is not taken), in the study's order. `known` holds rows
    just written (by case id): those are not read back."""
    known = known or {}
    rows = []
    for i, c in enumerate(study.cases):
        cid = study.case_id(c)
        if cid in known:
            rows.append(known[cid])
            continue
        f = case_file(out, cid)
        if f.exists():
            rows.append(pq.read_table(f).to_pylist()[0])
    cols: list[str] = list(FIXED_COLUMNS) + list(study.params)
    for r in rows:
        for k in r:
            if k not in cols and k not in ("status", "message", "wall_time", "cpu_time", "pid"):
                cols.append(k)
    cols += ["status", "message", "wall_time", "cpu_time", "pid"]
    data = {k: [r.get(k) for r in rows] for k in cols}
    schema = []
    for k in cols:
        if k in ("case_id", "status", "message"):
            schema.append(pa.field(k, pa.string()))
        elif k in ("case_index", "pid"):
            schema.append(pa.field(k, pa.int64()))
        else:
            schema.append(pa.field(k, pa.float64()))
    table = pa.table(data, schema=pa.schema(schema))
    tmp = out / ".results.parquet.tmp"
    pq.write_table(table, tmp)
    os.replace(tmp, out / "results.parquet")
    return table
