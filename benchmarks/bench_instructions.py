"""Instructions executed by one warm kernel call, counted by valgrind: a number the machine's
load does not change, for comparing two source trees on a shared machine.

    python benchmarks/bench_instructions.py                      # this tree
    python benchmarks/bench_instructions.py --src /other/src     # another tree's package
    python benchmarks/bench_instructions.py --what simulate      # the whole simulate call

It runs ``valgrind --tool=callgrind`` on a child process that compiles (or loads) the kernel,
runs the QD-300t/31m example (examples/qd300t31m.toml: pendulum model, N = 10, 69 795 steps)
once, and counts only the timed call, ``kernel.integrate`` on a pre-sampled drive or
``cranedyn.simulate(...).summary()``, between callgrind's start and stop requests (made
through a two-line C helper built here with the system compiler). Needs valgrind, its
headers and a C compiler; each count takes a few minutes (the child's start-up runs under
valgrind too).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

HERE = Path(__file__).resolve().parent
EXAMPLE = HERE.parent / "src" / "cranedyn" / "examples" / "qd300t31m.toml"

HELPER = textwrap.dedent(
    """
    #include <valgrind/callgrind.h>
    void cg_start(void) { CALLGRIND_ZERO_STATS; CALLGRIND_START_INSTRUMENTATION; }
    void cg_stop(void) { CALLGRIND_STOP_INSTRUMENTATION; CALLGRIND_DUMP_STATS; }
    """
)

CHILD = textwrap.dedent(
    """
    import ctypes, sys
    import cranedyn
    from cranedyn.solve import kernel, simulate as runner
    helper, example, what = ctypes.CDLL(sys.argv[1]), sys.argv[2], sys.argv[3]
    s = cranedyn.load_scenario(example)
    model, drive, u0, v0, settings, _ = runner.prepare(s)
    kernel.integrate(model, drive, u0, v0, settings)  # compile or load, warm the caches
    cranedyn.simulate(s).summary()
    helper.cg_start()
    if what == "integrate":
        kernel.integrate(model, drive, u0, v0, settings)
    else:
        cranedyn.simulate(s).summary()
    helper.cg_stop()
    """
)


def count(src: Path, what: str) -> int:
    """Instructions of the timed call with the package at ``src``."""
    with tempfile.TemporaryDirectory() as tmp:
        helper = Path(tmp) / "libcg.so"
        (Path(tmp) / "cg.c").write_text(HELPER)
        subprocess.run(
            ["cc", "-shared", "-fPIC", "-O1", "-o", str(helper), str(Path(tmp) / "cg.c")],
            check=True,
        )
        env = {**os.environ, "PYTHONPATH": str(src)}
        out = subprocess.run(
            [
                "valgrind", "--tool=callgrind", "--instr-atstart=no",
                f"--callgrind-out-file={tmp}/out.%p", sys.executable, "-c", CHILD,
                str(helper), str(EXAMPLE), what,
            ],
            capture_output=True, text=True, env=env, check=True,
        )  # fmt: skip
    found = re.search(r"Collected : (\d+)", out.stderr)
    if found is None:
        raise RuntimeError(f"no instruction count in valgrind's output:\n{out.stderr[-2000:]}")
    return int(found.group(1))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--src", type=Path, default=HERE.parent / "src")
    parser.add_argument("--what", choices=("integrate", "simulate"), default="integrate")
    args = parser.parse_args()
    n = count(args.src.resolve(), args.what)
    print(f"{args.what} of the QD-300t/31m example with {args.src}: {n / 1e6:.2f} M instructions")


if __name__ == "__main__":
    main()
