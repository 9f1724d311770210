"""A duty spectrum: move classes with yearly counts, run like the cases of a sweep.

A duty file (TOML) names a base scenario (and ``overrides`` of it for every class, as in a
sweep file), the girder sections, the ``[fatigue]`` S–N curve,
the design life, and ``[[classes]]``, each a move with ``name``, ``count_per_year`` and
``overrides`` (dotted scenario keys). Every class is validated before anything runs. The runs
go through the sweep machinery (:func:`cranedyn.sweep.run.run_batch`, on a dask.distributed
cluster when there are many); each run sends back only its rainflow cycles per section.

Instead of classes, ``store`` names a sweep store whose cases are the classes, and ``counts``
the per-case variable of the store that holds their yearly counts (or a list of them).
"""

from __future__ import annotations

import contextlib
import json
import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..analysis.fatigue import (
    ClassResult,
    DutyFatigue,
    duty_fatigue,
    require_section_modulus,
    stress_cycles,
)
from ..errors import CranedynError, ScenarioError, did_you_mean
from ..model.fatigue import SNCurve
from ..scenario import Scenario, load_stored_scenario
from ..scenario.keys import check_key
from ..scenario.schema import Fatigue
from .spec import _flatten_axes, load_base

DUTY_KEYS = (
    "title",
    "base",
    "overrides",
    "sections",
    "fatigue",
    "design_life_years",
    "classes",
    "batch_size",
)
STORE_DUTY_KEYS = ("title", "store", "counts", "design_life_years")
CLASS_KEYS = ("name", "count_per_year", "overrides")
#: below this many runs a duty runs in this process: a cluster's start-up would cost more
LOCAL_RUNS = 8


@dataclass(frozen=True)
class MoveClass:
    """One validated move class: its name, yearly count and scenario."""

    name: str
    count_per_year: float
    overrides: dict[str, Any]
    scenario: Scenario


@dataclass(frozen=True)
class Duty:
    """A validated duty; build it with :func:`load_duty`.

    Attributes
    ----------
    base : Scenario
        The base scenario with the duty's sections and ``[fatigue]`` curve.
    design_life_years : float
    classes : tuple of MoveClass
    store : Path or None
        For a sweep store as a duty: the store (and ``classes`` hold no scenarios).
    """

    title: str
    base: Scenario | None
    design_life_years: float
    classes: tuple[MoveClass, ...] = field(repr=False)
    batch_size: int | None = None
    store: Path | None = None
    counts_variable: str | None = None

    @property
    def curve(self) -> SNCurve:
        return SNCurve.from_scenario(self.base)


def _number(value: Any, where: str, rule: str, unit: str, ok) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ScenarioError(f"{where} = {value!r} is not allowed: must be {rule} (unit: {unit})")
    if not ok(value):
        raise ScenarioError(f"{where} = {value!r} is not allowed: must be {rule} (unit: {unit})")
    return float(value)


def _design_life(data: Mapping[str, Any]) -> float:
    if "design_life_years" not in data:
        raise ScenarioError(
            "duty.design_life_years: missing required value; must be a finite number > 0 "
            "(unit: years)"
        )
    return _number(
        data["design_life_years"],
        "duty.design_life_years",
        "a finite number > 0",
        "years",
        lambda v: v > 0,
    )


def _unknown_keys(data: Mapping[str, Any], allowed: Sequence[str], where: str) -> None:
    unknown = [k for k in data if k not in allowed]
    if unknown:
        hint = did_you_mean(str(unknown[0]), allowed)
        raise ScenarioError(
            f"{where}: unknown key '{unknown[0]}'{hint} (allowed here: {', '.join(allowed)})"
        )


def _read(path: Path) -> dict[str, Any]:
    if not path.is_file():
        raise ScenarioError(f"duty: file '{path}' not found")
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"duty: '{path}' is not valid TOML: {exc}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"duty: cannot read '{path}': {exc}") from None


def _duty_base(data: Mapping[str, Any], folder: Path) -> Scenario:
    """The base scenario with the duty's overrides, sections and [fatigue] table applied."""
    base = load_base(data.get("base"), folder, "duty.base")
    overrides = data.get("overrides", {})
    if not isinstance(overrides, Mapping):
        raise ScenarioError("duty.overrides: must be a table of dotted keys and values")
    changes: dict[str, Any] = _flatten_axes(overrides)
    for key in changes:
        check_key(key, "duty override")
    if "sections" in data:
        changes["outputs.sections"] = data["sections"]
    fatigue = data.get("fatigue", {})
    if not isinstance(fatigue, Mapping):
        raise ScenarioError(
            f"duty.fatigue = {fatigue!r} is not allowed: must be a table of keys "
            f"({', '.join(Fatigue.model_fields)})"
        )
    _unknown_keys(fatigue, list(Fatigue.model_fields), "duty.fatigue")
    changes.update({f"fatigue.{k}": v for k, v in fatigue.items()})
    if changes:
        try:
            base = base.replace(changes)
        except ScenarioError as exc:
            raise ScenarioError(f"duty: {exc}") from None
    require_section_modulus(base, "a duty")
    return base


def _classes(spec: Any, base: Scenario) -> tuple[MoveClass, ...]:
    if isinstance(spec, Mapping):
        raise ScenarioError(
            "duty.classes = a table is not allowed: write each move class as its own "
            "[[classes]] table (double brackets), with name, count_per_year and overrides"
        )
    if not isinstance(spec, list) or not spec:
        raise ScenarioError(
            "duty.classes: missing; give one [[classes]] table per kind of move, with name, "
            "count_per_year and overrides"
        )
    out: list[MoveClass] = []
    for k, item in enumerate(spec):
        where = f"duty.classes[{k}]"
        if not isinstance(item, Mapping):
            raise ScenarioError(f"{where} = {item!r} is not allowed: must be a table")
        _unknown_keys(item, CLASS_KEYS, where)
        name = item.get("name")
        if "name" in item and not isinstance(name, str):
            raise ScenarioError(
                f'{where}.name = {name!r} is not allowed: must be text, e.g. "300 t, long cable"'
            )
        if not isinstance(name, str) or not name.strip():
            raise ScenarioError(f"{where}.name: missing; give each class a name (text)")
        where = f"duty class '{name}'"
        if any(c.name == name for c in out):
            raise ScenarioError(f"{where}: the name is used twice; give each class its own name")
        if "count_per_year" not in item:
            raise ScenarioError(
                f"{where}: count_per_year missing; must be a finite number >= 0 (moves per year)"
            )
        count = _number(
            item["count_per_year"],
            f"{where}: count_per_year",
            "a finite number >= 0",
            "moves per year",
            lambda v: v >= 0,
        )
        overrides_spec = item.get("overrides", {})
        if not isinstance(overrides_spec, Mapping):
            raise ScenarioError(f"{where}: overrides must be a table of dotted keys and values")
        overrides = _flatten_axes(overrides_spec)
        for key in overrides:
            check_key(key, f"{where}: override")
            if key.startswith(("fatigue.", "outputs.")):
                raise ScenarioError(
                    f"{where}: override '{key}' is not allowed: the sections and the [fatigue] "
                    "curve are the duty's, the same for every class"
                )
        try:
            scenario = base.replace(overrides) if overrides else base
        except ScenarioError as exc:
            raise ScenarioError(f"{where}: {exc}") from None
        require_section_modulus(scenario, where)
        out.append(MoveClass(name, count, overrides, scenario))
    return tuple(out)


def load_duty(source: str | Path | Mapping[str, Any], base_dir: str | Path | None = None) -> Duty:
    """Read a duty file (TOML) or mapping and validate every class.

    Raises
    ------
    ScenarioError
        One line: an unknown key (with a did-you-mean), a bad count, design life, section or
        detail category, a class whose scenario is invalid, a girder without a section modulus.
    """
    if isinstance(source, (str, Path)):
        path = Path(source)
        data = _read(path)
        folder = path.resolve().parent
    else:
        data = dict(source)
        folder = Path(base_dir) if base_dir is not None else Path.cwd()
    if "store" in data:
        return _store_duty(data, folder)
    _unknown_keys(data, DUTY_KEYS, "duty")
    base = _duty_base(data, folder)
    life = _design_life(data)
    classes = _classes(data.get("classes"), base)
    batch_size = data.get("batch_size")
    if batch_size is not None and (
        isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1
    ):
        raise ScenarioError(
            f"duty.batch_size = {batch_size!r} is not allowed: must be a whole number >= 1"
        )
    return Duty(str(data.get("title", base.title)), base, life, classes, batch_size)


# -- running -----------------------------------------------------------------------------------
def _runs(duty: Duty, quasi_static: bool) -> list[tuple[int, dict[str, Any]]]:
    """(index, scenario dict) of every run: the classes, then their ``force`` twins."""
    runs = [(i, c.scenario.to_dict()) for i, c in enumerate(duty.classes)]
    if quasi_static:
        n = len(duty.classes)
        for i, c in enumerate(duty.classes):
            try:
                twin = c.scenario.replace({"simulation.model": "force"})
            except ScenarioError as exc:
                raise ScenarioError(
                    f"duty class '{c.name}': its quasi-static twin (the same move through the "
                    f"force model) cannot run: {exc}; run the duty with --no-quasi-static "
                    "(quasi_static=False)"
                ) from None
            runs.append((n + i, twin.to_dict()))
    return runs


def run_duty(
    duty: Duty,
    *,
    quasi_static: bool = True,
    scheduler: str | None = None,
    workers: int | None = None,
    client: Any = None,
    progress: bool = True,
) -> DutyFatigue:
    """Run every class of a duty (and its quasi-static twin) and sum the damage.

    Runs in this process when there are fewer than :data:`LOCAL_RUNS` runs and no cluster is
    given; otherwise on dask.distributed (``scheduler``, ``client``, or a local cluster of
    ``workers`` processes) through :func:`cranedyn.sweep.run.compute_batches`.

    Raises
    ------
    CranedynError
        A class whose run failed, naming it and the reason.
    """
    if duty.store is not None:
        return store_duty_fatigue(duty)
    from .run import SweepProgress, _connect, compute_batches, run_batch
    from .spec import default_batch_size

    runs = _runs(duty, quasi_static)
    outcomes: dict[int, dict[str, Any]] = {}
    with SweepProgress(len(runs), 0, 0, progress) as bar:
        if client is None and scheduler is None and len(runs) < LOCAL_RUNS:
            for run in runs:
                (outcome,) = run_batch([run], measure=stress_cycles)
                outcomes[outcome["index"]] = outcome
                bar.advance(outcome["status"] == "done", outcome["status"] != "done")
        else:
            size = duty.batch_size or default_batch_size(len(runs))
            batches = [runs[k : k + size] for k in range(0, len(runs), size)]
            with contextlib.ExitStack() as stack:
                if client is None:
                    client = _connect(scheduler, workers, stack)
                for finished in compute_batches(client, batches, measure=stress_cycles):
                    for outcome in finished:
                        outcomes[outcome["index"]] = outcome
                    done = sum(o["status"] == "done" for o in finished)
                    bar.advance(done, len(finished) - done)
    n = len(duty.classes)
    for index in sorted(outcomes):
        outcome = outcomes[index]
        if outcome["status"] != "done":
            c = duty.classes[index % n]
            which = " (its quasi-static force-model run)" if index >= n else ""
            raise CranedynError(f"duty class '{c.name}'{which} failed: {outcome['error']}")
    classes = [
        ClassResult(
            c.name,
            c.count_per_year,
            outcomes[i]["measured"],
            outcomes[n + i]["measured"] if quasi_static else None,
        )
        for i, c in enumerate(duty.classes)
    ]
    return duty_fatigue(classes, duty.base.sections, duty.curve, duty.design_life_years)


# -- a sweep store as a duty ------------------------------------------------------------------
def _store_duty(data: Mapping[str, Any], folder: Path) -> Duty:
    """A duty whose classes are the cases of a sweep store, with counts from the store."""
    from .store import open_sweep

    _unknown_keys(data, STORE_DUTY_KEYS, "duty (with a store)")
    store = Path(data["store"]) if isinstance(data["store"], str) else None
    if store is None:
        raise ScenarioError(f"duty.store = {data['store']!r} is not allowed: a path to a .zarr")
    if not store.is_absolute():
        store = folder / store
    life = _design_life(data)
    ds = open_sweep(store)
    base = load_stored_scenario(json.loads(ds.attrs["study"])["base"])
    require_section_modulus(base, f"the sweep store '{store}' as a duty (its base scenario)")
    counts_spec = data.get("counts")
    n = ds.sizes["case"]
    if isinstance(counts_spec, str):
        if counts_spec not in ds.variables:
            names = [v for v in ds.data_vars if ds[v].dims == ("case",)]
            hint = did_you_mean(counts_spec, names)
            raise ScenarioError(
                f"duty.counts = {counts_spec!r}: no such variable in the store{hint} (per-case "
                f"variables: {', '.join(names)})"
            )
        counts = [float(v) for v in ds[counts_spec].values]
    elif isinstance(counts_spec, list) and len(counts_spec) == n:
        counts = list(counts_spec)
    else:
        raise ScenarioError(
            f"duty.counts = {counts_spec!r} is not allowed: name the store's per-case variable "
            f"of moves per year, or give a list of {n} numbers (one per case)"
        )
    axes = list(ds.attrs.get("axes", []))
    classes = []
    for i, count in enumerate(counts):
        label = ", ".join(f"{a} = {ds[a].values[i]:.6g}" for a in axes) or f"case {i}"
        value = _number(
            count,
            f"duty.counts[{i}] (case {label})",
            "a finite number >= 0",
            "moves per year",
            lambda v: v >= 0,
        )
        classes.append(MoveClass(label, value, {}, base))
    return Duty(
        str(data.get("title", ds.attrs.get("title", ""))),
        base,
        life,
        tuple(classes),
        store=store,
        counts_variable=counts_spec if isinstance(counts_spec, str) else None,
    )


def store_duty_fatigue(duty: Duty) -> DutyFatigue:
    """The duty of a sweep store from its ``fatigue_damage`` metric per case.

    Each case's damage is at its own worst section; when the cases' worst sections differ,
    the sum is an upper bound of the damage at any one section, and the report's note says so.
    """
    import numpy as np

    from .store import open_sweep

    ds = open_sweep(duty.store)
    for name in ("fatigue_damage", "fatigue_worst_section_m"):
        if name not in ds.variables:
            raise ScenarioError(
                f"duty.store '{duty.store}' has no metric {name}: its base scenario needs "
                "girder.section_modulus when the sweep runs"
            )
    status = ds["status"].values
    damage = ds["fatigue_damage"].values.astype(float)
    worst = ds["fatigue_worst_section_m"].values.astype(float)
    for i, c in enumerate(duty.classes):
        if c.count_per_year > 0 and (status[i] != "done" or not np.isfinite(damage[i])):
            raise CranedynError(
                f"duty: case {i} ({c.name}) of '{duty.store}' is {status[i]}, not done; finish "
                "the sweep (cranedyn sweep ... --retry-failed) or give it a count of 0"
            )
    used = [i for i, c in enumerate(duty.classes) if c.count_per_year > 0]
    sections = sorted({float(worst[i]) for i in used})
    note = ""
    if len(sections) > 1:
        note = (
            "the cases' worst sections differ ("
            + ", ".join(f"{x:g}" for x in sections)
            + " m): the damage is the sum of each case's worst, an upper bound"
        )
    classes = [ClassResult(c.name, c.count_per_year, None) for c in duty.classes]
    per_move = np.where(np.isfinite(damage), damage, 0.0)[:, None]
    section = [sections[0] if len(sections) == 1 else float("nan")]
    return duty_fatigue(
        classes, section, duty.curve, duty.design_life_years, note=note, damage_per_move=per_move
    )
