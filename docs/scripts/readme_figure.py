"""Regenerate docs/images/paper_fig06_phase_planes.png, the figure shown in the README.

Run from the repository root: ``python docs/scripts/readme_figure.py``. It reruns the three
runs of the paper's section 4.2.2 (acceleration time = swing period) and draws their phase
planes as ``cranedyn reproduce`` does, at a lower resolution.
"""

from pathlib import Path

from cranedyn.paper import studies
from cranedyn.solve.simulate import simulate
from cranedyn.viz import plots

runs = studies.plan()
results = {}
for i, profile in enumerate(studies.PROFILES):
    result = simulate(runs[f"4.2.2/{profile}"])
    peak = result.summary()["max_abs_trolley_acceleration_m_s2"]
    results[f"({'abc'[i]}) {profile}: peak a = {peak:.4f} m/s²"] = studies.thin(result, 3000)
fig = plots.phase_planes(results, "swing phase planes, acceleration time = swing period (l = 20 m)")
out = Path(__file__).resolve().parents[1] / "images" / "paper_fig06_phase_planes.png"
print(plots.save_figure(fig, out, dpi=64))
