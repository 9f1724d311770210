"""The spherical swing per step, beside the planar pendulum, in one process.

    python benchmarks/bench_spatial.py              # about half a minute
    python benchmarks/bench_spatial.py --json

The runs are the QD-300t/31m example (examples/qd300t31m.toml: N = 10 vertical modes, dt = 1
ms, the 69.8 s move) as it is (planar pendulum), and with ``simulation.swing = "spherical"``
and a bridge travelling 12 m at 0.5 m/s (4 s acceleration) while the trolley traverses, once
on the rigid rope and once on an elastic one (``simulation.model = "elastic_pendulum"``); and
the planar and the spherical rigid rope again with the hoist raising the load 2 m at
0.1333 m/s from t = 5 s (a run with a hoist goes through the kernel's event stepper). All
are warm and timed alternately, round after round; each figure is the best over the rounds,
CPU time (``time.process_time``) beside wall time, with the load average. The target of the
spatial issue (<= 1.5 us/step) is for spherical + 10 vertical + 10 lateral modes; the lateral
modes are not in this run.
"""

from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path

from timing import once

import cranedyn
from cranedyn.solve import kernel
from cranedyn.solve import simulate as runner

HERE = Path(__file__).resolve().parent
EXAMPLE = HERE.parent / "src" / "cranedyn" / "examples" / "qd300t31m.toml"
BRIDGE = {"profile": "constant", "max_speed": 0.5, "accel_time": 4.0, "distance": 12.0}
HOIST = {"profile": "constant", "speed": 0.1333, "accel_time": 1.0, "distance": 2.0,
         "start_time": 5.0}  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=10)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    planar = cranedyn.load_scenario(EXAMPLE)
    data = planar.model_dump()
    data["simulation"]["swing"] = "spherical"
    data["bridge"] = BRIDGE
    spherical = cranedyn.load_scenario({k: v for k, v in data.items() if v is not None})
    # the same move on an elastic rope (spherical_elastic_pendulum: stretch and two angles),
    # eight falls of EA = 1.9e8 N: k = 1.5e8 N/m at 10 m, the 300 t load bouncing at 22 rad/s
    data["simulation"]["model"] = "elastic_pendulum"
    data["payload"].update(rope_EA=1.9e8, rope_falls=8)
    elastic = cranedyn.load_scenario({k: v for k, v in data.items() if v is not None})
    hoist = {f"hoist.{k}": v for k, v in HOIST.items()}
    cases = {
        "planar pendulum": planar,
        "spherical + bridge": spherical,
        "spherical elastic + bridge": elastic,
        "planar pendulum + hoist": planar.replace(hoist),
        "spherical + bridge + hoist": spherical.replace(hoist),
    }
    parts = {}
    steps = {}
    for name, s in cases.items():
        model, drive, u0, v0, settings, _ = runner.prepare(s)
        kernel.integrate(model, drive, u0, v0, settings)  # compile or load
        cranedyn.simulate(s).summary()
        steps[name] = drive.n_steps
        parts[f"{name}: integration"] = (
            name,
            lambda a=(model, drive, u0, v0, settings): kernel.integrate(*a),
        )
        parts[f"{name}: simulate"] = (name, lambda s=s: cranedyn.simulate(s).summary())
    wall = dict.fromkeys(parts, math.inf)
    cpu = dict.fromkeys(parts, math.inf)
    loads = []
    for _ in range(args.rounds):
        loads.append(os.getloadavg()[0])
        for key, (_, fn) in parts.items():
            w, c = once(fn)
            wall[key], cpu[key] = min(wall[key], w), min(cpu[key], c)
    print(
        f"QD-300t/31m, N = 10; best of {args.rounds} interleaved rounds; load average "
        f"{min(loads):.1f} to {max(loads):.1f}"
    )
    out = {"load_average": [min(loads), max(loads)], "us_per_step": {}, "cpu_us_per_step": {}}
    for key, (name, _) in parts.items():
        n = steps[name]
        out["us_per_step"][key] = wall[key] / n * 1e6
        out["cpu_us_per_step"][key] = cpu[key] / n * 1e6
        print(
            f"  {key:<48} {n:6d} steps  wall {wall[key] / n * 1e6:6.3f} us/step  "
            f"CPU {cpu[key] / n * 1e6:6.3f} us/step"
        )
    if args.json:
        print(json.dumps(out))


if __name__ == "__main__":
    main()
