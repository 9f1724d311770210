"""The sweep's CPU outside the compiled kernel, in parts: the cases' own Python on a worker,
the store writes, and the client + scheduler process of a LocalCluster.

    python benchmarks/bench_sweep_client.py            # all three parts
    python benchmarks/bench_sweep_client.py --json --parts cases,store

* ``cases``: :func:`cranedyn.sweep.run.run_batch` in this process on 40 of the 1,000 cases of
  ``bench_sweep.py`` (one batch): its CPU time per case minus the thread time inside the
  compiled calls (``kernel._run_case``): scenario set-up, Result, summary, metrics
  (``case_python_ms``); and the same Python alone, the compiled calls replayed (each writes
  back what it wrote when it ran, so the outcomes are the same, checked), the best of 10 x
  ``--rounds`` rounds (``case_python_replayed_ms``, with the replay's own copies of 8 small
  arrays a case: steadier, being no difference of two large numbers).
* ``store``: :meth:`SweepStore.write` of the 16 batches of a 1,000-case sweep into a new
  store, in this process (its CPU time, zarr's I/O threads included); the batches carry the
  outcomes of 63 real cases, repeated under every index.
* ``cluster``: the CPU time of this process (client, scheduler, nannies) on cranedyn's own
  LocalCluster of 2 workers: per second of an idle cluster, and for a 1,000-case sweep of
  short cases (dt = 20 ms, 2 modes, a 3 m move: about 2 ms of kernel each), where the
  per-task and per-write costs dominate; with the workers' CPU beyond their cases.

Each figure is the best of ``--rounds`` rounds (CPU time: steadier than wall time on a shared
machine); the 1-minute load average is printed with them.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_sweep import EXAMPLES, _warm_up, make_sweep  # noqa: E402


def _timed_kernel() -> list[float]:
    """From now on, add the thread time inside the compiled calls to the returned cell."""
    from cranedyn.solve import kernel

    inner = getattr(kernel._run_case, "inner", kernel._run_case)
    spent = [0.0]

    def timed(*a):
        start = time.thread_time()
        out = inner(*a)
        spent[0] += time.thread_time() - start
        return out

    timed.inner = inner
    kernel._run_case = timed
    return spent


#: the arguments of ``kernel._run_case`` that it writes and the Python after it reads
WRITTEN = ("u", "vel", "acc", "extremes", "rows_h", "rows_state", "counters", "info")


def _replayed_kernel(recorded: list) -> dict:
    """From now on, the compiled call does no work: it writes back what the same call wrote
    when it ran (``recorded``, in call order: its return value and the :data:`WRITTEN`
    arrays). The Python around it then runs alone, its CPU no longer the small difference of
    two large ones."""
    import inspect

    from cranedyn.solve import kernel

    names = list(inspect.signature(kernel._run_case.py_func).parameters)
    where = [names.index(name) for name in WRITTEN]
    state = {"call": 0}

    def replay(*a):
        value, arrays = recorded[state["call"] % len(recorded)]
        state["call"] += 1
        for k, array in zip(where, arrays, strict=True):
            a[k][...] = array
        return value

    def record(*a):
        value = real(*a)
        recorded.append((value, [np.array(a[k], copy=True) for k in where]))
        return value

    real = kernel._run_case
    state["record"], state["replay"], state["real"] = record, replay, real
    return state


def cases_part(rounds: int) -> dict[str, float]:
    """CPU (ms) per case of run_batch beyond the compiled calls: with the compiled calls
    timed and subtracted, and with them replayed (no work; the same numbers)."""
    from cranedyn.solve import kernel
    from cranedyn.sweep.run import run_batch

    sweep = make_sweep(1000, 0.001, 10, None)
    _warm_up()
    cases = [(i, sweep.cases[i].scenario) for i in range(0, 1000, 25)]
    run_batch(cases[:2])
    recorded: list = []
    calls = _replayed_kernel(recorded)
    kernel._run_case = calls["record"]
    expected = run_batch(cases)
    kernel._run_case = calls["real"]
    spent = _timed_kernel()
    other, total = [], []
    for _ in range(rounds):
        spent[0] = 0.0
        start = time.thread_time()
        run_batch(cases)
        cpu = time.thread_time() - start
        total.append(cpu / len(cases) * 1e3)
        other.append((cpu - spent[0]) / len(cases) * 1e3)
    kernel._run_case = calls["replay"]
    replayed = []
    try:
        for _ in range(10 * rounds):
            calls["call"] = 0
            start = time.thread_time()
            outcomes = run_batch(cases)
            replayed.append((time.thread_time() - start) / len(cases) * 1e3)
    finally:
        kernel._run_case = calls["real"]
    same = [(o["status"], o["metrics"]) for o in outcomes]
    if same != [(o["status"], o["metrics"]) for o in expected]:
        raise SystemExit("bench_sweep_client: the replayed calls changed the cases' outcomes")
    return {
        "case_python_ms": min(other),
        "run_batch_ms": min(total),
        "case_python_replayed_ms": min(replayed),
    }


def store_part(rounds: int) -> dict[str, float]:
    """CPU (s) of the 16 store writes of a 1,000-case sweep, and of its first write."""
    import xarray  # noqa: F401 - the libraries' import is start-up, not a write
    import zarr  # noqa: F401

    from cranedyn.sweep.run import run_batch, task_batches
    from cranedyn.sweep.spec import default_batch_size
    from cranedyn.sweep.store import SweepStore

    sweep = make_sweep(1000, 0.001, 10, None)
    chunk = default_batch_size(len(sweep))
    proto = run_batch([(i, sweep.cases[i].scenario) for i in range(0, 1000, 1000 // chunk)])
    batches = [
        [dict(proto[k % len(proto)], index=i) for k, (i, _) in enumerate(batch)]
        for batch in task_batches(sweep, np.arange(len(sweep)), chunk)
    ]
    total, first = [], []
    for _ in range(rounds):
        folder = Path(tempfile.mkdtemp(prefix="bench-store-"))
        try:
            store = SweepStore.create(
                folder / "s.zarr", sweep, save_histories=False, history_time=None, chunk=chunk
            )
            start = time.process_time()
            for k, outcomes in enumerate(batches):
                store.write(outcomes)
                if k == 0:
                    first.append(time.process_time() - start)
            total.append(time.process_time() - start)
            store.close()
        finally:
            shutil.rmtree(folder, ignore_errors=True)
    return {
        "store_writes": len(batches),
        "store_cpu_s": min(total),
        "store_first_write_cpu_s": min(first),
        "store_later_write_cpu_ms": (min(total) - min(first)) / (len(batches) - 1) * 1e3,
    }


def cluster_part(rounds: int, idle_s: float = 5.0) -> dict[str, float]:
    """This process's CPU on an idle LocalCluster (per s) and in a sweep of short cases."""
    import dask.array  # noqa: F401 - one-time imports of the store's libraries
    import xarray  # noqa: F401
    import zarr  # noqa: F401
    from distributed import Client

    from cranedyn.sweep.run import local_cluster, run_sweep
    from cranedyn.sweep.spec import load_sweep

    sweep = load_sweep(
        {
            "title": "short cases",
            "base": str(EXAMPLES / "qd300t31m.toml"),
            "combine": "zip",
            "overrides": {
                "simulation.dt": 0.02,
                "simulation.modes": 2,
                "motion.distance": 3.0,
                "motion.accel_time": 2.0,
            },
            "axes": {
                "payload.mass": {"start": 100e3, "stop": 300e3, "num": 1000},
                "payload.cable_length": {"start": 6.0, "stop": 22.0, "num": 1000},
            },
        }
    )
    idle, sweep_cpu, workers_other, walls = [], [], [], []
    folder = Path(tempfile.mkdtemp(prefix="bench-client-"))
    try:
        with local_cluster(2) as cluster, Client(cluster) as client:
            client.run(_warm_up)
            for r in range(rounds):
                start = time.process_time()
                time.sleep(idle_s)
                idle.append((time.process_time() - start) / idle_s)
                w0 = sum(client.run(time.process_time).values())
                start, t0 = time.process_time(), time.perf_counter()
                report = run_sweep(sweep, folder / f"s{r}.zarr", client=client, progress=False)
                sweep_cpu.append(time.process_time() - start)
                walls.append(time.perf_counter() - t0)
                w = sum(client.run(time.process_time).values()) - w0
                workers_other.append(w - report.case_cpu_seconds)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return {
        "idle_client_cpu_per_s": min(idle),
        "short_sweep_client_cpu_s": min(sweep_cpu),
        "short_sweep_wall_s": min(walls),
        "short_sweep_workers_other_cpu_s": min(workers_other),
    }


PARTS = {"cases": cases_part, "store": store_part, "cluster": cluster_part}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--parts", default="cases,store,cluster")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    out: dict[str, float] = {"load_average_start": os.getloadavg()[0]}
    for name in args.parts.split(","):
        out.update(PARTS[name](args.rounds))
    out["load_average_end"] = os.getloadavg()[0]
    if args.json:
        print(json.dumps(out))
        return
    for key, value in out.items():
        print(f"  {key:<34} {value:.4g}")


if __name__ == "__main__":
    main()
