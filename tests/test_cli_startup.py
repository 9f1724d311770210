"""The garbage collector during the command line's start-up (cranedyn.cli.startup).

``run`` keeps the cyclic collector off until its first chunk of steps is done, every other
command gets it back before its work, and a call of ``main`` from Python leaves the collector
as it found it, nothing frozen.
"""

from __future__ import annotations

import gc

import pytest

from cranedyn.cli import main, startup
from cranedyn.errors import CranedynError
from cranedyn.paper.studies import example_path


@pytest.fixture
def collector_on():
    """The collector on, and nothing frozen, before and after the test."""
    assert gc.isenabled()
    frozen = gc.get_freeze_count()
    yield
    gc.enable()
    assert gc.get_freeze_count() == frozen


def _record_and_refuse(seen: list[bool]):
    def command(*args, **kwargs):
        seen.append(gc.isenabled())
        raise CranedynError("stop here")

    return command


def test_run_keeps_the_collector_off_until_its_first_chunk(collector_on, monkeypatch):
    import cranedyn.solve.simulate

    seen: list[bool] = []

    def simulate(scenario, progress):
        seen.append(gc.isenabled())
        progress(1, 3)  # the first chunk is done
        seen.append(gc.isenabled())
        progress(3, 3)
        raise CranedynError("stop here")

    monkeypatch.setattr(cranedyn.solve.simulate, "simulate", simulate)
    with pytest.raises(SystemExit) as exit_:
        main(["run", str(example_path("qd300t31m.toml")), "--json", "--quiet"])
    assert exit_.value.code == 2
    assert seen == [False, True]
    assert gc.isenabled()


def test_other_commands_get_the_collector_back(collector_on, monkeypatch):
    import cranedyn.cli.analysis

    seen: list[bool] = []
    monkeypatch.setattr(cranedyn.cli.analysis, "modes_command", _record_and_refuse(seen))
    with pytest.raises(SystemExit):
        main(["modes", str(example_path("qd300t31m.toml"))])
    assert seen == [True]
    assert gc.isenabled()


def test_freeze_only_when_the_process_ends_with_the_command(collector_on):
    frozen = gc.get_freeze_count()
    with startup.collector_off(freeze_at_exit=False):
        assert not gc.isenabled()
        startup.resume()
        assert gc.isenabled()
    assert gc.get_freeze_count() == frozen and gc.isenabled()
    alive = [[]]  # something alive to freeze
    try:
        with startup.collector_off(freeze_at_exit=True):
            startup.resume()  # freezes, then turns the collector on
            assert gc.isenabled() and gc.get_freeze_count() > frozen
        gc.unfreeze()
        with startup.collector_off(freeze_at_exit=True):
            pass  # still off at the end: frozen for the exit
        assert gc.get_freeze_count() > frozen and gc.isenabled()
    finally:
        gc.unfreeze()
    assert alive


def test_resume_leaves_a_collector_off_that_it_did_not_turn_off(collector_on):
    gc.disable()
    try:
        with startup.collector_off(freeze_at_exit=False):
            startup.resume()
            assert not gc.isenabled()
        assert not gc.isenabled()
    finally:
        gc.enable()


#: a fresh process's last line: OPENBLAS_NUM_THREADS as it sees it
SHOW_BLAS = "import os; print(os.environ.get('OPENBLAS_NUM_THREADS'))"


def _blas_threads_seen(code: str, **env: str) -> str:
    """The last line ``code`` prints in a fresh process without the user's OpenBLAS setting."""
    import os
    import subprocess
    import sys

    environ = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"} | env
    out = subprocess.run(
        [sys.executable, "-c", code], env=environ, capture_output=True, text=True, check=True
    )
    return out.stdout.strip().splitlines()[-1]


def test_the_command_asks_for_one_blas_thread_unless_the_user_chose():
    set_up = "from cranedyn.cli import startup; startup.one_blas_thread(); " + SHOW_BLAS
    assert _blas_threads_seen(set_up) == "1"
    assert _blas_threads_seen(set_up, OPENBLAS_NUM_THREADS="3") == "3"
    # after numpy's import OpenBLAS has read the variable: changing it would only mislead
    assert _blas_threads_seen("import numpy; " + set_up) == "None"


def test_the_cranedyn_command_sets_it_and_main_from_python_does_not(monkeypatch):
    command = (
        "import atexit, sys; sys.argv = ['cranedyn', '--version']; "
        f"atexit.register(lambda: exec({SHOW_BLAS!r})); "
        "from cranedyn.cli import main; main()"
    )
    assert _blas_threads_seen(command) == "1"
    calls: list[bool] = []
    monkeypatch.setattr(startup, "one_blas_thread", lambda: calls.append(True))
    main(["--version"])
    assert calls == []
