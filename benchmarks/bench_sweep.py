"""Sweep throughput: cases per second on a LocalCluster against the same cases in a plain loop.

Target (docs/performance.md): 1,000 QD-300t/31m cases (dt = 1 ms, N = 10) in <= 20 s on a
2-core machine, with everything beyond the compiled kernel (scenarios, motion sampling, the
Result, scheduling, the store) <= 10 % of the kernel time. The baseline is the kernel alone
(:func:`kernel_alone`): a sample of the same cases, every chunk's drive sampled before the
compiled call and only the compiled calls timed.

    python benchmarks/bench_sweep.py                    # 1,000 cases, 2 workers
    python benchmarks/bench_sweep.py --cases 100 --json

The cases are the representative crane (examples/qd300t31m.toml, assumed parameters) with
payload mass, cable length and maximum speed varied together (``zip``), so their cost varies
like a real study's. The plain loop runs an evenly spaced sample of the same cases (all of
them with ``--loop-sample 0``) in this process, after a warm-up; its mean cost per case is
the kernel time. Overhead = (sweep wall time x workers) / (cases x kernel time) - 1: the share
of the workers' time not spent simulating (scheduling, transfer, store writes, idling at the
end). On a machine shared with other work the loop and the sweep see different loads, so two
load-independent measures are also printed: ``overhead_fraction_in_sweep`` uses the time
the workers themselves spent in the cases instead of the loop, and ``overhead_fraction_cpu``
is the CPU time of every sweep process (client + scheduler, workers) beyond the CPU time of
the cases, over the latter. The 1-minute load average at the start and the end is printed
too. On a shared machine the in-process kernel sample and the sweep see different loads, so
``overhead_vs_worker_kernel_cpu`` takes the kernel alone on the workers themselves, both at
once (sharing the cores and caches as in the sweep), just before and just after the sweep:
(CPU time of the client + scheduler process and of the workers during the sweep) / (cases x
the workers' kernel-alone CPU time per case) - 1. Read that one.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

import cranedyn
from cranedyn.sweep.run import local_cluster, run_sweep
from cranedyn.sweep.spec import default_batch_size, load_sweep

EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "cranedyn" / "examples"


def make_sweep(n: int, dt: float, modes: int, batch_size: int | None):
    spec = {
        "title": f"bench: {n} QD-300t/31m cases",
        "base": str(EXAMPLES / "qd300t31m.toml"),
        "combine": "zip",
        "overrides": {"simulation.dt": dt, "simulation.modes": modes},
        "axes": {
            "payload.mass": {"start": 100e3, "stop": 300e3, "num": n},
            "payload.cable_length": {"start": 6.0, "stop": 22.0, "num": n},
            "motion.max_speed": {"start": 0.25, "stop": 0.4167, "num": n},
        },
    }
    if batch_size is not None:
        spec["batch_size"] = batch_size
    return load_sweep(spec)


def _warm_up() -> None:
    """Compile (or load) the kernel in this process, outside any timing."""
    base = cranedyn.load_scenario(EXAMPLES / "qd300t31m.toml")
    cranedyn.simulate(
        base.replace({"simulation.dt": 0.05, "motion.distance": 3.0, "motion.accel_time": 2.0})
    )


def _time_kernel_calls() -> None:
    """On a worker: from now on, add up the thread time spent inside the compiled calls
    (kernel._run_case: the kernel, and the drive sampling of the motions with a compiled
    twin, which happens inside the call)."""
    from cranedyn.solve import kernel

    inner = kernel._run_case
    spent = [0.0]

    def timed(*a):
        start = time.thread_time()
        out = inner(*a)
        spent[0] += time.thread_time() - start
        return out

    timed.spent = spent
    kernel._run_case = timed


def _kernel_calls_cpu() -> float:
    """On a worker: the thread time (s) inside the compiled calls since _time_kernel_calls."""
    from cranedyn.solve import kernel

    return kernel._run_case.spent[0]


def kernel_alone(scenarios, batch: int) -> dict[str, float]:
    """The baseline: the compiled kernel alone on ``scenarios``, in batches as the sweep runs
    them (summary only), every chunk's drive sampled before the compiled call and only the
    calls timed (thread time and wall time, s): no sampling, no set-up, no Result.

    The sampling is moved out of the compiled call with ``run_many(sample_in_kernel=False)``;
    the calls integrate the same steps either way."""
    from cranedyn.solve import kernel
    from cranedyn.solve.simulate import run_cases

    spent = {"cpu": 0.0, "wall": 0.0}
    inner, run_many = kernel._run_case, kernel.run_many

    def timed(*a):
        c0, t0 = time.thread_time(), time.perf_counter()
        out = inner(*a)
        spent["cpu"] += time.thread_time() - c0
        spent["wall"] += time.perf_counter() - t0
        return out

    kernel._run_case = timed
    kernel.run_many = lambda jobs, *a, **k: run_many(jobs, sample_in_kernel=False)
    try:
        for lo in range(0, len(scenarios), batch):
            run_cases(scenarios[lo : lo + batch], summary_only=True)
    finally:
        kernel._run_case, kernel.run_many = inner, run_many
    return spent


def _workers_kernel_alone(client, scenarios, batch: int) -> float:
    """Kernel CPU time (s) per case on the workers, all of them at once (as in the sweep, so
    that they share the cores and caches as they do there), each on its share of
    ``scenarios``."""
    workers = sorted(client.scheduler_info()["workers"])
    futures = [
        client.submit(
            kernel_alone, scenarios[w :: len(workers)], batch, workers=[addr], pure=False
        )  # fmt: skip
        for w, addr in enumerate(workers)
    ]
    spent = [f.result()["cpu"] for f in futures]
    return sum(spent) / len(scenarios)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=1000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--dt", type=float, default=0.001)
    parser.add_argument("--modes", type=int, default=10)
    parser.add_argument("--batch-size", type=int, default=None)
    parser.add_argument(
        "--loop-sample", type=int, default=40, help="cases timed in the plain loop (0: all)"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()

    sweep = make_sweep(args.cases, args.dt, args.modes, args.batch_size)
    n = len(sweep)
    load_start = os.getloadavg()[0]

    _warm_up()
    sample = n if args.loop_sample <= 0 else min(n, args.loop_sample)
    picks = np.unique(np.linspace(0, n - 1, sample).round().astype(int))
    start, cpu = time.perf_counter(), time.process_time()
    steps = 0
    for i in picks:
        steps += cranedyn.simulate(sweep.cases[i].scenario).summary()["steps"]
    loop_time = time.perf_counter() - start
    loop_cpu = time.process_time() - cpu
    per_case = loop_time / len(picks)
    batch = sweep.batch_size or default_batch_size(n)
    chosen = [sweep.cases[i].scenario for i in picks]
    start, cpu = time.perf_counter(), time.process_time()
    for lo in range(0, len(chosen), batch):
        cranedyn.simulate_many(chosen[lo : lo + batch], summary_only=True)
    many_time = time.perf_counter() - start
    many_cpu = time.process_time() - cpu
    alone = kernel_alone(chosen, batch)
    kernel_per_case = alone["wall"] / len(picks)
    kernel_cpu_per_case = alone["cpu"] / len(picks)

    # One-time imports of the store's libraries are start-up, not per-case overhead: xarray
    # and zarr, and dask.array, which xarray imports when the store's first Dataset is made
    # (0.3-0.5 s of CPU, once per process).
    import dask.array  # noqa: F401
    import xarray  # noqa: F401
    import zarr  # noqa: F401
    from distributed import Client

    folder = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    try:
        t0 = time.perf_counter()
        # cranedyn sweep's own cluster set-up (sweep.run.local_cluster)
        with local_cluster(args.workers) as cluster, Client(cluster) as client:
            client.run(_warm_up)
            startup = time.perf_counter() - t0
            # the baseline on the workers, before and after the sweep (the mean of the two)
            worker_alone = [_workers_kernel_alone(client, chosen, batch)]
            client.run(_time_kernel_calls)
            workers_cpu = sum(client.run(time.process_time).values())
            client_cpu = time.process_time()
            t1 = time.perf_counter()
            report = run_sweep(sweep, folder / "bench.zarr", client=client, progress=False)
            wall = time.perf_counter() - t1
            client_cpu = time.process_time() - client_cpu
            workers_cpu = sum(client.run(time.process_time).values()) - workers_cpu
            worker_compiled_cpu = sum(client.run(_kernel_calls_cpu).values())
            load_end = os.getloadavg()[0]
            worker_alone.append(_workers_kernel_alone(client, chosen, batch))
        store_bytes = sum(
            p.stat().st_size for p in (folder / "bench.zarr").rglob("*") if p.is_file()
        )
    finally:
        shutil.rmtree(folder, ignore_errors=True)

    kernel_total = per_case * n
    worker_kernel = float(np.mean(worker_alone))
    out = {
        "cases": n,
        "workers": args.workers,
        "dt_s": args.dt,
        "modes": args.modes,
        "batch_size": args.batch_size or default_batch_size(n),
        "integrator": sweep.base.simulation.model_dump().get("integrator", "reference"),
        "loop_cases_timed": int(len(picks)),
        "loop_s_per_case": per_case,
        "loop_cpu_s_per_case": loop_cpu / len(picks),
        "loop_us_per_step": loop_time / steps * 1e6,
        "loop_cases_per_s": 1.0 / per_case,
        "cluster_startup_s": startup,
        "sweep_wall_s": wall,
        "sweep_cases_per_s": n / wall,
        "speedup_vs_loop": (n / wall) * per_case,
        "overhead_fraction": wall * args.workers / kernel_total - 1.0,
        "many_s_per_case": many_time / len(picks),
        "many_cpu_s_per_case": many_cpu / len(picks),
        "kernel_s_per_case": kernel_per_case,
        "kernel_cpu_s_per_case": kernel_cpu_per_case,
        # the target's measure: everything beyond the compiled kernel's own time
        "overhead_vs_kernel": wall * args.workers / (kernel_per_case * n) - 1.0,
        "overhead_vs_kernel_cpu": (client_cpu + workers_cpu) / (kernel_cpu_per_case * n) - 1.0,
        # the same with the kernel alone timed on the workers themselves, both at once, just
        # before and just after the sweep: the steadiest of the three on a shared machine
        "worker_kernel_cpu_s_per_case": worker_kernel,
        "worker_kernel_cpu_s_per_case_before_after": worker_alone,
        "overhead_vs_worker_kernel_cpu": (client_cpu + workers_cpu) / (worker_kernel * n) - 1.0,
        # the compiled calls on the workers during the sweep: the kernel, and the sampling of
        # the motions sampled inside the call
        "worker_compiled_cpu_s_per_case": worker_compiled_cpu / n,
        "worker_case_s_per_case": report.case_seconds / n,
        "worker_case_cpu_s_per_case": report.case_cpu_seconds / n,
        "overhead_fraction_in_sweep": wall * args.workers / report.case_seconds - 1.0,
        "cpu_kernel_s": report.case_cpu_seconds,
        "cpu_workers_other_s": workers_cpu - report.case_cpu_seconds,
        "cpu_client_scheduler_s": client_cpu,
        "overhead_fraction_cpu": (client_cpu + workers_cpu - report.case_cpu_seconds)
        / report.case_cpu_seconds,
        "done": report.done,
        "failed": report.failed,
        "store_MB": store_bytes / 1e6,
        # the machine's 1-minute load average at the start and at the end (2 cores)
        "load_average_start": load_start,
        "load_average_end": load_end,
    }
    if args.json:
        print(json.dumps(out))
        return
    for key, value in out.items():
        shown = f"{value:.4g}" if isinstance(value, float) else value
        print(f"  {key:<32} {shown}")


if __name__ == "__main__":
    main()
