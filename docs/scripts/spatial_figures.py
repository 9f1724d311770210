"""Regenerate the figures of spatial moves (README, docs/analysis.md section 6):
``python docs/scripts/spatial_figures.py`` from the repository root.

Writes docs/images/spatial_plan_view.png (the payload's path seen from above),
docs/images/spatial_animation_frame.png (one frame of ``cranedyn animate``: elevation and
plan) and docs/images/spatial_two_axis_design.png (``cranedyn design-motion --plot``). The
crane is the shipped examples/spatial_move.toml (the assumed QD-300t/31m set); the first two
use its move unshaped, with the bridge travelling 6 m from t = 2 s, so the payload swings in
both planes. Takes about ten seconds.
"""

from pathlib import Path

import cranedyn
from cranedyn.analysis import two_axis_options
from cranedyn.paper.studies import example_path
from cranedyn.viz.analysis import plot_two_axis_options
from cranedyn.viz.animate import build_scene
from cranedyn.viz.plots import save_figure
from cranedyn.viz.spatial import plan_view

OUT = Path(__file__).resolve().parents[1] / "images"

example = cranedyn.load_scenario(example_path("spatial_move.toml"))
skew = example.replace(
    {
        "title": "QD-300t/31m, trolley 12 m and bridge 6 m from t = 2 s, unshaped (assumed crane)",
        "motion.shaper": "none",
        "bridge.shaper": "none",
        "bridge.distance": 6.0,
        "bridge.accel_time": 3.0,
        "bridge.start_time": 2.0,
        "simulation.dt": 0.005,
    }
)
result = cranedyn.simulate(skew)
print(save_figure(plan_view(result), OUT / "spatial_plan_view.png", dpi=100))
fig, draw, count, _ = build_scene(result, frames=60)
draw(40)
print(save_figure(fig, OUT / "spatial_animation_frame.png", dpi=80))
options = two_axis_options(example)
print(save_figure(plot_two_axis_options(example, options), OUT / "spatial_two_axis_design.png"))
