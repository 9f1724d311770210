"""A freshly compiled kernel and one loaded from numba's cache give the same bits.

Runs every example of ``src/cranedyn/examples`` and every payload model (force, mass,
pendulum, elastic pendulum; planar and spherical swing; with and without a hoist; one at a
time and batched by ``simulate_many``) in two fresh processes sharing one empty
``NUMBA_CACHE_DIR``: the first compiles the kernel and writes the cache, the second loads it.
Every summary value, history, modal coordinate and time point of the two is then compared
bit for bit, and what differs is listed.

    python benchmarks/fresh_vs_cached.py                 # exit code 1 if anything differs
    python benchmarks/fresh_vs_cached.py --cache-dir D   # keep the cache (and the runs) in D

The first process also lists every call from a compiled kernel function to a fast-math
function that was left in the compiled code (there should be none: see ``_HELPER`` in
:mod:`cranedyn.solve.kernel`). It compiles every payload block's loop: 60-90 s of CPU.
"""

from __future__ import annotations

import argparse
import os
import pickle
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "cranedyn" / "examples"

#: a short QD-300t/31m move, the base of the model variants
BASE = {
    "motion.distance": 3.0,
    "motion.accel_time": 2.0,
    "motion.max_speed": 0.5,
    "simulation.modes": 6,
    "simulation.dt": 0.002,
    "simulation.duration": 8.0,
    "payload.rope_EA": 2.0e9,
    "payload.rope_damping": 1.0e4,
}
#: the hoist of the hoisting variants: 1 m raised during the move
HOIST = {"profile": "constant", "speed": 0.2, "accel_time": 1.0, "distance": 1.0}
MODELS = ("force", "mass", "pendulum", "elastic_pendulum")


def variants() -> dict[str, dict]:
    """name -> scenario mapping of every model, with each swing and hoist it allows."""
    import tomllib

    with open(EXAMPLES / "qd300t31m.toml", "rb") as f:
        qd300 = tomllib.load(f)
    out = {}
    for model in MODELS:
        rope = "pendulum" in model  # a swing and a hoist need a rope
        for swing in ("planar", "spherical") if rope else ("planar",):
            for hoist in (False, True) if rope else (False,):
                data = {k: dict(v) if isinstance(v, dict) else v for k, v in qd300.items()}
                for dotted, value in {**BASE, "simulation.model": model}.items():
                    section, key = dotted.split(".")
                    data[section][key] = value
                if swing == "spherical":
                    data["simulation"]["swing"] = "spherical"
                if hoist:
                    data["hoist"] = dict(HOIST)
                out[f"{model}-{swing}{'-hoist' if hoist else ''}"] = data
    return out


def scenario_examples() -> list[Path]:
    """The example scenarios (not the duty files, whose cases are scenarios like the others)."""
    import tomllib

    paths = sorted(EXAMPLES.glob("*.toml"))
    return [p for p in paths if "base" not in tomllib.loads(p.read_text())]


def _bits(value) -> object:
    """A summary value in a form whose equality is bit equality (floats by their hex)."""
    if isinstance(value, float):
        return value.hex()
    if isinstance(value, (list, tuple)):
        return [_bits(v) for v in value]
    if isinstance(value, dict):
        return {k: _bits(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return value.tobytes()
    return value


def record(result) -> dict[str, object]:
    """Every number of a Result: its summary values, histories, modal coordinates and time."""
    out: dict[str, object] = {f"summary.{k}": _bits(v) for k, v in result.summary().items()}
    for name, values in result.histories.items():
        out[f"history.{name}"] = np.asarray(values)
    out["modal_coordinates"] = np.asarray(result.modal_coordinates)
    out["time"] = np.asarray(result.time)
    return out


def calls_left() -> list[str]:
    """Calls from a compiled kernel function to a fast-math function of cranedyn that were not
    inlined, read in the LLVM IR of every function compiled in this process (none is read
    from a cache entry, which holds machine code only)."""
    from numba.core.registry import CPUDispatcher

    from cranedyn.solve import kernel, sampling

    found = []
    for module in (kernel, sampling):
        fast = {
            name: d
            for name, d in vars(module).items()
            if isinstance(d, CPUDispatcher) and d.targetoptions.get("fastmath")
        }
        for name, d in vars(module).items():
            if not isinstance(d, CPUDispatcher):
                continue
            for cres in d.overloads.values():
                if getattr(cres.library, "_disable_inspection", False):
                    continue  # loaded from the cache: machine code only
                ir = cres.library.get_llvm_str()
                for callee in sorted(fast):
                    tag = f"{len(callee)}{callee}"
                    if callee != name and re.search(rf"call [^\n]*@\"?_ZN8cranedyn\w*{tag}B", ir):
                        found.append(f"{module.__name__}.{name} calls {callee}")
    return sorted(set(found))


def child(out: Path) -> None:
    import cranedyn

    runs: dict[str, dict[str, object]] = {}
    t0, c0 = time.perf_counter(), time.process_time()
    for path in scenario_examples():
        runs[f"example:{path.stem}"] = record(cranedyn.simulate(cranedyn.load_scenario(path)))
    cases = variants()
    for name, data in cases.items():
        runs[f"model:{name}"] = record(cranedyn.simulate(cranedyn.load_scenario(data)))
    for name, result in zip(cases, cranedyn.simulate_many(list(cases.values())), strict=True):
        runs[f"batch:{name}"] = record(result)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    print(f"{len(runs)} runs in {wall:.1f} s wall, {cpu:.1f} s CPU", file=sys.stderr)
    for line in calls_left():
        print(f"  call left to a fast-math function: {line}", file=sys.stderr)
    with open(out, "wb") as f:
        pickle.dump(runs, f)


def _same(a, b) -> bool:
    if isinstance(a, np.ndarray) and isinstance(b, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    return a == b


def _moved(a, b) -> str:
    """How far a differing value moved: largest |difference| and its relative size."""
    if isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.shape == b.shape:
        if a.dtype.kind != "f":
            return "not equal"
        d = np.abs(a - b)
        scale = np.max(np.abs(a)) or 1.0
        worst = d.max()
        share = f"{worst / scale:.2g} of max|x|"
        return f"{np.count_nonzero(d)} of {a.size} differ, max {worst:.3g} ({share})"
    if isinstance(a, str) and isinstance(b, str):
        try:
            x, y = float.fromhex(a), float.fromhex(b)
        except ValueError:
            return f"{a!r} != {b!r}"
        return f"{x!r} -> {y!r} ({abs(x - y) / (abs(x) or 1.0):.2g} relative)"
    return f"{a!r} != {b!r}"


def compare(first: dict, second: dict) -> list[str]:
    """One line per run and value that differ between the two processes."""
    lines = []
    for run in sorted(set(first) | set(second)):
        a, b = first.get(run), second.get(run)
        if a is None or b is None:
            lines.append(f"{run}: only in {'second' if a is None else 'first'} process")
            continue
        for key in sorted(set(a) | set(b)):
            if key not in a or key not in b:
                lines.append(f"{run} {key}: missing in one process")
            elif not _same(a[key], b[key]):
                lines.append(f"{run} {key}: {_moved(a[key], b[key])}")
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache-dir", type=Path, help="an empty folder for numba's cache")
    parser.add_argument("--child", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args.child)
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        cache = args.cache_dir or Path(tmp)
        cache.mkdir(parents=True, exist_ok=True)
        if any(cache.iterdir()):
            parser.error(f"--cache-dir {cache} is not empty")
        env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
        outs = [cache / "fresh.pkl", cache / "cached.pkl"]
        for label, out in zip(("fresh (compiles)", "cached (loads)"), outs, strict=True):
            print(f"{label}:", end=" ", flush=True)
            cmd = [sys.executable, __file__, "--child", str(out)]
            subprocess.run(cmd, env=env, check=True, stderr=sys.stdout)
        first, second = (pickle.loads(p.read_bytes()) for p in outs)
    lines = compare(first, second)
    n_values = sum(len(v) for v in first.values())
    print(f"{len(first)} runs, {n_values} values compared; {len(lines)} differ")
    for line in lines:
        print("  " + line)
    return 1 if lines else 0


if __name__ == "__main__":
    sys.exit(main())
