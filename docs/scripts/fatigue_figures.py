"""Regenerate the figures and the report of docs/fatigue.md:  python docs/scripts/fatigue_figures.py

Runs the example duty (cranedyn/examples/duty_qd300t31m.toml: the representative QD-300t/31m
crane, assumed parameters) with its quasi-static twin and writes docs/images/fatigue_*.png and
the JSON report beside them. Takes about a minute on two cores.
"""

from __future__ import annotations

import json
from pathlib import Path

import cranedyn
from cranedyn.cli.fatigue import write_figures
from cranedyn.sweep.duty import load_duty, run_duty

OUT = Path(__file__).resolve().parents[1] / "images"
DUTY = Path(cranedyn.__file__).parent / "examples" / "duty_qd300t31m.toml"


def main() -> None:
    report = run_duty(load_duty(DUTY), progress=False)
    for path in write_figures(report, OUT):
        target = path.with_name("fatigue_" + path.name)
        path.replace(target)
        print("wrote", target)
    print(json.dumps(report.to_dict(), indent=1))


if __name__ == "__main__":
    main()
