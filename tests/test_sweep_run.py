"""Sweeps on a 2-worker LocalCluster, checked case by case against simulate() run directly."""

from __future__ import annotations

import os
import signal

import numpy as np
import pandas as pd
import pytest
from sweep_helpers import (
    assert_case_matches,
    direct_metrics,
    direct_result,
    sweep_dict,
)

import cranedyn
from cranedyn import CranedynError
from cranedyn.sweep.plot import plot_sweep
from cranedyn.sweep.run import HOUSEKEEPING, local_cluster, run_sweep
from cranedyn.sweep.spec import load_sweep
from cranedyn.sweep.store import export_summary, open_sweep


@pytest.fixture(scope="module")
def client():
    """One 2-process LocalCluster, set up as ``cranedyn sweep`` sets up its own, shared by the
    tests of this module (workers start slowly)."""
    from distributed import Client

    with local_cluster(2) as cluster, Client(cluster) as c:
        yield c


def test_local_workers_keep_the_default_malloc_trimming(client):
    """dask's MALLOC_TRIM_THRESHOLD_ is not set on cranedyn's workers; one BLAS thread is."""
    import os

    names = ("MALLOC_TRIM_THRESHOLD_", "OPENBLAS_NUM_THREADS")
    seen = client.run(lambda: {name: os.environ.get(name) for name in names})
    for env in seen.values():
        assert env["MALLOC_TRIM_THRESHOLD_"] == os.environ.get("MALLOC_TRIM_THRESHOLD_")
        assert env["OPENBLAS_NUM_THREADS"] == "1"


def test_local_workers_run_without_the_task_profiler(client):
    """The workers take cranedyn's housekeeping settings: no 10 ms stack sampling of the task
    (5.5 % of a case's CPU time), monitors once a second."""

    def settings():
        import dask

        return {key: dask.config.get(key) for key in HOUSEKEEPING}

    for seen in client.run(settings).values():
        assert seen == HOUSEKEEPING
        assert seen["distributed.worker.profile.enabled"] is False


@pytest.fixture(scope="module")
def small(client, tmp_path_factory):
    """A 2 x 2 grid with histories, run once: (sweep, store path, report)."""
    sweep = load_sweep(
        sweep_dict(
            {"motion.accel_time": [1.0, 2.0], "motion.profile": ["constant", "sine"]},
            histories={"dt": 0.1, "variables": ["midspan_deflection", "swing_angle"]},
        )
    )
    path = tmp_path_factory.mktemp("sweep") / "small.zarr"
    report = run_sweep(sweep, path, client=client, save_histories=True, progress=False)
    return sweep, path, report


def test_every_case_equals_simulate_run_directly(small):
    sweep, path, report = small
    assert (report.total, report.done, report.failed, report.computed) == (4, 4, 0, 4)
    ds = open_sweep(path).load()
    assert ds.sizes["case"] == 4
    # the axes' values are coordinates along the case dimension, the metrics variables
    assert {"motion.accel_time", "motion.profile"} <= set(ds.coords)
    assert ds["motion.accel_time"].dims == ("case",)
    assert "max_midspan_deflection_m" in ds.data_vars
    assert list(ds["status"].values) == ["done"] * 4
    assert list(ds["error"].values) == [""] * 4
    np.testing.assert_array_equal(ds["motion.accel_time"].values, [1.0, 1.0, 2.0, 2.0])
    assert list(ds["motion.profile"].values) == ["constant", "sine", "constant", "sine"]
    assert ds["motion.accel_time"].attrs["units"] == "s"
    assert ds["max_midspan_deflection_m"].attrs["units"] == "m"
    for case in sweep.cases:
        assert_case_matches(ds, case.index, direct_metrics(case.scenario))


def test_histories_on_the_shared_time_grid(small):
    sweep, path, _ = small
    ds = open_sweep(path).load()
    time = ds["time"].values
    assert time[0] == 0.0
    np.testing.assert_allclose(np.diff(time), 0.1, rtol=1e-12)
    for case in sweep.cases:
        direct = direct_result(case.scenario)
        for name in ("midspan_deflection", "swing_angle"):
            expected = np.interp(time, direct.time, direct[name], right=np.nan)
            np.testing.assert_allclose(ds[name].values[case.index], expected, rtol=1e-12)
    # The grid runs to the longest case's end (accel_time 2 s: 3 m / 0.4167 m/s + 2 s); the
    # shorter moves (accel_time 1 s) have NaN after their own end.
    longest = max(float(direct_result(c.scenario).time[-1]) for c in sweep.cases)
    assert time[-1] <= longest < time[-1] + 0.1
    short = ds["midspan_deflection"].values[0]
    assert np.isnan(short[-1]) and np.isfinite(short[0])


def _small_with_another_accel_time():
    """``small``'s sweep with one value of motion.accel_time changed: a different study."""
    return load_sweep(
        sweep_dict(
            {"motion.accel_time": [1.0, 1.5], "motion.profile": ["constant", "sine"]},
            histories={"dt": 0.1, "variables": ["midspan_deflection", "swing_angle"]},
        )
    )


def test_rerun_computes_nothing_and_changed_sweep_is_refused(small, client):
    sweep, path, _ = small
    again = run_sweep(sweep, path, client=client, save_histories=True, progress=False)
    assert (again.computed, again.skipped, again.done) == (0, 4, 4)
    changed = _small_with_another_accel_time()
    with pytest.raises(CranedynError) as err:
        run_sweep(changed, path, client=client, save_histories=True, progress=False)
    message = str(err.value)
    assert "holds a different sweep" in message and "values of motion.accel_time" in message
    assert "--overwrite" in message and "\n" not in message
    with pytest.raises(CranedynError, match="made with --save-histories"):
        run_sweep(sweep, path, client=client, save_histories=False, progress=False)


def test_overwrite_replaces_the_store(client, tmp_path):
    path = tmp_path / "o.zarr"
    first = load_sweep(sweep_dict({"payload.mass": [1e5]}))
    run_sweep(first, path, client=client, progress=False)
    second = load_sweep(sweep_dict({"payload.mass": [2e5, 3e5]}))
    report = run_sweep(second, path, client=client, overwrite=True, progress=False)
    assert report.done == 2
    ds = open_sweep(path).load()
    np.testing.assert_array_equal(ds["payload.mass"].values, [2e5, 3e5])
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_not_a_store_is_never_deleted(client, tmp_path):
    precious = tmp_path / "data"
    precious.mkdir()
    (precious / "keep.txt").write_text("x")
    sweep = load_sweep(sweep_dict({"payload.mass": [1e5]}))
    with pytest.raises(CranedynError, match="is not a cranedyn sweep store"):
        run_sweep(sweep, precious, client=client, overwrite=True, progress=False)
    assert (precious / "keep.txt").read_text() == "x"


def test_a_failed_case_is_recorded_and_the_rest_go_on(client, tmp_path):
    # One Newton iteration per step cannot meet the tolerance: that case fails at its first
    # step with a SimulationError; its neighbours must still be computed.
    sweep = load_sweep(
        sweep_dict(
            {"simulation.max_newton_iter": [25, 1, 25], "payload.mass": [1e5, 2e5, 3e5]},
            combine="zip",
            batch_size=3,
        )
    )
    path = tmp_path / "f.zarr"
    report = run_sweep(sweep, path, client=client, progress=False)
    assert (report.done, report.failed) == (2, 1)
    ds = open_sweep(path).load()
    assert list(ds["status"].values) == ["done", "failed", "done"]
    assert "Newton did not converge" in ds["error"].values[1]
    with pytest.raises(cranedyn.SimulationError) as direct:
        cranedyn.simulate(sweep.cases[1].scenario)
    assert ds["error"].values[1] == str(direct.value)
    assert np.isnan(ds["max_midspan_deflection_m"].values[1])
    for i in (0, 2):
        assert_case_matches(ds, i, direct_metrics(sweep.cases[i].scenario))
    # Failed cases are kept on a rerun, unless asked to try them again.
    assert run_sweep(sweep, path, client=client, progress=False).computed == 0
    retry = run_sweep(sweep, path, client=client, retry_failed=True, progress=False)
    assert (retry.computed, retry.done, retry.failed) == (1, 2, 1)


def test_export_csv_and_parquet(small, tmp_path):
    sweep, path, _ = small
    csv = pd.read_csv(export_summary(path, tmp_path / "summary.csv"))
    parquet = pd.read_parquet(export_summary(path, tmp_path / "summary.parquet"))
    for table in (csv, parquet):
        assert list(table.columns[:5]) == [
            "case",
            "motion.accel_time",
            "motion.profile",
            "status",
            "error",
        ]
        assert len(table) == 4 and (table["status"] == "done").all()
        for case in sweep.cases:
            expected = direct_metrics(case.scenario)["max_midspan_deflection_m"]
            np.testing.assert_allclose(
                table["max_midspan_deflection_m"][case.index], expected, rtol=1e-12
            )
    with pytest.raises(CranedynError, match="unknown suffix"):
        export_summary(path, tmp_path / "summary.xlsx")


def test_export_keeps_whole_numbers_and_booleans(small, tmp_path):
    sweep, path, _ = small
    csv = export_summary(path, tmp_path / "summary.csv")
    header, first = csv.read_text().splitlines()[:2]
    row = dict(zip(header.split(","), first.split(","), strict=True))
    expected = direct_result(sweep.cases[0].scenario).summary()
    assert row["steps"] == str(expected["steps"]) and row["modes"] == str(expected["modes"])
    parquet = pd.read_parquet(export_summary(path, tmp_path / "summary.parquet"))
    assert str(parquet["steps"].dtype) == "Int64" and str(parquet["modes"].dtype) == "Int64"
    assert parquet["max_midspan_deflection_m"].dtype == np.float64


def test_summary_table_turns_kinds_back_and_failures_into_na():
    import xarray as xr

    from cranedyn.sweep.run import metric_kinds
    from cranedyn.sweep.store import summary_table

    assert metric_kinds({"a": True, "b": 3, "c": 1.0, "d": None}) == {"a": "bool", "b": "int"}
    ds = xr.Dataset(
        {
            "status": ("case", np.array(["done", "failed"], dtype=object)),
            "error": ("case", np.array(["", "x"], dtype=object)),
            "flag": ("case", [1.0, np.nan], {"value_kind": "bool"}),
            "count": ("case", [7.0, np.nan], {"value_kind": "int"}),
        },
        coords={"case": [0, 1]},
        attrs={"axes": [], "metrics": ["flag", "count"]},
    )
    table = summary_table(ds)
    assert table["flag"].tolist()[0] is True and table["flag"].isna().tolist() == [False, True]
    assert table["count"].tolist()[0] == 7 and str(table["count"].dtype) == "Int64"
    assert table.to_csv(index=False).splitlines()[1:] == ["0,done,,True,7", "1,failed,x,,"]


def test_xarray_opens_a_store_without_a_warning(small):
    import warnings

    import xarray as xr

    _, path, _ = small
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the "consolidated metadata" RuntimeWarning
        ds = xr.open_zarr(str(path))
    assert set(ds.attrs["metrics"]) <= set(ds.data_vars)
    assert "max_midspan_deflection_m" in ds.data_vars


def test_plots_lines_and_heatmap(small):
    _, path, _ = small
    ds = open_sweep(path)
    fig = plot_sweep(ds, "max_midspan_deflection_m", "motion.accel_time", hue="motion.profile")
    lines = fig.axes[0].get_lines()
    assert len(lines) == 2
    table = ds[["max_midspan_deflection_m"]].load()
    sine = table.where(ds["motion.profile"] == "sine", drop=True)
    np.testing.assert_allclose(lines[1].get_ydata(), sine["max_midspan_deflection_m"].values)
    heat = plot_sweep(ds, "max_abs_swing_angle_rad", "motion.accel_time", y="motion.profile")
    assert heat.axes[0].collections[0].get_array().shape == (2, 2)
    with pytest.raises(CranedynError, match="did you mean 'max_midspan_deflection_m'"):
        plot_sweep(ds, "max_midspan_deflection", "motion.accel_time", hue="motion.profile")
    with pytest.raises(CranedynError, match="also varies"):
        plot_sweep(ds, "max_midspan_deflection_m", "motion.accel_time")
    one = plot_sweep(
        ds, "max_midspan_deflection_m", "motion.accel_time", select={"motion.profile": "sine"}
    )
    np.testing.assert_allclose(one.axes[0].get_lines()[0].get_ydata(), lines[1].get_ydata())


def test_a_worker_killed_mid_sweep_has_its_cases_retried(client, tmp_path):
    """A worker process dies (SIGKILL) while it runs a case; the scheduler retries the case
    on another worker and the store ends complete and exact.

    The kill is triggered by the case itself, not by timing: a worker plugin kills its own
    process when the first case starts executing there (once, guarded by an exclusive file),
    so the worker is mid-case however loaded the machine is.
    """
    from distributed.diagnostics.plugin import WorkerPlugin

    flag = tmp_path / "killed-pid"

    class KillOnFirstCase(WorkerPlugin):  # defined here: pickled by value to the workers
        name = "kill-on-first-case"

        def __init__(self, path: str):
            self.path = path

        def transition(self, key, start, finish, *args, **kwargs):
            if finish != "executing" or not str(key).startswith("cranedyn-cases-"):
                return
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                return  # only the first case anywhere
            os.write(fd, str(os.getpid()).encode())
            os.close(fd)
            os.kill(os.getpid(), signal.SIGKILL)

    sweep = load_sweep(
        sweep_dict({"payload.mass": [1e5, 1.5e5, 2e5, 2.5e5, 3e5, 3.5e5]}, batch_size=1)
    )
    client.register_plugin(KillOnFirstCase(str(flag)))
    try:
        report = run_sweep(sweep, tmp_path / "k.zarr", client=client, progress=False)
    finally:
        client.unregister_worker_plugin(KillOnFirstCase.name)
    killed = int(flag.read_text())  # a worker did die in a case
    assert (report.done, report.failed) == (6, 0)
    ds = open_sweep(tmp_path / "k.zarr").load()
    assert list(ds["status"].values) == ["done"] * 6
    for case in sweep.cases:
        assert_case_matches(ds, case.index, direct_metrics(case.scenario))
    client.wait_for_workers(2, timeout=60)
    assert killed not in client.run(os.getpid).values()


def test_cli_export_and_plot_write_their_files(small, tmp_path):
    from cranedyn.cli import main

    _, path, _ = small
    main(["sweep-export", str(path), "-o", str(tmp_path / "s.parquet")])
    assert len(pd.read_parquet(tmp_path / "s.parquet")) == 4
    figure = tmp_path / "heat.png"
    main(
        [
            "sweep-plot",
            str(path),
            "--metric",
            "max_midspan_deflection_m",
            "--x",
            "motion.accel_time",
            "--y",
            "motion.profile",
            "-o",
            str(figure),
        ]
    )
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(SystemExit) as exit_:
        main(["sweep-plot", str(path), "--metric", "max_midspan", "--x", "motion.accel_time"])
    assert exit_.value.code == 2


def test_a_store_written_by_an_older_cranedyn_resumes(small, client):
    """An older cranedyn wrote the default ``spline`` beside every profile into the study's
    base scenario, so its fingerprint differs from this one's for the same study: the store
    still resumes (nothing computed again), and a really changed study is still refused."""
    import json

    import zarr

    sweep, path, _ = small
    group = zarr.open_group(str(path), mode="r+", zarr_format=3)
    study = json.loads(group.attrs["study"])
    current = (group.attrs["study"], group.attrs["fingerprint"])
    study["base"]["motion"]["spline"] = "clamped"  # as cranedyn wrote it before
    older = json.dumps(study)
    group.attrs["study"] = older
    group.attrs["fingerprint"] = "0" * 64
    try:
        again = run_sweep(sweep, path, client=client, save_histories=True, progress=False)
        assert (again.computed, again.skipped, again.done) == (0, 4, 4)
        changed = _small_with_another_accel_time()
        with pytest.raises(CranedynError, match="values of motion.accel_time"):
            run_sweep(changed, path, client=client, save_histories=True, progress=False)
    finally:
        group.attrs["study"], group.attrs["fingerprint"] = current
