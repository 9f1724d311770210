"""The repository around the package: the version, and what git ignores."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from cranedyn.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_version_option_prints_the_project_version(capsys):
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    main(["--version"])  # returns normally: exit code 0
    assert capsys.readouterr().out == f"cranedyn {version}\n"
    run = subprocess.run(
        [sys.executable, "-m", "cranedyn", "--version"], capture_output=True, text=True
    )
    assert (run.returncode, run.stdout, run.stderr) == (0, f"cranedyn {version}\n", "")


def quick_start_outputs() -> list[str]:
    """Every file or folder the README's shell examples write into the working folder."""
    readme = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```bash\n(.*?)```", readme, flags=re.S)
    names = set()
    for block in blocks:
        for name in re.findall(r"(?:--out|-o|--csv)\s+(\S+)", block):
            names.add(name)
        for metric in re.findall(r"sweep-plot \S+ --metric (\S+)", block):
            names.add(f"{metric}.png")  # its default --out
    # the defaults of demo, reproduce and animate, and sweep-export's example in the table
    names |= {"cranedyn-demo/results.nc", "cranedyn-reproduce/index.html", "crane.gif"}
    names |= {"summary.csv", "summary.parquet"}
    return sorted(n for n in names if not n.startswith(("cranedyn-demo/crane",)))


@pytest.mark.skipif(
    shutil.which("git") is None or not (ROOT / ".git").exists(), reason="not a git checkout"
)
def test_gitignore_covers_what_the_quick_start_writes():
    names = quick_start_outputs()
    assert {"run.nc", "histories.csv", "study.zarr", "max_midspan_deflection_m.png"} <= set(names)
    for name in names:
        found = subprocess.run(
            ["git", "check-ignore", "--no-index", "-q", name], cwd=ROOT, check=False
        )
        assert found.returncode == 0, f"{name} is not ignored by .gitignore"
    # ... but the figures and tables the repository ships are not ignored
    shipped = ("docs/images/paper_fig06_phase_planes.png", "src/cranedyn/examples/table_move.csv")
    for kept in shipped:
        found = subprocess.run(["git", "check-ignore", "--no-index", "-q", kept], cwd=ROOT)
        assert found.returncode == 1, f"{kept} is ignored"
