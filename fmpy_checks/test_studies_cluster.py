"""The parameter-study package against a real Dask cluster on 127.0.0.1 that the test starts and
stops itself: `dask scheduler` and two `dask worker` processes (no nanny, one thread each). A study
through the command line with `--scheduler`, then a study during which one worker is killed
(SIGKILL) while it runs a case: every case still ends with one result.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from instrument_in_tube_studies import load, run_study

from test_studies import BASE, _env, write_study

ROOT = Path(__file__).resolve().parents[1]
DASK = str(Path(sys.executable).with_name("dask"))


def _wait_for(cond, timeout, what):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if cond():
            return
        time.sleep(0.2)
    raise TimeoutError(what)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory, fmu_path):
    """(scheduler address, {worker pid: Popen}); stops every process it started."""
    from distributed import Client

    d = tmp_path_factory.mktemp("dask")
    sched_file = d / "scheduler.json"
    env = _env(fmu_path)
    procs = []
    log = open(d / "cluster.log", "w")
    try:
        procs.append(subprocess.Popen(
            [DASK, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
             "--scheduler-file", str(sched_file)], stdout=log, stderr=log, env=env))
        _wait_for(sched_file.exists, 60, "the scheduler did not start")
        workers = {}
        for i in range(2):
            p = subprocess.Popen(
                [DASK, "worker", "--scheduler-file", str(sched_file), "--host", "127.0.0.1",
                 "--nthreads", "1", "--no-nanny", "--no-dashboard", "--name", f"w{i}"],
                stdout=log, stderr=log, env=env)
            procs.append(p)
            workers[p.pid] = p
        with Client(scheduler_file=str(sched_file)) as c:
            c.wait_for_workers(2, timeout=60)
            address = c.scheduler.address
        yield address, workers
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        log.close()


def test_study_on_a_running_scheduler(fmu_path, tmp_path, cluster):
    address, workers = cluster
    p = write_study(tmp_path, fmu_path, 'method = "grid"\n[parameters.grid]\nmu = [0.1, 0.2, 0.3]\nspring_stiffness = [60.0, 120.0]')
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "instrument_in_tube_studies", "run", str(p), "--out", str(out),
           "--scheduler", address]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=_env(fmu_path), timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    t = pq.read_table(out / "results.parquet").to_pylist()
    assert len(t) == 6 and all(r["status"] == "ok" for r in t)
    assert {r["pid"] for r in t} == set(workers)  # the cases ran in the two worker processes


def test_worker_killed_mid_study(fmu_path, tmp_path, cluster):
    """One worker is killed while it runs a case; the scheduler gives its case to the other.
    Every case ends 'ok', once; the case the dead worker was running was finished by the other."""
    from distributed import Client

    address, workers = cluster
    # longer cases (0.6 s simulated with 5 ms steps), so that a case is running at the kill
    base = BASE.replace("stop_time = 0.3", "stop_time = 0.6").replace("step = 0.01", "step = 0.005")
    p = write_study(tmp_path, fmu_path, 'method = "grid"\n[parameters.grid]\nmu = [0.1, 0.15, 0.2, 0.25, 0.3, 0.35]\nbend_radius = [0.2, 0.3]',
                    base=base)
    study = load(p)
    out = tmp_path / "out"
    killed = {}

    def kill_one(done, client):
        if done != 2 or killed:
            return
        running = {}
        for _ in range(100):
            running = {a: ks for a, ks in client.processing().items() if ks}
            if running:
                break
            time.sleep(0.02)
        addr, keys = next(iter(running.items()))
        pid = client.run(os.getpid, workers=[addr])[addr]
        assert pid in workers
        os.kill(pid, signal.SIGKILL)
        workers[pid].wait(timeout=20)
        killed.update(pid=pid, keys=list(keys))

    with Client(address) as client:
        s = run_study(study, out, client=client, on_result=kill_one, progress=False, plots=False)
    assert killed, "no worker was killed"
    assert s["submitted"] == 12 and s["failed"] == 0
    t = pq.read_table(out / "results.parquet").to_pylist()
    assert len(t) == 12 and len({r["case_id"] for r in t}) == 12
    assert [r["case_index"] for r in t] == list(range(12))
    assert all(r["status"] == "ok" for r in t), [r["message"] for r in t]
    assert len(list((out / "cases").glob("*.parquet"))) == 12
    survivor = next(pid for pid in workers if pid != killed["pid"])
    by_key = {f"case-{study.name}-{r['case_id']}": r for r in t}
    # The case the dead worker was executing was run again by the other one. (A case it had finished
    # in the milliseconds between the look at `processing` and the kill may keep its pid, so: any.)
    assert any(by_key[k]["pid"] == survivor for k in killed["keys"]), killed
    assert {r["pid"] for r in t} <= set(workers)
