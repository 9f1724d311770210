"""End-to-end plumbing: scenario -> simulate -> summary -> files."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import cranedyn

SUMMARY_KEYS = {
    "max_midspan_deflection_m",
    "time_of_max_midspan_deflection_s",
    "max_abs_swing_angle_rad",
    "residual_swing_amplitude_rad",
    "max_abs_swing_after_stop_rad",
    "swing_angle_at_stop_rad",
    "swing_rate_at_stop_rad_s",
    "trolley_deflection_rate_at_stop_m_s",
    "max_abs_trolley_acceleration_m_s2",
    "max_wheel_load_N",
    "max_rope_tension_N",
}


@pytest.mark.parametrize("model", ["force", "mass", "pendulum"])
def test_summary_has_contract_keys(short_qd300, model):
    result = cranedyn.simulate(short_qd300.replace({"simulation.model": model}))
    summary = result.summary()
    assert SUMMARY_KEYS <= summary.keys()
    json.dumps(summary)  # serialisable
    assert np.isfinite(result.midspan_deflection).all()


def test_netcdf_roundtrip(short_qd300, tmp_path):
    result = cranedyn.simulate(short_qd300)
    path = result.to_netcdf(tmp_path / "run.nc")
    back = cranedyn.open_result(path)
    np.testing.assert_array_equal(back.time, result.time)
    np.testing.assert_array_equal(back.swing_angle, result.swing_angle)
    ds = result.to_xarray()
    for name in ds.data_vars:
        assert "units" in ds[name].attrs and "long_name" in ds[name].attrs
    assert not list(tmp_path.glob(".*tmp"))


def test_cli_run_json(short_qd300, tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(short_qd300.to_toml())
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "cranedyn.cli",
            "run",
            str(path),
            "--json",
            "--out",
            str(tmp_path / "r.nc"),
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    assert SUMMARY_KEYS <= summary.keys()
    assert (tmp_path / "r.nc").stat().st_size > 0
