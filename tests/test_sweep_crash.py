"""`cranedyn sweep` as a user runs it: killed with kill -9 and resumed; on a hand-made cluster."""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import tomli_w
from sweep_helpers import assert_case_matches, direct_metrics, dt_for_case_seconds, sweep_dict

from cranedyn.sweep.spec import load_sweep
from cranedyn.sweep.store import open_sweep

CLI = [sys.executable, "-m", "cranedyn.cli"]


def _status(path) -> np.ndarray:
    import zarr

    return np.asarray(zarr.open_group(str(path), mode="r")["status"][:]).astype(object)


def _write_sweep(tmp_path, axes, **kw):
    spec = sweep_dict(axes, **kw)
    path = tmp_path / "study.toml"
    path.write_text(tomli_w.dumps(spec))
    return path, load_sweep(path)


def test_kill_9_loses_and_duplicates_nothing_and_a_rerun_finishes(tmp_path):
    dt = dt_for_case_seconds(0.25)
    # 24 cases of 0.25 s, killed after 3: the 21 left take 2.6 s on the 2 workers, still about
    # 1 s when the machine got 3 times quicker since dt was measured (at load 9, 20 cases of
    # 0.15 s once ended between two looks at the store; 10 did so more often)
    masses = [1e5 + 1e4 * k for k in range(24)]
    file, sweep = _write_sweep(
        tmp_path, {"payload.mass": masses}, overrides={"simulation.dt": dt}, batch_size=1
    )
    store = tmp_path / "study.zarr"
    command = [*CLI, "sweep", str(file), "--out", str(store), "--workers", "2"]
    proc = subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True
    )
    try:
        # generous: on a loaded machine the cluster alone can take a minute to start; the wait
        # ends as soon as three cases are done
        deadline = time.monotonic() + 600
        while time.monotonic() < deadline:
            if store.exists() and (_status(store) == "done").sum() >= 3:
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the sweep ended before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        # The local cluster's worker processes were started by the killed process; end them
        # by their process group, which this test created.
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.stdout.close()
        proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL

    # The store is readable, and every case marked done holds exactly the direct answer.
    ds = open_sweep(store).load()
    status = ds["status"].values.astype(object)
    done = np.flatnonzero(status == "done")
    assert 3 <= len(done) < len(masses)
    assert set(status) <= {"done", "pending"}
    for i in done:
        assert_case_matches(ds, int(i), direct_metrics(sweep.cases[i].scenario))

    rerun = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert rerun.returncode == 0, rerun.stderr
    counts = re.search(r"(\d+) computed in .* (\d+) already in the store", rerun.stdout)
    assert counts, rerun.stdout
    # Only the cases not done before the kill were computed again.
    assert int(counts.group(2)) == len(done)
    assert int(counts.group(1)) == len(masses) - len(done)
    # Not a terminal: no progress bar drawn.
    assert "ETA" not in rerun.stderr and "━" not in rerun.stderr
    ds = open_sweep(store).load()
    assert list(ds["status"].values) == ["done"] * len(masses)
    for case in sweep.cases:
        assert_case_matches(ds, case.index, direct_metrics(case.scenario))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_sweep_on_a_dask_scheduler_and_worker_started_by_hand(tmp_path):
    file, sweep = _write_sweep(tmp_path, {"payload.cable_length": [6.0, 8.0, 10.0]})
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "dask"]
    logs = open(tmp_path / "cluster.log", "w")  # noqa: SIM115 - closed below
    scheduler = subprocess.Popen(
        [*dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
        stdout=logs,
        stderr=logs,
    )
    worker = subprocess.Popen(
        [*dask, "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard"],
        stdout=logs,
        stderr=logs,
        cwd=tmp_path,
    )
    try:
        store = tmp_path / "hand.zarr"
        proc = subprocess.run(
            [*CLI, "sweep", str(file), "--out", str(store), "--scheduler", address],
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert proc.returncode == 0, proc.stderr
        assert "3/3 cases done" in proc.stdout
        ds = open_sweep(store).load()
        for case in sweep.cases:
            assert_case_matches(ds, case.index, direct_metrics(case.scenario))
    finally:
        for p in (worker, scheduler):
            p.terminate()
        for p in (worker, scheduler):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        logs.close()
