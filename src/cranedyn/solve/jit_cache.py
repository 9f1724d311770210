"""numba's on-disk cache of a module's compiled functions, kept fresh for their dependencies.

numba keys a cached function on its own source file alone: an edit to a module whose
functions it calls, or to a constant it reads from another module, leaves the cached machine
code in use, and the run silently comes from the old code until the caller's file changes.
:func:`follow_dependencies` gives every cached function of a module a cache whose freshness
stamp is numba's own stamp of that file *and* a digest of

- the source of every module that holds a compiled function the module's compiled code calls,
  directly or through other compiled functions (inlined or not), and every module of that
  package that defines another object the compiled code names (an intrinsic, a class);
- the value of every global constant that compiled code reads (numba freezes globals into the
  machine code; the value covers a constant imported from, or computed from, another module).

The dependencies are found, not listed: the globals each compiled function's code names, in
the module it was written in, followed from function to function. An unchanged tree gives
the same digest, so a new process loads the cache; any change to a dependency gives a stale
index, which numba rebuilds (and overwrites its data files) as after an edit of the file.

What is not seen: a Python function with a numba ``@overload`` (called by its plain name;
cranedyn has none), and what the compiled code receives as arguments (types are part of
numba's own key).

numba offers no public way to choose a function's cache (``NUMBA_CACHE_LOCATOR_CLASSES``
applies to every cached function of the process, the user's too), so this uses three
internals of numba's caching (``numba.core.caching``, as of numba 0.68): the dispatcher's
``_cache`` attribute, ``FunctionCache`` with its ``_impl_class`` hook, and the implementation's
``locator`` whose ``get_source_stamp()`` the index is checked against. If any of them is
missing or changed, :func:`follow_dependencies` leaves numba's own cache as it was (keyed on
the file alone, numba's behaviour) and returns None; ``tests/test_jit_cache.py`` checks in a
fresh process that a changed dependency recompiles, so a numba that breaks this fails there.
"""

from __future__ import annotations

import hashlib
import inspect
import sys
import types
from collections.abc import Iterator
from pathlib import Path

import numpy as np
from numba.extending import is_jitted

try:  # numba internals (see the module docstring); without them, numba's own cache stays
    from numba.core.caching import CompileResultCacheImpl, FunctionCache
except ImportError:  # pragma: no cover - a numba that moved its caching classes
    CompileResultCacheImpl = FunctionCache = None

#: module name -> names of the modules whose sources its compiled functions' cache follows,
#: for every module :func:`follow_dependencies` set up (its report, read by the tests)
FOLLOWED: dict[str, tuple[str, ...]] = {}

#: the types whose values numba can freeze as constants, fingerprinted by value
_PLAIN = (bool, int, float, complex, str, bytes, type(None))


def _names(code: types.CodeType) -> Iterator[str]:
    """Every global or attribute name a code object (and the functions nested in it) uses."""
    yield from code.co_names
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            yield from _names(const)


def _fingerprint(value) -> str:
    """A text that changes when a frozen global's value does, and is the same in every
    process (no ``id``-based repr): plain values, numpy scalars and arrays, and tuples of them
    by value; anything else by its type and name."""
    if isinstance(value, _PLAIN):
        return f"{type(value).__name__}:{value!r}"
    if isinstance(value, (tuple, list)):
        return f"{type(value).__name__}({','.join(_fingerprint(v) for v in value)})"
    if isinstance(value, (np.generic, np.ndarray)):
        data = hashlib.sha256(np.ascontiguousarray(value).tobytes()).hexdigest()
        return f"numpy.{type(value).__name__}[{value.dtype}, {np.shape(value)}]:{data}"
    kind = f"{type(value).__module__}.{type(value).__qualname__}"
    name = getattr(value, "__qualname__", getattr(value, "__name__", ""))
    return f"{kind}:{getattr(value, '__module__', '')}.{name}"


def dependencies(module: types.ModuleType) -> tuple[set[str], dict[str, str]]:
    """What the compiled functions of ``module`` are built from.

    Returns ``(modules, constants)``: the names of the modules whose source goes into the
    machine code (``module`` itself, those of every compiled function reached from its own,
    and every module of the same top-level package that defines another object the compiled
    code names), and ``"module.name" -> fingerprint`` of every other global the compiled code
    reads, in the module where the code that reads it was written.
    """
    package = module.__name__.partition(".")[0]
    todo = [d for d in vars(module).values() if is_jitted(d)]
    seen: set[int] = set()
    modules = {module.__name__}
    constants: dict[str, str] = {}
    while todo:
        dispatcher = todo.pop()
        if id(dispatcher) in seen:
            continue
        seen.add(id(dispatcher))
        func = dispatcher.py_func
        modules.add(func.__module__)
        scope = func.__globals__
        names = set(_names(func.__code__))
        for name in sorted(names):
            if name not in scope:
                continue  # an attribute name, or a builtin
            value = scope[name]
            if is_jitted(value):
                todo.append(value)
            elif isinstance(value, types.ModuleType):
                # ``module.attribute``: what the code reaches through it, if it is one of ours
                if value.__name__.partition(".")[0] == package:
                    modules.add(value.__name__)
                    todo.extend(
                        getattr(value, a) for a in names if is_jitted(getattr(value, a, None))
                    )
            else:
                owner = getattr(value, "__module__", None)
                if isinstance(owner, str) and owner.partition(".")[0] == package:
                    modules.add(owner)
                constants[f"{func.__module__}.{name}"] = _fingerprint(value)
    return modules, constants


def _source(name: str) -> bytes:
    """The source of an imported module, as its file holds it."""
    module = sys.modules[name]
    try:
        return Path(module.__file__).read_bytes()
    except (OSError, TypeError):  # no plain file (a zip, a frozen module)
        return inspect.getsource(module).encode()


def digest(module: types.ModuleType) -> tuple[str, tuple[str, ...]]:
    """``(sha256 hex digest, module names)`` of what :func:`dependencies` finds: the
    sources of the modules (by name, so the tree's location is not part of it) and the
    constants' fingerprints."""
    modules, constants = dependencies(module)
    h = hashlib.sha256()
    for name in sorted(modules):
        h.update(f"module {name}\n".encode())
        h.update(hashlib.sha256(_source(name)).digest())
    for key in sorted(constants):
        h.update(f"constant {key} = {constants[key]}\n".encode())
    return h.hexdigest(), tuple(sorted(modules))


class _StampedLocator:
    """numba's locator of a function's cache, with the dependencies' digest in the stamp the
    cache index is checked against; everything else (the folder, the file names) is numba's."""

    def __init__(self, locator, stamp: str) -> None:
        self._locator = locator
        self._stamp = stamp

    def get_source_stamp(self):
        return self._locator.get_source_stamp(), self._stamp

    def __getattr__(self, name):
        return getattr(self._locator, name)


if FunctionCache is not None:

    class DependencyCache(FunctionCache):
        """numba's cache of one function, fresh only while its dependencies' digest is the one
        of its class (:func:`_cache_class`)."""

        _impl_class = CompileResultCacheImpl

else:  # pragma: no cover - see the import above
    DependencyCache = None


def _cache_class(stamp: str) -> type:
    """A :class:`DependencyCache` whose freshness stamp includes ``stamp``."""

    class _Impl(CompileResultCacheImpl):
        @property
        def locator(self):
            return _StampedLocator(super().locator, stamp)

    return type("DependencyCache", (DependencyCache,), {"_impl_class": _Impl})


def follows(dispatcher) -> bool:
    """Whether a compiled function's cache follows its dependencies."""
    return DependencyCache is not None and isinstance(
        getattr(dispatcher, "_cache", None), DependencyCache
    )


def follow_dependencies(module_name: str) -> tuple[str, ...] | None:
    """Make the on-disk cache of every cached compiled function defined in ``module_name``
    follow its dependencies (see the module docstring). Call it at the end of the module,
    before anything is compiled.

    Returns the names of the modules whose sources the caches follow, or None where there is
    nothing to set up (no cached function, or set up already), a source cannot be read, or
    numba's caching internals are not as expected: numba's own cache (keyed on the function's
    file alone) then stays.
    """
    module = sys.modules[module_name]
    own = [
        d
        for d in vars(module).values()
        if is_jitted(d) and d.py_func.__module__ == module_name
        and type(getattr(d, "_cache", None)) is FunctionCache
    ]  # fmt: skip
    if FunctionCache is None or not own:
        return None
    try:
        stamp, modules = digest(module)
    except (OSError, TypeError):
        # a dependency's source cannot be read (inspect.getsource raises TypeError for a
        # module without a file): numba's own caches stay
        return None
    try:
        cache_class = _cache_class(stamp)
        caches = [cache_class(d.py_func) for d in own]
    except (AttributeError, TypeError):  # numba's caching changed: keep numba's own caches
        return None
    for d, cache in zip(own, caches, strict=True):
        d._cache = cache
    FOLLOWED[module_name] = modules
    return modules
