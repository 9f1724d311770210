"""The drive sampling inside the compiled kernel call, against the kernel alone, in one process.

    python benchmarks/bench_sampling.py               # 20 sweep cases, 7 rounds, about a minute
    python benchmarks/bench_sampling.py --cases 40 --rounds 9 --json

The cases are an evenly spaced sample of the 1,000 QD-300t/31m cases of
benchmarks/bench_sweep.py (``make_sweep``: dt = 1 ms, N = 10, 70-113 k steps a case). Each case
runs through :func:`cranedyn.solve.kernel.run_many` twice per round, interleaved: with its
drive sampled inside the compiled call (``sample_in_kernel=True``, what a sweep does) and with
every chunk sampled before the call (``sample_in_kernel=False``, the kernel alone). Only the
compiled calls (``kernel._run_case``) are timed, in thread time; each case's figure is its best
over the rounds, so that a change in the machine's load hits both. The in-call sampling cost
is the difference, reported per case (ms) and over the kernel alone (%). The same grid points
and drive rows sampled by the compiled sampling functions alone, chunk by chunk without the
kernel (``sampling_alone_*``), are timed too: what the sampling itself costs, before any effect
on the kernel's caches (it includes the dispatch of its compiled calls, two a chunk).

The kernel alone makes one compiled call a chunk (about 12 a case), the in-call run one a
case: the extra calls' dispatch, about 3 us each, counts against the kernel alone, so the
difference understates the in-call cost by about 0.03 ms a case. numba's cache of the kernel
is keyed on kernel.py alone: after a change to solve/sampling.py, touch kernel.py (or clear
its cache) before timing, or the kernel call runs the sampling it was compiled with.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import numpy as np  # noqa: E402
from bench_sweep import make_sweep  # noqa: E402
from timing import once, thread_time_inside  # noqa: E402

from cranedyn.solve import kernel, sampling  # noqa: E402
from cranedyn.solve.simulate import run_cases  # noqa: E402


def sweep_jobs(cases: int) -> list:
    """The :class:`kernel.Job` of ``cases`` evenly spaced cases of the 1,000-case sweep, as
    the sweep makes them (summary only), caught on their way into ``run_many``."""
    sweep = make_sweep(1000, 0.001, 10, None)
    picks = np.unique(np.linspace(0, len(sweep) - 1, cases).round().astype(int))
    caught, run_many = [], kernel.run_many

    def catch(jobs, *a, **k):
        caught.extend(jobs)
        return run_many(jobs, *a, **k)

    kernel.run_many = catch
    try:
        run_cases([sweep.cases[i].scenario for i in picks], summary_only=True)
    finally:
        kernel.run_many = run_many
    return caught


def compiled_call_time(job, in_kernel: bool) -> float:
    """Thread time (s) inside ``kernel._run_case`` for one run of ``job``."""
    with thread_time_inside(kernel, "_run_case") as spent:
        kernel.run_many([job], sample_in_kernel=in_kernel)
    return spent[0]


def sample_alone(job) -> None:
    """The case's grid points and drive rows, chunk by chunk into reused arrays with the
    compiled calls that ``kernel._run_case`` makes (the columns other than the trolley's left
    zero), and nothing else."""
    kind, par = sampling.compiled_motion(job.motion)
    breakpoints = np.ascontiguousarray(job.motion.breakpoints, dtype=float)
    monotone, span = bool(job.motion.monotone), float(job.span)
    edges, counts = job.grid.edges, job.grid.counts
    n, chunk = job.grid.n_steps, kernel.CHUNK_STEPS
    t = np.empty(chunk + 1)
    start = np.zeros((chunk, kernel.PLANAR_WIDTH))
    end = np.zeros_like(start)
    on_span, restart = np.empty(chunk, bool), np.empty(chunk, bool)
    for lo in range(0, n, chunk):
        size = min(chunk, n - lo)
        sampling._grid_points(edges, counts, lo, t[: size + 1])
        sampling._fill(kind, par, breakpoints, span, monotone, lo, t[: size + 1], start[:size],
                       end[:size], on_span[:size], restart[:size], False)  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=20)
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    load_start = os.getloadavg()[0]
    jobs = sweep_jobs(args.cases)
    for job in jobs:  # compile or load everything outside the timing
        compiled_call_time(job, True), compiled_call_time(job, False), sample_alone(job)
    inside = np.full(len(jobs), np.inf)
    alone = np.full(len(jobs), np.inf)
    sampled = np.full(len(jobs), np.inf)
    for r in range(args.rounds):
        for c, job in enumerate(jobs):
            first, second = (True, False) if (r + c) % 2 == 0 else (False, True)
            for flag in (first, second):
                spent = compiled_call_time(job, flag)
                if flag:
                    inside[c] = min(inside[c], spent)
                else:
                    alone[c] = min(alone[c], spent)
            sampled[c] = min(sampled[c], once(lambda job=job: sample_alone(job))[1])
    steps = sum(job.grid.n_steps for job in jobs)
    kernel_ms = 1e3 * alone.mean()
    cost_ms = 1e3 * (inside - alone).mean()
    out = {
        "cases": len(jobs),
        "rounds": args.rounds,
        "steps_per_case": steps / len(jobs),
        "kernel_alone_ms_per_case": kernel_ms,
        "kernel_with_sampling_ms_per_case": 1e3 * inside.mean(),
        "in_call_sampling_ms_per_case": cost_ms,
        "in_call_sampling_over_kernel": cost_ms / kernel_ms,
        "sampling_alone_ms_per_case": 1e3 * sampled.mean(),
        "sampling_alone_ns_per_step": 1e9 * sampled.sum() / steps,
        "sampling_alone_over_kernel": sampled.mean() / alone.mean(),
        "load_start": load_start,
        "load_end": os.getloadavg()[0],
    }
    if args.json:
        print(json.dumps(out))
        return
    print(f"{len(jobs)} sweep cases, {out['steps_per_case']:.0f} steps each on average, "
          f"best of {args.rounds} interleaved rounds (thread time)")  # fmt: skip
    with_ms, alone_ms = out["kernel_with_sampling_ms_per_case"], out["sampling_alone_ms_per_case"]
    share, alone_share = out["in_call_sampling_over_kernel"], out["sampling_alone_over_kernel"]
    print(f"  kernel alone (drive sampled before the call)  {kernel_ms:8.3f} ms/case")
    print(f"  kernel with the drive sampled inside the call {with_ms:8.3f} ms/case")
    print(f"  in-call sampling cost                         {cost_ms:8.3f} ms/case "
          f"= {100 * share:.2f} % of the kernel")  # fmt: skip
    print(
        f"  sampling alone (no kernel)                    {alone_ms:8.3f} ms/case "
        f"= {out['sampling_alone_ns_per_step']:.2f} ns/step = {100 * alone_share:.2f} %"
    )
    print(f"  load average {load_start:.2f} at the start, {out['load_end']:.2f} at the end")


if __name__ == "__main__":
    main()
