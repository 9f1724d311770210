"""Sweep throughput and overhead: 1000 cases on a 2-worker LocalCluster against the kernel alone.

Target (docs/performance.md, issue 16): 1000 QD-300t/31m cases (dt = 1 ms, N = 10) in <= 20 s
on a 2-core machine, with everything beyond the compiled kernel (scenarios, drive sampling,
Results, scheduling, the store) <= 10 % of the kernel time.

    python benchmarks/bench_sweep.py                    # 1000 cases, 2 workers: a table
    python benchmarks/bench_sweep.py --json             # the same as one JSON object
    python benchmarks/bench_sweep.py --inject-overhead-ms 1   # check: 1 ms CPU more a case

The cases are the representative crane (examples/qd300t31m.toml, assumed parameters) with
payload mass, cable length and maximum speed varied together (``zip``), so their cost varies
like a real study's. The sweep is one ``run_sweep`` of all the cases into a new Zarr store,
as ``cranedyn sweep`` runs it (``sweep.run.local_cluster``, no progress bar).

**The measure of the target** is ``overhead_vs_kernel_in_sweep``: the CPU time of every
sweep process during the sweep (this process: client, scheduler, nannies, store writes; and
both workers) over the kernel's CPU time as it ran in the sweep itself, less one. The kernel
in the sweep is the compiled calls of the sweep (``kernel._run_case``, timed with
``time.thread_time`` on the workers) less the drive sampling that each call does inside;
that sampling's share comes from pairs (:func:`paired_calls`): an evenly spaced sample of
the same cases (100 by default) on both workers at once, in groups of 10, each group run
both ways back to back, the drive sampled before the compiled call
(``kernel.run_many(sample_in_kernel=False)``: the kernel alone) and inside it (as the sweep
makes the calls), the order alternating; pooled over every group of 3 rounds before the
sweep and 3 after.

Why against the kernel in the sweep and not against the kernel alone timed at other
moments: on this shared 2-core machine a core's speed moves by 20-50 % from one second to
the next (the same 50 cases took 17 ms of thread CPU a case, then 26 ms, in one process
beside another), so a baseline from other moments moved the total by +-10 %. A pair's two
runs see the same speed; the sweep's calls are the same cases at the same moments.

The overhead is split into parts, each a share of the kernel in the sweep, which add up to
the total:

- in-call drive sampling: the compiled calls less the kernel in the sweep (the pairs'
  share);
- the cases' Python on the workers: the thread CPU of the sweep's task function
  (``sweep.run.run_batch``) less its compiled calls (set-up, Results, summaries, metrics);
- the workers' other CPU: their process CPU less the task function's thread CPU (dask's event
  loop: deserialising tasks, sending results, heartbeats);
- the client and scheduler process.

The earlier measures stay: ``overhead_vs_worker_kernel_cpu`` against the kernel alone as the
median of the rounds (per-round totals of the same pairs), with its parts
``overhead_part_*`` (there the calls' slow-down beside the sweep is a part of its own, and
the host's noise with it); and ``overhead_vs_worker_compiled_call_cpu`` against the compiled
calls in the sweep, sampling included.

Excluded and reported apart: the cluster's start-up (``cluster_startup_s``: the worker
processes, loading the compiled kernel, one short warm-up case through the task function, so
that the workers import ``cranedyn.sweep.run`` then); and one-time imports in this process of
the store's libraries (xarray, zarr, and dask.array, which xarray imports when the store's
first Dataset is made: 0.3-0.5 s of CPU once per process) and of ``cranedyn.sweep.store``.
The modules first imported during the sweep are listed (``modules_imported_during_sweep``):
what one-time import is still counted (on 2026-12-15 only pandas' lazy
``pyarrow.pandas_compat`` in the client, about 1 ms). The older measures stay: the kernel
and ``simulate`` in this process (a sample of 40 cases), wall-time overheads, and the cases'
CPU as ``run_sweep`` reports it.

``--inject-overhead-ms X`` burns X ms of CPU per case (a busy loop, no sleep) inside the
sweep's task function on the workers, by wrapping it there: the breakdown should put X ms more
a case into the cases' Python, and the total should rise by X / (kernel ms a case). (The
burn is outside ``run_batch``'s own clock: the older ``cpu_workers_other_s`` counts it.)
"""

from __future__ import annotations

import argparse
import functools
import importlib
import json
import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import cranedyn
from cranedyn.sweep.run import local_cluster, run_sweep
from cranedyn.sweep.spec import case_duration, default_batch_size, load_sweep

EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "cranedyn" / "examples"

#: (module, name) of the function every sweep task runs on a worker, and of the compiled call
#: that runs one case (all its chunks, with the drive sampled inside) or one chunk of it (the
#: drive sampled before). The probes wrap them by name; if either moves, follow it here.
TASK_FUNCTION = ("cranedyn.sweep.run", "run_batch")
COMPILED_CALL = ("cranedyn.solve.kernel", "_run_case")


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


def _short_case():
    base = cranedyn.load_scenario(EXAMPLES / "qd300t31m.toml")
    return base.replace({"simulation.dt": 0.05, "motion.distance": 3.0, "motion.accel_time": 2.0})


def _warm_up() -> None:
    """Compile (or load) the kernel in this process, outside any timing."""
    cranedyn.simulate(_short_case())


def _warm_up_worker() -> None:
    """On a worker, before any timing: the kernel both ways (drive sampled inside the call and
    before it), and one case through the sweep's task function (importing its module)."""
    _warm_up()
    kernel_calls([_short_case()], 1, sample_in_kernel=False)
    run_task = getattr(importlib.import_module(TASK_FUNCTION[0]), TASK_FUNCTION[1])
    run_task([(0, _short_case())])


def _resolve(target: tuple[str, str]):
    module = importlib.import_module(target[0])
    if not hasattr(module, target[1]):
        raise SystemExit(
            f"bench_sweep: {target[0]}.{target[1]} is gone; the benchmark wraps it by name "
            "(TASK_FUNCTION / COMPILED_CALL at the top of benchmarks/bench_sweep.py): point "
            "them at what the sweep runs now"
        )
    return module, getattr(module, target[1])


def _burn(seconds: float) -> None:
    """Busy CPU (no sleep) for ``seconds`` of this thread's CPU time."""
    end = time.thread_time() + seconds
    x = 0
    while time.thread_time() < end:
        for i in range(200):
            x += i


def _install_probes(inject_s_per_case: float) -> None:
    """On a worker: wrap the task function and the compiled call, adding up the thread CPU
    (s) spent in each and the calls; with ``inject_s_per_case`` > 0 the task function first
    burns that much CPU per case (its first argument: the batch's cases)."""
    spent = {"task_cpu": 0.0, "task_calls": 0, "compiled_cpu": 0.0, "compiled_calls": 0}
    for target, key, inject in ((TASK_FUNCTION, "task", inject_s_per_case),
                                (COMPILED_CALL, "compiled", 0.0)):  # fmt: skip
        module, inner = _resolve(target)
        # never a probe around a probe (not __wrapped__: numba's dispatchers have one)
        inner = getattr(inner, "bench_probe_inner", inner)
        setattr(module, target[1], _probe(inner, key, inject, spent))


def _probe(inner, key: str, inject: float, spent: dict):
    def timed(*a, **k):
        start = time.thread_time()
        if inject:
            _burn(inject * len(a[0]))
        try:
            return inner(*a, **k)
        finally:
            spent[key + "_cpu"] += time.thread_time() - start
            spent[key + "_calls"] += 1

    timed.bench_probe_inner, timed.bench_probe_spent = inner, spent
    return timed


def _remove_probes() -> dict[str, float]:
    """On a worker: the probes' sums since :func:`_install_probes`; the originals restored."""
    spent = {}
    for target in (TASK_FUNCTION, COMPILED_CALL):
        module, timed = _resolve(target)
        spent = timed.bench_probe_spent
        setattr(module, target[1], timed.bench_probe_inner)
    return spent


def kernel_calls(scenarios, batch: int, sample_in_kernel: bool = False) -> dict[str, float]:
    """The compiled calls alone on ``scenarios``, in batches as the sweep runs them (summary
    only): thread time and wall time (s) inside ``kernel._run_case``, nothing else.

    ``sample_in_kernel`` False (the kernel alone, the baseline): every chunk's drive sampled
    before the compiled call, which then integrates only (``run_many(sample_in_kernel=False)``;
    the calls integrate the same steps either way). True: the calls as the sweep makes them,
    each sampling its chunks' drive inside."""
    from cranedyn.solve import kernel
    from cranedyn.solve.simulate import run_cases

    module, inner = _resolve(COMPILED_CALL)
    spent = {"cpu": 0.0, "wall": 0.0}
    run_many = kernel.run_many

    def timed(*a):
        c0, t0 = time.thread_time(), time.perf_counter()
        out = inner(*a)
        spent["cpu"] += time.thread_time() - c0
        spent["wall"] += time.perf_counter() - t0
        return out

    setattr(module, COMPILED_CALL[1], timed)
    if not sample_in_kernel:
        kernel.run_many = functools.partial(run_many, sample_in_kernel=False)
    try:
        for lo in range(0, len(scenarios), batch):
            run_cases(scenarios[lo : lo + batch], summary_only=True)
    finally:
        setattr(module, COMPILED_CALL[1], inner)
        kernel.run_many = run_many
    return spent


def kernel_alone(scenarios, batch: int) -> dict[str, float]:
    """The baseline in one process: :func:`kernel_calls` with the drive sampled before."""
    return kernel_calls(scenarios, batch, sample_in_kernel=False)


def paired_calls(scenarios, batch: int, pair: int, first: int) -> dict[str, list[float]]:
    """The kernel alone and the calls with the in-call sampling on the same cases, back to
    back: ``scenarios`` in groups of ``pair`` cases, each group run both ways (the order
    alternating from group to group, the kernel alone first when ``first`` + the group's
    number is even), in batches of ``batch`` as the sweep runs them. The compiled calls'
    thread CPU (s) of each group, both ways.

    The two runs of a group are a fraction of a second apart: on a shared machine the speed
    of a core moved by 20-50 % from one second to the next, and a pair sees the same speed."""
    out: dict[str, list[float]] = {"alone": [], "sampled": []}
    for g, lo in enumerate(range(0, len(scenarios), pair)):
        group = scenarios[lo : lo + pair]
        order = (False, True) if (first + g) % 2 == 0 else (True, False)
        for sample_in_kernel in order:
            key = "sampled" if sample_in_kernel else "alone"
            out[key].append(kernel_calls(group, batch, sample_in_kernel)["cpu"])
    return out


def _workers_paired(client, scenarios, batch: int, pair: int, first: int) -> dict[str, list[float]]:
    """:func:`paired_calls` on all the workers at once (as in the sweep, so that they share
    the cores and caches as they do there), each on every len(workers)-th case of
    ``scenarios``: every group's CPU (s), both ways, the workers' groups together."""
    workers = sorted(client.scheduler_info()["workers"])
    futures = [
        client.submit(
            paired_calls,
            scenarios[w :: len(workers)],
            batch,
            pair,
            first,
            workers=[addr],
            pure=False,
        )
        for w, addr in enumerate(workers)
    ]
    groups: dict[str, list[float]] = {"alone": [], "sampled": []}
    for f in futures:
        for key, values in f.result().items():
            groups[key] += values
    return groups


def _rounds(client, scenarios, batch: int, pair: int, rounds: int, first: int) -> dict:
    """``rounds`` rounds of :func:`_workers_paired`: per round the CPU per case of the kernel
    alone and of the calls with the in-call sampling (``alone``, ``sampled``), and every
    group's CPU both ways (``groups``)."""
    out: dict = {"alone": [], "sampled": [], "groups": {"alone": [], "sampled": []}}
    for i in range(rounds):
        groups = _workers_paired(client, scenarios, batch, pair, first + i)
        for key in ("alone", "sampled"):
            out[key].append(sum(groups[key]) / len(scenarios))
            out["groups"][key] += groups[key]
    return out


def _modules() -> set[str]:
    return set(sys.modules)


def _spread(values: list[float]) -> float:
    """(max - min) / median."""
    return (max(values) - min(values)) / statistics.median(values)


#: the rows of :func:`breakdown_table`: label, and the JSON key of the part (a fraction of the
#: kernel as it ran in the sweep)
PARTS = (
    ("in-call drive sampling (share from the pairs)", "in_sweep_part_in_call_sampling"),
    ("cases' Python on the workers", "in_sweep_part_case_python"),
    ("workers' other CPU", "in_sweep_part_workers_other"),
    ("client + scheduler process", "in_sweep_part_client_scheduler"),
    ("total vs the kernel in the sweep (target <= 10 %)", "overhead_vs_kernel_in_sweep"),
)


def breakdown_table(out: dict) -> str:
    """The overhead's parts as a readable table: CPU ms a case and % of the kernel."""
    kernel = out["kernel_in_sweep_cpu_s_per_case"]
    alone = out["worker_kernel_cpu_s_per_case"]
    q10, q90 = out["in_call_sampling_share_pairs_q10_q90"]
    lines = [
        f"{out['cases']}-case sweep on {out['workers']} workers, CPU time; load average "
        f"{out['load_average_start']:.2f} -> {out['load_average_end']:.2f}",
        f"  {'':<50} {'ms/case':>8} {'% kernel':>9}",
        f"  {'compiled calls during the sweep':<50} "
        f"{out['worker_compiled_cpu_s_per_case'] * 1e3:8.3f}",
        f"  {'kernel in the sweep (less the in-call sampling)':<50} {kernel * 1e3:8.3f}",
        f"    (sampling {out['in_call_sampling_share_paired']:.2%} of the kernel, pooled over "
        f"{out['pair_groups']} pairs of {out['pair_cases']} cases; pairs' q10-q90 "
        f"{q10:.1%} to {q90:.1%})",
    ]
    for label, key in PARTS:
        lines.append(f"  {label:<50} {out[key] * kernel * 1e3:8.3f} {out[key]:9.1%}")
    lines += [
        f"  {'kernel alone, median of the rounds (other moments)':<50} {alone * 1e3:8.3f}",
        f"    ({out['alone_rounds']} rounds of {out['alone_cases_per_round']} cases, spread "
        f"{out['worker_kernel_cpu_spread']:.1%}); total against it "
        f"{out['overhead_vs_worker_kernel_cpu']:.1%}",
        f"  sweep wall {out['sweep_wall_s']:.2f} s (target <= 20 s); cluster start-up "
        f"{out['cluster_startup_s']:.2f} s, not counted; benchmark {out['benchmark_wall_s']:.1f} s",
    ]
    if out["inject_overhead_ms"]:
        lines.append(f"  injected: {out['inject_overhead_ms']:g} ms of CPU a case in the task")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=1000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--dt", type=float, default=0.001)
    parser.add_argument("--modes", type=int, default=10)
    parser.add_argument("--batch-size", type=int, default=None)
    parser.add_argument(
        "--loop-sample", type=int, default=40, help="cases timed in this process (0: all)"
    )
    parser.add_argument(
        "--alone-cases", type=int, default=100,
        help="cases of each kernel-alone round on the workers, shared among them",
    )  # fmt: skip
    parser.add_argument(
        "--rounds", type=int, default=3,
        help="kernel-alone rounds on the workers before the sweep, and as many after",
    )  # fmt: skip
    parser.add_argument(
        "--pair-cases", type=int, default=10,
        help="cases of each group run both ways back to back (kernel alone, sampling inside)",
    )  # fmt: skip
    parser.add_argument(
        "--inject-overhead-ms", type=float, default=0.0,
        help="burn this much CPU (ms) per case in the sweep's task function, as a check",
    )  # fmt: skip
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()

    bench_start = time.perf_counter()
    sweep = make_sweep(args.cases, args.dt, args.modes, args.batch_size)
    n = len(sweep)
    load_start = os.getloadavg()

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

    # The workers' rounds: an evenly spaced sample of the sweep's cases; its mean number of
    # steps against the sweep's says how well it stands for the sweep's cases.
    round_picks = np.unique(np.linspace(0, n - 1, min(n, args.alone_cases)).round().astype(int))
    round_cases = [sweep.cases[i].scenario for i in round_picks]
    case_steps = np.array(
        [case_duration(c.scenario) / c.scenario.simulation.dt for c in sweep.cases]
    )
    sample_steps_ratio = float(case_steps[round_picks].mean() / case_steps.mean())

    # One-time imports of the store's libraries are start-up, not per-case overhead: xarray
    # and zarr, and dask.array, which xarray imports when the store's first Dataset is made
    # (0.3-0.5 s of CPU, once per process); and cranedyn's store module (5 ms).
    import dask.array  # noqa: F401
    import xarray  # noqa: F401
    import zarr  # noqa: F401
    from distributed import Client

    importlib.import_module("cranedyn.sweep.store")

    folder = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    try:
        t0 = time.perf_counter()
        # cranedyn sweep's own cluster set-up (sweep.run.local_cluster)
        with local_cluster(args.workers) as cluster, Client(cluster) as client:
            client.run(_warm_up_worker)
            startup = time.perf_counter() - t0
            if len(client.scheduler_info()["workers"]) != args.workers:
                raise SystemExit(f"bench_sweep: the cluster has not {args.workers} workers")
            before = _rounds(client, round_cases, batch, args.pair_cases, args.rounds, 0)
            client.run(_install_probes, args.inject_overhead_ms * 1e-3)
            modules = {"client": _modules(), "workers": client.run(_modules)}
            workers_cpu = sum(client.run(time.process_time).values())
            client_cpu = time.process_time()
            load_sweep_start = os.getloadavg()
            t1 = time.perf_counter()
            report = run_sweep(sweep, folder / "bench.zarr", client=client, progress=False)
            wall = time.perf_counter() - t1
            client_cpu = time.process_time() - client_cpu
            workers_cpu = sum(client.run(time.process_time).values()) - workers_cpu
            load_end = os.getloadavg()
            probes = list(client.run(_remove_probes).values())
            workers_now = client.run(_modules)
            new_modules = {
                "client": sorted(_modules() - modules["client"]),
                "workers": sorted(
                    set().union(*(workers_now[w] - modules["workers"][w] for w in workers_now))
                ),
            }
            after = _rounds(client, round_cases, batch, args.pair_cases, args.rounds, args.rounds)
        store_bytes = sum(
            p.stat().st_size for p in (folder / "bench.zarr").rglob("*") if p.is_file()
        )
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    if sum(p["task_calls"] for p in probes) == 0 or sum(p["compiled_calls"] for p in probes) == 0:
        raise SystemExit(
            f"bench_sweep: the sweep never called {'.'.join(TASK_FUNCTION)} or "
            f"{'.'.join(COMPILED_CALL)} on a worker: the probes time nothing; point "
            "TASK_FUNCTION / COMPILED_CALL at what the sweep runs now"
        )

    alone_rounds = before["alone"] + after["alone"]
    sampled_rounds = before["sampled"] + after["sampled"]
    worker_kernel = statistics.median(alone_rounds)
    worker_sampled = statistics.median(sampled_rounds)
    # The in-call sampling's share from the pairs: every group run both ways a fraction of a
    # second apart, pooled over the groups, the rounds and the workers.
    pairs = {k: before["groups"][k] + after["groups"][k] for k in ("alone", "sampled")}
    sampling_share = sum(pairs["sampled"]) / sum(pairs["alone"]) - 1.0
    pair_shares = [s / a - 1.0 for a, s in zip(pairs["alone"], pairs["sampled"], strict=True)]
    task_cpu = sum(p["task_cpu"] for p in probes)
    compiled_cpu = sum(p["compiled_cpu"] for p in probes)
    sweep_cpu = client_cpu + workers_cpu
    kernel_cpu = worker_kernel * n
    # The target's measure: the kernel as it ran in the sweep itself, i.e. the compiled calls
    # timed there less the in-call sampling's share from the pairs.
    kernel_in_sweep = compiled_cpu / (1.0 + sampling_share)
    # run_sweep's own count of the cases' CPU (process time inside the task function, shared
    # among its cases); the probe's thread time when the report no longer has it
    cases_cpu = getattr(report, "case_cpu_seconds", None) or task_cpu
    cases_wall = getattr(report, "case_seconds", None) or float("nan")
    kernel_total = per_case * n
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
        # against the kernel alone timed in this process (wall, CPU): other moments, other loads
        "overhead_vs_kernel": wall * args.workers / (kernel_per_case * n) - 1.0,
        "overhead_vs_kernel_cpu": sweep_cpu / (kernel_cpu_per_case * n) - 1.0,
        # the kernel alone on the workers themselves, both at once: the median of the rounds
        # before and after the sweep, and the target's measure against it
        "worker_kernel_cpu_s_per_case": worker_kernel,
        "worker_kernel_cpu_s_per_case_before_after": [
            statistics.median(before["alone"]),
            statistics.median(after["alone"]),
        ],
        "overhead_vs_worker_kernel_cpu": sweep_cpu / kernel_cpu - 1.0,
        # -- the target's measure: against the kernel as it ran in the sweep (the compiled
        # calls timed there, less the in-call sampling's share from the pairs)
        "overhead_vs_kernel_in_sweep": sweep_cpu / kernel_in_sweep - 1.0,
        "kernel_in_sweep_cpu_s_per_case": kernel_in_sweep / n,
        "in_call_sampling_share_paired": sampling_share,
        "in_call_sampling_share_pairs_q10_q90": [
            float(np.quantile(pair_shares, 0.1)),
            float(np.quantile(pair_shares, 0.9)),
        ],
        "pair_cases": args.pair_cases,
        "pair_groups": len(pair_shares),
        # its parts, each a fraction of the kernel in the sweep; they add up to it
        "in_sweep_part_in_call_sampling": (compiled_cpu - kernel_in_sweep) / kernel_in_sweep,
        "in_sweep_part_case_python": (task_cpu - compiled_cpu) / kernel_in_sweep,
        "in_sweep_part_workers_other": (workers_cpu - task_cpu) / kernel_in_sweep,
        "in_sweep_part_client_scheduler": client_cpu / kernel_in_sweep,
        # the compiled calls on the workers during the sweep: the kernel, and the drive
        # sampling of the motions sampled inside the call
        "worker_compiled_cpu_s_per_case": compiled_cpu / n,
        "worker_case_s_per_case": cases_wall / n,
        "worker_case_cpu_s_per_case": cases_cpu / n,
        "overhead_fraction_in_sweep": wall * args.workers / cases_wall - 1.0,
        "cpu_kernel_s": cases_cpu,  # (the cases' CPU as run_sweep reports it)
        "cpu_workers_other_s": workers_cpu - cases_cpu,
        "cpu_client_scheduler_s": client_cpu,
        "overhead_fraction_cpu": (sweep_cpu - cases_cpu) / cases_cpu,
        "done": report.done,
        "failed": report.failed,
        "store_MB": store_bytes / 1e6,
        # the machine's 1-minute load average at the start and at the end (2 cores)
        "load_average_start": load_start[0],
        "load_average_end": load_end[0],
        # -- the rounds of the baseline ---------------------------------------------------
        "alone_rounds": 2 * args.rounds,
        "alone_cases_per_round": len(round_cases),
        "alone_sample_steps_ratio": sample_steps_ratio,
        "worker_kernel_cpu_s_per_case_rounds": alone_rounds,
        "worker_kernel_cpu_spread": _spread(alone_rounds),
        "worker_sampled_call_cpu_s_per_case": worker_sampled,
        "worker_sampled_call_cpu_s_per_case_rounds": sampled_rounds,
        "worker_sampled_call_cpu_spread": _spread(sampled_rounds),
        # -- where the overhead goes: each part a fraction of the kernel alone's CPU; the
        # parts add up to overhead_vs_worker_kernel_cpu
        "worker_task_calls": sum(p["task_calls"] for p in probes),
        "worker_compiled_calls": sum(p["compiled_calls"] for p in probes),
        "worker_task_cpu_s_per_case": task_cpu / n,
        "cpu_workers_beyond_task_s": workers_cpu - task_cpu,
        "overhead_part_in_call_sampling": (compiled_cpu - kernel_cpu) / kernel_cpu,
        "overhead_part_in_call_sampling_alone": (worker_sampled - worker_kernel) / worker_kernel,
        "overhead_part_in_call_slowdown": (compiled_cpu - worker_sampled * n) / kernel_cpu,
        "overhead_part_case_python": (task_cpu - compiled_cpu) / kernel_cpu,
        "overhead_part_workers_other": (workers_cpu - task_cpu) / kernel_cpu,
        "overhead_part_client_scheduler": client_cpu / kernel_cpu,
        # the total against the compiled calls as the sweep makes them (kernel + in-call
        # sampling, timed during the sweep): no baseline from another moment in it
        "overhead_vs_worker_compiled_call_cpu": sweep_cpu / compiled_cpu - 1.0,
        # what an injected cost adds to one for one: every sweep process's CPU beyond the
        # compiled calls, a case
        "cpu_outside_compiled_calls_s_per_case": (sweep_cpu - compiled_cpu) / n,
        "inject_overhead_ms": args.inject_overhead_ms,
        "modules_imported_during_sweep": new_modules,
        "load_averages_start": list(load_start),
        "load_averages_sweep_start": list(load_sweep_start),
        "load_averages_end": list(load_end),
        "benchmark_wall_s": time.perf_counter() - bench_start,
    }
    if args.json:
        print(json.dumps(out))
        return
    print(breakdown_table(out))
    print()
    for key, value in out.items():
        if isinstance(value, list):
            shown = " ".join(f"{v:.4g}" for v in value)
        else:
            shown = f"{value:.4g}" if isinstance(value, float) else value
        print(f"  {key:<40} {shown}")


if __name__ == "__main__":
    main()
