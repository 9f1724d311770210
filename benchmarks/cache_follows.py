"""The kernel's numba cache follows a change to a module compiled into it, and only then.

Copies ``src/`` to a temporary folder and runs ``examples/qd300t31m.toml`` there in fresh
processes that share one empty ``NUMBA_CACHE_DIR``:

1. into the empty cache (the kernel compiles),
2. unchanged (it loads),
3. after an edit of ``solve/sampling.py`` in the copy (the trolley's acceleration of the
   compiled constant-acceleration move made 1.5 times larger): the kernel must compile again
   and the run must see the larger acceleration,
4. unchanged again (it loads the new code).

Each line gives the process's CPU and wall time, the cache hits and misses of the kernel's
entry point ``_run_case`` and the run's largest trolley acceleration. ``--tree`` runs another
source tree (a checkout of an older version shows the stale result at step 3).

    python benchmarks/cache_follows.py            # about a minute: two compiles
    python benchmarks/cache_follows.py --tree /path/to/other/checkout
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

PROBE = """
import json, resource, time
w0 = time.perf_counter()
import cranedyn
from pathlib import Path
scenario = cranedyn.load_scenario(Path(cranedyn.__file__).parent / "examples" / "qd300t31m.toml")
summary = cranedyn.simulate(scenario).summary()
from cranedyn.solve import kernel
stats = kernel._run_case.stats
usage = resource.getrusage(resource.RUSAGE_SELF)
print(json.dumps({
    "cpu_s": usage.ru_utime + usage.ru_stime, "wall_s": time.perf_counter() - w0,
    "hits": sum(stats.cache_hits.values()), "misses": sum(stats.cache_misses.values()),
    "max_acc": summary["max_abs_trolley_acceleration_m_s2"],
}))
"""

#: the edit of step 3, in solve/sampling.py's compiled twin of the symmetric moves
EDIT = ("    a0 = v_max / t_a\n", "    a0 = 1.5 * v_max / t_a\n")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tree", type=Path, default=ROOT, help="source tree (has src/)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "src"
        shutil.copytree(args.tree / "src", src, ignore=shutil.ignore_patterns("__pycache__"))
        env = {
            **os.environ,
            "PYTHONPATH": str(src),
            "NUMBA_CACHE_DIR": str(Path(tmp) / "numba-cache"),
            "PYTHONDONTWRITEBYTECODE": "1",
        }

        def probe(label: str) -> None:
            out = subprocess.run(
                [sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True
            )
            r = json.loads(out.stdout)
            load = Path("/proc/loadavg").read_text().split()[0]
            print(
                f"{label:<22} {r['cpu_s']:6.2f} s CPU {r['wall_s']:6.2f} s wall  "
                f"hits {r['hits']} misses {r['misses']}  max |a| {r['max_acc']:.4f} m/s^2"
                f"  (load {load})",
                flush=True,
            )

        probe("1 empty cache")
        probe("2 unchanged")
        sampling = src / "cranedyn" / "solve" / "sampling.py"
        text = sampling.read_text()
        if EDIT[0] not in text:
            parser.error(f"{sampling} has no line {EDIT[0].strip()!r} to edit")
        sampling.write_text(text.replace(*EDIT))
        probe("3 sampling.py edited")
        probe("4 unchanged")
    return 0


if __name__ == "__main__":
    sys.exit(main())
