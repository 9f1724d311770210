"""``import cranedyn`` stays light: no plotting, cluster, compiler or array-store libraries.

They are imported only inside the commands and functions that need them, so scripts that only
load scenarios, and ``cranedyn --help``, start fast.
"""

from __future__ import annotations

import subprocess
import sys

HEAVY = ("matplotlib", "dask", "distributed", "numba", "zarr", "xarray", "bokeh", "tornado")


def test_import_and_load_scenario_load_no_heavy_library():
    code = (
        "import sys, cranedyn, cranedyn.cli\n"
        "from pathlib import Path\n"
        "examples = Path(cranedyn.__file__).parent / 'examples'\n"
        "cranedyn.load_scenario(examples / 'qd300t31m.toml')\n"
        f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
