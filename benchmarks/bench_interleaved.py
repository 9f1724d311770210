"""Kernel time of two source trees, measured in alternating fresh processes.

    python benchmarks/bench_interleaved.py --base /path/to/old/src    # this tree's src is new
    python benchmarks/bench_interleaved.py --base OLD --new NEW --rounds 7 --json

Each round starts one process per tree, in alternating order; each process times, wall and
CPU, the warm kernel (``cranedyn.solve.kernel.integrate`` on a pre-sampled drive, and the
streamed scenario -> Result path) for every payload model on the representative QD-300t/31m
crane (examples/qd300t31m.toml, N = 10, dt = 1 ms, the full move), best of ``--repeats``. The
result is the best over the rounds per tree and model, and the ratio new / base. Alternating
processes spread a shared machine's load over both trees alike, which one run after the other
would not; on a loaded machine the CPU times are the steadier comparison.

``--check`` also prints, per tree, a digest of the kernel's raw trajectory for every model and
of every example's summary, so two trees can be compared bit for bit.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
MODELS = ("force", "mass", "pendulum", "elastic_pendulum")

CHILD = textwrap.dedent(
    """
    import hashlib, json, sys, time
    from pathlib import Path
    import numpy as np
    import cranedyn
    from cranedyn.solve import kernel, simulate as runner

    root, repeats, check = Path(sys.argv[1]), int(sys.argv[2]), sys.argv[3] == "1"
    base = cranedyn.load_scenario(root / "examples" / "qd300t31m.toml")
    rope = {"payload.rope_EA": 2.0e9, "payload.rope_damping": 1.0e4}
    out = {"times": {}, "digests": {}}

    def best(fn):
        wall = cpu = float("inf")
        for _ in range(repeats):
            t0, c0 = time.perf_counter(), time.process_time()
            fn()
            wall = min(wall, time.perf_counter() - t0)
            cpu = min(cpu, time.process_time() - c0)
        return wall, cpu

    for name in sys.argv[4].split(","):
        s = base.replace({"simulation.model": name, **rope})
        args = runner.prepare(s)[:5]
        traj = kernel.integrate(*args)  # compile or load from the cache
        integrate = best(lambda: kernel.integrate(*args))
        path = best(lambda: runner._simulate_streamed(s, None))
        out["times"][name] = {
            "integrate_ms": 1e3 * integrate[0],
            "path_ms": 1e3 * path[0],
            "integrate_cpu_ms": 1e3 * integrate[1],
            "path_cpu_ms": 1e3 * path[1],
        }
        if check:
            h = hashlib.sha256()
            for a in (traj.u, traj.vel, traj.acc, traj.iterations):
                h.update(np.ascontiguousarray(a).tobytes())
            out["digests"][f"raw/{name}"] = h.hexdigest()[:16]
    if check:
        for path in sorted((root / "examples").glob("*.toml")):
            try:
                scenario = cranedyn.load_scenario(path)
            except cranedyn.ScenarioError:
                continue  # not a scenario (a duty)
            for integrator in ("kernel", "reference"):
                s = scenario.replace({"simulation.integrator": integrator})
                if integrator == "reference":
                    s = s.replace({"simulation.duration": 4.0})  # ~0.4 ms per step
                summary = cranedyn.simulate(s).summary()
                text = json.dumps(summary, sort_keys=True, default=repr)
                out["digests"][f"{path.name}/{integrator}"] = hashlib.sha256(
                    text.encode()
                ).hexdigest()[:16]
    print(json.dumps(out))
    """
)


def run_tree(src: Path, repeats: int, check: bool) -> dict:
    env = {**os.environ, "PYTHONPATH": str(src)}
    proc = subprocess.run(
        [
            sys.executable,
            "-c",
            CHILD,
            str(ROOT),
            str(repeats),
            "1" if check else "0",
            ",".join(MODELS),
        ],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", type=Path, required=True, help="src folder of the baseline")
    parser.add_argument("--new", type=Path, default=ROOT / "src", help="src folder to compare")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--check", action="store_true", help="compare result digests too")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    trees = {"base": args.base.resolve(), "new": args.new.resolve()}
    best: dict = {tree: {} for tree in trees}
    digests: dict = {}
    for r in range(args.rounds):
        order = ("base", "new") if r % 2 == 0 else ("new", "base")
        for tree in order:
            out = run_tree(trees[tree], args.repeats, args.check and r == 0)
            digests.setdefault(tree, out["digests"])
            for model, times in out["times"].items():
                slot = best[tree].setdefault(model, {k: float("inf") for k in times})
                for key, value in times.items():
                    slot[key] = min(slot[key], value)
    print(f"load average {os.getloadavg()[0]:.2f}; best of {args.rounds} rounds x "
          f"{args.repeats} runs")  # fmt: skip
    print(f"  {'model':<18} {'path':<14} {'base ms':>9} {'new ms':>9} {'new/base':>9}")
    ratios = {}
    for model in MODELS:
        for key in ("integrate_ms", "integrate_cpu_ms", "path_ms", "path_cpu_ms"):
            b, n = best["base"][model][key], best["new"][model][key]
            ratios[f"{model}/{key}"] = n / b
            print(f"  {model:<18} {key[:-3]:<14} {b:9.2f} {n:9.2f} {n / b:9.3f}")
    if args.check:
        same = digests["base"] == digests["new"]
        print("result digests identical" if same else "result digests DIFFER:")
        if not same:
            for key in digests["base"]:
                if digests["base"][key] != digests["new"].get(key):
                    print(f"  {key}: {digests['base'][key]} -> {digests['new'].get(key)}")
    if args.json:
        print(json.dumps({"best": best, "ratios": ratios, "digests": digests}))


if __name__ == "__main__":
    main()
