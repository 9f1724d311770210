"""Running a sweep: batches of cases on dask.distributed workers, written into the store
from this process only. Completed cases survive any crash; rerunning computes only what is
not yet done. dask and distributed are imported inside the functions that need them."""

from __future__ import annotations

import math
import os
import pickle
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import CranedynError
from ..scenario import load_scenario
from .spec import Sweep, case_duration, default_batch_size, load_sweep

#: the keys a sweep file may hold at its top level
SWEEP_KEYS = ("title", "base", "combine", "axes", "overrides", "batch_size", "histories")
COMBINE = ("grid", "zip")
SCALES = ("linear", "log")
RANGE_KEYS = ("start", "stop", "num", "scale")
#: default spacing (s) of the shared time grid of saved histories
DEFAULT_HISTORY_DT = 0.05


# -- running cases (on the workers) ----------------------------------------------------------
def numeric_metrics(summary: Mapping[str, Any]) -> dict[str, float]:
    """The numeric entries of a summary as floats; None becomes NaN, text is left out."""
    return metrics_and_kinds(summary)[0]


def metric_kinds(summary: Mapping[str, Any]) -> dict[str, str]:
    """``"int"`` or ``"bool"`` for the summary entries that are whole numbers or booleans
    (``steps``, ``modes``, ``deflection_limit_exceeded``): stored as floats like every metric,
    exported back as what they are."""
    return metrics_and_kinds(summary)[1]


def metrics_and_kinds(summary: Mapping[str, Any]) -> tuple[dict[str, float], dict[str, str]]:
    """:func:`numeric_metrics` and :func:`metric_kinds` of a summary, in one pass over it."""
    metrics, kinds = {}, {}
    for key, value in summary.items():
        if type(value) is float:  # most entries: the general tests below, at a fifth the cost
            metrics[key] = value
        elif value is None:
            metrics[key] = math.nan
        elif isinstance(value, (bool, int, float, np.integer, np.floating)):
            metrics[key] = float(value)
        if isinstance(value, (bool, np.bool_)):
            kinds[key] = "bool"
        elif isinstance(value, (int, np.integer)):
            kinds[key] = "int"
    return metrics, kinds


class PackedCases:
    """A task's ``(index, scenario)`` cases, pickled once on the client.

    dask's scheduler unpickles every task argument it receives and pickles it again for the
    worker: a batch of 63 validated scenarios took 0.8 ms each way there (pydantic's
    ``__setstate__`` / ``__getstate__`` for every section), in the client's process. As one
    ``bytes`` object the scheduler only passes it on; :func:`run_batch` unpickles it on the
    worker, as dask would have.
    """

    __slots__ = ("count", "data")

    def __init__(self, cases: Sequence[tuple[int, Any]]):
        from distributed.protocol.pickle import dumps  # pickle, else cloudpickle

        self.count = len(cases)
        self.data = dumps(list(cases))

    def __len__(self) -> int:
        return self.count

    def unpack(self) -> list[tuple[int, Any]]:
        """The cases, as given."""
        return pickle.loads(self.data)


def run_batch(
    cases: Sequence[tuple[int, Any]] | PackedCases,
    history_time: np.ndarray | None = None,
    variables: Sequence[str] = (),
    measure: Callable[[Any], Any] | None = None,
) -> list[dict[str, Any]]:
    """Simulate a batch of cases; runs on a worker. Never raises for a failing case.

    Parameters
    ----------
    cases
        ``(index, scenario)`` pairs: a validated :class:`~cranedyn.scenario.Scenario` (used
        as it is) or anything :func:`~cranedyn.scenario.load_scenario` accepts; or such
        pairs as :class:`PackedCases`.
    history_time : ndarray, shape (n_t,), optional
        Shared time grid (s) onto which the histories are interpolated; None: no histories.
    variables
        Names of the histories to keep.
    measure
        Optional ``measure(result)`` (a module-level function, so it pickles), whose return
        value each done case carries as ``measured``: what a study needs beyond the summary.
        Its cases keep their rows.

    Returns
    -------
    list of dict
        One per case: ``index``, ``status`` (``done`` or ``failed``), ``error`` (message or
        ``""``), ``metrics`` (name -> float), ``kinds`` (:func:`metric_kinds`) and
        ``histories`` (name -> array over ``history_time``, NaN past the case's end; empty
        without a grid), ``seconds`` and ``cpu_seconds`` (the batch's wall and CPU time on
        the worker, shared among its cases in proportion to their steps: the kernel runs them
        in one call).
    """
    import time

    from ..solve.simulate import run_cases

    wall, cpu = time.perf_counter(), time.process_time()
    if isinstance(cases, PackedCases):
        cases = cases.unpack()
    outcomes: list[Any] = [None] * len(cases)
    loaded = []
    for j, (_, data) in enumerate(cases):
        try:
            loaded.append((j, load_scenario(data)))
        except Exception as exc:  # noqa: BLE001 - a failing case is data, not a crash
            outcomes[j] = exc
    # One call for the batch: the kernel runs the cases together; without saved histories
    # no case keeps its rows.
    ran = run_cases(
        [scenario for _, scenario in loaded],
        summary_only=history_time is None and measure is None,
    )
    for (j, _), outcome in zip(loaded, ran, strict=True):
        outcomes[j] = outcome
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    # The batch's time is shared among its cases in proportion to their steps.
    steps = [o.stats.get("steps", 1) if not isinstance(o, BaseException) else 0 for o in outcomes]
    total = max(sum(steps), 1)
    out = []
    for (index, _), outcome, n in zip(cases, outcomes, steps, strict=True):
        share = {"seconds": wall * n / total, "cpu_seconds": cpu * n / total}
        if isinstance(outcome, BaseException):
            out.append({"index": index, "status": "failed", "error": _message(outcome), **share})
            out[-1].update({"metrics": {}, "histories": {}})
            continue
        histories = {}
        if history_time is not None:
            for name in variables:
                histories[name] = np.interp(history_time, outcome.time, outcome[name], right=np.nan)
        # The warning codes are text, which no metric holds: they are not worked out.
        metrics, kinds = metrics_and_kinds(outcome.summary_without_warnings())
        done = {
            "index": index,
            "status": "done",
            "error": "",
            "metrics": metrics,
            "kinds": kinds,
            "histories": histories,
            **share,
        }
        if measure is not None:
            done["measured"] = measure(outcome)
        out.append(done)
    return out


def _message(exc: BaseException) -> str:
    """A failed case's error text: the message of cranedyn's own errors, else with the type."""
    return str(exc) if isinstance(exc, CranedynError) else f"{type(exc).__name__}: {exc}"


# -- running the sweep (client side) ---------------------------------------------------------
@dataclass
class SweepReport:
    """What a call of :func:`run_sweep` did.

    Attributes
    ----------
    total : int
        Cases in the sweep.
    done, failed : int
        Cases done / failed in the store after the run.
    computed : int
        Cases computed (done or failed) by this run.
    skipped : int
        Cases already in the store when the run started.
    elapsed : float
        Wall time (s) from the first task sent to the last case stored (the cluster's
        start-up is not counted).
    case_seconds, case_cpu_seconds : float
        Wall and CPU time (s) the workers spent in the cases computed by this run.
    """

    total: int
    done: int = 0
    failed: int = 0
    computed: int = 0
    skipped: int = 0
    elapsed: float = 0.0
    case_seconds: float = 0.0
    case_cpu_seconds: float = 0.0
    store: Path | None = None


def local_worker_count() -> int:
    """One worker process per core this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class SweepProgress:
    """A rich progress bar: cases done and failed, rate and ETA. Silent when not on a terminal.

    Parameters
    ----------
    total, done, failed
        Cases in the sweep, and those already done / failed when the run starts.
    enabled
        False: never draw.
    console
        A ``rich.console.Console`` (default: stderr); nothing is drawn unless it is a terminal.
    """

    def __init__(self, total: int, done: int, failed: int, enabled: bool = True, console=None):
        import time

        self.done, self.failed, self.total = done, failed, total
        self.computed, self.started, self.clock = 0, time.perf_counter(), time.perf_counter
        self.progress = None
        if not enabled:
            return  # rich is not even imported (a third of a second of CPU)
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

        console = console if console is not None else Console(stderr=True)
        self.progress = Progress(
            TextColumn("sweep"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("done {task.fields[done]}, failed {task.fields[failed]}"),
            TextColumn("{task.fields[rate]}"),
            TextColumn("ETA {task.fields[eta]}"),
            console=console,
            disable=not console.is_terminal,
        )
        self.task = self.progress.add_task(
            "sweep",
            total=total,
            completed=done + failed,
            done=done,
            failed=failed,
            rate="- cases/s",
            eta="-:--:--",
        )

    def __enter__(self) -> SweepProgress:
        if self.progress is not None:
            self.progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        if self.progress is not None:
            self.progress.stop()

    def advance(self, n_done: int, n_failed: int) -> None:
        """Count newly finished cases."""
        self.done += n_done
        self.failed += n_failed
        self.computed += n_done + n_failed
        # The rate of this run so far: batches finish in bursts, so a short moving window
        # (rich's own estimate) swings far too much.
        rate = self.computed / max(self.clock() - self.started, 1e-9)
        left = self.total - self.done - self.failed
        eta = int(round(left / rate)) if rate > 0 else 0
        if self.progress is None:
            return
        self.progress.update(
            self.task,
            advance=n_done + n_failed,
            done=self.done,
            failed=self.failed,
            rate=f"{rate:.3g} cases/s",
            eta=f"{eta // 3600}:{eta // 60 % 60:02d}:{eta % 60:02d}",
        )


def _connect(scheduler: str | None, workers: int | None, stack):
    """A distributed Client: on ``scheduler``, or on a new LocalCluster closed with ``stack``."""
    from distributed import Client

    if scheduler is not None:
        try:
            # The connect timeout is dask's own setting (distributed.comm.timeouts.connect).
            client = Client(scheduler)
        except (OSError, TimeoutError, ValueError) as exc:
            raise CranedynError(
                f"--scheduler = {scheduler!r}: cannot reach a dask scheduler there ({exc}); "
                "give its address as tcp://host:port"
            ) from None
        return stack.enter_context(client)
    n = workers if workers is not None else local_worker_count()
    cluster = stack.enter_context(local_cluster(n))
    return stack.enter_context(Client(cluster))


#: dask settings of cranedyn's LocalCluster: every scheduler, nanny and worker samples its
#: process's CPU and memory every 500 ms and the host's disk counters (the dashboard's
#: plots), each nanny polls its worker's memory every 100 ms (a worker above 95 % of its
#: memory limit is restarted), and every server checks its event loop every 20 ms. Once a
#: second (5 s for the plots, without the disk) is enough for runs of minutes. And each worker
#: samples the stack of the running task every 10 ms for the dashboard's profile, reading
#: source lines as it goes: 5.5 % of a case's time on the worker; it is off.
HOUSEKEEPING = {
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.admin.system-monitor.disk": False,
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.tick.interval": "1s",
    "distributed.worker.profile.enabled": False,
}


def local_cluster(n_workers: int):
    """A dask ``LocalCluster`` of ``n_workers`` single-threaded worker processes, set up for
    cases of numerical work.

    dask sets ``MALLOC_TRIM_THRESHOLD_ = 65536`` in the environment of the workers it spawns
    (``distributed.nanny.pre-spawn-environ``): glibc then hands every freed block above 64 KiB
    back to the system, and the next case's arrays are page-faulted in again, 22 % more CPU
    per case in a 40-case measurement. cranedyn's workers keep glibc's default; the other
    variables (one BLAS and OpenMP thread per worker) stay.

    The servers' housekeeping (:data:`HOUSEKEEPING`) runs less often than dask's defaults:
    with them, the scheduler and the nannies in this process took 5 % of a core on an idle
    cluster, CPU that the two worker processes of a 2-core machine then lack.
    """
    import logging

    import dask
    from distributed import LocalCluster

    unset = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}
    with dask.config.set({**unset, **HOUSEKEEPING}):
        return LocalCluster(
            n_workers=n_workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",  # any free port: never clash with another cluster
            silence_logs=logging.ERROR,
        )


def run_sweep(
    sweep: Sweep,
    out: str | Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    client: Any = None,
    save_histories: bool = False,
    overwrite: bool = False,
    retry_failed: bool = False,
    progress: bool = True,
    on_batch: Callable[[SweepReport], None] | None = None,
) -> SweepReport:
    """Run every case of ``sweep`` not yet in the store at ``out``.

    Parameters
    ----------
    sweep
        From :func:`load_sweep`.
    out
        The Zarr store (a directory). Created if absent; resumed if it holds this sweep.
    scheduler
        Address of a running dask scheduler (``tcp://host:8786``); default: a new
        ``LocalCluster`` with ``workers`` worker processes (default: one per core).
    client
        An existing ``distributed.Client`` to use instead (for tests and notebooks).
    save_histories
        Also store the time histories on the shared grid of ``sweep.histories``.
    overwrite
        Discard an existing store that holds a different sweep.
    retry_failed
        Compute failed cases again (default: only cases never completed).
    progress
        Show a progress bar (only on a terminal).
    on_batch
        Called after each batch is written, with the running report.

    Returns
    -------
    SweepReport
    """
    import contextlib
    import time

    from .store import SweepStore

    if workers is not None and workers < 1:
        raise CranedynError(f"--workers = {workers!r} is not allowed: must be >= 1")
    if workers is not None and (scheduler is not None or client is not None):
        raise CranedynError(
            "--workers sizes the local cluster only; an existing cluster (--scheduler) sets its "
            "own workers"
        )

    history_time = None
    if save_histories:
        longest = max(case_duration(c.scenario) for c in sweep.cases)
        n_t = int(math.floor(longest / sweep.histories.dt + 1e-9)) + 1
        history_time = np.arange(n_t) * sweep.histories.dt

    with contextlib.ExitStack() as stack:
        # An existing store is checked before any cluster starts (a refused or complete sweep
        # costs nothing); a new one is created only once the cluster is reachable.
        store = SweepStore.open_existing(
            out, sweep, save_histories=save_histories, overwrite=overwrite
        )
        if store is not None:
            stack.callback(store.close)
            todo = store.todo(retry_failed=retry_failed)
            if len(todo) == 0:
                return _report(sweep, store, todo)
        if client is None:
            client = _connect(scheduler, workers, stack)
        if store is None:
            store = SweepStore.create(
                out,
                sweep,
                save_histories=save_histories,
                history_time=history_time,
                chunk=sweep.batch_size or default_batch_size(len(sweep)),
            )
            stack.callback(store.close)
            todo = store.todo()
        start = time.perf_counter()
        report = _report(sweep, store, todo)
        if retry_failed:
            report.failed -= int(np.sum(store.status_of(todo) == "failed"))
        if save_histories:
            history_time = store.time
        variables = sweep.histories.variables if save_histories else ()
        batches = task_batches(sweep, todo, store.chunk)
        with SweepProgress(len(sweep), report.done, report.failed, progress) as bar:
            for outcomes in compute_batches(client, batches, history_time, variables):
                store.write(outcomes)
                n_done = sum(o["status"] == "done" for o in outcomes)
                report.done += n_done
                report.failed += len(outcomes) - n_done
                report.computed += len(outcomes)
                report.case_seconds += sum(o.get("seconds", 0.0) for o in outcomes)
                report.case_cpu_seconds += sum(o.get("cpu_seconds", 0.0) for o in outcomes)
                report.elapsed = time.perf_counter() - start
                bar.advance(n_done, len(outcomes) - n_done)
                if on_batch is not None:
                    on_batch(report)
        report.elapsed = time.perf_counter() - start
    return report


def task_batches(sweep: Sweep, todo: np.ndarray, chunk: int) -> list[list[tuple[int, Any]]]:
    """The ``(index, Scenario)`` cases of each task, longest task first.

    A task is the pending cases of one store chunk: writes of different tasks never touch
    the same chunk, and a chunk's cases are written by one atomic file replace. The cases go
    as the validated :class:`Scenario` objects of the sweep (pickled, not validated again on
    the worker: validating a scenario from its dictionary costs 0.5 ms, a sixtieth of a run).
    """
    groups: dict[int, list[int]] = {}
    for i in todo:
        groups.setdefault(int(i) // chunk, []).append(int(i))
    return [
        [(i, sweep.cases[i].scenario) for i in members]
        for members in longest_first(sweep, list(groups.values()))
    ]


def longest_first(sweep: Sweep, groups: list[list[int]]) -> list[list[int]]:
    """Groups of case indices in decreasing order of their time steps (duration / dt).

    The scheduler starts tasks in the order they are sent: with the longest first, the last
    tasks to finish are short ones, and no worker waits long for the other at the end.
    """

    def steps(members: list[int]) -> float:
        return sum(
            case_duration(sweep.cases[i].scenario) / sweep.cases[i].scenario.simulation.dt
            for i in members
        )

    return sorted(groups, key=steps, reverse=True)  # a stable sort: ties keep their order


def compute_batches(
    client: Any,
    batches: Sequence[Sequence[tuple[int, Any]]],
    history_time: np.ndarray | None = None,
    variables: Sequence[str] = (),
    measure: Callable[[Any], Any] | None = None,
):
    """Run batches of ``(index, scenario)`` cases (a Scenario or anything
    :func:`~cranedyn.scenario.load_scenario` accepts) on a distributed client.

    Yields the outcomes of :func:`run_batch` one batch at a time, as batches finish. A task
    that dies (e.g. ``KilledWorker`` after retries) yields its cases as failed.
    """
    from distributed import as_completed

    futures = {}
    for payload in batches:
        first, last = payload[0][0], payload[-1][0]
        future = client.submit(
            run_batch,
            PackedCases(payload),
            history_time,
            variables,
            measure,
            pure=False,
            key=f"cranedyn-cases-{first}-{last}-{os.urandom(4).hex()}",
        )
        futures[future] = [i for i, _ in payload]
    for future in as_completed(futures):
        members = futures.pop(future)
        try:
            outcomes = future.result()
        except Exception as exc:  # noqa: BLE001 - e.g. KilledWorker after retries
            message = f"the task running this case failed: {type(exc).__name__}: {exc}"
            outcomes = [
                {"index": i, "status": "failed", "error": message, "metrics": {}, "histories": {}}
                for i in members
            ]
        future.release()
        yield outcomes


def _report(sweep: Sweep, store: Any, todo: np.ndarray) -> SweepReport:
    counts = store.counts()
    return SweepReport(
        total=len(sweep),
        done=counts["done"],
        failed=counts["failed"],
        skipped=len(sweep) - len(todo),
        store=store.path,
    )


def sweep_command(
    sweep_file: Path,
    out: Path,
    scheduler: str | None,
    workers: int | None,
    save_histories: bool,
    overwrite: bool,
    retry_failed: bool,
) -> SweepReport:
    """``cranedyn sweep``: validate, run, and print one line of outcome."""
    import sys

    sweep = load_sweep(sweep_file)
    report = run_sweep(
        sweep,
        out,
        scheduler=scheduler,
        workers=workers,
        save_histories=save_histories,
        overwrite=overwrite,
        retry_failed=retry_failed,
    )
    if report.computed == 0:
        print(
            f"{out}: all {report.total} cases already complete ({report.done} done, "
            f"{report.failed} failed); nothing to run"
            + ("; --retry-failed computes the failed ones again" if report.failed else "")
        )
    else:
        rate = report.computed / report.elapsed if report.elapsed > 0 else float("nan")
        print(
            f"{out}: {report.done}/{report.total} cases done, {report.failed} failed "
            f"({report.computed} computed in {report.elapsed:.1f} s, {rate:.3g} cases/s; "
            f"{report.skipped} already in the store)"
        )
    if report.failed:
        print(
            f"failed cases keep their error message in the store: cranedyn sweep-export {out} "
            "-o summary.csv lists them",
            file=sys.stderr,
        )
    return report
