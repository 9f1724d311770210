"""A duty on a dask cluster, and a sweep store as a duty."""

from __future__ import annotations

import numpy as np
import pytest
from sweep_helpers import BASE, TINY, direct_result, sweep_dict

import cranedyn
from cranedyn.sweep.duty import load_duty, run_duty
from cranedyn.sweep.run import run_sweep
from cranedyn.sweep.spec import load_sweep

OVERRIDES = {**TINY, "girder.section_modulus": 0.05}


@pytest.fixture(scope="module")
def client():
    """One 2-process LocalCluster for the tests of this module."""
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
        ) as cluster,
        Client(cluster) as c,
    ):
        yield c


def test_a_duty_on_the_cluster_equals_the_duty_run_here(client):
    duty = load_duty(
        {
            "base": BASE,
            "overrides": OVERRIDES,
            "sections": [3.0, 15.5],
            "design_life_years": 30,
            "batch_size": 1,
            "classes": [
                {"name": f"m{k}", "count_per_year": 100 * (k + 1), "overrides": {"payload.mass": m}}
                for k, m in enumerate([1e5, 2e5, 3e5])
            ],
        }
    )
    here = run_duty(duty, progress=False)
    there = run_duty(duty, client=client, progress=False)
    np.testing.assert_array_equal(there.damage_per_move, here.damage_per_move)
    np.testing.assert_array_equal(
        there.quasi_static_damage_per_move, here.quasi_static_damage_per_move
    )
    assert there.to_dict() == here.to_dict()


def test_a_sweep_store_serves_as_a_duty(client, tmp_path):
    import xarray as xr

    sweep = load_sweep(sweep_dict({"payload.mass": [1e5, 3e5]}, {"girder.section_modulus": 0.05}))
    store = tmp_path / "study.zarr"
    run_sweep(sweep, store, client=client, progress=False)
    damage = [direct_result(c.scenario).summary()["fatigue_damage"] for c in sweep.cases]
    assert all(d > 0 for d in damage)

    # counts as a list, one per case
    duty = load_duty({"store": str(store), "counts": [400, 100], "design_life_years": 20})
    report = run_duty(duty)
    assert report.damage_per_year == pytest.approx(400 * damage[0] + 100 * damage[1], rel=1e-12)
    data = report.to_dict()
    assert data["worst_section_m"] == 15.5 and data["note"] == ""
    assert [r["name"] for r in data["classes"]] == [
        "payload.mass = 100000",
        "payload.mass = 300000",
    ]

    # counts as a per-case variable written into the store (docs/fatigue.md: the store's own
    # attributes go along, so that it stays a sweep store)
    ds = xr.open_zarr(str(store), consolidated=False, zarr_format=3)
    ds["moves_per_year"] = ("case", np.array([400.0, 100.0]))
    ds[["moves_per_year"]].to_zarr(str(store), mode="a", consolidated=False, zarr_format=3)
    again = run_duty(
        load_duty({"store": str(store), "counts": "moves_per_year", "design_life_years": 20})
    )
    assert again.damage_per_year == report.damage_per_year

    with pytest.raises(cranedyn.ScenarioError, match="moves_per_yaer.*did you mean"):
        load_duty({"store": str(store), "counts": "moves_per_yaer", "design_life_years": 20})
    with pytest.raises(cranedyn.ScenarioError, match="list of 2 numbers"):
        load_duty({"store": str(store), "counts": [1.0], "design_life_years": 20})
    with pytest.raises(cranedyn.ScenarioError, match=r"counts\[1\].*>= 0"):
        load_duty({"store": str(store), "counts": [1.0, -2.0], "design_life_years": 20})
