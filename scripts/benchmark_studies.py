"""Benchmark of the parameter-study runner (docs/benchmarks.md, "Parameter studies on Dask").

N cases of the default scene (x_in = 20 mm sin(2 pi 1 Hz t), the README's run, shortened to
--duration seconds, 1 ms communication steps; mu swept over 0.1-0.5) are run

1. sequentially in this process (a loop over the same `run_case` the workers execute: the FMU
   loaded once and reset between cases, the communication loop, the metrics), and
2. as a study on a LocalCluster of --workers single-threaded worker processes
   (`run_study`, results written per case, the table and no plots).

Both are timed warm: the loop after one untimed case in this process, the study after one untimed
case in each worker (counted in the cluster's start-up).

It prints a Markdown table: wall times, the speed-up (sequential / study, with and without the
cluster's start-up), and the overhead per case, twice: in wall time (the study's wall time times
the workers, less the time the cases spent in `run_case`, divided by N: what a case costs beyond
its simulation, waits included) and in CPU time, by process (the worker processes beyond the
cases' threads: Dask's messages, the result's serialisation, heartbeats; the client's process:
the client, the scheduler and the nannies of the LocalCluster, the Parquet files), which does not
depend on what else the machine runs. It exits 1 when the speed-up is below --target (1.8 by
default, on 2 workers).

    .venv/bin/python scripts/benchmark_studies.py [--cases 200] [--workers 2] [--duration 1.0]
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from instrument_in_tube_studies import spec  # noqa: E402
from instrument_in_tube_studies.case import run_case  # noqa: E402
from instrument_in_tube_studies.runner import local_cluster, run_study  # noqa: E402


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--duration", type=float, default=1.0, help="simulated time per case [s]")
    ap.add_argument("--step", type=float, default=1e-3)
    ap.add_argument("--target", type=float, default=1.8)
    a = ap.parse_args()
    study = spec.from_dict({
        "study": {"name": "benchmark"},
        "simulation": {"stop_time": a.duration, "step": a.step, "t_min": 0.25},
        "input": {"shape": "sine", "amplitude": 0.02, "frequency": 1.0},
        "parameters": {"method": "grid", "grid": {"mu": {"start": 0.1, "stop": 0.5, "num": a.cases}}},
        "outputs": {"keep": [], "metrics": ["capstan_deviation", "backlash", "energy_dissipated"]},
    }, ROOT / "studies" / "benchmark.toml")
    fmu = str(study.fmu.resolve())
    cfg = study.case_config()
    print(f"FMU {fmu}; {a.cases} cases of {a.duration} s, step {a.step} s; {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.2f} at the start", file=sys.stderr)

    run_case(fmu, cfg, study.cases[0])  # warm-up: extract the FMU, load the library once
    loads = [os.getloadavg()[0]]
    t0, c0 = time.perf_counter(), time.process_time()
    seq = [run_case(fmu, cfg, c) for c in study.cases]
    t_seq, cpu_seq_proc = time.perf_counter() - t0, time.process_time() - c0
    loads.append(os.getloadavg()[0])
    assert all(r["status"] == "ok" for r in seq), [r["message"] for r in seq if r["status"] != "ok"]
    print(f"sequential: {t_seq:.1f} s", file=sys.stderr)

    import psutil
    from distributed import Client

    def cpu(p):
        t = p.cpu_times()
        return t.user + t.system

    out = Path(tempfile.mkdtemp(prefix="iit_bench_"))
    try:
        t0 = time.perf_counter()
        cluster = local_cluster(a.workers)
        client = Client(cluster)
        client.wait_for_workers(a.workers)
        # the same warm-up as the loop's: one case in each worker (imports, the FMU's extraction
        # check, the model description, the library and the instance), untimed like the loop's
        client.run(run_case, fmu, cfg, study.cases[0])
        t_start = time.perf_counter() - t0
        me = psutil.Process()
        workers = [psutil.Process(p) for p in client.run(os.getpid).values()]
        cpu0 = [cpu(me)] + [cpu(p) for p in workers]
        t1 = time.perf_counter()
        s = run_study(study, out, client=client, progress=False, plots=False)
        t_run = time.perf_counter() - t1
        cpu1 = [cpu(me)] + [cpu(p) for p in workers]
        loads.append(os.getloadavg()[0])
        client.close()
        cluster.close()
        t_total = time.perf_counter() - t0
        import pyarrow.parquet as pq

        rows = pq.read_table(out / "results.parquet").to_pylist()
    finally:
        shutil.rmtree(out, ignore_errors=True)
    assert s["failed"] == 0 and len(rows) == a.cases
    in_cases = sum(r["wall_time"] for r in rows)
    seq_cases = sum(r["wall_time"] for r in seq)
    cpu_par = sum(r["cpu_time"] for r in rows)
    cpu_seq = sum(r["cpu_time"] for r in seq)
    overhead = (t_run * a.workers - in_cases) / a.cases
    cpu_client = (cpu1[0] - cpu0[0]) / a.cases
    cpu_workers = (sum(cpu1[1:]) - sum(cpu0[1:]) - cpu_par) / a.cases
    speedup, speedup_total = t_seq / t_run, t_seq / t_total
    # What each worker got of a core while in its cases (1.0 on an otherwise idle machine).
    share_par, share_seq = cpu_par / in_cases, cpu_seq / seq_cases
    print(f"\n{a.cases} cases of the default scene ({a.duration} s simulated, {a.step * 1e3:g} ms steps), "
          f"{cpu_model()}, {os.cpu_count()} cores, load average (1 min) "
          f"{' -> '.join(f'{x:.2f}' for x in loads)} (start, after the sequential run, after the study)\n")
    print("| run | wall time | time in the cases | CPU in the cases | core share | per case |")
    print("|---|---|---|---|---|---|")
    print(f"| sequential, one process | {t_seq:.1f} s | {seq_cases:.1f} s | {cpu_seq:.1f} s | {share_seq:.2f} "
          f"| {t_seq / a.cases * 1e3:.0f} ms |")
    print(f"| study, LocalCluster of {a.workers} workers (cluster running) | {t_run:.1f} s | {in_cases:.1f} s "
          f"| {cpu_par:.1f} s | {share_par:.2f} | {t_run / a.cases * 1e3:.0f} ms |")
    print(f"| the same with the cluster's start-up and shut-down ({t_start:.1f} s to start) | {t_total:.1f} s | | | | |")
    print(f"\nspeed-up {speedup:.2f}x ({speedup_total:.2f}x with start-up and shut-down); "
          f"overhead per case {overhead * 1e3:.1f} ms of worker time beyond run_case "
          f"(a case in a worker: {in_cases / a.cases * 1e3:.0f} ms wall, {cpu_par / a.cases * 1e3:.0f} ms CPU; "
          f"sequentially {seq_cases / a.cases * 1e3:.0f} ms wall, {cpu_seq / a.cases * 1e3:.0f} ms CPU)")
    print(f"CPU beyond the cases, per case: {cpu_workers * 1e3:.1f} ms in the worker processes, "
          f"{cpu_client * 1e3:.1f} ms in the client's process (client, scheduler, nannies, Parquet files): "
          f"{(cpu_workers + cpu_client) * 1e3:.1f} ms (the sequential loop: "
          f"{(cpu_seq_proc - cpu_seq) / a.cases * 1e3:.1f} ms beyond the cases)")
    # What the CPU times allow: the cases' share of the study's CPU time. With the workers' cores
    # entirely the study's and never idle, and a case costing the same CPU in a worker as in the
    # loop, the speed-up is the workers times that share (an upper bound, independent of the load).
    share = cpu_par / (cpu_par + (cpu_workers + cpu_client) * a.cases)
    print(f"the cases' share of the study's CPU time: {share * 100:.1f} %, which caps the speed-up on "
          f"{a.workers} otherwise idle cores at {a.workers * share:.2f}x")
    ok = speedup >= a.target
    print(f"target speed-up >= {a.target}: {'met' if ok else 'NOT met'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
