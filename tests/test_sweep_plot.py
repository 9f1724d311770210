"""sweep-plot: labels from the key's long name with one unit, coincident lines visible, axes
fitted to the data. On a small synthetic store (no sweep needs to run)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from cranedyn.sweep.plot import plot_sweep


def store() -> xr.Dataset:
    mass = np.repeat([1e5, 2e5, 3e5], 3)
    length = np.tile([6.0, 10.0, 14.0], 3)
    # lengths 6 and 10 give the same value (a metric that does not depend on the cable),
    # 14 a different one; the values vary in the 4th significant digit only
    value = 0.0346 + 1e-6 * mass / 1e5 + np.where(length == 14.0, 2e-6, 0.0)
    return xr.Dataset(
        {
            "status": ("case", np.array(["done"] * 9, dtype=object)),
            "error": ("case", np.array([""] * 9, dtype=object)),
            "max_midspan_deflection_m": (
                "case",
                value,
                {"units": "m", "long_name": "max midspan deflection m"},
            ),
        },
        coords={
            "case": np.arange(9),
            "payload.mass": ("case", mass, {"units": "kg", "long_name": "payload mass m_p"}),
            "payload.cable_length": (
                "case",
                length,
                {"units": "m", "long_name": "cable length l"},
            ),
        },
        attrs={"axes": ["payload.mass", "payload.cable_length"], "metrics": [
            "max_midspan_deflection_m"]},
    )  # fmt: skip


def test_labels_are_long_names_with_one_unit():
    fig = plot_sweep(
        store(), "max_midspan_deflection_m", "payload.mass", hue="payload.cable_length"
    )
    ax = fig.axes[0]
    assert ax.get_xlabel() == "payload mass m_p (kg)"
    assert ax.get_ylabel() == "max midspan deflection (m)"  # not "... m (m)"
    assert ax.get_legend().get_title().get_text() == "cable length l (m)"


def test_coincident_lines_are_said_and_drawn_apart(tmp_path):
    fig = plot_sweep(
        store(), "max_midspan_deflection_m", "payload.mass", hue="payload.cable_length"
    )
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["6", "10 (= 6)", "14"]
    styles = [line.get_linestyle() for line in ax.get_lines()]
    assert len(set(styles)) == 3  # a dashed line over the solid one stays visible
    assert "cable length l (m): 10 lies on 6" in ax.get_title()
    fig.savefig(tmp_path / "coincident.png")


def test_axes_are_fitted_to_the_data():
    fig = plot_sweep(
        store(), "max_midspan_deflection_m", "payload.mass", hue="payload.cable_length"
    )
    ax = fig.axes[0]
    lo, hi = 0.0346 + 1e-6, 0.0346 + 3e-6 + 2e-6
    y0, y1 = ax.get_ylim()
    # 5 % margins on the data's range, not a range from 0 or a wide default
    assert (
        abs((y0 - lo) - (-0.05 * (hi - lo))) < 1e-12 and abs((y1 - hi) - 0.05 * (hi - lo)) < 1e-12
    )
    x0, x1 = ax.get_xlim()
    assert (x0, x1) == (1e5 - 0.05 * 2e5, 3e5 + 0.05 * 2e5)
    fig.canvas.draw()
    assert ax.yaxis.get_major_formatter().get_offset() == ""  # no "+3.46e-2" offset
