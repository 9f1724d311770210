"""The sweep store: an xarray Dataset in Zarr, written case by case, safe against crashes.

Layout (dimension ``case``, and ``time`` with saved histories):

* coordinates: ``case`` (0..n-1), one per axis named by its dotted key (``payload.mass``,
  with ``units``, ``long_name`` and ``scale`` attributes), and ``time`` (s) with histories;
* ``status`` (case): ``pending``, ``done`` or ``failed``; ``error`` (case): the message of a
  failed case, else ``""``;
* one float variable per numeric summary metric (``max_midspan_deflection_m``, ...; NaN where
  not computed or undefined), created when a result first reports it;
* with histories: one ``(case, time)`` variable per saved history (NaN past a case's end);
* attributes: ``format``, ``title``, ``combine``, ``axes``, ``metrics`` (their order),
  ``study`` (JSON: base scenario, combine, axis values) and its ``fingerprint``.

Why it survives ``kill -9``: the store is created complete (every case ``pending``) in a
temporary directory and renamed into place; afterwards only this process writes, and the
chunk along ``case`` equals one task's batch, so each write replaces whole chunk files, which
zarr's local store does atomically (temporary file + rename), and so does this module where it
writes the chunk files of the metrics, status and error, and its metadata, itself (byte for
byte what zarr would write, see ``_DirectChunks``). Metrics and histories are written before
the status, so ``done`` implies the numbers are there; a case killed in between is still
``pending`` and is simply computed again. Indices are fixed by the sweep, so a case can never
be stored twice.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
import uuid
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import CranedynError, did_you_mean
from ..result import VARIABLES, atomic_write
from ..scenario import load_stored_scenario

FORMAT = "cranedyn-sweep"
FORMAT_VERSION = 1
PENDING, DONE, FAILED = "pending", "done", "failed"

#: unit of a metric from the suffix of its name (longest suffix first)
_UNIT_SUFFIXES = (
    ("_m_s2", "m/s^2"),
    ("_rad_s", "rad/s"),
    ("_m_s", "m/s"),
    ("_Nm", "N m"),
    ("_Pa", "Pa"),
    ("_rad", "rad"),
    ("_N", "N"),
    ("_m", "m"),
    ("_s", "s"),
)


def metric_unit(name: str) -> str | None:
    """The unit a summary key's suffix names (``max_wheel_load_N`` -> ``N``), or None."""
    for suffix, unit in _UNIT_SUFFIXES:
        if name.endswith(suffix):
            return unit
    return None


def metric_long_name(name: str) -> str:
    """A summary key in words, without its unit suffix: ``max_wheel_load_N`` -> ``max wheel
    load`` (the unit goes into the units attribute, once)."""
    for suffix, _ in _UNIT_SUFFIXES:
        if name.endswith(suffix):
            name = name[: -len(suffix)]
            break
    return name.replace("_", " ")


def _field_info(key: str) -> tuple[str, str]:
    """(unit, description) of a dotted scenario key, from the schema."""
    from ..scenario.keys import field_info, field_unit

    info = field_info(key)
    return field_unit(key), (info.description or "") if info is not None else ""


def _axis_array(values: Sequence[Any]) -> np.ndarray:
    if all(isinstance(v, str) for v in values):
        # Variable-length strings: zarr v3 has a specified data type for them.
        return np.array(values, dtype=object)
    if all(isinstance(v, bool) for v in values):
        return np.array(values, dtype=bool)
    if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return np.array(values, dtype=np.int64)
    return np.array(values, dtype=np.float64)


def is_sweep_store(path: str | Path) -> bool:
    """Whether ``path`` is a directory holding a cranedyn sweep store."""
    meta = Path(path) / "zarr.json"
    if not meta.is_file():
        return False
    try:
        attrs = json.loads(meta.read_text()).get("attributes", {})
    except (OSError, ValueError):
        return False
    return attrs.get("format") == FORMAT


def _as_written_now(study: Mapping[str, Any]) -> dict[str, Any]:
    """A stored study with its base scenario read back and written again by this cranedyn.

    An older cranedyn wrote the base differently for the same scenario (e.g. the default
    ``spline`` beside every profile), so its fingerprint differs from this one's although the
    study is the same; a base that no longer reads is left as it is (it then differs).
    """
    study = dict(study)
    if isinstance(study.get("base"), Mapping):
        try:
            study["base"] = load_stored_scenario(study["base"]).to_dict()
        except (CranedynError, ValueError, TypeError):
            pass
    return study


def _study_differences(old: Mapping[str, Any], new: Mapping[str, Any]) -> list[str]:
    """Human names of what differs between two :meth:`Sweep.study` dictionaries."""

    def flat(d: Any, prefix: str = "") -> dict[str, Any]:
        if isinstance(d, Mapping):
            out: dict[str, Any] = {}
            for k, v in d.items():
                out.update(flat(v, f"{prefix}{k}."))
            return out
        return {prefix[:-1]: d}

    parts = []
    ob, nb = flat(old.get("base", {})), flat(new.get("base", {}))
    changed = sorted(k for k in set(ob) | set(nb) if ob.get(k) != nb.get(k))
    if changed:
        more = f" and {len(changed) - 3} more" if len(changed) > 3 else ""
        parts.append(f"base scenario ({', '.join(changed[:3])}{more})")
    if old.get("combine") != new.get("combine"):
        parts.append(f"combine ({old.get('combine')} -> {new.get('combine')})")
    oa, na = old.get("axes", {}), new.get("axes", {})
    if list(oa) != list(na):
        parts.append(f"axes ({', '.join(oa)} -> {', '.join(na)})")
    else:
        moved = [k for k in oa if oa[k] != na[k]]
        if moved:
            parts.append(f"values of {', '.join(moved)}")
    if old.get("histories") != new.get("histories"):
        parts.append("histories settings")
    return parts or ["the study"]


class SweepStore:
    """An open sweep store, locked for writing by this process.

    Use :meth:`create_or_open`; close it (or use ``with``) to release the lock.
    """

    def __init__(self, path: Path, lock_fd: int):
        import zarr

        self.path = path
        self._lock_fd = lock_fd
        # The arrays' own metadata: the consolidated copy lags behind arrays created here.
        self.group = zarr.open_group(str(path), mode="r+", zarr_format=3, use_consolidated=False)
        attrs = dict(self.group.attrs)
        self.attrs = attrs
        self.n = int(self.group["status"].shape[0])
        self.chunk = int(self.group["status"].chunks[0])
        self.metrics: list[str] = list(attrs.get("metrics", []))
        self.histories: list[str] = list(attrs.get("histories", []))
        self.time = np.asarray(self.group["time"][:]) if "time" in self.group else None
        self._status = np.asarray(self.group["status"][:]).astype(object)
        self._arrays: dict[str, Any] = {}
        self._direct: dict[str, _DirectChunks | None] = {}
        self._metadata: dict[str, Any] | None = None

    # -- opening -------------------------------------------------------------------------
    @staticmethod
    def _lock(path: Path) -> int:
        # flock on the store directory itself: no extra file in the store (zarr would warn
        # about it), and the kernel releases it when the process dies, even by kill -9.
        fd = os.open(path, os.O_RDONLY)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise CranedynError(
                f"--out '{path}': another cranedyn sweep is writing this store right now; wait "
                "for it to finish or stop it first"
            ) from None
        return fd

    @classmethod
    def open_existing(
        cls, path: str | Path, sweep: Any, *, save_histories: bool, overwrite: bool = False
    ) -> SweepStore | None:
        """Open the store at ``path`` to resume ``sweep``; None if there is none (any more).

        Raises
        ------
        CranedynError
            ``path`` exists but is not a sweep store; or it holds a different sweep (or was
            made with/without histories) and ``overwrite`` is False. With ``overwrite`` such
            a store is deleted and None returned.
        """
        path = Path(path)
        if not path.exists():
            return None
        if not is_sweep_store(path):
            raise CranedynError(
                f"--out '{path}' exists and is not a cranedyn sweep store; choose another path "
                "(it is never deleted, even with --overwrite)"
            )
        fd = cls._lock(path)
        try:
            store = cls(path, fd)
        except BaseException:
            os.close(fd)
            raise
        problem = store._mismatch(sweep, save_histories)
        if problem is None:
            store._clean_partials()
            return store
        if not overwrite:
            store.close()
            raise CranedynError(
                f"--out '{path}' holds a different sweep ({problem}); rerun with "
                "--overwrite to discard it and start again, or choose another --out"
            )
        trash = path.with_name(f".{path.name}.old-{uuid.uuid4().hex[:8]}")
        os.rename(path, trash)
        store.close()
        shutil.rmtree(trash, ignore_errors=True)
        return None

    @classmethod
    def create(
        cls,
        path: str | Path,
        sweep: Any,
        *,
        save_histories: bool,
        history_time: np.ndarray | None,
        chunk: int,
    ) -> SweepStore:
        """Create a new all-pending store at ``path`` (which must not exist) and open it."""
        path = Path(path)
        cls._build(path, sweep, save_histories, history_time, chunk)
        return cls(path, cls._lock(path))

    def _mismatch(self, sweep: Any, save_histories: bool) -> str | None:
        if bool(self.attrs.get("save_histories")) != save_histories:
            made = "with" if self.attrs.get("save_histories") else "without"
            return f"it was made {made} --save-histories"
        if self.attrs.get("fingerprint") == sweep.fingerprint(save_histories):
            return None
        old = _as_written_now(json.loads(self.attrs.get("study", "{}")))
        new = sweep.study(save_histories)
        if json.dumps(old, sort_keys=True) == json.dumps(new, sort_keys=True):
            return None  # the same study, written by an older cranedyn
        return "changed: " + "; ".join(_study_differences(old, new))

    @staticmethod
    def _build(
        path: Path,
        sweep: Any,
        save_histories: bool,
        history_time: np.ndarray | None,
        chunk: int,
    ) -> None:
        """Write a complete, all-pending store beside ``path``, then rename it into place."""
        import xarray as xr
        import zarr

        from .. import __version__

        n = len(sweep)
        chunk = max(1, min(chunk, n))
        coords: dict[str, Any] = {"case": ("case", np.arange(n), {"long_name": "case index"})}
        for axis in sweep.axes:
            unit, description = _field_info(axis.key)
            attrs = {"long_name": description or axis.key, "scale": axis.scale}
            if unit and unit not in ("-", "1"):
                attrs["units"] = unit
            coords[axis.key] = (
                "case",
                _axis_array([c.changes[axis.key] for c in sweep.cases]),
                attrs,
            )
        variables = list(sweep.histories.variables) if save_histories else []
        if save_histories:
            coords["time"] = ("time", history_time, {"units": "s", "long_name": "time"})
        ds = xr.Dataset(
            {
                "status": (
                    "case",
                    np.full(n, PENDING, dtype=object),
                    {"long_name": "case status: pending, done or failed"},
                ),
                "error": (
                    "case",
                    np.full(n, "", dtype=object),
                    {"long_name": "error message of a failed case"},
                ),
            },
            coords=coords,
            attrs={
                "format": FORMAT,
                "format_version": FORMAT_VERSION,
                "title": sweep.title,
                "combine": sweep.combine,
                "axes": sweep.axis_keys,
                "metrics": [],
                "histories": variables,
                "save_histories": save_histories,
                "study": json.dumps(sweep.study(save_histories)),
                "fingerprint": sweep.fingerprint(save_histories),
                "source": "cranedyn " + __version__,
            },
        )
        encoding = {name: {"chunks": (chunk,)} for name in ["status", "error", *sweep.axis_keys]}
        for stale in path.parent.glob(f".{path.name}.tmp-*"):
            shutil.rmtree(stale, ignore_errors=True)
        tmp = path.with_name(f".{path.name}.tmp-{uuid.uuid4().hex[:8]}")
        try:
            ds.to_zarr(str(tmp), mode="w-", encoding=encoding, consolidated=False, zarr_format=3)
            group = zarr.open_group(str(tmp), mode="r+", zarr_format=3)
            for name in variables:
                unit, long_name = VARIABLES[name]
                # Created empty: chunks equal to the NaN fill value are never written.
                group.create_array(
                    name,
                    shape=(n, len(history_time)),
                    chunks=(chunk, len(history_time)),
                    dtype="float64",
                    fill_value=np.nan,
                    dimension_names=("case", "time"),
                    attributes={"units": unit, "long_name": long_name},
                )
            _consolidate(tmp)
            os.rename(tmp, path)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise

    def _clean_partials(self) -> None:
        """Remove temporary chunk files a killed writer may have left (never read by zarr)."""
        for leftover in self.path.rglob("*.partial"):
            leftover.unlink(missing_ok=True)
        for child in self.path.iterdir():
            if child.is_dir() and not (child / "zarr.json").exists():
                shutil.rmtree(child, ignore_errors=True)

    def close(self) -> None:
        """Release the lock."""
        if self._lock_fd >= 0:
            os.close(self._lock_fd)
            self._lock_fd = -1

    def __enter__(self) -> SweepStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- reading -------------------------------------------------------------------------
    def todo(self, retry_failed: bool = False) -> np.ndarray:
        """Indices of the cases still to compute (pending, and failed with ``retry_failed``)."""
        want = self._status == PENDING
        if retry_failed:
            want |= self._status == FAILED
        return np.flatnonzero(want)

    def status_of(self, indices: np.ndarray) -> np.ndarray:
        return self._status[np.asarray(indices, dtype=int)]

    def counts(self) -> dict[str, int]:
        return {s: int(np.sum(self._status == s)) for s in (PENDING, DONE, FAILED)}

    # -- writing -------------------------------------------------------------------------
    def _ensure_metrics(self, names: Sequence[str], kinds: Mapping[str, str]) -> bool:
        """List the metrics ``names`` not yet in the store, creating their arrays (float64,
        NaN where not written; ``kinds`` gives the ``value_kind`` of whole numbers and
        booleans). Whether there were new ones."""
        new = [name for name in names if name not in self.metrics]
        if not new:
            return False
        # An array made before a crash and not yet listed is only listed now.
        existing = set(self._members())
        specs = {name: self._metric_attrs(name, kinds.get(name)) for name in new}
        self._create_metric_arrays(
            {name: attrs for name, attrs in specs.items() if name not in existing}
        )
        self.metrics.extend(new)
        return True

    def _members(self) -> dict[str, Any]:
        """The metadata of the store's arrays by name: read once (concurrently), then kept up
        to date by :meth:`_create_metric_arrays` (this process is the store's only writer)."""
        if self._metadata is None:
            self._metadata = {name: node.metadata for name, node in self.group.members()}
        return self._metadata

    @staticmethod
    def _metric_attrs(name: str, kind: str | None) -> dict[str, str]:
        unit = metric_unit(name)
        attrs = {"long_name": metric_long_name(name)}
        if unit:
            attrs["units"] = unit
        if kind:
            # stored as float64 (NaN for a failed case); exported as an integer or a boolean
            attrs["value_kind"] = kind
        return attrs

    def _metric_settings(self) -> dict[str, Any]:
        return {
            "shape": (self.n,),
            "chunks": (self.chunk,),
            "dtype": "float64",
            "fill_value": np.nan,
            "dimension_names": ("case",),
            # A chunk is a few numbers: compressing it costs more than it saves.
            "compressors": None,
        }

    def _create_metric_arrays(self, specs: Mapping[str, dict[str, str]]) -> None:
        """Create one metric array per ``name -> attributes``."""
        template = _metric_template(self.group, self._metric_settings())
        if template is not None:
            # Their metadata files written here: zarr's create_array costs about 0.6 ms of CPU
            # an array (node checks, metadata parsing, a thread hop per file), and a new store
            # gets about 45 at its first write.
            for name, attrs in specs.items():
                metadata = template.update_attributes(attrs)
                _replace_file(self.path / name / "zarr.json", _metadata_json(metadata))
                self._members()[name] = metadata
                self._direct[name] = _DirectChunks.of(metadata, self.path / name)
            return
        settings = self._metric_settings()
        # Concurrently: one array's metadata is a file of its own.
        made = _in_one_round_trip(
            lambda: [
                self.group._async_group.create_array(name, attributes=attrs, **settings)
                for name, attrs in specs.items()
            ]
        )
        if made is None:  # pragma: no cover - other zarr versions
            made = [
                self.group.create_array(name, attributes=attrs, **settings)
                for name, attrs in specs.items()
            ]
        else:
            import zarr

            made = [zarr.Array(a) for a in made]
        for name, array in zip(specs, made, strict=True):
            self._arrays[name] = _writing(array)
            if self._metadata is not None:
                self._metadata[name] = array.metadata

    def _list_metrics(self) -> None:
        """Write the metrics' order into the store's attributes, with the consolidated
        metadata of all its arrays (so that xr.open_zarr sees the new ones; cranedyn's own
        readers read the arrays' own metadata and never depend on it)."""
        root = _root_metadata(self.group, {"metrics": list(self.metrics)}, self._members())
        if root is not None:
            # One file written, from the metadata this process holds, where zarr writes the
            # attributes, then reads every array's metadata file to consolidate them.
            _replace_file(self.path / "zarr.json", _metadata_json(root))
            return
        self.group.attrs["metrics"] = self.metrics
        _consolidate(self.path)

    def write(self, outcomes: Sequence[Mapping[str, Any]]) -> None:
        """Store finished cases: metrics and histories first, then error and status."""
        if not outcomes:
            return
        order = np.argsort([o["index"] for o in outcomes])
        outcomes = [outcomes[k] for k in order]
        idx = np.array([o["index"] for o in outcomes], dtype=np.int64)
        if idx[-1] - idx[0] + 1 == len(idx):
            where: Any = slice(int(idx[0]), int(idx[-1]) + 1)
        else:
            where = idx

        names: dict[str, None] = {}  # in the order they first appear
        kinds: dict[str, str] = {}
        for o in outcomes:
            names.update(dict.fromkeys(o["metrics"]))
            kinds.update(o.get("kinds", {}))
        if self._ensure_metrics(names, kinds):
            # Their order, once for all the new ones (an array made before a crash and not
            # yet listed is found by _ensure_metrics, and listed, at the next write).
            self._list_metrics()
        data = dict(zip(self.metrics, self._metric_columns(outcomes), strict=True))
        if self.time is not None:
            blank = np.full(len(self.time), np.nan)
            for name in self.histories:
                data[name] = np.stack([o["histories"].get(name, blank) for o in outcomes])
        data["error"] = np.array([o["error"] for o in outcomes], dtype=object)
        status = np.array([o["status"] for o in outcomes], dtype=object)
        # The status goes last, in a write of its own: "done" implies the rest is on disk.
        self._put(where, data)
        self._put(where, {"status": status})
        self._status[idx] = status

    def _metric_columns(self, outcomes: Sequence[Mapping[str, Any]]) -> np.ndarray:
        """The cases' metrics, shape (metric, case), in the order of :attr:`metrics`; NaN
        where a case has none."""
        order = self.metrics
        rows = [
            # A case's summary usually lists every metric, in the store's order.
            list(m.values()) if list(m) == order else [m.get(name, np.nan) for name in order]
            for m in (o["metrics"] for o in outcomes)
        ]
        return np.array(rows, dtype=float).reshape(len(outcomes), len(order)).T.copy()

    def _array(self, name: str):
        if name not in self._arrays:
            self._arrays[name] = _writing(self.group[name])
        return self._arrays[name]

    def _writer(self, name: str) -> _DirectChunks | None:
        """The direct chunk writer of array ``name``; None where it goes through zarr."""
        if name not in self._direct:
            direct = _DIRECT_WRITES and _is_local(self.group.store)
            metadata = self._members().get(name) if direct else None
            writer = _DirectChunks.of(metadata, self.path / name) if metadata else None
            self._direct[name] = writer
        return self._direct[name]

    def _put(self, where: Any, data: Mapping[str, np.ndarray]) -> None:
        """Write several arrays at ``where``: whole chunks of the arrays the store can write
        itself directly (what zarr would write, without its per-chunk machinery), the rest
        concurrently through zarr, in one round trip when its async layer allows."""
        if _whole_chunks(where, self.n, self.chunk):
            rest = {}
            for name, values in data.items():
                writer = self._writer(name)
                if writer is None:
                    rest[name] = values
                else:
                    writer.write(where, values)
            data = rest
        if not data:
            return
        arrays = {name: self._array(name) for name in data}
        # One round trip to zarr's I/O loop for all arrays instead of one per array: this is
        # most of the client's cost per batch.
        if isinstance(where, slice):
            written = _in_one_round_trip(
                lambda: [a._async_array.setitem(where, data[n]) for n, a in arrays.items()]
            )
            if written is not None:
                return
        for name, array in arrays.items():
            if isinstance(where, slice):
                array[where] = data[name]
            else:
                array.oindex[where] = data[name]


def _in_one_round_trip(coroutines: Callable[[], list[Any]]) -> list[Any] | None:
    """Run the coroutines that ``coroutines()`` makes concurrently on zarr's I/O loop, in one
    round trip from this thread, and return their results; None where this zarr has no such
    loop or asynchronous API (the caller then goes one array at a time)."""
    try:
        from zarr.core.sync import sync
    except ImportError:  # pragma: no cover - other zarr versions
        return None

    async def gather() -> list[Any]:
        import asyncio

        return list(await asyncio.gather(*coroutines()))

    try:
        return sync(gather())
    except AttributeError:  # pragma: no cover - other zarr versions: no _async_array etc.
        return None


#: Whether the store may write the chunk files of its 1-D arrays, and its metadata files,
#: itself (see :class:`_DirectChunks`); False sends every write through zarr (the tests
#: compare the two stores file by file).
_DIRECT_WRITES = True


def _whole_chunks(where: Any, n: int, chunk: int) -> bool:
    """Whether ``where`` is a slice of whole chunks of ``chunk`` cases (the last one may end
    at the store's end, ``n``): a task's batch of a new sweep. A resumed chunk that is partly
    done (or a non-contiguous ``where``) keeps zarr's read-modify-write."""
    return (
        isinstance(where, slice)
        and where.start % chunk == 0
        and (where.stop % chunk == 0 or where.stop == n)
    )


def _replace_file(path: Path | str, content: bytes, folder_exists: bool = False) -> None:
    """Replace ``path`` atomically, the way zarr's local store does: a temporary file of
    zarr's own name pattern beside it (which _clean_partials removes where a kill -9 left
    one), then a rename; no fsync, as zarr's. With ``folder_exists`` its folder is not made.

    In os calls rather than pathlib and ``open``: 40 µs a file instead of 75 µs (load 9),
    and a batch writes about 48.
    """
    if not folder_exists:
        os.makedirs(os.path.dirname(path), exist_ok=True)
    # the name zarr gives it (uuid4().hex: 32 random hex digits)
    tmp = f"{path}.{os.urandom(16).hex()}.partial"
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o666)
        try:
            view = memoryview(content)
            while view:
                view = view[os.write(fd, view) :]
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


class _DirectChunks:
    """Writes whole chunks of a 1-D array whose chunk files the store can make itself, byte
    for byte as zarr makes them, each file replaced atomically (:func:`_replace_file`).

    Zarr writes a chunk through its codec pipeline, indexers, asyncio tasks and a thread hop
    per file (two with a compressor): about 0.2 ms of CPU for a chunk of 63 numbers, against
    some 40 µs here, and a batch writes about 48 of them. :meth:`encoder` knows two kinds of
    array (zarr format 3, a regular chunk grid, the default chunk key encoding, no sharding
    or storage transformer): float64 with one little-endian ``bytes`` codec (the file is the
    chunk's raw bytes: the metrics), and variable-length strings with the ``vlen-utf8`` codec
    and a ``zstd`` compressor (status and error), made by the numcodecs codecs that zarr's
    own codecs call. Any other array, or another zarr, goes through zarr; and the store does this
    only in a local store (:func:`_is_local`). Every chunk is written, as zarr writes them with
    the store's ``write_empty_chunks`` (see :func:`_writing`).
    """

    def __init__(self, metadata: Any, folder: Path, encode: Callable[[np.ndarray], bytes]):
        self._metadata = metadata
        self._folder = folder
        self._encode = encode
        (self._chunk,) = metadata.chunk_grid.chunk_shape
        self._folders: set[str] = set()  # the chunk folders made

    @classmethod
    def of(cls, metadata: Any, folder: Path) -> _DirectChunks | None:
        """The writer of the array of ``metadata`` in ``folder``; None where zarr writes it."""
        encode = cls.encoder(metadata)
        return None if encode is None else cls(metadata, folder, encode)

    @staticmethod
    def encoder(metadata: Any) -> Callable[[np.ndarray], bytes] | None:
        """How a whole chunk (its values padded to the chunk shape) becomes its file's bytes
        for an array of ``metadata``; None where the store leaves that to zarr."""
        try:
            from numcodecs.vlen import VLenUTF8
            from numcodecs.zstd import Zstd
            from zarr.codecs import BytesCodec, Endian, VLenUTF8Codec, ZstdCodec
            from zarr.core.chunk_grids import RegularChunkGrid
            from zarr.core.chunk_key_encodings import DefaultChunkKeyEncoding
            from zarr.core.dtype import Float64, VariableLengthUTF8
        except ImportError:  # pragma: no cover - other zarr versions
            return None
        if not (
            getattr(metadata, "zarr_format", None) == 3
            and len(metadata.shape) == 1
            and isinstance(metadata.chunk_grid, RegularChunkGrid)
            and type(metadata.chunk_key_encoding) is DefaultChunkKeyEncoding
            and not metadata.storage_transformers
        ):
            return None
        codecs, kinds = metadata.codecs, tuple(type(c) for c in metadata.codecs)
        if type(metadata.data_type) is Float64 and kinds == (BytesCodec,):
            if codecs[0].endian != Endian.little:
                return None
            return lambda block: np.asarray(block, dtype="<f8").tobytes()
        if type(metadata.data_type) is VariableLengthUTF8 and kinds == (VLenUTF8Codec, ZstdCodec):
            vlen, zstd = VLenUTF8(), Zstd(level=codecs[1].level, checksum=codecs[1].checksum)
            return lambda block: zstd.encode(vlen.encode(block))
        return None

    def write(self, where: slice, values: np.ndarray) -> None:
        """Write ``values`` (shape (where.stop - where.start,)) at the whole chunks ``where``."""
        for first in range(where.start, where.stop, self._chunk):
            block = values[first - where.start : first - where.start + self._chunk]
            if len(block) < self._chunk:
                # The array's last chunk: zarr pads it to the chunk shape with the fill value.
                fill = np.full(self._chunk - len(block), self._metadata.fill_value, block.dtype)
                block = np.concatenate([block, fill])
            path = os.path.join(
                self._folder, self._metadata.encode_chunk_key((first // self._chunk,))
            )
            folder = os.path.dirname(path)
            _replace_file(path, self._encode(block), folder_exists=folder in self._folders)
            self._folders.add(folder)


def _is_local(store: Any) -> bool:
    try:
        from zarr.storage import LocalStore
    except ImportError:  # pragma: no cover - other zarr versions
        return False
    return type(store) is LocalStore  # a subclass may keep its files otherwise


def _metric_template(group: Any, settings: Mapping[str, Any]) -> Any:
    """The metadata zarr gives a metric array of ``settings`` (without attributes), made in
    memory; None where the store writes its arrays through zarr (see _DirectChunks)."""
    if not _DIRECT_WRITES or not _is_local(group.store):
        return None
    import zarr

    try:
        metadata = zarr.create_array(zarr.storage.MemoryStore(), **settings).metadata
    except (AttributeError, TypeError):  # pragma: no cover - other zarr versions
        return None
    return metadata if _DirectChunks.encoder(metadata) is not None else None


def _root_metadata(group: Any, attributes: Mapping[str, Any], members: Mapping[str, Any]):
    """The metadata of the store's root: ``group``'s with ``attributes`` updated and the
    consolidated metadata of the arrays ``members`` (name -> metadata), as
    zarr.consolidate_metadata makes it; None where that is not what zarr would write (no
    such members, a member that is a group, another zarr)."""
    import dataclasses

    try:
        from zarr.core.group import ConsolidatedMetadata, GroupMetadata
        from zarr.core.metadata import ArrayV3Metadata
    except ImportError:  # pragma: no cover - other zarr versions
        return None
    root = getattr(group, "metadata", None)
    if (
        not _DIRECT_WRITES
        or not members
        or not _is_local(group.store)
        or not isinstance(root, GroupMetadata)
        or root.zarr_format != 3
        # zarr nests a group's members into its consolidated metadata: not done here
        or not all(isinstance(m, ArrayV3Metadata) for m in members.values())
    ):
        return None
    return dataclasses.replace(
        root,
        attributes={**root.attributes, **attributes},
        consolidated_metadata=ConsolidatedMetadata(metadata=dict(members)),
    )


def _metadata_json(metadata: Any) -> bytes:
    """The bytes of the ``zarr.json`` file zarr writes for ``metadata``."""
    from zarr.core.buffer import default_buffer_prototype  # loaded with zarr (zarr.buffer is not)

    return metadata.to_buffer_dict(default_buffer_prototype())["zarr.json"].to_bytes()


def _writing(array: Any) -> Any:
    """``array`` set up for the store's writes: a chunk of NaN (a metric no case of the chunk
    has) is written like any other; by default zarr deletes such a chunk's file instead, a
    stat and an unlink through its thread pool per array, which cost more than the write."""
    return array.with_config({"write_empty_chunks": True})


def _consolidate(path: Path) -> None:
    """Write the store's consolidated metadata: ``xr.open_zarr(store)`` then opens it without
    its "failed to open with consolidated metadata" warning, and with one read."""
    import warnings

    import zarr

    with warnings.catch_warnings():
        # zarr 3 says consolidated metadata is not yet part of the v3 specification; xarray
        # and zarr-python read it, which is what the warning-free open needs.
        warnings.simplefilter("ignore")
        zarr.consolidate_metadata(str(path), zarr_format=3)


# -- reading stores -------------------------------------------------------------------------
def open_sweep(path: str | Path):
    """Open a sweep store as an :class:`xarray.Dataset` (lazily; call ``.load()`` to read).

    Variables come in the order: status, error, metrics (in the order of the summaries),
    histories. For a ``grid`` sweep, ``ds.set_index(case=ds.attrs["axes"]).unstack("case")``
    gives one dimension per axis.
    """
    import xarray as xr

    path = Path(path)
    if not is_sweep_store(path):
        raise CranedynError(f"sweep store '{path}' not found or not a cranedyn sweep store")
    ds = xr.open_zarr(str(path), consolidated=False, zarr_format=3)
    order = ["status", "error", *ds.attrs.get("metrics", []), *ds.attrs.get("histories", [])]
    order += [v for v in ds.data_vars if v not in order]
    return ds[[v for v in order if v in ds.data_vars]]


def summary_table(ds):
    """One row per case: ``case``, the axes, ``status``, ``error`` and every metric.

    Returns
    -------
    pandas.DataFrame
    """
    import pandas as pd

    axes = list(ds.attrs.get("axes", []))
    columns = {"case": ds["case"].values}
    for name in [*axes, "status", "error"]:
        values = ds[name].values
        columns[name] = values.astype(object) if values.dtype.kind in "OTU" else values
    for name in ds.attrs.get("metrics", []):
        if name in ds.data_vars:
            values = ds[name].values
            # whole numbers and booleans come back as pandas' nullable Int64 and boolean:
            # a failed case is <NA>, not NaN in a float column
            kind = {"int": "Int64", "bool": "boolean"}.get(ds[name].attrs.get("value_kind"))
            if kind is not None:
                values = pd.array(
                    [pd.NA if np.isnan(v) else v for v in values.tolist()], dtype=kind
                )
            columns[name] = values
    return pd.DataFrame(columns)


EXPORT_FORMATS = {".csv": "csv", ".parquet": "parquet", ".pq": "parquet"}


def export_summary(store: str | Path, out: str | Path, fmt: str | None = None) -> Path:
    """Write the summary table of a sweep store to CSV or Parquet, atomically.

    Parameters
    ----------
    store
        The sweep store.
    out
        Output file; the format follows its suffix (``.csv``, ``.parquet``) unless ``fmt``.
    fmt
        ``csv`` or ``parquet``.
    """
    out = Path(out)
    if fmt is None:
        fmt = EXPORT_FORMATS.get(out.suffix.lower())
        if fmt is None:
            raise CranedynError(
                f"-o '{out}': unknown suffix '{out.suffix}'; use .csv or .parquet, or --format"
            )
    if fmt not in ("csv", "parquet"):
        hint = did_you_mean(fmt, ["csv", "parquet"])
        raise CranedynError(f"--format = {fmt!r} is not allowed: allowed: csv, parquet{hint}")
    ds = open_sweep(store)
    table = summary_table(ds[["status", "error", *ds.attrs.get("metrics", [])]].load())
    if fmt == "csv":
        return atomic_write(out, lambda tmp: table.to_csv(tmp, index=False))
    return atomic_write(out, lambda tmp: table.to_parquet(tmp, index=False, engine="pyarrow"))
