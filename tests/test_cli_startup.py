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
