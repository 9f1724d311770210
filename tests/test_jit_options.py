"""Every compiled function of cranedyn says its numerics, and no fast-math function is called.

A freshly compiled kernel and one loaded from numba's cache must give the same bits
(benchmarks/fresh_vs_cached.py checks it on every example, at the cost of a full compile).
Two mechanisms of numba break that, and both are visible in the dispatchers' options without
compiling anything:

- a function that leaves ``fastmath`` or ``error_model`` unset inherits them from the compiled
  caller that first compiles it, and its cache entry then holds whichever came first;
- a caller keeps a copy of every callee it does not inline, optimised again with the caller's
  code; with fast-math flags the copy may round differently from the callee's own library,
  and which of the two a call runs depends on whether the callee was compiled in the process
  or the caller loaded from the cache. A fast-math callee must therefore be inlined into its
  callers: ``forceinline=True`` (by LLVM) or ``inline="always"`` (by numba).
"""

from __future__ import annotations

import importlib
import re
import types
from pathlib import Path

import pytest
from numba import njit
from numba.core.registry import CPUDispatcher

import cranedyn

SRC = Path(cranedyn.__file__).parent


def compiled_modules() -> list[str]:
    """The cranedyn modules that import numba's ``njit`` (found in the source, so a new one is
    seen; :mod:`cranedyn.solve.jit_cache` imports only numba's caching)."""
    names = []
    for path in sorted(SRC.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        if re.search(r"^(from numba import .*\bnjit\b|import numba\b)", text, re.MULTILINE):
            rel = path.relative_to(SRC.parent).with_suffix("")
            names.append(".".join(rel.parts).removesuffix(".__init__"))
    return names


def dispatchers(module) -> dict[str, CPUDispatcher]:
    """The module's own compiled functions, by name."""
    return {
        name: value
        for name, value in vars(module).items()
        if isinstance(value, CPUDispatcher) and value.py_func.__module__ == module.__name__
    }


def _names(code: types.CodeType):
    yield from code.co_names
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            yield from _names(const)


def callees(dispatcher: CPUDispatcher) -> dict[str, CPUDispatcher]:
    """The compiled functions a compiled function calls (the globals its code names)."""
    scope = dispatcher.py_func.__globals__
    found = {name: scope.get(name) for name in _names(dispatcher.py_func.__code__)}
    return {name: d for name, d in found.items() if isinstance(d, CPUDispatcher)}


def inlined(dispatcher: CPUDispatcher) -> bool:
    options = dispatcher.targetoptions
    return options.get("forceinline") is True or options.get("inline") == "always"


def problems(functions: dict[str, CPUDispatcher]) -> list[str]:
    """What breaks fresh == cached: options left to inheritance, fast-math callees called."""
    found = []
    for name, d in functions.items():
        for option in ("fastmath", "error_model"):
            if option not in d.targetoptions:
                found.append(f"{name} leaves {option} to its caller")
        for callee_name, callee in callees(d).items():
            if callee.targetoptions.get("fastmath") and not inlined(callee):
                found.append(f"{name} calls the fast-math {callee_name}, which is not inlined")
    return found


def test_the_compiled_modules_are_found():
    assert {"cranedyn.solve.kernel", "cranedyn.solve.sampling"} <= set(compiled_modules())


@pytest.mark.parametrize("module_name", compiled_modules())
def test_every_compiled_function_says_its_numerics_and_inlines_fast_math(module_name):
    module = importlib.import_module(module_name)
    functions = dispatchers(module)
    assert functions, f"{module_name} imports numba but compiles nothing"
    assert problems(functions) == []


# The check itself, on dispatchers made here (none is compiled): it must catch each mistake.
def _callee(x):
    return 2.0 * x


def _caller(x):
    return _fast(x) + 1.0


_fast = njit(cache=False, error_model="numpy", fastmath={"contract"})(_callee)


def test_the_check_catches_a_called_fast_math_function_and_an_inherited_flag():
    caller = njit(cache=False, error_model="numpy", fastmath={"contract"})(_caller)
    assert problems({"caller": caller}) == [
        "caller calls the fast-math _fast, which is not inlined"
    ]
    unset = njit(cache=False, error_model="numpy")(_callee)
    assert problems({"unset": unset}) == ["unset leaves fastmath to its caller"]


def test_the_check_accepts_an_inlined_or_ieee_callee(monkeypatch):
    caller = njit(cache=False, error_model="numpy", fastmath={"contract"})(_caller)
    for options in (
        {"fastmath": {"contract"}, "forceinline": True},
        {"fastmath": {"contract"}, "inline": "always"},
        {"fastmath": False},
    ):
        callee = njit(cache=False, error_model="numpy", **options)(_callee)
        monkeypatch.setitem(globals(), "_fast", callee)
        assert problems({"caller": caller}) == []
