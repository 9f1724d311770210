"""numba's cache of a compiled function follows every module and constant compiled into it.

numba keys its on-disk cache on the decorated function's own file, so an edited callee in
another module (or a changed constant imported from one) kept running from the stale cache
(:mod:`cranedyn.solve.jit_cache`). The mechanism is checked on a tiny package made here, in
fresh processes sharing one cache folder (nothing of cranedyn's kernel is compiled); the
kernel's own dependencies are checked without compiling, against its source.
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from numba.core.caching import NullCache
from test_jit_options import compiled_modules

from cranedyn.solve import jit_cache

#: the tiny package: ``top`` follows its dependencies, ``plain`` (the same code) does not
PACKAGE = {
    "__init__.py": "",
    "consts.py": "OFFSET = 1.0\nSCALE = 1.0\nFACTOR = 3.0\n",
    "helpers.py": """
        from numba import njit

        from .more import scale

        @njit(cache=True, forceinline=True)
        def twice(x):
            return 2.0 * x * scale()
    """,
    "more.py": """
        from numba import njit

        from .consts import FACTOR, SCALE

        @njit(cache=True)
        def scale():
            return SCALE

        @njit(cache=True)
        def thrice(x):
            return FACTOR * x
    """,
    "top.py": """
        from numba import njit

        from cranedyn.solve.jit_cache import follow_dependencies

        from . import more
        from .consts import OFFSET
        from .helpers import twice

        SHIFT = OFFSET * 10.0  # computed from another module's constant

        @njit(cache=True)
        def combined(x):
            return twice(x) + more.thrice(x) + SHIFT

        follow_dependencies(__name__)
    """,
    "plain.py": """
        from numba import njit

        from . import more
        from .consts import OFFSET
        from .helpers import twice

        SHIFT = OFFSET * 10.0

        @njit(cache=True)
        def combined(x):
            return twice(x) + more.thrice(x) + SHIFT
    """,
}

#: run in a fresh process: both functions' value at x = 1 and their cache hits and misses
PROBE = """
import json
from demo_pkg import plain, top
out = {}
for name, module in (("top", top), ("plain", plain)):
    value = module.combined(1.0)
    stats = module.combined.stats
    out[name] = [value, sum(stats.cache_hits.values()), sum(stats.cache_misses.values())]
print(json.dumps(out))
"""


@pytest.fixture
def demo(tmp_path):
    """The tiny package in ``tmp_path`` and a function running :data:`PROBE` in a fresh
    process with an empty numba cache folder of its own (shared by the runs of one test)."""
    root = tmp_path / "src" / "demo_pkg"
    root.mkdir(parents=True)
    for name, text in PACKAGE.items():
        (root / name).write_text(textwrap.dedent(text))
    env = {
        **os.environ,
        "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache"),
        # an edit must never be hidden by a bytecode file of the same second and size
        "PYTHONDONTWRITEBYTECODE": "1",
        "PYTHONPATH": os.pathsep.join(
            [str(tmp_path / "src"), str(Path(jit_cache.__file__).parents[2])]
        ),
    }

    def run() -> dict[str, list[float]]:
        out = subprocess.run(
            [sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True
        )
        return json.loads(out.stdout)

    return root, run


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new))


def test_a_changed_dependency_recompiles_and_an_unchanged_tree_loads(demo):
    root, run = demo
    # value 2 + 3 + 10 at x = 1; [value, cache hits, cache misses] of each function
    assert run() == {"top": [15.0, 0, 1], "plain": [15.0, 0, 1]}  # compiled, cache written
    # A callee in another module (inlined by LLVM) changes: the followed cache recompiles,
    # numba's own keeps running the old callee (the stale result this module exists for).
    _edit(root / "helpers.py", "return 2.0 * x", "return 4.0 * x")
    assert run() == {"top": [17.0, 0, 1], "plain": [15.0, 1, 0]}  # plain: loaded
    # A constant of another module, read through one computed from it.
    _edit(root / "consts.py", "OFFSET = 1.0", "OFFSET = 2.0")
    assert run()["top"] == [27.0, 0, 1]
    assert run()["top"] == [27.0, 1, 0]


@pytest.fixture
def demo_modules(demo, monkeypatch):
    """The tiny package imported in this process (decorated, nothing compiled)."""
    root, _ = demo
    monkeypatch.syspath_prepend(str(root.parent))
    yield importlib.import_module("demo_pkg.top"), importlib.import_module("demo_pkg.plain")
    for name in [n for n in sys.modules if n.split(".")[0] == "demo_pkg"]:
        del sys.modules[name]


def test_the_dependencies_are_found_in_the_compiled_code(demo_modules):
    top, plain = demo_modules
    modules, constants = jit_cache.dependencies(top)
    assert modules == {"demo_pkg.top", "demo_pkg.helpers", "demo_pkg.more"}
    # SHIFT read by top, SCALE by a function that a function top calls calls, FACTOR by one
    # top calls through the module ``more``
    assert constants == {
        "demo_pkg.top.SHIFT": "float:10.0",
        "demo_pkg.more.SCALE": "float:1.0",
        "demo_pkg.more.FACTOR": "float:3.0",
    }
    assert jit_cache.FOLLOWED["demo_pkg.top"] == tuple(sorted(modules))
    assert jit_cache.follows(top.combined)
    assert not jit_cache.follows(plain.combined)


def test_numba_internals_that_changed_leave_numbas_own_cache(demo_modules, monkeypatch):
    _, plain = demo_modules
    before = plain.combined._cache

    def changed(stamp):
        raise AttributeError("numba's caching is not what jit_cache expects")

    def unreadable(name):
        raise OSError(f"no source for {name}")

    with monkeypatch.context() as patch:
        patch.setattr(jit_cache, "_cache_class", changed)
        assert jit_cache.follow_dependencies("demo_pkg.plain") is None

    def fileless(name):  # what inspect.getsource says of a module without a file
        raise TypeError(f"<module {name!r}> is a built-in module")

    for source in (unreadable, fileless):
        with monkeypatch.context() as patch:
            patch.setattr(jit_cache, "_source", source)
            assert jit_cache.follow_dependencies("demo_pkg.plain") is None
    assert plain.combined._cache is before
    # and the same module is set up once numba's internals and the sources are there
    assert jit_cache.follow_dependencies("demo_pkg.plain") is not None
    assert jit_cache.follows(plain.combined)


def test_the_digest_is_the_same_in_a_fresh_process():
    """No part of the kernel's digest depends on the process (an object's address in a
    repr would recompile the kernel at every start)."""
    code = (
        "from cranedyn.solve import jit_cache, kernel, sampling\n"
        "print(jit_cache.digest(kernel)[0], jit_cache.digest(sampling)[0])\n"
    )
    from cranedyn.solve import kernel, sampling

    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == [jit_cache.digest(kernel)[0], jit_cache.digest(sampling)[0]]


# -- the kernel's own dependencies, checked against its source ------------------------------


def _jit_bodies(tree: ast.Module) -> list[ast.AST]:
    """The functions of a module that ``@njit(...)`` compiles, and ``njit(...)(f)`` calls."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef) and any(
            "njit" in ast.unparse(d) for d in node.decorator_list
        ):
            found.append(node)
    return found


def _imports(tree: ast.Module, package: str) -> dict[str, tuple[str, str | None]]:
    """local name -> (absolute module, name in it or None for a module) of every import."""
    found = {}
    for node in tree.body:
        if isinstance(node, ast.ImportFrom):
            base = importlib.util.resolve_name("." * node.level + (node.module or ""), package)
            for alias in node.names:
                found[alias.asname or alias.name] = (base, alias.name)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                found[alias.asname or alias.name.split(".")[0]] = (alias.name, None)
    return found


@pytest.mark.parametrize("module_name", compiled_modules())
def test_the_kernel_follows_everything_its_compiled_code_imports(module_name):
    """Every name a compiled function of the module reads that the module imports from
    cranedyn (read in the source, not in the code objects jit_cache walks) is a dependency:
    a compiled function's module, or a constant whose value is in the digest."""
    module = importlib.import_module(module_name)
    assert module_name in jit_cache.FOLLOWED, f"{module_name} does not follow its dependencies"
    cached = [
        d for d in vars(module).values()
        if jit_cache.is_jitted(d) and d.py_func.__module__ == module_name
        and not isinstance(d._cache, NullCache)
    ]  # fmt: skip
    assert cached and all(jit_cache.follows(d) for d in cached)
    tree = ast.parse(Path(module.__file__).read_text(encoding="utf-8"))
    imports = _imports(tree, module.__package__)
    modules, constants = jit_cache.dependencies(module)
    checked = set()
    for body in _jit_bodies(tree):
        for node in ast.walk(body):
            name = node.id if isinstance(node, ast.Name) else None
            if name not in imports or not imports[name][0].startswith("cranedyn"):
                continue
            origin, attribute = imports[name]
            value = getattr(module, name)
            if jit_cache.is_jitted(value):
                assert value.py_func.__module__ in modules, name
            elif attribute is None or isinstance(value, type(jit_cache)):
                assert value.__name__ in modules, name
            else:
                assert f"{module_name}.{name}" in constants, f"{name} from {origin}"
            checked.add(name)
    assert checked, "no imported name found in the compiled code"


def test_the_kernel_follows_the_sampling_and_the_drive_columns():
    from cranedyn.solve import kernel

    modules, constants = jit_cache.dependencies(kernel)
    assert {"cranedyn.solve.kernel", "cranedyn.solve.sampling"} <= modules
    # constants of model.drive, read by the kernel and by the sampling it inlines
    assert {"cranedyn.solve.kernel.D_A", "cranedyn.solve.sampling.D_A"} <= set(constants)
