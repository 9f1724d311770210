"""Parameter studies: a sweep file, its validated cases, and their execution on dask.distributed.

A sweep is a base scenario plus *axes*: dotted scenario keys (``payload.mass``,
``motion.profile``, ...) each with a list of values or a range. The axes combine either as a
``grid`` (every combination, the last axis varying fastest) or ``zip`` (element-wise; equal
lengths required). Case ``i`` is ``base.replace({key: value, ...})``; every case is built and
validated before any runs, so a bad value stops the sweep up front, naming the case and the field.

Execution (:func:`run_sweep`) sends batches of cases to a dask.distributed cluster (a
``LocalCluster`` with one worker process per core by default, or any scheduler address) and
writes each finished batch into a Zarr store (:mod:`cranedyn.sweep.store`) from this process
only. Completed cases survive any crash; rerunning computes only what is not yet done.

dask, distributed, zarr and xarray are imported inside the functions that need them, so
importing this module stays cheap.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ScenarioError, did_you_mean
from ..result import VARIABLES
from ..scenario import Scenario, load_scenario
from ..scenario.keys import _is_int_field, check_key
from ..scenario.schema import read_toml_file

#: the keys a sweep file may hold at its top level
SWEEP_KEYS = ("title", "base", "combine", "axes", "overrides", "batch_size", "histories")
COMBINE = ("grid", "zip")
SCALES = ("linear", "log")
RANGE_KEYS = ("start", "stop", "num", "scale")
#: default spacing (s) of the shared time grid of saved histories
DEFAULT_HISTORY_DT = 0.05


# -- the sweep file --------------------------------------------------------------------------
@dataclass(frozen=True)
class Axis:
    """One swept scenario key.

    Attributes
    ----------
    key : str
        Dotted scenario key, e.g. ``payload.mass``.
    values : tuple
        The values (numbers or strings), in the scenario's units.
    scale : str
        ``linear`` or ``log`` for a range, ``list`` for explicit values (plots use it).
    """

    key: str
    values: tuple[Any, ...]
    scale: str = "list"


@dataclass(frozen=True)
class HistorySpec:
    """Which time histories ``--save-histories`` keeps, on which shared grid.

    Attributes
    ----------
    dt : float
        Spacing (s) of the shared time grid, from 0 to the longest case's duration.
    variables : tuple of str
        Names from :data:`cranedyn.result.VARIABLES`.
    """

    dt: float = DEFAULT_HISTORY_DT
    variables: tuple[str, ...] = tuple(VARIABLES)


@dataclass(frozen=True)
class Case:
    """One validated case of a sweep: its index, the axis values, and the full scenario."""

    index: int
    changes: dict[str, Any]
    scenario: Scenario


@dataclass(frozen=True)
class Sweep:
    """A validated sweep: build it with :func:`load_sweep`.

    Attributes
    ----------
    base : Scenario
        The base scenario with ``overrides`` applied.
    combine : str
        ``grid`` or ``zip``.
    axes : tuple of Axis
        In the order of the file; in a grid the last axis varies fastest.
    cases : tuple of Case
        Every case, already validated.
    """

    title: str
    base: Scenario
    combine: str
    axes: tuple[Axis, ...]
    overrides: dict[str, Any]
    batch_size: int | None
    histories: HistorySpec
    cases: tuple[Case, ...] = field(repr=False)
    source: Path | None = None

    def __len__(self) -> int:
        return len(self.cases)

    @property
    def axis_keys(self) -> list[str]:
        return [a.key for a in self.axes]

    def study(self, save_histories: bool) -> dict[str, Any]:
        """What defines the study's results (JSON-ready); a store refuses any other."""
        out: dict[str, Any] = {
            "base": self.base.to_dict(),
            "combine": self.combine,
            "axes": {a.key: list(a.values) for a in self.axes},
        }
        if save_histories:
            out["histories"] = {
                "dt": self.histories.dt,
                "variables": list(self.histories.variables),
            }
        return out

    def fingerprint(self, save_histories: bool) -> str:
        """A hash of :meth:`study`: equal for two files that define the same study."""
        text = json.dumps(self.study(save_histories), sort_keys=True, allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()


def _flatten_axes(table: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"payload": {"mass": [...]}}`` and ``{"payload.mass": [...]}`` -> dotted keys.

    TOML turns an unquoted ``payload.mass = [...]`` into nested tables; a table holding
    ``start`` is a range, not a nesting level.
    """
    out: dict[str, Any] = {}
    for name, value in table.items():
        key = f"{prefix}{name}"
        if isinstance(value, Mapping) and not (set(value) & set(RANGE_KEYS)):
            out.update(_flatten_axes(value, key + "."))
        else:
            out[key] = value
    return out


def _scalar_ok(value: Any) -> bool:
    return isinstance(value, (bool, int, float, str))


def _parse_range(key: str, spec: Mapping[str, Any]) -> Axis:
    where = f"sweep axis '{key}'"
    unknown = [k for k in spec if k not in RANGE_KEYS]
    if unknown:
        hint = did_you_mean(unknown[0], RANGE_KEYS)
        raise ScenarioError(
            f"{where}: unknown range key '{unknown[0]}'{hint} (allowed: {', '.join(RANGE_KEYS)})"
        )
    for k in ("start", "stop", "num"):
        if k not in spec:
            raise ScenarioError(
                f"{where}: a range needs start, stop and num (and optionally scale); "
                f"'{k}' is missing"
            )
    start, stop, num = spec["start"], spec["stop"], spec["num"]
    for name, v in (("start", start), ("stop", stop)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ScenarioError(f"{where}: {name} = {v!r} is not allowed: must be a finite number")
    if isinstance(num, bool) or not isinstance(num, int) or num < 1:
        raise ScenarioError(f"{where}: num = {num!r} is not allowed: must be a whole number >= 1")
    scale = spec.get("scale", "linear")
    if scale not in SCALES:
        raise ScenarioError(
            f"{where}: scale = {scale!r} is not allowed: allowed: {', '.join(SCALES)}"
        )
    if scale == "log":
        if start <= 0 or stop <= 0:
            raise ScenarioError(
                f"{where}: a log range needs start > 0 and stop > 0, got start = {start!r}, "
                f"stop = {stop!r}"
            )
        values = np.geomspace(start, stop, num)
    else:
        values = np.linspace(start, stop, num)
    if num == 1:
        values = np.array([float(start)])
    if _is_int_field(key):
        # Whole-number fields (simulation.modes, ...): a range must land on whole numbers.
        if not np.allclose(values, np.round(values), rtol=0, atol=1e-9):
            raise ScenarioError(
                f"{where}: {key} takes whole numbers, but start = {start!r}, stop = {stop!r}, "
                f"num = {num!r} gives {', '.join(f'{v:.6g}' for v in values[:4])}..."
            )
        return Axis(key, tuple(int(round(v)) for v in values), scale)
    return Axis(key, tuple(float(v) for v in values), scale)


def _parse_axis(key: str, spec: Any) -> Axis:
    check_key(key, "sweep axis")
    where = f"sweep axis '{key}'"
    if isinstance(spec, Mapping):
        return _parse_range(key, spec)
    if not isinstance(spec, list) or not spec:
        raise ScenarioError(
            f"{where} = {spec!r} is not allowed: give a non-empty list of values or a range "
            "{start, stop, num, scale}"
        )
    bad = [v for v in spec if not _scalar_ok(v)]
    if bad:
        raise ScenarioError(
            f"{where}: value {bad[0]!r} is not allowed: values must be numbers or strings"
        )
    kinds = {
        "str" if isinstance(v, str) else "bool" if isinstance(v, bool) else "num" for v in spec
    }
    if len(kinds) > 1:
        raise ScenarioError(f"{where}: mixes strings, numbers and booleans: {spec!r}")
    if "num" in kinds and not all(math.isfinite(v) for v in spec):
        raise ScenarioError(f"{where}: values must be finite numbers, got {spec!r}")
    return Axis(key, tuple(spec), "list")


def _parse_histories(spec: Any) -> HistorySpec:
    if spec is None:
        return HistorySpec()
    if not isinstance(spec, Mapping):
        raise ScenarioError("sweep histories: must be a table with keys dt, variables")
    unknown = [k for k in spec if k not in ("dt", "variables")]
    if unknown:
        raise ScenarioError(
            f"sweep histories: unknown key '{unknown[0]}' (allowed here: dt, variables)"
        )
    dt = spec.get("dt", DEFAULT_HISTORY_DT)
    if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not (0 < dt < math.inf):
        raise ScenarioError(f"sweep histories.dt = {dt!r} is not allowed: must be > 0 (unit: s)")
    variables = spec.get("variables", list(VARIABLES))
    if not isinstance(variables, list) or not variables:
        raise ScenarioError("sweep histories.variables: must be a non-empty list of names")
    for name in variables:
        if name not in VARIABLES:
            hint = did_you_mean(str(name), VARIABLES)
            raise ScenarioError(
                f"sweep histories.variables: unknown variable {name!r}{hint} "
                f"(allowed: {', '.join(VARIABLES)})"
            )
    return HistorySpec(float(dt), tuple(variables))


def _describe_case(changes: Mapping[str, Any]) -> str:
    return ", ".join(f"{k} = {v!r}" for k, v in changes.items())


def _combine(axes: Sequence[Axis], combine: str) -> list[dict[str, Any]]:
    if combine == "zip":
        lengths = {a.key: len(a.values) for a in axes}
        if len(set(lengths.values())) > 1:
            listed = ", ".join(f"{k}: {n} values" for k, n in lengths.items())
            raise ScenarioError(
                f"sweep: combine = 'zip' pairs the axes element-wise, so they need equal lengths; "
                f"got {listed} (use combine = 'grid' for every combination)"
            )
        n = next(iter(lengths.values()))
        return [{a.key: a.values[i] for a in axes} for i in range(n)]
    grid = np.indices([len(a.values) for a in axes]).reshape(len(axes), -1).T
    return [{a.key: a.values[j] for a, j in zip(axes, row, strict=True)} for row in grid]


def load_base(base_spec: Any, folder: Path, where: str) -> Scenario:
    """The base scenario of a sweep or duty file: a path (relative to ``folder``, the file's
    folder) or an inline table; ``where`` names the key in error messages."""
    if base_spec is None:
        raise ScenarioError(
            f"{where}: missing; give a scenario file path (relative to the file) or an "
            "inline [base] table"
        )
    if isinstance(base_spec, str):
        base_path = Path(base_spec)
        if not base_path.is_absolute():
            base_path = folder / base_path
        try:
            return load_scenario(base_path)
        except ScenarioError as exc:
            raise ScenarioError(f"{where} ('{base_spec}'): {exc}") from None
    if isinstance(base_spec, Mapping):
        base_data = dict(base_spec)
        motion = base_data.get("motion")
        if isinstance(motion, Mapping) and isinstance(motion.get("file"), str):
            table = Path(motion["file"])
            base_data["motion"] = {
                **motion,
                "file": str(folder / table) if not table.is_absolute() else str(table),
            }
        try:
            return load_scenario(base_data)
        except ScenarioError as exc:
            raise ScenarioError(f"{where}: {exc}") from None
    raise ScenarioError(f"{where} = {base_spec!r} is not allowed: a path string or a [base] table")


def load_sweep(source: str | Path | Mapping[str, Any], base_dir: str | Path | None = None) -> Sweep:
    """Read a sweep file (TOML) or mapping, and validate every case.

    Parameters
    ----------
    source
        Path to a sweep TOML file, or the same structure as a mapping.
    base_dir
        Folder against which a relative ``base`` path is resolved when ``source`` is a
        mapping (default: the current directory). For a file, its own folder is used.

    Returns
    -------
    Sweep

    Raises
    ------
    ScenarioError
        One line naming the problem: an unknown key (with a did-you-mean), a zip length
        mismatch, or the first invalid case with its axis values and the field at fault.
    """
    path: Path | None = None
    if isinstance(source, (str, Path)):
        path = Path(source)
        data = read_toml_file(path, "sweep")
        folder = path.resolve().parent
    else:
        data = dict(source)
        folder = Path(base_dir) if base_dir is not None else Path.cwd()

    unknown = [k for k in data if k not in SWEEP_KEYS]
    if unknown:
        hint = did_you_mean(unknown[0], SWEEP_KEYS)
        raise ScenarioError(
            f"sweep: unknown key '{unknown[0]}'{hint} (allowed here: {', '.join(SWEEP_KEYS)})"
        )

    base = load_base(data.get("base"), folder, "sweep.base")

    overrides_spec = data.get("overrides", {})
    if not isinstance(overrides_spec, Mapping):
        raise ScenarioError("sweep.overrides: must be a table of dotted keys and values")
    overrides = _flatten_axes(overrides_spec)
    for key in overrides:
        check_key(key, "sweep override")
    if overrides:
        try:
            base = base.replace(overrides)
        except ScenarioError as exc:
            raise ScenarioError(f"sweep.overrides: {exc}") from None

    combine = data.get("combine", "grid")
    if combine not in COMBINE:
        hint = did_you_mean(str(combine), COMBINE)
        raise ScenarioError(
            f"sweep.combine = {combine!r} is not allowed: allowed: grid (every combination), "
            f"zip (element-wise){hint}"
        )

    axes_spec = data.get("axes")
    if not isinstance(axes_spec, Mapping) or not axes_spec:
        raise ScenarioError(
            "sweep.axes: missing; give an [axes] table such as 'payload.mass' = [1e5, 2e5] "
            "or 'payload.cable_length' = { start = 6, stop = 22, num = 9 }"
        )
    axes = tuple(_parse_axis(k, v) for k, v in _flatten_axes(axes_spec).items())
    if combine == "grid":
        for axis in axes:
            if len(set(axis.values)) != len(axis.values):
                dup = next(v for v in axis.values if axis.values.count(v) > 1)
                raise ScenarioError(
                    f"sweep axis '{axis.key}': value {dup!r} is listed twice, which would run the "
                    "same cases twice in a grid"
                )
    both = [a.key for a in axes if a.key in overrides]
    if both:
        raise ScenarioError(f"sweep: '{both[0]}' is both an axis and an override; keep one")

    batch_size = data.get("batch_size")
    if batch_size is not None and (
        isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1
    ):
        raise ScenarioError(
            f"sweep.batch_size = {batch_size!r} is not allowed: must be a whole number >= 1"
        )
    histories = _parse_histories(data.get("histories"))

    cases = []
    for i, changes in enumerate(_combine(axes, combine)):
        try:
            scenario = base.replace(changes)
        except ScenarioError as exc:
            raise ScenarioError(f"sweep case {i} ({_describe_case(changes)}): {exc}") from None
        cases.append(Case(i, changes, scenario))

    title = data.get("title", base.title)
    return Sweep(
        title=str(title),
        base=base,
        combine=combine,
        axes=axes,
        overrides=overrides,
        batch_size=batch_size,
        histories=histories,
        cases=tuple(cases),
        source=path,
    )


def case_duration(scenario: Scenario) -> float:
    """Simulated time (s) of a scenario: ``simulation.duration`` or the end of the move."""
    from ..motion import trolley_motion

    if scenario.simulation.duration is not None:
        return float(scenario.simulation.duration)
    return float(trolley_motion(scenario).end_time)


def default_batch_size(n_cases: int) -> int:
    """Cases per task (and per store chunk) when the sweep file does not say.

    About 16 tasks in all, so scheduling and store writes (one per task, about 40 ms of the
    client's CPU each, whatever the number of cases in it: one chunk file per metric) are
    amortised over many cases while a lost task or an interrupted run costs little; at most
    64 cases per task. (A 1,000-case sweep: with 64 tasks the client took 3.8 s of CPU, with
    32 tasks 2.3 s, against 28 s in the kernel: see docs/performance.md.) The longest tasks
    run first (:func:`cranedyn.sweep.run.run_sweep`), so the workers still finish nearly
    together: the last task, about 1 s of work, is the most one worker waits for the other.
    """
    return int(min(64, max(1, math.ceil(n_cases / 16))))
