"""Regenerate the figures of docs/analysis.md:  python docs/scripts/analysis_figures.py

Writes PNG files to docs/images/. Uses the representative QD-300t/31m crane (assumed
parameters) shipped as cranedyn/examples/qd300t31m.toml. Takes about a minute.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import cranedyn  # noqa: E402
from cranedyn.model.design import (  # noqa: E402
    design_histories,
    modal_static_moment,
    static_moment,
)
from cranedyn.model.girder import ModalGirder  # noqa: E402
from cranedyn.motion import trolley_motion  # noqa: E402
from cranedyn.viz.analysis import (  # noqa: E402
    plot_frequencies,
    plot_residual_swing_map,
    plot_shaped_moves,
    plot_shaper_sensitivity,
)

OUT = Path(__file__).resolve().parents[1] / "images"
EXAMPLE = Path(cranedyn.__file__).parent / "examples" / "qd300t31m.toml"


def save(fig, name):
    OUT.mkdir(parents=True, exist_ok=True)
    fig.savefig(OUT / name, dpi=110)
    print("wrote", OUT / name)


def elastic_rope(qd):
    """The load set down suddenly at midspan (girder released undeformed): rigid vs elastic
    rope, with the loaded frequencies of ``cranedyn modes`` for comparison."""
    from cranedyn.analysis import frequency_table

    data = qd.to_dict()
    data["motion"] = {"profile": "table", "times": [0.0, 3.0], "positions": [15.5, 15.5]}
    drop = cranedyn.load_scenario(data).replace(
        {"simulation.initial_girder": "rest", "simulation.dt": 0.001, "simulation.duration": 3.0}
    )
    elastic_s = drop.replace({"simulation.model": "elastic_pendulum", "payload.rope_EA": 2.0e9})
    rigid, elastic = cranedyn.simulate(drop), cranedyn.simulate(elastic_s)
    f_rigid = frequency_table(drop).loaded[0] / (2 * math.pi)
    f_elastic = frequency_table(elastic_s).loaded[:2] / (2 * math.pi)
    fig = Figure(figsize=(7, 5.5), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    runs = (
        (f"rigid rope (pendulum): mode {f_rigid:.3g} Hz", rigid),
        (f"elastic rope, EA = 2e9 N: modes {f_elastic[0]:.3g} and {f_elastic[1]:.3g} Hz", elastic),
    )
    for label, r in runs:
        top.plot(r.time, 1e3 * r.midspan_deflection, label=label)
        bottom.plot(r.time, 1e-6 * r.rope_tension, label=label)
    top.set_ylabel("midspan deflection (mm)")
    bottom.set_ylabel("rope tension (MN)")
    bottom.set_xlabel("time (s)")
    top.set_title(
        "QD-300t/31m (assumed parameters): load released on the undeformed girder at midspan",
        fontsize=10,
    )
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="lower right")
    save(fig, "analysis_elastic_rope.png")


def shaped(qd):
    results = {}
    for shaper in ("none", "zv", "zvd"):
        s = qd.replace({"motion.shaper": shaper, "simulation.dt": 0.005})
        stop = trolley_motion(s).stop_time
        results[f"constant, shaper {shaper}"] = cranedyn.simulate(
            s.replace({"simulation.duration": stop + 15.0})
        )
    save(plot_shaped_moves(results), "analysis_shaped_moves.png")


def sensitivity(qd):
    l0 = qd.payload.cable_length
    omega0 = math.sqrt(qd.simulation.gravity / l0)
    ratios = [0.8, 0.9, 1.0, 1.1, 1.2]
    simulated = {"zv": ([], []), "zvd": ([], [])}
    for ratio in ratios:
        real = {"payload.cable_length": l0 * ratio, "simulation.dt": 0.005}
        base = qd.replace(real)
        stop = trolley_motion(base).stop_time
        un = cranedyn.simulate(base.replace({"simulation.duration": stop + 10.0})).summary()
        for shaper in ("zv", "zvd"):
            s = base.replace({"motion.shaper": shaper, "motion.shaper_frequency": omega0})
            stop = trolley_motion(s).stop_time
            r = cranedyn.simulate(s.replace({"simulation.duration": stop + 10.0})).summary()
            simulated[shaper][0].append(ratio)
            simulated[shaper][1].append(
                r["residual_swing_amplitude_rad"] / un["residual_swing_amplitude_rad"]
            )
    design = qd.replace({"motion.shaper": "zv"})
    save(plot_shaper_sensitivity(design, simulated=simulated), "analysis_shaper_sensitivity.png")


def design_quantities(qd):
    """DAF against speed for the moving force (with Frýba's values), and the midspan moment
    against the number of modes, plain and corrected."""
    fig = Figure(figsize=(9, 4), layout="constrained")
    left, right = fig.subplots(1, 2)
    L, E, RHO, A, I, G, P = 20.0, 2.1e11, 7850.0, 0.05, 0.01, 9.81, 1.0e5
    omega1 = (math.pi / L) ** 2 * math.sqrt(E * I / (RHO * A))
    alphas = np.linspace(0.05, 1.0, 20)
    dafs = []
    for alpha in alphas:
        v = alpha * omega1 * L / math.pi
        s = cranedyn.load_scenario(
            {
                "girder": {
                    "length": L,
                    "youngs_modulus": E,
                    "density": RHO,
                    "area": A,
                    "second_moment": I,
                },
                "trolley": {"mass": P / G / 2},
                "payload": {"mass": P / G / 2, "cable_length": 1.0},
                "motion": {"profile": "uniform", "start": 0.0, "max_speed": v, "distance": L},
                "simulation": {
                    "model": "force",
                    "modes": 9,
                    "dt": 2 * math.pi / omega1 / 400,
                    "duration": 1.5 * L / v,
                    "gravity": G,
                    "initial_girder": "rest",
                },
            }  # fmt: skip
        )
        dafs.append(cranedyn.simulate(s).summary()["dynamic_amplification_factor"])
    left.plot(alphas, dafs, "-", label="cranedyn, moving force (9 modes)")
    left.plot([0.25, 0.5], [1.258, 1.705], "ks", mfc="none", label="Frýba's values")
    left.set_xlabel("speed ratio α = v / v_cr")
    left.set_ylabel("dynamic amplification factor")
    left.set_title("DAF of a moving force", fontsize=10)
    left.grid(True, alpha=0.3)
    left.legend(fontsize=8)

    g = qd.girder
    weight = (qd.trolley.mass + qd.payload.mass) * qd.simulation.gravity
    exact = float(static_moment(g.length, weight, g.length / 2, g.length / 2))
    modes = np.arange(1, 82, 2)
    plain = []
    for n in modes:
        girder = ModalGirder(g.length, g.youngs_modulus * g.second_moment, g.density * g.area, n)
        plain.append(float(modal_static_moment(girder, weight, g.length / 2, g.length / 2)))
    plain = np.array(plain)
    right.loglog(modes, 100 * (1 - plain / exact), "o-", ms=3, label="modal series")
    right.loglog(modes, 100 * 4 / (math.pi**2 * modes), "k--", lw=1, label="4 / (π² N)")
    run = cranedyn.simulate(
        qd.replace({"simulation.model": "force", "simulation.dt": 0.02, "simulation.modes": 5})
    )
    corrected = design_histories(run)["midspan_moment_corrected"].max()
    right.axhline(100 * abs(1 - corrected / exact), color="C2",
                  label="statically corrected, 5 modes (crawling crane run)")  # fmt: skip
    right.set_xlabel("number of modes N")
    right.set_ylabel("midspan moment error, load at midspan (%)")
    right.set_title("Modal bending moment under a point load", fontsize=10)
    right.grid(True, which="both", alpha=0.3)
    right.legend(fontsize=8)
    save(fig, "analysis_design_quantities.png")


def fastest_move(qd):
    """optimize-motion on the QD move: residual <= 5 mrad for cable lengths 8..12 m."""
    from cranedyn.analysis.motion_optimize import default_limits, optimize_motion
    from cranedyn.viz.analysis import plot_pareto_front

    report = optimize_motion(qd, default_limits(qd, 0.005, (8.0, 12.0)))
    save(plot_pareto_front(report), "analysis_pareto_front.png")


def main(only=None):
    qd = cranedyn.load_scenario(EXAMPLE)
    jobs = {
        "frequencies": lambda: save(plot_frequencies(qd), "analysis_frequencies.png"),
        "map": lambda: save(plot_residual_swing_map(qd), "analysis_residual_swing_map.png"),
        "shaped": lambda: shaped(qd),
        "sensitivity": lambda: sensitivity(qd),
        "elastic": lambda: elastic_rope(qd),
        "design": lambda: design_quantities(qd),
        "fastest": lambda: fastest_move(qd),
    }
    for name, job in jobs.items():
        if only is None or name in only:
            job()


if __name__ == "__main__":
    import sys

    main(sys.argv[1:] or None)
