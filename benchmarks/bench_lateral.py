"""Kernel time per step of the spatial moves with lateral girder modes, against the planar
baseline measured in the same process.

    python benchmarks/bench_lateral.py                 # best of 7 warm runs per case
    python benchmarks/bench_lateral.py --repeats 15 --json

The crane is the representative QD-300t/31m (examples/qd300t31m.toml, assumed parameters;
N = 10 vertical modes, dt = 1 ms, the full 69.8 s trolley move). Cases:

1. ``planar``: the example as it is (the baseline);
2. ``spherical``: the spherical swing with the bridge travelling at the same time (constant
   profile, 0.5 m/s, 5 s to accelerate, 30 m), laterally rigid girder;
3. ``spherical + 10 lateral``: the same with ``simulation.lateral_modes = 10`` and
   ``girder.lateral_second_moment = 0.08`` m⁴ (assumed: a quarter of the vertical I).

Each case is timed as the kernel's integration of a pre-sampled drive
(``cranedyn.solve.kernel.integrate``) and as the streamed scenario -> Result path, best of
``--repeats`` warm runs, wall (time.perf_counter) and CPU (time.process_time) time. The
target of issue 12 is case 3 at <= 1.5 us per step (kernel integration).

    python benchmarks/bench_lateral.py --base /path/to/old/src --rounds 9

times the planar case alone in alternating fresh processes of this tree's src and an older
one (best CPU and wall time per tree over the rounds, and the ratio new / base): the planar
path must be no slower than before the lateral modes.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

from timing import best

import cranedyn
from cranedyn.solve import kernel
from cranedyn.solve import simulate as runner

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "qd300t31m.toml"
BRIDGE = {"profile": "constant", "max_speed": 0.5, "accel_time": 5.0, "distance": 30.0}


def cases() -> dict[str, cranedyn.Scenario]:
    base = cranedyn.load_scenario(EXAMPLE)
    raw = base.model_dump(exclude_none=True)
    spatial = {**raw, "bridge": BRIDGE, "simulation": {**raw["simulation"], "swing": "spherical"}}
    lateral = {
        **spatial,
        "girder": {**raw["girder"], "lateral_second_moment": 0.08},
        "simulation": {**spatial["simulation"], "lateral_modes": 10},
    }
    return {
        "planar": base,
        "spherical": cranedyn.load_scenario(spatial),
        "spherical + 10 lateral": cranedyn.load_scenario(lateral),
    }


def planar_child(repeats: int) -> None:
    """Print the planar case's best wall and CPU times (s) as JSON (one tree, this process)."""
    scenario = cranedyn.load_scenario(EXAMPLE)
    setup = runner.prepare(scenario)[:5]
    kernel.integrate(*setup)  # compile or load from the cache
    runner._simulate_streamed(scenario, None)
    out = {
        "steps": setup[1].n_steps,
        "integrate": best(lambda: kernel.integrate(*setup), repeats),
        "path": best(lambda: runner._simulate_streamed(scenario, None), repeats),
    }
    print(json.dumps(out))


def planar_against(base: Path, rounds: int, repeats: int) -> dict:
    """The planar case in alternating processes of ``base`` and this tree's src."""
    trees = {"base": base, "new": Path(__file__).resolve().parent.parent / "src"}
    found: dict = {tree: {"integrate": [], "path": []} for tree in trees}
    load = [os.getloadavg()[0]]
    for r in range(rounds):
        order = list(trees) if r % 2 == 0 else list(trees)[::-1]
        for tree in order:
            env = {**os.environ, "PYTHONPATH": str(trees[tree])}
            command = [sys.executable, __file__, "--planar-child", "--repeats", str(repeats)]
            proc = subprocess.run(command, capture_output=True, text=True, env=env, check=True)
            row = json.loads(proc.stdout.strip().splitlines()[-1])
            for part in ("integrate", "path"):
                found[tree][part].append(row[part])
        load.append(os.getloadavg()[0])
    steps = row["steps"]
    out: dict = {"load_average_1min": load, "steps": steps}
    for part in ("integrate", "path"):
        for kind, index in (("wall", 0), ("cpu", 1)):
            b = min(t[index] for t in found["base"][part]) / steps * 1e6
            n = min(t[index] for t in found["new"][part]) / steps * 1e6
            out[f"{part}_{kind}"] = {"base_us_per_step": b, "new_us_per_step": n, "new/base": n / b}
            print(f"planar {part:<9} {kind:<4} base {b:6.3f} us/step  new {n:6.3f}  x{n / b:.3f}")
    print("load average (1 min) per round:", ", ".join(f"{x:.2f}" for x in load))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--base", type=Path, help="src folder of an older tree (planar only)")
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--planar-child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.planar_child:
        planar_child(args.repeats)
        return
    if args.base is not None:
        found = planar_against(args.base, args.rounds, args.repeats)
        if args.json:
            print(json.dumps(found))
        return
    results: dict = {"load_average_1min_before": os.getloadavg()[0], "cases": {}}
    prepared = {}
    for name, scenario in cases().items():
        setup = runner.prepare(scenario)[:5]
        kernel.integrate(*setup)  # compile or load from the cache
        runner._simulate_streamed(scenario, None)
        prepared[name] = (scenario, setup)
    # Interleaved rounds: every case once per round, so a change of the machine's load
    # reaches all of them alike.
    times = {name: {"integrate": [], "path": []} for name in prepared}
    for _ in range(args.repeats):
        for name, (scenario, setup) in prepared.items():
            times[name]["integrate"].append(best(lambda s=setup: kernel.integrate(*s), 1))
            times[name]["path"].append(
                best(lambda sc=scenario: runner._simulate_streamed(sc, None), 1)
            )
    planar = planar_cpu = None
    for name, (_, setup) in prepared.items():
        steps = setup[1].n_steps
        wall_i = min(w for w, _ in times[name]["integrate"])
        cpu_i = min(c for _, c in times[name]["integrate"])
        wall_p = min(w for w, _ in times[name]["path"])
        cpu_p = min(c for _, c in times[name]["path"])
        planar, planar_cpu = planar or wall_i, planar_cpu or cpu_i
        row = {
            "steps": steps,
            "dof": setup[0].n_dof,
            "integrate_us_per_step": wall_i / steps * 1e6,
            "integrate_cpu_us_per_step": cpu_i / steps * 1e6,
            "path_us_per_step": wall_p / steps * 1e6,
            "path_cpu_us_per_step": cpu_p / steps * 1e6,
            "integrate_vs_planar": wall_i / planar,
            "integrate_cpu_vs_planar": cpu_i / planar_cpu,
        }
        results["cases"][name] = row
        print(
            f"{name:<24} n_dof {row['dof']:>3}  integrate {row['integrate_us_per_step']:6.3f} "
            f"us/step (cpu {row['integrate_cpu_us_per_step']:6.3f})  path "
            f"{row['path_us_per_step']:6.3f} us/step (cpu {row['path_cpu_us_per_step']:6.3f})  "
            f"x{row['integrate_vs_planar']:.2f} of planar "
            f"(cpu x{row['integrate_cpu_vs_planar']:.2f})"
        )
    results["load_average_1min_after"] = os.getloadavg()[0]
    print(
        f"load average (1 min): {results['load_average_1min_before']:.2f} before, "
        f"{results['load_average_1min_after']:.2f} after"
    )
    if args.json:
        print(json.dumps(results))


if __name__ == "__main__":
    main()
