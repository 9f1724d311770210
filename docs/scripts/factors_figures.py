"""Regenerate the figures of docs/factors.md:  python docs/scripts/factors_figures.py

Runs ``cranedyn factors`` on examples/lift_off.toml (the 20 t / 22 m crane, assumed
parameters) for the lift-off and φ2-against-speed figures, and the example sweep
examples/sweeps/phi2_speed_stiffness.toml (15 lift-offs: hoist speed × rope stiffness) with
``cranedyn sweep`` and ``cranedyn sweep-plot`` for the third. Writes
docs/images/factors_lift_off.png, factors_phi2_speed.png and factors_phi2_sweep.png. Takes
about two minutes on two cores.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import cranedyn
from cranedyn.cli.app import main as cli

OUT = Path(__file__).resolve().parents[1] / "images"
EXAMPLES = Path(cranedyn.__file__).parent / "examples"


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        cli(["factors", str(EXAMPLES / "lift_off.toml"), "--plot", str(folder)])
        for name in ("lift_off", "phi2_speed"):
            target = OUT / f"factors_{name}.png"
            (folder / f"{name}.png").replace(target)
            print("wrote", target)
        store = str(folder / "phi2.zarr")
        cli(["sweep", str(EXAMPLES / "sweeps" / "phi2_speed_stiffness.toml"), "--out", store])
        target = OUT / "factors_phi2_sweep.png"
        cli(["sweep-plot", store, "--metric", "phi2_first_peak", "--x", "hoist.speed",
             "--hue", "payload.rope_EA", "--out", str(target)])  # fmt: skip
        print("wrote", target)


if __name__ == "__main__":
    main()
