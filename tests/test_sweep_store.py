"""The sweep store's writes: the chunk files it writes itself are the ones zarr writes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from sweep_helpers import sweep_dict

from cranedyn.sweep import store as store_module
from cranedyn.sweep.spec import load_sweep
from cranedyn.sweep.store import SweepStore, open_sweep

N, CHUNK = 10, 4  # chunks 0-3, 4-7 and 8-9: the last one is partial
VARIABLES = ["midspan_deflection", "swing_angle"]
TIME = np.linspace(0.0, 1.0, 5)


def _sweep(histories: bool):
    extra = {"histories": {"dt": 0.25, "variables": VARIABLES}} if histories else {}
    axes = {"payload.mass": {"start": 100e3, "stop": 300e3, "num": N}}
    return load_sweep(sweep_dict(axes, **extra))


def _case(i: int, metrics: dict[str, float], status: str = "done", error: str = "") -> dict:
    return {
        "index": i,
        "metrics": metrics,
        "kinds": {"c_count": "int"} if "c_count" in metrics else {},
        "error": error,
        "status": status,
        "histories": {name: TIME * (i + k) for k, name in enumerate(VARIABLES)},
    }


#: the batches, in the order they are written, and what each case's metrics are
BATCHES = [
    # a whole chunk; b_N is NaN (undefined) in one case
    [_case(i, {"a_m": 0.5 * i, "b_N": np.nan if i == 5 else 10.0 * i}) for i in (6, 4, 7, 5)],
    # the last, partial chunk; a metric appears; a failed case has no metrics
    [
        _case(8, {"a_m": 4.0, "b_N": 80.0, "c_count": 3.0}),
        _case(9, {}, "failed", "ScenarioError: payload.mass = -1 is not allowed"),
    ],
    # part of a chunk, not contiguous: zarr's read-modify-write
    [_case(i, {"a_m": 0.5 * i, "b_N": 10.0 * i, "c_count": 1.0}) for i in (0, 3)],
    # the rest of that chunk
    [_case(i, {"a_m": 0.5 * i, "b_N": 10.0 * i, "c_count": 1.0}) for i in (1, 2)],
]


def _write_store(path: Path, histories: bool) -> Path:
    sweep = _sweep(histories)
    with SweepStore.create(
        path,
        sweep,
        save_histories=histories,
        history_time=TIME if histories else None,
        chunk=CHUNK,
    ) as store:
        for batch in BATCHES:
            store.write(batch)
    return path


def _files(path: Path) -> dict[str, bytes]:
    return {str(f.relative_to(path)): f.read_bytes() for f in path.rglob("*") if f.is_file()}


@pytest.fixture
def direct_files(monkeypatch):
    """The files the store writes itself (not through zarr), as (folder, name) of each."""
    written = []
    replace = store_module._replace_file

    def recording(path, content, **options):
        written.append((Path(path).parent.name, Path(path).name))
        replace(path, content, **options)

    monkeypatch.setattr(store_module, "_replace_file", recording)
    return written


@pytest.mark.parametrize("histories", [False, True])
def test_a_store_written_directly_equals_one_written_by_zarr(
    tmp_path, monkeypatch, direct_files, histories
):
    direct = _write_store(tmp_path / "direct.zarr", histories)
    # The chunks of a_m, b_N, error and status at 4-7 and 8-9, and c_count's at 8-9, their
    # metadata and the root's (twice, a metric appears in the second batch); chunk 0, written
    # in parts, and the histories go through zarr.
    chunks = [("c", "1")] * 4 + [("c", "2")] * 5
    metadata = [("a_m", "zarr.json"), ("b_N", "zarr.json"), ("c_count", "zarr.json")]
    root = [(direct.name, "zarr.json")] * 2
    assert sorted(direct_files) == sorted(chunks + metadata + root)
    monkeypatch.setattr(store_module, "_DIRECT_WRITES", False)
    direct_files.clear()
    through_zarr = _write_store(tmp_path / "zarr.zarr", histories)
    assert direct_files == []

    files, expected = _files(direct), _files(through_zarr)
    assert sorted(files) == sorted(expected)
    assert "a_m/c/2" in files  # the partial last chunk is a file of its own
    different = [name for name in expected if files[name] != expected[name]]
    assert different == []


def test_what_the_store_holds_is_what_was_written(tmp_path):
    ds = open_sweep(_write_store(tmp_path / "s.zarr", histories=False)).load()
    cases = {o["index"]: o for batch in BATCHES for o in batch}
    for name in ("a_m", "b_N", "c_count"):
        expected = [cases[i]["metrics"].get(name, np.nan) for i in range(N)]
        np.testing.assert_array_equal(ds[name].values, expected)  # NaN where none, exactly
    assert ds["status"].values.tolist() == [cases[i]["status"] for i in range(N)]
    assert ds["error"].values.tolist() == [cases[i]["error"] for i in range(N)]
    assert ds["c_count"].attrs["value_kind"] == "int"
    assert ds["b_N"].attrs["units"] == "N"
    assert ds.attrs["metrics"] == ["a_m", "b_N", "c_count"]


def test_arrays_stored_otherwise_go_through_zarr(tmp_path):
    """Only float64 arrays whose chunk file is exactly their bytes, and strings with zarr's
    vlen-utf8 and zstd codecs, are written directly: a compressed float array (as another
    cranedyn could have made it), a big-endian one, another data type, a 2-D one, a sharded
    one, a zarr 2 one, strings with another compressor or none go through zarr; so does every
    array of a store that is not zarr's local store."""
    import zarr
    from zarr.codecs import BytesCodec, GzipCodec, ZstdCodec

    def metadata(zarr_format=3, **settings):
        kind = {"shape": (N,), "chunks": (CHUNK,), "dtype": "float64", "fill_value": np.nan}
        kind.update(settings)
        store = zarr.storage.MemoryStore()
        return zarr.create_array(store, zarr_format=zarr_format, **kind).metadata

    def handled(m):
        return store_module._DirectChunks.encoder(m) is not None

    strings = {"dtype": str, "fill_value": ""}
    assert handled(metadata(compressors=None))
    assert handled(metadata(**strings, compressors=ZstdCodec(level=0)))
    assert not handled(metadata())  # zarr's default: zstd
    others = [
        metadata(compressors=None, serializer=BytesCodec(endian="big")),
        metadata(compressors=None, dtype="float32"),
        metadata(compressors=None, shape=(N, 2), chunks=(CHUNK, 2)),
        metadata(compressors=None, shards=(2 * CHUNK,)),
        metadata(compressors=None, zarr_format=2),
        metadata(**strings, compressors=GzipCodec()),
        metadata(**strings, compressors=None),
    ]
    assert [handled(m) for m in others] == [False] * len(others)
    assert store_module._is_local(zarr.storage.LocalStore(tmp_path))
    assert not store_module._is_local(zarr.storage.MemoryStore())


def test_a_compressed_metric_array_is_written_through_zarr(tmp_path, direct_files):
    """A store whose metric array is compressed (made so before the first write) stores the
    batch through zarr, and the values are the ones written."""
    import zarr

    path = tmp_path / "s.zarr"
    with SweepStore.create(
        path, _sweep(False), save_histories=False, history_time=None, chunk=CHUNK
    ) as store:
        zarr.open_group(str(path), mode="r+", zarr_format=3).create_array(
            "a_m",
            shape=(N,),
            chunks=(CHUNK,),
            dtype="float64",
            fill_value=np.nan,
            dimension_names=("case",),
        )
        store.write(BATCHES[0])
    assert ("c", "1") in direct_files and ("a_m", "zarr.json") not in direct_files
    assert sorted(f for f in direct_files if f[0] == "c") == [("c", "1")] * 3  # not a_m's
    ds = open_sweep(path).load()
    np.testing.assert_array_equal(ds["a_m"].values[4:8], [2.0, 2.5, 3.0, 3.5])
    assert ds.attrs["metrics"] == ["a_m", "b_N"]


def test_a_write_stopped_in_the_middle_leaves_its_cases_pending(tmp_path, monkeypatch):
    """Stopped after some of its chunk files (as by kill -9): no half-written or temporary
    file is left, and the batch's cases are still pending, so a resume computes them."""
    import os

    path = tmp_path / "s.zarr"
    replaced = []

    def stopping(src, dst):
        if len(replaced) == 4:  # two arrays' metadata, the root's, a_m's chunk: not b_N's
            raise KeyboardInterrupt
        replaced.append(dst)
        os.rename(src, dst)

    with SweepStore.create(
        path, _sweep(False), save_histories=False, history_time=None, chunk=CHUNK
    ) as store:
        monkeypatch.setattr(store_module.os, "replace", stopping)
        with pytest.raises(KeyboardInterrupt):
            store.write(BATCHES[0])
    monkeypatch.undo()
    assert [Path(p).relative_to(path).as_posix() for p in replaced[2:]] == ["zarr.json", "a_m/c/1"]
    assert list(path.rglob("*.partial")) == []
    with SweepStore.open_existing(path, _sweep(False), save_histories=False) as store:
        assert store.todo().tolist() == list(range(N))
    assert (open_sweep(path)["status"].values == "pending").all()
