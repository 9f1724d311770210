"""Peak memory per stored row of one run: ``python benchmarks/memory_probe.py kernel 5e-5``.

Loads the representative move, sets ``simulation.integrator`` and ``simulation.dt``, runs a 1 s
warm-up (compiling the kernel if needed), then the whole move and its summary, and prints the
rise of the peak resident memory per stored row: the numbers behind the scenario's memory
estimate (docs/performance.md, "Memory of the histories").
"""

import resource
import sys
from pathlib import Path

import cranedyn

EXAMPLE = Path(__file__).resolve().parents[1] / "src" / "cranedyn" / "examples" / "qd300t31m.toml"


def main(integrator: str, dt: float) -> None:
    scenario = cranedyn.load_scenario(EXAMPLE).replace(
        {"simulation.dt": dt, "simulation.integrator": integrator}
    )
    cranedyn.simulate(scenario.replace({"simulation.duration": 1.0}))
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    result = cranedyn.simulate(scenario)
    result.summary()
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    rows = len(result.time)
    print(
        f"{integrator}: {rows} rows, peak {after / 1024:.0f} MB, "
        f"{(after - before) * 1024 / rows:.0f} B per row"
    )


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]))
